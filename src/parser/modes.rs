//! The V+ statements that set the controller's motion modes: `CPON`, `CPOFF`, `NULL`, `NONULL`
//! (`[ALWAYS]`). They are recognised at the start of a line not followed by `=` or `[`, as the
//! other V+ statements are (`NULL` is a keyword, the NULL transformation, elsewhere). `ENABLE`,
//! `DISABLE` and `BRAKE` are V+ system statements (`super::vplus`).

use super::error::{Code, SyntaxError};
use super::stmt::{Builder, LineKind};
use crate::ast::{MotionMode, Span, StmtKind};
use crate::lexer::{Token, Word};

/// The statement words handled here, upper case.
pub const MODE_STATEMENTS: &[&str] = &["CPOFF", "CPON", "NONULL", "NULL"];

impl<'t, 'src: 't> Builder<'_, 't, 'src> {
    /// The statement of a line starting with `word` (upper case), when it is one of
    /// [`MODE_STATEMENTS`]; `rest` is the line after the word.
    pub(super) fn mode_statement(
        &mut self,
        word: &str,
        rest: &'t [(Token<'src>, Span)],
    ) -> Option<LineKind> {
        let mode = match word {
            "CPON" => MotionMode::CpOn,
            "CPOFF" => MotionMode::CpOff,
            "NULL" => MotionMode::Null,
            "NONULL" => MotionMode::NoNull,
            _ => return None,
        };
        let always = match rest {
            [] => false,
            [(Token::Word(Word::Name(name)), _), after @ ..]
                if name.eq_ignore_ascii_case("ALWAYS") =>
            {
                self.nothing_after(word, after, "only `ALWAYS` may follow");
                true
            }
            _ => {
                self.nothing_after(word, rest, "only `ALWAYS` may follow");
                false
            }
        };
        Some(LineKind::Simple(StmtKind::MotionMode { mode, always }))
    }

    fn nothing_after(&mut self, word: &str, rest: &[(Token<'src>, Span)], label: &str) {
        if let (Some((first, first_span)), Some((_, last_span))) = (rest.first(), rest.last()) {
            self.errors.push(
                SyntaxError::new(
                    Code::TrailingTokens,
                    format!("unexpected {first} after `{word}`"),
                    first_span.to(*last_span),
                    label.to_string(),
                )
                .with_help(format!("`{word}` or `{word} ALWAYS`")),
            );
        }
    }
}
