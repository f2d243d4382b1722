//! Embedded Runge–Kutta pair of Dormand & Prince, 5(4), with local error control.
//!
//! Local extrapolation (the 5th-order solution is kept) and the standard step-size controller.
//! The state is a fixed-size array so the inner loop allocates nothing.
//!
//! A right-hand side with a kink (continuous, but with a jump of its derivative where a
//! switching function changes sign: the zone boundary of a relaxed membrane) is integrated
//! to full order by landing a step on the switch point: a step that crosses it is redone to
//! end there, located on the step's continuous extension (docs/model.md §6).

/// Controls for one integration: component i of the local error is compared with
/// `atol(x)[i] + rtol |y_i|`, so a caller can make the absolute part follow the solution's
/// natural scale (near a pole, r ~ R).
#[derive(Clone, Copy, Debug)]
pub struct Tolerances<A> {
    pub rtol: f64,
    pub atol: A,
}

#[cfg(test)]
impl<const N: usize> Tolerances<[f64; N]> {
    /// The same absolute tolerance for every component, everywhere.
    pub fn uniform(tol: f64) -> Tolerances<impl Fn(f64) -> [f64; N]> {
        Tolerances {
            rtol: tol,
            atol: move |_| [tol; N],
        }
    }
}

/// Why an integration stopped early.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepFailure {
    /// The right-hand side could not be evaluated at `x` (the state left the physical domain).
    Rhs { x: f64 },
    /// The step size fell below round-off at `x`.
    StepTooSmall { x: f64 },
    /// More than [`MAX_STEPS`] steps were needed (a near-singular state): fail, don't crawl.
    TooManySteps { x: f64 },
}

/// A bound on the steps of one integration: a meridian at the tightest tolerance takes a few
/// hundred, so this only stops integrations that would otherwise crawl for minutes.
pub const MAX_STEPS: usize = 5_000;

/// Work counters of one integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    pub accepted: usize,
    pub rejected: usize,
    pub rhs_evals: usize,
}

impl std::ops::AddAssign for Stats {
    fn add_assign(&mut self, o: Self) {
        self.accepted += o.accepted;
        self.rejected += o.rejected;
        self.rhs_evals += o.rhs_evals;
    }
}

pub(crate) const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
pub(crate) const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Difference between the 5th- and 4th-order weights (error estimate).
pub(crate) const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Dense-output weights of the Dormand–Prince pair (Hairer, Nørsett & Wanner's `dopri5`):
/// a 4th-order continuous extension built from the stages of each step.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// Integrates `y' = f(x, y)` from `x0` to `x1`. For every point of `dense` in `(x0, x1]`
/// (sorted), `observe(x, y(x))` is called with the continuous extension of the step that
/// contains it (the end point itself gets the step's own solution). Steps are not shortened
/// for output, so a fine output grid costs no extra steps.
///
/// `f` returns `None` when the state is outside its domain; the step is then retried shorter,
/// and the integration fails if that does not help.
///
/// `switch()` returns the switching function at the point of `f`'s last evaluation (NaN for
/// none: then no step is ever landed); where its sign changes, `f` may have a kink.
#[allow(clippy::too_many_arguments)]
pub fn integrate<const N: usize>(
    mut f: impl FnMut(f64, &[f64; N]) -> Option<[f64; N]>,
    x0: f64,
    y0: [f64; N],
    x1: f64,
    h0: f64,
    tol: Tolerances<impl Fn(f64) -> [f64; N]>,
    dense: &[f64],
    mut observe: impl FnMut(f64, &[f64; N]),
    mut switch: impl FnMut() -> f64,
    stats: &mut Stats,
) -> Result<[f64; N], StepFailure> {
    let mut x = x0;
    let mut y = y0;
    let mut h = h0.min(x1 - x0);
    let mut k = [[0.0; N]; 7];
    k[0] = f(x, &y).ok_or(StepFailure::Rhs { x })?;
    stats.rhs_evals += 1;
    // The switching function at x, and (while a step is landed on a switch point) its value
    // beyond that point, which the state has once the landing step is taken.
    let mut g = switch();
    let mut beyond: Option<f64> = None;
    let mut pending = dense
        .iter()
        .copied()
        .filter(|&s| s > x0 && s <= x1)
        .peekable();
    let mut rhs_failures = 0;
    let mut steps = 0;
    while x < x1 {
        steps += 1;
        if steps > MAX_STEPS {
            return Err(StepFailure::TooManySteps { x });
        }
        let last = x + h >= x1 - 1e-14 * x1.abs().max(1.0);
        if last {
            h = x1 - x;
        }
        if h <= 1e-14 * x.abs().max(1e-300) {
            return Err(StepFailure::StepTooSmall { x });
        }
        let ok = stages(&mut f, x, &y, h, &mut k, stats);
        if !ok {
            rhs_failures += 1;
            stats.rejected += 1;
            if rhs_failures > 8 {
                return Err(StepFailure::Rhs { x });
            }
            h *= 0.25;
            continue;
        }
        let (ynew, err) = solution_and_error(&y, &k, h, &tol, x);
        if !err.is_finite() {
            stats.rejected += 1;
            beyond = None;
            h *= 0.25;
            continue;
        }
        if err <= 1.0 {
            let g_end = switch();
            match beyond.take() {
                // The landing step ends on the switch point: the state is now beyond it.
                Some(b) => g = b,
                None if g * g_end < 0.0 => {
                    let theta = switch_point(&mut f, &mut switch, x, &y, &ynew, &k, h, g, g_end);
                    if let Some(theta) = theta {
                        // Redo the step to end at the switch point (stages and outputs anew).
                        stats.rejected += 1;
                        beyond = Some(g_end);
                        h *= theta;
                        continue;
                    }
                    g = g_end;
                }
                None => g = g_end,
            }
            stats.accepted += 1;
            let xnew = if last { x1 } else { x + h };
            while let Some(&g) = pending.peek() {
                if g > xnew {
                    break;
                }
                pending.next();
                if g == xnew {
                    observe(g, &ynew);
                } else {
                    observe(g, &continuous(&y, &ynew, &k, h, (g - x) / h));
                }
            }
            x = xnew;
            y = ynew;
            k[0] = k[6];
            let fac = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            h *= fac;
        } else {
            stats.rejected += 1;
            beyond = None;
            h *= (0.9 * err.powf(-0.2)).clamp(0.1, 0.9);
        }
    }
    Ok(y)
}

/// The fraction θ of the step from (x, y) to `y1` where the switching function changes sign
/// (from `g0` at θ = 0 to `g1` at θ = 1), by the Illinois variant of regula falsi on the
/// step's continuous extension, to a position error far below the one at which the kink
/// would show in the local error (a straddle δ costs about δ³). `None` if the search fails or
/// the point is too close to either end to be worth a step of its own.
#[allow(clippy::too_many_arguments)]
fn switch_point<const N: usize>(
    f: &mut impl FnMut(f64, &[f64; N]) -> Option<[f64; N]>,
    switch: &mut impl FnMut() -> f64,
    x: f64,
    y: &[f64; N],
    y1: &[f64; N],
    k: &[[f64; N]; 7],
    h: f64,
    g0: f64,
    g1: f64,
) -> Option<f64> {
    let ((mut a, mut ga), (mut b, mut gb)) = ((0.0, g0), (1.0, g1));
    let mut side = 0;
    for _ in 0..30 {
        let t = (a * gb - b * ga) / (gb - ga);
        if !(t > 0.0 && t < 1.0) {
            return None;
        }
        f(x + t * h, &continuous(y, y1, k, h, t))?;
        let gt = switch();
        if !gt.is_finite() {
            return None;
        }
        if gt * gb < 0.0 {
            (a, ga) = (b, gb);
            side = 0;
        } else {
            ga *= if side == 1 { 0.5 } else { 1.0 };
            side = 1;
        }
        (b, gb) = (t, gt);
        if (b - a).abs() * h <= 1e-9 || gt == 0.0 {
            // Land just short of the point, on the near side.
            let t = if gt * g0 >= 0.0 { t } else { a.min(t) };
            return (t > 1e-6 && t < 1.0 - 1e-6).then_some(t);
        }
    }
    None
}

/// Stages 2 to 7 of a step of size `h` from (x, y) into `k` (FSAL: stage 7 is the
/// derivative at the new point); false if `f` failed at one of them.
#[inline(always)]
fn stages<const N: usize>(
    f: &mut impl FnMut(f64, &[f64; N]) -> Option<[f64; N]>,
    x: f64,
    y: &[f64; N],
    h: f64,
    k: &mut [[f64; N]; 7],
    stats: &mut Stats,
) -> bool {
    for s in 1..7 {
        let mut ys = *y;
        for (j, kj) in k.iter().enumerate().take(s) {
            let a = A[s][j];
            if a != 0.0 {
                for i in 0..N {
                    ys[i] += h * a * kj[i];
                }
            }
        }
        stats.rhs_evals += 1;
        match f(x + C[s] * h, &ys) {
            Some(v) => k[s] = v,
            None => return false,
        }
    }
    true
}

/// The 5th-order solution of a step and its error estimate, scaled by the tolerances (the
/// step is accepted when the error is at most 1).
#[inline(always)]
fn solution_and_error<const N: usize>(
    y: &[f64; N],
    k: &[[f64; N]; 7],
    h: f64,
    tol: &Tolerances<impl Fn(f64) -> [f64; N]>,
    x: f64,
) -> ([f64; N], f64) {
    let mut ynew = *y;
    for (j, kj) in k.iter().enumerate().take(6) {
        let b = A[6][j];
        for i in 0..N {
            ynew[i] += h * b * kj[i];
        }
    }
    let mut err: f64 = 0.0;
    let atol = (tol.atol)(x);
    for i in 0..N {
        let mut e = 0.0;
        for (j, kj) in k.iter().enumerate() {
            e += E[j] * kj[i];
        }
        let sc = atol[i] + tol.rtol * y[i].abs().max(ynew[i].abs());
        err = err.max((h * e / sc).abs());
    }
    (ynew, err)
}

/// The continuous extension at `x + θh` of a step from `y0` to `y1` with stages `k`.
fn continuous<const N: usize>(
    y0: &[f64; N],
    y1: &[f64; N],
    k: &[[f64; N]; 7],
    h: f64,
    theta: f64,
) -> [f64; N] {
    let mut out = [0.0; N];
    let t1 = 1.0 - theta;
    for i in 0..N {
        let r2 = y1[i] - y0[i];
        let r3 = h * k[0][i] - r2;
        let r4 = r2 - h * k[6][i] - r3;
        let r5 = h * (0..7).map(|j| D[j] * k[j][i]).sum::<f64>();
        out[i] = y0[i] + theta * (r2 + t1 * (r3 + theta * (r4 + t1 * r5)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_an_oscillator_to_tolerance_with_fifth_order() {
        let run = |tol: f64| {
            let mut st = Stats::default();
            let y = integrate(
                |_, y: &[f64; 2]| Some([y[1], -y[0]]),
                0.0,
                [0.0, 1.0],
                10.0,
                1e-3,
                Tolerances::<[f64; 2]>::uniform(tol),
                &[],
                |_, _| {},
                || f64::NAN,
                &mut st,
            )
            .unwrap();
            ((y[0] - 10f64.sin()).abs(), st)
        };
        let (e1, s1) = run(1e-6);
        let (e2, s2) = run(1e-10);
        assert!(e1 < 1e-4 && e2 < 1e-8, "{e1} {e2}");
        // Fifth order: steps grow like tol^(-1/5): 1e4^(0.2) = 6.3.
        let ratio = s2.accepted as f64 / s1.accepted as f64;
        assert!((4.5..9.0).contains(&ratio), "step ratio {ratio}");
    }

    #[test]
    fn dense_output_is_fourth_order_accurate_between_steps() {
        let mut worst: f64 = 0.0;
        let grid: Vec<f64> = (1..=200).map(|i| i as f64 * 0.05).collect();
        let mut st = Stats::default();
        let y = integrate(
            |_, y: &[f64; 2]| Some([y[1], -y[0]]),
            0.0,
            [0.0, 1.0],
            10.0,
            0.1,
            Tolerances::<[f64; 2]>::uniform(1e-9),
            &grid,
            |x, y| worst = worst.max((y[0] - x.sin()).abs()),
            || f64::NAN,
            &mut st,
        )
        .unwrap();
        assert!((y[0] - 10f64.sin()).abs() < 1e-8);
        // Far fewer steps than output points, and the interpolant as accurate as the steps.
        assert!(st.accepted < grid.len(), "{st:?}");
        assert!(worst < 3e-8, "dense output error {worst}");
    }

    /// y' = y (1 + (x − a)₊): a kink at x = a, y(x) = exp(x + (x − a)₊²/2).
    fn kinked(tol: f64, landed: bool) -> (f64, Stats) {
        let a = 0.37;
        let last = std::cell::Cell::new(0.0);
        let mut st = Stats::default();
        let y = integrate(
            |x, y: &[f64; 1]| {
                last.set(x);
                Some([y[0] * (1.0 + (x - a).max(0.0))])
            },
            0.0,
            [1.0],
            1.0,
            1e-2,
            Tolerances::<[f64; 1]>::uniform(tol),
            &[],
            |_, _| {},
            || if landed { last.get() - a } else { f64::NAN },
            &mut st,
        )
        .unwrap();
        let exact = (1.0 + 0.5 * (1.0 - a) * (1.0 - a)).exp();
        ((y[0] - exact).abs() / exact, st)
    }

    #[test]
    fn a_kink_of_the_right_hand_side_is_landed_on_and_integrated_to_full_order() {
        for tol in [1e-6, 1e-9, 1e-12] {
            let (landed, sl) = kinked(tol, true);
            let (straddled, ss) = kinked(tol, false);
            // Landing keeps the global error at the tolerance's level for about the same
            // work; a step across the kink leaves an error the controller does not see
            // (measured: 5.6e-7 at tol 1e-9, 1.0e-10 at 1e-12).
            assert!(landed < 10.0 * tol, "tol {tol}: error {landed} ({sl:?})");
            assert!(
                sl.rhs_evals as f64 <= 1.5 * ss.rhs_evals as f64,
                "{sl:?} vs {ss:?}"
            );
            if tol <= 1e-9 {
                assert!(straddled > 100.0 * tol, "tol {tol}: {straddled}");
            }
        }
    }
}
