//! The V+ statements that are plain names rather than keywords and set the controller's motion
//! modes: `CPON`, `CPOFF`, `NULL`, `NONULL` (`[ALWAYS]`), `ENABLE` / `DISABLE switch, ...`,
//! `BRAKE`. They are recognised at the start of a line not followed by `=` or `[` (so `null`
//! can still be a variable in V+ files that assign it), as V+ statements RPL does not run are.

use super::error::{Code, SyntaxError};
use super::stmt::{Builder, LineKind};
use crate::ast::{MotionMode, Name, Span, StmtKind};
use crate::lexer::{Token, Word};

/// The statement words handled here, upper case.
pub const MODE_STATEMENTS: &[&str] = &[
    "BRAKE", "CPOFF", "CPON", "DISABLE", "ENABLE", "NONULL", "NULL",
];

/// The system switches the simulation has (`ENABLE`/`DISABLE` of another one is kept, with a
/// warning, and changes nothing).
pub const SIMULATED_SWITCHES: &[&str] = &["CP"];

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
            "ENABLE" | "DISABLE" => return Some(self.switches(word == "ENABLE", rest)),
            "BRAKE" => {
                self.nothing_after(word, rest, "`BRAKE` takes no operands");
                return Some(LineKind::Simple(StmtKind::Brake));
            }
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

    /// `ENABLE` / `DISABLE` and their comma-separated switch names.
    fn switches(&mut self, enable: bool, rest: &'t [(Token<'src>, Span)]) -> LineKind {
        let keyword = if enable { "ENABLE" } else { "DISABLE" };
        let mut switches = Vec::new();
        let mut tokens = rest.iter();
        loop {
            match tokens.next() {
                Some((Token::Word(Word::Name(name)), span)) => {
                    if !SIMULATED_SWITCHES.contains(&name.to_ascii_uppercase().as_str()) {
                        self.errors.push(
                            SyntaxError::new(
                                Code::UnsupportedStatement,
                                format!(
                                    "V+ switch `{}` is not simulated by RPL",
                                    name.to_ascii_uppercase()
                                ),
                                *span,
                                "recognised, ignored",
                            )
                            .warning()
                            .with_help("RPL simulates the CP switch; the line is kept"),
                        );
                    }
                    switches.push(Name::new(name, *span))
                }
                other => {
                    let at = other.map_or(self.end_of_line, |(_, span)| *span);
                    self.errors.push(
                        SyntaxError::new(
                            Code::ExpectedToken,
                            format!("expected a switch name after `{keyword}`"),
                            at,
                            "a switch name, such as CP",
                        )
                        .with_help(format!(
                            "`{keyword} CP`, or several: `{keyword} CP, MESSAGES`"
                        )),
                    );
                    return LineKind::Simple(StmtKind::Error { body: Vec::new() });
                }
            }
            match tokens.next() {
                None => break,
                Some((Token::Comma, _)) => {}
                Some((_, span)) => {
                    self.errors.push(
                        SyntaxError::new(
                            Code::ExpectedToken,
                            "expected `,` between switch names",
                            *span,
                            "expected `,` or the end of the line",
                        )
                        .with_help(format!("`{keyword} CP, MESSAGES`")),
                    );
                    return LineKind::Simple(StmtKind::Error { body: Vec::new() });
                }
            }
        }
        LineKind::Simple(StmtKind::Switch { enable, switches })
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
