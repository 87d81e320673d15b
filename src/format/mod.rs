//! `rpl fmt`: the canonical layout of RPL modules.
//!
//! Keywords upper case, user names lower case (as the V+ editor writes them), 4-space block
//! indentation, one space after commas and around binary operators (none around `:`), every
//! comment and blank line kept, data sections in column layout, numbers in their shortest
//! round-trip form. The printer works from the AST, so formatting is meaning-preserving by
//! construction: it re-emits the parsed token sequence with canonical spelling and spacing, and
//! `parse(format(x))` equals `parse(x)` up to spans. Formatting is idempotent.
//!
//! A module with syntax errors is not formatted: its AST holds error nodes whose text is lost.

mod data;
mod expr;
mod stmt;
mod system;

pub use expr::number;
pub use stmt::INDENT;

use std::collections::HashMap;

use crate::ast::{Item, Module, Program, Span};
use crate::lexer::Token;
use crate::parser::SyntaxError;

/// Formats a module's source. Refuses (returning the errors) when it has syntax errors;
/// warnings do not prevent formatting.
pub fn format_module(source: &str) -> Result<String, Vec<SyntaxError>> {
    let parse = crate::parser::parse(source);
    let module = parse.module;
    let errors: Vec<SyntaxError> = parse
        .diagnostics
        .into_iter()
        .filter(SyntaxError::is_error)
        .collect();
    if errors.is_empty() {
        Ok(print_module(&module, source))
    } else {
        Err(errors)
    }
}

/// Prints a parsed module in canonical form. The module must be free of syntax errors (error
/// nodes print as `?`). `source` is the text it was parsed from: the comments the tree does not
/// hold (on `.END` lines, on continuation lines of data entries) are taken from it.
pub fn print_module(module: &Module, source: &str) -> String {
    let mut printer = Printer::new(source);
    for item in &module.items {
        match item {
            Item::Program(program) => printer.program(program),
            Item::Data(section) => printer.data_section(section),
            Item::Comment(comment) => {
                printer.out.push_str(&comment.text);
                printer.out.push('\n');
            }
            Item::Blank(_) => printer.out.push('\n'),
        }
    }
    printer.out
}

/// The output being built.
#[derive(Debug)]
struct Printer<'s> {
    out: String,
    source: &'s str,
    /// Every comment of the source (its offset and text) by the offset of its line's start.
    line_comments: HashMap<usize, (usize, &'s str)>,
}

impl<'s> Printer<'s> {
    fn new(source: &'s str) -> Self {
        let mut line_comments = HashMap::new();
        for (token, span) in crate::lexer::lex(source) {
            if let Token::Comment(text) = token {
                let line = line_start(source, span.start);
                line_comments.insert(line, (span.start, text.trim_end()));
            }
        }
        Printer {
            out: String::with_capacity(source.len() + source.len() / 4),
            source,
            line_comments,
        }
    }

    /// The comment on the source line holding `offset`: its offset and text.
    fn comment_on_line_of(&self, offset: usize) -> Option<(usize, &'s str)> {
        self.line_comments
            .get(&line_start(self.source, offset))
            .copied()
    }

    /// True when two offsets are on the same source line.
    fn same_line(&self, a: usize, b: usize) -> bool {
        line_start(self.source, a) == line_start(self.source, b)
    }

    /// `.END`, with the comment of its source line.
    fn end_line(&mut self, end: Option<Span>) {
        self.out.push_str(".END");
        if let Some((_, comment)) = end.and_then(|end| self.comment_on_line_of(end.start)) {
            self.out.push(' ');
            self.out.push_str(comment);
        }
        self.out.push('\n');
    }

    fn program(&mut self, program: &Program) {
        let params: Vec<String> = program
            .params
            .iter()
            .map(|param| {
                let brackets = if param.array { "[]" } else { "" };
                format!("{}{brackets}", param.name.key)
            })
            .collect();
        let header = format!(".PROGRAM {}({})", program.name.key, params.join(", "));
        self.line(0, None, &header, program.comment.as_ref());
        self.stmts(&program.body, 1);
        self.end_line(program.end);
    }
}

/// The offset of the start of the line holding `offset`.
fn line_start(source: &str, offset: usize) -> usize {
    source
        .get(..offset)
        .and_then(|before| before.rfind('\n'))
        .map_or(0, |newline| newline + 1)
}
