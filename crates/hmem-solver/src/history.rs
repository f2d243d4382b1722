//! Creep histories: what a history scene asks for ([`HistorySpec`]) and what it gives
//! ([`History`]: the scalars of every accepted step, the fields at the requested outputs, the
//! state where equilibrium is lost). The methods that compute them are
//! `creep.rs` (hmem's default) and `paper.rs` (the paper's procedure).

use hmem_physics::{MagnetTerm, Material, Membrane};

use crate::error::SolverError;
pub use crate::method::Method;
use crate::program::Program;
use crate::rules;
use crate::solution::Equilibrium;

/// What a history scene asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct HistorySpec {
    pub end: f64,
    /// Times at which the full fields are kept (each within [0, end]).
    pub outputs: Vec<f64>,
    pub pressure: Program,
    /// Signed coupling as a function of time (`None`: the magnet's own constant value).
    pub coupling: Option<Program>,
    pub method: Method,
}

impl HistorySpec {
    /// Checks the rules of a history ([`crate::rules`]): the end and output times, P ≥ 0,
    /// the paper's fixed steps.
    pub fn check(&self) -> Result<(), SolverError> {
        rules::end_time(self.end)?;
        rules::output_times(&self.outputs, self.end)?;
        rules::history_pressure(&self.pressure)?;
        if let Method::Paper {
            time_step,
            radial_steps,
        } = self.method
        {
            rules::paper_steps(time_step, radial_steps, self.end)?;
        }
        Ok(())
    }
}

/// The scalars of one accepted time step.
#[derive(Clone, Debug, PartialEq)]
pub struct HistoryPoint {
    pub time: f64,
    pub pressure: f64,
    pub pole_stretch: f64,
    pub pole_height: f64,
    pub volume: f64,
    /// Limit pressure of the current branch (ξ frozen); `None` for a method that does not
    /// compute it (the paper's).
    pub limit_pressure: Option<f64>,
    /// Intervals of R that wrinkle across the hoop ([`crate::Fields::wrinkled`]).
    pub wrinkled: Vec<[f64; 2]>,
    /// Intervals of R with no tension ([`crate::Fields::slack`]).
    pub slack: Vec<[f64; 2]>,
    /// The smallest branch dissipation rate over the output grid (≥ 0 by the second law);
    /// `None` for a method that does not compute it (the paper's).
    pub min_dissipation_rate: Option<f64>,
    /// The dashpot stretches at the pole, one per component (ξ1, ξ2 of each branch, as in
    /// [`crate::Fields::xi`]).
    pub pole_xi: Vec<f64>,
}

impl HistoryPoint {
    /// The zone intervals of the step, in the order of [`ZONE_NAMES`].
    pub fn zones(&self) -> [&[[f64; 2]]; 2] {
        [&self.wrinkled, &self.slack]
    }
}

/// Names of the numeric columns of a history, in output order, before the internal
/// variables at the pole (`pole_` + their names in the fields) and the intervals of the
/// wrinkled and slack zones ([`ZONE_NAMES`]). Every writer takes its names from
/// [`History::columns`].
pub const HISTORY_NAMES: [&str; 7] = [
    "time",
    "pressure",
    "pole_stretch",
    "pole_height",
    "volume",
    "limit_pressure",
    "min_dissipation_rate",
];

/// The name of the column of wrinkled intervals.
pub const WRINKLED_NAME: &str = "wrinkled";

/// The names of the columns of zone intervals, in output order: wrinkled, slack.
pub const ZONE_NAMES: [&str; 2] = [WRINKLED_NAME, "slack"];

/// The state where equilibrium is lost.
#[derive(Clone, Debug, PartialEq)]
pub struct Instability {
    pub time: f64,
    /// The equilibrium at the fold of the branch at t_c; for the paper's method, which has
    /// no fold state, the last state it found (one time step before), or `None` when it
    /// found none at t = 0.
    pub state: Option<Equilibrium>,
}

/// Work counters of a history.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HistoryStats {
    pub steps: usize,
    pub rejected: usize,
    pub equilibria: usize,
    /// Of the `equilibria`, those collocated; the others shot (all of them with `solver`
    /// shooting, the stiff method's, and any collocation did not bring to the stable
    /// branch).
    pub collocated: usize,
    pub radial_nodes: usize,
    /// Accepted steps of the stiff method (extrapolated linearly implicit Euler), 0 for a
    /// scene that never tests stiff.
    pub implicit_steps: usize,
    /// Linear models (approximate Jacobians) the stiff method computed.
    pub linear_models: usize,
    /// Accepted steps of the stiff method whose error estimate was judged against the
    /// precision of its equilibria, which was above the tolerance (docs/model.md §5, "Stiff
    /// relaxation"): 0 when the history reached its tolerance throughout.
    pub precision_limited: usize,
    /// Right-hand-side evaluations of the shots of every equilibrium, limit point and fold
    /// search of the history (the `adaptive` method; 0 for `paper`).
    pub rhs_evals: usize,
}

/// A creep history.
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    pub points: Vec<HistoryPoint>,
    /// Full fields at the requested output times reached before any instability.
    pub snapshots: Vec<Equilibrium>,
    pub snapshot_times: Vec<f64>,
    pub instability: Option<Instability>,
    pub stats: HistoryStats,
    /// The names of the internal variables of [`HistoryPoint::pole_xi`].
    pub pole_xi_names: Vec<String>,
}

impl History {
    /// An empty history, to be filled by [`History::record`].
    pub(crate) fn new() -> Self {
        Self {
            points: Vec::new(),
            snapshots: Vec::new(),
            snapshot_times: Vec::new(),
            instability: None,
            stats: HistoryStats::default(),
            pole_xi_names: Vec::new(),
        }
    }

    /// Records an accepted state at `time`: its scalars, the limit pressure of its branch
    /// and the least dissipation rate where the method computes them, and its fields when
    /// `snapshot` (the time is one of the requested outputs).
    pub(crate) fn record(
        &mut self,
        time: f64,
        eq: &Equilibrium,
        limit_pressure: Option<f64>,
        min_dissipation_rate: Option<f64>,
        snapshot: bool,
    ) {
        if self.pole_xi_names.is_empty() {
            self.pole_xi_names.clone_from(&eq.fields.xi_names);
        }
        self.points.push(HistoryPoint {
            time,
            pressure: eq.pressure,
            pole_stretch: eq.pole_stretch,
            pole_height: eq.pole_height,
            volume: eq.volume,
            limit_pressure,
            wrinkled: eq.fields.wrinkled(),
            slack: eq.fields.slack(),
            min_dissipation_rate,
            pole_xi: eq
                .fields
                .xi
                .iter()
                .filter_map(|c| c.first().copied())
                .collect(),
        });
        if snapshot {
            self.snapshots.push(eq.clone());
            self.snapshot_times.push(time);
        }
    }

    /// The numeric columns in output order ([`HISTORY_NAMES`], then the dashpot stretches at
    /// the pole), one value per accepted step; `None` where a method does not compute one.
    pub fn columns(&self) -> Vec<(String, Vec<Option<f64>>)> {
        let p = &self.points;
        let fixed: [Vec<Option<f64>>; 7] = [
            p.iter().map(|q| Some(q.time)).collect(),
            p.iter().map(|q| Some(q.pressure)).collect(),
            p.iter().map(|q| Some(q.pole_stretch)).collect(),
            p.iter().map(|q| Some(q.pole_height)).collect(),
            p.iter().map(|q| Some(q.volume)).collect(),
            p.iter().map(|q| q.limit_pressure).collect(),
            p.iter().map(|q| q.min_dissipation_rate).collect(),
        ];
        let xi = self.pole_xi_names.iter().enumerate().map(|(c, name)| {
            let values = p.iter().map(|q| q.pole_xi.get(c).copied()).collect();
            (format!("pole_{name}"), values)
        });
        HISTORY_NAMES
            .iter()
            .map(|n| n.to_string())
            .zip(fixed)
            .chain(xi)
            .collect()
    }

    /// The last state recorded: the state at `end`, or where equilibrium was lost (the fold
    /// state at t_c for the `adaptive` method, the last accepted step for the paper's).
    pub fn final_point(&self) -> Option<&HistoryPoint> {
        self.points.last()
    }
}

/// The membrane at time `t`: the magnet at the coupling of the scene's program, if any.
pub(crate) fn membrane_at<M: MagnetTerm>(
    material: &Material,
    magnet: M,
    spec: &HistorySpec,
    t: f64,
) -> Membrane<M> {
    let magnet = match &spec.coupling {
        Some(c) => magnet.with_coupling(c.value(t)),
        None => magnet,
    };
    Membrane::new(material.clone(), magnet)
}
