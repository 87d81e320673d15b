//! Monitor command words and their V+ abbreviations: any command may be shortened to a prefix
//! that fits it alone (`EX` = EXECUTE, `EN PO` = ENABLE POWER). A line whose first word is a
//! statement keyword (`MOVE`, `TYPE`, ...) is a statement to run at once (V+ `DO`), except
//! `HERE`, `POINT` and `SPEED`, which are monitor commands with the statements' meaning
//! (`SPEED` at the monitor sets the monitor speed, as in V+).

use crate::monitor::error::MonitorError;

/// A monitor command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Command {
    Execute,
    Xstep,
    Sstep,
    Proceed,
    Retry,
    Abort,
    Panic,
    Here,
    Where,
    Point,
    Teach,
    Listl,
    Listp,
    Listr,
    Lists,
    Store,
    Load,
    Delete,
    Speed,
    Status,
    Enable,
    Disable,
    Help,
    Quit,
    Do,
}

/// Every command: its word, usage line and one-line summary (HELP and completion use these).
pub const COMMANDS: &[(Command, &str, &str, &str)] = &[
    (
        Command::Execute,
        "EXECUTE",
        "EXECUTE prog[(args)] [, cycles]",
        "run a program (cycles: how many times; -1 = until aborted)",
    ),
    (
        Command::Xstep,
        "XSTEP",
        "XSTEP [prog[(args)]]",
        "execute one statement of the stopped program (or start prog stopped at its first)",
    ),
    (
        Command::Sstep,
        "SSTEP",
        "SSTEP [prog[(args)]]",
        "like XSTEP, but a CALL runs whole (step over subroutines)",
    ),
    (
        Command::Proceed,
        "PROCEED",
        "PROCEED",
        "continue a paused program, or one stopped by an error from the next statement",
    ),
    (
        Command::Retry,
        "RETRY",
        "RETRY",
        "run the statement that failed again, then continue",
    ),
    (
        Command::Abort,
        "ABORT",
        "ABORT",
        "stop the program; the arm brakes to a stop within its limits",
    ),
    (
        Command::Panic,
        "PANIC",
        "PANIC",
        "stop the arm and the program at once",
    ),
    (
        Command::Here,
        "HERE",
        "HERE name | HERE #name",
        "store the current pose (or joints, for #name)",
    ),
    (
        Command::Where,
        "WHERE",
        "WHERE",
        "show the tool pose (X Y Z y p r), the hand and the joints",
    ),
    (
        Command::Point,
        "POINT",
        "POINT a = b",
        "set location a to location b",
    ),
    (
        Command::Teach,
        "TEACH",
        "TEACH name",
        "record successive points name[0], name[1], ... at each RECORD (empty line: done)",
    ),
    (
        Command::Listl,
        "LISTL",
        "LISTL [name, ...]",
        "list locations",
    ),
    (
        Command::Listp,
        "LISTP",
        "LISTP [prog, ...]",
        "list programs",
    ),
    (
        Command::Listr,
        "LISTR",
        "LISTR [name, ...]",
        "list real variables",
    ),
    (
        Command::Lists,
        "LISTS",
        "LISTS [$name, ...]",
        "list string variables",
    ),
    (
        Command::Store,
        "STORE",
        "STORE file [= prog, ...]",
        "write programs and all variables to a module file (atomically)",
    ),
    (
        Command::Load,
        "LOAD",
        "LOAD file",
        "load the programs and data sections of a module file",
    ),
    (
        Command::Delete,
        "DELETE",
        "DELETE name, ...",
        "delete programs or variables",
    ),
    (
        Command::Speed,
        "SPEED",
        "SPEED n",
        "set the monitor speed, percent (scales the program speed, the motion in progress too)",
    ),
    (
        Command::Status,
        "STATUS",
        "STATUS",
        "show the program's state, the monitor speed and the switches",
    ),
    (
        Command::Enable,
        "ENABLE",
        "ENABLE switch, ... (POWER, DRY.RUN, CP, MESSAGES, ...)",
        "turn a switch on",
    ),
    (
        Command::Disable,
        "DISABLE",
        "DISABLE switch, ... (POWER, DRY.RUN, CP, MESSAGES, ...)",
        "turn a switch off",
    ),
    (
        Command::Help,
        "HELP",
        "HELP [topic]",
        "list commands and statements, or explain one",
    ),
    (Command::Quit, "QUIT", "QUIT", "leave the monitor"),
    (
        Command::Do,
        "DO",
        "DO statement",
        "execute one statement now (DO may be left out)",
    ),
];

/// The switches of ENABLE and DISABLE: the V+ system switches (`sim::system::SWITCHES`).
pub fn switch_names() -> impl Iterator<Item = &'static str> {
    crate::sim::system::SWITCHES.iter().map(|info| info.name)
}

/// The word of a command.
pub fn word(command: Command) -> &'static str {
    COMMANDS
        .iter()
        .find(|(c, ..)| *c == command)
        .map_or("?", |(_, w, ..)| w)
}

/// The usage line of a command.
pub fn usage(command: Command) -> &'static str {
    COMMANDS
        .iter()
        .find(|(c, ..)| *c == command)
        .map_or("?", |(_, _, u, _)| u)
}

/// How a line's first word reads.
#[derive(Debug, Clone, PartialEq)]
pub enum Resolved {
    /// A monitor command.
    Command(Command),
    /// Not a command: the line is a statement.
    Statement,
}

/// Resolves the first word of a line (any case). An exact command word wins; then a statement
/// keyword makes the line a statement; then a prefix fitting exactly one command.
pub fn resolve(first_word: &str) -> Result<Resolved, MonitorError> {
    let upper = first_word.to_ascii_uppercase();
    if let Some((command, ..)) = COMMANDS.iter().find(|(_, w, ..)| *w == upper) {
        return Ok(Resolved::Command(*command));
    }
    if crate::lexer::Kw::from_word(first_word).is_some() || first_word.contains(['=', '[', '(']) {
        return Ok(Resolved::Statement);
    }
    let fits: Vec<&(Command, &str, &str, &str)> = COMMANDS
        .iter()
        .filter(|(_, w, ..)| w.starts_with(&upper))
        .collect();
    match fits.as_slice() {
        [] => Ok(Resolved::Statement),
        [(command, ..)] => Ok(Resolved::Command(*command)),
        many => Err(MonitorError::Ambiguous {
            word: first_word.to_string(),
            candidates: many
                .iter()
                .map(|(_, w, ..)| *w)
                .collect::<Vec<_>>()
                .join(", "),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn abbreviations_resolve_to_the_one_command_they_fit() {
        assert_eq!(resolve("ex"), Ok(Resolved::Command(Command::Execute)));
        assert_eq!(resolve("EN"), Ok(Resolved::Command(Command::Enable)));
        assert_eq!(resolve("xs"), Ok(Resolved::Command(Command::Xstep)));
        assert_eq!(resolve("LISTP"), Ok(Resolved::Command(Command::Listp)));
    }

    #[test]
    fn statements_and_ambiguous_prefixes() {
        assert_eq!(resolve("MOVE"), Ok(Resolved::Statement));
        // Not a command prefix: a statement (the parser reports unknown words).
        assert_eq!(resolve("zz"), Ok(Resolved::Statement));
        assert_eq!(resolve("x"), Ok(Resolved::Command(Command::Xstep)));
        assert_eq!(resolve("SET"), Ok(Resolved::Statement));
        assert!(matches!(resolve("S"), Err(MonitorError::Ambiguous { .. })));
        assert!(matches!(
            resolve("LIST"),
            Err(MonitorError::Ambiguous { .. })
        ));
    }
}
