//! Scene files in, result files out, for the hmem solver.
//!
//! - [`scene`]: the JSON scene format (docs/scene.md) as serde structs;
//! - [`validate`]: semantic checks, [`Scene::to_job`] builds a solver `Problem` and, for a
//!   scene with `time`, a `HistorySpec` (a [`Job`]);
//! - [`job`]: [`Job::run`] solves it (the t = 0 equilibrium, then the creep history);
//! - [`units`]: the one place physical units (T, Pa) become non-dimensional;
//! - [`result`]: the summary object and the JSON / CSV result writers;
//! - [`error`]: [`IoError`], whose scene errors carry the JSON path of the field at fault.
//!
//! The solver knows nothing of JSON; this crate knows nothing of how the solver works.

pub mod error;
pub mod job;
pub mod result;
pub mod scene;
pub mod units;
pub mod validate;

pub use error::{IoError, SceneError};
pub use job::{HistoryOutcome, Job, Outcome};
pub use result::{
    history_summary, outcome_summary, summary, write_curve, write_history, write_result,
};
pub use scene::{
    BranchSpec, Loading, MagnetSpec, MaterialSpec, Scene, TimeSpec, load_scene, parse_scene,
};
