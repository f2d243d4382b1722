//! Errors of the equilibrium and creep solvers.

use thiserror::Error;

use crate::number::Number;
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
        "pressure {} is above the limit pressure {} of the branch: no equilibrium exists \
         under load control (trace the curve with `hmem curve`)",
        Number(*.pressure),
        Number(*.limit_pressure)
    )]
    AboveLimitPressure { pressure: f64, limit_pressure: f64 },
    #[error(
        "no equilibrium with pole stretch {} found: the pressure needed is not bracketed \
         below {}",
        Number(*.pole_stretch),
        Number(*.tried)
    )]
    NoPressure { pole_stretch: f64, tried: f64 },
    #[error(
        "the equilibrium curve has no limit point for pole stretch up to {} (P keeps \
         rising; the field may stiffen the membrane)",
        Number(*.max_pole_stretch)
    )]
    NoLimitPoint { max_pole_stretch: f64 },
    #[error(
        "shooting from the pole failed{} (on the curve at pole stretch {}, pressure {}): the \
         state left the tensile domain",
        radius_note(.at_radius),
        Number(*.pole_stretch),
        Number(*.pressure)
    )]
    Shot {
        pole_stretch: f64,
        pressure: f64,
        /// Where the shot stopped, if it was integrated.
        at_radius: Option<f64>,
    },
    #[error(
        "no tension equilibrium on the curve at pole stretch {} (pressure {}): the rim \
         condition r(1) = k jumps there, where the shots either leave the tensile domain or \
         land at r(1) = {} (the membrane would flip or wrinkle in the meridian, which membrane \
         theory cannot represent)",
        Number(*.pole_stretch),
        Number(*.pressure),
        Number(*.rim_radius)
    )]
    RimUnreachable {
        pressure: f64,
        pole_stretch: f64,
        rim_radius: f64,
    },
    #[error(
        "no stable branch from the flat state under pressure {} at pole stretch {}: {reason} \
         (a magnet term that resists turning far beyond the membrane's tension)",
        Number(*.pressure),
        Number(*.pole_stretch)
    )]
    NoStableBranch {
        pressure: f64,
        pole_stretch: f64,
        reason: &'static str,
    },
    #[error("the creep history stalled at t = {}: {reason}", Number(*.time))]
    HistoryStalled { time: f64, reason: String },
    #[error(
        "the membrane is in compression at the pole for pole stretch {} ({}): no tension \
         equilibrium exists there (it would wrinkle); the magnet term may be compressing the \
         membrane",
        Number(*.pole_stretch),
        stress_note(.stress)
    )]
    CompressedPole { pole_stretch: f64, stress: f64 },
    /// The caller's progress callback stopped a history at time `time` (for a curve: after
    /// `time` points).
    #[error("interrupted at t = {}", Number(*.time))]
    Interrupted { time: f64 },
    #[error("root finding for {what} did not converge in {evaluations} shots")]
    NoConvergence {
        what: &'static str,
        evaluations: usize,
    },
    /// An error of the solve of the state a caller asked for, named by that state (the
    /// scene's pressure or pole stretch, pre-stretch and magnet, or a history's time): the
    /// states inside `inner` are the solver's own, on the way to it.
    #[error("{state}: {inner}")]
    For {
        state: String,
        /// The error itself (not `source`: its message is part of this one's).
        inner: Box<SolverError>,
    },
}

/// The meridional stress at a compressed pole, or why there is none (an energy without a
/// minimum over the fibre shear gives no number).
fn stress_note(stress: &f64) -> String {
    if stress.is_finite() {
        format!("meridional stress {}", Number(*stress))
    } else {
        "no meridional stress: the energy has no minimum over the fibre shear there".into()
    }
}

/// ` at R = …` for a shot that stopped at a radius, nothing for one never integrated.
fn radius_note(r: &Option<f64>) -> String {
    match r {
        Some(r) if r.is_finite() => format!(" at R = {r:.6}"),
        _ => String::new(),
    }
}

impl SolverError {
    /// The class of this error (see [`ErrorKind`]).
    pub fn kind(&self) -> ErrorKind {
        match self {
            Self::InvalidInput { .. } => ErrorKind::InvalidInput,
            Self::AboveLimitPressure { .. }
            | Self::NoPressure { .. }
            | Self::NoLimitPoint { .. }
            | Self::NoStableBranch { .. }
            | Self::Shot { .. } => ErrorKind::NoEquilibrium,
            Self::CompressedPole { .. }
            | Self::HistoryStalled { .. }
            | Self::RimUnreachable { .. } => ErrorKind::NoTensionState,
            Self::NoConvergence { .. } => ErrorKind::NotConverged,
            Self::Interrupted { .. } => ErrorKind::Interrupted,
            Self::For { inner, .. } => inner.kind(),
        }
    }

    /// The error itself, without the states [`SolverError::For`] names it by.
    pub fn root(&self) -> &SolverError {
        match self {
            Self::For { inner, .. } => inner.root(),
            other => other,
        }
    }

    /// This error named by the state `state` it arose for (an invalid input stays as it
    /// is: it names its input already, and hmem-io gives it the input's JSON path; so does
    /// an interruption, which is the caller's own).
    pub fn for_state(self, state: impl FnOnce() -> String) -> Self {
        match self {
            Self::InvalidInput { .. } | Self::Interrupted { .. } => self,
            other => Self::For {
                state: state(),
                inner: Box::new(other),
            },
        }
    }
}
