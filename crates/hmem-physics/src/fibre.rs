//! The free through-thickness fibre (docs/model.md §3, free fibre): the elastic energy of the
//! fibre shear γ and the reduction of an energy W(λ1, λ2, φ, γ) to its minimum over γ.
//!
//! With d = F N3 = λ3 n + γ t1 the spring and every Maxwell branch (with its dashpot shear s,
//! docs/model.md §5) contribute `½ μ_s γ² − B γ + C` to the energy, with
//! `μ_s = ga + Σ gβ ξ1² ξ2²`, `B = λ1 bb`, `bb = Σ gβ ξ1 ξ2² sβ`, `C = λ1² cc`,
//! `cc = ½ Σ gβ ξ2² sβ²` ([`ShearState`]). A magnet term that sees the fibre adds its own
//! γ-dependent energy; the membrane energy is the minimum over γ, whose derivatives follow
//! from the envelope theorem (`∂W_red/∂x = W_x`) and the implicit function theorem
//! (`∂²W_red/∂x∂y = W_xy − W_xγ W_γy / W_γγ`), x, y ∈ (λ1, λ2, φ) ([`Sheared::reduce_into`]).

use crate::derivs::EnergyDerivs;
use crate::stretch::Stretch;

/// The shear stiffness and the dashpot-shear terms of the material at one internal state:
/// the fibre shear's elastic energy is `½ mu γ² − λ1 bb γ + λ1² cc` (docs/model.md §3, free
/// fibre).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShearState {
    /// μ_s = ga + Σ gβ ξ1² ξ2².
    pub mu: f64,
    /// bb = Σ gβ ξ1 ξ2² sβ (B = λ1 bb).
    pub bb: f64,
    /// cc = ½ Σ gβ ξ2² sβ² (C = λ1² cc).
    pub cc: f64,
}

impl ShearState {
    /// The spring of modulus `modulus` alone (a hyperelastic material, or the relaxed one).
    pub fn spring(modulus: f64) -> Self {
        Self {
            mu: modulus,
            bb: 0.0,
            cc: 0.0,
        }
    }

    /// Adds a Maxwell branch of modulus fraction `g` at dashpot stretches (ξ1, ξ2) and
    /// dashpot shear `shear`.
    #[inline]
    pub fn add_branch(&mut self, g: f64, xi1: f64, xi2: f64, shear: f64) {
        let gx2 = g * xi2 * xi2;
        self.mu += gx2 * xi1 * xi1;
        self.bb += gx2 * xi1 * shear;
        self.cc += 0.5 * gx2 * shear * shear;
    }

    /// The minimiser γ = B/μ_s of the elastic part alone (a magnet term blind to the fibre).
    #[inline]
    pub fn elastic_minimiser(&self, s: &Stretch) -> f64 {
        if self.mu > 0.0 {
            s.l1 * self.bb / self.mu
        } else {
            f64::NAN
        }
    }

    /// Adds the minimum over γ of the elastic part alone, `λ1² (cc − bb²/(2 μ_s))`, to `d`
    /// and returns the minimiser (NaN, and `d` all NaN, if μ_s ≤ 0).
    #[inline]
    pub fn add_elastic_minimum(&self, s: &Stretch, d: &mut EnergyDerivs) -> f64 {
        if !(self.mu > 0.0) {
            fail(d);
            return f64::NAN;
        }
        let k = self.cc - 0.5 * self.bb * self.bb / self.mu;
        d.w += s.l1 * s.l1 * k;
        d.d1 += 2.0 * s.l1 * k;
        d.d11 += 2.0 * k;
        s.l1 * self.bb / self.mu
    }
}

/// An energy at a given fibre shear γ, before the minimisation: its value and partials in
/// x = (λ1, λ2, φ) (in `x`) and those involving γ.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sheared {
    /// W and its partials in (λ1, λ2, φ) at fixed γ.
    pub x: EnergyDerivs,
    /// ∂W/∂γ.
    pub dg: f64,
    /// ∂²W/∂γ².
    pub dgg: f64,
    /// ∂²W/∂λ1∂γ.
    pub d1g: f64,
    /// ∂²W/∂λ2∂γ.
    pub d2g: f64,
    /// ∂²W/∂φ∂γ.
    pub dphig: f64,
}

/// W_γγ at the minimiser must exceed this fraction of μ_s: below it the fibre is about to
/// flip and the smooth membrane limit is lost (docs/model.md §3, free fibre).
pub const MIN_CURVATURE: f64 = 1e-10;

impl Sheared {
    /// Adds the reduced energy (the minimum over γ, taken at this γ, which must be the
    /// minimiser) and its derivatives to `d`. Returns false, with `d` all NaN, if W_γγ is not
    /// above [`MIN_CURVATURE`] μ_s.
    #[inline]
    pub fn reduce_into(&self, mu: f64, d: &mut EnergyDerivs) -> bool {
        if !(self.dgg > MIN_CURVATURE * mu) {
            fail(d);
            return false;
        }
        let k = 1.0 / self.dgg;
        let (a, b, c) = (self.d1g, self.d2g, self.dphig);
        let (ka, kb, kc) = (k * a, k * b, k * c);
        *d += EnergyDerivs {
            d11: self.x.d11 - ka * a,
            d12: self.x.d12 - ka * b,
            d22: self.x.d22 - kb * b,
            d1phi: self.x.d1phi - ka * c,
            d2phi: self.x.d2phi - kb * c,
            dphiphi: self.x.dphiphi - kc * c,
            ..self.x
        };
        true
    }

    /// dγ*/d(λ1, λ2, φ) = −W_xγ / W_γγ at the minimiser.
    pub fn shear_gradient(&self) -> [f64; 3] {
        [
            -self.d1g / self.dgg,
            -self.d2g / self.dgg,
            -self.dphig / self.dgg,
        ]
    }
}

/// Marks a failed evaluation: every entry NaN (the solver treats NaN as a failed point).
#[inline]
pub fn fail(d: &mut EnergyDerivs) {
    let n = f64::NAN;
    *d = EnergyDerivs {
        w: n,
        d1: n,
        d2: n,
        dphi: n,
        d11: n,
        d12: n,
        d22: n,
        d1phi: n,
        d2phi: n,
        dphiphi: n,
    };
}
