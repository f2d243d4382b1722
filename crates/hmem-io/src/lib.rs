//! Scene files in, result files out, for the hmem solver.
//!
//! - [`scene`]: the JSON scene format (docs/scene.md) as serde structs;
//! - [`validate`]: semantic checks, [`Scene::to_job`] builds a solver `Problem` and, for a
//!   scene with `time`, a `HistorySpec` (a [`Job`]);
//! - [`units`]: the one place physical units (T, Pa) become non-dimensional;
//! - [`result`]: the summary object and the JSON / CSV result writers, which stage their
//!   files in a temporary directory and move them into place only when all were written;
//! - [`vtk`]: the deformed membrane as VTK XML files for ParaView;
//! - [`error`]: [`IoError`], whose scene errors carry the JSON path of the field at fault.
//!
//! The solver knows nothing of JSON; this crate knows nothing of how the solver works.

pub mod error;
mod output;
pub mod result;
pub mod scene;
pub mod units;
pub mod validate;
pub mod vtk;

pub use error::{IoError, SceneError};
pub use hmem_solver::{HistoryOutcome, Job, Outcome};
pub use result::{Summary, json_text, outcome_summary, write_curve, write_history, write_result};
pub use scene::{
    BranchSpec, Loading, MagnetSpec, MaterialSpec, STDIN_NAME, Scene, TimeSpec, load_scene,
    parse_scene, read_scene,
};
