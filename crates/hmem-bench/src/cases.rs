//! The benchmark scenes and how hmem and the paper's method are run on each.
//!
//! Every case measures one reported quantity at a ladder of settings per method, against a
//! reference computed by hmem at its tightest tolerance. hmem runs every case once with each
//! [`Discretisation`] (`Problem::solver`), a line each; a line that only repeats another
//! (the discretisation falls back to shooting for that quantity) is folded into it by
//! [`Case::fold_identical_lines`], so a quantity that gains a collocated solve gains its line.

use anyhow::{Context, Result, bail};
use hmem_physics::{MagnetModel, Material, MaxwellBranch};
use hmem_solver::{
    Control, Discretisation, HistorySpec, Magnet, Method, Problem, Program, equilibrium,
    equilibrium_paper, history, limit_point, sweep,
};

use crate::report::{Case, QU2024, hmem_method, relative_error};
use crate::timing::{Budget, measure};

/// The settings each method is run at.
#[derive(Clone, Debug)]
pub struct Ladders {
    pub tolerances: Vec<f64>,
    /// The tolerance of the reference solutions.
    pub reference_tolerance: f64,
    /// Radial steps of the paper's equilibrium procedure.
    pub radial_steps: Vec<usize>,
    /// (Δt, radial steps) of the paper's creep procedure.
    pub time_steps: Vec<(f64, usize)>,
    /// Radial steps of the paper's procedure in the sweep (each point costs a solve).
    pub sweep_radial_steps: Vec<usize>,
    /// Grid size of the sweep (n × n).
    pub sweep_size: usize,
    pub budget: Budget,
}

impl Ladders {
    pub fn full() -> Self {
        Self {
            tolerances: vec![1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10],
            reference_tolerance: 1e-12,
            radial_steps: vec![10, 20, 40, 80, 160, 320],
            time_steps: vec![(0.2, 25), (0.1, 50), (0.05, 100), (0.02, 200), (0.01, 400)],
            sweep_radial_steps: vec![10, 20, 40, 80, 160, 320, 640],
            sweep_size: 41,
            budget: Budget {
                total: std::time::Duration::from_millis(500),
                min_repeats: 3,
                max_repeats: 2000,
                single: std::time::Duration::from_secs(3),
            },
        }
    }

    /// A smoke run (CI): two settings per method, small sweep, single runs.
    pub fn quick() -> Self {
        Self {
            tolerances: vec![1e-4, 1e-6],
            reference_tolerance: 1e-9,
            radial_steps: vec![20, 40],
            time_steps: vec![(0.2, 25), (0.1, 50)],
            sweep_radial_steps: vec![20],
            sweep_size: 9,
            budget: Budget {
                total: std::time::Duration::ZERO,
                min_repeats: 1,
                max_repeats: 1,
                single: std::time::Duration::ZERO,
            },
        }
    }
}

fn creep_material() -> Result<Material> {
    Ok(Material::with_branches(vec![MaxwellBranch {
        fraction: 0.5,
        relaxation_time: 1.0,
    }])?)
}

/// Every discretisation hmem has, in the order of its names (shooting, the reference, first).
pub fn discretisations() -> impl Iterator<Item = Discretisation> {
    Discretisation::NAMES
        .into_iter()
        .filter_map(Discretisation::from_name)
}

fn problem(p: f64, material: Material, magnet: Option<Magnet>, tol: f64) -> Problem {
    Problem {
        wrinkling: Default::default(),
        solver: Discretisation::Shooting,
        prestretch: 1.0,
        control: Control::Pressure(p),
        material,
        magnet,
        tolerance: tol,
        output_points: 101,
    }
}

const FIELD: Magnet = Magnet::new(MagnetModel::Qu2024, 0.1);

fn new_case(name: &str, title: &str, quantity: &str, reference: f64, note: String) -> Case {
    Case {
        name: name.into(),
        title: title.into(),
        quantity: quantity.into(),
        reference,
        reference_note: note,
        checks: Vec::new(),
        same_as: Vec::new(),
        points: Vec::new(),
    }
}

/// Hyperelastic equilibrium with a field: k = 1, P = 0.6, qu2024 κ = 0.1; pole height.
/// hmem's time is the equilibrium with its fields on 101 points (no limit point, no error
/// estimate: what FEniCSx and the paper's procedure compute too).
pub fn equilibrium_field(l: &Ladders, log: &mut dyn FnMut(&str)) -> Result<Case> {
    let at = |tol| problem(0.6, Material::hyperelastic(), Some(FIELD), tol);
    let reference = equilibrium(&at(l.reference_tolerance), None)?.pole_height;
    let mut case = new_case(
        "equilibrium_field",
        "hyperelastic, k = 1, P = 0.6, qu2024 κ = 0.1",
        "pole_height",
        reference,
        format!("hmem at tol {:.0e}", l.reference_tolerance),
    );
    hmem_lines(
        &mut case,
        l,
        log,
        |tol, d| {
            let pr = Problem {
                solver: d,
                ..at(tol)
            };
            move || equilibrium(&pr, None).map(|e| e.pole_height)
        },
        scalar,
    );
    let pr = at(1e-10);
    for &n in &l.radial_steps {
        timed(
            &mut case,
            l,
            QU2024,
            format!("{n} radial steps"),
            log,
            || equilibrium_paper(&pr, n, None).map(|e| e.pole_height),
            scalar,
        );
    }
    Ok(case)
}

/// Limit pressure of the hyperelastic membrane, k = 1, no field. The paper's procedure has
/// no limit-point method, so its peers are FEniCSx only.
pub fn limit_pressure(l: &Ladders, log: &mut dyn FnMut(&str)) -> Result<Case> {
    let at = |tol| problem(0.0, Material::hyperelastic(), None, tol);
    let reference = limit_point(&at(l.reference_tolerance))?.pressure;
    let mut case = new_case(
        "limit_pressure",
        "hyperelastic, k = 1, no field: the maximum of P(λ0)",
        "limit_pressure",
        reference,
        format!("hmem at tol {:.0e}", l.reference_tolerance),
    );
    hmem_lines(
        &mut case,
        l,
        log,
        |tol, d| {
            let pr = Problem {
                solver: d,
                ..at(tol)
            };
            move || limit_point(&pr).map(|lp| lp.pressure)
        },
        scalar,
    );
    Ok(case)
}

/// What a creep case reports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CreepQuantity {
    FinalPoleHeight,
    InstabilityTime,
}

/// Creep under constant P (one branch, fraction 0.5, τ = 1, k = 1, no field) to t* = 40.
pub fn creep(
    name: &str,
    p: f64,
    quantity: CreepQuantity,
    l: &Ladders,
    log: &mut dyn FnMut(&str),
) -> Result<Case> {
    let material = creep_material()?;
    let run = |tol: f64, method: Method, solver: Discretisation| -> Result<f64> {
        let pr = Problem {
            solver,
            ..problem(p, material.clone(), None, tol)
        };
        let spec = HistorySpec {
            end: 40.0,
            outputs: vec![],
            pressure: Program::constant(p),
            coupling: None,
            method,
        };
        let h = history(&pr, &spec, &mut |_| {})?;
        Ok(match quantity {
            CreepQuantity::FinalPoleHeight => match (&h.instability, h.final_point()) {
                (None, Some(last)) if (last.time - 40.0).abs() < 1e-9 => last.pole_height,
                _ => f64::NAN,
            },
            CreepQuantity::InstabilityTime => h.instability.map_or(f64::NAN, |i| i.time),
        })
    };
    let reference = run(
        l.reference_tolerance,
        Method::Adaptive,
        Discretisation::Shooting,
    )?;
    if !reference.is_finite() {
        bail!("{name}: the reference history does not report its quantity");
    }
    let (title, q) = match quantity {
        CreepQuantity::FinalPoleHeight => (
            format!("creep, P = {p}, one branch (0.5, τ = 1): pole height at t* = 40"),
            "pole_height@t=40",
        ),
        CreepQuantity::InstabilityTime => (
            format!("creep, P = {p}, one branch (0.5, τ = 1): instability time"),
            "instability_time",
        ),
    };
    let mut case = new_case(
        name,
        &title,
        q,
        reference,
        format!("hmem at tol {:.0e}", l.reference_tolerance),
    );
    hmem_lines(
        &mut case,
        l,
        log,
        |tol, d| move || run(tol, Method::Adaptive, d),
        scalar,
    );
    for &(dt, n) in &l.time_steps {
        let method = Method::Paper {
            time_step: dt,
            radial_steps: n,
        };
        let setting = format!("dt {dt}, {n} radial steps");
        timed(
            &mut case,
            l,
            QU2024,
            setting,
            log,
            || run(1e-10, method, Discretisation::Shooting),
            scalar,
        );
    }
    Ok(case)
}

/// The n × n sweep of equilibrium volumes over P ∈ [0.1, 1.2] and qu2024 κ ∈ [−0.1, 0.1]
/// (hyperelastic, k = 1), as the paper's Fig. 19, on all cores. The error is the worst
/// relative error of the volume over the grid; the value is the volume at (1.2, 0.1).
pub fn sweep_volumes(l: &Ladders, log: &mut dyn FnMut(&str)) -> Result<Case> {
    let n = l.sweep_size;
    let grid = |lo: f64, hi: f64| -> Vec<f64> {
        (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect()
    };
    let (pressures, couplings) = (grid(0.1, 1.2), grid(-0.1, 0.1));
    let base = |tol, solver| Problem {
        solver,
        ..problem(0.1, Material::hyperelastic(), Some(FIELD), tol)
    };
    let volumes = |method: Method, tol: f64, solver: Discretisation| -> Result<Vec<f64>> {
        sweep(&base(tol, solver), &pressures, &couplings, method)?
            .into_iter()
            .map(|pt| {
                pt.state.map(|s| s.volume).with_context(|| {
                    format!("sweep point P = {}, κ = {}", pt.pressure, pt.coupling)
                })
            })
            .collect()
    };
    let reference = volumes(
        Method::Adaptive,
        l.reference_tolerance,
        Discretisation::Shooting,
    )?;
    let corner = *reference.last().context("empty sweep")?;
    let mut case = new_case(
        "sweep",
        &format!(
            "{n} × {n} equilibrium volumes, P ∈ [0.1, 1.2] × qu2024 κ ∈ [−0.1, 0.1], {} threads",
            rayon_threads()
        ),
        "volume (worst over the grid)",
        corner,
        format!("hmem at tol {:.0e}, point by point", l.reference_tolerance),
    );
    let worst = |vs: &Result<Vec<f64>>| -> f64 {
        match vs {
            Ok(vs) => vs
                .iter()
                .zip(&reference)
                .map(|(v, r)| relative_error(*v, *r))
                .fold(0.0, f64::max),
            Err(_) => f64::INFINITY,
        }
    };
    // The value shown is the corner volume; the error is the worst over the grid.
    let read = |vs: &Result<Vec<f64>>| {
        let corner = vs.as_ref().map_or(f64::NAN, |v| v[v.len() - 1]);
        (corner, Some(worst(vs)))
    };
    hmem_lines(
        &mut case,
        l,
        log,
        |tol, d| move || volumes(Method::Adaptive, tol, d),
        read,
    );
    for &m in &l.sweep_radial_steps {
        let run = || {
            volumes(
                Method::Paper {
                    time_step: 1.0,
                    radial_steps: m,
                },
                1e-10,
                Discretisation::Shooting,
            )
        };
        timed(
            &mut case,
            l,
            QU2024,
            format!("{m} radial steps"),
            log,
            run,
            read,
        );
    }
    Ok(case)
}

/// hmem's lines of a case: the run `setup(tol, discretisation)` returns, timed at every
/// tolerance of the ladder for each discretisation (the setup outside the timing); a line
/// that only repeats another is folded into it.
fn hmem_lines<T, R: FnMut() -> T>(
    case: &mut Case,
    l: &Ladders,
    log: &mut dyn FnMut(&str),
    mut setup: impl FnMut(f64, Discretisation) -> R,
    read: impl Fn(&T) -> (f64, Option<f64>),
) {
    for d in discretisations() {
        for &tol in &l.tolerances {
            timed(
                case,
                l,
                &hmem_method(d),
                format!("tol {tol:.0e}"),
                log,
                setup(tol, d),
                &read,
            );
        }
    }
    case.fold_identical_lines();
}

/// Times `run` within the ladders' budget and adds its point to `case`; `read` gives the
/// reported value of the last result and, if it is not the value's own, its error.
fn timed<T>(
    case: &mut Case,
    l: &Ladders,
    method: &str,
    setting: String,
    log: &mut dyn FnMut(&str),
    run: impl FnMut() -> T,
    read: impl Fn(&T) -> (f64, Option<f64>),
) {
    let t = measure(l.budget, run);
    let (value, error) = read(&t.value);
    let name = case.name.clone();
    let point = case.push(method, setting, value, t.seconds, t.repeats);
    if let Some(e) = error {
        point.error = e;
    }
    log(&line(&name, point));
}

/// A scalar result; a failed run reports NaN (an infinite error).
fn scalar<E>(r: &std::result::Result<f64, E>) -> (f64, Option<f64>) {
    (r.as_ref().copied().unwrap_or(f64::NAN), None)
}

fn rayon_threads() -> usize {
    rayon::current_num_threads()
}

fn line(case: &str, p: &crate::report::Point) -> String {
    format!(
        "{case:>18}  {:<16} {:<28} value {:<20.12} error {:>8.1e}  {} ({} runs)",
        p.method,
        p.setting,
        p.value,
        p.error,
        crate::report::fmt_seconds(p.seconds),
        p.repeats
    )
}
