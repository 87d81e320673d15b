//! Formatting through `rpl fmt`'s formatter: the whole document, or the programs and data
//! sections a range touches. A module with syntax errors is not formatted, as `rpl fmt`
//! refuses it. Edits cover only the lines that change, so the cursor and folds elsewhere stay.

use lsp_types::{Position, Range, TextEdit};

use super::text::Encoding;
use super::workspace::Analysis;
use crate::ast::{Item, Module, Span};
use crate::format::print_module;

/// Why a module was not formatted.
pub const HAS_ERRORS: &str =
    "not formatted: the module has syntax errors (rpl fmt refuses it too); fix them first";

/// The edits that format the whole module.
pub fn format_document(analysis: &Analysis, encoding: Encoding) -> Result<Vec<TextEdit>, String> {
    if analysis.parse.has_errors() {
        return Err(HAS_ERRORS.to_string());
    }
    let formatted = print_module(&analysis.parse.module, &analysis.text);
    Ok(diff(
        analysis,
        Span::new(0, analysis.text.len()),
        &formatted,
        encoding,
    ))
}

/// The edits that format every program and data section the range touches.
pub fn format_range(
    analysis: &Analysis,
    range: Span,
    encoding: Encoding,
) -> Result<Vec<TextEdit>, String> {
    if analysis.parse.has_errors() {
        return Err(HAS_ERRORS.to_string());
    }
    let module = &analysis.parse.module;
    let mut edits = Vec::new();
    for item in &module.items {
        let span = match item {
            Item::Program(program) => program.span,
            Item::Data(section) => section.span,
            Item::Comment(_) | Item::Blank(_) => continue,
        };
        if span.end < range.start || span.start > range.end {
            continue;
        }
        // Whole lines: from the item's first line to the end of its last line.
        let lines = &analysis.lines;
        let start = lines.line_start(lines.line_of(span.start));
        let end = lines
            .line_start(lines.line_of(span.end.saturating_sub(1).max(span.start)) + 1)
            .min(analysis.text.len());
        let alone = Module {
            items: vec![item.clone()],
            span: module.span,
        };
        let mut formatted = print_module(&alone, &analysis.text);
        if !analysis.text[..end].ends_with('\n') {
            // The item ends the file without a line break: keep it that way.
            formatted.truncate(formatted.trim_end_matches('\n').len());
        }
        edits.extend(diff(analysis, Span::new(start, end), &formatted, encoding));
    }
    Ok(edits)
}

/// One edit replacing the lines of `span` that differ from `new_text` (common leading and
/// trailing lines kept).
fn diff(analysis: &Analysis, span: Span, new_text: &str, encoding: Encoding) -> Vec<TextEdit> {
    let old = &analysis.text[span.start..span.end];
    if old == new_text {
        return Vec::new();
    }
    let old_lines: Vec<&str> = old.split_inclusive('\n').collect();
    let new_lines: Vec<&str> = new_text.split_inclusive('\n').collect();
    let prefix = old_lines
        .iter()
        .zip(&new_lines)
        .take_while(|(a, b)| a == b)
        .count();
    let suffix = old_lines[prefix..]
        .iter()
        .rev()
        .zip(new_lines[prefix..].iter().rev())
        .take_while(|(a, b)| a == b)
        .count();
    let old_start = span.start + old_lines[..prefix].iter().map(|l| l.len()).sum::<usize>();
    let old_end = span.end
        - old_lines[old_lines.len() - suffix..]
            .iter()
            .map(|l| l.len())
            .sum::<usize>();
    let replacement: String = new_lines[prefix..new_lines.len() - suffix].concat();
    let start = analysis.lines.position(&analysis.text, old_start, encoding);
    let end: Position = analysis.lines.position(&analysis.text, old_end, encoding);
    vec![TextEdit::new(Range::new(start, end), replacement)]
}
