//! Creep histories with their stage equilibria and folds collocated (`"solver":
//! "collocation"`, docs/model.md §5) against the same histories shot: every recorded row
//! (pole height, volume, limit pressure at its time) and the instability time agree to the
//! history's tolerance, on scenes without and with each magnet model, and under loading
//! programs.

mod common;

use common::{hyper, viscous, with_magnet};
use hmem_physics::{Fibre, MagnetModel};
use hmem_solver::{Discretisation, History, HistorySpec, Method, Problem, Program, history};

fn creep(p: f64, end: f64, tol: f64) -> (Problem, HistorySpec) {
    let mut problem = hyper(1.0, p, tol);
    problem.material = viscous();
    problem.output_points = 41;
    let spec = HistorySpec {
        end,
        outputs: vec![end],
        pressure: Program::constant(p),
        coupling: None,
        method: Method::Adaptive,
    };
    (problem, spec)
}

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
        // Each locates t_c by Brent's method to tol · t_c (`creep/fold_watch.rs`), so they
        // agree to twice that.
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
