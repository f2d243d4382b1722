//! The free-fibre magnet terms (docs/model.md §3, free fibre) against the brute-force
//! fixtures of `validation/fibre/reference.json`: mpmath at 60 digits, the root of ∂W/∂γ of
//! the 3D energy (the `yan2023` rotation by a matrix square root of the full F) and central
//! differences of the minimised energy. Energy, gradient, Hessian, γ*, dγ*/dx and W_γγ.

use hmem_physics::{EnergyDerivs, MagnetTerm, ShearState, Stretch, Yan2023Free, Zhao2019Free};
use serde_json::Value;

const REFERENCE: &str = include_str!("../../../validation/fibre/reference.json");

fn num(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().expect("an array");
    [num(&a[0]), num(&a[1]), num(&a[2])]
}

/// Relative error, with a floor of 1e-3 on the scale (some entries are exactly 0).
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-3)
}

struct Worst(f64, String);

impl Worst {
    fn see(&mut self, a: f64, b: f64, what: impl FnOnce() -> String) {
        let e = rel(a, b);
        assert!(e.is_finite(), "{}: {a} vs {b}", what());
        if e > self.0 {
            *self = Worst(e, what());
        }
    }
}

fn check<M: MagnetTerm>(
    term: M,
    model: &str,
    curvature: impl Fn(M, &Stretch, &ShearState, f64) -> f64,
) -> f64 {
    let doc: Value = serde_json::from_str(REFERENCE).expect("reference.json parses");
    let states = doc["states"].as_array().expect("states");
    assert_eq!(states.len(), 12);
    let mut worst = Worst(0.0, String::new());
    for (k, st) in states.iter().enumerate() {
        let s = Stretch::new(num(&st["l1"]), num(&st["l2"]), num(&st["phi"]));
        let term = term.with_coupling(num(&st["m"]));
        let shear = ShearState::spring(num(&st["mu_s"]));
        let r = &st[model];
        let mut d = EnergyDerivs::default();
        let g = term.add_free_fibre(&s, &shear, &mut d);
        assert_eq!(g, term.free_fibre_shear(&s, &shear));
        let at = |what: &str| format!("{model} state {k} {what}");
        worst.see(d.w, num(&r["w"]), || at("w"));
        worst.see(g, num(&r["gamma"]), || at("gamma"));
        worst.see(
            curvature(term, &s, &shear, g),
            num(&r["w_gamma_gamma"]),
            || at("w_gamma_gamma"),
        );
        let grad = vec3(&r["grad"]);
        for (i, a) in [d.d1, d.d2, d.dphi].into_iter().enumerate() {
            worst.see(a, grad[i], || at(&format!("grad[{i}]")));
        }
        let h = r["hess"].as_array().unwrap();
        let ours = [
            [d.d11, d.d12, d.d1phi],
            [d.d12, d.d22, d.d2phi],
            [d.d1phi, d.d2phi, d.dphiphi],
        ];
        for i in 0..3 {
            let row = vec3(&h[i]);
            for j in 0..3 {
                worst.see(ours[i][j], row[j], || at(&format!("hess[{i}][{j}]")));
            }
        }
        // dγ*/dx by central differences of γ* (truncation ~1e-12 at this step)
        let dgamma = vec3(&r["dgamma"]);
        let h = 1e-5;
        for (i, &want) in dgamma.iter().enumerate() {
            let shift = |sign: f64| {
                let mut x = [s.l1, s.l2, s.phi];
                x[i] += sign * h;
                term.free_fibre_shear(&Stretch::new(x[0], x[1], x[2]), &shear)
            };
            let fd = (shift(1.0) - shift(-1.0)) / (2.0 * h);
            assert!((fd - want).abs() < 1e-8, "{}: {fd} vs {want}", at("dgamma"));
        }
    }
    eprintln!(
        "{model}: worst relative error {:.2e} at {}",
        worst.0, worst.1
    );
    worst.0
}

#[test]
fn zhao2019_free_matches_the_brute_force_reference() {
    let worst = check(Zhao2019Free { m: 0.0 }, "zhao2019", |_, _, shear, _| {
        shear.mu
    });
    assert!(worst < 1e-12, "{worst}");
}

#[test]
fn yan2023_free_shear_gradient_matches_the_reference() {
    let doc: Value = serde_json::from_str(REFERENCE).expect("reference.json parses");
    for (k, st) in doc["states"].as_array().unwrap().iter().enumerate() {
        let s = Stretch::new(num(&st["l1"]), num(&st["l2"]), num(&st["phi"]));
        let term = Yan2023Free { m: num(&st["m"]) };
        let shear = ShearState::spring(num(&st["mu_s"]));
        let g = term.free_fibre_shear(&s, &shear);
        let ours = term.sheared(&s, &shear, g).shear_gradient();
        let want = vec3(&st["yan2023"]["dgamma"]);
        for i in 0..3 {
            assert!(
                rel(ours[i], want[i]) < 1e-12,
                "state {k} dgamma[{i}]: {} vs {}",
                ours[i],
                want[i]
            );
        }
    }
}

#[test]
fn yan2023_free_matches_the_brute_force_reference() {
    let worst = check(Yan2023Free { m: 0.0 }, "yan2023", |term, s, shear, g| {
        term.sheared(s, shear, g).dgg
    });
    assert!(worst < 1e-12, "{worst}");
}
