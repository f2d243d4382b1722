//! Tests of the pressure as an unknown: the gradient of the fold test against finite
//! differences of the test itself, and displacement control and the limit point against
//! shooting at 1e-11.

use super::*;
use crate::internal::Unrelaxed;
use crate::shooting::Shooting;
use hmem_physics::{
    Material, MaxwellBranch, Membrane, NoField, Qu2024, Yan2023, Yan2023Free, Zhao2019,
    Zhao2019Free,
};

fn meridian<'a, M: MagnetTerm>(
    m: &'a Membrane<M>,
    field: &'a Unrelaxed,
    k: f64,
) -> Meridian<'a, M, Unrelaxed> {
    Meridian {
        membrane: m,
        field,
        prestretch: k,
    }
}

/// g_u and g_P of the bordered test against central differences of g (borders fixed), at a
/// state on the curve near the fold and at one off it.
fn check_fold_gradient<M: MagnetTerm>(m: &Membrane<M>, k: f64, l0: f64) {
    let field = Unrelaxed::of(m);
    let c = Collocation::new(meridian(m, &field, k), 1e-8);
    let cs = c.displacement(l0, None).expect("displacement control");
    let basis = Basis::new(cs.sol.basis.n);
    let w = 2 * basis.len();
    let border = normalised(&Collocation::<M, Unrelaxed>::pressure_column(
        &c.points(&basis, &cs.sol.u, cs.p, None).unwrap(),
    ));
    let tangent = normalised(&cs.tangent);
    for offset in [0.0, 0.01] {
        let u: Vec<f64> = cs
            .sol
            .u
            .iter()
            .enumerate()
            .map(|(i, x)| x * (1.0 + offset * (i as f64).sin()))
            .collect();
        let p = cs.p * (1.0 + offset);
        let g_at = |u: &[f64], p: f64| {
            let pts = c.points(&basis, u, p, None).unwrap();
            c.fold_test(&basis, u, p, &pts, &border, &tangent)
                .unwrap()
                .0
        };
        let pts = c.points(&basis, &u, p, None).unwrap();
        let (g, _, _, g_u, g_p, _) = c.fold_test(&basis, &u, p, &pts, &border, &tangent).unwrap();
        assert!(g.is_finite());
        let h = 1e-6;
        let scale = norm(&g_u).max(g_p.abs());
        let mut worst: f64 = 0.0;
        for i in 0..=w {
            let (mut up, mut um) = (u.clone(), u.clone());
            let (mut pp, mut pm) = (p, p);
            if i < w {
                up[i] += h;
                um[i] -= h;
            } else {
                pp += h;
                pm -= h;
            }
            let fd = (g_at(&up, pp) - g_at(&um, pm)) / (2.0 * h);
            let analytic = if i < w { g_u[i] } else { g_p };
            let err = (analytic - fd).abs() / scale;
            worst = worst.max(err);
            assert!(
                err < 1e-5,
                "{:?} λ0 = {l0}, offset {offset}: ∂g/∂x[{i}] = {analytic} vs fd {fd} (scale {scale})",
                m.magnet
            );
        }
        assert!(worst > 0.0 && scale > 0.0);
    }
}

#[test]
fn fold_gradient_matches_finite_differences() {
    let visc = Material::with_branches(vec![MaxwellBranch {
        fraction: 0.5,
        relaxation_time: 1.0,
    }])
    .unwrap();
    check_fold_gradient(&Membrane::new(Material::hyperelastic(), NoField), 1.0, 2.1);
    check_fold_gradient(
        &Membrane::new(visc.clone(), Qu2024 { kappa: 0.3 }),
        1.1,
        2.0,
    );
    check_fold_gradient(
        &Membrane::new(visc.clone(), Zhao2019Free { m: 0.2 }),
        1.0,
        1.9,
    );
    check_fold_gradient(&Membrane::new(visc, Yan2023 { m: -0.2 }), 1.0, 2.0);
}

/// The limit point by the extended system against shooting's at 1e-12, at tolerances 1e-4
/// to 1e-8: pressure, pole stretch, pole height and volume within the tolerance. Shooting's
/// scan locates the fold's pole stretch by Brent's method to 1e-3 √tol only (P is flat
/// there), so the reference is polished by shooting's Newton iteration on its own fold
/// system (r(1) = k, ∂r(1)/∂λ0 = 0) from there; even so its pole stretch is converged to a
/// few 1e-10 only (qu2024 κ = 0.5: it moves by 3.4e-10 from 1e-12 to 1e-13, where the
/// collocation folds of 1e-9 to 1e-11 agree to 2e-12), so at 1e-10 only the pressure is
/// compared, and the pole stretch with the collocation's own at 1e-12.
fn check_limit<M: MagnetTerm>(m: &Membrane<M>, k: f64) {
    let field = Unrelaxed::of(m);
    let s = Shooting::new(meridian(m, &field, k), 1e-12).unwrap();
    let scan = s.limit_point().unwrap();
    let reference = s.limit_point_near(Some(&scan), None).unwrap();
    let start = s.tension_onset();
    let start = if start > k {
        start * (1.0 + 1e-3)
    } else {
        start
    };
    let fine = Collocation::new(meridian(m, &field, k), 1e-12)
        .limit_point(start)
        .unwrap_or_else(|| panic!("{:?} k = {k} tol 1e-12: no limit point", m.magnet))
        .0;
    for tol in [1e-4, 1e-6, 1e-8, 1e-10] {
        let c = Collocation::new(meridian(m, &field, k), tol);
        let (lim, _) = c
            .limit_point(start)
            .unwrap_or_else(|| panic!("{:?} k = {k} tol {tol}: no limit point", m.magnet));
        let reference = if tol < 1e-8 {
            LimitPoint {
                pressure: reference.pressure,
                ..fine
            }
        } else {
            reference
        };
        for (what, got, want) in [
            ("pressure", lim.pressure, reference.pressure),
            ("pole stretch", lim.pole_stretch, reference.pole_stretch),
            ("pole height", lim.pole_height, reference.pole_height),
            ("volume", lim.volume, reference.volume),
        ] {
            assert!(
                (got - want).abs() <= tol * want.abs(),
                "{:?} k = {k} tol {tol} {what}: {got} vs shooting {want}",
                m.magnet
            );
        }
    }
}

#[test]
fn limit_point_agrees_with_shooting() {
    let visc = Material::with_branches(vec![MaxwellBranch {
        fraction: 0.5,
        relaxation_time: 1.0,
    }])
    .unwrap();
    check_limit(&Membrane::new(Material::hyperelastic(), NoField), 1.0);
    check_limit(&Membrane::new(Material::hyperelastic(), NoField), 1.1);
    check_limit(&Membrane::new(visc.clone(), Qu2024 { kappa: 0.5 }), 1.0);
    check_limit(&Membrane::new(visc.clone(), Qu2024 { kappa: -0.3 }), 1.0);
    check_limit(&Membrane::new(visc.clone(), Qu2024 { kappa: 0.1 }), 1.0);
    check_limit(&Membrane::new(visc.clone(), Zhao2019Free { m: 0.1 }), 1.0);
    check_limit(&Membrane::new(visc.clone(), Zhao2019Free { m: -0.1 }), 1.0);
    check_limit(&Membrane::new(visc.clone(), Zhao2019Free { m: 0.5 }), 1.0);
    check_limit(&Membrane::new(visc.clone(), Zhao2019 { m: -0.1 }), 1.0);
    check_limit(&Membrane::new(visc.clone(), Yan2023Free { m: 0.1 }), 1.0);
    check_limit(&Membrane::new(visc.clone(), Yan2023Free { m: 0.5 }), 1.0);
    check_limit(&Membrane::new(visc.clone(), Yan2023 { m: -0.5 }), 1.0);
    check_limit(&Membrane::new(visc.clone(), Yan2023 { m: 0.1 }), 1.0);
    check_limit(&Membrane::new(visc, Yan2023Free { m: -0.1 }), 1.2);
}

#[test]
fn the_known_fold_of_the_neo_hookean_membrane() {
    // docs/model.md §4: P_lim = 1.87917346876 at λ0 = 2.19594454403 (hmem and FEniCSx).
    let m = Membrane::new(Material::hyperelastic(), NoField);
    let field = Unrelaxed::of(&m);
    let c = Collocation::new(meridian(&m, &field, 1.0), 1e-11);
    let (lim, _) = c.limit_point(1.0).unwrap();
    assert!((lim.pressure - 1.87917346876).abs() < 2e-11, "{lim:?}");
    assert!((lim.pole_stretch - 2.19594454403).abs() < 1e-6, "{lim:?}");
    assert!((lim.pole_height - 1.17389686395).abs() < 1e-6, "{lim:?}");
    // The kept fold restarts the extended system at once.
    let (_, fold) = c.limit_point(1.0).unwrap();
    let before = c.stats.get().iterations;
    let (again, _) = c.limit_point_near(&fold).unwrap();
    assert!(
        c.stats.get().iterations - before <= 2,
        "{:?}",
        c.stats.get()
    );
    assert!((again.pressure - lim.pressure).abs() < 1e-13);
}

/// Displacement control against shooting's at 1e-11, before, near and past the fold.
#[test]
fn displacement_control_agrees_with_shooting() {
    let hyper = Membrane::new(Material::hyperelastic(), NoField);
    let field = Unrelaxed::of(&hyper);
    let s = Shooting::new(meridian(&hyper, &field, 1.0), 1e-11).unwrap();
    for tol in [1e-5, 1e-8] {
        let c = Collocation::new(meridian(&hyper, &field, 1.0), tol);
        for l0 in [1.05, 1.5, 2.19, 2.6, 3.2] {
            let eq = c.pressure_at(l0, None, &[]).unwrap();
            let want = s.pressure_at(l0, None).unwrap();
            let reference = s.state(l0, want, &[]).unwrap();
            assert!(
                (eq.pressure - want).abs() <= tol * want,
                "λ0 = {l0} tol {tol}: P = {} vs {want}",
                eq.pressure
            );
            assert!(
                (eq.pole_height - reference.pole_height).abs() <= tol * reference.pole_height,
                "λ0 = {l0} tol {tol}: z0 = {} vs {}",
                eq.pole_height,
                reference.pole_height
            );
            assert_eq!(eq.pole_stretch, l0);
        }
    }
    let zhao = Membrane::new(Material::hyperelastic(), Zhao2019Free { m: -0.3 });
    let field = Unrelaxed::of(&zhao);
    let s = Shooting::new(meridian(&zhao, &field, 1.1), 1e-11).unwrap();
    let c = Collocation::new(meridian(&zhao, &field, 1.1), 1e-7);
    for l0 in [1.3, 2.0] {
        let got = c.pressure_at(l0, None, &[]).unwrap().pressure;
        let want = s.pressure_at(l0, None).unwrap();
        assert!(
            (got - want).abs() <= 1e-7 * want,
            "λ0 = {l0}: {got} vs {want}"
        );
    }
}

/// A fold moving on a line in t is predicted exactly from two of its states; none is
/// predicted across a change of degree or beyond the reach.
#[test]
fn a_fold_moving_linearly_is_predicted_from_two() {
    let at = |t: f64, degree: usize| FoldState {
        degree,
        u: vec![1.0 + 0.5 * t, 2.0 - t],
        p: 1.8 - 0.1 * t,
        tangent: vec![1.0, 0.0],
    };
    let kept = [(1.0, at(1.0, 6)), (2.0, at(2.0, 6))];
    let f = FoldState::predicted(&kept, 3.5, 3.0).unwrap();
    let exact = at(3.5, 6);
    assert!((f.p - exact.p).abs() < 1e-15);
    assert!(f.u.iter().zip(&exact.u).all(|(a, b)| (a - b).abs() < 1e-15));
    assert!(FoldState::predicted(&kept, 5.5, 3.0).is_none());
    assert!(FoldState::predicted(&kept[1..], 2.5, 3.0).is_none());
    let mixed = [(1.0, at(1.0, 8)), (2.0, at(2.0, 6))];
    assert!(FoldState::predicted(&mixed, 2.5, 3.0).is_none());
}
