//! The times a history must stop at: the requested outputs and the breakpoints of the loading
//! programs inside (0, end], then the end; and which times are outputs.

use crate::history::HistorySpec;

/// The sorted, deduplicated stops of a history and the next one to reach.
pub(crate) struct StopSchedule {
    /// Stops in (0, end) from the outputs and the programs' breakpoints, then `end`.
    stops: Vec<f64>,
    /// Index of the next stop in `stops`.
    next: usize,
    end: f64,
    /// The requested output times, as the scene gives them.
    outputs: Vec<f64>,
}

impl StopSchedule {
    pub fn new(spec: &HistorySpec) -> Self {
        let mut stops: Vec<f64> = spec
            .outputs
            .iter()
            .copied()
            .chain(spec.pressure.breakpoints())
            .chain(
                spec.coupling
                    .iter()
                    .flat_map(|c| c.breakpoints().collect::<Vec<_>>()),
            )
            .filter(|&s| s > 0.0 && s < spec.end)
            .collect();
        stops.push(spec.end);
        stops.sort_by(f64::total_cmp);
        stops.dedup();
        Self {
            stops,
            next: 0,
            end: spec.end,
            outputs: spec.outputs.clone(),
        }
    }

    /// The next stop (the end once every stop is passed).
    pub fn next_stop(&self) -> f64 {
        self.stops.get(self.next).copied().unwrap_or(self.end)
    }

    /// The next stop has been reached: aim for the one after it.
    pub fn pass(&mut self) {
        self.next += 1;
    }

    /// Whether `t` is a requested output time (to 1e-12 relative).
    pub fn is_output(&self, t: f64) -> bool {
        self.outputs
            .iter()
            .any(|&o| (o - t).abs() <= 1e-12 * o.abs().max(1.0))
    }

    /// Whether a requested output time lies within `radius` of `t` (a fixed-step method
    /// keeps the step nearest to each output).
    pub fn has_output_within(&self, t: f64, radius: f64) -> bool {
        self.outputs.iter().any(|&o| (o - t).abs() <= radius)
    }
}
