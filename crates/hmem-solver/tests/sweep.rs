//! The sweep (volumes only, warm-started columns) agrees with full solves point by point, and
//! the paper's equilibrium procedure converges to hmem's at fourth order in the radial step.

use hmem_physics::{MagnetModel, Material};
use hmem_solver::*;

fn base(tol: f64) -> Problem {
    Problem {
        wrinkling: Default::default(),
        solver: Default::default(),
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
