//! Errors of monitor commands. A failed command never ends the session: it prints its
//! diagnostic and the monitor goes on.

use miette::Diagnostic;
use thiserror::Error;

/// What a monitor command could not do.
#[derive(Debug, Clone, PartialEq, Error, Diagnostic)]
pub enum MonitorError {
    /// The first word is neither a command nor a statement.
    #[error("*Unknown command* `{word}`")]
    #[diagnostic(
        code(rpl::monitor::unknown_command),
        help("type HELP for the list of commands; any statement also runs at once")
    )]
    UnknownCommand {
        /// The word typed.
        word: String,
    },
    /// An abbreviation that fits several commands.
    #[error("*Ambiguous command* `{word}`: could be {candidates}")]
    #[diagnostic(
        code(rpl::monitor::ambiguous),
        help("type more letters of the command")
    )]
    Ambiguous {
        /// The abbreviation typed.
        word: String,
        /// The commands it fits, comma separated.
        candidates: String,
    },
    /// A command's operands are wrong.
    #[error("*Invalid argument* to {command}: {reason}")]
    #[diagnostic(code(rpl::monitor::bad_argument), help("usage: {usage}"))]
    BadArgument {
        /// The command.
        command: &'static str,
        /// What is wrong.
        reason: String,
        /// Its usage line.
        usage: &'static str,
    },
    /// No program of that name is loaded.
    #[error("*Undefined program* `{name}`")]
    #[diagnostic(
        code(rpl::monitor::undefined_program),
        help("LISTP lists the loaded programs; enter one with .PROGRAM or LOAD a file")
    )]
    UndefinedProgram {
        /// The name.
        name: String,
    },
    /// No variable of that name.
    #[error("*Undefined value* `{name}`")]
    #[diagnostic(
        code(rpl::monitor::undefined_value),
        help("LISTL, LISTR and LISTS list the defined variables")
    )]
    UndefinedValue {
        /// The name.
        name: String,
    },
    /// The command needs a stopped (paused or failed) program.
    #[error("*No program to {command}*")]
    #[diagnostic(
        code(rpl::monitor::nothing_to_continue),
        help(
            "{command} continues a program stopped by PAUSE, XSTEP, SSTEP, PANIC or an error; EXECUTE starts one"
        )
    )]
    NothingToContinue {
        /// The command.
        command: &'static str,
    },
    /// The command is not allowed while a program executes (the `*` prompt).
    #[error("*Program active*: {command} is not allowed while a program is executing or stopped")]
    #[diagnostic(
        code(rpl::monitor::busy),
        help("wait for the program to finish, or ABORT it")
    )]
    Busy {
        /// The command.
        command: &'static str,
    },
    /// A motion was asked for with power off.
    #[error("*Robot power off*")]
    #[diagnostic(
        code(rpl::monitor::power_off),
        help("ENABLE POWER, then try again (RETRY re-runs the statement)")
    )]
    PowerOff,
    /// A file could not be read or written.
    #[error("*Cannot {action} {path}*: {message}")]
    #[diagnostic(code(rpl::monitor::file), help("check the path and its permissions"))]
    File {
        /// "read" or "write".
        action: &'static str,
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
    /// A file or program entry with syntax errors (the errors are printed before this): its
    /// programs with errors are kept as not executable, the rest is loaded (V+ LOAD).
    #[error("*Program not executable*: {what}: {count} syntax error{plural}{programs}")]
    #[diagnostic(
        code(rpl::monitor::not_executable),
        help(
            "fix the errors shown above and enter or LOAD the program again; until then EXECUTE or CALL of it stops with rpl::runtime::not_executable, and the rest of the file is loaded"
        )
    )]
    NotExecutable {
        /// What was being loaded.
        what: String,
        /// How many errors.
        count: usize,
        /// "s" or "".
        plural: &'static str,
        /// " in a, b" naming the programs kept as not executable, or "".
        programs: String,
    },
    /// No help for a topic.
    #[error("*No help for* `{topic}`")]
    #[diagnostic(
        code(rpl::monitor::no_help),
        help("HELP alone lists every command and statement")
    )]
    NoHelp {
        /// The topic asked for.
        topic: String,
    },
}
