//! Step-size control of the Dormand–Prince 5(4) pair in time (docs/model.md §5): the first
//! step from the shortest relaxation time, acceptance on the error estimate of ξ, and the
//! factors by which the step shrinks after a rejection and grows after an acceptance.

use hmem_physics::Material;

/// The largest factor by which a step grows over the last.
pub(super) const MAX_GROWTH: f64 = 5.0;

/// The proposed size of the next step.
pub(super) struct StepController {
    h: f64,
    /// 1/(order of the local error estimate): 1/5 for the Dormand–Prince pair.
    exponent: f64,
}

/// One attempt: its size, and whether it ends exactly at the stop it was aimed at.
#[derive(Clone, Copy)]
pub(super) struct Attempt {
    pub size: f64,
    pub hits_stop: bool,
}

impl StepController {
    /// The first step: 0.05 τ tol^(1/5) for the shortest relaxation time τ (the whole
    /// history when nothing relaxes).
    pub fn new(material: &Material, tol: f64, end: f64) -> Self {
        let tau = material
            .branches()
            .iter()
            .map(|b| b.relaxation_time)
            .fold(f64::INFINITY, f64::min);
        let h = if tau.is_finite() {
            0.05 * tau * tol.powf(0.2)
        } else {
            end
        };
        Self { h, exponent: 0.2 }
    }

    /// The local error estimate of the integrator is O(h^order) (5 for the explicit pair, K
    /// for the stiff method of K sequences).
    pub fn set_error_order(&mut self, order: f64) {
        self.exponent = 1.0 / order;
    }

    /// The next attempt from `t`: the proposed step, or exactly up to `stop` when it gets
    /// there (to 1e-12 relative).
    pub fn attempt(&self, t: f64, stop: f64) -> Attempt {
        let hits_stop = t + self.h >= stop - 1e-12 * stop.max(1.0);
        Attempt {
            size: if hits_stop { stop - t } else { self.h },
            hits_stop,
        }
    }

    /// Caps the proposed step (on the approach to a fold).
    pub fn cap(&mut self, max_step: f64) {
        self.h = self.h.min(max_step);
    }

    /// Whether an attempt with this error estimate (relative to the tolerance) is accepted.
    pub fn accepts(err: f64) -> bool {
        err <= 1.0
    }

    /// The attempt's error was too large: the next one is shorter by 0.9 err^(-1/5)
    /// (the exponent of the integrator), between 0.1 and 0.9.
    pub fn reject(&mut self, attempt: Attempt, err: f64) {
        self.h = attempt.size * (0.9 * err.powf(-self.exponent)).clamp(0.1, 0.9);
    }

    /// The attempt failed for another reason (no equilibrium within it, its end state not
    /// observed, the branch folded across it): the next one is half as long.
    pub fn halve(&mut self, attempt: Attempt) {
        self.h = 0.5 * attempt.size;
    }

    /// The attempt was accepted: the next step grows by 0.9 err^(-1/5) (the exponent of
    /// the integrator), between 0.2 and 5 (5 for a zero error); after a step cut short to
    /// land on a stop, the proposal is kept unless the step taken was longer.
    pub fn accept(&mut self, attempt: Attempt, err: f64) {
        let fac = if err == 0.0 {
            MAX_GROWTH
        } else {
            (0.9 * err.powf(-self.exponent)).clamp(0.2, MAX_GROWTH)
        };
        self.h = if attempt.hits_stop {
            self.h.max(attempt.size)
        } else {
            attempt.size * fac
        };
    }
}
