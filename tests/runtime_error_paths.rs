//! Every runtime error a program can cause, rendered through each path a user sees it on:
//! `rpl run` (the diagnostic on stderr), its events file (the JSON `error` event) and the
//! monitor (`rpl repl`: EXECUTE of the program, and the statement typed as `DO`). Each must
//! name its code, show its own source excerpt with the statement that caused it, arrive with
//! that statement (never with the next command), and never render miette's "Failed to read
//! contents for label" line.
//!
//! A coverage test lists the runtime and motion codes of the source and requires each to be a
//! case here or to be named, with the reason, among those a program cannot cause.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// One error: its code, the body of `main` (the failing statement last), other programs of the
/// module, whether it needs the tower cell, the line a PROMPT gets on standard input, and the
/// text of the program's own cell file (written beside it when not empty).
struct Case {
    code: &'static str,
    body: &'static [&'static str],
    more: &'static str,
    tower: bool,
    answer: &'static str,
    cell_file: &'static str,
    /// The monitor's own code when it refuses the typed statement before running it (V+'s
    /// monitor checks the power before a motion command), else empty.
    monitor_refuses: &'static str,
}

const fn case(code: &'static str, body: &'static [&'static str]) -> Case {
    Case {
        code,
        body,
        more: "",
        tower: false,
        answer: "",
        cell_file: "",
        monitor_refuses: "",
    }
}

const CASES: &[Case] = &[
    case("rpl::runtime::fail", &["FAIL \"stop here\""]),
    case("rpl::runtime::undefined_program", &["CALL nosuch()"]),
    case("rpl::runtime::undefined_label", &["GOTO 99"]),
    Case {
        more: ".PROGRAM sub(a)\n    TYPE a\n.END\n",
        ..case("rpl::runtime::argument_count", &["CALL sub(1, 2)"])
    },
    Case {
        more: ".PROGRAM sub(b)\n    TYPE b\n.END\n",
        ..case("rpl::runtime::array_mismatch", &["a[1] = 1", "CALL sub(a)"])
    },
    case("rpl::runtime::recursion_depth", &["CALL main()"]),
    case("rpl::runtime::bad_signal", &["SIGNAL 1001"]),
    case("rpl::runtime::grasp_failed", &["GRASP 10"]),
    Case {
        tower: true,
        ..case(
            "rpl::runtime::collision",
            &["MOVE TRANS(550, 0, 300, 0, 180, 0)"],
        )
    },
    case("rpl::runtime::no_input", &["PROMPT \"how many? \", n"]),
    Case {
        answer: "three\n",
        ..case("rpl::runtime::bad_input", &["PROMPT \"how many? \", n"])
    },
    case("rpl::runtime::bad_operand", &["DRIVE 9, 10, 50"]),
    case("rpl::runtime::type_mismatch", &["$s = \"a\"", "x = 3 + $s"]),
    case("rpl::runtime::division_by_zero", &["n = 0", "x = 1 / n"]),
    case("rpl::runtime::undefined_value", &["x = y + 1"]),
    case("rpl::runtime::bad_argument", &["x = SQRT(-1)"]),
    case("rpl::runtime::arity", &["x = SIN(1, 2)"]),
    case("rpl::runtime::bad_index", &["a[-1] = 2"]),
    case(
        "rpl::runtime::subscript_count",
        &["a[1] = 1", "x = a[1, 2]"],
    ),
    case(
        "rpl::runtime::illegal_configuration_change",
        &[
            "MOVE TRANS(500, 0, 400, 0, 180, 0)",
            "LEFTY",
            "MOVES TRANS(500, 100, 400, 0, 180, 0)",
        ],
    ),
    case(
        "rpl::motion::joint_limit",
        &["MOVE #PPOINT(0, 90, -90, 0, 120, 0)"],
    ),
    case(
        "rpl::motion::unreachable",
        &["MOVE TRANS(2000, 0, 0, 0, 180, 0)"],
    ),
    case(
        "rpl::motion::collinear_arc",
        &[
            "MOVE TRANS(500, 0, 400, 0, 180, 0)",
            "MOVEC TRANS(500, 50, 400, 0, 180, 0), TRANS(500, 100, 400, 0, 180, 0)",
        ],
    ),
    case("rpl::motion::wrong_joint_count", &["MOVE #PPOINT(0, 1)"]),
    case("rpl::runtime::overflow", &["x = 10 ^ 400"]),
    case("rpl::runtime::string_overflow", &["$s = $ENCODE(/X200)"]),
    case(
        "rpl::motion::too_long",
        &[
            "MOVE TRANS(500, 0, 400, 0, 180, 0)",
            "SPEED 1E-4 MMPS",
            "MOVES TRANS(500, 100, 400, 0, 180, 0)",
        ],
    ),
    case("rpl::runtime::task", &["ABORT 99"]),
    case(
        "rpl::runtime::robot_not_attached",
        &["DETACH ()", "MOVE TRANS(500, 0, 400, 0, 180, 0)"],
    ),
    Case {
        monitor_refuses: "rpl::monitor::power_off",
        ..case(
            "rpl::runtime::power_off",
            &["DISABLE POWER", "MOVE TRANS(500, 0, 400, 0, 180, 0)"],
        )
    },
    Case {
        monitor_refuses: "rpl::monitor::power_off",
        ..case(
            "rpl::runtime::estop",
            &["ESTOP", "MOVE TRANS(500, 0, 400, 0, 180, 0)"],
        )
    },
    Case {
        cell_file: "[controller]\ncalibrated = false\n",
        ..case(
            "rpl::runtime::not_calibrated",
            &["MOVE TRANS(500, 0, 400, 0, 180, 0)"],
        )
    },
];

/// Codes of the source that no program of this test causes, and why.
const NOT_FROM_A_PROGRAM: &[(&str, &str)] = &[
    (
        "rpl::runtime::not_executable",
        "rpl run refuses a module with syntax errors before anything runs; the monitor's EXECUTE of such a program is its own error (tests/vplus_modules.rs)",
    ),
    (
        "rpl::runtime::step_budget",
        "50 million steps take about a minute in a debug build; its rendering goes through the same RuntimeError path (tests/interp_engine.rs)",
    ),
    (
        "rpl::runtime::aborted",
        "the monitor's ABORT ends a program without an error diagnostic",
    ),
    (
        "rpl::runtime::unsupported",
        "unsupported statements are refused by the parser first (rpl::syntax::unsupported_statement)",
    ),
    (
        "rpl::runtime::unknown_function",
        "unknown functions are refused by the parser first (rpl::syntax::unknown_function)",
    ),
    (
        "rpl::runtime::machine_state",
        "the machine functions check their arguments first (bad_argument); tests/values_machine.rs",
    ),
    (
        "rpl::motion::path_joint_limit",
        "planner-level: a straight line that leaves a limit mid-way; tests/trajectory_robots.rs",
    ),
    (
        "rpl::motion::singular",
        "planner-level: tests/trajectory_cartesian.rs and tests/trajectory_robots.rs",
    ),
    (
        "rpl::motion::configuration_change",
        "planner-level, with a solver that changes branch: tests/trajectory_cartesian.rs",
    ),
    (
        "rpl::motion::bad_setting",
        "SPEED and ACCEL operands are checked by the interpreter first (bad_operand)",
    ),
    (
        "rpl::motion::not_finite",
        "values are never NaN or infinite (the value layer refuses them)",
    ),
    (
        "rpl::motion::no_limit",
        "a loaded robot always has finite limits",
    ),
    (
        "rpl::motion::no_solver",
        "the interpreter always plans with the robot's IK",
    ),
    (
        "rpl::motion::bad_robot",
        "a loaded robot is within the file ranges; a model built in code beyond them: tests/bounds_motion.rs",
    ),
];

fn scratch_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-runtime-error-paths-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

impl Case {
    fn name(&self) -> &'static str {
        self.code.rsplit("::").next().unwrap()
    }

    fn source(&self) -> String {
        let mut text = String::from(".PROGRAM main()\n");
        for line in self.body {
            text.push_str(&format!("    {line}\n"));
        }
        text.push_str(".END\n");
        text.push_str(self.more);
        text
    }

    /// The failing statement and its line in the file (`.PROGRAM` is line 1).
    fn failing(&self) -> (&'static str, usize) {
        (self.body.last().unwrap(), self.body.len() + 1)
    }

    fn write(&self, dir: &Path) -> PathBuf {
        let path = dir.join(format!("{}.rpl", self.name()));
        std::fs::write(&path, self.source()).unwrap();
        if !self.cell_file.is_empty() {
            std::fs::write(
                dir.join(format!("{}.cell.toml", self.name())),
                self.cell_file,
            )
            .unwrap();
        }
        path
    }

    fn cell_args(&self) -> Vec<&'static str> {
        if self.tower {
            vec!["--cell", "tower"]
        } else {
            Vec::new()
        }
    }
}

fn rpl(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the rpl binary runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

/// A rendered diagnostic with the code, an excerpt line showing `statement`, and nothing that
/// failed to render.
fn assert_rendered(what: &str, text: &str, code: &str, statement: &str) {
    assert!(text.contains(code), "{what}: no {code} in\n{text}");
    assert!(
        !text.contains("Failed to read"),
        "{what}: a label failed to render:\n{text}"
    );
    let excerpt = text
        .lines()
        .any(|line| line.contains(" │ ") && line.trim_end().ends_with(statement));
    assert!(
        excerpt,
        "{what}: no source excerpt with `{statement}` in\n{text}"
    );
}

#[test]
fn every_case_through_rpl_run_and_its_events() {
    let dir = scratch_dir();
    for case in CASES {
        let file = case.write(&dir);
        let events = dir.join(format!("{}.jsonl", case.name()));
        let mut args = vec![
            "run",
            file.to_str().unwrap(),
            "--events",
            events.to_str().unwrap(),
        ];
        args.extend(case.cell_args());
        let out = rpl(&args, case.answer);
        let (statement, line) = case.failing();
        assert_eq!(out.status.code(), Some(1), "{}", case.code);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_rendered(
            &format!("rpl run, {}", case.code),
            &stderr,
            case.code,
            statement,
        );
        assert!(
            stderr.contains(&format!("{}.rpl:{line}:", case.name())),
            "{}: not located at line {line}:\n{stderr}",
            case.code
        );
        // The JSON path: one error event, with the code and the statement's line.
        let text = std::fs::read_to_string(&events).unwrap();
        let errors: Vec<serde_json::Value> = text
            .lines()
            .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
            .filter(|e| e["kind"] == "error")
            .collect();
        assert_eq!(errors.len(), 1, "{}: {text}", case.code);
        assert_eq!(errors[0]["code"], case.code, "{text}");
        assert_eq!(errors[0]["line"], line, "{}: {text}", case.code);
        let message = errors[0]["message"].as_str().unwrap();
        assert!(
            !message.is_empty() && stderr.contains(message.lines().next().unwrap()),
            "{}: the event's message is the diagnostic's: {message}",
            case.code
        );
    }
}

/// The text of a transcript between the echo of `command` and the next prompt.
fn answer_to<'t>(transcript: &'t str, command: &str) -> &'t str {
    let echo = format!(". {command}\n");
    let start = transcript
        .find(&echo)
        .unwrap_or_else(|| panic!("no `{command}` in\n{transcript}"))
        + echo.len();
    let rest = &transcript[start..];
    let end = if rest.starts_with(". ") {
        0
    } else {
        rest.find("\n. ").map_or(rest.len(), |i| i + 1)
    };
    &rest[..end]
}

#[test]
fn every_case_through_the_monitor() {
    let dir = scratch_dir();
    for case in CASES {
        let file = case.write(&dir);
        let (statement, _) = case.failing();
        let mut args = vec!["repl", file.to_str().unwrap()];
        args.extend(case.cell_args());
        // EXECUTE: the error comes with the EXECUTE, shown in the program memory; the command
        // after it reports nothing. (PROMPT would take the next line as its answer.)
        let after = if case.code == "rpl::runtime::no_input" {
            ""
        } else {
            "WHERE\n"
        };
        let out = rpl(&args, &format!("EXECUTE main\n{}{after}", case.answer));
        let transcript = String::from_utf8_lossy(&out.stdout);
        let answer = answer_to(&transcript, "EXECUTE main");
        assert_rendered(
            &format!("EXECUTE, {}", case.code),
            answer,
            case.code,
            statement,
        );
        if !after.is_empty() {
            let next = answer_to(&transcript, "WHERE");
            assert!(!next.contains("rpl::"), "{}: WHERE got\n{next}", case.code);
        }

        // DO: every statement of the body typed at the prompt; the error comes with the last,
        // shown in the typed line.
        let mut script = String::new();
        for line in case.body {
            script.push_str(&format!("DO {line}\n"));
        }
        // The failing statement is the last, so the PROMPT answer follows it.
        script.push_str(case.answer);
        script.push_str(after);
        let out = rpl(&args, &script);
        let transcript = String::from_utf8_lossy(&out.stdout);
        for line in &case.body[..case.body.len() - 1] {
            let answer = answer_to(&transcript, &format!("DO {line}"));
            assert!(
                !answer.contains("rpl::"),
                "{}: `{line}` got\n{answer}",
                case.code
            );
        }
        let answer = answer_to(&transcript, &format!("DO {statement}"));
        if !case.monitor_refuses.is_empty() {
            assert!(
                answer.contains(case.monitor_refuses) && !answer.contains("Failed to read"),
                "DO, {}: {answer}",
                case.code
            );
        } else {
            assert_rendered(&format!("DO, {}", case.code), answer, case.code, statement);
        }
        // Shown in the typed line, unless it happened inside a program the line called (or
        // the monitor refused the line itself).
        if case.code != "rpl::runtime::recursion_depth" && case.monitor_refuses.is_empty() {
            assert!(answer.contains("╭─[command:1:"), "{answer}");
        }
        if !after.is_empty() {
            let next = answer_to(&transcript, "WHERE");
            assert!(!next.contains("rpl::"), "{}: WHERE got\n{next}", case.code);
        }
    }
}

/// The codes `code(rpl::runtime::…)` and `code(rpl::motion::…)` declared in the source.
fn declared_codes() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut codes = Vec::new();
    for file in [
        "src/interp/runtime_error.rs",
        "src/interp/error.rs",
        "src/trajectory/error.rs",
        "src/sim/controller.rs",
    ] {
        let text = std::fs::read_to_string(root.join(file)).unwrap();
        for piece in text.split("code(").skip(1) {
            let code: String = piece
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == ':' || *c == '_')
                .collect();
            if code.starts_with("rpl::runtime::") || code.starts_with("rpl::motion::") {
                codes.push(code);
            }
        }
    }
    codes.sort();
    codes.dedup();
    codes
}

#[test]
fn every_runtime_and_motion_code_is_covered_or_explained() {
    let codes = declared_codes();
    assert!(codes.len() > 20, "{codes:?}");
    for code in &codes {
        let covered = CASES.iter().any(|c| c.code == code);
        let explained = NOT_FROM_A_PROGRAM.iter().any(|(c, _)| c == code);
        assert!(
            covered != explained,
            "{code}: covered {covered}, explained {explained}"
        );
    }
    for (code, _) in NOT_FROM_A_PROGRAM {
        assert!(codes.iter().any(|c| c == code), "{code} is not declared");
    }
}
