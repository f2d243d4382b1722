//! Kinematics of a material point of the membrane (docs/model.md §2).

/// Principal stretches and meridian angle at one material point.
///
/// `l1` = λ1 (meridional), `l2` = λ2 = r/R (hoop), `phi` = φ, the angle of the deformed
/// meridian to the horizontal (`r' = λ1 cos φ`, `z' = λ1 sin φ`). Incompressibility gives the
/// thickness stretch λ3 = 1/(λ1 λ2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stretch {
    pub l1: f64,
    pub l2: f64,
    pub phi: f64,
}

impl Stretch {
    pub fn new(l1: f64, l2: f64, phi: f64) -> Self {
        Self { l1, l2, phi }
    }

    /// Equibiaxial flat state λ1 = λ2 = k, φ = 0 (the pole, or the pre-stretched membrane).
    pub fn equibiaxial(k: f64) -> Self {
        Self::new(k, k, 0.0)
    }

    /// Thickness stretch λ3 = 1/(λ1 λ2) (incompressibility).
    pub fn l3(&self) -> f64 {
        1.0 / (self.l1 * self.l2)
    }
}
