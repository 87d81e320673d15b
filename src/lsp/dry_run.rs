//! The boundary between the language server and `rpl check`'s dry run: the server hands over
//! the modules, the program, the robot and the cell, and gets back problems at spans of the
//! modules, which it publishes as diagnostics. The server never runs programs itself.
//!
//! [`CheckDryRun`] is the runner `rpl lsp` uses: `rpl check`'s own dry run
//! ([`crate::dryrun::run`]), so the editor shows exactly the problems the command line reports.
//! [`Unavailable`] is a runner that never runs anything (tests of the server's protocol use it):
//! it says so, and the server shows that message instead of any result.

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

/// `rpl check`'s dry run behind the server's boundary: the first module of the request is
/// parsed, the robot and cell loaded as the command line loads them, and the program run in
/// dry-run mode with the request's other modules loaded beside it in one program memory, as
/// `rpl check a.v2 b.v2` does. What happens inside another module's program is reported at
/// the CALL that led there, so every problem points into module 0.
#[derive(Debug, Clone, Copy, Default)]
pub struct CheckDryRun;

/// The step budget of a dry run in the editor: 250,000 steps (statements and control periods,
/// about 17 minutes of simulated motion at 4 ms), a twentieth of `rpl check`'s, because the
/// server answers nothing else while it runs: a program that loops without end is reported
/// as not ending after about a second instead of after `rpl check`'s full budget.
pub const EDITOR_STEP_BUDGET: u64 = 250_000;

impl DryRun for CheckDryRun {
    fn run(&self, request: &DryRunRequest) -> Result<Vec<DryRunProblem>, String> {
        let Some(first) = request.modules.first() else {
            return Err("no module to dry-run".to_string());
        };
        // Dry-run as `rpl check` does: what `rpl run` would load, programs with syntax
        // errors not executable (their errors are the editor's syntax diagnostics already).
        let (module, syntax) = crate::parser::parse_module(&first.source);
        let robot = crate::robot::load_robot(&request.robot)
            .map_err(|err| format!("robot `{}`: {err}", request.robot))?;
        let cell = crate::cell::load_cell(&request.cell)
            .map_err(|err| format!("cell `{}`: {err}", request.cell))?;
        let other_modules = request.modules[1..]
            .iter()
            .map(|other| {
                let parse = crate::parser::parse(&other.source);
                std::sync::Arc::new(crate::dryrun::OtherModule {
                    module: parse.module,
                    source: other.source.clone(),
                    name: other.name.clone(),
                    diagnostics: parse.diagnostics,
                })
            })
            .collect();
        let options = crate::dryrun::Options {
            program: Some(request.program.clone()),
            step_budget: EDITOR_STEP_BUDGET,
            other_modules,
            syntax_errors: syntax.into_iter().filter(|d| d.is_error()).collect(),
            ..crate::dryrun::Options::default()
        };
        let report =
            crate::dryrun::run(&module, &first.source, &first.name, &robot, &cell, &options);
        Ok(report
            .problems
            .into_iter()
            .map(|problem| DryRunProblem {
                module: 0,
                span: problem.span,
                code: problem.code,
                severity: match problem.severity {
                    crate::dryrun::Severity::Error => DryRunSeverity::Error,
                    crate::dryrun::Severity::Warning => DryRunSeverity::Warning,
                },
                message: problem.message,
                help: problem.help,
            })
            .collect())
    }
}

/// A runner that never dry-runs (the server's protocol tests use it).
#[derive(Debug, Clone, Copy, Default)]
pub struct Unavailable;

/// What [`Unavailable`] answers.
pub const UNAVAILABLE: &str = "the dry run is not available in this server: no program was run \
     (syntax and static checks are still reported)";

impl DryRun for Unavailable {
    fn run(&self, _request: &DryRunRequest) -> Result<Vec<DryRunProblem>, String> {
        Err(UNAVAILABLE.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_module_with_a_syntax_error_is_dry_run_as_rpl_run_loads_it() {
        // `b` has a bad line: loaded not executable, so the CALL of it fails (line 3), as
        // under `rpl run`; before, the editor got no dry run at all for such a module.
        let source = ".PROGRAM main()\n    TYPE \"one\"\n    CALL b()\n.END\n\
                      .PROGRAM b()\n    x = = 3\n.END\n";
        let request = DryRunRequest {
            modules: vec![DryRunModule {
                path: None,
                name: "bad.rpl".into(),
                source: source.into(),
            }],
            program: "main".into(),
            robot: "puma560".into(),
            cell: "empty".into(),
        };
        let problems = CheckDryRun.run(&request).expect("a dry run");
        let codes: Vec<&str> = problems.iter().map(|p| p.code.as_str()).collect();
        assert_eq!(codes, ["rpl::runtime::not_executable"], "{problems:?}");
        let call = source.find("b()\n.END").unwrap();
        assert_eq!(problems[0].span.start, call, "{problems:?}");
    }
}
