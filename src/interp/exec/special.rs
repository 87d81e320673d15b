//! Functions that take a variable rather than a value: `LAST(a[])` reads an array's extent,
//! `$DECODE($var, breaks, mode)` takes the leading part off a string variable and returns it
//! (V+ Language Reference Guide, LAST and $DECODE). `DEFINED` is in `eval.rs`.

use crate::ast::{Expr, ExprKind, Target, TargetKind};
use crate::interp::engine::Engine;
use crate::interp::error::ValueError;
use crate::interp::runtime_error::RuntimeError;
use crate::interp::scope::{Binding, Var};
use crate::interp::value::Value;

impl Engine {
    /// `LAST(a[])`: the highest index of the array's (only) subscript with an element
    /// defined; -1 when the array does not exist, has no element, or has more than one
    /// subscript.
    pub(crate) fn last_index(&mut self, args: &[Expr]) -> Result<Value, RuntimeError> {
        let Some(arg) = args.first() else {
            return Ok(Value::Real(-1.0));
        };
        let ExprKind::WholeArray(name) = &arg.kind else {
            return Err(RuntimeError::new(
                ValueError::BadArgument {
                    operation: "LAST".into(),
                    argument: 0,
                    reason: "is not an array with an omitted index".into(),
                    help: "write LAST(a[]) (V+: *Illegal array index*)".into(),
                },
                arg.span,
            ));
        };
        let last = match self.lookup(&name.key) {
            Some(Binding::Var(cell)) => match &*cell.borrow() {
                Var::Array(array) if array.dimensions() <= 1 => array.last(),
                _ => -1,
            },
            _ => -1,
        };
        Ok(Value::Real(last as f64))
    }

    /// `$DECODE($var, $breaks, mode)`: see [`decode`]; the variable keeps what is left.
    pub(crate) fn decode(&mut self, args: &[Expr], expr: &Expr) -> Result<Value, RuntimeError> {
        let (Some(variable), Some(breaks)) = (args.first(), args.get(1)) else {
            return Err(RuntimeError::new(
                ValueError::Arity {
                    function: "$DECODE".into(),
                    expected: "2 to 3 arguments".into(),
                    found: args.len(),
                },
                expr.span,
            ));
        };
        let target = match &variable.kind {
            ExprKind::Variable(name) => TargetKind::Variable(name.clone()),
            ExprKind::Element { array, indices } => TargetKind::Element {
                array: array.clone(),
                indices: indices.clone(),
            },
            _ => {
                return Err(RuntimeError::new(
                    ValueError::BadArgument {
                        operation: "$DECODE".into(),
                        argument: 0,
                        reason: "is not a string variable".into(),
                        help: "$DECODE changes its first argument: give it a string variable, not a constant or an expression".into(),
                    },
                    variable.span,
                ));
            }
        };
        let input = self.eval(variable)?;
        let input = input
            .as_str("$DECODE", 0)
            .map_err(|e| RuntimeError::new(e, variable.span))?
            .to_string();
        let breaks_value = self.eval(breaks)?;
        let break_chars = breaks_value
            .as_str("$DECODE", 1)
            .map_err(|e| RuntimeError::new(e, breaks.span))?
            .to_string();
        let mode = match args.get(2) {
            Some(mode) => self.whole(mode, "$DECODE mode")?,
            None => 0,
        };
        let (taken, rest) = decode(&input, &break_chars, mode);
        let target = Target {
            kind: target,
            span: variable.span,
        };
        self.assign(&target, Value::Str(rest))?;
        Ok(Value::Str(taken))
    }
}

/// V+'s `$DECODE` on `input` with the break characters `breaks` (compared without regard to
/// case): the part taken and the part left.
///
/// - mode 0 or below (except -2 and -3): everything up to the first break character;
/// - mode above 0: the leading break characters;
/// - mode -2: up to and including the first break character (the whole string when there is
///   none);
/// - mode -3: as -2 when there is a break character, else nothing (the input unchanged).
pub fn decode(input: &str, breaks: &str, mode: i64) -> (String, String) {
    let is_break = |c: char| {
        breaks
            .chars()
            .any(|b| b == c || b.to_lowercase().eq(c.to_lowercase()))
    };
    let split_at = |end: usize| (input[..end].to_string(), input[end..].to_string());
    let first_break = input.char_indices().find(|&(_, c)| is_break(c));
    if mode > 0 {
        let end = input
            .char_indices()
            .find(|&(_, c)| !is_break(c))
            .map_or(input.len(), |(at, _)| at);
        return split_at(end);
    }
    match (mode, first_break) {
        (-2 | -3, Some((at, c))) => split_at(at + c.len_utf8()),
        (-2, None) => split_at(input.len()),
        (-3, None) => (String::new(), input.to_string()),
        (_, Some((at, _))) => split_at(at),
        (_, None) => split_at(input.len()),
    }
}

#[cfg(test)]
mod tests {
    use super::decode;

    fn pair(a: &str, b: &str) -> (String, String) {
        (a.to_string(), b.to_string())
    }

    #[test]
    fn the_reference_guides_number_picking_loop() {
        // RG $DECODE: alternate mode 0 (a number) and mode 1 (the separators).
        let mut input = "12, 34  5".to_string();
        let mut numbers = Vec::new();
        loop {
            let (number, rest) = decode(&input, " ,", 0);
            numbers.push(number);
            let (_, rest) = decode(&rest, " ,", 1);
            input = rest;
            if input.is_empty() {
                break;
            }
        }
        assert_eq!(numbers, ["12", "34", "5"]);
    }

    #[test]
    fn modes_minus_two_and_minus_three_keep_the_break_character() {
        assert_eq!(decode("ab;cd", ";", -2), pair("ab;", "cd"));
        assert_eq!(decode("abcd", ";", -2), pair("abcd", ""));
        assert_eq!(decode("ab;cd", ";", -3), pair("ab;", "cd"));
        assert_eq!(decode("abcd", ";", -3), pair("", "abcd"));
    }

    #[test]
    fn break_characters_match_without_regard_to_case() {
        assert_eq!(decode("fooXbar", "x", 0), pair("foo", "Xbar"));
        assert_eq!(decode("xXy", "X", 1), pair("xX", "y"));
        assert_eq!(decode("", ",", 0), pair("", ""));
    }
}
