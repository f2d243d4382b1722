//! Problems shared by the solver's tests.
#![allow(dead_code)]

use hmem_physics::{MagnetModel, Material, MaxwellBranch};
use hmem_solver::{Control, Discretisation, HistorySpec, Magnet, Method, Problem, Program};

pub fn hyper(k: f64, p: f64, tol: f64) -> Problem {
    Problem {
        wrinkling: Default::default(),
        solver: Discretisation::Shooting,
        prestretch: k,
        control: Control::Pressure(p),
        material: Material::hyperelastic(),
        magnet: None,
        tolerance: tol,
        output_points: 101,
    }
}

pub fn viscous() -> Material {
    Material::with_branches(vec![MaxwellBranch {
        fraction: 0.5,
        relaxation_time: 1.0,
    }])
    .unwrap()
}

pub fn with_magnet(mut p: Problem, model: MagnetModel, coupling: f64) -> Problem {
    p.magnet = Some(Magnet::new(model, coupling));
    p
}

/// A creep history of the `viscous` material under constant pressure `p` to `end`, its
/// output at the end (41 output points).
pub fn creep(p: f64, end: f64, tol: f64) -> (Problem, HistorySpec) {
    let mut problem = hyper(1.0, p, tol);
    problem.material = viscous();
    problem.output_points = 41;
    (problem, constant_pressure(p, end))
}

/// A history under constant pressure `p` to `end`, its output at the end.
pub fn constant_pressure(p: f64, end: f64) -> HistorySpec {
    HistorySpec {
        end,
        outputs: vec![end],
        pressure: Program::constant(p),
        coupling: None,
        method: Method::Adaptive,
    }
}
