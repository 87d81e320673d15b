//! `--cell` on `rpl run` and `rpl repl`: the default block-tower cell, built-in names, cell
//! files with scripted inputs, and bad cell files (exit 2 with the located diagnostic).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn rpl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .output()
        .expect("the rpl binary runs")
}

fn program(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("programs")
        .join(name)
        .display()
        .to_string()
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn scratch_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-cli-cell-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn tower_runs_in_the_default_cell_without_flags() {
    let out = rpl(&["run", &program("tower.rpl")]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stdout(&out).contains("tower built"));
    let named = rpl(&["run", &program("tower.rpl"), "--cell", "tower"]);
    assert_eq!(stdout(&named), stdout(&out), "the default cell is `tower`");
}

#[test]
fn scripted_inputs_of_a_cell_file_reach_the_program() {
    let cell = program("feeder.cell.toml");
    let out = rpl(&["run", &program("feeder.rpl"), "--cell", &cell]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    // Input 1003 comes on at t = 1.0 s and off at t = 4.0 s (feeder.cell.toml).
    let text = stdout(&out);
    assert!(text.contains("part ready at t = 1\n"), "{text}");
    assert!(text.contains("feeder cleared at t = 4\n"), "{text}");
    assert!(text.contains("finished: 4.000 s simulated"), "{text}");
}

#[test]
fn without_cell_a_program_runs_in_its_sibling_cell_file() {
    // programs/feeder.cell.toml sits next to programs/feeder.rpl: `rpl run` takes it, as
    // `rpl test` does, so the scripted input arrives; `--cell tower` overrides it and the
    // input never comes (the run ends at its step budget instead of at t = 4 s).
    let out = rpl(&["run", &program("feeder.rpl")]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stdout(&out).contains("part ready at t = 1\n"));
    let explicit = rpl(&[
        "run",
        &program("feeder.rpl"),
        "--cell",
        &program("feeder.cell.toml"),
    ]);
    assert_eq!(stdout(&explicit), stdout(&out));
}

#[test]
fn a_bad_cell_file_exits_2_with_the_located_diagnostic() {
    let bad = scratch_file("bad.cell.toml", "[table]\nheight = 200\nsize = [800, -1]\n");
    let out = rpl(&["run", &program("io.rpl"), "--cell", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("rpl::cell::invalid_value"), "{err}");
    assert!(err.contains("bad.cell.toml:3:"), "{err}");
    assert!(stdout(&out).is_empty(), "nothing runs: {}", stdout(&out));
}

#[test]
fn an_unknown_cell_name_exits_2_and_lists_the_builtins() {
    let out = rpl(&["run", &program("io.rpl"), "--cell", "towr"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("tower, empty"), "{}", stderr(&out));
}

#[test]
fn run_help_lists_every_builtin_cell() {
    let help = stdout(&rpl(&["run", "--help"]));
    for name in rpl::cell::builtin_cell_names() {
        assert!(
            help.contains(&format!("`{name}`")),
            "{name} missing from\n{help}"
        );
    }
    assert!(help.contains("else `tower`"), "{help}");
}

#[test]
fn repl_takes_a_cell() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args([
            "repl",
            "--cell",
            &program("feeder.cell.toml"),
            &program("feeder.rpl"),
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(b"EXECUTE feeder\n")
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stdout(&out));
    assert!(
        stdout(&out).contains("part ready at t = 1\n"),
        "{}",
        stdout(&out)
    );

    let bad = rpl(&["repl", "--cell", "nonesuch"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("rpl::cell::unknown_cell"));
}
