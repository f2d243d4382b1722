//! The relaxed energy of tension-field theory (docs/model.md §6): the closed form of the
//! `qu2024` membrane, finite-difference checks of the relaxed derivatives for every magnet
//! model, the bound W̄ ≤ W, C¹ continuity at the zone boundary, and the slack state.

use hmem_physics::{
    EnergyDerivs, MagnetTerm, Material, MaxwellBranch, Membrane, NoField, Qu2024, Stretch,
    TensionState, Wrinkling, Yan2023, Yan2023Free, Zhao2019, Zhao2019Free,
};

fn relaxed<M: MagnetTerm>(material: Material, magnet: M) -> Membrane<M> {
    Membrane::new(material, magnet).with_wrinkling(Wrinkling::Relaxed)
}

fn viscous() -> Material {
    Material::with_branches(vec![MaxwellBranch {
        fraction: 0.4,
        relaxation_time: 1.0,
    }])
    .unwrap()
}

#[test]
fn qu2024_wrinkled_energy_has_the_closed_form() {
    // ν = (1 + κ)^¼ λ1^−½ and W̄ = ½(λ1² + 2√(1+κ)/λ1 − 3) (docs/model.md §6).
    for kappa in [0.0, 0.3, 1.0] {
        let m = relaxed(Material::hyperelastic(), Qu2024 { kappa });
        for l1 in [1.2_f64, 1.5, 2.0] {
            let nu = (1.0 + kappa).powf(0.25) / l1.sqrt();
            let s = Stretch::new(l1, 0.8 * nu, 0.0);
            let r = m.relaxation(&s, &[]);
            assert_eq!(r.state, TensionState::Wrinkled);
            assert!(
                (r.material.l2 - nu).abs() < 1e-14,
                "{} vs {nu}",
                r.material.l2
            );
            let w = 0.5 * (l1 * l1 + 2.0 * (1.0 + kappa).sqrt() / l1 - 3.0);
            let dw = l1 - (1.0 + kappa).sqrt() / (l1 * l1);
            let d2w = 1.0 + 2.0 * (1.0 + kappa).sqrt() / l1.powi(3);
            assert!((r.energy.w - w).abs() < 1e-14);
            assert!((r.energy.d1 - dw).abs() < 1e-13);
            assert!((r.energy.d11 - d2w).abs() < 1e-12);
            assert_eq!((r.energy.d2, r.energy.d22, r.energy.d12), (0.0, 0.0, 0.0));
        }
    }
}

#[test]
fn slack_state_is_the_unloaded_minimum() {
    // κ = 1 at λ = 1: the natural isotropic stretch is (1 + κ)^⅙ and W = ½(3 (1+κ)^⅓ − 3).
    let kappa = 1.0_f64;
    let m = relaxed(Material::hyperelastic(), Qu2024 { kappa });
    let r = m.relaxation(&Stretch::equibiaxial(1.0), &[]);
    assert_eq!(r.state, TensionState::Slack);
    let natural = (1.0 + kappa).powf(1.0 / 6.0);
    assert!((r.material.l1 - natural).abs() < 1e-13 && (r.material.l2 - natural).abs() < 1e-13);
    assert!((r.energy.w - 1.5 * ((1.0 + kappa).powf(1.0 / 3.0) - 1.0)).abs() < 1e-14);
    assert_eq!((r.energy.d1, r.energy.d2), (0.0, 0.0));
    // Flagged, the same point reports both stresses compressive and keeps its energy.
    let f = Membrane::new(Material::hyperelastic(), Qu2024 { kappa });
    let r = f.relaxation(&Stretch::equibiaxial(1.0), &[]);
    assert_eq!(r.state, TensionState::Slack);
    assert!(r.energy.d1 < 0.0 && r.material == Stretch::equibiaxial(1.0));
}

/// Central differences of every relaxed derivative at `s` (which must be wrinkled or taut).
fn check<M: MagnetTerm>(m: &Membrane<M>, s: Stretch, xi: &[f64]) {
    let h = 1e-6;
    let e = |l1: f64, l2: f64, phi: f64| m.energy(&Stretch::new(l1, l2, phi), xi);
    let fd = |f: &dyn Fn(EnergyDerivs) -> f64, i: usize| {
        let mut p = [s.l1, s.l2, s.phi];
        let mut q = p;
        p[i] += h;
        q[i] -= h;
        (f(e(p[0], p[1], p[2])) - f(e(q[0], q[1], q[2]))) / (2.0 * h)
    };
    let d = e(s.l1, s.l2, s.phi);
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() <= 1e-6 * (1.0 + b.abs()),
            "{what}: analytic {a}, finite difference {b} at {s:?}, {:?}",
            m.magnet
        );
    };
    close(d.d1, fd(&|d| d.w, 0), "dW/dλ1");
    close(d.d2, fd(&|d| d.w, 1), "dW/dλ2");
    close(d.dphi, fd(&|d| d.w, 2), "dW/dφ");
    close(d.d11, fd(&|d| d.d1, 0), "d²W/dλ1²");
    close(d.d12, fd(&|d| d.d1, 1), "d²W/dλ1dλ2");
    close(d.d22, fd(&|d| d.d2, 1), "d²W/dλ2²");
    close(d.d1phi, fd(&|d| d.d1, 2), "d²W/dλ1dφ");
    close(d.d1phi, fd(&|d| d.dphi, 0), "d²W/dφdλ1");
    close(d.d2phi, fd(&|d| d.d2, 2), "d²W/dλ2dφ");
    close(d.dphiphi, fd(&|d| d.dphi, 2), "d²W/dφ²");
}

/// For each model: a wrinkled point well inside the zone has the derivatives of its relaxed
/// energy, which lies below the unrelaxed one and has σ2 = 0.
fn check_model<M: MagnetTerm>(magnet: M) {
    let xi = if M::SHEARS {
        vec![1.1, 0.9, 0.1]
    } else {
        vec![1.1, 0.9]
    };
    let m = relaxed(viscous(), magnet);
    for (l1, phi) in [(1.4, 0.0), (1.8, 0.6), (2.3, -0.9)] {
        let taut = Stretch::new(l1, 1.5, phi);
        let nu = m.relaxation(&taut, &xi);
        assert_eq!(nu.state, TensionState::Taut, "{magnet:?} at {taut:?}");
        // Find the natural width along λ2 and go below it.
        let natural = m.relaxation(&Stretch::new(l1, 0.3, phi), &xi).material.l2;
        let s = Stretch::new(l1, 0.7 * natural, phi);
        let r = m.relaxation(&s, &xi);
        assert_eq!(r.state, TensionState::Wrinkled, "{magnet:?} at {s:?}");
        assert!(r.energy.d2 == 0.0 && r.energy.d1 > 0.0);
        assert!(r.energy.w < m.energy_unrelaxed(&s, &xi).w);
        check(&m, s, &xi);
        check(&m, taut, &xi);
        // C¹ at the boundary: W and its stresses agree just inside and just outside.
        let (a, b) = (
            m.energy(&Stretch::new(l1, natural * (1.0 - 1e-9), phi), &xi),
            m.energy(&Stretch::new(l1, natural * (1.0 + 1e-9), phi), &xi),
        );
        assert!((a.w - b.w).abs() < 1e-8 && (a.d1 - b.d1).abs() < 1e-7 && b.d2.abs() < 1e-7);
    }
}

#[test]
fn relaxed_derivatives_match_finite_differences_for_every_model() {
    check_model(NoField);
    for c in [-0.5, 0.5] {
        check_model(Qu2024 { kappa: c });
        check_model(Zhao2019 { m: c });
        check_model(Yan2023 { m: c });
        check_model(Zhao2019Free { m: c });
        check_model(Yan2023Free { m: c });
    }
}

#[test]
fn flagged_membrane_is_not_relaxed() {
    let m = Membrane::new(Material::hyperelastic(), Qu2024 { kappa: 0.5 });
    let s = Stretch::new(1.5, 0.5, 0.0);
    assert!(m.energy(&s, &[]).d2 < 0.0);
    assert_eq!(m.energy(&s, &[]), m.energy_unrelaxed(&s, &[]));
}

#[test]
fn meridional_wrinkles_relax_the_meridian() {
    let m = relaxed(Material::hyperelastic(), NoField);
    let s = Stretch::new(0.5, 1.6, 0.0);
    let r = m.relaxation(&s, &[]);
    assert_eq!(r.state, TensionState::MeridionalWrinkled);
    // ν for the neo-Hookean: λ1⁴ = 1/λ2² (the W_λ1 = 0 root).
    assert!((r.material.l1 - 1.6_f64.powf(-0.5)).abs() < 1e-13);
    assert!(r.energy.d1 == 0.0 && r.energy.d2 > 0.0);
    check(&m, s, &[]);
}
