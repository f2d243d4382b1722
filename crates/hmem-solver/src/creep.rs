//! The default creep method: the dashpot stretches advanced in time with the equilibrium re-solved at
//! every stage (docs/model.md §5), and the instability located where the limit pressure of the
//! current branch falls to the applied pressure (docs/model.md §6).
//!
//! The default method ([`crate::Method::Adaptive`]):
//! - ξ on Chebyshev nodes in R² ([`crate::radial`]), their number chosen for the tolerance
//!   from the decay of the Chebyshev coefficients of the initial creep rate;
//! - the Dormand–Prince 5(4) pair in time with error control on ξ, stopping exactly at the
//!   requested outputs and at the breakpoints of the loading programs;
//! - every stage solves the equilibrium, collocated by chord Newton (`collocation::chord`)
//!   or shot from the pole warm-started from the last stage (`solver`; the stiff method's
//!   stages shoot);
//! - after every accepted step the limit pressure of the current branch (fixed ξ) is found
//!   near the previous one; when it falls to the applied pressure, the crossing time t_c is
//!   the fit of t(σ), σ = √margin, through the last margins (Brent's method on single steps
//!   where its check fails), so t_c is located to the tolerance, not to a time step.
//!
//! Its parts: `Adaptive` solves the equilibria a history needs (stages, observations, fold
//! states) and takes single Dormand–Prince steps; `AdaptiveRun` is its state in a history,
//! stepped by the one history driver (`stepper::drive`); the step size is `control`'s, the
//! approach to the fold and the location of t_c are `fold_watch`'s, and a membrane without
//! internal variables follows the loading programs by `ramp`.

mod control;
mod fold_watch;
mod ramp;
mod stiff;
mod switch;

use std::cell::{Cell, RefCell};

use hmem_physics::{MagnetTerm, Membrane, Stretch};

use crate::collocation::{Chord, ChordStats, Collocation, Discretisation, FoldState};
use crate::error::{ErrorKind, SolverError};
use crate::history::{History, HistorySpec, HistoryStats, Instability};
use crate::internal::unrelaxed_at;
use crate::meridian::Meridian;
use crate::number::Number;
use crate::radial::{NodalField, Nodes, nodal_to_local, rate_to_nodal};
use crate::rk::{A, C, E};
use crate::shooting::Shooting;
use crate::solution::{Equilibrium, LimitPoint};
use crate::stepper::{self, HistoryMethod, HistoryProblem, HistoryState, Start, StepOutcome};

use control::{Attempt, StepController};
use fold_watch::{Approach, FoldWatch, fold_within};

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

/// The abscissae of internal fields `kept` (nodal values, newest last) along the move from
/// the newest to `target`: σ_i = ⟨ξ_i − ξ_newest, d⟩/⟨d, d⟩ with d = target − ξ_newest, so
/// the newest is at 0 and the target at 1; `None` without a move. A relaxing field moves
/// nearly along one direction at a rate that decays in time, so a quantity that follows
/// ξ is nearer a line in σ than in t over the long steps of a late history.
fn progress(kept: &[&[f64]], target: &[f64]) -> Option<Vec<f64>> {
    let newest = kept.last()?;
    let d: Vec<f64> = target.iter().zip(*newest).map(|(a, b)| a - b).collect();
    let dd: f64 = d.iter().map(|x| x * x).sum();
    if !(dd > 0.0 && dd.is_finite()) {
        return None;
    }
    let along = |xi: &[f64]| -> f64 {
        let dot: f64 = xi
            .iter()
            .zip(*newest)
            .zip(&d)
            .map(|((x, n), d)| (x - n) * d)
            .sum();
        dot / dd
    };
    Some(kept.iter().map(|xi| along(xi)).collect())
}

/// A collocated fold kept to predict the next one from: its time, the internal field it was
/// found under (the nodal values) and the fold.
struct KeptFold {
    time: f64,
    xi: Vec<f64>,
    fold: FoldState,
}

/// The default creep method ([`crate::Method::Adaptive`]): the history problem, the
/// tolerance, the output grid, and what the fold searches remember from one to the next.
pub(crate) struct Adaptive<'a, M: MagnetTerm> {
    problem: HistoryProblem<'a, M>,
    tol: f64,
    /// The output grid in R of every recorded state.
    grid: &'a [f64],
    /// The second derivatives of the last fold found, reused by the next fold search.
    fold_jacobian: Cell<Option<(f64, f64)>>,
    /// The last fold observed, where a stage that must bracket its equilibrium looks for
    /// the current one.
    last_fold: Cell<Option<LimitPoint>>,
    integrator: Integrator,
    /// The t = 0 state and limit point the history starts from, if solved already.
    initial: Option<(&'a Equilibrium, &'a LimitPoint)>,
    /// Right-hand-side evaluations of every shot the history took (stages, observations,
    /// limit points and fold searches).
    rhs_evals: Cell<usize>,
    /// How the stage equilibria and folds are discretised (collocation where it applies,
    /// shooting where it does not converge).
    solver: Discretisation,
    /// What the collocated stages keep from one to the next (factorised Jacobian, recent
    /// solutions), and their work.
    chord: RefCell<(Option<Chord>, ChordStats)>,
    /// The last collocated folds, newest last: the next fold's extended system starts from
    /// their extrapolation (in the progress of ξ, else in time), else from the newest.
    folds: RefCell<Vec<KeptFold>>,
    /// The stiff method's number of sequences, and so its order (`stiff::sequences_for`).
    sequences: usize,
    /// Whether the stiff method is stepping: its stages, observations and folds then shoot
    /// whatever `solver` says (docs/model.md §5, "Histories on collocation").
    stiff: Cell<bool>,
}

/// One stage: the equilibrium under given ξ, its stretches and its creep rate at the nodes.
struct Stage {
    pole_stretch: f64,
    rate: Vec<f64>,
    stretch: Vec<Stretch>,
}

/// Which integrator a history steps ξ with (docs/model.md §5): the scenes choose
/// [`Integrator::Automatic`]; the others are for tests that compare the two.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Integrator {
    /// Dormand–Prince until the scene tests stiff, then the extrapolated linearly implicit
    /// Euler method (`stiff`).
    Automatic,
    /// Dormand–Prince throughout.
    #[cfg_attr(not(test), allow(dead_code))]
    Explicit,
    /// The extrapolated linearly implicit Euler method from t = 0.
    #[cfg_attr(not(test), allow(dead_code))]
    Implicit,
}

/// The order of the explicit pair's local error estimate (Dormand–Prince 5(4)).
const EXPLICIT_ERROR_ORDER: f64 = 5.0;

/// The folds kept to predict the next one from (a line in t; a quadratic through three was
/// measured no better, and worse where it overshot), and how far beyond the newest (in units
/// of their span) the prediction is trusted: beyond, the newest fold is the start.
const KEPT_FOLDS: usize = 2;
const MAX_FOLD_EXTRAPOLATION: f64 = 3.0;

/// Tolerance of the equilibria inside the time stepper relative to the history's own.
const EQUILIBRIUM_TOL: f64 = 0.1;

/// Attempts in a row that may fail (no equilibrium within them, or a fold across them)
/// before the history is reported stalled: approaching a fold takes a few halvings and the
/// location of t_c, a stalled history halves without end.
const MAX_FAILURES: usize = 60;

/// Accepted steps after which the stiff method renews its linear model at the latest: a
/// W-method keeps its order with an old one, but its damping of the stiff part wants one
/// near the state (and where the model goes stale sooner, it serves fewer steps:
/// `stiff::ModelLife`).
const MODEL_STEPS: usize = 20;

/// The drift of the pole stretch (relative to λ0 − k) after which the stiff method renews
/// its linear model before the next step: a creeping membrane's response changes with it (a
/// relaxed one does not drift). With six sequences of n_j = j, two branches of τ = 1e-3 and
/// 1 creeping to the fold at P = 0.9 took 4494 equilibria at 2 % and 5267 without. With
/// Bulirsch's eight (`stiff`), equilibria at 2 %, 10 % and without: 20 branches over six
/// decades 2617, 2226, 2253; a branch of τ = 3.4e-5 under a ramp 5684, 5321, 6156; the two
/// branches at tolerances 1e-8, 1e-9, 1e-10: 3771, 4888, 7615 at 2 %, 3834, 4985, 8105 at
/// 10 %, 3767, 4969, 7950 without; the same ramp to the fold 9248, 9458, 9291.
const MODEL_DRIFT: f64 = 0.1;

impl<'a, M: MagnetTerm> Adaptive<'a, M> {
    pub(crate) fn new(problem: HistoryProblem<'a, M>, tol: f64, grid: &'a [f64]) -> Self {
        Self {
            problem,
            tol,
            grid,
            fold_jacobian: Cell::default(),
            last_fold: Cell::default(),
            integrator: Integrator::Automatic,
            initial: None,
            rhs_evals: Cell::default(),
            solver: Discretisation::Shooting,
            chord: RefCell::new((None, ChordStats::default())),
            folds: RefCell::new(Vec::new()),
            sequences: stiff::sequences_for(tol),
            stiff: Cell::new(false),
        }
    }

    /// Whether the equilibria and folds are collocated now: with `solver` collocation, while
    /// the explicit pair steps.
    fn collocates(&self) -> bool {
        self.solver == Discretisation::Collocation && !self.stiff.get()
    }

    /// The same method with its equilibria and folds discretised by `solver`.
    pub(crate) fn with_solver(mut self, solver: Discretisation) -> Self {
        self.solver = solver;
        self
    }

    /// The work of the collocated stages so far.
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) fn chord_stats(&self) -> ChordStats {
        self.chord.borrow().1
    }

    /// The equilibrium at time `t` and pressure `p` by collocation (chord Newton on the
    /// kept factorisation), fields on `grid`; `None` if collocation does not apply or does
    /// not converge (the caller then shoots).
    fn collocated(
        &self,
        s: &Shooting<'_, M, NodalField<'_>>,
        t: f64,
        p: f64,
        grid: &[f64],
    ) -> Option<Equilibrium> {
        self.with_chord(s, |c, chord, stats| {
            c.stage_equilibrium(p, t, chord, stats, grid)
        })
    }

    /// The pole stretch and the stretches at `radii` of the stage equilibrium at (t, p) by
    /// collocation (what a stage needs of [`Self::collocated`]).
    fn collocated_stage(
        &self,
        s: &Shooting<'_, M, NodalField<'_>>,
        t: f64,
        p: f64,
        radii: &[f64],
    ) -> Option<(f64, Vec<Stretch>)> {
        self.with_chord(s, |c, chord, stats| {
            c.stage_stretches(p, t, chord, stats, radii)
        })
    }

    /// Runs a collocated stage solve `f` with what the stages keep, counting the stages it
    /// does not solve (they shoot); `None` at once while stages are not collocated.
    fn with_chord<R>(
        &self,
        s: &Shooting<'_, M, NodalField<'_>>,
        f: impl FnOnce(
            &Collocation<'_, M, NodalField<'_>>,
            &mut Option<Chord>,
            &mut ChordStats,
        ) -> Option<R>,
    ) -> Option<R> {
        if !self.collocates() {
            return None;
        }
        let c = Collocation::new(s.meridian.clone(), s.tol);
        let mut kept = self.chord.borrow_mut();
        let (chord, stats) = &mut *kept;
        let found = f(&c, chord, stats);
        if found.is_none() {
            stats.shot += 1;
        }
        found
    }

    /// The limit point of the branch under the current ξ by collocation: the extended
    /// system from the last fold, else its scan from the stable pole stretch `stable`;
    /// `None` if collocation does not apply or converge (the caller then shoots).
    fn collocated_fold(
        &self,
        s: &Shooting<'_, M, NodalField<'_>>,
        t: f64,
        stable: Option<f64>,
        grid: Option<&[f64]>,
    ) -> Option<(LimitPoint, Option<Equilibrium>)> {
        if !self.collocates() {
            return None;
        }
        let c = Collocation::new(s.meridian.clone(), s.tol);
        let count = |f: fn(&mut ChordStats)| f(&mut self.chord.borrow_mut().1);
        let xi = s.meridian.field.values;
        let near = {
            let folds = self.folds.borrow();
            let predicted = self.predicted_fold(&folds, t, xi);
            predicted
                .and_then(|f| c.limit_point_near(&f))
                .or_else(|| folds.last().and_then(|k| c.limit_point_near(&k.fold)))
        };
        let was_near = near.is_some();
        let found = match near {
            Some(n) => {
                count(|s| s.folds_near += 1);
                Some(n)
            }
            None => c.limit_point(stable.unwrap_or(self.problem.prestretch)),
        };
        let Some((limit, fold)) = found else {
            count(|s| s.folds_shot += 1);
            return None;
        };
        if !was_near {
            count(|s| s.folds_scanned += 1);
        }
        let eq = match grid {
            Some(g) => Some(c.fold_equilibrium(&fold, g)?),
            None => None,
        };
        let mut folds = self.folds.borrow_mut();
        folds.retain(|k| k.time != t);
        folds.push(KeptFold {
            time: t,
            xi: xi.to_vec(),
            fold,
        });
        if folds.len() > KEPT_FOLDS {
            folds.remove(0);
        }
        Some((limit, eq))
    }

    /// The fold at time `t` under the internal field `xi` (nodal values) extrapolated from the
    /// kept folds: in the progress of ξ while the magnet is steady (the fold follows ξ
    /// alone then; over the long steps of a late history that started the extended system
    /// closer: 41 → 34 Newton steps on 17 folds at P = 0.9), else in time.
    fn predicted_fold(&self, kept: &[KeptFold], t: f64, xi: &[f64]) -> Option<FoldState> {
        let steady = (self.problem.spec.coupling.as_ref()).is_none_or(|c| c.is_constant());
        let fields: Vec<&[f64]> = kept.iter().map(|k| &k.xi[..]).collect();
        let (along, at) = match progress(&fields, xi).filter(|_| steady) {
            Some(sigma) => (sigma, 1.0),
            None => (kept.iter().map(|k| k.time).collect(), t),
        };
        let folds: Vec<(f64, FoldState)> = (along.into_iter())
            .zip(kept)
            .map(|(a, k)| (a, k.fold.clone()))
            .collect();
        FoldState::predicted(&folds, at, MAX_FOLD_EXTRAPOLATION)
    }

    /// The same method starting from a t = 0 state and limit point solved already (the
    /// scene's t = 0 solve), which its first row then repeats.
    pub(crate) fn with_initial(
        mut self,
        initial: Option<(&'a Equilibrium, &'a LimitPoint)>,
    ) -> Self {
        self.initial = initial;
        self
    }

    /// The least dissipation rate over the recorded fields of `eq` at time `t` (ξ from the
    /// fields themselves).
    fn least_dissipation(&self, t: f64, eq: &Equilibrium) -> f64 {
        let m = self.problem.membrane(t);
        let f = &eq.fields;
        let mut xi = vec![0.0; f.xi.len()];
        (0..f.radius.len())
            .map(|j| {
                xi.iter_mut().zip(&f.xi).for_each(|(x, c)| *x = c[j]);
                let st = Stretch::new(f.lambda1[j], f.lambda2[j], f.phi[j]);
                m.dissipation_rate(&st, &xi)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The same method with another integrator (tests).
    #[cfg(test)]
    pub(crate) fn with_integrator(mut self, integrator: Integrator) -> Self {
        self.integrator = integrator;
        self
    }

    /// The history from t = 0 to the end or to the loss of equilibrium.
    pub(crate) fn run(
        &self,
        progress: &mut dyn FnMut(f64) -> std::ops::ControlFlow<()>,
    ) -> Result<History, SolverError> {
        stepper::drive::<AdaptiveRun<'_, 'a, M>>(self, progress)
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
        let m = self.problem.membrane(t);
        let field = NodalField {
            nodes,
            values: xi,
            width: self.problem.width(),
            per_branch: Membrane::<M>::per_branch(),
        };
        let mut s = Shooting::new(
            Meridian {
                membrane: &m,
                field: &field,
                prestretch: self.problem.prestretch,
            },
            EQUILIBRIUM_TOL * self.tol,
        )?;
        s.near_fold = self.last_fold.get();
        let out = f(&m, &field, &s);
        self.rhs_evals
            .set(self.rhs_evals.get() + s.stats.get().rhs_evals);
        out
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
        let mut collocated = false;
        let stage = self.with_shooting(t, nodes, xi, |m, _, s| {
            let p = self.problem.pressure(t);
            let (l0, stretch) = match self.collocated_stage(s, t, p, &nodes.radius) {
                Some(found) => {
                    collocated = true;
                    found
                }
                None => {
                    // Past the fold there is no stable state: the fold of this ξ by the
                    // extended system says so at once, where shooting would bracket.
                    if let Some((limit, _)) = self.collocated_fold(s, t, hint, None)
                        && p > limit.pressure * (1.0 + s.tol)
                    {
                        return Err(SolverError::AboveLimitPressure {
                            pressure: p,
                            limit_pressure: limit.pressure,
                        });
                    }
                    let eq = s.equilibrium_at(p, None, hint, &nodes.radius)?;
                    let f = &eq.fields;
                    if f.radius.len() != nodes.len() {
                        return Err(SolverError::HistoryStalled {
                            time: t,
                            reason: "the membrane left the tensile domain at some radius (a \
                                     compressed or non-convex point: an opposing zhao2019 or \
                                     yan2023 field stronger than the tension); membrane theory \
                                     has no equilibrium there"
                                .into(),
                        });
                    }
                    let stretch = (0..nodes.len())
                        .map(|j| Stretch::new(f.lambda1[j], f.lambda2[j], f.phi[j]))
                        .collect();
                    (eq.pole_stretch, stretch)
                }
            };
            let w = self.problem.width();
            let per_branch = Membrane::<M>::per_branch();
            let mut rate = vec![0.0; xi.len()];
            let mut local = vec![0.0; w];
            for (j, st) in stretch.iter().enumerate() {
                let (r, out) = (nodes.radius[j], &mut rate[j * w..(j + 1) * w]);
                nodal_to_local(&xi[j * w..(j + 1) * w], r, per_branch, &mut local);
                m.internal_rate(st, &local, out);
                rate_to_nodal(out, r, per_branch);
            }
            Ok(Stage {
                pole_stretch: l0,
                rate,
                stretch,
            })
        });
        if collocated {
            stats.collocated += 1;
        }
        stage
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
        self.with_shooting(t, nodes, xi, |_, _, s| {
            let p = self.problem.pressure(t);
            let eq = match self.collocated(s, t, p, self.grid) {
                Some(eq) => eq,
                None => s.state(l0, p, self.grid)?,
            };
            let limit = match self.collocated_fold(s, t, Some(l0), None) {
                Some((limit, _)) => limit,
                None => s.limit_point_tracked(near, Some(l0), &self.fold_jacobian)?,
            };
            self.last_fold.set(Some(limit));
            // ξ on the output grid is the fields' own (interpolated there once).
            let min_d = self.least_dissipation(t, &eq);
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
            if let Some((limit, Some(eq))) = self.collocated_fold(s, t, stable, Some(self.grid)) {
                return Ok((eq, limit));
            }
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
        let w = self.problem.width();
        let mut hint = None;
        let mut n = 8;
        loop {
            let nodes = Nodes::new(n);
            let xi = unrelaxed_at(&self.problem.membrane(0.0), nodes.len());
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

    /// One Dormand–Prince step of size `h` from (t, ξ) ([`Taken`]), with |hλ| of the
    /// dominant eigenvalue estimated from the last two stages (which share the time t + h)
    /// as h‖k7 − k6‖/‖y7 − y6‖ (Hairer's stiffness test; see `switch`).
    fn dormand_prince_step(
        &self,
        t: f64,
        h: f64,
        nodes: &Nodes,
        xi: &[f64],
        first: &Stage,
        stats: &mut HistoryStats,
    ) -> Result<Taken, SolverError> {
        let n = xi.len();
        let mut k: Vec<Vec<f64>> = Vec::with_capacity(7);
        k.push(first.rate.clone());
        // λ0 at the times solved so far in this step: each stage's Newton starts from their
        // extrapolation to its time, which usually leaves a single shot to converge.
        let mut known: Vec<(f64, f64)> = vec![(0.0, first.pole_stretch)];
        let mut last = None;
        let mut sixth = Vec::new();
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
            if s == 5 {
                sixth = y;
            } else if s == 6 {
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
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..n {
            num += (k[6][i] - k[5][i]).powi(2);
            den += (ynew[i] - sixth[i]).powi(2);
        }
        let h_lambda = if den > 0.0 {
            h * (num / den).sqrt()
        } else {
            0.0
        };
        Ok(Taken {
            xi: ynew,
            err,
            stage: st,
            h_lambda,
            free_order: None,
        })
    }

    /// One step of size `h` from (t, ξ) by the integrator `stepper` is at ([`Taken`]).
    #[allow(clippy::too_many_arguments)]
    fn single_step(
        &self,
        stepper: &Stepper,
        t: f64,
        h: f64,
        nodes: &Nodes,
        xi: &[f64],
        first: &Stage,
        stats: &mut HistoryStats,
    ) -> Result<Taken, SolverError> {
        match stepper {
            Stepper::Explicit(_) => self.dormand_prince_step(t, h, nodes, xi, first, stats),
            Stepper::Implicit { model, order, .. } => {
                let model = model.as_ref().ok_or(SolverError::NoConvergence {
                    what: "the stiff creep step (no linear model)",
                    evaluations: 0,
                })?;
                self.extrapolation_step(t, h, nodes, xi, first, model, *order, stats)
            }
        }
    }
}

/// One step by either integrator ([`Adaptive::single_step`]): the new ξ, its error
/// estimate (relative to the tolerance, or for a stiff step to the noise floor where that
/// is higher), the stage at the new point, |hλ| (explicit) or the noise floor relative to
/// the tolerance (stiff), and for a stiff step the fewest sequences that would have let the
/// next one grow by the largest factor (`stiff::free_growth`).
struct Taken {
    xi: Vec<f64>,
    err: f64,
    stage: Stage,
    h_lambda: f64,
    free_order: Option<usize>,
}

/// Where the integrator of a history is: the explicit pair with its stiffness test, or the
/// stiff method with its linear model (recomputed when stale), the steps it took with it,
/// and whether the model is fresh (computed at the state the next step starts from).
enum Stepper {
    Explicit(switch::StiffnessTest),
    Implicit {
        model: Option<stiff::LinearModel>,
        age: usize,
        fresh: bool,
        life: stiff::ModelLife,
        /// The trial of the stiff method against the pair, while it runs.
        trial: Option<switch::Trial>,
        /// The sequences of the next step: the most the tolerance allows
        /// ([`Adaptive::sequences`]), or fewer where those let the steps grow as fast.
        order: usize,
    },
}

impl Stepper {
    /// The stiff method of at most `order` sequences, its linear model still to be computed
    /// (on `trial`, if given).
    fn implicit(trial: Option<switch::Trial>, order: usize) -> Self {
        Self::Implicit {
            model: None,
            age: 0,
            fresh: false,
            life: stiff::ModelLife::new(MODEL_STEPS),
            trial,
            order,
        }
    }
}

/// The adaptive method in a history: ξ on its nodes at the time reached, the stage there
/// (whose creep rate starts the next step), the last accepted state, the step control, the
/// watch on the fold and the work done.
pub(crate) struct AdaptiveRun<'s, 'a, M: MagnetTerm> {
    method: &'s Adaptive<'a, M>,
    nodes: Nodes,
    t: f64,
    xi: Vec<f64>,
    stage: Stage,
    /// The equilibrium at `t` on the output grid, the limit point of its branch and the
    /// least dissipation rate recorded with it.
    eq: Equilibrium,
    limit: LimitPoint,
    min_dissipation: f64,
    control: StepController,
    watch: FoldWatch,
    stepper: Stepper,
    /// Attempts in a row that failed for another reason than their error.
    failures: usize,
    /// The first row when the scene's t = 0 solve is given: its equilibrium, limit pressure
    /// and least dissipation rate (the history itself steps from its own).
    first_row: Option<(Equilibrium, f64, f64)>,
    stats: HistoryStats,
}

impl<'s, 'a, M: MagnetTerm> HistoryMethod for AdaptiveRun<'s, 'a, M> {
    type Settings = &'s Adaptive<'a, M>;

    /// t = 0: the unrelaxed membrane on 8 Chebyshev intervals (above its limit pressure the
    /// history ends at once), then ξ ≡ 1 on the nodes chosen for the tolerance.
    fn start(method: &'s Adaptive<'a, M>) -> Result<Start<Self>, SolverError> {
        let mut stats = HistoryStats::default();
        let w = method.problem.width();
        let nodes0 = Nodes::new(8);
        let xi0 = unrelaxed_at(&method.problem.membrane(0.0), nodes0.len());
        let first = match method.stage(0.0, &nodes0, &xi0, None, &mut stats) {
            Err(SolverError::AboveLimitPressure { .. }) => {
                let (state, _) = method.fold(0.0, &nodes0, &xi0, None, None)?;
                let d = method.least_dissipation(0.0, &state);
                let instability = Box::new(Instability {
                    time: 0.0,
                    state: Some(state),
                });
                stats.rhs_evals = method.rhs_evals.get();
                return Ok(Start::Unstable(instability, stats, Some(d)));
            }
            other => other?,
        };
        // The history steps from its own t = 0 state, whatever was solved before it (so that
        // it is the same history whoever asks), and records as its first row the scene's
        // own t = 0 solve where that is given: one state, one value in the summary,
        // fields.csv and the history.
        let (eq, limit, min_dissipation) =
            method.observe(0.0, &nodes0, &xi0, first.pole_stretch, None)?;
        let first_row = method.initial.map(|(eq, limit)| {
            let d = method.least_dissipation(0.0, eq);
            (eq.clone(), limit.pressure, d)
        });
        let nodes = if w == 0 {
            nodes0
        } else {
            method.choose_nodes(&mut stats)?
        };
        stats.radial_nodes = nodes.len();
        let xi = unrelaxed_at(&method.problem.membrane(0.0), nodes.len());
        let stage = method.stage(0.0, &nodes, &xi, Some(eq.pole_stretch), &mut stats)?;
        let mut control =
            StepController::new(method.problem.material, method.tol, method.problem.spec.end);
        let stepper = if method.integrator == Integrator::Implicit {
            control.set_error_order(method.sequences as f64);
            method.stiff.set(true);
            Stepper::implicit(None, method.sequences)
        } else {
            Stepper::Explicit(switch::StiffnessTest::default())
        };
        Ok(Start::Ready(Self {
            method,
            nodes,
            t: 0.0,
            xi,
            stage,
            eq,
            limit,
            min_dissipation,
            first_row,
            control,
            watch: FoldWatch::new(method.tol, method.problem.spec.end),
            stepper,
            failures: 0,
            stats,
        }))
    }

    fn spec(&self) -> &HistorySpec {
        self.method.problem.spec
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn finished(&self) -> bool {
        !(self.t < self.method.problem.spec.end)
    }

    /// A Dormand–Prince attempt, or with nothing to creep the ramp to the stop.
    fn step(&mut self, stop: f64) -> Result<StepOutcome, SolverError> {
        if self.method.problem.width() == 0 {
            self.ramp(stop)
        } else {
            self.advance(stop)
        }
    }

    fn state(&self) -> HistoryState<'_> {
        if let (0.0, Some((eq, limit, d))) = (self.t, &self.first_row) {
            return HistoryState {
                time: 0.0,
                equilibrium: eq,
                limit_pressure: Some(*limit),
                min_dissipation_rate: Some(*d),
            };
        }
        HistoryState {
            time: self.t,
            equilibrium: &self.eq,
            limit_pressure: Some(self.limit.pressure),
            min_dissipation_rate: Some(self.min_dissipation),
        }
    }

    fn stats(&self) -> HistoryStats {
        HistoryStats {
            rhs_evals: self.method.rhs_evals.get(),
            ..self.stats
        }
    }

    /// The fold state at t_c ends the rows, its limit pressure its own pressure.
    fn fold_row(&self, instability: &Instability) -> Option<(Option<f64>, Option<f64>)> {
        let state = instability.state.as_ref()?;
        let d = self.method.least_dissipation(instability.time, state);
        Some((Some(state.pressure), Some(d)))
    }
}

impl<M: MagnetTerm> AdaptiveRun<'_, '_, M> {
    /// One attempt towards `stop` (Dormand–Prince, or the stiff method once the scene has
    /// tested stiff), once the fold watch has had its say (near the predicted t_c the step is
    /// capped; close enough, t_c is located instead). An attempt whose stages find no
    /// equilibrium, or whose end state cannot be observed, or across which the branch
    /// folds, is rejected and halved; one whose error is too large is rejected and
    /// shortened.
    fn advance(&mut self, stop: f64) -> Result<StepOutcome, SolverError> {
        self.refresh_model();
        match self.watch.approach(self.t) {
            Approach::Locate { span } => {
                if let Some(instability) = self.locate(span)? {
                    return Ok(StepOutcome::Lost(instability));
                }
                self.watch.dismiss();
            }
            Approach::Closing { max_step } => self.control.cap(max_step),
            Approach::Far => {}
        }
        let (method, t) = (self.method, self.t);
        let attempt = self.control.attempt(t, stop);
        let taken = method.single_step(
            &self.stepper,
            t,
            attempt.size,
            &self.nodes,
            &self.xi,
            &self.stage,
            &mut self.stats,
        );
        let Taken {
            xi,
            err,
            stage,
            h_lambda,
            free_order,
        } = match taken {
            Ok(r) => r,
            Err(e) if fold_within(&e) => {
                // A stage found no equilibrium: the fold lies within this step.
                self.watch.no_equilibrium_within(t, attempt.size);
                return self.reject_halved(attempt, e);
            }
            Err(e) if e.kind() == ErrorKind::NoTensionState => {
                // A stage lost its tension state: the stage's ξ, extrapolated over a long
                // step, may have left the branch (a late step of creep P = 0.941 across
                // its fold found a compressed pole at pole stretch 2.49). Shorter steps
                // tell that from a membrane that loses tension for good, which fails them
                // all and ends the history with this cause (`reject_halved`). It predicts
                // no fold: a search for one would bracket the loss of tension instead.
                return self.reject_halved(attempt, e);
            }
            Err(e) => return Err(e),
        };
        // The error is judged against the tolerance divided by t_c's condition κ
        // (docs/model.md §6, "The condition of t_c"). The stiff method's estimate is
        // relative to the larger of the tolerance and its noise floor (h_lambda, relative to
        // the tolerance): tightened, it is judged against the larger of tol/κ and that floor.
        let kappa = self.watch.condition();
        let err = match self.stepper {
            Stepper::Explicit(_) => err * kappa,
            Stepper::Implicit { .. } => err * h_lambda.max(1.0) / h_lambda.max(1.0 / kappa),
        };
        if !StepController::accepts(err) {
            self.stats.rejected += 1;
            if let Stepper::Implicit {
                model,
                fresh: false,
                age,
                life,
                ..
            } = &mut self.stepper
            {
                // A model from an earlier state may be what the error is: renew it once,
                // and retry the same step (the stale model's estimate says nothing of h).
                *model = None;
                life.rejected(*age);
            } else {
                self.control.reject(attempt, err);
            }
            self.full_order();
            return Ok(StepOutcome::Rejected);
        }
        let tn = if attempt.hits_stop {
            stop
        } else {
            t + attempt.size
        };
        let observed = method.observe(tn, &self.nodes, &xi, stage.pole_stretch, Some(&self.limit));
        let (eq, limit, d) = match observed {
            Ok(o) => o,
            Err(e) => return self.reject_halved(attempt, e),
        };
        let before = self.limit.pressure - method.problem.pressure(t);
        let pressure = method.problem.pressure(tn);
        let after = limit.pressure - pressure;
        if self
            .watch
            .folded(t, attempt.size, tn, before, after, pressure)
        {
            let folded = SolverError::AboveLimitPressure {
                pressure,
                limit_pressure: limit.pressure,
            };
            return self.reject_halved(attempt, folded);
        }
        self.failures = 0;
        self.stats.steps += 1;
        self.control.accept(attempt, err);
        (self.t, self.xi, self.stage) = (tn, xi, stage);
        (self.eq, self.limit, self.min_dissipation) = (eq, limit, d);
        if matches!(self.stepper, Stepper::Implicit { .. }) && h_lambda > 1.0 {
            // h_lambda is the stiff step's noise floor: the tolerance was out of reach.
            self.stats.precision_limited += 1;
        }
        self.after_accepted(h_lambda, free_order);
        Ok(if attempt.hits_stop {
            self.watch.passed_stop();
            StepOutcome::ReachedStop
        } else {
            StepOutcome::Accepted
        })
    }

    /// After an accepted step: the explicit pair's stiffness test (only with no fold in
    /// sight, and when the integrator is chosen automatically) and the switch to the stiff
    /// method it calls for, for good or on trial (`switch`); the stiff method's count of
    /// steps with its model, and the end of its trial.
    fn after_accepted(&mut self, h_lambda: f64, free_order: Option<usize>) {
        let automatic = self.method.integrator == Integrator::Automatic;
        let far = matches!(self.watch.approach(self.t), Approach::Far);
        let (t, work) = (self.t, self.work());
        match &mut self.stepper {
            Stepper::Explicit(test) => {
                let trial = match test.after_step(h_lambda, t, work) {
                    switch::Verdict::Explicit => return,
                    switch::Verdict::Stiff => None,
                    switch::Verdict::Trial(trial) => Some(trial),
                };
                if automatic && far {
                    self.stepper = Stepper::implicit(trial, self.method.sequences);
                    self.method.stiff.set(true);
                    self.control.set_error_order(self.method.sequences as f64);
                }
            }
            Stepper::Implicit {
                model,
                age,
                fresh,
                life,
                trial,
                order,
            } => {
                self.stats.implicit_steps += 1;
                *order = free_order.unwrap_or(self.method.sequences);
                self.control.set_error_order(*order as f64);
                if *fresh {
                    life.accepted_fresh();
                }
                *age += 1;
                *fresh = false;
                if let Some(m) = model {
                    let (nodes, xi, stage) = (&self.nodes, &self.xi, &self.stage);
                    self.method.refresh_local(m, self.t, nodes, xi, stage);
                }
                match trial.as_mut().map(|tr| tr.after_step(t, work)) {
                    None | Some(switch::Outcome::Running) => {}
                    Some(switch::Outcome::Won) => *trial = None,
                    Some(switch::Outcome::Lost(test)) => {
                        self.stepper = Stepper::Explicit(test);
                        self.method.stiff.set(false);
                        self.control.set_error_order(EXPLICIT_ERROR_ORDER);
                    }
                }
            }
        }
    }

    /// The stiff method's next step takes all the sequences the tolerance allows (after a
    /// rejection: a step that did not grow freely with fewer).
    fn full_order(&mut self) {
        if let Stepper::Implicit { order, .. } = &mut self.stepper {
            *order = self.method.sequences;
            self.control.set_error_order(*order as f64);
        }
    }

    /// The work of the history so far in equilibria (`switch`): the stages, the stiff
    /// method's probes, and the observation of every accepted state.
    fn work(&self) -> usize {
        self.stats.equilibria + switch::OBSERVATION_WORK * self.stats.steps
    }

    /// Gives the stiff method a linear model at the current state when it has none, when
    /// its model has served its life ([`stiff::ModelLife`], at most [`MODEL_STEPS`] steps),
    /// or when the state has drifted from it ([`MODEL_DRIFT`]).
    pub(super) fn refresh_model(&mut self) {
        let Stepper::Implicit {
            model,
            age,
            fresh,
            life,
            ..
        } = &mut self.stepper
        else {
            return;
        };
        let k = self.method.problem.prestretch;
        let drifted = model.as_ref().is_some_and(|m| {
            let d = (self.stage.pole_stretch - m.pole_stretch).abs();
            d > MODEL_DRIFT * (m.pole_stretch - k).abs()
        });
        let expired = model.is_some() && life.expired(*age);
        if expired && !drifted {
            life.served();
        }
        if model.is_none() || expired || drifted {
            let m = self.method.linear_model(
                self.t,
                &self.nodes,
                &self.xi,
                &self.stage,
                &mut self.stats,
            );
            self.stats.linear_models += 1;
            (*model, *age, *fresh) = (Some(m), 0, true);
        }
    }

    /// Rejects an attempt that failed for another reason than its error (`cause`): the next
    /// one is half as long. A history whose attempts keep failing has stalled: it ends with
    /// the cause once the step is below [`Self::min_step`] (halving further only crawls
    /// towards a state with no equilibrium) or after [`MAX_FAILURES`] failures in a row.
    fn reject_halved(
        &mut self,
        attempt: Attempt,
        cause: SolverError,
    ) -> Result<StepOutcome, SolverError> {
        self.stats.rejected += 1;
        self.failures += 1;
        self.full_order();
        if attempt.size < self.min_step() || self.failures >= MAX_FAILURES {
            return Err(SolverError::HistoryStalled {
                time: self.t,
                reason: format!(
                    "no equilibrium found within {} of it after {} attempts in a row (the \
                     last: {cause})",
                    Number(attempt.size),
                    self.failures
                ),
            });
        }
        self.control.halve(attempt);
        Ok(StepOutcome::Rejected)
    }

    /// The shortest step worth attempting at the current time: 1/1000 of the distance at
    /// which the fold watch locates t_c (tol^(2/3) relative to t, or to the shortest
    /// relaxation time up to 1 near t = 0), so that an approach to a fold is never cut short.
    fn min_step(&self) -> f64 {
        let tau = self
            .method
            .problem
            .material
            .branches()
            .iter()
            .map(|b| b.relaxation_time)
            .fold(1.0, f64::min);
        1e-3 * self.method.tol.powf(2.0 / 3.0) * self.t.max(tau)
    }
}

#[cfg(test)]
mod tests;
