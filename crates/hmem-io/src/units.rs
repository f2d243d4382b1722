//! The one place physical units are converted to the model's non-dimensional ones
//! (docs/model.md §2). Everything else in hmem is non-dimensional.

use std::f64::consts::PI;

/// Vacuum permeability μ0 in T·m/A (the pre-2019 exact value; the difference is 1e-10).
pub const MU_0: f64 = 4.0 * PI * 1e-7;

/// What the results' numbers are measured in.
pub const RESULT_UNITS: &str = "non-dimensional, docs/model.md §2: lengths / R0, stresses / G, \
                                pressure P = p R0 / (G H), volume / R0^3";

/// Non-dimensional magnetic coupling from remanence `br` (T), applied field `ba` (T) and
/// shear modulus `g` (Pa): `Br Ba / (μ0 G)` (docs/model.md §3).
///
/// This is `m` of zhao2019 and yan2023. For qu2024 it is the signed reading κ = Br·Ba/(μ0 G)
/// of the paper's B*², an assumption (docs/model.md §3, §7): the paper does not define B* exactly.
pub fn coupling(br: f64, ba: f64, g: f64) -> f64 {
    br * ba / (MU_0 * g)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coupling_of_the_papers_magnet() {
        // Br = μ0 M with M = 113.8 kA/m (docs/model.md §7), Ba = 0.1 T, G = 300 kPa:
        // coupling = M Ba / G = 113.8e3 * 0.1 / 300e3.
        let br = MU_0 * 113.8e3;
        let c = coupling(br, 0.1, 300e3);
        assert!((c - 113.8e3 * 0.1 / 300e3).abs() < 1e-12, "{c}");
        assert!(coupling(br, -0.1, 300e3) < 0.0);
    }
}
