//! When a history leaves the explicit pair for the stiff method (docs/model.md §5, "Stiff
//! relaxation", "When to switch").
//!
//! - **Held by stability.** Hairer's stiffness test: h‖k7 − k6‖/‖y7 − y6‖ estimates |hλ| of
//!   the dominant eigenvalue; 15 accepted steps above 2.5 (near the edge of the pair's
//!   stability interval on the real axis, 3.3) without 6 in a row below it make the scene
//!   stiff, and the stiff method takes over for good.
//! - **Held by a fast mode's accuracy.** A branch that follows a moving load (a pressure
//!   ramp, a coupling program) keeps the pair's steps near its relaxation time with |hλ|
//!   about 1: within the stability interval, so the test above never fires, but the steps
//!   resolve a time scale that an L-stable method need not resolve. After
//!   [`TRIAL_STEPS`] steps in a row at |hλ| ≥ [`TRIAL_EDGE`] the stiff method is tried:
//!   the work per unit of time of those explicit steps is set against that of the next
//!   [`TRIAL_LENGTH`] stiff steps, and the cheaper one goes on. A trial that loses sends the
//!   history back to the pair, and the next trial waits twice as long, so that trials cost
//!   a bounded share of a history in which the pair is the right method.
//!
//! Work is counted in equilibria: the stages (and the stiff method's probes of its linear
//! model) plus [`OBSERVATION_WORK`] per accepted step for the observation of its state.

/// |hλ| from which a run of accepted explicit steps is held by a fast mode. A relaxed fast
/// branch holds the pair's accuracy-limited steps at |hλ| of 0.96–0.98 (τ = 1e-3 beside a
/// creeping τ = 1 branch, tolerance 1e-10) and 0.75–1.4 under a pressure ramp; no run of 30
/// steps of the reference scenes (fixtures/scenes) stays above 0.44, so they are never tried.
const TRIAL_EDGE: f64 = 0.6;

/// Explicit steps in a row at |hλ| ≥ [`TRIAL_EDGE`] before the first trial (doubled after
/// every trial the stiff method lost).
const TRIAL_STEPS: usize = 30;

/// Accepted stiff steps over which a trial measures the stiff method's work.
const TRIAL_LENGTH: usize = 10;

/// The work of observing an accepted state (its equilibrium on the output grid and the
/// limit point of its branch) in stage equilibria: measured 2 on a branch of τ = 3.4e-5
/// under a pressure ramp, by right-hand-side evaluations (23.1 k per explicit step of six
/// stages, 92 k per stiff step of 30 equilibria).
pub(super) const OBSERVATION_WORK: usize = 2;

/// What the test of the explicit steps says after an accepted one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Verdict {
    /// Go on with the pair.
    Explicit,
    /// The pair is held by stability: switch for good.
    Stiff,
    /// The pair is held by a fast mode: try the stiff method against the pair's work per
    /// unit of time over the run of such steps.
    Trial(Trial),
}

/// The explicit pair's stiffness test and its run of steps near a fast mode.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct StiffnessTest {
    stiff: usize,
    calm: usize,
    /// Steps in a row at |hλ| ≥ [`TRIAL_EDGE`], and (time, work) at the first of them.
    near: usize,
    near_from: (f64, usize),
    /// Trials the stiff method lost so far in this history.
    lost: u32,
}

impl StiffnessTest {
    /// |hλ| beyond which the pair is held by its stability. Its stability interval on the
    /// negative real axis ends near 3.3, and the estimate of stability-limited steps
    /// settles at 3.2–3.3 (Hairer's DOPRI5 tests 3.25, which such steps can straddle for
    /// hundreds of steps); accuracy-limited steps of the reference scenes stay below 1.
    const EDGE: f64 = 2.5;
    const STIFF_STEPS: usize = 15;
    const CALM_STEPS: usize = 6;

    /// The test after a trial the stiff method lost (`lost` trials so far).
    fn after_lost(lost: u32) -> Self {
        Self {
            lost,
            ..Self::default()
        }
    }

    /// Takes the |hλ| estimate of an accepted step that ended at time `t` with the
    /// history's work at `work`.
    pub fn after_step(&mut self, h_lambda: f64, t: f64, work: usize) -> Verdict {
        if h_lambda > Self::EDGE {
            self.calm = 0;
            self.stiff += 1;
        } else {
            self.calm += 1;
            if self.calm >= Self::CALM_STEPS {
                self.stiff = 0;
            }
        }
        if self.stiff >= Self::STIFF_STEPS {
            return Verdict::Stiff;
        }
        if h_lambda < TRIAL_EDGE {
            self.near = 0;
            return Verdict::Explicit;
        }
        if self.near == 0 {
            self.near_from = (t, work);
        }
        self.near += 1;
        let wait = TRIAL_STEPS.saturating_mul(1 << self.lost.min(20));
        let (t0, w0) = self.near_from;
        if self.near > wait && t > t0 {
            let explicit_rate = (work - w0) as f64 / (t - t0);
            return Verdict::Trial(Trial {
                explicit_rate,
                from: (t, work),
                steps: 0,
                lost: self.lost,
            });
        }
        Verdict::Explicit
    }
}

/// A trial of the stiff method: the explicit pair's work per unit of time it must beat,
/// where it started, and the stiff steps accepted since.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Trial {
    explicit_rate: f64,
    from: (f64, usize),
    steps: usize,
    lost: u32,
}

/// What a trial says after an accepted stiff step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Outcome {
    /// Still measuring.
    Running,
    /// The stiff method did less work per unit of time: it goes on, for good.
    Won,
    /// The stiff method did more: back to the pair, with this test.
    Lost(StiffnessTest),
}

impl Trial {
    /// Takes an accepted stiff step that ended at time `t` with the history's work at
    /// `work`.
    pub fn after_step(&mut self, t: f64, work: usize) -> Outcome {
        self.steps += 1;
        if self.steps < TRIAL_LENGTH {
            return Outcome::Running;
        }
        let (t0, w0) = self.from;
        let stiff_rate = (work - w0) as f64 / (t - t0);
        if stiff_rate <= self.explicit_rate {
            Outcome::Won
        } else {
            Outcome::Lost(StiffnessTest::after_lost(self.lost + 1))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Explicit steps of size `h` at |hλ| = `h_lambda` costing `work` each, from `t`.
    fn run(
        test: &mut StiffnessTest,
        n: usize,
        h_lambda: f64,
        h: f64,
        work: usize,
        from: (f64, usize),
    ) -> (Option<Verdict>, (f64, usize)) {
        let (mut t, mut w) = from;
        for _ in 0..n {
            (t, w) = (t + h, w + work);
            let v = test.after_step(h_lambda, t, w);
            if v != Verdict::Explicit {
                return (Some(v), (t, w));
            }
        }
        (None, (t, w))
    }

    #[test]
    fn stability_held_steps_switch_for_good_after_fifteen() {
        let mut test = StiffnessTest::default();
        let (v, _) = run(&mut test, 100, 3.2, 1.0, 8, (0.0, 0));
        assert_eq!(v, Some(Verdict::Stiff));
        let mut calm = StiffnessTest::default();
        // Fourteen steps beyond the edge, then six calm ones: the count starts again.
        let (v, at) = run(&mut calm, 14, 3.2, 1.0, 8, (0.0, 0));
        assert_eq!(v, None);
        let (v, at) = run(&mut calm, 6, 0.5, 1.0, 8, at);
        assert_eq!(v, None);
        let (v, _) = run(&mut calm, 14, 3.2, 1.0, 8, at);
        assert_eq!(v, None);
    }

    #[test]
    fn accuracy_limited_steps_below_the_trial_edge_are_never_tried() {
        let mut test = StiffnessTest::default();
        let (v, _) = run(&mut test, 10_000, 0.59, 1.0, 8, (0.0, 0));
        assert_eq!(v, None);
    }

    #[test]
    fn a_trial_follows_a_run_of_steps_near_a_fast_mode_and_measures_its_work() {
        let mut test = StiffnessTest::default();
        // A step below the edge breaks the run.
        let (_, at) = run(&mut test, TRIAL_STEPS, 1.2, 0.5, 8, (0.0, 0));
        let (v, at) = run(&mut test, 1, 0.5, 0.5, 8, at);
        assert_eq!(v, None);
        let (v, _) = run(&mut test, TRIAL_STEPS + 1, 1.2, 0.5, 8, at);
        // The run's rate: 8 per step of 0.5, counted from the end of its first step.
        let Some(Verdict::Trial(trial)) = v else {
            panic!("no trial: {v:?}");
        };
        assert_eq!(trial.explicit_rate, 16.0);
    }

    #[test]
    fn the_cheaper_method_goes_on_and_a_lost_trial_doubles_the_wait() {
        let trial = |lost| Trial {
            explicit_rate: 16.0,
            from: (10.0, 100),
            steps: 0,
            lost,
        };
        // Stiff steps of 4 time units costing 60 each: 15 per unit, cheaper.
        let mut won = trial(0);
        let mut outcome = Outcome::Running;
        for i in 1..=TRIAL_LENGTH {
            outcome = won.after_step(10.0 + 4.0 * i as f64, 100 + 60 * i);
        }
        assert_eq!(outcome, Outcome::Won);
        // Costing 68 each: 17 per unit, dearer; back to the pair, which waits twice as long.
        let mut lost = trial(0);
        for i in 1..=TRIAL_LENGTH {
            outcome = lost.after_step(10.0 + 4.0 * i as f64, 100 + 68 * i);
        }
        let Outcome::Lost(mut test) = outcome else {
            panic!("not lost: {outcome:?}");
        };
        let (v, _) = run(&mut test, 2 * TRIAL_STEPS, 1.2, 0.5, 8, (0.0, 0));
        assert_eq!(v, None);
        let (v, _) = run(&mut test, 1, 1.2, 0.5, 8, (30.0, 480));
        assert!(matches!(v, Some(Verdict::Trial(t)) if t.lost == 1), "{v:?}");
    }
}
