//! The boundary between the language server and `rpl check`'s dry run: the server hands over
//! the modules, the program, the robot and the cell, and gets back problems at spans of the
//! modules, which it publishes as diagnostics. The server never runs programs itself.
//!
//! [`Unavailable`] is the runner of a build whose `rpl check` has no dry run: it says so, and
//! the server shows that message instead of any result.

use std::path::PathBuf;

use crate::ast::Span;

/// One module handed to the dry run.
#[derive(Debug, Clone)]
pub struct DryRunModule {
    /// Its file (for messages and for the sibling cell rule).
    pub path: Option<PathBuf>,
    /// The name diagnostics use.
    pub name: String,
    /// Its current text (the editor's, unsaved edits included).
    pub source: String,
}

/// What to dry-run.
#[derive(Debug, Clone)]
pub struct DryRunRequest {
    /// The modules of the program memory; the first holds the program.
    pub modules: Vec<DryRunModule>,
    /// The program to run.
    pub program: String,
    /// The robot, as `--robot`.
    pub robot: String,
    /// The cell, already resolved by the command line's rule.
    pub cell: String,
}

/// How serious a dry-run problem is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DryRunSeverity {
    /// The program fails or does something it must not.
    Error,
    /// Worth a look (near a limit, slow, ...).
    Warning,
}

/// One problem the dry run found.
#[derive(Debug, Clone, PartialEq)]
pub struct DryRunProblem {
    /// Index into [`DryRunRequest::modules`] of the module it points into.
    pub module: usize,
    /// Where.
    pub span: Span,
    /// The stable code (`rpl::runtime::...`, `rpl::check::...`).
    pub code: String,
    /// Error or warning.
    pub severity: DryRunSeverity,
    /// The message.
    pub message: String,
    /// A help line.
    pub help: Option<String>,
}

/// Something that can dry-run a program.
pub trait DryRun: Send {
    /// Runs the request; `Err` says why no dry run could be made (not a problem of the
    /// program: those are `Ok` problems).
    fn run(&self, request: &DryRunRequest) -> Result<Vec<DryRunProblem>, String>;
}

/// The runner of a build without `rpl check`'s dry run.
#[derive(Debug, Clone, Copy, Default)]
pub struct Unavailable;

/// What [`Unavailable`] answers.
pub const UNAVAILABLE: &str = "the dry run is not available in this build of RPL: `rpl check` \
     has no dry run yet, so no program was run (syntax and static checks are still reported)";

impl DryRun for Unavailable {
    fn run(&self, _request: &DryRunRequest) -> Result<Vec<DryRunProblem>, String> {
        Err(UNAVAILABLE.to_string())
    }
}
