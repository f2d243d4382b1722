//! Exact limits, residuals, convergence and reductions of the equilibrium solver.

mod common;

use common::{hyper, viscous, with_magnet};
use hmem_physics::MagnetModel;
use hmem_solver::{Control, Discretisation, solve};

#[test]
fn flat_state_at_zero_pressure_for_any_prestretch_and_model() {
    for k in [1.0, 1.1, 1.5] {
        let mut cases = vec![hyper(k, 0.0, 1e-8)];
        for model in MagnetModel::ALL {
            cases.push(with_magnet(hyper(k, 0.0, 1e-8), model, 0.3));
        }
        for problem in cases {
            let rep = solve(&problem).unwrap();
            let f = &rep.equilibrium.fields;
            assert_eq!(rep.equilibrium.pole_stretch, k);
            for i in 0..f.radius.len() {
                assert!(f.z[i].abs() < 1e-14, "z = {} at k = {k}", f.z[i]);
                assert!((f.lambda1[i] - k).abs() < 1e-13, "λ1 = {}", f.lambda1[i]);
                assert!((f.lambda2[i] - k).abs() < 1e-13, "λ2 = {}", f.lambda2[i]);
                assert!(f.phi[i].abs() < 1e-14);
            }
            assert_eq!(rep.equilibrium.pole_height, 0.0);
        }
    }
}

/// The two Euler–Lagrange equations of docs/model.md §4, checked on the output fields by
/// 4th-order finite differences on a fine grid: the vertical one is algebraic (exact), the
/// horizontal one has an O(h⁴) truncation.
#[test]
fn computed_fields_satisfy_the_equilibrium_equations() {
    for (k, p) in [(1.0, 0.6), (1.0, 1.8), (1.1, 1.2)] {
        let mut problem = hyper(k, p, 1e-11);
        problem.output_points = 801;
        let rep = solve(&problem).unwrap();
        let f = &rep.equilibrium.fields;
        let n = f.radius.len();
        let h = f.radius[1] - f.radius[0];
        let q: Vec<f64> = (0..n)
            .map(|i| f.radius[i] * f.s1[i] * f.phi[i].cos())
            .collect();
        let zp = |i: usize| f.lambda1[i] * f.phi[i].sin();
        let mut worst: f64 = 0.0;
        for i in 2..n - 2 {
            // vertical: R s1 sin φ = −P r²/2
            let v = f.radius[i] * f.s1[i] * f.phi[i].sin() + 0.5 * p * f.r[i] * f.r[i];
            assert!(
                v.abs() < 1e-12,
                "vertical residual {v} at R = {}",
                f.radius[i]
            );
            let dq = (q[i - 2] - 8.0 * q[i - 1] + 8.0 * q[i + 1] - q[i + 2]) / (12.0 * h);
            let res = dq - (f.s2[i] + p * f.r[i] * zp(i));
            worst = worst.max(res.abs());
        }
        assert!(
            worst < 1e-8,
            "horizontal residual {worst} at k = {k}, P = {p}"
        );
        // and the kinematics: r' = λ1 cos φ
        for i in 2..n - 2 {
            let dr = (f.r[i - 2] - 8.0 * f.r[i - 1] + 8.0 * f.r[i + 1] - f.r[i + 2]) / (12.0 * h);
            assert!((dr - f.lambda1[i] * f.phi[i].cos()).abs() < 1e-8);
        }
        assert!((f.r[n - 1] - k).abs() < 1e-10, "rim radius {}", f.r[n - 1]);
    }
}

#[test]
fn pole_height_converges_at_the_rate_the_tolerance_sets() {
    let reference = solve(&hyper(1.0, 0.9, 1e-13)).unwrap();
    let h_ref = reference.equilibrium.pole_height;
    let p_ref = reference.limit.pressure;
    let mut errors = Vec::new();
    for tol in [1e-5, 1e-7, 1e-9] {
        let rep = solve(&hyper(1.0, 0.9, tol)).unwrap();
        let e = (rep.equilibrium.pole_height - h_ref).abs() / h_ref;
        let el = (rep.limit.pressure - p_ref).abs() / p_ref;
        assert!(e < tol, "pole height error {e} at tolerance {tol}");
        assert!(el < tol, "limit pressure error {el} at tolerance {tol}");
        // The estimate is an upper bound, and not a wildly pessimistic one.
        assert!(
            rep.error_estimate >= e,
            "estimate {} < error {e}",
            rep.error_estimate
        );
        assert!(rep.error_estimate < 1e3 * tol.max(e));
        errors.push(e);
    }
    // Observed order of the error in the tolerance (1 for tolerance-proportional control).
    let order = (errors[0] / errors[2]).log10() / 4.0;
    assert!(
        (0.6..1.4).contains(&order),
        "order {order}, errors {errors:?}"
    );
}

#[test]
fn every_magnet_model_reduces_to_the_plain_membrane_at_zero_coupling() {
    let plain = solve(&hyper(1.0, 0.6, 1e-10)).unwrap();
    for model in MagnetModel::ALL {
        let rep = solve(&with_magnet(hyper(1.0, 0.6, 1e-10), model, 0.0)).unwrap();
        let d = (rep.equilibrium.pole_height - plain.equilibrium.pole_height).abs();
        assert!(d < 1e-12, "{model}: {d}");
        assert!((rep.limit.pressure - plain.limit.pressure).abs() < 1e-11);
    }
}

#[test]
fn unrelaxed_viscous_material_is_the_modulus_one_membrane() {
    let plain = solve(&hyper(1.0, 0.6, 1e-10)).unwrap();
    let mut p = hyper(1.0, 0.6, 1e-10);
    p.material = viscous();
    let rep = solve(&p).unwrap();
    assert!((rep.equilibrium.pole_height - plain.equilibrium.pole_height).abs() < 1e-12);
}

#[test]
fn displacement_control_inverts_load_control_through_the_limit_point() {
    let load = solve(&hyper(1.0, 1.2, 1e-10)).unwrap();
    let mut p = hyper(1.0, 0.0, 1e-10);
    p.control = Control::PoleStretch(load.equilibrium.pole_stretch);
    let disp = solve(&p).unwrap();
    assert!((disp.equilibrium.pressure - 1.2).abs() < 1e-9);
    // Past the fold: the pressure falls again and the shape overhangs the ring.
    p.control = Control::PoleStretch(1.3 * load.limit.pole_stretch);
    let past = solve(&p).unwrap();
    assert!(past.equilibrium.pressure < load.limit.pressure);
    let last = past.equilibrium.fields.phi.last().copied().unwrap();
    assert!(last < -std::f64::consts::FRAC_PI_2, "rim angle {last}");
}

#[test]
fn pressure_above_the_limit_is_a_typed_error() {
    let err = solve(&hyper(1.0, 2.5, 1e-8)).unwrap_err();
    assert!(matches!(
        err.root(),
        hmem_solver::SolverError::AboveLimitPressure { .. }
    ));
    assert!(err.to_string().contains("limit pressure 1.879"), "{err}");
}

#[test]
fn negative_pressure_mirrors_the_dome() {
    let up = solve(&hyper(1.1, 0.7, 1e-9)).unwrap();
    let down = solve(&hyper(1.1, -0.7, 1e-9)).unwrap();
    assert_eq!(down.equilibrium.pole_height, -up.equilibrium.pole_height);
    assert_eq!(down.equilibrium.pole_stretch, up.equilibrium.pole_stretch);
}

/// A large pre-stretch k: the limit point is found near λ0 = 2k with P_lim ≈ 2/k (the scan
/// for it is relative to k, up to k = 10³).
#[test]
fn large_prestretch_has_its_limit_point_near_twice_the_prestretch() {
    for k in [10.0, 100.0, 1000.0] {
        let mut p = common::hyper(k, 0.5 / k, 1e-8);
        p.output_points = 11;
        let r = solve(&p).unwrap();
        let lim = r.limit;
        assert!(
            (lim.pole_stretch / (2.0 * k) - 1.0).abs() < 1e-4,
            "k = {k}: {lim:?}"
        );
        assert!(
            (lim.pressure * k / 2.0 - 1.0).abs() < 1e-4,
            "k = {k}: {lim:?}"
        );
        assert!(r.equilibrium.pole_height > 0.0);
    }
}

/// The limit pressure a solve reports is itself a pressure the solver accepts (the fold
/// state, within the tolerance), whichever way it is asked for.
#[test]
fn the_reported_limit_pressure_is_accepted_as_a_pressure() {
    for model in [None, Some(MagnetModel::Qu2024), Some(MagnetModel::Yan2023)] {
        let mut p = hyper(1.0, 0.6, 1e-8);
        if let Some(m) = model {
            p = with_magnet(p, m, 0.1);
        }
        let lim = solve(&p).unwrap().limit;
        p.control = Control::Pressure(lim.pressure);
        let at = solve(&p).unwrap_or_else(|e| panic!("{model:?}: {e}"));
        assert!(
            (at.equilibrium.pole_stretch - lim.pole_stretch).abs() < 1e-3,
            "{model:?}"
        );
        let eq = hmem_solver::equilibrium(&p, None).unwrap_or_else(|e| panic!("{model:?}: {e}"));
        assert!(
            (eq.pole_stretch - lim.pole_stretch).abs() < 1e-3,
            "{model:?}"
        );
        // Beyond the tolerance it is refused, with both values in the error.
        p.control = Control::Pressure(lim.pressure * (1.0 + 1e-4));
        let refused = solve(&p).unwrap_err();
        assert!(matches!(
            refused.root(),
            hmem_solver::SolverError::AboveLimitPressure { .. }
        ));
    }
}

/// At the loosest tolerances the error estimate is not clamped to zero: it bounds the true
/// error (against a tolerance-1e-11 shot) from 0.1 to 0.01, shot or collocated (whose
/// degree is the same at all four, so that a second resolution sees no change: its own
/// truncation error is the floor), at P = 0.001, 0.9 and 1.8.
#[test]
fn the_error_estimate_bounds_the_error_at_loose_tolerances() {
    for (p, tol, solver) in [1e-3, 0.9, 1.8]
        .into_iter()
        .flat_map(|p| [0.1, 0.05, 0.02, 0.01].map(|tol| (p, tol)))
        .flat_map(|(p, tol)| {
            [Discretisation::Shooting, Discretisation::Collocation].map(|d| (p, tol, d))
        })
    {
        let reference = solve(&hyper(1.0, p, 1e-11)).unwrap();
        let r = solve(&hmem_solver::Problem {
            solver,
            ..hyper(1.0, p, tol)
        })
        .unwrap();
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        let error = [
            rel(r.equilibrium.pole_height, reference.equilibrium.pole_height),
            rel(
                r.equilibrium.pole_stretch,
                reference.equilibrium.pole_stretch,
            ),
            rel(r.limit.pressure, reference.limit.pressure),
        ]
        .into_iter()
        .fold(0.0, f64::max);
        assert!(r.error_estimate > 0.0, "P {p}, tol {tol}, {solver:?}");
        assert!(
            r.error_estimate >= error,
            "P {p}, tol {tol}, {solver:?}: estimate {} < error {error}",
            r.error_estimate
        );
    }
}

/// The small-strain (Föppl–Hencky) membrane the unit neo-Hookean at k = 1 tends to as
/// P → 0: linear plane stress with E = 3, ν = 1/2 (the neo-Hookean's tangent at λ = 1),
/// moderate rotations, clamped (u = 0) at the rim, solved independently of hmem by RK4
/// shooting on the pole stress N0 at P = 1. With u the radial displacement and N the
/// radial stress resultant: ε_r = N/C − ν u/r, u' = ε_r − w'²/2, w' = −P r/(2N),
/// N_θ = C(1 − ν²) u/r + ν N, N' = (N_θ − N)/r, C = E/(1 − ν²).
/// Returns (z0, λ0 − 1, V) at P = 1, the coefficients of P^(1/3), P^(2/3), P^(1/3).
fn foppl_hencky() -> (f64, f64, f64) {
    let (nu, c) = (0.5, 3.0 / 0.75);
    let rhs = |r: f64, y: [f64; 4]| {
        let [u, n, _, _] = y;
        let eps_r = n / c - nu * u / r;
        let wp = -r / (2.0 * n);
        let n_theta = c * (1.0 - nu * nu) * u / r + nu * n;
        [
            eps_r - 0.5 * wp * wp,
            (n_theta - n) / r,
            -wp,
            -std::f64::consts::PI * r * r * wp,
        ]
    };
    let shoot = |n0: f64| {
        let (r0, steps) = (1e-6, 8000);
        let eps0 = n0 / (c * (1.0 + nu));
        let mut y = [eps0 * r0, n0, 0.0, 0.0];
        let h = (1.0 - r0) / steps as f64;
        let mut r = r0;
        let add = |y: [f64; 4], k: [f64; 4], f: f64| std::array::from_fn(|i| y[i] + f * k[i]);
        for _ in 0..steps {
            let k1 = rhs(r, y);
            let k2 = rhs(r + 0.5 * h, add(y, k1, 0.5 * h));
            let k3 = rhs(r + 0.5 * h, add(y, k2, 0.5 * h));
            let k4 = rhs(r + h, add(y, k3, h));
            y = std::array::from_fn(|i| {
                y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
            r += h;
        }
        (y, eps0)
    };
    let (mut lo, mut hi) = (0.1, 2.0);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if shoot(mid).0[0] > 0.0 {
            hi = mid
        } else {
            lo = mid
        }
    }
    let (y, eps0) = shoot(0.5 * (lo + hi));
    (y[2], eps0, y[3])
}

/// Small pressures on the unit neo-Hookean at k = 1 (a membrane slack when flat): the pole
/// height, volume and pole strain follow the small-strain membrane, z0 = 0.4125 P^(1/3)
/// (the Föppl–Hencky coefficient at ν = 1/2, computed here), to the tolerance for every P
/// down to 1e-300, under load and displacement control; the state is continuous where the
/// solver changes from shooting to extrapolating (docs/model.md §4, "Small pressures"), and
/// the error estimate bounds the error.
#[test]
fn small_pressures_follow_the_small_strain_membrane() {
    let (z0, strain0, v0) = foppl_hencky();
    assert!((z0 - 0.4125).abs() < 1e-4, "Föppl–Hencky z0 = {z0}");
    let tol = 1e-8;
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    for e in [12.0, 13.0, 15.0, 20.0, 50.0, 100.0, 200.0, 300.0] {
        let p = 10f64.powf(-e);
        let r = solve(&hyper(1.0, p, tol)).unwrap();
        let eq = &r.equilibrium;
        let (ez, ev) = (
            rel(eq.pole_height / p.cbrt(), z0),
            rel(eq.volume / p.cbrt(), v0),
        );
        assert!(
            ez < tol && ev < tol,
            "P = {p:e}: height {ez:e}, volume {ev:e}"
        );
        // Where the next term of the expansion (0.072 P^(2/3) for the height) is below
        // 1e-10, the difference from the leading order is the solver's error.
        assert!(
            p > 1e-15 || r.error_estimate >= ez.max(ev),
            "P = {p:e}: estimate {}, errors {ez:e} {ev:e}",
            r.error_estimate
        );
        assert!(r.error_estimate < tol);
        // λ0 − 1 holds what 1 + ε keeps of it.
        let strain = eq.pole_stretch - 1.0;
        assert!(
            (strain - strain0 * p.powf(2.0 / 3.0)).abs() < 1e-15,
            "P = {p:e}"
        );
    }
    // Displacement control just above the pre-stretch: P = (ε/ε0)^(3/2).
    for eps in [1e-13, 1e-10, 1e-7] {
        let mut problem = hyper(1.0, 0.0, tol);
        problem.control = Control::PoleStretch(1.0 + eps);
        let eq = solve(&problem).unwrap().equilibrium;
        let want = ((eq.pole_stretch - 1.0) / strain0).powf(1.5);
        assert!(
            rel(eq.pressure, want) < 1e-6 + 1e-15 / eps,
            "ε = {eps:e}: P = {}",
            eq.pressure
        );
        assert!(
            rel(eq.pole_height / eq.pressure.cbrt(), z0) < 1e-6,
            "ε = {eps:e}"
        );
    }
    // Across the change from shooting to extrapolating (at P = 2.5e-5) the state is
    // continuous to the tolerance.
    let at = |p: f64| solve(&hyper(1.0, p, tol)).unwrap().equilibrium;
    let (below, above) = (at(2.5e-5 * (1.0 - 1e-12)), at(2.5e-5 * (1.0 + 1e-12)));
    assert!(rel(below.pole_height, above.pole_height) < tol);
    assert!(rel(below.volume, above.volume) < tol);
    assert!(rel(below.pole_stretch - 1.0, above.pole_stretch - 1.0) < 1e-6);
    let (fb, fa) = (&below.fields, &above.fields);
    for j in 0..fb.z.len() {
        assert!(
            (fb.z[j] - fa.z[j]).abs() <= tol * below.pole_height,
            "z at R = {}",
            fb.radius[j]
        );
        assert!((fb.sigma1[j] - fa.sigma1[j]).abs() <= 1e-6 * fa.sigma1[0].abs());
    }
}

/// A tensioned membrane at tiny pressures (k > 1, or a magnet whose term tensions or
/// stiffens the flat membrane) responds linearly: z0/P is the same from P = 1e-4 to 1e-300
/// (before, a tolerance absolute in z and in the rim miss left it wrong below 1e-12).
#[test]
fn tensioned_membranes_respond_linearly_down_to_the_smallest_pressures() {
    let cases = [
        hyper(1.1, 0.0, 1e-8),
        with_magnet(hyper(1.0, 0.0, 1e-8), MagnetModel::Qu2024, -0.1),
        with_magnet(hyper(1.0, 0.0, 1e-8), MagnetModel::Zhao2019, 0.1),
        with_magnet(hyper(1.0, 0.0, 1e-8), MagnetModel::Yan2023, 0.1),
    ];
    for mut problem in cases {
        let ratio = |problem: &mut hmem_solver::Problem, p: f64| {
            problem.control = Control::Pressure(p);
            solve(problem).unwrap().equilibrium.pole_height / p
        };
        let reference = ratio(&mut problem, 1e-6);
        for p in [1e-9, 1e-15, 1e-50, 1e-150, 1e-300] {
            let r = ratio(&mut problem, p);
            assert!(
                (r - reference).abs() < 1e-8 * reference,
                "{:?}: z0/P = {r} at P = {p:e}, {reference} at 1e-6",
                problem.magnet
            );
        }
    }
    // qu2024 at κ < 0 tensions the flat membrane by −κ: z0 = P/(4|κ|) exactly in the limit.
    let mut qu = with_magnet(hyper(1.0, 1e-200, 1e-8), MagnetModel::Qu2024, -0.1);
    qu.control = Control::Pressure(1e-200);
    let z = solve(&qu).unwrap().equilibrium.pole_height;
    assert!((z / 1e-200 - 2.5).abs() < 1e-8, "{z}");
}

/// The error estimate is never below the true error (against tolerance-1e-13 solves) on the
/// hard cases: a nearly flat membrane, a huge pre-stretch, each magnet model, a magnet that
/// nearly removes the thickness stiffness, and relaxed wrinkling.
#[test]
fn the_error_estimate_bounds_the_error_on_the_hard_cases() {
    let mut wrinkled = with_magnet(hyper(1.0, 0.2, 1e-8), MagnetModel::Qu2024, 0.5);
    wrinkled.wrinkling = hmem_physics::Wrinkling::Relaxed;
    let cases = [
        hyper(1.0, 1e-3, 1e-8),
        hyper(1000.0, 1e-3, 1e-8),
        with_magnet(hyper(1.0, 0.6, 1e-8), MagnetModel::Qu2024, -0.9),
        with_magnet(hyper(1.0, 0.6, 1e-8), MagnetModel::Zhao2019, -0.3),
        with_magnet(hyper(1.0, 0.6, 1e-8), MagnetModel::Yan2023, 0.5),
        wrinkled,
    ];
    for case in cases {
        let at = |tol: f64, solver: Discretisation| {
            let mut p = case.clone();
            p.tolerance = tol;
            p.solver = solver;
            solve(&p).unwrap()
        };
        let reference = at(1e-13, Discretisation::Shooting);
        for (tol, solver) in [1e-2, 1e-4, 1e-6, 1e-8].into_iter().flat_map(|tol| {
            [Discretisation::Shooting, Discretisation::Collocation].map(|d| (tol, d))
        }) {
            let r = at(tol, solver);
            let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
            let (e, re) = (&r.equilibrium, &reference.equilibrium);
            let error = [
                rel(e.pole_stretch, re.pole_stretch),
                rel(e.pole_height, re.pole_height),
                rel(e.volume, re.volume),
                rel(r.limit.pressure, reference.limit.pressure),
            ]
            .into_iter()
            .fold(0.0, f64::max);
            assert!(
                r.error_estimate >= error,
                "{}, tol {tol}, {solver:?}: estimate {} < error {error}",
                case.state(),
                r.error_estimate
            );
        }
    }
}
