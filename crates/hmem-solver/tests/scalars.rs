//! `Job::scalars` gives the values `Job::run` gives, whatever subset of columns is asked,
//! computing only what they need; a history's progress can stop it.

use std::ops::ControlFlow;

use hmem_physics::{MagnetModel, Material, MaxwellBranch};
use hmem_solver::{
    Control, Discretisation, HistorySpec, Job, Magnet, Method, Needs, Outcome, Problem, Program,
    Scalar, SolverError,
};

fn problem(p: f64, material: Material) -> Problem {
    Problem {
        prestretch: 1.0,
        control: Control::Pressure(p),
        material,
        magnet: Some(Magnet::new(MagnetModel::Qu2024, 0.05)),
        tolerance: 1e-7,
        output_points: 41,
        wrinkling: Default::default(),
        solver: Discretisation::Shooting,
    }
}

fn creep() -> Material {
    Material::with_branches(vec![MaxwellBranch {
        fraction: 0.5,
        relaxation_time: 1.0,
    }])
    .unwrap()
}

fn history_job(p: f64) -> Job {
    Job {
        problem: problem(p, creep()),
        history: Some(HistorySpec {
            end: 30.0,
            outputs: vec![],
            pressure: Program::constant(p),
            coupling: None,
            method: Method::Adaptive,
        }),
    }
}

fn go(_: f64) -> ControlFlow<()> {
    ControlFlow::Continue(())
}

/// The scalars read off the full outcome, as the summary reports them.
fn from_outcome(o: &Outcome, c: Scalar) -> Option<f64> {
    let (report, limit, history) = match o {
        Outcome::Equilibrium(r) => (Some(r), Some(r.limit), None),
        Outcome::History(h) => (h.initial.as_ref(), Some(h.initial_limit), Some(h)),
    };
    let eq = report.map(|r| &r.equilibrium);
    let fin = history.and_then(|h| {
        let i = h.history.instability.as_ref();
        match i {
            Some(i) => i.state.as_ref().map(|s| (i.time, s.clone())),
            None => h.history.final_point().map(|p| {
                (
                    p.time,
                    hmem_solver::Equilibrium {
                        pressure: p.pressure,
                        pole_stretch: p.pole_stretch,
                        pole_height: p.pole_height,
                        volume: p.volume,
                        fields: Default::default(),
                    },
                )
            }),
        }
    });
    match c {
        Scalar::Pressure => match history {
            Some(h) => Some(h.spec.pressure.value(0.0)),
            None => eq.map(|e| e.pressure),
        },
        Scalar::PoleStretch => eq.map(|e| e.pole_stretch),
        Scalar::PoleHeight => eq.map(|e| e.pole_height),
        Scalar::Volume => eq.map(|e| e.volume),
        Scalar::LimitPressure => limit.map(|l| l.pressure),
        Scalar::LimitPoleStretch => limit.map(|l| l.pole_stretch),
        Scalar::LimitPoleHeight => limit.map(|l| l.pole_height),
        Scalar::LimitVolume => limit.map(|l| l.volume),
        Scalar::ErrorEstimate => report.map(|r| r.error_estimate),
        Scalar::WrinkledIntervals => report.map(|r| r.wrinkled.len() as f64),
        Scalar::InstabilityTime => {
            history.and_then(|h| h.history.instability.as_ref().map(|i| i.time))
        }
        Scalar::FinalTime => fin.as_ref().map(|f| f.0),
        Scalar::FinalPoleStretch => fin.as_ref().map(|f| f.1.pole_stretch),
        Scalar::FinalPoleHeight => fin.as_ref().map(|f| f.1.pole_height),
        Scalar::FinalVolume => fin.as_ref().map(|f| f.1.volume),
    }
}

#[test]
fn every_column_and_every_single_column_is_what_run_reports() {
    let jobs = [
        Job {
            problem: problem(0.6, Material::hyperelastic()),
            history: None,
        },
        history_job(0.9),
        history_job(1.0),
    ];
    for job in &jobs {
        let outcome = job.run(&mut |_| {}).unwrap();
        let columns = Scalar::defaults(job);
        let all = job.scalars(&columns, &mut go).unwrap();
        for (c, v) in columns.iter().zip(&all) {
            assert_eq!(*v, from_outcome(&outcome, *c), "{}", c.name());
            // Asked alone, with less computed, the value is the same to the last bit.
            let alone = job.scalars(&[*c], &mut go).unwrap();
            assert_eq!(alone, vec![*v], "{} alone", c.name());
        }
    }
}

#[test]
fn names_round_trip_and_needs_follow_the_columns() {
    for c in Scalar::ALL {
        assert_eq!(Scalar::from_name(c.name()), Some(c));
    }
    assert_eq!(Scalar::from_name("bogus"), None);
    assert_eq!(
        Needs::of(&[Scalar::Volume, Scalar::PoleHeight]),
        Needs::default()
    );
    assert!(Needs::of(&[Scalar::LimitPressure]).limit_point);
    assert!(!Needs::of(&[Scalar::LimitPressure]).error_estimate);
    assert!(Needs::of(&[Scalar::ErrorEstimate]).error_estimate);
    assert!(Needs::of(&[Scalar::WrinkledIntervals]).fields);
}

#[test]
fn a_failed_point_fails_whatever_the_columns() {
    let job = Job {
        problem: problem(5.0, Material::hyperelastic()),
        history: None,
    };
    let e = job.scalars(&[Scalar::Volume], &mut go).unwrap_err();
    assert!(
        matches!(e.root(), SolverError::AboveLimitPressure { .. }),
        "{e}"
    );
}

#[test]
fn a_progress_that_breaks_stops_the_history_at_its_step() {
    let job = history_job(0.9);
    let mut calls = 0;
    let e = job
        .run_until(&mut |_| {
            calls += 1;
            if calls == 3 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap_err();
    assert!(
        matches!(e, SolverError::Interrupted { time } if time > 0.0),
        "{e}"
    );
    assert_eq!(calls, 3);
    assert_eq!(e.kind(), hmem_solver::ErrorKind::Interrupted);
}
