//! Data sections: `.LOCATIONS`, `.REALS`, `.DOUBLES`, `.STRINGS` entries (V+ module format).

use super::error::{Code, SyntaxError};
use super::expr::{number_value, string_value};
use super::module::ModuleAssembler;
use crate::ast::*;
use crate::lexer::{self, Line, Token};

/// A data entry being collected (its numbers may continue on the next lines).
pub(super) struct PendingEntry {
    name: Name,
    indices: Vec<u32>,
    numbers: Vec<f64>,
    string: Option<String>,
    comment: Option<Comment>,
    span: Span,
    bad: bool,
}

impl<'t, 'src: 't> ModuleAssembler<'_, 't, 'src> {
    pub(super) fn data_line(
        &mut self,
        data: &mut DataSection,
        pending: &mut Vec<PendingEntry>,
        line: &Line,
        tokens: &[lexer::Spanned<'_>],
    ) {
        if tokens.is_empty() {
            data.comments.extend(line.comment.clone());
            return;
        }
        let continuation = matches!(
            tokens.first(),
            Some((Token::Number(_), _)) | Some((Token::Minus, _))
        );
        let mut index = 0;
        if !continuation || pending.is_empty() {
            self.finish_entry(data, pending);
            let name = match tokens.first() {
                Some((Token::Word(_), span))
                | Some((Token::StringName(_), span))
                | Some((Token::PointName(_), span)) => Name::new(span.text(self.source), *span),
                Some((other, span)) => {
                    self.errors.push(
                        SyntaxError::new(
                            Code::InvalidDataEntry,
                            format!("expected a variable name, found {other}"),
                            *span,
                            "expected a name",
                        )
                        .with_help("each entry starts with its name, then its value"),
                    );
                    return;
                }
                None => return,
            };
            index = 1;
            let mut indices = Vec::new();
            let mut span = name.span;
            if let Some((Token::LBracket, _)) = tokens.get(index) {
                index += 1;
                while let Some((token, token_span)) = tokens.get(index) {
                    index += 1;
                    match token {
                        Token::Number(text) => {
                            indices.push(text.parse::<u32>().unwrap_or(u32::MAX))
                        }
                        Token::Comma => {}
                        Token::RBracket => {
                            span = span.to(*token_span);
                            break;
                        }
                        _ => {}
                    }
                }
            }
            pending.push(PendingEntry {
                name,
                indices,
                numbers: Vec::new(),
                string: None,
                comment: line.comment.clone(),
                span,
                bad: false,
            });
        }
        let Some(entry) = pending.last_mut() else {
            return;
        };
        // An entry's comment is its first line's, else the first of its continuation lines'
        // (so that the formatter may put a wrapped entry on one line with that comment).
        if entry.comment.is_none() {
            entry.comment = line.comment.clone();
        }
        let mut negative = false;
        for (token, span) in &tokens[index..] {
            match token {
                Token::Minus if !negative => negative = true,
                Token::Number(text) => {
                    let value = number_value(text);
                    entry.numbers.push(if negative { -value } else { value });
                    negative = false;
                    entry.span = entry.span.to(*span);
                }
                Token::Str(raw) if entry.string.is_none() => {
                    entry.string = Some(string_value(raw));
                    entry.span = entry.span.to(*span);
                }
                Token::Comma => {}
                other => {
                    if !entry.bad {
                        self.errors.push(
                            SyntaxError::new(
                                Code::InvalidDataEntry,
                                format!("unexpected {other} in a data entry"),
                                *span,
                                "expected a number",
                            )
                            .with_help("data entries hold literal numbers (strings in .STRINGS)"),
                        );
                    }
                    entry.bad = true;
                }
            }
        }
    }

    pub(super) fn finish_entry(&mut self, data: &mut DataSection, pending: &mut Vec<PendingEntry>) {
        let Some(entry) = pending.pop() else { return };
        let count = entry.numbers.len();
        let mut problem = |message: String, help: &str| {
            self.errors.push(
                SyntaxError::new(Code::InvalidDataEntry, message, entry.span, "this entry")
                    .with_help(help.to_string()),
            );
        };
        let value = if entry.bad {
            DataValue::Error
        } else {
            match data.kind {
                DataKind::Locations => match entry.name.sigil {
                    Sigil::PrecisionPoint if count >= 1 => {
                        DataValue::PrecisionPoint(entry.numbers.clone())
                    }
                    Sigil::PrecisionPoint => {
                        problem(
                            format!("precision point `{}` has no joint values", entry.name.text),
                            "write one value per joint after the name",
                        );
                        DataValue::Error
                    }
                    Sigil::None if count == 12 => {
                        let mut numbers = [0.0; 12];
                        numbers.copy_from_slice(&entry.numbers);
                        DataValue::Transformation(numbers)
                    }
                    Sigil::None => {
                        problem(
                            format!(
                                "transformation `{}` needs 12 numbers, found {count}",
                                entry.name.text
                            ),
                            "a transformation is 9 rotation numbers then x y z (they may wrap over lines)",
                        );
                        DataValue::Error
                    }
                    Sigil::String => {
                        problem(
                            format!("string `{}` in .LOCATIONS", entry.name.text),
                            "strings go in a .STRINGS section",
                        );
                        DataValue::Error
                    }
                },
                DataKind::Reals | DataKind::Doubles => {
                    if entry.name.sigil != Sigil::None || count != 1 || entry.string.is_some() {
                        problem(
                            format!("real `{}` needs exactly one number", entry.name.text),
                            "write `name value`, such as `target.z 250.9`",
                        );
                        DataValue::Error
                    } else {
                        DataValue::Real(entry.numbers[0])
                    }
                }
                DataKind::Strings => match (&entry.string, entry.name.sigil, count) {
                    (Some(text), Sigil::String, 0) => DataValue::String(text.clone()),
                    _ => {
                        problem(
                            format!(
                                "string entry `{}` needs a `$` name and one string",
                                entry.name.text
                            ),
                            "write `$name \"text\"`",
                        );
                        DataValue::Error
                    }
                },
            }
        };
        data.entries.push(DataEntry {
            name: entry.name,
            indices: entry.indices,
            value,
            comment: entry.comment,
            span: entry.span,
        });
    }
}
