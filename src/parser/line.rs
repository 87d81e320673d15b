//! Chumsky parsers for the operands of one line, built once per parse and reused per line.

use chumsky::input::{Input, MappedInput};
use chumsky::prelude::*;

use chumsky::extra::ParserExtra;

use super::expr::{Ext, FastExtra, RichExtra, expr, format_item, kw, name, soft};
use crate::ast::{DeclType, Declarator, Expr, Modifier, Name, Span};
use crate::lexer::{Kw, Token};

/// The token input of the line parsers: a slice of (token, span) pairs.
pub(crate) type In<'t, 'src> = MappedInput<'t, Token<'src>, Span, &'t [(Token<'src>, Span)]>;

/// A boxed line parser.
pub(crate) type LineParser<'t, 'src, O, E> = Boxed<'t, 't, In<'t, 'src>, O, E>;

/// The generic operand shape shared by most statements: a comma list of possibly omitted
/// expressions, trailing modifier words, and an optional `UNTIL cond`.
#[derive(Debug, Clone)]
pub(crate) struct Operands {
    pub args: Vec<Option<Expr>>,
    pub modifiers: Vec<(Modifier, Span)>,
    pub until: Option<(Span, Expr)>,
}

/// `CALL` operands: the program and the argument list when parentheses are written.
pub(crate) type CallOperands = (Name, Option<Vec<Option<Expr>>>);

/// `IF` operands: the condition, whether the word was GOTO, and the label token.
pub(crate) type IfOperands = (Expr, bool, Option<(Span, String)>);

/// `FOR` operands.
pub(crate) type ForOperands = (Expr, Expr, Expr, Option<Expr>);

/// The parsers, built twice: for the fast pass and for the diagnostic pass.
pub(crate) struct LineParsers<'t, 'src> {
    pub fast: ParserSet<'t, 'src, FastExtra>,
    pub rich: ParserSet<'t, 'src, RichExtra<'t, 'src>>,
}

impl<'t, 'src: 't> LineParsers<'t, 'src> {
    /// Builds every parser (microseconds; done once per module).
    pub fn new() -> Self {
        LineParsers {
            fast: ParserSet::<FastExtra>::new(),
            rich: ParserSet::<RichExtra<'t, 'src>>::new(),
        }
    }
}

/// The parsers, one per operand shape.
pub(crate) struct ParserSet<'t, 'src: 't, E: ParserExtra<'t, In<'t, 'src>>> {
    /// A lone expression (`UNTIL c`, `parse_expression`).
    pub expr: LineParser<'t, 'src, Expr, E>,
    /// [`Operands`].
    pub operands: LineParser<'t, 'src, Operands, E>,
    /// `IF c THEN [label]` or `IF c GOTO label`: the condition, whether the word was GOTO,
    /// and the label token.
    pub if_then: LineParser<'t, 'src, IfOperands, E>,
    /// `WHILE c DO`.
    pub while_do: LineParser<'t, 'src, Expr, E>,
    /// `FOR v = a TO b [STEP s]`.
    pub for_to: LineParser<'t, 'src, ForOperands, E>,
    /// `CASE e OF`.
    pub case_of: LineParser<'t, 'src, Expr, E>,
    /// `VALUE v1, v2:`.
    pub value: LineParser<'t, 'src, Vec<Expr>, E>,
    /// `CALL name(args)`.
    pub call: LineParser<'t, 'src, CallOperands, E>,
    /// `[REAL|LOC|DOUBLE] name[dims], ...`.
    pub declare: LineParser<'t, 'src, (Option<DeclType>, Vec<Declarator>), E>,
    /// `target = value` (assignment, `SET`, `POINT`, `DECOMPOSE`).
    pub assign: LineParser<'t, 'src, (Expr, Expr), E>,
}

impl<'t, 'src: 't> ParserSet<'t, 'src, FastExtra> {
    fn new() -> Self {
        build_set!(FastExtra)
    }
}

impl<'t, 'src: 't> ParserSet<'t, 'src, RichExtra<'t, 'src>> {
    fn new() -> Self {
        build_set!(RichExtra<'t, 'src>)
    }
}

/// Builds a [`ParserSet`] for a concrete parser extra. (A macro rather than a generic
/// function: the compiler does not see through the `Ext` bounds for the concrete input type.)
macro_rules! build_set {
    ($extra:ty) => {{
        let expr = expr::<In<'t, 'src>, $extra>();
        let comma = just(Token::Comma);
        let optional_list = expr
            .clone()
            .or_not()
            .separated_by(comma)
            .collect::<Vec<Option<Expr>>>()
            // An empty operand list reads as one omitted operand: normalise to none.
            .map(|list| {
                if list.len() == 1 && list[0].is_none() {
                    Vec::new()
                } else {
                    list
                }
            });
        let modifier = choice((
            soft("ALWAYS").map(|span| (Modifier::Always, span)),
            soft("MMPS").map(|span| (Modifier::Mmps, span)),
            soft("IPS").map(|span| (Modifier::Ips, span)),
            soft("MONITOR").map(|span| (Modifier::Monitor, span)),
        ));
        // Statement operands may be format specifiers (TYPE items); `simple` refuses them in
        // every other statement.
        let item_list = choice((format_item(), expr.clone()))
            .or_not()
            .separated_by(comma)
            .collect::<Vec<Option<Expr>>>()
            .map(|list| {
                if list.len() == 1 && list[0].is_none() {
                    Vec::new()
                } else {
                    list
                }
            });
        let until = kw(Kw::Until).map_with(|_, e| e.span()).then(expr.clone());
        let operands = item_list
            .then(modifier.repeated().collect::<Vec<_>>())
            .then(until.or_not())
            .then_ignore(end())
            .map(|((args, modifiers), until)| Operands {
                args,
                modifiers,
                until,
            });

        let label_token = <$extra as Ext<'t, 'src, In<'t, 'src>>>::label(
            select! { Token::Number(text) = e => (e.span(), text.to_string()) },
            "step label",
        );
        let if_then = expr
            .clone()
            .then(choice((kw(Kw::Then).to(false), kw(Kw::Goto).to(true))))
            .then(label_token.or_not())
            .then_ignore(end())
            .map(|((condition, goto), label)| (condition, goto, label));
        let while_do = expr.clone().then_ignore(kw(Kw::Do)).then_ignore(end());
        let for_to = expr
            .clone()
            .then_ignore(just(Token::Assign))
            .then(expr.clone())
            .then_ignore(kw(Kw::To))
            .then(expr.clone())
            .then(kw(Kw::Step).ignore_then(expr.clone()).or_not())
            .then_ignore(end())
            .map(|(((variable, from), to), step)| (variable, from, to, step));
        let case_of = expr.clone().then_ignore(kw(Kw::Of)).then_ignore(end());
        let value = expr
            .clone()
            .separated_by(comma)
            .at_least(1)
            .collect::<Vec<Expr>>()
            .then_ignore(just(Token::Colon))
            .then_ignore(end());
        let call = name()
            .then(
                optional_list
                    .clone()
                    .delimited_by(just(Token::LParen), just(Token::RParen))
                    .or_not(),
            )
            .then_ignore(end());

        let declarator = name()
            .then(
                expr.clone()
                    .or_not()
                    .separated_by(comma)
                    .collect::<Vec<Option<Expr>>>()
                    .delimited_by(just(Token::LBracket), just(Token::RBracket))
                    .or_not(),
            )
            .map_with(|(name, dims), e| Declarator {
                name,
                dims,
                span: e.span(),
            });
        let declarators = declarator
            .separated_by(comma)
            .at_least(1)
            .collect::<Vec<Declarator>>();
        let type_word = choice((
            soft("REAL").to(DeclType::Real),
            soft("LOC").to(DeclType::Loc),
            soft("DOUBLE").to(DeclType::Double),
        ));
        let declare = choice((
            type_word
                .then(declarators.clone())
                .map(|(ty, names)| (Some(ty), names)),
            declarators.map(|names| (None, names)),
        ))
        .then_ignore(end());

        let assign = expr
            .clone()
            .then_ignore(<$extra as Ext<'t, 'src, In<'t, 'src>>>::label(
                just(Token::Assign),
                "`=`",
            ))
            .then(expr.clone())
            .then_ignore(end());

        ParserSet {
            expr: expr.then_ignore(end()).boxed(),
            operands: operands.boxed(),
            if_then: if_then.boxed(),
            while_do: while_do.boxed(),
            for_to: for_to.boxed(),
            case_of: case_of.boxed(),
            value: value.boxed(),
            call: call.boxed(),
            declare: declare.boxed(),
            assign: assign.boxed(),
        }
    }};
}
use build_set;

/// Runs a line parser over `tokens`: first the fast pass; when it fails, the diagnostic pass
/// for the errors. Returns the output (if any) and the chumsky errors, and moves node
/// diagnostics (unknown functions) into `notes`.
pub(crate) fn run<'t, 'src: 't, O>(
    fast: &LineParser<'t, 'src, O, FastExtra>,
    rich: &LineParser<'t, 'src, O, RichExtra<'t, 'src>>,
    tokens: &'t [(Token<'src>, Span)],
    end_of_line: Span,
    notes: &mut Vec<super::SyntaxError>,
) -> (Option<O>, Vec<Rich<'t, Token<'src>, Span>>) {
    let mut state = chumsky::extra::SimpleState(Vec::new());
    let (output, errors) = fast
        .parse_with_state(tokens.split_token_span(end_of_line), &mut state)
        .into_output_errors();
    if errors.is_empty() && output.is_some() {
        keep_notes(state.0, notes);
        return (output, Vec::new());
    }
    let mut state = chumsky::extra::SimpleState(Vec::new());
    let result = rich.parse_with_state(tokens.split_token_span(end_of_line), &mut state);
    keep_notes(state.0, notes);
    result.into_output_errors()
}

/// Moves the notes of one line into `notes`. A note can be recorded twice when the parser
/// backtracks over the same call; duplicates are dropped (within the line only, so this stays
/// linear in the module size).
fn keep_notes(found: Vec<super::SyntaxError>, notes: &mut Vec<super::SyntaxError>) {
    let start = notes.len();
    for note in found {
        if !notes[start..].contains(&note) {
            notes.push(note);
        }
    }
}

/// Runs the line parser `$field` of `$parsers` (see [`run`]).
macro_rules! run_line {
    ($parsers:expr, $field:ident, $tokens:expr, $end:expr, $notes:expr) => {
        $crate::parser::line::run(
            &$parsers.fast.$field,
            &$parsers.rich.$field,
            $tokens,
            $end,
            $notes,
        )
    };
}
pub(crate) use run_line;
