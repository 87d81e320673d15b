//! Hostile input through the `rpl` binary (issue 22): `--dt` outside its range (negative values
//! reach RPL's own check, not clap's), a golden test's `dt`, `rpl plot` on a trace with huge
//! values, `rpl eval` and `rpl fmt` on literals that overflow, `rpl fk` on joint values whose
//! pose overflows, `rpl ik` far out of reach, and a module that defines a program twice. Each
//! command runs with a wall-clock cap, so a hang fails the test.

use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Runs `rpl args` for at most `seconds`.
fn rpl_within(seconds: u64, args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the rpl binary runs");
    let started = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return child.wait_with_output().expect("output");
        }
        if started.elapsed() > Duration::from_secs(seconds) {
            let _ = child.kill();
            panic!("`rpl {}` did not end within {seconds} s", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn rpl(args: &[&str]) -> Output {
    rpl_within(60, args)
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-bounds-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn write(name: &str, text: &str) -> String {
    let path = scratch(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

const SHORT: &str = ".PROGRAM main()\n    DRIVE 1, 10, 100\n.END\n";

#[test]
fn dt_outside_its_range_is_refused_by_rpl_itself() {
    let program = write("short.rpl", SHORT);
    for dt in ["-1", "-0.004", "0", "1e-9", "0.2", "NaN", "inf"] {
        for command in ["run", "repl", "pendant"] {
            let mut args = vec![command];
            if command != "repl" {
                args.push(&program);
            }
            if command == "pendant" {
                args.extend(["--script", "STOP"]);
            }
            args.extend(["--dt", dt]);
            let out = rpl(&args);
            assert_eq!(
                out.status.code(),
                Some(2),
                "{command} --dt {dt}: {}",
                stderr(&out)
            );
            let text = stderr(&out);
            assert!(
                text.contains("--dt") && text.contains("0.0001 to 0.1 s"),
                "{command} --dt {dt}: RPL's own message, not clap's:\n{text}"
            );
            assert!(!text.contains("unexpected argument"), "{text}");
        }
    }
    // The bounds themselves run.
    for dt in ["0.0001", "0.1", "0.004"] {
        let out = rpl(&["run", &program, "--dt", dt]);
        assert_eq!(out.status.code(), Some(0), "--dt {dt}: {}", stderr(&out));
    }
}

#[test]
fn a_golden_tests_dt_is_checked_the_same_way() {
    let dir = scratch("golden-dt");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("t.rpl"), SHORT).unwrap();
    std::fs::write(dir.join("t.test.toml"), "dt = 1e-9\n").unwrap();
    // Before: a plan of 10^8 samples per degree, minutes of work.
    let out = rpl_within(60, &["test", &dir.display().to_string(), "--bless"]);
    assert_ne!(out.status.code(), Some(0), "{}", stdout(&out));
    let text = format!("{}{}", stdout(&out), stderr(&out));
    assert!(text.contains("0.0001 to 0.1 s"), "{text}");
}

#[test]
fn plot_of_a_trace_with_huge_values_finishes() {
    let program = write("plotted.rpl", SHORT);
    let trace = scratch("plotted.csv");
    let trace_text = trace.display().to_string();
    let out = rpl(&["run", &program, "--trace", &trace_text]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    // One joint value of 1e303 (the case: it never finished), and the extremes.
    for (row, value) in [(3, "1e303"), (4, "1.7e308"), (5, "-1.7e308")] {
        let mut cells: Vec<&str> = lines[row].split(',').collect();
        cells[1] = value;
        cells[7] = value;
        lines[row] = cells.join(",");
    }
    let huge = write("huge.csv", &(lines.join("\n") + "\n"));
    for format in ["svg", "png"] {
        let image = scratch(&format!("huge.{format}")).display().to_string();
        let out = rpl_within(60, &["plot", &huge, "-o", &image]);
        assert_eq!(out.status.code(), Some(0), "{format}: {}", stderr(&out));
        assert!(std::fs::metadata(&image).unwrap().len() > 1000);
    }
    // A trace with a number that is not finite is refused, not plotted.
    let mut cells: Vec<String> = lines[6].split(',').map(str::to_string).collect();
    cells[2] = "inf".into();
    lines[6] = cells.join(",");
    let bad = write("inf.csv", &(lines.join("\n") + "\n"));
    let out = rpl(&[
        "plot",
        &bad,
        "-o",
        &scratch("inf.svg").display().to_string(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("not a finite number"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn eval_never_prints_an_infinity() {
    let out = rpl(&["eval", "1e309"]);
    assert_eq!(out.status.code(), Some(2), "{}", stdout(&out));
    assert!(stderr(&out).contains("rpl::syntax::number_out_of_range"));
    assert!(!stdout(&out).contains("inf"));
    let out = rpl(&["eval", "TRANS(1e308,0,0):TRANS(1e308,0,0)"]);
    assert_eq!(out.status.code(), Some(1), "{}", stdout(&out));
    assert!(
        stderr(&out).contains("rpl::runtime::overflow"),
        "{}",
        stderr(&out)
    );
    let out = rpl(&["eval", "VAL(\"1e309\")"]);
    assert_eq!(out.status.code(), Some(1), "{}", stdout(&out));
}

#[test]
fn fmt_refuses_a_literal_that_overflows_and_keeps_the_file() {
    let text = ".PROGRAM main()\n    x = 1e309\n.END\n";
    let file = write("overflow.rpl", text);
    let out = rpl(&["fmt", &file]);
    assert_ne!(out.status.code(), Some(0));
    assert!(
        stderr(&out).contains("rpl::syntax::number_out_of_range"),
        "{}",
        stderr(&out)
    );
    // Before, the file was rewritten with `x = 1e999`.
    assert_eq!(std::fs::read_to_string(&file).unwrap(), text);
}

#[test]
fn fk_refuses_a_pose_that_overflows() {
    // Two prismatic joints along one axis: their values add up.
    let robot = write(
        "stacked.robot.toml",
        "name = \"stacked\"\ndh = \"standard\"\n\
         [[joints]]\ntype = \"prismatic\"\na = 0\nalpha = 0\nd = 0\ntheta = 0\nlimits = [0, 1000]\n\
         [[joints]]\ntype = \"prismatic\"\na = 0\nalpha = 0\nd = 0\ntheta = 0\nlimits = [0, 1000]\n",
    );
    let out = rpl(&["fk", "--robot", &robot, "--joints", "1.7e308,1.7e308"]);
    assert_eq!(out.status.code(), Some(2), "{}", stdout(&out));
    assert!(!stdout(&out).contains("inf"), "{}", stdout(&out));
    assert!(
        stderr(&out).contains("not a finite number"),
        "{}",
        stderr(&out)
    );
    // Within range it answers: 100 + 200 along z.
    let out = rpl(&["fk", "--robot", &robot, "--joints", "100,200", "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stdout(&out).contains("300"), "{}", stdout(&out));
}

#[test]
fn ik_far_out_of_reach_says_by_how_much_in_numbers() {
    for robot in ["puma560", "ur5", "scara"] {
        let out = rpl(&["ik", "--robot", robot, "--pose", "1e308,1e308,0,0,0,0"]);
        assert_eq!(out.status.code(), Some(1), "{robot}: {}", stdout(&out));
        let text = stderr(&out);
        assert!(text.contains("out_of_reach"), "{robot}: {text}");
        assert!(
            !text.contains("inf") && !text.contains("NaN"),
            "{robot}: {text}"
        );
    }
}

#[test]
fn a_huge_robot_file_is_refused_by_every_command() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/puma560.toml"))
        .unwrap()
        .replacen("a = 0\n", "a = 1e308\n", 1);
    let robot = write("huge.robot.toml", &text);
    let program = write(
        "huge.rpl",
        ".PROGRAM main()\n    MOVE #PPOINT(10, 10, 10, 10, 10, 10)\n.END\n",
    );
    for args in [
        vec!["run", &program, "--robot", &robot, "--servo", "pid"],
        vec!["fk", "--robot", &robot, "--joints", "0,0,0,0,0,0"],
        vec!["ik", "--robot", &robot, "--pose", "500,0,400,0,180,0"],
    ] {
        let out = rpl(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stdout(&out));
        assert!(
            stderr(&out).contains("rpl::robot::out_of_range"),
            "{}",
            stderr(&out)
        );
    }
}

/// `(code, line)` of every diagnostic of a `rpl check --format json` report.
fn check_findings(output: &Output) -> Vec<(String, u64)> {
    let report: serde_json::Value = serde_json::from_str(&stdout(output)).expect("JSON");
    report["diagnostics"]
        .as_array()
        .expect("diagnostics")
        .iter()
        .map(|d| {
            (
                d["code"].as_str().unwrap().to_string(),
                d["line"].as_u64().unwrap(),
            )
        })
        .collect()
}

/// `(code, line)` of every rendered diagnostic of `rpl run`'s standard error (the code line,
/// then the `[file:line:column]` of its source window).
fn run_findings(output: &Output, file: &str) -> Vec<(String, u64)> {
    let name = std::path::Path::new(file)
        .file_name()
        .unwrap()
        .to_str()
        .unwrap();
    let text = stderr(output);
    let mut found = Vec::new();
    let mut code = None;
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with("rpl::") {
            code = Some(line.to_string());
        } else if let Some(at) = line.find(&format!("{name}:"))
            && let Some(code) = code.take()
        {
            let rest = &line[at + name.len() + 1..];
            let number = rest.split(':').next().unwrap().parse().unwrap();
            found.push((code, number));
        }
    }
    found
}

#[test]
fn run_and_check_load_a_module_with_errors_alike() {
    // One rule for both commands: a module is loaded as V+'s LOAD loads it (eV+ OS Reference
    // Guide, LOAD): a program already in memory keeps its first definition (the second is
    // `rpl::syntax::duplicate_program`), a program with a syntax error is loaded as not
    // executable. `rpl run` runs what is loaded; `rpl check` dry-runs the same memory, so both
    // report the same problems at the same lines, and the syntax error fails the check.
    let twice = write(
        "twice.rpl",
        ".PROGRAM main()\n    CALL b()\n    TYPE \"after\"\n.END\n.PROGRAM b()\n    TYPE 1/0\n.END\n.PROGRAM B()\n    TYPE \"second\"\n.END\n",
    );
    let bad_line = write(
        "bad_line.rpl",
        ".PROGRAM main()\n    TYPE \"one\"\n    CALL b()\n    TYPE \"two\"\n.END\n.PROGRAM b()\n    x = = 3\n.END\n",
    );
    let cases = [
        (
            &twice,
            vec![
                ("rpl::syntax::duplicate_program", 8),
                // The first definition runs: its division by zero, never the second's TYPE.
                ("rpl::runtime::division_by_zero", 6),
            ],
        ),
        (
            &bad_line,
            vec![
                ("rpl::syntax::expected_expression", 7),
                ("rpl::runtime::not_executable", 3),
            ],
        ),
    ];
    for (file, want) in cases {
        let want: Vec<(String, u64)> = want.iter().map(|(c, l)| (c.to_string(), *l)).collect();
        let run = rpl(&["run", file]);
        assert_eq!(run.status.code(), Some(1), "{}", stderr(&run));
        assert!(!stdout(&run).contains("second"), "{}", stdout(&run));
        assert!(!stdout(&run).contains("after"), "{}", stdout(&run));
        assert!(!stdout(&run).contains("two"), "{}", stdout(&run));
        assert_eq!(run_findings(&run, file), want, "rpl run {file}");
        let check = rpl(&["check", file, "--format", "json"]);
        assert_eq!(check.status.code(), Some(1), "{}", stderr(&check));
        assert_eq!(check_findings(&check), want, "rpl check {file}");
    }
    // A syntax error in a program that is never called: `rpl run` runs the others (exit 0),
    // `rpl check` still dry-runs them and fails on the syntax error alone.
    let uncalled = write(
        "uncalled.rpl",
        ".PROGRAM main()\n    TYPE \"one\"\n.END\n.PROGRAM b()\n    x = = 3\n.END\n",
    );
    let run = rpl(&["run", &uncalled]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert_eq!(stdout(&run).lines().next(), Some("one"));
    let check = rpl(&["check", &uncalled, "--format", "json"]);
    assert_eq!(check.status.code(), Some(1));
    assert_eq!(
        check_findings(&check),
        vec![("rpl::syntax::expected_expression".to_string(), 5)]
    );
    let report: serde_json::Value = serde_json::from_str(&stdout(&check)).unwrap();
    let dry_run = &report["files"][0]["programs"][0];
    assert_eq!(dry_run["program"], "main", "{dry_run}");
}

#[test]
fn rpl_check_reports_a_motion_longer_than_an_hour_with_the_planners_code_and_help() {
    // 100 mm at 1e-4 mm/s: 10^6 s. The dry run called it `rpl::dryrun::bad_motion` with the
    // help "see the planner's message" before; it is the planner's own error, with its help.
    let file = write(
        "forever_line.rpl",
        ".PROGRAM main()\n    MOVE TRANS(500, 0, 400, 0, 180, 0)\n    SPEED 1E-4 MMPS\n    MOVES TRANS(500, 100, 400, 0, 180, 0)\n    TYPE \"after\"\n.END\n",
    );
    let check = rpl(&["check", &file, "--format", "json"]);
    assert_eq!(check.status.code(), Some(1), "{}", stderr(&check));
    let report: serde_json::Value = serde_json::from_str(&stdout(&check)).expect("JSON");
    let problems: Vec<&serde_json::Value> = report["diagnostics"]
        .as_array()
        .expect("diagnostics")
        .iter()
        .collect();
    assert_eq!(problems.len(), 1, "{problems:?}");
    let problem = problems[0];
    assert_eq!(problem["code"], "rpl::motion::too_long", "{problem}");
    assert_eq!(problem["line"], 4, "{problem}");
    let message = problem["message"].as_str().unwrap();
    assert!(message.contains("1000000.000 s"), "{message}");
    let help = problem["help"].as_str().unwrap();
    assert!(help.contains("raise SPEED"), "{help}");
}
