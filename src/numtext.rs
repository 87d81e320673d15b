//! Numbers as RPL shows them to people (values, tables, messages): a huge number prints in
//! exponent form, `1.7e308`, never as its 309 digits. Rust's `{}` and `{:.3}` for `f64` always
//! print every integer digit. Machine formats (the trace CSV's fixed 6 decimals, JSON) keep
//! their own rules.

use std::fmt;

/// From this magnitude on a number prints in exponent form. Every integer below it prints
/// exactly in at most 15 digits.
pub const EXPONENT_FROM: f64 = 1e15;

/// Below this magnitude (and above 0) a number in a message prints in exponent form, where
/// plain decimals would be a run of zeros.
const TINY_BELOW: f64 = 1e-6;

/// The shortest exponent form that reads back as the same number: `1.7e308`, `-2e20`,
/// `1e-300`.
pub fn exponent(x: f64) -> String {
    format!("{x:e}")
}

/// Whether `x` is finite and too large for plain digits.
pub fn is_huge(x: f64) -> bool {
    x.is_finite() && x.abs() >= EXPONENT_FROM
}

/// A number in a message: the shortest text that reads back as the same number, in exponent
/// form when huge or tiny (`0.25`, `360`, `1.7e308`, `3e-9`). With a precision (`{:.3}`) it
/// prints that many decimals, as `Fixed` does (exponent form when huge).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if let Some(decimals) = f.precision() {
            return fmt::Display::fmt(&Fixed(x, decimals), f);
        }
        if is_huge(x) || (x != 0.0 && x.abs() < TINY_BELOW) {
            f.write_str(&exponent(x))
        } else if x == 0.0 {
            // Minus zero too: "-0" in a message reads as a mistake.
            f.write_str("0")
        } else {
            write!(f, "{x}")
        }
    }
}

/// A number with a fixed count of decimals (`{:.3}`), in exponent form when huge, where
/// decimals say nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fixed(pub f64, pub usize);

impl fmt::Display for Fixed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Fixed(x, decimals) = *self;
        if is_huge(x) {
            f.write_str(&exponent(x))
        } else {
            write!(f, "{x:.decimals$}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_and_tiny_numbers_print_in_exponent_form() {
        assert_eq!(Num(1.7e308).to_string(), "1.7e308");
        assert_eq!(Num(-2e20).to_string(), "-2e20");
        assert_eq!(Num(1e15).to_string(), "1e15");
        assert_eq!(Num(999_999_999_999_999.0).to_string(), "999999999999999");
        assert_eq!(Num(3e-9).to_string(), "3e-9");
        assert_eq!(Num(0.25).to_string(), "0.25");
        assert_eq!(Num(0.0).to_string(), "0");
        assert_eq!(Num(-0.0).to_string(), "0");
        assert_eq!(Num(f64::INFINITY).to_string(), "inf");
        assert_eq!(Fixed(4178.6251, 3).to_string(), "4178.625");
        assert_eq!(Fixed(1e308, 3).to_string(), "1e308");
        assert_eq!(Fixed(-1.5e16, 1).to_string(), "-1.5e16");
        assert_eq!(format!("{:.2}", Num(2.0 / 3.0)), "0.67");
        assert_eq!(format!("{:.1}", Num(1e300)), "1e300");
        assert_eq!(format!("{:.3}", Num(0.0)), "0.000");
        // Every form reads back as the same number.
        for x in [
            1.7e308,
            -2e20,
            1e15,
            3e-9,
            0.1 + 0.2,
            f64::MAX,
            f64::MIN_POSITIVE,
        ] {
            assert_eq!(Num(x).to_string().parse::<f64>().unwrap(), x);
        }
    }
}
