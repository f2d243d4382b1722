//! `yan2023`: the rotation-based energy of thin hard-magnetic plates (Yan, Aymon & Reis,
//! JMPS 2023): the magnetisation turns with the material but does not stretch,
//! W = −m cos φ (docs/model.md §3).

use crate::derivs::EnergyDerivs;
use crate::magnet::MagnetTerm;
use crate::stretch::Stretch;

/// Rotation-based energy `W = −m cos φ`: the magnetisation turns with the material but does
/// not stretch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Yan2023 {
    pub m: f64,
}

impl MagnetTerm for Yan2023 {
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
        d.w -= self.m * cos;
        d.dphi += self.m * sin;
        d.dphiphi += self.m * cos;
    }
}
