//! Creep histories: exact limits, the second law, convergence and hard cases.

mod common;

use common::{creep, hyper, with_magnet};
use hmem_physics::{MagnetModel, Material, MaxwellBranch};
use hmem_solver::{
    Discretisation, History, HistorySpec, Method, Problem, Program, history, history_until, solve,
};

fn run(problem: &Problem, spec: &HistorySpec) -> History {
    history(problem, spec, &mut |_| {}).unwrap()
}

#[test]
fn initial_state_is_the_modulus_one_membrane_and_the_long_time_state_the_spring_alone() {
    let (problem, mut spec) = creep(0.8, 200.0, 1e-8);
    spec.outputs = vec![0.0, 200.0];
    let h = run(&problem, &spec);
    let first = &h.points[0];
    let elastic = solve(&hyper(1.0, 0.8, 1e-10)).unwrap();
    assert!((first.pole_height - elastic.equilibrium.pole_height).abs() < 1e-8);
    let limit = first
        .limit_pressure
        .expect("the adaptive method computes the limit pressure");
    assert!((limit - elastic.limit.pressure).abs() < 1e-8);
    // W = ga W_nh: the relaxed membrane at P is the modulus-one membrane at P / ga.
    let relaxed = solve(&hyper(1.0, 0.8 / 0.5, 1e-10)).unwrap();
    let last = h.final_point().unwrap();
    assert_eq!(last.time, 200.0);
    let d = (last.pole_height - relaxed.equilibrium.pole_height).abs();
    assert!(
        d < 1e-7,
        "t = 200: {} vs relaxed {}",
        last.pole_height,
        relaxed.equilibrium.pole_height
    );
    // (Its limit pressure is not the spring's: the relaxed branch still resists any change
    // of shape with ξ frozen, so only the state itself is compared.)
    assert!(h.instability.is_none());
    assert_eq!(h.snapshot_times, vec![0.0, 200.0]);
}

/// Flat, pre-stretched (k > 1), unloaded: ξ1 = ξ2 = ξ(t) with v = (ξ/k)² solving
/// dv/dt = (1 − v³)/3 (docs/model.md §5 with λ1 = λ2 = k), i.e. F(v) − F(1/k²) = t/3 with
/// F(v) = ln((v² + v + 1)/(v − 1)²)/6 + atan((2v + 1)/√3)/√3. The meridional stress is then
/// s1 = ga (k − k⁻⁵) + gb (k/ξ² − ξ⁴/k⁵).
#[test]
fn unloaded_prestretched_membrane_relaxes_as_the_closed_form_says() {
    let k: f64 = 1.3;
    let f = |v: f64| {
        ((v * v + v + 1.0) / ((v - 1.0) * (v - 1.0))).ln() / 6.0
            + ((2.0 * v + 1.0) / 3f64.sqrt()).atan() / 3f64.sqrt()
    };
    let (mut problem, mut spec) = creep(0.0, 6.0, 1e-9);
    problem.prestretch = k;
    spec.outputs = vec![0.5, 2.0, 6.0];
    let h = run(&problem, &spec);
    for (t, state) in h.snapshot_times.iter().zip(&h.snapshots) {
        // Solve F(v) = F(1/k²) + t/3 for v in (1/k², 1) by bisection.
        let target = f(1.0 / (k * k)) + t / 3.0;
        let (mut lo, mut hi) = (1.0 / (k * k), 1.0 - 1e-15);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) < target { lo = mid } else { hi = mid }
        }
        let xi = k * (0.5 * (lo + hi)).sqrt();
        let s1 = 0.5 * (k - k.powi(-5)) + 0.5 * (k / (xi * xi) - xi.powi(4) / k.powi(5));
        let fl = &state.fields;
        for i in 0..fl.radius.len() {
            assert!(fl.z[i].abs() < 1e-14 && (fl.lambda1[i] - k).abs() < 1e-13);
            assert!(
                (fl.s1[i] - s1).abs() < 1e-8,
                "t = {t}: s1 = {} vs {s1}",
                fl.s1[i]
            );
            assert!((fl.s2[i] - s1).abs() < 1e-8);
        }
    }
}

#[test]
fn dissipation_is_non_negative_at_every_accepted_step() {
    for (p, model, c) in [
        (0.8, None, 0.0),
        (0.6, Some(MagnetModel::Zhao2019), -0.3),
        (0.6, Some(MagnetModel::Qu2024), 0.2),
    ] {
        let (mut problem, spec) = creep(p, 20.0, 1e-6);
        if let Some(model) = model {
            problem = with_magnet(problem, model, c);
        }
        let h = run(&problem, &spec);
        assert!(h.points.len() > 5);
        for pt in &h.points[1..] {
            let d = pt
                .min_dissipation_rate
                .expect("the adaptive method computes D");
            assert!(d >= 0.0, "D = {d} at t = {}", pt.time);
        }
        assert!(
            h.points[1].min_dissipation_rate.is_some_and(|d| d > 0.0),
            "creep must dissipate"
        );
    }
}

#[test]
fn pole_height_and_instability_time_converge_with_the_tolerance() {
    let (pr, sp) = creep(0.8, 10.0, 1e-10);
    let reference = run(&pr, &sp).final_point().unwrap().pole_height;
    let (pr, sp) = creep(1.0, 40.0, 1e-10);
    let tc_ref = run(&pr, &sp).instability.unwrap().time;
    let mut errors = Vec::new();
    let mut tc_errors = Vec::new();
    for tol in [1e-4, 1e-6, 1e-8] {
        let (pr, sp) = creep(0.8, 10.0, tol);
        let e = (run(&pr, &sp).final_point().unwrap().pole_height - reference).abs() / reference;
        assert!(e < tol, "pole height error {e} at tolerance {tol}");
        errors.push(e);
        let (pr, sp) = creep(1.0, 40.0, tol);
        let tc = run(&pr, &sp)
            .instability
            .expect("P = 1 loses equilibrium")
            .time;
        let et = (tc - tc_ref).abs() / tc_ref;
        assert!(et < tol, "t_c error {et} at tolerance {tol}");
        tc_errors.push(et);
    }
    let order = (errors[0] / errors[2]).log10() / 4.0;
    assert!(
        order > 0.6,
        "order of the pole height error in the tolerance: {order}, {errors:?}"
    );
    assert!((tc_ref - 12.7467).abs() < 1e-3, "t_c = {tc_ref}");
}

#[test]
fn paper_method_agrees_with_the_default_as_its_steps_shrink() {
    let (pr, sp) = creep(0.8, 10.0, 1e-9);
    let reference = run(&pr, &sp).final_point().unwrap().pole_height;
    let mut errors = Vec::new();
    for (dt, n) in [(0.2, 50), (0.1, 100), (0.05, 200)] {
        let (pr, mut sp) = creep(0.8, 10.0, 1e-9);
        sp.method = Method::Paper {
            time_step: dt,
            radial_steps: n,
        };
        let h = run(&pr, &sp);
        errors.push((h.final_point().unwrap().pole_height - reference).abs());
    }
    // Second order in Δt and in the radial step (both halved each time).
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (3.0..5.5).contains(&ratio),
            "error ratio {ratio}: {errors:?}"
        );
    }
    // And the paper's instability time brackets ours within its step.
    let (pr, mut sp) = creep(1.0, 40.0, 1e-8);
    let tc = run(&pr, &sp).instability.unwrap().time;
    sp.method = Method::Paper {
        time_step: 0.05,
        radial_steps: 100,
    };
    let paper = run(&pr, &sp).instability.unwrap().time;
    assert!((paper - tc).abs() < 0.1, "paper {paper} vs {tc}");
}

#[test]
fn pressure_above_the_instantaneous_limit_fails_at_t_zero() {
    let (pr, sp) = creep(2.0, 10.0, 1e-6);
    let h = run(&pr, &sp);
    let i = h.instability.expect("no equilibrium at t = 0");
    assert_eq!(i.time, 0.0);
    let fold = i.state.expect("the adaptive method reports the fold state");
    assert!(
        (fold.pressure - 1.8791734).abs() < 1e-5,
        "fold at {}",
        fold.pressure
    );
}

/// Each hard case ends with a converged answer or a typed error: never a hang, NaN or panic.
fn settles(problem: &Problem, spec: &HistorySpec) {
    match history(problem, spec, &mut |_| {}) {
        Ok(h) => {
            for pt in &h.points {
                assert!(
                    pt.pole_height.is_finite() && pt.limit_pressure.is_some_and(f64::is_finite),
                    "{pt:?}"
                );
            }
            assert!(h.instability.is_some() || h.final_point().unwrap().time == spec.end);
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

/// The hard cases with either discretisation (collocation is the scenes' default).
#[test]
fn hard_cases_settle() {
    for solver in [Discretisation::Shooting, Discretisation::Collocation] {
        let creep = |p: f64, end: f64, tol: f64| {
            let (mut pr, sp) = common::creep(p, end, tol);
            pr.solver = solver;
            (pr, sp)
        };
        let long_limit = 0.5 * 1.879_173_468_756;
        let (pr, sp) = creep(long_limit - 1e-3, 200.0, 1e-6);
        let h = run(&pr, &sp);
        assert!(
            h.instability.is_none(),
            "{solver:?}: P just below the long-time limit stays in equilibrium"
        );
        // Just above it the fold comes late (t_c = 119.86), after steps long enough that a
        // stage beyond the fold can land on a compressed pole (pole stretch 2.2-2.5): that
        // step is shortened, and the history reaches its fold instead of ending in an error
        // (collocated to t = 400 and shot to t = 4000, it did).
        for end in [400.0, 4000.0] {
            let (pr, sp) = creep(0.941, end, 1e-6);
            let tc = run(&pr, &sp).instability.map(|i| i.time);
            assert!(
                tc.is_some_and(|t| (t - 119.8594).abs() < 1e-2),
                "{solver:?} to {end}: {tc:?}"
            );
        }
        settles(&creep(1e-6, 40.0, 1e-6).0, &creep(1e-6, 40.0, 1e-6).1);
        let (mut pr, sp) = creep(0.9, 40.0, 1e-6);
        pr.prestretch = 1.5;
        settles(&pr, &sp);
        let (mut pr, sp) = creep(0.3, 40.0, 1e-6);
        pr.material = Material::with_branches(vec![MaxwellBranch {
            fraction: 0.95,
            relaxation_time: 1.0,
        }])
        .unwrap();
        settles(&pr, &sp);
        for model in MagnetModel::ALL {
            for c in [-0.5, 0.5] {
                let (pr, sp) = creep(0.6, 20.0, 1e-6);
                settles(&with_magnet(pr, model, c), &sp);
            }
        }
        let (pr, sp) = creep(0.8, 1000.0, 1e-6);
        settles(&pr, &sp);
        let (pr, sp) = creep(0.8, 5.0, 1e-12);
        settles(&pr, &sp);
    }
}

/// Stiff relaxation: a branch far faster than the history relaxes fully, and the stepper
/// then takes steps of the history's own scale (the stiff method), so the cost is bounded by
/// the physics, not by t/τ_min (1e10, 1e9 and 1e9 here, the steps the explicit pair would
/// need): below 1000 equilibria for one branch, 3000 for 20 branches with τ over six
/// decades. The relaxed state is the equilibrium of the spring alone (`Material::relaxed`).
#[test]
fn stiff_histories_relax_to_the_spring_alone_at_a_bounded_cost() {
    let branches = |taus: &[f64], fraction: f64| {
        Material::with_branches(
            taus.iter()
                .map(|&relaxation_time| MaxwellBranch {
                    fraction,
                    relaxation_time,
                })
                .collect(),
        )
        .unwrap()
    };
    let spread: Vec<f64> = (0..20)
        .map(|i| 10f64.powf(-3.0 + 6.0 * i as f64 / 19.0))
        .collect();
    for (material, end, max_equilibria) in [
        (branches(&[1e-9], 0.5), 10.0, 1000),
        (branches(&[1.0], 0.5), 1e9, 1000),
        // 20 branches over six decades: 2226 equilibria measured (2714 with six sequences of
        // n_j = j and a model renewed after a drift of 2 %).
        (branches(&spread, 0.025), 1e6, 3000),
    ] {
        let tol = 1e-8;
        let (mut problem, mut spec) = creep(0.6, end, tol);
        problem.material = material;
        spec.outputs = vec![end];
        let h = run(&problem, &spec);
        assert!(h.instability.is_none());
        assert!(h.stats.implicit_steps > 0, "{:?}", h.stats);
        assert!(
            h.stats.equilibria < max_equilibria,
            "end {end}: {:?}",
            h.stats
        );
        let mut relaxed = problem.clone();
        relaxed.material = problem.material.relaxed();
        let spring = solve(&relaxed).unwrap().equilibrium;
        let last = h.final_point().unwrap();
        assert_eq!(last.time, end);
        for (a, b) in [
            (last.pole_height, spring.pole_height),
            (last.pole_stretch, spring.pole_stretch),
            (last.volume, spring.volume),
        ] {
            assert!(
                (a - b).abs() < 10.0 * tol * b,
                "end {end}: {a} vs relaxed {b}"
            );
        }
    }
}

#[test]
fn a_stiff_history_follows_a_pressure_ramp_at_a_bounded_cost() {
    // τ = 1e-6 under a ramp from 0.3 to 0.6 over t in [0, 1000], held to t = 2000: the
    // stiff method follows the moving equilibrium (1065 and 1841 equilibria measured at
    // 1e-8 and 1e-10; 6189 and unbounded when its sub-steps ignored ∂ξ̇/∂t).
    for (tol, max_equilibria) in [(1e-8, 1500), (1e-10, 2500)] {
        let (mut problem, mut spec) = creep(0.3, 2000.0, tol);
        problem.material = Material::with_branches(vec![MaxwellBranch {
            fraction: 0.5,
            relaxation_time: 1e-6,
        }])
        .unwrap();
        spec.pressure = Program::new(vec![(0.0, 0.3), (1000.0, 0.6)]).unwrap();
        let h = run(&problem, &spec);
        assert!(h.stats.implicit_steps > 0, "{:?}", h.stats);
        assert!(h.stats.equilibria < max_equilibria, "{tol}: {:?}", h.stats);
        let mut relaxed = problem.clone();
        relaxed.material = problem.material.relaxed();
        relaxed.control = hmem_solver::Control::Pressure(0.6);
        let spring = solve(&relaxed).unwrap().equilibrium;
        let last = h.final_point().unwrap();
        assert_eq!(last.time, 2000.0);
        assert!(
            (last.pole_height - spring.pole_height).abs() < 10.0 * tol * spring.pole_height,
            "{tol}: {} vs relaxed {}",
            last.pole_height,
            spring.pole_height
        );
    }
}

#[test]
fn loading_programs_drive_the_history() {
    // Ramp the pressure from 0 to 0.8 over t in [0, 2], hold; same end state as a step load
    // only after relaxation, but the ramp never exceeds the step's deflection early on.
    let (pr, mut sp) = creep(0.8, 6.0, 1e-6);
    sp.pressure = Program::new(vec![(0.0, 0.0), (2.0, 0.8)]).unwrap();
    sp.outputs = vec![1.0, 2.0, 6.0];
    let h = run(&pr, &sp);
    assert!(
        h.points.iter().any(|p| (p.time - 2.0).abs() < 1e-12),
        "lands on the breakpoint"
    );
    let at1 = h
        .points
        .iter()
        .find(|p| (p.time - 1.0).abs() < 1e-12)
        .unwrap();
    assert!((at1.pressure - 0.4).abs() < 1e-12);
    let (pr, sp) = creep(0.8, 6.0, 1e-6);
    let step = run(&pr, &sp);
    assert!(h.final_point().unwrap().pole_height < step.final_point().unwrap().pole_height);
}

#[test]
fn hyperelastic_ramp_loses_equilibrium_where_the_pressure_reaches_the_limit() {
    let mut problem = hyper(1.0, 0.0, 1e-8);
    problem.output_points = 21;
    let spec = HistorySpec {
        end: 10.0,
        outputs: vec![],
        pressure: Program::new(vec![(0.0, 0.0), (10.0, 2.5)]).unwrap(),
        coupling: None,
        method: Method::Adaptive,
    };
    let h = run(&problem, &spec);
    // P(t) = 0.25 t reaches P_lim = 1.8791734688 at t = 7.5166938750.
    let tc = h.instability.expect("the ramp passes the limit").time;
    assert!((tc - 1.8791734688 / 0.25).abs() < 1e-6, "t_c = {tc}");
}

#[test]
fn a_yan2023_coupling_program_costs_what_its_fold_needs() {
    // The field switched on against the inflation over t in [0, 5] moves the fold from
    // λ0 = 2.2 to 6.4 before the membrane snaps at t_c = 2.34. Each step's fold search
    // starts from the last fold; a chord Jacobian kept from there contracted by only 0.3
    // per iteration, gave up after 8 and bracketed instead (40 000 right-hand sides per
    // search, 1.51 M in all). With the second derivatives renewed once a step shrinks
    // slowly it takes 1.12 M.
    let (problem, mut spec) = creep(0.8, 10.0, 1e-8);
    let problem = with_magnet(problem, MagnetModel::Yan2023, 0.0);
    spec.coupling = Some(Program::new(vec![(0.0, 0.0), (5.0, -3.0)]).unwrap());
    let h = run(&problem, &spec);
    let t_c = h.instability.as_ref().map(|i| i.time);
    assert!(t_c.is_some_and(|t| (2.3..2.4).contains(&t)), "{t_c:?}");
    assert!(h.stats.equilibria < 400, "{:?}", h.stats);
    assert!(h.stats.rhs_evals < 1_250_000, "{:?}", h.stats);
}

/// A branch of τ = 2.4e-9 under a slow pressure ramp and a zhao2019 coupling ramp, the
/// membrane pre-stretched (k = 1.9) and within 1e-11 of flat, at tolerance 2e-12 (a case the
/// domain property test found). The probes of the stiff method's linear model found no
/// equilibrium on the side of ξ that asks for a pole stretch below k, so its model lost the
/// equilibrium's response, the extrapolation its order, and its error estimate grew like h:
/// 400 attempts (4400 equilibria) reached t = 0.79. Probing from the other side, and judging
/// the steps against the precision of the equilibria (above this tolerance), it reaches
/// t = 100 in 296 attempts and 3555 equilibria, the explicit pair's relaxation of the fast
/// branch at the start included (248 attempts).
#[test]
fn a_nearly_flat_stiff_history_under_programs_costs_what_its_physics_needs() {
    let zhao = 0.742_703_417_471_229_3;
    let mut problem = with_magnet(
        hyper(1.895_343_039_080_988, 1e-6, 2.063_689_425_830_917e-12),
        MagnetModel::Zhao2019,
        zhao,
    );
    problem.material = Material::with_branches(vec![MaxwellBranch {
        fraction: 0.050_597_386_816_875_1,
        relaxation_time: 2.362_477_500_217_187_8e-9,
    }])
    .unwrap();
    problem.output_points = 11;
    let spec = HistorySpec {
        end: 100.0,
        outputs: vec![100.0],
        pressure: Program::new(vec![
            (0.0, 1e-6),
            (7_762.890_412_400_135, 0.053_037_644_305_178_97),
        ])
        .unwrap(),
        coupling: Some(Program::new(vec![(0.0, zhao), (959.598_151_093_613_1, 10.0)]).unwrap()),
        method: Method::Adaptive,
    };
    let mut attempts = 0;
    let h = history_until(&problem, &spec, &mut |_| {
        attempts += 1;
        if attempts > 400 {
            std::ops::ControlFlow::Break(())
        } else {
            std::ops::ControlFlow::Continue(())
        }
    })
    .unwrap();
    assert_eq!(h.final_point().unwrap().time, 100.0);
    assert!(h.stats.implicit_steps > 0, "{:?}", h.stats);
    assert!(h.stats.precision_limited > 0, "{:?}", h.stats);
    assert!(h.stats.equilibria < 4500, "{:?}", h.stats);
}

/// Stages that fail for another reason than a fold are not an instability: at the flat
/// state under an opposing yan2023 field of coupling −10 with the free fibre (whose energy
/// has no minimum over the fibre shear there), a history below its limit pressure (0.80)
/// used to report t_c = 2e-11 with the fold state at P = 0.80, and now stalls with a typed
/// error that quotes both pressures.
#[test]
fn failed_stages_far_below_the_limit_pressure_are_a_stall_not_an_instability() {
    let mut problem = hyper(1.851_072_399_087_833_7, 0.0, 5.570_120_157_303_953e-11);
    problem.material = Material::with_branches(vec![MaxwellBranch {
        fraction: 0.317_658_445_576_708_36,
        relaxation_time: 1.0,
    }])
    .unwrap();
    problem.output_points = 11;
    let problem = with_magnet(problem, MagnetModel::Yan2023, -10.0);
    let spec = HistorySpec {
        end: 1.937_178_115_634_811_8,
        outputs: vec![1.937_178_115_634_811_8],
        pressure: Program::new(vec![(0.0, 0.0), (1.011_557_009_328_062_8, 1e-6)]).unwrap(),
        coupling: None,
        method: Method::Adaptive,
    };
    match history(&problem, &spec, &mut |_| {}) {
        Err(e) => {
            let text = e.to_string();
            assert!(
                matches!(e.root(), hmem_solver::SolverError::HistoryStalled { .. }),
                "{text}"
            );
            assert!(text.contains("below the limit pressure 0.8033"), "{text}");
        }
        Ok(h) => panic!("{:?}", h.instability),
    }
}
