//! Printing of data sections in column layout.
//!
//! Names form a column: a name without prefix is written after one space, so that the `$` and
//! `#` prefixes stand in the first column and all names line up (the V+ `STORE` layout). Values
//! start in the column after the longest name plus two spaces. An entry is one line: a
//! transformation's 12 numbers (V+ order: the rotation column by column, then x y z) in four
//! groups of three, three spaces between groups. (A transformation written over two lines with
//! a comment on each keeps two lines, six numbers each, so that each comment stays on its
//! line; a single comment goes to the end of the one line.) Numbers are right-aligned in columns shared by
//! the entries of the same kind in a section (transformations, precision points, reals), so the
//! widths depend on the values only and the layout is stable. Trailing comments line up as
//! everywhere (`super::align_trailing_comments`).

use super::Printer;
use super::expr::{number, string_literal};
use crate::ast::{Comment, DataEntry, DataKind, DataSection, DataValue, Sigil};

/// Spaces between the name column and the value column.
const GAP: usize = 2;

/// Spaces between the groups of three numbers of a transformation (its x, y, z axes and its
/// position).
const GROUP_GAP: &str = "   ";

/// Which column set an entry's numbers share.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Transformation,
    PrecisionPoint,
    Real,
}

fn kind_of(entry: &DataEntry) -> Option<Kind> {
    match entry.value {
        DataValue::Transformation(_) => Some(Kind::Transformation),
        DataValue::PrecisionPoint(_) => Some(Kind::PrecisionPoint),
        DataValue::Real(_) => Some(Kind::Real),
        DataValue::String(_) | DataValue::Error => None,
    }
}

impl<'s> Printer<'s> {
    pub(super) fn data_section(&mut self, section: &DataSection) {
        let header = match section.kind {
            DataKind::Locations => ".LOCATIONS",
            DataKind::Reals => ".REALS",
            DataKind::Doubles => ".DOUBLES",
            DataKind::Strings => ".STRINGS",
        };
        // A comment on the header line stays there.
        let mut comments = section.comments.iter().peekable();
        let header_comment =
            comments.next_if(|c| self.same_line(c.span.start, section.header_span.start));
        self.directive_line(header, header_comment.map(|c| c.text.as_str()));
        let width = section
            .entries
            .iter()
            .map(|entry| entry_name(entry).len())
            .max()
            .unwrap_or(0)
            + GAP;
        let mut columns: Vec<(Kind, Vec<usize>)> = Vec::new();
        for entry in &section.entries {
            let Some(kind) = kind_of(entry) else { continue };
            let index = match columns.iter().position(|(k, _)| *k == kind) {
                Some(index) => index,
                None => {
                    columns.push((kind, Vec::new()));
                    columns.len() - 1
                }
            };
            let widths = &mut columns[index].1;
            for (index, text) in number_texts(entry).iter().enumerate() {
                match widths.get_mut(index) {
                    Some(width) => *width = (*width).max(text.len()),
                    None => widths.push(text.len()),
                }
            }
        }
        // Comment lines go back between the entries in source order.
        let section_comment_starts: Vec<usize> =
            section.comments.iter().map(|c| c.span.start).collect();
        for entry in &section.entries {
            while let Some(comment) = comments.next_if(|c| c.span.start < entry.span.start) {
                self.comment_line(comment);
            }
            self.entry(entry, width, &columns, &section_comment_starts);
        }
        for comment in comments {
            self.comment_line(comment);
        }
        self.end_line(section.end);
    }

    /// Comments at the end of the source lines after the first line of a multi-line entry,
    /// except the entry's own (comment-only lines among them are section comments, printed on
    /// their own).
    fn continuation_comments(&self, entry: &DataEntry, section_comments: &[usize]) -> Vec<&'s str> {
        let mut comments = Vec::new();
        let mut offset = entry.span.start;
        while let Some(newline) = self
            .source
            .get(offset..entry.span.end)
            .and_then(|t| t.find('\n'))
        {
            offset += newline + 1;
            if let Some((start, text)) = self.comment_on_line_of(offset)
                && !section_comments.contains(&start)
                && entry.comment.as_ref().is_none_or(|c| c.span.start != start)
            {
                comments.push(text);
            }
        }
        comments
    }

    fn comment_line(&mut self, comment: &Comment) {
        self.out.push_str(&comment.text);
        self.out.push('\n');
    }

    fn entry(
        &mut self,
        entry: &DataEntry,
        width: usize,
        columns: &[(Kind, Vec<usize>)],
        section_comment_starts: &[usize],
    ) {
        let name = entry_name(entry);
        let continuation = self.continuation_comments(entry, section_comment_starts);
        let kind = kind_of(entry);
        let widths = columns
            .iter()
            .find(|(k, _)| Some(*k) == kind)
            .map_or(&[][..], |(_, widths)| widths.as_slice());
        let numbers = number_texts(entry);
        let row = |range: std::ops::Range<usize>| {
            let mut text = String::new();
            for index in range.clone() {
                if index > range.start {
                    let between_groups = kind == Some(Kind::Transformation) && index % 3 == 0;
                    text.push_str(if between_groups { GROUP_GAP } else { " " });
                }
                let width = widths.get(index).copied().unwrap_or(0);
                text.push_str(&format!("{:>width$}", numbers[index]));
            }
            text
        };
        let first_comment = entry.comment.as_ref().map(|c| c.text.as_str());
        if kind == Some(Kind::Transformation) && first_comment.is_some() && !continuation.is_empty()
        {
            // Two lines, so that the comments of the source's continuation lines keep theirs.
            self.code_line(&format!("{name:<width$}{}", row(0..6)), first_comment);
            let rest = continuation.join(" ");
            self.code_line(&format!("{:<width$}{}", "", row(6..12)), Some(&rest));
            return;
        }
        let values = match &entry.value {
            DataValue::String(value) => string_literal(value),
            // Only in modules with syntax errors, which are never formatted.
            DataValue::Error => "?".to_string(),
            _ => row(0..numbers.len()),
        };
        // The tree keeps only the first line's comment; a continuation line's comment (of a
        // precision point or a real written over lines) follows it.
        let mut comments: Vec<&str> = first_comment.into_iter().collect();
        comments.extend(continuation);
        let comment = (!comments.is_empty()).then(|| comments.join(" "));
        self.code_line(&format!("{name:<width$}{values}"), comment.as_deref());
    }
}

/// The numbers of an entry as printed (none for a string).
fn number_texts(entry: &DataEntry) -> Vec<String> {
    let texts = |values: &[f64]| values.iter().map(|value| number(*value)).collect();
    match &entry.value {
        DataValue::Transformation(values) => texts(values),
        DataValue::PrecisionPoint(values) => texts(values),
        DataValue::Real(value) => vec![number(*value)],
        DataValue::String(_) | DataValue::Error => Vec::new(),
    }
}

/// The name column text: a leading space for names without prefix, then the name in lower
/// case and the indices of an element entry.
fn entry_name(entry: &DataEntry) -> String {
    let mut text = String::new();
    if entry.name.sigil == Sigil::None {
        text.push(' ');
    }
    text.push_str(&entry.name.key);
    if !entry.indices.is_empty() {
        let indices: Vec<String> = entry.indices.iter().map(u32::to_string).collect();
        text.push_str(&format!("[{}]", indices.join(", ")));
    }
    text
}
