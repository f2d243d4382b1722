//! The default creep method: the dashpot stretches advanced in time with the equilibrium re-solved at
//! every stage (docs/model.md §5), and the instability located where the limit pressure of the
//! current branch falls to the applied pressure (docs/model.md §6).
//!
//! The default method ([`crate::Method::Adaptive`]):
//! - ξ on Chebyshev nodes in R² ([`crate::radial`]), their number chosen for the tolerance
//!   from the decay of the Chebyshev coefficients of the initial creep rate;
//! - the Dormand–Prince 5(4) pair in time with error control on ξ, stopping exactly at the
//!   requested outputs and at the breakpoints of the loading programs;
//! - every stage solves the equilibrium by Newton shooting warm-started from the last stage;
//! - after every accepted step the limit pressure of the current branch (fixed ξ) is found
//!   near the previous one; when it falls to the applied pressure, the crossing time t_c is
//!   found by Brent's method on single steps from the last accepted state, so t_c is located
//!   to the tolerance, not to a time step.


use hmem_physics::{MagnetTerm, Material, Membrane, Stretch};

use crate::error::SolverError;
use crate::history::{History, HistorySpec, HistoryStats, Instability, membrane_at};
use crate::internal::InternalState;
use crate::meridian::Meridian;
use crate::radial::{NodalField, Nodes};
use crate::rk::{A, C, E};
use crate::roots::brent_root;
use crate::shooting::Shooting;
use crate::solution::{Equilibrium, LimitPoint};

/// The value at `x` of the polynomial through the last (up to three) points `(x_i, y_i)`
/// (Lagrange form; the points have distinct `x_i`).
fn extrapolate(points: &[(f64, f64)], x: f64) -> f64 {
    let pts = &points[points.len().saturating_sub(3)..];
    let mut sum = 0.0;
    for (i, &(xi, yi)) in pts.iter().enumerate() {
        let mut w = 1.0;
        for (j, &(xj, _)) in pts.iter().enumerate() {
            if i != j {
                w *= (x - xj) / (xi - xj);
            }
        }
        sum += w * yi;
    }
    sum
}

/// The creep problem for one magnet type.
pub(crate) struct Creep<'a, M: MagnetTerm> {
    pub prestretch: f64,
    pub material: &'a Material,
    pub magnet: M,
    pub spec: &'a HistorySpec,
    pub tol: f64,
    pub grid: &'a [f64],
    /// The second derivatives of the last fold found, reused by the next fold search.
    pub fold_jacobian: std::cell::Cell<Option<(f64, f64)>>,
    /// The last fold observed, where a stage that must bracket its equilibrium looks for
    /// the current one.
    pub last_fold: std::cell::Cell<Option<LimitPoint>>,
}

/// One stage: the equilibrium under given ξ and its creep rate at the nodes.
struct Stage {
    pole_stretch: f64,
    rate: Vec<f64>,
}

/// Tolerance of the equilibria inside the time stepper relative to the history's own.
const EQUILIBRIUM_TOL: f64 = 0.1;

impl<M: MagnetTerm> Creep<'_, M> {
    fn membrane(&self, t: f64) -> Membrane<M> {
        membrane_at(self.material, self.magnet, self.spec, t)
    }

    fn width(&self) -> usize {
        self.material.n_internal()
    }

    /// Runs `f` with the membrane at time `t`, the ξ field on `nodes` and the equilibrium
    /// solver built on them (the set-up every stage, observation and fold search shares).
    fn with_shooting<R>(
        &self,
        t: f64,
        nodes: &Nodes,
        xi: &[f64],
        f: impl FnOnce(
            &Membrane<M>,
            &NodalField<'_>,
            &Shooting<'_, M, NodalField<'_>>,
        ) -> Result<R, SolverError>,
    ) -> Result<R, SolverError> {
        let m = self.membrane(t);
        let field = NodalField {
            nodes,
            values: xi,
            width: self.width(),
        };
        let mut s = Shooting::new(
            Meridian {
                membrane: &m,
                field: &field,
                prestretch: self.prestretch,
            },
            EQUILIBRIUM_TOL * self.tol,
        )?;
        s.near_fold = self.last_fold.get();
        f(&m, &field, &s)
    }

    /// Equilibrium at time `t` under nodal ξ, and the creep rates it drives.
    fn stage(
        &self,
        t: f64,
        nodes: &Nodes,
        xi: &[f64],
        hint: Option<f64>,
        stats: &mut HistoryStats,
    ) -> Result<Stage, SolverError> {
        stats.equilibria += 1;
        self.with_shooting(t, nodes, xi, |m, _, s| {
            let p = self.spec.pressure.value(t);
            let eq = s.equilibrium_at(p, None, hint, &nodes.radius)?;
            let l0 = eq.pole_stretch;
            let f = &eq.fields;
            if f.radius.len() != nodes.len() {
                return Err(SolverError::HistoryStalled {
                    time: t,
                    reason: "the membrane left the tensile domain at some radius (a compressed or \
                             non-convex point: an opposing zhao2019 or yan2023 field stronger \
                             than the tension); membrane theory has no equilibrium there"
                        .into(),
                });
            }
            let w = self.width();
            let mut rate = vec![0.0; xi.len()];
            for j in 0..nodes.len() {
                let st = Stretch::new(f.lambda1[j], f.lambda2[j], f.phi[j]);
                m.internal_rate(&st, &xi[j * w..(j + 1) * w], &mut rate[j * w..(j + 1) * w]);
            }
            Ok(Stage {
                pole_stretch: l0,
                rate,
            })
        })
    }

    /// The equilibrium at `t` on the output grid, its limit point and the least dissipation.
    fn observe(
        &self,
        t: f64,
        nodes: &Nodes,
        xi: &[f64],
        l0: f64,
        near: Option<&LimitPoint>,
    ) -> Result<(Equilibrium, LimitPoint, f64), SolverError> {
        self.with_shooting(t, nodes, xi, |m, field, s| {
            let p = self.spec.pressure.value(t);
            let eq = s.state(l0, p, self.grid)?;
            let limit = s.limit_point_tracked(near, Some(l0), &self.fold_jacobian)?;
            self.last_fold.set(Some(limit));
            // The least dissipation over the output grid, with ξ interpolated there.
            let f = &eq.fields;
            let mut xi_at = vec![1.0; self.width()];
            let min_d = (0..f.radius.len())
                .map(|j| {
                    field.at(f.radius[j], &mut xi_at);
                    let st = Stretch::new(f.lambda1[j], f.lambda2[j], f.phi[j]);
                    m.dissipation_rate(&st, &xi_at)
                })
                .fold(f64::INFINITY, f64::min);
            Ok((eq, limit, min_d))
        })
    }

    /// The fold state at `t` under ξ (where the instability is reported).
    fn fold(
        &self,
        t: f64,
        nodes: &Nodes,
        xi: &[f64],
        near: Option<&LimitPoint>,
        stable: Option<f64>,
    ) -> Result<(Equilibrium, LimitPoint), SolverError> {
        self.with_shooting(t, nodes, xi, |_, _, s| {
            let limit = s.limit_point_tracked(near, stable, &self.fold_jacobian)?;
            Ok((
                s.state(limit.pole_stretch, limit.pressure, self.grid)?,
                limit,
            ))
        })
    }

    /// Chooses the number of Chebyshev intervals: the smallest N in 8, 12, 16, … 96 whose
    /// last two coefficients of the initial creep rate are below the tolerance relative to
    /// the largest one.
    fn choose_nodes(&self, stats: &mut HistoryStats) -> Result<Nodes, SolverError> {
        let w = self.width();
        let mut hint = None;
        let mut n = 8;
        loop {
            let nodes = Nodes::new(n);
            let xi = vec![1.0; nodes.len() * w];
            let st = self.stage(0.0, &nodes, &xi, hint, stats)?;
            hint = Some(st.pole_stretch);
            let mut ok = true;
            for c in 0..w {
                let vals: Vec<f64> = (0..nodes.len()).map(|j| st.rate[j * w + c]).collect();
                let coef = nodes.coefficients(&vals);
                let big = coef.iter().fold(0.0f64, |a, b| a.max(b.abs())).max(1e-300);
                let tail = coef[coef.len() - 1].abs().max(coef[coef.len() - 2].abs());
                ok &= tail <= 0.1 * self.tol * big;
            }
            if ok || n >= 96 {
                return Ok(nodes);
            }
            n += if n < 16 { 4 } else { 8 };
        }
    }

    /// One Dormand–Prince step of size `h` from (t, ξ): the new ξ, its error estimate and
    /// the stage at the new point.
    fn step(
        &self,
        t: f64,
        h: f64,
        nodes: &Nodes,
        xi: &[f64],
        first: &Stage,
        stats: &mut HistoryStats,
    ) -> Result<(Vec<f64>, f64, Stage), SolverError> {
        let n = xi.len();
        let mut k: Vec<Vec<f64>> = Vec::with_capacity(7);
        k.push(first.rate.clone());
        // λ0 at the times solved so far in this step: each stage's Newton starts from their
        // extrapolation to its time, which usually leaves a single shot to converge.
        let mut known: Vec<(f64, f64)> = vec![(0.0, first.pole_stretch)];
        let mut last = None;
        for s in 1..7 {
            let hint = Some(extrapolate(&known, C[s] * h));
            let mut y = xi.to_vec();
            for (j, kj) in k.iter().enumerate() {
                let a = A[s][j];
                if a != 0.0 {
                    for i in 0..n {
                        y[i] += h * a * kj[i];
                    }
                }
            }
            let st = self.stage(t + C[s] * h, nodes, &y, hint, stats)?;
            if known.iter().all(|&(c, _)| c != C[s] * h) {
                known.push((C[s] * h, st.pole_stretch));
            }
            k.push(st.rate.clone());
            if s == 6 {
                last = Some((y, st));
            }
        }
        let (ynew, st) = last.ok_or(SolverError::HistoryStalled {
            time: t,
            reason: "internal: no final stage".into(),
        })?;
        let mut err: f64 = 0.0;
        for i in 0..n {
            let e: f64 = (0..7).map(|j| E[j] * k[j][i]).sum();
            let sc = self.tol * (1.0 + xi[i].abs().max(ynew[i].abs()));
            err = err.max((h * e / sc).abs());
        }
        Ok((ynew, err, st))
    }

    pub(crate) fn run(&self, progress: &mut dyn FnMut(f64)) -> Result<History, SolverError> {
        let mut stats = HistoryStats::default();
        let spec = self.spec;
        let w = self.width();
        let mut history = History::new();
        // t = 0: the unrelaxed membrane. Above its limit pressure the history ends at once.
        let nodes0 = Nodes::new(8);
        let xi0 = vec![1.0; nodes0.len() * w];
        let (eq0, limit0) = {
            let first = self.stage(0.0, &nodes0, &xi0, None, &mut stats);
            match first {
                Err(SolverError::AboveLimitPressure { .. }) => {
                    let (state, _) = self.fold(0.0, &nodes0, &xi0, None, None)?;
                    history.instability = Some(Instability { time: 0.0, state });
                    history.stats = stats;
                    return Ok(history);
                }
                Err(e) => return Err(e),
                Ok(st) => {
                    let (eq, limit, _) = self.observe(0.0, &nodes0, &xi0, st.pole_stretch, None)?;
                    (eq, limit)
                }
            }
        };
        let nodes = if w == 0 {
            nodes0
        } else {
            self.choose_nodes(&mut stats)?
        };
        stats.radial_nodes = nodes.len();
        let mut xi = vec![1.0; nodes.len() * w];
        let mut t = 0.0;
        let mut stage = self.stage(0.0, &nodes, &xi, Some(eq0.pole_stretch), &mut stats)?;
        let mut limit = limit0;
        self.record(&mut history, 0.0, &eq0, &limit, 0.0);
        // Stops: outputs and program breakpoints inside (0, end], then end.
        let mut stops: Vec<f64> = spec
            .outputs
            .iter()
            .copied()
            .chain(spec.pressure.breakpoints())
            .chain(
                spec.coupling
                    .iter()
                    .flat_map(|c| c.breakpoints().collect::<Vec<_>>()),
            )
            .filter(|&s| s > 0.0 && s < spec.end)
            .collect();
        stops.push(spec.end);
        stops.sort_by(f64::total_cmp);
        stops.dedup();
        let tau = self
            .material
            .branches()
            .iter()
            .map(|b| b.relaxation_time)
            .fold(f64::INFINITY, f64::min);
        let mut h = if tau.is_finite() {
            0.05 * tau * self.tol.powf(0.2)
        } else {
            spec.end
        };
        let mut stop = 0;
        // Estimated t_c once the fold is in sight. Near t_c, λ0(t) has a square-root
        // singularity, so a step across it is only O(τ^1.5) accurate: the stepper closes in
        // (at most half the remaining distance per step) until τ^1.5 is below the tolerance,
        // then locates t_c inside the last interval.
        let mut fold_at: Option<f64> = None;
        let close = self.tol.powf(2.0 / 3.0);
        while t < spec.end {
            progress(t);
            if let Some(tc) = fold_at.filter(|_| w > 0) {
                let remaining = (tc - t).max(0.0);
                if remaining <= close * t.max(1.0) {
                    let span = (3.0 * remaining).max(close * t.max(1.0));
                    if self.locate(
                        &mut history,
                        t,
                        span,
                        &nodes,
                        &xi,
                        &stage,
                        &limit,
                        &mut stats,
                    )? {
                        break;
                    }
                    fold_at = None;
                } else {
                    h = h.min(0.5 * remaining);
                }
            }
            let target = stops[stop];
            let hit = t + h >= target - 1e-12 * target.max(1.0);
            let hs = if hit { target - t } else { h };
            if w == 0 {
                // Nothing creeps: the state follows the loading program, linear between stops.
                // Where P(t) overtakes the limit pressure, t_c is located inside the segment.
                let (t0, l0_prev) = (t, stage.pole_stretch);
                t = target;
                stop += 1;
                let st = self.stage(t, &nodes, &xi, Some(l0_prev), &mut stats);
                let folded = match &st {
                    Ok(_) => false,
                    Err(SolverError::AboveLimitPressure { .. }) => true,
                    Err(e) => return Err(e.clone()),
                };
                let (eq, lim, d) = match st {
                    Ok(st) => {
                        stage = st;
                        self.observe(t, &nodes, &xi, stage.pole_stretch, Some(&limit))?
                    }
                    Err(_) => (
                        self.fold(t, &nodes, &xi, Some(&limit), Some(l0_prev))?.0,
                        limit,
                        0.0,
                    ),
                };
                if folded || lim.pressure < spec.pressure.value(t) {
                    let margin = |tau: f64| {
                        self.fold(t0 + tau, &nodes, &xi, Some(&limit), Some(l0_prev))
                            .map_or(-1.0, |(_, l)| l.pressure - spec.pressure.value(t0 + tau))
                    };
                    let (f0, f1) = (margin(0.0), margin(t - t0));
                    let tau = brent_root(
                        margin,
                        0.0,
                        f0,
                        t - t0,
                        f1.min(0.0),
                        self.tol * t.max(1.0),
                        0.0,
                        100,
                    )
                    .map_or(t - t0, |(x, _)| x);
                    let (state, _) =
                        self.fold(t0 + tau, &nodes, &xi, Some(&limit), Some(l0_prev))?;
                    history.instability = Some(Instability {
                        time: t0 + tau,
                        state,
                    });
                    break;
                }
                limit = lim;
                stats.steps += 1;
                self.record(&mut history, t, &eq, &limit, d);
                continue;
            }
            let attempt = self.step(t, hs, &nodes, &xi, &stage, &mut stats);
            let (ynew, err, st) = match attempt {
                Ok(r) => r,
                Err(
                    SolverError::AboveLimitPressure { .. }
                    | SolverError::NoConvergence { .. }
                    | SolverError::NoPressure { .. }
                    | SolverError::NoLimitPoint { .. }
                    | SolverError::Shot { .. },
                ) => {
                    // A stage found no equilibrium: the fold lies within this step.
                    stats.rejected += 1;
                    fold_at = Some(fold_at.map_or(t + 0.5 * hs, |f: f64| f.min(t + 0.5 * hs)));
                    h = 0.5 * hs;
                    continue;
                }
                Err(e) => return Err(e),
            };
            if !(err <= 1.0) {
                stats.rejected += 1;
                h = hs * (0.9 * err.powf(-0.2)).clamp(0.1, 0.9);
                continue;
            }
            let tn = if hit { target } else { t + hs };
            let (eq, lim, d) = match self.observe(tn, &nodes, &ynew, st.pole_stretch, Some(&limit))
            {
                Ok(o) => o,
                Err(_) => {
                    stats.rejected += 1;
                    h = 0.5 * hs;
                    continue;
                }
            };
            let margin_old = limit.pressure - spec.pressure.value(t);
            let margin_new = lim.pressure - spec.pressure.value(tn);
            if margin_new <= 0.0 {
                // The branch folded within this step: aim short of the crossing.
                stats.rejected += 1;
                fold_at = Some(t + hs * margin_old / (margin_old - margin_new));
                h = 0.5 * hs;
                continue;
            }
            if fold_at.is_some() || margin_new < 0.05 * spec.pressure.value(tn).abs() {
                // Extrapolate the margin linearly to its zero (P_lim(t) is smooth at t_c).
                if margin_old > margin_new {
                    fold_at = Some(tn + margin_new * (tn - t) / (margin_old - margin_new));
                }
            }
            stats.steps += 1;
            let fac = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            h = if hit { h.max(hs) } else { hs * fac };
            t = tn;
            xi = ynew;
            stage = st;
            limit = lim;
            self.record(&mut history, t, &eq, &limit, d);
            if hit {
                stop += 1;
            }
        }
        history.stats = stats;
        Ok(history)
    }

    fn record(&self, history: &mut History, t: f64, eq: &Equilibrium, limit: &LimitPoint, d: f64) {
        let is_output = self
            .spec
            .outputs
            .iter()
            .any(|&o| (o - t).abs() <= 1e-12 * o.abs().max(1.0));
        history.record(t, eq, Some(limit.pressure), Some(d), is_output);
    }

    /// Locates t_c in (t, t + h]: the root of P_lim(τ) − P(t + τ) where ξ(t + τ) is one
    /// Dormand–Prince step of size τ from the accepted state. A step whose stages find no
    /// equilibrium counts as folded. Returns false if the branch has not folded by t + h
    /// (the caller's failure had another cause).
    #[allow(clippy::too_many_arguments)]
    fn locate(
        &self,
        history: &mut History,
        t: f64,
        h: f64,
        nodes: &Nodes,
        xi: &[f64],
        stage: &Stage,
        limit: &LimitPoint,
        stats: &mut HistoryStats,
    ) -> Result<bool, SolverError> {
        let stats = std::cell::RefCell::new(stats);
        let margin = |tau: f64| -> Option<f64> {
            let mut st = stats.borrow_mut();
            let (y, _, _) = self.step(t, tau, nodes, xi, stage, &mut st).ok()?;
            let (_, lim) = self
                .fold(t + tau, nodes, &y, Some(limit), Some(stage.pole_stretch))
                .ok()?;
            Some(lim.pressure - self.spec.pressure.value(t + tau))
        };
        let xtol = self.tol * (t + h).max(1.0);
        let (mut lo, mut flo) = (0.0, limit.pressure - self.spec.pressure.value(t));
        let mut hi = h;
        let mut fhi = match margin(hi) {
            Some(f) if f > 0.0 => return Ok(false),
            other => other,
        };
        // Bisect while the upper end cannot be evaluated.
        while fhi.is_none() && hi - lo > xtol {
            let mid = 0.5 * (lo + hi);
            match margin(mid) {
                Some(f) if f > 0.0 => (lo, flo) = (mid, f),
                Some(f) => (hi, fhi) = (mid, Some(f)),
                None => hi = mid,
            }
        }
        let last_unfolded = std::cell::Cell::new(lo);
        let tau = match fhi {
            Some(fh) => brent_root(
                |tau| {
                    let f = margin(tau).unwrap_or(-flo.abs());
                    if f > 0.0 && tau > last_unfolded.get() {
                        last_unfolded.set(tau);
                    }
                    f
                },
                lo,
                flo,
                hi,
                fh,
                xtol,
                0.0,
                100,
            )
            .map_or(hi, |(x, _)| x),
            None => 0.5 * (lo + hi),
        };
        let tc = t + tau;
        // The fold state is taken at the last time known to be in equilibrium (within the
        // tolerance of t_c).
        let tau_state = last_unfolded.get().max(lo);
        let mut st = stats.borrow_mut();
        let y = if tau_state > 0.0 {
            self.step(t, tau_state, nodes, xi, stage, &mut st)?.0
        } else {
            xi.to_vec()
        };
        let (state, _) = self.fold(
            t + tau_state,
            nodes,
            &y,
            Some(limit),
            Some(stage.pole_stretch),
        )?;
        history.instability = Some(Instability { time: tc, state });
        Ok(true)
    }
}
