//! Work–precision data: points (error, seconds) per method, the time each method needs for a
//! target error, and the CSV and Markdown tables.

use std::fmt::Write as _;

use serde::Serialize;

/// The relative error at which the speed goals are stated.
pub const TARGET_ERROR: f64 = 1e-6;

/// One measured setting of one method.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    /// `hmem`, `qu2024` or `fenicsx`.
    pub method: String,
    /// The setting, e.g. `tol 1e-6`, `dt 0.01, 400 radial steps`, `P4, 64 cells`.
    pub setting: String,
    pub value: f64,
    /// |value − reference| / |reference|.
    pub error: f64,
    /// Median wall time of `repeats` runs.
    pub seconds: f64,
    pub repeats: usize,
    /// One-off cost not in `seconds` (FEniCSx form compilation), 0 otherwise.
    pub setup_seconds: f64,
}

/// One benchmark scene with its reference and all points.
#[derive(Clone, Debug, Serialize)]
pub struct Case {
    pub name: String,
    pub title: String,
    pub quantity: String,
    pub reference: f64,
    /// How the reference was obtained.
    pub reference_note: String,
    /// FEniCSx's finest value, relative to the reference (the cross-check), if it ran.
    pub fenicsx_check: Option<f64>,
    pub points: Vec<Point>,
}

impl Case {
    pub fn push(
        &mut self,
        method: &str,
        setting: String,
        value: f64,
        seconds: f64,
        repeats: usize,
    ) -> &mut Point {
        self.points.push(Point {
            method: method.into(),
            setting,
            value,
            error: relative_error(value, self.reference),
            seconds,
            repeats,
            setup_seconds: 0.0,
        });
        self.points.last_mut().expect("just pushed")
    }

    /// The methods in order of first appearance.
    pub fn methods(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for p in &self.points {
            if !out.contains(&p.method.as_str()) {
                out.push(&p.method);
            }
        }
        out
    }

    pub fn points_of<'a>(&'a self, method: &'a str) -> impl Iterator<Item = &'a Point> + 'a {
        self.points.iter().filter(move |p| p.method == method)
    }
}

/// |value − reference| / |reference|; a value that is not finite (a failed run) has error ∞.
pub fn relative_error(value: f64, reference: f64) -> f64 {
    if value.is_finite() {
        (value - reference).abs() / reference.abs()
    } else {
        f64::INFINITY
    }
}

/// What a method needs for an error target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reach {
    /// Seconds needed, interpolated log–log on the method's work–precision front.
    Seconds(f64),
    /// The target is not reached; the best error and the time it took.
    Best { error: f64, seconds: f64 },
}

/// The time a method needs to reach `target`: on its Pareto front (points sorted by time,
/// each more accurate than every cheaper one), log(time) is interpolated linearly in
/// log(error) between the last point above the target and the first at or below it. The
/// cheapest point already at the target is its own time (no extrapolation).
pub fn time_to_reach<'a>(points: impl Iterator<Item = &'a Point>, target: f64) -> Option<Reach> {
    let mut pts: Vec<(f64, f64)> = points
        .filter(|p| p.seconds.is_finite() && p.seconds > 0.0)
        .map(|p| (p.seconds, p.error.max(1e-300)))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for (t, e) in pts {
        if front.last().is_none_or(|&(_, best)| e < best) {
            front.push((t, e));
        }
    }
    let first = front.iter().position(|&(_, e)| e <= target);
    match first {
        None => front
            .last()
            .map(|&(seconds, error)| Reach::Best { error, seconds }),
        Some(0) => Some(Reach::Seconds(front[0].0)),
        Some(i) => {
            let (t0, e0) = front[i - 1];
            let (t1, e1) = front[i];
            let w = (target.ln() - e0.ln()) / (e1.ln() - e0.ln());
            Some(Reach::Seconds((t0.ln() + w * (t1.ln() - t0.ln())).exp()))
        }
    }
}

/// How many times faster hmem is than `peer` at `target`: `Some((ratio, exact))`, where
/// `exact` is false when the peer never reaches the target and the ratio is a lower bound
/// (its most accurate run's time against hmem's time at the target).
pub fn speedup(case: &Case, peer: &str, target: f64) -> Option<(f64, bool)> {
    let Some(Reach::Seconds(ours)) = time_to_reach(case.points_of("hmem"), target) else {
        return None;
    };
    match time_to_reach(case.points_of(peer), target)? {
        Reach::Seconds(theirs) => Some((theirs / ours, true)),
        Reach::Best { seconds, .. } => Some((seconds / ours, false)),
    }
}

/// The CSV of one case: one row per point.
pub fn csv(case: &Case) -> String {
    let mut s = String::from("method,setting,value,relative_error,seconds,repeats,setup_seconds\n");
    for p in &case.points {
        let _ = writeln!(
            s,
            "{},\"{}\",{:e},{:e},{:e},{},{:e}",
            p.method, p.setting, p.value, p.error, p.seconds, p.repeats, p.setup_seconds
        );
    }
    s
}

fn fmt_reach(r: Option<Reach>) -> String {
    match r {
        None => "—".into(),
        Some(Reach::Seconds(s)) => fmt_seconds(s),
        Some(Reach::Best { error, seconds }) => {
            format!("not reached (best {error:.1e} in {})", fmt_seconds(seconds))
        }
    }
}

pub fn fmt_seconds(s: f64) -> String {
    if s < 1e-3 {
        format!("{:.1} µs", s * 1e6)
    } else if s < 1.0 {
        format!("{:.1} ms", s * 1e3)
    } else {
        format!("{s:.2} s")
    }
}

/// The Markdown summary of all cases: the headline table (time at the target error and
/// speed-ups), then every point.
pub fn markdown(cases: &[Case], machine: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# hmem work–precision benchmark\n");
    let _ = writeln!(s, "{machine}\n");
    let _ = writeln!(
        s,
        "Times are medians of repeated runs in this session. Errors are relative to the \
         reference of each case (hmem at its tightest tolerance, cross-checked with FEniCSx's \
         finest run). \"Time at {TARGET_ERROR:.0e}\" is interpolated log–log on each method's \
         work–precision front; a peer that never reaches it is shown with its best run, and its \
         speed-up is then a lower bound (≥).\n"
    );
    let _ = writeln!(
        s,
        "| case | quantity | hmem at {TARGET_ERROR:.0e} | qu2024 at {TARGET_ERROR:.0e} | FEniCSx at {TARGET_ERROR:.0e} | vs qu2024 | vs FEniCSx |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for c in cases {
        let ratio = |peer: &str| match speedup(c, peer, TARGET_ERROR) {
            Some((r, true)) => format!("{r:.0}×"),
            // The peer's best run is cheaper than hmem at the target but not as accurate:
            // no ratio at equal error exists.
            Some((r, false)) if r < 1.0 => "peer never reaches it".into(),
            Some((r, false)) => format!("≥ {r:.0}×"),
            None => "—".into(),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            c.name,
            c.quantity,
            fmt_reach(time_to_reach(c.points_of("hmem"), TARGET_ERROR)),
            fmt_reach(time_to_reach(c.points_of("qu2024"), TARGET_ERROR)),
            fmt_reach(time_to_reach(c.points_of("fenicsx"), TARGET_ERROR)),
            ratio("qu2024"),
            ratio("fenicsx"),
        );
    }
    for c in cases {
        let _ = writeln!(s, "\n## {}: {}\n", c.name, c.title);
        let _ = writeln!(
            s,
            "Quantity: {}. Reference {:.12} ({}).",
            c.quantity, c.reference, c.reference_note
        );
        if let Some(d) = c.fenicsx_check {
            let _ = writeln!(
                s,
                "FEniCSx's finest run differs from it by {d:.1e} (relative)."
            );
        }
        let _ = writeln!(
            s,
            "\n| method | setting | value | rel. error | time | runs |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|");
        for p in &c.points {
            let setup = if p.setup_seconds > 0.0 {
                format!(" (+{} compile)", fmt_seconds(p.setup_seconds))
            } else {
                String::new()
            };
            let _ = writeln!(
                s,
                "| {} | {} | {:.12} | {:.1e} | {}{} | {} |",
                p.method,
                p.setting,
                p.value,
                p.error,
                fmt_seconds(p.seconds),
                setup,
                p.repeats
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(points: &[(&str, f64, f64)]) -> Case {
        let mut c = Case {
            name: "c".into(),
            title: "t".into(),
            quantity: "q".into(),
            reference: 1.0,
            reference_note: "exact".into(),
            fenicsx_check: None,
            points: Vec::new(),
        };
        for &(m, err, secs) in points {
            c.push(m, String::new(), 1.0 + err, secs, 1);
        }
        c
    }

    #[test]
    fn time_to_reach_interpolates_log_log_on_the_front() {
        // error 1e-4 at 1 ms, 1e-8 at 100 ms: 1e-6 is half-way in log, so 10 ms.
        let c = case(&[
            ("hmem", 1e-4, 1e-3),
            ("hmem", 1e-8, 1e-1),
            ("hmem", 1e-2, 5e-2),
        ]);
        let Some(Reach::Seconds(t)) = time_to_reach(c.points_of("hmem"), 1e-6) else {
            panic!()
        };
        assert!((t / 1e-2 - 1.0).abs() < 1e-6, "{t}");
    }

    #[test]
    fn unreached_targets_and_first_points_are_not_extrapolated() {
        let c = case(&[
            ("qu2024", 1e-3, 1.0),
            ("qu2024", 2e-4, 4.0),
            ("hmem", 1e-7, 0.01),
        ]);
        assert_eq!(
            time_to_reach(c.points_of("qu2024"), 1e-6),
            Some(Reach::Best {
                error: relative_error(1.0 + 2e-4, 1.0),
                seconds: 4.0
            })
        );
        assert_eq!(
            time_to_reach(c.points_of("hmem"), 1e-6),
            Some(Reach::Seconds(0.01))
        );
        let (r, exact) = speedup(&c, "qu2024", 1e-6).unwrap();
        assert!(!exact && (r - 400.0).abs() < 1e-9);
        assert!(speedup(&c, "fenicsx", 1e-6).is_none());
    }

    #[test]
    fn failed_runs_have_infinite_error() {
        assert_eq!(relative_error(f64::NAN, 2.0), f64::INFINITY);
        assert_eq!(relative_error(3.0, 2.0), 0.5);
    }
}
