//! The elastic ramp: a membrane without internal variables (no Maxwell branch) does not
//! creep. Its state follows the loading programs, linear between the stops, so it is solved
//! at the stops only; where P(t) overtakes the limit pressure inside a segment, t_c is
//! located there by Brent's method (docs/model.md §6).

use hmem_physics::MagnetTerm;

use super::AdaptiveRun;
use crate::error::SolverError;
use crate::history::Instability;
use crate::roots::brent_root;
use crate::stepper::StepOutcome;

impl<M: MagnetTerm> AdaptiveRun<'_, '_, M> {
    /// From the state at the current time straight to `stop`: the equilibrium there, or the
    /// instability inside the segment if the branch has folded by then.
    pub(super) fn ramp(&mut self, stop: f64) -> Result<StepOutcome, SolverError> {
        let method = self.method;
        let (t0, l0_prev) = (self.t, self.stage.pole_stretch);
        self.t = stop;
        let reached = method.stage(stop, &self.nodes, &self.xi, Some(l0_prev), &mut self.stats);
        let observed = match reached {
            Ok(stage) => {
                self.stage = stage;
                let l0 = self.stage.pole_stretch;
                Some(method.observe(stop, &self.nodes, &self.xi, l0, Some(&self.limit))?)
            }
            Err(SolverError::AboveLimitPressure { .. }) => {
                // Past the fold at the stop. The fold search there still runs: a failure of
                // it ends the history, and its second derivatives start those that locate
                // t_c below.
                method.fold(
                    stop,
                    &self.nodes,
                    &self.xi,
                    Some(&self.limit),
                    Some(l0_prev),
                )?;
                None
            }
            Err(e) => return Err(e),
        };
        match observed {
            Some((eq, limit, d)) if !(limit.pressure < method.problem.pressure(stop)) => {
                (self.eq, self.limit, self.min_dissipation) = (eq, limit, d);
                self.stats.steps += 1;
                Ok(StepOutcome::ReachedStop)
            }
            _ => Ok(StepOutcome::Lost(Box::new(self.crossing(t0, l0_prev)?))),
        }
    }

    /// t_c in (t0, t]: where the limit pressure of the branch (followed from the last fold,
    /// on the stable side of `stable`) falls to P; a time where no fold is found counts as
    /// past t_c. The instability is reported with the fold state at t_c.
    fn crossing(&self, t0: f64, stable: f64) -> Result<Instability, SolverError> {
        let (method, t) = (self.method, self.t);
        let fold =
            |time: f64| method.fold(time, &self.nodes, &self.xi, Some(&self.limit), Some(stable));
        let margin = |tau: f64| {
            fold(t0 + tau).map_or(-1.0, |(_, l)| {
                l.pressure - method.problem.pressure(t0 + tau)
            })
        };
        let (f0, f1) = (margin(0.0), margin(t - t0));
        let tau = brent_root(
            margin,
            0.0,
            f0,
            t - t0,
            f1.min(0.0),
            method.tol * t.max(1.0),
            0.0,
            100,
        )
        .map_or(t - t0, |(x, _)| x);
        let (state, _) = fold(t0 + tau)?;
        Ok(Instability {
            time: t0 + tau,
            state: Some(state),
        })
    }
}
