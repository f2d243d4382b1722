//! The equilibrium neo-Hookean spring (docs/model.md §3, first term).

use crate::derivs::{EnergyDerivs, neo_hookean};
use crate::stretch::Stretch;

/// Neo-Hookean spring `W = ga/2 (λ1² + λ2² + λ3² − 3)`, `ga = Gα/G`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spring {
    pub modulus: f64,
}

impl Spring {
    #[inline]
    pub fn energy(&self, s: &Stretch) -> EnergyDerivs {
        neo_hookean(self.modulus, 1.0, 1.0, 1.0, s.l1, s.l2)
    }
}
