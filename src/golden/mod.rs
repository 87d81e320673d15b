//! Golden-file regression tests of robot programs (`rpl test`, issue 8).
//!
//! A test is a program `NAME.rpl` with a golden trace `NAME.golden.csv` next to it and, optionally,
//! golden events `NAME.golden.jsonl`, a sidecar `NAME.test.toml` ([`TestConfig`]: tolerances,
//! program, PROMPT answers, dt, robot, cell), a robot file `NAME.robot.toml` and a cell file
//! `NAME.cell.toml`. [`run_tests`] finds the tests under paths ([`discover`]), runs each program on
//! the simulated arm and compares its trace with the golden one numerically, column by column
//! ([`compare_traces`]), and its events line by line ([`compare_events`]); with `bless` it writes
//! the golden files instead (atomically, through [`crate::fsutil::write_atomic`]).

mod compare;
mod discover;
mod runner;
mod sidecar;

pub use compare::{
    Deviation, Divergence, Trace, TraceComparison, compare_events, compare_traces, is_joint_column,
};
pub use discover::{TestCase, discover, discover_new};
pub use runner::{
    Outcome, Partition, Recording, RunOptions, Summary, TestResult, record, run_test, run_tests,
};
pub use sidecar::{DEFAULT_TOLERANCE, TestConfig};

/// Errors of the golden-test layer that stop a whole `rpl test` (bad paths or files).
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum GoldenError {
    /// A path cannot be read.
    #[error("cannot read {path}: {reason}")]
    #[diagnostic(code(rpl::golden::read), help("check the path"))]
    Read { path: String, reason: String },
    /// A file given is not a program.
    #[error("{path} is not a program file (.rpl or .v2)")]
    #[diagnostic(
        code(rpl::golden::not_a_program),
        help("name a program NAME.rpl or a directory holding NAME.rpl + NAME.golden.csv")
    )]
    NotAProgram { path: String },
    /// A sidecar file does not parse or holds a bad value.
    #[error("bad test settings in {path}: {reason}")]
    #[diagnostic(
        code(rpl::golden::sidecar),
        help(
            "keys: tolerance, [tolerances] per column, program, inputs, dt, robot, cell; tolerances >= 0"
        )
    )]
    Sidecar { path: String, reason: String },
    /// A trace file is not a trace.
    #[error("{path} is not a trace: {reason}")]
    #[diagnostic(
        code(rpl::golden::trace),
        help("a trace is CSV: a header `t,j1,...` and one row of numbers per sample")
    )]
    Trace { path: String, reason: String },
    /// `--only` names no test that was found.
    #[error("no test named {names} under the given paths")]
    #[diagnostic(
        code(rpl::golden::no_such_test),
        help("a test's name is its program file's stem, e.g. `square` for square.rpl")
    )]
    NoSuchTest { names: String },
}
