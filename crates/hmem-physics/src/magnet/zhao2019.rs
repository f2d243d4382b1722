//! `zhao2019`: the ideal hard-magnetic Zeeman energy −(1/μ0)(F B̃r)·Ba of Zhao et al.,
//! JMPS 124 (2019), with the fibre kept normal (F N3 = λ3 n): W = −m λ3 cos φ
//! (docs/model.md §3).

use crate::derivs::EnergyDerivs;
use crate::magnet::MagnetTerm;
use crate::stretch::Stretch;

/// Ideal hard-magnetic Zeeman energy `W = −m λ3 cos φ = −m cos φ /(λ1 λ2)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Zhao2019 {
    pub m: f64,
}

impl MagnetTerm for Zhao2019 {
    const ROTATES: bool = true;
    fn coupling(&self) -> f64 {
        self.m
    }
    fn with_coupling(self, c: f64) -> Self {
        Self { m: c }
    }
    #[inline]
    fn add_to(&self, s: &Stretch, d: &mut EnergyDerivs) {
        let (sin, cos) = s.phi.sin_cos();
        let (i1, i2) = (1.0 / s.l1, 1.0 / s.l2);
        let mc = self.m * cos * i1 * i2; // m cos φ λ3
        let ms = self.m * sin * i1 * i2; // m sin φ λ3
        *d += EnergyDerivs {
            w: -mc,
            d1: mc * i1,
            d2: mc * i2,
            dphi: ms,
            d11: -2.0 * mc * i1 * i1,
            d12: -mc * i1 * i2,
            d22: -2.0 * mc * i2 * i2,
            d1phi: -ms * i1,
            d2phi: -ms * i2,
            dphiphi: mc,
        };
    }
}
