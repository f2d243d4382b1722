//! Cross-check against a second, independent formulation: the classical λ1-form of the
//! meridian equations (the paper's eq. 36 type, state (λ1, φ, r, z, V)), written here from
//! scratch with its own stresses, its own fixed-step RK4 on a pole-graded mesh and a secant
//! shooting. It shares no code with the solver. Valid for energies that do not depend on φ:
//! the plain neo-Hookean membrane and the `qu2024` magnet term (c = 1 + κ below).

mod common;

use common::{hyper, with_magnet};
use hmem_physics::MagnetModel;
use hmem_solver::solve;

/// s1, s2 and ∂s1/∂λ1, ∂s1/∂λ2 of W = ½(λ1² + λ2² + c λ1⁻²λ2⁻² − 3) (+ const).
fn stresses(c: f64, l1: f64, l2: f64) -> (f64, f64, f64, f64) {
    let t = c / (l1 * l1 * l2 * l2);
    (
        l1 - t / l1,
        l2 - t / l2,
        1.0 + 3.0 * t / (l1 * l1),
        2.0 * t / (l1 * l2),
    )
}

/// d/dR of (λ1, φ, r, z, V). From d/dR(R s1) = s2 cos φ and R s1 φ' = −P r λ1 − s2 sin φ.
fn rhs(c: f64, p: f64, radius: f64, y: [f64; 5]) -> [f64; 5] {
    let [l1, phi, r, _, _] = y;
    let l2 = r / radius;
    let (s1, s2, ds1_dl1, ds1_dl2) = stresses(c, l1, l2);
    let (sin, cos) = phi.sin_cos();
    let dl2 = (l1 * cos - l2) / radius;
    let dl1 = ((s2 * cos - s1) / radius - ds1_dl2 * dl2) / ds1_dl1;
    let dphi = -(p * r * l1 + s2 * sin) / (radius * s1);
    let dz = l1 * sin;
    [dl1, dphi, l1 * cos, dz, -std::f64::consts::PI * r * r * dz]
}

/// Shoots from the pole with stretch `l0`; returns (r(1), pole height, volume).
fn shoot(c: f64, p: f64, l0: f64) -> (f64, f64, f64) {
    let rs = 1e-7;
    let s0 = stresses(c, l0, l0).0;
    // Series at the pole: φ ≈ −P λ0² R / (2 s0) from the vertical balance.
    let mut y = [l0, -p * l0 * l0 * rs / (2.0 * s0), l0 * rs, 0.0, 0.0];
    let mut x = rs;
    while x < 1.0 {
        let h = (0.1 * x).min(2e-4).min(1.0 - x);
        let add = |y: [f64; 5], k: [f64; 5], f: f64| {
            let mut o = y;
            for i in 0..5 {
                o[i] += f * k[i];
            }
            o
        };
        let k1 = rhs(c, p, x, y);
        let k2 = rhs(c, p, x + 0.5 * h, add(y, k1, 0.5 * h));
        let k3 = rhs(c, p, x + 0.5 * h, add(y, k2, 0.5 * h));
        let k4 = rhs(c, p, x + h, add(y, k3, h));
        for i in 0..5 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        x += h;
    }
    (y[2], -y[3], y[4])
}

/// Secant iteration on λ0 for r(1) = k, from a guess near the answer.
fn equilibrium(c: f64, k: f64, p: f64, guess: f64) -> (f64, f64, f64) {
    let (mut a, mut b) = (guess * (1.0 - 1e-4), guess);
    let (mut fa, mut fb) = (shoot(c, p, a).0 - k, shoot(c, p, b).0 - k);
    for _ in 0..50 {
        if fb.abs() < 1e-14 {
            break;
        }
        let next = b - fb * (b - a) / (fb - fa);
        (a, fa) = (b, fb);
        b = next;
        fb = shoot(c, p, b).0 - k;
    }
    let (_, h, v) = shoot(c, p, b);
    (b, h, v)
}

fn agree(what: &str, a: f64, b: f64) {
    let rel = (a - b).abs() / b.abs();
    assert!(
        rel < 1e-9,
        "{what}: solver {a}, λ1-form {b}, relative difference {rel:e}"
    );
}

#[test]
fn solver_agrees_with_the_lambda1_form_to_1e9() {
    let cases = [
        (1.0, 0.3, 0.0),
        (1.0, 0.9, 0.0),
        (1.0, 1.7, 0.0),
        (1.1, 1.2, 0.0),
    ];
    for (k, p, kappa) in cases.into_iter().chain([(1.0, 0.6, 0.1), (1.0, 0.6, -0.1)]) {
        let problem = if kappa == 0.0 {
            hyper(k, p, 1e-11)
        } else {
            with_magnet(hyper(k, p, 1e-11), MagnetModel::Qu2024, kappa)
        };
        let rep = solve(&problem).unwrap();
        let e = &rep.equilibrium;
        let (l0, h, v) = equilibrium(1.0 + kappa, k, p, e.pole_stretch);
        agree("pole stretch", e.pole_stretch, l0);
        agree("pole height", e.pole_height, h);
        agree("volume", e.volume, v);
    }
}
