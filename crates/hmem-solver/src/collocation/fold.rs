//! Displacement control and the limit point by collocation (docs/model.md §4, "Collocation:
//! the pressure as an unknown"). The collocation residual F(u, P) of the parent module gets
//! the pressure as one more unknown, closed by
//!
//! - the pole stretch, a(0) = λ0 (displacement control): Newton on the bordered matrix
//!   [J F_P; e₀ᵀ 0], whose solve with the right-hand side (0, 1) is also the tangent
//!   (du/dλ0, dP/dλ0) of the equilibrium curve;
//! - the fold condition g(u, P) = 0 of a bordered test function (Govaerts' minimally extended
//!   system, as MATCONT and BifurcationKit use): [J b; cᵀ 0][v; g] = [0; 1], g = 0 exactly
//!   where J is singular. Its gradient is g_x = −wᵀ (∂J/∂x) v with the adjoint
//!   [Jᵀ c; bᵀ 0][w; g] = [0; 1]; the second derivatives (∂J/∂x_i) v = ∂(J(u + εv))/∂ε e_i
//!   by symmetry, a central difference of two Jacobians along v.

use super::*;

/// The equilibrium curve at one degree: a converged state under displacement control, or the
/// fold.
pub(super) struct CurveSolution {
    pub sol: Solution,
    pub p: f64,
    /// dP/dλ0 along the curve (positive on the stable branch, zero at the fold).
    pub dp_dl0: f64,
    /// du/dλ0 along the curve (at the fold: the null vector of J, normalised).
    pub tangent: Vec<f64>,
}

/// The fold of a collocation solve, kept to start the next fold search from (a creep
/// history's folds move little from one step to the next).
#[derive(Clone, Debug)]
pub struct FoldState {
    degree: usize,
    u: Vec<f64>,
    p: f64,
    tangent: Vec<f64>,
}

impl FoldState {
    /// The fold at `t` predicted from `kept` (abscissa, fold) by the polynomial through them
    /// (a creep history's fold moves smoothly with time and with its internal field, which
    /// the abscissae measure), `None` across a change of degree, with fewer than two folds,
    /// or when `t` lies more than `reach` of their span beyond the newest.
    pub fn predicted(kept: &[(f64, FoldState)], t: f64, reach: f64) -> Option<FoldState> {
        let (newest_t, newest) = kept.last()?;
        let span = kept
            .iter()
            .map(|k| (k.0 - newest_t).abs())
            .fold(0.0, f64::max);
        let same = kept.iter().all(|k| k.1.degree == newest.degree);
        if kept.len() < 2 || !same || !(span > 0.0) || (t - newest_t).abs() > reach * span {
            return None;
        }
        let times: Vec<f64> = kept.iter().map(|k| k.0).collect();
        let mut u = vec![0.0; newest.u.len()];
        let mut p = 0.0;
        for (l, (_, f)) in lagrange_weights(&times, t).into_iter().zip(kept) {
            u.iter_mut().zip(&f.u).for_each(|(o, x)| *o += l * x);
            p += l * f.p;
        }
        (p.is_finite() && u.iter().all(|x| x.is_finite())).then(|| FoldState {
            degree: newest.degree,
            u,
            p,
            tangent: newest.tangent.clone(),
        })
    }
}

/// The max norm.
fn norm(r: &[f64]) -> f64 {
    r.iter().fold(0.0_f64, |n, x| n.max(x.abs()))
}

/// `v / ‖v‖∞`.
fn normalised(v: &[f64]) -> Vec<f64> {
    let n = norm(v).max(1e-300);
    v.iter().map(|x| x / n).collect()
}

/// The row-major (w + 1)² matrix [J col; rowᵀ corner] for the Jacobian J of the residual at
/// `pts` (w = 2(n + 1)).
fn bordered(basis: &Basis, pts: &[Point], col: &[f64], row: &[f64], corner: f64) -> Vec<f64> {
    let w = 2 * basis.len();
    let mut out = vec![0.0; (w + 1) * (w + 1)];
    jacobian_into(basis, pts, &mut out, w + 1);
    for i in 0..w {
        out[i * (w + 1) + w] = col[i];
    }
    out[w * (w + 1)..w * (w + 1) + w].copy_from_slice(row);
    out[(w + 1) * (w + 1) - 1] = corner;
    out
}

/// The unit vector e_w of length w + 1 (the right-hand side of the bordered solves).
fn last_unit(w: usize) -> Vec<f64> {
    let mut e = vec![0.0; w + 1];
    e[w] = 1.0;
    e
}

/// The pole stretches the limit-point scan visits above its start, relative to the
/// pre-stretch (the fold of a clamped membrane lies near twice it): those of shooting's scan.
const SCAN: [f64; 11] = [0.1, 0.3, 0.6, 1.0, 1.5, 2.2, 3.0, 4.0, 5.5, 7.5, 10.0];

/// Regula falsi steps on the scan's bracket before the extended system is given up.
const BRACKET_STEPS: usize = 6;

impl<M: MagnetTerm, F: InternalState> Collocation<'_, M, F> {
    /// ∂res/∂P at the nodes (the rim row has none).
    pub(super) fn pressure_column(pts: &[Point]) -> Vec<f64> {
        let m = pts.len();
        let mut col = vec![0.0; 2 * m];
        for j in 0..m {
            col[j] = -pts[j].f_p[0];
            if j > 0 {
                col[m + j] = -pts[j].f_p[1];
            }
        }
        col
    }

    /// Newton under displacement control at one degree: F(u, P) = 0, a(0) = λ0, from
    /// (u, P); the state and the tangent of the curve, or `None`.
    fn newton_displacement(
        &self,
        basis: Basis,
        mut u: Vec<f64>,
        mut p: f64,
        l0: f64,
    ) -> Option<CurveSolution> {
        let w = 2 * basis.len();
        let mut pts = self.points(&basis, &u, p, None)?;
        let with_pole = |mut r: Vec<f64>, u: &[f64]| {
            r.push(u[0] - l0);
            r
        };
        let mut res = with_pole(self.residual(&basis, &u, &pts), &u);
        let done = (1e-3 * self.tol).sqrt();
        let mut pole = vec![0.0; w];
        pole[0] = 1.0;
        for _ in 0..MAX_ITERATIONS {
            self.count(|s| s.iterations += 1);
            let col = Self::pressure_column(&pts);
            let lu = Lu::new(bordered(&basis, &pts, &col, &pole, 0.0), w + 1)?;
            let step: Vec<f64> = lu.solve(&res).into_iter().map(|x| -x).collect();
            let size = norm(&step);
            let r0 = norm(&res);
            let mut t = 1.0;
            let mut accepted = None;
            for _ in 0..MAX_HALVINGS {
                let trial: Vec<f64> = u.iter().zip(&step).map(|(u, d)| u + t * d).collect();
                let tp_p = p + t * step[w];
                if tp_p > 0.0
                    && let Some(tp) = self.points(&basis, &trial, tp_p, Some(&pts))
                {
                    let tr = with_pole(self.residual(&basis, &trial, &tp), &trial);
                    if norm(&tr) < (1.0 - 1e-4 * t) * r0 || (t == 1.0 && size <= done) {
                        accepted = Some((trial, tp_p, tp, tr));
                        break;
                    }
                }
                t *= 0.5;
            }
            let (nu, np, npts, nr) = accepted?;
            (u, p, pts, res) = (nu, np, npts, nr);
            if t == 1.0 && size <= done {
                let x = lu.solve(&last_unit(w));
                return Some(CurveSolution {
                    sol: Solution {
                        basis,
                        u,
                        points: pts,
                        dl0_dp: 1.0 / x[w],
                    },
                    p,
                    dp_dl0: x[w],
                    tangent: x[..w].to_vec(),
                });
            }
        }
        None
    }

    /// The fold test at (u, P): g of the bordered system [J b; cᵀ 0][v; g] = [0; 1] with b =
    /// `border`, c = `tangent`, the null vectors v and w (adjoint), and the gradient
    /// (g_u, g_P).
    /// Also returns the factorised bordered matrix.
    #[allow(clippy::type_complexity)]
    fn fold_test(
        &self,
        basis: &Basis,
        u: &[f64],
        p: f64,
        pts: &[Point],
        border: &[f64],
        tangent: &[f64],
    ) -> Option<(f64, Vec<f64>, Vec<f64>, Vec<f64>, f64, Lu)> {
        let w = 2 * basis.len();
        let lu = Lu::new(bordered(basis, pts, border, tangent, 0.0), w + 1)?;
        let e = last_unit(w);
        let x = lu.solve(&e);
        let y = lu.solve_transposed(&e);
        let (v, g) = (&x[..w], x[w]);
        let adj = &y[..w];
        // (∂J/∂u_i) v = ∂(J(u + εv) e_i)/∂ε and (∂F_P/∂u) v = ∂F_P(u + εv)/∂ε: central
        // differences of J and F_P along v (all else in the residual is linear in u).
        let scale = norm(v).max(1e-300);
        let h = 1e-5 * norm(u).max(1.0) / scale;
        // Only wᵀ J is needed of the shifted Jacobians: formed row by row, not as matrices.
        let shifted = |sign: f64| -> Option<(Vec<f64>, Vec<f64>)> {
            let us: Vec<f64> = u.iter().zip(v).map(|(u, v)| u + sign * h * v).collect();
            let ps = self.points_with(basis, &us, p, Some(pts), true)?;
            Some((adjoint_product(basis, &ps, adj), Self::pressure_column(&ps)))
        };
        let (jp, cp) = shifted(1.0)?;
        let (jm, cm) = shifted(-1.0)?;
        let g_u: Vec<f64> = jp
            .iter()
            .zip(&jm)
            .map(|(a, b)| -(a - b) / (2.0 * h))
            .collect();
        let g_p = -(0..w)
            .map(|r| adj[r] * (cp[r] - cm[r]) / (2.0 * h))
            .sum::<f64>();
        Some((g, v.to_vec(), adj.to_vec(), g_u, g_p, lu))
    }

    /// Newton on the minimally extended system F(u, P) = 0, g(u, P) = 0 at one degree from
    /// (u, P), the fold test bordered by b = F_P (not in range J at a fold) and c =
    /// `tangent` (≈ the null vector; the curve's tangent serves), renewed from v at every
    /// step. With b = F_P one factorisation of M = [J F_P; cᵀ 0] serves the test, its
    /// adjoint and the step: the solutions of J Δu + F_P ΔP = −F are (Δu, ΔP) = (α, a) +
    /// ζ (v, g) with M (α, a) = (−F, 0) and M (v, g) = (0, 1), and the fold row fixes
    /// ζ = −(g + g_u α + g_P a)/(g_u v + g_P g).
    fn newton_fold(
        &self,
        basis: Basis,
        mut u: Vec<f64>,
        mut p: f64,
        mut tangent: Vec<f64>,
    ) -> Option<CurveSolution> {
        let w = 2 * basis.len();
        let done = (1e-3 * self.tol).sqrt();
        let mut pts = self.points_with(&basis, &u, p, None, true)?;
        for _ in 0..MAX_ITERATIONS {
            self.count(|s| s.iterations += 1);
            let res = self.residual(&basis, &u, &pts);
            let col = Self::pressure_column(&pts);
            let (g, v, _, g_u, g_p, lu) = self.fold_test(&basis, &u, p, &pts, &col, &tangent)?;
            let mut rhs: Vec<f64> = res.iter().map(|r| -r).collect();
            rhs.push(0.0);
            let alpha = lu.solve(&rhs);
            let dot = |x: &[f64]| -> f64 { g_u.iter().zip(x).map(|(a, b)| a * b).sum() };
            let den = dot(&v) + g_p * g;
            if !(den != 0.0 && den.is_finite()) {
                return None;
            }
            let zeta = -(g + dot(&alpha[..w]) + g_p * alpha[w]) / den;
            let mut step: Vec<f64> = alpha[..w]
                .iter()
                .zip(&v)
                .map(|(a, v)| a + zeta * v)
                .collect();
            step.push(alpha[w] + zeta * g);
            let size = norm(&step);
            // A step that leaves the tensile domain is halved (the extended system has no
            // merit function to backtrack on; near its root the full step is taken).
            let mut t = 1.0;
            let mut next = None;
            for _ in 0..MAX_HALVINGS {
                let trial: Vec<f64> = u.iter().zip(&step).map(|(u, d)| u + t * d).collect();
                let tp = p + t * step[w];
                if tp > 0.0
                    && let Some(tpts) = self.points_with(&basis, &trial, tp, Some(&pts), true)
                {
                    next = Some((trial, tp, tpts));
                    break;
                }
                t *= 0.5;
            }
            let (nu, np, npts) = next?;
            (u, p, pts) = (nu, np, npts);
            tangent = normalised(&v);
            if t == 1.0 && size <= done {
                return Some(CurveSolution {
                    sol: Solution {
                        basis,
                        u,
                        points: pts,
                        dl0_dp: f64::INFINITY,
                    },
                    p,
                    dp_dl0: 0.0,
                    tangent,
                });
            }
        }
        None
    }

    /// Raises the degree of a curve solution until its coefficient tail is below the bar,
    /// re-solving each time by `again` from the interpolated state.
    fn refined(
        &self,
        mut cs: CurveSolution,
        again: impl Fn(Basis, Vec<f64>, f64, Vec<f64>) -> Option<CurveSolution>,
    ) -> Option<CurveSolution> {
        loop {
            let n = cs.sol.basis.n;
            if Self::tail(&cs.sol) <= TAIL * self.tol {
                return Some(cs);
            }
            if n >= MAX_DEGREE {
                return None;
            }
            let next = Self::next_degree(&cs.sol, TAIL * self.tol)
                .max(n + n / 2)
                .min(MAX_DEGREE);
            let basis = Basis::new(next);
            let u = Self::interpolated(&cs.sol, &basis);
            let tangent = interpolate_pairs(&cs.sol.basis, &cs.tangent, &basis);
            cs = again(basis, u, cs.p, tangent)?;
        }
    }

    /// Displacement control: the equilibrium at pole stretch `l0 > k` with fields on
    /// `grid`, from the spherical cap (or a pressure `hint`); `None` if Newton does not
    /// converge up to degree 128 (the caller then shoots).
    pub fn pressure_at(&self, l0: f64, hint: Option<f64>, grid: &[f64]) -> Option<Equilibrium> {
        let k = self.meridian.prestretch;
        if !(l0 > k && l0.is_finite() && self.applies() && self.pole_tension(l0) > 0.0) {
            return None;
        }
        let cs = self.displacement(l0, hint);
        if cs.is_none() {
            self.count(|s| s.failures += 1);
        }
        let cs = cs?;
        self.accepted(&cs.sol);
        self.state(&cs.sol, cs.p, grid)
    }

    /// The meridional stress at an equibiaxial pole of stretch `l0` (a compressed pole holds
    /// no pressure: shooting says so).
    fn pole_tension(&self, l0: f64) -> f64 {
        let mut xi = vec![1.0; self.meridian.field.len()];
        self.meridian.field.at(0.0, &mut xi);
        self.meridian
            .membrane
            .energy(&Stretch::equibiaxial(l0), &xi)
            .d1
    }

    /// [`Self::pressure_at`] without the fields: the converged curve solution.
    fn displacement(&self, l0: f64, hint: Option<f64>) -> Option<CurveSolution> {
        let k = self.meridian.prestretch;
        let p = hint
            .filter(|h| *h > 0.0)
            .unwrap_or_else(|| sphere::pressure(self.meridian.membrane, k, l0));
        let basis = Basis::new(first_degree(self.tol));
        let u = self.cap(&basis, l0);
        let cs = self.newton_displacement(basis, u, p, l0)?;
        self.refined(cs, |b, u, p, _| self.newton_displacement(b, u, p, l0))
    }

    /// The limit point: the first maximum of P(λ0) above `start` (the flat state, or the
    /// tension onset of a compressive magnet term), with the fold state to start the next
    /// search from. A scan under displacement control at shooting's pole stretches brackets
    /// the sign change of dP/dλ0; the extended system converges from the regula falsi point
    /// of the bracket. `None` if it does not (the caller then shoots).
    pub fn limit_point(&self, start: f64) -> Option<(LimitPoint, FoldState)> {
        if !self.applies() {
            return None;
        }
        let found = self.limit_point_scan(start);
        if found.is_none() {
            self.count(|s| s.failures += 1);
        }
        found
    }

    fn limit_point_scan(&self, start: f64) -> Option<(LimitPoint, FoldState)> {
        let k = self.meridian.prestretch;
        let first = first_degree(self.tol);
        // The scan's states are predicted along the tangent from the last one (the cap if
        // that fails): (λ0, slope dP/dλ0, the state).
        let solve_at = |l0: f64, prev: Option<&(f64, CurveSolution)>| {
            if let Some((l, cs)) = prev {
                let d = l0 - l;
                let u: Vec<f64> = cs
                    .sol
                    .u
                    .iter()
                    .zip(&cs.tangent)
                    .map(|(u, t)| u + d * t)
                    .collect();
                let p = cs.p + d * cs.dp_dl0;
                if p > 0.0
                    && let Some(s) = self.newton_displacement(Basis::new(first), u, p, l0)
                {
                    return Some(s);
                }
            }
            let basis = Basis::new(first);
            let u = self.cap(&basis, l0);
            let p = prev.map_or_else(
                || sphere::pressure(self.meridian.membrane, k, l0),
                |x| x.1.p,
            );
            self.newton_displacement(basis, u, p, l0)
        };
        let mut prev: Option<(f64, CurveSolution)> = None;
        let mut bracket = None;
        for d in SCAN {
            let l0 = start + d * k;
            let Some(cs) = solve_at(l0, prev.as_ref()) else {
                // No state at this pole stretch: a field that flips the membrane near the
                // flat state (scan on), or a failure past the start (give up).
                if prev.is_none() {
                    continue;
                }
                return None;
            };
            if cs.dp_dl0 <= 0.0 {
                bracket = Some((prev?, (l0, cs)));
                break;
            }
            prev = Some((l0, cs));
        }
        let (mut lo, mut hi) = bracket?;
        for _ in 0..BRACKET_STEPS {
            // The regula falsi point of dP/dλ0 on the bracket, kept off its ends.
            let (sa, sb) = (lo.1.dp_dl0, hi.1.dp_dl0);
            let frac = (sa / (sa - sb)).clamp(0.1, 0.9);
            let l0 = lo.0 + frac * (hi.0 - lo.0);
            let guess = solve_at(l0, Some(&lo))?;
            let tangent = normalised(&guess.tangent);
            let basis = Basis::new(guess.sol.basis.n);
            let fold = self
                .newton_fold(basis, guess.sol.u.clone(), guess.p, tangent)
                .filter(|f| f.sol.u[0] > lo.0 && f.sol.u[0] < hi.0)
                .and_then(|f| self.refined(f, |b, u, p, t| self.newton_fold(b, u, p, t)));
            if let Some(f) = fold {
                return self.limit_of(f);
            }
            if guess.dp_dl0 > 0.0 {
                lo = (l0, guess);
            } else {
                hi = (l0, guess);
            }
        }
        None
    }

    /// The limit point from a fold kept from a neighbouring problem (a creep history's
    /// previous step) by the extended system alone; `None` if it does not converge close to
    /// it.
    pub fn limit_point_near(&self, near: &FoldState) -> Option<(LimitPoint, FoldState)> {
        let k = self.meridian.prestretch;
        if !self.applies() {
            return None;
        }
        let basis = Basis::new(near.degree);
        let fold = self
            .newton_fold(basis, near.u.clone(), near.p, near.tangent.clone())
            .filter(|f| (f.sol.u[0] - near.u[0]).abs() <= 0.2 * (near.u[0] - k))
            .and_then(|f| self.refined(f, |b, u, p, t| self.newton_fold(b, u, p, t)))?;
        self.limit_of(fold)
    }

    /// The fold state `fold` (of this problem) with fields on `grid`.
    pub fn fold_equilibrium(&self, fold: &FoldState, grid: &[f64]) -> Option<Equilibrium> {
        let basis = Basis::new(fold.degree);
        let points = self.points(&basis, &fold.u, fold.p, None)?;
        let sol = Solution {
            basis,
            u: fold.u.clone(),
            points,
            dl0_dp: f64::INFINITY,
        };
        self.state(&sol, fold.p, grid)
    }

    /// The limit point and kept fold state of a converged fold; `None` unless the fold is a
    /// maximum of P(λ0) on the inflated side (λ0 > k, P > 0).
    fn limit_of(&self, f: CurveSolution) -> Option<(LimitPoint, FoldState)> {
        let k = self.meridian.prestretch;
        let l0 = f.sol.u[0];
        if !(l0 > k && f.p > 0.0) {
            return None;
        }
        self.accepted(&f.sol);
        let eq = self.state(&f.sol, f.p, &[])?;
        Some((
            LimitPoint {
                pressure: f.p,
                pole_stretch: l0,
                pole_height: eq.pole_height,
                volume: eq.volume,
            },
            FoldState {
                degree: f.sol.basis.n,
                u: f.sol.u,
                p: f.p,
                tangent: f.tangent,
            },
        ))
    }
}

/// A vector of (a, b) nodal pairs (a at the nodes, then b) of `from`, at the nodes of `to`.
pub(super) fn interpolate_pairs(from: &Basis, v: &[f64], to: &Basis) -> Vec<f64> {
    let m = from.len();
    let mt = to.len();
    let mut both = Vec::with_capacity(2 * m);
    for j in 0..m {
        both.push(v[j]);
        both.push(v[m + j]);
    }
    let mut out = vec![0.0; 2 * mt];
    for (j, &radius) in to.radius.iter().enumerate() {
        let mut x = [0.0; 2];
        from.nodes.interpolate(&both, 2, radius, &mut x);
        out[j] = x[0];
        out[mt + j] = x[1];
    }
    out
}

#[cfg(test)]
mod tests;
