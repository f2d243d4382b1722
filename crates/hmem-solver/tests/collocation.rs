//! Property test: on random scenes at t = 0 (pressure, pre-stretch, modulus fraction, magnet
//! model, coupling and fibre, tolerance) collocation is within the tolerance of a shooting
//! reference at 1e-11 on pole stretch, pole height and volume, or it fails with the same
//! `ErrorKind` as shooting at the scene's tolerance; and collocation alone (no fallback)
//! never returns a state shooting refuses. The limit pressure of the extended system is
//! shooting's to the tolerance on random scenes too.
//!
//! Shooting at the scene's tolerance is not asserted against the reference: it misses its
//! tolerance on some scenes (printed as `shooting off`): at 1e-3, qu2024 κ = 0.520 (normal
//! fibre), k = 1.022, P = 0.0955 gives a pole height 3.2 % off (collocation 6e-5); at
//! 3.2e-7, qu2024 κ = 0.726, k = 1.066, P = 0.095 gives 8.2e-7 (collocation 2e-9).

use hmem_physics::{Fibre, MagnetModel, Material, MaxwellBranch};
use hmem_solver::{
    Control, Discretisation, Magnet, Problem, equilibrium, equilibrium_collocated, limit_point,
    limit_point_collocated,
};
use proptest::prelude::*;

fn problem() -> impl Strategy<Value = Problem> {
    (
        1.0..1.5f64,
        0.0..2.5f64,
        0.0..0.95f64,
        prop::option::of((0..3usize, -0.8..0.8f64, prop::bool::ANY)),
        -9.0..-3.0f64,
    )
        .prop_map(|(k, p, fraction, magnet, log_tol)| Problem {
            wrinkling: Default::default(),
            solver: Discretisation::Shooting,
            prestretch: k,
            control: Control::Pressure(p),
            material: if fraction < 0.05 {
                Material::hyperelastic()
            } else {
                Material::with_branches(vec![MaxwellBranch {
                    fraction,
                    relaxation_time: 1.0,
                }])
                .unwrap()
            },
            magnet: magnet.map(|(m, coupling, free)| Magnet {
                model: MagnetModel::ALL[m],
                coupling,
                fibre: if free { Fibre::Free } else { Fibre::Normal },
            }),
            tolerance: 10f64.powf(log_tol),
            output_points: 0,
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn both_discretisations_agree_or_fail_alike(p in problem()) {
        let shot = equilibrium(&p, None);
        let keyed = equilibrium(&Problem { solver: Discretisation::Collocation, ..p.clone() }, None);
        let alone = equilibrium_collocated(&p);
        let tol = p.tolerance;
        match (&shot, &keyed) {
            (Ok(s), Ok(c)) => {
                // A pressure within the tolerance of the fold is a state at the scene's
                // tolerance and none at the reference's: the agreement below still holds.
                let reference = equilibrium(&Problem { tolerance: 1e-11, ..p.clone() }, None)
                    .unwrap_or_else(|_| s.clone());
                for (what, c, s, r) in [
                    ("pole stretch", c.pole_stretch, s.pole_stretch, reference.pole_stretch),
                    ("pole height", c.pole_height, s.pole_height, reference.pole_height),
                    ("volume", c.volume, s.volume, reference.volume),
                ] {
                    prop_assert!((c - r).abs() <= tol * r.abs(), "{what}: {c} vs reference {r}");

                    if (s - r).abs() > tol * r.abs() {
                        eprintln!("shooting off: {what} {s} vs reference {r} at tolerance {tol}: {p:?}");
                    }
                }
            }
            (Err(s), Err(c)) => prop_assert_eq!(s.kind(), c.kind()),
            _ => prop_assert!(false, "shooting {shot:?}, collocation {keyed:?}"),
        }
        if let Ok((c, _)) = &alone {
            prop_assert!(shot.is_ok(), "collocation alone {c:?}, shooting {shot:?}");
        }
        if let (Ok(_), Err(e)) = (&shot, &alone) {
            // Collocation fell back to shooting (1 % of 1500 cases): printed, not failed.
            eprintln!("collocation alone failed ({e}) where shooting solves: {p:?}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// On random scenes the limit pressure of the extended system (the scene key, with its
    /// fallback) is shooting's to the tolerance, or both fail alike; collocation alone fails
    /// only where it is printed (the fallback then shoots).
    #[test]
    fn limit_pressures_agree_or_fail_alike(p in problem()) {
        let shot = limit_point(&p);
        let keyed = limit_point(&Problem { solver: Discretisation::Collocation, ..p.clone() });
        match (&shot, &keyed) {
            (Ok(s), Ok(c)) => prop_assert!(
                (c.pressure - s.pressure).abs() <= p.tolerance * s.pressure,
                "limit pressure: collocation {} vs shooting {}", c.pressure, s.pressure
            ),
            (Err(s), Err(c)) => prop_assert_eq!(s.kind(), c.kind()),
            _ => prop_assert!(false, "shooting {shot:?}, collocation {keyed:?}"),
        }
        if let (Ok(_), Err(e)) = (&shot, limit_point_collocated(&p)) {
            eprintln!("collocation's limit point alone failed ({e}) where shooting solves: {p:?}");
        }
    }
}

/// Nearly flat membranes (k = 1, small P: strains of P^(2/3)) at loose tolerances: the
/// collocated pole height and volume are within the tolerance, relative to their own
/// (small) size, of a shot at 1e-11.
#[test]
fn nearly_flat_membranes_are_collocated_to_the_tolerance() {
    for p in [1e-4, 1e-3, 1e-2] {
        for tol in [1e-2, 1e-3, 1e-4, 1e-6, 1e-8] {
            let problem = Problem {
                wrinkling: Default::default(),
                solver: Discretisation::Collocation,
                prestretch: 1.0,
                control: Control::Pressure(p),
                material: Material::hyperelastic(),
                magnet: None,
                tolerance: tol,
                output_points: 21,
            };
            let reference = equilibrium(
                &Problem {
                    solver: Discretisation::Shooting,
                    tolerance: 1e-11,
                    ..problem.clone()
                },
                None,
            )
            .unwrap();
            let (got, _) = equilibrium_collocated(&problem).unwrap();
            for (name, x, want) in [
                ("pole height", got.pole_height, reference.pole_height),
                ("volume", got.volume, reference.volume),
            ] {
                let err = (x / want - 1.0).abs();
                assert!(
                    err <= tol,
                    "P = {p}, tol {tol}: {name} {x} vs {want} ({err:.1e} off)"
                );
            }
        }
    }
}
