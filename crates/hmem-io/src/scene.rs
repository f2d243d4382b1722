//! The scene file as written (docs/scene.md): serde structs, no checks beyond types and keys.
//! [`crate::validate`] turns a [`Scene`] into a solver [`hmem_solver::Problem`].

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::IoError;

/// One scene: geometry, load, material, field and numerical settings.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    #[serde(default)]
    pub title: Option<String>,
    /// Pre-stretch k of the ring (ring radius / R0).
    #[serde(default = "default_prestretch")]
    pub prestretch: f64,
    /// Load control: the pressure P = p R0 / (G H).
    #[serde(default)]
    pub pressure: Option<f64>,
    /// Displacement control: the pole stretch λ0.
    #[serde(default)]
    pub pole_stretch: Option<f64>,
    #[serde(default)]
    pub material: Option<MaterialSpec>,
    #[serde(default)]
    pub magnet: Option<MagnetSpec>,
    #[serde(default)]
    pub time: Option<TimeSpec>,
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Points of the output grid in R, pole and rim included.
    #[serde(default = "default_output_points")]
    pub output_points: usize,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Maxwell branches; empty means hyperelastic of modulus 1.
    #[serde(default)]
    pub maxwell: Vec<BranchSpec>,
    /// Total shear modulus G in Pa; only needed for a magnet given in tesla.
    #[serde(default)]
    pub shear_modulus: Option<f64>,
}

#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BranchSpec {
    /// Modulus fraction Gβ/G.
    pub fraction: f64,
    /// Relaxation time τ, in the scene's time unit.
    pub relaxation_time: f64,
}

/// A magnet either by its non-dimensional coupling, or by remanence and applied field in tesla.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MagnetSpec {
    /// `qu2024`, `zhao2019` or `yan2023`; checked in validation so the error can list them.
    pub model: String,
    #[serde(default)]
    pub coupling: Option<f64>,
    /// Remanent flux density Br, T.
    #[serde(default)]
    pub remanence: Option<f64>,
    /// Applied flux density Ba, T.
    #[serde(default)]
    pub applied_field: Option<f64>,
}

/// Times of a creep history (non-dimensional t* = t / tv).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    pub end: f64,
    #[serde(default)]
    pub outputs: Vec<f64>,
}

fn default_prestretch() -> f64 {
    1.0
}

fn default_tolerance() -> f64 {
    1e-8
}

fn default_output_points() -> usize {
    101
}

/// Parses a scene from JSON text. Syntax, type and unknown-key errors carry the JSON path.
pub fn parse_scene(text: &str) -> Result<Scene, IoError> {
    let mut de = serde_json::Deserializer::from_str(text);
    let scene: Scene = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = json_path(e.path());
        IoError::scene(path, e.into_inner().to_string())
    })?;
    // Trailing text after the object is a syntax error too.
    de.end().map_err(|e| IoError::scene("", e.to_string()))?;
    Ok(scene)
}

/// `material.maxwell[0].fraction`, leaving out the segments serde_path_to_error could not
/// name (a key not yet read, shown as `?`); empty for the top level.
fn json_path(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for segment in path.iter() {
        match segment {
            Segment::Seq { index } => out.push_str(&format!("[{index}]")),
            Segment::Map { key } | Segment::Enum { variant: key } => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(key);
            }
            Segment::Unknown => {}
        }
    }
    out
}

/// Reads and parses a scene file; its errors name the file.
pub fn load_scene(file: impl AsRef<Path>) -> Result<Scene, IoError> {
    let file = file.as_ref();
    let text = std::fs::read_to_string(file).map_err(|source| IoError::Read {
        file: file.to_path_buf(),
        source,
    })?;
    parse_scene(&text).map_err(|e| e.in_file(file))
}
