//! The cost of one `Membrane::energy` call per magnet model, with the fibre normal and free
//! (docs/model.md §3, free fibre): `cargo run --release -p hmem-physics --example energy_cost`.
//! A rough timing (a loop over varied stretches through `std::hint::black_box`), not a
//! benchmark.

use std::hint::black_box;
use std::time::Instant;

use hmem_physics::{
    MagnetTerm, Material, MaxwellBranch, Membrane, NoField, Stretch, Yan2023, Yan2023Free,
    Zhao2019, Zhao2019Free,
};

fn points() -> Vec<Stretch> {
    let mut v = Vec::new();
    for i in 0..16 {
        for j in 0..16 {
            let l1 = 0.9 + 0.1 * i as f64;
            let l2 = 0.9 + 0.08 * j as f64;
            let phi = -1.5 + 0.19 * (i + j) as f64 / 2.0;
            v.push(Stretch::new(l1, l2, phi));
        }
    }
    v
}

fn time<M: MagnetTerm>(name: &str, material: &Material, term: M, xi: &[f64]) -> f64 {
    let membrane = Membrane::new(material.clone(), term);
    let pts = points();
    let rounds = 4000;
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let start = Instant::now();
        let mut acc = 0.0;
        for _ in 0..rounds {
            for s in &pts {
                let e = membrane.energy(black_box(s), black_box(xi));
                acc += e.w + e.d1phi + e.dphiphi;
            }
        }
        black_box(acc);
        let ns = start.elapsed().as_secs_f64() * 1e9 / (rounds * pts.len()) as f64;
        best = best.min(ns);
    }
    println!("{name:<28} {best:7.1} ns");
    best
}

fn main() {
    let hyper = Material::hyperelastic();
    let viscous = Material::with_branches(vec![
        MaxwellBranch {
            fraction: 0.3,
            relaxation_time: 1.0,
        },
        MaxwellBranch {
            fraction: 0.2,
            relaxation_time: 5.0,
        },
    ])
    .unwrap();
    let (xn, xf) = ([1.1, 0.9, 1.3, 1.05], [1.1, 0.9, 0.05, 1.3, 1.05, -0.03]);
    for m in [0.1, 0.5] {
        println!("m = {m}");
        time("no field, hyperelastic", &hyper, NoField, &[]);
        let zn = time("zhao2019 normal, hyper", &hyper, Zhao2019 { m }, &[]);
        let zf = time("zhao2019 free, hyper", &hyper, Zhao2019Free { m }, &[]);
        let yn = time("yan2023 normal, hyper", &hyper, Yan2023 { m }, &[]);
        let yf = time("yan2023 free, hyper", &hyper, Yan2023Free { m }, &[]);
        println!(
            "  ratios free/normal: zhao2019 {:.2}, yan2023 {:.2}",
            zf / zn,
            yf / yn
        );
        let zn = time("zhao2019 normal, 2 branches", &viscous, Zhao2019 { m }, &xn);
        let zf = time(
            "zhao2019 free, 2 branches",
            &viscous,
            Zhao2019Free { m },
            &xf,
        );
        let yn = time("yan2023 normal, 2 branches", &viscous, Yan2023 { m }, &xn);
        let yf = time("yan2023 free, 2 branches", &viscous, Yan2023Free { m }, &xf);
        println!(
            "  ratios free/normal: zhao2019 {:.2}, yan2023 {:.2}",
            zf / zn,
            yf / yn
        );
    }
}
