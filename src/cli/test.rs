//! `rpl test [PATH...] [--bless] [--only NAME]`: golden-file regression tests of programs' traces
//! (see [`crate::golden`]). Prints a line per test and a final `N passed, M failed`.
//! Exit status 0 when every test passed (or was blessed), 1 on any failure, 2 for a bad
//! path, `--only` naming no test, no test found at all, or golden files that could not be
//! written (`--bless`: a test's two golden files are replaced together or not at all).

use std::io::Write;
use std::path::PathBuf;

use super::{Status, eprint_diagnostic};
use crate::golden::{RunOptions, run_tests};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Programs or directories to search for tests (default: the current directory)
    pub paths: Vec<PathBuf>,
    /// Write or update the golden files (NAME.golden.csv, NAME.golden.jsonl) instead of comparing
    #[arg(long)]
    pub bless: bool,
    /// Only the test of this name (a program file's stem); repeatable
    #[arg(long, value_name = "NAME")]
    pub only: Vec<String>,
    /// Steps a test's run may take before it is stopped as runaway (`rpl::runtime::step_budget`),
    /// for tests whose sidecar gives no `max_steps`
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub max_steps: Option<u64>,
}

pub fn run(args: Args) -> Status {
    let paths = if args.paths.is_empty() {
        vec![PathBuf::from(".")]
    } else {
        args.paths
    };
    let options = RunOptions {
        bless: args.bless,
        only: args.only,
        max_steps: args.max_steps,
    };
    let summary = match run_tests(&paths, &options) {
        Ok(summary) => summary,
        Err(err) => {
            eprint_diagnostic(&err);
            return Status::BadInput;
        }
    };
    if summary.results.is_empty() {
        let searched: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
        eprintln!(
            "rpl test: no tests under {} (a test is NAME.rpl with NAME.golden.csv or NAME.test.toml next to it)",
            searched.join(" ")
        );
        return Status::BadInput;
    }
    // A closed stdout (`rpl test | head`) ends the printing, not the run: the exit status still
    // tells the outcome.
    let mut out = std::io::stdout().lock();
    let _ = summary
        .results
        .iter()
        .try_for_each(|result| write!(out, "{result}"))
        .and_then(|()| writeln!(out, "{}", summary.totals()));
    if summary.not_written() > 0 {
        // A golden file that could not be written is an output error, not a failed test.
        Status::BadInput
    } else if summary.failed() > 0 {
        Status::Failed
    } else {
        Status::Success
    }
}
