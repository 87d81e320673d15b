//! Numeric functions. Angles are degrees, as everywhere in RPL.

use crate::interp::error::ValueError;
use crate::interp::ops::real_mod;
use crate::interp::value::Value;

pub use crate::rng::{RandomSource, SplitMix64};

/// Sine of an angle in degrees; exact (0, 1, -1) at multiples of 90 degrees.
pub fn sin_deg(deg: f64) -> f64 {
    match quadrant(deg) {
        Some(0) | Some(2) => 0.0,
        Some(1) => 1.0,
        Some(3) => -1.0,
        _ => deg.to_radians().sin(),
    }
}

/// Cosine of an angle in degrees; exact at multiples of 90 degrees.
pub fn cos_deg(deg: f64) -> f64 {
    match quadrant(deg) {
        Some(1) | Some(3) => 0.0,
        Some(0) => 1.0,
        Some(2) => -1.0,
        _ => deg.to_radians().cos(),
    }
}

/// For a multiple of 90 degrees, which one (0..4) modulo 360.
fn quadrant(deg: f64) -> Option<i64> {
    let q = deg / 90.0;
    if q.fract() == 0.0 && q.abs() < 1e15 {
        Some((q as i64).rem_euclid(4))
    } else {
        None
    }
}

pub(crate) fn call(
    name: &str,
    args: &[Value],
    rng: &mut dyn RandomSource,
) -> Result<Value, ValueError> {
    let real = |i: usize| args[i].as_real(name, i);
    let value = match name {
        "SIN" => sin_deg(real(0)?),
        "COS" => cos_deg(real(0)?),
        "TAN" => {
            let a = real(0)?;
            if matches!(quadrant(a), Some(1) | Some(3)) {
                return Err(ValueError::bad_argument(
                    name,
                    0,
                    format!(
                        "the tangent of {a} degrees is infinite",
                        a = crate::numtext::Num(a)
                    ),
                    "TAN is defined for angles that are not an odd multiple of 90 degrees",
                ));
            }
            sin_deg(a) / cos_deg(a)
        }
        "ASIN" | "ACOS" => {
            let x = real(0)?;
            if !(-1.0..=1.0).contains(&x) {
                return Err(ValueError::bad_argument(
                    name,
                    0,
                    format!("{x} is outside [-1, 1]", x = crate::numtext::Num(x)),
                    format!("{name} takes a value from -1 to 1"),
                ));
            }
            if name == "ASIN" {
                x.asin().to_degrees()
            } else {
                x.acos().to_degrees()
            }
        }
        // ATAN2(y, x) in degrees, in (-180, 180]; ATAN2(0, 0) is 0 as in C.
        "ATAN2" => real(0)?.atan2(real(1)?).to_degrees(),
        "SQRT" => {
            let x = real(0)?;
            if x < 0.0 {
                return Err(ValueError::bad_argument(
                    name,
                    0,
                    format!("{x} is negative", x = crate::numtext::Num(x)),
                    "SQRT takes a value of 0 or more",
                ));
            }
            x.sqrt()
        }
        "ABS" => real(0)?.abs(),
        // The integer part, truncated toward zero: INT(-2.7) = -2.
        "INT" => real(0)?.trunc(),
        "MIN" | "MAX" => {
            let mut best = real(0)?;
            for i in 1..args.len() {
                let x = real(i)?;
                best = if name == "MIN" {
                    best.min(x)
                } else {
                    best.max(x)
                };
            }
            best
        }
        "MOD" => real_mod(real(0)?, real(1)?)?,
        "PI" => std::f64::consts::PI,
        "RANDOM" => rng.next_unit(),
        _ => {
            return Err(ValueError::UnknownFunction {
                name: name.to_string(),
            });
        }
    };
    Ok(Value::Real(value))
}
