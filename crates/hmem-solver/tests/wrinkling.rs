//! Tension-field theory in the solver (docs/model.md §6): the relaxed solution carries no
//! compression, has the lower potential energy, equals the flagged one where no zone exists,
//! and its zone boundaries converge; the hard cases (a mostly wrinkled membrane, zones that
//! appear and vanish in a history, a zone at the limit point, the rotating magnet models).

mod common;

use common::{hyper, viscous, with_magnet};
use hmem_physics::{
    MagnetModel, MagnetTerm, MagnetVisitor, Membrane, Stretch, Wrinkling, visit_magnet,
};
use hmem_solver::{
    Control, Equilibrium, ErrorKind, HistorySpec, Method, Problem, Program, history, solve,
};

fn relaxed(mut p: Problem) -> Problem {
    p.wrinkling = Wrinkling::Relaxed;
    p
}

/// `qu2024` at coupling κ and pressure P on `points` output points.
fn qu(kappa: f64, p: f64, tol: f64, points: usize) -> Problem {
    let mut problem = with_magnet(hyper(1.0, p, tol), MagnetModel::Qu2024, kappa);
    problem.output_points = points;
    problem
}

/// The potential Π = ∫ W R dR − P V of docs/model.md §4 (V = volume / 2π) of an equilibrium
/// of `problem` at t = 0, with W relaxed or not as the problem says (Simpson's rule on the
/// output grid, which must have an odd number of points).
fn potential(problem: &Problem, eq: &Equilibrium) -> f64 {
    struct Energy<'a>(&'a Problem, &'a Equilibrium);
    impl MagnetVisitor for Energy<'_> {
        type Output = Vec<f64>;
        fn visit<M: MagnetTerm>(self, term: M) -> Vec<f64> {
            let m = Membrane::new(self.0.material.clone(), term).with_wrinkling(self.0.wrinkling);
            let mut xi = vec![1.0; m.n_internal()];
            m.unrelaxed(&mut xi);
            let f = &self.1.fields;
            (0..f.radius.len())
                .map(|i| {
                    let s = Stretch::new(f.lambda1[i], f.lambda2[i], f.phi[i]);
                    m.energy(&s, &xi).w * f.radius[i]
                })
                .collect()
        }
    }
    let w = visit_magnet(problem.magnet, Energy(problem, eq));
    let n = w.len();
    assert!(n % 2 == 1);
    let h = 1.0 / (n - 1) as f64;
    let simpson: f64 = (0..n)
        .map(|i| {
            let c = if i == 0 || i == n - 1 {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            c * w[i]
        })
        .sum::<f64>()
        * h
        / 3.0;
    simpson - eq.pressure * eq.volume / (2.0 * std::f64::consts::PI)
}

#[test]
fn relaxed_solution_has_no_compression_and_the_lower_potential() {
    for (kappa, p) in [(0.5, 0.2), (1.0, 0.01), (0.5, 0.6)] {
        let flagged = qu(kappa, p, 1e-9, 2001);
        let relaxed = relaxed(flagged.clone());
        let (a, b) = (solve(&flagged).unwrap(), solve(&relaxed).unwrap());
        assert!(
            !a.wrinkled.is_empty() && !b.wrinkled.is_empty(),
            "κ = {kappa}"
        );
        assert!(a.equilibrium.fields.sigma2.iter().any(|&s| s < -1e-6));
        let f = &b.equilibrium.fields;
        assert!(
            f.sigma2.iter().chain(&f.sigma1).all(|&s| s >= 0.0),
            "κ = {kappa}"
        );
        // The material hoop stretch is the natural width inside the zone, above r/R.
        let [start, _] = b.wrinkled[0];
        for i in 0..f.radius.len() {
            if f.radius[i] > start + 1e-3 {
                assert_eq!(f.tension_state[i], 1.0);
                assert!(f.lambda2_material[i] > f.lambda2[i]);
            } else if f.radius[i] < start - 1e-3 {
                assert_eq!(f.tension_state[i], 0.0);
                assert_eq!(f.lambda2_material[i], f.lambda2[i]);
            }
        }
        let (pa, pb) = (
            potential(&flagged, &a.equilibrium),
            potential(&relaxed, &b.equilibrium),
        );
        assert!(
            pb < pa - 1e-7,
            "κ = {kappa}, P = {p}: Π relaxed {pb}, flagged {pa}"
        );
    }
}

#[test]
fn relaxed_equals_flagged_where_no_zone_exists() {
    let cases = [
        hyper(1.0, 0.6, 1e-7),
        hyper(1.1, 0.3, 1e-7),
        qu(-0.3, 0.6, 1e-7, 101),
        with_magnet(hyper(1.0, 0.6, 1e-7), MagnetModel::Zhao2019, 0.3),
        with_magnet(hyper(1.0, 0.6, 1e-7), MagnetModel::Yan2023, -0.3),
    ];
    // The energies agree wherever both stresses are tensile, so the solutions agree up to
    // where Newton stops (its last step leaves an error ~ step² ≤ 1e-3 tol): an iterate that
    // passes through a compressive state takes another path to the same root.
    for flagged in cases {
        let a = solve(&flagged).unwrap();
        assert!(a.wrinkled.is_empty());
        let b = solve(&relaxed(flagged.clone())).unwrap();
        let bound = 1e-3 * flagged.tolerance;
        let close = |x: f64, y: f64| (x - y).abs() <= bound * x.abs().max(1.0);
        let (ea, eb) = (&a.equilibrium, &b.equilibrium);
        assert!(close(ea.pole_stretch, eb.pole_stretch), "{flagged:?}");
        assert!(close(ea.pole_height, eb.pole_height), "{flagged:?}");
        let sigma = ea.fields.sigma1.iter().zip(&eb.fields.sigma1);
        assert!(sigma.into_iter().all(|(x, y)| close(*x, *y)), "{flagged:?}");
        assert!(close(a.limit.pressure, b.limit.pressure), "{flagged:?}");
        assert!(b.wrinkled.is_empty() && b.slack.is_empty());
        assert!(eb.fields.tension_state.iter().all(|&s| s == 0.0));
    }
}

#[test]
fn zone_boundary_converges_under_tolerance_refinement() {
    let start = |tol: f64| {
        let r = solve(&relaxed(qu(0.5, 0.2, tol, 4001))).unwrap();
        (r.wrinkled[0][0], r.equilibrium.pole_height)
    };
    let (reference, h_ref) = start(1e-11);
    let mut last_error = f64::INFINITY;
    // The boundary converges with the tolerance, within a small multiple of it (measured:
    // 1.6e-6, 5.1e-9, 2.4e-9 at 1e-5, 1e-7, 1e-9), and the pole height with it.
    for tol in [1e-5, 1e-7, 1e-9] {
        let (b, h) = start(tol);
        let error = (b - reference).abs();
        assert!(error < last_error, "tol {tol}: {error} after {last_error}");
        assert!(error < 10.0 * tol, "tol {tol}: boundary error {error}");
        assert!((h - h_ref).abs() < 10.0 * tol * h_ref, "tol {tol}");
        last_error = error;
    }
}

#[test]
fn mostly_wrinkled_membrane_converges() {
    // κ = 1 at P = 0.01: the natural isotropic stretch (1 + κ)^⅙ ≈ 1.12 exceeds the ring's,
    // so the membrane has material to spare and wrinkles over most of its radius.
    let r = solve(&relaxed(qu(1.0, 0.01, 1e-7, 101))).unwrap();
    let [start, end] = r.wrinkled[0];
    assert!(start < 0.5 && end == 1.0, "{:?}", r.wrinkled);
    assert!(r.slack.is_empty());
    assert!(r.error_estimate < 1e-5, "{}", r.error_estimate);
    // The pole is taut, above the natural stretch.
    assert!(r.equilibrium.pole_stretch > 2f64.powf(1.0 / 6.0));
}

#[test]
fn flat_membrane_with_material_to_spare_is_slack() {
    let r = solve(&relaxed(qu(1.0, 0.0, 1e-7, 101))).unwrap();
    assert_eq!(r.slack, vec![[0.0, 1.0]]);
    let f = &r.equilibrium.fields;
    assert!(f.sigma1.iter().chain(&f.sigma2).all(|&s| s == 0.0));
    assert!(f.tension_state.iter().all(|&s| s == 3.0));
    // Flagged, the same state is in compression in both directions.
    let a = solve(&qu(1.0, 0.0, 1e-7, 101)).unwrap();
    assert_eq!(a.slack, vec![[0.0, 1.0]]);
    assert!(a.equilibrium.fields.sigma1.iter().all(|&s| s < 0.0));
}

#[test]
fn curve_of_a_compressed_flat_membrane_leaves_it_from_the_tension_onset() {
    // κ = 1.3: the pole is compressed (flagged) or slack (relaxed) below (1 + κ)^⅙.
    let onset = 2.3f64.powf(1.0 / 6.0);
    for problem in [qu(1.3, 0.6, 1e-7, 101), relaxed(qu(1.3, 0.6, 1e-7, 101))] {
        let c = hmem_solver::curve(&problem, 41, 1.5).unwrap();
        let p = &c.points;
        assert_eq!((p[0].pole_stretch, p[0].pressure), (1.0, 0.0));
        assert!(p[1].pole_stretch > onset && p[1].pressure > 0.0);
        assert!(p[1].pressure < 0.25 * c.limit.pressure, "{:?}", p[1]);
        let rising = p[1..]
            .windows(2)
            .take_while(|w| w[1].pole_stretch < c.limit.pole_stretch);
        assert!(rising.into_iter().all(|w| w[1].pressure > w[0].pressure));
    }
}

#[test]
fn zone_at_the_limit_point_moves_the_limit_pressure() {
    let flagged = qu(5.0, 0.5, 1e-8, 101);
    let (a, b) = (
        solve(&flagged).unwrap(),
        solve(&relaxed(flagged.clone())).unwrap(),
    );
    assert!((a.limit.pressure - b.limit.pressure).abs() > 1e-4);
    let mut at_fold = relaxed(flagged);
    at_fold.control = Control::PoleStretch(b.limit.pole_stretch);
    let fold = solve(&at_fold).unwrap();
    assert!(!fold.wrinkled.is_empty(), "a zone at the fold");
    assert!((fold.equilibrium.pressure - b.limit.pressure).abs() < 1e-6);
}

/// A history whose pressure program raises the rim's meridional stretch until the zone
/// vanishes, then lowers it again until the zone reappears.
#[test]
fn zones_vanish_and_appear_during_a_history() {
    let mut problem = relaxed(qu(0.3, 0.3, 1e-6, 101));
    problem.material = viscous();
    let spec = HistorySpec {
        end: 10.0,
        outputs: vec![],
        pressure: Program::new(vec![(0.0, 0.3), (4.0, 1.2), (8.0, 0.3)]).unwrap(),
        coupling: None,
        method: Method::Adaptive,
    };
    let h = history(&problem, &spec, &mut |_| {}).unwrap();
    let wrinkled: Vec<bool> = h.points.iter().map(|p| !p.wrinkled.is_empty()).collect();
    let first_taut = wrinkled.iter().position(|w| !w).expect("the zone vanishes");
    assert!(wrinkled[0]);
    assert!(wrinkled[first_taut..].iter().any(|&w| w), "and reappears");
    assert!(h.instability.is_none());
}

#[test]
fn rotating_magnet_models_relax_or_are_diagnosed() {
    // zhao2019 and yan2023 (free fibre) at m = ±0.5: no hoop wrinkles where an equilibrium
    // exists, so the relaxed solve is the flagged one; at m = −0.5 under a small pressure the
    // field flips the membrane near the rim, which no tension state represents in either mode
    // (a typed error, not a state whose rim misses the ring).
    for model in [MagnetModel::Zhao2019, MagnetModel::Yan2023] {
        for m in [-0.5, 0.5] {
            for p in [0.05, 0.6] {
                let flagged = with_magnet(hyper(1.0, p, 1e-7), model, m);
                let (a, b) = (solve(&flagged), solve(&relaxed(flagged)));
                match (a, b) {
                    (Ok(a), Ok(b)) => {
                        let f = &b.equilibrium.fields;
                        assert!(f.sigma2.iter().all(|&s| s >= 0.0), "{model:?} {m} {p}");
                        assert_eq!(a.wrinkled, b.wrinkled, "{model:?} {m} {p}");
                        for eq in [&a.equilibrium, &b.equilibrium] {
                            assert!((eq.fields.r.last().unwrap() - 1.0).abs() < 1e-6);
                        }
                    }
                    (Err(a), Err(b)) => {
                        assert_eq!(
                            a.kind(),
                            ErrorKind::NoTensionState,
                            "{model:?} {m} {p}: {a}"
                        );
                        assert_eq!(b.kind(), ErrorKind::NoTensionState, "{b}");
                        assert!(m < 0.0 && p < 0.1, "{model:?} {m} {p}: {a}");
                    }
                    (a, b) => panic!("{model:?} {m} {p}: flagged {a:?}, relaxed {b:?}"),
                }
            }
        }
    }
}
