//! `rpl check FILE... [--syntax-only] [--format human|json]`: exit status and output.

use std::process::Command;

fn rpl(args: &[&str]) -> (i32, String, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .output()
        .expect("run rpl");
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

fn temp_file(name: &str, text: &str) -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!("rpl-cli-{}-{name}", std::process::id()));
    std::fs::write(&path, text).expect("write temp file");
    path
}

#[test]
fn clean_file_exits_zero() {
    let sample = format!("{}/tests/programs/get_put.rpl", env!("CARGO_MANIFEST_DIR"));
    let (code, stdout, _) = rpl(&["check", &sample, "--syntax-only"]);
    assert_eq!(code, 0);
    assert!(stdout.contains("ok"));
}

#[test]
fn warnings_alone_do_not_fail_the_check() {
    // The V+ sample with a statement RPL recognises but does not execute.
    let source = std::fs::read_to_string(format!(
        "{}/tests/programs/simplemove.v2",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("\tATTACH ()", "\tFSET (4) \"/flow none\"");
    let sample = temp_file("warned.v2", &source);
    let sample = sample.to_str().unwrap();
    let (code, stdout, stderr) = rpl(&["check", sample, "--syntax-only"]);
    assert_eq!(code, 0);
    assert!(stdout.contains("0 errors, 1 warning"), "{stdout}");
    assert!(stderr.contains("rpl::syntax::unsupported_statement"));
}

#[test]
fn every_error_is_printed_and_the_check_fails() {
    let path = temp_file(
        "bad.rpl",
        ".PROGRAM t()\n    MVOE a\n    IF x = 1 THEN\n    END\n    x = \n.END\n",
    );
    let (code, stdout, stderr) = rpl(&["check", path.to_str().unwrap(), "--syntax-only"]);
    assert_eq!(code, 1);
    assert!(stdout.contains("3 errors"), "{stdout}");
    for code in [
        "unknown_statement",
        "assign_in_condition",
        "expected_expression",
    ] {
        assert!(
            stderr.contains(&format!("rpl::syntax::{code}")),
            "{code} in {stderr}"
        );
    }
    let _ = std::fs::remove_file(path);
}

#[test]
fn json_lists_code_message_line_column_and_span() {
    let source = ".PROGRAM t()\n    MVOE a\n.END\n";
    let path = temp_file("json.rpl", source);
    let (code, stdout, _) = rpl(&[
        "check",
        path.to_str().unwrap(),
        "--syntax-only",
        "--format",
        "json",
    ]);
    assert_eq!(code, 1);
    let document: serde_json::Value = serde_json::from_str(&stdout).expect("valid JSON");
    assert_eq!(document["errors"], 1);
    let diagnostic = &document["diagnostics"][0];
    assert_eq!(diagnostic["code"], "rpl::syntax::unknown_statement");
    assert_eq!(diagnostic["severity"], "error");
    // `MVOE` starts on line 2, column 5, byte 17 (13 bytes of ".PROGRAM t()\n" + 4 spaces).
    assert_eq!(diagnostic["line"], 2);
    assert_eq!(diagnostic["column"], 5);
    assert_eq!(diagnostic["span"]["start"], 17);
    assert_eq!(diagnostic["span"]["end"], 21);
    assert!(diagnostic["message"].as_str().unwrap().contains("MVOE"));
    let _ = std::fs::remove_file(path);
}

#[test]
fn missing_file_exits_two() {
    let (code, _, stderr) = rpl(&["check", "/nonexistent/prog.rpl", "--syntax-only"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("cannot read"));
}
