//! The paper's own procedure (Qu, Chen & Wang 2024, its Fig. 4; docs/model.md §8), kept as a named
//! method so that benchmarks compare hmem's default against it on equal terms:
//!
//! - a fixed uniform radial grid of `radial_steps` intervals; ξ lives on its nodes and is
//!   interpolated linearly in between (as MATLAB's `interp1` would);
//! - at every time stage the equilibrium is found by shooting on λ0 with the secant method,
//!   each shot a classical RK4 integration on the fixed grid;
//! - ξ advanced by the improved Euler (Heun) method with a fixed `time_step`;
//! - the instability is the first time at which the shooting fails.
//!
//! Two choices favour the baseline's accuracy and are stated here: RK4 replaces `ode45` (which
//! would need ξ between nodes anyway) and the (r, Q, z) form of [`crate::meridian`] replaces
//! the paper's λ1-form (which needs dξ/dR by differences). A root with ∂r(1)/∂λ0 ≤ 0 (the
//! unstable branch) counts as a failure, so the method cannot jump branches silently.

use hmem_physics::{MagnetTerm, Membrane, Stretch};

use crate::error::SolverError;
use crate::history::{History, HistorySpec, HistoryStats, Instability};
use crate::internal::{InternalState, unrelaxed_at};
use crate::inversion::{Local, invert};
use crate::meridian::Recorded;
use crate::solution::{Equilibrium, Fields};
use crate::stepper::{
    self, HistoryMethod, HistoryProblem, HistoryState, Start, StepOutcome, StopSchedule,
};

/// The paper's procedure: the history problem, its fixed steps in time and R, and the
/// tolerance of its secant shooting.
pub(crate) struct PaperProcedure<'a, M: MagnetTerm> {
    problem: HistoryProblem<'a, M>,
    time_step: f64,
    radial_steps: usize,
    /// Tolerance of the secant iteration on the rim radius.
    tol: f64,
}

/// Secant iterations before the shooting counts as failed.
const SECANT_ITERATIONS: usize = 50;

/// Start of the fixed grid's first interval (the pole series applies below it).
const POLE_START: f64 = 1e-8;

impl<'a, M: MagnetTerm> PaperProcedure<'a, M> {
    pub(crate) fn new(
        problem: HistoryProblem<'a, M>,
        time_step: f64,
        radial_steps: usize,
        tol: f64,
    ) -> Self {
        Self {
            problem,
            time_step,
            radial_steps,
            tol,
        }
    }

    /// The history from t = 0 to the end or to the first step at which the shooting fails.
    pub(crate) fn run(
        &self,
        progress: &mut dyn FnMut(f64) -> std::ops::ControlFlow<()>,
    ) -> Result<History, SolverError> {
        stepper::drive::<PaperRun<'_, 'a, M>>(self, progress)
    }

    /// One RK4 shot on the fixed grid; records the state at every node if `rec` is given.
    fn shoot(
        &self,
        m: &Membrane<M>,
        xi: &[f64],
        l0: f64,
        p: f64,
        mut rec: Option<&mut Recorded>,
    ) -> Option<[f64; 4]> {
        let n = self.radial_steps;
        let w = self.problem.width();
        let h = 1.0 / n as f64;
        let grid = GridState {
            values: xi,
            width: w,
            steps: n,
        };
        let mut buf = vec![1.0; w];
        let mut last = l0;
        let pole = m.energy(&Stretch::equibiaxial(l0), &xi[..w]);
        let mut rhs = |x: f64, y: &[f64; 4], buf: &mut [f64]| -> Option<([f64; 4], Local)> {
            grid.at(x, buf);
            let r = y[0];
            if !(r > 0.0) {
                return None;
            }
            let loc = invert(m, r / x, buf, y[1] / x, -0.5 * p * r * r / x, last)?;
            last = loc.l1;
            let dz = loc.l1 * loc.sin;
            Some((
                [loc.l1 * loc.cos, loc.energy.d2 + p * r * dz, dz, r * r * dz],
                loc,
            ))
        };
        let mut y = [l0 * POLE_START, POLE_START * pole.d1, 0.0, 0.0];
        if let Some(rec) = rec.as_deref_mut() {
            *rec = Recorded::with_pole(l0, pole, 0);
        }
        let add = |y: &[f64; 4], k: &[f64; 4], s: f64| {
            let mut o = *y;
            for i in 0..4 {
                o[i] += s * k[i];
            }
            o
        };
        for i in 0..n {
            let x0 = if i == 0 { POLE_START } else { i as f64 * h };
            let hh = (i + 1) as f64 * h - x0;
            let k1 = rhs(x0, &y, &mut buf)?.0;
            let k2 = rhs(x0 + 0.5 * hh, &add(&y, &k1, 0.5 * hh), &mut buf)?.0;
            let k3 = rhs(x0 + 0.5 * hh, &add(&y, &k2, 0.5 * hh), &mut buf)?.0;
            let k4 = rhs(x0 + hh, &add(&y, &k3, hh), &mut buf)?.0;
            for c in 0..4 {
                y[c] += hh / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
            }
            if let Some(rec) = rec.as_deref_mut() {
                let x1 = (i + 1) as f64 * h;
                let loc = rhs(x1, &y, &mut buf)?.1;
                rec.radius.push(x1);
                rec.r.push(y[0]);
                rec.z.push(y[2]);
                rec.local.push(loc);
            }
        }
        Some(y)
    }

    /// Secant shooting on λ0 for r(1) = k from `guess`; `None` when the shooting fails.
    fn equilibrium(&self, t: f64, xi: &[f64], guess: f64) -> Option<(f64, Equilibrium)> {
        let m = self.problem.membrane(t);
        let p = self.problem.pressure(t);
        let k = self.problem.prestretch;
        let miss = |l0: f64| self.shoot(&m, xi, l0, p, None).map(|y| y[0] - k);
        let (mut a, mut b) = (guess, guess * (1.0 + 1e-4));
        let (mut fa, mut fb) = (miss(a)?, miss(b)?);
        let mut converged = false;
        for _ in 0..SECANT_ITERATIONS {
            if fb.abs() <= 0.01 * self.tol * k {
                converged = true;
                break;
            }
            let slope = (fb - fa) / (b - a);
            if !(slope.is_finite() && slope != 0.0) {
                return None;
            }
            let next = b - fb / slope;
            if !(next > k) {
                return None;
            }
            (a, fa) = (b, fb);
            b = next;
            fb = miss(b)?;
        }
        // The root must be on the stable side of the fold.
        if !converged || !((fb - fa) / (b - a) > 0.0) {
            return None;
        }
        let mut rec = Recorded::default();
        self.shoot(&m, xi, b, p, Some(&mut rec))?;
        // The fixed grid always ends at the rim.
        let y_rim = rec.z.last().copied().unwrap_or(0.0);
        let grid = GridState {
            values: xi,
            width: self.problem.width(),
            steps: self.radial_steps,
        };
        let fields = Fields::from_recorded(&rec, -y_rim).with_internal(&m, &grid);
        let volume = {
            // Trapezoidal quadrature of the volume on the grid, as a MATLAB script would.
            let mut v = 0.0;
            for i in 1..fields.radius.len() {
                let dz = fields.z[i] - fields.z[i - 1];
                v -= std::f64::consts::PI
                    * 0.5
                    * (fields.r[i].powi(2) + fields.r[i - 1].powi(2))
                    * dz;
            }
            v
        };
        Some((
            b,
            Equilibrium {
                pressure: p,
                pole_stretch: b,
                pole_height: -y_rim,
                volume,
                fields,
            },
        ))
    }

    /// The equilibrium at t = 0 (ξ ≡ 1) from the spherical-cap guess or `hint`: what the
    /// paper's procedure computes for a hyperelastic scene.
    pub(crate) fn initial(&self, hint: Option<f64>) -> Result<Equilibrium, SolverError> {
        self.check_steps(0.0)?;
        let xi = unrelaxed_at(&self.problem.membrane(0.0), self.radial_steps + 1);
        let guess = hint.unwrap_or_else(|| {
            crate::sphere::pole_stretch(
                &self.problem.membrane(0.0),
                self.problem.prestretch,
                self.problem.pressure(0.0),
            )
        });
        self.equilibrium(0.0, &xi, guess)
            .map(|(_, eq)| eq)
            .ok_or(SolverError::NoConvergence {
                what: "the qu2024 secant shooting on the stable branch",
                evaluations: SECANT_ITERATIONS,
            })
    }

    /// The fixed steps follow [`crate::rules::paper_steps`] (`end` = 0: a single
    /// equilibrium has no time steps).
    fn check_steps(&self, end: f64) -> Result<(), SolverError> {
        crate::rules::paper_steps(self.time_step, self.radial_steps, end)
    }

    /// dξ/dt at the nodes from the state recorded on them.
    fn rates(&self, t: f64, xi: &[f64], eq: &Equilibrium) -> Vec<f64> {
        let m = self.problem.membrane(t);
        let w = self.problem.width();
        let f = &eq.fields;
        let mut rate = vec![0.0; xi.len()];
        for j in 0..=self.radial_steps {
            let st = Stretch::new(f.lambda1[j], f.lambda2[j], f.phi[j]);
            m.internal_rate(&st, &xi[j * w..(j + 1) * w], &mut rate[j * w..(j + 1) * w]);
        }
        rate
    }
}

/// The paper's procedure in a history: `n` of its `steps` fixed steps of `dt` taken, ξ on
/// the grid's nodes and the equilibrium there.
pub(crate) struct PaperRun<'s, 'a, M: MagnetTerm> {
    method: &'s PaperProcedure<'a, M>,
    steps: usize,
    dt: f64,
    n: usize,
    xi: Vec<f64>,
    /// The pole stretch of `eq`, where the next secant shooting starts.
    l0: f64,
    eq: Equilibrium,
    /// The time of `eq`, as the step that reached it added it up.
    recorded_at: f64,
    stats: HistoryStats,
}

impl<'s, 'a, M: MagnetTerm> HistoryMethod for PaperRun<'s, 'a, M> {
    type Settings = &'s PaperProcedure<'a, M>;

    /// Checks the fixed steps, then solves t = 0 (ξ ≡ 1) from the spherical-cap guess; if
    /// the shooting fails there, the history is an instability at t = 0 with no state.
    fn start(method: &'s PaperProcedure<'a, M>) -> Result<Start<Self>, SolverError> {
        method.check_steps(method.problem.spec.end)?;
        let problem = &method.problem;
        let nodes = method.radial_steps + 1;
        let xi = unrelaxed_at(&problem.membrane(0.0), nodes);
        let mut stats = HistoryStats {
            radial_nodes: nodes,
            ..Default::default()
        };
        let p0 = problem.pressure(0.0);
        let guess0 = crate::sphere::pole_stretch(&problem.membrane(0.0), problem.prestretch, p0);
        let Some((l0, eq)) = method.equilibrium(0.0, &xi, guess0) else {
            let instability = Box::new(Instability {
                time: 0.0,
                state: None,
            });
            return Ok(Start::Unstable(instability, stats, None));
        };
        stats.equilibria += 1;
        let steps = (problem.spec.end / method.time_step).round().max(1.0) as usize;
        Ok(Start::Ready(Self {
            method,
            steps,
            dt: problem.spec.end / steps as f64,
            n: 0,
            xi,
            l0,
            eq,
            recorded_at: 0.0,
            stats,
        }))
    }

    fn spec(&self) -> &HistorySpec {
        self.method.problem.spec
    }

    fn time(&self) -> f64 {
        self.n as f64 * self.dt
    }

    fn finished(&self) -> bool {
        self.n >= self.steps
    }

    /// One improved Euler (Heun) step of `dt`: the predictor with the rate at t, the
    /// corrector with the rate at the prediction, each followed by the shooting. The first
    /// failure of the shooting is the instability, at t + dt with the state at t. The stop
    /// is not honoured: the paper's steps are fixed.
    fn step(&mut self, _stop: f64) -> Result<StepOutcome, SolverError> {
        let (method, t, dt) = (self.method, self.time(), self.dt);
        let k1 = method.rates(t, &self.xi, &self.eq);
        let pred: Vec<f64> = self.xi.iter().zip(&k1).map(|(x, k)| x + dt * k).collect();
        self.stats.equilibria += 1;
        let Some((lp, eqp)) = method.equilibrium(t + dt, &pred, self.l0) else {
            return Ok(self.lost(t + dt));
        };
        let k2 = method.rates(t + dt, &pred, &eqp);
        for (i, x) in self.xi.iter_mut().enumerate() {
            *x += 0.5 * dt * (k1[i] + k2[i]);
        }
        self.stats.equilibria += 1;
        let Some((ln, eqn)) = method.equilibrium(t + dt, &self.xi, lp) else {
            return Ok(self.lost(t + dt));
        };
        (self.l0, self.eq) = (ln, eqn);
        self.stats.steps += 1;
        self.recorded_at = t + dt;
        self.n += 1;
        Ok(StepOutcome::Accepted)
    }

    fn state(&self) -> HistoryState<'_> {
        // The paper's procedure computes neither the limit pressure nor the dissipation.
        HistoryState {
            time: self.recorded_at,
            equilibrium: &self.eq,
            limit_pressure: None,
            min_dissipation_rate: None,
        }
    }

    /// The step nearest to each requested output is kept.
    fn is_output(&self, t: f64, stops: &StopSchedule) -> bool {
        stops.has_output_within(t, 0.5 * self.method.time_step * (1.0 - 1e-9))
    }

    fn stats(&self) -> HistoryStats {
        self.stats
    }
}

impl<M: MagnetTerm> PaperRun<'_, '_, M> {
    /// Equilibrium lost at `time`: the last state is reported (the paper's procedure has no
    /// fold state).
    fn lost(&self, time: f64) -> StepOutcome {
        StepOutcome::Lost(Box::new(Instability {
            time,
            state: Some(self.eq.clone()),
        }))
    }
}

/// ξ on the nodes of the paper's uniform grid, interpolated linearly in between (as its
/// shots do).
struct GridState<'a> {
    values: &'a [f64],
    width: usize,
    steps: usize,
}

impl InternalState for GridState<'_> {
    fn len(&self) -> usize {
        self.width
    }

    #[inline]
    fn at(&self, radius: f64, xi: &mut [f64]) {
        let n = self.steps;
        let h = 1.0 / n as f64;
        let u = (radius / h).clamp(0.0, n as f64);
        let j = (u.floor() as usize).min(n - 1);
        let f = u - j as f64;
        let w = self.width;
        for (c, x) in xi.iter_mut().enumerate() {
            *x = (1.0 - f) * self.values[j * w + c] + f * self.values[(j + 1) * w + c];
        }
    }
}
