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

/// `--syntax-only` is the parser alone: a module whose only problems are static-check errors
/// passes it, and its help says so.
#[test]
fn syntax_only_runs_the_parser_alone() {
    let dir = scratch("syntax-only");
    let main = dir.join("main.rpl");
    std::fs::write(&main, MAIN).unwrap();
    let rpl = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_rpl"))
            .args(args)
            .output()
            .unwrap()
    };
    let full = rpl(&["check", main.to_str().unwrap()]);
    assert_eq!(full.status.code(), Some(1), "{full:?}");
    let parser_only = rpl(&["check", "--syntax-only", main.to_str().unwrap()]);
    assert_eq!(parser_only.status.code(), Some(0), "{parser_only:?}");
    assert!(parser_only.stderr.is_empty(), "{parser_only:?}");
    assert!(String::from_utf8_lossy(&parser_only.stdout).contains("main.rpl: ok\n"));
    // A syntax error still fails it.
    std::fs::write(&main, ".PROGRAM main()\n    x = \n.END\n").unwrap();
    assert_eq!(
        rpl(&["check", "--syntax-only", main.to_str().unwrap()])
            .status
            .code(),
        Some(1)
    );
    let help = String::from_utf8_lossy(&rpl(&["check", "--help"]).stdout).into_owned();
    assert!(
        help.contains("The parser alone: syntax diagnostics, no static checks, no dry run"),
        "{help}"
    );
}

/// Static-check diagnostics are rendered at most 100 per file (all of them in JSON).
#[test]
fn human_output_caps_the_rendered_static_diagnostics() {
    let dir = scratch("cap");
    let main = dir.join("many.rpl");
    let mut text = String::from(".PROGRAM many()\n");
    for i in 0..150 {
        text.push_str(&format!("    CALL missing{i}()\n"));
    }
    text.push_str(".END\n");
    std::fs::write(&main, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(["check", main.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.matches("rpl::check::undefined_program").count(), 100);
    assert!(
        stderr.contains("... and 50 more diagnostics in"),
        "{stderr}"
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("150 errors"));
}
