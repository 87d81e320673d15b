//! The static checks' part of `rpl check` (the command itself is in `check.rs`): runs
//! [`crate::check`] on every module that parsed without errors, with the programs and globals of
//! all the files on the command line known (a V+ user loads them together).

use std::path::PathBuf;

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

/// The static check diagnostics of a parsed module; none when it has syntax errors (its tree
/// holds error nodes, and the syntax errors come first).
pub fn checks(parse: &Parse, external: &External) -> Vec<CheckDiagnostic> {
    if parse.has_errors() {
        Vec::new()
    } else {
        check_module_with(&parse.module, external)
    }
}
