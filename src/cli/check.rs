//! `rpl check FILE... [--syntax-only] [--format human|json]`: the offline program test.
//!
//! It runs the syntax checks (lexer, parser, block structure), then the static checks
//! (`check_static.rs`); `--syntax-only` runs the parser alone. Exit status: 0 when no file has errors (warnings allowed), 1 when one has, 2 when a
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
    /// Run the parser alone (lexing, parsing, block structure): no static checks, no dry run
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
        let starts = std::iter::once(0)
            .chain(source.match_indices('\n').map(|(index, _)| index + 1))
            .collect();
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

/// Most diagnostics rendered per file in human format (rendering re-reads the source for
/// each one, and nobody reads thousands); the JSON format lists all of them.
pub const MAX_RENDERED: usize = 100;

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
    // The static checks know the programs and globals of every file; the parser alone needs
    // nothing of the others.
    let external = if args.syntax_only {
        crate::check::External::default()
    } else {
        super::check_static::external(&args.files)
    };
    for path in &args.files {
        let name = path.display().to_string();
        let source = match std::fs::read(path) {
            // V+ files may hold stray non-UTF-8 bytes; they become U+FFFD and are reported as
            // invalid characters rather than refusing the file.
            Ok(bytes) => String::from_utf8_lossy(&bytes).into_owned(),
            Err(err) => {
                eprintln!("rpl check: cannot read {name}: {err}");
                unreadable = true;
                continue;
            }
        };
        let parse = parser::parse(&source);
        let checks = if args.syntax_only {
            Vec::new()
        } else {
            super::check_static::checks(&parse, &external)
        };
        let errors = parse.diagnostics.iter().filter(|d| d.is_error()).count() + checks.len();
        let warnings = parse.diagnostics.len() + checks.len() - errors;
        failed |= errors > 0;
        match args.format {
            Format::Human => {
                for diagnostic in parse.diagnostics.iter().take(MAX_RENDERED) {
                    eprint!(
                        "{}",
                        crate::diagnostic::render(
                            &diagnostic.with_source(&name, &source),
                            color,
                            crate::diagnostic::DEFAULT_WIDTH
                        )
                    );
                }
                if parse.diagnostics.len() > MAX_RENDERED {
                    eprintln!(
                        "... and {} more diagnostics in {name} (all are listed with --format json)",
                        parse.diagnostics.len() - MAX_RENDERED
                    );
                }
                // Together with the syntax diagnostics, at most MAX_RENDERED per file.
                let room = MAX_RENDERED.saturating_sub(parse.diagnostics.len());
                super::check_static::eprint(
                    &name,
                    &source,
                    &checks[..checks.len().min(room)],
                    color,
                );
                if checks.len() > room {
                    eprintln!(
                        "... and {} more static-check diagnostics in {name} (all are listed with --format json)",
                        checks.len() - room
                    );
                }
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
