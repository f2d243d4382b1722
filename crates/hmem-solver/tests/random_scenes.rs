//! Property test of the whole domain: random scenes across every accepted range, the
//! extremes included (relaxation times down to 1e-9, histories to t = 1e9, pressures down to
//! 1e-300, pre-stretches up to 10³, every magnet model at the extremes of its coupling and
//! fibre, loading programs of the pressure and the coupling, both wrinkling modes, both
//! discretisations), each ending with a result or a typed error within a bound on the work
//! counted in time steps (histories) and right-hand-side evaluations (t = 0 solves), with no
//! NaN in any output or message. A root finder that does not converge (the "bug" class, exit
//! status 1) is a failure too.

use std::ops::ControlFlow;

use hmem_physics::{Fibre, MagnetModel, Material, MaxwellBranch, Wrinkling};
use hmem_solver::{
    Control, Discretisation, Equilibrium, ErrorKind, HistorySpec, Magnet, Method, Problem, Program,
    SolverError, history_until, solve,
};
use proptest::prelude::*;

/// The work a t = 0 solve may take (right-hand-side evaluations of its shots, the error
/// estimate's second resolution included): the reference scenes take 10⁴–10⁵.
const MAX_RHS_EVALS: usize = 5_000_000;

/// The time steps a history may attempt at tolerances of 1e-8 and above (each solves up to
/// 46 equilibria, a stiff step of eight sequences under a moving load, and up to 3 per node
/// more where the stiff method renews its model): the stiff reference scenes take under
/// 200, the 20 branches over six decades of τ about 150.
const MAX_ATTEMPTS: usize = 400;

/// The attempts a history at tolerance `tol` may take: [`MAX_ATTEMPTS`] from 1e-8 up, and
/// below it more by (1e-8/tol)^(1/5). Where a history is accuracy-limited (a relaxation
/// transient, the approach to a loss of equilibrium) a method whose error estimate is
/// O(h^p) takes steps of h ∝ tol^(1/p), so their number grows like tol^(-1/p); p = 5 is
/// the lowest order in use (the explicit pair's estimate; the stiff method's is 6). Steps
/// held by stability rather than accuracy do not grow so, and get no allowance: 2180 at
/// tolerance 2e-12.
fn max_attempts(tol: f64) -> usize {
    (MAX_ATTEMPTS as f64 * (1e-8 / tol).powf(0.2).max(1.0)).round() as usize
}

/// The cases are drawn from a fixed seed, so that CI runs the same scenes every time (a
/// failure found elsewhere goes into the regressions file beside this test).
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(16),
        ..ProptestConfig::default()
    }
}

/// A number 10^u for u in `range`.
fn log_uniform(range: std::ops::Range<f64>) -> impl Strategy<Value = f64> {
    range.prop_map(|u| 10f64.powf(u))
}

/// A coupling at the extremes its model accepts as often as inside them: qu2024 from the
/// convexity floor −`floor` up, zhao2019 and yan2023 at any sign up to magnitude 10.
fn coupling(model: MagnetModel, floor: f64) -> BoxedStrategy<f64> {
    match model {
        MagnetModel::Qu2024 => {
            prop_oneof![Just(-floor), -floor..2.0f64, log_uniform(-3.0..1.0),].boxed()
        }
        _ => prop_oneof![
            Just(10.0),
            Just(-10.0),
            -1.0..1.0f64,
            (log_uniform(-3.0..1.0), any::<bool>()).prop_map(|(m, s)| if s { m } else { -m }),
        ]
        .boxed(),
    }
}

fn magnet(floor: f64) -> BoxedStrategy<Option<Magnet>> {
    prop_oneof![
        Just(None),
        (0..3usize, prop::bool::ANY).prop_flat_map(move |(m, normal)| {
            let model = MagnetModel::ALL[m];
            coupling(model, floor).prop_map(move |c| {
                let mut magnet = Magnet::new(model, c);
                magnet.fibre = if normal { Fibre::Normal } else { Fibre::Free };
                Some(magnet)
            })
        })
    ]
    .boxed()
}

/// The t = 0 problems: k from 1 to 10³, P from 1e-300 to beyond the limit (or a pole
/// stretch just above k to far past the fold), tolerances 1e-14 to 0.1.
fn problem() -> impl Strategy<Value = Problem> {
    (
        prop_oneof![Just(1.0), log_uniform(0.0..3.0)],
        prop_oneof![
            log_uniform(-300.0..0.5).prop_map(Control::Pressure),
            (-2.0..0.4f64).prop_map(Control::Pressure),
            log_uniform(-15.0..0.5).prop_map(|e| Control::PoleStretch(1.0 + e)),
        ],
        magnet(1.0),
        log_uniform(-14.0..-1.0),
        prop::bool::ANY,
        prop::bool::ANY,
    )
        .prop_map(|(k, control, magnet, tolerance, relaxed, collocation)| {
            // Pressures and pole stretches scale with the pre-stretch: P ~ 1/k at the fold.
            let control = match control {
                Control::Pressure(p) => Control::Pressure(p / k),
                Control::PoleStretch(l) => Control::PoleStretch(k * l),
            };
            Problem {
                prestretch: k,
                control,
                material: Material::hyperelastic(),
                magnet,
                tolerance,
                output_points: 21,
                wrinkling: if relaxed {
                    Wrinkling::Relaxed
                } else {
                    Wrinkling::Flagged
                },
                solver: if collocation {
                    Discretisation::Collocation
                } else {
                    Discretisation::Shooting
                },
            }
        })
}

/// Every number of an equilibrium is finite.
fn finite(eq: &Equilibrium) -> Result<(), TestCaseError> {
    prop_assert!(
        [eq.pressure, eq.pole_stretch, eq.pole_height, eq.volume]
            .iter()
            .all(|x| x.is_finite()),
        "{eq:?}"
    );
    for (name, column) in eq.fields.columns() {
        prop_assert!(column.iter().all(|x| x.is_finite()), "{name}: {column:?}");
    }
    Ok(())
}

/// A typed error with a message that quotes no NaN, and not a root finder that failed where
/// a solution should exist.
fn typed(e: &SolverError) -> Result<(), TestCaseError> {
    let text = e.to_string();
    prop_assert!(!text.is_empty());
    prop_assert!(!text.contains("NaN") && !text.contains("inf"), "{text}");
    prop_assert!(e.kind() != ErrorKind::NotConverged, "{text}");
    Ok(())
}

proptest! {
    #![proptest_config(config(96))]

    #[test]
    fn equilibria_return_a_result_or_a_typed_error(p in problem()) {
        let solved = solve(&p);
        match solved {
            Ok(r) => {
                finite(&r.equilibrium)?;
                prop_assert!(r.limit.pressure.is_finite() && r.error_estimate.is_finite());
                prop_assert!(r.stats.rhs_evals <= MAX_RHS_EVALS, "{:?}", r.stats);
            }
            Err(e) => typed(&e)?,
        }
    }
}

/// The Maxwell branches of a history: 1 to 3, relaxation times from 1e-9 to 10³, fractions
/// summing to at most 0.95.
fn branches() -> impl Strategy<Value = Vec<MaxwellBranch>> {
    prop::collection::vec((log_uniform(-9.0..3.0), 0.05..1.0f64), 1..4).prop_map(|b| {
        let total: f64 = b.iter().map(|(_, f)| f).sum();
        let scale = 0.95 / total.max(0.95);
        b.into_iter()
            .map(|(relaxation_time, f)| MaxwellBranch {
                fraction: f * scale,
                relaxation_time,
            })
            .collect()
    })
}

/// A constant or a two-point program of values drawn by `value`, over [0, end].
fn program(value: BoxedStrategy<f64>, end: f64) -> BoxedStrategy<Program> {
    prop_oneof![
        value.clone().prop_map(Program::constant),
        (value.clone(), value, 0.0..1.0f64).prop_map(move |(a, b, at)| {
            Program::new(vec![(0.0, a), ((0.1 + 0.9 * at) * end, b)]).unwrap()
        }),
    ]
    .boxed()
}

/// Histories: the branches above, ends from 1e-3 to 1e9, pressures from 0 (and 1e-6, the
/// least a membrane slack when flat accepts) to beyond the limit, programs of the pressure
/// and the coupling, tolerances 1e-12 to 1e-3.
fn creep() -> impl Strategy<Value = (Problem, HistorySpec)> {
    (branches(), log_uniform(-3.0..9.0), log_uniform(-12.0..-3.0))
        .prop_flat_map(|(branches, end, tolerance)| {
            let material = Material::with_branches(branches).unwrap();
            let ga = material.spring_modulus();
            let pressure = prop_oneof![Just(0.0), Just(1e-6), log_uniform(-6.0..0.35)].boxed();
            (
                Just(material),
                Just(end),
                Just(tolerance),
                program(pressure, end),
                prop_oneof![Just(1.0), log_uniform(0.0..1.0)],
                magnet(ga),
                prop::bool::ANY,
            )
        })
        .prop_flat_map(|(material, end, tolerance, pressure, k, magnet, relaxed)| {
            let ga = material.spring_modulus();
            let coupling = match magnet {
                Some(m) => program(coupling(m.model, ga), end).prop_map(Some).boxed(),
                None => Just(None).boxed(),
            };
            (
                Just((material, end, tolerance, pressure, k, magnet, relaxed)),
                prop_oneof![Just(None), coupling],
            )
        })
        .prop_map(
            |((material, end, tolerance, pressure, k, magnet, relaxed), coupling)| {
                let p0 = pressure.value(0.0);
                let problem = Problem {
                    prestretch: k,
                    control: Control::Pressure(p0),
                    material,
                    magnet: magnet.map(|m| Magnet {
                        coupling: coupling.as_ref().map_or(m.coupling, |c| c.value(0.0)),
                        ..m
                    }),
                    tolerance,
                    output_points: 11,
                    wrinkling: if relaxed {
                        Wrinkling::Relaxed
                    } else {
                        Wrinkling::Flagged
                    },
                    // The scenes' default: stages collocated, stiff stretches shot.
                    solver: Discretisation::Collocation,
                };
                let spec = HistorySpec {
                    end,
                    outputs: vec![end],
                    pressure,
                    coupling: coupling.filter(|_| magnet.is_some()),
                    method: Method::Adaptive,
                };
                (problem, spec)
            },
        )
}

proptest! {
    #![proptest_config(config(32))]

    /// The bound is [`max_attempts`], with its derivation. Cases the regressions file keeps:
    /// a zhao2019 coupling ramp through 2.05 (k = 1.895, τ = 2.4e-9, tolerance 2e-12),
    /// whose stiff steps alternated rejected and accepted until the linear model was renewed
    /// as often as it goes stale (1080 attempts, was 8098; docs/model.md §5, "How long a
    /// model serves"); an opposing yan2023 free fibre (coupling −10, P = 0 at t = 0) whose
    /// flat state has no minimum over the fibre shear, a typed stall rather than an
    /// instability at t = 2e-11; and a branch of τ = 3.4e-5 under a pressure ramp to the
    /// fold (k = 1.82, tolerance 5.6e-11), which took 1575 stiff steps of six sequences with
    /// n_j = j against a bound of 1130 and takes 246 of eight with Bulirsch's sequence
    /// (docs/model.md §5, "Stiff relaxation"; `creep/switch.rs` tries the stiff method where
    /// a fast branch holds the explicit pair by its accuracy).
    #[test]
    fn histories_return_a_result_or_a_typed_error((p, spec) in creep()) {
        let (mut attempts, bound) = (0, max_attempts(p.tolerance));
        let mut bounded = |_: f64| {
            attempts += 1;
            if attempts > bound { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
        };
        let got = history_until(&p, &spec, &mut bounded);
        match got {
            Ok(h) => {
                for pt in &h.points {
                    prop_assert!(
                        [pt.time, pt.pressure, pt.pole_stretch, pt.pole_height, pt.volume]
                            .iter()
                            .all(|x| x.is_finite())
                            && pt.limit_pressure.is_some_and(f64::is_finite)
                            && pt.min_dissipation_rate.is_some_and(f64::is_finite),
                        "{pt:?}"
                    );
                }
                for eq in &h.snapshots {
                    finite(eq)?;
                }
                if let Some(state) = h.instability.as_ref().and_then(|i| i.state.as_ref()) {
                    finite(state)?;
                }
                let last = h.final_point().map(|p| p.time);
                prop_assert!(h.instability.is_some() || last == Some(spec.end), "{last:?}");
            }
            Err(SolverError::Interrupted { time }) => {
                prop_assert!(false, "more than {bound} attempts, at t = {time}");
            }
            Err(e) => typed(&e)?,
        }
    }
}
