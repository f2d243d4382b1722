//! Fixed workloads for instruction counts under callgrind (repeatable, unlike wall time):
//!
//! ```sh
//! cargo build --release -p hmem-solver --example profile
//! valgrind --tool=callgrind target/release/examples/profile creep    # P = 0.9 to t* = 40, tol 1e-4
//! valgrind --tool=callgrind target/release/examples/profile equilibrium  # 100 × (P = 0.6, qu2024 κ = 0.1, tol 1e-6)
//! ```
//!
//! The numbers quoted in `crates/hmem-bench/README.md` come from these two runs.

use hmem_physics::{MagnetModel, Material, MaxwellBranch};
use hmem_solver::{Control, HistorySpec, Magnet, Method, Problem, Program, equilibrium, history};

fn creep() -> Result<f64, Box<dyn std::error::Error>> {
    let problem = Problem {
        prestretch: 1.0,
        control: Control::Pressure(0.9),
        material: Material::with_branches(vec![MaxwellBranch {
            fraction: 0.5,
            relaxation_time: 1.0,
        }])?,
        magnet: None,
        tolerance: 1e-4,
        output_points: 21,
    };
    let spec = HistorySpec {
        end: 40.0,
        outputs: vec![40.0],
        pressure: Program::constant(0.9),
        coupling: None,
        method: Method::Adaptive,
    };
    let h = history(&problem, &spec, &mut |_| {})?;
    Ok(h.final_point().map_or(f64::NAN, |p| p.pole_height))
}

fn one_equilibrium() -> Result<f64, Box<dyn std::error::Error>> {
    let problem = Problem {
        prestretch: 1.0,
        control: Control::Pressure(0.6),
        material: Material::hyperelastic(),
        magnet: Some(Magnet::new(MagnetModel::Qu2024, 0.1)),
        tolerance: 1e-6,
        output_points: 0,
    };
    // A hundred solves, so that the count is the solver's and not the process start-up's.
    let mut height = 0.0;
    for _ in 0..100 {
        height = equilibrium(std::hint::black_box(&problem), None)?.pole_height;
    }
    Ok(height)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let which = std::env::args().nth(1).unwrap_or_else(|| "creep".into());
    let height = match which.as_str() {
        "creep" => creep()?,
        "equilibrium" => one_equilibrium()?,
        other => return Err(format!("unknown workload `{other}`: creep or equilibrium").into()),
    };
    println!("{which}: pole height {height:.15}");
    Ok(())
}
