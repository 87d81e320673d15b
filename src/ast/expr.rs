//! Expressions (spec section 2).

use super::{Name, Span};

/// An expression with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    /// What the expression is.
    pub kind: ExprKind,
    /// The source text of the whole expression.
    pub span: Span,
}

/// The forms of expression.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// A number literal (`12`, `-3.5` is `Neg(3.5)`, `1e-3`).
    Number(f64),
    /// A V+ integer constant in another base (`^HFF`, `^B1010`, `^17`): its value and its text
    /// as written, which the formatter keeps.
    Radix { value: f64, text: String },
    /// A string literal, doubled quotes already turned into one quote.
    String(String),
    /// A named constant: `TRUE`, `FALSE`, `ON`, `OFF`, `PI`.
    Constant(Constant),
    /// A variable: real, string (`$s`), transformation or precision point (`#p`).
    Variable(Name),
    /// One array element `a[i]`, `a[i,j]`, `a[i,j,k]` (1 to 3 indices).
    Element {
        /// The array.
        array: Name,
        /// The indices, 1 to 3.
        indices: Vec<Expr>,
    },
    /// A whole array `a[]`, as an argument of `CALL` or a function such as `LAST(a[])`.
    WholeArray(Name),
    /// A call of a built-in function: `SIN(x)`, `HAND()`, or a zero-argument function written
    /// without parentheses (`HERE`, `NULL`, `RANDOM`).
    Call {
        /// The function name as written (`$MID`, `#PPOINT` keep their prefix).
        function: Name,
        /// The built-in it resolves to; `None` for an unknown function (already reported).
        builtin: Option<crate::parser::Builtin>,
        /// The arguments in order.
        args: Vec<Expr>,
        /// Whether the call was written with parentheses (`HERE` versus `HERE()`).
        parens: bool,
    },
    /// `SHIFT(t BY dx, dy, dz)`: `t` translated along the world axes; omitted offsets are 0.
    Shift {
        /// The transformation shifted.
        location: Box<Expr>,
        /// The offsets, each possibly omitted (`SHIFT(t BY , , 10)`).
        offsets: Vec<Option<Expr>>,
    },
    /// A prefix operator: `-x`, `NOT c`.
    Unary {
        /// The operator.
        op: UnaryOp,
        /// Where the operator is written.
        op_span: Span,
        /// The operand.
        operand: Box<Expr>,
    },
    /// A binary operator.
    Binary {
        /// The operator.
        op: BinaryOp,
        /// Where the operator is written.
        op_span: Span,
        /// The left operand.
        lhs: Box<Expr>,
        /// The right operand.
        rhs: Box<Expr>,
    },
    /// A parenthesised expression. Kept because `(x)` passes `x` by value in a `CALL`.
    Paren(Box<Expr>),
    /// A format specifier (`/F8.2`, `/C2`, `/N`): only an item of `TYPE` or an argument of
    /// `$ENCODE`, where the parser accepts it.
    Format(Format),
    /// Text the parser could not make sense of (a syntax error was reported for it).
    Error,
}

/// A format specifier of `TYPE` and `$ENCODE` (V+): `/` then a letter, then an optional width
/// or count and, for `/F`, `/E` and `/G`, optional decimals (`/F8.2`, `/F.3`, `/I5`, `/C`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Format {
    /// What it does.
    pub kind: FormatKind,
    /// The number after the letter (a field width, or a count), if written.
    pub width: Option<u32>,
    /// The number after the `.` (decimals), if written.
    pub decimals: Option<u32>,
}

/// The kinds of format specifier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FormatKind {
    /// `/D`: numbers in the default form.
    Default,
    /// `/Fw.d`: fixed point.
    Fixed,
    /// `/Ew.d`: exponent form.
    Exponent,
    /// `/Gw.d`: fixed point when it fits in the field, else exponent form.
    General,
    /// `/Iw`: a whole number.
    Integer,
    /// `/Hw`: a whole number in hexadecimal.
    Hex,
    /// `/Ow`: a whole number in octal.
    Octal,
    /// `/Xn`: n spaces.
    Spaces,
    /// `/Cn`: n line breaks.
    NewLines,
    /// `/S` (also `/N`): suppress the line break at the end of the TYPE output (V+).
    NoNewLine,
    /// `/Bn`: the terminal bell, n times (nothing visible).
    Bell,
}

impl FormatKind {
    /// The canonical letter.
    pub fn letter(self) -> char {
        match self {
            FormatKind::Default => 'D',
            FormatKind::Fixed => 'F',
            FormatKind::Exponent => 'E',
            FormatKind::General => 'G',
            FormatKind::Integer => 'I',
            FormatKind::Hex => 'H',
            FormatKind::Octal => 'O',
            FormatKind::Spaces => 'X',
            FormatKind::NewLines => 'C',
            FormatKind::NoNewLine => 'S',
            FormatKind::Bell => 'B',
        }
    }

    /// Whether the specifier takes a number after the letter, and decimals after a `.`.
    pub fn takes(self) -> (bool, bool) {
        match self {
            FormatKind::Default | FormatKind::NoNewLine => (false, false),
            FormatKind::Fixed | FormatKind::Exponent | FormatKind::General => (true, true),
            _ => (true, false),
        }
    }
}

/// Named constants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Constant {
    /// `TRUE` = -1.
    True,
    /// `FALSE` = 0.
    False,
    /// `ON` = -1.
    On,
    /// `OFF` = 0.
    Off,
    /// `PI` = 3.14159...
    Pi,
}

/// Prefix operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    /// `-x`
    Neg,
    /// `NOT c`: logical negation (true = -1).
    Not,
}

/// Binary operators, from loosest to tightest binding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    /// `OR`: logical or.
    Or,
    /// `XOR`: logical exclusive or.
    Xor,
    /// `AND`: logical and.
    And,
    /// `==`
    Eq,
    /// `<>`
    Ne,
    /// `<`
    Lt,
    /// `>`
    Gt,
    /// `<=`
    Le,
    /// `>=`
    Ge,
    /// `+`: addition, string concatenation.
    Add,
    /// `-`
    Sub,
    /// `BOR`: bitwise or.
    BitOr,
    /// `BXOR`: bitwise exclusive or.
    BitXor,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `MOD`: remainder.
    Mod,
    /// `BAND`: bitwise and.
    BitAnd,
    /// `^`: power.
    Pow,
    /// `:`: composition of transformations (`a:b` = b in a's frame).
    Compose,
}

impl BinaryOp {
    /// The operator as written in canonical form.
    pub fn symbol(self) -> &'static str {
        match self {
            BinaryOp::Or => "OR",
            BinaryOp::Xor => "XOR",
            BinaryOp::And => "AND",
            BinaryOp::Eq => "==",
            BinaryOp::Ne => "<>",
            BinaryOp::Lt => "<",
            BinaryOp::Gt => ">",
            BinaryOp::Le => "<=",
            BinaryOp::Ge => ">=",
            BinaryOp::Add => "+",
            BinaryOp::Sub => "-",
            BinaryOp::BitOr => "BOR",
            BinaryOp::BitXor => "BXOR",
            BinaryOp::Mul => "*",
            BinaryOp::Div => "/",
            BinaryOp::Mod => "MOD",
            BinaryOp::BitAnd => "BAND",
            BinaryOp::Pow => "^",
            BinaryOp::Compose => ":",
        }
    }

    /// Binding power, larger binds tighter: 1 `OR XOR`, 2 `AND`, (3 prefix `NOT`), 4
    /// comparisons, 5 `+ - BOR BXOR`, 6 `* / MOD BAND`, 7 `^`, (8 prefix `-`), 9 `:`.
    pub fn precedence(self) -> u8 {
        match self {
            BinaryOp::Or | BinaryOp::Xor => 1,
            BinaryOp::And => 2,
            BinaryOp::Eq
            | BinaryOp::Ne
            | BinaryOp::Lt
            | BinaryOp::Gt
            | BinaryOp::Le
            | BinaryOp::Ge => 4,
            BinaryOp::Add | BinaryOp::Sub | BinaryOp::BitOr | BinaryOp::BitXor => 5,
            BinaryOp::Mul | BinaryOp::Div | BinaryOp::Mod | BinaryOp::BitAnd => 6,
            BinaryOp::Pow => 7,
            BinaryOp::Compose => 9,
        }
    }
}

impl Expr {
    /// An expression node.
    pub fn new(kind: ExprKind, span: Span) -> Self {
        Expr { kind, span }
    }

    /// True when this expression is a bare variable, element or whole array: such an argument
    /// of `CALL` is passed by reference.
    pub fn is_reference(&self) -> bool {
        matches!(
            self.kind,
            ExprKind::Variable(_) | ExprKind::Element { .. } | ExprKind::WholeArray(_)
        )
    }
}
