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

use hmem_physics::{MagnetTerm, Material, Membrane, Stretch};

use crate::error::SolverError;
use crate::history::{History, HistorySpec, HistoryStats, Instability, membrane_at};
use crate::inversion::{Local, invert};
use crate::meridian::Recorded;
use crate::solution::{Equilibrium, Fields};

pub(crate) struct PaperMethod<'a, M: MagnetTerm> {
    pub prestretch: f64,
    pub material: &'a Material,
    pub magnet: M,
    pub spec: &'a HistorySpec,
    pub time_step: f64,
    pub radial_steps: usize,
    /// Tolerance of the secant iteration on the rim radius.
    pub tol: f64,
}

/// Secant iterations before the shooting counts as failed.
const SECANT_ITERATIONS: usize = 50;

/// Start of the fixed grid's first interval (the pole series applies below it).
const POLE_START: f64 = 1e-8;

impl<M: MagnetTerm> PaperMethod<'_, M> {
    fn membrane(&self, t: f64) -> Membrane<M> {
        membrane_at(self.material, self.magnet, self.spec, t)
    }

    fn width(&self) -> usize {
        self.material.n_internal()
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
        let w = self.width();
        let h = 1.0 / n as f64;
        let mut buf = vec![1.0; w];
        let mut last = l0;
        let pole = m.energy(&Stretch::equibiaxial(l0), &xi[..w]);
        let mut rhs = |x: f64, y: &[f64; 4], buf: &mut [f64]| -> Option<([f64; 4], Local)> {
            // Linear interpolation of ξ between nodes.
            let u = (x / h).min(n as f64);
            let j = (u.floor() as usize).min(n - 1);
            let f = u - j as f64;
            for c in 0..w {
                buf[c] = (1.0 - f) * xi[j * w + c] + f * xi[(j + 1) * w + c];
            }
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
            *rec = Recorded::with_pole(l0, pole);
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
        let m = self.membrane(t);
        let p = self.spec.pressure.value(t);
        let k = self.prestretch;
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
        let fields = Fields::from_recorded(&rec, -y_rim);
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
        if self.radial_steps < 2 {
            return Err(SolverError::Program(
                "the qu2024 method needs radial_steps >= 2".into(),
            ));
        }
        let xi = vec![1.0; (self.radial_steps + 1) * self.width()];
        let guess = hint.unwrap_or_else(|| {
            crate::sphere::pole_stretch(
                &self.membrane(0.0),
                self.prestretch,
                self.spec.pressure.value(0.0),
            )
        });
        self.equilibrium(0.0, &xi, guess)
            .map(|(_, eq)| eq)
            .ok_or(SolverError::NoConvergence {
                what: "the qu2024 secant shooting on the stable branch",
                evaluations: SECANT_ITERATIONS,
            })
    }

    /// dξ/dt at the nodes from the state recorded on them.
    fn rates(&self, t: f64, xi: &[f64], eq: &Equilibrium) -> Vec<f64> {
        let m = self.membrane(t);
        let w = self.width();
        let f = &eq.fields;
        let mut rate = vec![0.0; xi.len()];
        for j in 0..=self.radial_steps {
            let st = Stretch::new(f.lambda1[j], f.lambda2[j], f.phi[j]);
            m.internal_rate(&st, &xi[j * w..(j + 1) * w], &mut rate[j * w..(j + 1) * w]);
        }
        rate
    }

    pub(crate) fn run(&self, progress: &mut dyn FnMut(f64)) -> Result<History, SolverError> {
        if !(self.time_step > 0.0 && self.time_step.is_finite()) {
            return Err(SolverError::Program(
                "the qu2024 method needs time_step > 0".into(),
            ));
        }
        if self.radial_steps < 2 {
            return Err(SolverError::Program(
                "the qu2024 method needs radial_steps >= 2".into(),
            ));
        }
        let w = self.width();
        let nodes = self.radial_steps + 1;
        let mut xi = vec![1.0; nodes * w];
        let mut stats = HistoryStats {
            radial_nodes: nodes,
            ..Default::default()
        };
        let mut history = History::new();
        let guess0 = crate::sphere::pole_stretch(
            &self.membrane(0.0),
            self.prestretch,
            self.spec.pressure.value(0.0),
        );
        let Some((mut l0, mut eq)) = self.equilibrium(0.0, &xi, guess0) else {
            history.instability = Some(Instability {
                time: 0.0,
                state: empty_state(self.spec.pressure.value(0.0)),
            });
            history.stats = stats;
            return Ok(history);
        };
        stats.equilibria += 1;
        let steps = (self.spec.end / self.time_step).round().max(1.0) as usize;
        let dt = self.spec.end / steps as f64;
        self.record(&mut history, 0.0, &eq);
        for n in 0..steps {
            let t = n as f64 * dt;
            progress(t);
            // Heun: predictor with the rate at t, corrector with the rate at the prediction.
            let k1 = self.rates(t, &xi, &eq);
            let pred: Vec<f64> = xi.iter().zip(&k1).map(|(x, k)| x + dt * k).collect();
            stats.equilibria += 1;
            let Some((lp, eqp)) = self.equilibrium(t + dt, &pred, l0) else {
                history.instability = Some(Instability {
                    time: t + dt,
                    state: eq.clone(),
                });
                break;
            };
            let k2 = self.rates(t + dt, &pred, &eqp);
            for i in 0..xi.len() {
                xi[i] += 0.5 * dt * (k1[i] + k2[i]);
            }
            stats.equilibria += 1;
            let Some((ln, eqn)) = self.equilibrium(t + dt, &xi, lp) else {
                history.instability = Some(Instability {
                    time: t + dt,
                    state: eq.clone(),
                });
                break;
            };
            (l0, eq) = (ln, eqn);
            stats.steps += 1;
            self.record(&mut history, t + dt, &eq);
        }
        history.stats = stats;
        Ok(history)
    }

    fn record(&self, history: &mut History, t: f64, eq: &Equilibrium) {
        // The step nearest to each requested output is kept.
        let dt = self.time_step;
        let is_output = self
            .spec
            .outputs
            .iter()
            .any(|&o| (o - t).abs() <= 0.5 * dt * (1.0 - 1e-9));
        // The paper's procedure computes neither the limit pressure nor the dissipation.
        history.record(t, eq, None, None, is_output);
    }
}

/// Placeholder for "no equilibrium at t = 0" in the paper's method, which has no fold state.
fn empty_state(p: f64) -> Equilibrium {
    Equilibrium {
        pressure: p,
        pole_stretch: f64::NAN,
        pole_height: f64::NAN,
        volume: f64::NAN,
        fields: Fields::default(),
    }
}
