//! Tests of the default method's internals: how the collocated stages of a history are
//! solved (chord iterations on a kept factorisation, fresh solves, shots).

use super::*;
use crate::method::Method;
use crate::program::Program;
use crate::shooting::uniform_grid;
use hmem_physics::{Material, MaxwellBranch, NoField, Wrinkling};

/// One branch (fraction 0.5, relaxation time `tau`) under constant `p` to `end`, collocated
/// with `integrator`: the history and the work of its collocated stages.
fn collocated_run(
    tau: f64,
    p: f64,
    end: f64,
    tol: f64,
    integrator: Integrator,
) -> (History, ChordStats) {
    let m = Material::with_branches(vec![MaxwellBranch {
        fraction: 0.5,
        relaxation_time: tau,
    }])
    .unwrap();
    let spec = HistorySpec {
        end,
        outputs: vec![],
        pressure: Program::constant(p),
        coupling: None,
        method: Method::Adaptive,
    };
    let grid = uniform_grid(21);
    let problem = HistoryProblem {
        prestretch: 1.0,
        material: &m,
        magnet: NoField,
        wrinkling: Wrinkling::Flagged,
        spec: &spec,
    };
    let method = Adaptive::new(problem, tol, &grid)
        .with_solver(Discretisation::Collocation)
        .with_integrator(integrator);
    let h = method
        .run(&mut |_| std::ops::ControlFlow::Continue(()))
        .unwrap();
    (h, method.chord_stats())
}

fn collocated(p: f64, tol: f64) -> (History, ChordStats) {
    collocated_run(1.0, p, 40.0, tol, Integrator::Automatic)
}

/// Away from the fold every stage is a chord iteration on a kept factorisation (a fresh
/// solve only at t = 0 and where the degree must grow), at most four iterations a stage on
/// average (3.5 at 1e-6; an observation of the last stage itself takes none), and every
/// fold after the first comes from the last one by the extended system.
#[test]
fn stages_are_chord_iterations_and_folds_follow_the_last() {
    let (h, s) = collocated(0.9, 1e-6);
    eprintln!("P = 0.9: {s:?}, {:?}", h.stats);
    assert_eq!(s.shot, 0, "{s:?}");
    assert_eq!(h.stats.collocated, h.stats.equilibria, "{:?}", h.stats);
    assert_eq!(s.folds_shot, 0, "{s:?}");
    assert!(s.fresh <= 3, "{s:?}");
    assert!(s.folds_scanned <= 1, "{s:?}");
    assert!(s.iterations <= 4 * s.stages, "{s:?}");
    // Up to the fold: stages within reach of t_c may find no stable state and shoot, which
    // says why (the fold within the step).
    let (h, s) = collocated(1.0, 1e-6);
    eprintln!("P = 1.0: {s:?}, {:?}", h.stats);
    assert!(h.instability.is_some());
    assert_eq!(s.folds_shot, 0, "{s:?}");
}

/// The stiff method's stages, observations and folds shoot whatever the solver: only the
/// t = 0 solves (the choice of the creep nodes) are collocated.
#[test]
fn the_stiff_method_shoots() {
    let (h, s) = collocated_run(1e-6, 0.6, 10.0, 1e-6, Integrator::Implicit);
    eprintln!("{s:?}, {:?}", h.stats);
    assert!(h.stats.implicit_steps > 5, "{:?}", h.stats);
    assert!(h.stats.equilibria > 100, "{:?}", h.stats);
    assert!(s.stages + s.fresh <= 4 && s.folds_near == 0, "{s:?}");
    assert!(h.stats.collocated <= 4, "{:?}", h.stats);
}
