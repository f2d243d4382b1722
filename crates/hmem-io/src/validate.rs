//! Semantic checks of a parsed [`Scene`] and its translation into a solver [`Problem`] and,
//! for a scene with `time`, a [`HistorySpec`] (together a [`Job`]).
//! Every error names the JSON path of the field at fault (docs/scene.md lists the rules).

use hmem_physics::{Fibre, MagnetModel, Material, MaxwellBranch, PhysicsError, Wrinkling};
use hmem_solver::rules::{self, Input};
use hmem_solver::{
    Control, Discretisation, HistorySpec, Job, Magnet, Method, Problem, Program, SolverError,
};

use crate::error::IoError;
use crate::scene::{Loading, MagnetSpec, MaterialSpec, Scene, TimeSpec};
use crate::units;

pub use hmem_solver::rules::{MAX_OUTPUT_POINTS, MAX_RADIAL_STEPS, MAX_TIME_STEPS, MAX_TOLERANCE};

/// A solver rule's error at the JSON path of `input` in a scene (`program`: the path of the
/// loading program a program error concerns, and whether it is a program or a constant).
fn at_path(e: SolverError, program: Option<(&str, bool)>) -> IoError {
    let SolverError::InvalidInput { input, message } = e else {
        return IoError::scene("", e.to_string());
    };
    let path = match input {
        Input::Prestretch => "prestretch".to_string(),
        Input::PoleStretch => "pole_stretch".into(),
        Input::Pressure => "pressure".into(),
        Input::Tolerance => "tolerance".into(),
        Input::OutputPoints => "output_points".into(),
        Input::End => "time.end".into(),
        Input::OutputTime(i) => format!("time.outputs[{i}]"),
        Input::OutputTimes => "time.outputs".into(),
        Input::TimeStep => "time.time_step".into(),
        Input::RadialSteps => "time.radial_steps".into(),
        Input::Coupling => "magnet.coupling".into(),
        Input::Wrinkling => "wrinkling".into(),
        Input::CurvePoints | Input::Overshoot => String::new(),
        Input::Program => program.map_or(String::new(), |(p, _)| p.to_string()),
        Input::ProgramPoint { index, part } => match program {
            // A constant is a program of one point: the error is the constant's.
            Some((p, false)) => p.to_string(),
            Some((p, true)) => match part {
                Some(part) => format!("{p}[{index}][{part}]"),
                None => format!("{p}[{index}]"),
            },
            None => String::new(),
        },
    };
    IoError::scene(path, message)
}

impl Scene {
    /// Checks the scene and builds the equilibrium problem at t = 0 it describes (for a
    /// scene with `time`, the state the history starts from: programs at their t = 0 value).
    pub fn to_problem(&self) -> Result<Problem, IoError> {
        self.to_job().map(|job| job.problem)
    }

    /// Checks the scene and builds what it asks for: the problem at t = 0 and, for a scene
    /// with `time`, the creep history.
    pub fn to_job(&self) -> Result<Job, IoError> {
        let prestretch = finite("prestretch", self.prestretch)?;
        rules::prestretch(prestretch).map_err(|e| at_path(e, None))?;
        let has_time = self.time.is_some();
        let pressure = match &self.pressure {
            Some(load) => Some(loading("pressure", load, has_time)?),
            None => None,
        };
        let control = control(self, pressure.as_ref().map(|p| p.value(0.0)), prestretch)?;
        let tolerance = finite("tolerance", self.tolerance)?;
        rules::tolerance(tolerance).map_err(|e| at_path(e, None))?;
        rules::output_points(self.output_points).map_err(|e| at_path(e, None))?;
        let material = material(self.material.as_ref())?;
        let wrinkling = wrinkling(self.wrinkling.as_deref())?;
        let solver = solver(self.solver.as_deref())?;
        let (magnet, coupling) = match &self.magnet {
            Some(spec) => {
                let (magnet, coupling) = magnet(spec, self.material.as_ref(), has_time)?;
                (Some(magnet), coupling)
            }
            None => (None, None),
        };
        let history = match &self.time {
            Some(time) => {
                rules::history_tolerance(tolerance).map_err(|e| at_path(e, None))?;
                let (end, outputs, method) = check_time(time)?;
                if matches!(method, Method::Paper { .. }) {
                    rules::paper_wrinkling(wrinkling).map_err(|e| at_path(e, None))?;
                }
                if self.pole_stretch.is_some() {
                    return Err(IoError::scene(
                        "pole_stretch",
                        "a time history is load-controlled: give `pressure`, not `pole_stretch`",
                    ));
                }
                let pressure = pressure.ok_or_else(|| {
                    IoError::scene("", "a time history needs `pressure` (load control)")
                })?;
                let is_program = matches!(&self.pressure, Some(Loading::Program(_)));
                let spec = HistorySpec {
                    end,
                    outputs,
                    pressure,
                    coupling,
                    method,
                };
                spec.check()
                    .map_err(|e| at_path(e, Some(("pressure", is_program))))?;
                Some(spec)
            }
            None => None,
        };
        if let (Some(m), Some(spec)) = (&magnet, &self.magnet) {
            let values: Vec<f64> = match &history {
                Some(h) => h
                    .coupling
                    .as_ref()
                    .map_or(vec![m.coupling], |c| c.values().collect()),
                None => vec![m.coupling],
            };
            convex(m.model, &values, spec, &material, history.is_some())?;
        }
        let job = Job {
            problem: Problem {
                prestretch,
                control,
                material,
                magnet,
                tolerance,
                output_points: self.output_points,
                wrinkling,
                solver,
            },
            history,
        };
        if let Some(spec) = &job.history {
            let is_program = matches!(&self.pressure, Some(Loading::Program(_)));
            hmem_solver::check_history(&job.problem, spec)
                .map_err(|e| at_path(e, Some(("pressure", is_program))))?;
        }
        Ok(job)
    }
}

/// A constant or a program as a solver [`Program`]; a program needs `time`.
fn loading(path: &str, load: &Loading, has_time: bool) -> Result<Program, IoError> {
    let points = match load {
        Loading::Constant(v) => return Ok(Program::constant(finite(path, *v)?)),
        Loading::Program(points) => points,
    };
    if !has_time {
        return Err(IoError::scene(
            path,
            "a loading program `[[t, value], ...]` needs `time` (a creep history); give a \
             number to solve at t = 0",
        ));
    }
    Program::new(points.iter().map(|&[t, v]| (t, v)).collect())
        .map_err(|e| at_path(e, Some((path, true))))
}

/// A number quoted in a message ([`hmem_solver::Number`]: `1e308`, not 309 digits).
pub(crate) fn number(x: f64) -> String {
    hmem_solver::number(x)
}

/// JSON has no NaN or infinity, but a number too large for f64 may still arrive as one.
fn finite(path: &str, value: f64) -> Result<f64, IoError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(IoError::scene(
            path,
            format!("must be a finite number, got {}", number(value)),
        ))
    }
}

/// The control at t = 0; `pressure` is the scene's pressure at t = 0, already checked.
fn control(scene: &Scene, pressure: Option<f64>, prestretch: f64) -> Result<Control, IoError> {
    match (pressure, scene.pole_stretch) {
        (Some(p), None) => Ok(Control::Pressure(p)),
        (None, Some(l0)) => {
            let l0 = finite("pole_stretch", l0)?;
            rules::pole_stretch(l0, prestretch).map_err(|e| at_path(e, None))?;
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
            format!("fraction must be in [0, 1], got {}", number(value)),
        ),
        PhysicsError::FractionSum { sum } => IoError::scene(
            "material.maxwell",
            format!(
                "fractions sum to {}, more than 1 (the spring would have negative modulus)",
                number(sum)
            ),
        ),
        PhysicsError::RelaxationTime { index, value } => IoError::scene(
            format!("material.maxwell[{index}].relaxation_time"),
            format!("relaxation time must be positive, got {}", number(value)),
        ),
    })
}

/// The magnet at t = 0 and, for a coupling given as a number or program, its program.
fn magnet(
    spec: &MagnetSpec,
    material: Option<&MaterialSpec>,
    has_time: bool,
) -> Result<(Magnet, Option<Program>), IoError> {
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
    let coupling = match (&spec.coupling, physical) {
        (Some(_), true) => {
            return Err(IoError::scene(
                "magnet.coupling",
                "give either `coupling` or `remanence` and `applied_field`, not both",
            ));
        }
        (Some(c), false) => {
            let program = loading("magnet.coupling", c, has_time)?;
            let magnet = Magnet {
                model,
                coupling: program.value(0.0),
                fibre: fibre(spec)?,
            };
            // A constant coupling is the magnet's own; only a program varies in time.
            let varying = matches!(c, Loading::Program(_)).then_some(program);
            return Ok((magnet, varying));
        }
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
    Ok((
        Magnet {
            model,
            coupling,
            fibre: fibre(spec)?,
        },
        None,
    ))
}

/// The treatment of compression of `wrinkling` (default `flagged`, the paper's model).
fn wrinkling(name: Option<&str>) -> Result<Wrinkling, IoError> {
    let Some(name) = name else {
        return Ok(Wrinkling::default());
    };
    Wrinkling::from_name(name).ok_or_else(|| {
        let names: Vec<String> = Wrinkling::NAMES.iter().map(|n| format!("`{n}`")).collect();
        IoError::scene(
            "wrinkling",
            format!(
                "unknown wrinkling `{name}`; expected one of {}",
                names.join(", ")
            ),
        )
    })
}

/// The discretisation of a scene without the `solver` key: the library's default, the faster
/// one (docs/scene.md, `solver`), at t = 0 and in a history alike.
pub(crate) fn default_solver() -> Discretisation {
    Discretisation::default()
}

/// The discretisation of `solver` (by default [`default_solver`]).
fn solver(name: Option<&str>) -> Result<Discretisation, IoError> {
    let Some(name) = name else {
        return Ok(default_solver());
    };
    Discretisation::from_name(name).ok_or_else(|| {
        let names: Vec<String> = Discretisation::NAMES
            .iter()
            .map(|n| format!("`{n}`"))
            .collect();
        IoError::scene(
            "solver",
            format!(
                "unknown solver `{name}`; expected one of {}",
                names.join(", ")
            ),
        )
    })
}

/// The fibre of `magnet.fibre` (default `free`; `qu2024` accepts either, without effect).
fn fibre(spec: &MagnetSpec) -> Result<Fibre, IoError> {
    let Some(name) = &spec.fibre else {
        return Ok(Fibre::default());
    };
    Fibre::from_name(name).ok_or_else(|| {
        let names: Vec<String> = Fibre::ALL
            .iter()
            .map(|f| format!("`{}`", f.name()))
            .collect();
        IoError::scene(
            "magnet.fibre",
            format!(
                "unknown fibre `{name}`; expected one of {}",
                names.join(", ")
            ),
        )
    })
}

/// The qu2024 term (κ/2) λ3² with κ < 0 takes thickness stiffness from the membrane: at
/// modulus g the energy stays convex in λ1 (W_λ1λ1 = g + 3(g + κ) λ1⁻⁴ λ2⁻² > 0, which the
/// local inversion needs) as long as κ ≥ −g. g is 1 at t = 0 and falls to the spring's
/// fraction as the branches relax, so a history needs κ ≥ −Gα/G at all times.
fn convex(
    model: MagnetModel,
    couplings: &[f64],
    spec: &MagnetSpec,
    material: &Material,
    history: bool,
) -> Result<(), IoError> {
    if model != MagnetModel::Qu2024 {
        return Ok(());
    }
    let (floor, why) = if history {
        (
            -material.spring_modulus(),
            "the relaxing membrane's modulus falls to the spring's, Ga/G",
        )
    } else {
        (-1.0, "the membrane's modulus is 1")
    };
    let Some(i) = couplings.iter().position(|&k| k < floor) else {
        return Ok(());
    };
    let path = match (&spec.coupling, spec.coupling.is_some()) {
        (Some(Loading::Program(_)), _) => format!("magnet.coupling[{i}][1]"),
        (_, true) => "magnet.coupling".to_string(),
        (_, false) => "magnet.applied_field".to_string(),
    };
    Err(IoError::scene(
        path,
        format!(
            "qu2024 coupling κ = {} must be at least {} ({why}): below it the energy \
             (κ/2)λ3² removes the thickness stiffness and is not convex in λ1, and the \
             membrane has no well-defined equilibrium",
            number(couplings[i]),
            number(floor)
        ),
    ))
}

fn positive(path: &str, what: &str, value: f64) -> Result<f64, IoError> {
    let value = finite(path, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(IoError::scene(
            path,
            format!("{what} must be positive, got {}", number(value)),
        ))
    }
}

/// End time, output times and method of a history.
fn check_time(time: &TimeSpec) -> Result<(f64, Vec<f64>, Method), IoError> {
    let end = finite("time.end", time.end)?;
    rules::end_time(end).map_err(|e| at_path(e, None))?;
    for (i, &t) in time.outputs.iter().enumerate() {
        finite(&format!("time.outputs[{i}]"), t)?;
    }
    rules::output_times(&time.outputs, end).map_err(|e| at_path(e, None))?;
    let method = match time.method.as_str() {
        "adaptive" => {
            for (key, given) in [
                ("time_step", time.time_step.is_some()),
                ("radial_steps", time.radial_steps.is_some()),
            ] {
                if given {
                    return Err(IoError::scene(
                        format!("time.{key}"),
                        format!(
                            "`{key}` is a setting of the `paper` method; the `adaptive` \
                             method chooses its steps from `tolerance`"
                        ),
                    ));
                }
            }
            Method::Adaptive
        }
        name if Method::is_paper_name(name) => {
            let Some(dt) = time.time_step else {
                return Err(IoError::scene(
                    "time",
                    "missing field `time_step`, needed by the `paper` method",
                ));
            };
            let time_step = finite("time.time_step", dt)?;
            let Some(radial_steps) = time.radial_steps else {
                return Err(IoError::scene(
                    "time",
                    "missing field `radial_steps`, needed by the `paper` method",
                ));
            };
            rules::paper_steps(time_step, radial_steps, end).map_err(|e| at_path(e, None))?;
            Method::Paper {
                time_step,
                radial_steps,
            }
        }
        other => {
            let names: Vec<String> = Method::NAMES.iter().map(|m| format!("`{m}`")).collect();
            return Err(IoError::scene(
                "time.method",
                format!(
                    "unknown method `{other}`; expected one of {}",
                    names.join(", ")
                ),
            ));
        }
    };
    Ok((end, time.outputs.clone(), method))
}
