//! The membrane's energy density: spring + Maxwell branches + magnet (docs/model.md §3).

use crate::branch::MaxwellBranch;
use crate::derivs::{EnergyDerivs, neo_hookean};
use crate::error::PhysicsError;
use crate::fibre::ShearState;
use crate::magnet::MagnetTerm;
use crate::spring::Spring;
use crate::stretch::Stretch;
use crate::tension_field::{Relaxation, TensionState, Wrinkling, relax};

/// The viscoelastic material: a spring of modulus `ga = 1 − Σ gb` in parallel with
/// Maxwell branches (docs/model.md §3; the paper uses one branch with gb = 1/2).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    spring: Spring,
    branches: Vec<MaxwellBranch>,
}

impl Material {
    /// A hyperelastic neo-Hookean material of modulus 1 (no internal variables).
    pub fn hyperelastic() -> Self {
        Self {
            spring: Spring { modulus: 1.0 },
            branches: Vec::new(),
        }
    }

    /// A material with the given branches; the spring keeps the rest of the modulus.
    pub fn with_branches(branches: Vec<MaxwellBranch>) -> Result<Self, PhysicsError> {
        let mut sum = 0.0;
        for (index, b) in branches.iter().enumerate() {
            if !(0.0..=1.0).contains(&b.fraction) {
                return Err(PhysicsError::Fraction {
                    index,
                    value: b.fraction,
                });
            }
            if !(b.relaxation_time > 0.0 && b.relaxation_time.is_finite()) {
                return Err(PhysicsError::RelaxationTime {
                    index,
                    value: b.relaxation_time,
                });
            }
            sum += b.fraction;
        }
        if sum > 1.0 + 1e-12 {
            return Err(PhysicsError::FractionSum { sum });
        }
        Ok(Self {
            spring: Spring {
                modulus: (1.0 - sum).max(0.0),
            },
            branches,
        })
    }

    /// The equilibrium (long-time) modulus `ga`.
    pub fn spring_modulus(&self) -> f64 {
        self.spring.modulus
    }

    pub fn branches(&self) -> &[MaxwellBranch] {
        &self.branches
    }

    /// The relaxed material: only the spring remains (the state as t → ∞).
    pub fn relaxed(&self) -> Self {
        Self {
            spring: self.spring,
            branches: Vec::new(),
        }
    }
}

/// Energy density `W(λ1, λ2, φ; ξ)` of the membrane with magnet term `M`, relaxed where
/// it would be compressive if `wrinkling` says so (docs/model.md §6).
#[derive(Clone, Debug, PartialEq)]
pub struct Membrane<M: MagnetTerm> {
    pub material: Material,
    pub magnet: M,
    pub wrinkling: Wrinkling,
}

impl<M: MagnetTerm> Membrane<M> {
    /// The membrane of the paper's model (wrinkles flagged, the energy not relaxed).
    pub fn new(material: Material, magnet: M) -> Self {
        Self {
            material,
            magnet,
            wrinkling: Wrinkling::Flagged,
        }
    }

    /// The same membrane with another treatment of compression.
    pub fn with_wrinkling(self, wrinkling: Wrinkling) -> Self {
        Self { wrinkling, ..self }
    }

    /// Internal variables per branch: (ξ1, ξ2), and the dashpot shear when the magnet
    /// shears the fibre ([`MagnetTerm::SHEARS`]).
    pub const fn per_branch() -> usize {
        if M::SHEARS { 3 } else { 2 }
    }

    /// Number of internal variables per material point ([`Self::per_branch`] per branch).
    pub fn n_internal(&self) -> usize {
        Self::per_branch() * self.material.branches.len()
    }

    /// The names of the internal variables, as output columns: `xi1_b`, `xi2_b` (and
    /// `shear_b`, the dashpot shear) for branch b, as in `material.maxwell[b]`.
    pub fn internal_names(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.n_internal());
        for b in 0..self.material.branches.len() {
            names.push(format!("xi1_{b}"));
            names.push(format!("xi2_{b}"));
            if M::SHEARS {
                names.push(format!("shear_{b}"));
            }
        }
        names
    }

    /// Writes the unrelaxed state of one material point (t = 0: ξ1 = ξ2 = 1, no dashpot
    /// shear) into `xi` (of length [`Self::n_internal`]).
    pub fn unrelaxed(&self, xi: &mut [f64]) {
        for (c, x) in xi.iter_mut().enumerate() {
            *x = if c % Self::per_branch() < 2 { 1.0 } else { 0.0 };
        }
    }

    /// The shear stiffness and dashpot-shear terms at one material point of a shearing
    /// membrane (`xi` holds (ξ1, ξ2, s) per branch; docs/model.md §3, free fibre).
    #[inline]
    pub fn shear_state(&self, xi: &[f64]) -> ShearState {
        let mut shear = ShearState::spring(self.material.spring.modulus);
        for (b, x) in self.material.branches.iter().zip(xi.chunks_exact(3)) {
            shear.add_branch(b.fraction, x[0], x[1], x[2]);
        }
        shear
    }

    /// The fibre shear γ* that minimises the energy (docs/model.md §3, free fibre); 0 when
    /// the fibre stays normal, NaN if the minimisation fails.
    pub fn fibre_shear(&self, s: &Stretch, xi: &[f64]) -> f64 {
        if M::SHEARS {
            let s = self.material_stretch(s, xi);
            self.magnet.free_fibre_shear(&s, &self.shear_state(xi))
        } else {
            0.0
        }
    }

    /// The tilt β of the through-thickness fibre from the normal (tan β = γ/λ3, γ the fibre
    /// shear that minimises the energy); 0 when the fibre stays normal.
    pub fn fibre_tilt(&self, s: &Stretch, xi: &[f64]) -> f64 {
        if M::SHEARS {
            let material = self.material_stretch(s, xi);
            (self.fibre_shear(s, xi) / material.l3()).atan()
        } else {
            0.0
        }
    }

    /// `W` and its derivatives, relaxed by tension-field theory where the membrane wrinkles
    /// if [`Self::wrinkling`] is [`Wrinkling::Relaxed`] (docs/model.md §6), otherwise
    /// [`Self::energy_unrelaxed`].
    #[inline]
    pub fn energy(&self, s: &Stretch, xi: &[f64]) -> EnergyDerivs {
        let d = self.energy_unrelaxed(s, xi);
        if self.wrinkling == Wrinkling::Relaxed && (d.d1 < 0.0 || d.d2 < 0.0) {
            return relax(|s| self.energy_unrelaxed(s, xi), s, d).energy;
        }
        d
    }

    /// The energy at the geometric stretch `s` with the state of the material point: with
    /// [`Wrinkling::Relaxed`] the relaxed energy and the material stretch; with
    /// [`Wrinkling::Flagged`] the energy at `s`, and the state the signs of its stresses
    /// give (the material stretch is then `s` itself, as the paper's model assumes).
    pub fn relaxation(&self, s: &Stretch, xi: &[f64]) -> Relaxation {
        let d = self.energy_unrelaxed(s, xi);
        match self.wrinkling {
            Wrinkling::Relaxed => relax(|s| self.energy_unrelaxed(s, xi), s, d),
            Wrinkling::Flagged => Relaxation {
                energy: d,
                material: *s,
                state: match (d.d1 < 0.0, d.d2 < 0.0) {
                    (false, false) => TensionState::Taut,
                    (false, true) => TensionState::Wrinkled,
                    (true, false) => TensionState::MeridionalWrinkled,
                    (true, true) => TensionState::Slack,
                },
            },
        }
    }

    /// The stretch the material has at geometric stretch `s`: `s` itself unless the
    /// energy is relaxed and the point wrinkled or slack there.
    #[inline]
    fn material_stretch(&self, s: &Stretch, xi: &[f64]) -> Stretch {
        match self.wrinkling {
            Wrinkling::Flagged => *s,
            Wrinkling::Relaxed => self.relaxation(s, xi).material,
        }
    }

    /// `W` and its derivatives at the stretch `s` itself (not relaxed); `xi` holds (ξ1, ξ2)
    /// of each branch in order (empty for a hyperelastic material), and the dashpot shear s
    /// after them when the magnet shears the fibre. For a shearing magnet `W` is the minimum
    /// over the fibre shear (docs/model.md §3, free fibre), all NaN if that minimisation fails.
    #[inline]
    pub fn energy_unrelaxed(&self, s: &Stretch, xi: &[f64]) -> EnergyDerivs {
        let mut d = self.material.spring.energy(s);
        if !self.material.branches.is_empty() {
            d += self.branches_energy(s, xi);
        }
        if M::SHEARS {
            let mut shear = ShearState::spring(self.material.spring.modulus);
            for (b, x) in self.material.branches.iter().zip(xi.chunks_exact(3)) {
                shear.add_branch(b.fraction, x[0], x[1], x[2]);
            }
            self.magnet.add_free_fibre(s, &shear, &mut d);
            return d;
        }
        self.magnet.add_to(s, &mut d);
        d
    }

    /// The energy of all Maxwell branches at `s`. Each is the neo-Hookean form
    /// g/2 (a λ1² + b λ2² + c λ3² − 3) of `derivs`, linear in (g a, g b, g c): with several
    /// branches those are summed first and the form evaluated once (a scene with many
    /// branches spends its time here); one branch takes its own form, as always.
    #[inline]
    fn branches_energy(&self, s: &Stretch, xi: &[f64]) -> EnergyDerivs {
        let branches = &self.material.branches;
        let stride = Self::per_branch();
        match branches.len() {
            0 => EnergyDerivs::default(),
            1 => branches[0].energy(s, xi[0], xi[1]),
            _ => {
                let (mut a, mut b, mut c, mut g) = (0.0, 0.0, 0.0, 0.0);
                for (br, x) in branches.iter().zip(xi.chunks_exact(stride)) {
                    let (x1, x2) = (x[0] * x[0], x[1] * x[1]);
                    let inv = br.fraction / (x1 * x2);
                    a += inv * x2;
                    b += inv * x1;
                    c += br.fraction * x1 * x2;
                    g += br.fraction;
                }
                let mut d = neo_hookean(1.0, a, b, c, s.l1, s.l2);
                // The form's constant is −3/2 per unit g.
                d.w += 1.5 * (1.0 - g);
                d
            }
        }
    }

    /// `dξ/dt` of every branch at one material point (docs/model.md §5), written into `rate`;
    /// with a shearing magnet also ds/dt, at the fibre shear that minimises the energy. The
    /// dashpots follow the material stretch (docs/model.md §6: at a wrinkled point the
    /// natural width, not r/R).
    pub fn internal_rate(&self, s: &Stretch, xi: &[f64], rate: &mut [f64]) {
        let s = &self.material_stretch(s, xi);
        if M::SHEARS {
            let gamma = self.fibre_shear(s, xi);
            for ((b, x), r) in self
                .material
                .branches
                .iter()
                .zip(xi.chunks_exact(3))
                .zip(rate.chunks_exact_mut(3))
            {
                r.copy_from_slice(&b.rate_sheared(s, x[0], x[1], x[2], gamma));
            }
            return;
        }
        for ((b, x), r) in self
            .material
            .branches
            .iter()
            .zip(xi.chunks_exact(2))
            .zip(rate.chunks_exact_mut(2))
        {
            let v = b.rate(s, x[0], x[1]);
            r[0] = v[0];
            r[1] = v[1];
        }
    }

    /// Total dissipation rate of all branches at one material point (at its material
    /// stretch, as [`Self::internal_rate`]).
    pub fn dissipation_rate(&self, s: &Stretch, xi: &[f64]) -> f64 {
        let s = &self.material_stretch(s, xi);
        if M::SHEARS {
            let gamma = self.fibre_shear(s, xi);
            return self
                .material
                .branches
                .iter()
                .zip(xi.chunks_exact(3))
                .map(|(b, x)| b.dissipation_rate_sheared(s, x[0], x[1], x[2], gamma))
                .sum();
        }
        self.material
            .branches
            .iter()
            .zip(xi.chunks_exact(2))
            .map(|(b, x)| b.dissipation_rate(s, x[0], x[1]))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::magnet::{NoField, Qu2024, Yan2023, Yan2023Free, Zhao2019, Zhao2019Free};

    /// Central-difference check of every first and second derivative of `W`.
    fn check_derivatives<M: MagnetTerm>(m: &Membrane<M>, s: Stretch, xi: &[f64]) {
        let h = 1e-5;
        let e = |l1: f64, l2: f64, phi: f64| m.energy(&Stretch::new(l1, l2, phi), xi);
        let d = e(s.l1, s.l2, s.phi);
        let fd = |f: &dyn Fn(f64, f64, f64) -> f64, i: usize| {
            let mut p = [s.l1, s.l2, s.phi];
            let mut q = p;
            p[i] += h;
            q[i] -= h;
            (f(p[0], p[1], p[2]) - f(q[0], q[1], q[2])) / (2.0 * h)
        };
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= 1e-7 * (1.0 + b.abs()),
                "{what}: analytic {a}, finite difference {b} at {s:?}, {M:?}",
                M = m.magnet
            );
        };
        close(d.d1, fd(&|a, b, c| e(a, b, c).w, 0), "dW/dλ1");
        close(d.d2, fd(&|a, b, c| e(a, b, c).w, 1), "dW/dλ2");
        close(d.dphi, fd(&|a, b, c| e(a, b, c).w, 2), "dW/dφ");
        close(d.d11, fd(&|a, b, c| e(a, b, c).d1, 0), "d²W/dλ1²");
        close(d.d12, fd(&|a, b, c| e(a, b, c).d1, 1), "d²W/dλ1dλ2");
        close(d.d12, fd(&|a, b, c| e(a, b, c).d2, 0), "d²W/dλ2dλ1");
        close(d.d22, fd(&|a, b, c| e(a, b, c).d2, 1), "d²W/dλ2²");
        close(d.d1phi, fd(&|a, b, c| e(a, b, c).d1, 2), "d²W/dλ1dφ");
        close(d.d1phi, fd(&|a, b, c| e(a, b, c).dphi, 0), "d²W/dφdλ1");
        close(d.d2phi, fd(&|a, b, c| e(a, b, c).d2, 2), "d²W/dλ2dφ");
        close(d.d2phi, fd(&|a, b, c| e(a, b, c).dphi, 1), "d²W/dφdλ2");
        close(d.dphiphi, fd(&|a, b, c| e(a, b, c).dphi, 2), "d²W/dφ²");
    }

    fn viscous() -> Material {
        Material::with_branches(vec![
            MaxwellBranch {
                fraction: 0.3,
                relaxation_time: 1.0,
            },
            MaxwellBranch {
                fraction: 0.2,
                relaxation_time: 5.0,
            },
        ])
        .unwrap()
    }

    const POINTS: [(f64, f64, f64); 4] = [
        (1.0, 1.0, 0.0),
        (1.7, 1.2, -0.6),
        (0.8, 2.3, -2.1),
        (2.9, 1.1, 0.4),
    ];

    #[test]
    fn derivatives_match_finite_differences_for_every_term() {
        let xi = [1.1, 0.9, 1.3, 1.05];
        for (l1, l2, phi) in POINTS {
            let s = Stretch::new(l1, l2, phi);
            check_derivatives(&Membrane::new(Material::hyperelastic(), NoField), s, &[]);
            check_derivatives(&Membrane::new(viscous(), NoField), s, &xi);
            for c in [-0.7, 0.3] {
                check_derivatives(&Membrane::new(viscous(), Qu2024 { kappa: c }), s, &xi);
                check_derivatives(&Membrane::new(viscous(), Zhao2019 { m: c }), s, &xi);
                check_derivatives(&Membrane::new(viscous(), Yan2023 { m: c }), s, &xi);
            }
        }
    }

    #[test]
    fn free_fibre_derivatives_match_finite_differences() {
        // (ξ1, ξ2, s) per branch: stretched, compressed and sheared dashpots
        let xi = [1.1, 0.9, 0.15, 1.3, 1.05, -0.2];
        let points = POINTS
            .into_iter()
            .chain([(1.3, 1.3, 0.5), (0.7, 1.9, 1.4), (2.2, 0.9, -1.0)]);
        for (l1, l2, phi) in points {
            let s = Stretch::new(l1, l2, phi);
            for m in [-0.5, -0.1, 0.1, 0.5] {
                let hyper = Material::hyperelastic;
                check_derivatives(&Membrane::new(hyper(), Zhao2019Free { m }), s, &[]);
                check_derivatives(&Membrane::new(hyper(), Yan2023Free { m }), s, &[]);
                check_derivatives(&Membrane::new(viscous(), Zhao2019Free { m }), s, &xi);
                check_derivatives(&Membrane::new(viscous(), Yan2023Free { m }), s, &xi);
                let e = Membrane::new(viscous(), Yan2023Free { m }).energy(&s, &xi);
                assert!(e.w.is_finite() && e.dphiphi.is_finite(), "{e:?}");
            }
        }
    }

    #[test]
    fn several_branches_sum_to_their_own_energies() {
        let m = Membrane::new(viscous(), NoField);
        let xi = [1.1, 0.9, 1.3, 1.05];
        for (l1, l2, phi) in POINTS {
            let s = Stretch::new(l1, l2, phi);
            let mut sum = m.material.spring.energy(&s);
            for (b, x) in m.material.branches.iter().zip(xi.chunks_exact(2)) {
                sum += b.energy(&s, x[0], x[1]);
            }
            let got = m.energy(&s, &xi);
            for (a, b) in [
                (got.w, sum.w),
                (got.d1, sum.d1),
                (got.d2, sum.d2),
                (got.d11, sum.d11),
                (got.d12, sum.d12),
                (got.d22, sum.d22),
            ] {
                assert!(
                    (a - b).abs() <= 1e-14 * (1.0 + b.abs()),
                    "{got:?} vs {sum:?}"
                );
            }
        }
    }

    #[test]
    fn unit_internal_variables_give_modulus_one() {
        let m = Membrane::new(viscous(), NoField);
        let h = Membrane::new(Material::hyperelastic(), NoField);
        for (l1, l2, phi) in POINTS {
            let s = Stretch::new(l1, l2, phi);
            let a = m.energy(&s, &[1.0; 4]);
            let b = h.energy(&s, &[]);
            assert!((a.w - b.w).abs() < 1e-13 && (a.d1 - b.d1).abs() < 1e-13);
            assert!((a.d22 - b.d22).abs() < 1e-13);
        }
    }

    #[test]
    fn zero_coupling_is_the_plain_membrane() {
        let plain = Membrane::new(viscous(), NoField);
        let xi = [1.1, 0.9, 1.3, 1.05];
        for (l1, l2, phi) in POINTS {
            let s = Stretch::new(l1, l2, phi);
            let p = plain.energy(&s, &xi);
            assert_eq!(
                Membrane::new(viscous(), Qu2024 { kappa: 0.0 }).energy(&s, &xi),
                EnergyDerivs { w: p.w, ..p }
            );
            assert_eq!(
                Membrane::new(viscous(), Zhao2019 { m: 0.0 })
                    .energy(&s, &xi)
                    .d1,
                p.d1
            );
            assert_eq!(
                Membrane::new(viscous(), Yan2023 { m: 0.0 }).energy(&s, &xi),
                p
            );
        }
    }

    #[test]
    fn invalid_branches_are_rejected() {
        let b = |fraction, relaxation_time| MaxwellBranch {
            fraction,
            relaxation_time,
        };
        assert!(matches!(
            Material::with_branches(vec![b(0.6, 1.0), b(0.6, 1.0)]),
            Err(PhysicsError::FractionSum { .. })
        ));
        assert!(matches!(
            Material::with_branches(vec![b(0.5, -1.0)]),
            Err(PhysicsError::RelaxationTime { index: 0, .. })
        ));
        assert!(matches!(
            Material::with_branches(vec![b(f64::NAN, 1.0)]),
            Err(PhysicsError::Fraction { .. })
        ));
    }
}
