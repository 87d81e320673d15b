//! Positions: byte offsets of the front end to LSP line/character positions and back, in the
//! encoding negotiated at `initialize` (UTF-8 when the client offers it, else LSP's default
//! UTF-16), edits of a document's text, and `file:` URIs to paths.

use std::path::{Path, PathBuf};

use lsp_types::{Position, Range, Uri};

use crate::ast::Span;

/// How `Position::character` counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// Bytes of UTF-8.
    Utf8,
    /// UTF-16 code units (the protocol's default).
    Utf16,
}

/// Line starts of a text, with a per-line flag for pure ASCII lines (where every encoding
/// counts bytes).
#[derive(Debug, Clone)]
pub struct LineIndex {
    starts: Vec<usize>,
    ascii: Vec<bool>,
    len: usize,
}

impl LineIndex {
    /// Indexes `text`.
    pub fn new(text: &str) -> Self {
        let mut starts = Vec::with_capacity(text.len() / 24 + 1);
        let mut ascii = Vec::with_capacity(text.len() / 24 + 1);
        starts.push(0);
        let mut line_ascii = true;
        for (index, byte) in text.bytes().enumerate() {
            if byte == b'\n' {
                ascii.push(line_ascii);
                starts.push(index + 1);
                line_ascii = true;
            } else if byte >= 0x80 {
                line_ascii = false;
            }
        }
        ascii.push(line_ascii);
        LineIndex {
            starts,
            ascii,
            len: text.len(),
        }
    }

    /// Number of lines (a final line without a line break counts; an empty text has one).
    pub fn line_count(&self) -> usize {
        self.starts.len()
    }

    /// The byte offset where line `line` (0-based) starts, clamped to the text.
    pub fn line_start(&self, line: usize) -> usize {
        self.starts.get(line).copied().unwrap_or(self.len)
    }

    /// The 0-based line holding byte `offset`.
    pub fn line_of(&self, offset: usize) -> usize {
        let offset = offset.min(self.len);
        self.starts.partition_point(|&start| start <= offset) - 1
    }

    /// The LSP position of a byte offset (clamped to the text, moved back to a character
    /// boundary).
    pub fn position(&self, text: &str, offset: usize, encoding: Encoding) -> Position {
        let offset = floor_boundary(text, offset.min(text.len()));
        let line = self.line_of(offset);
        let start = self.starts[line];
        let character = if self.ascii[line] || encoding == Encoding::Utf8 {
            offset - start
        } else {
            text[start..offset].encode_utf16().count()
        };
        Position::new(line as u32, character as u32)
    }

    /// The LSP range of a span.
    pub fn range(&self, text: &str, span: Span, encoding: Encoding) -> Range {
        Range::new(
            self.position(text, span.start, encoding),
            self.position(text, span.end, encoding),
        )
    }

    /// The byte offset of an LSP position: past the end of a line is its end (before the line
    /// break), past the last line is the end of the text; inside a character is its start.
    pub fn offset(&self, text: &str, position: Position, encoding: Encoding) -> usize {
        let line = position.line as usize;
        if line >= self.starts.len() {
            return text.len();
        }
        let start = self.starts[line];
        let end = match self.starts.get(line + 1) {
            Some(&next) => next - 1,
            None => text.len(),
        };
        let wanted = position.character as usize;
        if self.ascii[line] || encoding == Encoding::Utf8 {
            return floor_boundary(text, (start + wanted).min(end));
        }
        let mut units = 0;
        for (index, ch) in text[start..end].char_indices() {
            if units >= wanted {
                return start + index;
            }
            units += ch.len_utf16();
            if units > wanted {
                // Inside a surrogate pair: the character's start.
                return start + index;
            }
        }
        end
    }

    /// The span of an LSP range (start and end ordered).
    pub fn span(&self, text: &str, range: Range, encoding: Encoding) -> Span {
        let a = self.offset(text, range.start, encoding);
        let b = self.offset(text, range.end, encoding);
        Span::new(a.min(b), a.max(b))
    }
}

/// The largest character boundary at or before `offset`.
fn floor_boundary(text: &str, mut offset: usize) -> usize {
    while offset > 0 && !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

/// Replaces `span` of `text` with `new_text` (the span clamped to the text); returns the span
/// replaced.
pub fn apply_edit(text: &mut String, span: Span, new_text: &str) -> Span {
    let start = floor_boundary(text, span.start.min(text.len()));
    let end = floor_boundary(text, span.end.min(text.len())).max(start);
    text.replace_range(start..end, new_text);
    Span::new(start, end)
}

/// The path of a `file:` URI (percent escapes decoded), or `None` for other schemes.
pub fn uri_to_path(uri: &Uri) -> Option<PathBuf> {
    let text = uri.as_str();
    let rest = text.strip_prefix("file://")?;
    // `file:///path` (empty authority) or `file://localhost/path`.
    let rest = rest.strip_prefix("localhost").unwrap_or(rest);
    if !rest.starts_with('/') {
        return None;
    }
    let path = rest.split(['?', '#']).next().unwrap_or(rest);
    let bytes = percent_decode(path)?;
    let decoded = String::from_utf8(bytes).ok()?;
    // `file:///C:/dir` on Windows.
    #[cfg(windows)]
    let decoded = decoded.trim_start_matches('/').to_string();
    Some(PathBuf::from(decoded))
}

fn percent_decode(text: &str) -> Option<Vec<u8>> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut index = 0;
    while index < bytes.len() {
        if bytes[index] == b'%' {
            let hex = text.get(index + 1..index + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            index += 3;
        } else {
            out.push(bytes[index]);
            index += 1;
        }
    }
    Some(out)
}

/// The `file:` URI of an absolute path (bytes outside the unreserved set percent-encoded).
pub fn path_to_uri(path: &Path) -> Option<Uri> {
    let text = path.to_str()?;
    let mut out = String::from("file://");
    if !text.starts_with('/') {
        out.push('/');
    }
    for byte in text.bytes() {
        let keep = byte.is_ascii_alphanumeric() || b"/-._~:".contains(&byte);
        let keep = keep || (cfg!(windows) && byte == b'\\');
        if keep {
            out.push(if byte == b'\\' { '/' } else { byte as char });
        } else {
            out.push_str(&format!("%{byte:02X}"));
        }
    }
    out.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utf16_positions_count_code_units_and_round_trip() {
        // 'é' is 2 bytes and 1 UTF-16 unit; '𝄞' is 4 bytes and 2 units.
        let text = "ab\né𝄞x\n";
        let index = LineIndex::new(text);
        assert_eq!(index.line_count(), 3);
        let x = text.find('x').unwrap();
        assert_eq!(
            index.position(text, x, Encoding::Utf16),
            Position::new(1, 3)
        );
        assert_eq!(index.position(text, x, Encoding::Utf8), Position::new(1, 6));
        assert_eq!(index.offset(text, Position::new(1, 3), Encoding::Utf16), x);
        // Inside the surrogate pair: the character's start.
        let clef = text.find('𝄞').unwrap();
        assert_eq!(
            index.offset(text, Position::new(1, 2), Encoding::Utf16),
            clef
        );
        // Past the end of a line: before its line break; past the last line: the end.
        assert_eq!(index.offset(text, Position::new(0, 99), Encoding::Utf16), 2);
        assert_eq!(
            index.offset(text, Position::new(9, 0), Encoding::Utf16),
            text.len()
        );
    }

    #[test]
    fn edits_replace_ranges() {
        let mut text = String::from("MOVE a\nBREAK\n");
        let index = LineIndex::new(&text);
        let span = index.span(
            &text,
            Range::new(Position::new(0, 5), Position::new(0, 6)),
            Encoding::Utf16,
        );
        apply_edit(&mut text, span, "park");
        assert_eq!(text, "MOVE park\nBREAK\n");
    }

    #[test]
    fn file_uris_and_paths_round_trip() {
        let path = Path::new("/tmp/my programs/tower #1.rpl");
        let uri = path_to_uri(path).unwrap();
        assert_eq!(uri.as_str(), "file:///tmp/my%20programs/tower%20%231.rpl");
        assert_eq!(uri_to_path(&uri).unwrap(), path);
        let other: Uri = "untitled:Untitled-1".parse().unwrap();
        assert_eq!(uri_to_path(&other), None);
    }
}
