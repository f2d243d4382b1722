//! Equilibria along a path of pressures by collocation (a sweep's column, docs/model.md §4,
//! "Collocation"): each one is solved by Newton at the degree kept from the point before it,
//! started from the cubic in P through the last two solutions and their tangents du/dP
//! (which the stability test has from the last factorisation anyway: one more solve). The
//! kept degree is checked by the tail test at every point and raised where it fails; a point
//! Newton does not solve from the prediction is solved afresh (from the cap, degree by the
//! tail), and one that is not solved either way is left to the caller, which shoots.
//!
//! Newton and not the chord iteration of histories: along the bench's sweep (ΔP = 0.0275) the
//! Jacobian changes by 5–10 % from one point to the next, so a kept factorisation contracts
//! at that rate and took four residuals a point, against two for a Jacobian factorised at
//! the prediction (whose error is then squared: 1e-4 to 1e-8).

use super::*;

/// What a path of equilibria keeps from one point to the next: the degree and the last two
/// solutions, newest last.
pub(crate) struct Continuation {
    basis: Basis,
    recent: Vec<Kept>,
    /// The nodal states of the newest, to start the next inversions from.
    points: Vec<Point>,
}

/// A solution kept to extrapolate from: its pressure, u and du/dP.
struct Kept {
    p: f64,
    u: Vec<f64>,
    tangent: Vec<f64>,
}

/// Work counters of a path of equilibria.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ContinuationStats {
    /// Points solved by Newton from the prediction at the kept degree.
    pub continued: usize,
    /// Of those, points whose kept degree failed the tail test and was raised.
    pub raised: usize,
    /// Fresh solves (degree by the tail: the first point, and where Newton from the
    /// prediction did not converge to the stable branch).
    pub fresh: usize,
    /// Newton iterations and residual evaluations of all of them.
    pub iterations: usize,
    pub residuals: usize,
}

impl Continuation {
    /// The prediction at pressure `p`: the cubic through the last two solutions with their
    /// tangents, or the tangent line of the only one.
    fn predict(&self, p: f64) -> Vec<f64> {
        let Some(new) = self.recent.last() else {
            return Vec::new();
        };
        let x = p - new.p;
        let mut out: Vec<f64> = new
            .u
            .iter()
            .zip(&new.tangent)
            .map(|(u, t)| u + x * t)
            .collect();
        if let Some(old) = self.recent.iter().rev().nth(1)
            && old.p != new.p
        {
            // u₂ + t₂ x + c₂ x² + c₃ x³ through u₁ and t₁ at x = d: with A = u₁ − u₂ − t₂ d
            // and B = t₁ − t₂, c₂ = (3A − B d)/d², c₃ = (B d − 2A)/d³.
            let d = old.p - new.p;
            let (r2, r3) = ((x / d).powi(2), (x / d).powi(3));
            for (j, o) in out.iter_mut().enumerate() {
                let a = old.u[j] - new.u[j] - new.tangent[j] * d;
                let bd = (old.tangent[j] - new.tangent[j]) * d;
                *o += r2 * (3.0 * a - bd) + r3 * (bd - 2.0 * a);
            }
        }
        out
    }

    fn keep(&mut self, p: f64, sol: &Solution, tangent: Vec<f64>) {
        let u = &sol.u;
        self.points.clone_from(&sol.points);
        self.recent.retain(|k| k.p != p);
        self.recent.push(Kept {
            p,
            u: u.to_vec(),
            tangent,
        });
        if self.recent.len() > 2 {
            self.recent.remove(0);
        }
    }
}

impl<M: MagnetTerm, F: InternalState> Collocation<'_, M, F> {
    /// The stable equilibrium at pressure `p > 0` (no fields), continued from the points
    /// `path` kept (none before the first); `None` if neither Newton from the prediction
    /// nor a fresh solve converges to the stable branch (the caller then shoots, which also
    /// says why).
    pub(crate) fn continued(
        &self,
        p: f64,
        path: &mut Option<Continuation>,
        stats: &mut ContinuationStats,
    ) -> Option<Equilibrium> {
        if !(p > 0.0 && p.is_finite() && self.applies()) {
            return None;
        }
        let k = self.meridian.prestretch;
        let stable = |s: &Solution| s.dl0_dp > 0.0 && s.u[0] > k;
        if let Some(c) = path.as_mut() {
            let u = c.predict(p);
            if let Some((sol, tangent)) = self
                .newton_tangent(c.basis.clone(), u, p, Some(&c.points))
                .filter(|(s, _)| stable(s))
            {
                stats.continued += 1;
                if Self::tail(&sol) <= TAIL * self.tol {
                    c.keep(p, &sol, tangent);
                    return self.state(&sol, p, &[]);
                }
                stats.raised += 1;
                if let Some(sol) = self.raised(sol, p, stable) {
                    return self.restart(sol, p, path);
                }
            }
        }
        stats.fresh += 1;
        let hint = path.as_ref().and_then(|c| c.recent.last()).map(|r| r.u[0]);
        // A point not solved (above the limit pressure) keeps the path: it says nothing of
        // the next, which may lie below the limit again.
        let sol = self.solve(p, None, hint)?;
        self.restart(sol, p, path)
    }

    /// Keeps the solution `sol` at `p` of a new degree as the path's newest (with its tangent
    /// from a fresh factorisation), and its state.
    fn restart(
        &self,
        sol: Solution,
        p: f64,
        path: &mut Option<Continuation>,
    ) -> Option<Equilibrium> {
        let m = sol.basis.len();
        let lu = Lu::new(self.jacobian(&sol.basis, &sol.points), 2 * m)?;
        let tangent = Self::tangent(&lu, &sol.points);
        let mut kept = Continuation {
            basis: sol.basis.clone(),
            recent: path.take().map(|c| c.recent).unwrap_or_default(),
            points: Vec::new(),
        };
        // Solutions of another degree do not predict this one's.
        kept.recent.retain(|r| r.u.len() == sol.u.len());
        kept.keep(p, &sol, tangent);
        *path = Some(kept);
        self.state(&sol, p, &[])
    }

    /// du/dP along the branch from the factors `lu` of J at the nodal states `pts`:
    /// J du/dP = −∂F/∂P.
    fn tangent(lu: &Lu, pts: &[Point]) -> Vec<f64> {
        let mut t = lu.solve(&Self::pressure_column(pts));
        t.iter_mut().for_each(|x| *x = -*x);
        t
    }
}
