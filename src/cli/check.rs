//! `rpl check FILE... [--syntax-only] [--format human|json]`: the offline program test.
//!
//! Today it runs the syntax checks (lexer, parser, block structure). The static checks and the
//! dry run in the cell are added by their own modules; `--syntax-only` will then skip the dry
//! run. Exit status: 0 when no file has errors (warnings allowed), 1 when one has, 2 when a
//! file cannot be read.

use std::io::IsTerminal;
use std::path::PathBuf;

use serde_json::json;

use super::Status;
use crate::parser::{self, Level, SyntaxError};

/// Output format of diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Rendered diagnostics with source excerpts (stderr) and a summary line per file (stdout).
    Human,
    /// One JSON document on stdout listing every diagnostic.
    Json,
}

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Module files to check (`.rpl`, or `.v2` in V+ module format)
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Static checks only, no dry run
    #[arg(long)]
    pub syntax_only: bool,
    /// Output format
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub format: Format,
}

/// Line starts of a source, for turning byte offsets into line and column without rescanning
/// the source for every diagnostic.
pub struct LineIndex<'a> {
    source: &'a str,
    starts: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    /// Indexes `source`.
    pub fn new(source: &'a str) -> Self {
        let starts = crate::ast::line_starts(source);
        LineIndex { source, starts }
    }

    /// Line and column (1-based, column in characters) of a byte offset.
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.source.len());
        let line = self.starts.partition_point(|&start| start <= offset).max(1);
        let line_start = self.starts[line - 1];
        let column = self
            .source
            .get(line_start..offset)
            .map_or(1, |text| text.chars().count() + 1);
        (line, column)
    }
}

/// The JSON form of one diagnostic.
pub fn diagnostic_json(
    file: &str,
    index: &LineIndex<'_>,
    error: &SyntaxError,
) -> serde_json::Value {
    let (line, column) = index.line_column(error.span.start);
    let (end_line, end_column) = index.line_column(error.span.end);
    json!({
        "file": file,
        "code": error.code.as_str(),
        "severity": match error.level { Level::Error => "error", Level::Warning => "warning" },
        "message": error.message,
        "label": error.label,
        "help": error.help,
        "line": line,
        "column": column,
        "end_line": end_line,
        "end_column": end_column,
        "span": { "start": error.span.start, "end": error.span.end },
    })
}

pub fn run(args: Args) -> Status {
    let mut failed = false;
    let mut unreadable = false;
    let mut all = Vec::new();
    let color = std::io::stderr().is_terminal();
    // Each file is read once (a FIFO can be read only once), capped, through the one input
    // helper. V+ files may hold stray non-UTF-8 bytes; they become U+FFFD and are reported as
    // invalid characters rather than refusing the file.
    let sources: Vec<Option<String>> = args
        .files
        .iter()
        .map(|path| super::files::read_module(path).ok())
        .collect();
    let external = super::check_static::external(sources.iter().flatten().map(String::as_str));
    for (path, source) in args.files.iter().zip(sources) {
        let name = path.display().to_string();
        let Some(source) = source else {
            unreadable = true;
            continue;
        };
        let parse = parser::parse(&source);
        let checks = super::check_static::checks(&parse, &external);
        let errors = parse.diagnostics.iter().filter(|d| d.is_error()).count() + checks.len();
        let warnings = parse.diagnostics.len() + checks.len() - errors;
        failed |= errors > 0;
        match args.format {
            Format::Human => {
                let text = crate::diagnostic::SourceText::new(&source);
                eprint!(
                    "{}",
                    crate::diagnostic::render_file_diagnostics(
                        &name,
                        &text,
                        &parse.diagnostics,
                        color
                    )
                );
                super::check_static::eprint(&name, &source, &checks, color);
                if errors == 0 && warnings == 0 {
                    println!("{name}: ok");
                } else {
                    println!(
                        "{name}: {errors} error{}, {warnings} warning{}",
                        plural(errors),
                        plural(warnings)
                    );
                }
            }
            Format::Json => {
                let index = LineIndex::new(&source);
                all.extend(
                    parse
                        .diagnostics
                        .iter()
                        .map(|diagnostic| diagnostic_json(&name, &index, diagnostic)),
                );
                all.extend(super::check_static::json(&name, &source, &checks));
            }
        }
    }
    if args.format == Format::Json {
        let errors = all.iter().filter(|d| d["severity"] == "error").count();
        let document = json!({
            "diagnostics": all,
            "errors": errors,
            "warnings": all.len() - errors,
        });
        println!("{document:#}");
    }
    if unreadable {
        Status::BadInput
    } else if failed {
        Status::Failed
    } else {
        Status::Success
    }
}

fn plural(count: usize) -> &'static str {
    if count == 1 { "" } else { "s" }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_from_one_in_characters() {
        let source = "ab\nçd\n";
        let index = LineIndex::new(source);
        let line_column = |offset| index.line_column(offset);
        assert_eq!(line_column(0), (1, 1));
        assert_eq!(line_column(3), (2, 1));
        // 'ç' is two bytes: offset 5 is the second character of line 2.
        assert_eq!(line_column(5), (2, 2));
        // The newline itself belongs to its line; past the end clamps to the end.
        assert_eq!(line_column(2), (1, 3));
        assert_eq!(line_column(99), (3, 1));
    }
}
