//! `rpl check --no-run` runs the static checks (no dry run), with the programs and globals of every
//! file on the command line known to the others.

use std::process::Command;

fn scratch(test: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-cli-check-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const MAIN: &str = ".PROGRAM main()\n    CALL helper(1)\n    TYPE shared\n.END\n";
const HELPER: &str = ".PROGRAM helper(x)\n    shared = x\n.END\n";

#[test]
fn static_check_errors_fail_the_check_with_their_codes() {
    let dir = scratch("alone");
    let main = dir.join("main.rpl");
    std::fs::write(&main, MAIN).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args([
            "check",
            "--no-run",
            "--format",
            "json",
            main.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1), "{output:?}");
    let document: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let codes: Vec<&str> = document["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["code"].as_str().unwrap())
        .collect();
    assert_eq!(
        codes,
        [
            "rpl::check::undefined_program",
            "rpl::check::read_before_assignment"
        ]
    );
    // `CALL helper(1)` is line 2, `helper` starts at column 10.
    assert_eq!(document["diagnostics"][0]["line"], 2);
    assert_eq!(document["diagnostics"][0]["column"], 10);
}

#[test]
fn files_checked_together_know_each_other() {
    let dir = scratch("together");
    let main = dir.join("main.rpl");
    let helper = dir.join("helper.rpl");
    std::fs::write(&main, MAIN).unwrap();
    std::fs::write(&helper, HELPER).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args([
            "check",
            "--no-run",
            main.to_str().unwrap(),
            helper.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(0), "{output:?}");
}
