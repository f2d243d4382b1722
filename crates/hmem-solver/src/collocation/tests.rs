//! Tests of the collocation internals: the Jacobian against finite differences of the
//! residual, and the geometric decay of the error with the degree.

use super::*;
use crate::internal::Unrelaxed;
use crate::shooting::Shooting;
use hmem_physics::{
    Material, MaxwellBranch, Membrane, NoField, Qu2024, Yan2023, Yan2023Free, Zhao2019,
    Zhao2019Free,
};

fn collocation<'a, M: MagnetTerm>(
    m: &'a Membrane<M>,
    field: &'a Unrelaxed,
    k: f64,
    tol: f64,
) -> Collocation<'a, M, Unrelaxed> {
    Collocation::new(
        Meridian {
            membrane: m,
            field,
            prestretch: k,
        },
        tol,
    )
}

/// The Jacobian and ∂res/∂P agree with central differences of the residual, at a state off
/// the solution (the cap, perturbed), for every degree of freedom.
fn check_jacobian<M: MagnetTerm>(m: &Membrane<M>, k: f64, p: f64) {
    let field = Unrelaxed::of(m);
    let c = collocation(m, &field, k, 1e-8);
    let basis = Basis::new(8);
    let w = 2 * basis.len();
    let mut u = c.cap(&basis, sphere::pole_stretch(m, k, p));
    for (i, x) in u.iter_mut().enumerate() {
        *x *= 1.0 + 0.01 * (i as f64).sin();
    }
    let pts = c.points(&basis, &u, p, None).unwrap();
    let jac = c.jacobian(&basis, &pts);
    let res_at = |u: &[f64], p: f64| {
        let pts = c.points(&basis, u, p, None).unwrap();
        c.residual(&basis, u, &pts)
    };
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for col in 0..w {
        let (mut up, mut um) = (u.clone(), u.clone());
        up[col] += h;
        um[col] -= h;
        let (rp, rm) = (res_at(&up, p), res_at(&um, p));
        for row in 0..w {
            let fd = (rp[row] - rm[row]) / (2.0 * h);
            let err = (jac[row * w + col] - fd).abs() / (1.0 + fd.abs());
            worst = worst.max(err);
            assert!(
                err < 1e-7,
                "{:?} ∂res[{row}]/∂u[{col}] = {} vs fd {fd}",
                m.magnet,
                jac[row * w + col]
            );
        }
    }
    // ∂res/∂P = −f_p (the rim row has none).
    let (rp, rm) = (res_at(&u, p + h), res_at(&u, p - h));
    let m1 = basis.len();
    for row in 0..w {
        let fd = (rp[row] - rm[row]) / (2.0 * h);
        let (node, eq) = (row % m1, row / m1);
        let analytic = if row == m1 { 0.0 } else { -pts[node].f_p[eq] };
        assert!(
            (analytic - fd).abs() < 1e-7 * (1.0 + fd.abs()),
            "{:?} ∂res[{row}]/∂P = {analytic} vs fd {fd}",
            m.magnet
        );
    }
    assert!(worst > 0.0);
}

#[test]
fn jacobian_matches_finite_differences() {
    let visc = Material::with_branches(vec![MaxwellBranch {
        fraction: 0.5,
        relaxation_time: 1.0,
    }])
    .unwrap();
    check_jacobian(&Membrane::new(Material::hyperelastic(), NoField), 1.0, 0.6);
    check_jacobian(&Membrane::new(Material::hyperelastic(), NoField), 1.1, 1.5);
    check_jacobian(
        &Membrane::new(visc.clone(), Qu2024 { kappa: 0.3 }),
        1.0,
        0.6,
    );
    check_jacobian(&Membrane::new(visc.clone(), Zhao2019 { m: -0.2 }), 1.0, 0.8);
    check_jacobian(
        &Membrane::new(visc.clone(), Zhao2019Free { m: 0.2 }),
        1.2,
        0.8,
    );
    check_jacobian(&Membrane::new(visc.clone(), Yan2023 { m: 0.2 }), 1.0, 0.8);
    check_jacobian(&Membrane::new(visc, Yan2023Free { m: -0.2 }), 1.0, 0.8);
}

/// Relative errors of (pole stretch, pole height, volume) and the coefficient tail at each
/// degree of `degrees`, against shooting at 1e-11.
fn errors<M: MagnetTerm>(m: &Membrane<M>, k: f64, p: f64, degrees: &[usize]) -> Vec<(f64, f64)> {
    let field = Unrelaxed::of(m);
    let mer = Meridian {
        membrane: m,
        field: &field,
        prestretch: k,
    };
    let reference = Shooting::new(mer.clone(), 1e-11)
        .unwrap()
        .equilibrium_at(p, None, None, &[])
        .unwrap();
    let c = Collocation::new(mer, 1e-10);
    degrees
        .iter()
        .map(|&n| {
            let (eq, tail) = c.at_degree(p, n).unwrap();
            let rel = |a: f64, b: f64| (a / b - 1.0).abs();
            let err = rel(eq.pole_stretch, reference.pole_stretch)
                .max(rel(eq.pole_height, reference.pole_height))
                .max(rel(eq.volume, reference.volume));
            (err, tail)
        })
        .collect()
}

/// The error falls geometrically with the degree, down to the reference's own error: by at
/// least 5 per two degrees, and by 10 or more per two degrees on average (the wrinkled
/// `qu2024` scene decays least regularly: 6.8 from degree 8 to 10, 22 per step on average);
/// and the coefficient tail the degree is chosen by bounds it.
#[test]
fn error_falls_geometrically_with_the_degree() {
    let hyper = Membrane::new(Material::hyperelastic(), NoField);
    let cases: [(&str, Vec<(f64, f64)>); 4] = [
        ("k = 1, P = 0.6", errors(&hyper, 1.0, 0.6, &[4, 6, 8, 10])),
        // Near the limit point (P_lim = 1.879), where the coefficients decay slowest.
        (
            "k = 1, P = 1.85",
            errors(&hyper, 1.0, 1.85, &[4, 6, 8, 10, 12, 14]),
        ),
        ("k = 1.1, P = 1.2", errors(&hyper, 1.1, 1.2, &[4, 6, 8])),
        (
            "qu2024 κ = 0.5, P = 0.2",
            errors(
                &Membrane::new(Material::hyperelastic(), Qu2024 { kappa: 0.5 }),
                1.0,
                0.2,
                &[4, 6, 8, 10, 12],
            ),
        ),
    ];
    for (name, e) in &cases {
        for w in e.windows(2) {
            assert!(w[1].0 < 0.2 * w[0].0, "{name}: {e:?}");
        }
        let steps = (e.len() - 1) as f64;
        let mean = (e[0].0 / e[e.len() - 1].0).powf(1.0 / steps);
        assert!(mean > 10.0, "{name}: {mean} per step, {e:?}");
        let last = e.last().map_or(1.0, |x| x.0);
        assert!(last < 1e-9, "{name}: {e:?}");
        for &(err, tail) in e {
            assert!(err <= tail, "{name}: error above the tail {e:?}");
        }
    }
}

/// A creeping field with a dashpot shear (free fibre of a rotating magnet, docs/model.md §3)
/// on the nodes of a history: collocation against shooting at 1e-10, pole height, volume and
/// the stretches at the nodes. The shear's torque turns the pole's meridian (z'/R there is
/// not the value from ∂φ/∂B alone: that one was 3.5e-6 off).
#[test]
fn a_sheared_dashpot_field_agrees_with_shooting() {
    use crate::radial::{NodalField, Nodes};
    let visc = Material::with_branches(vec![MaxwellBranch {
        fraction: 0.5,
        relaxation_time: 1.0,
    }])
    .unwrap();
    for m in [Zhao2019Free { m: 0.1 }, Zhao2019Free { m: -0.2 }] {
        let m = Membrane::new(visc.clone(), m);
        let nodes = Nodes::new(12);
        let mut values = Vec::new();
        for &r in &nodes.radius {
            values.extend_from_slice(&[1.03 - 0.01 * r * r, 1.03 - 0.02 * r * r, 0.01 * r * r]);
        }
        let field = NodalField {
            nodes: &nodes,
            values: &values,
            width: 3,
            per_branch: 3,
        };
        let mer = Meridian {
            membrane: &m,
            field: &field,
            prestretch: 1.0,
        };
        let s = Shooting::new(mer.clone(), 1e-10).unwrap();
        let shot = s.equilibrium_at(0.8, None, None, &nodes.radius).unwrap();
        let c = Collocation::new(mer, 1e-10);
        let col = c.equilibrium_at(0.8, None, None, &nodes.radius).unwrap();
        let close = |what: &str, a: f64, b: f64| {
            assert!(
                (a - b).abs() <= 1e-10 * b.abs().max(1.0),
                "{what}: {a} vs {b}"
            );
        };
        close("pole height", col.pole_height, shot.pole_height);
        close("volume", col.volume, shot.volume);
        for j in 0..nodes.len() {
            close("λ1", col.fields.lambda1[j], shot.fields.lambda1[j]);
            close("φ", col.fields.phi[j], shot.fields.phi[j]);
            close("z", col.fields.z[j], shot.fields.z[j]);
        }
    }
}
