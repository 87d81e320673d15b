//! Recovery helpers: nearest-word suggestions and the nesting pre-scan.

use crate::lexer::{Kw, Token, Word};

/// Deepest nesting of IF/WHILE/DO/FOR/CASE blocks inside one program.
pub const MAX_BLOCK_DEPTH: usize = 64;

/// Deepest expression nesting on one line, counted as the bracket depth plus the prefix
/// operators and `^` (the operators that make the expression parser recurse).
pub const MAX_EXPRESSION_DEPTH: usize = 32;

/// Most operators and brackets on one line. Bounds the depth of an expression tree (a chain
/// `a + b + c ...` is as deep as it is long), so tree walkers cannot overflow the stack.
pub const MAX_LINE_OPERATORS: usize = 256;

pub use crate::suggest::edit_distance;

/// The candidate nearest to `word`, if it is close enough to be a likely misspelling: at most
/// one edit for short words, two for words of five letters or more.
pub fn nearest<'a>(word: &str, candidates: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    let allowed = if word.len() >= 5 { 2 } else { 1 };
    candidates
        .map(|candidate| (edit_distance(word, candidate), candidate))
        .filter(|(distance, _)| *distance <= allowed)
        .min_by_key(|(distance, _)| *distance)
        .map(|(_, candidate)| candidate)
}

/// The nearest statement keyword to a misspelled word.
pub fn nearest_statement_keyword(word: &str) -> Option<&'static str> {
    nearest(
        word,
        Kw::ALL
            .iter()
            .filter(|kw| kw.starts_statement())
            .map(|kw| kw.as_str()),
    )
}

/// The expression depth of a line (see [`MAX_EXPRESSION_DEPTH`]) and its count of operators
/// and brackets (see [`MAX_LINE_OPERATORS`]).
pub fn expression_depth(tokens: &[(Token<'_>, crate::ast::Span)]) -> (usize, usize) {
    let operators = tokens
        .iter()
        .filter(|(token, _)| {
            matches!(
                token,
                Token::LParen
                    | Token::LBracket
                    | Token::Colon
                    | Token::Eq
                    | Token::Ne
                    | Token::Lt
                    | Token::Gt
                    | Token::Le
                    | Token::Ge
                    | Token::Plus
                    | Token::Minus
                    | Token::Star
                    | Token::Slash
                    | Token::Caret
                    | Token::Word(Word::Kw(
                        Kw::Or
                            | Kw::Xor
                            | Kw::And
                            | Kw::Not
                            | Kw::Bor
                            | Kw::Bxor
                            | Kw::Mod
                            | Kw::Band
                    ))
            )
        })
        .count();
    let mut brackets = 0usize;
    let mut deepest = 0usize;
    let mut recursing = 0usize;
    let mut operand_expected = true;
    for (token, _) in tokens {
        match token {
            Token::LParen | Token::LBracket => {
                brackets += 1;
                deepest = deepest.max(brackets);
                operand_expected = true;
            }
            Token::RParen | Token::RBracket => {
                brackets = brackets.saturating_sub(1);
                operand_expected = false;
            }
            Token::Caret => {
                recursing += 1;
                operand_expected = true;
            }
            Token::Minus | Token::Word(Word::Kw(Kw::Not)) if operand_expected => recursing += 1,
            Token::Number(_)
            | Token::Radix(_)
            | Token::Str(_)
            | Token::StringName(_)
            | Token::PointName(_)
            | Token::Word(Word::Name(_)) => operand_expected = false,
            _ => operand_expected = true,
        }
    }
    (deepest + recursing, operators)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_keyword_suggests_likely_misspellings_only() {
        assert_eq!(nearest_statement_keyword("SIGANL"), Some("SIGNAL"));
        assert_eq!(nearest_statement_keyword("mvoe"), Some("MOVE"));
        assert_eq!(nearest_statement_keyword("MOVX"), Some("MOVE"));
        assert_eq!(nearest_statement_keyword("zzzzzz"), None);
    }
}
