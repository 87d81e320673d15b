//! `rpl check FILE... [--program NAME] [--robot R] [--cell C] [--syntax-only | --no-run]
//! [--format human|json|junit|sarif] [--perturb ...] [--samples N] [--configs all]`: the
//! offline program test (notes section 3.6.5).
//!
//! Per file: the parser's diagnostics; then (unless `--syntax-only`) the static checks
//! (`crate::check`, with the programs and globals of every file on the command line known);
//! then (unless `--no-run`, and only when the file parsed without errors) a dry run of its first
//! program, or `--program`, in its cell (`crate::dryrun`), with `--perturb` and `--configs all`
//! repeating it. Files are checked in parallel (rayon); everything a file gives is collected
//! before anything is printed, in the order of the command line, so the output does not
//! depend on the thread count. Exit status: 0 when no file has errors (warnings allowed), 1 when
//! one has, 2 for bad usage or a file, robot or cell that cannot be read.

use std::collections::BTreeSet;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use rayon::prelude::*;

use super::Status;
use super::check_output::{FileResult, Finding, LineIndex, Origin, human, json_document};
use crate::cell::{Cell, CellChoice, resolve_program_cell};
use crate::check::External;
use crate::dryrun::configs::try_all;
use crate::dryrun::coverage::{Statements, never_executed};
use crate::dryrun::perturb::{Perturbation, parse_spec, run_perturbed};
use crate::dryrun::{DEFAULT_STEP_BUDGET, Options, OtherModule, Severity};
use crate::parser;
use crate::robot::{DEFAULT_ROBOT, Robot, load_robot};

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Rendered diagnostics with source excerpts (stderr), a report per program and a summary
    /// line per file and for the run (stdout).
    Human,
    /// One JSON document on stdout: every problem, and each program's report.
    Json,
    /// JUnit XML on stdout: one test case per program checked.
    Junit,
    /// SARIF 2.1.0 on stdout, for code-scanning tools and editors.
    Sarif,
}

/// `--configs`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Configs {
    /// Every configuration set of the robot (LEFTY/RIGHTY × ABOVE/BELOW × FLIP/NOFLIP)
    All,
}

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Module files to check (`.rpl`, or `.v2` in V+ module format)
    #[arg(required_unless_present = "perturb")]
    pub files: Vec<PathBuf>,
    /// The program to dry-run in each file (default: the first one)
    #[arg(long)]
    pub program: Option<String>,
    /// A built-in robot's name (see `rpl robots`) or a robot file
    #[arg(long, default_value = DEFAULT_ROBOT)]
    pub robot: String,
    /// The cell of a file without a sibling NAME.cell.toml: a built-in cell (`tower`, `empty`)
    /// or a cell file. Default: `empty` (the same rule as `rpl run`)
    #[arg(long)]
    pub cell: Option<String>,
    /// The parser alone: syntax diagnostics, no static checks, no dry run
    #[arg(long, conflicts_with = "no_run")]
    pub syntax_only: bool,
    /// Syntax and static checks, no dry run
    #[arg(long)]
    pub no_run: bool,
    /// Output format
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub format: Format,
    /// Repeat the dry run with the tool and base frames off by these bounds, e.g.
    /// `--perturb tool=2mm,1deg base=5mm,0.5deg` (its words are those with `=`; the words
    /// after them are files)
    #[arg(long, num_args = 1.., value_name = "FRAME=BOUNDS")]
    pub perturb: Vec<String>,
    /// How many perturbed dry runs (with --perturb)
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub samples: u32,
    /// Where a program sets no configuration, dry-run it in each configuration set
    #[arg(long, value_enum)]
    pub configs: Option<Configs>,
    /// Steps a dry run may take before the program is reported as not ending
    #[arg(long, default_value_t = DEFAULT_STEP_BUDGET, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: u64,
}

/// What every file's check shares.
/// A file given to check: its text and its parse, or why it could not be read.
type Input = Result<(String, parser::Parse), crate::fsutil::FileError>;

struct Setup {
    args: Args,
    robot: Robot,
    perturbation: Option<Perturbation>,
    external: External,
    /// Every file's module (`None`: unreadable), loaded beside each file's own in its dry run
    /// as one program memory; empty for a single file.
    modules: Vec<Option<Arc<OtherModule>>>,
    /// `Some(colour)` in human format (findings are rendered), `None` otherwise.
    color: Option<bool>,
}

pub fn run(mut args: Args) -> Status {
    // clap gives `--perturb` every word up to the next option; the words without `=` are not
    // frames but the files that follow it (`rpl check --perturb tool=2mm a.rpl b.rpl`).
    let (frames, files): (Vec<String>, Vec<String>) = std::mem::take(&mut args.perturb)
        .into_iter()
        .partition(|word| word.contains('='));
    args.perturb = frames;
    args.files.extend(files.into_iter().map(PathBuf::from));
    if args.files.is_empty() {
        eprintln!(
            "rpl check: no file to check\n  help: rpl check FILE... [--perturb tool=2mm,1deg]"
        );
        return Status::BadInput;
    }
    let robot = match load_robot(&args.robot) {
        Ok(robot) => robot,
        Err(err) => {
            super::eprint_diagnostic(&err);
            return Status::BadInput;
        }
    };
    // A --cell that does not load is bad usage, even where every file has its own cell.
    if let Some(name) = &args.cell
        && let Err(err) = crate::cell::load_cell(name)
    {
        super::eprint_diagnostic(&err);
        return Status::BadInput;
    }
    let perturbation = if args.perturb.is_empty() {
        None
    } else {
        match parse_spec(&args.perturb) {
            Ok(p) => Some(p),
            Err(err) => {
                eprintln!("rpl check: --perturb: {err}");
                return Status::BadInput;
            }
        }
    };
    // Every file is read once, through the one input helper (capped, byte order mark dropped;
    // a FIFO cannot be read twice). V+ files may hold stray non-UTF-8 bytes; they become
    // U+FFFD and are reported as invalid characters rather than refusing the file.
    let sources: Vec<Result<String, crate::fsutil::FileError>> = args
        .files
        .iter()
        .map(|path| crate::fsutil::read_text(path, "program", crate::fsutil::InputKind::Source))
        .collect();
    // Each file is parsed once: its own check and the program memory share the tree.
    let inputs: Vec<Input> = sources
        .into_par_iter()
        .map(|source| {
            source.map(|source| {
                let parse = parser::parse(&source);
                (source, parse)
            })
        })
        .collect();
    let (external, modules) = if args.syntax_only {
        (External::default(), Vec::new())
    } else {
        memory_modules(&args.files, &inputs)
    };
    let setup = Setup {
        color: (args.format == Format::Human).then(|| std::io::stderr().is_terminal()),
        args,
        robot,
        perturbation,
        external,
        modules,
    };
    let mut results: Vec<FileResult> = setup
        .args
        .files
        .par_iter()
        .enumerate()
        .map(|(i, path)| check_file(&setup, i, path, &inputs[i]))
        .collect();
    shared_coverage(&setup, &mut results);
    let mut status = Status::Success;
    for result in &results {
        if result.bad_input.is_some() {
            status = Status::BadInput;
        } else if result.errors() > 0 && status == Status::Success {
            status = Status::Failed;
        }
    }
    let mut out = std::io::stdout().lock();
    let text = match setup.args.format {
        Format::Human => {
            let mut err = std::io::stderr().lock();
            let (diagnostics, summary) = human(&results);
            let _ = err.write_all(diagnostics.as_bytes());
            summary
        }
        Format::Json => format!("{:#}\n", json_document(&results)),
        Format::Junit => super::check_formats::junit(&results),
        Format::Sarif => format!("{:#}\n", super::check_formats::sarif(&results)),
    };
    // A closed stdout (`rpl check ... | head`) is not an error of the check.
    let _ = out.write_all(text.as_bytes());
    status
}

/// The cell of `file` (`cell::resolve_program_cell`: its sibling `NAME.cell.toml`, else
/// `--cell`, else `empty`), with where it came from.
fn cell_for(setup: &Setup, file: &Path) -> Result<(Cell, CellChoice), String> {
    resolve_program_cell(Some(file), setup.args.cell.as_deref())
        .map_err(|err| crate::diagnostic::render_plain(&err))
}

/// Coverage across a module set: a file's statements that another file's dry run executed
/// (a setup module's helpers that only the main module calls) are not reported never executed.
fn shared_coverage(setup: &Setup, results: &mut [FileResult]) {
    if setup.modules.len() < 2 {
        return;
    }
    let code = "rpl::dryrun::never_executed";
    for i in 0..results.len() {
        let Some(Some(module)) = setup.modules.get(i) else {
            continue;
        };
        let mut others: BTreeSet<u32> = BTreeSet::new();
        for (j, other) in results.iter().enumerate() {
            if j != i {
                for report in &other.programs {
                    if let Some(lines) = report.other_lines.get(&module.name) {
                        others.extend(lines);
                    }
                }
            }
        }
        let result = &mut results[i];
        let Some(report) = result.programs.first() else {
            continue;
        };
        if others.is_empty() || report.uncovered.is_empty() {
            continue;
        }
        let statements = Statements::of(&module.module, &module.source);
        let uncovered = |line: u32| {
            report
                .uncovered
                .iter()
                .any(|r| (r.first..=r.last).contains(&line))
        };
        let executed: BTreeSet<u32> = statements
            .lines()
            .filter(|&line| !uncovered(line) || others.contains(&line))
            .collect();
        let ranges = statements.uncovered(&executed);
        result.findings.retain(|f| f.code != code);
        let source = result.source.clone();
        let index = LineIndex::new(&source);
        let mut problems = Vec::new();
        let mut kept = Vec::new();
        for (program, range, span) in ranges {
            kept.push(range);
            let problem = never_executed(program, range, span);
            let render = result.render(setup.color);
            let finding = Finding::from_problem(
                &result.name,
                &source,
                &index,
                &problem,
                Origin::DryRun,
                render,
            );
            result.findings.push(finding);
            problems.push(problem);
        }
        let report = &mut result.programs[0];
        report.problems.retain(|p| p.code != code);
        report.uncovered = kept;
        report.problems.extend(problems);
    }
}

/// The programs every file defines (for the static checks) and, for several files, every
/// file's module (for the dry runs), from each file's one parse.
fn memory_modules(
    files: &[PathBuf],
    inputs: &[Input],
) -> (External, Vec<Option<Arc<OtherModule>>>) {
    let mut external = External::default();
    let mut modules = Vec::new();
    for (path, input) in files.iter().zip(inputs) {
        if let Ok((_, parse)) = input {
            external.add_module(&parse.module);
        }
        if files.len() < 2 {
            continue;
        }
        let module = input.as_ref().ok().map(|(source, parse)| {
            Arc::new(OtherModule {
                module: parse.module.clone(),
                source: source.clone(),
                name: path.display().to_string(),
                diagnostics: parse.diagnostics.clone(),
            })
        });
        modules.push(module);
    }
    (external, modules)
}

fn check_file(setup: &Setup, file_index: usize, path: &Path, input: &Input) -> FileResult {
    let name = path.display().to_string();
    let mut result = FileResult::new(&name);
    let (source, parse) = match input {
        Ok((source, parse)) => (source.clone(), parse),
        Err(err) => {
            result.bad_input = Some(crate::diagnostic::render_plain(err));
            return result;
        }
    };
    let color = setup.color;
    let index = LineIndex::new(&source);
    for diagnostic in &parse.diagnostics {
        let render = result.render(color);
        result.push(Finding::from_syntax(
            &name, &source, &index, diagnostic, render,
        ));
    }
    if setup.args.syntax_only {
        result.stage = "syntax";
        result.source = source.clone();
        return result;
    }
    let checks = super::check_static::checks(parse, &setup.external);
    for diagnostic in &checks {
        let render = result.render(color);
        result.push(Finding::from_static(
            &name, &source, &index, diagnostic, render,
        ));
    }
    result.stage = "static checks";
    if setup.args.no_run {
        result.source = source.clone();
        return result;
    }
    let module = &parse.module;
    let programs: Vec<String> = module
        .items
        .iter()
        .filter_map(|item| match item {
            crate::ast::Item::Program(p) => Some(p.name.text.clone()),
            _ => None,
        })
        .collect();
    let program = match &setup.args.program {
        Some(wanted) => match programs.iter().find(|p| p.eq_ignore_ascii_case(wanted)) {
            Some(p) => p.clone(),
            None => {
                result.push(Finding::file_error(
                    &name,
                    "rpl::dryrun::no_program",
                    format!("{name} has no program {wanted}"),
                    format!("its programs: {}", list_or_none(&programs)),
                ));
                result.source = source.clone();
                return result;
            }
        },
        None => match programs.first() {
            Some(p) => p.clone(),
            None => {
                result
                    .notes
                    .push("no dry run: the file has no program".into());
                result.source = source.clone();
                return result;
            }
        },
    };
    let (cell, choice) = match cell_for(setup, path) {
        Ok(found) => found,
        Err(err) => {
            result.bad_input = Some(err);
            result.source = source.clone();
            return result;
        }
    };
    result.notes.extend(choice.ignored_flag_note());
    // A file with syntax errors is dry-run as `rpl run` loads it (V+'s LOAD): its programs
    // with errors are not executable, a second definition is not loaded. The syntax errors
    // still fail the check.
    if parse.has_errors() {
        result.notes.push(
            "dry run of what `rpl run` loads (as V+'s LOAD): a program with a syntax error is not executable, a second definition is not loaded"
                .into(),
        );
    }
    result.cell = choice.to_string();
    result.stage = "dry run";
    // The other files' modules share the program memory, as `rpl run a.v2 b.v2` loads them.
    let other_modules = setup
        .modules
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != file_index)
        .filter_map(|(_, m)| m.clone())
        .collect();
    let options = Options {
        program: Some(program),
        step_budget: setup.args.steps,
        other_modules,
        syntax_errors: parse
            .diagnostics
            .iter()
            .filter(|d| d.is_error())
            .cloned()
            .collect(),
        ..Options::default()
    };
    let report = crate::dryrun::run(module, &source, &name, &setup.robot, &cell, &options);
    // A runtime error the static checks already reported at the same line is theirs.
    let static_lines: Vec<u32> = result
        .findings
        .iter()
        .filter(|f| f.severity == Severity::Error)
        .map(|f| f.line as u32)
        .collect();
    for problem in &report.problems {
        if problem.code.starts_with("rpl::runtime::") && static_lines.contains(&problem.line) {
            continue;
        }
        let render = result.render(color);
        result.push(Finding::from_problem(
            &name,
            &source,
            &index,
            problem,
            Origin::DryRun,
            render,
        ));
    }
    if let Some(perturbation) = &setup.perturbation {
        let robustness = run_perturbed(
            module,
            &source,
            &name,
            &setup.robot,
            &cell,
            &options,
            perturbation,
            setup.args.samples as usize,
        );
        let render = result.render(color);
        for finding in
            super::check_output::robustness_findings(&name, &source, &index, &robustness, render)
        {
            result.push(finding);
        }
        result.robustness = Some(robustness);
    }
    if setup.args.configs.is_some() {
        result.configs = Some(try_all(
            module,
            &source,
            &name,
            &setup.robot,
            &cell,
            &options,
        ));
    }
    result.programs.push(report);
    result.source = source.clone();
    result
}

fn list_or_none(names: &[String]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}
