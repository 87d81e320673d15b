//! The logical-unit I/O statements ([`IoStmt`]): `FOPEN`, `FOPENR/W/A/D`, `FCLOSE`,
//! `FEMPTY`, `FSEEK`, `FCMND`, `FDELETE`, `READ`, `WRITE` (V+ Language Reference Guide, under
//! each name). Each is `WORD (unit operands) rest`: the parenthesised operands first, then
//! what the statement transfers. Like the V+ statements of `vplus.rs`, the words are plain
//! names in RPL, so a line `read = 1` is still an assignment.

use super::error::{Code, SyntaxError};
use super::line::run_line;
use super::stmt::{Builder, LineKind, error_expr};
use crate::ast::*;
use crate::lexer::Token;

/// The statement words of this module, in upper case.
pub const IO_STATEMENTS: &[&str] = &[
    "FOPEN", "FOPENR", "FOPENW", "FOPENA", "FOPEND", "FCLOSE", "FEMPTY", "FSEEK", "FCMND",
    "FDELETE", "READ", "WRITE",
];

use super::vplus::{Tokens, matching_paren};

/// The usage line of each statement, for diagnostics.
fn usage(word: &str) -> &'static str {
    match word {
        "FOPEN" => "FOPEN (lun, mode) attribute_list",
        "FOPENR" | "FOPENW" | "FOPENA" | "FOPEND" => "FOPENR (lun, record_length, mode) file_spec",
        "FCLOSE" => "FCLOSE (lun)",
        "FEMPTY" => "FEMPTY (lun)",
        "FSEEK" => "FSEEK (lun, record)",
        "FCMND" => "FCMND (lun, command_code) $out_string, $in_string",
        "FDELETE" => "FDELETE (lun) file_spec",
        "READ" => "READ (lun, record_or_handle, mode) variable, ..., variable",
        _ => "WRITE (lun, record_or_handle, mode) format_list",
    }
}

impl<'t, 'src: 't> Builder<'_, 't, 'src> {
    /// `word` (upper case, one of [`IO_STATEMENTS`]) with its operands `rest`.
    pub(super) fn io_statement(&mut self, word: &str, rest: Tokens<'t, 'src>) -> LineKind {
        let usage = usage(word);
        let (unit, after) = match rest.first() {
            Some((Token::LParen, _)) => match matching_paren(rest, 0) {
                Some(close) => (Some(&rest[1..close]), &rest[close + 1..]),
                None => {
                    self.errors.push(
                        SyntaxError::new(
                            Code::ExpectedToken,
                            "missing `)`",
                            self.end_of_line,
                            "the logical unit's `(` is not closed",
                        )
                        .with_help(format!("usage: {usage}")),
                    );
                    return LineKind::Simple(error());
                }
            },
            _ => (None, rest),
        };
        let (max_unit, min_unit) = match word {
            "FOPEN" | "FSEEK" | "FCMND" => (2, if word == "FOPEN" { 1 } else { 2 }),
            "FCLOSE" | "FEMPTY" | "FDELETE" => (1, 1),
            _ => (3, 1),
        };
        // READ and WRITE without a unit use the terminal (logical unit 4).
        let unit_args = match unit {
            Some(tokens) => self.io_operands(word, tokens, min_unit, max_unit, usage, false),
            None if matches!(word, "READ" | "WRITE") => Vec::new(),
            None => {
                self.errors.push(
                    SyntaxError::new(
                        Code::OperandCount,
                        format!("`{word}` needs its logical unit in parentheses"),
                        self.head,
                        "no `(lun)` after the statement",
                    )
                    .with_help(format!("usage: {usage}")),
                );
                return LineKind::Simple(error());
            }
        };
        let mut unit_args = unit_args.into_iter();
        let mut next = || unit_args.next().flatten();
        let lun_or_terminal = |lun: Option<Expr>, builder: &mut Self| {
            lun.unwrap_or_else(|| {
                if unit.is_some() {
                    builder.errors.push(
                        SyntaxError::new(
                            Code::OperandCount,
                            format!("`{word}` needs a logical unit"),
                            builder.head,
                            "the unit is omitted",
                        )
                        .with_help(format!("usage: {usage}")),
                    );
                    error_expr(builder.head)
                } else {
                    Expr::new(ExprKind::Number(4.0), builder.head)
                }
            })
        };
        let lun = next();
        let second = next();
        let third = next();
        let kind = match word {
            "FOPEN" => {
                let attributes = self.io_operands(word, after, 1, usize::MAX, usage, true);
                IoStmt::Open {
                    lun: lun_or_terminal(lun, self),
                    mode: second,
                    attributes,
                }
            }
            "FOPENR" | "FOPENW" | "FOPENA" | "FOPEND" => {
                let access = match word {
                    "FOPENR" => FileAccess::Read,
                    "FOPENW" => FileAccess::Write,
                    "FOPENA" => FileAccess::Append,
                    _ => FileAccess::Directory,
                };
                let min = if access == FileAccess::Directory {
                    0
                } else {
                    1
                };
                let spec = self
                    .io_operands(word, after, min, 1, usage, false)
                    .into_iter()
                    .next()
                    .flatten()
                    // FOPEND without a specification lists everything.
                    .unwrap_or_else(|| Expr::new(ExprKind::String(String::new()), self.head));
                IoStmt::OpenFile {
                    access,
                    lun: lun_or_terminal(lun, self),
                    record_length: second,
                    mode: third,
                    spec,
                }
            }
            "FCLOSE" | "FEMPTY" => {
                self.io_operands(word, after, 0, 0, usage, false);
                let lun = lun_or_terminal(lun, self);
                if word == "FCLOSE" {
                    IoStmt::Close { lun }
                } else {
                    IoStmt::Empty { lun }
                }
            }
            "FSEEK" => {
                self.io_operands(word, after, 0, 0, usage, false);
                IoStmt::Seek {
                    lun: lun_or_terminal(lun, self),
                    record: second.unwrap_or_else(|| error_expr(self.head)),
                }
            }
            "FCMND" => {
                let mut strings = self
                    .io_operands(word, after, 0, 2, usage, false)
                    .into_iter();
                let out = strings.next().flatten();
                let reply = strings
                    .next()
                    .flatten()
                    .map(|reply| self.target(reply, false));
                IoStmt::Command {
                    lun: lun_or_terminal(lun, self),
                    code: second.unwrap_or_else(|| error_expr(self.head)),
                    out,
                    reply,
                }
            }
            "FDELETE" => {
                let object = self
                    .io_operands(word, after, 1, 1, usage, false)
                    .into_iter()
                    .next()
                    .flatten()
                    .unwrap_or_else(|| error_expr(self.head));
                IoStmt::Delete {
                    lun: lun_or_terminal(lun, self),
                    object,
                }
            }
            "READ" => {
                let targets = self
                    .io_operands(word, after, 1, usize::MAX, usage, false)
                    .into_iter()
                    .flatten()
                    .map(|target| self.target(target, false))
                    .collect();
                IoStmt::Read {
                    lun: lun_or_terminal(lun, self),
                    record: second,
                    mode: third,
                    targets,
                }
            }
            _ => {
                let items = self.io_operands(word, after, 0, usize::MAX, usage, true);
                // `/N` is V+'s "do not wait for the output to complete" (WRITE, TYPE); in
                // WRITE it is kept apart from the record's formats.
                let mut no_wait = false;
                let items = items
                    .into_iter()
                    .filter(|item| {
                        let is_n = matches!(item, Some(Expr { kind: ExprKind::Format(_), span })
                            if span.text(self.source).eq_ignore_ascii_case("/N"));
                        no_wait |= is_n;
                        !is_n
                    })
                    .collect();
                IoStmt::Write {
                    lun: lun_or_terminal(lun, self),
                    record: second,
                    mode: third,
                    items,
                    no_wait,
                }
            }
        };
        LineKind::Simple(StmtKind::Io(kind))
    }

    /// A comma list of operands with its count checked; format specifiers only where
    /// `formats` allows them (FOPEN's attributes and WRITE's list, composed like TYPE's).
    fn io_operands(
        &mut self,
        word: &str,
        tokens: Tokens<'t, 'src>,
        min: usize,
        max: usize,
        usage: &str,
        formats: bool,
    ) -> Vec<Option<Expr>> {
        let mut args = if tokens.is_empty() {
            Vec::new()
        } else {
            let end = Span::at(tokens[tokens.len() - 1].1.end);
            let (output, errors) = run_line!(self.parsers, operands, tokens, end, self.errors);
            self.report_rich(errors);
            let Some(operands) = output else {
                return Vec::new();
            };
            self.refuse_modifiers_and_until(&operands, word, usage);
            operands.args
        };
        let count = args.len();
        if count < min || count > max {
            let wanted = if min == max {
                format!("{min}")
            } else if max == usize::MAX {
                format!("at least {min}")
            } else {
                format!("{min} to {max}")
            };
            let span = match (tokens.first(), tokens.last()) {
                (Some((_, first)), Some((_, last))) => first.to(*last),
                _ => self.end_of_line,
            };
            self.errors.push(
                SyntaxError::new(
                    Code::OperandCount,
                    format!("`{word}` takes {wanted} operand(s) here, found {count}"),
                    span,
                    "here",
                )
                .with_secondary(self.head, "this statement")
                .with_help(format!("usage: {usage}")),
            );
        }
        if !formats {
            for arg in args.iter_mut().flatten() {
                super::format_spec::misplace(arg, || format!("an operand of {word}"), self.errors);
            }
        }
        args
    }
}

fn error() -> StmtKind {
    StmtKind::Error { body: Vec::new() }
}
