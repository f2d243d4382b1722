//! Equilibria by shooting on the pole stretch λ0 and the pressure P (docs/model.md §4).
//!
//! - displacement control: given λ0, the pressure P for which the shot lands on the ring
//!   (`r(1) = k`); this is well posed through and past the limit point;
//! - the limit point: the maximum of P(λ0) along the branch;
//! - load control: given P below the limit, the λ0 of the stable (first) branch, bracketed
//!   between the flat state and the limit point so the unstable branch is never picked.
//!
//! A shot that fails (the meridian closes on the axis) is counted as landing inside the ring,
//! `r(1) − k = −k`, which keeps every bracket valid.

use hmem_physics::MagnetTerm;

use std::cell::Cell;

use crate::collocation::CollocationStats;
use crate::error::{ErrorKind, SolverError};
use crate::internal::InternalState;
use crate::meridian::{Meridian, Param, Recorded, RimSensitivity, RimState, TENSION_SCALE};
use crate::rk::Stats;
use crate::roots::brent_root;
use crate::rules;
use crate::solution::{Equilibrium, Fields, LimitPoint};
use crate::sphere;

const MAX_SHOTS: usize = 200;

/// A shooting solver for one membrane, internal field and tolerance.
pub struct Shooting<'a, M: MagnetTerm, F: InternalState> {
    pub meridian: Meridian<'a, M, F>,
    /// Relative accuracy asked of the results; the integrator runs at this tolerance and the
    /// shooting residual is driven 100× below it.
    pub tol: f64,
    /// Work counters, summed over every shot.
    pub stats: std::cell::Cell<Stats>,
    /// Work counters of the collocation solves tried with this problem before (or instead
    /// of) shooting (`problem.rs`), summed.
    pub collocation: std::cell::Cell<CollocationStats>,
    /// A fold close to this problem's (a creep history's last), where a load-controlled
    /// solve that needs the limit point for its bracket starts looking.
    pub near_fold: Option<LimitPoint>,
}

impl<'a, M: MagnetTerm, F: InternalState> Shooting<'a, M, F> {
    pub fn new(meridian: Meridian<'a, M, F>, tol: f64) -> Result<Self, SolverError> {
        rules::tolerance(tol)?;
        rules::prestretch(meridian.prestretch)?;
        Ok(Self {
            meridian,
            tol,
            stats: Default::default(),
            collocation: Default::default(),
            near_fold: None,
        })
    }

    fn k(&self) -> f64 {
        self.meridian.prestretch
    }

    fn shot(&self, l0: f64, p: f64) -> Option<RimState> {
        let mut st = self.stats.get();
        let r = self
            .meridian
            .shoot(l0, p, self.rk_tol(), &[], None, &mut st)
            .ok();
        self.stats.set(st);
        r
    }

    /// Rim miss `r(1) − k`, with a failed shot counted as `−k`.
    fn miss(&self, l0: f64, p: f64) -> f64 {
        self.shot(l0, p).map_or(-self.k(), |s| s.radius - self.k())
    }

    /// The integrator's tolerance. Its global error is a small multiple of its local
    /// tolerance on these meridians (measured: about 10× for the pole height), so it runs
    /// 20× below the scene's.
    fn rk_tol(&self) -> f64 {
        0.05 * self.tol
    }

    fn ftol(&self) -> f64 {
        0.01 * self.tol * self.k()
    }

    /// The share of a membrane with pole stretch `l0` in the tolerances of the rim miss and
    /// of λ0: 1 for any membrane deformed by more than a few per cent, the pole tension over
    /// [`crate::meridian::TENSION_SCALE`] for a nearly flat one, whose strains (and so the
    /// miss and λ0 − k) are that much smaller; the shots are integrated to match
    /// ([`crate::meridian::deformation_scales`]).
    fn strain_scale(&self, l0: f64) -> f64 {
        let t = self.pole_tension(l0);
        if t > 0.0 && t < TENSION_SCALE {
            (t / TENSION_SCALE).max(1e-13 / self.tol)
        } else {
            1.0
        }
    }

    /// [`Self::ftol`] for a shot from pole stretch `l0` ([`Self::strain_scale`]).
    fn ftol_at(&self, l0: f64) -> f64 {
        let s = self.strain_scale(l0);
        if s < 1.0 {
            self.ftol() * s
        } else {
            self.ftol()
        }
    }

    /// A shot with the sensitivities to both λ0 and P.
    fn shot_sensitive(&self, l0: f64, p: f64) -> Option<(RimState, RimSensitivity)> {
        let both = [Param::PoleStretch, Param::Pressure];
        let mut st = self.stats.get();
        let r = self
            .meridian
            .shoot_sensitive::<12>(l0, p, self.rk_tol(), &both, &mut st)
            .ok();
        self.stats.set(st);
        r
    }

    /// Meridional stress at the pole for pole stretch `l0` (it must be tensile).
    fn pole_tension(&self, l0: f64) -> f64 {
        let mut xi = vec![1.0; self.meridian.field.len()];
        self.meridian.field.at(0.0, &mut xi);
        self.meridian
            .membrane
            .energy(&hmem_physics::Stretch::equibiaxial(l0), &xi)
            .d1
    }

    /// The smallest pole stretch ≥ k at which the pole is in tension (k itself unless a
    /// compressive magnet term shifts it), found by bisection.
    pub(crate) fn tension_onset(&self) -> f64 {
        let k = self.k();
        if self.pole_tension(k * (1.0 + 1e-9)) > 0.0 {
            return k;
        }
        let (mut lo, mut hi) = (k, 2.0 * k);
        while self.pole_tension(hi) <= 0.0 && hi < 100.0 * k {
            (lo, hi) = (hi, 2.0 * hi);
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if self.pole_tension(mid) > 0.0 {
                hi = mid
            } else {
                lo = mid
            }
        }
        hi
    }

    /// Newton steps are accepted without another shot once they are this small relative to
    /// the unknown: the quadratic convergence leaves an error ~ step², 1000× below `tol`.
    fn newton_done(&self, step: f64, scale: f64) -> bool {
        step.abs() <= (1e-3 * self.tol).sqrt() * scale.abs().max(1e-12)
    }

    /// Displacement control: the pressure that holds the pole at stretch `l0`, with
    /// ∂r(1)/∂λ0 there (its sign tells the stable branch, its zero the limit point).
    /// `hint` is a pressure near the answer (from a neighbouring state), if known.
    pub fn pressure_at_with_slope(
        &self,
        l0: f64,
        hint: Option<f64>,
    ) -> Result<(f64, f64), SolverError> {
        let k = self.k();
        rules::pole_stretch(l0, k)?;
        let stress = self.pole_tension(l0);
        if !(stress > 0.0) {
            return Err(SolverError::CompressedPole {
                pole_stretch: l0,
                stress,
            });
        }
        // Newton on P with the exact ∂r(1)/∂P; the miss falls as P grows.
        let mut p = hint
            .filter(|h| *h > 0.0)
            .unwrap_or_else(|| sphere::pressure(self.meridian.membrane, k, l0));
        for _ in 0..40 {
            let Some((rim, sens)) = self.shot_sensitive(l0, p) else {
                p *= 0.7; // the meridian closed on the axis: too much pressure
                continue;
            };
            let miss = rim.radius - k;
            if !(sens.radius_dp < 0.0) {
                break;
            }
            let step = -miss / sens.radius_dp;
            if miss.abs() <= self.ftol_at(l0) || self.newton_done(step, p) {
                return Ok((p + step, sens.radius_dl0));
            }
            p = (p + step).clamp(0.25 * p, 4.0 * p);
        }
        let p = self.pressure_at_bracketed(l0, hint)?;
        let slope = self
            .shot_sensitive(l0, p)
            .map(|(_, s)| s.radius_dl0)
            .ok_or(SolverError::Shot {
                pole_stretch: l0,
                pressure: p,
                at_radius: None,
            })?;
        Ok((p, slope))
    }

    /// Displacement control: the pressure that holds the pole at stretch `l0`.
    pub fn pressure_at(&self, l0: f64, hint: Option<f64>) -> Result<f64, SolverError> {
        self.pressure_at_with_slope(l0, hint).map(|(p, _)| p)
    }

    /// The robust fallback of [`Self::pressure_at`]: bracket from P = 0, then Brent.
    fn pressure_at_bracketed(&self, l0: f64, hint: Option<f64>) -> Result<f64, SolverError> {
        let k = self.k();
        // At P = 0 the shot stays flat; for an unrelaxed membrane r = λ0 R and the miss is
        // λ0 − k > 0 (a creeping one needs a shot: its natural flat state has moved).
        let flat = if self.meridian.field.is_empty() {
            l0 - k
        } else {
            self.miss(l0, 0.0)
        };
        let (mut lo, mut flo) = (0.0, flat);
        if flo <= 0.0 {
            return Err(SolverError::NoPressure {
                pole_stretch: l0,
                tried: 0.0,
            });
        }
        let mut hi = hint
            .filter(|h| *h > 0.0)
            .unwrap_or(0.5 * (l0 - k).min(1.0) + 1e-3);
        let mut fhi = self.miss(l0, hi);
        let mut tries = 0;
        while fhi > 0.0 {
            (lo, flo) = (hi, fhi);
            hi *= 1.5;
            fhi = self.miss(l0, hi);
            tries += 1;
            if tries > 60 {
                return Err(SolverError::NoPressure {
                    pole_stretch: l0,
                    tried: hi,
                });
            }
        }
        let xtol = 1e-3 * self.tol * hi.max(1e-300);
        brent_root(
            |p| self.miss(l0, p),
            lo,
            flo,
            hi,
            fhi,
            xtol,
            self.ftol_at(l0),
            MAX_SHOTS,
        )
        .map(|(p, _)| p)
        .ok_or(SolverError::NoConvergence {
            what: "the pressure at a given pole stretch",
            evaluations: MAX_SHOTS,
        })
        .and_then(|p| self.meets_rim(l0, p).map(|_| p))
    }

    /// The limit point: the maximum of P(λ0) on the branch that starts from the flat state,
    /// where ∂r(1)/∂λ0 = 0 at fixed P (the shooting map folds).
    pub fn limit_point(&self) -> Result<LimitPoint, SolverError> {
        self.limit_point_near(None, None)
    }

    /// The limit point, searched first in a bracket around `near` (the fold of a neighbouring
    /// branch, e.g. the previous time step), then by a scan upwards from `stable`, a pole
    /// stretch on the stable side of the fold (default: the flat state λ0 = k).
    pub fn limit_point_near(
        &self,
        near: Option<&LimitPoint>,
        stable: Option<f64>,
    ) -> Result<LimitPoint, SolverError> {
        self.limit_point_tracked(near, stable, &Cell::new(None))
    }

    /// [`Self::limit_point_near`] keeping the second derivatives of the fold Newton
    /// iteration in `jacobian` from one call to the next (a creep history's folds move
    /// little between steps, so the last one's serve the next as a chord).
    pub(crate) fn limit_point_tracked(
        &self,
        near: Option<&LimitPoint>,
        stable: Option<f64>,
        jacobian: &Cell<Option<(f64, f64)>>,
    ) -> Result<LimitPoint, SolverError> {
        if let Some(n) = near {
            let kept = jacobian.take();
            let found = self
                .limit_point_newton(n, kept)
                .or_else(|| kept.and_then(|_| self.limit_point_newton(n, None)));
            if let Some((limit, j)) = found {
                jacobian.set(Some(j));
                return Ok(limit);
            }
        }
        if let Some(found) = near.and_then(|n| self.limit_point_bracketed_near(n)) {
            return found;
        }
        self.limit_point_scan(stable)
    }

    /// Newton on the fold system r(1; λ0, P) = k, ∂r(1)/∂λ0 = 0 from a nearby fold (the
    /// previous time step's). The residuals are exact (one sensitivity shot); the second
    /// derivatives of r(1) in the Jacobian are differences of two more shots, taken once
    /// and kept (a chord method: an inexact Jacobian slows convergence, it does not bias
    /// the root). `jacobian` is a kept pair (∂σ/∂λ0, ∂σ/∂P), if any. Returns the fold with
    /// the pair used, or `None` if it does not converge to a maximum of P(λ0) close to
    /// `near`; the caller then falls back to bracketing.
    fn limit_point_newton(
        &self,
        near: &LimitPoint,
        jacobian: Option<(f64, f64)>,
    ) -> Option<(LimitPoint, (f64, f64))> {
        let k = self.k();
        let (mut l0, mut p) = (near.pole_stretch, near.pressure);
        if !(l0 > k && p > 0.0) {
            return None;
        }
        let xtol = 1e-3 * self.tol.sqrt() * l0;
        let (dl, dp) = (1e-4 * (l0 - k), 1e-4 * p);
        let mut second = jacobian.filter(|j| j.0 < 0.0); // (∂σ/∂λ0, ∂σ/∂P), σ = ∂r(1)/∂λ0
        let mut last_step: Option<f64> = None;
        for _ in 0..8 {
            let (rim, s) = self.shot_sensitive(l0, p)?;
            let (f1, f2) = (rim.radius - k, s.radius_dl0);
            // The second derivatives by differences of two more shots at (λ0, P).
            let differences = || {
                let (_, a) = self.shot_sensitive(l0 + dl, p)?;
                let (_, b) = self.shot_sensitive(l0, p + dp)?;
                let j = ((a.radius_dl0 - f2) / dl, (b.radius_dl0 - f2) / dp);
                // A maximum of P(λ0): σ falls through zero as λ0 grows.
                (j.0 < 0.0).then_some(j)
            };
            let newton_step = |(s_l, s_p): (f64, f64)| {
                let det = s.radius_dl0 * s_p - s.radius_dp * s_l;
                (det != 0.0 && det.is_finite()).then(|| {
                    (
                        (-f1 * s_p + s.radius_dp * f2) / det,
                        (-s.radius_dl0 * f2 + s_l * f1) / det,
                    )
                })
            };
            let (mut j, fresh) = match second {
                Some(j) => (j, false),
                None => (differences()?, true),
            };
            let (mut step_l, mut step_p) = newton_step(j)?;
            // A chord taken far from this fold (one that moved far since the last, as under
            // a growing field) contracts slowly: once a step shrinks by less than 10×, the
            // second derivatives are taken again where the iteration is.
            if !fresh && last_step.is_some_and(|last| step_l.abs() > 0.1 * last.abs()) {
                j = differences()?;
                (step_l, step_p) = newton_step(j)?;
            }
            second = Some(j);
            let (s_l, s_p) = j;
            last_step = Some(step_l);
            let (next_l, next_p) = (l0 + step_l, p + step_p);
            // Stay near the guess: a far root belongs to another search.
            let far = (next_l - near.pole_stretch).abs() > 0.2 * (near.pole_stretch - k);
            if !(next_l > k && next_p > 0.0) || far {
                return None;
            }
            if step_l.abs() <= xtol && f1.abs() <= self.ftol() && self.newton_done(step_p, p) {
                let limit = LimitPoint {
                    pressure: next_p,
                    pole_stretch: next_l,
                    pole_height: rim.pole_height
                        + step_l * s.pole_height_dl0
                        + step_p * s.pole_height_dp,
                    volume: rim.volume + step_l * s.volume_dl0 + step_p * s.volume_dp,
                };
                return Some((limit, (s_l, s_p)));
            }
            (l0, p) = (next_l, next_p);
        }
        None
    }

    fn limit_point_bracketed_near(
        &self,
        near: &LimitPoint,
    ) -> Option<Result<LimitPoint, SolverError>> {
        let k = self.k();
        let mut d = 0.02 * (near.pole_stretch - k);
        let hint = Some(near.pressure);
        for _ in 0..4 {
            let a = (near.pole_stretch - d).max(k + 1e-6);
            let b = near.pole_stretch + d;
            let (pa, sa) = self.pressure_at_with_slope(a, hint).ok()?;
            let (pb, sb) = self.pressure_at_with_slope(b, Some(pa)).ok()?;
            if sa > 0.0 && sb <= 0.0 {
                return Some(self.limit_point_between((a, pa, sa), (b, pb, sb)));
            }
            d *= 3.0;
        }
        None
    }

    fn limit_point_scan(&self, stable: Option<f64>) -> Result<LimitPoint, SolverError> {
        let stable = stable.filter(|&s| s > self.k());
        // Start where the pole is tensile (a compressive magnet term moves the onset up).
        let onset = self.tension_onset();
        let k = stable.unwrap_or(if onset > self.k() {
            onset * (1.0 + 1e-3)
        } else {
            onset
        });
        // Steps relative to the pre-stretch: the fold of a clamped membrane lies near twice it.
        let scale = self.k();
        let steps = [0.1, 0.3, 0.6, 1.0, 1.5, 2.2, 3.0, 4.0, 5.5, 7.5, 10.0].map(|d| d * scale);
        let mut prev: Option<(f64, f64, f64)> = None; // (λ0, P, slope)
        let mut hint = None;
        if let Some(s) = stable {
            let (p, slope) = self.pressure_at_with_slope(s, None)?;
            if slope > 0.0 {
                prev = Some((s, p, slope));
                hint = Some(p);
            }
        }
        let mut bracket = None;
        for &d in &steps {
            let l0 = k + d;
            // A pole stretch with no tension equilibrium (the field flips the membrane near
            // the flat state) is not on the branch: the scan goes on to larger ones.
            let (p, slope) = match self.pressure_at_with_slope(l0, hint) {
                Err(e) if e.kind() == ErrorKind::NoTensionState && prev.is_none() => {
                    continue;
                }
                r => r?,
            };
            hint = Some(p);
            if slope <= 0.0 {
                bracket = Some((prev, (l0, p, slope)));
                break;
            }
            prev = Some((l0, p, slope));
        }
        let Some((before, after)) = bracket else {
            return Err(SolverError::NoLimitPoint {
                max_pole_stretch: k + steps[steps.len() - 1],
            });
        };
        let before = match before {
            Some(b) => b,
            None => {
                // Folds before the first scan point: start just off the flat state.
                let l = k + 1e-3;
                let (p, s) = self.pressure_at_with_slope(l, None)?;
                (l, p, s)
            }
        };
        self.limit_point_between(before, after)
    }

    /// The fold between `(λ0, P, ∂r/∂λ0)` points with slopes of opposite signs.
    fn limit_point_between(
        &self,
        (a, pa, fa): (f64, f64, f64),
        after: (f64, f64, f64),
    ) -> Result<LimitPoint, SolverError> {
        // A bracket without a sign change: the curve falls already at its first point (a
        // magnet term that resists turning far beyond the tension folds it within 1e-3 of
        // the flat state), or a slope that could not be evaluated.
        if !(fa > 0.0 && after.2 <= 0.0) {
            return Err(SolverError::NoStableBranch {
                pressure: pa,
                pole_stretch: a,
                reason: "the pressure already falls there as the pole stretch grows (the \
                         fold lies closer to the flat state)",
            });
        }
        let hint = std::cell::Cell::new(Some(0.5 * (pa + after.1)));
        let failed = std::cell::Cell::new(None);
        let (l0, _) = brent_root(
            |l0| match self.pressure_at_with_slope(l0, hint.get()) {
                Ok((p, slope)) => {
                    hint.set(Some(p));
                    slope
                }
                Err(e) => {
                    failed.set(Some(e));
                    f64::NAN
                }
            },
            a,
            fa,
            after.0,
            after.2,
            1e-3 * self.tol.sqrt() * after.0,
            0.0,
            MAX_SHOTS,
        )
        .ok_or_else(|| {
            failed.take().unwrap_or(SolverError::NoConvergence {
                what: "the limit point",
                evaluations: MAX_SHOTS,
            })
        })?;
        let p = self.pressure_at(l0, hint.get())?;
        let rim = self.shot(l0, p).ok_or(SolverError::Shot {
            pole_stretch: l0,
            pressure: p,
            at_radius: None,
        })?;
        Ok(LimitPoint {
            pressure: p,
            pole_stretch: l0,
            pole_height: rim.pole_height,
            volume: rim.volume,
        })
    }

    /// Load control: the pole stretch of the stable branch at pressure `p ≥ 0`: the Newton
    /// iteration of [`Self::equilibrium_at`] without fields. The root is accepted if
    /// ∂r(1)/∂λ0 > 0 there (the stable side of the fold) and, when the limit point is known,
    /// below it; otherwise the root is bracketed between the flat state and the fold, which
    /// also diagnoses a pressure above the limit.
    pub fn pole_stretch_at(
        &self,
        p: f64,
        limit: Option<&LimitPoint>,
        hint: Option<f64>,
    ) -> Result<f64, SolverError> {
        self.equilibrium_at(p, limit, hint, &[])
            .map(|eq| eq.pole_stretch)
    }

    /// Load control with the fields: the equilibrium of the stable branch at pressure `p`
    /// recorded on `grid`. Every Newton shot records the state and its λ0-sensitivity on the
    /// grid, so the converged last step is applied to the recording to first order
    /// ([`Meridian::corrected`]) instead of costing another shot.
    pub fn equilibrium_at(
        &self,
        p: f64,
        limit: Option<&LimitPoint>,
        hint: Option<f64>,
        grid: &[f64],
    ) -> Result<Equilibrium, SolverError> {
        rules::pressure(p)?;
        let k = self.k();
        if p == 0.0 {
            return self.state(k, 0.0, grid);
        }
        if let Some(lim) = limit {
            if self.above(p, lim) {
                return Err(SolverError::AboveLimitPressure {
                    pressure: p,
                    limit_pressure: lim.pressure,
                });
            }
            if p >= lim.pressure {
                return self.state(lim.pole_stretch, p, grid);
            }
        }
        let max = limit.map_or(f64::INFINITY, |l| l.pole_stretch);
        let mut l0 = match hint.filter(|h| *h > k && *h < max) {
            Some(h) => h,
            None => self.preview(p, limit),
        };
        let mut raw: Vec<(f64, [f64; 8])> = Vec::new();
        let param = [Param::PoleStretch];
        for _ in 0..30 {
            let mut st = self.stats.get();
            let shot = self.meridian.shoot_sensitive_recording::<8>(
                l0,
                p,
                self.rk_tol(),
                &param,
                grid,
                Some(&mut raw),
                &mut st,
            );
            self.stats.set(st);
            let Ok((rim, sens)) = shot else {
                break;
            };
            let miss = rim.radius - k;
            if !(sens.radius_dl0 > 0.0) {
                break; // past the fold
            }
            let step = -miss / sens.radius_dl0;
            let next = l0 + step;
            let scale = self.strain_scale(l0);
            let done = if scale < 1.0 {
                miss.abs() <= self.ftol() * scale || self.newton_done(step, l0 - k)
            } else {
                miss.abs() <= self.ftol() || self.newton_done(step, l0)
            };
            if done {
                if !(next > k && next <= max) {
                    break;
                }
                // The last Newton step is applied to the recorded shot to first order.
                let Some(rec) = self.meridian.corrected(l0, step, p, &raw) else {
                    break;
                };
                let pole_height = rim.pole_height + step * sens.pole_height_dl0;
                return Ok(Equilibrium {
                    pressure: p,
                    pole_stretch: next,
                    pole_height,
                    volume: rim.volume + step * sens.volume_dl0,
                    fields: Fields::from_recorded(&rec, pole_height)
                        .with_internal(self.meridian.membrane, self.meridian.field),
                });
            }
            l0 = next.clamp(k + 0.5 * (l0 - k), k + 2.0 * (l0 - k));
        }
        let computed;
        let lim = match limit {
            Some(l) => l,
            None => {
                computed = self.limit_point_near(self.near_fold.as_ref(), hint)?;
                &computed
            }
        };
        let l0 = self.pole_stretch_bracketed(p, lim)?;
        self.state(l0, p, grid)
    }

    /// A first pole stretch for Newton at pressure `p` without a hint: the spherical-cap
    /// estimate, refined by a coarse-tolerance solve when the scene's tolerance is tight (its
    /// shots take a fraction of the steps, and leave the fine Newton two iterations).
    fn preview(&self, p: f64, limit: Option<&LimitPoint>) -> f64 {
        let k = self.k();
        let sphere = sphere::pole_stretch(self.meridian.membrane, k, p);
        const COARSE: f64 = 1e-4;
        if self.tol >= 1e-2 * COARSE {
            return sphere;
        }
        let coarse = Shooting {
            meridian: self.meridian.clone(),
            tol: COARSE,
            stats: Default::default(),
            collocation: Default::default(),
            near_fold: self.near_fold,
        };
        let l0 = coarse
            .pole_stretch_at(p, limit, Some(sphere))
            .unwrap_or(sphere);
        let mut st = self.stats.get();
        st += coarse.stats.get();
        self.stats.set(st);
        l0
    }

    /// Whether `p` is above the limit pressure beyond the tolerance it is known to. A
    /// pressure within it of the fold (such as the limit pressure another solve reported) is
    /// the fold state.
    fn above(&self, p: f64, limit: &LimitPoint) -> bool {
        p > limit.pressure * (1.0 + self.tol)
    }

    /// The robust fallback of [`Self::pole_stretch_at`]: Brent between flat and fold.
    fn pole_stretch_bracketed(&self, p: f64, limit: &LimitPoint) -> Result<f64, SolverError> {
        if self.above(p, limit) {
            return Err(SolverError::AboveLimitPressure {
                pressure: p,
                limit_pressure: limit.pressure,
            });
        }
        if p >= limit.pressure {
            return Ok(limit.pole_stretch);
        }
        let k = self.k();
        // The stable root lies between the flat state (the shot falls inside the ring) and
        // the limit point (it lands outside, since P ≤ P_lim there).
        let (a, b) = (k, limit.pole_stretch);
        let (fa, fb) = (self.miss(a, p), self.miss(b, p).max(0.0));
        if fb == 0.0 {
            return Ok(b);
        }
        // (A shot from the flat state that lands on the ring, fa = 0, is the root itself at
        // the smallest pressures.)
        if !(fa <= 0.0) {
            return Err(SolverError::NoStableBranch {
                pressure: p,
                pole_stretch: a,
                reason: "a shot from the flat pole stretch already lands outside the ring, so the \
                         equilibrium would need a pole stretch below the pre-stretch",
            });
        }
        // A nearly flat membrane's root lies within its strain of k: the tolerances follow.
        let scale = self.strain_scale(sphere::pole_stretch(self.meridian.membrane, k, p));
        brent_root(
            |l0| self.miss(l0, p),
            a,
            fa,
            b,
            fb,
            1e-3 * self.tol * if scale < 1.0 { b * scale } else { b },
            if scale < 1.0 {
                self.ftol() * scale
            } else {
                self.ftol()
            },
            MAX_SHOTS,
        )
        .map(|(l0, _)| l0)
        .ok_or(SolverError::NoConvergence {
            what: "the pole stretch at a given pressure",
            evaluations: MAX_SHOTS,
        })
        .and_then(|l0| self.meets_rim(l0, p))
    }

    /// `l0` if its shot lands on the ring. Brent's bracket also closes on a jump of the rim
    /// miss (shots that leave the tensile domain count as −k), which is no root: such a
    /// state is refused rather than returned with r(1) ≠ k.
    fn meets_rim(&self, l0: f64, p: f64) -> Result<f64, SolverError> {
        let k = self.k();
        match self.shot(l0, p) {
            Some(rim) if (rim.radius - k).abs() <= self.tol * k => Ok(l0),
            rim => Err(SolverError::RimUnreachable {
                pressure: p,
                pole_stretch: l0,
                rim_radius: rim.map_or(0.0, |r| r.radius),
            }),
        }
    }

    /// The equilibrium at pole stretch `l0` and pressure `p` with its fields on `grid`.
    pub fn state(&self, l0: f64, p: f64, grid: &[f64]) -> Result<Equilibrium, SolverError> {
        if p == 0.0 && l0 == self.k() {
            return Ok(self.flat_state(grid));
        }
        let mut rec = Recorded::default();
        let mut st = self.stats.get();
        let rim = self
            .meridian
            .shoot(l0, p, self.rk_tol(), grid, Some(&mut rec), &mut st)
            .map_err(|f| SolverError::Shot {
                pole_stretch: l0,
                pressure: p,
                at_radius: Some(f.at_radius),
            })?;
        self.stats.set(st);
        Ok(Equilibrium {
            pressure: p,
            pole_stretch: l0,
            pole_height: rim.pole_height,
            volume: rim.volume,
            fields: Fields::from_recorded(&rec, rim.pole_height)
                .with_internal(self.meridian.membrane, self.meridian.field),
        })
    }
}

impl<M: MagnetTerm, F: InternalState> Shooting<'_, M, F> {
    /// The pre-stretched flat state (P = 0, λ0 = k): r = kR, z = 0, exactly. Built directly,
    /// since at k = 1 the membrane is slack and the meridian direction is undefined.
    fn flat_state(&self, grid: &[f64]) -> Equilibrium {
        let k = self.k();
        let mut xi = vec![1.0; self.meridian.field.len()];
        let mut rec = Recorded::with_capacity(grid.len() + 1);
        for &radius in std::iter::once(&0.0).chain(grid.iter().filter(|&&g| g > 0.0)) {
            self.meridian.field.at(radius, &mut xi);
            let energy = self
                .meridian
                .membrane
                .energy(&hmem_physics::Stretch::equibiaxial(k), &xi);
            rec.radius.push(radius);
            rec.r.push(k * radius);
            rec.z.push(0.0);
            rec.local.push(crate::inversion::Local {
                l1: k,
                l2: k,
                cos: 1.0,
                sin: 0.0,
                energy,
            });
        }
        Equilibrium {
            pressure: 0.0,
            pole_stretch: k,
            pole_height: 0.0,
            volume: 0.0,
            fields: Fields::from_recorded(&rec, 0.0)
                .with_internal(self.meridian.membrane, self.meridian.field),
        }
    }
}

/// Uniform reference grid of `n` points on [0, 1] (pole and rim included).
pub fn uniform_grid(n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n).map(|i| i as f64 / (n - 1) as f64).collect()
}

impl Equilibrium {
    /// The state for −P: mirrored through the ring plane.
    pub fn mirrored(self) -> Self {
        Self {
            pressure: -self.pressure,
            pole_height: -self.pole_height,
            volume: -self.volume,
            fields: self.fields.mirrored(),
            ..self
        }
    }
}
