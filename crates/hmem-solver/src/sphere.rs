//! A spherical-cap estimate of the inflated membrane, used only as Newton's starting point.
//!
//! The cap over a ring of radius k with uniform equibiaxial stretch λ (arc length λ from the
//! pole): half-angle θ with sin θ / θ = k/λ, radius ρ = λ/θ, and Laplace's law with the
//! nominal stress s = W_λ1(λ, λ, 0): P = 2 s / (λ ρ).

use hmem_physics::{MagnetTerm, Membrane, Stretch};

use crate::internal::unrelaxed_at;
use crate::roots::brent_root;

/// Estimated pressure at pole stretch `l0`.
pub fn pressure<M: MagnetTerm>(m: &Membrane<M>, k: f64, l0: f64) -> f64 {
    pressure_with(m, &unrelaxed_at(m, 1), k, l0)
}

fn pressure_with<M: MagnetTerm>(m: &Membrane<M>, xi: &[f64], k: f64, l0: f64) -> f64 {
    let s = m.energy(&Stretch::equibiaxial(l0), xi).d1;
    let theta = half_angle(k / l0);
    let rho = l0 / theta;
    (2.0 * s / (l0 * rho)).max(1e-6)
}

/// Estimated pole stretch at pressure `p` (on the rising part of the estimate).
pub fn pole_stretch<M: MagnetTerm>(m: &Membrane<M>, k: f64, p: f64) -> f64 {
    // Coarse scan for the estimate's own maximum, then bisection on the rising part.
    let xi = unrelaxed_at(m, 1);
    let pressure = |m, k, l| pressure_with(m, &xi, k, l);
    let (mut best, mut pbest) = (2.0 * k, f64::NEG_INFINITY);
    for i in 1..=8 {
        let l = k * (1.0 + 0.2 * i as f64);
        let q = pressure(m, k, l);
        if q > pbest {
            (best, pbest) = (l, q);
        }
    }
    if p >= pbest {
        return best;
    }
    // A starting point only: 2⁻¹⁴ of the bracket is far inside Newton's reach.
    let (mut lo, mut hi) = (k * (1.0 + 1e-9), best);
    for _ in 0..14 {
        let mid = 0.5 * (lo + hi);
        if pressure(m, k, mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// [`pole_stretch`] as coarse as a start Newton refines anyway wants it (collocation's cap,
/// itself some per cent off the solution): the same scan, stopped at the first point whose
/// estimate reaches `p`, and the crossing before it by Brent's method to 0.1 % of `p` (a few
/// estimates where the full scan and bisection took 22). The estimate vanishes on the flat
/// state λ = k, where the scan starts; as [`pole_stretch`], the scan's largest estimate if
/// none reaches `p`.
pub fn pole_stretch_coarse<M: MagnetTerm>(m: &Membrane<M>, k: f64, p: f64) -> f64 {
    let xi = unrelaxed_at(m, 1);
    let pressure = |l| pressure_with(m, &xi, k, l);
    let (mut prev, mut qprev) = (k, 0.0);
    let (mut best, mut pbest) = (2.0 * k, f64::NEG_INFINITY);
    for i in 1..=8 {
        let l = k * (1.0 + 0.2 * i as f64);
        let q = pressure(l);
        if q >= p {
            let crossing = brent_root(
                |l| pressure(l) - p,
                prev,
                qprev - p,
                l,
                q - p,
                0.0,
                1e-3 * p,
                8,
            );
            return crossing.map_or(l, |(c, _)| c);
        }
        if q > pbest {
            (best, pbest) = (l, q);
        }
        (prev, qprev) = (l, q);
    }
    best
}

/// θ in (0, π) with sin θ / θ = q, q in (0, 1): Newton from the small-angle series
/// sin θ/θ ≈ 1 − θ²/6, safeguarded by bisection.
pub(crate) fn half_angle(q: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, std::f64::consts::PI);
    let mut t = (6.0 * (1.0 - q)).sqrt().clamp(1e-8, 3.0);
    for _ in 0..50 {
        let (sin, cos) = t.sin_cos();
        let g = sin / t - q; // decreasing in θ
        if g > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let dg = (t * cos - sin) / (t * t);
        // Converged (an exact zero would otherwise fall through to bisection below).
        if (g / dg).abs() < 1e-12 {
            return t;
        }
        let mut next = t - g / dg;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - t).abs() < 1e-10 {
            return next;
        }
        t = next;
    }
    t
}

#[cfg(test)]
mod tests {
    #[test]
    fn half_angle_inverts_sinc() {
        for q in [0.999_999, 0.9, 0.5, 0.1, 0.01] {
            let t = super::half_angle(q);
            assert!((t.sin() / t - q).abs() < 1e-10, "{q}: {t}");
        }
    }
}
