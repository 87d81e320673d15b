//! The `rpl` command line (spec section 6): a thin front-end that parses arguments, calls the
//! library and prints. Exit status: 0 success, 1 the program or check failed, 2 bad usage or
//! bad input file.

use std::io::IsTerminal;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod check;
mod check_formats;
mod check_output;
mod check_static;
mod eval;
mod fk;
mod fmt;
mod ik;
mod lsp;
pub mod output;
mod pendant;
mod pendant_terminal;
mod plot;
mod repl;
mod repl_terminal;
mod robots;
mod run;
mod test;

/// Exit status of a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The command did its job.
    Success = 0,
    /// The program or check failed.
    Failed = 1,
    /// Bad usage or a bad input file.
    BadInput = 2,
}

impl From<Status> for ExitCode {
    fn from(status: Status) -> Self {
        ExitCode::from(status as u8)
    }
}

#[derive(Debug, Parser)]
#[command(
    name = "rpl",
    version,
    about = "A VAL II / V+ style robot programming language with a simulated arm"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// List the built-in robots, or print one robot's DH table and limits
    Robots(robots::Args),
    /// Forward kinematics: the tool pose for given joint values
    Fk(fk::Args),
    /// Inverse kinematics: joint solutions for a tool pose
    Ik(ik::Args),
    /// Offline program test: syntax and static checks, then a dry run in the cell
    Check(check::Args),
    /// Rewrite a module in canonical layout (`--check`: only report whether it is)
    Fmt(fmt::Args),
    /// Run a program on the simulated arm
    Run(run::Args),
    /// Evaluate one expression and print its value
    Eval(eval::Args),
    /// The V+-style monitor; reads commands from stdin when it is not a terminal
    Repl(repl::Args),
    /// The teach pendant: jog, teach and run on the simulated arm (headless with --script)
    Pendant(pendant::Args),
    /// Golden-file regression tests of programs' traces
    Test(test::Args),
    /// Joint and tool-path plots of a trace (SVG or PNG)
    Plot(plot::Args),
    /// The language server for editors (Language Server Protocol on stdin/stdout)
    Lsp(lsp::Args),
}

/// Entry point of the binary.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => {
            let usage_error = err.use_stderr();
            // clap prints help and version on stdout and usage errors on stderr.
            let _ = err.print();
            return if usage_error {
                Status::BadInput
            } else {
                Status::Success
            }
            .into();
        }
    };
    let status = match cli.command {
        Command::Robots(args) => robots::run(args),
        Command::Fk(args) => fk::run(args),
        Command::Ik(args) => ik::run(args),
        Command::Check(args) => check::run(args),
        Command::Fmt(args) => fmt::run(args),
        Command::Run(args) => run::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Repl(args) => repl::run(args),
        Command::Pendant(args) => pendant::run(args),
        Command::Test(args) => test::run(args),
        Command::Plot(args) => plot::run(args),
        Command::Lsp(args) => lsp::run(args),
    };
    status.into()
}

/// Prints a diagnostic on stderr, in colour when stderr is a terminal.
pub fn eprint_diagnostic(diagnostic: &dyn miette::Diagnostic) {
    let color = std::io::stderr().is_terminal();
    eprint!(
        "{}",
        crate::diagnostic::render(diagnostic, color, crate::diagnostic::DEFAULT_WIDTH)
    );
}
