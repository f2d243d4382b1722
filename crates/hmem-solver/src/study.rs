//! What a scene asks for, in solver terms ([`Job`]; `hmem_io::Scene::to_job` builds one from
//! a scene file), and running it ([`Job::run`]): the equilibrium at t = 0 and, for a scene
//! with `time`, the creep history from it. The application layer that the command line,
//! the Python module, the figures and the validation share.

use crate::error::SolverError;
use crate::history::{History, HistorySpec};
use crate::problem::{Control, Problem, Report};
use crate::solution::LimitPoint;

/// A validated scene: the problem at t = 0 and, if the scene has `time`, its history.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// The equilibrium problem at t = 0 (loading programs at their t = 0 value). For a
    /// history its control is `Control::Pressure(P(0))`.
    pub problem: Problem,
    pub history: Option<HistorySpec>,
}

/// The result of a [`Job`] (one per run, so the size difference of the variants is of no
/// account).
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum Outcome {
    /// A scene without `time`: the equilibrium at t = 0.
    Equilibrium(Report),
    History(HistoryOutcome),
}

/// A creep history and the t = 0 solve it starts from.
#[derive(Clone, Debug, PartialEq)]
pub struct HistoryOutcome {
    pub spec: HistorySpec,
    /// The t = 0 equilibrium exactly as for a scene without `time` (with its error estimate);
    /// `None` when P(0) is above the limit pressure, so that the history ends at t = 0.
    pub initial: Option<Report>,
    /// The limit point of the equilibrium curve at t = 0.
    pub initial_limit: LimitPoint,
    pub history: History,
}

impl HistoryOutcome {
    /// True when equilibrium was lost before `time.end`.
    pub fn is_unstable(&self) -> bool {
        self.history.instability.is_some()
    }
}

impl Job {
    /// Solves the job. For a history `progress` is called with the current time (for a
    /// progress bar); an instability is an outcome, not an error.
    pub fn run(&self, progress: &mut dyn FnMut(f64)) -> Result<Outcome, SolverError> {
        let Some(spec) = &self.history else {
            return crate::solve(&self.problem).map(Outcome::Equilibrium);
        };
        debug_assert!(matches!(self.problem.control, Control::Pressure(_)));
        let (initial, initial_limit) = match crate::solve(&self.problem) {
            Ok(report) => {
                let limit = report.limit;
                (Some(report), limit)
            }
            // No equilibrium at t = 0: the history reports the instability at t = 0; the
            // summary still gives the limit point.
            Err(SolverError::AboveLimitPressure { .. }) => {
                (None, crate::limit_point(&self.problem)?)
            }
            Err(e) => return Err(e),
        };
        let history = crate::history(&self.problem, spec, progress)?;
        Ok(Outcome::History(HistoryOutcome {
            spec: spec.clone(),
            initial,
            initial_limit,
            history,
        }))
    }
}
