//! The watch on the fold (docs/model.md §6): the instability time t_c predicted from the
//! margin P_lim − P of the accepted steps, the approach to it, and its location.
//!
//! Near t_c, λ0(t) has a square-root singularity, so a step across it is only O(τ^1.5)
//! accurate: the stepper closes in (at most half the remaining distance per step) until
//! τ^1.5 is below the tolerance (τ below close = tol^(2/3), relative to t), then hands over to
//! [`AdaptiveRun::locate`]. There t is a smooth function of σ = √margin with dt/dσ = 0 at the
//! fold (docs/model.md §6, "Locating t_c"), so t_c is the value at σ = 0 of the fit of t(σ)
//! through the margins of the last accepted steps, checked by the one step to the fold state
//! that the history reports anyway; where the check fails, t_c is found by Brent's method on
//! single steps from the last accepted state.

use std::cell::{Cell, RefCell};

use hmem_physics::MagnetTerm;

use super::AdaptiveRun;
use crate::dense::Lu;
use crate::error::{ErrorKind, SolverError};
use crate::history::Instability;
use crate::number::Number;
use crate::roots::brent_root;

/// The predicted t_c, once the fold is in sight.
pub(super) struct FoldWatch {
    fold_at: Option<f64>,
    /// tol^(2/3): how close (relative to t) the stepper gets before it locates t_c.
    close: f64,
    /// (time, margin) of the last accepted states while the margin falls, newest last, at
    /// most [`FIT_POINTS`]; only since the last stop (a program's breakpoint would put a
    /// kink in t(σ)).
    falling: Vec<(f64, f64)>,
    /// The end of the history: a fold predicted after it asks nothing of the steps.
    end: f64,
    /// The condition of t_c in the limit pressure at the last accepted state (at least 1).
    condition: f64,
}

/// The accepted margins the fit of t(σ) goes through: a quartic in σ without its linear
/// term, so its error is O(σ⁵) = O((t_c − t)^2.5), where a step across t_c errs by O(τ^1.5).
const FIT_POINTS: usize = 4;

/// What the watch says at the start of a step.
pub(super) enum Approach {
    /// No fold in sight.
    Far,
    /// The fold is predicted ahead: the step is at most `max_step`, half the way there.
    Closing { max_step: f64 },
    /// The fold is close: locate t_c within `span` of the current time.
    Locate { span: f64 },
}

/// Whether a failed step means that the fold lies within it: a stage found no equilibrium
/// on the branch or did not converge. Invalid input and the loss of a tension state are
/// not the fold; they end the history as errors.
pub(super) fn fold_within(e: &SolverError) -> bool {
    matches!(e.kind(), ErrorKind::NoEquilibrium | ErrorKind::NotConverged)
}

impl FoldWatch {
    pub fn new(tol: f64, end: f64) -> Self {
        Self {
            fold_at: None,
            close: tol.powf(2.0 / 3.0),
            falling: Vec::new(),
            end,
            condition: 1.0,
        }
    }

    /// How much more accurate than the tolerance the steps must be for t_c to be located
    /// to it (docs/model.md §6, "The condition of t_c"): P_lim / (|dm/dt| t_c) for the
    /// linear prediction t_c = t + m/|dm/dt| of a falling margin, where that lies within
    /// the history; 1 otherwise, and at most [`MAX_CONDITION`].
    pub fn condition(&self) -> f64 {
        self.condition
    }

    /// A stop was passed: the margins before it are not fitted across it.
    pub fn passed_stop(&mut self) {
        self.falling.clear();
    }

    /// t_c from the fit of t(σ) through the kept margins and `extra` (a margin found after
    /// them), if there are at least two.
    fn extrapolated(&self, extra: Option<(f64, f64)>) -> Option<f64> {
        let mut points = self.falling.clone();
        points.extend(extra);
        let newest = &points[points.len().saturating_sub(FIT_POINTS)..];
        fold_time(newest)
    }

    /// At time `t`: how far the predicted t_c is, and so what the next step does.
    pub fn approach(&self, t: f64) -> Approach {
        let Some(tc) = self.fold_at else {
            return Approach::Far;
        };
        let remaining = (tc - t).max(0.0);
        let near = self.close * t.max(1.0);
        if remaining <= near {
            Approach::Locate {
                span: (3.0 * remaining).max(near),
            }
        } else {
            Approach::Closing {
                max_step: 0.5 * remaining,
            }
        }
    }

    /// The location found no fold: the failures that predicted it had another cause.
    pub fn dismiss(&mut self) {
        self.fold_at = None;
        self.falling.clear();
    }

    /// A stage of the step of `size` from `t` found no equilibrium: the fold is predicted
    /// half-way, or earlier if it already was.
    pub fn no_equilibrium_within(&mut self, t: f64, size: f64) {
        let half = t + 0.5 * size;
        self.fold_at = Some(self.fold_at.map_or(half, |f| f.min(half)));
    }

    /// Follows the margin over a step of `size` from `t` (margin `before`) to `tn` (margin
    /// `after`, under the pressure `pressure`), and returns whether the branch folded within
    /// the step (the step is then rejected, the fold predicted at the linear crossing). Once
    /// the fold is in sight (or the margin is below 5 % of P), t_c is the margin's linear
    /// extrapolation to zero (P_lim(t) is smooth at t_c).
    pub fn folded(
        &mut self,
        t: f64,
        size: f64,
        tn: f64,
        before: f64,
        after: f64,
        pressure: f64,
    ) -> bool {
        if after <= 0.0 {
            // The branch folded within this step: aim short of the crossing.
            self.fold_at = Some(t + size * before / (before - after));
            return true;
        }
        self.condition = condition(t, tn, before, after, after + pressure, self.end);
        if after < before {
            if self.falling.last().is_none_or(|&(s, _)| s != t) {
                self.falling.clear();
                self.falling.push((t, before));
            }
            self.falling.push((tn, after));
            if self.falling.len() > FIT_POINTS {
                self.falling.remove(0);
            }
        } else {
            self.falling.clear();
        }
        if (self.fold_at.is_some() || after < 0.05 * pressure.abs()) && before > after {
            self.fold_at = Some(tn + after * (tn - t) / (before - after));
        }
        false
    }
}

/// The largest condition the steps are tightened by: the stage equilibria are solved to a
/// tenth of the tolerance (`EQUILIBRIUM_TOL`), and a step's error held below theirs would
/// measure their noise. Beyond it t_c errs by up to condition / 10 tolerances.
const MAX_CONDITION: f64 = 1.0 / super::EQUILIBRIUM_TOL;

/// The condition of t_c in the limit pressure over a step from (t, margin `before`) to
/// (tn, `after`), the limit pressure at tn being `limit`: with the margin falling at the
/// rate r, t_c ≈ tn + after/r, and a relative error ε of the limit pressure moves it by
/// ε·limit/r, relatively ε·limit/(r t_c). 1 for a rising margin or a fold predicted after
/// `end`.
fn condition(t: f64, tn: f64, before: f64, after: f64, limit: f64, end: f64) -> f64 {
    let rate = (before - after) / (tn - t);
    if !(rate > 0.0 && after > 0.0) {
        return 1.0;
    }
    let tc = tn + after / rate;
    if !(tc <= end) {
        return 1.0;
    }
    (limit.abs() / (rate * tc)).clamp(1.0, MAX_CONDITION)
}

/// How far before the fitted t_c (in units of its tolerance) the fold state is solved: the
/// state moves by O(δ) there, its volume on creep P = 1.0 by 1.7 times the tolerance over
/// one tolerance of t_c.
const STATE_LEAD: f64 = 0.1;

/// How far (relative) the limit pressure at a located t_c may stand above the load: at a
/// fold they meet to within the tolerance of t_c times their rate of change, far below this.
const FOLD_GAP: f64 = 1e-3;

impl<M: MagnetTerm> AdaptiveRun<'_, '_, M> {
    /// Locates t_c in (t, t + span]: the root of P_lim(τ) − P(t + τ) where ξ(t + τ) is one
    /// Dormand–Prince step of size τ from the accepted state. A step whose stages find no
    /// equilibrium counts as folded. Returns `None` if the branch has not folded by
    /// t + span (the failure that predicted the fold had another cause).
    pub(super) fn locate(&mut self, span: f64) -> Result<Option<Box<Instability>>, SolverError> {
        let xtol = self.method.tol * (self.t + span).max(1.0);
        if let Some(found) = self.fitted(span, xtol)? {
            return Ok(Some(found));
        }
        let (method, t) = (self.method, self.t);
        let (nodes, xi, stage, limit) = (&self.nodes, &self.xi, &self.stage, &self.limit);
        let stepper = &self.stepper;
        let stats = RefCell::new(&mut self.stats);
        let margin = |tau: f64| -> Option<f64> {
            let mut st = stats.borrow_mut();
            let y = method
                .single_step(stepper, t, tau, nodes, xi, stage, &mut st)
                .ok()?
                .xi;
            let (_, lim) = method
                .fold(t + tau, nodes, &y, Some(limit), Some(stage.pole_stretch))
                .ok()?;
            Some(lim.pressure - method.problem.pressure(t + tau))
        };
        let now = limit.pressure - method.problem.pressure(t);
        let Some((tau, tau_state)) = crossing(margin, now, span, xtol) else {
            return Ok(None);
        };
        // The fold state is taken at the last time known to be in equilibrium (within the
        // tolerance of t_c).
        let mut st = stats.borrow_mut();
        let y = if tau_state > 0.0 {
            method
                .single_step(stepper, t, tau_state, nodes, xi, stage, &mut st)?
                .xi
        } else {
            xi.to_vec()
        };
        let (state, _) = method.fold(
            t + tau_state,
            nodes,
            &y,
            Some(limit),
            Some(stage.pole_stretch),
        )?;
        // A fold is where the limit pressure has come down to the load. Stages that fail for
        // another reason (an energy with no minimum over the fibre shear, say) count as
        // folded in `crossing` too: far below the limit pressure that is no instability but
        // a stall, and is said so.
        let load = method.problem.pressure(t + tau_state);
        if state.pressure - load > FOLD_GAP * state.pressure.abs() {
            return Err(SolverError::HistoryStalled {
                time: t + tau_state,
                reason: format!(
                    "no equilibrium just after it, although the pressure {} is below the limit \
                     pressure {} of the branch: the stages fail for another reason than a fold",
                    Number(load),
                    Number(state.pressure)
                ),
            });
        }
        Ok(Some(Box::new(Instability {
            time: t + tau,
            state: Some(state),
        })))
    }

    /// t_c as the fit of t(σ) through the falling margins, checked by the fold state a step
    /// before it (a tenth of `xtol` before): one more margin, which must be positive and
    /// move the fit by less than `xtol`. `None` where the fit does not apply (fewer than two
    /// margins, a t_c outside (t, t + span]) or the check fails: Brent's method on single
    /// steps then locates t_c.
    fn fitted(&mut self, span: f64, xtol: f64) -> Result<Option<Box<Instability>>, SolverError> {
        let (method, t) = (self.method, self.t);
        let Some(tc) = self
            .watch
            .extrapolated(None)
            .filter(|&tc| tc > t && tc <= t + span)
        else {
            return Ok(None);
        };
        let tau = tc - t - STATE_LEAD * xtol;
        if tau <= 0.0 {
            // Within the tolerance already: the fold state is this state's.
            let (state, _) = method.fold(
                t,
                &self.nodes,
                &self.xi,
                Some(&self.limit),
                Some(self.stage.pole_stretch),
            )?;
            return Ok(Some(Box::new(Instability {
                time: tc,
                state: Some(state),
            })));
        }
        let (nodes, xi, stage) = (&self.nodes, &self.xi, &self.stage);
        let step = method.single_step(&self.stepper, t, tau, nodes, xi, stage, &mut self.stats);
        let Ok(step) = step else {
            return Ok(None);
        };
        let folded = method.fold(
            t + tau,
            nodes,
            &step.xi,
            Some(&self.limit),
            Some(step.stage.pole_stretch),
        );
        let Ok((state, limit)) = folded else {
            return Ok(None);
        };
        let margin = limit.pressure - method.problem.pressure(t + tau);
        let checked = self.watch.extrapolated(Some((t + tau, margin)));
        match checked {
            Some(time) if margin >= 0.0 && (time - tc).abs() <= xtol => {
                Ok(Some(Box::new(Instability {
                    time,
                    state: Some(state),
                })))
            }
            _ => Ok(None),
        }
    }
}

/// t_c from the margins (time, margin > 0) of a falling branch, oldest first: near the fold
/// dm/dt = −A − B√m + O(m) (docs/model.md §6), so with σ = √m, dt/dσ = −2σ/(A + Bσ + …) is
/// smooth and vanishes at σ = 0. Through n points, t = t_c + Σ_{k=2}^{n} c_k σ^k; its value
/// at σ = 0 is t_c. `None` for fewer than two points or a singular fit.
fn fold_time(points: &[(f64, f64)]) -> Option<f64> {
    let n = points.len();
    let scale = points.iter().map(|p| p.1).fold(0.0, f64::max);
    let (origin, _) = *points.last()?;
    if n < 2 || !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    let mut a = vec![0.0; n * n];
    let mut t = vec![0.0; n];
    for (i, &(ti, mi)) in points.iter().enumerate() {
        let sigma = (mi / scale).sqrt();
        a[i * n] = 1.0;
        for k in 1..n {
            a[i * n + k] = sigma.powi(k as i32 + 1);
        }
        t[i] = ti - origin;
    }
    Lu::new(a, n)?.solve(&mut t);
    let tc = origin + t[0];
    tc.is_finite().then_some(tc)
}

/// The zero in (0, span] of `margin`, positive (`now`) at 0, to `xtol`; a τ where the margin
/// cannot be evaluated counts as folded. Returns the crossing and the last τ found unfolded,
/// or `None` if the margin is still positive at `span`.
fn crossing(
    margin: impl Fn(f64) -> Option<f64>,
    now: f64,
    span: f64,
    xtol: f64,
) -> Option<(f64, f64)> {
    let (mut lo, mut flo) = (0.0, now);
    let mut hi = span;
    let mut fhi = match margin(hi) {
        Some(f) if f > 0.0 => return None,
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
    let last_unfolded = Cell::new(lo);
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
    Some((tau, last_unfolded.get().max(lo)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points (t(σ), σ²) of t(σ) at the given σ, oldest (largest σ) first.
    fn sampled(t: impl Fn(f64) -> f64, sigmas: &[f64]) -> Vec<(f64, f64)> {
        sigmas.iter().map(|&s| (t(s), s * s)).collect()
    }

    #[test]
    fn the_fit_is_exact_for_its_own_form() {
        let t = |s: f64| 5.0 - 2.0 * s * s + 0.7 * s.powi(3) - 0.3 * s.powi(4);
        let pts = sampled(t, &[0.9, 0.6, 0.4, 0.25]);
        let tc = fold_time(&pts).unwrap();
        assert!((tc - 5.0).abs() < 1e-13, "{tc}");
        // Two points fit the quadratic part alone: exact without the higher terms.
        let q = sampled(|s| 5.0 - 2.0 * s * s, &[0.9, 0.4]);
        assert!((fold_time(&q).unwrap() - 5.0).abs() < 1e-14);
        assert_eq!(fold_time(&q[..1]), None);
    }

    /// The margin's own law near the fold, dm/dt = −A − B√m, integrates in σ = √m to
    /// t(σ) = t_c − (2/B) σ + (2A/B²) ln(1 + Bσ/A) (smooth at σ = 0). Through four points
    /// on the halving approach the fit's error falls as σ⁵ (2^5 per halving of σ), two
    /// points' as σ³.
    #[test]
    fn the_fit_of_the_margin_law_converges_at_its_order() {
        let (tc, a, b) = (10.0, 0.2, 0.5);
        let t = |s: f64| tc - 2.0 / b * s + 2.0 * a / (b * b) * (b * s / a).ln_1p();
        let error = |scale: f64, n: usize| {
            // Each step halves the remaining time: σ falls by √2.
            let sigmas: Vec<f64> = (0..n)
                .map(|i| scale * 0.5f64.powf(0.5 * i as f64))
                .collect();
            (fold_time(&sampled(t, &sigmas)).unwrap() - tc).abs()
        };
        for (n, order) in [(4, 5.0), (3, 4.0), (2, 3.0)] {
            let (coarse, fine) = (error(0.02, n), error(0.01, n));
            let measured = (coarse / fine).log2();
            assert!(
                (measured - order).abs() < 0.3,
                "{n} points: order {measured} (errors {coarse:e}, {fine:e})"
            );
        }
    }

    #[test]
    fn the_condition_of_t_c_is_that_of_the_linear_crossing() {
        // A margin falling from 0.5 to 0.4 over [1, 2] under P = 1 crosses at t_c = 6: an
        // error ε·1.4 of the limit pressure moves t_c by 14 ε, relatively 14/6 ε.
        let k = condition(1.0, 2.0, 0.5, 0.4, 1.4, 40.0);
        assert!((k - 1.4 / (0.1 * 6.0)).abs() < 1e-14, "{k}");
        // A crossing after the end, a rising margin, and a large condition.
        assert_eq!(condition(1.0, 2.0, 0.5, 0.4, 1.4, 5.0), 1.0);
        assert_eq!(condition(1.0, 2.0, 0.4, 0.5, 1.5, 40.0), 1.0);
        assert_eq!(condition(1.0, 2.0, 2e-4, 1e-4, 1.0001, 40.0), MAX_CONDITION);
    }

    #[test]
    fn margins_are_kept_while_they_fall_and_only_since_a_stop() {
        let mut w = FoldWatch::new(1e-6, 40.0);
        assert!(!w.folded(0.0, 1.0, 1.0, 0.5, 0.4, 1.0));
        assert!(!w.folded(1.0, 1.0, 2.0, 0.4, 0.3, 1.0));
        assert_eq!(w.falling, vec![(0.0, 0.5), (1.0, 0.4), (2.0, 0.3)]);
        let m = |t: f64| 0.3 * 0.5f64.powf(t - 2.0);
        for k in 2..6 {
            let t = k as f64;
            assert!(!w.folded(t, 1.0, t + 1.0, m(t), m(t + 1.0), 1.0));
        }
        assert_eq!(w.falling.len(), FIT_POINTS);
        assert_eq!(w.falling.last().map(|p| p.0), Some(6.0));
        // A rising margin, a stop and a dismissed fold each start the record afresh.
        w.folded(6.0, 1.0, 7.0, m(6.0), 0.05, 1.0);
        assert!(w.falling.is_empty());
        w.folded(7.0, 1.0, 8.0, 0.3, 0.2, 1.0);
        w.passed_stop();
        assert!(w.falling.is_empty());
        w.folded(8.0, 1.0, 9.0, 0.2, 0.1, 1.0);
        w.dismiss();
        assert!(w.falling.is_empty());
    }
}
