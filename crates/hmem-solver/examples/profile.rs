//! Fixed workloads for instruction counts under callgrind (repeatable, unlike wall time):
//!
//! ```sh
//! cargo build --release -p hmem-solver --example profile
//! valgrind --tool=callgrind target/release/examples/profile creep    # P = 0.9 to t* = 40, tol 1e-4
//! valgrind --tool=callgrind target/release/examples/profile creep 1.0 collocation 1e-6
//! valgrind --tool=callgrind target/release/examples/profile creep 0.9 collocation 1e-3 101
//! valgrind --tool=callgrind target/release/examples/profile equilibrium  # 100 × (P = 0.6, qu2024 κ = 0.1, tol 1e-6)
//! valgrind --tool=callgrind target/release/examples/profile equilibrium yan2023 normal  # m = 0.1
//! valgrind --tool=callgrind target/release/examples/profile wrinkled relaxed  # 100 × (P = 0.6, qu2024 κ = 1.3)
//! valgrind --tool=callgrind target/release/examples/profile equilibrium qu2024 free collocation 1e-8
//! valgrind --tool=callgrind target/release/examples/profile equilibrium qu2024 free collocation 1e-6 101
//! valgrind --tool=callgrind target/release/examples/profile sweep collocation 1e-6 once
//! ```
//!
//! `equilibrium` takes a model, a fibre, a discretisation (`shooting`, `collocation`), a
//! tolerance (default 1e-6) and a number of output points (default 0; the bench's
//! `equilibrium_field` has 101), and prints the pole height's error against a 1e-12 shot.
//!
//! `sweep` takes a discretisation and a tolerance: the bench's 41 × 41 sweep of volumes (qu2024
//! κ ∈ [−0.1, 0.1], P ∈ [0.1, 1.2]), timed, with the worst relative error of its volumes against
//! the same sweep shot at 1e-10 (with `once`, one sweep alone, untimed: what callgrind counts).
//!
//! `crates/hmem-bench/README.md` ("Fixed workloads under callgrind") lists their counts.

use hmem_physics::{Fibre, MagnetModel, Material, MaxwellBranch, Wrinkling};
use hmem_solver::{
    Control, Discretisation, HistorySpec, Magnet, Method, Problem, Program, equilibrium, history,
    sweep,
};

/// The creep history at pressure `p` to t* = 40 (P = 1.0 loses equilibrium at t_c = 12.75):
/// the final pole height, or t_c.
fn creep(
    p: f64,
    solver: Discretisation,
    tolerance: f64,
    output_points: usize,
) -> Result<f64, Box<dyn std::error::Error>> {
    let problem = Problem {
        wrinkling: Default::default(),
        solver,
        prestretch: 1.0,
        control: Control::Pressure(p),
        material: Material::with_branches(vec![MaxwellBranch {
            fraction: 0.5,
            relaxation_time: 1.0,
        }])?,
        magnet: None,
        tolerance,
        output_points,
    };
    let spec = HistorySpec {
        end: 40.0,
        outputs: vec![40.0],
        pressure: Program::constant(p),
        coupling: None,
        method: Method::Adaptive,
    };
    let h = history(&problem, &spec, &mut |_| {})?;
    if let Some(i) = &h.instability {
        println!("instability at t_c = {:.15}", i.time);
    }
    println!("equilibria {}, steps {}", h.stats.equilibria, h.stats.steps);
    Ok(h.final_point().map_or(f64::NAN, |p| p.pole_height))
}

/// The hyperelastic membrane at k = 1 and P = 0.6 under `magnet`, no output grid: the
/// equilibrium, reference and limit workloads.
fn at_p06(magnet: Magnet, wrinkling: Wrinkling, solver: Discretisation, tolerance: f64) -> Problem {
    at_p06_on(magnet, wrinkling, solver, tolerance, 0)
}

/// [`at_p06`] with fields on `output_points` points.
fn at_p06_on(
    magnet: Magnet,
    wrinkling: Wrinkling,
    solver: Discretisation,
    tolerance: f64,
    output_points: usize,
) -> Problem {
    Problem {
        wrinkling,
        solver,
        prestretch: 1.0,
        control: Control::Pressure(0.6),
        material: Material::hyperelastic(),
        magnet: Some(magnet),
        tolerance,
        output_points,
    }
}

fn one_equilibrium(
    magnet: Magnet,
    wrinkling: Wrinkling,
    solver: Discretisation,
    tolerance: f64,
    output_points: usize,
) -> Result<f64, Box<dyn std::error::Error>> {
    let problem = at_p06_on(magnet, wrinkling, solver, tolerance, output_points);
    // A hundred solves, so that the count is the solver's and not the process start-up's.
    let mut height = 0.0;
    for _ in 0..100 {
        height = equilibrium(std::hint::black_box(&problem), None)?.pole_height;
    }
    Ok(height)
}

/// The pole height of the `equilibrium` workload shot at tolerance 1e-12 (once).
fn one_reference(magnet: Magnet) -> Result<f64, Box<dyn std::error::Error>> {
    let problem = at_p06(magnet, Wrinkling::Flagged, Discretisation::Shooting, 1e-12);
    Ok(equilibrium(&problem, None)?.pole_height)
}

/// The volumes of the bench's 41 × 41 sweep, coupling-major.
fn sweep_volumes(
    solver: Discretisation,
    tolerance: f64,
) -> Result<Vec<f64>, Box<dyn std::error::Error>> {
    let n = 41;
    let grid = |lo: f64, hi: f64| -> Vec<f64> {
        (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect()
    };
    let base = Problem {
        wrinkling: Wrinkling::Flagged,
        solver,
        prestretch: 1.0,
        control: Control::Pressure(0.1),
        material: Material::hyperelastic(),
        magnet: Some(Magnet::new(MagnetModel::Qu2024, 0.0)),
        tolerance,
        output_points: 0,
    };
    let points = sweep(&base, &grid(0.1, 1.2), &grid(-0.1, 0.1), Method::Adaptive)?;
    Ok(points
        .into_iter()
        .map(|p| p.state.map(|s| s.volume))
        .collect::<Result<_, _>>()?)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let which = args.first().cloned().unwrap_or_else(|| "creep".into());
    // `sweep [SOLVER [TOL]]`: collocation at 1e-6 by default.
    if which == "sweep" {
        let solver = match args.get(1) {
            Some(name) => {
                Discretisation::from_name(name).ok_or(format!("unknown solver `{name}`"))?
            }
            None => Discretisation::Collocation,
        };
        let tol: f64 = args.get(2).map_or(Ok(1e-6), |a| a.parse())?;
        if args.get(3).is_some_and(|a| a == "once") {
            // One sweep alone, what callgrind counts.
            let volumes = sweep_volumes(solver, tol)?;
            println!("sweep: corner volume {:.15}", volumes[volumes.len() - 1]);
            return Ok(());
        }
        if args.get(3).is_some_and(|a| a == "stats") {
            // The continuation's counters, column by column (serially).
            let mut total = hmem_solver::ContinuationStats::default();
            for j in 0..41 {
                let problem = Problem {
                    wrinkling: Wrinkling::Flagged,
                    solver,
                    prestretch: 1.0,
                    control: Control::Pressure(0.1),
                    material: Material::hyperelastic(),
                    magnet: Some(Magnet::new(MagnetModel::Qu2024, -0.1 + 0.005 * j as f64)),
                    tolerance: tol,
                    output_points: 0,
                };
                let pressures: Vec<f64> = (0..41).map(|i| 0.1 + 1.1 * i as f64 / 40.0).collect();
                let (_, st) = hmem_solver::equilibria_continued(&problem, &pressures);
                total.continued += st.continued;
                total.raised += st.raised;
                total.fresh += st.fresh;
                total.iterations += st.iterations;
                total.residuals += st.residuals;
            }
            println!("{total:?}");
            return Ok(());
        }
        let reference = sweep_volumes(Discretisation::Shooting, 1e-10)?;
        // The best of a few runs: the machine is shared.
        let mut best = f64::INFINITY;
        let mut volumes = Vec::new();
        for _ in 0..5 {
            let start = std::time::Instant::now();
            volumes = sweep_volumes(solver, tol)?;
            best = best.min(start.elapsed().as_secs_f64());
        }
        let worst = volumes
            .iter()
            .zip(&reference)
            .map(|(v, r)| (v / r - 1.0).abs())
            .fold(0.0, f64::max);
        println!(
            "sweep {} tol {tol:.0e}: best of 5 {:.2} ms, worst relative error of the volume {worst:.1e}",
            solver.name(),
            best * 1e3
        );
        return Ok(());
    }
    // `wrinkled flagged|relaxed`: the paper's Fig. 11 scene at 0.1 T, wrinkled from R = 0.87.
    if which == "wrinkled" {
        let wrinkling = args
            .get(1)
            .and_then(|w| Wrinkling::from_name(w))
            .ok_or("wrinkled flagged|relaxed")?;
        let magnet = Magnet::new(MagnetModel::Qu2024, 1.3);
        let height = one_equilibrium(magnet, wrinkling, Discretisation::Shooting, 1e-6, 0)?;
        println!("{which}: pole height {height:.15}");
        return Ok(());
    }
    // `equilibrium [MODEL [FIBRE]]`: qu2024 by default, coupling 0.1.
    let model = match args.get(1).filter(|_| which != "creep") {
        Some(name) => MagnetModel::from_name(name).ok_or(format!("unknown model `{name}`"))?,
        None => MagnetModel::Qu2024,
    };
    let fibre = match args.get(2).filter(|_| which != "creep") {
        Some(name) => Fibre::from_name(name).ok_or(format!("unknown fibre `{name}`"))?,
        None => Fibre::Free,
    };
    let solver = match args.get(3).filter(|_| which != "creep") {
        Some(name) => Discretisation::from_name(name).ok_or(format!("unknown solver `{name}`"))?,
        None => Discretisation::Shooting,
    };
    let tolerance: f64 = match args.get(4).filter(|_| which != "creep") {
        Some(t) => t.parse()?,
        None => 1e-6,
    };
    let output_points: usize = match args.get(5).filter(|_| which != "creep") {
        Some(n) => n.parse()?,
        None => 0,
    };
    let magnet = Magnet {
        model,
        coupling: 0.1,
        fibre,
    };
    let height = match which.as_str() {
        // `creep [P [SOLVER [TOL [POINTS]]]]`: P = 0.9, shooting, 1e-4, 21 output points by
        // default (the bench's history has 101).
        "creep" => {
            let p: f64 = args.get(1).map_or(Ok(0.9), |a| a.parse())?;
            let solver = match args.get(2) {
                Some(name) => {
                    Discretisation::from_name(name).ok_or(format!("unknown solver `{name}`"))?
                }
                None => Discretisation::Shooting,
            };
            let tol: f64 = args.get(3).map_or(Ok(1e-4), |a| a.parse())?;
            let points: usize = args.get(4).map_or(Ok(21), |a| a.parse())?;
            creep(p, solver, tol, points)?
        }
        "equilibrium" => {
            let h = one_equilibrium(magnet, Wrinkling::Flagged, solver, tolerance, output_points)?;
            let reference = one_reference(magnet)?;
            println!(
                "relative error of the pole height: {:.1e}",
                (h / reference - 1.0).abs()
            );
            h
        }
        // `limit MODEL FIBRE SOLVER TOL`: 10 × the limit point at k = 1 (hyperelastic).
        "limit" => {
            let problem = at_p06(magnet, Wrinkling::Flagged, solver, tolerance);
            let mut p = 0.0;
            for _ in 0..10 {
                p = hmem_solver::limit_point(std::hint::black_box(&problem))?.pressure;
            }
            println!("limit pressure {p:.15}");
            p
        }
        other => {
            return Err(format!("unknown workload `{other}`: creep, equilibrium or limit").into());
        }
    };
    println!("{which}: pole height {height:.15}");
    Ok(())
}
