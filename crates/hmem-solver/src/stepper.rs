//! Histories behind one stepper: the problem every history method solves
//! ([`HistoryProblem`]), what a method does at t = 0 and at each step ([`HistoryMethod`],
//! [`StepOutcome`]), and the one driver that turns its steps into a [`History`]
//! ([`drive`]). The methods are [`crate::creep`] (hmem's default) and [`crate::paper`] (the
//! paper's procedure); the times they must stop at are the [`StopSchedule`].
//!
//! A method is a state machine in the manner of diffsol's `OdeSolverMethod`: it is started
//! at t = 0, then asked for one step at a time towards the next stop, and says each time
//! why it returned (a step taken, a stop reached, an attempt rejected, equilibrium lost).

mod schedule;

pub(crate) use schedule::StopSchedule;

use hmem_physics::{MagnetTerm, Material, Membrane, Wrinkling};

use std::ops::ControlFlow;

use crate::error::SolverError;
use crate::history::{History, HistorySpec, HistoryStats, Instability, membrane_at};
use crate::number::Number;
use crate::solution::Equilibrium;

/// What a history solves, whatever the method: the ring's pre-stretch, the material and
/// magnet of the membrane, and the scene's loading in time (docs/model.md §5).
pub(crate) struct HistoryProblem<'a, M: MagnetTerm> {
    pub prestretch: f64,
    pub material: &'a Material,
    pub magnet: M,
    pub wrinkling: Wrinkling,
    pub spec: &'a HistorySpec,
}

impl<M: MagnetTerm> HistoryProblem<'_, M> {
    /// The membrane at time `t` (the magnet at the coupling of the scene's program, if any).
    pub fn membrane(&self, t: f64) -> Membrane<M> {
        membrane_at(self.material, self.magnet, self.spec, t).with_wrinkling(self.wrinkling)
    }

    /// The number of internal variables per point ([`Membrane::n_internal`]).
    pub fn width(&self) -> usize {
        Membrane::<M>::per_branch() * self.material.branches().len()
    }

    /// The applied pressure at time `t`.
    pub fn pressure(&self, t: f64) -> f64 {
        self.spec.pressure.value(t)
    }
}

/// An accepted state as the history records it.
pub(crate) struct HistoryState<'s> {
    pub time: f64,
    pub equilibrium: &'s Equilibrium,
    /// The limit pressure of the state's branch, where the method computes it.
    pub limit_pressure: Option<f64>,
    /// The least dissipation rate over the output grid, where the method computes it.
    pub min_dissipation_rate: Option<f64>,
}

/// How a method leaves t = 0.
pub(crate) enum Start<S> {
    /// In equilibrium at t = 0 ([`HistoryMethod::state`]) and ready to step.
    Ready(S),
    /// No equilibrium at t = 0: the history is this instability alone, after this work;
    /// its state (the fold, for a method that reports one) ends the history's rows, with the
    /// least dissipation rate there where the method computes it.
    Unstable(Box<Instability>, HistoryStats, Option<f64>),
}

/// Why [`HistoryMethod::step`] returned.
pub(crate) enum StepOutcome {
    /// A step was accepted short of the stop; its state is [`HistoryMethod::state`].
    Accepted,
    /// A step was accepted that ends exactly at the stop.
    ReachedStop,
    /// The attempt was rejected (error too large, or the fold lies within it); the time is
    /// unchanged and the next attempt is shorter.
    Rejected,
    /// Equilibrium is lost: the instability time and the state reported there.
    Lost(Box<Instability>),
}

/// A way of computing a history one step at a time.
pub(crate) trait HistoryMethod: Sized {
    /// What the method is started from (its problem and settings).
    type Settings;

    /// The state at t = 0, or the instability there.
    fn start(settings: Self::Settings) -> Result<Start<Self>, SolverError>;

    /// The scene's history (its outputs, program breakpoints and end).
    fn spec(&self) -> &HistorySpec;

    /// The time the next step starts from.
    fn time(&self) -> f64;

    /// Whether the history has reached its end.
    fn finished(&self) -> bool;

    /// One attempt from [`Self::time`] towards `stop`: a method with its own step control
    /// ends the step there when it gets that far and says so ([`StepOutcome::ReachedStop`]);
    /// a fixed-step method takes its step regardless.
    fn step(&mut self, stop: f64) -> Result<StepOutcome, SolverError>;

    /// The last accepted state (at t = 0 right after [`HistoryMethod::start`]).
    fn state(&self) -> HistoryState<'_>;

    /// Whether the fields of the state at `t` are kept: by default when `t` is one of the
    /// requested outputs.
    fn is_output(&self, t: f64, stops: &StopSchedule) -> bool {
        stops.is_output(t)
    }

    /// The work done so far.
    fn stats(&self) -> HistoryStats;

    /// For a method that reports the state where equilibrium is lost as a state of its own
    /// (the fold at t_c), the limit pressure and least dissipation rate it records with it as
    /// the history's last row; `None` for a method whose instability state is already its
    /// last accepted one.
    fn fold_row(&self, _instability: &Instability) -> Option<(Option<f64>, Option<f64>)> {
        None
    }
}

/// Runs a method from t = 0 to the end of the scene or to the loss of equilibrium: calls
/// `progress(t)` before every attempt, records every accepted state (and the fields at the
/// outputs) and the instability, and the work counters. A `progress` that breaks stops the
/// history there with [`SolverError::Interrupted`] (a caller's Ctrl-C).
pub(crate) fn drive<S: HistoryMethod>(
    settings: S::Settings,
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<History, SolverError> {
    let mut history = History::new();
    let start = S::start(settings);
    let mut method = match start.map_err(|e| e.for_state(|| "at t = 0".into()))? {
        Start::Ready(method) => method,
        Start::Unstable(instability, stats, dissipation) => {
            if let (Some(state), Some(_)) = (&instability.state, dissipation) {
                history.record(0.0, state, Some(state.pressure), dissipation, false);
            }
            history.instability = Some(*instability);
            history.stats = stats;
            return Ok(history);
        }
    };
    let mut stops = StopSchedule::new(method.spec());
    record(&mut history, &method, &stops);
    while !method.finished() {
        if progress(method.time()).is_break() {
            return Err(SolverError::Interrupted {
                time: method.time(),
            });
        }
        let t = method.time();
        let taken = method.step(stops.next_stop());
        match taken.map_err(|e| e.for_state(|| state_at(method.spec(), t)))? {
            StepOutcome::Accepted => record(&mut history, &method, &stops),
            StepOutcome::ReachedStop => {
                record(&mut history, &method, &stops);
                stops.pass();
            }
            StepOutcome::Rejected => {}
            StepOutcome::Lost(instability) => {
                if let (Some(state), Some((limit, d))) =
                    (&instability.state, method.fold_row(&instability))
                {
                    history.record(instability.time, state, limit, d, false);
                }
                history.instability = Some(*instability);
                break;
            }
        }
    }
    history.stats = method.stats();
    Ok(history)
}

/// The loading of a history at time `t`, as an error quotes it: `at t = 3.2 (pressure 0.8,
/// coupling -1.4)`.
pub(crate) fn state_at(spec: &HistorySpec, t: f64) -> String {
    let coupling = spec
        .coupling
        .as_ref()
        .map(|c| format!(", coupling {}", Number(c.value(t))))
        .unwrap_or_default();
    format!(
        "at t = {} (pressure {}{coupling})",
        Number(t),
        Number(spec.pressure.value(t))
    )
}

/// Records the method's last accepted state.
fn record<S: HistoryMethod>(history: &mut History, method: &S, stops: &StopSchedule) {
    let s = method.state();
    let snapshot = method.is_output(s.time, stops);
    history.record(
        s.time,
        s.equilibrium,
        s.limit_pressure,
        s.min_dissipation_rate,
        snapshot,
    );
}
