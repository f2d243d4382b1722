//! An equilibrium state along the reference radius, and what is read off it.

use hmem_physics::{MagnetTerm, Membrane, Stretch, TensionState, Wrinkling};

use crate::internal::InternalState;
use crate::meridian::Recorded;

/// Names of the fixed columns of [`Fields`], in output order. Every writer (CSV, JSON,
/// Python, figures) takes its names from [`Fields::columns`], which adds the dashpot
/// stretches after these.
pub const FIELD_NAMES: [&str; 11] = [
    "R", "r", "z", "phi", "lambda1", "lambda2", "lambda3", "s1", "s2", "sigma1", "sigma2",
];

/// The name of the column of the fibre tilt β (present when the fibre is free).
pub const FIBRE_TILT_NAME: &str = "fibre_tilt";

/// The names of the columns of the tension state (present when wrinkles are relaxed): the
/// state's code ([`hmem_physics::TensionState::code`]: 0 taut, 1 wrinkled across the hoop, 2
/// across the meridian, 3 slack) and the material hoop stretch (the natural width where
/// wrinkled, λ2 where taut).
pub const TENSION_NAMES: [&str; 2] = ["tension_state", "lambda2_material"];

/// The fields of one equilibrium on the reference radii `radius` (docs/model.md §2; stresses / G).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fields {
    pub radius: Vec<f64>,
    pub r: Vec<f64>,
    pub z: Vec<f64>,
    pub phi: Vec<f64>,
    pub lambda1: Vec<f64>,
    pub lambda2: Vec<f64>,
    pub lambda3: Vec<f64>,
    /// Nominal stresses s_i = ∂W/∂λ_i.
    pub s1: Vec<f64>,
    pub s2: Vec<f64>,
    /// True stresses σ_i = λ_i s_i.
    pub sigma1: Vec<f64>,
    pub sigma2: Vec<f64>,
    /// Internal variables at each radius, one vector per component (ξ1, ξ2 and, with a free
    /// fibre, the dashpot shear of each branch in order); empty for a hyperelastic membrane.
    pub xi: Vec<Vec<f64>>,
    /// The names of the components of `xi` (`hmem_physics::Membrane::internal_names`).
    pub xi_names: Vec<String>,
    /// The tilt β of the through-thickness fibre from the normal (rad), for a magnet that
    /// shears the fibre; empty where the fibre stays normal.
    pub fibre_tilt: Vec<f64>,
    /// The code of the tension state at each radius ([`TENSION_NAMES`]); empty when
    /// wrinkles are flagged.
    pub tension_state: Vec<f64>,
    /// The material hoop stretch at each radius; empty when wrinkles are flagged.
    pub lambda2_material: Vec<f64>,
    /// Whether each point wrinkles across the hoop / is slack (the zones of
    /// [`Self::wrinkled`] and [`Self::slack`]).
    wrinkled_at: Vec<bool>,
    slack_at: Vec<bool>,
    /// The hoop stress of the unrelaxed energy at the geometric stretch: negative exactly
    /// where the hoop direction is in compression or wrinkled, and smooth on the taut side of
    /// a zone boundary, where the boundaries are its roots.
    hoop_indicator: Vec<f64>,
}

impl Fields {
    /// Builds the fields from a recorded shot (z measured from the pole), shifting z by the
    /// pole height so that z(1) = 0 whether or not the rim is among the recorded radii.
    pub(crate) fn from_recorded(rec: &Recorded, pole_height: f64) -> Self {
        let z_rim = -pole_height;
        // Each column collected at its length (pushes regrew a dozen vectors a point).
        let stretches: Vec<Stretch> = rec.local.iter().map(|l| l.stretch()).collect();
        let energies = || rec.local.iter().map(|l| &l.energy);
        Fields {
            radius: rec.radius.clone(),
            r: rec.r.clone(),
            z: rec.z.iter().map(|z| z - z_rim).collect(),
            phi: stretches.iter().map(|s| s.phi).collect(),
            lambda1: stretches.iter().map(|s| s.l1).collect(),
            lambda2: stretches.iter().map(|s| s.l2).collect(),
            lambda3: stretches.iter().map(|s| s.l3()).collect(),
            s1: energies().map(|e| e.d1).collect(),
            s2: energies().map(|e| e.d2).collect(),
            sigma1: stretches
                .iter()
                .zip(energies())
                .map(|(s, e)| s.l1 * e.d1)
                .collect(),
            sigma2: stretches
                .iter()
                .zip(energies())
                .map(|(s, e)| s.l2 * e.d2)
                .collect(),
            ..Default::default()
        }
    }

    /// Fills the internal variables from the state the equilibrium was solved under, the
    /// fibre tilt where `membrane` shears the fibre, and the tension state.
    pub(crate) fn with_internal<M: MagnetTerm>(
        self,
        membrane: &Membrane<M>,
        state: &impl InternalState,
    ) -> Self {
        self.with_internal_by(membrane, state.len(), |_, radius, at| state.at(radius, at))
    }

    /// [`Self::with_internal`] from the internal variables at the radii already, point-major
    /// (`width` a point): what a solver that interpolated them for its inversions has.
    pub(crate) fn with_internal_values<M: MagnetTerm>(
        self,
        membrane: &Membrane<M>,
        values: &[f64],
        width: usize,
    ) -> Self {
        self.with_internal_by(membrane, width, |j, _, at| {
            at.copy_from_slice(&values[j * width..(j + 1) * width]);
        })
    }

    /// [`Self::with_internal`] with the `w` internal variables of point j at `radius` from
    /// `fill(j, radius, out)`.
    fn with_internal_by<M: MagnetTerm>(
        mut self,
        membrane: &Membrane<M>,
        w: usize,
        fill: impl Fn(usize, f64, &mut [f64]),
    ) -> Self {
        let mut at = vec![1.0; w];
        // One allocation per column (`vec![v; w]` clones without the capacity).
        self.xi = (0..w)
            .map(|_| Vec::with_capacity(self.radius.len()))
            .collect();
        self.xi_names = membrane.internal_names();
        self.fibre_tilt.clear();
        self.tension_state.clear();
        self.lambda2_material.clear();
        self.wrinkled_at.clear();
        self.slack_at.clear();
        self.hoop_indicator.clear();
        let n = self.radius.len();
        let flagged = membrane.wrinkling == Wrinkling::Flagged;
        if flagged {
            // Flagged, the energy is the unrelaxed one, whose stresses s1, s2 the fields hold
            // from the converged inversion (to round-off): no energy evaluation. The zone is
            // σ2 < 0 (slack points included, as the paper flags them).
            self.hoop_indicator = self.s2.clone();
            self.wrinkled_at = self.s2.iter().map(|&d2| d2 < 0.0).collect();
            self.slack_at = (self.s1.iter().zip(&self.s2))
                .map(|(&d1, &d2)| d1 < 0.0 && d2 < 0.0)
                .collect();
        } else {
            self.tension_state.reserve(n);
            self.lambda2_material.reserve(n);
            self.hoop_indicator.reserve(n);
            self.wrinkled_at.reserve(n);
            self.slack_at.reserve(n);
        }
        if M::SHEARS {
            self.fibre_tilt.reserve(n);
        }
        // Nothing left per point for a flagged hyperelastic membrane with a normal fibre.
        if w == 0 && !M::SHEARS && flagged {
            return self;
        }
        for j in 0..n {
            fill(j, self.radius[j], &mut at);
            for (column, &x) in self.xi.iter_mut().zip(&at) {
                column.push(x);
            }
            let s = Stretch::new(self.lambda1[j], self.lambda2[j], self.phi[j]);
            if M::SHEARS {
                self.fibre_tilt.push(membrane.fibre_tilt(&s, &at));
            }
            if !flagged {
                self.push_relaxed(membrane, &s, &at);
            }
        }
        self
    }

    /// The relaxed tension state of one point at geometric stretch `s` (docs/model.md §6).
    fn push_relaxed<M: MagnetTerm>(&mut self, membrane: &Membrane<M>, s: &Stretch, xi: &[f64]) {
        let r = membrane.relaxation(s, xi);
        self.tension_state.push(r.state.code());
        self.lambda2_material.push(r.material.l2);
        self.hoop_indicator
            .push(membrane.energy_unrelaxed(s, xi).d2);
        self.slack_at.push(r.state == TensionState::Slack);
        self.wrinkled_at.push(r.state == TensionState::Wrinkled);
    }

    /// The columns in output order: [`FIELD_NAMES`], the fibre tilt (where the fibre is
    /// free), then the internal variables.
    pub fn columns(&self) -> Vec<(String, &[f64])> {
        let fixed: [&[f64]; 11] = [
            &self.radius,
            &self.r,
            &self.z,
            &self.phi,
            &self.lambda1,
            &self.lambda2,
            &self.lambda3,
            &self.s1,
            &self.s2,
            &self.sigma1,
            &self.sigma2,
        ];
        let names = FIELD_NAMES.iter().map(|n| n.to_string());
        let tilt = (!self.fibre_tilt.is_empty())
            .then(|| (FIBRE_TILT_NAME.to_string(), &self.fibre_tilt[..]));
        let tension = (!self.tension_state.is_empty())
            .then(|| {
                let names = TENSION_NAMES.iter().map(|n| n.to_string());
                names.zip([&self.tension_state[..], &self.lambda2_material[..]])
            })
            .into_iter()
            .flatten();
        let xi = self
            .xi_names
            .iter()
            .cloned()
            .zip(self.xi.iter().map(|v| &v[..]));
        names
            .zip(fixed)
            .chain(tilt)
            .chain(tension)
            .chain(xi)
            .collect()
    }

    /// The hoop stress of the unrelaxed energy at every point (the indicator of the zones).
    pub(crate) fn hoop_indicator(&self) -> &[f64] {
        &self.hoop_indicator
    }

    /// The same fields with another hoop indicator (of a state extrapolated from others).
    pub(crate) fn with_hoop_indicator(mut self, indicator: Vec<f64>) -> Self {
        self.hoop_indicator = indicator;
        self
    }

    /// Mirrors the state through the plane of the ring (z → −z, φ → −φ): the solution for −P.
    pub(crate) fn mirrored(mut self) -> Self {
        self.z.iter_mut().for_each(|z| *z = -*z);
        self.phi.iter_mut().for_each(|p| *p = -*p);
        self.fibre_tilt.iter_mut().for_each(|b| *b = -*b);
        // A dashpot shear turns with the meridian, as the fibre tilt does.
        for (name, column) in self.xi_names.iter().zip(&mut self.xi) {
            if name.starts_with("shear_") {
                column.iter_mut().for_each(|s| *s = -*s);
            }
        }
        self
    }

    /// Intervals of R that wrinkle across the hoop direction (docs/model.md §6): where σ2 < 0
    /// when wrinkles are flagged, in the wrinkled state when they are relaxed. Each end is the
    /// root of the unrelaxed hoop stress, interpolated from the taut side (see `zones`).
    pub fn wrinkled(&self) -> Vec<[f64; 2]> {
        zones(&self.radius, &self.wrinkled_at, Some(&self.hoop_indicator))
    }

    /// Whether each point of the grid wrinkles across the hoop direction (the points of the
    /// zones of [`Self::wrinkled`]); empty for fields not built by a solve.
    pub fn wrinkled_at(&self) -> &[bool] {
        &self.wrinkled_at
    }

    /// Whether each point of the grid is slack (the points of [`Self::slack`]).
    pub fn slack_at(&self) -> &[bool] {
        &self.slack_at
    }

    /// Intervals of R with no tension at all (docs/model.md §6), ends halfway between grid
    /// points.
    pub fn slack(&self) -> Vec<[f64; 2]> {
        zones(&self.radius, &self.slack_at, None)
    }
}

/// The intervals of `radius` where `inside` holds. An end between an inside and an outside
/// point is the root of `indicator` there (negative inside), from the quadratic through the
/// three nearest outside points where the indicator is smooth (linear if fewer exist or the
/// quadratic has no root in the interval), or the midpoint without an indicator.
fn zones(radius: &[f64], inside: &[bool], indicator: Option<&[f64]>) -> Vec<[f64; 2]> {
    let n = inside.len().min(radius.len());
    let end = |out: usize, inn: usize| match indicator {
        Some(g) => boundary(radius, g, out, inn),
        None => 0.5 * (radius[out] + radius[inn]),
    };
    let mut out = Vec::new();
    let mut start = None;
    for (i, &is_inside) in inside.iter().enumerate().take(n) {
        match (is_inside, start) {
            (true, None) => start = Some(if i == 0 { radius[0] } else { end(i - 1, i) }),
            (false, Some(s)) => {
                out.push([s, end(i, i - 1)]);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push([s, radius[n - 1]]);
    }
    out
}

/// The root of `g` between the outside point `out` and the inside point `inn`.
fn boundary(radius: &[f64], g: &[f64], out: usize, inn: usize) -> f64 {
    let (ra, rb) = (radius[out], radius[inn]);
    let linear = ra + (rb - ra) * g[out] / (g[out] - g[inn]);
    // The two next outside points, away from the zone.
    let away = |k: usize| {
        if inn > out {
            out.checked_sub(k)
        } else {
            Some(out + k).filter(|&i| i < g.len())
        }
    };
    let (Some(b), Some(c)) = (away(1), away(2)) else {
        return linear;
    };
    if !(g[b] > 0.0 && g[c] > 0.0) {
        return linear;
    }
    // Newton on the quadratic through (out, b, c), from the linear estimate.
    let (x0, x1, x2) = (radius[out], radius[b], radius[c]);
    let (f0, f1, f2) = (g[out], g[b], g[c]);
    let d01 = (f1 - f0) / (x1 - x0);
    let d12 = (f2 - f1) / (x2 - x1);
    let d012 = (d12 - d01) / (x2 - x0);
    let q = |x: f64| f0 + (x - x0) * (d01 + (x - x1) * d012);
    let dq = |x: f64| d01 + (2.0 * x - x0 - x1) * d012;
    let mut x = linear;
    for _ in 0..20 {
        let step = q(x) / dq(x);
        x -= step;
        if !(step.abs() > 1e-15 * x.abs().max(1e-300)) {
            break;
        }
    }
    let (lo, hi) = (ra.min(rb), ra.max(rb));
    if x.is_finite() && x >= lo && x <= hi {
        x
    } else {
        linear
    }
}

/// One equilibrium: scalars and fields.
#[derive(Clone, Debug, PartialEq)]
pub struct Equilibrium {
    pub pressure: f64,
    pub pole_stretch: f64,
    /// Height of the pole above the ring plane, / R0.
    pub pole_height: f64,
    /// Enclosed volume / R0³.
    pub volume: f64,
    pub fields: Fields,
}

/// The limit point (maximum pressure) of an equilibrium branch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitPoint {
    pub pressure: f64,
    pub pole_stretch: f64,
    pub pole_height: f64,
    pub volume: f64,
}
