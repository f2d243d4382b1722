//! `zhao2019` with a free through-thickness fibre (docs/model.md §3, free fibre): the Zeeman
//! energy −m (F N3)·e_z = −m (λ3 cos φ + γ sin φ) is linear in the fibre shear γ, so the
//! minimum over γ of `½ μ_s γ² − B γ + C − m (λ3 cos φ + γ sin φ)` is in closed form:
//! γ* = q/μ_s with q = m sin φ + B, and W = C − m λ3 cos φ − q²/(2 μ_s). Hyperelastic
//! (μ_s = 1, B = C = 0): W = −m λ3 cos φ − (m²/2) sin² φ.

use crate::derivs::EnergyDerivs;
use crate::fibre::{ShearState, fail};
use crate::magnet::{MagnetTerm, Zhao2019};
use crate::stretch::Stretch;

/// Ideal hard-magnetic Zeeman energy with the fibre free to shear: the membrane limit of
/// −(1/μ0)(F B̃r)·Ba.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Zhao2019Free {
    pub m: f64,
}

impl MagnetTerm for Zhao2019Free {
    const ROTATES: bool = true;
    const SHEARS: bool = true;
    fn coupling(&self) -> f64 {
        self.m
    }
    fn with_coupling(self, c: f64) -> Self {
        Self { m: c }
    }
    /// The energy with the fibre held normal (γ = 0), as [`Zhao2019`]; the membrane uses
    /// [`MagnetTerm::add_free_fibre`] instead.
    #[inline]
    fn add_to(&self, s: &Stretch, d: &mut EnergyDerivs) {
        Zhao2019 { m: self.m }.add_to(s, d);
    }

    #[inline]
    fn free_fibre_shear(&self, s: &Stretch, shear: &ShearState) -> f64 {
        if !(shear.mu > 0.0) {
            return f64::NAN;
        }
        (self.m * s.phi.sin() + s.l1 * shear.bb) / shear.mu
    }

    #[inline]
    fn add_free_fibre(&self, s: &Stretch, shear: &ShearState, d: &mut EnergyDerivs) -> f64 {
        let ShearState { mu, bb, cc } = *shear;
        if !(mu > 0.0) {
            fail(d);
            return f64::NAN;
        }
        let m = self.m;
        let (sin, cos) = s.phi.sin_cos();
        let (i1, i2) = (1.0 / s.l1, 1.0 / s.l2);
        let imu = 1.0 / mu;
        let mc = m * cos * i1 * i2; // m cos φ λ3
        let ms = m * sin * i1 * i2; // m sin φ λ3
        let q = m * sin + s.l1 * bb;
        let g = q * imu; // γ*
        let mcos = m * cos; // −W_φγ
        *d += EnergyDerivs {
            w: s.l1 * s.l1 * cc - mc - 0.5 * q * g,
            d1: mc * i1 - g * bb + 2.0 * s.l1 * cc,
            d2: mc * i2,
            dphi: ms - g * mcos,
            d11: -2.0 * mc * i1 * i1 + 2.0 * cc - bb * bb * imu,
            d12: -mc * i1 * i2,
            d22: -2.0 * mc * i2 * i2,
            d1phi: -ms * i1 - bb * mcos * imu,
            d2phi: -ms * i2,
            dphiphi: mc + g * m * sin - mcos * mcos * imu,
        };
        g
    }
}
