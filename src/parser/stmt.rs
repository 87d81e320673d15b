//! One line to one statement (or one block line such as `IF c THEN`, `END`).
//!
//! The first token after the step label selects the statement; its operands are parsed by one
//! of the chumsky parsers in [`super::line`], and the typed node is built here, checking the
//! operand count and form.

use chumsky::error::Rich;

use super::error::{Code, SyntaxError};
use super::line::{LineParsers, run_line};
use super::recovery::{
    MAX_EXPRESSION_DEPTH, MAX_LINE_OPERATORS, expression_depth, nearest_statement_keyword,
};
use super::rich::convert_rich;
use crate::ast::*;
use crate::lexer::{Kw, Token, Word};

/// V+ statements a pasted program may contain that RPL recognises but does not execute.
pub const UNSUPPORTED_STATEMENTS: &[&str] = &[
    "MOVET",
    "MOVEST",
    "ALIGN",
    "NEST",
    "SINGLE",
    "MULTIPLE",
    "SETDEVICE",
    "FSET",
    "ACCURACY",
    "TWAIT",
    "RUNSIG",
    "SOLVE.FLAGS",
    "KEYMODE",
    "PROCEED",
    "RETRY",
    "DURATION",
];

/// The statements of [`UNSUPPORTED_STATEMENTS`] that change nothing in the simulation: running
/// one does nothing (the loader has warned). Every other unsupported statement stops the run
/// with `rpl::runtime::unsupported`, because the program depends on its effect.
pub const IGNORED_STATEMENTS: &[&str] = &["SINGLE", "MULTIPLE", "ACCURACY", "KEYMODE", "RUNSIG"];

/// What a line holds, before blocks are assembled.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum LineKind {
    /// A complete statement.
    Simple(StmtKind),
    /// `IF c THEN` (a block; `IF c THEN label` is simple).
    If(Expr),
    /// `WHILE c DO`.
    While(Expr),
    /// `DO`.
    Do,
    /// `FOR v = a TO b [STEP s]`.
    For {
        variable: Target,
        from: Expr,
        to: Expr,
        step: Option<Expr>,
    },
    /// `CASE e OF`.
    Case(Expr),
    /// `ELSE`.
    Else,
    /// `VALUE v, ...:`.
    Value(Vec<Expr>),
    /// `ANY`.
    Any,
    /// `END`.
    End,
    /// `UNTIL c` closing a `DO`.
    Until(Expr),
}

/// One parsed line.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ParsedLine {
    pub label: Option<StepLabel>,
    pub kind: LineKind,
    /// Label to last token.
    pub span: Span,
    /// Span of the keyword (or first token) that selected the statement.
    pub head: Span,
    pub comment: Option<Comment>,
}

impl ParsedLine {
    pub fn clause(&self) -> ClauseLine {
        ClauseLine {
            label: self.label,
            span: self.span,
            comment: self.comment.clone(),
        }
    }
}

/// Parses the tokens of one program line (comment already removed).
pub(crate) fn parse_line<'t, 'src: 't>(
    parsers: &LineParsers<'t, 'src>,
    tokens: &'t [(Token<'src>, Span)],
    span: Span,
    comment: Option<Comment>,
    source: &'src str,
    errors: &mut Vec<SyntaxError>,
) -> ParsedLine {
    let mut rest = tokens;
    let mut label = None;
    if let Some((Token::Number(text), label_span)) = rest.first() {
        match text.parse::<u32>() {
            Ok(value) if value <= 65535 => {
                label = Some(StepLabel {
                    value,
                    span: *label_span,
                })
            }
            _ => errors.push(
                SyntaxError::new(
                    Code::InvalidLabel,
                    format!("invalid step label `{text}`"),
                    *label_span,
                    "not an integer from 0 to 65535",
                )
                .with_help("step labels are integers from 0 to 65535 at the start of a line"),
            ),
        }
        rest = &rest[1..];
    }
    let mut line = ParsedLine {
        label,
        kind: LineKind::Simple(StmtKind::Empty),
        span,
        head: rest.first().map(|(_, span)| *span).unwrap_or(span),
        comment,
    };
    let Some(&(first, head)) = rest.first() else {
        return line;
    };
    let (depth, operators) = expression_depth(rest);
    if depth > MAX_EXPRESSION_DEPTH || operators > MAX_LINE_OPERATORS {
        let label = if depth > MAX_EXPRESSION_DEPTH {
            format!("more than {MAX_EXPRESSION_DEPTH} levels of brackets and prefix operators")
        } else {
            format!("more than {MAX_LINE_OPERATORS} operators and brackets on one line")
        };
        errors.push(
            SyntaxError::new(
                Code::NestingTooDeep,
                "expression nested too deeply",
                Span::new(head.start, span.end),
                label,
            )
            .with_help("split the expression with intermediate variables"),
        );
        line.kind = LineKind::Simple(StmtKind::Error { body: Vec::new() });
        return line;
    }
    let mut builder = Builder {
        parsers,
        errors,
        end_of_line: Span::at(span.end),
        head,
        accel_profile: None,
        source,
    };
    line.kind = match first {
        // `grasp = 3`, `move[2] = 1`: a keyword as the assigned name.
        Token::Word(Word::Kw(keyword)) if assigns_to_first_word(rest) => {
            builder
                .errors
                .push(super::rich::keyword_as_name(keyword, head));
            LineKind::Simple(StmtKind::Error { body: Vec::new() })
        }
        Token::Word(Word::Kw(keyword)) => builder.keyword(keyword, &rest[1..]),
        Token::Word(Word::Name(word)) => builder.named(word, rest, source, span),
        Token::StringName(_) | Token::PointName(_) => builder.assignment(rest, false),
        other => {
            builder.errors.push(
                SyntaxError::new(
                    Code::ExpectedStatement,
                    format!("expected a statement, found {other}"),
                    head,
                    "a statement cannot start here",
                )
                .with_help("each line holds one statement, starting with its keyword or an assigned variable"),
            );
            LineKind::Simple(StmtKind::Error { body: Vec::new() })
        }
    };
    line
}

/// Whether a line's first word is followed by `=`, or by a bracketed index and then `=`: an
/// assignment to it, whatever the word is (no statement keyword is followed by either).
fn assigns_to_first_word(tokens: &[(Token<'_>, Span)]) -> bool {
    match tokens.get(1).map(|(token, _)| token) {
        Some(Token::Assign) => true,
        Some(Token::LBracket) => {
            let mut depth = 0usize;
            for (index, (token, _)) in tokens.iter().enumerate().skip(1) {
                match token {
                    Token::LBracket => depth += 1,
                    Token::RBracket => {
                        depth = depth.saturating_sub(1);
                        if depth == 0 {
                            return matches!(tokens.get(index + 1), Some((Token::Assign, _)));
                        }
                    }
                    _ => {}
                }
            }
            false
        }
        _ => false,
    }
}

pub(super) struct Builder<'a, 't, 'src> {
    pub(super) parsers: &'a LineParsers<'t, 'src>,
    pub(super) errors: &'a mut Vec<SyntaxError>,
    pub(super) end_of_line: Span,
    pub(super) head: Span,
    /// `ACCEL (profile)`: the profile operand, read before the other operands.
    pub(super) accel_profile: Option<Expr>,
    /// The module's text (for operands read as written, such as WRITE's `/N`).
    pub(super) source: &'src str,
}

fn error_kind() -> LineKind {
    LineKind::Simple(StmtKind::Error { body: Vec::new() })
}

pub(super) fn error_expr(span: Span) -> Expr {
    Expr::new(ExprKind::Error, span)
}

impl<'t, 'src: 't> Builder<'_, 't, 'src> {
    pub(super) fn report_rich(&mut self, errors: Vec<Rich<'t, Token<'src>, Span>>) {
        // One diagnostic per line is enough: later ones are usually consequences.
        if let Some(error) = errors.into_iter().next() {
            self.errors.push(convert_rich(&error));
        }
    }

    fn keyword(&mut self, keyword: Kw, rest: &'t [(Token<'src>, Span)]) -> LineKind {
        use StmtKind as S;
        match keyword {
            Kw::If => return self.if_line(rest),
            Kw::While => {
                let (output, errors) =
                    run_line!(self.parsers, while_do, rest, self.end_of_line, self.errors);
                self.report_rich(errors);
                return LineKind::While(output.unwrap_or_else(|| error_expr(self.head)));
            }
            Kw::Do => {
                self.no_operands(keyword, rest);
                return LineKind::Do;
            }
            Kw::Until => {
                let (output, errors) =
                    run_line!(self.parsers, expr, rest, self.end_of_line, self.errors);
                self.report_rich(errors);
                return LineKind::Until(output.unwrap_or_else(|| error_expr(self.head)));
            }
            Kw::For => return self.for_line(rest),
            Kw::Case => {
                let (output, errors) =
                    run_line!(self.parsers, case_of, rest, self.end_of_line, self.errors);
                self.report_rich(errors);
                return LineKind::Case(output.unwrap_or_else(|| error_expr(self.head)));
            }
            Kw::Value => {
                let (output, errors) =
                    run_line!(self.parsers, value, rest, self.end_of_line, self.errors);
                self.report_rich(errors);
                return LineKind::Value(output.unwrap_or_default());
            }
            Kw::Else => {
                self.no_operands(keyword, rest);
                return LineKind::Else;
            }
            Kw::Any => {
                self.no_operands(keyword, rest);
                return LineKind::Any;
            }
            Kw::End => {
                self.no_operands(keyword, rest);
                return LineKind::End;
            }
            Kw::Call => return LineKind::Simple(self.call(rest)),
            Kw::Auto | Kw::Local | Kw::Global => {
                let class = match keyword {
                    Kw::Auto => DeclClass::Auto,
                    Kw::Local => DeclClass::Local,
                    _ => DeclClass::Global,
                };
                let (output, errors) =
                    run_line!(self.parsers, declare, rest, self.end_of_line, self.errors);
                self.report_rich(errors);
                return LineKind::Simple(match output {
                    Some((ty, names)) => S::Declare { class, ty, names },
                    None => S::Error { body: Vec::new() },
                });
            }
            Kw::Set => return self.assignment(rest, true),
            Kw::Point | Kw::Decompose => {
                let (output, errors) =
                    run_line!(self.parsers, assign, rest, self.end_of_line, self.errors);
                self.report_rich(errors);
                let Some((target, value)) = output else {
                    return error_kind();
                };
                let target = self.target(target, keyword == Kw::Decompose);
                return LineKind::Simple(if keyword == Kw::Point {
                    S::Point { target, value }
                } else {
                    S::Decompose { target, value }
                });
            }
            _ => {}
        }
        if keyword == Kw::Null
            && let Some(kind) = self.mode_statement("NULL", rest)
        {
            // V+'s NULL instruction (wait for servo nulling), not the NULL transformation.
            return kind;
        }
        if !keyword.starts_statement() {
            self.errors.push(
                SyntaxError::new(
                    Code::ExpectedStatement,
                    format!("expected a statement, found `{keyword}`"),
                    self.head,
                    "a statement cannot start with this word",
                )
                .with_help("each line holds one statement, starting with its keyword"),
            );
            return error_kind();
        }
        let rest = if keyword == Kw::Accel {
            self.accel_profile_operand(rest)
        } else {
            rest
        };
        // Every other statement has the generic operand shape.
        let (output, errors) =
            run_line!(self.parsers, operands, rest, self.end_of_line, self.errors);
        self.report_rich(errors);
        let Some(operands) = output else {
            return error_kind();
        };
        LineKind::Simple(self.simple(keyword, operands))
    }

    /// A V+ statement RPL recognises but does not execute: kept as written, with a warning.
    fn unsupported(&mut self, word: &str, text: String) -> LineKind {
        let upper = word.to_ascii_uppercase();
        let ignored = IGNORED_STATEMENTS.contains(&upper.as_str());
        let (label, help) = if ignored {
            (
                "recognised, no effect in the simulation",
                "the line is kept and does nothing when it runs",
            )
        } else {
            (
                "recognised, not executed",
                "the program loads; executing this line stops the run with rpl::runtime::unsupported",
            )
        };
        self.errors.push(
            SyntaxError::new(
                Code::UnsupportedStatement,
                format!("V+ statement `{upper}` is not executed by RPL"),
                self.head,
                label,
            )
            .warning()
            .with_help(help),
        );
        LineKind::Simple(StmtKind::Unsupported {
            keyword: Name::new(word, self.head),
            text,
        })
    }

    /// V+'s `ACCEL (profile) accel, decel`: a parenthesis right after ACCEL whose closing `)`
    /// ends the line or is followed by an operand (not by `,` or an operator) holds the
    /// profile. It is parsed into `accel_profile`; the tokens after it are returned.
    fn accel_profile_operand(
        &mut self,
        rest: &'t [(Token<'src>, Span)],
    ) -> &'t [(Token<'src>, Span)] {
        if rest.first().map(|(token, _)| *token) != Some(Token::LParen) {
            return rest;
        }
        let mut depth = 0usize;
        let mut close = None;
        for (index, (token, _)) in rest.iter().enumerate() {
            match token {
                Token::LParen => depth += 1,
                Token::RParen => {
                    depth -= 1;
                    if depth == 0 {
                        close = Some(index);
                        break;
                    }
                }
                _ => {}
            }
        }
        let Some(close) = close else {
            return rest;
        };
        let starts_operand = match rest.get(close + 1).map(|(token, _)| *token) {
            None => true,
            Some(token) => matches!(
                token,
                Token::Number(_)
                    | Token::Radix(_)
                    | Token::Str(_)
                    | Token::StringName(_)
                    | Token::PointName(_)
                    | Token::LParen
                    | Token::Word(Word::Name(_))
                    | Token::Word(Word::Kw(
                        Kw::True | Kw::False | Kw::On | Kw::Off | Kw::Pi | Kw::Speed | Kw::Accel
                    ))
            ),
        };
        if !starts_operand {
            return rest;
        }
        let inner = &rest[1..close];
        let (output, errors) = run_line!(
            self.parsers,
            expr,
            inner,
            Span::at(rest[close].1.start),
            self.errors
        );
        self.report_rich(errors);
        self.accel_profile = Some(output.unwrap_or_else(|| error_expr(rest[0].1)));
        &rest[close + 1..]
    }

    fn no_operands(&mut self, keyword: Kw, rest: &[(Token<'src>, Span)]) {
        if let (Some((first, first_span)), Some((_, last_span))) = (rest.first(), rest.last()) {
            self.errors.push(
                SyntaxError::new(
                    Code::TrailingTokens,
                    format!("unexpected {first} after `{keyword}`"),
                    first_span.to(*last_span),
                    format!("`{keyword}` stands alone on its line"),
                )
                .with_help("one statement per line: move this to the next line"),
            );
        }
    }

    fn if_line(&mut self, rest: &'t [(Token<'src>, Span)]) -> LineKind {
        let (output, errors) =
            run_line!(self.parsers, if_then, rest, self.end_of_line, self.errors);
        if output.is_none()
            && !rest
                .iter()
                .any(|(token, _)| matches!(token, Token::Word(Word::Kw(Kw::Then | Kw::Goto))))
        {
            // The commonest mistake: a missing THEN. Say so directly.
            let at = rest
                .last()
                .map(|(_, span)| Span::at(span.end))
                .unwrap_or(self.end_of_line);
            self.errors.push(
                SyntaxError::new(
                    Code::ExpectedToken,
                    "expected `THEN` after the IF condition",
                    at,
                    "expected `THEN` here",
                )
                .with_secondary(self.head, "in this IF")
                .with_help("write `IF condition THEN` and close the block with `END`"),
            );
            return LineKind::If(error_expr(self.head));
        }
        self.report_rich(errors);
        match output {
            Some((condition, false, None)) => LineKind::If(condition),
            Some((_, true, None)) => {
                self.errors.push(
                    SyntaxError::new(
                        Code::ExpectedToken,
                        "expected a step label after `GOTO`",
                        self.end_of_line,
                        "expected a label here",
                    )
                    .with_secondary(self.head, "in this IF")
                    .with_help("write `IF condition GOTO label`, the label an integer written at the start of a line"),
                );
                error_kind()
            }
            Some((condition, goto, Some((span, text)))) => match text.parse::<u32>() {
                Ok(value) if value <= 65535 => LineKind::Simple(StmtKind::IfGoto {
                    condition,
                    target: LabelRef { value, span },
                    goto,
                }),
                _ => {
                    self.errors.push(invalid_label_operand(&text, span));
                    error_kind()
                }
            },
            None => LineKind::If(error_expr(self.head)),
        }
    }

    fn for_line(&mut self, rest: &'t [(Token<'src>, Span)]) -> LineKind {
        let (output, errors) = run_line!(self.parsers, for_to, rest, self.end_of_line, self.errors);
        self.report_rich(errors);
        match output {
            Some((variable, from, to, step)) => LineKind::For {
                variable: self.target(variable, false),
                from,
                to,
                step,
            },
            None => LineKind::For {
                variable: Target {
                    kind: TargetKind::Error,
                    span: self.head,
                },
                from: error_expr(self.head),
                to: error_expr(self.head),
                step: None,
            },
        }
    }

    fn call(&mut self, rest: &'t [(Token<'src>, Span)]) -> StmtKind {
        let (output, errors) = run_line!(self.parsers, call, rest, self.end_of_line, self.errors);
        self.report_rich(errors);
        match output {
            Some((program, args)) => StmtKind::Call {
                program,
                parens: args.is_some(),
                args: args.unwrap_or_default(),
            },
            None => StmtKind::Error { body: Vec::new() },
        }
    }

    /// A line starting with a plain name: an assignment, a V+ statement RPL does not run, or
    /// a misspelled keyword.
    fn named(
        &mut self,
        word: &str,
        tokens: &'t [(Token<'src>, Span)],
        source: &str,
        span: Span,
    ) -> LineKind {
        let second = tokens.get(1).map(|(token, _)| *token);
        let upper = word.to_ascii_uppercase();
        let looks_assigned = matches!(
            second,
            Some(Token::Assign) | Some(Token::LBracket) | Some(Token::Eq)
        );
        if !looks_assigned && super::io_stmt::IO_STATEMENTS.contains(&upper.as_str()) {
            return self.io_statement(&upper, &tokens[1..]);
        }
        if !looks_assigned && let Some(kind) = self.mode_statement(&upper, &tokens[1..]) {
            return kind;
        }
        if !looks_assigned && super::vplus::VPLUS_STATEMENTS.contains(&upper.as_str()) {
            return self.vplus_statement(&upper, &tokens[1..]);
        }
        if !looks_assigned && UNSUPPORTED_STATEMENTS.contains(&upper.as_str()) {
            let text = source
                .get(self.head.end..span.end)
                .unwrap_or("")
                .trim()
                .to_string();
            return self.unsupported(word, text);
        }
        if second == Some(Token::Eq) {
            let at = tokens[1].1;
            self.errors.push(
                SyntaxError::new(
                    Code::ExpectedToken,
                    "expected `=`, found `==`",
                    at,
                    "`==` compares; it does not assign",
                )
                .with_help("assign with `=`: `name = value`"),
            );
            return error_kind();
        }
        if looks_assigned {
            return self.assignment(tokens, false);
        }
        // Not followed by `=` or `[`: most likely a misspelled keyword.
        let mut error = SyntaxError::new(
            Code::UnknownStatement,
            format!("unknown statement `{word}`"),
            self.head,
            "not a statement keyword",
        );
        error = match nearest_statement_keyword(word) {
            Some(keyword) => error.with_help(format!("did you mean `{keyword}`?")),
            None => error.with_help("an assignment needs `=`: `name = value`"),
        };
        self.errors.push(error);
        error_kind()
    }

    fn assignment(&mut self, tokens: &'t [(Token<'src>, Span)], set: bool) -> LineKind {
        let (output, errors) =
            run_line!(self.parsers, assign, tokens, self.end_of_line, self.errors);
        self.report_rich(errors);
        match output {
            Some((target, value)) => LineKind::Simple(StmtKind::Assign {
                target: self.target(target, false),
                value,
                set,
            }),
            None => error_kind(),
        }
    }

    /// Converts a parsed expression into an assignment target.
    pub(super) fn target(&mut self, expr: Expr, whole_array_allowed: bool) -> Target {
        let span = expr.span;
        let kind = match expr.kind {
            ExprKind::Variable(name) => TargetKind::Variable(name),
            ExprKind::Element { array, indices } => TargetKind::Element { array, indices },
            ExprKind::WholeArray(name) if whole_array_allowed => TargetKind::WholeArray(name),
            ExprKind::Error => TargetKind::Error,
            _ => {
                self.errors.push(
                    SyntaxError::new(
                        Code::InvalidTarget,
                        "cannot assign to this",
                        span,
                        "expected a variable or array element",
                    )
                    .with_help("the left of `=` must be a variable, such as `x`, `$s`, `loc`, `#p` or `a[i]`"),
                );
                TargetKind::Error
            }
        };
        Target { kind, span }
    }
}

/// The invalid-label diagnostic for a label operand.
pub(crate) fn invalid_label_operand(text: &str, span: Span) -> SyntaxError {
    SyntaxError::new(
        Code::InvalidLabel,
        format!("invalid step label `{text}`"),
        span,
        "expected an integer from 0 to 65535",
    )
    .with_help("labels are the integers written at the start of a line")
}
