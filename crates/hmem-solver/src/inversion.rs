//! Local inversion of the constitutive law along the meridian (docs/model.md §4).
//!
//! The first-order system carries `A = ∂W/∂r'` and `B = ∂W/∂z'` (the meridional force
//! resultant, horizontal and vertical). At each point we need the stretch λ1 and angle φ that
//! produce them:
//!
//!   W_λ1 = A cos φ + B sin φ,   W_φ / λ1 = −A sin φ + B cos φ.
//!
//! If W does not depend on φ the force is tangent: φ = atan2(B, A) and W_λ1(λ1) = |(A, B)|, a
//! scalar monotone equation. Otherwise a 2 × 2 Newton iteration in (λ1, φ).

use hmem_physics::{EnergyDerivs, MagnetTerm, Membrane, Stretch};

/// Result of the inversion at one point. The angle is carried as (cos φ, sin φ), which is
/// what the equations use; [`Local::stretch`] recovers φ itself for output.
#[derive(Clone, Copy, Debug)]
pub struct Local {
    pub l1: f64,
    pub l2: f64,
    pub cos: f64,
    pub sin: f64,
    pub energy: EnergyDerivs,
}

impl Local {
    pub fn stretch(&self) -> Stretch {
        Stretch::new(self.l1, self.l2, self.sin.atan2(self.cos))
    }
}

const MAX_ITER: usize = 60;
/// The 2 × 2 iteration starts from the tangent solution, a few steps from its answer.
const MAX_ITER_ROTATING: usize = 25;

/// Solves for (λ1, φ) given (A, B), λ2 and the internal variables, starting from `l1_guess`.
/// Returns `None` if no tensile solution is found (the state left the physical domain).
#[inline]
pub fn invert<M: MagnetTerm>(
    m: &Membrane<M>,
    l2: f64,
    xi: &[f64],
    a: f64,
    b: f64,
    l1_guess: f64,
) -> Option<Local> {
    if !(l2 > 0.0 && l2.is_finite() && a.is_finite() && b.is_finite()) {
        return None;
    }
    // |(A, B)| by the square root of the sum of squares, a fifth of the instructions of
    // `hypot` (whose care against overflow and underflow the force resultants of a
    // membrane, O(1) in units of the shear modulus, do not need), to within 2 ulp.
    let tension = (a * a + b * b).sqrt();
    if !(tension > 0.0) {
        // Slack point (flat membrane without pre-stretch): the tangent is horizontal.
        return invert_tangent(m, l2, xi, 1.0, 0.0, 0.0, l1_guess);
    }
    let (cos, sin) = (a / tension, b / tension);
    let first = invert_tangent(m, l2, xi, cos, sin, tension, l1_guess)?;
    if !M::ROTATES {
        return Some(first);
    }
    invert_rotating(m, l2, xi, a, b, first.l1, b.atan2(a))
}

/// Scalar Newton on W_λ1(λ1; λ2, φ) = T, safeguarded by a bracket (W_λ1 increases with λ1 for
/// every admissible material: the neo-Hookean terms dominate at small and large λ1).
fn invert_tangent<M: MagnetTerm>(
    m: &Membrane<M>,
    l2: f64,
    xi: &[f64],
    cos: f64,
    sin: f64,
    tension: f64,
    guess: f64,
) -> Option<Local> {
    // φ enters W only for rotating magnet models, which start from this solution.
    let phi = if M::ROTATES { sin.atan2(cos) } else { 0.0 };
    let mut l1 = if guess > 0.0 && guess.is_finite() {
        guess
    } else {
        1.0
    };
    let (mut lo, mut hi) = (0.0_f64, f64::INFINITY);
    for _ in 0..MAX_ITER {
        let s = Stretch::new(l1, l2, phi);
        let e = m.energy(&s, xi);
        let res = e.d1 - tension;
        if res > 0.0 {
            hi = hi.min(l1);
        } else {
            lo = lo.max(l1);
        }
        if res.abs() <= 1e-15 * (1.0 + tension) {
            return Some(Local {
                l1,
                l2,
                cos,
                sin,
                energy: e,
            });
        }
        let mut next = if e.d11 > 0.0 {
            l1 - res / e.d11
        } else {
            f64::NAN
        };
        let newton = next > lo && next < hi;
        if !newton {
            next = if hi.is_finite() {
                0.5 * (lo + hi)
            } else {
                2.0 * l1.max(lo)
            };
        }
        // Newton converges quadratically here: after a step of relative size 1e-8 the
        // error is at round-off, so the step is taken without another residual, and the
        // derivatives are carried to the new λ1 by Taylor (the first ones to O(step²), at
        // round-off; the second ones change by O(step) = 1e-8 relative, which only enters
        // the sensitivities) instead of another evaluation of the energy.
        if newton && (next - l1).abs() <= 1e-8 * l1 {
            let d = next - l1;
            let energy = EnergyDerivs {
                w: e.w + d * (e.d1 + 0.5 * d * e.d11),
                d1: e.d1 + d * e.d11,
                d2: e.d2 + d * e.d12,
                dphi: e.dphi + d * e.d1phi,
                ..e
            };
            return Some(Local {
                l1: next,
                l2,
                cos,
                sin,
                energy,
            });
        }
        if !newton && (next - l1).abs() <= 1e-15 * l1 {
            return Some(Local {
                l1: next,
                l2,
                cos,
                sin,
                energy: m.energy(&Stretch::new(next, l2, phi), xi),
            });
        }
        l1 = next;
    }
    None
}

/// 2 × 2 Newton in (λ1, φ) for a φ-dependent energy, from the tangent solution.
fn invert_rotating<M: MagnetTerm>(
    m: &Membrane<M>,
    l2: f64,
    xi: &[f64],
    a: f64,
    b: f64,
    mut l1: f64,
    mut phi: f64,
) -> Option<Local> {
    let scale = 1.0 + a.hypot(b);
    for _ in 0..MAX_ITER_ROTATING {
        let s = Stretch::new(l1, l2, phi);
        let e = m.energy(&s, xi);
        let (sin, cos) = phi.sin_cos();
        let along = a * cos + b * sin; // force component along the tangent
        let across = -a * sin + b * cos; // and along the normal
        let f1 = e.d1 - along;
        let f2 = e.dphi / l1 - across;
        // Where the terms of the balance across the tangent are tiny (a tiny pressure: they
        // scale with B = −P r²/2R), it is held relative to them: a residual relative to the
        // tension would leave φ at the tangent solution, as if the magnet had no torque.
        let across_scale = (e.dphi / l1).abs() + (a * sin).abs() + (b * cos).abs();
        let converged = f1.abs().max(f2.abs()) <= 1e-14 * scale;
        if converged && (across_scale >= 1e-6 * scale || f2.abs() <= 1e-14 * across_scale) {
            return Some(Local {
                l1,
                l2,
                cos,
                sin,
                energy: e,
            });
        }
        let j11 = e.d11;
        let j12 = e.d1phi - across;
        let j21 = e.d1phi / l1 - e.dphi / (l1 * l1);
        let j22 = e.dphiphi / l1 + along;
        let det = j11 * j22 - j12 * j21;
        // A non-positive Jacobian means the point's energy is not convex in (r', z'): an
        // opposing field stronger than the tension, where a membrane would flip or wrinkle.
        // There is no tension solution to find; fail at once.
        if !(det > 0.0 && j11 > 0.0 && det.is_finite()) {
            return None;
        }
        let mut d1 = (f1 * j22 - f2 * j12) / det;
        let dphi = (j11 * f2 - j21 * f1) / det;
        // Keep λ1 positive.
        if l1 - d1 <= 0.0 {
            d1 = 0.5 * l1;
        }
        l1 -= d1;
        phi -= dphi.clamp(-0.5, 0.5);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use hmem_physics::{Material, NoField, Yan2023, Zhao2019};

    /// The inversion returns a point whose forces, recomputed from W, are (A, B).
    fn forces(l: &Local) -> (f64, f64) {
        let e = l.energy;
        (
            e.d1 * l.cos - e.dphi * l.sin / l.l1,
            e.d1 * l.sin + e.dphi * l.cos / l.l1,
        )
    }

    fn round_trip<M: MagnetTerm>(m: &Membrane<M>) {
        for &(l1, l2, phi) in &[(1.2, 1.1, -0.3), (2.5, 1.6, -1.9), (1.3, 1.0, 0.0)] {
            let s = Stretch::new(l1, l2, phi);
            let e = m.energy(&s, &[]);
            let (sin, cos) = phi.sin_cos();
            let a = e.d1 * cos - e.dphi * sin / l1;
            let b = e.d1 * sin + e.dphi * cos / l1;
            let got = invert(m, l2, &[], a, b, 1.0).unwrap();
            assert!((got.l1 - l1).abs() < 1e-12, "{got:?}");
            assert!((got.stretch().phi - phi).abs() < 1e-12, "{got:?}");
            let (fa, fb) = forces(&got);
            assert!((fa - a).abs() < 1e-12 && (fb - b).abs() < 1e-12);
        }
    }

    #[test]
    fn inversion_round_trips_for_each_model() {
        round_trip(&Membrane::new(Material::hyperelastic(), NoField));
        round_trip(&Membrane::new(
            Material::hyperelastic(),
            Zhao2019 { m: 0.3 },
        ));
        round_trip(&Membrane::new(
            Material::hyperelastic(),
            Zhao2019 { m: -0.3 },
        ));
        round_trip(&Membrane::new(Material::hyperelastic(), Yan2023 { m: 0.3 }));
        round_trip(&Membrane::new(
            Material::hyperelastic(),
            Yan2023 { m: -0.3 },
        ));
    }
}
