//! Small dense linear algebra for the stiff creep method: LU factorisation with partial
//! pivoting of square matrices stored row-major (the blocks of one node's internal
//! variables, and the capacitance matrix of the low-rank correction), and an orthonormal
//! basis of the span of a few vectors.

/// An LU factorisation `P A = L U` of an `n × n` matrix.
#[derive(Clone, Debug)]
pub(crate) struct Lu {
    n: usize,
    /// L (below the diagonal, unit diagonal implied) and U (on and above it), row-major.
    lu: Vec<f64>,
    /// At column `i` of the elimination, rows `i` and `swap[i]` were exchanged.
    swap: Vec<usize>,
}

impl Lu {
    /// Factorises the row-major `n × n` matrix `a`; `None` if it is singular to working
    /// precision (a zero pivot) or holds a non-finite number.
    pub fn new(mut a: Vec<f64>, n: usize) -> Option<Self> {
        debug_assert_eq!(a.len(), n * n);
        let mut swap = Vec::with_capacity(n);
        for col in 0..n {
            let (best, big) = (col..n)
                .map(|r| (r, a[r * n + col].abs()))
                .fold((col, -1.0), |acc, x| if x.1 > acc.1 { x } else { acc });
            if !(big > 0.0 && big.is_finite()) {
                return None;
            }
            if best != col {
                for c in 0..n {
                    a.swap(col * n + c, best * n + c);
                }
            }
            swap.push(best);
            let d = a[col * n + col];
            for r in col + 1..n {
                let f = a[r * n + col] / d;
                a[r * n + col] = f;
                if f != 0.0 {
                    for c in col + 1..n {
                        a[r * n + c] -= f * a[col * n + c];
                    }
                }
            }
        }
        Some(Self { n, lu: a, swap })
    }

    /// Solves `A x = b` in place (`b` of length n).
    pub fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        for (i, &s) in self.swap.iter().enumerate() {
            b.swap(i, s);
        }
        for r in 0..n {
            let row = &self.lu[r * n..r * n + r];
            let s: f64 = row.iter().zip(&b[..r]).map(|(l, x)| l * x).sum();
            b[r] -= s;
        }
        for r in (0..n).rev() {
            let row = &self.lu[r * n + r + 1..(r + 1) * n];
            let s: f64 = row.iter().zip(&b[r + 1..]).map(|(u, x)| u * x).sum();
            b[r] = (b[r] - s) / self.lu[r * n + r];
        }
    }
}

/// An orthonormal basis of the span of `rows` (modified Gram–Schmidt, twice): a row whose
/// part outside the span of those before it is below `rel` of its own norm, or below
/// `rel` of the largest norm, adds nothing.
pub(crate) fn orthonormal_span(rows: &[Vec<f64>], rel: f64) -> Vec<Vec<f64>> {
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let biggest = rows.iter().map(|r| norm(r)).fold(0.0, f64::max);
    let mut basis: Vec<Vec<f64>> = Vec::new();
    for row in rows {
        let own = norm(row);
        let mut v = row.clone();
        for _ in 0..2 {
            for q in &basis {
                let d: f64 = v.iter().zip(q).map(|(a, b)| a * b).sum();
                v.iter_mut().zip(q).for_each(|(a, b)| *a -= d * b);
            }
        }
        let left = norm(&v);
        if left > rel * own && left > rel * biggest && left.is_finite() {
            v.iter_mut().for_each(|a| *a /= left);
            basis.push(v);
        }
    }
    basis
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_a_pivoting_system_exactly() {
        // The first pivot is zero: row exchanges are needed.
        let a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = (0..3)
            .map(|r| (0..3).map(|c| a[r * 3 + c] * x[c]).sum())
            .collect();
        Lu::new(a, 3).unwrap().solve(&mut b);
        for (got, want) in b.iter().zip(x) {
            assert!((got - want).abs() < 1e-15, "{b:?}");
        }
        assert!(Lu::new(vec![1.0, 2.0, 2.0, 4.0], 2).is_none(), "singular");
    }

    #[test]
    fn span_drops_dependent_and_zero_rows() {
        let rows = vec![
            vec![1.0, 1.0, 0.0],
            vec![2.0, 2.0, 0.0],
            vec![0.0, 0.0, 0.0],
            vec![1.0, 0.0, 1.0],
        ];
        let b = orthonormal_span(&rows, 1e-10);
        assert_eq!(b.len(), 2);
        let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
        assert!((dot(&b[0], &b[0]) - 1.0).abs() < 1e-15);
        assert!(dot(&b[0], &b[1]).abs() < 1e-15);
        // Both input directions lie in the span.
        for r in [&rows[0], &rows[3]] {
            let proj: f64 = b.iter().map(|q| dot(r, q).powi(2)).sum();
            assert!((proj - dot(r, r)).abs() < 1e-14);
        }
    }
}
