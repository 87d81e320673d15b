//! The static checks' part of `rpl check` (the command itself is in `check.rs`): runs
//! [`crate::check`] on every module that parsed without errors, with the programs and globals of
//! all the files on the command line known (a V+ user loads them together).

use crate::check::{CheckDiagnostic, External, check_module_with};
use crate::parser::Parse;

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
            let broken = errors.iter().any(|span| program.encloses(*span));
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
