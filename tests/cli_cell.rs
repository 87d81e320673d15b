//! The cell of a program on `rpl run` and `rpl repl` (its sibling NAME.cell.toml, else `--cell`,
//! else `empty`), built-in names, cell files with scripted inputs, and bad cell files (exit 2
//! with the located diagnostic).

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

fn scratch_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-cli-cell-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn scratch_file(name: &str, text: &str) -> PathBuf {
    let path = scratch_dir("files").join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn tower_runs_in_its_own_cell_file_without_flags() {
    let out = rpl(&["run", &program("tower.rpl")]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("tower built"), "{text}");
    assert!(
        text.trim_end()
            .ends_with("tower.cell.toml (the program's cell file)"),
        "the summary names the cell: {text}"
    );
    // The built-in `tower` is that same file: a copy of the program elsewhere, without the
    // sibling, builds the tower with `--cell tower`.
    let dir = scratch_dir("tower-copy");
    let copy = dir.join("copy.rpl");
    std::fs::copy(program("tower.rpl"), &copy).unwrap();
    let named = rpl(&["run", copy.to_str().unwrap(), "--cell", "tower"]);
    assert_eq!(named.status.code(), Some(0), "{}", stderr(&named));
    let motions = |text: &str| text.rsplit_once("; cell ").unwrap().0.to_string();
    assert_eq!(motions(&stdout(&named)), motions(&text));
    assert!(stdout(&named).trim_end().ends_with("; cell tower (--cell)"));
}

/// A new program, written where nothing else is: the arm goes down to z = 300 at (550, 0),
/// where the built-in tower cell has block D (top at z = 350). It runs in the empty cell,
/// which says so; the same program beside a cell file with D collides, and the error names
/// that file.
#[test]
fn a_new_program_runs_in_the_empty_cell_and_a_collision_names_the_cell_file() {
    let dir = scratch_dir("new-program");
    let source = ".PROGRAM mine()\n    MOVE TRANS(550, 0, 300, 0, 180, 0)\n.END\n";
    let mine = dir.join("mine.rpl");
    std::fs::write(&mine, source).unwrap();
    let out = rpl(&["run", mine.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stdout(&out).starts_with("finished: ")
            && stdout(&out)
                .trim_end()
                .ends_with("; cell empty (the default)"),
        "{}",
        stdout(&out)
    );

    let cell_file = dir.join("mine.cell.toml");
    std::fs::copy(program("tower.cell.toml"), &cell_file).unwrap();
    let out = rpl(&["run", mine.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", stdout(&out));
    let err = stderr(&out);
    assert!(err.contains("rpl::runtime::collision"), "{err}");
    assert!(
        err.contains("collision with D: ")
            && err.contains(&format!("(cell {})", cell_file.display())),
        "the collision names the cell file: {err}"
    );
    assert!(stdout(&out).trim_end().ends_with(&format!(
        "; cell {} (the program's cell file)",
        cell_file.display()
    )));

    // --cell does not move a program out of its own cell file: the flag is reported as ignored.
    let out = rpl(&["run", mine.to_str().unwrap(), "--cell", "empty"]);
    assert_eq!(out.status.code(), Some(1), "{}", stdout(&out));
    assert!(
        stderr(&out).contains("--cell empty ignored"),
        "{}",
        stderr(&out)
    );
}

/// `rpl check` takes the cell by the same rule as `rpl run`: the new program is clean in the
/// empty cell; beside a cell file with block D its dry run finds the collision, and both the
/// finding and the summary name that file.
#[test]
fn check_takes_the_sibling_cell_and_its_collision_names_the_cell_file() {
    let dir = scratch_dir("check-cell");
    let mine = dir.join("mine.rpl");
    std::fs::write(
        &mine,
        ".PROGRAM mine()\n    MOVE TRANS(550, 0, 300, 0, 180, 0)\n.END\n",
    )
    .unwrap();
    let out = rpl(&["check", mine.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stdout(&out).contains("dry run in cell empty (the default)"),
        "{}",
        stdout(&out)
    );

    let cell_file = dir.join("mine.cell.toml");
    std::fs::copy(program("tower.cell.toml"), &cell_file).unwrap();
    let out = rpl(&["check", mine.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", stdout(&out));
    assert!(
        stderr(&out).contains("rpl::dryrun::collision"),
        "{}",
        stderr(&out)
    );
    // The message itself (unwrapped, in JSON) names the cell file.
    let json = rpl(&["check", "--format", "json", mine.to_str().unwrap()]);
    let document: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let messages: Vec<&str> = document["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|d| d["code"] == "rpl::dryrun::collision")
        .map(|d| d["message"].as_str().unwrap())
        .collect();
    assert!(
        messages.len() == 1
            && messages[0].contains(&format!("hits D (cell {})", cell_file.display())),
        "the finding names the cell file: {messages:?}"
    );
    assert!(
        stdout(&out).contains(&format!(
            "dry run in cell {} (the program's cell file)",
            cell_file.display()
        )),
        "{}",
        stdout(&out)
    );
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
    // `rpl test` does, so the scripted input arrives.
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
    assert!(
        help.contains("`empty`, nothing around the arm, the default"),
        "{help}"
    );
    assert!(help.contains("sibling NAME.cell.toml"), "{help}");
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

    assert!(stderr(&out).is_empty(), "{}", stderr(&out));

    // Without --cell the first file's sibling cell file is the cell, as for `rpl run`.
    let sibling = repl_script(&[&program("feeder.rpl")], "EXECUTE feeder\n");
    assert!(sibling.contains("part ready at t = 1\n"), "{sibling}");

    let bad = rpl(&["repl", "--cell", "nonesuch"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("rpl::cell::unknown_cell"));
}

/// Runs a scripted monitor session and returns its transcript.
fn repl_script(args: &[&str], script: &str) -> String {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .arg("repl")
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(script.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    stdout(&out)
}

/// A monitor without files is in the empty cell: a move through where the tower cell's block D
/// stands is free; with `--cell tower` it collides with D.
#[test]
fn repl_without_files_is_in_the_empty_cell() {
    let script = "DO MOVE TRANS(550, 0, 300, 0, 180, 0)\nWHERE\nHERE p1\n";
    let empty = repl_script(&[], script);
    assert!(!empty.contains("collision"), "{empty}");
    let tower = repl_script(&["--cell", "tower"], script);
    // Reported with the DO that caused it, not with a later command.
    let (with_do, later) = tower.split_once(". WHERE\n").unwrap();
    assert!(with_do.contains("collision with D: "), "{tower}");
    assert!(with_do.contains("(cell tower, built in)"), "{tower}");
    assert!(!later.contains("rpl::"), "{tower}");
}
