//! Axisymmetric equilibrium of a hard-magnetic elastomer membrane by shooting from the pole
//! (docs/model.md §4), limit points, and creep histories.
//!
//! The public API is what this file re-exports:
//! - a [`Problem`] (t = 0) solved by [`solve`] (equilibrium, limit point, error estimate),
//!   [`equilibrium`], [`limit_point`], [`curve`] and [`sweep`];
//! - a creep history ([`HistorySpec`] → [`History`]) by [`history()`], with the [`Method`]
//!   `Adaptive` (hmem's) or `Paper` (the paper's procedure, also [`equilibrium_paper`]);
//! - a scene's whole job ([`Job`] → [`Outcome`]), what the front ends run, or only the
//!   summary [`Scalar`]s a caller asks for ([`Job::scalars`], computing what they [`Needs`]);
//! - the output columns ([`Fields::columns`], [`History::columns`]), the input rules
//!   ([`rules`]) and the errors ([`SolverError`], classified by [`ErrorKind`]);
//! - the shooting solver itself ([`Shooting`] on a [`Meridian`]) for benchmarks and tests.
//!
//! Internals (private): the meridian ODE and local inversion, the Runge–Kutta pair, root
//! finders, the Chebyshev nodes of the internal variables, the two history methods behind
//! one stepper.

// `!(x > 0.0)` is written on purpose throughout: a NaN must take the failure branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod collocation;
mod creep;
mod dense;
mod error;
pub mod history;
mod internal;
mod inversion;
mod meridian;
mod method;
mod number;
mod paper;
mod problem;
mod program;
mod radial;
mod rk;
mod roots;
pub mod rules;
mod shooting;
mod small_strain;
mod solution;
mod sphere;
mod stepper;
mod study;
mod sweep;

pub use collocation::{
    Collocation, CollocationStats, ContinuationStats, Discretisation, FoldState,
};
pub use error::{ErrorKind, SolverError};
pub use history::{
    History, HistoryPoint, HistorySpec, HistoryStats, Instability, WRINKLED_NAME, ZONE_NAMES,
};
pub use hmem_physics::{Magnet, Wrinkling};
pub use internal::{InternalState, Unrelaxed};
pub use meridian::{Meridian, RimState};
pub use method::Method;
pub use number::{Number, number};
pub use problem::{
    Control, Curve, CurvePoint, ERROR_METHOD, Problem, Report, check_history, curve, curve_until,
    equilibria_continued, equilibrium, equilibrium_collocated, equilibrium_paper, history,
    history_from, history_until, limit_point, limit_point_collocated, solve, solve_with_limit,
};
pub use program::Program;
pub use rk::Stats;
pub use shooting::{Shooting, uniform_grid};
pub use solution::{Equilibrium, FIBRE_TILT_NAME, FIELD_NAMES, Fields, LimitPoint, TENSION_NAMES};
pub use study::{HistoryOutcome, Job, Needs, Outcome, Scalar, scalars_along_pressure};
pub use sweep::{SweepPoint, SweepState, sweep};
