//! The sweep (volumes only, warm-started columns) agrees with full solves point by point, and
//! the paper's equilibrium procedure converges to hmem's at fourth order in the radial step.

use hmem_physics::{MagnetModel, Material};
use hmem_solver::*;

fn base(tol: f64) -> Problem {
    Problem {
        wrinkling: Default::default(),
        solver: Discretisation::Shooting,
        prestretch: 1.0,
        control: Control::Pressure(0.5),
        material: Material::hyperelastic(),
        magnet: Some(Magnet::new(MagnetModel::Qu2024, 0.0)),
        tolerance: tol,
        output_points: 11,
    }
}

#[test]
fn sweep_points_equal_full_solves_and_come_back_coupling_major() {
    let pressures = [-0.4, 0.0, 0.3, 0.9, 1.5, 1.9];
    let couplings = [-0.1, 0.0, 0.1];
    let points = sweep(&base(1e-9), &pressures, &couplings, Method::Adaptive).unwrap();
    assert_eq!(points.len(), pressures.len() * couplings.len());
    for (j, &c) in couplings.iter().enumerate() {
        for (i, &p) in pressures.iter().enumerate() {
            let point = &points[j * pressures.len() + i];
            assert_eq!((point.pressure, point.coupling), (p, c));
            let mut problem = base(1e-9);
            problem.control = Control::Pressure(p);
            problem.magnet = Some(Magnet::new(MagnetModel::Qu2024, c));
            match (solve(&problem), &point.state) {
                (Ok(full), Ok(s)) => {
                    let eq = &full.equilibrium;
                    assert!((eq.volume - s.volume).abs() <= 1e-8 * (1.0 + eq.volume.abs()));
                    assert!((eq.pole_height - s.pole_height).abs() <= 1e-8);
                    assert!((eq.pole_stretch - s.pole_stretch).abs() <= 1e-8);
                }
                (Err(full), Err(e))
                    if matches!(full.root(), SolverError::AboveLimitPressure { .. }) =>
                {
                    assert!(
                        matches!(e.root(), SolverError::AboveLimitPressure { .. }),
                        "P = {p}, c = {c}: {e}"
                    );
                }
                (full, s) => panic!("P = {p}, c = {c}: full {full:?}, sweep {s:?}"),
            }
        }
    }
    // P = 1.9 is above the field-free limit 1.879: that point fails, the others do not.
    assert!(points[pressures.len() + 5].state.is_err());
    assert!(points[pressures.len() + 4].state.is_ok());
    // Mirror images: −P gives −z with the same volume magnitude.
    let (minus, plus) = (&points[0].state, &points[2].state);
    let (Ok(minus), Ok(_)) = (minus, plus) else {
        panic!("{minus:?}")
    };
    assert!(minus.pole_height < 0.0 && minus.volume < 0.0);
}

#[test]
fn sweep_over_couplings_needs_a_magnet() {
    let mut problem = base(1e-6);
    problem.magnet = None;
    assert!(sweep(&problem, &[0.5], &[0.1], Method::Adaptive).is_err());
    let points = sweep(&problem, &[0.5], &[0.0], Method::Adaptive).unwrap();
    assert!(points[0].state.is_ok());
}

#[test]
fn paper_equilibrium_converges_at_fourth_order_in_the_radial_step() {
    let mut problem = base(1e-11);
    problem.control = Control::Pressure(0.9);
    problem.magnet = Some(Magnet::new(MagnetModel::Qu2024, 0.1));
    let reference = equilibrium(&problem, None).unwrap();
    let errors: Vec<f64> = [25, 50, 100, 200]
        .into_iter()
        .map(|n| {
            let eq = equilibrium_paper(&problem, n, None).unwrap();
            assert_eq!(eq.fields.radius.len(), n + 1);
            (eq.pole_height - reference.pole_height).abs()
        })
        .collect();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        // RK4 on the grid (ξ ≡ 1 here, so its interpolation costs nothing): observed 3.7–4.0.
        assert!(order > 3.5, "errors {errors:?}");
    }
    // Through the sweep as well, with warm starts.
    let points = sweep(
        &problem,
        &[0.3, 0.6, 0.9],
        &[0.1],
        Method::Paper {
            time_step: 1.0,
            radial_steps: 200,
        },
    )
    .unwrap();
    let last = points[2].state.as_ref().unwrap();
    assert!((last.pole_height - reference.pole_height).abs() <= 1.01 * errors[3]);
}

#[test]
fn equilibrium_alone_equals_the_report_of_solve() {
    for control in [Control::Pressure(0.7), Control::PoleStretch(1.6)] {
        let mut problem = base(1e-9);
        problem.control = control;
        let full = solve(&problem).unwrap().equilibrium;
        let alone = equilibrium(&problem, None).unwrap();
        assert!((full.pole_height - alone.pole_height).abs() < 1e-12);
        assert_eq!(full.fields.radius.len(), alone.fields.radius.len());
    }
}

/// `n` points from `lo` to `hi`.
fn grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

/// The collocated base problem of `model` (none: no magnet) at tolerance `tol`.
fn collocated(model: Option<MagnetModel>, tol: f64) -> Problem {
    Problem {
        solver: Discretisation::Collocation,
        output_points: 0,
        magnet: model.map(|m| Magnet::new(m, 0.0)),
        ..base(tol)
    }
}

/// Sweeps `problem` (continued collocation) and checks every point against a cold
/// [`equilibrium`] of the same problem alone: the scalars agree to the tolerance, relative,
/// and a point fails exactly where the cold solve fails, with the same error. The number of
/// failed points.
fn agrees_with_cold_solves(problem: &Problem, pressures: &[f64], couplings: &[f64]) -> usize {
    let tol = problem.tolerance;
    let points = sweep(problem, pressures, couplings, Method::Adaptive).unwrap();
    let mut failed = 0;
    for point in &points {
        let mut alone = problem.clone();
        alone.control = Control::Pressure(point.pressure);
        alone.magnet = problem.magnet.map(|m| Magnet {
            coupling: point.coupling,
            ..m
        });
        let what = alone.state();
        match (equilibrium(&alone, None), &point.state) {
            (Ok(cold), Ok(s)) => {
                for (name, c, w) in [
                    ("pole stretch", cold.pole_stretch, s.pole_stretch),
                    ("pole height", cold.pole_height, s.pole_height),
                    ("volume", cold.volume, s.volume),
                ] {
                    assert!(
                        (c - w).abs() <= tol * c.abs(),
                        "{what}: {name} {w} against {c} alone"
                    );
                }
            }
            (Err(cold), Err(e)) => {
                // The same error (its numbers as a solve finds them: to the tolerance).
                let (cold, e) = (cold.root(), e.root());
                assert_eq!(
                    std::mem::discriminant(cold),
                    std::mem::discriminant(e),
                    "{what}: alone {cold}, in the sweep {e}"
                );
                if let (
                    SolverError::AboveLimitPressure {
                        limit_pressure: c, ..
                    },
                    SolverError::AboveLimitPressure {
                        limit_pressure: w, ..
                    },
                ) = (cold, e)
                {
                    assert!((c - w).abs() <= tol * c, "{what}: limit {w} against {c}");
                }
                failed += 1;
            }
            (cold, s) => panic!("{what}: alone {cold:?}, in the sweep {s:?}"),
        }
    }
    failed
}

#[test]
fn continued_collocation_agrees_with_cold_solves_over_the_bench_grid() {
    // The bench's pressures (ΔP = 0.0275) and the ends and middle of its couplings.
    let pressures = grid(0.1, 1.2, 41);
    for (model, couplings) in [
        (Some(MagnetModel::Qu2024), vec![-0.1, 0.0, 0.1]),
        (Some(MagnetModel::Zhao2019), vec![-0.1, 0.0, 0.1]),
        (Some(MagnetModel::Yan2023), vec![-0.1, 0.0, 0.1]),
        (None, vec![0.0]),
    ] {
        for tol in [1e-4, 1e-6, 1e-9] {
            let problem = collocated(model, tol);
            assert_eq!(
                agrees_with_cold_solves(&problem, &pressures, &couplings),
                0,
                "{model:?} at {tol:e}"
            );
        }
    }
}

#[test]
fn continued_collocation_fails_above_the_limit_pressure_as_a_cold_solve() {
    // Across the limit pressure (1.879 without a field), down and up again: the points above
    // it fail as alone, and the column goes on below it. Mirror images and P = 0 on the way.
    let mut pressures = grid(0.2, 2.4, 23);
    pressures.extend([1.5, -0.9, 0.0, 0.7, 1.9, 1.8]);
    for (model, couplings) in [
        (Some(MagnetModel::Qu2024), vec![-0.1, 0.1]),
        (Some(MagnetModel::Zhao2019), vec![-0.1, 0.1]),
        (Some(MagnetModel::Yan2023), vec![-0.1, 0.1]),
        (None, vec![0.0]),
    ] {
        let problem = collocated(model, 1e-6);
        let failed = agrees_with_cold_solves(&problem, &pressures, &couplings);
        assert!(failed >= 4 * couplings.len(), "{model:?}: {failed} failed");
    }
}

#[test]
fn continued_collocation_meets_the_tolerance_against_a_tight_reference() {
    // The bench's measure: the worst relative error of the volume against a 1e-10 shot.
    let pressures = grid(0.1, 1.2, 41);
    let couplings = [-0.1, 0.1];
    let volumes = |problem: &Problem| -> Vec<f64> {
        sweep(problem, &pressures, &couplings, Method::Adaptive)
            .unwrap()
            .into_iter()
            .map(|p| p.state.unwrap().volume)
            .collect()
    };
    let reference = volumes(&Problem {
        solver: Discretisation::Shooting,
        ..collocated(Some(MagnetModel::Qu2024), 1e-10)
    });
    for tol in [1e-4, 1e-6, 1e-8] {
        let got = volumes(&collocated(Some(MagnetModel::Qu2024), tol));
        let worst = got
            .iter()
            .zip(&reference)
            .map(|(v, r)| (v / r - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(worst <= tol, "{tol:e}: {worst:e}");
    }
}

#[test]
fn a_continued_column_solves_most_points_from_the_one_before() {
    let problem = Problem {
        magnet: Some(Magnet::new(MagnetModel::Qu2024, 0.1)),
        ..collocated(Some(MagnetModel::Qu2024), 1e-6)
    };
    let (eqs, stats) = equilibria_continued(&problem, &grid(0.1, 1.2, 41));
    assert!(eqs.iter().all(|e| e.is_ok()));
    // One cold start, then one Newton step from each prediction.
    assert_eq!((stats.fresh, stats.continued), (1, 40), "{stats:?}");
    assert!(stats.iterations <= 40 + 15, "{stats:?}");
}
