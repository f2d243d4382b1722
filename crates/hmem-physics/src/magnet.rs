//! Magnetic energy terms (docs/model.md §3). Three models that disagree, even in sign; each is offered
//! by name so that a study can say which one it used.
//!
//! | name | W_mag | source |
//! |---|---|---|
//! | `qu2024` | (κ/2) λ3² | the paper's printed form (its eqs. 30, 34, 35, A7, A8) |
//! | `zhao2019` | −m λ3 cos φ | ideal hard-magnetic Zeeman energy, Zhao et al., JMPS 124 (2019) |
//! | `yan2023` | −m cos φ | rotation-based, Yan, Aymon & Reis, JMPS (2023) |
//!
//! κ and m are signed couplings (scene key `coupling`). With through-thickness magnetisation,
//! `m = Br Ba / (μ0 G)`; the paper's κ = B*², B* = B/√(μ0 G) (docs/model.md §7).

use std::fmt;

use crate::derivs::{EnergyDerivs, neo_hookean};
use crate::stretch::Stretch;

/// A magnetic energy term. Implemented by zero-cost types so that the solver is
/// monomorphised per model and a scene without a field runs no magnetic code.
pub trait MagnetTerm: Copy + Send + Sync + fmt::Debug + 'static {
    /// Whether W depends on the meridian angle φ. If it does not, the conjugate force of
    /// (r', z') is tangent to the meridian and the solver's inversion is one-dimensional.
    const ROTATES: bool;
    /// Adds this term's energy and derivatives to `d`.
    fn add_to(&self, s: &Stretch, d: &mut EnergyDerivs);
    /// The signed coupling (κ or m; 0 for no field).
    fn coupling(&self) -> f64;
    /// The same model at another coupling (a field that varies in time).
    fn with_coupling(self, c: f64) -> Self;
}

/// No applied field.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoField;

impl MagnetTerm for NoField {
    const ROTATES: bool = false;
    #[inline(always)]
    fn add_to(&self, _: &Stretch, _: &mut EnergyDerivs) {}
    fn coupling(&self) -> f64 {
        0.0
    }
    fn with_coupling(self, _: f64) -> Self {
        self
    }
}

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

/// The magnetic models by name, as a scene names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MagnetModel {
    Qu2024,
    Zhao2019,
    Yan2023,
}

impl MagnetModel {
    pub const ALL: [MagnetModel; 3] = [Self::Qu2024, Self::Zhao2019, Self::Yan2023];

    pub fn name(self) -> &'static str {
        match self {
            Self::Qu2024 => "qu2024",
            Self::Zhao2019 => "zhao2019",
            Self::Yan2023 => "yan2023",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

impl fmt::Display for MagnetModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
