//! String functions: `$ENCODE`, `$CHR`, `LEN`, `$MID`, `VAL`, `ASC`.
//!
//! Positions in strings count from 1, as in V+. Strings are sequences of characters (Unicode
//! scalar values); `$CHR` makes characters 0..255 (Latin-1).
//!
//! # `$ENCODE` and `TYPE` formats
//!
//! A format specifier applies to the numbers after it, until the next one:
//!
//! | spec | numbers print |
//! |---|---|
//! | `/D` | the default form (see [`format_real`]) |
//! | `/Fw.d` | fixed point, `d` decimals, right-aligned in `w` columns |
//! | `/Ew.d` | scientific, `d` decimals, exponent with sign and at least 2 digits (`1.50E+02`) |
//! | `/Gw.d` | as `/Fw.d` when that fits in `w` columns, else as `/Ew.d` |
//! | `/Iw` | rounded to a whole number, decimal, right-aligned in `w` columns |
//! | `/Hw` | rounded to a whole number, hexadecimal (upper case) |
//! | `/Ow` | rounded to a whole number, octal |
//!
//! and these insert text: `/Xn` n spaces, `/Cn` n line breaks (`\n`); `/S` (V+'s "suppress":
//! no line break at the end of a TYPE line; `/N` is read as the same) and `/Bn` (the terminal bell, which a simulation does
//! not ring) insert nothing. A missing width means "as wide as needed", a missing count 1. A
//! number too wide for its field fills the field with `*`, as Fortran-style formatters do. This
//! is the V+ TYPE/$ENCODE set as known from public V+ code and the project's brief; it could
//! not be checked against a copy of the V+ manual here.

use crate::interp::error::ValueError;
use crate::interp::value::{Value, format_real};

/// One format specifier of `$ENCODE` or `TYPE`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FormatSpec {
    /// `/D`
    Default,
    /// `/Fw.d`
    Fixed {
        /// Field width, 0 = as wide as needed.
        width: usize,
        /// Decimals.
        decimals: usize,
    },
    /// `/Ew.d`
    Exponent {
        /// Field width, 0 = as wide as needed.
        width: usize,
        /// Decimals of the mantissa.
        decimals: usize,
    },
    /// `/Gw.d`
    General {
        /// Field width, 0 = as wide as needed.
        width: usize,
        /// Decimals.
        decimals: usize,
    },
    /// `/Iw`
    Integer {
        /// Field width.
        width: usize,
    },
    /// `/Hw`
    Hex {
        /// Field width.
        width: usize,
    },
    /// `/Ow`
    Octal {
        /// Field width.
        width: usize,
    },
    /// `/Xn`: n spaces.
    Spaces(usize),
    /// `/Cn`: n line breaks.
    NewLines(usize),
    /// `/S` (also `/N`): no line break at the end of the TYPE output.
    NoNewLine,
    /// `/Bn`: the bell, n times; prints nothing.
    Bell(usize),
}

/// An item of `$ENCODE(...)` or `TYPE ...`: a value or a format specifier.
#[derive(Debug, Clone, PartialEq)]
pub enum EncodeItem {
    /// A value to print.
    Value(Value),
    /// A format specifier for the numbers that follow.
    Format(FormatSpec),
}

/// Parses a format specifier as written, e.g. `/F8.2`, `/d`, `/X3` (case-insensitive). The
/// error is a bad argument; `argument` is the item's position.
pub fn parse_format_spec(text: &str, argument: usize) -> Result<FormatSpec, ValueError> {
    let bad = |why: &str| {
        ValueError::bad_argument(
            "$ENCODE",
            argument,
            format!("format `{text}` {why}"),
            "formats are /D, /Fw.d, /Ew.d, /Gw.d, /Iw, /Hw, /Ow, /Xn, /Cn, /S, /Bn",
        )
    };
    let body = text
        .strip_prefix('/')
        .ok_or_else(|| bad("does not start with /"))?;
    let mut chars = body.chars();
    let letter = chars
        .next()
        .ok_or_else(|| bad("has no letter"))?
        .to_ascii_uppercase();
    let rest = chars.as_str();
    let (w, d) = match rest.split_once('.') {
        Some((w, d)) => (w, Some(d)),
        None => (rest, None),
    };
    let number = |s: &str, default: usize| -> Result<usize, ValueError> {
        if s.is_empty() {
            Ok(default)
        } else {
            s.parse::<usize>()
                .ok()
                .filter(|n| *n <= 1000)
                .ok_or_else(|| bad("has a bad number"))
        }
    };
    let width = number(w, 0)?;
    let decimals = number(d.unwrap_or(""), 0)?;
    let no_decimals = |spec: FormatSpec| {
        if d.is_some() {
            Err(bad("takes no decimals"))
        } else {
            Ok(spec)
        }
    };
    match letter {
        'D' if rest.is_empty() => Ok(FormatSpec::Default),
        'S' | 'N' if rest.is_empty() => Ok(FormatSpec::NoNewLine),
        'B' => no_decimals(FormatSpec::Bell(number(w, 1)?)),
        'F' => Ok(FormatSpec::Fixed { width, decimals }),
        'E' => Ok(FormatSpec::Exponent { width, decimals }),
        'G' => Ok(FormatSpec::General { width, decimals }),
        'I' => no_decimals(FormatSpec::Integer { width }),
        'H' => no_decimals(FormatSpec::Hex { width }),
        'O' => no_decimals(FormatSpec::Octal { width }),
        'X' => no_decimals(FormatSpec::Spaces(number(w, 1)?)),
        'C' => no_decimals(FormatSpec::NewLines(number(w, 1)?)),
        _ => Err(bad("is not a known format")),
    }
}

/// The text of `$ENCODE(items...)`: strings as they are, numbers in the current format. A
/// transformation or precision point is a type mismatch (V+ cannot encode them either).
pub fn encode(items: &[EncodeItem]) -> Result<String, ValueError> {
    let mut out = String::new();
    let mut format = FormatSpec::Default;
    for (i, item) in items.iter().enumerate() {
        match item {
            EncodeItem::Format(FormatSpec::Spaces(n)) => out.push_str(&" ".repeat(*n)),
            EncodeItem::Format(FormatSpec::NewLines(n)) => out.push_str(&"\n".repeat(*n)),
            EncodeItem::Format(FormatSpec::NoNewLine | FormatSpec::Bell(_)) => {}
            EncodeItem::Format(spec) => format = *spec,
            EncodeItem::Value(Value::Str(s)) => out.push_str(s),
            EncodeItem::Value(Value::Real(x)) => out.push_str(&format_number(*x, format)),
            EncodeItem::Value(other) => {
                return Err(ValueError::type_mismatch(
                    "$ENCODE",
                    i,
                    "real or string",
                    other.type_name(),
                ));
            }
        }
    }
    Ok(out)
}

/// One number in a format (see the module documentation).
pub fn format_number(x: f64, format: FormatSpec) -> String {
    match format {
        FormatSpec::Default => format_real(x),
        FormatSpec::Fixed { width, decimals } => pad(fixed(x, decimals), width),
        FormatSpec::Exponent { width, decimals } => pad(scientific(x, decimals), width),
        FormatSpec::General { width, decimals } => {
            let f = fixed(x, decimals);
            if width == 0 || f.len() <= width {
                pad(f, width)
            } else {
                pad(scientific(x, decimals), width)
            }
        }
        FormatSpec::Integer { width } => pad(whole(x, 10), width),
        FormatSpec::Hex { width } => pad(whole(x, 16), width),
        FormatSpec::Octal { width } => pad(whole(x, 8), width),
        FormatSpec::Spaces(_)
        | FormatSpec::NewLines(_)
        | FormatSpec::NoNewLine
        | FormatSpec::Bell(_) => format_real(x),
    }
}

/// Fixed notation without a negative zero.
fn fixed(x: f64, decimals: usize) -> String {
    strip_negative_zero(format!("{x:.decimals$}"))
}

fn scientific(x: f64, decimals: usize) -> String {
    // Rust writes `1.50e2`; V+ and Fortran write `1.50E+02`.
    let text = format!("{x:.decimals$e}");
    let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    let sign = if exponent < 0 { '-' } else { '+' };
    strip_negative_zero(format!("{mantissa}E{sign}{:02}", exponent.abs()))
}

fn whole(x: f64, radix: u32) -> String {
    let n = x.round();
    let magnitude = n.abs();
    if magnitude >= 1e18 {
        return format_real(n);
    }
    let m = magnitude as u64;
    let digits = match radix {
        16 => format!("{m:X}"),
        8 => format!("{m:o}"),
        _ => m.to_string(),
    };
    if n < 0.0 {
        format!("-{digits}")
    } else {
        digits
    }
}

fn strip_negative_zero(text: String) -> String {
    let digits_all_zero = |s: &str| {
        s.bytes()
            .take_while(|b| *b != b'E')
            .all(|b| b == b'0' || b == b'.')
    };
    match text.strip_prefix('-') {
        Some(rest) if digits_all_zero(rest) => rest.to_string(),
        _ => text,
    }
}

fn pad(text: String, width: usize) -> String {
    let len = text.chars().count();
    if width == 0 || len == width {
        text
    } else if len < width {
        format!("{}{text}", " ".repeat(width - len))
    } else {
        "*".repeat(width)
    }
}

/// `VAL($s)`: the number at the start of `$s` after blanks: an optional sign, digits with an
/// optional decimal point, and an optional exponent (`e`/`E`, sign, digits). Text after the
/// number is ignored; a string without a number gives 0. `None`: the number is too large for a
/// real (`"1e309"`), which is an error, not a value.
pub fn val(s: &str) -> Option<f64> {
    let x = leading_number(s);
    x.is_finite().then_some(x)
}

/// A whole field read as a number (`12`, `-3.5`, `1e-3`), or `None` when any of it is not part
/// of one (PROMPT's rule for real variables), or it is too large for a real (`1e999`).
pub fn parse_number(field: &str) -> Option<f64> {
    let field = field.trim();
    let ok = !field.is_empty()
        && field
            .bytes()
            .all(|b| b.is_ascii_digit() || matches!(b, b'+' | b'-' | b'.' | b'e' | b'E'))
        && field.bytes().any(|b| b.is_ascii_digit());
    if !ok {
        return None;
    }
    field.parse::<f64>().ok().filter(|x| x.is_finite())
}

/// The leading number of `s` as `val` reads it (infinite when it overflows).
fn leading_number(s: &str) -> f64 {
    let s = s.trim_start_matches([' ', '\t']);
    let b = s.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let digits_start = i;
    while i < b.len() && b[i].is_ascii_digit() {
        i += 1;
    }
    let mut mantissa_digits = i - digits_start;
    if i < b.len() && b[i] == b'.' {
        let frac_start = i + 1;
        let mut j = frac_start;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        mantissa_digits += j - frac_start;
        if mantissa_digits > 0 {
            i = j;
        }
    }
    if mantissa_digits == 0 {
        return 0.0;
    }
    let mantissa_end = i;
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        let exp_digits = j;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        if j > exp_digits {
            i = j;
        }
    }
    let text = &s[..i];
    text.parse::<f64>()
        .or_else(|_| s[..mantissa_end].parse::<f64>())
        .unwrap_or(0.0)
}

pub(crate) fn call(name: &str, args: &[Value]) -> Result<Value, ValueError> {
    let real = |i: usize| args[i].as_real(name, i);
    let string = |i: usize| args[i].as_str(name, i);
    let whole = |i: usize, what: &str| -> Result<i64, ValueError> {
        let x = real(i)?;
        if x.fract() != 0.0 || x.abs() > 1e15 {
            return Err(ValueError::bad_argument(
                name,
                i,
                format!("{x} is not a whole number", x = crate::numtext::Num(x)),
                format!("the {what} is a whole number"),
            ));
        }
        Ok(x as i64)
    };
    let value = match name {
        "$ENCODE" => {
            let items: Vec<EncodeItem> = args.iter().cloned().map(EncodeItem::Value).collect();
            Value::Str(encode(&items)?)
        }
        "$CHR" => {
            let code = whole(0, "character code")?;
            let byte = u8::try_from(code).map_err(|_| {
                ValueError::bad_argument(
                    name,
                    0,
                    format!("{code} is not a character code"),
                    "$CHR takes a code from 0 to 255",
                )
            })?;
            Value::Str(char::from(byte).to_string())
        }
        "LEN" => Value::Real(string(0)?.chars().count() as f64),
        "$MID" => {
            let s = string(0)?;
            let first = whole(1, "first position")?;
            if first < 1 {
                return Err(ValueError::bad_argument(
                    name,
                    1,
                    format!("position {first} is before the start"),
                    "positions in a string count from 1",
                ));
            }
            let count = if args.len() > 2 {
                let n = whole(2, "number of characters")?;
                if n < 0 {
                    return Err(ValueError::bad_argument(
                        name,
                        2,
                        format!("{n} characters is negative"),
                        "the number of characters is 0 or more",
                    ));
                }
                n as usize
            } else {
                usize::MAX
            };
            Value::Str(s.chars().skip(first as usize - 1).take(count).collect())
        }
        "VAL" => {
            let text = string(0)?;
            Value::Real(val(text).ok_or_else(|| {
                ValueError::bad_argument(
                    name,
                    0,
                    "its number is too large for a real (beyond about 1.8e308)",
                    "VAL reads the number a string starts with; a real is at most about 1.8e308",
                )
            })?)
        }
        "ASC" => {
            // ASC($s [, i]): the code of character i (from 1, default 1), or -1 when there is
            // no such character.
            let s = string(0)?;
            let index = if args.len() > 1 {
                whole(1, "position")?
            } else {
                1
            };
            let code = if index >= 1 {
                s.chars().nth(index as usize - 1).map(|c| c as u32 as f64)
            } else {
                None
            };
            Value::Real(code.unwrap_or(-1.0))
        }
        _ => {
            return Err(ValueError::UnknownFunction {
                name: name.to_string(),
            });
        }
    };
    Ok(value)
}
