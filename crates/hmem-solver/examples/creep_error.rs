//! Error and time of the creep histories of the benchmark, for the default method at several
//! tolerances and the paper's method at several steps (prints a table).
use hmem_physics::{Material, MaxwellBranch};
use hmem_solver::*;
fn run(p: f64, end: f64, tol: f64, method: Method) -> (f64, f64, std::time::Duration) {
    let problem = Problem {
        prestretch: 1.0,
        control: Control::Pressure(p),
        material: Material::with_branches(vec![MaxwellBranch {
            fraction: 0.5,
            relaxation_time: 1.0,
        }])
        .unwrap(),
        magnet: None,
        tolerance: tol,
        output_points: 21,
    };
    let spec = HistorySpec {
        end,
        outputs: vec![end],
        pressure: Program::constant(p),
        coupling: None,
        method,
    };
    let t = std::time::Instant::now();
    let h = history(&problem, &spec, &mut |_| {}).unwrap();
    let el = t.elapsed();
    (
        h.final_point().unwrap().pole_height,
        h.instability.map_or(f64::NAN, |i| i.time),
        el,
    )
}
fn main() {
    let (h_ref, _, _) = run(0.9, 40.0, 1e-10, Method::Adaptive);
    let (_, tc_ref, _) = run(1.0, 40.0, 1e-10, Method::Adaptive);
    println!("reference: h(40) at P=0.9 = {h_ref:.12}, t_c at P=1.0 = {tc_ref:.12}");
    for tol in [1e-4, 1e-6, 1e-8] {
        let (h, _, t1) = run(0.9, 40.0, tol, Method::Adaptive);
        let (_, tc, t2) = run(1.0, 40.0, tol, Method::Adaptive);
        println!(
            "adaptive tol {tol:e}: P=0.9 err {:.2e} in {t1:?}; P=1.0 t_c err {:.2e} in {t2:?}",
            (h / h_ref - 1.0).abs(),
            (tc / tc_ref - 1.0).abs()
        );
    }
    for (dt, n) in [(0.1, 50), (0.05, 100), (0.02, 200), (0.01, 400)] {
        let m = Method::Qu2024 {
            time_step: dt,
            radial_steps: n,
        };
        let (h, _, t1) = run(0.9, 40.0, 1e-10, m);
        let (_, tc, t2) = run(1.0, 40.0, 1e-10, m);
        println!(
            "qu2024 dt {dt} M {n}: P=0.9 err {:.2e} in {t1:?}; P=1.0 t_c err {:.2e} in {t2:?}",
            (h / h_ref - 1.0).abs(),
            (tc / tc_ref - 1.0).abs()
        );
    }
}
