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
    /// Load control: the pressure P = p R0 / (G H), constant or a loading program.
    #[serde(default)]
    pub pressure: Option<Loading>,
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
    /// `flagged` (default: the paper's model, σ2 < 0 reported) or `relaxed` (tension-field
    /// theory); checked in validation so the error can list them.
    #[serde(default)]
    pub wrinkling: Option<String>,
    /// `shooting` (default) or `collocation`: how the equilibria, the limit point and a
    /// history's stages are discretised (docs/scene.md); checked in validation so the error
    /// can list them.
    #[serde(default)]
    pub solver: Option<String>,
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
    /// Non-dimensional coupling, constant or a loading program.
    #[serde(default)]
    pub coupling: Option<Loading>,
    /// Remanent flux density Br, T.
    #[serde(default)]
    pub remanence: Option<f64>,
    /// Applied flux density Ba, T.
    #[serde(default)]
    pub applied_field: Option<f64>,
    /// `free` (default: the through-thickness fibre shears, the membrane limit of the 3D
    /// energy) or `normal` (the fibre stays normal); checked in validation.
    #[serde(default)]
    pub fibre: Option<String>,
}

/// Times of a creep history (non-dimensional t* = t / tv) and how it is computed.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    pub end: f64,
    #[serde(default)]
    pub outputs: Vec<f64>,
    /// `adaptive` or `paper` (alias `qu2024`); checked in validation so the error can list
    /// them.
    #[serde(default = "default_method")]
    pub method: String,
    /// Fixed time step of the `paper` method.
    #[serde(default)]
    pub time_step: Option<f64>,
    /// Number of intervals of the fixed radial grid of the `paper` method.
    #[serde(default)]
    pub radial_steps: Option<usize>,
}

/// A value held constant, or a loading program: points `[t, value]`, linear in between and
/// constant outside (checked in validation, so that errors can name the point).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Loading {
    Constant(f64),
    Program(Vec<[f64; 2]>),
}

/// A number, or an array of `[t, value]` pairs; anything else is a type error naming both.
impl<'de> Deserialize<'de> for Loading {
    fn deserialize<D: serde::Deserializer<'de>>(de: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = Loading;

            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("f64 or a loading program [[t, value], ...]")
            }

            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Loading, E> {
                Ok(Loading::Constant(v))
            }

            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Loading, E> {
                Ok(Loading::Constant(v as f64))
            }

            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Loading, E> {
                Ok(Loading::Constant(v as f64))
            }

            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Loading, A::Error> {
                let mut points = Vec::new();
                while let Some(Point(point)) = seq.next_element::<Point>()? {
                    points.push(point);
                }
                Ok(Loading::Program(points))
            }
        }
        de.deserialize_any(Visitor)
    }
}

/// One `[t, value]` of a loading program; its errors carry the point's index.
struct Point([f64; 2]);

impl<'de> Deserialize<'de> for Point {
    fn deserialize<D: serde::Deserializer<'de>>(de: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = Point;

            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a point [t, value]")
            }

            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Point, A::Error> {
                use serde::de::Error;
                let t = seq
                    .next_element::<f64>()?
                    .ok_or_else(|| A::Error::invalid_length(0, &self))?;
                let v = seq
                    .next_element::<f64>()?
                    .ok_or_else(|| A::Error::invalid_length(1, &self))?;
                let mut len = 2;
                while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                    len += 1;
                }
                if len > 2 {
                    return Err(A::Error::invalid_length(len, &self));
                }
                Ok(Point([t, v]))
            }
        }
        de.deserialize_seq(Visitor)
    }
}

fn default_prestretch() -> f64 {
    1.0
}

fn default_method() -> String {
    "adaptive".into()
}

fn default_tolerance() -> f64 {
    1e-8
}

fn default_output_points() -> usize {
    101
}

/// Parses a scene from JSON text. Syntax, type and unknown-key errors carry the JSON path.
/// A UTF-8 byte order mark at the start is skipped; JSON that is not an object (an array, a
/// number, ...) is refused as such.
pub fn parse_scene(text: &str) -> Result<Scene, IoError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if !text.trim_start().starts_with('{') {
        // JSON of another kind is named; anything else is a syntax error at top level.
        let message = match serde_json::from_str::<serde_json::Value>(text) {
            Ok(value) => format!(
                "a scene is a JSON object (docs/scene.md), got {}",
                json_kind(&value)
            ),
            Err(e) => e.to_string(),
        };
        return Err(IoError::scene("", message));
    }
    if let Ok(value) = serde_json::from_str::<serde_json::Value>(text) {
        objects_are_objects(&value)?;
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let scene: Scene = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = json_path(e.path());
        IoError::scene(path, e.into_inner().to_string())
    })?;
    // Trailing text after the object is a syntax error too.
    de.end().map_err(|e| IoError::scene("", e.to_string()))?;
    Ok(scene)
}

/// serde reads a struct from an array of its fields in order as well (`"time": [5]` as
/// an end time of 5): the scene's objects are refused in any other form, at their path.
fn objects_are_objects(root: &serde_json::Value) -> Result<(), IoError> {
    let mut objects: Vec<(String, &serde_json::Value)> = ["material", "magnet", "time"]
        .iter()
        .filter_map(|key| root.get(key).map(|v| (key.to_string(), v)))
        .collect();
    if let Some(branches) = root.pointer("/material/maxwell").and_then(|v| v.as_array()) {
        objects.extend(
            branches
                .iter()
                .enumerate()
                .map(|(i, v)| (format!("material.maxwell[{i}]"), v)),
        );
    }
    match objects.into_iter().find(|(_, v)| v.is_array()) {
        Some((path, v)) => Err(IoError::scene(
            &path,
            format!("expected an object (docs/scene.md), got {}", json_kind(v)),
        )),
        None => Ok(()),
    }
}

/// What a JSON value is, for messages: `an array`, `a number`, ...
fn json_kind(value: &serde_json::Value) -> &'static str {
    use serde_json::Value;
    match value {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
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

/// The name standard input goes by in messages (`hmem run -`).
pub const STDIN_NAME: &str = "<stdin>";

/// Reads and parses a scene file; its errors name the file.
pub fn load_scene(file: impl AsRef<Path>) -> Result<Scene, IoError> {
    let file = file.as_ref();
    let text = std::fs::read_to_string(file).map_err(|error| IoError::Read {
        file: file.to_path_buf(),
        error,
    })?;
    parse_scene(&text).map_err(|e| e.in_file(file))
}

/// Reads and parses a scene from `reader` (standard input, say); its errors name it `name`
/// (e.g. [`STDIN_NAME`]).
pub fn read_scene(mut reader: impl std::io::Read, name: &Path) -> Result<Scene, IoError> {
    let mut text = String::new();
    reader
        .read_to_string(&mut text)
        .map_err(|error| IoError::Read {
            file: name.to_path_buf(),
            error,
        })?;
    parse_scene(&text).map_err(|e| e.in_file(name))
}
