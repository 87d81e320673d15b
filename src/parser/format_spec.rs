//! Format specifiers of `TYPE` and `$ENCODE` (`/F8.2`, `/C2`, `/N`): the text after the `/`
//! to an [`ast::Format`](crate::ast::Format), and the diagnostics of bad ones.

use super::error::{Code, SyntaxError};
use crate::ast::{Expr, ExprKind, Format, FormatKind, Span};

/// The help line of every format diagnostic.
pub(crate) const FORMAT_HELP: &str = "formats are /D, /Fw.d, /Ew.d, /Gw.d, /Iw, /Hw, /Ow \
     (numbers after them), /Xn (spaces), /Cn (line breaks), /S (no line break at the end), /Bn (bell)";

/// Largest width, count or number of decimals.
pub(crate) const MAX_FORMAT_NUMBER: u32 = 1000;

/// Reads the text after the `/` of a format specifier (case-insensitive): a letter, then
/// `w`, `w.d` or `.d` where the letter allows them. The error is a message for the diagnostic.
pub(crate) fn parse_format(body: &str) -> Result<Format, String> {
    let mut chars = body.chars();
    let Some(letter) = chars.next() else {
        return Err("a format needs a letter after `/`".into());
    };
    let kind = match letter.to_ascii_uppercase() {
        'D' => FormatKind::Default,
        'F' => FormatKind::Fixed,
        'E' => FormatKind::Exponent,
        'G' => FormatKind::General,
        'I' => FormatKind::Integer,
        'H' => FormatKind::Hex,
        'O' => FormatKind::Octal,
        'X' => FormatKind::Spaces,
        'C' => FormatKind::NewLines,
        'S' | 'N' => FormatKind::NoNewLine,
        'B' => FormatKind::Bell,
        _ => return Err(format!("unknown format `/{body}`")),
    };
    let rest = chars.as_str();
    let (width_text, decimals_text) = match rest.split_once('.') {
        Some((w, d)) => (w, Some(d)),
        None => (rest, None),
    };
    let number = |text: &str| -> Result<Option<u32>, String> {
        if text.is_empty() {
            return Ok(None);
        }
        match text.parse::<u32>() {
            Ok(n) if text.bytes().all(|b| b.is_ascii_digit()) && n <= MAX_FORMAT_NUMBER => {
                Ok(Some(n))
            }
            Ok(_) => Err(format!(
                "`{text}` in format `/{body}` is larger than {MAX_FORMAT_NUMBER}"
            )),
            Err(_) => Err(format!(
                "`{text}` in format `/{body}` is not a whole number"
            )),
        }
    };
    let width = number(width_text)?;
    let decimals = match decimals_text {
        Some("") => {
            return Err(format!("format `/{body}` has no decimals after the `.`"));
        }
        Some(text) => number(text)?,
        None => None,
    };
    let (takes_width, takes_decimals) = kind.takes();
    let upper = letter.to_ascii_uppercase();
    if width.is_some() && !takes_width {
        return Err(format!("format `/{upper}` takes no number"));
    }
    if decimals.is_some() && !takes_decimals {
        return Err(format!("format `/{upper}` takes no decimals"));
    }
    Ok(Format {
        kind,
        width,
        decimals,
    })
}

/// The node of a format specifier written from `slash` to `span.end`: `word` is the text right
/// after the `/` with its span, if a word follows. A bad specifier is reported into `notes` and
/// becomes an error node.
pub(crate) fn format_node(
    slash: Span,
    word: Option<(String, Span)>,
    span: Span,
    notes: &mut Vec<SyntaxError>,
) -> Expr {
    let result = match &word {
        Some((text, word_span)) if word_span.start == slash.end => parse_format(text),
        Some(_) => Err("a format is written without spaces after the `/`".to_string()),
        None => Err("a format needs a letter after `/`".to_string()),
    };
    match result {
        Ok(format) => Expr::new(ExprKind::Format(format), span),
        Err(message) => {
            notes.push(
                SyntaxError::new(Code::BadFormat, message, span, "not a format specifier")
                    .with_help(FORMAT_HELP),
            );
            Expr::new(ExprKind::Error, span)
        }
    }
}

/// Reports a format specifier outside TYPE and `$ENCODE` and turns it into an error node.
/// `where_` words the place ("an operand of MOVE"); it is called only for a misplaced format, so
/// the common case (no format) builds no text.
pub(crate) fn misplace(expr: &mut Expr, where_: impl Fn() -> String, notes: &mut Vec<SyntaxError>) {
    if matches!(expr.kind, ExprKind::Format(_)) {
        notes.push(
            SyntaxError::new(
                Code::MisplacedFormat,
                format!("a format specifier cannot be {}", where_()),
                expr.span,
                "format specifier",
            )
            .with_help(
                "format specifiers are items of TYPE and arguments of $ENCODE; `/` between \
                 two operands divides",
            ),
        );
        expr.kind = ExprKind::Error;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(text: &str) -> Format {
        parse_format(text).unwrap_or_else(|e| panic!("{text}: {e}"))
    }

    #[test]
    fn widths_and_decimals_are_optional_where_allowed() {
        let f = ok("F8.2");
        assert_eq!(
            (f.kind, f.width, f.decimals),
            (FormatKind::Fixed, Some(8), Some(2))
        );
        let f = ok("e.3");
        assert_eq!(
            (f.kind, f.width, f.decimals),
            (FormatKind::Exponent, None, Some(3))
        );
        assert_eq!(ok("I5").width, Some(5));
        assert_eq!(ok("C").width, None);
        assert_eq!(ok("X3").kind, FormatKind::Spaces);
        assert_eq!(ok("n").kind, FormatKind::NoNewLine);
        assert_eq!(ok("s").kind, FormatKind::NoNewLine);
        assert_eq!(ok("B2").kind, FormatKind::Bell);
    }

    #[test]
    fn bad_specifiers_are_refused() {
        for bad in [
            "Q3", "I5.2", "C2.1", "N3", "D1", "F8.", "F1001", "F8.2.1", "Fx", "",
        ] {
            assert!(parse_format(bad).is_err(), "{bad} accepted");
        }
    }
}
