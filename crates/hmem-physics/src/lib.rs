//! Physics of a hard-magnetic elastomer membrane (Qu, Chen & Wang, *Materials* 2024, 17, 4732).
//!
//! Everything here is per unit reference volume and divided by the total shear modulus G
//! (docs/model.md §2–§3). The crate knows nothing of solvers or file formats: it gives the
//! energy density `W(λ1, λ2, φ; ξ)` as a sum of terms, each with its first and second
//! derivatives, and the evolution law of the Maxwell branches (docs/model.md §5).
//!
//! Terms:
//! - [`spring`]: the neo-Hookean spring of modulus `ga`;
//! - [`branch`]: Maxwell branches (spring in series with a dashpot), internal variables ξ1, ξ2
//!   (and the dashpot shear s when the fibre shears);
//! - [`magnet`]: the magnetic energy, one of three named models, with the through-thickness
//!   fibre free to shear or held normal;
//! - [`fibre`]: the elastic energy of the fibre shear and the minimisation over it;
//! - [`tension_field`]: the relaxed energy of a membrane that wrinkles instead of carrying
//!   compression.
//!
//! [`Membrane`] sums them. It is generic over the magnet term so that a scene with no field
//! compiles to code with no magnetic arithmetic in it.

// `!(x > 0.0)` is written on purpose throughout: a NaN must take the failure branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod branch;
pub mod derivs;
pub mod error;
pub mod fibre;
pub mod magnet;
pub mod membrane;
pub mod spring;
pub mod stretch;
pub mod tension_field;

pub use branch::MaxwellBranch;
pub use derivs::EnergyDerivs;
pub use error::PhysicsError;
pub use fibre::ShearState;
pub use magnet::{
    Fibre, Magnet, MagnetModel, MagnetTerm, MagnetVisitor, NoField, Qu2024, Yan2023, Yan2023Free,
    Zhao2019, Zhao2019Free, visit_magnet,
};
pub use membrane::{Material, Membrane};
pub use spring::Spring;
pub use stretch::Stretch;
pub use tension_field::{Relaxation, TensionState, Wrinkling};
