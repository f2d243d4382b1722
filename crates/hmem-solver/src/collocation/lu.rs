//! Dense LU factorisation with partial pivoting, for the small collocation Jacobians
//! (2(n + 1) ≤ 258 unknowns): row-major, the row updates in contiguous slices so that they
//! vectorise.

/// The LU factors of a square matrix and its row permutation.
pub(crate) struct Lu {
    m: usize,
    a: Vec<f64>,
    perm: Vec<usize>,
}

impl Lu {
    /// Factorises the row-major `m × m` matrix `a` in place; `None` if it is singular
    /// (a zero or non-finite pivot).
    pub fn new(mut a: Vec<f64>, m: usize) -> Option<Self> {
        debug_assert_eq!(a.len(), m * m);
        let mut perm: Vec<usize> = (0..m).collect();
        for k in 0..m {
            let (mut best, mut p) = (0.0, k);
            for i in k..m {
                let v = a[i * m + k].abs();
                if v > best {
                    (best, p) = (v, i);
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return None;
            }
            if p != k {
                // p > k: the two rows as disjoint slices, swapped whole.
                let (upper, lower) = a.split_at_mut(p * m);
                upper[k * m..(k + 1) * m].swap_with_slice(&mut lower[..m]);
                perm.swap(k, p);
            }
            let (top, bottom) = a.split_at_mut((k + 1) * m);
            let pivot_row = &top[k * m + k..k * m + m];
            let inv = 1.0 / pivot_row[0];
            for row in bottom.chunks_exact_mut(m) {
                let f = row[k] * inv;
                row[k] = f;
                if f != 0.0 {
                    for (x, &u) in row[k + 1..].iter_mut().zip(&pivot_row[1..]) {
                        *x -= f * u;
                    }
                }
            }
        }
        Some(Self { m, a, perm })
    }

    /// Solves A x = b, returning x.
    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let m = self.m;
        let mut x: Vec<f64> = self.perm.iter().map(|&i| b[i]).collect();
        // Row by row, each dot product summed in order from −0 (as `Iterator::sum`), the
        // rows and the solution as slices of equal length so that the loops carry no
        // bounds checks.
        for (i, row) in self.a.chunks_exact(m).enumerate() {
            let (done, rest) = x.split_at_mut(i);
            let mut s = -0.0;
            for (l, x) in row[..i].iter().zip(done.iter()) {
                s += l * x;
            }
            rest[0] -= s;
        }
        for (i, row) in self.a.chunks_exact(m).enumerate().rev() {
            let (head, done) = x.split_at_mut(i + 1);
            let mut s = -0.0;
            for (u, x) in row[i + 1..].iter().zip(done.iter()) {
                s += u * x;
            }
            head[i] = (head[i] - s) / row[i];
        }
        x
    }

    /// Solves Aᵀ x = b, returning x: with P A = L U, Uᵀ Lᵀ (P x) = b (the adjoint solves of
    /// the bordered fold test, docs/model.md §4).
    pub fn solve_transposed(&self, b: &[f64]) -> Vec<f64> {
        let m = self.m;
        let mut z = b.to_vec();
        // Uᵀ y = b: column i of U is row i of Uᵀ.
        for i in 0..m {
            let s: f64 = (0..i).map(|k| self.a[k * m + i] * z[k]).sum();
            z[i] = (z[i] - s) / self.a[i * m + i];
        }
        // Lᵀ z = y, unit diagonal.
        for i in (0..m).rev() {
            let s: f64 = (i + 1..m).map(|k| self.a[k * m + i] * z[k]).sum();
            z[i] -= s;
        }
        let mut x = vec![0.0; m];
        for (i, &p) in self.perm.iter().enumerate() {
            x[p] = z[i];
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoting_system() {
        // A zero in the first pivot position forces a row exchange.
        let a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x = [1.0, -2.0, 0.5];
        let b: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| a[i * 3 + j] * x[j]).sum())
            .collect();
        let got = Lu::new(a.clone(), 3).unwrap().solve(&b);
        for (g, w) in got.iter().zip(&x) {
            assert!((g - w).abs() < 1e-14, "{got:?}");
        }
        // The transposed system with the same factors.
        let bt: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| a[j * 3 + i] * x[j]).sum())
            .collect();
        let got = Lu::new(a.clone(), 3).unwrap().solve_transposed(&bt);
        for (g, w) in got.iter().zip(&x) {
            assert!((g - w).abs() < 1e-14, "transposed {got:?}");
        }
        assert!(Lu::new(vec![1.0, 2.0, 2.0, 4.0], 2).is_none());
    }
}
