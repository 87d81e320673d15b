//! The values an RPL expression can produce (spec section 2): reals, strings, transformations
//! and precision points. Booleans are reals: TRUE = ON = -1, FALSE = OFF = 0, and any non-zero
//! real is true.

use std::fmt;

use crate::geometry::{Pose, to_rpy, to_trans};
use crate::interp::error::ValueError;

/// The real that TRUE and ON stand for.
pub const TRUE: f64 = -1.0;
/// The real that FALSE and OFF stand for.
pub const FALSE: f64 = 0.0;

/// One RPL value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A real number (also a boolean: 0 is false, anything else true).
    Real(f64),
    /// A string (`$name`).
    Str(String),
    /// A transformation: a rigid pose, millimetres.
    Trans(Pose),
    /// A precision point (`#name`): joint values, degrees or millimetres, one per joint.
    PPoint(Vec<f64>),
}

/// The type of a value, for messages and checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ValueType {
    /// See [`Value::Real`].
    Real,
    /// See [`Value::Str`].
    Str,
    /// See [`Value::Trans`].
    Trans,
    /// See [`Value::PPoint`].
    PPoint,
}

impl ValueType {
    /// The name users see in messages.
    pub fn name(self) -> &'static str {
        match self {
            ValueType::Real => "real",
            ValueType::Str => "string",
            ValueType::Trans => "transformation",
            ValueType::PPoint => "precision point",
        }
    }
}

impl fmt::Display for ValueType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The most characters a string value holds (V+'s 128; [`crate::parser::MAX_STRING_LENGTH`]).
pub const MAX_STRING_LENGTH: usize = crate::parser::MAX_STRING_LENGTH;

/// Refuses a string of `length` characters made by `operation` when it is too long.
pub fn check_string_length(operation: &str, length: usize) -> Result<(), ValueError> {
    if length <= MAX_STRING_LENGTH {
        Ok(())
    } else {
        Err(ValueError::StringOverflow {
            operation: operation.to_string(),
            length,
            max: MAX_STRING_LENGTH,
        })
    }
}

impl Value {
    /// The value itself when it is one: every number finite (a real, a transformation's
    /// entries, a precision point's joints) and a string at most [`MAX_STRING_LENGTH`]
    /// characters; otherwise the error of `operation`, which made it. Every function result
    /// goes through here, so that no NaN, infinity or overlong string becomes a value.
    pub fn checked(self, operation: &str) -> Result<Value, ValueError> {
        let finite = match &self {
            Value::Real(x) => x.is_finite(),
            Value::Trans(pose) => {
                pose.translation.vector.iter().all(|v| v.is_finite())
                    && pose.rotation.coords.iter().all(|v| v.is_finite())
            }
            Value::PPoint(q) => q.iter().all(|v| v.is_finite()),
            Value::Str(text) => {
                check_string_length(operation, text.chars().count())?;
                true
            }
        };
        if finite {
            Ok(self)
        } else {
            Err(ValueError::Overflow {
                operation: operation.to_string(),
            })
        }
    }

    /// The boolean as an RPL real: true is -1, false is 0.
    pub fn from_bool(b: bool) -> Value {
        Value::Real(if b { TRUE } else { FALSE })
    }

    /// The type of this value.
    pub fn value_type(&self) -> ValueType {
        match self {
            Value::Real(_) => ValueType::Real,
            Value::Str(_) => ValueType::Str,
            Value::Trans(_) => ValueType::Trans,
            Value::PPoint(_) => ValueType::PPoint,
        }
    }

    /// The type name for messages ("real", "string", "transformation", "precision point").
    pub fn type_name(&self) -> &'static str {
        self.value_type().name()
    }

    /// The real inside, or a type mismatch naming `operation` and the 0-based `argument`.
    pub fn as_real(&self, operation: &str, argument: usize) -> Result<f64, ValueError> {
        match self {
            Value::Real(x) => Ok(*x),
            other => Err(ValueError::type_mismatch(
                operation,
                argument,
                "real",
                other.type_name(),
            )),
        }
    }

    /// The string inside, or a type mismatch.
    pub fn as_str(&self, operation: &str, argument: usize) -> Result<&str, ValueError> {
        match self {
            Value::Str(s) => Ok(s),
            other => Err(ValueError::type_mismatch(
                operation,
                argument,
                "string",
                other.type_name(),
            )),
        }
    }

    /// The transformation inside, or a type mismatch.
    pub fn as_trans(&self, operation: &str, argument: usize) -> Result<&Pose, ValueError> {
        match self {
            Value::Trans(p) => Ok(p),
            other => Err(ValueError::type_mismatch(
                operation,
                argument,
                "transformation",
                other.type_name(),
            )),
        }
    }

    /// The joint values of a precision point, or a type mismatch.
    pub fn as_ppoint(&self, operation: &str, argument: usize) -> Result<&[f64], ValueError> {
        match self {
            Value::PPoint(j) => Ok(j),
            other => Err(ValueError::type_mismatch(
                operation,
                argument,
                "precision point",
                other.type_name(),
            )),
        }
    }

    /// The JSON form of spec section 6 (`rpl eval --json`): a real is a number, a string a
    /// string, a precision point `{"joints": [...]}`, and a transformation
    /// `{"matrix": [4 rows of 4], "trans": [x,y,z,yaw,pitch,roll], "rpy": [x,y,z,rx,ry,rz]}`.
    /// A negative zero is written as 0. Non-finite reals (which no operator produces) become
    /// `null`, as serde_json writes them.
    pub fn to_json(&self) -> serde_json::Value {
        use serde_json::json;
        let num = |x: f64| json!(if x == 0.0 { 0.0 } else { x });
        let list = |xs: &[f64]| serde_json::Value::Array(xs.iter().map(|x| num(*x)).collect());
        match self {
            Value::Real(x) => num(*x),
            Value::Str(s) => json!(s),
            Value::PPoint(j) => json!({ "joints": list(j) }),
            Value::Trans(p) => {
                let m = p.to_homogeneous();
                let rows: Vec<serde_json::Value> = (0..4)
                    .map(|r| list(&[m[(r, 0)], m[(r, 1)], m[(r, 2)], m[(r, 3)]]))
                    .collect();
                json!({
                    "matrix": rows,
                    "trans": list(&to_trans(p)),
                    "rpy": list(&to_rpy(p)),
                })
            }
        }
    }

    /// Truth of a condition: a real is true when non-zero. Other types are a type mismatch.
    pub fn is_true(&self, operation: &str, argument: usize) -> Result<bool, ValueError> {
        self.as_real(operation, argument).map(|x| x != 0.0)
    }
}

impl From<f64> for Value {
    fn from(x: f64) -> Self {
        Value::Real(x)
    }
}

impl From<&str> for Value {
    fn from(s: &str) -> Self {
        Value::Str(s.to_string())
    }
}

impl From<String> for Value {
    fn from(s: String) -> Self {
        Value::Str(s)
    }
}

impl From<Pose> for Value {
    fn from(p: Pose) -> Self {
        Value::Trans(p)
    }
}

/// Text of a value as `TYPE` and the REPL show it.
///
/// A real prints as an integer when it is one (below 1e15), else in fixed notation with up to
/// 6 decimals and trailing zeros dropped (`0.333333`, `2.5`); from 1e15 on in the shortest
/// exponent form (`1.7e308`); a value that rounds to zero prints `0`, never `-0`. A transformation prints its V+ components `x y z yaw pitch roll`, a precision
/// point its joints, each as a real and separated by one space.
impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(x) => f.write_str(&format_real(*x)),
            Value::Str(s) => f.write_str(s),
            Value::Trans(p) => write_list(f, &to_trans(p)),
            Value::PPoint(j) => write_list(f, j),
        }
    }
}

fn write_list(f: &mut fmt::Formatter<'_>, values: &[f64]) -> fmt::Result {
    let parts: Vec<String> = values.iter().map(|x| format_real(*x)).collect();
    f.write_str(&parts.join(" "))
}

/// A real in the default display format: see the `Display` implementation of [`Value`].
pub fn format_real(x: f64) -> String {
    if !x.is_finite() {
        return if x.is_nan() {
            "NaN".to_string()
        } else if x > 0.0 {
            "inf".to_string()
        } else {
            "-inf".to_string()
        };
    }
    if crate::numtext::is_huge(x) {
        // 1.7e308, not its 309 digits (every f64 this large is a whole number).
        return crate::numtext::exponent(x);
    }
    let text = if x == x.trunc() {
        format!("{x:.0}")
    } else {
        let fixed = format!("{x:.6}");
        fixed
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    };
    if text.starts_with('-') && text[1..].bytes().all(|b| b == b'0' || b == b'.') {
        text[1..].to_string()
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_real_forms() {
        assert_eq!(format_real(5.0), "5");
        assert_eq!(format_real(-0.0), "0");
        assert_eq!(format_real(-1e-9), "0");
        assert_eq!(format_real(1.0 / 3.0), "0.333333");
        assert_eq!(format_real(2.5), "2.5");
        assert_eq!(format_real(-12.25), "-12.25");
    }

    #[test]
    fn json_forms() {
        assert_eq!(Value::Real(-0.0).to_json().to_string(), "0.0");
        assert_eq!(Value::Real(2.5).to_json().to_string(), "2.5");
        assert_eq!(Value::Str("a\"b".into()).to_json().to_string(), r#""a\"b""#);
        assert_eq!(
            Value::PPoint(vec![0.0, -90.0]).to_json().to_string(),
            r#"{"joints":[0.0,-90.0]}"#
        );
        // TRANS(480,0,500,0,180,-90): rotation rows (0 -1 0), (-1 0 0), (0 0 -1); the last
        // column is the translation and the last row (0 0 0 1).
        let p = crate::geometry::trans(480.0, 0.0, 500.0, 0.0, 180.0, -90.0);
        let j = Value::Trans(p).to_json();
        let want = [
            [0.0, -1.0, 0.0, 480.0],
            [-1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, -1.0, 500.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        for (r, row) in want.iter().enumerate() {
            for (c, w) in row.iter().enumerate() {
                let got = j["matrix"][r][c].as_f64().unwrap();
                assert!((got - w).abs() < 1e-12, "matrix[{r}][{c}] = {got}");
            }
        }
        let trans = j["trans"].as_array().unwrap();
        for (got, w) in trans.iter().zip([480.0, 0.0, 500.0, 0.0, 180.0, -90.0]) {
            assert!((got.as_f64().unwrap() - w).abs() < 1e-9, "{trans:?}");
        }
        // RPY: Rz(-90)·Rx(180) = [[0,1,0],[-1,0,0],[0,0,1]]·diag(1,-1,-1) = the same rotation,
        // so (rx, ry, rz) = (180, 0, -90).
        let rpy = j["rpy"].as_array().unwrap();
        for (got, w) in rpy.iter().zip([480.0, 0.0, 500.0, 180.0, 0.0, -90.0]) {
            assert!((got.as_f64().unwrap() - w).abs() < 1e-9, "{rpy:?}");
        }
    }
}
