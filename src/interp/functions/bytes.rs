//! V+'s binary packing of numbers into strings and back, for records exchanged with files and
//! other computers: `$INTB`/`INTB` (16-bit two's complement), `$LNGB`/`LNGB` (32-bit),
//! `$FLTB`/`FLTB` (IEEE single precision), `$DBLB`/`DBLB` (IEEE double precision). Every form
//! is big-endian: the most significant byte first (V+ Language Reference Guide, the entries of
//! those names). A string's characters are its bytes: codes 0..255, as `$CHR` makes them.
//!
//! - The packers take the integer part of the value (truncated toward zero) and its low 16 or
//!   32 bits, so `$INTB(-1)` is `FF FF` and `$INTB(65536 + 5)` is `00 05`.
//! - `FLTB` reads a zero exponent field as 0 (V+: "for exp = 0, the value is zero", so
//!   subnormal numbers read as 0) and an all-ones exponent (infinity, NaN) as an overflow
//!   error; `DBLB` reads subnormal numbers as they are and refuses infinity and NaN, which
//!   are never RPL values.
//! - `$FLTB` rounds to the nearest single-precision number and refuses a value beyond its
//!   range (as Python's `struct.pack('>f', x)` does).
//! - The optional second argument of the readers is the position of the first byte, counting
//!   from 1; 0 or omitted is 1; bytes past the end of the string are an error.

use crate::interp::error::ValueError;
use crate::interp::value::Value;

/// Calls byte function `name` (canonical upper-case) on evaluated arguments (arity already
/// checked).
pub(crate) fn call(name: &str, args: &[Value]) -> Result<Value, ValueError> {
    match name {
        "$INTB" => Ok(pack(&integer_bits(name, args, 16)?.to_be_bytes()[6..])),
        "$LNGB" => Ok(pack(&integer_bits(name, args, 32)?.to_be_bytes()[4..])),
        "$FLTB" => {
            let x = args[0].as_real(name, 0)?;
            let single = x as f32;
            if single.is_infinite() {
                return Err(ValueError::bad_argument(
                    name,
                    0,
                    format!(
                        "{x} is beyond the range of a single-precision number",
                        x = crate::numtext::Num(x)
                    ),
                    "single precision reaches about ±3.4e38; use $DBLB for larger values",
                ));
            }
            Ok(pack(&single.to_be_bytes()))
        }
        "$DBLB" => Ok(pack(&args[0].as_real(name, 0)?.to_be_bytes())),
        "INTB" => {
            let bytes = unpack::<2>(name, args)?;
            Ok(Value::Real(f64::from(i16::from_be_bytes(bytes))))
        }
        "LNGB" => {
            let bytes = unpack::<4>(name, args)?;
            Ok(Value::Real(f64::from(i32::from_be_bytes(bytes))))
        }
        "FLTB" => {
            let bytes = unpack::<4>(name, args)?;
            let bits = u32::from_be_bytes(bytes);
            let exponent = (bits >> 23) & 0xFF;
            match exponent {
                0 => Ok(Value::Real(0.0)),
                0xFF => Err(overflow(name)),
                _ => Ok(Value::Real(f64::from(f32::from_bits(bits)))),
            }
        }
        "DBLB" => {
            let bytes = unpack::<8>(name, args)?;
            let x = f64::from_be_bytes(bytes);
            if x.is_finite() {
                Ok(Value::Real(x))
            } else {
                Err(overflow(name))
            }
        }
        _ => Err(ValueError::UnknownFunction {
            name: name.to_string(),
        }),
    }
}

/// The low `bits` bits of the integer part of argument 0, as a two's complement pattern.
fn integer_bits(name: &str, args: &[Value], bits: u32) -> Result<u64, ValueError> {
    let x = args[0].as_real(name, 0)?;
    let whole = x.trunc();
    // Beyond 2^63 the integer part is not a 64-bit integer; its low bits are 0 anyway, as
    // every f64 that large is a multiple of 2^11.
    let integer = if whole.abs() < 9.2e18 {
        whole as i64
    } else {
        0
    };
    Ok((integer as u64) & ((1u64 << bits) - 1))
}

/// A string of the given bytes, one character each.
fn pack(bytes: &[u8]) -> Value {
    Value::Str(bytes.iter().map(|&b| char::from(b)).collect())
}

/// `N` bytes of the string argument 0 from the position in argument 1 (1-based; 0 or omitted
/// is 1).
fn unpack<const N: usize>(name: &str, args: &[Value]) -> Result<[u8; N], ValueError> {
    let text = args[0].as_str(name, 0)?;
    let first = match args.get(1) {
        Some(value) => {
            let x = value.as_real(name, 1)?;
            if x.fract() != 0.0 || !(0.0..=1e9).contains(&x) {
                return Err(ValueError::bad_argument(
                    name,
                    1,
                    format!(
                        "{x} is not a character position",
                        x = crate::numtext::Num(x)
                    ),
                    "positions count from 1",
                ));
            }
            (x as usize).max(1)
        }
        None => 1,
    };
    let mut bytes = [0u8; N];
    let mut chars = text.chars().skip(first - 1);
    for (index, slot) in bytes.iter_mut().enumerate() {
        let Some(c) = chars.next() else {
            return Err(ValueError::bad_argument(
                name,
                if args.len() > 1 { 1 } else { 0 },
                format!(
                    "the string has {} characters; {N} bytes from position {first} end at {}",
                    text.chars().count(),
                    first + N - 1
                ),
                format!("{name} reads {N} bytes of the string"),
            ));
        };
        *slot = u8::try_from(u32::from(c)).map_err(|_| {
            ValueError::bad_argument(
                name,
                0,
                format!(
                    "character {} of the string, `{c}`, is not a byte (code 0..255)",
                    first + index
                ),
                "binary records hold characters made by $CHR, $INTB, $LNGB, $FLTB or $DBLB",
            )
        })?;
    }
    Ok(bytes)
}

fn overflow(name: &str) -> ValueError {
    ValueError::bad_argument(
        name,
        0,
        "the bytes hold an infinity or a NaN (exponent all ones)",
        "V+ reports an overflow: such a number is not a value",
    )
}
