//! Printing of expressions and the small lexical pieces (numbers, strings, names).
//!
//! The printer emits the same token sequence the parser read, only re-cased and re-spaced:
//! parentheses are AST nodes ([`ExprKind::Paren`]), so no parentheses are added or dropped and
//! re-parsing the output builds the same tree.

use crate::ast::{BinaryOp, Constant, Expr, ExprKind, Name, UnaryOp};

/// A number in the shortest text that reads back as the same `f64`: plain decimal for
/// magnitudes from 1e-5 to below 1e15 (and zero), exponent form (`1.5e20`, `2e-7`) outside.
/// Values that cannot be written as a literal (infinity from an overflowing literal such as
/// `1e999`) are written as `1e999`, which reads back as infinity again.
pub fn number(value: f64) -> String {
    if value.is_infinite() {
        return if value > 0.0 { "1e999" } else { "-1e999" }.to_string();
    }
    let magnitude = value.abs();
    if magnitude == 0.0 || (1e-5..1e15).contains(&magnitude) {
        // Rust's `Display` for f64 is the shortest decimal that round-trips.
        let text = format!("{value}");
        if text == "-0" { "0".to_string() } else { text }
    } else {
        format!("{value:e}")
    }
}

/// A string literal: quotes around, an inner `"` doubled.
pub fn string_literal(value: &str) -> String {
    format!("\"{}\"", value.replace('"', "\"\""))
}

/// A user name in canonical form: lower case, prefix kept (the V+ editor lower-cases names).
pub fn name(name: &Name) -> &str {
    &name.key
}

/// Items separated by `", "`; an omitted item prints as nothing (`a, , c`), and trailing spaces
/// of omitted final items are trimmed (`a, ,`).
pub fn optional_list(items: &[Option<Expr>]) -> String {
    let parts: Vec<String> = items
        .iter()
        .map(|item| item.as_ref().map(expr).unwrap_or_default())
        .collect();
    parts.join(", ").trim_end().to_string()
}

/// Expressions separated by `", "`.
pub fn list(items: &[Expr]) -> String {
    items.iter().map(expr).collect::<Vec<_>>().join(", ")
}

/// An expression in canonical form.
pub fn expr(expression: &Expr) -> String {
    match &expression.kind {
        ExprKind::Number(value) => number(*value),
        ExprKind::Radix { text, .. } => text.clone(),
        ExprKind::String(value) => string_literal(value),
        ExprKind::Constant(constant) => constant_word(*constant).to_string(),
        ExprKind::Variable(variable) => name(variable).to_string(),
        ExprKind::Element { array, indices } => format!("{}[{}]", name(array), list(indices)),
        ExprKind::WholeArray(array) => format!("{}[]", name(array)),
        ExprKind::Call {
            function,
            builtin,
            args,
            parens,
        } => {
            let function = builtin
                .map(|builtin| builtin.name().to_string())
                .unwrap_or_else(|| function.text.to_ascii_uppercase());
            if *parens || !args.is_empty() {
                format!("{function}({})", list(args))
            } else {
                function
            }
        }
        ExprKind::Shift { location, offsets } => {
            format!("SHIFT({} BY {})", expr(location), optional_list(offsets))
        }
        ExprKind::Unary { op, operand, .. } => match op {
            UnaryOp::Neg => format!("-{}", expr(operand)),
            UnaryOp::Not => format!("NOT {}", expr(operand)),
        },
        ExprKind::Binary { op, lhs, rhs, .. } => match op {
            // Composition binds tightest and reads as one location: `HERE:TRANS(0, 0, 5)`.
            BinaryOp::Compose => format!("{}:{}", expr(lhs), expr(rhs)),
            _ => format!("{} {} {}", expr(lhs), op.symbol(), expr(rhs)),
        },
        ExprKind::Paren(inner) => format!("({})", expr(inner)),
        ExprKind::Format(format) => format_specifier(*format),
        // Only in modules with syntax errors, which are never formatted.
        ExprKind::Error => "?".to_string(),
    }
}

/// A format specifier in canonical form: upper-case letter, numbers as written (`/F8.2`, `/C`).
fn format_specifier(format: crate::ast::Format) -> String {
    let mut text = format!("/{}", format.kind.letter());
    if let Some(width) = format.width {
        text.push_str(&width.to_string());
    }
    if let Some(decimals) = format.decimals {
        text.push_str(&format!(".{decimals}"));
    }
    text
}

fn constant_word(constant: Constant) -> &'static str {
    match constant {
        Constant::True => "TRUE",
        Constant::False => "FALSE",
        Constant::On => "ON",
        Constant::Off => "OFF",
        Constant::Pi => "PI",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_in_their_shortest_form() {
        // Hand-picked: integers lose ".0", 0.1 stays 0.1 (not 0.1000000000000000055...),
        // tiny and huge magnitudes switch to exponent form.
        assert_eq!(number(12.0), "12");
        assert_eq!(number(0.1), "0.1");
        assert_eq!(number(250.910995483), "250.910995483");
        assert_eq!(number(1e-3), "0.001");
        assert_eq!(number(2e-7), "2e-7");
        assert_eq!(number(1.5e20), "1.5e20");
        assert_eq!(number(-0.0), "0");
        assert_eq!(number(f64::INFINITY), "1e999");
        for value in [
            1.0 / 3.0,
            std::f64::consts::PI,
            123456.789e3,
            9.999e-6,
            5e-324,
        ] {
            assert_eq!(number(value).parse::<f64>().unwrap(), value);
        }
    }

    #[test]
    fn strings_double_their_quotes() {
        assert_eq!(string_literal("say \"hi\""), "\"say \"\"hi\"\"\"");
    }
}
