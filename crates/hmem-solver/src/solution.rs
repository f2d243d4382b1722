//! An equilibrium state along the reference radius, and what is read off it.

use hmem_physics::{MagnetTerm, Membrane, Stretch};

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
}

impl Fields {
    /// Builds the fields from a recorded shot (z measured from the pole), shifting z by the
    /// pole height so that z(1) = 0 whether or not the rim is among the recorded radii.
    pub(crate) fn from_recorded(rec: &Recorded, pole_height: f64) -> Self {
        let z_rim = -pole_height;
        let mut f = Fields {
            radius: rec.radius.clone(),
            r: rec.r.clone(),
            z: rec.z.iter().map(|z| z - z_rim).collect(),
            ..Default::default()
        };
        for l in &rec.local {
            let s = l.stretch();
            f.phi.push(s.phi);
            f.lambda1.push(s.l1);
            f.lambda2.push(s.l2);
            f.lambda3.push(s.l3());
            f.s1.push(l.energy.d1);
            f.s2.push(l.energy.d2);
            f.sigma1.push(s.l1 * l.energy.d1);
            f.sigma2.push(s.l2 * l.energy.d2);
        }
        f
    }

    /// Fills the internal variables from the state the equilibrium was solved under, and
    /// the fibre tilt where `membrane` shears the fibre.
    pub(crate) fn with_internal<M: MagnetTerm>(
        mut self,
        membrane: &Membrane<M>,
        state: &impl InternalState,
    ) -> Self {
        let w = state.len();
        let mut at = vec![1.0; w];
        self.xi = vec![Vec::with_capacity(self.radius.len()); w];
        self.xi_names = membrane.internal_names();
        self.fibre_tilt.clear();
        for (j, &radius) in self.radius.iter().enumerate() {
            state.at(radius, &mut at);
            for (column, &x) in self.xi.iter_mut().zip(&at) {
                column.push(x);
            }
            if M::SHEARS {
                let s = Stretch::new(self.lambda1[j], self.lambda2[j], self.phi[j]);
                self.fibre_tilt.push(membrane.fibre_tilt(&s, &at));
            }
        }
        self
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
        let xi = self
            .xi_names
            .iter()
            .cloned()
            .zip(self.xi.iter().map(|v| &v[..]));
        names.zip(fixed).chain(tilt).chain(xi).collect()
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

    /// Intervals of R where the hoop stress σ2 is negative (wrinkling, docs/model.md §6), with ends
    /// interpolated linearly between grid points.
    pub fn wrinkled(&self) -> Vec<[f64; 2]> {
        let mut out = Vec::new();
        let mut start = None;
        let n = self.radius.len();
        for i in 0..n {
            let neg = self.sigma2[i] < 0.0;
            match (neg, start) {
                (true, None) => {
                    start = Some(if i == 0 {
                        self.radius[0]
                    } else {
                        self.crossing(i - 1, i)
                    })
                }
                (false, Some(s)) => {
                    out.push([s, self.crossing(i - 1, i)]);
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            out.push([s, self.radius[n - 1]]);
        }
        out
    }

    fn crossing(&self, i: usize, j: usize) -> f64 {
        let (a, b) = (self.sigma2[i], self.sigma2[j]);
        let (ra, rb) = (self.radius[i], self.radius[j]);
        ra + (rb - ra) * a / (a - b)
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
