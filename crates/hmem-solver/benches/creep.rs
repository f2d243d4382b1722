//! Creep histories at tolerance 1e-6: P = 0.9 to t* = 40 and P = 1.0 to t_c, for the
//! default method and for the paper's method (`qu2024`) at the step that reaches the same
//! error (Δt = 0.01, 400 radial steps: 9e-7 on the final pole height). The errors, and the
//! whole work–precision comparison, come from `cargo xtask bench`.

use criterion::{Criterion, criterion_group, criterion_main};
use hmem_physics::{Material, MaxwellBranch};
use hmem_solver::{Control, HistorySpec, Method, Problem, Program, history};

fn case(p: f64, method: Method) -> (Problem, HistorySpec) {
    let problem = Problem {
        wrinkling: Default::default(),
        solver: Default::default(),
        prestretch: 1.0,
        control: Control::Pressure(p),
        material: Material::with_branches(vec![MaxwellBranch {
            fraction: 0.5,
            relaxation_time: 1.0,
        }])
        .unwrap(),
        magnet: None,
        tolerance: 1e-6,
        output_points: 21,
    };
    let spec = HistorySpec {
        end: 40.0,
        outputs: vec![40.0],
        pressure: Program::constant(p),
        coupling: None,
        method,
    };
    (problem, spec)
}

fn bench(c: &mut Criterion) {
    let paper = Method::Paper {
        time_step: 0.01,
        radial_steps: 400,
    };
    for (name, p, method) in [
        (
            "creep P=0.9 to t=40, default tol=1e-6",
            0.9,
            Method::Adaptive,
        ),
        (
            "creep P=1.0 to t_c, default tol=1e-6",
            1.0,
            Method::Adaptive,
        ),
        ("creep P=0.9 to t=40, qu2024 dt=0.01 M=400", 0.9, paper),
        ("creep P=1.0 to t_c, qu2024 dt=0.01 M=400", 1.0, paper),
    ] {
        let (problem, spec) = case(p, method);
        c.bench_function(name, |b| {
            b.iter(|| history(&problem, &spec, &mut |_| {}).unwrap().points.len())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(5));
    targets = bench
}
criterion_main!(benches);
