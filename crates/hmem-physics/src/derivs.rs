//! The energy density and its derivatives in the variables (λ1, λ2, φ).

use std::ops::AddAssign;

/// `W` and its first and second partial derivatives with respect to (λ1, λ2, φ).
///
/// The nominal stresses of docs/model.md §2 are `s1 = d1`, `s2 = d2` (divided by G).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyDerivs {
    pub w: f64,
    pub d1: f64,
    pub d2: f64,
    pub dphi: f64,
    pub d11: f64,
    pub d12: f64,
    pub d22: f64,
    pub d1phi: f64,
    pub d2phi: f64,
    pub dphiphi: f64,
}

impl AddAssign for EnergyDerivs {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        self.w += o.w;
        self.d1 += o.d1;
        self.d2 += o.d2;
        self.dphi += o.dphi;
        self.d11 += o.d11;
        self.d12 += o.d12;
        self.d22 += o.d22;
        self.d1phi += o.d1phi;
        self.d2phi += o.d2phi;
        self.dphiphi += o.dphiphi;
    }
}

/// Derivatives of the neo-Hookean-type form `g/2 (a λ1² + b λ2² + c λ1⁻² λ2⁻² − 3)`.
///
/// The spring (`a = b = c = 1`), a Maxwell branch (`a = ξ1⁻²`, `b = ξ2⁻²`, `c = ξ1² ξ2²`)
/// and the `qu2024` magnet (only the `c` part, `c = κ`) are all of this form.
#[inline]
pub(crate) fn neo_hookean(g: f64, a: f64, b: f64, c: f64, l1: f64, l2: f64) -> EnergyDerivs {
    let i1 = 1.0 / l1;
    let i2 = 1.0 / l2;
    // t = c λ3² = c λ1⁻² λ2⁻²
    let t = c * i1 * i1 * i2 * i2;
    EnergyDerivs {
        w: 0.5 * g * (a * l1 * l1 + b * l2 * l2 + t - 3.0),
        d1: g * (a * l1 - t * i1),
        d2: g * (b * l2 - t * i2),
        d11: g * (a + 3.0 * t * i1 * i1),
        d12: g * 2.0 * t * i1 * i2,
        d22: g * (b + 3.0 * t * i2 * i2),
        ..Default::default()
    }
}
