//! What is under the cursor, and every place a symbol occurs in the workspace: the shared base
//! of hover, go to definition, find references and rename.

use lsp_types::Uri;

use super::index::{ModuleIndex, ProgramInfo, Role};
use super::workspace::Analysis;
use crate::ast::Span;
use crate::lexer::{self, Kw, Token, Word};
use crate::parser::Builtin;

/// A symbol: what the features look up.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Symbol {
    /// A program, by lower-case name.
    Program(String),
    /// A step label of one program (by index in its module).
    Label {
        /// The module.
        uri: Uri,
        /// The program's index in [`ModuleIndex::programs`].
        program: usize,
        /// The label number.
        value: u32,
    },
    /// A program's own variable (parameter, AUTO, LOCAL).
    Local {
        /// The module.
        uri: Uri,
        /// The program's index.
        program: usize,
        /// The lower-case name.
        key: String,
    },
    /// A global variable (every program that does not declare it, and the data sections).
    Global(String),
}

/// What the cursor is on.
#[derive(Debug, Clone, PartialEq)]
pub enum Hit {
    /// A symbol, written at `span`.
    Symbol(Symbol, Span),
    /// A keyword (`MOVE`, `THEN`), possibly also a function (`HERE`, `SPEED(`).
    Keyword(Kw, Span),
    /// A built-in function's name.
    Function(Builtin, Span),
    /// Some other word (an unsupported V+ statement or function, a monitor command word).
    Word(String, Span),
}

impl Hit {
    /// Where the thing under the cursor is written.
    pub fn span(&self) -> Span {
        match self {
            Hit::Symbol(_, span) | Hit::Keyword(_, span) | Hit::Function(_, span) => *span,
            Hit::Word(_, span) => *span,
        }
    }
}

fn contains(span: Span, offset: usize) -> bool {
    span.start <= offset && offset <= span.end && !span.is_empty()
}

/// The scope of variable `key` as seen from program `program` of `uri`.
pub fn variable_symbol(
    uri: &Uri,
    index: &ModuleIndex,
    program: Option<usize>,
    key: &str,
) -> Symbol {
    match program {
        Some(position) if index.programs[position].is_local(key) => Symbol::Local {
            uri: uri.clone(),
            program: position,
            key: key.to_string(),
        },
        _ => Symbol::Global(key.to_string()),
    }
}

/// What is at byte `offset` of a module.
pub fn hit_at(uri: &Uri, text: &str, analysis: &Analysis, offset: usize) -> Option<Hit> {
    let index = &analysis.index;
    let program = index
        .programs
        .iter()
        .position(|program| program.span.start <= offset && offset <= program.span.end);
    if let Some(position) = program {
        let info = &index.programs[position];
        if contains(info.name.span, offset) {
            return Some(Hit::Symbol(
                Symbol::Program(info.name.key.clone()),
                info.name.span,
            ));
        }
        if let Some(reference) = info.program_refs.iter().find(|r| contains(r.span, offset)) {
            return Some(Hit::Symbol(
                Symbol::Program(reference.key.clone()),
                reference.span,
            ));
        }
        let label = info
            .labels
            .iter()
            .map(|label| (label.value, label.span))
            .chain(
                info.label_refs
                    .iter()
                    .map(|label| (label.value, label.span)),
            )
            .find(|(_, span)| contains(*span, offset));
        if let Some((value, span)) = label {
            return Some(Hit::Symbol(
                Symbol::Label {
                    uri: uri.clone(),
                    program: position,
                    value,
                },
                span,
            ));
        }
        if let Some(occurrence) = occurrence_at(info, offset) {
            return Some(Hit::Symbol(
                variable_symbol(uri, index, Some(position), &occurrence.0),
                occurrence.1,
            ));
        }
    } else if let Some(entry) = index
        .data
        .iter()
        .find(|entry| contains(entry.name.span, offset))
    {
        return Some(Hit::Symbol(
            Symbol::Global(entry.name.key.clone()),
            entry.name.span,
        ));
    }
    word_at(text, &analysis.lines, offset)
}

fn occurrence_at(info: &ProgramInfo, offset: usize) -> Option<(String, Span)> {
    // Occurrences are sorted by start: the last one starting at or before the offset.
    let after = info
        .occurrences
        .partition_point(|occurrence| occurrence.span.start <= offset);
    info.occurrences[..after]
        .iter()
        .rev()
        .take(4)
        .find(|occurrence| contains(occurrence.span, offset))
        .map(|occurrence| (occurrence.key.clone(), occurrence.span))
}

/// The keyword, function or word at `offset`, from the tokens of its line.
fn word_at(text: &str, lines: &super::text::LineIndex, offset: usize) -> Option<Hit> {
    let line = lines.line_of(offset);
    let start = lines.line_start(line);
    let end = lines.line_start(line + 1).min(text.len());
    let line_text = text.get(start..end)?;
    let tokens = lexer::lex(line_text);
    let position = tokens.iter().position(|(_, span)| {
        let span = Span::new(span.start + start, span.end + start);
        contains(span, offset)
    })?;
    let (token, span) = tokens[position];
    let span = Span::new(span.start + start, span.end + start);
    let called = matches!(tokens.get(position + 1), Some((Token::LParen, _)));
    match token {
        Token::Word(Word::Kw(kw)) => {
            if called
                && let Some(builtin) = Builtin::lookup(kw.as_str())
                && !kw.starts_statement()
            {
                return Some(Hit::Function(builtin, span));
            }
            Some(Hit::Keyword(kw, span))
        }
        Token::Word(Word::Name(name)) | Token::StringName(name) | Token::PointName(name) => {
            match Builtin::lookup(name) {
                Some(builtin) => Some(Hit::Function(builtin, span)),
                None => Some(Hit::Word(name.to_string(), span)),
            }
        }
        _ => None,
    }
}

/// One place a symbol occurs.
#[derive(Debug, Clone, PartialEq)]
pub struct Place {
    /// The module.
    pub uri: Uri,
    /// Where the name is written.
    pub span: Span,
    /// Whether this is (one of) its definitions.
    pub definition: bool,
    /// The statement it is part of, for variables.
    pub stmt: Option<Span>,
    /// The occurrence's role, for variables.
    pub role: Option<Role>,
}

/// Every place `symbol` occurs, module by module in URI order, in source order within one.
pub fn places(symbol: &Symbol, modules: &[(Uri, std::sync::Arc<Analysis>)]) -> Vec<Place> {
    let mut out = Vec::new();
    match symbol {
        Symbol::Program(key) => {
            for (uri, analysis) in modules {
                for program in &analysis.index.programs {
                    if program.name.key == *key {
                        out.push(place(uri, program.name.span, true));
                    }
                    for reference in program.program_refs.iter().filter(|r| r.key == *key) {
                        out.push(place(uri, reference.span, false));
                    }
                }
            }
        }
        Symbol::Label {
            uri,
            program,
            value,
        } => {
            if let Some(info) = module(modules, uri).and_then(|a| a.index.programs.get(*program)) {
                for label in info.labels.iter().filter(|l| l.value == *value) {
                    out.push(place(uri, label.span, true));
                }
                for label in info.label_refs.iter().filter(|l| l.value == *value) {
                    out.push(place(uri, label.span, false));
                }
            }
        }
        Symbol::Local { uri, program, key } => {
            if let Some(info) = module(modules, uri).and_then(|a| a.index.programs.get(*program)) {
                variable_places(uri, info, key, &mut out);
            }
        }
        Symbol::Global(key) => {
            for (uri, analysis) in modules {
                for entry in analysis.index.data_entries(key) {
                    out.push(place(uri, entry.name.span, true));
                }
                for info in &analysis.index.programs {
                    if !info.is_local(key) {
                        variable_places(uri, info, key, &mut out);
                    }
                }
            }
            // Without a data entry or a GLOBAL declaration, the assignments define it.
            if !out.iter().any(|place| place.definition) {
                for place in &mut out {
                    place.definition = place.role == Some(Role::Write);
                }
            }
        }
    }
    out.sort_by(|a, b| (a.uri.as_str(), a.span.start).cmp(&(b.uri.as_str(), b.span.start)));
    out.dedup_by(|a, b| a.uri == b.uri && a.span == b.span);
    out
}

fn module<'a>(modules: &'a [(Uri, std::sync::Arc<Analysis>)], uri: &Uri) -> Option<&'a Analysis> {
    modules
        .iter()
        .find(|(other, _)| other == uri)
        .map(|(_, analysis)| analysis.as_ref())
}

fn place(uri: &Uri, span: Span, definition: bool) -> Place {
    Place {
        uri: uri.clone(),
        span,
        definition,
        stmt: None,
        role: None,
    }
}

fn variable_places(uri: &Uri, info: &ProgramInfo, key: &str, out: &mut Vec<Place>) {
    for occurrence in info.occurrences.iter().filter(|o| o.key == key) {
        let definition = matches!(occurrence.role, Role::Param | Role::Declare(..));
        out.push(Place {
            uri: uri.clone(),
            span: occurrence.span,
            definition,
            stmt: Some(occurrence.stmt),
            role: Some(occurrence.role),
        });
    }
}
