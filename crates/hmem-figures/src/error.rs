//! The one error type of the crate: what kept a figure from being computed or drawn.
//!
//! An unstable history is not an error (its curve ends at the instability time and is marked),
//! and neither is a point of a pressure sweep with no equilibrium (above the limit pressure:
//! the curve ends there; a cell of the volume map stays empty).

use std::path::PathBuf;

use hmem_io::IoError;
use hmem_solver::SolverError;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum FigureError {
    /// `--only` named a figure the catalog does not have.
    #[error("unknown figure `{name}` (the figures are: {known})")]
    UnknownFigure { name: String, known: String },
    /// A scene of the figure is missing, unreadable or invalid (the message names the file
    /// and the JSON path at fault).
    #[error("{figure}: {error}")]
    Scene { figure: String, error: IoError },
    /// A scene that cannot serve its curve: a history needed but the scene has no `time`, a
    /// sweep over the applied field of a scene without a magnet in tesla, and the like.
    #[error("{figure}: {}: {message}", scene.display())]
    Unsuitable {
        figure: String,
        scene: PathBuf,
        message: String,
    },
    /// The solver failed on one curve (not an instability, not "no equilibrium").
    #[error("{figure}: {}: curve `{curve}`: {error}", scene.display())]
    Solver {
        figure: String,
        scene: PathBuf,
        curve: String,
        error: SolverError,
    },
    #[error("cannot write {}: {error}", file.display())]
    Write {
        file: PathBuf,
        error: std::io::Error,
    },
    /// plotters could not draw or encode the figure.
    #[error("cannot draw {}: {message}", file.display())]
    Draw { file: PathBuf, message: String },
    #[error("the embedded font could not be registered with plotters")]
    Font,
}

impl FigureError {
    /// True when the input is at fault (a figure name, a scene), not the machine or the
    /// solver: the CLI exits with status 2 then.
    pub fn is_input_error(&self) -> bool {
        match self {
            Self::UnknownFigure { .. } | Self::Unsuitable { .. } => true,
            Self::Scene { error, .. } => error.is_input_error(),
            _ => false,
        }
    }
}
