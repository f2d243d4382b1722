//! The stage equilibria of a history by collocation (docs/model.md §5, "Histories on
//! collocation"): the dashpot stretches enter the residual through the internal field the
//! collocation is built on (interpolated at its nodes), and each stage is solved by chord
//! Newton on the factorised Jacobian kept from an earlier stage, started from the
//! extrapolation in time of the last stages' solutions. The Jacobian is factorised afresh
//! when the chord iteration contracts poorly, and the whole solve is redone (degree by the
//! tail) when the kept degree no longer meets the tolerance.

use super::*;

/// What a history keeps from one stage equilibrium to the next: the degree, the last
/// factorised Jacobian, the last stages' solutions (time, u), newest last, and the last
/// stage itself.
pub(crate) struct Chord {
    basis: Basis,
    lu: Lu,
    recent: Vec<(f64, Vec<f64>)>,
    last: Option<LastStage>,
}

/// The last stage a history solved, with what it was solved for: the explicit pair's last
/// stage is the state it accepts, which the history then observes on the output grid.
struct LastStage {
    t: f64,
    p: f64,
    /// The internal field at the nodes.
    xi: Vec<f64>,
    sol: Solution,
}

/// Stages kept to extrapolate from (a quadratic in time).
const RECENT: usize = 3;

/// Chord iterations before the kept factorisation is given up for a fresh one.
const MAX_CHORD: usize = 8;

/// A contraction rate ‖step_{k+1}‖/‖step_k‖ above which the Jacobian is factorised afresh
/// (a factorisation costs less than a residual at these sizes: 2(n + 1) ≈ 20 unknowns
/// against n + 1 local inversions).
const POOR_RATE: f64 = 0.1;

/// Work counters of the stage equilibria of a history.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ChordStats {
    /// Stage equilibria solved by the chord iteration (the observations of a history among
    /// them).
    pub stages: usize,
    /// Chord iterations (each one residual and one solve with the kept factors).
    pub iterations: usize,
    /// Fresh factorisations inside the chord iteration.
    pub refactorisations: usize,
    /// Stages solved by Newton from the prediction where the chord did not converge.
    pub newton: usize,
    /// Fresh solves (degree by the tail; the first, and where Newton did not converge).
    pub fresh: usize,
    /// Stages collocation did not solve (they shot).
    pub shot: usize,
    /// Of the `stages`, observations of the last stage itself (same time, pressure and
    /// internal field), which took its solution as it was, without an iteration.
    pub repeated: usize,
    /// Folds by the extended system from the last fold, by its scan, and shot.
    pub folds_near: usize,
    pub folds_scanned: usize,
    pub folds_shot: usize,
}

impl Chord {
    /// The prediction at time `t`: the quadratic through the kept stages with distinct
    /// times (a kept stage at `t` itself is taken as it is).
    fn predict(&self, t: f64) -> Vec<f64> {
        if let Some((_, u)) = self.recent.iter().rev().find(|(s, _)| *s == t) {
            return u.clone();
        }
        let mut pts: Vec<&(f64, Vec<f64>)> = Vec::new();
        for r in self.recent.iter().rev() {
            if pts.iter().all(|p| p.0 != r.0) {
                pts.push(r);
            }
        }
        let times: Vec<f64> = pts.iter().map(|p| p.0).collect();
        let mut out = vec![0.0; pts[0].1.len()];
        for (l, (_, u)) in lagrange_weights(&times, t).into_iter().zip(pts) {
            for (o, x) in out.iter_mut().zip(u) {
                *o += l * x;
            }
        }
        out
    }

    /// Keeps the solution `u` of the stage at time `t`.
    fn keep(&mut self, t: f64, u: Vec<f64>) {
        self.recent.retain(|(s, _)| *s != t);
        self.recent.push((t, u));
        if self.recent.len() > RECENT {
            self.recent.remove(0);
        }
    }
}

impl<M: MagnetTerm, F: InternalState> Collocation<'_, M, F> {
    /// The stage equilibrium at pressure `p > 0` and time `t` under this collocation's
    /// internal field, on the stable branch, with fields on `grid`; `chord` is what the
    /// history keeps between stages (none before the first). `None` if neither the chord
    /// iteration nor a fresh solve converges to the stable branch (the caller then shoots).
    pub(crate) fn stage_equilibrium(
        &self,
        p: f64,
        t: f64,
        chord: &mut Option<Chord>,
        stats: &mut ChordStats,
        grid: &[f64],
    ) -> Option<Equilibrium> {
        let last = chord.as_ref().and_then(|ch| ch.last.as_ref());
        if let Some(l) = last.filter(|l| self.is_stage(l, t, p)) {
            stats.stages += 1;
            stats.repeated += 1;
            return self.state(&l.sol, p, grid);
        }
        let sol = self.stage_solution(p, t, chord, stats)?;
        self.state(&sol, p, grid)
    }

    /// Whether `last` was solved for this very problem: the time, the pressure and the
    /// internal field at its nodes to the bit.
    fn is_stage(&self, last: &LastStage, t: f64, p: f64) -> bool {
        last.t == t && last.p == p && *self.nodal_field(&last.sol.basis) == last.xi[..]
    }

    /// What a stage of a history needs of [`Self::stage_equilibrium`]: the pole stretch and
    /// the stretches at `radii`, without heights, volume or fields. At a radius that is a
    /// collocation node (the creep nodes are the nodes of the same or a nested degree) the
    /// node's own inversion serves; elsewhere (a, b) are interpolated and inverted from the
    /// nearest node's linearised λ1.
    pub(crate) fn stage_stretches(
        &self,
        p: f64,
        t: f64,
        chord: &mut Option<Chord>,
        stats: &mut ChordStats,
        radii: &[f64],
    ) -> Option<(f64, Vec<Stretch>)> {
        let sol = self.stage_solution(p, t, chord, stats)?;
        let basis = &sol.basis;
        let m = basis.len();
        let mut both = Vec::new();
        let mut xi = vec![1.0; self.meridian.field.len()];
        let mut stretch = Vec::with_capacity(radii.len());
        for &radius in radii {
            let s = radius * radius;
            let nearest = (0..m)
                .min_by(|&i, &j| (basis.s[i] - s).abs().total_cmp(&(basis.s[j] - s).abs()))?;
            let node = &sol.points[nearest];
            if basis.radius[nearest] == radius {
                stretch.push(node.local.stretch());
                continue;
            }
            if both.is_empty() {
                both = (0..m).flat_map(|j| [sol.u[j], sol.u[m + j]]).collect();
            }
            let mut v = [0.0; 2];
            basis.nodes.interpolate(&both, 2, radius, &mut v);
            self.meridian.field.at(radius, &mut xi);
            let bb = -0.5 * p * radius * v[0] * v[0];
            let guess = node.guess(v[0], v[1], p);
            let loc = invert(self.meridian.membrane, v[0], &xi, v[1], bb, guess)?;
            stretch.push(loc.stretch());
        }
        let l0 = sol.u[0];
        if let Some(ch) = chord.as_mut() {
            ch.last = Some(LastStage {
                t,
                p,
                xi: self.nodal_field(&sol.basis).to_vec(),
                sol,
            });
        }
        Some((l0, stretch))
    }

    /// The converged solution of [`Self::stage_equilibrium`].
    fn stage_solution(
        &self,
        p: f64,
        t: f64,
        chord: &mut Option<Chord>,
        stats: &mut ChordStats,
    ) -> Option<Solution> {
        if !(p > 0.0 && p.is_finite() && self.applies()) {
            return None;
        }
        let k = self.meridian.prestretch;
        if let Some(ch) = chord.as_mut() {
            let starts = [ch.predict(t), ch.recent.last().map(|r| r.1.clone())?];
            for u in &starts {
                if let Some(sol) = self.chord_newton(ch, u.clone(), p, stats) {
                    stats.stages += 1;
                    ch.keep(t, sol.u.clone());
                    return Some(sol);
                }
            }
            // Close to a fold the chord may not contract: Newton from the prediction (a
            // cap would be far from the stable state there).
            stats.newton += 1;
            let stable =
                |s: &Solution| s.dl0_dp > 0.0 && s.u[0] > k && Self::tail(s) <= TAIL * self.tol;
            if let Some(sol) = self
                .newton(ch.basis.clone(), starts[0].clone(), p)
                .filter(stable)
            {
                ch.lu = Lu::new(self.jacobian(&sol.basis, &sol.points), 2 * sol.basis.len())?;
                ch.keep(t, sol.u.clone());
                return Some(sol);
            }
        }
        stats.fresh += 1;
        let hint = chord
            .as_ref()
            .and_then(|c| c.recent.last())
            .map(|r| r.1[0])
            .filter(|l0| *l0 > k);
        let sol = self.solve(p, None, hint)?;
        let lu = Lu::new(self.jacobian(&sol.basis, &sol.points), 2 * sol.basis.len())?;
        let mut kept = Chord {
            basis: sol.basis.clone(),
            lu,
            recent: chord.take().map(|c| c.recent).unwrap_or_default(),
            last: None,
        };
        // Solutions of another degree do not predict this one's.
        kept.recent.retain(|r| r.1.len() == sol.u.len());
        kept.keep(t, sol.u.clone());
        *chord = Some(kept);
        Some(sol)
    }

    /// The chord iteration u ← u − J̃⁻¹ F(u) from `u` with the kept factors J̃ (factorised
    /// afresh once if it contracts poorly); the converged solution if it meets the tail and
    /// lies on the stable branch.
    fn chord_newton(
        &self,
        ch: &mut Chord,
        mut u: Vec<f64>,
        p: f64,
        stats: &mut ChordStats,
    ) -> Option<Solution> {
        let k = self.meridian.prestretch;
        let norm = |r: &[f64]| r.iter().fold(0.0_f64, |n, x| n.max(x.abs()));
        // A linearly converging iteration leaves an error rate/(1 − rate) times its last
        // step: that must be below 1e-2 tol (the solution's own error is at most a tenth of
        // the tolerance, and the stages' tolerance a tenth of the history's).
        let bar = 1e-2 * self.tol;
        let mut pts = self.points(&ch.basis, &u, p, None)?;
        let mut spare = Vec::with_capacity(pts.len());
        let mut last: Option<f64> = None;
        let mut refactorised = false;
        let mut res = self.residual(&ch.basis, &u, &pts);
        for _ in 0..MAX_CHORD {
            stats.iterations += 1;
            let step = ch.lu.solve(&res);
            let size = norm(&step);
            let rate = last.map(|l| size / l.max(1e-300));
            if let Some(r) = rate
                && r > POOR_RATE
            {
                if refactorised {
                    return None;
                }
                // The kept Jacobian is too far from this state's: factorise it afresh.
                stats.refactorisations += 1;
                ch.lu = Lu::new(self.jacobian(&ch.basis, &pts), 2 * ch.basis.len())?;
                refactorised = true;
                last = None;
                continue;
            }
            u.iter_mut().zip(&step).for_each(|(u, d)| *u -= d);
            // The new states into the spare buffer, the old ones their guesses.
            self.points_into(&ch.basis, &u, p, Some(&pts), false, &mut spare)?;
            std::mem::swap(&mut pts, &mut spare);
            res = self.residual(&ch.basis, &u, &pts);
            // Before the stage has measured its own rate, the error after the step is only
            // known to be below the step (a rate carried from a converged stage says nothing
            // about a far prediction: trusting it accepted a stage 1.6e-4 off at 1e-4).
            let converged = match rate {
                Some(r) => size * r / (1.0 - r) <= bar,
                None => size <= bar,
            };
            if converged {
                let mut rp = vec![0.0; u.len()];
                let m = ch.basis.len();
                for j in 0..m {
                    rp[j] = pts[j].f_p[0];
                    if j > 0 {
                        rp[m + j] = pts[j].f_p[1];
                    }
                }
                let sol = Solution {
                    basis: ch.basis.clone(),
                    dl0_dp: ch.lu.solve(&rp)[0],
                    u,
                    points: pts,
                };
                let stable = sol.dl0_dp > 0.0 && sol.u[0] > k;
                return (stable && Self::tail(&sol) <= TAIL * self.tol).then_some(sol);
            }
            last = Some(size);
        }
        None
    }
}
