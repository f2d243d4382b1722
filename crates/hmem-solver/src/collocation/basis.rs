//! Chebyshev–Lobatto collocation in s = R² (docs/model.md §4, collocation): the nodes, the
//! differentiation matrix d/ds, and integration of a Chebyshev series from the pole.
//!
//! The nodes are those of [`crate::radial::Nodes`] (s_j = (1 − cos(jπ/n))/2, increasing from
//! the pole), so interpolation and coefficients are that module's.

use std::cell::RefCell;
use std::ops::Deref;
use std::sync::Arc;

use crate::radial::Nodes;

/// `n + 1` nodes in s, their radii, and d/ds on them: shared, so that a solution keeps its
/// basis for the cost of a reference count (a continuation's every point has one).
#[derive(Clone)]
pub(crate) struct Basis(Arc<Tables>);

/// The tables of a [`Basis`].
pub(crate) struct Tables {
    /// Degree n (the number of nodes is n + 1).
    pub n: usize,
    pub s: Vec<f64>,
    pub radius: Vec<f64>,
    /// d/ds at the nodes, row-major (n + 1)², from the barycentric weights (the diagonal as
    /// minus the row sum, so that constants differentiate to zero exactly).
    pub diff: Vec<f64>,
    pub nodes: Nodes,
    /// The map from nodal values to Chebyshev coefficients, row-major (n + 1)² (the cosine
    /// sum of [`Nodes::coefficients`], tabulated: the tail test and the quadratures of every
    /// solve use it).
    transform: Vec<f64>,
}

/// Degrees up to this are built once per thread and shared ([`Basis::new`]): at most about
/// 1.5 MB of tables, where a solve at degree 6 spent 5 % of its time in the cosines.
const CACHED_DEGREES: usize = 64;

thread_local! {
    static CACHE: RefCell<Vec<Option<Basis>>> = const { RefCell::new(Vec::new()) };
}

impl Basis {
    /// The basis of degree `n` (at least 2): the thread's shared copy up to
    /// [`CACHED_DEGREES`], else built afresh.
    pub fn new(n: usize) -> Self {
        let n = n.max(2);
        if n > CACHED_DEGREES {
            return Self::build(n);
        }
        CACHE.with(|cache| {
            let mut cache = cache.borrow_mut();
            if cache.len() <= n {
                cache.resize(n + 1, None);
            }
            cache[n].get_or_insert_with(|| Self::build(n)).clone()
        })
    }

    fn build(n: usize) -> Self {
        let pi = std::f64::consts::PI;
        let s: Vec<f64> = (0..=n)
            .map(|j| 0.5 * (1.0 - (j as f64 * pi / n as f64).cos()))
            .collect();
        let w: Vec<f64> = (0..=n)
            .map(|j| {
                let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
                if j == 0 || j == n { 0.5 * sign } else { sign }
            })
            .collect();
        let m = n + 1;
        let mut diff = vec![0.0; m * m];
        for i in 0..m {
            let mut sum = 0.0;
            for j in 0..m {
                if i != j {
                    let d = (w[j] / w[i]) / (s[i] - s[j]);
                    diff[i * m + j] = d;
                    sum += d;
                }
            }
            diff[i * m + i] = -sum;
        }
        // c_k = (2 or 1)/n Σ_j w_j (−1)^k cos(kjπ/n) f_j (node j at x = −cos(jπ/n)).
        let mut transform = vec![0.0; m * m];
        for k in 0..m {
            let scale = if k == 0 || k == n { 1.0 } else { 2.0 } / n as f64;
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            for j in 0..m {
                let w = if j == 0 || j == n { 0.5 } else { 1.0 };
                transform[k * m + j] =
                    scale * sign * w * (k as f64 * j as f64 * pi / n as f64).cos();
            }
        }
        Self(Arc::new(Tables {
            n,
            radius: s.iter().map(|s| s.sqrt()).collect(),
            s,
            diff,
            nodes: Nodes::new(n),
            transform,
        }))
    }
}

impl Deref for Basis {
    type Target = Tables;
    fn deref(&self) -> &Tables {
        &self.0
    }
}

impl Tables {
    /// The Chebyshev coefficients (in x = 2s − 1) of nodal values `v`.
    pub fn coefficients(&self, v: &[f64]) -> Vec<f64> {
        let m = self.len();
        (0..m)
            .map(|k| {
                let row = &self.transform[k * m..(k + 1) * m];
                row.iter().zip(v).map(|(t, x)| t * x).sum()
            })
            .collect()
    }

    pub fn len(&self) -> usize {
        self.n + 1
    }
}

/// The Chebyshev coefficients (in x = 2s − 1) of ∫₀^s f ds' ·2, i.e. of the antiderivative in
/// x that vanishes at the pole x = −1, from those of f.
pub(crate) fn antiderivative(c: &[f64]) -> Vec<f64> {
    let n = c.len();
    let mut out = vec![0.0; n + 1];
    for (k, &ck) in c.iter().enumerate() {
        match k {
            0 => out[1] += ck,
            1 => out[2] += 0.25 * ck,
            _ => {
                out[k + 1] += ck / (2.0 * (k + 1) as f64);
                out[k - 1] -= ck / (2.0 * (k - 1) as f64);
            }
        }
    }
    // T_k(−1) = (−1)^k: the constant that makes the value at the pole zero.
    let at_pole: f64 = out
        .iter()
        .enumerate()
        .skip(1)
        .map(|(k, v)| if k % 2 == 0 { *v } else { -*v })
        .sum();
    out[0] = -at_pole;
    out
}

/// Σ c_k T_k(x) by Clenshaw's recurrence.
pub(crate) fn clenshaw(c: &[f64], x: f64) -> f64 {
    let (mut b1, mut b2) = (0.0, 0.0);
    for &ck in c.iter().skip(1).rev() {
        let b0 = ck + 2.0 * x * b1 - b2;
        b2 = b1;
        b1 = b0;
    }
    c.first().copied().unwrap_or(0.0) + x * b1 - b2
}

/// [`clenshaw`] for `W` series at once, their coefficients interleaved (`c[k][w]` for
/// series w): each series is summed exactly as [`clenshaw`] sums it.
pub(crate) fn clenshaw_many<const W: usize>(c: &[[f64; W]], x: f64) -> [f64; W] {
    let (mut b1, mut b2) = ([0.0; W], [0.0; W]);
    for ck in c.iter().skip(1).rev() {
        let mut b0 = [0.0; W];
        for w in 0..W {
            b0[w] = ck[w] + 2.0 * x * b1[w] - b2[w];
        }
        b2 = b1;
        b1 = b0;
    }
    let c0 = c.first().copied().unwrap_or([0.0; W]);
    std::array::from_fn(|w| c0[w] + x * b1[w] - b2[w])
}

/// ∫₀¹ f ds from the Chebyshev coefficients of f (Clenshaw–Curtis on the nodes):
/// ½ Σ_{k even} c_k · 2/(1 − k²).
pub(crate) fn integral(c: &[f64]) -> f64 {
    c.iter()
        .enumerate()
        .filter(|(k, _)| k % 2 == 0)
        .map(|(k, ck)| ck / (1.0 - (k * k) as f64))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differentiation_and_integration_are_exact_for_polynomials() {
        let b = Basis::new(8);
        let f = |s: f64| 1.0 + s * (2.0 - 3.0 * s * s);
        let df = |s: f64| 2.0 - 9.0 * s * s;
        let vals: Vec<f64> = b.s.iter().map(|&s| f(s)).collect();
        let m = b.len();
        for i in 0..m {
            let d: f64 = (0..m).map(|j| b.diff[i * m + j] * vals[j]).sum();
            assert!((d - df(b.s[i])).abs() < 1e-12, "{i}: {d}");
        }
        let c = b.nodes.coefficients(&vals);
        let tabulated = b.coefficients(&vals);
        for (x, y) in c.iter().zip(&tabulated) {
            assert!((x - y).abs() < 1e-14, "{c:?} {tabulated:?}");
        }
        // ∫₀¹ f = 1 + 1 − 3/4.
        assert!((integral(&c) - 1.25).abs() < 1e-14);
        let anti = antiderivative(&c);
        for s in [0.0_f64, 0.3, 1.0] {
            // The antiderivative in x is twice the one in s.
            let want = 2.0 * (s + s * s - 0.75 * s.powi(4));
            assert!((clenshaw(&anti, 2.0 * s - 1.0) - want).abs() < 1e-13, "{s}");
        }
    }
}
