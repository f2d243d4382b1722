//! Axisymmetric equilibrium of a hard-magnetic elastomer membrane by shooting from the pole
//! (docs/model.md §4), limit points, and creep histories.

// `!(x > 0.0)` is written on purpose throughout: a NaN must take the failure branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod creep;
pub mod error;
pub mod history;
pub mod internal;
pub mod inversion;
pub mod meridian;
pub mod method;
pub mod paper;
pub mod problem;
pub mod program;
pub mod radial;
pub mod rk;
pub mod roots;
pub mod rules;
pub mod shooting;
pub mod solution;
pub mod sphere;
pub(crate) mod stepper;
pub mod study;
pub mod sweep;

pub use error::{ErrorKind, SolverError};
pub use history::{History, HistoryPoint, HistorySpec, Instability};
pub use hmem_physics::Magnet;
pub use internal::{InternalState, Unrelaxed};
pub use meridian::{Meridian, RimState};
pub use method::Method;
pub use problem::{
    Control, Curve, CurvePoint, Problem, Report, curve, equilibrium, equilibrium_paper, history,
    limit_point, solve,
};
pub use program::Program;
pub use shooting::{Shooting, uniform_grid};
pub use solution::{Equilibrium, Fields, LimitPoint};
pub use study::{HistoryOutcome, Job, Outcome};
pub use sweep::{SweepPoint, SweepState, sweep};
