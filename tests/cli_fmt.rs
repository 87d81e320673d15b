//! The `rpl fmt` binary: in-place rewrite, `--check` exit codes and diff, syntax errors.

use std::path::PathBuf;
use std::process::{Command, Output};

const MESSY: &str = ".program Pick()\nmove A\n  if sig(1001) then\nopeni\n end\n.end\n";
const CANONICAL: &str =
    ".PROGRAM pick()\n    MOVE a\n    IF SIG(1001) THEN\n        OPENI\n    END\n.END\n";

/// A fresh scratch directory for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-cli-fmt-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn rpl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .output()
        .expect("the rpl binary runs")
}

#[test]
fn fmt_rewrites_the_file_in_place_and_leaves_no_temporary_file() {
    let dir = scratch("rewrite");
    let file = dir.join("pick.rpl");
    std::fs::write(&file, MESSY).unwrap();
    let output = rpl(&["fmt", file.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0), "{output:?}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), CANONICAL);
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(names, ["pick.rpl"]);
    // A second run finds nothing to change.
    assert_eq!(
        rpl(&["fmt", "--check", file.to_str().unwrap()])
            .status
            .code(),
        Some(0)
    );
}

#[test]
fn check_exits_1_with_a_diff_and_does_not_write() {
    let dir = scratch("check");
    let file = dir.join("pick.rpl");
    std::fs::write(&file, MESSY).unwrap();
    let output = rpl(&["fmt", "--check", file.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(1), "{output:?}");
    let diff = String::from_utf8(output.stdout).unwrap();
    assert!(diff.contains("-move A\n"), "{diff}");
    assert!(diff.contains("+    MOVE a\n"), "{diff}");
    assert!(diff.contains("@@ -1,6 +1,6 @@"), "{diff}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), MESSY);
}

#[test]
fn check_of_a_formatted_file_exits_0_silently() {
    let dir = scratch("clean");
    let file = dir.join("pick.rpl");
    std::fs::write(&file, CANONICAL).unwrap();
    let output = rpl(&["fmt", "--check", file.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0), "{output:?}");
    assert!(output.stdout.is_empty());
}

#[test]
fn syntax_errors_exit_2_with_diagnostics_and_leave_the_file_alone() {
    let dir = scratch("syntax");
    let file = dir.join("broken.rpl");
    let broken = ".PROGRAM a()\nMOVE (\n.END\n";
    std::fs::write(&file, broken).unwrap();
    for args in [vec!["fmt"], vec!["fmt", "--check"]] {
        let mut args = args;
        args.push(file.to_str().unwrap());
        let output = rpl(&args);
        assert_eq!(output.status.code(), Some(2), "{output:?}");
        let stderr = String::from_utf8(output.stderr).unwrap();
        assert!(stderr.contains("rpl::syntax::"), "{stderr}");
        assert_eq!(std::fs::read_to_string(&file).unwrap(), broken);
    }
}

#[test]
fn a_missing_file_exits_2() {
    let dir = scratch("missing");
    let output = rpl(&["fmt", dir.join("nope.rpl").to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(2));
}

#[cfg(unix)]
#[test]
fn fmt_through_a_symbolic_link_rewrites_the_target_and_keeps_the_link() {
    let dir = scratch("link");
    let file = dir.join("pick.rpl");
    let link = dir.join("link.rpl");
    std::fs::write(&file, MESSY).unwrap();
    std::os::unix::fs::symlink(&file, &link).unwrap();
    let output = rpl(&["fmt", link.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0), "{output:?}");
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), CANONICAL);
}

/// `rpl fmt DIR`: every module file under the directory (recursively); `--check` reports each
/// unformatted one and fails; a directory without module files is bad input.
#[test]
fn fmt_takes_directories() {
    let dir = scratch("dir");
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    std::fs::create_dir_all(dir.join(".hidden")).unwrap();
    let files = [dir.join("a.rpl"), dir.join("sub").join("b.v2")];
    for file in &files {
        std::fs::write(file, MESSY).unwrap();
    }
    std::fs::write(dir.join(".hidden").join("c.rpl"), MESSY).unwrap();
    std::fs::write(dir.join("notes.txt"), "not a module").unwrap();
    let check = rpl(&["fmt", "--check", dir.to_str().unwrap()]);
    assert_eq!(check.status.code(), Some(1), "{check:?}");
    let diff = String::from_utf8(check.stdout).unwrap();
    for file in &files {
        assert!(
            diff.contains(&format!("--- {}\n", file.display())),
            "{diff}"
        );
    }
    assert!(
        !diff.contains("c.rpl"),
        "hidden directories are skipped: {diff}"
    );
    let write = rpl(&["fmt", dir.to_str().unwrap()]);
    assert_eq!(write.status.code(), Some(0), "{write:?}");
    for file in &files {
        assert_eq!(std::fs::read_to_string(file).unwrap(), CANONICAL);
    }
    assert_eq!(
        std::fs::read_to_string(dir.join(".hidden").join("c.rpl")).unwrap(),
        MESSY
    );
    assert_eq!(
        rpl(&["fmt", "--check", dir.to_str().unwrap()])
            .status
            .code(),
        Some(0)
    );
    let empty = scratch("empty-dir");
    assert_eq!(
        rpl(&["fmt", empty.to_str().unwrap()]).status.code(),
        Some(2)
    );
    // The shipped programs are formatted.
    let programs = concat!(env!("CARGO_MANIFEST_DIR"), "/programs");
    let shipped = rpl(&["fmt", "--check", programs]);
    assert_eq!(shipped.status.code(), Some(0), "{shipped:?}");
}
