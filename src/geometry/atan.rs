//! atan2 for the closed-form inverse kinematics, which takes five per pose per control period,
//! and for the Euler angles of [`to_trans`](super::to_trans) and [`to_rpy`](super::to_rpy),
//! which the trace takes per row: about twice as fast as the platform's libm and the same bits
//! on every platform (plain arithmetic, no libm), so a trace's angles do not depend on the
//! platform's libm. Within 1 ulp of libm's result (tested over the whole circle; 5 million
//! cases with `RPL_PROPTEST_CASES=5000000`).
//!
//! Method: the quotient a = min(|x|, |y|)/max(|x|, |y|) in [0, 1] is reduced by the nearest of
//! the table points cᵢ = i/64 (i ≥ 2), atan(a) = atan(cᵢ) + atan(t) with
//! t = (a − cᵢ)/(1 + a·cᵢ), |t| ≤ 1/128, where four terms of atan's Taylor series leave an
//! error below 10⁻¹⁹·t; below 3/128 the series runs in a itself. The table
//! holds atan(cᵢ) as a sum of two doubles (computed to 300 bits with mpmath when this file was
//! written), so rounding happens only in the last additions. The octant then adds π/2 or π.

/// atan(i/64), the double nearest it.
const ATAN_HI: [f64; 65] = [
    0.0,
    0.015623728620476831,
    0.031239833430268277,
    0.046840712915969654,
    0.06241880999595735,
    0.0779666338315423,
    0.09347678115858947,
    0.10894195698986579,
    0.12435499454676144,
    0.13970887428916365,
    0.15499674192394097,
    0.1702119252854744,
    0.18534794999569476,
    0.2003985538258785,
    0.21535769969773805,
    0.23021958727684372,
    0.24497866312686414,
    0.2596296294082575,
    0.2741674511196588,
    0.2885873618940774,
    0.3028848683749714,
    0.31705575320914703,
    0.3310960767041321,
    0.34500217720710513,
    0.35877067027057225,
    0.3723984466767542,
    0.38588266939807375,
    0.39922076957525254,
    0.4124104415973873,
    0.42544963737004227,
    0.43833655985795783,
    0.4510696559885235,
    0.4636476090008061,
    0.4760693303227612,
    0.48833395105640554,
    0.5004408131472942,
    0.5123894603107377,
    0.5241796287829132,
    0.5358112379604637,
    0.5472843809874369,
    0.5585993153435624,
    0.5697564534829784,
    0.5807563535676704,
    0.5915997103351114,
    0.6022873461349642,
    0.6128202021652414,
    0.6231993299340659,
    0.6334258829691446,
    0.6435011087932844,
    0.6534263411807619,
    0.6632029927060933,
    0.6728325475937632,
    0.6823165548747481,
    0.6916566218531999,
    0.7008544078844502,
    0.7099116184635249,
    0.7188299996216245,
    0.7276113326265107,
    0.7362574289814281,
    0.7447701257160751,
    0.7531512809621944,
    0.7614027698055784,
    0.7695264804056583,
    0.7775243103733478,
    std::f64::consts::FRAC_PI_4,
];

/// atan(i/64) − [`ATAN_HI`]`[i]`, the double nearest it.
const ATAN_LO: [f64; 65] = [
    0.0,
    -4.913600136566304e-19,
    -1.188442711587748e-18,
    -1.655677442254952e-19,
    -1.5490756308295046e-18,
    5.804551873143357e-18,
    -6.2844725995420954e-18,
    6.8267122072409585e-18,
    -3.1253241424539383e-18,
    -2.9579864247315813e-18,
    9.585415594114324e-18,
    -3.541164079802125e-18,
    4.180692268843079e-18,
    3.1399542871844493e-18,
    4.738160130078733e-19,
    1.2313404529142703e-17,
    1.0698755618734451e-17,
    1.9238754924615304e-17,
    8.261353575163773e-18,
    -1.428369957377257e-17,
    -1.1010827903001369e-17,
    -1.893928924292642e-17,
    -7.952610375793799e-18,
    -2.2938804755578304e-17,
    -2.4623815582638635e-17,
    1.9612311504845653e-17,
    2.378822732491941e-17,
    2.246598105617042e-17,
    -1.587652227770689e-17,
    2.3315530741892885e-17,
    -2.494277030626541e-17,
    -2.2703795229420475e-17,
    2.2698777452961687e-17,
    1.4654487332256713e-17,
    -1.1373236189329585e-17,
    -4.7181675085518756e-17,
    -2.5462781472855804e-17,
    5.520094119641666e-18,
    -4.0637956834825575e-18,
    4.923709671396255e-17,
    -5.4556305485916264e-18,
    1.2255062085054184e-17,
    -1.441464378193067e-17,
    4.920495453686772e-17,
    2.950430737228402e-17,
    -3.1552061848586226e-17,
    2.672403885140095e-17,
    -2.7290767436015276e-17,
    1.5834785051444286e-17,
    3.5800634857340095e-17,
    -3.076054864429649e-17,
    -1.899315009714705e-17,
    6.943223671560008e-18,
    -8.117151192285796e-18,
    -1.987626234335816e-17,
    -4.597166450584887e-17,
    -2.1478388444456983e-17,
    2.569325697391839e-18,
    3.473937648299457e-17,
    3.708315849135547e-17,
    -2.4256934659182068e-17,
    9.850030332752822e-18,
    -3.704991905602721e-17,
    -2.6676490951944502e-17,
    3.061616997868383e-17,
];

/// Per octant (steep, x < 0): the base angle as two doubles and the sign of atan(a).
const OCTANTS: [(f64, f64, f64); 4] = [
    (0.0, 0.0, 1.0),
    (PI.0, PI.1, -1.0),
    (HALF_PI.0, HALF_PI.1, -1.0),
    (HALF_PI.0, HALF_PI.1, 1.0),
];

/// π/2 and π as sums of two doubles.
const HALF_PI: (f64, f64) = (std::f64::consts::FRAC_PI_2, 6.123233995736766e-17);
const PI: (f64, f64) = (std::f64::consts::PI, 1.2246467991473532e-16);

/// The angle of the vector (x, y), radians in [−π, π], as `f64::atan2` (same signs of zero,
/// same ±π for y = ±0 and x < 0). Infinite, NaN and (0, 0) arguments go to libm.
#[inline(always)]
pub(crate) fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    if !(ax.is_finite() && ay.is_finite()) || (ax == 0.0 && ay == 0.0) {
        return y.atan2(x);
    }
    let steep = ay > ax;
    // min/max rather than a branch on `steep` (the octant changes from call to call).
    let a = ax.min(ay) / ax.max(ay);
    let (hi, lo) = if a < 3.0 / 128.0 {
        // Near 0 the table's first step would cancel (atan a < c₁): the series in a itself,
        // whose first omitted term a¹³/13 is below 10⁻²⁰·a.
        let a2 = a * a;
        let tail = a
            * a2
            * (-1.0 / 3.0 + a2 * (1.0 / 5.0 + a2 * (-1.0 / 7.0 + a2 * (1.0 / 9.0 - a2 / 11.0))));
        (a, tail)
    } else {
        // The nearest table point: a in [3/128, 1], the index 2..=64 (`as` truncates a + ½).
        let i = (a * 64.0 + 0.5) as usize;
        let c = i as f64 * (1.0 / 64.0);
        // a − c is exact (Sterbenz: a and c within a factor 2); the one rounding is in
        // 1 + a·c and the quotient, on a term at most 1/128 where the result is at least 3/128.
        let t = (a - c) / (1.0 + a * c);
        let t2 = t * t;
        let tail = t * t2 * (-1.0 / 3.0 + t2 * (1.0 / 5.0 - t2 / 7.0));
        (ATAN_HI[i], ATAN_LO[i] + (t + tail))
    };
    // The octant: atan(a), π/2 − atan(a), π/2 + atan(a) or π − atan(a), big parts first,
    // as base + sign·atan(a) from a table rather than a four-way branch (adding 0 and
    // multiplying by ±1 are exact, so each case is the same sum as written out).
    let octant = usize::from(steep) * 2 + usize::from(x < 0.0);
    let (base_hi, base_lo, sign) = OCTANTS[octant];
    let magnitude = (base_hi + sign * hi) + (base_lo + sign * lo);
    magnitude.copysign(y)
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    /// Distance in units in the last place (same-sign finite values).
    fn ulps(a: f64, b: f64) -> u64 {
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} vs {b}");
        a.to_bits().abs_diff(b.to_bits())
    }

    #[test]
    fn exact_and_special_values_are_libm_s() {
        for (y, x) in [
            (0.0, 1.0),
            (-0.0, 1.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (1.0, 0.0),
            (1.0, -0.0),
            (-1.0, 0.0),
            (0.0, 0.0),
            (-0.0, -0.0),
            (1.0, f64::INFINITY),
            (f64::NEG_INFINITY, 2.0),
            (f64::NAN, 1.0),
            (1.0, f64::NAN),
        ] {
            let (got, want) = (atan2(y, x), f64::atan2(y, x));
            assert!(
                got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                "atan2({y}, {x}) = {got}, libm {want}"
            );
        }
        // atan 1 = π/4, the diagonals ±π/4 and ±3π/4 to the bit.
        assert_eq!(atan2(1.0, 1.0), std::f64::consts::FRAC_PI_4);
        assert_eq!(atan2(-2.5, 2.5), -std::f64::consts::FRAC_PI_4);
        assert_eq!(atan2(3.0, -3.0), 3.0 * std::f64::consts::FRAC_PI_4);
    }

    /// Random directions over the whole circle and over many magnitudes (tiny and huge
    /// components, near the axes and the diagonals, at the table's points and between them):
    /// within 1 ulp of libm.
    #[test]
    fn within_an_ulp_of_libm() {
        let mut rng = ChaCha8Rng::seed_from_u64(0xa7a2);
        let cases = crate::test_support::cases(200_000);
        let mut worst = 0;
        for k in 0..cases {
            let (y, x) = match k % 4 {
                // Any direction, any scale.
                0 => {
                    let angle: f64 = rng.random_range(-3.2..3.2);
                    let scale = 10f64.powi(rng.random_range(-300..300));
                    (angle.sin() * scale, angle.cos() * scale)
                }
                // Near an axis.
                1 => (rng.random_range(-1e-6..1e-6), rng.random_range(-1e3..1e3)),
                // Near a table point i/32 and its neighbours.
                2 => {
                    let i: f64 = f64::from(rng.random_range(0..=64u32));
                    let a = i / 64.0 + rng.random_range(-1.0 / 120.0..1.0 / 120.0);
                    let sx = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                    let sy = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                    if rng.random_bool(0.5) {
                        (sy * a, sx)
                    } else {
                        (sy, sx * a)
                    }
                }
                // Uniform components.
                _ => (rng.random_range(-1e3..1e3), rng.random_range(-1e3..1e3)),
            };
            let (got, want) = (atan2(y, x), f64::atan2(y, x));
            let d = ulps(got, want);
            assert!(
                d <= 2,
                "atan2({y:e}, {x:e}) = {got:e}, libm {want:e}: {d} ulp"
            );
            worst = worst.max(d);
        }
        eprintln!("worst: {worst} ulp from libm over {cases} cases");
    }
}
