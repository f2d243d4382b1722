//! hmem against the independent FEniCSx models.
//!
//! A fixture `fixtures/fenicsx/<scene>.json` holds, per quantity, FEniCSx's value at its fine
//! level and its change from the coarse level. [`compare`] runs hmem on the same scene file
//! (`fixtures/scenes/validation/<scene>.json`), reads the same quantity off its result and
//! checks the relative difference against the tolerance of the quantity ([`tolerance`]), or,
//! for the creep of a scene with relaxed wrinkling after t = 0, reports it with the change of
//! both codes under refinement instead ([`check`]). [`thin_solid`] reads the thin-solid
//! study, whose check is the scaling with thickness.

use std::path::{Path, PathBuf};

use hmem_io::{Outcome, load_scene};
use hmem_solver::{Control, Equilibrium, Problem, Wrinkling};
use rayon::prelude::*;
use serde_json::Value;

#[derive(Debug, thiserror::Error)]
pub enum ValidationError {
    #[error("{file}: {message}")]
    Fixture { file: PathBuf, message: String },
    #[error(transparent)]
    Scene(#[from] hmem_io::IoError),
    #[error("{scene}: hmem failed: {source}")]
    Solver {
        scene: String,
        source: hmem_solver::SolverError,
    },
}

/// One compared quantity.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub scene: String,
    pub quantity: String,
    pub hmem: f64,
    pub fenicsx: f64,
    /// FEniCSx's change under its last refinement (how converged its number is).
    pub fenicsx_change: f64,
    pub relative_difference: f64,
    pub check: Check,
}

impl Row {
    /// A reported row always passes: its numbers are shown, not judged.
    pub fn passed(&self) -> bool {
        match self.check {
            Check::Tolerance(tol) => self.relative_difference <= tol,
            Check::Reported { .. } => true,
        }
    }
}

/// How a row is judged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Check {
    /// The relative difference must not exceed this ([`tolerance`]).
    Tolerance(f64),
    /// No fixed tolerance: the row shows how both codes converge. `hmem_change` is hmem at the
    /// scene's tolerance minus hmem at a 10× looser one (NaN if hmem does not report the
    /// quantity there); FEniCSx's change under refinement is in [`Row::fenicsx_change`].
    Reported { hmem_change: f64 },
}

/// Tolerance of the relative difference, by quantity: 1e-7 for pole heights, 1e-5 for zone
/// boundaries (`wrinkle_start`), 1e-6 for limit pressures, instability times and every other
/// derived quantity.
///
/// A zone boundary is not a state variable of either code: hmem interpolates it from its
/// output grid (the root of the unrelaxed hoop stress, extrapolated from the taut side by a
/// quadratic: third order in the grid spacing), so its accuracy is that of the scene's
/// `output_points` (801 in the validation scenes, spacing 1.25e-3, an interpolation error of
/// order 1e-9 times the indicator's third derivative over its slope) as well as of the
/// solve; 1e-5 is the accuracy the zone boundary is asked for (measured at t = 0: 2e-8 to
/// 1e-7).
pub fn tolerance(quantity: &str) -> f64 {
    if quantity.starts_with("pole_height") {
        1e-7
    } else if quantity.starts_with("wrinkle_start") {
        1e-5
    } else {
        1e-6
    }
}

/// Whether `quantity` of `problem` has a fixed tolerance: every quantity does, except those of
/// a creep history with relaxed wrinkling after t = 0 (`NAME@t=T`, T > 0). There the dashpot
/// variables have a kink at the moving zone boundary (the relaxed energy is only C¹ and the
/// dashpots of a wrinkled point follow the material, not the geometric, hoop stretch), and
/// hmem represents them by a polynomial in R² on Chebyshev nodes whose number is chosen from
/// the creep rate at t = 0 (docs/model.md §5; 97 and 25 in the two validation scenes), which
/// converges slowly at a kink and not with the tolerance; the zone boundary is
/// moreover ill-conditioned where the hoop stress nearly vanishes next to it. Such rows are
/// [`Check::Reported`] with both codes' convergence (validation/fenicsx/README.md).
pub fn check(problem: &Problem, quantity: &str) -> Check {
    let after_start = quantity
        .split_once("@t=")
        .is_some_and(|(_, t)| t.parse::<f64>().is_ok_and(|t| t > 0.0));
    if problem.wrinkling == Wrinkling::Relaxed && after_start {
        Check::Reported {
            hmem_change: f64::NAN,
        }
    } else {
        Check::Tolerance(tolerance(quantity))
    }
}

/// Compares every fixture in `fixtures` (except the thin-solid study) with hmem on the scene
/// of the same name in `scenes`, optionally only `only`. Scenes run on `threads` threads.
pub fn compare(
    scenes: &Path,
    fixtures: &Path,
    only: &[String],
    threads: usize,
) -> Result<Vec<Row>, ValidationError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(fixtures)
        .map_err(|e| ValidationError::Fixture {
            file: fixtures.to_path_buf(),
            message: e.to_string(),
        })?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .filter(|p| p.file_stem().is_some_and(|s| s != "thin_solid"))
        .filter(|p| {
            only.is_empty()
                || p.file_stem()
                    .is_some_and(|s| only.iter().any(|o| o.as_str() == s))
        })
        .collect();
    files.sort();
    // The scenes in parallel on a pool of `threads` threads (rayon's global pool if that
    // pool cannot be built: the same rows, only the parallelism differs). The indexed collect
    // keeps the file order, so the first error reported is the first in that order.
    let run = || -> Vec<Result<Vec<Row>, ValidationError>> {
        files
            .par_iter()
            .map(|file| compare_one(scenes, file))
            .collect()
    };
    let results = match rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
    {
        Ok(pool) => pool.install(run),
        Err(_) => run(),
    };
    let mut rows = Vec::new();
    for r in results {
        rows.extend(r?);
    }
    Ok(rows)
}

fn fixture_error(file: &Path, message: impl Into<String>) -> ValidationError {
    ValidationError::Fixture {
        file: file.to_path_buf(),
        message: message.into(),
    }
}

fn compare_one(scenes: &Path, file: &Path) -> Result<Vec<Row>, ValidationError> {
    let text = std::fs::read_to_string(file).map_err(|e| fixture_error(file, e.to_string()))?;
    let fixture: Value =
        serde_json::from_str(&text).map_err(|e| fixture_error(file, e.to_string()))?;
    let scene_name = fixture["scene"]
        .as_str()
        .ok_or_else(|| fixture_error(file, "no `scene`"))?
        .to_string();
    let quantities = fixture["quantities"]
        .as_object()
        .ok_or_else(|| fixture_error(file, "no `quantities`"))?;
    let scene_file = scenes.join(format!("{scene_name}.json"));
    let job = load_scene(&scene_file)?.to_job()?;
    let solver = |source| ValidationError::Solver {
        scene: scene_name.clone(),
        source,
    };
    let outcome = job.run(&mut |_| {}).map_err(solver)?;
    // hmem at a 10x looser tolerance, for the reported rows only
    let reported = quantities
        .keys()
        .any(|name| matches!(check(&job.problem, name), Check::Reported { .. }));
    let looser = if reported {
        let mut scene = load_scene(&scene_file)?;
        scene.tolerance *= 10.0;
        let job = scene.to_job()?;
        let outcome = job.run(&mut |_| {}).map_err(solver)?;
        Some((job, outcome))
    } else {
        None
    };
    let mut rows = Vec::new();
    for (name, q) in quantities {
        let fenicsx = q["value"]
            .as_f64()
            .ok_or_else(|| fixture_error(file, format!("{name}: no value")))?;
        let change = q["refinement_change"].as_f64().unwrap_or(f64::NAN);
        let hmem = quantity(&job.problem, &outcome, name).map_err(solver)?;
        let hmem = hmem.ok_or_else(|| {
            fixture_error(file, format!("{name}: hmem does not report this quantity"))
        })?;
        let check = match (check(&job.problem, name), &looser) {
            (Check::Reported { .. }, Some((job, outcome))) => {
                let loose = quantity(&job.problem, outcome, name).map_err(solver)?;
                Check::Reported {
                    hmem_change: loose.map_or(f64::NAN, |l| hmem - l),
                }
            }
            (c, _) => c,
        };
        rows.push(Row {
            scene: scene_name.clone(),
            quantity: name.clone(),
            hmem,
            fenicsx,
            fenicsx_change: change,
            relative_difference: (hmem - fenicsx).abs() / fenicsx.abs().max(1e-300),
            check,
        });
    }
    Ok(rows)
}

/// R at the inner end of the first interval that wrinkles across the hoop.
fn wrinkle_start(zones: &[[f64; 2]]) -> Option<f64> {
    zones.first().map(|z| z[0])
}

/// −φ at the rim in degrees (90: vertical, above 90: overhanging) and r'(1).
fn rim(eq: &Equilibrium) -> Option<(f64, f64)> {
    let f = &eq.fields;
    let (phi, l1) = (*f.phi.last()?, *f.lambda1.last()?);
    Some((-phi.to_degrees(), l1 * phi.cos()))
}

/// Reads quantity `name` off hmem's outcome (names as in the fixtures).
fn quantity(
    problem: &Problem,
    outcome: &Outcome,
    name: &str,
) -> Result<Option<f64>, hmem_solver::SolverError> {
    Ok(match outcome {
        Outcome::Equilibrium(r) => {
            let e = &r.equilibrium;
            match name {
                "pole_height" => Some(e.pole_height),
                "pole_stretch" => Some(e.pole_stretch),
                "volume" => Some(e.volume),
                "limit_pressure" => Some(r.limit.pressure),
                "limit_pole_height" => Some(r.limit.pole_height),
                "limit_pole_stretch" => Some(r.limit.pole_stretch),
                "rim_angle_deg" => rim(e).map(|r| r.0),
                "wrinkle_start" => wrinkle_start(&e.fields.wrinkled()),
                "rim_dr_dR" => rim(e).map(|r| r.1),
                "limit_rim_angle_deg" => {
                    // The state at the limit point, by displacement control.
                    let at_limit = Problem {
                        control: Control::PoleStretch(r.limit.pole_stretch),
                        ..problem.clone()
                    };
                    rim(&hmem_solver::solve(&at_limit)?.equilibrium).map(|r| r.0)
                }
                _ => None,
            }
        }
        Outcome::History(h) => {
            let hist = &h.history;
            if let Some((base, t)) = name.split_once("@t=") {
                let t: f64 = t.parse().unwrap_or(f64::NAN);
                if t == 0.0 {
                    hist.points.first().and_then(|p| match base {
                        "pole_height" => Some(p.pole_height),
                        "pole_stretch" => Some(p.pole_stretch),
                        "volume" => Some(p.volume),
                        "wrinkle_start" => wrinkle_start(&p.wrinkled),
                        _ => None,
                    })
                } else {
                    hist.snapshot_times
                        .iter()
                        .position(|&s| (s - t).abs() <= 1e-9 * t.max(1.0))
                        .and_then(|i| {
                            let e = &hist.snapshots[i];
                            match base {
                                "pole_height" => Some(e.pole_height),
                                "pole_stretch" => Some(e.pole_stretch),
                                "volume" => Some(e.volume),
                                "wrinkle_start" => wrinkle_start(&e.fields.wrinkled()),
                                _ => None,
                            }
                        })
                }
            } else {
                let i = hist.instability.as_ref();
                match name {
                    "instability_time" => i.map(|i| i.time),
                    "instability_pole_height" => {
                        i.and_then(|i| i.state.as_ref()).map(|s| s.pole_height)
                    }
                    "instability_pole_stretch" => {
                        i.and_then(|i| i.state.as_ref()).map(|s| s.pole_stretch)
                    }
                    _ => None,
                }
            }
        }
    })
}

/// The comparison as a fixed-width table (values to 12 significant digits, differences to 2).
/// A reported row has `rep.` in the last column and hmem's change under a 10× looser
/// tolerance in place of the tolerance.
pub fn table(rows: &[Row]) -> String {
    let mut out = format!(
        "{:<28} {:<26} {:>19} {:>19} {:>9} {:>9} {:>10} {:>5}\n",
        "scene", "quantity", "hmem", "FEniCSx", "rel.diff", "tol|hmemΔ", "FEniCSx Δ", "ok"
    );
    for r in rows {
        let (tol, verdict) = match r.check {
            Check::Tolerance(tol) => (
                format!("{tol:.0e}"),
                if r.passed() { "pass" } else { "FAIL" },
            ),
            Check::Reported { hmem_change } => (format!("{hmem_change:.1e}"), "rep."),
        };
        out.push_str(&format!(
            "{:<28} {:<26} {:>19.12e} {:>19.12e} {:>9.1e} {:>9} {:>10.1e} {:>5}\n",
            r.scene,
            r.quantity,
            r.hmem,
            r.fenicsx,
            r.relative_difference,
            tol,
            r.fenicsx_change,
            verdict
        ));
    }
    out
}

/// One thin-solid case: the solid–membrane difference at each thickness and the ratios of
/// successive differences (2 when the difference is proportional to H).
#[derive(Clone, Debug, PartialEq)]
pub struct ThinSolidCase {
    pub case: String,
    /// `t=0`, or `t=T` for the creep comparison at time T.
    pub time: String,
    /// The fibre of the membrane compared with the solid (`free`, `normal`; `free` for a
    /// model that does not see the fibre).
    pub fibre: String,
    pub thickness: Vec<f64>,
    /// Solid minus membrane pole height at each thickness (`None`: the solid failed there).
    pub difference: Vec<Option<f64>>,
    pub ratios: Vec<Option<f64>>,
    /// Whether the membrane is expected to be the thin limit of the solid: every membrane
    /// with the free fibre; the normal-fibre forms of zhao2019 and yan2023 miss the O(m²)
    /// fibre shear (docs/model.md §3) and are the non-converging reference.
    pub expected_linear: bool,
}

impl ThinSolidCase {
    /// The scaling check: every successive ratio that both solids give within 15 % of 2 (a
    /// failed solid leaves its ratio out; at least one ratio is needed).
    pub fn scales_linearly(&self) -> bool {
        let known: Vec<f64> = self.ratios.iter().flatten().copied().collect();
        !known.is_empty() && known.iter().all(|r| (1.7..=2.3).contains(r))
    }
}

fn numbers(v: &Value) -> Vec<Option<f64>> {
    v.as_array()
        .map(|a| a.iter().map(Value::as_f64).collect())
        .unwrap_or_default()
}

fn ratios(d: &[Option<f64>]) -> Vec<Option<f64>> {
    d.windows(2).map(|w| Some(w[0]? / w[1]?)).collect()
}

/// Reads `thin_solid.json`: for every case the t = 0 comparison and, where the fixture has
/// them, the normal-fibre reference and the creep comparison.
pub fn thin_solid(file: &Path) -> Result<Vec<ThinSolidCase>, ValidationError> {
    let text = std::fs::read_to_string(file).map_err(|e| fixture_error(file, e.to_string()))?;
    let v: Value = serde_json::from_str(&text).map_err(|e| fixture_error(file, e.to_string()))?;
    let cases = v["cases"]
        .as_object()
        .ok_or_else(|| fixture_error(file, "no `cases`"))?;
    let mut out = Vec::new();
    for (name, c) in cases {
        let solid = c["solid"].as_array().cloned().unwrap_or_default();
        let thickness: Vec<f64> = solid
            .iter()
            .filter_map(|s| s["thickness"].as_f64())
            .collect();
        let field =
            |key: &str| -> Vec<Option<f64>> { solid.iter().map(|s| s[key].as_f64()).collect() };
        let rotating = matches!(c["magnet"].as_str(), Some("zhao2019" | "yan2023"));
        let mut push = |time: String, fibre: &str, difference: Vec<Option<f64>>| {
            out.push(ThinSolidCase {
                case: name.clone(),
                time,
                fibre: fibre.to_string(),
                thickness: thickness.clone(),
                ratios: ratios(&difference),
                difference,
                expected_linear: fibre == "free",
            });
        };
        push("t=0".into(), "free", field("difference"));
        if rotating {
            push("t=0".into(), "normal", field("difference_to_normal"));
        }
        let creep = &c["creep"];
        if let Some(t) = creep["time"].as_f64() {
            push(format!("t={t}"), "free", numbers(&creep["differences"]));
            if rotating {
                push(
                    format!("t={t}"),
                    "normal",
                    numbers(&creep["differences_to_normal"]),
                );
            }
        }
    }
    Ok(out)
}

pub fn thin_solid_table(cases: &[ThinSolidCase]) -> String {
    let mut out = format!(
        "{:<28} {:<5} {:<7} {:<22} {:<34} {:<12} {}\n",
        "case", "time", "fibre", "H", "solid − membrane", "ratios", "scaling ∝ H"
    );
    let join = |v: &[Option<f64>], p: usize| {
        v.iter()
            .map(|x| x.map_or("failed".to_string(), |x| format!("{x:.p$e}")))
            .collect::<Vec<_>>()
            .join(" ")
    };
    for c in cases {
        let verdict = match (c.scales_linearly(), c.expected_linear) {
            (true, _) => "yes",
            (false, true) => "NO",
            (false, false) => "no (expected: the normal fibre misses the O(m²) shear)",
        };
        let h: Vec<String> = c.thickness.iter().map(|x| format!("{x:.1e}")).collect();
        out.push_str(&format!(
            "{:<28} {:<5} {:<7} {:<22} {:<34} {:<12} {}\n",
            c.case,
            c.time,
            c.fibre,
            h.join(" "),
            join(&c.difference, 3),
            c.ratios
                .iter()
                .map(|r| r.map_or("–".to_string(), |r| format!("{r:.3}")))
                .collect::<Vec<_>>()
                .join(" "),
            verdict
        ));
    }
    out
}
