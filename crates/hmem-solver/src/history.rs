//! Creep histories: what a history scene asks for ([`HistorySpec`]) and what it gives
//! ([`History`]: the scalars of every accepted step, the fields at the requested outputs, the
//! state where equilibrium is lost). The methods that compute them are
//! [`crate::creep`] (hmem's default) and [`crate::paper`] (the paper's procedure).

use hmem_physics::{MagnetTerm, Material, Membrane};

pub use crate::method::Method;
use crate::program::Program;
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

/// The scalars of one accepted time step.
#[derive(Clone, Debug, PartialEq)]
pub struct HistoryPoint {
    pub time: f64,
    pub pressure: f64,
    pub pole_stretch: f64,
    pub pole_height: f64,
    pub volume: f64,
    /// Limit pressure of the current branch (ξ frozen).
    pub limit_pressure: f64,
    pub wrinkled: Vec<[f64; 2]>,
    /// The smallest branch dissipation rate over the output grid (≥ 0 by the second law).
    pub min_dissipation_rate: f64,
}

/// The state where equilibrium is lost.
#[derive(Clone, Debug, PartialEq)]
pub struct Instability {
    pub time: f64,
    /// The equilibrium at the fold of the branch at t_c.
    pub state: Equilibrium,
}

/// Work counters of a history.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HistoryStats {
    pub steps: usize,
    pub rejected: usize,
    pub equilibria: usize,
    pub radial_nodes: usize,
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
        self.points.push(HistoryPoint {
            time,
            pressure: eq.pressure,
            pole_stretch: eq.pole_stretch,
            pole_height: eq.pole_height,
            volume: eq.volume,
            limit_pressure: limit_pressure.unwrap_or(f64::NAN),
            wrinkled: eq.fields.wrinkled(),
            min_dissipation_rate: min_dissipation_rate.unwrap_or(f64::NAN),
        });
        if snapshot {
            self.snapshots.push(eq.clone());
            self.snapshot_times.push(time);
        }
    }

    /// The last accepted step (before t_c, or at `end`); the fold state itself is
    /// [`Instability::state`].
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
