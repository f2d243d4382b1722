//! Magnetic energy terms (docs/model.md §3). Three models that disagree, even in sign; each is offered
//! by name so that a study can say which one it used.
//!
//! | name | W_mag | source |
//! |---|---|---|
//! | `qu2024` | (κ/2) λ3² | the paper's printed form (its eqs. 30, 34, 35, A7, A8) |
//! | `zhao2019` | −m λ3 cos φ | ideal hard-magnetic Zeeman energy, Zhao et al., JMPS 124 (2019) |
//! | `yan2023` | −m cos φ | rotation-based, Yan, Aymon & Reis, JMPS (2023) |
//!
//! With a free through-thickness fibre ([`Fibre::Free`], the default) `zhao2019` and `yan2023`
//! are [`Zhao2019Free`] and [`Yan2023Free`]: the membrane limit of their 3D energies, the
//! minimum over the fibre shear (docs/model.md §3, free fibre). `qu2024` does not see the fibre.
//!
//! κ and m are signed couplings (scene key `coupling`). With through-thickness magnetisation,
//! `m = Br Ba / (μ0 G)`; the paper's κ = B*², B* = B/√(μ0 G) (docs/model.md §7).

use std::fmt;

mod qu2024;
mod yan2023;
mod yan2023_free;
mod zhao2019;
mod zhao2019_free;

pub use qu2024::Qu2024;
pub use yan2023::Yan2023;
pub use yan2023_free::Yan2023Free;
pub use zhao2019::Zhao2019;
pub use zhao2019_free::Zhao2019Free;

use crate::derivs::EnergyDerivs;
use crate::fibre::ShearState;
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
    /// Whether the term pulls the through-thickness fibre off the normal (a rotation-
    /// dependent model with a free fibre): the membrane energy is then the minimum over the
    /// fibre shear, and each Maxwell branch carries a dashpot shear as a third internal
    /// variable (docs/model.md §3).
    const SHEARS: bool = false;
    /// For a shearing term (docs/model.md §3, free fibre): adds to `d` the minimum over the
    /// fibre shear γ of `½ μ_s γ² − B γ + C` ([`ShearState`]) plus this term's energy at γ,
    /// with its derivatives in (λ1, λ2, φ), and returns the minimiser γ*. On failure (no
    /// minimiser, W_γγ ≤ 0 there, non-finite input) `d` is all NaN and γ* is NaN. The
    /// default is that of a term blind to the fibre; [`crate::Membrane`] calls this only
    /// when [`Self::SHEARS`] is true.
    #[inline]
    fn add_free_fibre(&self, s: &Stretch, shear: &ShearState, d: &mut EnergyDerivs) -> f64 {
        self.add_to(s, d);
        shear.add_elastic_minimum(s, d)
    }
    /// The minimiser γ* of [`Self::add_free_fibre`] alone (NaN on failure).
    #[inline]
    fn free_fibre_shear(&self, s: &Stretch, shear: &ShearState) -> f64 {
        shear.elastic_minimiser(s)
    }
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

/// The through-thickness fibre of a rotation-dependent magnet model (scene key
/// `magnet.fibre`, docs/model.md §3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Fibre {
    /// The fibre shears as the energy wants: the membrane limit of the 3D energy.
    #[default]
    Free,
    /// The fibre stays normal to the surface (F N3 = λ3 n), as Kirchhoff–Love models assume.
    Normal,
}

impl Fibre {
    pub const ALL: [Fibre; 2] = [Self::Free, Self::Normal];

    pub fn name(self) -> &'static str {
        match self {
            Self::Free => "free",
            Self::Normal => "normal",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// A magnetic model chosen by name with its signed coupling (κ for `qu2024`, m otherwise)
/// and its fibre (which `qu2024`, whose energy does not see the fibre, ignores).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Magnet {
    pub model: MagnetModel,
    pub coupling: f64,
    pub fibre: Fibre,
}

impl Magnet {
    /// The model at `coupling` with the default (free) fibre.
    pub const fn new(model: MagnetModel, coupling: f64) -> Self {
        Self {
            model,
            coupling,
            fibre: Fibre::Free,
        }
    }
}

/// An operation on a magnet term of any type: [`visit_magnet`] calls it with the term of
/// the scene's model, so that code generic over [`MagnetTerm`] is monomorphised per model.
pub trait MagnetVisitor {
    type Output;
    fn visit<M: MagnetTerm>(self, term: M) -> Self::Output;
}

/// Calls `visitor` with the term of `magnet` ([`NoField`] for `None`). This is the one place
/// where a model's name becomes a type: a new model is a file in this directory, a variant
/// of [`MagnetModel`] and its arms here and in [`MagnetModel::name`].
pub fn visit_magnet<V: MagnetVisitor>(magnet: Option<Magnet>, visitor: V) -> V::Output {
    let Some(Magnet {
        model,
        coupling,
        fibre,
    }) = magnet
    else {
        return visitor.visit(NoField);
    };
    match (model, fibre) {
        // qu2024's energy does not see the fibre shear: the fibre stays normal either way.
        (MagnetModel::Qu2024, _) => visitor.visit(Qu2024 { kappa: coupling }),
        (MagnetModel::Zhao2019, Fibre::Free) => visitor.visit(Zhao2019Free { m: coupling }),
        (MagnetModel::Zhao2019, Fibre::Normal) => visitor.visit(Zhao2019 { m: coupling }),
        (MagnetModel::Yan2023, Fibre::Free) => visitor.visit(Yan2023Free { m: coupling }),
        (MagnetModel::Yan2023, Fibre::Normal) => visitor.visit(Yan2023 { m: coupling }),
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
