//! `qu2024`: the paper's printed magnetic energy (κ/2) λ3² (its eqs. 30, 34, 35, A7, A8;
//! docs/model.md §3). It depends on the thickness stretch only, so it has no torque.

use crate::derivs::{EnergyDerivs, neo_hookean};
use crate::magnet::MagnetTerm;
use crate::stretch::Stretch;

/// The paper's printed form `W = (κ/2) λ3²`: s1 gains −κ λ1⁻³ λ2⁻², s2 gains −κ λ1⁻² λ2⁻³.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Qu2024 {
    pub kappa: f64,
}

impl MagnetTerm for Qu2024 {
    const ROTATES: bool = false;
    fn coupling(&self) -> f64 {
        self.kappa
    }
    fn with_coupling(self, c: f64) -> Self {
        Self { kappa: c }
    }
    #[inline]
    fn add_to(&self, s: &Stretch, d: &mut EnergyDerivs) {
        // (κ/2) λ1⁻² λ2⁻² is the `c` part of the neo-Hookean form, with the "−3" removed.
        let mut t = neo_hookean(1.0, 0.0, 0.0, self.kappa, s.l1, s.l2);
        t.w += 1.5;
        *d += t;
    }
}
