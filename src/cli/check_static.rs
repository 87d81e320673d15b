//! The static checks' part of `rpl check` (the command itself is in `check.rs`): runs
//! [`crate::check`] on every module that parsed without errors, with the programs and globals of
//! all the files on the command line known (a V+ user loads them together), and prints the
//! diagnostics in the same forms as the syntax ones.

use std::path::PathBuf;

use serde_json::json;

use super::check::LineIndex;
use crate::check::{CheckDiagnostic, External, check_module_with};
use crate::parser::Parse;

/// What the files provide to each other: their programs and the globals they may assign.
/// Unreadable files are skipped here (`rpl check` reports them).
pub fn external(files: &[PathBuf]) -> External {
    let mut external = External::default();
    for path in files {
        if let Ok(bytes) = std::fs::read(path) {
            let source = String::from_utf8_lossy(&bytes);
            external.add_module(&crate::parser::parse(&source).module);
        }
    }
    external
}

/// The static check diagnostics of a parsed module. A program with a syntax error is left
/// out (its tree holds error nodes, and its syntax errors are reported), as V+ keeps it not
/// executable; the rest of the module is checked, the programs left out still known by name
/// and parameters.
pub fn checks(parse: &Parse, external: &External) -> Vec<CheckDiagnostic> {
    if !parse.has_errors() {
        return check_module_with(&parse.module, external);
    }
    let errors: Vec<crate::ast::Span> = parse
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.span)
        .collect();
    let mut external = external.clone();
    let mut module = parse.module.clone();
    module.items.retain(|item| match item {
        crate::ast::Item::Program(program) => {
            let broken = errors.iter().any(|span| {
                span.start >= program.span.start
                    && span.start < program.span.end.max(program.span.start + 1)
            });
            if broken {
                external
                    .programs
                    .push(crate::check::ProgramSignature::of(program));
            }
            !broken
        }
        _ => true,
    });
    // Errors outside every program (a data entry, a stray line) leave the programs whole.
    check_module_with(&module, &external)
}

/// Prints the diagnostics on stderr.
pub fn eprint(name: &str, source: &str, checks: &[CheckDiagnostic], color: bool) {
    for diagnostic in checks {
        eprint!(
            "{}",
            crate::diagnostic::render(
                &*diagnostic.with_source(name, source),
                color,
                crate::diagnostic::DEFAULT_WIDTH
            )
        );
    }
}

/// The JSON form of the diagnostics, with the fields of the syntax diagnostics' form.
pub fn json(name: &str, source: &str, checks: &[CheckDiagnostic]) -> Vec<serde_json::Value> {
    let index = LineIndex::new(source);
    checks
        .iter()
        .map(|diagnostic| {
            let span = diagnostic.span();
            let (line, column) = index.line_column(span.start);
            let (end_line, end_column) = index.line_column(span.end);
            let label = miette::Diagnostic::labels(diagnostic)
                .and_then(|mut labels| labels.next())
                .and_then(|label| label.label().map(str::to_string));
            let help = miette::Diagnostic::help(diagnostic).map(|help| help.to_string());
            json!({
                "file": name,
                "code": diagnostic.code(),
                "severity": "error",
                "message": diagnostic.to_string(),
                "label": label,
                "help": help,
                "line": line,
                "column": column,
                "end_line": end_line,
                "end_column": end_column,
                "span": { "start": span.start, "end": span.end },
            })
        })
        .collect()
}
