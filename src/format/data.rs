//! Printing of data sections in column layout.
//!
//! Names form a column: a name without prefix is written after one space, so that the `$` and
//! `#` prefixes stand in the first column and all names line up (the V+ `STORE` layout). Values
//! start in the column after the longest name plus two spaces. A transformation's 12 numbers
//! are written as two lines of six (V+ order: the rotation column by column, then x y z), the
//! second line indented to the value column. Numbers are right-aligned in columns shared by all
//! the rows of a section (the widths depend on the values only, so the layout is stable).

use super::Printer;
use super::expr::{number, string_literal};
use crate::ast::{Comment, DataEntry, DataKind, DataSection, DataValue, Sigil};

/// Spaces between the name column and the value column.
const GAP: usize = 2;

impl Printer<'_> {
    pub(super) fn data_section(&mut self, section: &DataSection) {
        self.out.push_str(match section.kind {
            DataKind::Locations => ".LOCATIONS",
            DataKind::Reals => ".REALS",
            DataKind::Doubles => ".DOUBLES",
            DataKind::Strings => ".STRINGS",
        });
        // A comment on the header line stays there.
        let mut comments = section.comments.iter().peekable();
        if let Some(comment) =
            comments.next_if(|c| self.same_line(c.span.start, section.header_span.start))
        {
            self.out.push(' ');
            self.out.push_str(&comment.text);
        }
        self.out.push('\n');
        let width = section
            .entries
            .iter()
            .map(|entry| entry_name(entry).len())
            .max()
            .unwrap_or(0)
            + GAP;
        let mut columns: Vec<usize> = Vec::new();
        for row in section.entries.iter().flat_map(number_rows) {
            for (index, text) in row.iter().enumerate() {
                match columns.get_mut(index) {
                    Some(column) => *column = (*column).max(text.len()),
                    None => columns.push(text.len()),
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

    /// Comments at the end of the source lines after the first line of a multi-line entry
    /// (comment-only lines among them are section comments, printed on their own).
    fn continuation_comments(&self, entry: &DataEntry, section_comments: &[usize]) -> Vec<&str> {
        let mut comments = Vec::new();
        let text = self
            .source
            .get(entry.span.start..entry.span.end)
            .unwrap_or("");
        for line in crate::ast::line_starts(text).into_iter().skip(1) {
            let offset = entry.span.start + line;
            if let Some((start, text)) = self.comment_on_line_of(offset)
                && !section_comments.contains(&start)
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
        columns: &[usize],
        section_comment_starts: &[usize],
    ) {
        let name = entry_name(entry);
        let mut lines: Vec<String> = match &entry.value {
            DataValue::String(value) => vec![string_literal(value)],
            // Only in modules with syntax errors, which are never formatted.
            DataValue::Error => vec!["?".to_string()],
            _ => number_rows(entry)
                .into_iter()
                .map(|row| {
                    row.iter()
                        .zip(columns)
                        .map(|(text, &column)| format!("{text:>column$}"))
                        .collect::<Vec<_>>()
                        .join(" ")
                })
                .collect(),
        };
        if let Some(comment) = &entry.comment {
            lines[0] = format!("{} {}", lines[0], comment.text);
        }
        // The tree keeps only the first line's comment; those of continuation lines come from
        // the source and go to the end of the entry's last line.
        let continuation: Vec<&str> = self
            .continuation_comments(entry, section_comment_starts)
            .into_iter()
            .collect();
        if !continuation.is_empty() {
            let last = lines.len() - 1;
            lines[last] = format!("{} {}", lines[last], continuation.join(" "));
        }
        for (index, values) in lines.iter().enumerate() {
            let lead = if index == 0 { name.as_str() } else { "" };
            self.out.push_str(&format!("{lead:<width$}{values}\n"));
        }
    }
}

/// The numbers of an entry as printed, one vector per output line (none for a string).
fn number_rows(entry: &DataEntry) -> Vec<Vec<String>> {
    let texts = |values: &[f64]| values.iter().map(|value| number(*value)).collect();
    match &entry.value {
        DataValue::Transformation(values) => vec![texts(&values[..6]), texts(&values[6..])],
        DataValue::PrecisionPoint(values) => vec![texts(values)],
        DataValue::Real(value) => vec![vec![number(*value)]],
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
