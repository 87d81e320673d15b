//! The operators of spec section 2 on values.
//!
//! Arithmetic (`+ - * / ^ MOD`) works on reals; `+` also concatenates strings. Comparisons
//! return TRUE (-1) or FALSE (0) and work on two reals or two strings (byte-wise, case
//! sensitive, as V+ compares). `AND OR XOR NOT` are logical on the truth of reals; `BAND BOR
//! BXOR` are bitwise on whole numbers (two's complement, 64-bit). `:` composes two
//! transformations. Short-circuit evaluation, if any, is the interpreter's business: these
//! functions take evaluated operands.

use crate::interp::error::ValueError;
use crate::interp::value::Value;

/// A binary operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    /// `+`: real sum or string concatenation.
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `^`: power.
    Pow,
    /// `MOD`: remainder with the sign of the dividend, `a - b*trunc(a/b)`.
    Mod,
    /// `==`
    Eq,
    /// `<>`
    Ne,
    /// `<`
    Lt,
    /// `>`
    Gt,
    /// `<=`
    Le,
    /// `>=`
    Ge,
    /// `AND` (logical)
    And,
    /// `OR` (logical)
    Or,
    /// `XOR` (logical)
    Xor,
    /// `BAND` (bitwise)
    BAnd,
    /// `BOR` (bitwise)
    BOr,
    /// `BXOR` (bitwise)
    BXor,
    /// `:` composition: `a:b` is b expressed in a's frame, the matrix product a·b.
    Compose,
}

/// A unary operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    /// `-x`
    Neg,
    /// `NOT x` (logical)
    Not,
}

impl BinaryOp {
    /// The operator as written in RPL source.
    pub fn symbol(self) -> &'static str {
        match self {
            BinaryOp::Add => "+",
            BinaryOp::Sub => "-",
            BinaryOp::Mul => "*",
            BinaryOp::Div => "/",
            BinaryOp::Pow => "^",
            BinaryOp::Mod => "MOD",
            BinaryOp::Eq => "==",
            BinaryOp::Ne => "<>",
            BinaryOp::Lt => "<",
            BinaryOp::Gt => ">",
            BinaryOp::Le => "<=",
            BinaryOp::Ge => ">=",
            BinaryOp::And => "AND",
            BinaryOp::Or => "OR",
            BinaryOp::Xor => "XOR",
            BinaryOp::BAnd => "BAND",
            BinaryOp::BOr => "BOR",
            BinaryOp::BXor => "BXOR",
            BinaryOp::Compose => ":",
        }
    }
}

impl UnaryOp {
    /// The operator as written in RPL source.
    pub fn symbol(self) -> &'static str {
        match self {
            UnaryOp::Neg => "-",
            UnaryOp::Not => "NOT",
        }
    }
}

/// Largest magnitude a bitwise operand may have: reals hold whole numbers exactly up to 2^53.
pub const MAX_BITWISE_OPERAND: f64 = 9_007_199_254_740_992.0;

/// Applies a binary operator to two evaluated operands.
pub fn binary(op: BinaryOp, left: &Value, right: &Value) -> Result<Value, ValueError> {
    let sym = op.symbol();
    match op {
        BinaryOp::Add => match (left, right) {
            (Value::Str(a), Value::Str(b)) => {
                // Counted before the text is made: doubling a string in a loop stops at 128.
                let length = a.chars().count() + b.chars().count();
                crate::interp::value::check_string_length(sym, length)?;
                Ok(Value::Str(format!("{a}{b}")))
            }
            (Value::Str(_), other) => Err(ValueError::type_mismatch(
                sym,
                1,
                "string",
                other.type_name(),
            )),
            _ => arithmetic(sym, left, right, |a, b| a + b),
        },
        BinaryOp::Sub => arithmetic(sym, left, right, |a, b| a - b),
        BinaryOp::Mul => arithmetic(sym, left, right, |a, b| a * b),
        BinaryOp::Div => {
            let (a, b) = reals(sym, left, right)?;
            if b == 0.0 {
                return Err(ValueError::DivisionByZero {
                    operation: sym.into(),
                });
            }
            finite(sym, a / b)
        }
        BinaryOp::Mod => {
            let (a, b) = reals(sym, left, right)?;
            real_mod(a, b).map(Value::Real)
        }
        BinaryOp::Pow => {
            let (a, b) = reals(sym, left, right)?;
            if a == 0.0 && b < 0.0 {
                return Err(ValueError::DivisionByZero {
                    operation: sym.into(),
                });
            }
            if a < 0.0 && b.fract() != 0.0 {
                return Err(ValueError::bad_argument(
                    sym,
                    1,
                    format!(
                        "a negative base ({a}) needs a whole exponent, not {b}",
                        a = crate::numtext::Num(a),
                        b = crate::numtext::Num(b)
                    ),
                    "the power of a negative number is real only for whole exponents",
                ));
            }
            finite(sym, a.powf(b))
        }
        BinaryOp::Eq | BinaryOp::Ne | BinaryOp::Lt | BinaryOp::Gt | BinaryOp::Le | BinaryOp::Ge => {
            compare(op, left, right)
        }
        BinaryOp::And | BinaryOp::Or | BinaryOp::Xor => {
            let a = left.is_true(sym, 0)?;
            let b = right.is_true(sym, 1)?;
            Ok(Value::from_bool(match op {
                BinaryOp::And => a && b,
                BinaryOp::Or => a || b,
                _ => a != b,
            }))
        }
        BinaryOp::BAnd | BinaryOp::BOr | BinaryOp::BXor => {
            let a = whole(sym, 0, left.as_real(sym, 0)?)?;
            let b = whole(sym, 1, right.as_real(sym, 1)?)?;
            let r = match op {
                BinaryOp::BAnd => a & b,
                BinaryOp::BOr => a | b,
                _ => a ^ b,
            };
            Ok(Value::Real(r as f64))
        }
        BinaryOp::Compose => {
            let a = left.as_trans(sym, 0)?;
            let b = right.as_trans(sym, 1)?;
            Value::Trans(a * b).checked(sym)
        }
    }
}

/// Applies a unary operator to an evaluated operand.
pub fn unary(op: UnaryOp, operand: &Value) -> Result<Value, ValueError> {
    let sym = op.symbol();
    match op {
        UnaryOp::Neg => Ok(Value::Real(-operand.as_real(sym, 0)?)),
        UnaryOp::Not => Ok(Value::from_bool(!operand.is_true(sym, 0)?)),
    }
}

/// `a MOD b`: the remainder with the sign of `a` (`7 MOD -3 = 1`, `-7 MOD 3 = -1`), as the C
/// `fmod` and V+'s MOD give it. MOD by zero is a division by zero.
pub fn real_mod(a: f64, b: f64) -> Result<f64, ValueError> {
    if b == 0.0 {
        return Err(ValueError::DivisionByZero {
            operation: "MOD".into(),
        });
    }
    Ok(a % b)
}

fn reals(sym: &str, left: &Value, right: &Value) -> Result<(f64, f64), ValueError> {
    Ok((left.as_real(sym, 0)?, right.as_real(sym, 1)?))
}

fn arithmetic(
    sym: &str,
    left: &Value,
    right: &Value,
    f: impl Fn(f64, f64) -> f64,
) -> Result<Value, ValueError> {
    let (a, b) = reals(sym, left, right)?;
    finite(sym, f(a, b))
}

/// Overflow to infinity is reported, so no infinity or NaN ever becomes a value: an infinite
/// result is `rpl::runtime::overflow`, as a function's or a composition's is (V+ has the one
/// *Arithmetic overflow* for all of them). Operands are finite, as every value is, so a NaN
/// cannot arise from `+ - * / ^` (the infinity minus infinity that gives one cannot be
/// written); should one, it is a bad operand rather than a value.
fn finite(sym: &str, x: f64) -> Result<Value, ValueError> {
    if x.is_finite() {
        Ok(Value::Real(x))
    } else if x.is_nan() {
        Err(ValueError::bad_argument(
            sym,
            1,
            "the result is not a number",
            "keep results below about 1.8e308",
        ))
    } else {
        Err(ValueError::Overflow {
            operation: sym.to_string(),
        })
    }
}

fn whole(sym: &str, argument: usize, x: f64) -> Result<i64, ValueError> {
    if x.fract() != 0.0 || x.abs() > MAX_BITWISE_OPERAND {
        return Err(ValueError::bad_argument(
            sym,
            argument,
            format!(
                "{x} is not a whole number within 2^53",
                x = crate::numtext::Num(x)
            ),
            "bitwise operators take whole numbers",
        ));
    }
    Ok(x as i64)
}

fn compare(op: BinaryOp, left: &Value, right: &Value) -> Result<Value, ValueError> {
    let sym = op.symbol();
    let ordering = match (left, right) {
        (Value::Real(a), Value::Real(b)) => a.partial_cmp(b),
        (Value::Str(a), Value::Str(b)) => Some(a.as_bytes().cmp(b.as_bytes())),
        (Value::Real(_), other) => {
            return Err(ValueError::type_mismatch(sym, 1, "real", other.type_name()));
        }
        (Value::Str(_), other) => {
            return Err(ValueError::type_mismatch(
                sym,
                1,
                "string",
                other.type_name(),
            ));
        }
        (other, _) => {
            return Err(ValueError::type_mismatch(
                sym,
                0,
                "real or string",
                other.type_name(),
            ));
        }
    };
    // Values are always finite (see `finite`), so partial_cmp always answers.
    let Some(ordering) = ordering else {
        return Ok(Value::from_bool(op == BinaryOp::Ne));
    };
    use std::cmp::Ordering::{Equal, Greater, Less};
    let result = match op {
        BinaryOp::Eq => ordering == Equal,
        BinaryOp::Ne => ordering != Equal,
        BinaryOp::Lt => ordering == Less,
        BinaryOp::Gt => ordering == Greater,
        BinaryOp::Le => ordering != Greater,
        _ => ordering != Less,
    };
    Ok(Value::from_bool(result))
}
