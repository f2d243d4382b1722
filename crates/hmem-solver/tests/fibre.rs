//! The free fibre in the solver (docs/model.md §3, "The free fibre"): the `zhao2019`
//! closed form at the level of a whole equilibrium, `qu2024` blind to the fibre, the fibre
//! tilt and the dashpot shear in the outputs, and the hard cases (m = ±0.5, with and without
//! creep) ending in a result or a typed error.

mod common;

use common::{constant_pressure, hyper, viscous, with_magnet};
use hmem_physics::{Fibre, MagnetModel};
use hmem_solver::{ErrorKind, HistorySpec, Problem, history, solve};

fn fibre(mut p: Problem, f: Fibre) -> Problem {
    if let Some(m) = p.magnet.as_mut() {
        m.fibre = f;
    }
    p
}

fn creep(p: Problem, end: f64) -> (Problem, HistorySpec) {
    let Problem { control, .. } = p;
    let pressure = match control {
        hmem_solver::Control::Pressure(x) => x,
        hmem_solver::Control::PoleStretch(_) => unreachable!("the tests give a pressure"),
    };
    let spec = constant_pressure(pressure, end);
    (
        Problem {
            material: viscous(),
            ..p
        },
        spec,
    )
}

#[test]
fn qu2024_does_not_see_the_fibre() {
    let base = with_magnet(hyper(1.0, 0.6, 1e-8), MagnetModel::Qu2024, 0.3);
    let free = solve(&fibre(base.clone(), Fibre::Free)).unwrap();
    let normal = solve(&fibre(base, Fibre::Normal)).unwrap();
    assert_eq!(free.equilibrium, normal.equilibrium);
    assert!(free.equilibrium.fields.fibre_tilt.is_empty());
}

#[test]
fn the_free_fibre_tilts_toward_the_field_and_raises_the_dome() {
    for model in [MagnetModel::Zhao2019, MagnetModel::Yan2023] {
        for m in [-0.1, 0.1] {
            let base = with_magnet(hyper(1.0, 0.6, 1e-8), model, m);
            let free = solve(&fibre(base.clone(), Fibre::Free))
                .unwrap()
                .equilibrium;
            let normal = solve(&fibre(base, Fibre::Normal)).unwrap().equilibrium;
            // Lower energy for either sign of m: the membrane inflates a little more.
            assert!(free.pole_height > normal.pole_height, "{model} {m}");
            let f = &free.fields;
            assert_eq!(f.fibre_tilt.len(), f.radius.len());
            // No tilt at the pole (φ = 0); elsewhere tan β = γ/λ3 with γ ∝ m sin φ for zhao2019.
            assert_eq!(f.fibre_tilt[0], 0.0);
            if model == MagnetModel::Zhao2019 {
                for j in 1..f.radius.len() {
                    let want = (m * f.phi[j].sin() / f.lambda3[j]).atan();
                    assert!((f.fibre_tilt[j] - want).abs() < 1e-12, "{m} at {j}");
                }
            }
            assert!(f.columns().iter().any(|(n, _)| n == "fibre_tilt"));
        }
    }
}

#[test]
fn the_dashpot_shear_is_an_output_and_starts_at_zero() {
    let base = with_magnet(hyper(1.0, 0.6, 1e-6), MagnetModel::Yan2023, 0.1);
    let (p, spec) = creep(base, 5.0);
    let h = history(&p, &spec, &mut |_| {}).unwrap();
    assert_eq!(h.pole_xi_names, ["xi1_0", "xi2_0", "shear_0"]);
    let snapshot = &h.snapshots[0].fields;
    let shear = snapshot
        .columns()
        .into_iter()
        .find(|(n, _)| n == "shear_0")
        .map(|(_, v)| v.to_vec())
        .unwrap();
    // Zero at the pole (it turns with the meridian), non-zero where the fibre is tilted.
    assert_eq!(shear[0], 0.0);
    assert!(shear.iter().any(|s| s.abs() > 1e-4), "{shear:?}");
    assert!(h.points.iter().all(|q| q.pole_xi[2] == 0.0));
}

/// m = ±0.5 for both rotating models, free and normal fibre, with and without creep: each
/// ends with a result or an error that says the membrane has no equilibrium or tension state
/// (never "did not converge").
#[test]
fn strong_fields_end_in_a_result_or_a_typed_error() {
    for model in [MagnetModel::Zhao2019, MagnetModel::Yan2023] {
        for m in [-0.5, 0.5] {
            for f in [Fibre::Free, Fibre::Normal] {
                let base = fibre(with_magnet(hyper(1.0, 0.6, 1e-6), model, m), f);
                match solve(&base) {
                    Ok(r) => assert!(r.equilibrium.pole_height.is_finite()),
                    Err(e) => assert_ne!(e.kind(), ErrorKind::NotConverged, "{model} {m}: {e}"),
                }
                let (p, spec) = creep(base, 10.0);
                match history(&p, &spec, &mut |_| {}) {
                    Ok(h) => assert!(h.points.iter().all(|q| q.pole_height.is_finite())),
                    Err(e) => assert_ne!(e.kind(), ErrorKind::NotConverged, "{model} {m}: {e}"),
                }
            }
        }
    }
}
