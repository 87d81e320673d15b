//! V+ programs, one per feature of issue 20, under `tests/vplus/features/`: each runs and its
//! TYPE output is compared with its `; expect: text` comments in order (as
//! `tests/run_programs.rs` does), and its load-time diagnostics with its `; expect warning:
//! code` comments.
//!
//! Comments a file may carry:
//! - `; robot: NAME` — the robot (default `puma560`);
//! - `; cell: FILE` — a cell file next to the program (default: no cell);
//! - `; program: NAME` — the program started (default: the first);
//! - `; input: text` — the answers PROMPT reads, in order;
//! - `; expect: text` — the TYPE lines, in order;
//! - `; expect error: rpl::runtime::code` and `; expect error line: n` — the run ends with that
//!   error (else it must end normally);
//! - `; expect warning: rpl::syntax::code` — every such code appears among the warnings, and
//!   no other code does; a file without one must load without any diagnostic;
//! - `; expect time: seconds` — the simulated time at the end (to the control period).

use std::path::Path;

use rpl::interp::{BufferHost, EngineOptions, RunOutcome, load};
use rpl::robot::load_robot;

#[derive(Default)]
struct Expectations {
    robot: Option<String>,
    cell: Option<String>,
    program: Option<String>,
    lines: Vec<String>,
    error: Option<String>,
    error_line: Option<u32>,
    inputs: Vec<String>,
    warnings: Vec<String>,
    time: Option<f64>,
}

fn expectations(source: &str) -> Expectations {
    let mut e = Expectations::default();
    for line in source.lines() {
        let Some(at) = line.find(';') else { continue };
        let comment = line[at + 1..].trim_start();
        let after = |key: &str| comment.find(key).map(|i| &comment[i + key.len()..]);
        if let Some(text) = after("expect error line:") {
            e.error_line = Some(text.trim().parse().expect("a line number"));
        } else if let Some(text) = after("expect error:") {
            e.error = Some(text.trim().to_string());
        } else if let Some(text) = after("expect warning:") {
            e.warnings.push(text.trim().to_string());
        } else if let Some(text) = after("expect time:") {
            e.time = Some(text.trim().parse().expect("seconds"));
        } else if let Some(text) = after("expect:") {
            e.lines
                .push(text.strip_prefix(' ').unwrap_or(text).to_string());
        } else if let Some(text) = comment.strip_prefix("input:") {
            e.inputs.push(text.trim().to_string());
        } else if let Some(text) = comment.strip_prefix("robot:") {
            e.robot = Some(text.trim().to_string());
        } else if let Some(text) = comment.strip_prefix("cell:") {
            e.cell = Some(text.trim().to_string());
        } else if let Some(text) = comment.strip_prefix("program:") {
            e.program = Some(text.trim().to_string());
        }
    }
    e
}

fn run_file(path: &Path) -> Result<(), String> {
    let source = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    let expected = expectations(&source);
    let robot =
        load_robot(expected.robot.as_deref().unwrap_or("puma560")).map_err(|e| e.to_string())?;
    let (mut engine, parse) = load(&source, &name, robot, EngineOptions::default())
        .map_err(|parse| format!("syntax errors: {:?}", parse.diagnostics))?;
    let mut codes: Vec<String> = parse
        .diagnostics
        .iter()
        .map(|d| d.code.as_str().to_string())
        .collect();
    codes.sort();
    codes.dedup();
    let mut wanted = expected.warnings.clone();
    wanted.sort();
    wanted.dedup();
    if codes != wanted {
        return Err(format!(
            "diagnostics differ\n  expected: {wanted:?}\n  actual:   {codes:?}\n  {:?}",
            parse.diagnostics
        ));
    }
    if let Some(cell) = &expected.cell {
        let path = path.with_file_name(cell);
        let cell = rpl::cell::load_cell(path.to_str().unwrap()).map_err(|e| e.to_string())?;
        engine.controller_mut().set_cell(cell);
    }
    let mut host = BufferHost::with_inputs(expected.inputs.clone());
    engine
        .start(expected.program.as_deref(), Vec::new())
        .map_err(|e| e.to_string())?;
    let outcome = loop {
        match engine.run_to_end(&mut host, 5_000_000) {
            RunOutcome::Paused { .. } => engine.resume(),
            other => break other,
        }
    };
    if host.lines != expected.lines {
        return Err(format!(
            "TYPE output differs\n  expected: {:?}\n  actual:   {:?}\n  the run: {outcome:?}",
            expected.lines, host.lines
        ));
    }
    if let Some(time) = expected.time {
        let now = engine.controller().time();
        if (now - time).abs() > engine.controller().dt() / 2.0 {
            return Err(format!(
                "expected the run to end at {time} s, it ended at {now} s"
            ));
        }
    }
    match (outcome, &expected.error) {
        (RunOutcome::Error(err), Some(code)) => {
            if &err.code_str() != code {
                return Err(format!(
                    "expected error {code}, got {} ({err})",
                    err.code_str()
                ));
            }
            if let Some(line) = expected.error_line
                && err.line != line
            {
                return Err(format!(
                    "expected the error at line {line}, got line {}",
                    err.line
                ));
            }
            Ok(())
        }
        (RunOutcome::Error(err), None) => Err(format!(
            "unexpected error {}: {err} at line {}",
            err.code_str(),
            err.line
        )),
        (other, Some(code)) => Err(format!("expected error {code}, the run ended {other:?}")),
        (_, None) => Ok(()),
    }
}

#[test]
fn every_feature_program_behaves_as_its_comments_say() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vplus/features");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("tests/vplus/features")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "v2"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no feature programs");
    let failures: Vec<String> = files
        .iter()
        .filter_map(|path| {
            run_file(path)
                .err()
                .map(|why| format!("{}: {why}", path.display()))
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
