//! Sweeps of equilibria over a (pressure, coupling) grid, such as the volume contours of the
//! paper's Fig. 19.
//!
//! A sweep models only what it reports: the pole stretch, pole height and volume of each
//! point, with no fields, no limit point (unless a Newton solve fails and needs the bracket)
//! and no error estimate. Each column of fixed coupling is solved in the given order of
//! pressures, warm-started from the point before it; columns run in parallel (rayon).
//!
//! With `base.solver` collocation a column is continued ([`equilibria_continued`]): each
//! point is Newton at the kept degree from the cubic in P through the last two solutions and
//! their tangents, one step a point on the bench's grid; a point it does not solve is solved
//! cold, and one collocation does not solve at all is shot, as [`equilibrium`] does. With
//! shooting only the previous point's pole stretch is carried. The bench's 41 × 41 sweep at
//! tolerance 1e-6 (2 threads) takes 112 M instructions collocated (283 M with a cold
//! collocation per point, 897 M shot), with the worst volume error 1.3e-9 against 6.0e-7
//! shot. The sweep still follows `base.solver` (it does not switch a shot scene to
//! collocation: a shot sweep stays the cross-check of a collocated one, docs/scene.md).

use rayon::prelude::*;

use crate::error::SolverError;
use crate::method::Method;
use crate::rules::Input;
use hmem_physics::Magnet;

use crate::collocation::Discretisation;
use crate::problem::{Control, Problem, equilibria_continued, equilibrium, equilibrium_paper};

/// The scalars of one equilibrium of a sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepState {
    pub pole_stretch: f64,
    pub pole_height: f64,
    pub volume: f64,
}

/// One point of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    pub pressure: f64,
    pub coupling: f64,
    pub state: Result<SweepState, SolverError>,
}

/// Solves `base` at every (pressure, coupling) of the grid, with `base.magnet`'s model (or
/// none when `base.magnet` is `None`, in which case `couplings` must be `[0.0]`). Points come
/// back coupling-major: index `j * pressures.len() + i` holds `(pressures[i], couplings[j])`.
/// A failed point (e.g. above its limit pressure) carries its error; the rest still run.
pub fn sweep(
    base: &Problem,
    pressures: &[f64],
    couplings: &[f64],
    method: Method,
) -> Result<Vec<SweepPoint>, SolverError> {
    if base.magnet.is_none() && couplings.iter().any(|&c| c != 0.0) {
        return Err(SolverError::InvalidInput {
            input: Input::Coupling,
            message: "a sweep over couplings needs a magnet model in the base problem".into(),
        });
    }
    let columns: Vec<Vec<SweepPoint>> = couplings
        .par_iter()
        .map(|&coupling| column(base, pressures, coupling, method))
        .collect();
    Ok(columns.into_iter().flatten().collect())
}

fn column(base: &Problem, pressures: &[f64], coupling: f64, method: Method) -> Vec<SweepPoint> {
    let mut problem = Problem {
        output_points: 0,
        magnet: base.magnet.map(|m| Magnet { coupling, ..m }),
        ..base.clone()
    };
    if method == Method::Adaptive && problem.solver == Discretisation::Collocation {
        let (states, _) = equilibria_continued(&problem, pressures);
        return states
            .into_iter()
            .zip(pressures)
            .map(|(eq, &pressure)| SweepPoint {
                pressure,
                coupling,
                state: eq.map(|eq| SweepState {
                    pole_stretch: eq.pole_stretch,
                    pole_height: eq.pole_height,
                    volume: eq.volume,
                }),
            })
            .collect();
    }
    let mut hint = None;
    pressures
        .iter()
        .map(|&pressure| {
            problem.control = Control::Pressure(pressure);
            let state = match method {
                Method::Adaptive => equilibrium(&problem, hint),
                // The secant iteration has no safeguard, so the previous point's λ0 is a
                // worse start than the spherical-cap guess at low pressure.
                Method::Paper { radial_steps, .. } => {
                    equilibrium_paper(&problem, radial_steps, None)
                }
            }
            .map(|eq| SweepState {
                pole_stretch: eq.pole_stretch,
                pole_height: eq.pole_height,
                volume: eq.volume,
            });
            // ±P share a pole stretch (mirror images), so any solved point is a warm start.
            hint = state.as_ref().ok().map(|s| s.pole_stretch);
            SweepPoint {
                pressure,
                coupling,
                state,
            }
        })
        .collect()
}
