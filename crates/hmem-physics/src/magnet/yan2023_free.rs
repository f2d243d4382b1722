//! `yan2023` with a free through-thickness fibre (docs/model.md §3, free fibre): the
//! magnetisation turns with the polar rotation R of F = R U, and with the fibre shear γ the
//! meridional block of F is the rotation by φ of [[λ1, γ], [0, λ3]], whose polar rotation turns
//! by φ − ψ, ψ = atan(γ/S), S = λ1 + λ3. So W_mag = −m (R N3)·e_z = −m cos(φ − ψ)
//! = −m (S cos φ + γ sin φ)/√(S² + γ²), and the membrane energy is the minimum over γ of
//! `½ μ_s γ² − B γ + C + W_mag`, found by a safeguarded Newton iteration per evaluation.
//!
//! The minimiser satisfies |μ_s γ − B| ≤ |m|/S, the bracket of the bisection fallback; the
//! function is strictly convex if μ_s S² > |m|. Newton starts from one Halley step off γ = 0
//! (the leading order γ0 = (B + m sin φ/S)/μ_s with its next-order corrections), and converges
//! in 1–3 steps (fewer than 2 on average) to |Δγ| ≤ 1e-15.

use crate::derivs::EnergyDerivs;
use crate::fibre::{ShearState, Sheared, fail};
use crate::magnet::{MagnetTerm, Yan2023};
use crate::stretch::Stretch;

/// Rotation-based energy with the fibre free to shear: the membrane limit of −m (R N3)·e_z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Yan2023Free {
    pub m: f64,
}

/// Newton steps before the bisection fallback.
const NEWTON_STEPS: usize = 8;
/// Convergence: |Δγ| ≤ TOL max(1, |γ|).
const TOL: f64 = 1e-15;
/// Bisection steps at most (the bracket halves to round-off well before).
const BISECTION_STEPS: usize = 200;

/// The quantities at one (λ1, λ2, φ) that do not depend on γ.
#[derive(Clone, Copy, Debug)]
struct Point {
    m: f64,
    mu: f64,
    b: f64,
    s: f64,
    sin: f64,
    cos: f64,
}

/// γ with 1/D and 1/√D, D = S² + γ².
#[derive(Clone, Copy, Debug)]
struct Roots {
    g: f64,
    idd: f64,
    irho: f64,
}

impl Roots {
    #[inline]
    fn at(s: f64, g: f64) -> Self {
        let dd = s * s + g * g;
        let idd = 1.0 / dd;
        // 1/√D with the square root alongside the division
        Self {
            g,
            idd,
            irho: dd.sqrt() * idd,
        }
    }

    /// The same at a nearby γ: with D' = D (1 + x), 1/D' and 1/√D' by their Taylor series in
    /// x to x³ (relative error below x⁴ ≤ 1e-20) when |x| ≤ 1e-5, as after a Newton step
    /// near convergence (no division, no square root); else anew.
    #[inline]
    fn moved(self, s: f64, g: f64) -> Self {
        let x = (g - self.g) * (g + self.g) * self.idd;
        if !(x.abs() <= 1e-5) {
            return Self::at(s, g);
        }
        Self {
            g,
            idd: self.idd * (1.0 - x * (1.0 - x * (1.0 - x))),
            irho: self.irho * (1.0 - x * (0.5 - x * (0.375 - 0.3125 * x))),
        }
    }
}

impl Point {
    /// (∂W/∂γ, ∂²W/∂γ², ∂³W/∂γ³) at γ.
    #[inline]
    fn slope(&self, r: &Roots) -> (f64, f64, f64) {
        let Self {
            m,
            mu,
            b,
            s,
            sin,
            cos,
        } = *self;
        let Roots { g, idd, irho } = *r;
        let ca = (s * cos + g * sin) * irho;
        let sa = (s * sin - g * cos) * irho;
        let pg = s * idd; // ∂ψ/∂γ
        let pgg = -2.0 * g * pg * idd; // ∂²ψ/∂γ²
        let pggg = 2.0 * pg * (3.0 * g * g - s * s) * idd * idd; // ∂³ψ/∂γ³
        (
            mu * g - b - m * sa * pg,
            mu + m * (ca * pg * pg - sa * pgg),
            m * (sa * (pg * pg * pg - pggg) + 3.0 * ca * pg * pgg),
        )
    }
}

impl Yan2023Free {
    #[inline]
    fn point(&self, s: &Stretch, shear: &ShearState) -> Point {
        let (sin, cos) = s.phi.sin_cos();
        Point {
            m: self.m,
            mu: shear.mu,
            b: s.l1 * shear.bb,
            s: s.l1 + 1.0 / s.l1 * (1.0 / s.l2),
            sin,
            cos,
        }
    }

    /// The minimiser γ* with its roots (γ* NaN if none is found, or if W_γγ ≤ 0 on the way
    /// and the bisection fails too); the caller checks W_γγ at it.
    #[inline]
    fn minimiser(&self, p: &Point) -> Roots {
        if !(p.mu > 0.0 && p.s > 0.0) {
            return Roots::at(p.s, f64::NAN);
        }
        // The start: one Halley step from γ = 0, where W' = −(B + m sin φ/S),
        // W'' = μ_s + m cos φ/S² and W''' = 3 m sin φ/S³ need no square root; scaled by
        // powers of S, w1 = S³ W', w2 = S² W'', w3 = S³ W''', so that it takes one division.
        // Without its correction it is the Newton step γ1 = (B + m sin φ/S)/(μ_s + m cos φ/S²),
        // and where the curvature at 0 is too small, the leading order γ0 = (B + m sin φ/S)/μ_s.
        let (s, s2) = (p.s, p.s * p.s);
        let w1 = -(p.b * s2 + p.m * p.sin * s) * s;
        let w2 = p.mu * s2 + p.m * p.cos;
        let w3 = 3.0 * p.m * p.sin;
        let a = 2.0 * w2 * w2 * s2;
        let c = w1 * w3;
        let g = if !(w2 > 0.5 * p.mu * s2) {
            -w1 / (p.mu * s2 * s)
        } else if c.abs() < 0.5 * a {
            -2.0 * w1 * w2 * s / (a - c)
        } else {
            -w1 / (w2 * s)
        };
        let mut r = Roots::at(s, g);
        for _ in 0..NEWTON_STEPS {
            let (wg, wgg, wggg) = p.slope(&r);
            if !(wgg > 0.0) {
                break;
            }
            let step = wg / wgg;
            let g = r.g - step;
            r = r.moved(s, g);
            // Converged if the step was below the tolerance, or if the step that would follow
            // is: Newton converges quadratically, the error left after this step being about
            // |W_γγγ|/(2 W_γγ) step² (with a factor 10 of margin).
            let tol = TOL * g.abs().max(1.0);
            if step.abs() <= tol || 5.0 * wggg.abs() * step * step <= wgg * tol {
                return r;
            }
        }
        Roots::at(s, Self::bisection(p))
    }

    /// Bisection on ∂W/∂γ over the bracket [(B − |m|/S)/μ_s, (B + |m|/S)/μ_s].
    #[cold]
    fn bisection(p: &Point) -> f64 {
        let half = p.m.abs() / (p.s * p.mu);
        let centre = p.b / p.mu;
        let (mut lo, mut hi) = (centre - half, centre + half);
        if !(lo.is_finite() && hi.is_finite()) {
            return f64::NAN;
        }
        for _ in 0..BISECTION_STEPS {
            let mid = 0.5 * (lo + hi);
            if !(mid > lo && mid < hi) || hi - lo <= TOL * mid.abs().max(1.0) {
                return mid;
            }
            let (wg, _, _) = p.slope(&Roots::at(p.s, mid));
            if wg > 0.0 {
                hi = mid;
            } else if wg < 0.0 {
                lo = mid;
            } else if wg == 0.0 {
                return mid;
            } else {
                return f64::NAN;
            }
        }
        0.5 * (lo + hi)
    }

    /// The energy `½ μ_s γ² − B γ + C − m cos(φ − ψ)` and its partials in (λ1, λ2, φ, γ) at γ.
    pub fn sheared(&self, s: &Stretch, shear: &ShearState, g: f64) -> Sheared {
        let p = self.point(s, shear);
        self.sheared_at(&p, &Roots::at(p.s, g), s, shear)
    }

    #[inline]
    fn sheared_at(&self, p: &Point, r: &Roots, s: &Stretch, shear: &ShearState) -> Sheared {
        let m = self.m;
        let ShearState { mu, bb, cc } = *shear;
        let (l1, l2) = (s.l1, s.l2);
        let (i1, i2) = (1.0 / l1, 1.0 / l2);
        let l3 = i1 * i2;
        let sv = p.s;
        // S = λ1 + λ3 and its partials in (λ1, λ2)
        let s1 = 1.0 - l3 * i1;
        let s2 = -l3 * i2;
        let s11 = 2.0 * l3 * i1 * i1;
        let s12 = l3 * i1 * i2;
        let s22 = 2.0 * l3 * i2 * i2;
        let (sin, cos) = (p.sin, p.cos);
        let b = p.b;
        let c = l1 * l1 * cc;
        let Roots { g, idd, irho } = *r;
        let ca = (sv * cos + g * sin) * irho; // cos(φ − ψ) = (R N3)·e_z
        let sa = (sv * sin - g * cos) * irho; // sin(φ − ψ)
        // ψ = atan(γ/S) and its partials
        let ps = -g * idd;
        let pg = sv * idd;
        let pss = 2.0 * sv * g * idd * idd;
        let pgg = -pss;
        let psg = (g * g - sv * sv) * idd * idd;
        let (mca, msa) = (m * ca, m * sa);
        let ws = -msa * ps;
        let wss = mca * ps * ps - msa * pss;
        let wsg = mca * ps * pg - msa * psg;
        let w1phi = -mca * ps * s1;
        let w2phi = -mca * ps * s2;
        Sheared {
            x: EnergyDerivs {
                w: 0.5 * mu * g * g - b * g + c - mca,
                d1: ws * s1 - g * bb + 2.0 * l1 * cc,
                d2: ws * s2,
                dphi: msa,
                d11: wss * s1 * s1 + ws * s11 + 2.0 * cc,
                d12: wss * s1 * s2 + ws * s12,
                d22: wss * s2 * s2 + ws * s22,
                d1phi: w1phi,
                d2phi: w2phi,
                dphiphi: mca,
            },
            dg: mu * g - b - msa * pg,
            dgg: mu + mca * pg * pg - msa * pgg,
            d1g: wsg * s1 - bb,
            d2g: wsg * s2,
            dphig: -mca * pg,
        }
    }

    /// The minimiser γ* and the energy's partials there (`None` if the minimisation fails).
    #[inline]
    pub fn minimum(&self, s: &Stretch, shear: &ShearState) -> Option<(f64, Sheared)> {
        let p = self.point(s, shear);
        let r = self.minimiser(&p);
        if !r.g.is_finite() {
            return None;
        }
        Some((r.g, self.sheared_at(&p, &r, s, shear)))
    }
}

impl MagnetTerm for Yan2023Free {
    const ROTATES: bool = true;
    const SHEARS: bool = true;
    fn coupling(&self) -> f64 {
        self.m
    }
    fn with_coupling(self, c: f64) -> Self {
        Self { m: c }
    }
    /// The energy with the fibre held normal (γ = 0), as [`Yan2023`]; the membrane uses
    /// [`MagnetTerm::add_free_fibre`] instead.
    #[inline]
    fn add_to(&self, s: &Stretch, d: &mut EnergyDerivs) {
        Yan2023 { m: self.m }.add_to(s, d);
    }

    #[inline]
    fn free_fibre_shear(&self, s: &Stretch, shear: &ShearState) -> f64 {
        let p = self.point(s, shear);
        let r = self.minimiser(&p);
        if p.slope(&r).1 > crate::fibre::MIN_CURVATURE * shear.mu {
            r.g
        } else {
            f64::NAN
        }
    }

    #[inline]
    fn add_free_fibre(&self, s: &Stretch, shear: &ShearState, d: &mut EnergyDerivs) -> f64 {
        match self.minimum(s, shear) {
            Some((g, p)) if p.reduce_into(shear.mu, d) => g,
            _ => {
                fail(d);
                f64::NAN
            }
        }
    }
}
