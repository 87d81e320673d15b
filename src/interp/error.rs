//! Errors of the value layer: operators, arrays and built-in functions.
//!
//! These errors carry no source spans. The interpreter attaches the span of the offending
//! expression; [`ValueError::argument`] says which operand or argument was at fault (0-based),
//! so the caller can point at that child rather than at the whole call.

use miette::Diagnostic;
use thiserror::Error;

/// An error from evaluating an operator, an array access or a built-in function.
#[derive(Debug, Clone, PartialEq, Error, Diagnostic)]
#[non_exhaustive]
pub enum ValueError {
    /// An operand or argument has the wrong type.
    #[error("{operation}: {} must be a {expected}, found a {found}", ordinal(*argument))]
    #[diagnostic(
        code(rpl::runtime::type_mismatch),
        help(
            "convert the value or use a variable of the right kind ($ for strings, # for precision points)"
        )
    )]
    TypeMismatch {
        /// The operator symbol or function name.
        operation: String,
        /// Which operand or argument, 0-based (for a binary operator 0 is the left side).
        argument: usize,
        /// What was expected, e.g. "real" or "transformation".
        expected: &'static str,
        /// The type that was found.
        found: &'static str,
    },

    /// Division (or MOD) by zero.
    #[error("{operation}: division by zero")]
    #[diagnostic(
        code(rpl::runtime::division_by_zero),
        help("check the divisor before dividing")
    )]
    DivisionByZero {
        /// The operator or function, `/` or `MOD`.
        operation: String,
    },

    /// A variable or array element was read before any value was assigned to it.
    #[error("undefined value: {name}")]
    #[diagnostic(
        code(rpl::runtime::undefined_value),
        help("assign a value before reading it; DEFINED(x) tests whether it has one")
    )]
    UndefinedValue {
        /// The variable or element, e.g. `a[2,1]`.
        name: String,
    },

    /// An argument has the right type but an unusable value (out of a function's domain,
    /// not an integer where one is needed, degenerate geometry, ...).
    #[error("{operation}: {} is invalid: {reason}", ordinal(*argument))]
    #[diagnostic(code(rpl::runtime::bad_argument), help("{help}"))]
    BadArgument {
        /// The operator symbol or function name.
        operation: String,
        /// Which operand or argument, 0-based.
        argument: usize,
        /// Why the value cannot be used.
        reason: String,
        /// What a valid value looks like.
        help: String,
    },

    /// A result too large for a real: an infinity or NaN would follow, and none is ever a
    /// value (a transformation composed of two at 1e308 mm, a distance beyond 1.8e308 mm).
    #[error("{operation}: the result is too large for a number (beyond about 1.8e308)")]
    #[diagnostic(
        code(rpl::runtime::overflow),
        help("keep coordinates and results far below 1.8e308 (any real cell is within 1e5 mm)")
    )]
    Overflow {
        /// The operator symbol or function name.
        operation: String,
    },

    /// A string longer than a string may be (V+: *String variable overflow*).
    #[error(
        "{operation}: the string would be {length} characters long, more than the {max} a string holds"
    )]
    #[diagnostic(
        code(rpl::runtime::string_overflow),
        help(
            "V+ strings hold at most 128 characters (*String variable overflow*): keep the text in several strings"
        )
    )]
    StringOverflow {
        /// The operator symbol, function or statement that made it.
        operation: String,
        /// The length it would have had, characters.
        length: usize,
        /// The limit, [`crate::parser::MAX_STRING_LENGTH`].
        max: usize,
    },

    /// A function was called with the wrong number of arguments.
    #[error("{function} takes {expected}, got {found}")]
    #[diagnostic(
        code(rpl::runtime::arity),
        help("see the list of built-in functions for the arguments {function} takes")
    )]
    Arity {
        /// The function name.
        function: String,
        /// The accepted count, in words: "1 argument", "2 to 4 arguments".
        expected: String,
        /// How many were given.
        found: usize,
    },

    /// No built-in function has this name.
    #[error("unknown function {name}")]
    #[diagnostic(
        code(rpl::runtime::unknown_function),
        help("check the spelling; user programs are called with CALL, not as functions")
    )]
    UnknownFunction {
        /// The name as written.
        name: String,
    },

    /// An array index is negative, not an integer, or has the wrong number of subscripts.
    #[error(
        "bad index {index} in subscript {} of {name}: {reason}",
        subscript + 1,
        index = crate::numtext::Num(*index)
    )]
    #[diagnostic(
        code(rpl::runtime::bad_index),
        help("array indices are whole numbers from 0; arrays have up to 3 dimensions")
    )]
    BadIndex {
        /// The array name, or "array" when not known here.
        name: String,
        /// The offending index value.
        index: f64,
        /// Which subscript, 0-based.
        subscript: usize,
        /// Why it is rejected.
        reason: String,
    },

    /// An array is indexed with the wrong number of subscripts.
    #[error("wrong number of subscripts for {name}: {found} given, {expected} expected")]
    #[diagnostic(
        code(rpl::runtime::subscript_count),
        help("an array keeps the number of subscripts of its first assignment; at most 3")
    )]
    SubscriptCount {
        /// The array name.
        name: String,
        /// How many it takes: "1 to 3" for a new array, else its number.
        expected: String,
        /// How many were given.
        found: usize,
    },

    /// The machine (interpreter or simulation) could not answer a state query.
    #[error("{function}: {message}")]
    #[diagnostic(code(rpl::runtime::machine_state), help("{help}"))]
    MachineState {
        /// The function that asked, e.g. `SIG`.
        function: String,
        /// What went wrong.
        message: String,
        /// What to do about it.
        help: String,
    },
}

impl ValueError {
    /// The 0-based operand or argument the error is about, where there is one.
    pub fn argument(&self) -> Option<usize> {
        match self {
            ValueError::TypeMismatch { argument, .. }
            | ValueError::BadArgument { argument, .. } => Some(*argument),
            ValueError::BadIndex { subscript, .. } => Some(*subscript),
            _ => None,
        }
    }

    /// The stable diagnostic code, e.g. `rpl::runtime::type_mismatch`.
    pub fn code_str(&self) -> String {
        self.code().map(|c| c.to_string()).unwrap_or_default()
    }

    pub(crate) fn type_mismatch(
        operation: &str,
        argument: usize,
        expected: &'static str,
        found: &'static str,
    ) -> Self {
        ValueError::TypeMismatch {
            operation: operation.to_string(),
            argument,
            expected,
            found,
        }
    }

    pub(crate) fn bad_argument(
        operation: &str,
        argument: usize,
        reason: impl Into<String>,
        help: impl Into<String>,
    ) -> Self {
        ValueError::BadArgument {
            operation: operation.to_string(),
            argument,
            reason: reason.into(),
            help: help.into(),
        }
    }
}

/// "argument 1", "argument 2", ...: messages count from 1 as users do.
fn ordinal(argument: usize) -> String {
    format!("argument {}", argument + 1)
}
