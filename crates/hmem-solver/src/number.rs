//! Numbers quoted in messages: short and exact enough to recognise (`1e308`, not 309 digits;
//! `-0.5`, not `-0.49999999999999994`), and never a NaN presented as a value.

use std::fmt;

/// A number as a message quotes it: rounded to 12 significant digits and written plain
/// where that is short (0 and 1e-4 ≤ |x| < 1e12), in exponent form otherwise (`1e308`,
/// `2.5e-7`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Number(pub f64);

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if !x.is_finite() {
            return write!(f, "{x}");
        }
        let rounded: f64 = format!("{x:.11e}").parse().unwrap_or(x);
        let a = rounded.abs();
        if a == 0.0 || (1e-4..1e12).contains(&a) {
            write!(f, "{rounded}")
        } else {
            write!(f, "{rounded:e}")
        }
    }
}

/// [`Number`] as a string.
pub fn number(x: f64) -> String {
    Number(x).to_string()
}

#[cfg(test)]
mod tests {
    use super::number;

    #[test]
    fn numbers_are_short() {
        assert_eq!(number(1e308), "1e308");
        assert_eq!(number(-0.49999999999999994), "-0.5");
        assert_eq!(number(0.6), "0.6");
        assert_eq!(number(2.5e-7), "2.5e-7");
        assert_eq!(number(1.8791734686239931), "1.87917346862");
        assert_eq!(number(0.0), "0");
        assert_eq!(number(123456789012.0), "123456789012");
        assert_eq!(number(1234567890123.0), "1.23456789012e12");
    }
}
