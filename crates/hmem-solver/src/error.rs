//! Errors of the equilibrium and creep solvers.

use thiserror::Error;

use crate::rules::Input;

/// Whose fault an error is, and so what a caller does next: fix the input, accept that the
/// scene has no equilibrium there, or report the numerics. Exit statuses, the figures and
/// the history's step control all decide by this, not by listing variants.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// The input breaks a rule (a tolerance out of range, a decreasing program, ...).
    InvalidInput,
    /// The branch has no equilibrium there: above the limit pressure, a pole stretch no
    /// pressure reaches, a curve with no limit point, a shot that leaves the tensile domain
    /// on the way (in a history: the fold is near).
    NoEquilibrium,
    /// Membrane theory has no tension state: a compressed pole, or a history whose
    /// membrane left the tensile domain (it would wrinkle or buckle there).
    NoTensionState,
    /// A root finder or integrator did not converge where a solution should exist.
    NotConverged,
    /// The caller stopped the work (a progress callback asked to, on Ctrl-C say).
    Interrupted,
}

#[derive(Debug, Error, Clone, PartialEq)]
pub enum SolverError {
    /// An input breaks one of the rules of [`crate::rules`].
    #[error("{message}")]
    InvalidInput { input: Input, message: String },
    #[error(
        "pressure {pressure} is above the limit pressure {limit_pressure} of the branch: \
         no equilibrium exists under load control (trace the curve with `hmem curve`)"
    )]
    AboveLimitPressure { pressure: f64, limit_pressure: f64 },
    #[error(
        "no equilibrium with pole stretch {pole_stretch} found: the pressure needed is not \
         bracketed below {tried}"
    )]
    NoPressure { pole_stretch: f64, tried: f64 },
    #[error(
        "the equilibrium curve has no limit point for pole stretch up to {max_pole_stretch} \
         (P keeps rising; the field may stiffen the membrane)"
    )]
    NoLimitPoint { max_pole_stretch: f64 },
    #[error(
        "shooting from the pole failed at R = {at_radius:.6} (pole stretch {pole_stretch}, \
         pressure {pressure}): the state left the tensile domain"
    )]
    Shot {
        pole_stretch: f64,
        pressure: f64,
        at_radius: f64,
    },
    #[error(
        "no tension equilibrium under pressure {pressure}: the rim condition r(1) = k jumps at \
         pole stretch {pole_stretch}, where the shots either leave the tensile domain or land \
         at r(1) = {rim_radius:.6} (the membrane would flip or wrinkle in the meridian, which \
         membrane theory cannot represent)"
    )]
    RimUnreachable {
        pressure: f64,
        pole_stretch: f64,
        rim_radius: f64,
    },
    #[error("the creep history stalled at t = {time}: {reason}")]
    HistoryStalled { time: f64, reason: String },
    #[error(
        "the membrane is in compression at the pole for pole stretch {pole_stretch} (meridional \
         stress {stress:.3e}): no tension equilibrium exists there (it would wrinkle); the \
         magnet term may be compressing the membrane"
    )]
    CompressedPole { pole_stretch: f64, stress: f64 },
    /// The caller's progress callback stopped a history at time `time` (for a curve: after
    /// `time` points).
    #[error("interrupted at t = {time}")]
    Interrupted { time: f64 },
    #[error("root finding for {what} did not converge in {evaluations} shots")]
    NoConvergence {
        what: &'static str,
        evaluations: usize,
    },
}

impl SolverError {
    /// The class of this error (see [`ErrorKind`]).
    pub fn kind(&self) -> ErrorKind {
        match self {
            Self::InvalidInput { .. } => ErrorKind::InvalidInput,
            Self::AboveLimitPressure { .. }
            | Self::NoPressure { .. }
            | Self::NoLimitPoint { .. }
            | Self::Shot { .. } => ErrorKind::NoEquilibrium,
            Self::CompressedPole { .. }
            | Self::HistoryStalled { .. }
            | Self::RimUnreachable { .. } => ErrorKind::NoTensionState,
            Self::NoConvergence { .. } => ErrorKind::NotConverged,
            Self::Interrupted { .. } => ErrorKind::Interrupted,
        }
    }
}
