//! Semantic checks of a parsed [`Scene`] and its translation into a solver [`Problem`].
//! Every error names the JSON path of the field at fault (docs/scene.md lists the rules).

use hmem_physics::{MagnetModel, Material, MaxwellBranch, PhysicsError};
use hmem_solver::{Control, Magnet, Problem};

use crate::error::IoError;
use crate::scene::{MagnetSpec, MaterialSpec, Scene, TimeSpec};
use crate::units;

/// Largest output grid accepted: enough for any plot, small enough never to exhaust memory.
pub const MAX_OUTPUT_POINTS: usize = 100_000;

/// Largest tolerance accepted (the solver's own bound).
pub const MAX_TOLERANCE: f64 = 0.1;

impl Scene {
    /// Checks the scene and builds the equilibrium problem it describes.
    pub fn to_problem(&self) -> Result<Problem, IoError> {
        let prestretch = finite("prestretch", self.prestretch)?;
        if prestretch < 1.0 {
            return Err(IoError::scene(
                "prestretch",
                format!("pre-stretch must be at least 1, got {prestretch}"),
            ));
        }
        let control = control(self, prestretch)?;
        let tolerance = finite("tolerance", self.tolerance)?;
        if !(tolerance > 0.0 && tolerance <= MAX_TOLERANCE) {
            return Err(IoError::scene(
                "tolerance",
                format!("tolerance must be in (0, {MAX_TOLERANCE}], got {tolerance}"),
            ));
        }
        if !(2..=MAX_OUTPUT_POINTS).contains(&self.output_points) {
            return Err(IoError::scene(
                "output_points",
                format!(
                    "output points must be between 2 and {MAX_OUTPUT_POINTS}, got {}",
                    self.output_points
                ),
            ));
        }
        let material = material(self.material.as_ref())?;
        let magnet = match &self.magnet {
            Some(spec) => Some(magnet(spec, self.material.as_ref())?),
            None => None,
        };
        if let Some(time) = &self.time {
            check_time(time)?;
            // The creep solver is not wired to scenes yet: remove this once it is.
            return Err(IoError::scene(
                "time",
                "time histories are not supported yet (remove `time` to solve at t = 0)",
            ));
        }
        Ok(Problem {
            prestretch,
            control,
            material,
            magnet,
            tolerance,
            output_points: self.output_points,
        })
    }
}

/// JSON has no NaN or infinity, but a number too large for f64 may still arrive as one.
fn finite(path: &str, value: f64) -> Result<f64, IoError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(IoError::scene(
            path,
            format!("must be a finite number, got {value}"),
        ))
    }
}

fn control(scene: &Scene, prestretch: f64) -> Result<Control, IoError> {
    match (scene.pressure, scene.pole_stretch) {
        (Some(p), None) => Ok(Control::Pressure(finite("pressure", p)?)),
        (None, Some(l0)) => {
            let l0 = finite("pole_stretch", l0)?;
            if l0 <= prestretch {
                return Err(IoError::scene(
                    "pole_stretch",
                    format!("pole stretch must exceed the pre-stretch {prestretch}, got {l0}"),
                ));
            }
            Ok(Control::PoleStretch(l0))
        }
        (Some(_), Some(_)) => Err(IoError::scene(
            "pole_stretch",
            "give either `pressure` (load control) or `pole_stretch` (displacement control), \
             not both",
        )),
        (None, None) => Err(IoError::scene(
            "",
            "missing the load: give `pressure` (load control) or `pole_stretch` \
             (displacement control)",
        )),
    }
}

fn material(spec: Option<&MaterialSpec>) -> Result<Material, IoError> {
    let Some(spec) = spec else {
        return Ok(Material::hyperelastic());
    };
    if let Some(g) = spec.shear_modulus {
        positive("material.shear_modulus", "shear modulus", g)?;
    }
    if spec.maxwell.is_empty() {
        return Ok(Material::hyperelastic());
    }
    let branches = spec
        .maxwell
        .iter()
        .map(|b| MaxwellBranch {
            fraction: b.fraction,
            relaxation_time: b.relaxation_time,
        })
        .collect();
    // The physics crate owns the constraints; here they only get their JSON paths.
    Material::with_branches(branches).map_err(|e| match e {
        PhysicsError::Fraction { index, value } => IoError::scene(
            format!("material.maxwell[{index}].fraction"),
            format!("fraction must be in [0, 1], got {value}"),
        ),
        PhysicsError::FractionSum { sum } => IoError::scene(
            "material.maxwell",
            format!("fractions sum to {sum}, more than 1 (the spring would have negative modulus)"),
        ),
        PhysicsError::RelaxationTime { index, value } => IoError::scene(
            format!("material.maxwell[{index}].relaxation_time"),
            format!("relaxation time must be positive, got {value}"),
        ),
    })
}

fn magnet(spec: &MagnetSpec, material: Option<&MaterialSpec>) -> Result<Magnet, IoError> {
    let model = MagnetModel::from_name(&spec.model).ok_or_else(|| {
        let names: Vec<String> = MagnetModel::ALL
            .iter()
            .map(|m| format!("`{}`", m.name()))
            .collect();
        IoError::scene(
            "magnet.model",
            format!(
                "unknown magnet model `{}`; expected one of {}",
                spec.model,
                names.join(", ")
            ),
        )
    })?;
    let physical = spec.remanence.is_some() || spec.applied_field.is_some();
    let coupling = match (spec.coupling, physical) {
        (Some(_), true) => {
            return Err(IoError::scene(
                "magnet.coupling",
                "give either `coupling` or `remanence` and `applied_field`, not both",
            ));
        }
        (Some(c), false) => finite("magnet.coupling", c)?,
        (None, false) => {
            return Err(IoError::scene(
                "magnet",
                "missing the field strength: give `coupling`, or `remanence` and \
                 `applied_field` (T)",
            ));
        }
        (None, true) => {
            let Some(br) = spec.remanence else {
                return Err(IoError::scene(
                    "magnet",
                    "missing field `remanence` (T), needed with `applied_field`",
                ));
            };
            let Some(ba) = spec.applied_field else {
                return Err(IoError::scene(
                    "magnet",
                    "missing field `applied_field` (T), needed with `remanence`",
                ));
            };
            let br = finite("magnet.remanence", br)?;
            let ba = finite("magnet.applied_field", ba)?;
            let Some(g) = material.and_then(|m| m.shear_modulus) else {
                return Err(IoError::scene(
                    "material.shear_modulus",
                    "a magnet given by `remanence` and `applied_field` (T) needs \
                     `material.shear_modulus` (Pa) to be made non-dimensional",
                ));
            };
            units::coupling(br, ba, g)
        }
    };
    Ok(Magnet { model, coupling })
}

fn positive(path: &str, what: &str, value: f64) -> Result<f64, IoError> {
    let value = finite(path, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(IoError::scene(
            path,
            format!("{what} must be positive, got {value}"),
        ))
    }
}

fn check_time(time: &TimeSpec) -> Result<(), IoError> {
    let end = positive("time.end", "end time", time.end)?;
    for (i, &t) in time.outputs.iter().enumerate() {
        let path = format!("time.outputs[{i}]");
        let t = finite(&path, t)?;
        if !(0.0..=end).contains(&t) {
            return Err(IoError::scene(
                path,
                format!("output time must be in [0, {end}] (the end time), got {t}"),
            ));
        }
    }
    Ok(())
}
