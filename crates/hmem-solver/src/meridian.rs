//! The meridian equations integrated from the pole to the rim (docs/model.md §4).
//!
//! State `y = (r, Q, z, v)` with `Q = R ∂W/∂r'`, and the vertical first integral
//! `R ∂W/∂z' = −P r²/2` in place of a fourth unknown:
//!
//!   r' = λ1 cos φ,  Q' = W_λ2 + P r z',  z' = λ1 sin φ,  v' = r² z',
//!
//! where (λ1, φ) solve the local inversion with `A = Q/R`, `B = −P r²/(2R)`, `λ2 = r/R`.
//! No derivative of the internal variables along R is needed. `z` and `v` are quadratures.
//!
//! Pole start: r = λ0 R, Q = R W_λ1(λ0, λ0, 0), z = v = 0 at R = R_s. The neglected terms are
//! O(R_s²) relative, so R_s is tied to the tolerance (see [`pole_start_radius`]).

use std::cell::Cell;

use hmem_physics::{MagnetTerm, Membrane, Stretch, Wrinkling};

use crate::internal::InternalState;
use crate::inversion::{Local, invert};
use crate::rk::{Stats, StepFailure, Tolerances, integrate};

/// Everything an equilibrium depends on besides the pressure and pole stretch.
pub struct Meridian<'a, M: MagnetTerm, F: InternalState> {
    pub membrane: &'a Membrane<M>,
    pub field: &'a F,
    /// Ring radius / R0 = pre-stretch k.
    pub prestretch: f64,
}

/// The state at the rim after one integration from the pole.
#[derive(Clone, Copy, Debug)]
pub struct RimState {
    pub radius: f64,
    /// Height of the pole above the rim (z(0) − z(1)).
    pub pole_height: f64,
    /// Enclosed volume / R0³, π ∫ r² (−z') dR.
    pub volume: f64,
}

/// Why one shot failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShotFailure {
    pub at_radius: f64,
}

/// Fields recorded at given reference radii during a shot.
#[derive(Clone, Debug, Default)]
pub struct Recorded {
    pub radius: Vec<f64>,
    pub r: Vec<f64>,
    /// z relative to the pole (shifted to the rim afterwards).
    pub z: Vec<f64>,
    pub local: Vec<Local>,
}

/// Absolute tolerance of the quadratures z and v relative to `tol`: their errors accumulate
/// over the whole meridian (they feed nothing back), so they are held tighter than r and Q.
const QUADRATURE_ATOL: f64 = 0.5;

/// First step from the pole: the solution is nearly linear there (r = λ0 R + O(R³)), so the
/// step can be far larger than R_s; the controller shortens it if not.
fn first_step(tol: f64) -> f64 {
    0.05 * tol.powf(0.2)
}

impl Recorded {
    /// An empty recording with room for `n` points.
    pub(crate) fn with_capacity(n: usize) -> Self {
        Recorded {
            radius: Vec::with_capacity(n),
            r: Vec::with_capacity(n),
            z: Vec::with_capacity(n),
            local: Vec::with_capacity(n),
        }
    }

    /// A recording that starts with the pole: R = 0, r = z = 0, equibiaxial stretch `l0`,
    /// with room for `more` points after it.
    pub(crate) fn with_pole(l0: f64, energy: hmem_physics::EnergyDerivs, more: usize) -> Self {
        let mut rec = Self::with_capacity(more + 1);
        rec.radius.push(0.0);
        rec.r.push(0.0);
        rec.z.push(0.0);
        rec.local.push(Local {
            l1: l0,
            l2: l0,
            cos: 1.0,
            sin: 0.0,
            energy,
        });
        rec
    }
}

impl From<StepFailure> for ShotFailure {
    fn from(e: StepFailure) -> Self {
        match e {
            StepFailure::Rhs { x }
            | StepFailure::StepTooSmall { x }
            | StepFailure::TooManySteps { x } => ShotFailure { at_radius: x },
        }
    }
}

/// Radius at which the pole series is applied: the O(R_s²) truncation stays 100× below `tol`.
pub fn pole_start_radius(tol: f64) -> f64 {
    (0.1 * tol.sqrt()).min(1e-3)
}

impl<M: MagnetTerm, F: InternalState> Clone for Meridian<'_, M, F> {
    fn clone(&self) -> Self {
        Self {
            membrane: self.membrane,
            field: self.field,
            prestretch: self.prestretch,
        }
    }
}

impl<M: MagnetTerm, F: InternalState> Meridian<'_, M, F> {
    /// Integrates from the pole (stretch `l0`) to the rim at pressure `p`.
    ///
    /// If `record` is given, the fields are stored at every radius of `record_at` (and the
    /// pole). Returns the rim state or where the integration failed.
    pub fn shoot(
        &self,
        l0: f64,
        p: f64,
        tol: f64,
        record_at: &[f64],
        mut record: Option<&mut Recorded>,
        stats: &mut Stats,
    ) -> Result<RimState, ShotFailure> {
        let n = self.field.len();
        let mut xi = vec![1.0; n];
        let rs = pole_start_radius(tol);
        self.field.at(0.0, &mut xi);
        let pole = Stretch::equibiaxial(l0);
        let pole_energy = self.membrane.energy(&pole, &xi);
        if !(l0 > 0.0 && l0.is_finite()) {
            return Err(ShotFailure { at_radius: 0.0 });
        }
        let y0 = [l0 * rs, rs * pole_energy.d1, 0.0, 0.0];
        let mut last_l1 = l0;
        let local_at = |x: f64, y: &[f64; 4], last: &mut f64, xi: &mut [f64]| {
            let r = y[0];
            if !(r > 0.0) {
                return None;
            }
            self.field.at(x, xi);
            let a = y[1] / x;
            let b = -0.5 * p * r * r / x;
            let loc = invert(self.membrane, r / x, xi, a, b, *last)?;
            *last = loc.l1;
            Some(loc)
        };
        let last_point = Cell::new(None);
        let rhs = |x: f64, y: &[f64; 4]| {
            let loc = local_at(x, y, &mut last_l1, &mut xi)?;
            if self.membrane.wrinkling == Wrinkling::Relaxed {
                last_point.set(Some((x, loc)));
            }
            let l1 = loc.l1;
            let dz = l1 * loc.sin;
            let r = y[0];
            Some([l1 * loc.cos, loc.energy.d2 + p * r * dz, dz, r * r * dz])
        };
        let tolerances = state_tolerances::<4>(tol, pole_energy.d1, p, self.prestretch);
        // The observer needs its own inversion (the RHS closure holds the warm start).
        let observer_membrane = self.membrane;
        let mut xi_obs = vec![1.0; n];
        let mut last_obs = l0;
        if let Some(rec) = record.as_deref_mut() {
            *rec = Recorded::with_pole(l0, pole_energy, record_at.len());
        }
        let observe = |x: f64, y: &[f64; 4]| {
            let Some(rec) = record.as_deref_mut() else {
                return;
            };
            self.field.at(x, &mut xi_obs);
            let a = y[1] / x;
            let b = -0.5 * p * y[0] * y[0] / x;
            if let Some(loc) = invert(observer_membrane, y[0] / x, &xi_obs, a, b, last_obs) {
                last_obs = loc.l1;
                rec.radius.push(x);
                rec.r.push(y[0]);
                rec.z.push(y[2]);
                rec.local.push(loc);
            }
        };
        let y1 = integrate(
            rhs,
            rs,
            y0,
            1.0,
            first_step(tol),
            tolerances,
            record_at,
            observe,
            || self.hoop_switch(last_point.get()),
            stats,
        )?;
        Ok(rim_state(&y1))
    }

    /// Like [`Self::shoot`] without recording, but also integrates the variational equations
    /// for the derivatives of the rim state with respect to the parameters `params` (λ0, P or
    /// both; used by Newton's method and to locate the limit point, where ∂r(1)/∂λ0 = 0 at
    /// fixed P). `N` is 4 + 4 × the number of parameters; derivatives not asked for are NaN.
    pub fn shoot_sensitive<const N: usize>(
        &self,
        l0: f64,
        p: f64,
        tol: f64,
        params: &[Param],
        stats: &mut Stats,
    ) -> Result<(RimState, RimSensitivity), ShotFailure> {
        self.shoot_sensitive_recording::<N>(l0, p, tol, params, &[], None, stats)
    }

    /// [`Self::shoot_sensitive`] that also keeps the raw state and its sensitivities at the
    /// radii `record_at` (continuous extension), for [`Self::corrected`].
    #[allow(clippy::too_many_arguments)]
    pub fn shoot_sensitive_recording<const N: usize>(
        &self,
        l0: f64,
        p: f64,
        tol: f64,
        params: &[Param],
        record_at: &[f64],
        mut raw: Option<&mut Vec<(f64, [f64; N])>>,
        stats: &mut Stats,
    ) -> Result<(RimState, RimSensitivity), ShotFailure> {
        if let Some(raw) = raw.as_deref_mut() {
            raw.clear();
        }
        debug_assert_eq!(N, 4 + 4 * params.len());
        if !(l0 > 0.0 && l0.is_finite()) {
            return Err(ShotFailure { at_radius: 0.0 });
        }
        let n = self.field.len();
        let mut xi = vec![1.0; n];
        let rs = pole_start_radius(tol);
        self.field.at(0.0, &mut xi);
        let pole = self.membrane.energy(&Stretch::equibiaxial(l0), &xi);
        let y0 = sensitive_start::<N>(l0, rs, &pole, params);
        let mut last = l0;
        let last_point = Cell::new(None);
        let rhs = |x: f64, y: &[f64; N]| {
            let r = y[0];
            if !(r > 0.0) {
                return None;
            }
            self.field.at(x, &mut xi);
            let a = y[1] / x;
            let b = -0.5 * p * r * r / x;
            let loc = invert(self.membrane, r / x, &xi, a, b, last)?;
            last = loc.l1;
            if self.membrane.wrinkling == Wrinkling::Relaxed {
                last_point.set(Some((x, loc)));
            }
            let lin = linearise(&loc, x, r, p);
            let mut out = [0.0; N];
            out[..4].copy_from_slice(&lin.f);
            for (j, param) in params.iter().enumerate() {
                let o = 4 + 4 * j;
                for i in 0..4 {
                    out[o + i] = lin.f_r[i] * y[o] + lin.f_q[i] * y[o + 1];
                    if *param == Param::Pressure {
                        out[o + i] += lin.f_p[i];
                    }
                }
            }
            Some(out)
        };
        let tolerances = state_tolerances::<N>(tol, pole.d1, p, self.prestretch);
        let keep = |x: f64, y: &[f64; N]| {
            if let Some(raw) = raw.as_deref_mut() {
                raw.push((x, *y));
            }
        };
        let y1 = integrate(
            rhs,
            rs,
            y0,
            1.0,
            first_step(tol),
            tolerances,
            record_at,
            keep,
            || self.hoop_switch(last_point.get()),
            stats,
        )?;
        Ok((rim_state(&y1), rim_sensitivity(&y1, params)))
    }
}

/// The step-size control of a shot: on the state (r, Q, z, v) alone. Sensitivities, if
/// the state carries them, are not controlled: they only steer Newton and locate the fold,
/// where an error of O(tol) moves the limit pressure by O(tol²).
///
/// The tolerances follow the size of the deformation ([`deformation_scales`]), so that a
/// nearly flat membrane is integrated to the tolerance relative to its own strains and
/// height, not to the pre-stretch.
fn state_tolerances<const N: usize>(
    tol: f64,
    pole_tension: f64,
    p: f64,
    k: f64,
) -> Tolerances<impl Fn(f64) -> [f64; N]> {
    let (tol, height) = deformation_scales(tol, pole_tension, p, k);
    Tolerances {
        rtol: tol,
        atol: move |x: f64| {
            let mut a = [f64::INFINITY; N];
            a[..4].copy_from_slice(&[
                tol * x,
                tol * x,
                QUADRATURE_ATOL * tol * height,
                QUADRATURE_ATOL * tol * height,
            ]);
            a
        },
    }
}

/// Pole tension W_λ1(λ0, λ0) below which a shot's tolerance follows it: the strains and the
/// tension of a nearly flat membrane are far below 1, and r = λ2 R and Q = R W_λ1 are then
/// integrated relative to them rather than to R (above it, as always).
pub(crate) const TENSION_SCALE: f64 = 0.1;

/// The smallest tolerance a shot is integrated to: a few ulps of the state.
const PRECISION_FLOOR: f64 = 1e-15;

/// A shot's integration tolerance and the scale of its height for a pole tension T and
/// pressure P: tol · min(1, T / [`TENSION_SCALE`]) (at least [`PRECISION_FLOOR`]), and
/// min(1, P k³ / T), the height of a membrane of tension T over a ring of radius k
/// (z ≈ P k³ / (4T) for a tensioned one, 1.5 P^(1/3) for a slack one), to which the
/// absolute tolerance of z and v is scaled. Both are 1 for any membrane deformed by more
/// than a few per cent.
pub(crate) fn deformation_scales(tol: f64, pole_tension: f64, p: f64, k: f64) -> (f64, f64) {
    if !(pole_tension > 0.0 && pole_tension.is_finite()) {
        return (tol, 1.0);
    }
    let sigma = (pole_tension / TENSION_SCALE).min(1.0);
    let tol = if sigma < 1.0 {
        (tol * sigma).max(PRECISION_FLOOR)
    } else {
        tol
    };
    let height = (p.abs() * k * k * k / pole_tension).min(1.0);
    (tol, if height > 0.0 { height } else { 1.0 })
}

/// The start of a shot with sensitivities at the pole series radius `rs`: the state
/// (r, Q) = (λ0 R, R W_λ1) and its derivative with respect to λ0; the P-derivatives start
/// at zero.
fn sensitive_start<const N: usize>(
    l0: f64,
    rs: f64,
    pole: &hmem_physics::EnergyDerivs,
    params: &[Param],
) -> [f64; N] {
    let mut y0 = [0.0; N];
    y0[0] = l0 * rs;
    y0[1] = rs * pole.d1;
    for (j, param) in params.iter().enumerate() {
        if *param == Param::PoleStretch {
            y0[4 + 4 * j] = rs;
            y0[5 + 4 * j] = rs * (pole.d11 + pole.d12);
        }
    }
    y0
}

/// The rim state from the integrated (r, Q, z, v) (z and v measured from the pole).
fn rim_state<const N: usize>(y1: &[f64; N]) -> RimState {
    RimState {
        radius: y1[0],
        pole_height: -y1[2],
        volume: -std::f64::consts::PI * y1[3],
    }
}

/// The derivatives of the rim state with respect to `params` from the integrated
/// variational equations (NaN for a parameter not asked for).
fn rim_sensitivity<const N: usize>(y1: &[f64; N], params: &[Param]) -> RimSensitivity {
    let pi = std::f64::consts::PI;
    let mut sens = RimSensitivity {
        radius_dl0: f64::NAN,
        radius_dp: f64::NAN,
        pole_height_dl0: f64::NAN,
        pole_height_dp: f64::NAN,
        volume_dl0: f64::NAN,
        volume_dp: f64::NAN,
    };
    for (j, param) in params.iter().enumerate() {
        let o = 4 + 4 * j;
        match param {
            Param::PoleStretch => {
                sens.radius_dl0 = y1[o];
                sens.pole_height_dl0 = -y1[o + 2];
                sens.volume_dl0 = -pi * y1[o + 3];
            }
            Param::Pressure => {
                sens.radius_dp = y1[o];
                sens.pole_height_dp = -y1[o + 2];
                sens.volume_dp = -pi * y1[o + 3];
            }
        }
    }
    sens
}

impl<M: MagnetTerm, F: InternalState> Meridian<'_, M, F> {
    /// The switching function of a shot at its last evaluated point (radius, local state):
    /// where the energy is relaxed, the hoop stress of the unrelaxed energy at the geometric
    /// stretch, whose sign change is the zone boundary where the right-hand side has a kink
    /// (docs/model.md §6); NaN otherwise (no switch). Computed only when the integrator asks
    /// (at the end of a step, and while it locates a switch point).
    fn hoop_switch(&self, point: Option<(f64, Local)>) -> f64 {
        let Some((radius, loc)) = point else {
            return f64::NAN;
        };
        if self.membrane.wrinkling != Wrinkling::Relaxed {
            return f64::NAN;
        }
        if loc.energy.d2 > 0.0 {
            return loc.energy.d2;
        }
        let mut xi = vec![1.0; self.field.len()];
        self.field.at(radius, &mut xi);
        self.membrane.energy_unrelaxed(&loc.stretch(), &xi).d2
    }

    /// The state of a shot at λ0 + δ to first order in δ, from a recording of the shot at λ0
    /// with its λ0-sensitivities (the first four sensitivity components): r, Q, z are
    /// corrected and the local state re-inverted. The neglected O(δ²) is what a Newton step
    /// of size δ would leave, so a recording shot doubles as the last Newton iteration.
    pub fn corrected<const N: usize>(
        &self,
        l0: f64,
        delta: f64,
        p: f64,
        raw: &[(f64, [f64; N])],
    ) -> Option<Recorded> {
        let mut xi = vec![1.0; self.field.len()];
        self.field.at(0.0, &mut xi);
        let l0 = l0 + delta;
        let mut rec = Recorded::with_pole(
            l0,
            self.membrane.energy(&Stretch::equibiaxial(l0), &xi),
            raw.len(),
        );
        let mut last = l0;
        for (x, y) in raw {
            let (r, q, z) = (
                y[0] + delta * y[4],
                y[1] + delta * y[5],
                y[2] + delta * y[6],
            );
            self.field.at(*x, &mut xi);
            let loc = invert(self.membrane, r / x, &xi, q / x, -0.5 * p * r * r / x, last)?;
            last = loc.l1;
            rec.radius.push(*x);
            rec.r.push(r);
            rec.z.push(z);
            rec.local.push(loc);
        }
        Some(rec)
    }
}

/// A shooting parameter with respect to which sensitivities are integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Param {
    PoleStretch,
    Pressure,
}

/// Derivatives of the rim state with respect to the pole stretch and the pressure.
#[derive(Clone, Copy, Debug)]
pub struct RimSensitivity {
    pub radius_dl0: f64,
    pub radius_dp: f64,
    pub pole_height_dl0: f64,
    pub pole_height_dp: f64,
    pub volume_dl0: f64,
    pub volume_dp: f64,
}

/// The right-hand side and its derivatives with respect to r, Q and P at one point.
struct Linearised {
    f: [f64; 4],
    f_r: [f64; 4],
    f_q: [f64; 4],
    f_p: [f64; 4],
}

/// Differentiates the meridian equations through the local inversion: with x = (λ1, φ)
/// solving F(x; A, B, λ2) = 0 (see [`crate::inversion`]), dx = −J⁻¹ (F_A dA + F_B dB + F_λ2 dλ2),
/// and A = Q/R, B = −P r²/(2R), λ2 = r/R.
fn linearise(loc: &Local, radius: f64, r: f64, p: f64) -> Linearised {
    let e = loc.energy;
    let (sin, cos) = (loc.sin, loc.cos);
    let l1 = loc.l1;
    let inv_r = 1.0 / radius;
    // Forces along and across the tangent, from the state (equal to W_λ1 and W_φ/λ1).
    let along = e.d1;
    let across = e.dphi / l1;
    let j11 = e.d11;
    let j12 = e.d1phi - across;
    let j21 = e.d1phi / l1 - e.dphi / (l1 * l1);
    let j22 = e.dphiphi / l1 + along;
    let det = j11 * j22 - j12 * j21;
    // Solve J dx = −g for a right-hand side g.
    let solve = |g1: f64, g2: f64| (-(g1 * j22 - g2 * j12) / det, -(j11 * g2 - j21 * g1) / det);
    let (fa, fb, fl2) = ((-cos, sin), (-sin, -cos), (e.d12, e.d2phi / l1));
    // dA/dr = 0, dA/dQ = 1/R; dB/dr = −P r/R, dB/dP = −r²/(2R); dλ2/dr = 1/R.
    let db_dr = -p * r * inv_r;
    let db_dp = -0.5 * r * r * inv_r;
    let dx_dq = solve(fa.0 * inv_r, fa.1 * inv_r);
    let dx_dr = solve(fb.0 * db_dr + fl2.0 * inv_r, fb.1 * db_dr + fl2.1 * inv_r);
    let dx_dp = solve(fb.0 * db_dp, fb.1 * db_dp);
    let dz = l1 * sin;
    let f = [l1 * cos, e.d2 + p * r * dz, dz, r * r * dz];
    let outputs = |dl1: f64, dphi: f64, dl2: f64, dr: f64, dp: f64| {
        let d_dr = cos * dl1 - l1 * sin * dphi;
        let d_dz = sin * dl1 + l1 * cos * dphi;
        [
            d_dr,
            e.d12 * dl1 + e.d22 * dl2 + e.d2phi * dphi + p * r * d_dz + p * dz * dr + r * dz * dp,
            d_dz,
            2.0 * r * dz * dr + r * r * d_dz,
        ]
    };
    Linearised {
        f,
        f_r: outputs(dx_dr.0, dx_dr.1, inv_r, 1.0, 0.0),
        f_q: outputs(dx_dq.0, dx_dq.1, 0.0, 0.0, 0.0),
        f_p: outputs(dx_dp.0, dx_dp.1, 0.0, 0.0, 1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::internal::Unrelaxed;
    use hmem_physics::{Material, MaxwellBranch, Membrane, NoField, Qu2024, Yan2023, Zhao2019};

    /// The variational equations agree with central differences of whole shots.
    fn check<M: MagnetTerm>(m: &Membrane<M>, k: f64, l0: f64, p: f64) {
        let field = Unrelaxed::of(m);
        let mer = Meridian {
            membrane: m,
            field: &field,
            prestretch: k,
        };
        let tol = 1e-12;
        let mut st = Stats::default();
        let (rim, sens) = mer
            .shoot_sensitive::<12>(l0, p, tol, &[Param::PoleStretch, Param::Pressure], &mut st)
            .unwrap();
        let plain = mer.shoot(l0, p, tol, &[], None, &mut st).unwrap();
        assert!((rim.radius - plain.radius).abs() < 1e-9);
        let h = 1e-5;
        let at = |l0: f64, p: f64| {
            let mut st = Stats::default();
            mer.shoot(l0, p, tol, &[], None, &mut st).unwrap()
        };
        let (a, b) = (at(l0 + h, p), at(l0 - h, p));
        let fd_l0 = (a.radius - b.radius) / (2.0 * h);
        let fd_h_l0 = (a.pole_height - b.pole_height) / (2.0 * h);
        let (a, b) = (at(l0, p + h), at(l0, p - h));
        let fd_p = (a.radius - b.radius) / (2.0 * h);
        let fd_h_p = (a.pole_height - b.pole_height) / (2.0 * h);
        let close = |x: f64, y: f64, what: &str| {
            assert!(
                (x - y).abs() < 1e-6 * (1.0 + y.abs()),
                "{what}: {x} vs fd {y} ({:?})",
                m.magnet
            )
        };
        close(sens.radius_dl0, fd_l0, "dr/dλ0");
        close(sens.radius_dp, fd_p, "dr/dP");
        close(sens.pole_height_dl0, fd_h_l0, "dh/dλ0");
        close(sens.pole_height_dp, fd_h_p, "dh/dP");
    }

    #[test]
    fn sensitivities_match_finite_differences() {
        let visc = Material::with_branches(vec![MaxwellBranch {
            fraction: 0.5,
            relaxation_time: 1.0,
        }])
        .unwrap();
        check(
            &Membrane::new(Material::hyperelastic(), NoField),
            1.0,
            1.3,
            0.8,
        );
        check(
            &Membrane::new(Material::hyperelastic(), NoField),
            1.1,
            1.6,
            1.2,
        );
        check(
            &Membrane::new(visc.clone(), Qu2024 { kappa: 0.2 }),
            1.0,
            1.4,
            0.9,
        );
        check(
            &Membrane::new(visc.clone(), Zhao2019 { m: -0.3 }),
            1.0,
            1.4,
            0.9,
        );
        check(&Membrane::new(visc, Yan2023 { m: 0.3 }), 1.0, 1.4, 0.9);
    }
}
