//! HELP: an entry for every monitor command and every statement keyword (spec section 3).
//! A unit test checks the table against the lexer's keyword table.

use crate::monitor::command::COMMANDS;

/// Every statement keyword: its usage and what it does.
pub const STATEMENTS: &[(&str, &str, &str)] = &[
    (
        "MOVE",
        "MOVE loc [UNTIL cond]",
        "joint-interpolated move; all joints start and stop together",
    ),
    (
        "MOVES",
        "MOVES loc [UNTIL cond]",
        "straight-line move of the tool point, orientation slerped",
    ),
    (
        "MOVEC",
        "MOVEC via, loc",
        "circular arc from here through via to loc",
    ),
    (
        "APPRO",
        "APPRO loc, d",
        "joint move to loc offset d mm back along its tool Z",
    ),
    ("APPROS", "APPROS loc, d", "straight-line APPRO"),
    (
        "DEPART",
        "DEPART d",
        "joint move d mm back along the current tool Z",
    ),
    ("DEPARTS", "DEPARTS d", "straight-line DEPART"),
    (
        "DRAW",
        "DRAW dx, dy, dz",
        "straight-line relative move along the world axes",
    ),
    (
        "TDRAW",
        "TDRAW dx, dy, dz",
        "straight-line relative move along the tool axes",
    ),
    (
        "DRIVE",
        "DRIVE j, change, speed%",
        "move one joint by change (deg or mm)",
    ),
    ("READY", "READY", "move to the robot's ready pose"),
    (
        "BREAK",
        "BREAK",
        "wait until the motion in progress has finished (no blend into the next)",
    ),
    ("DELAY", "DELAY s", "wait s seconds (simulated)"),
    (
        "SPEED",
        "SPEED n [, r] [MMPS] [ALWAYS]",
        "program speed: percent of nominal or mm/s; without ALWAYS the next motion only",
    ),
    (
        "ACCEL",
        "ACCEL a [, d]",
        "acceleration and deceleration, percent",
    ),
    (
        "LEFTY",
        "LEFTY",
        "left-arm configuration for the next joint move",
    ),
    (
        "RIGHTY",
        "RIGHTY",
        "right-arm configuration for the next joint move",
    ),
    (
        "ABOVE",
        "ABOVE",
        "elbow-up configuration for the next joint move",
    ),
    (
        "BELOW",
        "BELOW",
        "elbow-down configuration for the next joint move",
    ),
    ("FLIP", "FLIP", "wrist flipped for the next joint move"),
    (
        "NOFLIP",
        "NOFLIP",
        "wrist not flipped for the next joint move",
    ),
    ("TOOL", "TOOL loc", "set the tool transformation"),
    (
        "BASE",
        "BASE dx, dy, dz, rz | BASE loc",
        "set the robot base transformation",
    ),
    (
        "COARSE",
        "COARSE [percent] [ALWAYS]",
        "coarse settling tolerance where the arm stops; without ALWAYS the next motion only",
    ),
    (
        "FINE",
        "FINE [percent] [ALWAYS]",
        "fine settling tolerance where the arm stops (the default)",
    ),
    (
        "CPON",
        "CPON [ALWAYS]",
        "the next motion (ALWAYS: every one) may blend into the one after it",
    ),
    (
        "CPOFF",
        "CPOFF [ALWAYS]",
        "wait for the arm; the next motion (ALWAYS: every one) ends at rest",
    ),
    (
        "NULL",
        "NULL [ALWAYS]",
        "a motion that ends at rest waits for the servos to settle (the default)",
    ),
    (
        "NONULL",
        "NONULL [ALWAYS]",
        "a motion that ends at rest does not wait for the servos to settle",
    ),
    (
        "ENABLE",
        "ENABLE switch, ...",
        "turn V+ system switches on (CP: continuous-path blending, on by default)",
    ),
    (
        "DISABLE",
        "DISABLE switch, ...",
        "turn V+ system switches off (without CP every motion ends at rest)",
    ),
    (
        "BRAKE",
        "BRAKE",
        "stop the motion in progress on its path now (the program goes on)",
    ),
    (
        "OPEN",
        "OPEN [w]",
        "open the jaws when the next motion starts",
    ),
    (
        "CLOSE",
        "CLOSE [w]",
        "close the jaws when the next motion starts",
    ),
    (
        "OPENI",
        "OPENI [w]",
        "open the jaws now, after the current motion",
    ),
    (
        "CLOSEI",
        "CLOSEI [w]",
        "close the jaws now, after the current motion",
    ),
    (
        "RELAX",
        "RELAX",
        "relax the jaws when the next motion starts",
    ),
    ("RELAXI", "RELAXI", "relax the jaws now"),
    (
        "GRASP",
        "GRASP d [, label]",
        "close now; jaws closing below d mm means nothing caught: go to label or fail",
    ),
    (
        "SIGNAL",
        "SIGNAL n, -m, ...",
        "switch outputs (or soft signals) on, negative numbers off",
    ),
    ("WAIT", "WAIT cond", "wait until cond holds"),
    (
        "REACT",
        "REACT sig, prog [, pri]",
        "call prog when the signal changes, after the current statement",
    ),
    (
        "REACTI",
        "REACTI sig, prog [, pri]",
        "stop the arm at once and call prog when the signal changes",
    ),
    ("IGNORE", "IGNORE sig", "disarm a REACT/REACTI"),
    (
        "REACTE",
        "REACTE prog",
        "error trap: call prog when a runtime error happens",
    ),
    (
        "LOCK",
        "LOCK pri",
        "set the program priority (reactions of lower priority wait)",
    ),
    (
        "IF",
        "IF c THEN ... [ELSE ...] END | IF c THEN label",
        "conditional",
    ),
    ("ELSE", "ELSE", "the other branch of IF"),
    ("END", "END", "ends IF, WHILE, FOR and CASE blocks"),
    ("WHILE", "WHILE c DO ... END", "loop while c holds"),
    (
        "DO",
        "DO ... UNTIL c",
        "loop until c holds (at the monitor, `DO statement` runs one statement)",
    ),
    (
        "UNTIL",
        "UNTIL c",
        "ends a DO loop; after a motion, ends it when c holds",
    ),
    ("FOR", "FOR i = a TO b [STEP s] ... END", "counted loop"),
    (
        "CASE",
        "CASE e OF VALUE v1, v2: ... ANY ... END",
        "choose a branch by value",
    ),
    ("VALUE", "VALUE v1, v2:", "a branch of CASE"),
    (
        "ANY",
        "ANY",
        "the branch of CASE taken when no VALUE matches",
    ),
    ("GOTO", "GOTO label", "jump to a step label"),
    (
        "CALL",
        "CALL prog(args)",
        "call a program; a bare variable is passed by reference",
    ),
    ("RETURN", "RETURN", "leave the current program"),
    (
        "TYPE",
        "TYPE items",
        "print text and values; formats /Fw.d /Ew.d /Gw.d /Iw /Hw /Ow /D, /Xn spaces, /Cn lines, /S no line break",
    ),
    (
        "PROMPT",
        "PROMPT \"text\", var",
        "print text and read a value",
    ),
    ("PAUSE", "PAUSE", "stop the program; PROCEED continues"),
    ("HALT", "HALT", "end the program"),
    ("STOP", "STOP", "end this cycle of the program"),
    (
        "FAIL",
        "FAIL \"message\"",
        "end the program with an error at this line (REACTE can trap it)",
    ),
    (
        "AUTO",
        "AUTO [REAL|LOC|DOUBLE] names",
        "declare variables local to this call",
    ),
    (
        "LOCAL",
        "LOCAL [REAL|LOC|DOUBLE] names",
        "declare variables local to the program",
    ),
    (
        "GLOBAL",
        "GLOBAL [REAL|LOC|DOUBLE] names",
        "declare global variables",
    ),
    ("SET", "SET loc = e", "assign a location"),
    (
        "HERE",
        "HERE loc | HERE #loc",
        "store the current pose (or joints)",
    ),
    ("POINT", "POINT a = b", "set location a to b"),
    (
        "DECOMPOSE",
        "DECOMPOSE arr[] = loc",
        "joints of a # point, or x y z yaw pitch roll, into an array",
    ),
];

/// The overview: every command, then every statement keyword.
pub fn overview() -> String {
    let mut text = String::from("Monitor commands (any unique prefix works: EX = EXECUTE):\n");
    for (_, _, usage, summary) in COMMANDS {
        text.push_str(&format!("  {usage:<34} {summary}\n"));
    }
    text.push_str("Statements (typed at the prompt they run at once):\n");
    let words: Vec<&str> = STATEMENTS.iter().map(|(w, ..)| *w).collect();
    for chunk in words.chunks(10) {
        text.push_str("  ");
        text.push_str(&chunk.join(" "));
        text.push('\n');
    }
    text.push_str("HELP topic explains one of them.\n");
    text
}

/// The entry for `topic` (a command, a command prefix or a statement keyword, any case).
pub fn topic(topic: &str) -> Option<String> {
    let upper = topic.trim().to_ascii_uppercase();
    let mut text = String::new();
    let command = COMMANDS.iter().find(|(_, w, ..)| *w == upper).or_else(|| {
        let fits: Vec<_> = COMMANDS
            .iter()
            .filter(|(_, w, ..)| w.starts_with(&upper))
            .collect();
        (fits.len() == 1 && !upper.is_empty()).then(|| fits[0])
    });
    if let Some((_, word, usage, summary)) = command {
        text.push_str(&format!(
            "{word} (monitor command)\n  {usage}\n  {summary}\n"
        ));
    }
    if let Some((word, usage, summary)) = STATEMENTS.iter().find(|(w, ..)| *w == upper) {
        text.push_str(&format!("{word} (statement)\n  {usage}\n  {summary}\n"));
    }
    (!text.is_empty()).then_some(text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lexer::Kw;

    #[test]
    fn every_statement_keyword_and_command_has_an_entry() {
        for &kw in Kw::ALL {
            if kw.starts_statement() {
                assert!(
                    STATEMENTS.iter().any(|(w, ..)| *w == kw.as_str()),
                    "no help for {kw}"
                );
            }
        }
        for (_, word, ..) in COMMANDS {
            assert!(
                topic(word).is_some_and(|t| t.contains("monitor command")),
                "{word}"
            );
        }
        // No entry for a word that is not a statement keyword (or one of the V+ statements
        // that are names).
        for (word, ..) in STATEMENTS {
            assert!(
                Kw::from_word(word).is_some_and(Kw::starts_statement)
                    || crate::parser::MODE_STATEMENTS.contains(word)
                    || crate::parser::VPLUS_STATEMENTS.contains(word),
                "{word}"
            );
        }
        for word in crate::parser::MODE_STATEMENTS {
            assert!(
                STATEMENTS.iter().any(|(w, ..)| w == word),
                "no help for {word}"
            );
        }
    }
}
