//! Property test: every valid scene returns a result or a typed error (never a panic, a
//! hang or a NaN in a result).

mod common;

use hmem_physics::{MagnetModel, Material, MaxwellBranch};
use hmem_solver::{Control, HistorySpec, Magnet, Method, Problem, Program, history, solve};
use proptest::prelude::*;

fn problem() -> impl Strategy<Value = Problem> {
    (
        1.0..1.5f64,
        0.0..2.5f64,
        0.0..0.95f64,
        prop::option::of((0..3usize, -0.8..0.8f64)),
        -9.0..-3.0f64,
    )
        .prop_map(|(k, p, fraction, magnet, log_tol)| Problem {
            wrinkling: Default::default(),
            solver: Default::default(),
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
            magnet: magnet.map(|(m, coupling)| Magnet::new(MagnetModel::ALL[m], coupling)),
            tolerance: 10f64.powf(log_tol),
            output_points: 21,
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn equilibria_return_a_result_or_a_typed_error(p in problem()) {
        match solve(&p) {
            Ok(r) => {
                prop_assert!(r.equilibrium.pole_height.is_finite());
                prop_assert!(r.limit.pressure.is_finite() && r.error_estimate.is_finite());
                prop_assert!(r.equilibrium.fields.sigma2.iter().all(|s| s.is_finite()));
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    #[test]
    fn histories_return_a_result_or_a_typed_error(mut p in problem(), end in 0.5..5.0f64) {
        p.tolerance = p.tolerance.max(1e-6);
        let Control::Pressure(pressure) = p.control else { unreachable!() };
        let spec = HistorySpec {
            end,
            outputs: vec![end],
            pressure: Program::constant(pressure),
            coupling: None,
            method: Method::Adaptive,
        };
        match history(&p, &spec, &mut |_| {}) {
            Ok(h) => {
                for pt in &h.points {
                    prop_assert!(pt.pole_height.is_finite() && pt.limit_pressure.is_some_and(f64::is_finite));
                }
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}
