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
