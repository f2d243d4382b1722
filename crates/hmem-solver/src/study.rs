//! What a scene asks for, in solver terms ([`Job`]; `hmem_io::Scene::to_job` builds one from
//! a scene file), and running it ([`Job::run`]): the equilibrium at t = 0 and, for a scene
//! with `time`, the creep history from it. The application layer that the command line,
//! the Python module, the figures and the validation share.
//!
//! A sweep reads a few summary values of each point, not the whole outcome: [`Job::scalars`]
//! computes the [`Scalar`]s asked for and only what they [`Needs`] (the limit point and the
//! error estimate's second resolution cost 5-10 equilibria each).

use std::ops::ControlFlow;

use crate::collocation::Discretisation;
use crate::error::SolverError;
use crate::history::{History, HistorySpec, Instability};
use crate::method::Method;
use crate::problem::{Control, Problem, Report};
use crate::solution::{Equilibrium, LimitPoint};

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
        self.run_until(&mut |t| {
            progress(t);
            ControlFlow::Continue(())
        })
    }

    /// [`Job::run`] with a `progress` that can stop a history ([`SolverError::Interrupted`]
    /// when it returns `Break`).
    pub fn run_until(
        &self,
        progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<Outcome, SolverError> {
        let Some(spec) = &self.history else {
            return crate::solve(&self.problem).map(Outcome::Equilibrium);
        };
        debug_assert!(matches!(self.problem.control, Control::Pressure(_)));
        let initial = match crate::solve(&self.problem) {
            Ok(report) => Some(report),
            // No equilibrium at t = 0: the history reports the instability at t = 0.
            Err(e) if matches!(e.root(), SolverError::AboveLimitPressure { .. }) => None,
            Err(e) => return Err(e),
        };
        let history = crate::history_from(&self.problem, spec, initial.as_ref(), progress)?;
        // The summary's limit point: the t = 0 solve's, or without an equilibrium at t = 0
        // the fold state the history ended at (the same point, so that it has one value),
        // solved for alone when the method reports no fold state.
        let initial_limit = match (&initial, &history.instability) {
            (Some(report), _) => report.limit,
            (
                None,
                Some(Instability {
                    time: 0.0,
                    state: Some(fold),
                }),
            ) if spec.method == Method::Adaptive => LimitPoint {
                pressure: fold.pressure,
                pole_stretch: fold.pole_stretch,
                pole_height: fold.pole_height,
                volume: fold.volume,
            },
            (None, _) => crate::limit_point(&self.problem)?,
        };
        Ok(Outcome::History(HistoryOutcome {
            spec: spec.clone(),
            initial,
            initial_limit,
            history,
        }))
    }
}

/// A summary value of a job's outcome: a column of `hmem sweep`'s `sweep.csv` and of
/// `hmem.sweep(columns=...)`, named as in the summary of `hmem run` (docs/scene.md,
/// "Results"; the final state's keys flattened as `final_time`, ...).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Scalar {
    /// The pressure of the equilibrium (at t = 0 for a history).
    Pressure,
    PoleStretch,
    PoleHeight,
    Volume,
    LimitPressure,
    LimitPoleStretch,
    LimitPoleHeight,
    LimitVolume,
    /// The error estimate of the equilibrium (`crate::ERROR_METHOD`).
    ErrorEstimate,
    /// The number of intervals of R with negative hoop stress.
    WrinkledIntervals,
    /// A history's time of the loss of equilibrium; none if it completed.
    InstabilityTime,
    /// A history's last state: the fold state at the instability, or the last step.
    FinalTime,
    FinalPoleStretch,
    FinalPoleHeight,
    FinalVolume,
}

impl Scalar {
    /// Every scalar, in column order.
    pub const ALL: [Scalar; 15] = [
        Scalar::Pressure,
        Scalar::PoleStretch,
        Scalar::PoleHeight,
        Scalar::Volume,
        Scalar::LimitPressure,
        Scalar::LimitPoleStretch,
        Scalar::LimitPoleHeight,
        Scalar::LimitVolume,
        Scalar::ErrorEstimate,
        Scalar::WrinkledIntervals,
        Scalar::InstabilityTime,
        Scalar::FinalTime,
        Scalar::FinalPoleStretch,
        Scalar::FinalPoleHeight,
        Scalar::FinalVolume,
    ];

    /// The column name.
    pub fn name(self) -> &'static str {
        match self {
            Scalar::Pressure => "pressure",
            Scalar::PoleStretch => "pole_stretch",
            Scalar::PoleHeight => "pole_height",
            Scalar::Volume => "volume",
            Scalar::LimitPressure => "limit_pressure",
            Scalar::LimitPoleStretch => "limit_pole_stretch",
            Scalar::LimitPoleHeight => "limit_pole_height",
            Scalar::LimitVolume => "limit_volume",
            Scalar::ErrorEstimate => "error_estimate",
            Scalar::WrinkledIntervals => "wrinkled_intervals",
            Scalar::InstabilityTime => "instability_time",
            Scalar::FinalTime => "final_time",
            Scalar::FinalPoleStretch => "final_pole_stretch",
            Scalar::FinalPoleHeight => "final_pole_height",
            Scalar::FinalVolume => "final_volume",
        }
    }

    /// The scalar of a column name.
    pub fn from_name(name: &str) -> Option<Scalar> {
        Scalar::ALL.into_iter().find(|s| s.name() == name)
    }

    /// True for the scalars only a history has.
    pub fn is_history(self) -> bool {
        matches!(
            self,
            Scalar::InstabilityTime
                | Scalar::FinalTime
                | Scalar::FinalPoleStretch
                | Scalar::FinalPoleHeight
                | Scalar::FinalVolume
        )
    }

    /// The default columns of a job: every scalar it has (the history's for a history).
    pub fn defaults(job: &Job) -> Vec<Scalar> {
        let history = job.history.is_some();
        Scalar::ALL
            .into_iter()
            .filter(|s| history || !s.is_history())
            .collect()
    }
}

/// What a job computes beyond its equilibrium (and its history, if it has one).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Needs {
    /// The limit point of the branch at t = 0.
    pub limit_point: bool,
    /// The error estimate (a second resolution, which also finds its own limit point).
    pub error_estimate: bool,
    /// The fields on the output grid (the wrinkled intervals are read off them).
    pub fields: bool,
}

impl Needs {
    /// Everything: what [`Job::run`] computes.
    pub const ALL: Needs = Needs {
        limit_point: true,
        error_estimate: true,
        fields: true,
    };

    /// Whether nothing beyond the equilibrium's scalars is needed (no limit point, error
    /// estimate or fields): what a point continued down a column gives
    /// ([`scalars_along_pressure`]).
    pub fn only_equilibria(&self) -> bool {
        !(self.limit_point || self.error_estimate || self.fields)
    }

    /// What the `columns` need.
    pub fn of(columns: &[Scalar]) -> Needs {
        let has = |f: fn(&Scalar) -> bool| columns.iter().any(f);
        Needs {
            limit_point: has(|s| {
                matches!(
                    s,
                    Scalar::LimitPressure
                        | Scalar::LimitPoleStretch
                        | Scalar::LimitPoleHeight
                        | Scalar::LimitVolume
                )
            }),
            error_estimate: has(|s| *s == Scalar::ErrorEstimate),
            fields: has(|s| *s == Scalar::WrinkledIntervals),
        }
    }
}

/// The t = 0 part of a job as far as it was asked for.
struct Initial {
    equilibrium: Option<Equilibrium>,
    limit: Option<LimitPoint>,
    error_estimate: Option<f64>,
}

impl Job {
    /// The values of `columns` (in their order; `None` where the job has no such value, e.g.
    /// the instability time of a history that completed), computing only what they
    /// [`Needs`]: a failed point fails exactly as [`Job::run`] does, whatever the columns.
    /// `progress` is a history's, as for [`Job::run_until`].
    pub fn scalars(
        &self,
        columns: &[Scalar],
        progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<Vec<Option<f64>>, SolverError> {
        let needs = Needs::of(columns);
        let initial = self.initial(needs)?;
        let history = match &self.history {
            Some(spec) => Some(crate::history_until(&self.problem, spec, progress)?),
            None => None,
        };
        Ok(self.values(columns, &initial, history.as_ref()))
    }

    /// The problem this job shares with the other points of a sweep's column, all of it but
    /// its pressure, when it can be continued along one: an equilibrium at t = 0 under load
    /// control, collocated ([`scalars_along_pressure`]).
    pub fn column_key(&self) -> Option<Problem> {
        let continued = self.history.is_none()
            && matches!(self.problem.control, Control::Pressure(_))
            && self.problem.solver == Discretisation::Collocation;
        continued.then(|| Problem {
            control: Control::Pressure(0.0),
            ..self.problem.clone()
        })
    }

    /// The values of `columns` from what was solved.
    fn values(
        &self,
        columns: &[Scalar],
        initial: &Initial,
        history: Option<&History>,
    ) -> Vec<Option<f64>> {
        let eq = initial.equilibrium.as_ref();
        let limit = initial.limit.as_ref();
        let last = match (history, &self.history) {
            (Some(h), Some(spec)) => last_state(h, spec),
            _ => None,
        };
        columns
            .iter()
            .map(|c| match c {
                Scalar::Pressure => match (&self.history, eq) {
                    (Some(spec), _) => Some(spec.pressure.value(0.0)),
                    (None, eq) => eq.map(|e| e.pressure),
                },
                Scalar::PoleStretch => eq.map(|e| e.pole_stretch),
                Scalar::PoleHeight => eq.map(|e| e.pole_height),
                Scalar::Volume => eq.map(|e| e.volume),
                Scalar::LimitPressure => limit.map(|l| l.pressure),
                Scalar::LimitPoleStretch => limit.map(|l| l.pole_stretch),
                Scalar::LimitPoleHeight => limit.map(|l| l.pole_height),
                Scalar::LimitVolume => limit.map(|l| l.volume),
                Scalar::ErrorEstimate => initial.error_estimate,
                Scalar::WrinkledIntervals => eq.map(|e| e.fields.wrinkled().len() as f64),
                Scalar::InstabilityTime => {
                    history.and_then(|h| h.instability.as_ref()).map(|i| i.time)
                }
                Scalar::FinalTime => last.map(|s| s.0),
                Scalar::FinalPoleStretch => last.map(|s| s.1),
                Scalar::FinalPoleHeight => last.map(|s| s.2),
                Scalar::FinalVolume => last.map(|s| s.3),
            })
            .collect()
    }

    /// The t = 0 solve with what `needs` asks for; for a history, no equilibrium (and the
    /// limit point alone) when P(0) is above the limit pressure, as in [`Job::run`].
    fn initial(&self, needs: Needs) -> Result<Initial, SolverError> {
        let problem = Problem {
            output_points: if needs.fields {
                self.problem.output_points
            } else {
                0
            },
            ..self.problem.clone()
        };
        let solved = if needs.error_estimate {
            // The report's fields are on the output grid whatever `needs.fields` says.
            crate::solve(&self.problem).map(|r| Initial {
                equilibrium: Some(r.equilibrium),
                limit: Some(r.limit),
                error_estimate: Some(r.error_estimate),
            })
        } else if needs.limit_point {
            crate::solve_with_limit(&problem).map(|(eq, limit)| Initial {
                equilibrium: Some(eq),
                limit: Some(limit),
                error_estimate: None,
            })
        } else {
            crate::equilibrium(&problem, None).map(|eq| Initial {
                equilibrium: Some(eq),
                limit: None,
                error_estimate: None,
            })
        };
        match solved {
            Err(e)
                if self.history.is_some()
                    && matches!(e.root(), SolverError::AboveLimitPressure { .. }) =>
            {
                Ok(Initial {
                    equilibrium: None,
                    limit: if needs.limit_point || needs.error_estimate {
                        Some(crate::limit_point(&self.problem)?)
                    } else {
                        None
                    },
                    error_estimate: None,
                })
            }
            other => other,
        }
    }
}

/// [`Job::scalars`] of each of `jobs` in the order given. Where they share a
/// [`Job::column_key`] and `columns` need nothing beyond the equilibrium's scalars (no limit
/// point, error estimate or fields), each equilibrium is continued from the one before it
/// ([`crate::equilibria_continued`]: the same values to the tolerance, and several times
/// cheaper down a sweep's column); otherwise each job is solved alone.
pub fn scalars_along_pressure(
    jobs: &[&Job],
    columns: &[Scalar],
) -> Vec<Result<Vec<Option<f64>>, SolverError>> {
    let equilibria_only = Needs::of(columns).only_equilibria();
    let key = jobs.first().and_then(|j| j.column_key());
    let shared = key.is_some() && jobs.iter().all(|j| j.column_key() == key);
    let Some(base) = key.filter(|_| shared && equilibria_only) else {
        let mut go_on = |_: f64| ControlFlow::Continue(());
        return jobs
            .iter()
            .map(|j| j.scalars(columns, &mut go_on))
            .collect();
    };
    // Every job is load-controlled: `column_key` says so.
    let pressures: Vec<f64> = jobs
        .iter()
        .map(|j| match j.problem.control {
            Control::Pressure(p) => p,
            Control::PoleStretch(_) => f64::NAN,
        })
        .collect();
    let problem = Problem {
        output_points: 0,
        ..base
    };
    let (eqs, _) = crate::equilibria_continued(&problem, &pressures);
    jobs.iter()
        .zip(eqs)
        .map(|(job, eq)| {
            let initial = Initial {
                equilibrium: Some(eq?),
                limit: None,
                error_estimate: None,
            };
            Ok(job.values(columns, &initial, None))
        })
        .collect()
}

/// A history's last state (time, pole stretch, pole height, volume), as the summary's
/// `final` reports it: the fold state at an instability (for the paper's method, which has
/// no fold state, its last step), else the last accepted step.
fn last_state(h: &History, spec: &HistorySpec) -> Option<(f64, f64, f64, f64)> {
    let fixed_steps = matches!(spec.method, crate::Method::Paper { .. });
    let point = |p: &crate::HistoryPoint| (p.time, p.pole_stretch, p.pole_height, p.volume);
    match (&h.instability, h.final_point()) {
        (Some(_), Some(p)) if fixed_steps => Some(point(p)),
        (Some(i), _) => i
            .state
            .as_ref()
            .map(|st| (i.time, st.pole_stretch, st.pole_height, st.volume)),
        (None, last) => last.map(point),
    }
}
