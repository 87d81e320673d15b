//! The one seeded pseudo-random generator of RPL: RANDOM, sensor noise and the numerical IK's
//! restart seeds all draw from it, so every run is determined by its seeds. Depends on
//! nothing.

/// A source of pseudo-random numbers in [0, 1). Runs are deterministic because each user (the
/// interpreter's RANDOM, the cell's sensors) owns one seeded source.
pub trait RandomSource {
    /// The next number, uniformly distributed in [0, 1).
    fn next_unit(&mut self) -> f64;
}

/// SplitMix64 (Steele, Lea, Flood 2014; the seeding generator of Vigna's xoshiro family): tiny,
/// fast and fully determined by its 64-bit seed, which is all RANDOM needs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The next raw 64-bit output.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

impl RandomSource for SplitMix64 {
    fn next_unit(&mut self) -> f64 {
        // The top 53 bits give every double in [0, 1) that is a multiple of 2^-53.
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_are_the_top_53_bits_of_the_raw_output() {
        let mut raw = SplitMix64::new(7);
        let mut unit = SplitMix64::new(7);
        for _ in 0..100 {
            let expected = (raw.next_u64() >> 11) as f64 / 9_007_199_254_740_992.0;
            let u = unit.next_unit();
            assert_eq!(u, expected);
            assert!((0.0..1.0).contains(&u));
        }
    }
}
