//! Problems shared by the solver's tests.
#![allow(dead_code)]

use hmem_physics::{MagnetModel, Material, MaxwellBranch};
use hmem_solver::{Control, Magnet, Problem};

pub fn hyper(k: f64, p: f64, tol: f64) -> Problem {
    Problem {
        wrinkling: Default::default(),
        solver: Default::default(),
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
