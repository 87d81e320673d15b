//! `rpl pendant` as a user runs it: the saved module's exact content, reopening it, running it
//! with `rpl run` to the taught points, a kill during a save, bad script lines, the JSON.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn rpl(args: &[&str], dir: &Path, stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-pendant-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A JSON array of numbers.
fn nums(value: &serde_json::Value) -> Vec<f64> {
    value
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The SCARA session: every number of it is hand-derived from the robot file's modified DH
/// table (a2 = 325, a3 = 275, d1 = 387; notes Table 7.10): x = 325 cos θ1 + 275 cos(θ1 + θ2),
/// y = 325 sin θ1 + 275 sin(θ1 + θ2), z = 387 + d3, R = Rz(θ1 + θ2 + θ4). At READY (0, 90, 0, 0)
/// and d3 = -50: (325, 275, 337), R = Rz(90) with columns n = (0, 1, 0), o = (-1, 0, 0),
/// a = (0, 0, 1).
const SCARA_SCRIPT: &str = "\
enable on
jog j3 -50      ; JOINT: #p1 = (0, 90, -50, 0)
record
mode world
jog -x 25       ; (300, 275, 337)
record
hand close
record          ; the jaws only: CLOSEI
jog +z 20       ; (300, 275, 357)
record pick
hand open
record
";

const SCARA_MODULE: &str = "\
.PROGRAM scara_teach()
    MOVE #p1
    MOVES p2
    CLOSEI
    MOVES pick
    OPENI
.END
.LOCATIONS
#p1    0 90 -50 0
 p2    0 1 0   -1 0 0   0 0 1   300 275 337
 pick  0 1 0   -1 0 0   0 0 1   300 275 357
.END
";

#[test]
fn the_saved_module_is_the_v_plus_module_of_what_was_taught() {
    let dir = temp_dir("saved");
    let out = rpl(
        &[
            "pendant",
            "scara_teach.v2",
            "--robot",
            "scara",
            "--cell",
            "empty",
            "--script",
            "-",
        ],
        &dir,
        SCARA_SCRIPT,
    );
    assert!(
        out.status.success(),
        "{}{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    let saved = std::fs::read_to_string(dir.join("scara_teach.v2")).unwrap();
    assert_eq!(saved, SCARA_MODULE);
    // It is formatted as `rpl fmt` would (so STORE-then-LOAD and `rpl fmt --check` agree).
    let fmt = rpl(&["fmt", "scara_teach.v2", "--check"], &dir, "");
    assert!(fmt.status.success(), "{}", text(&fmt.stdout));
}

/// The trace rows (all columns) of a CSV.
fn trace_rows(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// The last trace row of each source line, in order of first appearance: where each statement
/// left the arm.
fn ends_by_line(rows: &[Vec<f64>]) -> Vec<(u32, Vec<f64>)> {
    let mut ends: Vec<(u32, Vec<f64>)> = Vec::new();
    for row in rows {
        let line = *row.last().unwrap() as u32;
        match ends.last_mut() {
            Some((l, r)) if *l == line => *r = row.clone(),
            _ => ends.push((line, row.clone())),
        }
    }
    ends
}

#[test]
fn rpl_run_reaches_the_taught_scara_points() {
    let dir = temp_dir("run-scara");
    let out = rpl(
        &[
            "pendant",
            "scara_teach.v2",
            "--robot",
            "scara",
            "--cell",
            "empty",
            "--script",
            "-",
        ],
        &dir,
        SCARA_SCRIPT,
    );
    assert!(out.status.success());
    let run = rpl(
        &[
            "run",
            "scara_teach.v2",
            "--robot",
            "scara",
            "--cell",
            "empty",
            "--trace",
            "t.csv",
        ],
        &dir,
        "",
    );
    assert!(run.status.success(), "{}", text(&run.stderr));
    let ends = ends_by_line(&trace_rows(&dir.join("t.csv")));
    // Columns: t, j1..j4, x, y, z, yaw, pitch, roll, hand, line. Lines 3 (MOVES p2) and 5
    // (MOVES pick) end at the hand-derived points, to the trace's 1e-6: the arm stops there
    // (CLOSEI and OPENI wait for it). MOVE #p1 (line 2) blends into MOVES p2 (continuous
    // path): #p1 is a via point, passed at the corner's rounding.
    let at = |line: u32| ends.iter().find(|(l, _)| *l == line).unwrap().1.clone();
    for (line, want) in [(3, [300.0, 275.0, 337.0]), (5, [300.0, 275.0, 357.0])] {
        let row = at(line);
        for k in 0..3 {
            assert!((row[5 + k] - want[k]).abs() <= 1e-6, "line {line}: {row:?}");
        }
        // R = Rz(90): V+ angles yaw 0, pitch 0, roll 90.
        assert!((row[10] - 90.0).abs() <= 1e-6, "line {line}: {row:?}");
    }
    // #p1 (325, 275, 337) is passed within the corner's rounding (1.23 mm here).
    let closest = trace_rows(&dir.join("t.csv"))
        .iter()
        .map(|r| ((r[5] - 325.0).powi(2) + (r[6] - 275.0).powi(2) + (r[7] - 337.0).powi(2)).sqrt())
        .fold(f64::INFINITY, f64::min);
    assert!(closest < 2.0, "{closest}");
    // CLOSEI (line 4) closes the jaws fully (nothing between them); OPENI (6) opens them.
    assert_eq!(at(4)[11], 0.0);
    assert_eq!(at(6)[11], 80.0);
}

#[test]
fn rpl_run_reaches_the_points_taught_on_the_puma_in_the_tower_cell() {
    let dir = temp_dir("run-puma");
    let script = "\
enable on
speed 100
mode free
free j2 45
free j3 -135
free j5 45
mode joint
record
mode world
jog +z 50
record
hold -x 0.6s
record
hand close
record
mode tool
jog +y 40
jog +rz 30
record
hand open
record
";
    let out = rpl(
        &["pendant", "teach.v2", "--script", "-", "--json"],
        &dir,
        script,
    );
    assert!(
        out.status.success(),
        "{}{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    let state: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let points = state["points"].as_array().unwrap();
    assert_eq!(points.len(), 4);
    let run = rpl(
        &["run", "teach.v2", "--cell", "tower", "--trace", "t.csv"],
        &dir,
        "",
    );
    assert!(run.status.success(), "{}", text(&run.stderr));
    let ends = ends_by_line(&trace_rows(&dir.join("t.csv")));
    // The program: 2 MOVE #p1, 3 MOVES p2, 4 MOVES p3, 5 CLOSEI, 6 MOVES p4, 7 OPENI.
    let module = std::fs::read_to_string(dir.join("teach.v2")).unwrap();
    let program: Vec<&str> = module.lines().take(8).map(str::trim).collect();
    assert_eq!(
        program,
        [
            ".PROGRAM teach()",
            "MOVE #p1",
            "MOVES p2",
            "MOVES p3",
            "CLOSEI",
            "MOVES p4",
            "OPENI",
            ".END"
        ]
    );
    for (point, line) in points.iter().zip([2u32, 3, 4, 6]) {
        let row = &ends.iter().find(|(l, _)| *l == line).unwrap().1;
        let value: Vec<f64> = point["value"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let want = if point["kind"] == "precision" {
            // The precision point's pose from `rpl fk`, derived from its joints alone.
            let joints: Vec<String> = value.iter().map(|v| v.to_string()).collect();
            let fk = rpl(
                &[
                    "fk",
                    "--robot",
                    "puma560",
                    "--joints",
                    &joints.join(","),
                    "--json",
                ],
                &dir,
                "",
            );
            let fk: serde_json::Value = serde_json::from_slice(&fk.stdout).unwrap();
            for (k, q) in value.iter().enumerate() {
                assert!((row[1 + k] - q).abs() <= 1e-6, "{row:?} {value:?}");
            }
            fk["trans"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect()
        } else {
            value
        };
        for k in 0..3 {
            assert!(
                (row[7 + k] - want[k]).abs() <= 1e-6,
                "line {line}: {row:?} vs {want:?}"
            );
        }
    }
}

#[test]
fn reopening_restores_the_module_and_teaching_goes_on() {
    let dir = temp_dir("reopen");
    let first = "enable on\njog j5 30\njog j2 -30\nrecord\njog j1 20\nrecord\n";
    assert!(
        rpl(&["pendant", "m.v2", "--script", "-"], &dir, first)
            .status
            .success()
    );
    let second = "enable on\njog j1 20\nrecord\n";
    let out = rpl(
        &["pendant", "m.v2", "--script", "-", "--json"],
        &dir,
        second,
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let state: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let names: Vec<&str> = state["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["#p1", "#p2", "#p3"]);
    // The third point: the arm starts at READY again, so joint 1 is at 20.
    assert_eq!(
        nums(&state["points"][2]["value"]),
        [20.0, 90.0, -90.0, 0.0, 0.0, 0.0]
    );
    let module = std::fs::read_to_string(dir.join("m.v2")).unwrap();
    assert!(
        module.starts_with(".PROGRAM m()\n    MOVE #p1\n    MOVE #p2\n    MOVE #p3\n.END\n"),
        "{module}"
    );
}

#[test]
fn a_kill_during_the_saves_never_loses_the_module() {
    let dir = temp_dir("kill");
    // Many RECORDs, each saved; the process is killed at a different moment each round. After
    // each kill the file is a whole module (the old one or a newer one) that reopens with all
    // of its points, and its program's MOVE lines match its points.
    let mut script = String::from("enable on\n");
    for _ in 0..60 {
        script.push_str("jog j1 0.5\nrecord\n");
    }
    let mut seen = 0;
    for round in 0..8u64 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
            .args(["pendant", "k.v2", "--script", "-"])
            .current_dir(&dir)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        child
            .stdin
            .take()
            .unwrap()
            .write_all(script.as_bytes())
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20 + 23 * round));
        let _ = child.kill();
        let _ = child.wait();
        let Ok(module) = std::fs::read_to_string(dir.join("k.v2")) else {
            continue;
        };
        seen += 1;
        let check = rpl(&["check", "k.v2", "--syntax-only"], &dir, "");
        assert!(
            check.status.success(),
            "round {round}: {}\n{module}",
            text(&check.stdout)
        );
        let moves = module
            .lines()
            .filter(|l| l.trim_start().starts_with("MOVE"))
            .count();
        let points = module.lines().filter(|l| l.starts_with('#')).count();
        assert_eq!(moves, points, "round {round}:\n{module}");
        let reopened = rpl(&["pendant", "k.v2", "--script", "-", "--json"], &dir, "");
        assert!(reopened.status.success(), "{}", text(&reopened.stderr));
        let state: serde_json::Value = serde_json::from_slice(&reopened.stdout).unwrap();
        assert_eq!(state["points"].as_array().unwrap().len(), points);
        std::fs::remove_file(dir.join("k.v2")).unwrap();
    }
    assert!(seen > 0, "no round got as far as a save");
}

#[test]
fn a_half_written_temporary_file_does_not_disturb_reopening() {
    let dir = temp_dir("stale");
    assert!(
        rpl(
            &["pendant", "s.v2", "--script", "-"],
            &dir,
            "enable on\njog j1 10\nrecord\n"
        )
        .status
        .success()
    );
    let before = std::fs::read_to_string(dir.join("s.v2")).unwrap();
    // What a kill in the middle of a save leaves: a partial temporary file beside the module.
    std::fs::write(
        dir.join(".s.v2.99999.0.tmp"),
        &before.as_bytes()[..before.len() / 2],
    )
    .unwrap();
    let out = rpl(&["pendant", "s.v2", "--script", "-", "--json"], &dir, "");
    assert!(out.status.success());
    let state: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        nums(&state["points"][0]["value"]),
        [10.0, 90.0, -90.0, 0.0, 0.0, 0.0]
    );
    assert_eq!(std::fs::read_to_string(dir.join("s.v2")).unwrap(), before);
}

#[test]
fn bad_script_lines_are_located_with_a_suggestion_and_the_session_goes_on() {
    let dir = temp_dir("bad");
    let script = "enable on\nrecrod\njog j2 -5\njog +q 3\nspeed 300\njog j1 5\n";
    let out = rpl(&["pendant", "--script", "-", "--json"], &dir, script);
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(stderr.contains("rpl::pendant::script"), "{stderr}");
    assert!(stderr.contains("unknown action `recrod`"), "{stderr}");
    assert!(stderr.contains("did you mean `record`?"), "{stderr}");
    assert!(stderr.contains("stdin:2:1"), "{stderr}");
    assert!(stderr.contains("unknown axis `+q`"), "{stderr}");
    assert!(stderr.contains("stdin:4:5"), "{stderr}");
    let state: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // The good lines ran: joint 2 by -5, joint 1 by 5.
    assert_eq!(nums(&state["joints"]), [5.0, 85.0, -90.0, 0.0, 0.0, 0.0]);
    let lines: Vec<u64> = state["refusals"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["line"].as_u64().unwrap())
        .collect();
    assert_eq!(lines, [2, 4, 5]);
}

/// A script's lines end at LF, CR LF or a CR alone, as in every file RPL reads: the same lines
/// run and are refused, at the same line numbers, and the excerpt shows the line on its own.
#[test]
fn script_lines_may_end_in_a_carriage_return_alone() {
    let dir = temp_dir("cr");
    for ending in ["\r\n", "\r"] {
        let script = [
            "enable on",
            "recrod",
            "jog j2 -5",
            "jog +q 3",
            "speed 300",
            "jog j1 5",
        ]
        .map(|line| format!("{line}{ending}"))
        .concat();
        let out = rpl(&["pendant", "--script", "-", "--json"], &dir, &script);
        assert_eq!(out.status.code(), Some(2), "{ending:?}");
        let stderr = text(&out.stderr);
        assert!(stderr.contains("stdin:2:1"), "{ending:?}: {stderr}");
        assert!(stderr.contains("stdin:4:5"), "{ending:?}: {stderr}");
        assert!(stderr.contains("2 │ recrod\n"), "{ending:?}: {stderr}");
        assert!(!stderr.contains('\r'), "{ending:?}: {stderr:?}");
        let state: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(nums(&state["joints"]), [5.0, 85.0, -90.0, 0.0, 0.0, 0.0]);
        let lines: Vec<u64> = state["refusals"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["line"].as_u64().unwrap())
            .collect();
        assert_eq!(lines, [2, 4, 5], "{ending:?}");
    }
}

#[test]
fn the_json_has_exactly_the_issue_s_keys() {
    let dir = temp_dir("json");
    let script = "jog j1 5\nenable on\nmode world\njog -z 0.5\nrecord\n";
    let out = rpl(&["pendant", "--script", "-", "--json"], &dir, script);
    assert_eq!(out.status.code(), Some(1), "a refused action");
    let state: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let keys = |v: &serde_json::Value| -> Vec<String> {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(
        keys(&state),
        [
            "enabled", "estop", "hand", "joints", "mode", "points", "pose", "refusals", "speed"
        ]
    );
    assert_eq!(
        keys(&state["pose"]),
        ["pitch", "roll", "x", "y", "yaw", "z"]
    );
    assert_eq!(keys(&state["hand"]), ["held", "opening"]);
    assert_eq!(keys(&state["points"][0]), ["kind", "name", "value"]);
    assert_eq!(
        keys(&state["refusals"][0]),
        ["action", "code", "line", "message"]
    );
    assert_eq!(state["mode"], "world");
    assert_eq!(state["enabled"], true);
    assert_eq!(state["estop"], false);
    assert_eq!(state["speed"].as_f64(), Some(30.0));
    assert_eq!(state["hand"]["opening"].as_f64(), Some(80.0));
    assert_eq!(state["hand"]["held"], false);
    assert_eq!(state["points"][0]["kind"], "transformation");
    assert_eq!(state["points"][0]["name"], "p1");
    assert_eq!(
        state["refusals"][0],
        serde_json::json!({
            "line": 1,
            "action": "jog j1 5",
            "code": "rpl::pendant::not_enabled",
            "message": "motion needs enable: the enable (deadman) switch is off"
        })
    );
}

#[test]
fn the_trace_and_events_are_written_as_rpl_run_writes_them() {
    let dir = temp_dir("trace");
    let script = "enable on\njog j5 30\nhand close\n";
    for name in ["a", "b"] {
        let out = rpl(
            &[
                "pendant",
                "--script",
                "-",
                "--trace",
                &format!("{name}.csv"),
                "--events",
                &format!("{name}.jsonl"),
            ],
            &dir,
            script,
        );
        assert!(out.status.success());
    }
    let a = std::fs::read(dir.join("a.csv")).unwrap();
    assert_eq!(
        a,
        std::fs::read(dir.join("b.csv")).unwrap(),
        "deterministic"
    );
    let trace = text(&a);
    assert!(trace.starts_with("t,j1,j2,j3,j4,j5,j6,x,y,z,yaw,pitch,roll,hand,line\n0.000000,0.000000,90.000000,-90.000000,"));
    // The joint move of 30 deg at 30 %: every row 4 ms after the one before.
    let times: Vec<f64> = trace
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(
        times
            .windows(2)
            .all(|w| ((w[1] - w[0]) - 0.004).abs() < 1e-9)
    );
    let events = std::fs::read_to_string(dir.join("a.jsonl")).unwrap();
    assert!(
        events.ends_with("\"kind\":\"grip\",\"line\":0,\"opening\":0.000000,\"held\":false}\n"),
        "{events}"
    );
}

#[test]
fn the_module_s_sibling_cell_file_is_its_cell() {
    let dir = temp_dir("cell");
    std::fs::write(dir.join("m.cell.toml"), "name = \"mine\"\n").unwrap();
    let out = rpl(&["pendant", "m.v2", "--script", "-"], &dir, "");
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("cell    mine\n"),
        "{}",
        text(&out.stdout)
    );
    let out = rpl(
        &["pendant", "m.v2", "--cell", "tower", "--script", "-"],
        &dir,
        "",
    );
    assert!(text(&out.stdout).contains("cell    mine\n"));
    assert!(
        text(&out.stderr).contains("--cell tower ignored"),
        "{}",
        text(&out.stderr)
    );
    let out = rpl(&["pendant", "--script", "-"], &dir, "");
    assert!(text(&out.stdout).contains("cell    empty\n"));
    // --json is for scripts; the screen needs a terminal.
    assert_eq!(rpl(&["pendant", "--json"], &dir, "").status.code(), Some(2));
    assert_eq!(rpl(&["pendant"], &dir, "").status.code(), Some(2));
}

#[test]
fn a_held_key_refused_at_a_singularity_is_not_planned_again_at_every_repeat() {
    // READY is a wrist singularity: a WORLD rotation jog is refused. Held for 50 s the key
    // repeats 1,250 times; each repeat planned the 170° rotation again to refuse it again,
    // and the scripted hold took longer than the 50 s it simulates (64 s in a release build).
    // The refusal is kept while nothing changed, so the repeats cost nothing.
    let dir = temp_dir("held-refusal");
    let (send, receive) = std::sync::mpsc::channel();
    let worker_dir = dir.clone();
    std::thread::spawn(move || {
        let out = rpl(
            &["pendant", "held.v2", "--script", "-", "--json"],
            &worker_dir,
            "enable on\nmode world\nhold +rz 50s\n",
        );
        let _ = send.send(out);
    });
    let out = receive
        .recv_timeout(std::time::Duration::from_secs(120))
        .expect("the scripted hold ends");
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let refusals = report["refusals"].as_array().unwrap();
    assert!(!refusals.is_empty());
    assert!(
        refusals
            .iter()
            .all(|r| r["code"] == "rpl::pendant::singular"),
        "{refusals:?}"
    );
    // The arm stays at READY's shoulder and elbow.
    let joints = nums(&report["joints"]);
    assert_eq!(joints[..3], [0.0, 90.0, -90.0]);
}
