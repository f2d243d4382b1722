//! The membrane with a free through-thickness fibre (docs/model.md §3, free fibre) and the
//! dashpot shear of its Maxwell branches (docs/model.md §5): the limits it must reproduce
//! (m = 0, the closed form of `zhao2019`, the relaxed state, `qu2024` unchanged), the
//! thermodynamics of the branches, the asymptotics of `yan2023` and its failure.

use hmem_physics::{
    EnergyDerivs, Fibre, Magnet, MagnetModel, MagnetTerm, MagnetVisitor, Material, MaxwellBranch,
    Membrane, Qu2024, ShearState, Stretch, Yan2023, Yan2023Free, Zhao2019, Zhao2019Free,
    visit_magnet,
};

fn viscous() -> Material {
    Material::with_branches(vec![
        MaxwellBranch {
            fraction: 0.3,
            relaxation_time: 1.0,
        },
        MaxwellBranch {
            fraction: 0.2,
            relaxation_time: 2.0,
        },
    ])
    .unwrap()
}

const POINTS: [(f64, f64, f64); 5] = [
    (1.0, 1.0, 0.0),
    (1.7, 1.2, -0.6),
    (0.8, 2.3, -2.1),
    (2.9, 1.1, 0.4),
    (1.3, 1.3, 0.5),
];

const COUPLINGS: [f64; 4] = [-0.5, -0.1, 0.1, 0.5];

fn all_nan(d: &EnergyDerivs) -> bool {
    [
        d.w, d.d1, d.d2, d.dphi, d.d11, d.d12, d.d22, d.d1phi, d.d2phi, d.dphiphi,
    ]
    .iter()
    .all(|v| v.is_nan())
}

/// (ξ1, ξ2) per branch for the normal fibre, and the same with s = `shear` for the free one.
fn states(shear: f64) -> ([f64; 4], [f64; 6]) {
    ([1.1, 0.9, 1.3, 1.05], [1.1, 0.9, shear, 1.3, 1.05, shear])
}

#[test]
fn zero_coupling_is_the_normal_fibre_exactly() {
    let (xn, xf) = states(0.0);
    for (l1, l2, phi) in POINTS {
        let s = Stretch::new(l1, l2, phi);
        for (normal, free) in [
            (
                Membrane::new(viscous(), Zhao2019 { m: 0.0 }).energy(&s, &xn),
                Membrane::new(viscous(), Zhao2019Free { m: 0.0 }).energy(&s, &xf),
            ),
            (
                Membrane::new(viscous(), Yan2023 { m: 0.0 }).energy(&s, &xn),
                Membrane::new(viscous(), Yan2023Free { m: 0.0 }).energy(&s, &xf),
            ),
            (
                Membrane::new(Material::hyperelastic(), Yan2023 { m: 0.0 }).energy(&s, &[]),
                Membrane::new(Material::hyperelastic(), Yan2023Free { m: 0.0 }).energy(&s, &[]),
            ),
        ] {
            assert_eq!(normal, free, "at {s:?}");
        }
        let free = Membrane::new(viscous(), Yan2023Free { m: 0.0 });
        let normal = Membrane::new(viscous(), Yan2023 { m: 0.0 });
        let (mut rn, mut rf) = ([0.0; 4], [0.0; 6]);
        normal.internal_rate(&s, &xn, &mut rn);
        free.internal_rate(&s, &xf, &mut rf);
        assert_eq!([rf[0], rf[1], rf[3], rf[4]], rn);
        // no field and no dashpot shear: the shear stays 0
        assert_eq!([rf[2], rf[5]], [0.0, 0.0]);
        assert_eq!(free.fibre_tilt(&s, &xf), 0.0);
        assert_eq!(
            free.dissipation_rate(&s, &xf),
            normal.dissipation_rate(&s, &xn)
        );
        // with a field the fibre shears (except where sin φ = 0) and drives the dashpot
        let zhao = Membrane::new(viscous(), Zhao2019Free { m: 0.1 });
        zhao.internal_rate(&s, &xf, &mut rf);
        assert_eq!(phi == 0.0, rf[2] == 0.0, "{rf:?} at {s:?}");
    }
}

#[test]
fn hyperelastic_zhao2019_free_is_the_closed_form() {
    for (l1, l2, phi) in POINTS {
        let s = Stretch::new(l1, l2, phi);
        for m in COUPLINGS {
            let membrane = Membrane::new(Material::hyperelastic(), Zhao2019Free { m });
            let l3 = s.l3();
            let closed = 0.5 * (l1 * l1 + l2 * l2 + l3 * l3 - 3.0)
                - m * l3 * phi.cos()
                - 0.5 * m * m * phi.sin().powi(2);
            let w = membrane.energy(&s, &[]).w;
            assert!(
                (w - closed).abs() <= 1e-14 * closed.abs().max(1.0),
                "{w} vs {closed}"
            );
            let tilt = membrane.fibre_tilt(&s, &[]);
            let want = (m * phi.sin() / l3).atan();
            assert!((tilt - want).abs() <= 1e-15, "{tilt} vs {want}");
            // the relaxed material: the shear stiffness is ga
            let relaxed = Membrane::new(viscous().relaxed(), Zhao2019Free { m });
            let ga = viscous().spring_modulus();
            let closed = 0.5 * ga * (l1 * l1 + l2 * l2 + l3 * l3 - 3.0)
                - m * l3 * phi.cos()
                - 0.5 * m * m * phi.sin().powi(2) / ga;
            let w = relaxed.energy(&s, &[]).w;
            assert!(
                (w - closed).abs() <= 1e-14 * closed.abs().max(1.0),
                "{w} vs {closed}"
            );
        }
    }
}

/// Golden-section minimisation of `f` on [a, b] (unimodal).
fn golden(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..200 {
        let (c, d) = (b - r * (b - a), a + r * (b - a));
        if f(c) < f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

struct EnergyAt(Stretch, bool);

impl MagnetVisitor for EnergyAt {
    type Output = (bool, EnergyDerivs);
    fn visit<M: MagnetTerm>(self, term: M) -> Self::Output {
        let xi = [1.2, 0.95];
        let material = Material::with_branches(vec![MaxwellBranch {
            fraction: 0.4,
            relaxation_time: 1.0,
        }])
        .unwrap();
        let membrane = Membrane::new(material, term);
        let mut state = vec![0.0; membrane.n_internal()];
        membrane.unrelaxed(&mut state);
        let xi = if self.1 { &xi[..] } else { &state[..] };
        (M::SHEARS, membrane.energy(&self.0, xi))
    }
}

#[test]
fn qu2024_does_not_see_the_fibre() {
    for (l1, l2, phi) in POINTS {
        let s = Stretch::new(l1, l2, phi);
        for kappa in [-0.4, 0.3] {
            for fibre in Fibre::ALL {
                let magnet = Some(Magnet {
                    model: MagnetModel::Qu2024,
                    coupling: kappa,
                    fibre,
                });
                let (shears, e) = visit_magnet(magnet, EnergyAt(s, true));
                assert!(!shears);
                let today = Membrane::new(
                    Material::with_branches(vec![MaxwellBranch {
                        fraction: 0.4,
                        relaxation_time: 1.0,
                    }])
                    .unwrap(),
                    Qu2024 { kappa },
                )
                .energy(&s, &[1.2, 0.95]);
                assert_eq!(e, today);
            }
            // Brute force over the fibre shear γ: the elastic shear energy ½ μ_s γ² plus the
            // printed form (κ/2)(d·n)² = (κ/2) λ3² (blind to γ), or the 3D form
            // (κ/2)|F N3|² = (κ/2)(λ3² + γ²): the minimiser is γ = 0 and the minimum is
            // today's energy.
            let membrane = Membrane::new(Material::hyperelastic(), Qu2024 { kappa });
            let today = membrane.energy(&s, &[]).w;
            let mu = 1.0;
            for solid in [false, true] {
                let k = if solid { kappa } else { 0.0 };
                let f = |g: f64| today + 0.5 * (mu + k) * g * g;
                let g = golden(f, -1.3, 0.9);
                assert!(g.abs() < 1e-7, "γ* = {g}");
                assert!((f(g) - today).abs() <= 1e-15 * today.abs().max(1.0));
            }
        }
    }
    // the free fibre does change zhao2019 and yan2023
    let s = Stretch::new(1.3, 1.2, 0.5);
    for model in [MagnetModel::Zhao2019, MagnetModel::Yan2023] {
        let at = |fibre| {
            let magnet = Some(Magnet {
                model,
                coupling: 0.1,
                fibre,
            });
            visit_magnet(magnet, EnergyAt(s, false))
        };
        let (free, normal) = (at(Fibre::Free), at(Fibre::Normal));
        assert!(free.0 && !normal.0);
        assert!(free.1.w < normal.1.w - 1e-5, "{free:?} {normal:?}");
    }
}

/// The shear of the branch spring f = ξ2 (ξ1 γ − λ1 s) and its squared elastic stretches.
fn branch_state(s: &Stretch, x: &[f64], gamma: f64) -> (f64, f64, f64, f64) {
    let (x1, x2, sh) = (x[0], x[1], x[2]);
    let e1 = (s.l1 / x1).powi(2);
    let e2 = (s.l2 / x2).powi(2);
    let e3 = (s.l3() * x1 * x2).powi(2);
    (e1, e2, e3, x2 * (x1 * gamma - s.l1 * sh))
}

fn check_branches<M: MagnetTerm>(term: M) {
    let material = viscous();
    let membrane = Membrane::new(material.clone(), term);
    assert_eq!(Membrane::<M>::per_branch(), 3);
    let xis: [[f64; 6]; 3] = [
        [1.0, 1.0, 0.0, 1.0, 1.0, 0.0],
        [1.1, 0.9, 0.15, 1.3, 1.05, -0.2],
        [1.6, 1.4, 0.3, 0.8, 1.2, 0.05],
    ];
    for (l1, l2, phi) in POINTS {
        let s = Stretch::new(l1, l2, phi);
        for xi in &xis {
            let gamma = membrane.fibre_shear(&s, xi);
            let mut rate = [0.0; 6];
            membrane.internal_rate(&s, xi, &mut rate);
            let d = membrane.dissipation_rate(&s, xi);
            // the closed form gb/(2τ)(tr Ce² − I²/3), tr Ce² = e1² + e2² + ê3² + 2 e1 f²
            let mut closed = 0.0;
            for (b, x) in material.branches().iter().zip(xi.chunks_exact(3)) {
                let (e1, e2, e3, f) = branch_state(&s, x, gamma);
                let e3h = e3 + f * f;
                let i = e1 + e2 + e3h;
                let tr = e1 * e1 + e2 * e2 + e3h * e3h + 2.0 * e1 * f * f;
                closed += b.fraction / (2.0 * b.relaxation_time) * (tr - i * i / 3.0);
            }
            assert!(d >= 0.0 && closed >= 0.0, "{d} {closed}");
            assert!(
                (d - closed).abs() <= 1e-12 * closed.max(1.0),
                "{d} vs {closed} at {s:?} {xi:?}"
            );
            // D = −∂W/∂q · dq/dt with ∂W/∂q of the reduced energy by central differences
            let h = 1e-6;
            let mut fd = 0.0;
            for (c, r) in rate.iter().enumerate() {
                let (mut p, mut q) = (*xi, *xi);
                p[c] += h;
                q[c] -= h;
                let dw = (membrane.energy(&s, &p).w - membrane.energy(&s, &q).w) / (2.0 * h);
                fd -= dw * r;
            }
            assert!(
                (fd - d).abs() <= 1e-7 * d.abs().max(1.0),
                "{fd} vs {d} at {s:?} {xi:?}"
            );
        }
    }
}

#[test]
fn the_dashpot_shear_dissipates() {
    for m in COUPLINGS {
        check_branches(Zhao2019Free { m });
        check_branches(Yan2023Free { m });
    }
}

/// Integrates one material point at fixed stretch from the unrelaxed state to t = 80 τ
/// (classical RK4) and checks that it reaches the relaxed state: the spring-only membrane
/// with a free fibre, ξ1 = λ1, ξ2 = λ2 and s = γ in every branch.
fn relaxes<M: MagnetTerm>(term: M) {
    let material = viscous();
    let membrane = Membrane::new(material.clone(), term);
    let relaxed = Membrane::new(material.relaxed(), term);
    let s = Stretch::new(1.3, 1.2, 0.5);
    let mut y = vec![0.0; membrane.n_internal()];
    membrane.unrelaxed(&mut y);
    assert_eq!(y, [1.0, 1.0, 0.0, 1.0, 1.0, 0.0]);
    let rate = |y: &[f64]| {
        let mut r = vec![0.0; y.len()];
        membrane.internal_rate(&s, y, &mut r);
        r
    };
    let tau_max = 2.0;
    let dt = 0.01;
    let steps = (80.0 * tau_max / dt) as usize;
    for _ in 0..steps {
        let k1 = rate(&y);
        let at =
            |k: &[f64], c: f64| -> Vec<f64> { y.iter().zip(k).map(|(a, b)| a + c * b).collect() };
        let k2 = rate(&at(&k1, 0.5 * dt));
        let k3 = rate(&at(&k2, 0.5 * dt));
        let k4 = rate(&at(&k3, dt));
        for (i, v) in y.iter_mut().enumerate() {
            *v += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    let gamma = membrane.fibre_shear(&s, &y);
    let want = relaxed.energy(&s, &[]);
    let got = membrane.energy(&s, &y);
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() <= 1e-10 * b.abs().max(1.0),
            "{what}: {a} vs {b} ({term:?})"
        );
    };
    close(gamma, relaxed.fibre_shear(&s, &[]), "γ");
    for x in y.chunks_exact(3) {
        close(x[0], s.l1, "ξ1");
        close(x[1], s.l2, "ξ2");
        close(x[2], gamma, "s");
    }
    close(got.w, want.w, "W");
    close(got.d1, want.d1, "s1");
    close(got.d2, want.d2, "s2");
    close(got.dphi, want.dphi, "W_φ");
    assert!(gamma.abs() > 0.01, "the fibre shears: {gamma}");
}

#[test]
fn a_material_point_relaxes_to_the_spring_with_a_free_fibre() {
    relaxes(Zhao2019Free { m: 0.1 });
    relaxes(Yan2023Free { m: 0.1 });
    relaxes(Yan2023Free { m: -0.5 });
}

#[test]
fn yan2023_free_is_the_leading_order_to_o_m3() {
    for (l1, l2, phi) in POINTS.into_iter().skip(1) {
        let s = Stretch::new(l1, l2, phi);
        for mu in [1.0, 0.7] {
            let shear = ShearState::spring(mu);
            let sv = l1 + s.l3();
            let (sin, cos) = phi.sin_cos();
            // the fibre's gain over the normal fibre, minus its leading order
            let error = |m: f64| {
                let mut d = EnergyDerivs::default();
                Yan2023Free { m }.add_free_fibre(&s, &shear, &mut d);
                let gain = d.w + m * cos;
                gain + m * m * sin * sin / (2.0 * mu * sv * sv)
            };
            let (e1, e2) = (error(0.01), error(0.02));
            let ratio = e2 / e1;
            assert!((ratio - 8.0).abs() < 0.1, "ratio {ratio} at {s:?}");
            // the next term of derivation.md: + m³ cos φ sin²φ/(2 μ_s² S⁴)
            let next = 1e-6 * cos * sin * sin / (2.0 * mu * mu * sv.powi(4));
            assert!((e1 / next - 1.0).abs() < 0.02, "{e1} vs {next}");
        }
    }
}

#[test]
fn yan2023_free_fails_with_nan_where_the_fibre_flips() {
    // one branch gb = 0.5, relaxed: μ_s = ga = 0.5, S = λ1 + λ3 = 1, so μ_s S² = |m|
    let material = Material::with_branches(vec![MaxwellBranch {
        fraction: 0.5,
        relaxation_time: 1.0,
    }])
    .unwrap();
    let membrane = Membrane::new(material.relaxed(), Yan2023Free { m: -0.5 });
    let s = Stretch::new(0.5, 4.0, 0.0);
    assert!(all_nan(&membrane.energy(&s, &[])));
    assert!(membrane.fibre_tilt(&s, &[]).is_nan());
    // just inside the convex region it is fine
    let ok = Membrane::new(material.relaxed(), Yan2023Free { m: -0.45 });
    let e = ok.energy(&s, &[]);
    assert!(e.w.is_finite() && e.dphiphi.is_finite(), "{e:?}");
    // non-finite input: NaN, no panic, for both free models and the branches' rates
    let viscous = Membrane::new(material, Yan2023Free { m: 0.3 });
    for bad in [
        Stretch::new(f64::NAN, 1.0, 0.0),
        Stretch::new(1.0, 1.0, f64::INFINITY),
        Stretch::new(-1.0, 1.0, 0.2),
    ] {
        assert!(all_nan(&viscous.energy(&bad, &[1.0, 1.0, 0.0])), "{bad:?}");
        let z = Membrane::new(Material::hyperelastic(), Zhao2019Free { m: 0.3 });
        assert!(z.energy(&bad, &[]).w.is_nan() || bad.l1 < 0.0);
        let mut r = [0.0; 3];
        viscous.internal_rate(&bad, &[1.0, 1.0, 0.0], &mut r);
        assert!(r.iter().all(|v| v.is_nan()), "{r:?}");
    }
    let mut d = EnergyDerivs::default();
    let g = Yan2023Free { m: 0.3 }.add_free_fibre(&s, &ShearState::spring(0.0), &mut d);
    assert!(g.is_nan() && all_nan(&d));
    let g = Zhao2019Free { m: 0.3 }.add_free_fibre(&s, &ShearState::spring(-1.0), &mut d);
    assert!(g.is_nan() && all_nan(&d));
}

/// The global minimiser over γ by a dense scan of the bracket and golden-section refinement.
fn brute_minimiser(term: Yan2023Free, s: &Stretch, shear: &ShearState) -> f64 {
    let w = |g: f64| term.sheared(s, shear, g).x.w;
    let sv = s.l1 + s.l3();
    let half = term.m.abs() / sv / shear.mu;
    let c = s.l1 * shear.bb / shear.mu;
    let n = 4000;
    let grid = |k: usize| c - half + 2.0 * half * k as f64 / n as f64;
    let k = (0..=n)
        .min_by(|&a, &b| w(grid(a)).total_cmp(&w(grid(b))))
        .unwrap();
    golden(w, grid(k.saturating_sub(1)), grid((k + 1).min(n)))
}

#[test]
fn yan2023_free_finds_the_minimiser_near_the_loss_of_convexity() {
    // μ_s S² close to |m|: Newton may leave for the bisection; the result is the global
    // minimiser wherever W_γγ > 0 there, else NaN.
    let mut found = 0;
    for l2 in [3.0, 3.5, 3.9] {
        for phi in [0.0, 0.05, 0.3, 1.0, 2.5, 3.0] {
            for m in [-0.5, 0.5] {
                let s = Stretch::new(0.5, l2, phi);
                let shear = ShearState {
                    mu: 0.5,
                    bb: 0.02,
                    cc: 0.0,
                };
                let term = Yan2023Free { m };
                let g = term.free_fibre_shear(&s, &shear);
                let b = brute_minimiser(term, &s, &shear);
                if g.is_nan() {
                    assert!(term.sheared(&s, &shear, b).dgg < 1e-6, "{s:?} {m}");
                    continue;
                }
                found += 1;
                assert!(term.sheared(&s, &shear, g).dgg > 0.0);
                let (wg, wb) = (
                    term.sheared(&s, &shear, g).x.w,
                    term.sheared(&s, &shear, b).x.w,
                );
                assert!(
                    wg <= wb + 1e-14,
                    "{g} ({wg}) vs brute force {b} ({wb}) at {s:?} {m}"
                );
                assert!((g - b).abs() < 1e-5, "{g} vs {b} at {s:?} {m}");
            }
        }
    }
    assert!(found > 20, "{found}");
}
