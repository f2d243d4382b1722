//! Scalar root finding (Brent's method), the robust fallback of the shooting's Newton steps.

/// Brent's root finder on a bracket `[a, b]` with `f(a)`, `f(b)` of opposite signs.
/// Stops when the bracket is shorter than `xtol` or `|f| <= ftol`. Returns the best point
/// and the number of evaluations, or `None` if the bracket is invalid or the budget is spent.
#[allow(clippy::too_many_arguments)]
pub fn brent_root(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    fa: f64,
    b: f64,
    fb: f64,
    xtol: f64,
    ftol: f64,
    max_eval: usize,
) -> Option<(f64, usize)> {
    let (mut a, mut fa, mut b, mut fb) = (a, fa, b, fb);
    if fa * fb > 0.0 || !fa.is_finite() || !fb.is_finite() {
        return None;
    }
    if fa.abs() < fb.abs() {
        std::mem::swap(&mut a, &mut b);
        std::mem::swap(&mut fa, &mut fb);
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for n in 0..max_eval {
        if fb.abs() <= ftol {
            return Some((b, n));
        }
        if fb * fc > 0.0 {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 {
            return Some((b, n));
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            if 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b);
        if !fb.is_finite() {
            return None;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_cubic_root() {
        let f = |x: f64| x * x * x - 2.0;
        let (x, n) = brent_root(f, 0.0, f(0.0), 2.0, f(2.0), 1e-14, 0.0, 100).unwrap();
        assert!((x - 2f64.cbrt()).abs() < 1e-13 && n < 15, "{x} {n}");
    }

    #[test]
    fn rejects_a_bracket_without_sign_change() {
        assert!(brent_root(|x| x, 1.0, 1.0, 2.0, 2.0, 1e-12, 0.0, 50).is_none());
    }
}
