//! The field of internal variables ξ(R) along the reference radius, which an equilibrium
//! solve takes as given (docs/model.md §4–§5).

/// Internal variables (ξ1, ξ2 per branch) at any reference radius R ∈ [0, 1].
pub trait InternalState: Sync {
    /// Number of values per point (2 per branch; 0 for a hyperelastic membrane).
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Writes ξ(R) into `xi` (of length `len()`).
    fn at(&self, radius: f64, xi: &mut [f64]);
}

/// The unrelaxed state ξ ≡ 1 (t = 0): the branches act as springs.
#[derive(Clone, Copy, Debug)]
pub struct Unrelaxed {
    pub len: usize,
}

impl InternalState for Unrelaxed {
    fn len(&self) -> usize {
        self.len
    }
    #[inline]
    fn at(&self, _: f64, xi: &mut [f64]) {
        xi.fill(1.0);
    }
}
