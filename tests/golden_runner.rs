//! `rpl test`: the example programs' golden traces (through the same runner users call), the
//! failure report of a changed program, bless, `--only`, cells, sidecars and exit codes.
//!
//! `cargo run -- test programs --bless` rewrites the example programs' golden files; check the
//! diff before committing them: `golden_traces_hold_what_the_programs_say` checks the blessed
//! files independently of the runner.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use rpl::golden::{Outcome, RunOptions, run_tests};

fn rpl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .output()
        .expect("the rpl binary runs")
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn programs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("programs")
}

/// A fresh scratch directory for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-golden-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Copies an example program and its golden files into `dir`.
fn copy_example(name: &str, dir: &Path) {
    for suffix in ["rpl", "golden.csv", "golden.jsonl"] {
        let file = format!("{name}.{suffix}");
        std::fs::copy(programs_dir().join(&file), dir.join(&file)).unwrap();
    }
}

fn rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

#[test]
fn example_programs_match_their_golden_traces() {
    let summary = run_tests(&[programs_dir()], &RunOptions::default()).unwrap();
    let names: Vec<&str> = summary
        .results
        .iter()
        .map(|r| r.case.name.as_str())
        .collect();
    for required in ["approach", "arc", "feeder", "io", "square", "tower"] {
        assert!(
            names.contains(&required),
            "programs/{required} is not tested"
        );
    }
    for result in &summary.results {
        assert!(matches!(result.outcome, Outcome::Passed { .. }), "{result}");
        // Every example has golden events, so they are compared too.
        assert!(result.case.golden_events.is_file());
    }
    assert_eq!(
        summary.totals(),
        format!("{} passed, 0 failed", names.len())
    );
}

#[test]
fn golden_traces_hold_what_the_programs_say() {
    // Independent checks of the blessed files, so a wrong bless cannot pass unnoticed.
    let read = |file: &str| std::fs::read_to_string(programs_dir().join(file)).unwrap();
    // square: the sides are straight lines at z = 400 and the last sample is the first corner.
    // Columns: t, j1..j6, x, y, z, yaw, pitch, roll, hand, line.
    let square = rows(&read("square.golden.csv"));
    let last = square.last().unwrap();
    assert!((last[7] - 450.0).abs() < 1e-6 && (last[8] + 250.0).abs() < 1e-6);
    assert!((last[9] - 400.0).abs() < 1e-6);
    // io: output 1 switches on at t = 0, while the first motion runs (forward processing).
    let io = read("io.golden.jsonl");
    assert!(
        io.lines()
            .next()
            .unwrap()
            .starts_with(r#"{"t":0.000000,"kind":"signal","line":12,"signal":1,"on":true}"#)
    );
    // feeder: its cell file scripts input 1003 on at t = 1.0 s and off at 4.0 s. The program
    // WAITs at line 12 with the arm at rest until the input comes on, TYPEs in the same period,
    // and the run ends when the input goes off (t = 4.000, the last row).
    let feeder_events: Vec<String> = read("feeder.golden.jsonl")
        .lines()
        .map(String::from)
        .collect();
    assert_eq!(
        feeder_events[1],
        r#"{"t":1.000000,"kind":"signal","line":12,"signal":1003,"on":true}"#
    );
    assert!(feeder_events[2].starts_with(r#"{"t":1.000000,"kind":"type","line":13,"#));
    assert_eq!(
        feeder_events.last().unwrap(),
        r#"{"t":4.000000,"kind":"type","line":18,"text":"feeder cleared at t = 4"}"#
    );
    let feeder = rows(&read("feeder.golden.csv"));
    let start = &feeder[0];
    for row in feeder.iter().skip(1).take_while(|row| row[0] <= 1.0 + 1e-9) {
        assert_eq!(
            row[1..7],
            start[1..7],
            "the arm waits at rest at t = {}",
            row[0]
        );
        assert_eq!(row[14], 12.0, "the wait is on line 12 at t = {}", row[0]);
    }
    assert!((feeder.last().unwrap()[0] - 4.0).abs() < 1e-9);
    // Every trace has one row per 4 ms period: t of row k is 0.004 k.
    for name in ["tower", "square", "arc", "approach", "io", "feeder"] {
        for (k, row) in rows(&read(&format!("{name}.golden.csv")))
            .iter()
            .enumerate()
        {
            assert!(
                (row[0] - 0.004 * k as f64).abs() < 1e-9,
                "{name}: row {k} at t = {}",
                row[0]
            );
        }
    }
}

/// The first sample and column where two traces differ by more than 1e-6 (+ print slack), found
/// by a plain scan independent of the runner: (time, column name, expected, actual).
fn first_difference(golden: &str, actual: &str) -> (f64, String, f64, f64) {
    let header: Vec<&str> = golden.lines().next().unwrap().split(',').collect();
    for (want, got) in rows(golden).iter().zip(rows(actual).iter()) {
        for c in 0..header.len() {
            if (want[c] - got[c]).abs() > 1e-6 + 1e-9 {
                return (want[0], header[c].to_string(), want[c], got[c]);
            }
        }
    }
    panic!("the traces do not differ");
}

#[test]
fn a_changed_program_fails_with_its_first_divergence_then_bless_makes_it_pass() {
    let dir = scratch("changed");
    copy_example("square", &dir);
    let program = dir.join("square.rpl");
    let source = std::fs::read_to_string(&program).unwrap();
    assert!(source.contains("side = 200"));
    std::fs::write(&program, source.replace("side = 200", "side = 150")).unwrap();
    let dir_arg = dir.to_str().unwrap();

    let out = rpl(&["test", dir_arg]);
    assert_eq!(out.status.code(), Some(1), "{}", stdout(&out));
    let text = stdout(&out);
    assert!(text.contains("FAILED  "), "{text}");
    assert_eq!(text.lines().last().unwrap(), "0 passed, 1 failed");

    // The changed program's trace, from `rpl run`, against the golden one.
    let actual_path = dir.join("actual.csv");
    let run = rpl(&[
        "run",
        program.to_str().unwrap(),
        "--trace",
        actual_path.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(0));
    let golden = std::fs::read_to_string(dir.join("square.golden.csv")).unwrap();
    let actual = std::fs::read_to_string(&actual_path).unwrap();
    let (time, column, expected, got) = first_difference(&golden, &actual);
    // The first MOVE (to the corner) does not depend on `side`: the divergence is later, in the
    // first MOVES, whose samples carry line 15.
    assert!(time > 0.5, "diverges at {time}");
    let line = text
        .lines()
        .find(|l| l.contains("first divergence"))
        .unwrap_or_else(|| panic!("no first divergence in {text}"));
    let wanted = format!(
        "first divergence at t = {time:.6} s (sample {}), column {column}: expected {expected:.6}, actual {got:.6}",
        (time / 0.004).round() as usize + 1
    );
    assert!(line.contains(&wanted), "{line}\nwanted {wanted}");
    // The shorter sides take less time: the duration change is reported with both durations.
    let golden_rows = rows(&golden);
    let actual_rows = rows(&actual);
    let (end_want, end_got) = (
        golden_rows.last().unwrap()[0],
        actual_rows.last().unwrap()[0],
    );
    assert!(end_got < end_want);
    assert!(text.contains(&format!(
        "duration changed: {end_want:.6} s -> {end_got:.6} s ({:+.6} s); samples {} -> {}",
        end_got - end_want,
        golden_rows.len(),
        actual_rows.len()
    )));
    // Largest deviation per joint: every joint named once, j1's value the largest over the
    // common samples, computed here by a plain scan.
    let deviation_line = text
        .lines()
        .find(|l| l.contains("largest deviation per joint"))
        .unwrap();
    let max_j1 = golden_rows
        .iter()
        .zip(&actual_rows)
        .map(|(w, g)| (w[1] - g[1]).abs())
        .fold(0.0, f64::max);
    assert!(
        deviation_line.contains(&format!("j1 {max_j1:.6} (t = ")),
        "{deviation_line}"
    );
    for j in 1..=6 {
        assert!(deviation_line.contains(&format!("j{j} ")));
    }
    // The TYPE line with the last corner differs as well.
    assert!(text.contains("event 1 differs"), "{text}");

    let bless = rpl(&["test", "--bless", dir_arg]);
    assert_eq!(bless.status.code(), Some(0), "{}", stdout(&bless));
    assert!(stdout(&bless).starts_with("blessed "));
    assert_eq!(
        stdout(&bless).lines().last().unwrap(),
        "1 blessed, 0 failed"
    );
    // The blessed trace is the run's trace, byte for byte.
    assert_eq!(
        std::fs::read_to_string(dir.join("square.golden.csv")).unwrap(),
        actual
    );
    let again = rpl(&["test", dir_arg]);
    assert_eq!(again.status.code(), Some(0), "{}", stdout(&again));
    assert!(stdout(&again).starts_with("ok      "));
    assert_eq!(stdout(&again).lines().last().unwrap(), "1 passed, 0 failed");
}

#[test]
fn only_filters_by_name_and_a_name_not_found_is_bad_usage() {
    let dir = scratch("only");
    copy_example("io", &dir);
    copy_example("arc", &dir);
    let dir_arg = dir.to_str().unwrap();
    let out = rpl(&["test", dir_arg, "--only", "io"]);
    assert_eq!(out.status.code(), Some(0));
    let text = stdout(&out);
    assert_eq!(text.lines().count(), 2, "{text}");
    assert!(text.lines().next().unwrap().contains("io.rpl"));
    assert_eq!(text.lines().last().unwrap(), "1 passed, 0 failed");
    let out = rpl(&["test", dir_arg]);
    assert_eq!(stdout(&out).lines().last().unwrap(), "2 passed, 0 failed");
    assert_eq!(
        rpl(&["test", dir_arg, "--only", "nope"]).status.code(),
        Some(2)
    );
}

#[test]
fn a_test_runs_in_its_cell_and_a_bad_cell_file_fails_it() {
    let dir = scratch("cell");
    copy_example("io", &dir);
    copy_example("feeder", &dir);
    // feeder's scripted input comes from its sibling cell file: without one (the default cell
    // has no events) its WAIT could never end, so passing shows the file was used.
    std::fs::copy(
        programs_dir().join("feeder.cell.toml"),
        dir.join("feeder.cell.toml"),
    )
    .unwrap();
    std::fs::write(dir.join("io.cell.toml"), "[table]\nheight = \"low\"\n").unwrap();
    let out = rpl(&["test", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let text = stdout(&out);
    assert!(
        text.contains("ok      ") && text.contains("feeder.rpl"),
        "{text}"
    );
    assert!(
        text.contains("FAILED  ") && text.contains("io.rpl"),
        "{text}"
    );
    assert!(text.contains("rpl::cell::wrong_type"), "{text}");
    assert!(text.contains("io.cell.toml"), "{text}");
    assert_eq!(text.lines().last().unwrap(), "1 passed, 1 failed");
}

#[test]
fn a_sidecar_names_the_cell() {
    let dir = scratch("sidecar-cell");
    copy_example("feeder", &dir);
    std::fs::create_dir_all(dir.join("cells")).unwrap();
    std::fs::copy(
        programs_dir().join("feeder.cell.toml"),
        dir.join("cells").join("feeder.toml"),
    )
    .unwrap();
    // Relative to the sidecar.
    std::fs::write(
        dir.join("feeder.test.toml"),
        "cell = \"cells/feeder.toml\"\n",
    )
    .unwrap();
    let out = rpl(&["test", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stdout(&out));
    assert_eq!(stdout(&out).lines().last().unwrap(), "1 passed, 0 failed");
    // A built-in cell by name; an unknown name fails the test with the diagnostic.
    copy_example("io", &dir);
    std::fs::write(dir.join("io.test.toml"), "cell = \"empty\"\n").unwrap();
    let out = rpl(&["test", dir.to_str().unwrap(), "--only", "io"]);
    assert_eq!(out.status.code(), Some(0), "{}", stdout(&out));
    std::fs::write(dir.join("io.test.toml"), "cell = \"nonesuch\"\n").unwrap();
    let out = rpl(&["test", dir.to_str().unwrap(), "--only", "io"]);
    assert_eq!(out.status.code(), Some(1), "{}", stdout(&out));
    assert!(
        stdout(&out).contains("rpl::cell::unknown_cell"),
        "{}",
        stdout(&out)
    );
}

#[test]
fn sidecar_tolerances_inputs_and_robot() {
    let dir = scratch("sidecar");
    copy_example("io", &dir);
    // Move one joint value of the golden trace by 0.0005 degrees: beyond the default 1e-6.
    let golden_path = dir.join("io.golden.csv");
    let golden = std::fs::read_to_string(&golden_path).unwrap();
    let mut lines: Vec<String> = golden.lines().map(str::to_string).collect();
    let mut fields: Vec<String> = lines[50].split(',').map(str::to_string).collect();
    let j1: f64 = fields[1].parse().unwrap();
    fields[1] = format!("{:.6}", j1 + 0.0005);
    lines[50] = fields.join(",");
    std::fs::write(&golden_path, lines.join("\n") + "\n").unwrap();
    let dir_arg = dir.to_str().unwrap();
    let out = rpl(&["test", dir_arg]);
    assert_eq!(out.status.code(), Some(1));
    // Row 50 of the file is sample 50 at t = 49 * 0.004.
    assert!(
        stdout(&out).contains(&format!(
            "first divergence at t = {:.6} s (sample 50), column j1: expected {:.6}, actual {j1:.6} (tolerance 0.000001)",
            49.0 * 0.004,
            j1 + 0.0005
        )),
        "{}",
        stdout(&out)
    );
    std::fs::write(dir.join("io.test.toml"), "[tolerances]\nj1 = 0.001\n").unwrap();
    assert_eq!(rpl(&["test", dir_arg]).status.code(), Some(0));
    // A general tolerance below the change fails again; a bad sidecar fails the test.
    std::fs::write(dir.join("io.test.toml"), "tolerance = 0.0001\n").unwrap();
    assert_eq!(rpl(&["test", dir_arg]).status.code(), Some(1));
    std::fs::write(dir.join("io.test.toml"), "tolerance = -1\n").unwrap();
    let out = rpl(&["test", dir_arg]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stdout(&out).contains("tolerance = -1"), "{}", stdout(&out));

    // PROMPT answers from the sidecar, a program other than the first, and a sidecar alone
    // declares a test (bless writes its golden files).
    let prompt = dir.join("ask.rpl");
    std::fs::write(
        &prompt,
        ".PROGRAM first()\n    TYPE \"not this one\"\n.END\n.PROGRAM ask()\n    PROMPT \"how far? \", d\n    MOVE TRANS(400, 0, 300 + d, 0, 180, 0)\n    TYPE \"up \", d\n.END\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("ask.test.toml"),
        "program = \"ask\"\ninputs = [\"25\"]\nrobot = \"puma560\"\n",
    )
    .unwrap();
    let out = rpl(&["test", "--bless", dir_arg, "--only", "ask"]);
    assert_eq!(out.status.code(), Some(0), "{}", stdout(&out));
    let events = std::fs::read_to_string(dir.join("ask.golden.jsonl")).unwrap();
    assert!(events.contains(r#""text":"up 25""#), "{events}");
    let trace = rows(&std::fs::read_to_string(dir.join("ask.golden.csv")).unwrap());
    // The move ends at z = 300 + 25 (column 9).
    assert!((trace.last().unwrap()[9] - 325.0).abs() < 1e-6);
    assert_eq!(
        rpl(&["test", dir_arg, "--only", "ask"]).status.code(),
        Some(0)
    );
}

#[test]
fn a_sibling_robot_file_is_the_robot_of_the_test() {
    let dir = scratch("robot");
    copy_example("io", &dir);
    let dir_arg = dir.to_str().unwrap();
    // The built-in PUMA as a file: the same trace as the default robot.
    let puma = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/puma560.toml");
    let text = std::fs::read_to_string(&puma).unwrap();
    std::fs::write(dir.join("io.robot.toml"), &text).unwrap();
    assert_eq!(rpl(&["test", dir_arg]).status.code(), Some(0));
    // A slower joint 1 (100 -> 50 deg/s) changes the motions: the test fails and the run takes
    // longer.
    assert!(text.contains("max_velocity = 100"));
    let slow = text.replacen("max_velocity = 100", "max_velocity = 50", 1);
    std::fs::write(dir.join("io.robot.toml"), slow).unwrap();
    let out = rpl(&["test", dir_arg]);
    assert_eq!(out.status.code(), Some(1));
    let report = stdout(&out);
    let line = report
        .lines()
        .find(|l| l.contains("duration changed"))
        .unwrap();
    let durations: Vec<f64> = line
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    assert!(durations[1] > durations[0], "{line}");
}

#[test]
fn exit_codes_for_missing_paths_no_tests_and_missing_golden_files() {
    let dir = scratch("exit");
    assert_eq!(
        rpl(&["test", dir.join("nothing").to_str().unwrap()])
            .status
            .code(),
        Some(2)
    );
    // An empty directory holds no test.
    assert_eq!(rpl(&["test", dir.to_str().unwrap()]).status.code(), Some(2));
    // A program named on the command line without a golden trace fails and says how to bless.
    std::fs::copy(programs_dir().join("io.rpl"), dir.join("io.rpl")).unwrap();
    let out = rpl(&["test", dir.join("io.rpl").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stdout(&out).contains(&format!(
            "rpl test {} --bless",
            dir.join("io.rpl").display()
        )),
        "{}",
        stdout(&out)
    );
    // A program that stops with a runtime error fails.
    std::fs::write(dir.join("bad.rpl"), ".PROGRAM bad()\n    x = 1 / 0\n.END\n").unwrap();
    std::fs::write(dir.join("bad.golden.csv"), "t,j1\n").unwrap();
    let out = rpl(&["test", dir.join("bad.rpl").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stdout(&out).contains("stopped with an error"),
        "{}",
        stdout(&out)
    );
}

#[test]
fn golden_tool_columns_are_the_forward_kinematics_of_the_joint_columns() {
    // An independent check of every row: x, y, z, yaw, pitch, roll are FK of j1..j6 (these
    // programs use no TOOL or BASE), and the jaw opening stays within 0..80 mm.
    let robot = rpl::robot::load_robot("puma560").unwrap();
    for name in ["tower", "square", "arc", "io"] {
        let text =
            std::fs::read_to_string(programs_dir().join(format!("{name}.golden.csv"))).unwrap();
        for v in rows(&text) {
            let pose = rpl::kinematics::forward(&robot, &v[1..7]);
            let p = pose.translation.vector;
            for (k, c) in [p.x, p.y, p.z].iter().enumerate() {
                // Joints are rounded to 1e-6 deg: at 1 m that moves the tool by 2e-5 mm.
                assert!(
                    (c - v[7 + k]).abs() < 1e-4,
                    "{name} t = {}: {c} vs {}",
                    v[0],
                    v[7 + k]
                );
            }
            let written = rpl::geometry::trans(v[7], v[8], v[9], v[10], v[11], v[12]);
            let angle = pose.rotation.angle_to(&written.rotation).to_degrees();
            assert!(
                angle < 1e-4,
                "{name} t = {}: orientation off by {angle} deg",
                v[0]
            );
            assert!((0.0..=80.0).contains(&v[13]));
        }
    }
}

/// A directory of programs without golden files: `rpl test DIR` finds no test and names the
/// command that makes them; `rpl test DIR --bless` writes each one's first golden files and
/// says so per file; then `rpl test DIR` passes them; blessing again is not "new".
#[test]
fn bless_on_a_directory_makes_the_first_golden_files_of_new_programs() {
    let dir = scratch("bless-new");
    let dir_arg = dir.to_str().unwrap();
    for name in ["io", "square"] {
        std::fs::copy(
            programs_dir().join(format!("{name}.rpl")),
            dir.join(format!("{name}.rpl")),
        )
        .unwrap();
    }
    let out = rpl(&["test", dir_arg]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no tests under"), "{err}");
    assert!(
        err.contains(&format!(
            "2 programs have no golden trace yet; `rpl test {dir_arg} --bless`"
        )),
        "{err}"
    );

    let out = rpl(&["test", dir_arg, "--bless"]);
    assert_eq!(out.status.code(), Some(0), "{}", stdout(&out));
    let text = stdout(&out);
    for name in ["io", "square"] {
        let line = text
            .lines()
            .find(|l| {
                l.starts_with(&format!(
                    "blessed {}",
                    dir.join(format!("{name}.rpl")).display()
                ))
            })
            .unwrap_or_else(|| panic!("{name} not blessed:\n{text}"));
        assert!(line.ends_with("(new test)"), "{line}");
        // The first golden trace is the example's own (both run in the empty cell).
        let written = std::fs::read_to_string(dir.join(format!("{name}.golden.csv"))).unwrap();
        let shipped =
            std::fs::read_to_string(programs_dir().join(format!("{name}.golden.csv"))).unwrap();
        assert_eq!(written, shipped, "{name}");
    }
    assert_eq!(text.lines().last().unwrap(), "2 blessed, 0 failed");

    let out = rpl(&["test", dir_arg]);
    assert_eq!(out.status.code(), Some(0), "{}", stdout(&out));
    assert_eq!(stdout(&out).lines().last().unwrap(), "2 passed, 0 failed");
    let again = stdout(&rpl(&["test", dir_arg, "--bless"]));
    assert!(!again.contains("(new test)"), "{again}");
}

/// The report lists the tests in path order with the same lines whatever the number of
/// threads that ran them.
#[test]
fn the_report_does_not_depend_on_the_thread_count() {
    // The four shortest examples (the order matters, not the length).
    let only: Vec<String> = ["approach", "arc", "feeder", "io"]
        .map(String::from)
        .to_vec();
    let report = |jobs: Option<usize>| {
        let options = RunOptions {
            jobs,
            only: only.clone(),
            ..RunOptions::default()
        };
        let summary = run_tests(&[programs_dir()], &options).unwrap();
        assert_eq!(summary.failed(), 0);
        summary
            .results
            .iter()
            .map(|result| result.to_string())
            .collect::<String>()
    };
    let sequential = report(Some(1));
    assert_eq!(sequential.lines().count(), 4, "{sequential}");
    assert_eq!(report(Some(3)), sequential, "three threads");
    let lines: Vec<&str> = sequential.lines().collect();
    let mut sorted = lines.clone();
    sorted.sort();
    assert_eq!(lines, sorted, "path order");
}

/// `--partition K/N` deals the tests round-robin in path order: the N shares are disjoint,
/// hold every test once and differ in size by at most one. Bad values are bad usage.
#[test]
fn partitions_split_the_suite_into_disjoint_shares() {
    // The four shortest examples.
    let dir = programs_dir();
    let mut suite = vec!["test", dir.to_str().unwrap()];
    for name in ["approach", "arc", "feeder", "io"] {
        suite.extend(["--only", name]);
    }
    let all = stdout(&rpl(&suite));
    let names = |text: &str| -> Vec<String> {
        text.lines()
            .filter(|line| line.starts_with("ok "))
            .map(|line| line.split_whitespace().nth(1).unwrap().to_string())
            .collect()
    };
    let everything = names(&all);
    assert_eq!(everything.len(), 4);
    // (Other counts at the library level: `Partition` in src/golden/runner.rs.)
    for count in [3, 5] {
        let mut seen = Vec::new();
        let mut sizes = Vec::new();
        for index in 1..=count {
            let share = format!("{index}/{count}");
            let mut args = suite.clone();
            args.extend(["--partition", &share]);
            let out = rpl(&args);
            assert_eq!(
                out.status.code(),
                Some(0),
                "{index}/{count}: {}",
                stdout(&out)
            );
            let share = names(&stdout(&out));
            // Round-robin: the share holds the tests at positions index-1, index-1+count, ...
            let expected: Vec<String> = everything
                .iter()
                .skip(index - 1)
                .step_by(count)
                .cloned()
                .collect();
            assert_eq!(share, expected, "{index}/{count}");
            sizes.push(share.len());
            seen.extend(share);
        }
        seen.sort();
        assert_eq!(seen, everything, "{count} shares hold every test once");
        assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1);
    }
    // More shares than tests: an empty share passes, and says so.
    let out = rpl(&[
        "test",
        programs_dir().to_str().unwrap(),
        "--partition",
        "7/7",
        "--only",
        "io",
    ]);
    assert_eq!(out.status.code(), Some(0));
    assert!(
        stdout(&out).contains("partition 7/7 holds none of the 1 tests"),
        "{}",
        stdout(&out)
    );
    for bad in ["0/3", "4/3", "1/0", "a/b", "3"] {
        let out = rpl(&["test", programs_dir().to_str().unwrap(), "--partition", bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
    }
}
