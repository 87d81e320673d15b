//! The lexer: source text to tokens, and tokens to logical lines.
//!
//! Lexing never fails: a character that starts no token becomes [`Token::Error`] and the parser
//! reports it. The statement language is line based (one statement per line, spec section 1),
//! so the parser works on [`Line`]s: the tokens between two line breaks, without the comment.

mod keyword;
mod token;

pub use keyword::Kw;
pub use token::{Token, Word, radix_value};

use logos::Logos;

use crate::ast::{Comment, Span};

/// A token with its span.
pub type Spanned<'src> = (Token<'src>, Span);

/// Lexes the whole source. Newlines are kept as [`Token::Newline`].
pub fn lex(source: &str) -> Vec<Spanned<'_>> {
    // Typical programs have one token per three to five bytes: reserve for the denser end, as
    // growing the vector copies every token so far.
    let mut tokens = Vec::with_capacity(source.len() / 3 + 16);
    let mut lexer = Token::lexer(source);
    while let Some(result) = lexer.next() {
        let range = lexer.span();
        let token = match result {
            Ok(Token::Str(raw)) if !token::string_is_closed(raw) => Token::UnterminatedStr(raw),
            Ok(Token::Radix(text))
                if tokens
                    .last()
                    .is_some_and(|(previous, _): &Spanned<'_>| previous.ends_operand()) =>
            {
                // `x^2`: after an operand `^` is the power operator; what follows it is lexed
                // on its own.
                tokens.push((Token::Caret, Span::new(range.start, range.start + 1)));
                let rest = &text[1..];
                let offset = range.start + 1;
                let mut sub = Token::lexer(rest);
                while let Some(result) = sub.next() {
                    let inner = sub.span();
                    let token = result.unwrap_or(Token::Error);
                    tokens.push((token, Span::new(offset + inner.start, offset + inner.end)));
                }
                continue;
            }
            Ok(token) => token,
            Err(()) => Token::Error,
        };
        tokens.push((token, Span::new(range.start, range.end)));
    }
    tokens
}

/// One source line as the parser sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// Index range of the line's tokens (comment and newline excluded) in the token vector.
    pub tokens: std::ops::Range<usize>,
    /// The comment at the end of the line.
    pub comment: Option<Comment>,
    /// The line's text from its first to its last non-comment token; empty at the line start
    /// for a blank or comment-only line.
    pub span: Span,
    /// Byte offset of the start of the line.
    pub start: usize,
}

impl Line {
    /// True when the line has no tokens besides a comment.
    pub fn is_empty(&self) -> bool {
        self.tokens.is_empty()
    }
}

/// Splits a token vector into lines.
pub fn lines(source: &str, tokens: &[Spanned<'_>]) -> Vec<Line> {
    let mut lines = Vec::with_capacity(tokens.len() / 4 + 1);
    let mut first = 0;
    let mut line_start = 0;
    let mut comment = None;
    for (index, (token, span)) in tokens.iter().enumerate() {
        match token {
            Token::Newline => {
                lines.push(make_line(first, index, line_start, comment.take(), tokens));
                first = index + 1;
                line_start = span.end;
            }
            Token::Comment(text) => {
                comment = Some(Comment {
                    text: text.trim_end().to_string(),
                    span: Span::new(span.start, span.start + text.trim_end().len()),
                });
            }
            _ => {}
        }
    }
    if first < tokens.len() || line_start < source.len() || comment.is_some() {
        lines.push(make_line(first, tokens.len(), line_start, comment, tokens));
    }
    lines
}

fn make_line(
    first: usize,
    end: usize,
    line_start: usize,
    comment: Option<Comment>,
    tokens: &[Spanned<'_>],
) -> Line {
    // The comment, if any, is the last token before the newline.
    let last = if comment.is_some() { end - 1 } else { end };
    let span = if first < last {
        tokens[first].1.to(tokens[last - 1].1)
    } else {
        Span::at(line_start)
    };
    Line {
        tokens: first..last,
        comment,
        span,
        start: line_start,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(source: &str) -> Vec<Token<'_>> {
        lex(source).into_iter().map(|(token, _)| token).collect()
    }

    #[test]
    fn keywords_are_case_insensitive_and_names_keep_dots() {
        assert_eq!(
            kinds("move Get.Put_2 MoVeS"),
            vec![
                Token::Word(Word::Kw(Kw::Move)),
                Token::Word(Word::Name("Get.Put_2")),
                Token::Word(Word::Kw(Kw::Moves)),
            ]
        );
    }

    #[test]
    fn prefixes_numbers_strings_and_comments() {
        assert_eq!(
            kinds("$a #p 12 3.5 .5 1e-3 \"say \"\"hi\"\"\" ; note"),
            vec![
                Token::StringName("$a"),
                Token::PointName("#p"),
                Token::Number("12"),
                Token::Number("3.5"),
                Token::Number(".5"),
                Token::Number("1e-3"),
                Token::Str("\"say \"\"hi\"\"\""),
                Token::Comment("; note"),
            ]
        );
    }

    #[test]
    fn form_feed_and_sub_are_whitespace_and_bad_characters_are_error_tokens() {
        assert_eq!(
            kinds("BREAK\x0C\x1A @"),
            vec![Token::Word(Word::Kw(Kw::Break)), Token::Error]
        );
    }

    #[test]
    fn radix_constants_where_an_operand_starts_and_power_after_one() {
        assert_eq!(
            kinds("x = ^HFF BAND ^B1010 + ^17 - ^H-23FF"),
            vec![
                Token::Word(Word::Name("x")),
                Token::Assign,
                Token::Radix("^HFF"),
                Token::Word(Word::Kw(Kw::Band)),
                Token::Radix("^B1010"),
                Token::Plus,
                Token::Radix("^17"),
                Token::Minus,
                Token::Radix("^H-23FF"),
            ]
        );
        assert_eq!(
            kinds("2^3 + x^2 + (a)^-1"),
            vec![
                Token::Number("2"),
                Token::Caret,
                Token::Number("3"),
                Token::Plus,
                Token::Word(Word::Name("x")),
                Token::Caret,
                Token::Number("2"),
                Token::Plus,
                Token::LParen,
                Token::Word(Word::Name("a")),
                Token::RParen,
                Token::Caret,
                Token::Minus,
                Token::Number("1"),
            ]
        );
        // The V+ manual's examples: ^HF = ^B1111 = ^O17 = 15; ^H-23FF; ^346 (octal).
        for text in ["^HF", "^B1111", "^O17", "^17"] {
            assert_eq!(radix_value(text), Some(15.0), "{text}");
        }
        assert_eq!(radix_value("^H-23FF"), Some(-9215.0));
        assert_eq!(radix_value("^346"), Some(230.0));
        assert_eq!(radix_value("^HFFFFFFFFFFFFFFFFF"), None);
        // The lexer takes at most 13 hexadecimal digits (52 bits) into one constant.
        assert_eq!(
            kinds("^H12345678901234")[0],
            Token::Radix("^H1234567890123")
        );
    }

    #[test]
    fn unterminated_string_is_its_own_token() {
        assert_eq!(kinds("\"abc"), vec![Token::UnterminatedStr("\"abc")]);
        assert_eq!(
            kinds("\"a\"\"\nx"),
            vec![
                Token::UnterminatedStr("\"a\"\""),
                Token::Newline,
                Token::Word(Word::Name("x"))
            ]
        );
        assert_eq!(kinds("\"\"\"\""), vec![Token::Str("\"\"\"\"")]);
        assert_eq!(kinds("\"\""), vec![Token::Str("\"\"")]);
    }

    #[test]
    fn lines_split_at_newlines_and_keep_comments() {
        let source = "MOVE a ; go\n\n  ; only\nBREAK";
        let tokens = lex(source);
        let lines = lines(source, &tokens);
        assert_eq!(lines.len(), 4);
        assert_eq!(lines[0].tokens.len(), 2);
        assert_eq!(
            lines[0].comment.as_ref().map(|c| c.text.as_str()),
            Some("; go")
        );
        assert!(lines[1].is_empty() && lines[1].comment.is_none());
        assert!(lines[2].is_empty() && lines[2].comment.is_some());
        assert_eq!(lines[3].span.text(source), "BREAK");
    }
}
