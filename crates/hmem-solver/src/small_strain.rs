//! Nearly flat membranes that are slack when flat (docs/model.md §4, "Small pressures"):
//! the unit neo-Hookean at k = 1 without a field carries no tension in its flat state, so
//! under a small pressure its strains are of order P^(2/3) (the Föppl–Hencky membrane:
//! z0 = 0.412466 P^(1/3), λ0 − 1 = 0.110892 P^(2/3)). Below strains of about 1e-4 the
//! stretches, stored as 1 + ε, keep too few digits of ε for a shot to reach the tolerance
//! (below 1e-14 none at all), so a state there is not shot but extrapolated from three
//! that are, with the expansion of the small-strain limit:
//!
//!   q(P) = P^α (c0 + c1 u + c2 u²),  u = P^(2/3),
//!
//! with α = 1/3 for the height, the volume, φ and the fibre tilt, α = 2/3 for λ − 1,
//! r − kR and the stresses, through the states at P_i = P₁, 8P₁, 64P₁ (u in ratio 1:4:16).
//! Under displacement control the variable is the strain ε = λ0 − k itself (u = ε, the
//! exponents times 3/2, nodes ε₁, 4ε₁, 16ε₁). At the lowest node the extrapolation is the
//! state itself (continuous there), and below it its error is that of the nodes plus the
//! next term of the expansion, O(u₁³) ≈ 1e-9 relative.

use hmem_physics::{MagnetTerm, Stretch};

use crate::error::SolverError;
use crate::internal::{InternalState, Unrelaxed};
use crate::problem::Control;
use crate::shooting::Shooting;
use crate::solution::{Equilibrium, Fields, LimitPoint};

/// The precision of the stretch of a shot: it is integrated to at most 1e-15 relative to r
/// (a few ulps), and its global error is 10–100 times its local one, so a strain ε is known
/// to about 1e-13/ε.
pub(crate) const SHOT_PRECISION: f64 = 1e-13;

/// The relative precision of the state under `control` that the precision of the stretches
/// allows, [`SHOT_PRECISION`] over its strain (W_λ1 over its rate of change along the
/// equibiaxial stretch at the pole), or for an extrapolated state that of its lowest node
/// doubled (the extrapolation's weights sum to at most 2 in magnitude). Far below any
/// tolerance for a membrane strained by more than 1e-3.
pub(crate) fn precision<M: MagnetTerm>(
    s: &Shooting<'_, M, Unrelaxed>,
    control: Control,
    pole_stretch: f64,
) -> f64 {
    let k = s.meridian.prestretch;
    let slack = slack_when_flat(s);
    let (l0, amplification) = match control {
        Control::Pressure(p) if slack && p != 0.0 && p.abs() < NODE_PRESSURE => {
            // The lowest node's strain, 0.110892 P₁^(2/3) for the unit neo-Hookean.
            (k + 0.9 * NODE_STRAIN, 2.0)
        }
        Control::PoleStretch(l0) if slack && l0 > k && l0 - k < NODE_STRAIN => {
            (k + NODE_STRAIN, 2.0)
        }
        _ => (pole_stretch, 1.0),
    };
    let mut xi = vec![1.0; s.meridian.field.len()];
    s.meridian.field.at(0.0, &mut xi);
    let e = s.meridian.membrane.energy(&Stretch::equibiaxial(l0), &xi);
    let strain = e.d1 / (e.d11 + e.d12);
    if strain > 0.0 && strain.is_finite() {
        amplification * SHOT_PRECISION / strain
    } else {
        0.0
    }
}

/// The pressure of the lowest node: strains of about 1e-4 (0.110892 P^(2/3) at k = 1).
pub(crate) const NODE_PRESSURE: f64 = 2.5e-5;

/// The pole strain λ0 − k of the lowest node under displacement control.
pub(crate) const NODE_STRAIN: f64 = 1e-4;

/// Whether the membrane of `s` is slack when flat: no tension at the pole at λ0 = k and no
/// stiffness against turning there, so that small pressures deform it at the small-strain
/// rate P^(2/3) (any tension or torque makes the response linear in P instead, which the
/// shots resolve at every pressure).
pub(crate) fn slack_when_flat<M: MagnetTerm>(s: &Shooting<'_, M, Unrelaxed>) -> bool {
    let k = s.meridian.prestretch;
    let mut xi = vec![1.0; s.meridian.field.len()];
    s.meridian.field.at(0.0, &mut xi);
    let e = s.meridian.membrane.energy(&Stretch::equibiaxial(k), &xi);
    e.d1 == 0.0 && e.d2 == 0.0 && e.dphi == 0.0 && e.dphiphi == 0.0
}

/// How a quantity of the state scales with the pressure: P^α, α = `ALPHA_HEIGHT` or
/// `ALPHA_STRAIN`.
const ALPHA_HEIGHT: f64 = 1.0 / 3.0;
const ALPHA_STRAIN: f64 = 2.0 / 3.0;

/// The variable the extrapolation runs in.
#[derive(Clone, Copy)]
enum Variable {
    /// x = P, u = P^(2/3).
    Pressure,
    /// x = ε = λ0 − k, u = ε: the pressure exponents times 3/2.
    Strain,
}

impl Variable {
    fn u(self, x: f64) -> f64 {
        match self {
            Self::Pressure => x.powf(2.0 / 3.0),
            Self::Strain => x,
        }
    }

    fn alpha(self, pressure_alpha: f64) -> f64 {
        match self {
            Self::Pressure => pressure_alpha,
            Self::Strain => 1.5 * pressure_alpha,
        }
    }

    /// The node values of x.
    fn nodes(self) -> [f64; 3] {
        match self {
            Self::Pressure => [NODE_PRESSURE, 8.0 * NODE_PRESSURE, 64.0 * NODE_PRESSURE],
            Self::Strain => [NODE_STRAIN, 4.0 * NODE_STRAIN, 16.0 * NODE_STRAIN],
        }
    }
}

/// The extrapolation of quantities from the three nodes to `x`.
struct Extrapolation {
    variable: Variable,
    x: f64,
    nodes: [f64; 3],
    /// The Lagrange weights at u(x) of the nodes' u.
    weights: [f64; 3],
}

impl Extrapolation {
    fn new(variable: Variable, x: f64) -> Self {
        let nodes = variable.nodes();
        let u = nodes.map(|n| variable.u(n));
        let at = variable.u(x);
        let mut weights = [1.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                if i != j {
                    weights[i] *= (at - u[j]) / (u[i] - u[j]);
                }
            }
        }
        Self {
            variable,
            x,
            nodes,
            weights,
        }
    }

    /// q(x) from its node values, q scaling as P^α.
    fn value(&self, pressure_alpha: f64, q: [f64; 3]) -> f64 {
        let alpha = self.variable.alpha(pressure_alpha);
        let sum: f64 = (0..3)
            .map(|i| self.weights[i] * q[i] / self.nodes[i].powf(alpha))
            .sum();
        sum * self.x.powf(alpha)
    }

    /// [`Self::value`] for every point of a field.
    fn field(&self, pressure_alpha: f64, columns: [&[f64]; 3], offset: f64) -> Vec<f64> {
        (0..columns[0].len())
            .map(|j| {
                offset
                    + self.value(
                        pressure_alpha,
                        [
                            columns[0][j] - offset,
                            columns[1][j] - offset,
                            columns[2][j] - offset,
                        ],
                    )
            })
            .collect()
    }

    /// The state at x from the node states (on the same grid).
    fn state(&self, k: f64, states: [&Equilibrium; 3]) -> Equilibrium {
        let scalar = |alpha, f: fn(&Equilibrium) -> f64| self.value(alpha, states.map(f));
        let (pressure, pole_stretch) = match self.variable {
            Variable::Pressure => (
                self.x,
                k + self.value(ALPHA_STRAIN, states.map(|e| e.pole_stretch - k)),
            ),
            Variable::Strain => (scalar(1.0, |e| e.pressure), k + self.x),
        };
        let f = states.map(|e| &e.fields);
        let col = |c: fn(&Fields) -> &Vec<f64>| [&c(f[0])[..], &c(f[1])[..], &c(f[2])[..]];
        let kr: Vec<Vec<f64>> = f
            .iter()
            .map(|f| f.r.iter().zip(&f.radius).map(|(r, x)| r - k * x).collect())
            .collect();
        let mut fields = f[0].clone();
        fields.r = self
            .field(ALPHA_STRAIN, [&kr[0], &kr[1], &kr[2]], 0.0)
            .iter()
            .zip(&f[0].radius)
            .map(|(d, x)| k * x + d)
            .collect();
        fields.z = self.field(ALPHA_HEIGHT, col(|f| &f.z), 0.0);
        fields.phi = self.field(ALPHA_HEIGHT, col(|f| &f.phi), 0.0);
        fields.lambda1 = self.field(ALPHA_STRAIN, col(|f| &f.lambda1), k);
        fields.lambda2 = self.field(ALPHA_STRAIN, col(|f| &f.lambda2), k);
        fields.lambda3 = self.field(ALPHA_STRAIN, col(|f| &f.lambda3), 1.0 / (k * k));
        fields.s1 = self.field(ALPHA_STRAIN, col(|f| &f.s1), 0.0);
        fields.s2 = self.field(ALPHA_STRAIN, col(|f| &f.s2), 0.0);
        fields.sigma1 = self.field(ALPHA_STRAIN, col(|f| &f.sigma1), 0.0);
        fields.sigma2 = self.field(ALPHA_STRAIN, col(|f| &f.sigma2), 0.0);
        fields.fibre_tilt = self.field(ALPHA_HEIGHT, col(|f| &f.fibre_tilt), 0.0);
        fields.lambda2_material = self.field(ALPHA_STRAIN, col(|f| &f.lambda2_material), k);
        let indicator = self.field(
            ALPHA_STRAIN,
            [
                f[0].hoop_indicator(),
                f[1].hoop_indicator(),
                f[2].hoop_indicator(),
            ],
            0.0,
        );
        let fields = fields.with_hoop_indicator(indicator);
        Equilibrium {
            pressure,
            pole_stretch,
            pole_height: scalar(ALPHA_HEIGHT, |e| e.pole_height),
            volume: scalar(ALPHA_HEIGHT, |e| e.volume),
            fields,
        }
    }
}

/// The equilibrium under a pressure 0 < p < [`NODE_PRESSURE`] of a membrane slack when flat.
pub(crate) fn under_pressure<M: MagnetTerm>(
    s: &Shooting<'_, M, Unrelaxed>,
    p: f64,
    limit: Option<&LimitPoint>,
    grid: &[f64],
) -> Result<Equilibrium, SolverError> {
    let e = Extrapolation::new(Variable::Pressure, p);
    let mut states = Vec::with_capacity(3);
    let mut hint = None;
    for &node in &e.nodes {
        let eq = s.equilibrium_at(node, limit, hint, grid)?;
        hint = Some(eq.pole_stretch);
        states.push(eq);
    }
    Ok(e.state(s.meridian.prestretch, [&states[0], &states[1], &states[2]]))
}

/// The equilibrium at a pole stretch k < l0 < k + [`NODE_STRAIN`] of a membrane slack when
/// flat.
pub(crate) fn at_pole_stretch<M: MagnetTerm>(
    s: &Shooting<'_, M, Unrelaxed>,
    l0: f64,
    grid: &[f64],
) -> Result<Equilibrium, SolverError> {
    let k = s.meridian.prestretch;
    let e = Extrapolation::new(Variable::Strain, l0 - k);
    let mut states = Vec::with_capacity(3);
    let mut hint = None;
    for &node in &e.nodes {
        let p = s.pressure_at(k + node, hint)?;
        hint = Some(p);
        states.push(s.state(k + node, p, grid)?);
    }
    Ok(e.state(k, [&states[0], &states[1], &states[2]]))
}
