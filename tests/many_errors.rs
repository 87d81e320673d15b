//! A file with thousands of syntax errors (issue 22): `rpl run`, `rpl test` and the monitor's
//! LOAD render the first 100 in full and count the rest, as `rpl check` does, instead of
//! rendering every one against the whole source (quadratic: 20,000 errors took minutes).

use std::fs;
use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

fn rpl(args: &[&str], input: &str) -> Output {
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
        .write_all(input.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

const ERRORS: usize = 2_000;

/// A program with one syntax error per line (`x = = 1`), `ERRORS` lines.
fn broken_program(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-many-errors-{}-{test}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    let mut source = String::from(".PROGRAM p()\n");
    for _ in 0..ERRORS {
        source.push_str("    x = = 1\n");
    }
    source.push_str(".END\n");
    let path = dir.join("p.rpl");
    fs::write(&path, source).unwrap();
    path
}

/// Rendered diagnostics start with their code on a line of its own.
fn rendered(report: &str) -> usize {
    report
        .lines()
        .filter(|line| line.trim_start().starts_with("rpl::syntax::"))
        .count()
}

fn assert_capped(report: &str) {
    assert_eq!(rendered(report), 100, "{report}");
    let more = format!("... and {} more diagnostics in", ERRORS - 100);
    assert!(report.contains(&more), "{report}");
    assert!(report.contains("rpl check --format json"), "{report}");
}

#[test]
fn run_renders_the_first_hundred_and_counts_the_rest() {
    let program = broken_program("run");
    let out = rpl(&["run", program.to_str().unwrap()], "");
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert_capped(&text(&out));
}

#[test]
fn load_renders_the_first_hundred_and_counts_every_error() {
    let program = broken_program("load");
    let out = rpl(&["repl"], &format!("LOAD {}\n", program.display()));
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let report = text(&out);
    assert_capped(&report);
    // The summary may be wrapped: read it with its line breaks and gutters taken out.
    let flat = report
        .replace('│', " ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    assert!(
        flat.contains(&format!("{ERRORS} syntax errors")),
        "{report}"
    );
}

#[test]
fn a_golden_test_reports_the_first_hundred() {
    let program = broken_program("golden");
    fs::write(program.with_file_name("p.golden.csv"), "t,j1\n").unwrap();
    let out = rpl(&["test", program.to_str().unwrap()], "");
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert_capped(&text(&out));
}

#[test]
fn fmt_renders_the_first_hundred() {
    let program = broken_program("fmt");
    let out = rpl(&["fmt", program.to_str().unwrap()], "");
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let report = text(&out);
    assert_capped(&report);
    assert!(
        report.contains(&format!("{ERRORS} syntax errors")),
        "{report}"
    );
}

/// `(code, message)` of every diagnostic of a `rpl check --format json` report.
fn check_diagnostics(output: &Output) -> Vec<(String, String)> {
    let report: serde_json::Value = serde_json::from_slice(&output.stdout).expect("a JSON report");
    report["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            (
                d["code"].as_str().unwrap().to_string(),
                d["message"].as_str().unwrap().to_string(),
            )
        })
        .collect()
}

#[test]
fn a_dry_run_problem_repeated_by_a_loop_is_reported_once_with_its_count() {
    let dir = std::env::temp_dir().join(format!("rpl-many-errors-{}-loop", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    // Each pass of the loop fails at the same MOVE: 100,000 steps are 25,000 passes (4 steps
    // each: WHILE, MOVE, assignment, END), and each pass used to be one more diagnostic.
    let endless = dir.join("endless.rpl");
    fs::write(
        &endless,
        ".PROGRAM main()\n    WHILE TRUE DO\n        MOVE TRANS(5000, 0, 0, 0, 180, 0)\n        x = 1\n    END\n.END\n",
    )
    .unwrap();
    let out = rpl(
        &[
            "check",
            endless.to_str().unwrap(),
            "--steps",
            "100000",
            "--format",
            "json",
        ],
        "",
    );
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let found = check_diagnostics(&out);
    let reach: Vec<&(String, String)> = found
        .iter()
        .filter(|(code, _)| code == "rpl::dryrun::out_of_reach")
        .collect();
    assert_eq!(reach.len(), 1, "{found:?}");
    assert!(
        reach[0].1.ends_with("(and 24999 more times)"),
        "{}",
        reach[0].1
    );
    assert!(found.iter().any(|(code, _)| code == "rpl::dryrun::no_end"));
    // Different targets at one line: the first ten listed, the rest counted on the tenth.
    let targets = dir.join("targets.rpl");
    fs::write(
        &targets,
        ".PROGRAM main()\n    FOR i = 1 TO 50\n        MOVE TRANS(5000 + i, 0, 0, 0, 180, 0)\n    END\n.END\n",
    )
    .unwrap();
    let out = rpl(
        &["check", targets.to_str().unwrap(), "--format", "json"],
        "",
    );
    let found = check_diagnostics(&out);
    assert_eq!(found.len(), 10, "{found:?}");
    assert!(
        found[0].1.starts_with("the target (5001.0, 0.0, 0.0)"),
        "{found:?}"
    );
    assert!(
        found[9]
            .1
            .ends_with("(40 more like it at this line not listed)"),
        "{found:?}"
    );
    let _ = fs::remove_dir_all(&dir);
}
