//! The watch on the fold (docs/model.md §6): the instability time t_c predicted from the
//! margin P_lim − P of the accepted steps, the approach to it, and its location.
//!
//! Near t_c, λ0(t) has a square-root singularity, so a step across it is only O(τ^1.5)
//! accurate: the stepper closes in (at most half the remaining distance per step) until
//! τ^1.5 is below the tolerance (τ below close = tol^(2/3), relative to t), then hands over to
//! [`AdaptiveRun::locate`], which finds t_c inside the last interval by Brent's method on
//! single steps from the last accepted state.

use std::cell::{Cell, RefCell};

use hmem_physics::MagnetTerm;

use super::AdaptiveRun;
use crate::error::{ErrorKind, SolverError};
use crate::history::Instability;
use crate::number::Number;
use crate::roots::brent_root;

/// The predicted t_c, once the fold is in sight.
pub(super) struct FoldWatch {
    fold_at: Option<f64>,
    /// tol^(2/3): how close (relative to t) the stepper gets before it locates t_c.
    close: f64,
}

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
    pub fn new(tol: f64) -> Self {
        Self {
            fold_at: None,
            close: tol.powf(2.0 / 3.0),
        }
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
        if (self.fold_at.is_some() || after < 0.05 * pressure.abs()) && before > after {
            self.fold_at = Some(tn + after * (tn - t) / (before - after));
        }
        false
    }
}

/// How far (relative) the limit pressure at a located t_c may stand above the load: at a
/// fold they meet to within the tolerance of t_c times their rate of change, far below this.
const FOLD_GAP: f64 = 1e-3;

impl<M: MagnetTerm> AdaptiveRun<'_, '_, M> {
    /// Locates t_c in (t, t + span]: the root of P_lim(τ) − P(t + τ) where ξ(t + τ) is one
    /// Dormand–Prince step of size τ from the accepted state. A step whose stages find no
    /// equilibrium counts as folded. Returns `None` if the branch has not folded by
    /// t + span (the failure that predicted the fold had another cause).
    pub(super) fn locate(&mut self, span: f64) -> Result<Option<Box<Instability>>, SolverError> {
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
        let xtol = method.tol * (t + span).max(1.0);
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
