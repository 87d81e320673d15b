//! Source positions and names shared by every AST node.

use std::fmt;

/// A half-open byte range `start..end` into the module source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Span {
    /// Offset of the first byte.
    pub start: usize,
    /// Offset one past the last byte.
    pub end: usize,
}

impl Span {
    /// The span `start..end`.
    pub const fn new(start: usize, end: usize) -> Self {
        Span { start, end }
    }

    /// An empty span at `offset` (used for "missing here" diagnostics).
    pub const fn at(offset: usize) -> Self {
        Span {
            start: offset,
            end: offset,
        }
    }

    /// The smallest span covering both `self` and `other`.
    pub fn to(self, other: Span) -> Span {
        Span {
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }

    /// Length in bytes.
    pub const fn len(&self) -> usize {
        self.end - self.start
    }

    /// True for an empty span.
    pub const fn is_empty(&self) -> bool {
        self.end <= self.start
    }

    /// The text this span covers in `source` (empty when out of range).
    pub fn text<'a>(&self, source: &'a str) -> &'a str {
        source.get(self.start..self.end).unwrap_or("")
    }
}

/// Byte offsets where the lines of `source` start (the first is 0). A line ends at `\n`, at
/// `\r\n`, or at a `\r` alone (old Mac files), as the lexer and miette's excerpts count them.
pub fn line_starts(source: &str) -> Vec<usize> {
    let bytes = source.as_bytes();
    let mut starts = vec![0];
    for (index, &byte) in bytes.iter().enumerate() {
        let ends_line = byte == b'\n' || (byte == b'\r' && bytes.get(index + 1) != Some(&b'\n'));
        if ends_line {
            starts.push(index + 1);
        }
    }
    starts
}

/// `source` as diagnostics show it: every `\r` alone becomes `\n`. miette's excerpts take a
/// lone CR as a line break when they choose the context lines but as a character when they
/// print them, so a CR-only file would show as one line numbered 1 with raw carriage returns
/// in it (which a terminal draws over each other). One byte for one byte: every span and
/// offset stays valid, and `\r\n` is kept.
pub fn excerpt_text(source: &str) -> String {
    if !source.contains('\r') {
        return source.to_string();
    }
    let bytes = source.as_bytes();
    let shown: Vec<u8> = bytes
        .iter()
        .enumerate()
        .map(|(index, &byte)| {
            if byte == b'\r' && bytes.get(index + 1) != Some(&b'\n') {
                b'\n'
            } else {
                byte
            }
        })
        .collect();
    // Only ASCII bytes were exchanged for ASCII bytes: still UTF-8.
    String::from_utf8(shown).unwrap_or_else(|_| source.to_string())
}

impl From<std::ops::Range<usize>> for Span {
    fn from(range: std::ops::Range<usize>) -> Self {
        Span::new(range.start, range.end)
    }
}

impl From<chumsky::span::SimpleSpan> for Span {
    fn from(span: chumsky::span::SimpleSpan) -> Self {
        Span::new(span.start, span.end)
    }
}

impl From<Span> for miette::SourceSpan {
    fn from(span: Span) -> Self {
        miette::SourceSpan::new(span.start.into(), span.len())
    }
}

impl fmt::Display for Span {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}..{}", self.start, self.end)
    }
}

/// The kind of value a name holds, from its prefix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Sigil {
    /// No prefix: a real or a transformation (decided by use).
    None,
    /// `$name`: a string.
    String,
    /// `#name`: a precision point.
    PrecisionPoint,
}

/// A user name (variable, program, location) as written, with its lookup key.
#[derive(Debug, Clone, PartialEq)]
pub struct Name {
    /// The name exactly as written in the source, prefix included (`$Fname`, `#Park`).
    pub text: String,
    /// The case-folded (ASCII lower-case) text, prefix included: the key for lookups.
    pub key: String,
    /// The prefix of the name.
    pub sigil: Sigil,
    /// Where the name is written.
    pub span: Span,
}

impl Name {
    /// A name from its source text.
    pub fn new(text: &str, span: Span) -> Self {
        let sigil = match text.as_bytes().first() {
            Some(b'$') => Sigil::String,
            Some(b'#') => Sigil::PrecisionPoint,
            _ => Sigil::None,
        };
        Name {
            text: text.to_string(),
            key: text.to_ascii_lowercase(),
            sigil,
            span,
        }
    }
}

/// A `;` comment, text including the `;`.
#[derive(Debug, Clone, PartialEq)]
pub struct Comment {
    /// The comment text as written, starting with `;`, without the line break.
    pub text: String,
    /// Where the comment is written.
    pub span: Span,
}

/// A step label: the integer at the start of a line (0..=65535), target of `GOTO` and `GRASP`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepLabel {
    /// The label number.
    pub value: u32,
    /// Where the label is written.
    pub span: Span,
}

impl chumsky::span::Span for Span {
    type Context = ();
    type Offset = usize;

    fn new(_context: (), range: std::ops::Range<usize>) -> Self {
        Span::new(range.start, range.end)
    }

    fn context(&self) {}

    fn start(&self) -> usize {
        self.start
    }

    fn end(&self) -> usize {
        self.end
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A CR alone becomes LF, CR LF stays, nothing moves: the shown text's line starts are
    /// the source's.
    #[test]
    fn excerpt_text_turns_lone_carriage_returns_into_line_feeds_in_place() {
        let source = "a\rb\r\nc\r\r\né\r";
        let shown = excerpt_text(source);
        assert_eq!(shown, "a\nb\r\nc\n\r\né\n");
        assert_eq!(shown.len(), source.len());
        assert_eq!(line_starts(&shown), line_starts(source));
        assert_eq!(excerpt_text("x\ny"), "x\ny");
    }
}
