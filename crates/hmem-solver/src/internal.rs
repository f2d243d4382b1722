//! The field of internal variables ξ(R) along the reference radius, which an equilibrium
//! solve takes as given (docs/model.md §4–§5).

use hmem_physics::{MagnetTerm, Membrane};

/// Internal variables (ξ1, ξ2 per branch, and the dashpot shear when the fibre is free) at any reference radius R ∈ [0, 1].
pub trait InternalState: Sync {
    /// Number of values per point (2 per branch; 0 for a hyperelastic membrane).
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Writes ξ(R) into `xi` (of length `len()`).
    fn at(&self, radius: f64, xi: &mut [f64]);
}

/// The unrelaxed state (t = 0: ξ ≡ 1 and no dashpot shear): the branches act as springs.
#[derive(Clone, Copy, Debug)]
pub struct Unrelaxed {
    len: usize,
    per_branch: usize,
}

impl Unrelaxed {
    /// The unrelaxed state of `membrane`'s internal variables.
    pub fn of<M: MagnetTerm>(membrane: &Membrane<M>) -> Self {
        Self {
            len: membrane.n_internal(),
            per_branch: Membrane::<M>::per_branch(),
        }
    }
}

impl InternalState for Unrelaxed {
    fn len(&self) -> usize {
        self.len
    }
    #[inline]
    fn at(&self, _: f64, xi: &mut [f64]) {
        for (c, x) in xi.iter_mut().enumerate() {
            *x = if c % self.per_branch < 2 { 1.0 } else { 0.0 };
        }
    }
}

/// The unrelaxed state at `points` material points (node-major), as a history starts.
pub(crate) fn unrelaxed_at<M: MagnetTerm>(membrane: &Membrane<M>, points: usize) -> Vec<f64> {
    let mut one = vec![1.0; membrane.n_internal()];
    membrane.unrelaxed(&mut one);
    one.repeat(points)
}
