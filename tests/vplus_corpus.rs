//! The corpus of V+ modules under `tests/vplus/corpus/`, written in the styles of real ones (a
//! skill server dispatching with CALLS, a logging task beside the motion task; the module set
//! with a setup module of globals is `tests/vplus/modules/`, tested in `vplus_modules.rs`):
//! each checks clean under `rpl check` (dry run included, in its sibling cell) and runs under
//! `rpl run` to the TYPE lines its `; expect: text` comments give, the same bytes twice.

use std::path::PathBuf;
use std::process::{Command, Output};

fn rpl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .output()
        .expect("run rpl")
}

fn corpus() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/vplus/corpus");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "v2"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_corpus_module_checks_clean_and_runs_as_its_comments_say() {
    let files = corpus();
    assert!(files.len() >= 2, "{files:?}");
    for file in files {
        let path = file.display().to_string();
        let source = std::fs::read_to_string(&file).unwrap();
        let expected: Vec<&str> = source
            .lines()
            .filter_map(|l| l.trim_start().strip_prefix("; expect: "))
            .collect();
        assert!(!expected.is_empty(), "{path} has no expect comments");

        let check = rpl(&["check", &path]);
        let summary = String::from_utf8_lossy(&check.stdout).into_owned();
        assert_eq!(
            check.status.code(),
            Some(0),
            "{path}: {summary}{}",
            String::from_utf8_lossy(&check.stderr)
        );
        assert!(
            summary.contains("0 errors, 0 warnings"),
            "{path}: {summary}"
        );

        let run = rpl(&["run", &path]);
        assert_eq!(
            run.status.code(),
            Some(0),
            "{path}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let text = String::from_utf8_lossy(&run.stdout).into_owned();
        let lines: Vec<&str> = text.lines().collect();
        let (summary_line, typed) = lines.split_last().unwrap();
        assert!(summary_line.starts_with("finished: "), "{path}: {text}");
        assert_eq!(typed, expected.as_slice(), "{path}");
        // Deterministic: a second run prints the same bytes.
        assert_eq!(rpl(&["run", &path]).stdout, run.stdout, "{path}");
    }
}
