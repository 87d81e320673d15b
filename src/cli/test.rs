//! `rpl test [PATH...] [--bless] [--only NAME] [--partition K/N] [--jobs N]`: golden-file
//! regression tests of programs' traces (see [`crate::golden`]), in parallel, one test per core.
//! Prints a line per test, in path order whatever the thread count, and a final
//! `N passed, M failed`.
//! Exit status 0 when every test passed (or was blessed), 1 on any failure, 2 for a bad
//! path, `--only` naming no test, or no test found at all.

use std::io::Write;
use std::path::PathBuf;

use super::{Status, eprint_diagnostic};
use crate::golden::{Partition, RunOptions, discover_new, run_tests};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Programs or directories to search for tests (default: the current directory)
    pub paths: Vec<PathBuf>,
    /// Write or update the golden files (NAME.golden.csv, NAME.golden.jsonl) instead of comparing;
    /// a directory's programs without golden files get their first ones
    #[arg(long)]
    pub bless: bool,
    /// Only the test of this name (a program file's stem); repeatable
    #[arg(long, value_name = "NAME")]
    pub only: Vec<String>,
    /// Only the K-th of N shares of the tests (1 <= K <= N), dealt round-robin in path order,
    /// to spread a suite over the machines of a CI matrix
    #[arg(long, value_name = "K/N")]
    pub partition: Option<Partition>,
    /// Tests to run at once (default: one per core)
    #[arg(long, short = 'j', value_name = "N")]
    pub jobs: Option<usize>,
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
        jobs: args.jobs,
        partition: args.partition,
    };
    let summary = match run_tests(&paths, &options) {
        Ok(summary) => summary,
        Err(err) => {
            eprint_diagnostic(&err);
            return Status::BadInput;
        }
    };
    if summary.results.is_empty()
        && summary.discovered > 0
        && let Some(partition) = options.partition
    {
        // A share of a small suite may be empty: nothing failed.
        println!(
            "0 passed, 0 failed (partition {partition} holds none of the {} tests)",
            summary.discovered
        );
        return Status::Success;
    }
    if summary.results.is_empty() {
        let searched: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
        let searched = searched.join(" ");
        eprintln!(
            "rpl test: no tests under {searched} (a test is NAME.rpl with NAME.golden.csv or NAME.test.toml next to it)"
        );
        // Programs that would be tests once blessed: say how to make them so.
        let new = discover_new(&paths).map_or(0, |cases| cases.len());
        if new > 0 {
            let (programs, their) = if new == 1 {
                ("1 program has", "its")
            } else {
                (&*format!("{new} programs have"), "their")
            };
            eprintln!(
                "rpl test: {programs} no golden trace yet; `rpl test {searched} --bless` writes {their} first golden files"
            );
        }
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
    if summary.failed() > 0 {
        Status::Failed
    } else {
        Status::Success
    }
}
