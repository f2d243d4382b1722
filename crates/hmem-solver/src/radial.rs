//! The radial representation of the internal variables ξ(R) (docs/model.md §5).
//!
//! ξ is even in R at the pole, so it is represented as a polynomial in s = R² through its
//! values at the N + 1 Chebyshev–Lobatto points of s ∈ [0, 1], and evaluated anywhere by the
//! barycentric formula (stable, O(N) per point). For the smooth fields of a membrane this
//! converges spectrally, so a few dozen nodes reach tolerances a uniform grid needs
//! thousands for.
//!
//! A dashpot shear s (free fibre, docs/model.md §3) is odd in R: it follows the fibre shear,
//! which turns with the meridian and vanishes at the pole. Its nodes hold R·s instead, which
//! is even and smooth in R²; [`NodalField::at`] and [`nodal_to_local`] divide by R again.

use crate::internal::InternalState;

/// Chebyshev–Lobatto nodes in s = R² and their barycentric weights.
#[derive(Clone, Debug, PartialEq)]
pub struct Nodes {
    /// Reference radii R_j = √s_j, increasing from the pole (0) to the rim (1).
    pub radius: Vec<f64>,
    s: Vec<f64>,
    weight: Vec<f64>,
}

/// Components interpolated together by [`Nodes::interpolate`] beyond the fixed widths.
const BLOCK: usize = 8;

/// Nodes whose barycentric weights [`Nodes::interpolate`] keeps on the stack.
const STACK_NODES: usize = 128;

impl Nodes {
    /// `n + 1` nodes (n ≥ 1).
    pub fn new(n: usize) -> Self {
        let n = n.max(1);
        let pi = std::f64::consts::PI;
        // s_j = (1 − cos(jπ/n))/2, increasing.
        let s: Vec<f64> = (0..=n)
            .map(|j| 0.5 * (1.0 - (j as f64 * pi / n as f64).cos()))
            .collect();
        let weight = (0..=n)
            .map(|j| {
                let w = if j % 2 == 0 { 1.0 } else { -1.0 };
                if j == 0 || j == n { 0.5 * w } else { w }
            })
            .collect();
        Self {
            radius: s.iter().map(|s| s.sqrt()).collect(),
            s,
            weight,
        }
    }

    pub fn len(&self) -> usize {
        self.s.len()
    }

    /// Interpolates `values` (node-major, `width` per node) at radius `r` into `out`.
    ///
    /// This runs at every right-hand-side evaluation of every shot of a creep history, so
    /// the common widths (one or two branches: 2 or 4 dashpot stretches; a collocated
    /// state's a, b and λ1) get a loop with the width known at compile time. Each component
    /// is summed in the same order whatever the width, so the results agree to the bit.
    pub fn interpolate(&self, values: &[f64], width: usize, r: f64, out: &mut [f64]) {
        let s = r * r;
        match width {
            1 => self.interpolate_fixed::<1>(values, s, out),
            2 => self.interpolate_fixed::<2>(values, s, out),
            3 => self.interpolate_fixed::<3>(values, s, out),
            4 => self.interpolate_fixed::<4>(values, s, out),
            _ => self.interpolate_long(values, width, s, out),
        }
    }

    fn interpolate_fixed<const W: usize>(&self, values: &[f64], s: f64, out: &mut [f64]) {
        let mut acc = [0.0; W];
        let mut den = 0.0;
        for (j, (&sj, &wj)) in self.s.iter().zip(&self.weight).enumerate() {
            let v = &values[j * W..(j + 1) * W];
            let d = s - sj;
            if d == 0.0 {
                out.copy_from_slice(v);
                return;
            }
            let c = wj / d;
            den += c;
            for k in 0..W {
                acc[k] += c * v[k];
            }
        }
        for k in 0..W {
            out[k] = acc[k] / den;
        }
    }

    /// [`Self::interpolate`] for any width: the barycentric weights of `r` first, then the
    /// values in blocks of [`BLOCK`] components whose sums stay in registers over the nodes
    /// (a sum per component kept in `out` was loaded and stored at every node: 45 % of the
    /// instructions of a history of 20 branches).
    fn interpolate_long(&self, values: &[f64], width: usize, s: f64, out: &mut [f64]) {
        // On the stack for the node counts the histories choose (up to 97), as this runs
        // at every right-hand-side evaluation.
        let (mut stack, mut heap) = ([0.0; STACK_NODES], Vec::new());
        let weights: &mut [f64] = if self.s.len() <= STACK_NODES {
            &mut stack[..self.s.len()]
        } else {
            heap.resize(self.s.len(), 0.0);
            &mut heap
        };
        let mut den = 0.0;
        for (j, ((&sj, &wj), c)) in self
            .s
            .iter()
            .zip(&self.weight)
            .zip(weights.iter_mut())
            .enumerate()
        {
            let d = s - sj;
            if d == 0.0 {
                out.copy_from_slice(&values[j * width..(j + 1) * width]);
                return;
            }
            *c = wj / d;
            den += *c;
        }
        let weights = &*weights;
        let rows = || values.chunks_exact(width).zip(weights);
        for block in 0..width / BLOCK {
            let start = block * BLOCK;
            let mut acc = [0.0; BLOCK];
            for (row, &c) in rows() {
                let v = &row[start..start + BLOCK];
                for k in 0..BLOCK {
                    acc[k] += c * v[k];
                }
            }
            for (o, a) in out[start..start + BLOCK].iter_mut().zip(&acc) {
                *o = a / den;
            }
        }
        for (k, o) in out.iter_mut().enumerate().skip(width / BLOCK * BLOCK) {
            let sum: f64 = rows().map(|(row, c)| c * row[k]).sum();
            *o = sum / den;
        }
    }

    /// Chebyshev coefficients of nodal values (one component), by the O(N²) cosine sum;
    /// used once per scene to choose N.
    pub fn coefficients(&self, values: &[f64]) -> Vec<f64> {
        let n = self.len() - 1;
        let pi = std::f64::consts::PI;
        (0..=n)
            .map(|k| {
                let mut c = 0.0;
                for (j, v) in values.iter().enumerate() {
                    let w = if j == 0 || j == n { 0.5 } else { 1.0 };
                    // node j sits at x = −cos(jπ/n) (s increasing), T_k(x) = (−1)^k cos(kjπ/n)
                    let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                    c += w * v * sign * (k as f64 * j as f64 * pi / n as f64).cos();
                }
                let scale = if k == 0 || k == n { 1.0 } else { 2.0 };
                scale * c / n as f64
            })
            .collect()
    }
}

/// ξ at the nodes, as an [`InternalState`].
#[derive(Clone, Debug)]
pub struct NodalField<'a> {
    pub nodes: &'a Nodes,
    /// Node-major values, `width` per node (a dashpot shear as R·s).
    pub values: &'a [f64],
    pub width: usize,
    /// Internal variables per branch: 3 when the third is a dashpot shear, else 2.
    pub per_branch: usize,
}

impl InternalState for NodalField<'_> {
    fn len(&self) -> usize {
        self.width
    }
    #[inline]
    fn at(&self, radius: f64, xi: &mut [f64]) {
        self.nodes.interpolate(self.values, self.width, radius, xi);
        odd_from_nodal(xi, radius, self.per_branch);
    }
}

/// Whether component `c` is a dashpot shear (the third of each branch).
#[inline]
fn is_shear(c: usize, per_branch: usize) -> bool {
    per_branch == 3 && c % 3 == 2
}

/// Turns the interpolated R·s of each dashpot shear into s (0 at the pole).
#[inline]
fn odd_from_nodal(xi: &mut [f64], radius: f64, per_branch: usize) {
    if per_branch != 3 {
        return;
    }
    for (c, x) in xi.iter_mut().enumerate() {
        if is_shear(c, per_branch) {
            *x = if radius > 0.0 { *x / radius } else { 0.0 };
        }
    }
}

/// The internal variables at a node of radius `radius` as the physics takes them, from the
/// nodal values (R·s → s).
pub(crate) fn nodal_to_local(nodal: &[f64], radius: f64, per_branch: usize, out: &mut [f64]) {
    out.copy_from_slice(nodal);
    odd_from_nodal(out, radius, per_branch);
}

/// The rates at a node in nodal form, in place (ṡ → R·ṡ).
pub(crate) fn rate_to_nodal(rate: &mut [f64], radius: f64, per_branch: usize) {
    for (c, r) in rate.iter_mut().enumerate() {
        if is_shear(c, per_branch) {
            *r *= radius;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_width_and_general_interpolation_agree_and_hit_nodes_exactly() {
        let nodes = Nodes::new(12);
        let vals: Vec<f64> = (0..3 * nodes.len())
            .map(|i| (i as f64 * 0.7).sin())
            .collect();
        for i in 0..=50 {
            let r = i as f64 / 50.0;
            let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
            nodes.interpolate(&vals[..2 * nodes.len()], 2, r, &mut a);
            nodes.interpolate_long(&vals[..2 * nodes.len()], 2, r * r, &mut b);
            for c in 0..2 {
                assert!(
                    (a[c] - b[c]).abs() <= 1e-14 * (1.0 + b[c].abs()),
                    "{r}: {a:?} {b:?}"
                );
            }
        }
        let mut at = [0.0; 2];
        nodes.interpolate(&vals[..2 * nodes.len()], 2, nodes.radius[3], &mut at);
        assert_eq!(at, [vals[6], vals[7]]);
        // A width without its own loop takes the general one.
        let mut three = [0.0; 3];
        nodes.interpolate(&vals[..3 * nodes.len()], 3, 0.37, &mut three);
        let mut three_long = [0.0; 3];
        nodes.interpolate_long(&vals[..3 * nodes.len()], 3, 0.37 * 0.37, &mut three_long);
        assert_eq!(three, three_long);
    }

    /// A wide field (two blocks and a remainder) interpolates as each of its components
    /// alone, in both blocks and the remainder, on the heap beyond the stack's node count.
    #[test]
    fn wide_fields_interpolate_as_their_components_alone() {
        for n in [12, STACK_NODES + 4] {
            let nodes = Nodes::new(n);
            let width = 2 * BLOCK + 3;
            let vals: Vec<f64> = (0..width * nodes.len())
                .map(|i| (i as f64 * 0.37).cos())
                .collect();
            for r in [0.0, 0.21, 0.5, 0.93, 1.0] {
                let mut wide = vec![0.0; width];
                nodes.interpolate(&vals, width, r, &mut wide);
                for (c, w) in wide.iter().enumerate() {
                    let column: Vec<f64> = vals.iter().skip(c).step_by(width).copied().collect();
                    let mut alone = [0.0];
                    nodes.interpolate(&column, 1, r, &mut alone);
                    assert!(
                        (w - alone[0]).abs() <= 1e-14 * (1.0 + alone[0].abs()),
                        "n = {n}, r = {r}, component {c}: {w} vs {}",
                        alone[0]
                    );
                }
            }
        }
    }

    #[test]
    fn interpolation_converges_spectrally_for_a_smooth_even_field() {
        let f = |r: f64| 1.0 + 0.3 * (2.0 * r * r).sin() / (1.0 + r * r);
        let mut errors = Vec::new();
        for n in [4, 8, 16] {
            let nodes = Nodes::new(n);
            let vals: Vec<f64> = nodes.radius.iter().map(|&r| f(r)).collect();
            let mut worst: f64 = 0.0;
            for i in 0..=200 {
                let r = i as f64 / 200.0;
                let mut out = [0.0];
                nodes.interpolate(&vals, 1, r, &mut out);
                worst = worst.max((out[0] - f(r)).abs());
            }
            errors.push(worst);
        }
        assert!(errors[2] < 1e-12, "{errors:?}");
        assert!(errors[1] < 1e-2 * errors[0], "{errors:?}");
    }

    #[test]
    fn coefficients_of_a_chebyshev_polynomial() {
        let nodes = Nodes::new(8);
        // T_3(x) with x = 2s − 1
        let vals: Vec<f64> = nodes
            .radius
            .iter()
            .map(|&r| {
                let x = 2.0 * r * r - 1.0;
                4.0 * x * x * x - 3.0 * x
            })
            .collect();
        let c = nodes.coefficients(&vals);
        for (k, ck) in c.iter().enumerate() {
            let want = if k == 3 { 1.0 } else { 0.0 };
            assert!((ck - want).abs() < 1e-13, "c{k} = {ck}");
        }
    }
}
