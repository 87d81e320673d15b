//! The tokens of RPL source text.

use std::fmt;

use logos::Logos;

use super::Kw;

/// One token. Words are classified into keywords ([`Word::Kw`]) and names by the lexer;
/// characters that start no token become [`Token::Error`], so lexing never fails.
#[derive(Logos, Debug, Clone, Copy, PartialEq)]
// Form feed (12) and SUB (26) end programs and modules in V+ files: whitespace here.
#[logos(skip r"[ \t\r\x0C\x1A]+")]
pub enum Token<'src> {
    /// A plain word: a keyword or a name (letters, digits, `.`, `_`; starts with a letter).
    #[regex(r"[A-Za-z][A-Za-z0-9._]*", |lex| classify(lex.slice()))]
    Word(Word<'src>),
    /// `$name`: a string variable or `$` function (`$MID`).
    #[regex(r"\$[A-Za-z][A-Za-z0-9._]*", |lex| lex.slice())]
    StringName(&'src str),
    /// `#name`: a precision point or `#PPOINT`.
    #[regex(r"#[A-Za-z][A-Za-z0-9._]*", |lex| lex.slice())]
    PointName(&'src str),
    /// An unsigned number literal as written (`12`, `3.5`, `.5`, `1e-3`).
    #[regex(r"[0-9]+(\.[0-9]*)?([eE][+-]?[0-9]+)?", |lex| lex.slice())]
    #[regex(r"\.[0-9]+([eE][+-]?[0-9]+)?", |lex| lex.slice())]
    Number(&'src str),
    /// A V+ integer constant in another base, as written: `^HFF` (hexadecimal), `^B1010`
    /// (binary), `^346` or `^O17` (octal); a `-` may follow the letter (`^H-23FF`); at most 53
    /// bits of digits (more digits are a separate token, reported by the parser). Only where
    /// an operand starts: after an operand, `^` is the power operator ([`super::lex`] splits
    /// such a match back into `^` and what follows).
    #[regex(r"\^[Hh]-?[0-9A-Fa-f]{1,13}", |lex| lex.slice())]
    #[regex(r"\^[Bb]-?[01]{1,53}", |lex| lex.slice())]
    #[regex(r"\^[Oo]?-?[0-7]{1,17}", |lex| lex.slice())]
    Radix(&'src str),
    /// A string literal as written, quotes included (`""` inside stands for one quote).
    // Scanned by hand: the equivalent regex makes logos' generated code recurse once per `""`
    // in debug builds, which overflows the stack on long runs of quotes.
    #[token("\"", scan_string)]
    Str(&'src str),
    /// A string literal missing its closing quote before the end of the line (made from a
    /// `Str` by [`super::lex`]).
    UnterminatedStr(&'src str),
    /// A module directive: `.PROGRAM`, `.END`, `.LOCATIONS`, ...
    #[regex(r"\.[A-Za-z][A-Za-z0-9_]*", |lex| lex.slice())]
    Directive(&'src str),
    /// A `;` comment up to the end of the line.
    #[regex(r";[^\n]*", |lex| lex.slice(), allow_greedy = true)]
    Comment(&'src str),
    /// `(`
    #[token("(")]
    LParen,
    /// `)`
    #[token(")")]
    RParen,
    /// `[`
    #[token("[")]
    LBracket,
    /// `]`
    #[token("]")]
    RBracket,
    /// `,`
    #[token(",")]
    Comma,
    /// `:`
    #[token(":")]
    Colon,
    /// `=` (assignment)
    #[token("=")]
    Assign,
    /// `==`
    #[token("==")]
    Eq,
    /// `<>`
    #[token("<>")]
    Ne,
    /// `<`
    #[token("<")]
    Lt,
    /// `>`
    #[token(">")]
    Gt,
    /// `<=`
    #[token("<=")]
    #[token("=<")]
    Le,
    /// `>=`
    #[token(">=")]
    #[token("=>")]
    Ge,
    /// `+`
    #[token("+")]
    Plus,
    /// `-`
    #[token("-")]
    Minus,
    /// `*`
    #[token("*")]
    Star,
    /// `/`
    #[token("/")]
    Slash,
    /// `^`
    #[token("^")]
    Caret,
    /// A line break.
    #[token("\n")]
    Newline,
    /// A character that starts no token (reported as a syntax error).
    Error,
}

/// A word: a keyword or a name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Word<'src> {
    /// A reserved word.
    Kw(Kw),
    /// A name (variable, program, built-in function).
    Name(&'src str),
}

/// Consumes a string literal after its opening quote: up to the closing quote (`""` is a
/// quote inside), or to the end of the line when it is not closed.
fn scan_string<'src>(lex: &mut logos::Lexer<'src, Token<'src>>) -> &'src str {
    let rest = lex.remainder().as_bytes();
    let mut index = 0;
    while index < rest.len() {
        match rest[index] {
            b'\n' => break,
            b'"' if rest.get(index + 1) == Some(&b'"') => index += 2,
            b'"' => {
                index += 1;
                break;
            }
            _ => index += 1,
        }
    }
    lex.bump(index);
    lex.slice()
}

/// True when a string token as scanned ends with its closing quote.
pub(crate) fn string_is_closed(raw: &str) -> bool {
    let bytes = raw.as_bytes();
    let mut index = 1;
    while index < bytes.len() {
        match bytes[index] {
            b'"' if bytes.get(index + 1) == Some(&b'"') => index += 2,
            b'"' => return index + 1 == bytes.len(),
            _ => index += 1,
        }
    }
    false
}

fn classify(word: &str) -> Word<'_> {
    match Kw::from_word(word) {
        Some(kw) => Word::Kw(kw),
        None => Word::Name(word),
    }
}

/// The value of a radix constant token (`^HFF` = 255, `^B-101` = -5, `^17` = 15); `None` when
/// it does not fit in 53 bits (the lexer's digit limits, 13 hexadecimal, 53 binary and 17 octal
/// digits, keep every token within that; an f64 holds such an integer exactly).
pub fn radix_value(text: &str) -> Option<f64> {
    let body = text.strip_prefix('^')?;
    let (radix, digits) = match body.as_bytes().first()? {
        b'H' | b'h' => (16, &body[1..]),
        b'B' | b'b' => (2, &body[1..]),
        b'O' | b'o' => (8, &body[1..]),
        _ => (8, body),
    };
    let (negative, digits) = match digits.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, digits),
    };
    let magnitude = u64::from_str_radix(digits, radix).ok()?;
    if magnitude > 1 << 53 {
        return None;
    }
    let value = magnitude as f64;
    Some(if negative { -value } else { value })
}

impl Token<'_> {
    /// True for tokens that end an operand: after one, `^` is the power operator.
    pub fn ends_operand(&self) -> bool {
        matches!(
            self,
            Token::Word(Word::Name(_))
                | Token::Word(Word::Kw(
                    Kw::True | Kw::False | Kw::On | Kw::Off | Kw::Pi | Kw::Here | Kw::Null
                ))
                | Token::Number(_)
                | Token::Radix(_)
                | Token::Str(_)
                | Token::StringName(_)
                | Token::PointName(_)
                | Token::RParen
                | Token::RBracket
        )
    }

    /// The keyword this token is, if any.
    pub fn keyword(&self) -> Option<Kw> {
        match self {
            Token::Word(Word::Kw(kw)) => Some(*kw),
            _ => None,
        }
    }
}

impl fmt::Display for Token<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Token::Word(Word::Kw(kw)) => write!(f, "`{kw}`"),
            Token::Word(Word::Name(name)) => write!(f, "name `{name}`"),
            Token::StringName(name) => write!(f, "string name `{name}`"),
            Token::PointName(name) => write!(f, "precision point `{name}`"),
            Token::Number(text) | Token::Radix(text) => write!(f, "number `{text}`"),
            Token::Str(_) => f.write_str("a string"),
            Token::UnterminatedStr(_) => f.write_str("an unterminated string"),
            Token::Directive(text) => write!(f, "`{text}`"),
            Token::Comment(_) => f.write_str("a comment"),
            Token::LParen => f.write_str("`(`"),
            Token::RParen => f.write_str("`)`"),
            Token::LBracket => f.write_str("`[`"),
            Token::RBracket => f.write_str("`]`"),
            Token::Comma => f.write_str("`,`"),
            Token::Colon => f.write_str("`:`"),
            Token::Assign => f.write_str("`=`"),
            Token::Eq => f.write_str("`==`"),
            Token::Ne => f.write_str("`<>`"),
            Token::Lt => f.write_str("`<`"),
            Token::Gt => f.write_str("`>`"),
            Token::Le => f.write_str("`<=`"),
            Token::Ge => f.write_str("`>=`"),
            Token::Plus => f.write_str("`+`"),
            Token::Minus => f.write_str("`-`"),
            Token::Star => f.write_str("`*`"),
            Token::Slash => f.write_str("`/`"),
            Token::Caret => f.write_str("`^`"),
            Token::Newline => f.write_str("end of line"),
            Token::Error => f.write_str("an invalid character"),
        }
    }
}
