//! One scene's equilibrium problem in solver terms (no file formats), and its solution.
//!
//! Every public function picks the solver monomorphised for the scene's magnet model
//! ([`hmem_physics::visit_magnet`]), so a scene with no field runs no magnetic code and a
//! hyperelastic one carries no internal variables.

use std::ops::ControlFlow;

use hmem_physics::{
    Fibre, Magnet, MagnetTerm, MagnetVisitor, Material, Membrane, Wrinkling, visit_magnet,
};

use crate::collocation::{
    Collocation, CollocationStats, Continuation, ContinuationStats, Discretisation,
};
use crate::creep::Adaptive;
use crate::error::SolverError;
use crate::history::{History, HistorySpec};
use crate::internal::Unrelaxed;
use crate::meridian::Meridian;
use crate::method::Method;
use crate::number::Number;
use crate::paper::PaperProcedure;
use crate::program::Program;
use crate::rk::Stats;
use crate::rules::{self, Input, MAX_TOLERANCE};
use crate::shooting::{Shooting, uniform_grid};
use crate::small_strain;
use crate::solution::{Equilibrium, LimitPoint};
use crate::stepper::HistoryProblem;

/// What is prescribed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Control {
    /// Load control: the pressure P (stable branch).
    Pressure(f64),
    /// Displacement control: the pole stretch λ0; the pressure is found.
    PoleStretch(f64),
}

/// An equilibrium problem at t = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub prestretch: f64,
    pub control: Control,
    pub material: Material,
    pub magnet: Option<Magnet>,
    pub tolerance: f64,
    /// Number of points of the output grid in R (pole and rim included).
    pub output_points: usize,
    /// Whether a compressive stress is flagged or relaxed by tension-field theory
    /// (docs/model.md §6).
    pub wrinkling: Wrinkling,
    /// How the meridian equations are discretised: collocation applies to equilibria under
    /// either control, the limit point and a history's stages with flagged wrinkles; curves
    /// and relaxed wrinkles shoot (docs/model.md §4, §5).
    pub solver: Discretisation,
}

/// How the error estimate was obtained.
pub const ERROR_METHOD: &str = "second resolution: the same solve at a 10x looser tolerance; the estimate is the largest \
     relative change of pole stretch, pole height, volume and limit pressure (conservative); \
     above tolerance 0.01, twice the change against a 10x tighter solve; for a collocated equilibrium and \
     limit point at least their last Chebyshev coefficients relative to their strain and load";

/// The solution of a [`Problem`].
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    pub equilibrium: Equilibrium,
    pub limit: LimitPoint,
    /// Intervals of R that wrinkle across the hoop direction: where σ2 < 0 if wrinkles
    /// are flagged, in the wrinkled state if they are relaxed (docs/model.md §6).
    pub wrinkled: Vec<[f64; 2]>,
    /// Intervals of R with no tension at all (docs/model.md §6).
    pub slack: Vec<[f64; 2]>,
    /// Estimated relative error of the reported scalars (see [`ERROR_METHOD`]).
    pub error_estimate: f64,
    /// The shots' work (none for a scene collocation solved throughout).
    pub stats: Stats,
    /// The collocation solves' work (none for a shot scene).
    pub collocation: CollocationStats,
}

/// A point of the equilibrium curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    pub pole_stretch: f64,
    pub pressure: f64,
    pub pole_height: f64,
    pub volume: f64,
}

/// The equilibrium curve P(λ0) from the flat state through the limit point.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub points: Vec<CurvePoint>,
    pub limit: LimitPoint,
}

/// The solver's operations on a problem, compiled for one magnet type `M` behind this
/// trait, so that a scene with no field runs no magnetic code. [`typed`] picks the type.
trait TypedSolver {
    fn solve(&self, problem: &Problem) -> Result<Report, SolverError>;
    fn solve_with_limit(&self, problem: &Problem)
    -> Result<(Equilibrium, LimitPoint), SolverError>;
    fn equilibrium(&self, problem: &Problem, hint: Option<f64>)
    -> Result<Equilibrium, SolverError>;
    fn limit_point(&self, problem: &Problem) -> Result<LimitPoint, SolverError>;
    fn continued(
        &self,
        problem: &Problem,
        pressures: &[f64],
    ) -> (Vec<Result<Equilibrium, SolverError>>, ContinuationStats);
    fn collocated(&self, problem: &Problem)
    -> Result<(Equilibrium, CollocationStats), SolverError>;
    fn limit_collocated(
        &self,
        problem: &Problem,
    ) -> Result<(LimitPoint, CollocationStats), SolverError>;
    fn slack_when_flat(&self, problem: &Problem) -> Result<bool, SolverError>;
    fn curve(
        &self,
        problem: &Problem,
        n: usize,
        overshoot: f64,
        progress: &mut dyn FnMut(usize) -> ControlFlow<()>,
    ) -> Result<Curve, SolverError>;
    fn paper_equilibrium(
        &self,
        problem: &Problem,
        radial_steps: usize,
        hint: Option<f64>,
    ) -> Result<Equilibrium, SolverError>;
    fn history(
        &self,
        problem: &Problem,
        spec: &HistorySpec,
        initial: Option<&Report>,
        progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<History, SolverError>;
}

/// The magnet term of a problem, as a type.
struct ForMagnet<M: MagnetTerm>(M);

/// Builds the [`TypedSolver`] of a magnet term (the visitor of [`visit_magnet`]).
struct Build;

impl MagnetVisitor for Build {
    type Output = Box<dyn TypedSolver>;
    fn visit<M: MagnetTerm>(self, term: M) -> Box<dyn TypedSolver> {
        Box::new(ForMagnet(term))
    }
}

/// The solver of `problem`'s magnet model (one dynamic call per public function; everything
/// below it is monomorphised).
fn typed(problem: &Problem) -> Box<dyn TypedSolver> {
    visit_magnet(problem.magnet, Build)
}

impl<M: MagnetTerm> ForMagnet<M> {
    fn membrane(&self, problem: &Problem) -> Membrane<M> {
        Membrane::new(problem.material.clone(), self.0).with_wrinkling(problem.wrinkling)
    }

    /// The history problem of `problem` under `spec`.
    fn history_problem<'a>(
        &self,
        problem: &'a Problem,
        spec: &'a HistorySpec,
    ) -> HistoryProblem<'a, M> {
        HistoryProblem {
            prestretch: problem.prestretch,
            material: &problem.material,
            magnet: self.0,
            wrinkling: problem.wrinkling,
            spec,
        }
    }
}

impl<M: MagnetTerm> TypedSolver for ForMagnet<M> {
    fn solve(&self, problem: &Problem) -> Result<Report, SolverError> {
        solve_with(problem, &self.membrane(problem))
    }

    fn solve_with_limit(
        &self,
        problem: &Problem,
    ) -> Result<(Equilibrium, LimitPoint), SolverError> {
        let grid = output_grid(problem.output_points);
        solve_at(problem, &self.membrane(problem), problem.tolerance, &grid)
            .map(|(eq, limit, _, _)| (eq, limit))
    }

    fn equilibrium(
        &self,
        problem: &Problem,
        hint: Option<f64>,
    ) -> Result<Equilibrium, SolverError> {
        equilibrium_with(problem, &self.membrane(problem), hint)
    }

    fn continued(
        &self,
        problem: &Problem,
        pressures: &[f64],
    ) -> (Vec<Result<Equilibrium, SolverError>>, ContinuationStats) {
        continued_with(problem, &self.membrane(problem), pressures)
    }

    fn slack_when_flat(&self, problem: &Problem) -> Result<bool, SolverError> {
        let m = self.membrane(problem);
        with_shooting(problem, &m, problem.tolerance, |s| {
            Ok(small_strain::slack_when_flat(s))
        })
    }

    fn limit_point(&self, problem: &Problem) -> Result<LimitPoint, SolverError> {
        let m = self.membrane(problem);
        with_shooting(problem, &m, problem.tolerance, |s| {
            limit_point_by(s, problem.solver)
        })
    }

    fn collocated(
        &self,
        problem: &Problem,
    ) -> Result<(Equilibrium, CollocationStats), SolverError> {
        let m = self.membrane(problem);
        collocated_with(problem, &m)
    }

    fn limit_collocated(
        &self,
        problem: &Problem,
    ) -> Result<(LimitPoint, CollocationStats), SolverError> {
        let m = self.membrane(problem);
        rules::wrinkling_collocated(problem.wrinkling)?;
        with_shooting(problem, &m, problem.tolerance, |s| {
            let c = Collocation::new(s.meridian.clone(), s.tol);
            let (limit, _) = c
                .limit_point(scan_start(s))
                .ok_or(SolverError::NoConvergence {
                    what: "the collocation limit point",
                    evaluations: c.stats.get().iterations,
                })?;
            Ok((limit, c.stats.get()))
        })
    }

    fn curve(
        &self,
        problem: &Problem,
        n: usize,
        overshoot: f64,
        progress: &mut dyn FnMut(usize) -> ControlFlow<()>,
    ) -> Result<Curve, SolverError> {
        let m = self.membrane(problem);
        with_shooting(problem, &m, problem.tolerance, |s| {
            curve_on(s, problem.prestretch, n, overshoot, progress)
        })
    }

    fn paper_equilibrium(
        &self,
        problem: &Problem,
        radial_steps: usize,
        hint: Option<f64>,
    ) -> Result<Equilibrium, SolverError> {
        let Control::Pressure(p) = problem.control else {
            return Err(SolverError::InvalidInput {
                input: Input::PoleStretch,
                message: "the paper's method is load-controlled: give a pressure".into(),
            });
        };
        rules::paper_steps(1.0, radial_steps, 0.0)?;
        rules::paper_wrinkling(problem.wrinkling)?;
        let spec = HistorySpec {
            end: 0.0,
            outputs: Vec::new(),
            pressure: Program::constant(p.abs()),
            coupling: None,
            method: Method::Paper {
                time_step: 1.0,
                radial_steps,
            },
        };
        let eq = PaperProcedure::new(
            self.history_problem(problem, &spec),
            1.0,
            radial_steps,
            problem.tolerance,
        )
        .initial(hint)?;
        Ok(if p < 0.0 { eq.mirrored() } else { eq })
    }

    fn history(
        &self,
        problem: &Problem,
        spec: &HistorySpec,
        initial: Option<&Report>,
        progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<History, SolverError> {
        if let Method::Paper {
            time_step,
            radial_steps,
        } = spec.method
        {
            rules::paper_wrinkling(problem.wrinkling)?;
            return PaperProcedure::new(
                self.history_problem(problem, spec),
                time_step,
                radial_steps,
                problem.tolerance,
            )
            .run(progress);
        }
        let grid = uniform_grid(problem.output_points);
        Adaptive::new(
            self.history_problem(problem, spec),
            problem.tolerance,
            &grid,
        )
        .with_initial(initial.map(|r| (&r.equilibrium, &r.limit)))
        .with_solver(problem.solver)
        .run(progress)
    }
}

/// Solves the problem at t = 0 (ξ ≡ 1), with its limit point and an error estimate.
pub fn solve(problem: &Problem) -> Result<Report, SolverError> {
    typed(problem)
        .solve(problem)
        .map_err(|e| e.for_state(|| problem.state()))
}

/// The equilibrium and the limit point of its branch, as [`solve`] finds them, without the
/// second resolution of the error estimate (fields on `problem.output_points` points, none
/// if 0).
pub fn solve_with_limit(problem: &Problem) -> Result<(Equilibrium, LimitPoint), SolverError> {
    typed(problem)
        .solve_with_limit(problem)
        .map_err(|e| e.for_state(|| problem.state()))
}

/// The output grid of `n` points; empty for 0 (scalars only).
fn output_grid(n: usize) -> Vec<f64> {
    if n == 0 { Vec::new() } else { uniform_grid(n) }
}

/// The equilibrium alone, on `problem.output_points` points (none if 0): no limit point
/// (unless the Newton solve fails and needs its bracket) and no error estimate. What a sweep
/// needs; [`solve`] gives the full report. `hint` is a pole stretch to start Newton from.
pub fn equilibrium(problem: &Problem, hint: Option<f64>) -> Result<Equilibrium, SolverError> {
    typed(problem)
        .equilibrium(problem, hint)
        .map_err(|e| e.for_state(|| problem.state()))
}

/// The load-controlled equilibria of `problem` at each of `pressures` in turn (its control is
/// ignored), each as [`equilibrium`] finds it with `problem.solver` collocation, but continued
/// from the points before it (`collocation::continuation`): what a sweep's column needs. No
/// fields; a point collocation does not solve shoots, as in [`equilibrium`], and a failed
/// point carries its error. With the work counters of the continuation.
pub fn equilibria_continued(
    problem: &Problem,
    pressures: &[f64],
) -> (Vec<Result<Equilibrium, SolverError>>, ContinuationStats) {
    let (eqs, stats) = typed(problem).continued(problem, pressures);
    let named = eqs
        .into_iter()
        .zip(pressures)
        .map(|(eq, &p)| {
            eq.map_err(|e| {
                e.for_state(|| {
                    Problem {
                        control: Control::Pressure(p),
                        ..problem.clone()
                    }
                    .state()
                })
            })
        })
        .collect();
    (named, stats)
}

fn continued_with<M: MagnetTerm>(
    problem: &Problem,
    m: &Membrane<M>,
    pressures: &[f64],
) -> (Vec<Result<Equilibrium, SolverError>>, ContinuationStats) {
    let mut stats = ContinuationStats::default();
    let eqs = with_shooting(problem, m, problem.tolerance, |s| {
        let c = Collocation::new(s.meridian.clone(), s.tol);
        let mut path: Option<Continuation> = None;
        let mut hint = None;
        let mut slack = None;
        let eqs = pressures
            .iter()
            .map(|&p| {
                // As `controlled` under load control, with the collocation continued.
                let eq = if p != 0.0
                    && p.abs() < small_strain::NODE_PRESSURE
                    && *slack.get_or_insert_with(|| small_strain::slack_when_flat(s))
                {
                    small_strain::under_pressure(s, p.abs(), None, &[])
                } else {
                    rules::pressure(p.abs()).and_then(|p| {
                        match c.continued(p, &mut path, &mut stats) {
                            Some(eq) => Ok(eq),
                            None => s.equilibrium_at(p, None, hint, &[]),
                        }
                    })
                }
                .map(|eq| if p < 0.0 { eq.mirrored() } else { eq });
                // ±P share a pole stretch (mirror images), so any solved point is a warm start.
                hint = eq.as_ref().ok().map(|eq| eq.pole_stretch);
                eq
            })
            .collect();
        let work = c.stats.get();
        stats.iterations = work.iterations;
        stats.residuals = work.residuals;
        Ok(eqs)
    });
    match eqs {
        Ok(eqs) => (eqs, stats),
        Err(e) => (pressures.iter().map(|_| Err(e.clone())).collect(), stats),
    }
}

/// The load-controlled equilibrium by collocation alone, whatever `problem.solver` says, with
/// its work counters: no fallback to shooting, so a scene collocation does not solve is an
/// error (what tests and benchmarks of the discretisation need; [`equilibrium`] falls back).
pub fn equilibrium_collocated(
    problem: &Problem,
) -> Result<(Equilibrium, CollocationStats), SolverError> {
    typed(problem).collocated(problem)
}

fn collocated_with<M: MagnetTerm>(
    problem: &Problem,
    m: &Membrane<M>,
) -> Result<(Equilibrium, CollocationStats), SolverError> {
    let Control::Pressure(p) = problem.control else {
        return Err(SolverError::InvalidInput {
            input: Input::PoleStretch,
            message: "collocation is load-controlled: give a pressure".into(),
        });
    };
    rules::pressure(p)?;
    rules::wrinkling_collocated(problem.wrinkling)?;
    let grid = if problem.output_points == 0 {
        Vec::new()
    } else {
        uniform_grid(problem.output_points)
    };
    let field = Unrelaxed::of(m);
    let meridian = Meridian {
        membrane: m,
        field: &field,
        prestretch: problem.prestretch,
    };
    // The rules of a shooting solve (tolerance, pre-stretch) hold here too.
    let s = Shooting::new(meridian, problem.tolerance)?;
    if p == 0.0 {
        // The flat state is exact: nothing to discretise.
        let flat = s.state(problem.prestretch, 0.0, &grid)?;
        return Ok((flat, CollocationStats::default()));
    }
    let c = Collocation::new(s.meridian, problem.tolerance);
    let eq = c
        .equilibrium_at(p.abs(), None, None, &grid)
        .ok_or(SolverError::NoConvergence {
            what: "the collocation equilibrium",
            evaluations: c.stats.get().iterations,
        })?;
    Ok((if p < 0.0 { eq.mirrored() } else { eq }, c.stats.get()))
}

/// The limit point of the problem's equilibrium curve alone (its control is ignored).
pub fn limit_point(problem: &Problem) -> Result<LimitPoint, SolverError> {
    typed(problem)
        .limit_point(problem)
        .map_err(|e| e.for_state(|| format!("the limit point of the curve{}", problem.setting())))
}

/// The limit point by collocation's extended system alone, whatever `problem.solver` says,
/// with its work counters: no fallback to shooting (tests and benchmarks of the
/// discretisation; [`limit_point`] falls back).
pub fn limit_point_collocated(
    problem: &Problem,
) -> Result<(LimitPoint, CollocationStats), SolverError> {
    typed(problem).limit_collocated(problem)
}

/// Runs `f` with the shooting solver of `problem` at t = 0 (ξ ≡ 1) at tolerance `tol`.
fn with_shooting<M: MagnetTerm, R>(
    problem: &Problem,
    m: &Membrane<M>,
    tol: f64,
    f: impl FnOnce(&Shooting<'_, M, Unrelaxed>) -> Result<R, SolverError>,
) -> Result<R, SolverError> {
    let field = Unrelaxed::of(m);
    let s = Shooting::new(
        Meridian {
            membrane: m,
            field: &field,
            prestretch: problem.prestretch,
        },
        tol,
    )?;
    f(&s)
}

/// Where a scan for the limit point starts, as shooting's does: where the pole is tensile.
fn scan_start<M: MagnetTerm>(s: &Shooting<'_, M, Unrelaxed>) -> f64 {
    let k = problem_k(s);
    let onset = s.tension_onset();
    if onset > k {
        onset * (1.0 + 1e-3)
    } else {
        onset
    }
}

/// Adds the work of the collocation solver `c` to `s`'s counters.
fn tally<M: MagnetTerm>(s: &Shooting<'_, M, Unrelaxed>, c: &Collocation<'_, M, Unrelaxed>) {
    let mut total = s.collocation.get();
    total += c.stats.get();
    s.collocation.set(total);
}

/// The limit point by `solver`: by collocation's extended system where it applies (flagged
/// wrinkles), shooting's scan otherwise and wherever the extended system does not converge.
fn limit_point_by<M: MagnetTerm>(
    s: &Shooting<'_, M, Unrelaxed>,
    solver: Discretisation,
) -> Result<LimitPoint, SolverError> {
    if solver == Discretisation::Collocation {
        let c = Collocation::new(s.meridian.clone(), s.tol);
        let found = c.limit_point(scan_start(s));
        tally(s, &c);
        if let Some((limit, _)) = found {
            return Ok(limit);
        }
    }
    s.limit_point()
}

/// The load-controlled equilibrium at `p ≥ 0` by `solver`: collocation where it applies
/// (P > 0 below the known limit, flagged wrinkles), shooting otherwise and wherever
/// collocation does not converge to the stable branch (shooting then also says why).
fn load_controlled<M: MagnetTerm>(
    s: &Shooting<'_, M, Unrelaxed>,
    solver: Discretisation,
    p: f64,
    limit: Option<&LimitPoint>,
    hint: Option<f64>,
    grid: &[f64],
) -> Result<Equilibrium, SolverError> {
    rules::pressure(p)?;
    let below = limit.is_none_or(|l| p < l.pressure);
    if solver == Discretisation::Collocation && p > 0.0 && below {
        let c = Collocation::new(s.meridian.clone(), s.tol);
        let found = c.equilibrium_at(p, limit, hint, grid);
        tally(s, &c);
        if let Some(eq) = found {
            return Ok(eq);
        }
    }
    s.equilibrium_at(p, limit, hint, grid)
}

/// The equilibrium under `control` on `grid`: under load control the stable branch (its
/// mirror image for P < 0), below `limit` if it is known; under displacement control any
/// point of the curve.
/// The pre-stretch of a shooting problem.
fn problem_k<M: MagnetTerm>(s: &Shooting<'_, M, Unrelaxed>) -> f64 {
    s.meridian.prestretch
}

fn controlled<M: MagnetTerm>(
    s: &Shooting<'_, M, Unrelaxed>,
    solver: Discretisation,
    control: Control,
    limit: Option<&LimitPoint>,
    hint: Option<f64>,
    grid: &[f64],
) -> Result<Equilibrium, SolverError> {
    // A membrane slack when flat is extrapolated from states with strains of 1e-4 below
    // them, where its stretches keep too few digits of its strains (`small_strain`).
    let k = problem_k(s);
    match control {
        Control::Pressure(p) => {
            let eq = if p != 0.0
                && p.abs() < small_strain::NODE_PRESSURE
                && small_strain::slack_when_flat(s)
            {
                small_strain::under_pressure(s, p.abs(), limit, grid)?
            } else {
                load_controlled(s, solver, p.abs(), limit, hint, grid)?
            };
            Ok(if p < 0.0 { eq.mirrored() } else { eq })
        }
        Control::PoleStretch(l0) => {
            if l0 - k < small_strain::NODE_STRAIN && l0 > k && small_strain::slack_when_flat(s) {
                return small_strain::at_pole_stretch(s, l0, grid);
            }
            if solver == Discretisation::Collocation {
                let c = Collocation::new(s.meridian.clone(), s.tol);
                let found = c.pressure_at(l0, None, grid);
                tally(s, &c);
                if let Some(eq) = found {
                    return Ok(eq);
                }
            }
            let p = s.pressure_at(l0, None)?;
            s.state(l0, p, grid)
        }
    }
}

/// The equilibrium by the paper's procedure (`paper.rs`): secant shooting with RK4 on a
/// fixed grid of `radial_steps` intervals, fields on that grid. Load control only.
pub fn equilibrium_paper(
    problem: &Problem,
    radial_steps: usize,
    hint: Option<f64>,
) -> Result<Equilibrium, SolverError> {
    typed(problem)
        .paper_equilibrium(problem, radial_steps, hint)
        .map_err(|e| e.for_state(|| problem.state()))
}

fn equilibrium_with<M: MagnetTerm>(
    problem: &Problem,
    m: &Membrane<M>,
    hint: Option<f64>,
) -> Result<Equilibrium, SolverError> {
    let grid = output_grid(problem.output_points);
    with_shooting(problem, m, problem.tolerance, |s| {
        controlled(s, problem.solver, problem.control, None, hint, &grid)
    })
}

/// Traces the equilibrium curve with `n` points from the flat state to `overshoot` times the
/// limit pole stretch (past the limit point).
pub fn curve(problem: &Problem, n: usize, overshoot: f64) -> Result<Curve, SolverError> {
    curve_until(problem, n, overshoot, &mut |_| ControlFlow::Continue(()))
}

/// [`curve`] with a `progress` called with the number of points done (after the limit
/// point is found, and after each point); when it returns `Break` the curve ends with
/// [`SolverError::Interrupted`] (its `time` is the number of points done).
pub fn curve_until(
    problem: &Problem,
    n: usize,
    overshoot: f64,
    progress: &mut dyn FnMut(usize) -> ControlFlow<()>,
) -> Result<Curve, SolverError> {
    rules::curve(n, overshoot)?;
    typed(problem)
        .curve(problem, n, overshoot, progress)
        .map_err(|e| e.for_state(|| format!("the equilibrium curve{}", problem.setting())))
}

fn solve_at<M: MagnetTerm>(
    problem: &Problem,
    m: &Membrane<M>,
    tol: f64,
    grid: &[f64],
) -> Result<(Equilibrium, LimitPoint, Stats, CollocationStats), SolverError> {
    with_shooting(problem, m, tol, |s| {
        let limit = limit_point_by(s, problem.solver)?;
        let eq = controlled(s, problem.solver, problem.control, Some(&limit), None, grid)?;
        Ok((eq, limit, s.stats.get(), s.collocation.get()))
    })
}

fn solve_with<M: MagnetTerm>(problem: &Problem, m: &Membrane<M>) -> Result<Report, SolverError> {
    let grid = uniform_grid(problem.output_points);
    let (eq, limit, mut stats, mut collocation) = solve_at(problem, m, problem.tolerance, &grid)?;
    // Above 0.01 a 10x looser solve would break the tolerance rule: the comparison is then
    // with a 10x tighter one. Its own error is at most a quarter of the reported one's (the
    // error is of first order in the tolerance, order ≥ 0.6 as the tests measure), so twice
    // the change bounds the reported error.
    let tol = problem.tolerance;
    let (other, factor) = if 10.0 * tol <= MAX_TOLERANCE {
        (10.0 * tol, 1.0)
    } else {
        (0.1 * tol, 2.0)
    };
    let (eq2, limit2, stats2, collocation2) = solve_at(problem, m, other, &[1.0])?;
    stats += stats2;
    // The collocated equilibrium's and limit point's own truncation error (0 if they were
    // shot): a second resolution at the same polynomial degree cannot see it.
    let tail = collocation.tail;
    collocation += collocation2;
    let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(1e-300);
    let error_estimate = [
        rel(eq.pole_stretch, eq2.pole_stretch),
        rel(eq.pole_height, eq2.pole_height),
        rel(eq.volume, eq2.volume),
        rel(limit.pressure, limit2.pressure),
    ]
    .into_iter()
    .filter(|e| e.is_finite())
    .fold(0.0, f64::max)
        * factor;
    let error_estimate = error_estimate.max(tail);
    // Both solves share the precision of the stretches, which a second resolution cannot
    // see: it bounds the estimate from below for a nearly flat membrane.
    let error_estimate = error_estimate.max(with_shooting(problem, m, tol, |s| {
        Ok(small_strain::precision(s, problem.control, eq.pole_stretch))
    })?);
    Ok(Report {
        wrinkled: eq.fields.wrinkled(),
        slack: eq.fields.slack(),
        equilibrium: eq,
        limit,
        error_estimate,
        stats,
        collocation,
    })
}

fn curve_on<M: MagnetTerm>(
    s: &Shooting<'_, M, Unrelaxed>,
    k: f64,
    n: usize,
    overshoot: f64,
    progress: &mut dyn FnMut(usize) -> ControlFlow<()>,
) -> Result<Curve, SolverError> {
    let limit = s.limit_point()?;
    let end = k + overshoot * (limit.pole_stretch - k);
    // Below the tension onset (a compressive magnet term: qu2024 with κ > 0 at k = 1) the
    // pole is in compression, or slack when relaxed, and no pressure holds it: the curve
    // leaves the flat state from the onset, where P → 0 (docs/model.md §4, §6).
    let onset = s.tension_onset();
    let start = if onset > k { onset * (1.0 + 1e-6) } else { k };
    let mut points = vec![CurvePoint {
        pole_stretch: k,
        pressure: 0.0,
        pole_height: 0.0,
        volume: 0.0,
    }];
    let mut hint = None;
    for i in 1..n {
        if progress(i).is_break() {
            return Err(SolverError::Interrupted { time: i as f64 });
        }
        let l0 = start + (end - start) * i as f64 / (n - 1) as f64;
        let p = s.pressure_at(l0, hint)?;
        hint = Some(p);
        let eq = s.state(l0, p, &[1.0])?;
        points.push(CurvePoint {
            pole_stretch: l0,
            pressure: p,
            pole_height: eq.pole_height,
            volume: eq.volume,
        });
    }
    Ok(Curve { points, limit })
}

/// Runs the creep history of `problem` (its control must be a pressure; `spec.pressure` is
/// the pressure program). `progress` is called with the time of every attempted step.
pub fn history(
    problem: &Problem,
    spec: &HistorySpec,
    progress: &mut dyn FnMut(f64),
) -> Result<History, SolverError> {
    history_until(problem, spec, &mut |t| {
        progress(t);
        ControlFlow::Continue(())
    })
}

/// [`history`] with a `progress` that can stop it: when it returns `Break` (the caller was
/// interrupted) the history ends with [`SolverError::Interrupted`] before the next step.
pub fn history_until(
    problem: &Problem,
    spec: &HistorySpec,
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<History, SolverError> {
    history_from(problem, spec, None, progress)
}

/// Checks a history's rules against its problem: those of the spec itself
/// ([`HistorySpec::check`]), the tolerance, and for a membrane slack when flat (k = 1
/// without a field) pressures of 0 or at least [`rules::MIN_SLACK_HISTORY_PRESSURE`].
pub fn check_history(problem: &Problem, spec: &HistorySpec) -> Result<(), SolverError> {
    spec.check()?;
    rules::history_tolerance(problem.tolerance)?;
    if spec.method == Method::Adaptive && typed(problem).slack_when_flat(problem)? {
        rules::slack_history_pressure(&spec.pressure)?;
    }
    Ok(())
}

/// [`history`] from the t = 0 solve `initial` of the same problem ([`solve`]), if done
/// already: the `adaptive` method then records that state as its first row (the paper's
/// records its own).
pub fn history_from(
    problem: &Problem,
    spec: &HistorySpec,
    initial: Option<&Report>,
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<History, SolverError> {
    check_history(problem, spec)?;
    typed(problem)
        .history(problem, spec, initial, progress)
        .map_err(|e| e.for_state(|| format!("the creep history{}", problem.setting())))
}

impl Problem {
    /// The state asked for, as an error names it: `pressure 0.6, zhao2019 coupling 2`.
    pub fn state(&self) -> String {
        let control = match self.control {
            Control::Pressure(p) => format!("pressure {}", Number(p)),
            Control::PoleStretch(l) => format!("pole stretch {}", Number(l)),
        };
        let mut parts = vec![control];
        if self.prestretch != 1.0 {
            parts.push(format!("pre-stretch {}", Number(self.prestretch)));
        }
        if let Some(m) = &self.magnet {
            parts.push(format!(
                "{} coupling {}",
                m.model.name(),
                Number(m.coupling)
            ));
            if m.fibre == Fibre::Normal {
                parts.push("normal fibre".into());
            }
        }
        if self.wrinkling == Wrinkling::Relaxed {
            parts.push("relaxed wrinkling".into());
        }
        parts.join(", ")
    }

    /// What the problem is besides its control and coupling, for the errors of a curve or
    /// a history: ` (pre-stretch 1.1, zhao2019, normal fibre)`, or nothing.
    fn setting(&self) -> String {
        let mut parts = Vec::new();
        if self.prestretch != 1.0 {
            parts.push(format!("pre-stretch {}", Number(self.prestretch)));
        }
        if let Some(m) = &self.magnet {
            parts.push(m.model.name().to_string());
            if m.fibre == Fibre::Normal {
                parts.push("normal fibre".into());
            }
        }
        if self.wrinkling == Wrinkling::Relaxed {
            parts.push("relaxed wrinkling".into());
        }
        if parts.is_empty() {
            String::new()
        } else {
            format!(" ({})", parts.join(", "))
        }
    }
}
