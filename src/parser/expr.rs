//! Expressions: atoms and a pratt parser with the spec's precedence (section 2).
//!
//! Loosest first: `OR XOR`, `AND`, `NOT`, `== <> < > <= >=`, `+ - BOR BXOR`, `* / MOD BAND`,
//! `^`, unary `-`, `:` (compose, tightest). Binary operators are left-associative except `^`.

use chumsky::error::{EmptyErr, LabelError};
use chumsky::extra::ParserExtra;
use chumsky::input::ValueInput;
use chumsky::pratt::{infix, left, prefix, right};
use chumsky::prelude::*;

use super::error::{Code, SyntaxError};
use super::{Builtin, UNSUPPORTED_FUNCTIONS};
use crate::ast::{BinaryOp, Constant, Expr, ExprKind, Name, Span, UnaryOp};
use crate::lexer::{Kw, Token, Word};

/// Parser state: a side list for diagnostics found while building nodes (unknown functions),
/// which are not parse failures.
pub(crate) type State = extra::SimpleState<Vec<SyntaxError>>;

/// Parser extra of the diagnostic pass: rich errors saying what was expected and found.
pub(crate) type RichExtra<'t, 'src> = extra::Full<Rich<'t, Token<'src>, Span>, State, ()>;

/// Parser extra of the fast pass: no error details. A line is parsed with this first and
/// again with [`RichExtra`] only when it fails, because building rich errors for every
/// failed alternative (each operator tried after each operand) dominates the parse time.
pub(crate) type FastExtra = extra::Full<EmptyErr, State, ()>;

/// The parser extras the line parsers are built for: [`FastExtra`] and [`RichExtra`].
pub(crate) trait Ext<'t, 'src: 't, I: TokenInput<'t, 'src>>:
    ParserExtra<
        't,
        I,
        State = State,
        Context = (),
        Error: LabelError<'t, I, &'static str>
                   + LabelError<'t, I, chumsky::DefaultExpected<'t, Token<'src>>>,
    > + Sized
    + 't
{
    /// `parser` labelled for error messages. The fast pass reports no error details, so it
    /// skips the label: a label costs a save and an error-slot swap on every attempt, and the
    /// pratt parser attempts every operator after every operand. Labels never change whether
    /// a parser succeeds, so both passes accept the same lines.
    fn label<O, P: Parser<'t, I, O, Self> + Clone>(
        parser: P,
        label: &'static str,
    ) -> impl Parser<'t, I, O, Self> + Clone;
}

impl<'t, 'src: 't, I: TokenInput<'t, 'src>> Ext<'t, 'src, I> for FastExtra {
    fn label<O, P: Parser<'t, I, O, Self> + Clone>(
        parser: P,
        _label: &'static str,
    ) -> impl Parser<'t, I, O, Self> + Clone {
        parser
    }
}

impl<'t, 'src: 't, I: TokenInput<'t, 'src>> Ext<'t, 'src, I> for RichExtra<'t, 'src> {
    fn label<O, P: Parser<'t, I, O, Self> + Clone>(
        parser: P,
        label: &'static str,
    ) -> impl Parser<'t, I, O, Self> + Clone {
        parser.labelled(label)
    }
}

/// The token input of every line parser.
pub(crate) trait TokenInput<'t, 'src: 't>:
    ValueInput<'t, Token = Token<'src>, Span = Span>
{
}

impl<'t, 'src: 't, I> TokenInput<'t, 'src> for I where
    I: ValueInput<'t, Token = Token<'src>, Span = Span>
{
}

/// A keyword token.
pub(crate) fn kw<'t, 'src: 't, I: TokenInput<'t, 'src>, E: Ext<'t, 'src, I>>(
    keyword: Kw,
) -> impl Parser<'t, I, Token<'src>, E> + Clone {
    just(Token::Word(Word::Kw(keyword)))
}

/// A soft keyword: a name with the given spelling (any case), such as `ALWAYS` or `REAL`.
pub(crate) fn soft<'t, 'src: 't, I: TokenInput<'t, 'src>, E: Ext<'t, 'src, I>>(
    word: &'static str,
) -> impl Parser<'t, I, Span, E> + Clone {
    E::label(
        select! { Token::Word(Word::Name(name)) = e if name.eq_ignore_ascii_case(word) => e.span() },
        word,
    )
}

/// Any name: plain, `$` or `#`.
pub(crate) fn name<'t, 'src: 't, I: TokenInput<'t, 'src>, E: Ext<'t, 'src, I>>()
-> impl Parser<'t, I, Name, E> + Clone {
    E::label(
        select! {
            Token::Word(Word::Name(text)) = e if !is_modifier_word(text) => Name::new(text, e.span()),
            Token::StringName(text) = e => Name::new(text, e.span()),
            Token::PointName(text) = e => Name::new(text, e.span()),
        },
        "name",
    )
}

/// The modifier words of SPEED, FINE, COARSE and friends: reserved as in V+, so that
/// `FINE ALWAYS` is not read as an operand.
pub const MODIFIER_WORDS: &[&str] = &["ALWAYS", "MMPS", "IPS", "MONITOR"];

/// Whether `text` is one of [`MODIFIER_WORDS`] (any case).
pub(crate) fn is_modifier_word(text: &str) -> bool {
    MODIFIER_WORDS
        .iter()
        .any(|word| word.eq_ignore_ascii_case(text))
}

/// The value of a string literal token (quotes removed, `""` turned into `"`).
pub(crate) fn string_value(raw: &str) -> String {
    let inner = raw
        .strip_prefix('"')
        .map(|rest| rest.strip_suffix('"').unwrap_or(rest))
        .unwrap_or(raw);
    inner.replace("\"\"", "\"")
}

/// The value of a number token. The lexer only produces digit strings Rust can read; a value
/// too large for f64 reads as infinity, which the checker may report.
pub(crate) fn number_value(text: &str) -> f64 {
    text.parse().unwrap_or(f64::NAN)
}

fn call(
    function: Name,
    mut args: Vec<Expr>,
    parens: bool,
    span: Span,
    state: &mut Vec<SyntaxError>,
) -> Expr {
    let builtin = Builtin::lookup(&function.text);
    if builtin.is_none() {
        state.push(unknown_function(&function));
    }
    if builtin != Some(Builtin::Encode) {
        let place = || format!("an argument of {}", function.text.to_ascii_uppercase());
        for arg in &mut args {
            super::format_spec::misplace(arg, place, state);
        }
    }
    Expr::new(
        ExprKind::Call {
            function,
            builtin,
            args,
            parens,
        },
        span,
    )
}

fn unknown_function(function: &Name) -> SyntaxError {
    let upper = function.text.to_ascii_uppercase();
    if UNSUPPORTED_FUNCTIONS.contains(&upper.as_str()) {
        SyntaxError::new(
            Code::UnsupportedFunction,
            format!("V+ function `{}` is not supported by RPL", function.text),
            function.span,
            "recognised, not available",
        )
        .warning()
        .with_help(
            "the program loads; evaluating this call stops the run with rpl::runtime::unsupported",
        )
    } else {
        let suggestion =
            super::recovery::nearest(&upper, Builtin::ALL.iter().map(|builtin| builtin.name()));
        let error = SyntaxError::new(
            Code::UnknownFunction,
            format!("unknown function `{}`", function.text),
            function.span,
            "not a built-in function",
        );
        match suggestion {
            Some(name) => error.with_help(format!("did you mean `{name}`?")),
            None => error.with_help(
                "programs are called with `CALL name(args)`; arrays are indexed with `[ ]`",
            ),
        }
    }
}

/// A format specifier (`/F8.2`): `/` and the word right after it. Accepted as a TYPE item
/// and a function argument; [`call`] refuses it in any function but `$ENCODE`.
pub(crate) fn format_item<'t, 'src: 't, I: TokenInput<'t, 'src>, E: Ext<'t, 'src, I>>()
-> impl Parser<'t, I, Expr, E> + Clone {
    let word = select! {
        Token::Word(Word::Name(text)) = e => (text.to_string(), e.span()),
        Token::Word(Word::Kw(keyword)) = e => (keyword.as_str().to_string(), e.span()),
    };
    just(Token::Slash)
        .map_with(|_, e| e.span())
        .then(word.or_not())
        .map_with(
            |(slash, word), e: &mut chumsky::input::MapExtra<'t, '_, I, E>| {
                let span = e.span();
                super::format_spec::format_node(slash, word, span, &mut e.state().0)
            },
        )
}

/// The expression parser.
pub(crate) fn expr<'t, 'src: 't, I: TokenInput<'t, 'src>, E: Ext<'t, 'src, I>>()
-> impl Parser<'t, I, Expr, E> + Clone {
    recursive(|expr| {
        let comma = just(Token::Comma);
        let args = E::label(
            choice((format_item(), expr.clone()))
                .separated_by(comma)
                .collect::<Vec<Expr>>()
                .delimited_by(just(Token::LParen), just(Token::RParen)),
            "arguments",
        );
        let optional_args = expr
            .clone()
            .or_not()
            .separated_by(comma)
            .collect::<Vec<Option<Expr>>>();

        let literal = select! {
            Token::Number(text) => ExprKind::Number(number_value(text)),
            // The lexer's digit limits keep every radix constant within 53 bits.
            Token::Radix(text) => ExprKind::Radix {
                value: crate::lexer::radix_value(text).unwrap_or(0.0),
                text: text.to_ascii_uppercase(),
            },
            Token::Str(raw) => ExprKind::String(string_value(raw)),
            Token::Word(Word::Kw(Kw::True)) => ExprKind::Constant(Constant::True),
            Token::Word(Word::Kw(Kw::False)) => ExprKind::Constant(Constant::False),
            Token::Word(Word::Kw(Kw::On)) => ExprKind::Constant(Constant::On),
            Token::Word(Word::Kw(Kw::Off)) => ExprKind::Constant(Constant::Off),
            Token::Word(Word::Kw(Kw::Pi)) => ExprKind::Constant(Constant::Pi),
        }
        .map_with(|kind, e| Expr::new(kind, e.span()));

        // Keywords that are also functions: `HERE` and `NULL` (bare or with `()`), `SPEED(n)`
        // and `MOD(a, b)` (which need their parentheses).
        let bare_keyword_function = select! {
            Token::Word(Word::Kw(Kw::Here)) = e => Name::new("HERE", e.span()),
            Token::Word(Word::Kw(Kw::Null)) = e => Name::new("NULL", e.span()),
        }
        .then(args.clone().or_not());
        let keyword_function = select! {
            Token::Word(Word::Kw(Kw::Speed)) = e => Name::new("SPEED", e.span()),
            Token::Word(Word::Kw(Kw::Accel)) = e => Name::new("ACCEL", e.span()),
            Token::Word(Word::Kw(Kw::Mod)) = e => Name::new("MOD", e.span()),
        }
        .then(args.clone().map(Some));
        let keyword_call = bare_keyword_function.or(keyword_function).map_with(
            |(function, args), e: &mut chumsky::input::MapExtra<'t, '_, I, E>| {
                let parens = args.is_some();
                call(
                    function,
                    args.unwrap_or_default(),
                    parens,
                    e.span(),
                    &mut e.state().0,
                )
            },
        );

        let shift = soft("SHIFT")
            .ignore_then(
                expr.clone()
                    .then_ignore(kw(Kw::By))
                    .then(optional_args.clone())
                    .delimited_by(just(Token::LParen), just(Token::RParen)),
            )
            .map_with(|(location, offsets), e| {
                Expr::new(
                    ExprKind::Shift {
                        location: Box::new(location),
                        offsets,
                    },
                    e.span(),
                )
            });

        #[derive(Clone)]
        enum Suffix {
            Call(Vec<Expr>),
            Index(Vec<Expr>),
            Whole,
        }
        let suffix = choice((
            args.clone().map(Suffix::Call),
            just(Token::LBracket)
                .then(just(Token::RBracket))
                .to(Suffix::Whole),
            expr.clone()
                .separated_by(comma)
                .at_least(1)
                .at_most(3)
                .collect::<Vec<Expr>>()
                .delimited_by(just(Token::LBracket), just(Token::RBracket))
                .map(Suffix::Index),
        ));
        let named = name().then(suffix.or_not()).map_with(
            |(name, suffix), e: &mut chumsky::input::MapExtra<'t, '_, I, E>| {
                let span = e.span();
                match suffix {
                    Some(Suffix::Call(args)) => call(name, args, true, span, &mut e.state().0),
                    Some(Suffix::Index(indices)) => Expr::new(
                        ExprKind::Element {
                            array: name,
                            indices,
                        },
                        span,
                    ),
                    Some(Suffix::Whole) => Expr::new(ExprKind::WholeArray(name), span),
                    // Only RANDOM, HAND, HELD, FORCE, PRIORITY, PROXIMITY and TRIGGERED may be
                    // written bare; the length test spares the table lookup for most variables.
                    None => match matches!(name.text.len(), 4 | 5 | 6 | 8 | 9)
                        .then(|| Builtin::lookup(&name.text))
                        .flatten()
                    {
                        // Zero-argument built-ins may be written without parentheses.
                        Some(builtin) if builtin.arity() == (0, Some(0)) => Expr::new(
                            ExprKind::Call {
                                function: name,
                                builtin: Some(builtin),
                                args: Vec::new(),
                                parens: false,
                            },
                            span,
                        ),
                        _ => Expr::new(ExprKind::Variable(name), span),
                    },
                }
            },
        );

        let paren = expr
            .clone()
            .delimited_by(just(Token::LParen), just(Token::RParen))
            .map_with(|inner, e| Expr::new(ExprKind::Paren(Box::new(inner)), e.span()))
            .recover_with(via_parser(nested_delimiters(
                Token::LParen,
                Token::RParen,
                [(Token::LBracket, Token::RBracket)],
                |span| Expr::new(ExprKind::Error, span),
            )));

        // Most operands are names: try them early (after SHIFT, which is also a name).
        let atom = E::label(
            choice((shift, named, literal, keyword_call, paren)),
            "expression",
        );

        // One operator parser per precedence level (the pratt parser tries each in turn after
        // every operand, so fewer levels is faster).
        // The pratt parser works on boxed expressions: it passes the left operand by value
        // through every operator it tries, and a box is 8 bytes where an `Expr` is 120.
        // Operands of binary nodes are boxed anyway.
        E::label(atom.map(Box::new).pratt((
            infix(left(1), E::label(select! { Token::Word(Word::Kw(Kw::Or)) => BinaryOp::Or, Token::Word(Word::Kw(Kw::Xor)) => BinaryOp::Xor }.map_with(|op, e| (op, e.span())), "operator"), |l, o, r, _| binary(l, o, r)),
            infix(left(2), E::label(select! { Token::Word(Word::Kw(Kw::And)) => BinaryOp::And }.map_with(|op, e| (op, e.span())), "operator"), |l, o, r, _| binary(l, o, r)),
            prefix(3, unary_op(Token::Word(Word::Kw(Kw::Not)), UnaryOp::Not), |o, x, _| unary(o, x)),
            infix(left(4), E::label(select! { Token::Eq => BinaryOp::Eq, Token::Ne => BinaryOp::Ne, Token::Lt => BinaryOp::Lt, Token::Gt => BinaryOp::Gt, Token::Le => BinaryOp::Le, Token::Ge => BinaryOp::Ge }.map_with(|op, e| (op, e.span())), "operator"), |l, o, r, _| binary(l, o, r)),
            infix(left(5), E::label(select! { Token::Plus => BinaryOp::Add, Token::Minus => BinaryOp::Sub, Token::Word(Word::Kw(Kw::Bor)) => BinaryOp::BitOr, Token::Word(Word::Kw(Kw::Bxor)) => BinaryOp::BitXor }.map_with(|op, e| (op, e.span())), "operator"), |l, o, r, _| binary(l, o, r)),
            infix(left(6), E::label(select! { Token::Star => BinaryOp::Mul, Token::Slash => BinaryOp::Div, Token::Word(Word::Kw(Kw::Mod)) => BinaryOp::Mod, Token::Word(Word::Kw(Kw::Band)) => BinaryOp::BitAnd }.map_with(|op, e| (op, e.span())), "operator"), |l, o, r, _| binary(l, o, r)),
            infix(right(7), E::label(select! { Token::Caret => BinaryOp::Pow }.map_with(|op, e| (op, e.span())), "operator"), |l, o, r, _| binary(l, o, r)),
            prefix(8, unary_op(Token::Minus, UnaryOp::Neg), |o, x, _| unary(o, x)),
            infix(left(9), E::label(select! { Token::Colon => BinaryOp::Compose }.map_with(|op, e| (op, e.span())), "operator"), |l, o, r, _| binary(l, o, r)),
        ))
        .map(|boxed| *boxed), "expression")
    })
}

fn unary_op<'t, 'src: 't, I: TokenInput<'t, 'src>, E: Ext<'t, 'src, I>>(
    token: Token<'src>,
    op: UnaryOp,
) -> impl Parser<'t, I, (UnaryOp, Span), E> + Clone {
    // Labelled like an operand: "expected expression" reads better than listing `-`, `NOT`.
    E::label(
        just(token).map_with(move |_, e| (op, e.span())),
        "expression",
    )
}

fn binary(lhs: Box<Expr>, (op, op_span): (BinaryOp, Span), rhs: Box<Expr>) -> Box<Expr> {
    let span = lhs.span.to(rhs.span);
    Box::new(Expr::new(
        ExprKind::Binary {
            op,
            op_span,
            lhs,
            rhs,
        },
        span,
    ))
}

fn unary((op, op_span): (UnaryOp, Span), operand: Box<Expr>) -> Box<Expr> {
    let span = op_span.to(operand.span);
    Box::new(Expr::new(
        ExprKind::Unary {
            op,
            op_span,
            operand,
        },
        span,
    ))
}
