//! Maxwell branches: a spring in series with a dashpot (docs/model.md §3 second term, §5; paper eqs. 31–32).

use crate::derivs::{EnergyDerivs, neo_hookean};
use crate::stretch::Stretch;

/// One Maxwell branch of modulus fraction `fraction = Gβ/G` and relaxation time `τ`
/// (in units of the scene's time scale; the paper's single branch has τ = 1, t* = t/tv).
///
/// Its internal variables are the dashpot stretches ξ1 (meridional) and ξ2 (hoop); the
/// dashpot's thickness stretch is 1/(ξ1 ξ2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaxwellBranch {
    pub fraction: f64,
    pub relaxation_time: f64,
}

/// Elastic stretches of the branch spring squared: `e1 = λ1²/ξ1²`, `e2 = λ2²/ξ2²`,
/// `e3 = λ3² ξ1² ξ2²`.
fn elastic_squares(s: &Stretch, xi1: f64, xi2: f64) -> [f64; 3] {
    let l3 = s.l3();
    [
        (s.l1 / xi1).powi(2),
        (s.l2 / xi2).powi(2),
        (l3 * xi1 * xi2).powi(2),
    ]
}

/// With the fibre shear γ and the dashpot shear `shear` (docs/model.md §3, free fibre): the
/// squares of [`elastic_squares`] and the shear of the branch spring, `f = Fe13 =
/// ξ2 (ξ1 γ − λ1 s)`.
fn sheared_squares(s: &Stretch, xi1: f64, xi2: f64, shear: f64, gamma: f64) -> ([f64; 3], f64) {
    (
        elastic_squares(s, xi1, xi2),
        xi2 * (xi1 * gamma - s.l1 * shear),
    )
}

impl MaxwellBranch {
    /// `W = gb/2 (λ1² ξ1⁻² + λ2² ξ2⁻² + λ3² ξ1² ξ2² − 3)` (docs/model.md §3).
    #[inline]
    pub fn energy(&self, s: &Stretch, xi1: f64, xi2: f64) -> EnergyDerivs {
        let a = 1.0 / (xi1 * xi1);
        let b = 1.0 / (xi2 * xi2);
        let c = xi1 * xi1 * xi2 * xi2;
        neo_hookean(self.fraction, a, b, c, s.l1, s.l2)
    }

    /// Evolution law `dξ/dt` (docs/model.md §5, paper eqs. 31–32):
    /// `dξ1/dt = ξ1/(6τ) (2 e1 − e2 − e3)`, `dξ2/dt = ξ2/(6τ) (2 e2 − e1 − e3)`.
    pub fn rate(&self, s: &Stretch, xi1: f64, xi2: f64) -> [f64; 2] {
        let [e1, e2, e3] = elastic_squares(s, xi1, xi2);
        let k = 1.0 / (6.0 * self.relaxation_time);
        [
            k * xi1 * (2.0 * e1 - e2 - e3),
            k * xi2 * (2.0 * e2 - e1 - e3),
        ]
    }

    /// Dissipation rate `D = −∂W/∂ξ · dξ/dt` per unit reference volume (divided by G),
    /// computed from the derivatives of the energy, independently of the closed form
    /// `gb/(3τ) (d1² − d1 d2 + d2²) ≥ 0` with `d_i = e_i − e3` it equals.
    pub fn dissipation_rate(&self, s: &Stretch, xi1: f64, xi2: f64) -> f64 {
        let [e1, e2, e3] = elastic_squares(s, xi1, xi2);
        // ∂W/∂ξ1 = gb (−e1 + e3)/ξ1, ∂W/∂ξ2 = gb (−e2 + e3)/ξ2
        let dw1 = self.fraction * (e3 - e1) / xi1;
        let dw2 = self.fraction * (e3 - e2) / xi2;
        let [r1, r2] = self.rate(s, xi1, xi2);
        -(dw1 * r1 + dw2 * r2)
    }

    /// Evolution law with a free fibre at fibre shear `gamma` (docs/model.md §5 and §3, free
    /// fibre): the isotropic law Ċv = (C − (I/3) Cv)/τ with Cv = UᵀU, U = [[ξ1, 0, s], [0, ξ2,
    /// 0], [0, 0, 1/(ξ1 ξ2)]], i.e. with ê3 = e3 + f² and I = e1 + e2 + ê3,
    /// `dξ1/dt = ξ1/(6τ) (2 e1 − e2 − ê3)`, `dξ2/dt = ξ2/(6τ) (2 e2 − e1 − ê3)`,
    /// `ds/dt = (λ1 γ/ξ1 − s (e1/2 + I/6))/τ`.
    pub fn rate_sheared(
        &self,
        s: &Stretch,
        xi1: f64,
        xi2: f64,
        shear: f64,
        gamma: f64,
    ) -> [f64; 3] {
        let ([e1, e2, e3], f) = sheared_squares(s, xi1, xi2, shear, gamma);
        let e3h = e3 + f * f;
        let i = e1 + e2 + e3h;
        let tau = self.relaxation_time;
        let k = 1.0 / (6.0 * tau);
        [
            k * xi1 * (2.0 * e1 - e2 - e3h),
            k * xi2 * (2.0 * e2 - e1 - e3h),
            (s.l1 * gamma / xi1 - shear * (0.5 * e1 + i / 6.0)) / tau,
        ]
    }

    /// Dissipation rate with a free fibre, `D = −∂W/∂(ξ1, ξ2, s) · d(ξ1, ξ2, s)/dt` at the
    /// fibre shear `gamma` that minimises the energy (the envelope theorem: the partials at
    /// fixed γ), from `∂W/∂ξ1 = gb ((e3 − e1)/ξ1 + ξ2 γ f)`, `∂W/∂ξ2 = gb (e3 − e2 + f²)/ξ2`,
    /// `∂W/∂s = −gb λ1 ξ2 f`. It equals `gb/(2τ) (tr Ce² − I²/3) ≥ 0` with
    /// `tr Ce² = e1² + e2² + ê3² + 2 e1 f²` (docs/model.md §5).
    pub fn dissipation_rate_sheared(
        &self,
        s: &Stretch,
        xi1: f64,
        xi2: f64,
        shear: f64,
        gamma: f64,
    ) -> f64 {
        let ([e1, e2, e3], f) = sheared_squares(s, xi1, xi2, shear, gamma);
        let g = self.fraction;
        let dw1 = g * (e3 - e1) / xi1 + g * xi2 * gamma * f;
        let dw2 = g * (e3 - e2 + f * f) / xi2;
        let dws = -g * s.l1 * xi2 * f;
        let [r1, r2, r3] = self.rate_sheared(s, xi1, xi2, shear, gamma);
        -(dw1 * r1 + dw2 * r2 + dws * r3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dissipation_matches_closed_form_and_is_non_negative() {
        let b = MaxwellBranch {
            fraction: 0.5,
            relaxation_time: 2.0,
        };
        for &(l1, l2, x1, x2) in &[
            (1.3, 1.1, 1.0, 1.0),
            (0.9, 1.7, 1.2, 0.8),
            (2.5, 2.5, 1.4, 1.4),
        ] {
            let s = Stretch::new(l1, l2, 0.0);
            let [e1, e2, e3] = elastic_squares(&s, x1, x2);
            let (d1, d2) = (e1 - e3, e2 - e3);
            let closed = b.fraction / (3.0 * b.relaxation_time) * (d1 * d1 - d1 * d2 + d2 * d2);
            let d = b.dissipation_rate(&s, x1, x2);
            assert!(
                (d - closed).abs() < 1e-12 * closed.abs().max(1.0),
                "{d} vs {closed}"
            );
            assert!(d >= 0.0);
        }
    }

    #[test]
    fn relaxed_branch_does_not_evolve() {
        // ξ = λ (the dashpot has taken all the stretch): no stress in the branch, no flow.
        let b = MaxwellBranch {
            fraction: 0.5,
            relaxation_time: 1.0,
        };
        let s = Stretch::new(1.4, 1.2, 0.3);
        let r = b.rate(&s, 1.4, 1.2);
        assert!(r[0].abs() < 1e-14 && r[1].abs() < 1e-14);
        let w = b.energy(&s, 1.4, 1.2);
        assert!(w.w.abs() < 1e-14 && w.d1.abs() < 1e-14 && w.d2.abs() < 1e-14);
    }
}
