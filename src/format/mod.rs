//! `rpl fmt`: the canonical layout of RPL modules.
//!
//! Keywords upper case, user names lower case (as the V+ editor writes them), 4-space block
//! indentation, one space after commas and around binary operators (none around `:`), every
//! comment and blank line kept, data sections in column layout, numbers in their shortest
//! round-trip form. The trailing comments of consecutive lines start in one column, one space
//! after the longest code among them (as gofmt aligns them); a line without a trailing comment,
//! a blank line, a comment line or a directive line (`.PROGRAM`, `.END`, a section header)
//! ends such a run, and a directive's comment stays one space after it. The printer works from the AST, so formatting is meaning-preserving by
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
    align_trailing_comments(&printer.out, &printer.trailing)
}

/// The printed text with the trailing comment of each line in `trailing` (the offset of the
/// line's start and the byte length of its code) moved to the column of its run of consecutive
/// lines with trailing comments: one space after the widest code of the run.
fn align_trailing_comments(text: &str, trailing: &[(usize, usize)]) -> String {
    let mut out = String::with_capacity(text.len() + text.len() / 8);
    let mut marks = trailing.iter().copied().peekable();
    // The lines of the text with their start offsets, and the code length of the marked ones.
    let mut lines: Vec<(&str, Option<usize>)> = Vec::new();
    let mut start = 0;
    for line in text.split_inclusive('\n') {
        let code = marks.next_if(|&(at, _)| at == start).map(|(_, code)| code);
        lines.push((line, code));
        start += line.len();
    }
    let width = |line: &str, code: usize| line[..code].chars().count();
    let mut index = 0;
    while index < lines.len() {
        let (line, code) = lines[index];
        if code.is_none() {
            out.push_str(line);
            index += 1;
            continue;
        }
        let run_end = lines[index..]
            .iter()
            .position(|(_, code)| code.is_none())
            .map_or(lines.len(), |n| index + n);
        let column = lines[index..run_end]
            .iter()
            .map(|(line, code)| width(line, code.unwrap_or(0)))
            .max()
            .unwrap_or(0)
            + 1;
        for (line, code) in &lines[index..run_end] {
            let code = code.unwrap_or(0);
            let padding = column - width(line, code);
            out.push_str(&line[..code]);
            out.push_str(&" ".repeat(padding));
            out.push_str(line[code..].trim_start_matches(' '));
        }
        index = run_end;
    }
    out
}

/// The output being built.
#[derive(Debug)]
struct Printer<'s> {
    out: String,
    source: &'s str,
    /// Every comment of the source (its offset and text) by the offset of its line's start.
    line_comments: HashMap<usize, (usize, &'s str)>,
    /// The printed lines with code and a trailing comment: the offset of the line in `out`
    /// and the byte length of its code, for [`align_trailing_comments`].
    trailing: Vec<(usize, usize)>,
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
            trailing: Vec::new(),
        }
    }

    /// Prints one line: `code`, then the comment after one space (aligned with its
    /// neighbours' at the end).
    fn code_line(&mut self, code: &str, comment: Option<&str>) {
        self.print_line(code, comment, true);
    }

    /// A directive line (`.PROGRAM`, `.END`, a section header): its comment stays one space
    /// after it, and it ends a run of aligned comments.
    fn directive_line(&mut self, code: &str, comment: Option<&str>) {
        self.print_line(code, comment, false);
    }

    fn print_line(&mut self, code: &str, comment: Option<&str>, align: bool) {
        let code = code.trim_end();
        match comment {
            Some(comment) if !code.is_empty() => {
                if align {
                    self.trailing.push((self.out.len(), code.len()));
                }
                self.out.push_str(code);
                self.out.push(' ');
                self.out.push_str(comment);
            }
            Some(comment) => self.out.push_str(comment),
            None => self.out.push_str(code),
        }
        self.out.push('\n');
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
        let comment = end
            .and_then(|end| self.comment_on_line_of(end.start))
            .map(|(_, comment)| comment);
        self.directive_line(".END", comment);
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
        let comment = program.comment.as_ref().map(|c| c.text.as_str());
        self.directive_line(&header, comment);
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
