//! The equilibrium at t = 0 under load control by Chebyshev collocation in s = R²
//! (docs/model.md §4, "Collocation"), next to shooting.
//!
//! With r = R a(s), Q = R b(s) (r and Q are odd in R, so a and b are smooth in s and the pole
//! is a regular point), the meridian equations of [`crate::meridian`] read
//!
//!   a + 2 s a'(s) = λ1 cos φ,   b + 2 s b'(s) = W_λ2 + P R a λ1 sin φ,
//!
//! with (λ1, φ) from the local inversion at λ2 = a, A = b, B = −P R a²/2. They are collocated
//! at the n + 1 Chebyshev–Lobatto nodes of s ∈ [0, 1]. At the pole the two equations say the
//! same (W_λ1 = W_λ2 at the equibiaxial pole), so the second is replaced there by the rim
//! condition a(1) = k. Newton's method with the analytic Jacobian (the derivatives of the
//! inversion as in `meridian.rs`) and a dense LU; n grows until the Chebyshev coefficients of
//! a and b have decayed below the tolerance. Pole height and volume are Clenshaw–Curtis
//! quadratures of z'/R, which is even in R.
//!
//! Only the unrelaxed (flagged) energy: the relaxed one is C¹ at a zone boundary, where a
//! polynomial loses its spectral accuracy; such scenes shoot (see [`Discretisation`]).

mod basis;
mod chord;
mod continuation;
mod fold;
mod lu;

use std::cell::{Cell, Ref, RefCell};

use hmem_physics::{MagnetTerm, Membrane, Stretch, Wrinkling};

use crate::internal::InternalState;
use crate::inversion::{Local, invert};
use crate::meridian::{Meridian, Recorded};
use crate::solution::{Equilibrium, Fields, LimitPoint};
use crate::sphere;
use basis::{Basis, antiderivative, clenshaw, clenshaw_many, integral};
use lu::Lu;

pub(crate) use chord::Chord;
pub use chord::ChordStats;
pub(crate) use continuation::Continuation;
pub use continuation::ContinuationStats;
pub use fold::FoldState;

/// How the meridian equations are discretised (scene key `solver`, docs/scene.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Discretisation {
    /// Integration from the pole and Newton on the pole stretch (docs/model.md §4).
    Shooting,
    /// Chebyshev collocation in s = R² with the unrelaxed energy: equilibria under either
    /// control, the limit point, a history's stages and folds; curves and relaxed wrinkles
    /// shoot. The default, being the faster (docs/scene.md, `solver`).
    #[default]
    Collocation,
}

impl Discretisation {
    /// The scene's names, in the order of the variants.
    pub const NAMES: [&'static str; 2] = ["shooting", "collocation"];

    pub fn name(self) -> &'static str {
        match self {
            Self::Shooting => Self::NAMES[0],
            Self::Collocation => Self::NAMES[1],
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "shooting" => Some(Self::Shooting),
            "collocation" => Some(Self::Collocation),
            _ => None,
        }
    }
}

/// Work counters of collocation solves, summed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CollocationStats {
    /// Newton iterations (each one Jacobian, one LU and one solve).
    pub iterations: usize,
    /// Residual evaluations (each n + 1 local inversions).
    pub residuals: usize,
    /// Degree n of the last accepted solve (n + 1 nodes).
    pub degree: usize,
    /// Solves that did not converge to the stable branch (the caller then shoots).
    pub failures: usize,
    /// The largest relative tail of the accepted equilibria and limit points: their
    /// truncation error relative to the strain and the load (0 if none).
    pub tail: f64,
}

impl std::ops::AddAssign for CollocationStats {
    /// Sums the counters; the degree is the largest of the two.
    fn add_assign(&mut self, o: Self) {
        self.iterations += o.iterations;
        self.residuals += o.residuals;
        self.degree = self.degree.max(o.degree);
        self.failures += o.failures;
        self.tail = self.tail.max(o.tail);
    }
}

/// The largest degree tried, and the smallest first one.
pub(crate) const MAX_DEGREE: usize = 128;
const MIN_DEGREE: usize = 6;

/// Newton iterations per degree, and halvings of a step that fails to lower the residual.
const MAX_ITERATIONS: usize = 30;
const MAX_HALVINGS: usize = 10;

/// The caps Newton starts from, as fractions of the estimated λ0 − k.
const CAP_SHRINK: [f64; 3] = [1.0, 0.6, 0.3];

/// The last Chebyshev coefficients of a and b must fall this far below the tolerance. The
/// errors of pole stretch, pole height and volume are measured at 0.002–0.25 of the tail
/// (docs/model.md §4), so the error stays below a tenth of the tolerance.
const TAIL: f64 = 0.5;

/// The first degree: the coefficients of the scenes measured fall by about 10 per degree,
/// so −log10(tol) + 2 usually passes the tail test at once (the decay then sets the next).
fn first_degree(tol: f64) -> usize {
    ((-tol.log10()).ceil() as usize + 2).clamp(MIN_DEGREE, MAX_DEGREE)
}

/// The Lagrange weights at `t` of the polynomial through values at the distinct `times`
/// (what a history's stages and folds are predicted with from the last ones solved).
fn lagrange_weights(times: &[f64], t: f64) -> Vec<f64> {
    (0..times.len())
        .map(|i| {
            let mut l = 1.0;
            for (j, &tj) in times.iter().enumerate() {
                if i != j {
                    l *= (t - tj) / (times[i] - tj);
                }
            }
            l
        })
        .collect()
}

/// The Jacobian of [`Collocation::residual`] written into `out` with its rows `stride` apart
/// (the fold's bordered matrices hold it with a column beside it); `out` must be zero
/// where the Jacobian is.
fn jacobian_into(basis: &Basis, pts: &[Point], out: &mut [f64], stride: usize) {
    let m = basis.len();
    for j in 0..m {
        let two_s = 2.0 * basis.s[j];
        let drow = &basis.diff[j * m..(j + 1) * m];
        // r' row: ∂/∂a (identity + 2s D − f0_a), ∂/∂b (−f0_b).
        let row = &mut out[j * stride..j * stride + 2 * m];
        for (x, d) in row[..m].iter_mut().zip(drow) {
            *x = two_s * d;
        }
        row[j] += 1.0 - pts[j].f_a[0];
        row[m + j] = -pts[j].f_b[0];
        let row = &mut out[(m + j) * stride..(m + j) * stride + 2 * m];
        if j == 0 {
            row[m - 1] = 1.0;
            continue;
        }
        for (x, d) in row[m..].iter_mut().zip(drow) {
            *x = two_s * d;
        }
        row[m + j] += 1.0 - pts[j].f_b[1];
        row[j] = -pts[j].f_a[1];
    }
}

/// yᵀ J for the Jacobian of [`Collocation::residual`], without forming J (the rows of
/// [`jacobian_into`] weighted by y).
fn adjoint_product(basis: &Basis, pts: &[Point], y: &[f64]) -> Vec<f64> {
    let m = basis.len();
    let mut out = vec![0.0; 2 * m];
    for j in 0..m {
        let two_s = 2.0 * basis.s[j];
        let drow = &basis.diff[j * m..(j + 1) * m];
        let ya = y[j];
        for (o, d) in out[..m].iter_mut().zip(drow) {
            *o += ya * two_s * d;
        }
        out[j] += ya * (1.0 - pts[j].f_a[0]);
        out[m + j] -= ya * pts[j].f_b[0];
        let yb = y[m + j];
        if j == 0 {
            out[m - 1] += yb;
            continue;
        }
        for (o, d) in out[m..].iter_mut().zip(drow) {
            *o += yb * two_s * d;
        }
        out[m + j] += yb * (1.0 - pts[j].f_b[1]);
        out[j] -= yb * pts[j].f_a[1];
    }
    out
}

/// The collocation solver for one membrane, internal field and tolerance.
pub struct Collocation<'a, M: MagnetTerm, F: InternalState> {
    pub meridian: Meridian<'a, M, F>,
    pub tol: f64,
    pub stats: Cell<CollocationStats>,
    /// The internal field at the nodes of the last degree solved at (degree, node-major
    /// values): fixed for this solver, and interpolated afresh it cost a fifth of every
    /// residual of a creep history.
    nodal_field: RefCell<Option<(usize, Vec<f64>)>>,
}

/// The local state at one node and the derivatives of the right-hand sides
/// f0 = λ1 cos φ, f1 = W_λ2 + P R a λ1 sin φ with respect to a, b and P.
#[derive(Clone, Copy, Debug)]
struct Point {
    local: Local,
    f: [f64; 2],
    f_a: [f64; 2],
    f_b: [f64; 2],
    f_p: [f64; 2],
    /// z'/R = λ1 sin φ / R (its limit at the pole).
    slope: f64,
    /// The b and P the state was inverted at (a is `local.l2`), and ∂λ1/∂(a, b, P): the
    /// inversion at a nearby (a, b, P) starts from the linearised λ1, one energy evaluation
    /// from the answer after a Newton step instead of two or three.
    b: f64,
    p: f64,
    l1_abp: [f64; 3],
}

impl Point {
    /// λ1 at (a, b, P) to first order from this state (its own λ1 if that is not positive).
    fn guess(&self, a: f64, b: f64, p: f64) -> f64 {
        let [la, lb, lp] = self.l1_abp;
        let l1 = self.local.l1;
        let g = l1 + la * (a - self.local.l2) + lb * (b - self.b) + lp * (p - self.p);
        if g > 0.0 && g.is_finite() { g } else { l1 }
    }
}

/// The local inversion at radius `radius` for (a, b) at pressure `p` and its linearisation:
/// for x = (λ1, φ) solving F(x; A, B, λ2) = 0, dx = −J⁻¹ (F_A dA + F_B dB + F_λ2 dλ2) with
/// λ2 = a, A = b, B = −P R a²/2 (as `meridian::linearise`, in the collocation unknowns).
/// With `exact`, W's derivatives are evaluated afresh at the converged inversion; `xi` is
/// the internal field at `radius`.
#[allow(clippy::too_many_arguments)]
fn point<M: MagnetTerm, F: InternalState>(
    mer: &Meridian<'_, M, F>,
    radius: f64,
    a: f64,
    b: f64,
    p: f64,
    xi: &[f64],
    guess: f64,
    exact: bool,
) -> Option<Point> {
    let bb = -0.5 * p * radius * a * a;
    let mut loc = invert(mer.membrane, a, xi, b, bb, guess)?;
    if exact {
        // The inversion carries the second derivatives by Taylor over its last step (to
        // O(step), docs/model.md §4): the fold test differentiates the Jacobian, which
        // wants them exact at the converged stretch.
        loc.energy = mer.membrane.energy(&loc.stretch(), xi);
    }
    let e = loc.energy;
    let (sin, cos, l1) = (loc.sin, loc.cos, loc.l1);
    let along = e.d1;
    let across = e.dphi / l1;
    let j11 = e.d11;
    let j12 = e.d1phi - across;
    let j21 = e.d1phi / l1 - e.dphi / (l1 * l1);
    let j22 = e.dphiphi / l1 + along;
    let det = j11 * j22 - j12 * j21;
    if !(det != 0.0 && det.is_finite()) {
        return None;
    }
    let solve = |g1: f64, g2: f64| (-(g1 * j22 - g2 * j12) / det, -(j11 * g2 - j21 * g1) / det);
    let (fa, fb, fl2) = ((-cos, sin), (-sin, -cos), (e.d12, e.d2phi / l1));
    let db_da = -p * radius * a;
    let db_dp = -0.5 * radius * a * a;
    let dx_da = solve(fb.0 * db_da + fl2.0, fb.1 * db_da + fl2.1);
    let dx_db = solve(fa.0, fa.1);
    let dx_dp = solve(fb.0 * db_dp, fb.1 * db_dp);
    let dz = l1 * sin;
    let pra = p * radius * a;
    let outputs = |dl1: f64, dphi: f64, da: f64, dp: f64| {
        let d_dz = sin * dl1 + l1 * cos * dphi;
        [
            cos * dl1 - l1 * sin * dphi,
            e.d12 * dl1
                + e.d22 * da
                + e.d2phi * dphi
                + pra * d_dz
                + p * radius * dz * da
                + radius * a * dz * dp,
        ]
    };
    // sin φ / R at the pole: φ = (∂φ/∂B)(∂B/∂R) R + O(R³), ∂B/∂R = −P a²/2.
    let slope = if radius > 0.0 {
        dz / radius
    } else {
        l1 * solve(fb.0, fb.1).1 * (-0.5 * p * a * a)
    };
    Some(Point {
        local: loc,
        f: [l1 * cos, e.d2 + pra * dz],
        f_a: outputs(dx_da.0, dx_da.1, 1.0, 0.0),
        f_b: outputs(dx_db.0, dx_db.1, 0.0, 0.0),
        f_p: outputs(dx_dp.0, dx_dp.1, 0.0, 1.0),
        slope,
        b,
        p,
        l1_abp: [dx_da.0, dx_db.0, dx_dp.0],
    })
}

/// A converged collocation solution at one degree.
struct Solution {
    basis: Basis,
    /// a at the nodes, then b.
    u: Vec<f64>,
    points: Vec<Point>,
    /// dλ0/dP along the branch (positive on the stable branch).
    dl0_dp: f64,
}

impl<'a, M: MagnetTerm, F: InternalState> Collocation<'a, M, F> {
    pub fn new(meridian: Meridian<'a, M, F>, tol: f64) -> Self {
        Self {
            meridian,
            tol,
            stats: Default::default(),
            nodal_field: RefCell::default(),
        }
    }

    fn count(&self, f: impl FnOnce(&mut CollocationStats)) {
        let mut s = self.stats.get();
        f(&mut s);
        self.stats.set(s);
    }

    /// Whether this membrane can be collocated (its energy is smooth: not relaxed).
    pub fn applies(&self) -> bool {
        self.meridian.membrane.wrinkling == Wrinkling::Flagged
    }

    /// The nodal states of `u`, warm-starting each inversion from the guess `l1` (or the
    /// node's own a); `None` if an inversion fails (the state left the tensile domain).
    fn points(
        &self,
        basis: &Basis,
        u: &[f64],
        p: f64,
        guess: Option<&[Point]>,
    ) -> Option<Vec<Point>> {
        self.points_with(basis, u, p, guess, false)
    }

    /// [`Self::points`], with the energy's derivatives evaluated afresh at every converged
    /// inversion if `exact` (what the fold test needs).
    fn points_with(
        &self,
        basis: &Basis,
        u: &[f64],
        p: f64,
        guess: Option<&[Point]>,
        exact: bool,
    ) -> Option<Vec<Point>> {
        let mut pts = Vec::with_capacity(basis.len());
        self.points_into(basis, u, p, guess, exact, &mut pts)?;
        Some(pts)
    }

    /// [`Self::points_with`] into `pts` (cleared first), so that an iteration can keep its
    /// buffers: `None` if an inversion fails.
    fn points_into(
        &self,
        basis: &Basis,
        u: &[f64],
        p: f64,
        guess: Option<&[Point]>,
        exact: bool,
        pts: &mut Vec<Point>,
    ) -> Option<()> {
        self.count(|s| s.residuals += 1);
        let m = basis.len();
        let w = self.meridian.field.len();
        let nodal = self.nodal_field(basis);
        pts.clear();
        for j in 0..m {
            let g = guess.map_or(u[j], |g| g[j].guess(u[j], u[m + j], p));
            pts.push(point(
                &self.meridian,
                basis.radius[j],
                u[j],
                u[m + j],
                p,
                &nodal[j * w..(j + 1) * w],
                g,
                exact,
            )?);
        }
        Some(())
    }

    /// The internal field at the nodes of `basis`, node-major (interpolated once per degree).
    fn nodal_field(&self, basis: &Basis) -> Ref<'_, [f64]> {
        let w = self.meridian.field.len();
        let current = matches!(&*self.nodal_field.borrow(), Some((n, _)) if *n == basis.n);
        if !current {
            let mut values = vec![1.0; w * basis.len()];
            for (x, &radius) in values.chunks_exact_mut(w.max(1)).zip(&basis.radius) {
                self.meridian.field.at(radius, &mut x[..w]);
            }
            *self.nodal_field.borrow_mut() = Some((basis.n, values));
        }
        Ref::map(self.nodal_field.borrow(), |f| {
            f.as_ref().map_or(&[][..], |(_, v)| &v[..])
        })
    }

    /// The collocation residual: rows 0..m are r' = λ1 cos φ at each node, row m the rim
    /// condition a(1) = k, rows m + j (j ≥ 1) Q' = W_λ2 + P r z' at node j.
    fn residual(&self, basis: &Basis, u: &[f64], pts: &[Point]) -> Vec<f64> {
        let m = basis.len();
        let mut res = vec![0.0; 2 * m];
        for j in 0..m {
            let row = &basis.diff[j * m..(j + 1) * m];
            let da: f64 = row.iter().zip(&u[..m]).map(|(d, a)| d * a).sum();
            let db: f64 = row.iter().zip(&u[m..]).map(|(d, b)| d * b).sum();
            let two_s = 2.0 * basis.s[j];
            res[j] = u[j] + two_s * da - pts[j].f[0];
            if j > 0 {
                res[m + j] = u[m + j] + two_s * db - pts[j].f[1];
            }
        }
        res[m] = u[m - 1] - self.meridian.prestretch;
        res
    }

    /// The Jacobian of [`Self::residual`], row-major (2m)².
    fn jacobian(&self, basis: &Basis, pts: &[Point]) -> Vec<f64> {
        let w = 2 * basis.len();
        let mut jac = vec![0.0; w * w];
        jacobian_into(basis, pts, &mut jac, w);
        jac
    }

    /// Newton at one degree from `u`; the solution, or `None` if it does not converge.
    fn newton(&self, basis: Basis, u: Vec<f64>, p: f64) -> Option<Solution> {
        self.newton_tangent(basis, u, p, None).map(|(sol, _)| sol)
    }

    /// [`Self::newton`], with the tangent du/dP along the branch from the last factorisation
    /// (what a continuation in P extrapolates with), its inversions started from the nodal
    /// states `near` (of a nearby solution at this degree) if given.
    fn newton_tangent(
        &self,
        basis: Basis,
        mut u: Vec<f64>,
        p: f64,
        near: Option<&[Point]>,
    ) -> Option<(Solution, Vec<f64>)> {
        let m = basis.len();
        let mut pts = self.points(&basis, &u, p, near)?;
        let mut res = self.residual(&basis, &u, &pts);
        let norm = |r: &[f64]| r.iter().fold(0.0_f64, |n, x| n.max(x.abs()));
        // Quadratic convergence leaves an error ~ step² after a step this small: 1000× below
        // the tolerance.
        let done = (1e-3 * self.tol).sqrt();
        for _ in 0..MAX_ITERATIONS {
            self.count(|s| s.iterations += 1);
            let lu = Lu::new(self.jacobian(&basis, &pts), 2 * m)?;
            let step: Vec<f64> = lu.solve(&res).into_iter().map(|x| -x).collect();
            // The step relative to the strain and load it corrects (`sizes`).
            let [sa, sb] = Self::sizes(&u);
            let size = (norm(&step[..m]) / sa).max(norm(&step[m..]) / sb);
            let r0 = norm(&res);
            let mut t = 1.0;
            let mut accepted = None;
            for _ in 0..MAX_HALVINGS {
                let trial: Vec<f64> = u.iter().zip(&step).map(|(u, d)| u + t * d).collect();
                if let Some(tp) = self.points(&basis, &trial, p, Some(&pts)) {
                    let tr = self.residual(&basis, &trial, &tp);
                    // A full step that small is taken as it is (the residual is at round-off).
                    if norm(&tr) < (1.0 - 1e-4 * t) * r0 || (t == 1.0 && size <= done) {
                        accepted = Some((trial, tp, tr));
                        break;
                    }
                }
                t *= 0.5;
            }
            let (nu, np, nr) = accepted?;
            (u, pts, res) = (nu, np, nr);
            if t == 1.0 && size <= done {
                // dλ0/dP from the last factorisation: J du/dP = −∂res/∂P.
                let mut rp = vec![0.0; 2 * m];
                for j in 0..m {
                    rp[j] = pts[j].f_p[0];
                    if j > 0 {
                        rp[m + j] = pts[j].f_p[1];
                    }
                }
                let tangent = lu.solve(&rp);
                let sol = Solution {
                    basis,
                    u,
                    points: pts,
                    dl0_dp: tangent[0],
                };
                return Some((sol, tangent));
            }
        }
        None
    }

    /// Counts an accepted equilibrium or limit point: its degree and its relative tail.
    fn accepted(&self, sol: &Solution) {
        let tail = Self::relative_tail(sol);
        self.count(|s| {
            s.degree = sol.basis.n;
            s.tail = s.tail.max(tail);
        });
    }

    /// The last two Chebyshev coefficients of a and of b over the strain and the load they
    /// describe ([`Self::sizes`]), the larger: the truncation error relative to the
    /// deformation. The relative errors of pole stretch, pole height and volume were
    /// measured below it (at P = 0.001, 0.6 and 1.8, degree 6: 1.7e-6 against 1.6e-5, 2.4e-7
    /// against 8.9e-6, 5.2e-6 against 7.4e-4), where a second resolution at the same degree
    /// sees no change: it is the floor of a collocated solve's error estimate.
    fn relative_tail(sol: &Solution) -> f64 {
        let [a, b] = Self::last_coefficients(sol);
        let [strain, load] = Self::sizes(&sol.u);
        (a / strain).max(b / load)
    }

    /// The largest of the last two Chebyshev coefficients of a and b: the truncation error.
    fn tail(sol: &Solution) -> f64 {
        let [a, b] = Self::last_coefficients(sol);
        a.max(b)
    }

    /// The larger magnitude of the last two Chebyshev coefficients, of a and of b.
    fn last_coefficients(sol: &Solution) -> [f64; 2] {
        let m = sol.basis.len();
        [&sol.u[..m], &sol.u[m..]].map(|v| {
            let c = sol.basis.coefficients(v);
            c[m - 2].abs().max(c[m - 1].abs())
        })
    }

    /// The scales a Newton step in a and in b is measured against: the strain, max |a − 1|,
    /// and max |b|, each at most 1. A nearly flat membrane's tension is of its strain and
    /// its slope of b over the tension, so an absolute step test stopped Newton after one
    /// step there (k = 1, P = 1e-4: the pole height 4.5 % off at tolerance 1e-4).
    pub(crate) fn sizes(u: &[f64]) -> [f64; 2] {
        let m = u.len() / 2;
        let strain = u[..m].iter().fold(0.0f64, |s, a| s.max((a - 1.0).abs()));
        let load = u[m..].iter().fold(0.0f64, |s, b| s.max(b.abs()));
        [strain, load].map(|x| x.clamp(1e-300, 1.0))
    }

    /// The spherical cap of uniform stretch `l0` over the ring (`sphere.rs`) at the nodes.
    fn cap(&self, basis: &Basis, l0: f64) -> Vec<f64> {
        let k = self.meridian.prestretch;
        let m = basis.len();
        let theta = sphere::half_angle((k / l0).min(1.0 - 1e-12));
        let rho = l0 / theta;
        let mut xi = vec![1.0; self.meridian.field.len()];
        let mut u = vec![0.0; 2 * m];
        for j in 0..m {
            let radius = basis.radius[j];
            let a = if radius > 0.0 {
                rho * (theta * radius).sin() / radius
            } else {
                l0
            };
            let phi = -theta * radius;
            self.meridian.field.at(radius, &mut xi);
            let e = self
                .meridian
                .membrane
                .energy(&Stretch::new(l0, a, phi), &xi);
            let (sin, cos) = phi.sin_cos();
            u[j] = a;
            u[m + j] = e.d1 * cos - e.dphi / l0 * sin;
        }
        u
    }

    /// Load control: the stable equilibrium at pressure `p > 0` (below `limit` if known), with
    /// fields on `grid`; `hint` is a pole stretch near the answer. `None` if Newton does not
    /// converge to the stable branch up to degree 128; the caller then shoots, which also
    /// diagnoses why (above the limit pressure, no tension state, ...).
    pub fn equilibrium_at(
        &self,
        p: f64,
        limit: Option<&LimitPoint>,
        hint: Option<f64>,
        grid: &[f64],
    ) -> Option<Equilibrium> {
        let sol = self.solve(p, limit, hint);
        if sol.is_none() {
            self.count(|s| s.failures += 1);
        }
        let sol = sol?;
        self.accepted(&sol);
        self.state(&sol, p, grid)
    }

    fn solve(&self, p: f64, limit: Option<&LimitPoint>, hint: Option<f64>) -> Option<Solution> {
        let k = self.meridian.prestretch;
        if !(p > 0.0 && p.is_finite() && self.applies()) {
            return None;
        }
        let max = limit.map_or(f64::INFINITY, |l| l.pole_stretch);
        let l0 = hint
            .filter(|h| *h > k && *h < max)
            .unwrap_or_else(|| sphere::pole_stretch_coarse(self.meridian.membrane, k, p));
        let stable = |sol: &Solution| {
            // The stable branch: λ0 rises with P, above the flat state and below the fold.
            let l0 = sol.u[0];
            sol.dl0_dp > 0.0 && l0 > k && l0 <= max
        };
        // The cap estimate can lie past the fold (a stiffening field), where Newton finds
        // the unstable branch or none: then caps closer to the flat state.
        let first = first_degree(self.tol);
        let mut sol = None;
        for shrink in CAP_SHRINK {
            let basis = Basis::new(first);
            let u = self.cap(&basis, k + shrink * (l0 - k));
            if let Some(s) = self.newton(basis, u, p).filter(stable) {
                sol = Some(s);
                break;
            }
        }
        self.raised(sol?, p, stable)
    }

    /// `sol`, or the solution at the degree its coefficients' decay asks for if its tail is
    /// above the bar (on the branch `stable` accepts); `None` past [`MAX_DEGREE`].
    fn raised(
        &self,
        mut sol: Solution,
        p: f64,
        stable: impl Fn(&Solution) -> bool,
    ) -> Option<Solution> {
        loop {
            let tail = Self::tail(&sol);
            let n = sol.basis.n;
            if tail <= TAIL * self.tol {
                return Some(sol);
            }
            if n >= MAX_DEGREE {
                return None;
            }
            // The coefficients decay geometrically: the degree that brings the tail below
            // the bar, from the decay rate seen so far, with a margin; at least 1.5× n.
            let next = Self::next_degree(&sol, TAIL * self.tol)
                .max(n + n / 2)
                .min(MAX_DEGREE);
            let basis = Basis::new(next);
            let u = Self::interpolated(&sol, &basis);
            sol = self.newton(basis, u, p).filter(&stable)?;
        }
    }

    /// The equilibrium at pressure `p` at the fixed degree `n` (no tail test), with the
    /// tail of its coefficients: what the convergence tests measure.
    #[cfg(test)]
    pub(crate) fn at_degree(&self, p: f64, n: usize) -> Option<(Equilibrium, f64)> {
        let k = self.meridian.prestretch;
        let basis = Basis::new(n);
        let u = self.cap(&basis, sphere::pole_stretch(self.meridian.membrane, k, p));
        let sol = self.newton(basis, u, p)?;
        let tail = Self::tail(&sol);
        Some((self.state(&sol, p, &[])?, tail))
    }

    /// The degree at which the geometric decay of the coefficients of a and b reaches `bar`.
    fn next_degree(sol: &Solution, bar: f64) -> usize {
        let m = sol.basis.len();
        let mut worst = 0usize;
        for v in [&sol.u[..m], &sol.u[m..]] {
            let c = sol.basis.coefficients(v);
            let head = c[1].abs().max(c[2].abs()).max(1e-300);
            let tail = c[m - 2].abs().max(c[m - 1].abs()).max(1e-300);
            // |c_j| ≈ head ρ^j between j = 1.5 and n − 0.5.
            let rate = (tail / head).ln() / (m as f64 - 3.0);
            if rate < 0.0 {
                let need = ((bar / head).ln() / rate).ceil() as usize + 3;
                worst = worst.max(need);
            } else {
                worst = MAX_DEGREE;
            }
        }
        worst
    }

    /// The solution at the nodes of `to` by barycentric interpolation.
    fn interpolated(sol: &Solution, to: &Basis) -> Vec<f64> {
        let m = sol.basis.len();
        let mt = to.len();
        let mut out = vec![0.0; 2 * mt];
        let mut both = Vec::with_capacity(2 * m);
        for j in 0..m {
            both.push(sol.u[j]);
            both.push(sol.u[m + j]);
        }
        for (j, &radius) in to.radius.iter().enumerate() {
            let mut v = [0.0; 2];
            sol.basis.nodes.interpolate(&both, 2, radius, &mut v);
            out[j] = v[0];
            out[mt + j] = v[1];
        }
        out
    }

    /// Whether the internal field carries a dashpot shear (the free fibre of a rotating
    /// magnet, docs/model.md §3) that is not zero at some node of `basis`.
    fn sheared(&self, basis: &Basis) -> bool {
        let per_branch = Membrane::<M>::per_branch();
        let field = self.meridian.field;
        if per_branch != 3 || field.is_empty() {
            return false;
        }
        let mut xi = vec![0.0; field.len()];
        basis.radius.iter().any(|&r| {
            field.at(r, &mut xi);
            xi.iter().skip(2).step_by(3).any(|s| *s != 0.0)
        })
    }

    /// The equilibrium of a converged solution: pole height and volume by quadrature, fields
    /// on `grid` by interpolation of a and b and a fresh inversion.
    fn state(&self, sol: &Solution, p: f64, grid: &[f64]) -> Option<Equilibrium> {
        let basis = &sol.basis;
        let m = basis.len();
        let mut slope: Vec<f64> = sol.points.iter().map(|q| q.slope).collect();
        if self.sheared(basis) {
            // A dashpot shear s (odd in R) turns the pole's meridian through its torque, by
            // ds/dR, which the pole value of z'/R from ∂φ/∂B leaves out: the pole value is
            // then that of the interpolant of degree n − 1 through the other nodes,
            // Σ_{j≥1} w_j f_j / Σ_{j≥1} w_j with the Lobatto weights w_j (barycentric
            // weights without the pole node: w_j (s_j − s_0)).
            let (mut num, mut den) = (0.0, 0.0);
            for (j, f) in slope.iter().enumerate().skip(1) {
                let w = if j % 2 == 0 { 1.0 } else { -1.0 } * if j == m - 1 { 0.5 } else { 1.0 };
                num += w * f;
                den += w;
            }
            slope[0] = num / den;
        }
        // z(R) − z(0) = ∫ z' dR = ½ ∫₀^s (z'/R) ds; the antiderivative in x = 2s − 1 is twice
        // the one in s.
        let z_coeffs = antiderivative(&basis.coefficients(&slope));
        // Zero at the pole exactly (the series vanishes there up to round-off), so that the
        // field's height at R = 0 is the pole height to the last bit.
        let z_at = |radius: f64| {
            if radius == 0.0 {
                0.0
            } else {
                0.25 * clenshaw(&z_coeffs, 2.0 * radius * radius - 1.0)
            }
        };
        let pole_height = -z_at(1.0);
        // V = −π ∫ r² z' dR = −(π/2) ∫₀¹ a² s (z'/R) ds.
        let integrand: Vec<f64> = (0..m)
            .map(|j| sol.u[j] * sol.u[j] * basis.s[j] * slope[j])
            .collect();
        let volume = -0.5 * std::f64::consts::PI * integral(&basis.coefficients(&integrand));
        let l0 = sol.u[0];
        // The series of z, a, b and the nodal λ1, summed together at each output point (one
        // Clenshaw recurrence of four components, where barycentric interpolation divided
        // by every node's distance). The interpolated λ1 starts each inversion within the
        // truncation error of its answer (the last output point's λ1 was 1e-3 away on 101
        // points, a Newton step more); a and b have one coefficient fewer than z.
        // (None without an output grid, as on a sweep's continued points, where the transforms
        // cost 4 % of a point.)
        let series: Vec<[f64; 4]> = if grid.is_empty() {
            Vec::new()
        } else {
            let nodal_l1: Vec<f64> = sol.points.iter().map(|q| q.local.l1).collect();
            let [ca, cb, cl] =
                [&sol.u[..m], &sol.u[m..], &nodal_l1[..]].map(|v| basis.coefficients(v));
            (0..z_coeffs.len())
                .map(|k| {
                    let at = |c: &[f64]| c.get(k).copied().unwrap_or(0.0);
                    [z_coeffs[k], at(&ca), at(&cb), at(&cl)]
                })
                .collect()
        };
        let mut rec = Recorded::with_capacity(grid.len());
        let mut xi = vec![1.0; self.meridian.field.len()];
        // The fields take ξ as interpolated here for the inversions.
        let mut xi_grid = Vec::with_capacity(xi.len() * grid.len());
        for &radius in grid {
            let [z, a, b, l1] = clenshaw_many(&series, 2.0 * radius * radius - 1.0);
            self.meridian.field.at(radius, &mut xi);
            xi_grid.extend_from_slice(&xi);
            let bb = -0.5 * p * radius * a * a;
            let loc = invert(self.meridian.membrane, a, &xi, b, bb, l1)?;
            rec.radius.push(radius);
            rec.r.push(radius * a);
            // As z_at: zero at the pole exactly.
            rec.z.push(if radius == 0.0 { 0.0 } else { 0.25 * z });
            rec.local.push(loc);
        }
        Some(Equilibrium {
            pressure: p,
            pole_stretch: l0,
            pole_height,
            volume,
            fields: Fields::from_recorded(&rec, pole_height).with_internal_values(
                self.meridian.membrane,
                &xi_grid,
                xi.len(),
            ),
        })
    }
}

#[cfg(test)]
mod tests;
