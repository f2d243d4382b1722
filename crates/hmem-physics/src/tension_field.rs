//! Tension-field theory: the relaxed energy of a membrane that cannot carry compression
//! (Pipkin 1986, Steigmann 1990; docs/model.md §6).
//!
//! Where a principal stress of `W(λ1, λ2, φ)` is negative the membrane wrinkles: the material
//! takes the stretch at which that stress vanishes (its natural width), and the geometric
//! stretch is an average over the wrinkles. The relaxed energy is
//!
//! - taut (both stresses ≥ 0): `W(λ1, λ2, φ)`;
//! - wrinkled across the hoop (W_λ2 < 0, meridional tension > 0): `W(λ1, ν, φ)` with the
//!   natural width ν(λ1, φ) > λ2 the root of `W_λ2(λ1, ν, φ) = 0`;
//! - wrinkled across the meridian (W_λ1 < 0, hoop tension > 0): the same with the roles of
//!   λ1 and λ2 exchanged;
//! - slack (no tension in any direction): `W` at its unloaded minimum, all stresses zero.
//!
//! The relaxed energy is C¹; its second derivatives in the wrinkled state are the Schur
//! complement of the relaxed direction, `W̄_11 = W_11 − W_12²/W_22` and so on (docs/model.md §6).

use crate::derivs::EnergyDerivs;
use crate::stretch::Stretch;

/// How the membrane treats a compressive principal stress (scene key `wrinkling`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrinkling {
    /// The paper's model: the energy is not relaxed; a zone with σ2 < 0 is reported.
    #[default]
    Flagged,
    /// Tension-field theory: the energy is relaxed where a stress would be compressive.
    Relaxed,
}

impl Wrinkling {
    /// The scene's names, in the order of the variants.
    pub const NAMES: [&'static str; 2] = ["flagged", "relaxed"];

    pub fn name(self) -> &'static str {
        match self {
            Self::Flagged => Self::NAMES[0],
            Self::Relaxed => Self::NAMES[1],
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "flagged" => Some(Self::Flagged),
            "relaxed" => Some(Self::Relaxed),
            _ => None,
        }
    }
}

/// The tension state of a material point (docs/model.md §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TensionState {
    /// Both principal stresses ≥ 0.
    Taut,
    /// Wrinkles across the hoop direction (the meridian carries the tension).
    Wrinkled,
    /// Wrinkles across the meridian (the hoop direction carries the tension).
    MeridionalWrinkled,
    /// No tension in any direction.
    Slack,
}

impl TensionState {
    /// The code written in the `tension_state` output column.
    pub fn code(self) -> f64 {
        match self {
            Self::Taut => 0.0,
            Self::Wrinkled => 1.0,
            Self::MeridionalWrinkled => 2.0,
            Self::Slack => 3.0,
        }
    }
}

/// The relaxed energy at one point, with the stretch the material has there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Relaxation {
    pub energy: EnergyDerivs,
    /// The material stretch: the geometric one where taut, the natural width in the relaxed
    /// direction where wrinkled, the unloaded state where slack.
    pub material: Stretch,
    pub state: TensionState,
}

/// Iterations of the safeguarded Newton searches (each converges in a handful).
const MAX_ITER: usize = 80;

/// Relaxes `energy` (an energy density in (λ1, λ2, φ) with its derivatives) at `s`, given its
/// value `d` there. `d` is returned unchanged where the point is taut. The searches fail
/// (NaN energy) only if the energy has no natural width, which a neo-Hookean spring excludes.
pub fn relax(
    energy: impl Fn(&Stretch) -> EnergyDerivs,
    s: &Stretch,
    d: EnergyDerivs,
) -> Relaxation {
    let taut = Relaxation {
        energy: d,
        material: *s,
        state: TensionState::Taut,
    };
    if d.d2 < 0.0 {
        let (nu, e) = natural_width(&energy, s, &d, Direction::Hoop);
        if e.d1 > 0.0 {
            return Relaxation {
                energy: schur(e, Direction::Hoop),
                material: Stretch::new(s.l1, nu, s.phi),
                state: TensionState::Wrinkled,
            };
        }
        return slack(&energy, Stretch::new(s.l1, nu, s.phi));
    }
    if d.d1 < 0.0 {
        let (mu, e) = natural_width(&energy, s, &d, Direction::Meridian);
        if e.d2 > 0.0 {
            return Relaxation {
                energy: schur(e, Direction::Meridian),
                material: Stretch::new(mu, s.l2, s.phi),
                state: TensionState::MeridionalWrinkled,
            };
        }
        return slack(&energy, Stretch::new(mu, s.l2, s.phi));
    }
    taut
}

#[derive(Clone, Copy, PartialEq)]
enum Direction {
    /// λ2 is relaxed (wrinkles run along the meridian).
    Hoop,
    /// λ1 is relaxed.
    Meridian,
}

/// The stretch ν > current in `dir` at which that stress vanishes, with the energy there
/// (`d` is the energy at `s`): Newton on the stress, safeguarded by a bracket (the stress
/// grows with its own stretch).
fn natural_width(
    energy: &impl Fn(&Stretch) -> EnergyDerivs,
    s: &Stretch,
    d: &EnergyDerivs,
    dir: Direction,
) -> (f64, EnergyDerivs) {
    let at = |x: f64| match dir {
        Direction::Hoop => Stretch::new(s.l1, x, s.phi),
        Direction::Meridian => Stretch::new(x, s.l2, s.phi),
    };
    let parts = |e: &EnergyDerivs| match dir {
        Direction::Hoop => (e.d2, e.d22),
        Direction::Meridian => (e.d1, e.d11),
    };
    let x0 = match dir {
        Direction::Hoop => s.l2,
        Direction::Meridian => s.l1,
    };
    let (mut lo, mut hi) = (x0, f64::INFINITY);
    // The first guess fits the stress to the neo-Hookean form b x − c x⁻³ through its value
    // and slope at x0 (exact for a single neo-Hookean-type term, qu2024 included): x⁴ = c/b.
    let (stress, stiffness) = parts(d);
    let c = 0.25 * (stiffness * x0 - stress) * x0.powi(3);
    let b = (stress + c / x0.powi(3)) / x0;
    let guess = (c / b).sqrt().sqrt();
    let mut x = if guess > x0 && guess.is_finite() {
        guess
    } else {
        x0
    };
    for _ in 0..MAX_ITER {
        let e = energy(&at(x));
        let (stress, stiffness) = parts(&e);
        if stress.abs() <= 1e-15 * (1.0 + x * stiffness.abs()) {
            return (x, e);
        }
        if stress < 0.0 {
            lo = lo.max(x);
        } else {
            hi = hi.min(x);
        }
        let newton = x - stress / stiffness;
        let next = if stiffness > 0.0 && newton > lo && newton < hi {
            newton
        } else if hi.is_finite() {
            0.5 * (lo + hi)
        } else {
            2.0 * x
        };
        if (next - x).abs() <= 1e-15 * x {
            return (next, energy(&at(next)));
        }
        x = next;
    }
    (f64::NAN, nan())
}

/// The relaxed derivatives in the wrinkled state: the relaxed direction's stress is zero and
/// its stretch follows the other two variables, so the Hessian is the Schur complement.
fn schur(e: EnergyDerivs, dir: Direction) -> EnergyDerivs {
    match dir {
        Direction::Hoop => EnergyDerivs {
            w: e.w,
            d1: e.d1,
            d2: 0.0,
            dphi: e.dphi,
            d11: e.d11 - e.d12 * e.d12 / e.d22,
            d12: 0.0,
            d22: 0.0,
            d1phi: e.d1phi - e.d12 * e.d2phi / e.d22,
            d2phi: 0.0,
            dphiphi: e.dphiphi - e.d2phi * e.d2phi / e.d22,
        },
        Direction::Meridian => EnergyDerivs {
            w: e.w,
            d1: 0.0,
            d2: e.d2,
            dphi: e.dphi,
            d11: 0.0,
            d12: 0.0,
            d22: e.d22 - e.d12 * e.d12 / e.d11,
            d1phi: 0.0,
            d2phi: e.d2phi - e.d12 * e.d1phi / e.d11,
            dphiphi: e.dphiphi - e.d1phi * e.d1phi / e.d11,
        },
    }
}

/// The slack state: the unloaded minimum of `W` over (λ1, λ2) at the point's φ, found by a
/// 2 × 2 Newton iteration from `start` (a point of zero stress in one direction). The energy
/// is constant there and only its φ-derivative (a torque of the field) survives, which no
/// stress balances; the solver never meets it under pressure (docs/model.md §6).
fn slack(energy: &impl Fn(&Stretch) -> EnergyDerivs, start: Stretch) -> Relaxation {
    let mut s = start;
    for _ in 0..MAX_ITER {
        let e = energy(&s);
        let det = e.d11 * e.d22 - e.d12 * e.d12;
        if !(det > 0.0 && e.d11 > 0.0) {
            break;
        }
        let dl1 = -(e.d1 * e.d22 - e.d2 * e.d12) / det;
        let dl2 = -(e.d11 * e.d2 - e.d12 * e.d1) / det;
        // Halve the step until both stretches stay positive.
        let mut t = 1.0;
        while !(s.l1 + t * dl1 > 0.0 && s.l2 + t * dl2 > 0.0) && t > 1e-6 {
            t *= 0.5;
        }
        s = Stretch::new(s.l1 + t * dl1, s.l2 + t * dl2, s.phi);
        if (t * dl1).abs() <= 1e-14 * s.l1 && (t * dl2).abs() <= 1e-14 * s.l2 {
            let e = energy(&s);
            // The φ-derivatives of the minimum: the envelope theorem, and the Schur
            // complement of (λ1, λ2) for the second one.
            let det = e.d11 * e.d22 - e.d12 * e.d12;
            let (g1, g2) = (e.d1phi, e.d2phi);
            let ghg = (g1 * g1 * e.d22 - 2.0 * g1 * g2 * e.d12 + g2 * g2 * e.d11) / det;
            return Relaxation {
                energy: EnergyDerivs {
                    w: e.w,
                    dphi: e.dphi,
                    dphiphi: e.dphiphi - ghg,
                    ..Default::default()
                },
                material: s,
                state: TensionState::Slack,
            };
        }
    }
    Relaxation {
        energy: nan(),
        material: Stretch::new(f64::NAN, f64::NAN, s.phi),
        state: TensionState::Slack,
    }
}

fn nan() -> EnergyDerivs {
    let n = f64::NAN;
    EnergyDerivs {
        w: n,
        d1: n,
        d2: n,
        dphi: n,
        d11: n,
        d12: n,
        d22: n,
        d1phi: n,
        d2phi: n,
        dphiphi: n,
    }
}
