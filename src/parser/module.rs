//! Module level: `.PROGRAM ... .END` and data sections, and the public entry points.

use super::blocks::BlockBuilder;
use super::error::{Code, SyntaxError};
use super::line::{LineParsers, run_line};
use super::rich::convert_rich;
use super::stmt::{LineKind, parse_line};
use crate::ast::*;
use crate::lexer::{self, Kw, Line, Token, Word};

/// The result of parsing a module: the tree (always), and every diagnostic in source order.
#[derive(Debug, Clone, PartialEq)]
pub struct Parse {
    /// The module; parts that did not parse are error nodes.
    pub module: Module,
    /// Errors and warnings, sorted by position.
    pub diagnostics: Vec<SyntaxError>,
}

impl Parse {
    /// True when at least one diagnostic is an error (warnings do not count).
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(SyntaxError::is_error)
    }
}

/// Parses a whole module. Never fails: syntax errors come back as diagnostics, and the module
/// holds error nodes where text was skipped.
pub fn parse_module(source: &str) -> (Module, Vec<SyntaxError>) {
    let parse = parse(source);
    (parse.module, parse.diagnostics)
}

/// [`parse_module`] as a [`Parse`].
pub fn parse(source: &str) -> Parse {
    let mut errors = Vec::new();
    let (tokens, lines) = prepare(source, &mut errors);
    let parsers = LineParsers::new();
    let mut assembler = ModuleAssembler {
        source,
        tokens: &tokens,
        parsers: &parsers,
        errors: &mut errors,
        items: Vec::new(),
        outside_run: false,
    };
    assembler.module(&lines);
    let items = std::mem::take(&mut assembler.items);
    duplicate_programs(&items, &mut errors);
    errors.sort_by_key(|error| (error.span.start, error.span.end));
    Parse {
        module: Module {
            items,
            span: Span::new(0, source.len()),
        },
        diagnostics: errors,
    }
}

/// A module defines each program once: V+'s LOAD refuses a program whose name is already in
/// memory (*Program already exists*, the one in memory stays): the second definition is an
/// error for every command (`rpl run`, `rpl check`, `rpl test`, the monitor's LOAD).
pub(crate) fn duplicate_programs(items: &[Item], errors: &mut Vec<SyntaxError>) {
    let mut first: std::collections::HashMap<&str, Span> = std::collections::HashMap::new();
    for item in items {
        let Item::Program(program) = item else {
            continue;
        };
        match first.get(program.name.key.as_str()) {
            Some(&earlier) => errors.push(
                SyntaxError::new(
                    Code::DuplicateProgram,
                    format!("program `{}` is defined twice", program.name.text),
                    program.name.span,
                    "defined again here",
                )
                .with_secondary(earlier, "first defined here")
                .with_help(
                    "rename or delete one of them: V+'s LOAD refuses a program that already exists (*Program already exists*)",
                ),
            ),
            None => {
                first.insert(&program.name.key, program.name.span);
            }
        }
    }
}

/// Parses one expression (for `rpl eval` and the monitor).
pub fn parse_expression(source: &str) -> (Option<Expr>, Vec<SyntaxError>) {
    let mut errors = Vec::new();
    let (tokens, lines) = prepare(source, &mut errors);
    let parsers = LineParsers::new();
    let content: Vec<&Line> = lines.iter().filter(|line| !line.is_empty()).collect();
    let Some(first) = content.first() else {
        errors.push(SyntaxError::new(
            Code::ExpectedExpression,
            "expected an expression, found nothing",
            Span::at(source.len()),
            "expected an expression",
        ));
        return (None, errors);
    };
    for extra in content.iter().skip(1) {
        errors.push(
            SyntaxError::new(
                Code::TrailingTokens,
                "more than one line",
                extra.span,
                "unexpected line",
            )
            .with_help("an expression is written on one line"),
        );
    }
    let slice = &tokens[first.tokens.clone()];
    let (output, rich) = run_line!(parsers, expr, slice, Span::at(first.span.end), &mut errors);
    if let Some(error) = rich.first() {
        errors.push(convert_rich(error));
    }
    (output, errors)
}

/// Parses one statement line (for the monitor's `DO` and one-line statements). Block
/// statements (`IF c THEN` without a label, `WHILE`, `FOR`, ...) cannot stand alone and are
/// reported.
pub fn parse_statement_line(source: &str) -> (Option<Stmt>, Vec<SyntaxError>) {
    let mut errors = Vec::new();
    let (tokens, lines) = prepare(source, &mut errors);
    let parsers = LineParsers::new();
    let content: Vec<&Line> = lines.iter().filter(|line| !line.is_empty()).collect();
    let Some(first) = content.first() else {
        return (None, errors);
    };
    for extra in content.iter().skip(1) {
        errors.push(
            SyntaxError::new(
                Code::TrailingTokens,
                "more than one line",
                extra.span,
                "unexpected line",
            )
            .with_help("one statement per line"),
        );
    }
    let line = parse_line(
        &parsers,
        &tokens[first.tokens.clone()],
        first.span,
        first.comment.clone(),
        source,
        &mut errors,
    );
    let kind = match line.kind {
        LineKind::Simple(kind) => kind,
        _ => {
            errors.push(
                SyntaxError::new(
                    Code::UnclosedBlock,
                    "a block statement cannot stand alone on one line",
                    line.head,
                    "opens or closes a block",
                )
                .with_help("write blocks in a program; the monitor takes single statements"),
            );
            StmtKind::Error { body: Vec::new() }
        }
    };
    let stmt = Stmt {
        label: line.label,
        kind,
        span: line.span,
        comment: line.comment,
    };
    errors.sort_by_key(|error| (error.span.start, error.span.end));
    (Some(stmt), errors)
}

/// The most characters a string holds (V+: "Strings can contain from 0 to 128 characters"; a
/// longer one is *String variable overflow*). The interpreter enforces it on every string it
/// makes; the parser on literals.
pub const MAX_STRING_LENGTH: usize = 128;

/// Lexes, reports and drops invalid characters, splits into lines and rewrites `=` to `==`
/// in conditions (after reporting it), so the parsers see a clean token stream.
fn prepare<'src>(
    source: &'src str,
    errors: &mut Vec<SyntaxError>,
) -> (Vec<lexer::Spanned<'src>>, Vec<Line>) {
    // Invalid characters are dropped in place (`retain_mut` visits the tokens in order), which
    // spares a second token vector.
    let mut tokens = lexer::lex(source);
    let mut bad_run: Option<Span> = None;
    let flush = |run: &mut Option<Span>, errors: &mut Vec<SyntaxError>| {
        if let Some(span) = run.take() {
            let text = span.text(source);
            errors.push(
                SyntaxError::new(
                    Code::InvalidCharacter,
                    format!(
                        "invalid character{} `{text}`",
                        if text.chars().count() > 1 { "s" } else { "" }
                    ),
                    span,
                    "not part of any token",
                )
                .with_help("names start with a letter; strings are written in double quotes"),
            );
        }
    };
    tokens.retain_mut(|(token, span)| match *token {
        Token::Error => {
            let span = *span;
            bad_run = Some(match bad_run {
                Some(run) if run.end == span.start => run.to(span),
                Some(run) => {
                    let mut pending = Some(run);
                    flush(&mut pending, errors);
                    span
                }
                None => span,
            });
            false
        }
        Token::Number(text) if !super::expr::number_value(text).is_finite() => {
            flush(&mut bad_run, errors);
            errors.push(
                SyntaxError::new(
                    Code::NumberOutOfRange,
                    format!("the number `{text}` is too large for a real"),
                    *span,
                    "beyond about 1.8e308",
                )
                .with_help("a real is a double: its magnitude is at most 1.7976931348623157e308"),
            );
            true
        }
        Token::Str(raw) if super::expr::string_value(raw).chars().count() > MAX_STRING_LENGTH => {
            flush(&mut bad_run, errors);
            errors.push(
                SyntaxError::new(
                    Code::StringTooLong,
                    format!(
                        "a string of {} characters, more than the {MAX_STRING_LENGTH} a string holds",
                        super::expr::string_value(raw).chars().count()),
                    *span,
                    "too long",
                )
                .with_help("V+ strings hold at most 128 characters: split the text over several strings (TYPE takes several items)"),
            );
            true
        }
        Token::UnterminatedStr(text) => {
            flush(&mut bad_run, errors);
            errors.push(
                SyntaxError::new(
                    Code::UnterminatedString,
                    "string without its closing quote",
                    *span,
                    "this string is not closed",
                )
                .with_help("close the string with `\"` on the same line; write `\"\"` for a quote inside it"),
            );
            *token = Token::Str(text);
            true
        }
        _ => {
            flush(&mut bad_run, errors);
            true
        }
    });
    flush(&mut bad_run, errors);
    let lines = lexer::lines(source, &tokens);
    for line in &lines {
        fix_assign_in_condition(&mut tokens[line.tokens.clone()], errors);
    }
    (tokens, lines)
}

/// Reports `=` where a condition is expected (IF ... THEN, WHILE ... DO, UNTIL ..., WAIT ...,
/// and a motion's UNTIL guard) and turns it into `==` so the rest of the line still parses.
fn fix_assign_in_condition(tokens: &mut [lexer::Spanned<'_>], errors: &mut Vec<SyntaxError>) {
    let start = usize::from(matches!(tokens.first(), Some((Token::Number(_), _))));
    let Some((first, _)) = tokens.get(start) else {
        return;
    };
    // `wait = 3`: a keyword as an assigned name (reported by the statement parser), no condition.
    if matches!(tokens.get(start + 1), Some((Token::Assign, _))) {
        return;
    }
    let (mut in_condition, stop) = match first.keyword() {
        Some(Kw::If) => (true, Some(Kw::Then)),
        Some(Kw::While) => (true, Some(Kw::Do)),
        Some(Kw::Until) | Some(Kw::Wait) => (true, None),
        _ => (false, None),
    };
    let mut depth = 0usize;
    for (token, span) in tokens.iter_mut().skip(start + 1) {
        match token {
            Token::LParen | Token::LBracket => depth += 1,
            Token::RParen | Token::RBracket => depth = depth.saturating_sub(1),
            Token::Word(Word::Kw(Kw::Until)) => in_condition = true,
            Token::Word(Word::Kw(keyword)) if Some(*keyword) == stop => in_condition = false,
            Token::Assign if in_condition => {
                errors.push(
                    SyntaxError::new(
                        Code::AssignInCondition,
                        "`=` in a condition",
                        *span,
                        "this assigns; it does not compare",
                    )
                    .with_help("use `==` to compare"),
                );
                *token = Token::Eq;
            }
            _ => {}
        }
        let _ = depth;
    }
}

pub(super) struct ModuleAssembler<'a, 't, 'src> {
    pub(super) source: &'src str,
    tokens: &'t [lexer::Spanned<'src>],
    parsers: &'a LineParsers<'t, 'src>,
    pub(super) errors: &'a mut Vec<SyntaxError>,
    items: Vec<Item>,
    /// Inside a run of lines outside any section (reported once per run).
    outside_run: bool,
}

enum Section {
    Program(Box<Program>, BlockBuilder),
    Data(DataSection, Vec<super::data::PendingEntry>),
}

impl<'t, 'src: 't> ModuleAssembler<'_, 't, 'src> {
    fn module(&mut self, lines: &[Line]) {
        let mut section: Option<Section> = None;
        for line in lines {
            let tokens = &self.tokens[line.tokens.clone()];
            let directive = match tokens.first() {
                Some((Token::Directive(text), span)) => Some((text.to_ascii_uppercase(), *span)),
                _ => None,
            };
            if let Some((word, span)) = &directive {
                match word.as_str() {
                    ".END" => {
                        if let Some(open) = section.take() {
                            self.close(open, Some(line.span), line.span);
                        } else {
                            self.errors.push(
                                SyntaxError::new(
                                    Code::UnmatchedDirectiveEnd,
                                    "`.END` outside a program or data section",
                                    *span,
                                    "nothing to end",
                                )
                                .with_help("`.END` ends a `.PROGRAM` or a data section; blocks end with `END`"),
                            );
                        }
                        continue;
                    }
                    ".PROGRAM" | ".LOCATIONS" | ".REALS" | ".DOUBLES" | ".STRINGS" => {
                        if let Some(open) = section.take() {
                            self.missing_end(&open, *span);
                            self.close(open, None, Span::at(line.start));
                        }
                        self.outside_run = false;
                        section = Some(self.open(word, line, tokens));
                        continue;
                    }
                    _ => {}
                }
            }
            match &mut section {
                Some(Section::Program(_, builder)) => {
                    if let Some((word, span)) = directive {
                        self.errors.push(
                            SyntaxError::new(
                                Code::UnknownDirective,
                                format!("unknown directive `{word}`"),
                                span,
                                "not a module directive",
                            )
                            .with_help("directives are .PROGRAM, .END, .LOCATIONS, .REALS, .DOUBLES and .STRINGS"),
                        );
                        continue;
                    }
                    let parsed = parse_line(
                        self.parsers,
                        tokens,
                        line.span,
                        line.comment.clone(),
                        self.source,
                        self.errors,
                    );
                    builder.push(parsed, self.errors);
                }
                Some(Section::Data(data, pending)) => {
                    self.data_line(data, pending, line, tokens);
                }
                None => self.outside(line, tokens, directive),
            }
        }
        if let Some(open) = section.take() {
            // Point at the end of the last text (a label at the very end of the file, after
            // the final line break, would not be shown).
            let end = Span::at(self.source.trim_end().len());
            self.missing_end(&open, end);
            self.close(open, None, end);
        }
    }

    fn outside(
        &mut self,
        line: &Line,
        tokens: &[lexer::Spanned<'_>],
        directive: Option<(String, Span)>,
    ) {
        if tokens.is_empty() {
            self.outside_run = false;
            match &line.comment {
                Some(comment) => self.items.push(Item::Comment(comment.clone())),
                None => self.items.push(Item::Blank(Span::at(line.start))),
            }
            return;
        }
        if let Some((word, span)) = directive {
            self.errors.push(
                SyntaxError::new(
                    Code::UnknownDirective,
                    format!("unknown directive `{word}`"),
                    span,
                    "not a module directive",
                )
                .with_help(
                    "directives are .PROGRAM, .END, .LOCATIONS, .REALS, .DOUBLES and .STRINGS",
                ),
            );
            return;
        }
        if !self.outside_run {
            self.outside_run = true;
            self.errors.push(
                SyntaxError::new(
                    Code::StatementOutsideProgram,
                    "program text outside `.PROGRAM ... .END`",
                    line.span,
                    "not inside a program",
                )
                .with_help("put statements between `.PROGRAM name()` and `.END`"),
            );
        }
    }

    fn missing_end(&mut self, open: &Section, at: Span) {
        let (header, what) = match open {
            Section::Program(program, _) => (
                program.header_span,
                format!("program `{}`", program.name.text),
            ),
            Section::Data(data, _) => (data.header_span, "data section".to_string()),
        };
        self.errors.push(
            SyntaxError::new(
                Code::MissingProgramEnd,
                format!("{what} has no `.END`"),
                header,
                "opened here",
            )
            .with_secondary(at, "expected `.END` before this")
            .with_help("end every program and data section with a `.END` line"),
        );
    }

    fn open(&mut self, word: &str, line: &Line, tokens: &[lexer::Spanned<'_>]) -> Section {
        let header_span = line.span;
        if word == ".PROGRAM" {
            let (name, params) = self.program_header(tokens, header_span);
            return Section::Program(
                Box::new(Program {
                    name,
                    params,
                    comment: line.comment.clone(),
                    body: Vec::new(),
                    end: None,
                    header_span,
                    span: header_span,
                }),
                BlockBuilder::new(),
            );
        }
        let kind = match word {
            ".LOCATIONS" => DataKind::Locations,
            ".REALS" => DataKind::Reals,
            ".DOUBLES" => DataKind::Doubles,
            _ => DataKind::Strings,
        };
        if tokens.len() > 1 {
            let extra = tokens[1].1.to(tokens[tokens.len() - 1].1);
            self.errors.push(SyntaxError::new(
                Code::TrailingTokens,
                format!("unexpected text after `{word}`"),
                extra,
                "the section header stands alone",
            ));
        }
        let mut comments = Vec::new();
        comments.extend(line.comment.clone());
        Section::Data(
            DataSection {
                kind,
                entries: Vec::new(),
                comments,
                end: None,
                header_span,
                span: header_span,
            },
            Vec::new(),
        )
    }

    fn program_header(
        &mut self,
        tokens: &[lexer::Spanned<'_>],
        header: Span,
    ) -> (Name, Vec<Param>) {
        let invalid = |errors: &mut Vec<SyntaxError>, span: Span, label: &str| {
            errors.push(
                SyntaxError::new(
                    Code::InvalidProgramHeader,
                    "invalid `.PROGRAM` line",
                    span,
                    label.to_string(),
                )
                .with_help("write `.PROGRAM name(param, $text, #point, array[])`"),
            );
        };
        let mut index = 1;
        let name = match tokens.get(index) {
            Some((Token::Word(_), span)) => {
                index += 1;
                Name::new(span.text(self.source), *span)
            }
            Some((other, span)) => {
                invalid(
                    self.errors,
                    *span,
                    &format!("expected the program name, found {other}"),
                );
                return (Name::new("", *span), Vec::new());
            }
            None => {
                invalid(
                    self.errors,
                    Span::at(header.end),
                    "expected the program name",
                );
                return (Name::new("", Span::at(header.end)), Vec::new());
            }
        };
        let mut params = Vec::new();
        match tokens.get(index) {
            None => return (name, params),
            Some((Token::LParen, _)) => index += 1,
            Some((other, span)) => {
                invalid(self.errors, *span, &format!("expected `(`, found {other}"));
                return (name, params);
            }
        }
        if let Some((Token::RParen, _)) = tokens.get(index) {
            index += 1;
        } else {
            loop {
                let param_name = match tokens.get(index) {
                    Some((Token::Word(Word::Name(text)), span))
                    | Some((Token::StringName(text), span))
                    | Some((Token::PointName(text), span)) => Name::new(text, *span),
                    Some((other, span)) => {
                        invalid(
                            self.errors,
                            *span,
                            &format!("expected a parameter name, found {other}"),
                        );
                        return (name, params);
                    }
                    None => {
                        invalid(
                            self.errors,
                            Span::at(header.end),
                            "expected a parameter name or `)`",
                        );
                        return (name, params);
                    }
                };
                index += 1;
                let mut span = param_name.span;
                let mut array = false;
                if let (Some((Token::LBracket, _)), Some((Token::RBracket, close))) =
                    (tokens.get(index), tokens.get(index + 1))
                {
                    array = true;
                    span = span.to(*close);
                    index += 2;
                }
                params.push(Param {
                    name: param_name,
                    array,
                    span,
                });
                match tokens.get(index) {
                    Some((Token::Comma, _)) => index += 1,
                    Some((Token::RParen, _)) => {
                        index += 1;
                        break;
                    }
                    Some((other, span)) => {
                        invalid(
                            self.errors,
                            *span,
                            &format!("expected `,` or `)`, found {other}"),
                        );
                        return (name, params);
                    }
                    None => {
                        invalid(self.errors, Span::at(header.end), "expected `)`");
                        return (name, params);
                    }
                }
            }
        }
        if let Some((other, span)) = tokens.get(index) {
            invalid(
                self.errors,
                *span,
                &format!("unexpected {other} after the parameters"),
            );
        }
        (name, params)
    }

    fn close(&mut self, section: Section, end: Option<Span>, end_at: Span) {
        match section {
            Section::Program(mut program, builder) => {
                let word = if end.is_some() {
                    "`.END`"
                } else {
                    "the end of the program"
                };
                program.body = builder.finish(end_at, word, self.errors);
                program.end = end;
                program.span = program.header_span.to(end_at);
                self.items.push(Item::Program(*program));
            }
            Section::Data(mut data, mut pending) => {
                self.finish_entry(&mut data, &mut pending);
                data.end = end;
                data.span = data.header_span.to(end_at);
                self.items.push(Item::Data(data));
            }
        }
    }
}
