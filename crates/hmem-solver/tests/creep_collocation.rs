//! Creep histories with their stage equilibria and folds collocated (`"solver":
//! "collocation"`, docs/model.md §5) against the same histories shot: every recorded row
//! (pole height, volume, limit pressure at its time) and the instability time agree to the
//! history's tolerance, on scenes without and with each magnet model, and under loading
//! programs.

mod common;

use common::{creep, with_magnet};
use hmem_physics::{Fibre, MagnetModel};
use hmem_solver::{Discretisation, History, HistorySpec, Problem, Program, history};
use proptest::prelude::*;

fn both(problem: &Problem, spec: &HistorySpec) -> (History, History) {
    let run = |solver| {
        let p = Problem {
            solver,
            ..problem.clone()
        };
        history(&p, spec, &mut |_| {}).unwrap_or_else(|e| panic!("{solver:?}: {e}"))
    };
    (
        run(Discretisation::Shooting),
        run(Discretisation::Collocation),
    )
}

/// The collocated history against the shot one: the final state and the instability to the
/// tolerance, and every row of the collocated history against the shot one's at the times
/// both record (the step sequences may differ).
fn agree(name: &str, problem: &Problem, spec: &HistorySpec) -> (History, History) {
    let (shot, col) = both(problem, spec);
    let tol = problem.tolerance;
    let close = |what: &str, c: f64, s: f64| {
        assert!(
            (c - s).abs() <= tol * s.abs().max(1e-3),
            "{name} {what}: collocation {c} vs shooting {s} (tol {tol})"
        );
    };
    match (&shot.instability, &col.instability) {
        // Each locates t_c to tol · t_c (`creep/fold_watch.rs`: the fit of t(σ), else
        // Brent's method), so they agree to twice that.
        (Some(s), Some(c)) => assert!(
            (c.time - s.time).abs() <= 2.0 * tol * s.time,
            "{name} t_c: collocation {} vs shooting {} (tol {tol})",
            c.time,
            s.time
        ),
        (None, None) => {}
        (s, c) => panic!("{name}: shooting {s:?}, collocation {c:?}"),
    }
    let (s, c) = (shot.final_point().unwrap(), col.final_point().unwrap());
    close("final time", c.time, s.time);
    close("final pole height", c.pole_height, s.pole_height);
    close("final volume", c.volume, s.volume);
    let mut matched = 0;
    for c in &col.points {
        if let Some(s) = shot.points.iter().find(|s| s.time == c.time) {
            close(
                &format!("pole height at t = {}", c.time),
                c.pole_height,
                s.pole_height,
            );
            if let (Some(cl), Some(sl)) = (c.limit_pressure, s.limit_pressure) {
                close(&format!("limit pressure at t = {}", c.time), cl, sl);
            }
            matched += 1;
        }
    }
    // At least t = 0 and the end (or t_c's fold row) are common.
    assert!(matched >= 2, "{name}: {matched} common rows");
    for (sc, ss) in col.snapshots.iter().zip(&shot.snapshots) {
        for (i, (zc, zs)) in sc.fields.z.iter().zip(&ss.fields.z).enumerate() {
            assert!(
                (zc - zs).abs() <= tol * ss.pole_height.abs(),
                "{name} snapshot z[{i}]: {zc} vs {zs}"
            );
        }
    }
    (shot, col)
}

#[test]
fn creep_under_constant_pressure_agrees_with_shooting() {
    let (problem, spec) = creep(0.9, 40.0, 1e-6);
    agree("P = 0.9", &problem, &spec);
    let (problem, spec) = creep(0.8, 20.0, 1e-8);
    agree("P = 0.8, tol 1e-8", &problem, &spec);
}

#[test]
fn instability_time_agrees_with_shooting() {
    let (problem, spec) = creep(1.0, 40.0, 1e-6);
    let (shot, col) = agree("P = 1.0", &problem, &spec);
    // The paper's scene: t_c = 12.75 (fixtures/scenes/creep_p10.json).
    let tc = col.instability.as_ref().unwrap().time;
    assert!((tc - 12.75).abs() < 0.01, "{tc}");
    assert!(shot.instability.is_some());
}

#[test]
fn magnetic_creep_agrees_with_shooting() {
    for (model, coupling, fibre) in [
        (MagnetModel::Qu2024, 0.1, Fibre::Free),
        (MagnetModel::Zhao2019, 0.1, Fibre::Free),
        (MagnetModel::Zhao2019, 0.1, Fibre::Normal),
        (MagnetModel::Yan2023, -0.1, Fibre::Free),
        (MagnetModel::Yan2023, -0.1, Fibre::Normal),
    ] {
        let (problem, spec) = creep(0.8, 10.0, 1e-6);
        let mut problem = with_magnet(problem, model, coupling);
        if let Some(m) = problem.magnet.as_mut() {
            m.fibre = fibre;
        }
        agree(&format!("{model:?} {coupling} {fibre:?}"), &problem, &spec);
    }
}

#[test]
fn loading_programs_agree_with_shooting() {
    let (mut problem, mut spec) = creep(0.5, 8.0, 1e-6);
    problem.prestretch = 1.1;
    spec.pressure = Program::new(vec![(0.0, 0.5), (3.0, 0.9), (8.0, 0.9)]).unwrap();
    agree("pressure ramp", &problem, &spec);
}

/// The convergence of `tests/creep.rs` with collocated stages: the pole height of P = 0.8
/// and t_c of P = 1.0 against a 1e-10 history within the tolerance, from 1e-4 to 1e-8 (a
/// chord that stopped on a carried rate once accepted a stage 1.6e-4 off at 1e-4).
#[test]
fn collocated_histories_converge_with_the_tolerance() {
    let collocated = |p: f64, end: f64, tol: f64| {
        let (mut pr, sp) = creep(p, end, tol);
        pr.solver = Discretisation::Collocation;
        history(&pr, &sp, &mut |_| {}).unwrap()
    };
    let reference = collocated(0.8, 10.0, 1e-10)
        .final_point()
        .unwrap()
        .pole_height;
    let tc_ref = collocated(1.0, 40.0, 1e-10).instability.unwrap().time;
    assert!((tc_ref - 12.7467).abs() < 1e-3, "t_c = {tc_ref}");
    // Every decade: t_c is 2.2 times as sensitive to the state as the limit pressure is
    // (docs/model.md §6, "The condition of t_c"); with steps held to the tolerance alone it
    // erred by 1.16 tolerances at 1e-7.
    for tol in [1e-4, 1e-5, 1e-6, 1e-7, 1e-8] {
        let h = collocated(0.8, 10.0, tol)
            .final_point()
            .unwrap()
            .pole_height;
        let e = (h - reference).abs() / reference;
        assert!(e < tol, "pole height error {e} at tolerance {tol}");
        let tc = collocated(1.0, 40.0, tol).instability.unwrap().time;
        let et = (tc - tc_ref).abs() / tc_ref;
        assert!(et < tol, "t_c error {et} at tolerance {tol}");
    }
}

/// Stiff relaxation under a collocated solver: 20 branches over six decades to t = 1e6 relax
/// to the spring alone, at shooting's cost (`tests/creep.rs` bounds it by 3000 equilibria):
/// the stiff method's stretches shoot (docs/model.md §5; collocated throughout they took
/// 18201 equilibria, the stages' tails stalling at degree 121).
#[test]
fn stiff_collocated_history_relaxes_to_the_spring_alone() {
    use hmem_physics::{Material, MaxwellBranch};
    let spread: Vec<MaxwellBranch> = (0..20)
        .map(|i| MaxwellBranch {
            fraction: 0.025,
            relaxation_time: 10f64.powf(-3.0 + 6.0 * i as f64 / 19.0),
        })
        .collect();
    let tol = 1e-8;
    let (mut problem, mut spec) = creep(0.6, 1e6, tol);
    problem.material = Material::with_branches(spread).unwrap();
    problem.solver = Discretisation::Collocation;
    spec.outputs = vec![1e6];
    let h = history(&problem, &spec, &mut |_| {}).unwrap();
    let mut relaxed = problem.clone();
    relaxed.material = problem.material.relaxed();
    let spring = hmem_solver::solve(&relaxed).unwrap().equilibrium;
    let last = h.final_point().unwrap();
    assert!((last.pole_height - spring.pole_height).abs() < 10.0 * tol * spring.pole_height);
    assert!(h.stats.equilibria <= 3000, "{:?}", h.stats);
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 12,
        rng_seed: proptest::test_runner::RngSeed::Fixed(14),
        ..ProptestConfig::default()
    })]

    /// Random histories that are not stiff (one or two branches, τ from 0.1 to 10, to
    /// t = 20), with or without a magnet, below and above the long-time limit pressure:
    /// collocated and shot, they agree as `agree` asks (the fixed seed's 12 cases: four end
    /// in an instability, eight magnetic, tolerances 4e-5 to 1.5e-8).
    #[test]
    fn random_histories_agree_with_shooting(
        p in 0.2f64..1.4,
        k in 1.0f64..1.3,
        branches in prop::collection::vec((0.1f64..0.45, -1.0f64..1.0), 1..=2),
        magnet in prop_oneof![
            Just(None),
            (prop_oneof![
                Just(MagnetModel::Qu2024),
                Just(MagnetModel::Zhao2019),
                Just(MagnetModel::Yan2023)
            ], -0.1f64..0.1).prop_map(Some),
        ],
        tol_exponent in 4.0f64..8.0,
    ) {
        use hmem_physics::{Material, MaxwellBranch};
        let tol = 10f64.powf(-tol_exponent);
        let (mut problem, spec) = creep(p / k, 20.0, tol);
        problem.prestretch = k;
        problem.material = Material::with_branches(
            branches
                .iter()
                .map(|&(fraction, log_tau)| MaxwellBranch {
                    fraction,
                    relaxation_time: 10f64.powf(log_tau),
                })
                .collect(),
        )
        .unwrap();
        if let Some((model, coupling)) = magnet {
            problem = with_magnet(problem, model, coupling);
        }
        let shot = history(&Problem { solver: Discretisation::Shooting, ..problem.clone() }, &spec, &mut |_| {});
        prop_assume!(shot.is_ok(), "no history to compare: {:?}", shot.err());
        agree(&format!("{problem:?}"), &problem, &spec);
    }
}
