//! Program tasks: a motion task and a supervisor task exchanging events, against its golden
//! trace (`tests/vplus/tasks/supervised_cell.*`), byte for byte the same from run to run, and
//! its schedule checked against what the program and the controller imply.

use std::path::{Path, PathBuf};
use std::process::Command;

use rpl::golden::{Outcome, RunOptions, run_tests};

fn tasks_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vplus/tasks")
}

fn run_with_trace(tag: &str) -> (Vec<u8>, Vec<u8>, String) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("vplus_tasks");
    std::fs::create_dir_all(&dir).unwrap();
    let trace = dir.join(format!("{tag}.csv"));
    let events = dir.join(format!("{tag}.jsonl"));
    let out = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args([
            "run",
            tasks_dir().join("supervised_cell.v2").to_str().unwrap(),
            "--trace",
            trace.to_str().unwrap(),
            "--events",
            events.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (
        std::fs::read(trace).unwrap(),
        std::fs::read(events).unwrap(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

#[test]
fn the_supervised_cell_matches_its_golden_trace() {
    let report = run_tests(&[tasks_dir()], &RunOptions::default()).expect("tests found");
    assert!(!report.results.is_empty());
    for result in &report.results {
        assert!(
            matches!(result.outcome, Outcome::Passed { .. }),
            "{}: {:?}",
            result.case.name,
            result.outcome
        );
    }
}

#[test]
fn a_multi_task_run_is_the_same_bytes_every_time() {
    let first = run_with_trace("first");
    let second = run_with_trace("second");
    assert!(first.0 == second.0, "the traces differ");
    assert!(first.1 == second.1, "the events differ");
    assert_eq!(first.2, second.2);
}

/// (t, kind, signal or text) of each event line.
fn events(text: &str) -> Vec<(f64, String, String)> {
    text.lines()
        .map(|line| {
            let value: serde_json::Value = serde_json::from_str(line).unwrap();
            let detail = value
                .get("text")
                .or_else(|| value.get("on"))
                .or_else(|| value.get("opening"))
                .map(|v| v.to_string())
                .unwrap_or_default();
            (
                value["t"].as_f64().unwrap(),
                value["kind"].as_str().unwrap().to_string(),
                detail,
            )
        })
        .collect()
}

#[test]
fn the_schedule_is_what_the_program_implies() {
    let (_, event_bytes, stdout) = run_with_trace("schedule");
    let events = events(&String::from_utf8(event_bytes).unwrap());
    let dt = 0.004;
    // Three parts, reported in order by the supervisor, then both tasks end.
    let lines: Vec<&str> = stdout.lines().collect();
    assert!(lines[0].starts_with("supervisor: part 1 at "), "{stdout}");
    assert!(lines[1].starts_with("supervisor: part 2 at "), "{stdout}");
    assert!(lines[2].starts_with("supervisor: part 3 at "), "{stdout}");
    assert!(lines[3].starts_with("motion task done at "), "{stdout}");
    assert_eq!(lines[4], "supervisor done");
    let on: Vec<f64> = events
        .iter()
        .filter(|e| e.1 == "signal" && e.2 == "true")
        .map(|e| e.0)
        .collect();
    let off: Vec<f64> = events
        .iter()
        .filter(|e| e.1 == "signal" && e.2 == "false")
        .map(|e| e.0)
        .collect();
    let opened: Vec<f64> = events
        .iter()
        .filter(|e| e.1 == "grip" && e.2 == "80.0")
        .map(|e| e.0)
        .collect();
    assert_eq!((on.len(), off.len(), opened.len()), (3, 3, 3), "{events:?}");
    for part in 0..3 {
        // The lamp is on for the supervisor's DELAY 0.1 (25 control periods).
        assert!((off[part] - on[part] - 0.1).abs() < 1e-9, "{part}");
        // SET.EVENT 0 wakes the motion task in the next control period, whose OPENI then
        // takes the jaws' travel: 80 mm at 100 mm/s.
        assert!(
            (opened[part] - off[part] - (dt + 0.8)).abs() < 1e-9,
            "part {part}: opened {} after the lamp went off",
            opened[part] - off[part]
        );
    }
}
