//! A spherical-cap estimate of the inflated membrane, used only as Newton's starting point.
//!
//! The cap over a ring of radius k with uniform equibiaxial stretch λ (arc length λ from the
//! pole): half-angle θ with sin θ / θ = k/λ, radius ρ = λ/θ, and Laplace's law with the
//! nominal stress s = W_λ1(λ, λ, 0): P = 2 s / (λ ρ).

use hmem_physics::{MagnetTerm, Membrane, Stretch};

/// Estimated pressure at pole stretch `l0`.
pub fn pressure<M: MagnetTerm>(m: &Membrane<M>, k: f64, l0: f64) -> f64 {
    let xi = vec![1.0; m.material.n_internal()];
    let s = m.energy(&Stretch::equibiaxial(l0), &xi).d1;
    let theta = half_angle(k / l0);
    let rho = l0 / theta;
    (2.0 * s / (l0 * rho)).max(1e-6)
}

/// Estimated pole stretch at pressure `p` (on the rising part of the estimate).
pub fn pole_stretch<M: MagnetTerm>(m: &Membrane<M>, k: f64, p: f64) -> f64 {
    // Bisection on the rising part of the estimate, up to its own maximum.
    let (mut lo, mut hi) = (k * (1.0 + 1e-9), 4.0 * k);
    let mut best = hi;
    let mut pbest = f64::NEG_INFINITY;
    for i in 1..=40 {
        let l = k + (hi - k) * i as f64 / 40.0;
        let q = pressure(m, k, l);
        if q > pbest {
            pbest = q;
            best = l;
        }
    }
    if p >= pbest {
        return best;
    }
    hi = best;
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if pressure(m, k, mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// θ in (0, π) with sin θ / θ = q, q in (0, 1).
fn half_angle(q: f64) -> f64 {
    let (mut lo, mut hi) = (1e-12, std::f64::consts::PI);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if mid.sin() / mid > q {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
