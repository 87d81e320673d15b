//! Chumsky errors to syntax diagnostics.

use chumsky::error::{Rich, RichPattern, RichReason};

use super::error::{Code, SyntaxError};
use crate::ast::Span;
use crate::lexer::{Kw, Token, Word};

/// Turns a chumsky error into a diagnostic saying what was expected and what was found.
pub(crate) fn convert_rich(error: &Rich<'_, Token<'_>, Span>) -> SyntaxError {
    let span = *error.span();
    let found = match error.found() {
        Some(token) => token.to_string(),
        None => "end of line".to_string(),
    };
    if let RichReason::Custom(message) = error.reason() {
        return SyntaxError::new(Code::ExpectedToken, message.clone(), span, message.clone());
    }
    let mut expected: Vec<String> = Vec::new();
    let mut wants_expression = false;
    let mut wants_end = false;
    for pattern in error.expected() {
        let text = match pattern {
            RichPattern::Token(token) => token.to_string(),
            RichPattern::Label(label) => {
                if label == "expression" {
                    wants_expression = true;
                }
                if label.starts_with('`')
                    || label == "expression"
                    || label.contains(' ')
                    || label.chars().all(|c| c.is_ascii_lowercase())
                {
                    label.to_string()
                } else {
                    format!("`{label}`")
                }
            }
            RichPattern::EndOfInput => {
                wants_end = true;
                "end of line".to_string()
            }
            RichPattern::Identifier(name) => format!("`{name}`"),
            RichPattern::Any => "something".to_string(),
            _ => continue,
        };
        if !expected.contains(&text) {
            expected.push(text);
        }
    }
    // After a complete operand, operators, argument lists, indexing and modifier words are
    // always possible; listing them only adds noise when something else is also expected.
    const NOISE: &[&str] = &[
        "operator",
        "arguments",
        "`[`",
        "`(`",
        "`ALWAYS`",
        "`MMPS`",
        "`IPS`",
        "`MONITOR`",
        "`UNTIL`",
    ];
    if expected.iter().any(|text| !NOISE.contains(&text.as_str())) {
        expected.retain(|text| !NOISE.contains(&text.as_str()));
    }
    if wants_expression
        && let Some(Token::Word(Word::Kw(keyword))) = error.found()
        && could_be_a_name(*keyword)
    {
        return keyword_as_name(*keyword, span);
    }
    let list = join_alternatives(&expected);
    let code = if wants_expression {
        Code::ExpectedExpression
    } else if wants_end && expected.len() == 1 {
        Code::TrailingTokens
    } else {
        Code::ExpectedToken
    };
    let message = match code {
        Code::ExpectedExpression => format!("expected an expression, found {found}"),
        Code::TrailingTokens => format!("unexpected {found} after the end of the statement"),
        _ => format!("expected {list}, found {found}"),
    };
    let mut diagnostic = SyntaxError::new(code, message, span, format!("expected {list}"));
    if code == Code::TrailingTokens {
        diagnostic = diagnostic.with_help("one statement per line; `=` assigns, `==` compares");
    }
    if error.found() == Some(&Token::Eq) && expected.iter().any(|text| text == "`=`") {
        diagnostic = diagnostic.with_help("`=` assigns, `==` compares");
    }
    diagnostic
}

/// Whether a keyword found where an operand is expected was most likely meant as a name: every
/// keyword but the words that only join or end other constructs (`THEN`, `TO`, `AND`, ...).
fn could_be_a_name(keyword: Kw) -> bool {
    !matches!(
        keyword,
        Kw::Then
            | Kw::Else
            | Kw::End
            | Kw::Do
            | Kw::Until
            | Kw::To
            | Kw::Step
            | Kw::Of
            | Kw::By
            | Kw::Value
            | Kw::Any
            | Kw::Or
            | Kw::Xor
            | Kw::And
            | Kw::Bor
            | Kw::Bxor
            | Kw::Mod
            | Kw::Band
    )
}

/// `grasp` used as a name: the keyword, and a name to use instead.
pub(crate) fn keyword_as_name(keyword: Kw, span: Span) -> SyntaxError {
    let upper = keyword.as_str();
    let lower = upper.to_ascii_lowercase();
    SyntaxError::new(
        Code::KeywordAsName,
        format!("`{lower}` is the keyword {upper} and cannot name a variable"),
        span,
        format!("the keyword {upper}"),
    )
    .with_help(format!(
        "rename it, for example `my.{lower}` or `{lower}.1` (names may contain `.` and `_`)"
    ))
}

fn join_alternatives(items: &[String]) -> String {
    match items {
        [] => "something else".to_string(),
        [one] => one.clone(),
        [init @ .., last] => {
            let shown: Vec<&str> = init.iter().take(5).map(String::as_str).collect();
            format!("{} or {last}", shown.join(", "))
        }
    }
}
