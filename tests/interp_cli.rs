//! `rpl run` and `rpl eval`, run as the built binary: output, summary, files, exit status.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn rpl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .output()
        .expect("the rpl binary runs")
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn program(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("programs")
        .join(name)
        .display()
        .to_string()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-interp-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn run_prints_type_output_and_a_summary() {
    let out = rpl(&["run", &program("io.rpl")]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = stdout(&out);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "moving; output 1 on: -1");
    // 2 motions; the run ends 0.5 s after the second one (WAIT on the timer).
    assert!(
        lines
            .last()
            .unwrap()
            .starts_with("finished: 2.340 s simulated, 2 motions, tool path "),
        "{text}"
    );
}

#[test]
fn run_writes_trace_and_events_that_match_the_golden_files_and_repeat() {
    let trace = scratch("square.csv");
    let events = scratch("square.jsonl");
    let args = [
        "run",
        &program("square.rpl"),
        "--trace",
        trace.to_str().unwrap(),
        "--events",
        events.to_str().unwrap(),
    ];
    let out = rpl(&args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let first = std::fs::read(&trace).unwrap();
    let golden =
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("programs/square.golden.csv"))
            .unwrap();
    assert_eq!(first, golden);
    let out = rpl(&args);
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(std::fs::read(&trace).unwrap(), first);
    assert!(
        std::fs::read_to_string(&events)
            .unwrap()
            .contains(r#""kind":"type""#)
    );
}

#[test]
fn run_a_named_program_and_a_smaller_period() {
    let file = scratch("two.rpl");
    std::fs::write(
        &file,
        ".PROGRAM first()\n    TYPE \"first\"\n.END\n.PROGRAM second()\n    DELAY 0.1\n    TYPE \"second \", TIMER(1)\n.END\n",
    )
    .unwrap();
    let out = rpl(&["run", file.to_str().unwrap(), "second", "--dt", "0.001"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    // DELAY 0.1 at 1 ms: 100 periods.
    assert!(stdout(&out).starts_with("second 0.1\n"), "{}", stdout(&out));
    let out = rpl(&["run", file.to_str().unwrap()]);
    assert!(stdout(&out).starts_with("first\n"));
}

#[test]
fn a_runtime_error_exits_1_with_the_diagnostic() {
    let file = scratch("fail.rpl");
    std::fs::write(
        &file,
        ".PROGRAM main()\n    FAIL \"Robot NOT currently at Q_init!\"\n.END\n",
    )
    .unwrap();
    let out = rpl(&["run", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(
        err.contains("rpl::runtime::fail") && err.contains("Robot NOT currently at Q_init!"),
        "{err}"
    );
    assert!(stdout(&out).starts_with("failed: 0.000 s simulated, 0 motions"));
}

#[test]
fn bad_input_exits_2() {
    let file = scratch("syntax.rpl");
    std::fs::write(&file, ".PROGRAM main()\n    MOVE\n.END\n").unwrap();
    assert_eq!(rpl(&["run", file.to_str().unwrap()]).status.code(), Some(2));
    assert_eq!(
        rpl(&["run", "/nonexistent/file.rpl"]).status.code(),
        Some(2)
    );
    assert_eq!(
        rpl(&["run", &program("io.rpl"), "--robot", "no-such-robot"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        rpl(&["run", &program("io.rpl"), "nosuchprogram"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        rpl(&["run", &program("io.rpl"), "--dt", "0"]).status.code(),
        Some(2)
    );
    // A cell file that does not exist.
    assert_eq!(
        rpl(&["run", &program("io.rpl"), "--cell", "c.toml"])
            .status
            .code(),
        Some(2)
    );
}

#[test]
fn eval_prints_reals_strings_and_transformations() {
    let out = rpl(&["eval", "SQRT(2) * SQRT(2) + 1"]);
    assert_eq!(stdout(&out), "3\n");
    let out = rpl(&["eval", "$MID(\"robot\", 2, 3)"]);
    assert_eq!(stdout(&out), "obo\n");
    let out = rpl(&["eval", "--json", "#PPOINT(1, -2)"]);
    assert_eq!(stdout(&out), "{\"joints\":[1.0,-2.0]}\n");
    // TRANS(400,0,300,0,180,0):RZ(30): rotation Ry(180)·Rz(30) = rows (-cos30, sin30, 0),
    // (sin30, cos30, 0), (0, 0, -1).
    let out = rpl(&["eval", "--json", "TRANS(400,0,300,0,180,0):RZ(30)"]);
    assert_eq!(out.status.code(), Some(0));
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let c = 30f64.to_radians().cos();
    let want = [
        [-c, 0.5, 0.0, 400.0],
        [0.5, c, 0.0, 0.0],
        [0.0, 0.0, -1.0, 300.0],
    ];
    for (r, row) in want.iter().enumerate() {
        for (k, w) in row.iter().enumerate() {
            let got = json["matrix"][r][k].as_f64().unwrap();
            assert!((got - w).abs() < 1e-9, "[{r}][{k}] {got}");
        }
    }
    let trans: Vec<f64> = json["trans"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(
        (trans[4] - 180.0).abs() < 1e-9 && (trans[5] - 30.0).abs() < 1e-9,
        "{trans:?}"
    );
    let text = stdout(&rpl(&["eval", "TRANS(400,0,300,0,180,0):RZ(30)"]));
    assert!(
        text.contains(
            "trans  x 400.000  y 0.000  z 300.000  yaw 0.000  pitch 180.000  roll 30.000"
        ),
        "{text}"
    );
}

#[test]
fn eval_errors() {
    let out = rpl(&["eval", "1 / (2 - 2)"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("rpl::runtime::division_by_zero"));
    let out = rpl(&["eval", "1 +"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn run_reads_prompt_answers_from_stdin() {
    use std::io::Write;
    let file = scratch("prompt.rpl");
    std::fs::write(
        &file,
        ".PROGRAM p()\n    PROMPT \"n? \", n\n    TYPE \"twice \", 2 * n\n.END\n",
    )
    .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(["run", file.to_str().unwrap()])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(b"21\n").unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(
        stdout(&out).starts_with("n? 21\ntwice 42\n"),
        "{}",
        stdout(&out)
    );
}

#[test]
fn a_closed_stdout_ends_the_printing_not_the_run() {
    use std::io::Read;
    use std::process::Stdio;
    // 20,000 TYPE lines overflow any pipe buffer, so the writes after the reader has gone fail
    // with a broken pipe: `rpl run | head -1` must neither panic nor report failure.
    let path = scratch("closed_stdout.rpl");
    std::fs::write(
        &path,
        ".PROGRAM many()\n    FOR i = 1 TO 20000\n        TYPE \"line \", i\n    END\n.END\n",
    )
    .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(["run", path.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 4];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The read end is dropped here.
    let output = child.wait_with_output().unwrap();
    assert_eq!(&first, b"line");
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert!(!stderr(&output).contains("panicked"), "{}", stderr(&output));
}
