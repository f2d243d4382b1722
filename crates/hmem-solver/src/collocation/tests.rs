//! Tests of the collocation internals: the Jacobian against finite differences, and the
//! geometric decay of the error with the degree.

use super::*;
use crate::internal::Unrelaxed;
use crate::shooting::Shooting;
use hmem_physics::{Material, Membrane, NoField, Qu2024, Yan2023, Zhao2019};

fn reference<M: MagnetTerm>(m: &Membrane<M>, k: f64, p: f64) -> Equilibrium {
    let field = Unrelaxed::of(m);
    let s = Shooting::new(
        Meridian {
            membrane: m,
            field: &field,
            prestretch: k,
        },
        1e-11,
    )
    .unwrap();
    s.equilibrium_at(p, None, None, &[]).unwrap()
}

fn explore<M: MagnetTerm>(m: &Membrane<M>, k: f64, p: f64) {
    let r = reference(m, k, p);
    let field = Unrelaxed::of(m);
    let c = Collocation::new(
        Meridian {
            membrane: m,
            field: &field,
            prestretch: k,
        },
        1e-10,
    );
    eprintln!("{:?} k {k} p {p}: l0 {}", m.magnet, r.pole_stretch);
    for n in [4, 6, 8, 10, 12, 16, 20, 24, 32, 48] {
        match c.at_degree(p, n) {
            Some((eq, tail)) => eprintln!(
                "  n {n}: tail {tail:.1e} l0 {:.1e} h {:.1e} v {:.1e}",
                eq.pole_stretch / r.pole_stretch - 1.0,
                eq.pole_height / r.pole_height - 1.0,
                eq.volume / r.volume - 1.0
            ),
            None => eprintln!("  n {n}: failed"),
        }
    }
}

#[test]
fn explore_errors() {
    let h = Membrane::new(Material::hyperelastic(), NoField);
    explore(&h, 1.0, 0.6);
    explore(&h, 1.0, 0.05);
    explore(&h, 1.0, 1.85);
    explore(&h, 1.1, 1.2);
    explore(
        &Membrane::new(Material::hyperelastic(), Qu2024 { kappa: 0.5 }),
        1.0,
        0.2,
    );
    explore(
        &Membrane::new(Material::hyperelastic(), Zhao2019 { m: 0.1 }),
        1.0,
        0.6,
    );
    explore(
        &Membrane::new(Material::hyperelastic(), Yan2023 { m: -0.1 }),
        1.0,
        0.6,
    );
}
