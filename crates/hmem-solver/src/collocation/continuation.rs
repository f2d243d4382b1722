//! Equilibria along a path of pressures by collocation (a sweep's column, docs/model.md §4,
//! "Collocation"): each one is solved by chord Newton on the factorised Jacobian kept from an
//! earlier point, at the degree kept from it, started from the extrapolation in P of the last
//! solutions with their tangent du/dP (which the stability test computes anyway: one solve
//! with the kept factors). The kept degree is checked by the tail test at every point; where
//! it fails, or the chord does not converge, the point is solved afresh.
//!
//! The chord's answer is on the branch of the point it was kept from: if the iteration
//! u ← u − J̃⁻¹ F(u) contracts, no eigenvalue of J̃⁻¹ J is ≤ 0, so det J has the sign of
//! det J̃ and no fold lies between them; dλ0/dP > 0 with the kept factors is then the
//! stable branch's test as a cold solve makes it.

use super::*;

/// What a path of equilibria keeps from one point to the next: the degree, the last
/// factorised Jacobian, the last solutions and the nodal states of the newest.
pub(crate) struct Continuation {
    basis: Basis,
    lu: Lu,
    recent: Vec<Kept>,
    points: Vec<Point>,
}

/// A solution kept to extrapolate from: its pressure, u and du/dP.
struct Kept {
    p: f64,
    u: Vec<f64>,
    tangent: Vec<f64>,
}

/// Solutions kept (a quadratic in P through the last two and the newest's tangent).
const RECENT: usize = 2;

/// Chord iterations before the point is given up for a fresh solve.
const MAX_CHORD: usize = 8;

/// A contraction rate above which the Jacobian is factorised afresh (once per point).
const POOR_RATE: f64 = 0.1;

/// Work counters of a path of equilibria.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ContinuationStats {
    /// Points solved by the chord iteration from the extrapolation.
    pub chord: usize,
    /// Chord iterations (each one residual and one solve with the kept factors).
    pub iterations: usize,
    /// Fresh factorisations inside the chord iteration.
    pub refactorisations: usize,
    /// Fresh solves (degree by the tail: the first point, and where the chord did not
    /// converge or the kept degree no longer met the tolerance).
    pub fresh: usize,
}

impl Continuation {
    /// The prediction at pressure `p`: the quadratic through the last two solutions with the
    /// newest's tangent (the tangent line if there is one solution).
    fn predict(&self, p: f64) -> Vec<f64> {
        let Some(new) = self.recent.last() else {
            return Vec::new();
        };
        let h = p - new.p;
        let mut out: Vec<f64> = new
            .u
            .iter()
            .zip(&new.tangent)
            .map(|(u, t)| u + h * t)
            .collect();
        if let Some(old) = self.recent.iter().rev().nth(1)
            && old.p != new.p
        {
            // u(p) = u₂ + t₂ h + c h², through u₁ at d = p₁ − p₂.
            let d = old.p - new.p;
            let w = (h / d) * (h / d);
            for ((o, (u1, u2)), t2) in out
                .iter_mut()
                .zip(old.u.iter().zip(&new.u))
                .zip(&new.tangent)
            {
                *o += w * (u1 - u2 - t2 * d);
            }
        }
        out
    }

    fn keep(&mut self, p: f64, sol: &Solution, tangent: Vec<f64>) {
        self.recent.retain(|k| k.p != p);
        self.recent.push(Kept {
            p,
            u: sol.u.clone(),
            tangent,
        });
        if self.recent.len() > RECENT {
            self.recent.remove(0);
        }
        self.points.clone_from(&sol.points);
    }
}

impl<M: MagnetTerm, F: InternalState> Collocation<'_, M, F> {
    /// The stable equilibrium at pressure `p > 0` (no fields), continued from the points
    /// `path` kept (none before the first); `None` if neither the chord iteration nor a
    /// fresh solve converges to the stable branch (the caller then shoots, which also says
    /// why).
    pub(crate) fn continued(
        &self,
        p: f64,
        path: &mut Option<Continuation>,
        stats: &mut ContinuationStats,
    ) -> Option<Equilibrium> {
        if !(p > 0.0 && p.is_finite() && self.applies()) {
            return None;
        }
        if let Some(c) = path.as_mut() {
            let u = c.predict(p);
            if let Some((sol, tangent)) = self.chord_from(c, u, p, stats) {
                stats.chord += 1;
                c.keep(p, &sol, tangent);
                return self.state(&sol, p, &[]);
            }
        }
        stats.fresh += 1;
        let hint = path.as_ref().and_then(|c| c.recent.last()).map(|r| r.u[0]);
        let sol = self.solve(p, None, hint);
        let Some(sol) = sol else {
            // The path is kept: a failed point (above the limit pressure) says nothing of
            // the next, which may lie below it again.
            return None;
        };
        let m = sol.basis.len();
        let lu = Lu::new(self.jacobian(&sol.basis, &sol.points), 2 * m)?;
        let tangent = Self::tangent(&lu, &sol.points);
        let mut kept = Continuation {
            basis: sol.basis.clone(),
            lu,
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

    /// The chord iteration from `u` with the kept factors (factorised afresh once if it
    /// contracts poorly); the converged solution and its tangent du/dP if it meets the tail
    /// test and lies on the stable branch.
    fn chord_from(
        &self,
        c: &mut Continuation,
        mut u: Vec<f64>,
        p: f64,
        stats: &mut ContinuationStats,
    ) -> Option<(Solution, Vec<f64>)> {
        let k = self.meridian.prestretch;
        let m = c.basis.len();
        let norm = |r: &[f64]| r.iter().fold(0.0_f64, |n, x| n.max(x.abs()));
        // A linearly converging iteration leaves an error rate/(1 − rate) times its last
        // step: a hundredth of the tolerance, ten times below the solution's own error (the
        // tail test), measured as Newton's steps are (`sizes`).
        let bar = 1e-2 * self.tol;
        let mut pts = self.points(&c.basis, &u, p, Some(&c.points))?;
        let mut res = self.residual(&c.basis, &u, &pts);
        let mut last: Option<f64> = None;
        let mut refactorised = false;
        for _ in 0..MAX_CHORD {
            stats.iterations += 1;
            let step = c.lu.solve(&res);
            let [sa, sb] = Self::sizes(&u);
            let size = (norm(&step[..m]) / sa).max(norm(&step[m..]) / sb);
            let rate = last.map(|l| size / l.max(1e-300));
            if let Some(r) = rate
                && r > POOR_RATE
            {
                if refactorised {
                    return None;
                }
                // The kept Jacobian is too far from this state's: factorise it afresh.
                stats.refactorisations += 1;
                c.lu = Lu::new(self.jacobian(&c.basis, &pts), 2 * m)?;
                refactorised = true;
                last = None;
                continue;
            }
            u.iter_mut().zip(&step).for_each(|(u, d)| *u -= d);
            pts = self.points(&c.basis, &u, p, Some(&pts))?;
            res = self.residual(&c.basis, &u, &pts);
            // Before the point has measured its own rate, the error after the step is only
            // known to be below the step.
            let converged = match rate {
                Some(r) => size * r / (1.0 - r) <= bar,
                None => size <= bar,
            };
            if converged {
                let tangent = Self::tangent(&c.lu, &pts);
                let sol = Solution {
                    basis: c.basis.clone(),
                    dl0_dp: tangent[0],
                    u,
                    points: pts,
                };
                let stable = sol.dl0_dp > 0.0 && sol.u[0] > k;
                return (stable && Self::tail(&sol) <= TAIL * self.tol).then_some((sol, tangent));
            }
            last = Some(size);
        }
        None
    }
}
