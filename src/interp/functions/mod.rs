//! Built-in functions (spec section 2).
//!
//! Pure functions depend only on their arguments (and, for RANDOM, on a seeded generator) and
//! are called through [`call_pure`]. Functions that read the machine (HERE, SIG, TIMER, SPEED,
//! HAND, HELD, FORCE, TRIGGERED, DEFINED) go through the [`MachineState`] trait, which the
//! interpreter implements, and are called through [`call_machine`] (and [`defined`]).
//! [`lookup`] describes every function, for the interpreter and the static checker alike.
//!
//! Names are case-insensitive and include their `$` or `#` prefix (`$MID`, `#PPOINT`).

pub mod bytes;
pub mod location;
pub mod machine;
pub mod math;
pub mod messages;
pub mod string;

pub use location::decompose;
pub use machine::{MachineState, SpeedSetting, call_machine, call_machine_of, defined};
pub use math::{RandomSource, SplitMix64};
pub use string::{EncodeItem, FormatSpec, encode, format_number, parse_format_spec};

use crate::interp::error::ValueError;
use crate::interp::value::{Value, ValueType};

/// Who evaluates a function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FunctionKind {
    /// Evaluated by [`call_pure`] from its arguments alone.
    Pure,
    /// Reads machine state: evaluated by [`call_machine`].
    Machine,
    /// Takes a variable, not a value (`DEFINED`): the interpreter resolves the name and calls
    /// [`defined`].
    Special,
    /// Reads the state of the system the engine keeps beyond the arm (settings, tasks,
    /// errors, switches, parameters): evaluated by the interpreter from its values.
    System,
}

/// Description of one built-in function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FunctionInfo {
    /// Canonical (upper-case) name, with its `$`/`#` prefix.
    pub name: &'static str,
    /// Who evaluates it.
    pub kind: FunctionKind,
    /// Fewest arguments.
    pub min_args: usize,
    /// Most arguments; `None` for any number.
    pub max_args: Option<usize>,
    /// Type of the result.
    pub result: ValueType,
}

const fn info(
    name: &'static str,
    kind: FunctionKind,
    min_args: usize,
    max_args: Option<usize>,
    result: ValueType,
) -> FunctionInfo {
    FunctionInfo {
        name,
        kind,
        min_args,
        max_args,
        result,
    }
}

use FunctionKind::{Machine, Pure, Special, System};
use ValueType::{PPoint, Real, Str, Trans};

/// Every built-in function, in the order of spec section 2.
pub const FUNCTIONS: &[FunctionInfo] = &[
    info("SIN", Pure, 1, Some(1), Real),
    info("COS", Pure, 1, Some(1), Real),
    info("TAN", Pure, 1, Some(1), Real),
    info("ASIN", Pure, 1, Some(1), Real),
    info("ACOS", Pure, 1, Some(1), Real),
    info("ATAN2", Pure, 2, Some(2), Real),
    info("SQRT", Pure, 1, Some(1), Real),
    info("ABS", Pure, 1, Some(1), Real),
    info("INT", Pure, 1, Some(1), Real),
    info("MIN", Pure, 1, None, Real),
    info("MAX", Pure, 1, None, Real),
    info("MOD", Pure, 2, Some(2), Real),
    info("PI", Pure, 0, Some(0), Real),
    info("RANDOM", Pure, 0, Some(0), Real),
    info("HERE", Machine, 0, Some(0), Trans),
    info("TRANS", Pure, 0, Some(6), Trans),
    info("RPY", Pure, 0, Some(6), Trans),
    info("RX", Pure, 1, Some(1), Trans),
    info("RY", Pure, 1, Some(1), Trans),
    info("RZ", Pure, 1, Some(1), Trans),
    info("NULL", Pure, 0, Some(0), Trans),
    info("SHIFT", Pure, 1, Some(4), Trans),
    info("INVERSE", Pure, 1, Some(1), Trans),
    info("FRAME", Pure, 4, Some(4), Trans),
    info("DISTANCE", Pure, 2, Some(2), Real),
    info("DX", Pure, 1, Some(1), Real),
    info("DY", Pure, 1, Some(1), Real),
    info("DZ", Pure, 1, Some(1), Real),
    info("#PPOINT", Pure, 1, None, PPoint),
    info("SIG", Machine, 1, None, Real),
    info("TIMER", Machine, 1, Some(1), Real),
    info("SPEED", Machine, 1, Some(1), Real),
    info("DEFINED", Special, 1, Some(1), Real),
    info("SWITCH", Special, 1, Some(1), Real),
    info("HAND", Machine, 0, Some(0), Real),
    info("HELD", Machine, 0, Some(0), Real),
    info("FORCE", Machine, 0, Some(0), Real),
    info("PROXIMITY", Machine, 0, Some(0), Real),
    info("TRIGGERED", Machine, 0, Some(0), Real),
    info("$ENCODE", Pure, 0, None, Str),
    info("$CHR", Pure, 1, Some(1), Str),
    info("LEN", Pure, 1, Some(1), Real),
    info("$MID", Pure, 2, Some(3), Str),
    info("VAL", Pure, 1, Some(1), Real),
    info("ASC", Pure, 1, Some(2), Real),
    info("ACCEL", System, 1, Some(1), Real),
    info("$INTB", Pure, 1, Some(1), Str),
    info("INTB", Pure, 1, Some(2), Real),
    info("$LNGB", Pure, 1, Some(1), Str),
    info("LNGB", Pure, 1, Some(2), Real),
    info("$FLTB", Pure, 1, Some(1), Str),
    info("FLTB", Pure, 1, Some(2), Real),
    info("$DBLB", Pure, 1, Some(1), Str),
    info("DBLB", Pure, 1, Some(2), Real),
    info("$ERROR", Pure, 1, Some(1), Str),
    info("ERROR", System, 0, Some(2), Real),
    info("$TIME", System, 0, Some(2), Str),
    info("LAST", Special, 1, Some(1), Real),
    info("$DECODE", Special, 2, Some(3), Str),
    info("TASK", System, 0, Some(2), Real),
    info("STATUS", System, 1, Some(1), Real),
    info("GET.EVENT", System, 0, Some(1), Real),
    info("PRIORITY", System, 0, Some(0), Real),
    info("IOSTAT", System, 1, Some(2), Real),
    info("STATE", System, 1, Some(1), Real),
    info("SWITCH", Special, 1, Some(1), Real),
    info("PARAMETER", Special, 1, Some(1), Real),
    info("GETC", System, 1, Some(2), Real),
];

/// The description of the built-in function `name` (any case), if there is one.
pub fn lookup(name: &str) -> Option<&'static FunctionInfo> {
    FUNCTIONS.iter().find(|f| f.name.eq_ignore_ascii_case(name))
}

/// Checks the argument count of `function` against its table entry.
pub fn check_arity(function: &FunctionInfo, found: usize) -> Result<(), ValueError> {
    let ok = found >= function.min_args && function.max_args.is_none_or(|max| found <= max);
    if ok {
        return Ok(());
    }
    let plural = |n: usize| if n == 1 { "argument" } else { "arguments" };
    let expected = match function.max_args {
        Some(max) if max == function.min_args => format!("{max} {}", plural(max)),
        Some(max) => format!("{} to {max} {}", function.min_args, plural(max)),
        None => format!(
            "at least {} {}",
            function.min_args,
            plural(function.min_args)
        ),
    };
    Err(ValueError::Arity {
        function: function.name.to_string(),
        expected,
        found,
    })
}

/// Calls the pure built-in function `name` (any case) on evaluated arguments. `rng` feeds
/// RANDOM. A machine or unknown function name is an [`ValueError::UnknownFunction`] here.
pub fn call_pure(
    name: &str,
    args: &[Value],
    rng: &mut dyn RandomSource,
) -> Result<Value, ValueError> {
    let function = lookup(name)
        .filter(|f| f.kind == FunctionKind::Pure)
        .ok_or_else(|| ValueError::UnknownFunction {
            name: name.to_string(),
        })?;
    check_arity(function, args.len())?;
    let n = function.name;
    let value = match n {
        "SIN" | "COS" | "TAN" | "ASIN" | "ACOS" | "ATAN2" | "SQRT" | "ABS" | "INT" | "MIN"
        | "MAX" | "MOD" | "PI" | "RANDOM" => math::call(n, args, rng),
        "$ENCODE" | "$CHR" | "LEN" | "$MID" | "VAL" | "ASC" => string::call(n, args),
        "$INTB" | "INTB" | "$LNGB" | "LNGB" | "$FLTB" | "FLTB" | "$DBLB" | "DBLB" => {
            bytes::call(n, args)
        }
        "$ERROR" => {
            let x = args[0].as_real(n, 0)?;
            let code = if x.fract() == 0.0 && x.abs() < 1e9 {
                x as i32
            } else {
                0
            };
            // V+ reports a code it does not know with its own message for that.
            let text = messages::message(code)
                .filter(|_| x.fract() == 0.0)
                .unwrap_or("*Unknown error code*");
            Ok(Value::Str(text.to_string()))
        }
        _ => location::call(n, args),
    }?;
    // No function result is a NaN, an infinity or an overlong string.
    value.checked(n)
}
