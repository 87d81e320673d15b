//! Documented ranges of numbers read from files, and the readable form of a number in a message.
//!
//! Robot files (`robot::ranges`) and cell files (`cell::ranges`) bound every number to a range
//! that holds any real arm or cell with a wide margin (lengths to 100 m, angles to one turn,
//! ...), so that the kinematics, the planner, the servo and the world never meet a number whose
//! squares or sums overflow. A number outside its range is a located `out_of_range` diagnostic
//! that names the range. This module depends on nothing.

/// An inclusive range of a quantity, with its unit as a message writes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    pub min: f64,
    pub max: f64,
    /// The unit after a number (`mm`, `deg/s`), or empty.
    pub unit: &'static str,
}

impl Range {
    pub const fn new(min: f64, max: f64, unit: &'static str) -> Self {
        Self { min, max, unit }
    }

    /// Whether `x` lies within the range (false for NaN).
    pub fn contains(&self, x: f64) -> bool {
        x >= self.min && x <= self.max
    }

    /// Why `n` is refused: `1e308 is outside the range from -100000 to 100000 mm (...)`.
    pub fn refusal(&self, n: f64) -> String {
        format!(
            "{} is outside the range {} (file numbers are bounded to physical sizes: see the README's robot and cell file ranges)",
            readable(n),
            self.describe()
        )
    }

    /// `from -100000 to 100000 mm`.
    pub fn describe(&self) -> String {
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        format!(
            "from {} to {}{unit}",
            readable(self.min),
            readable(self.max)
        )
    }
}

/// A number as a message shows it ([`crate::numtext::Num`]: exponent form when huge or tiny,
/// so that a huge value is not 300 digits; the shortest text that reads back as the value).
pub fn readable(x: f64) -> String {
    crate::numtext::Num(x).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_and_tiny_numbers_read_as_exponents() {
        assert_eq!(readable(1e308), "1e308");
        assert_eq!(readable(-1.7e-9), "-1.7e-9");
        assert_eq!(readable(100_000.0), "100000");
        assert_eq!(readable(0.001), "0.001");
        assert_eq!(readable(-0.0), "0");
        assert_eq!(readable(f64::INFINITY), "inf");
    }

    #[test]
    fn a_range_contains_its_bounds_and_not_nan() {
        let range = Range::new(-1.0, 2.0, "mm");
        assert!(range.contains(-1.0) && range.contains(2.0));
        assert!(!range.contains(2.000_001) && !range.contains(f64::NAN));
        assert_eq!(range.describe(), "from -1 to 2 mm");
    }
}
