//! Continuous-path motion (V+ CP, issue 16) as a program sees it: consecutive motions blend,
//! with their corners rounded by the documented amount; the statements that break the path
//! stop the arm on its target; the CP switch and CPON/CPOFF; long generated paths; segments
//! too short for a transition; `rpl check`'s dry run. Expected values come from the program's
//! own numbers (speeds, accelerations, geometry) and the formulas of README "Continuous path",
//! not from the code.

use std::path::Path;

use rpl::cell::{Cell, ScriptedInput};
use rpl::interp::{BufferHost, Engine, EngineOptions, RunOutcome, load};
use rpl::robot::{Robot, load_robot};
use rpl::sim::{EventFile, ServoMode, SharedBuffer, TraceFile};

const DT: f64 = 0.004;

/// A finished run: the trace (header and rows), the events (JSON), the TYPE output.
struct Run {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
    events: Vec<serde_json::Value>,
    output: Vec<String>,
    outcome: RunOutcome,
}

impl Run {
    fn column(&self, name: &str) -> usize {
        self.header.iter().position(|c| c == name).unwrap()
    }

    fn position(&self, row: usize) -> [f64; 3] {
        let (x, y, z) = (self.column("x"), self.column("y"), self.column("z"));
        [self.rows[row][x], self.rows[row][y], self.rows[row][z]]
    }

    /// Tool speed between row `row - 1` and `row`, mm/s.
    fn speed(&self, row: usize) -> f64 {
        distance(self.position(row), self.position(row - 1)) / DT
    }

    fn line(&self, row: usize) -> u32 {
        self.rows[row][self.column("line")] as u32
    }

    /// The first row of the motion (or waiting statement) at source line `line`.
    fn first_row_of(&self, line: u32) -> usize {
        (0..self.rows.len())
            .find(|&r| self.line(r) == line)
            .unwrap_or_else(|| panic!("no row of line {line}"))
    }

    fn blends(&self) -> Vec<&serde_json::Value> {
        self.events
            .iter()
            .filter(|e| e["kind"] == "blend")
            .collect()
    }

    fn duration(&self) -> f64 {
        self.rows.last().unwrap()[0]
    }

    /// The closest row to `point` from `from` on, and its distance.
    fn closest(&self, point: [f64; 3], from: usize) -> (usize, f64) {
        (from..self.rows.len())
            .map(|r| (r, distance(self.position(r), point)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap()
    }
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn engine(source: &str, robot: Robot, cell: Cell) -> (Engine, SharedBuffer, SharedBuffer) {
    engine_with(source, robot, cell, ServoMode::Ideal)
}

/// An engine for `source` whose joints follow the plan as `servo` says (the trace with the
/// servo columns under the PID servo).
fn engine_with(
    source: &str,
    robot: Robot,
    cell: Cell,
    servo: ServoMode,
) -> (Engine, SharedBuffer, SharedBuffer) {
    let joints = robot.dof();
    let (mut engine, _) = load(source, "test.rpl", robot, EngineOptions::default())
        .unwrap_or_else(|p| panic!("{:?}", p.diagnostics));
    engine.controller_mut().set_cell(cell);
    engine.controller_mut().set_servo(servo).unwrap();
    let trace = SharedBuffer::default();
    let events = SharedBuffer::default();
    let sink = match servo {
        ServoMode::Pid => TraceFile::with_servo_columns(trace.clone(), joints),
        _ => TraceFile::new(trace.clone(), joints),
    };
    engine
        .controller_mut()
        .set_trace_sink(Box::new(sink.unwrap()));
    engine
        .controller_mut()
        .set_event_sink(Box::new(EventFile::new(events.clone())));
    (engine, trace, events)
}

fn finish(mut engine: Engine, trace: SharedBuffer, events: SharedBuffer) -> Run {
    let mut host = BufferHost::default();
    engine.start(None, Vec::new()).unwrap();
    let outcome = loop {
        match engine.run_to_end(&mut host, 50_000_000) {
            RunOutcome::Paused { .. } => engine.resume(),
            other => break other,
        }
    };
    engine.controller_mut().finish_output().unwrap();
    let text = String::from_utf8(trace.bytes()).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let events = String::from_utf8(events.bytes())
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    Run {
        header,
        rows,
        events,
        output: host.lines,
        outcome,
    }
}

fn run(source: &str) -> Run {
    let (engine, trace, events) = engine(source, load_robot("puma560").unwrap(), Cell::empty());
    finish(engine, trace, events)
}

fn finished(run: &Run) {
    assert!(
        matches!(run.outcome, RunOutcome::Finished(_)),
        "{:?}",
        run.outcome
    );
}

/// Joint speeds and accelerations by finite differences of the trace's joints (6 decimals:
/// a rounding of 1e-6 deg in a position is 2.5e-4 deg/s and 0.125 deg/s² at 4 ms).
fn assert_joint_limits(run: &Run, robot: &Robot) {
    let joints: Vec<usize> = (1..=robot.dof())
        .map(|j| run.column(&format!("j{j}")))
        .collect();
    for r in 1..run.rows.len() {
        for (j, joint) in robot.joints.iter().enumerate() {
            let q = |row: usize| run.rows[row][joints[j]];
            let speed = (q(r) - q(r - 1)).abs() / DT;
            assert!(
                speed <= joint.max_velocity + 1e-3,
                "row {r} joint {}: {speed}",
                j + 1
            );
            if r + 1 < run.rows.len() {
                let accel = (q(r + 1) - 2.0 * q(r) + q(r - 1)).abs() / (DT * DT);
                assert!(
                    accel <= joint.max_acceleration + 0.5,
                    "row {r} joint {}: {accel} deg/s²",
                    j + 1
                );
            }
        }
    }
}

/// The square of the issue: four MOVES at 200 mm/s around a 200 mm square (z = 400, in front
/// of the PUMA, clear of its wrist singularity at y = 0), from rest at its first corner. ACCEL
/// 50, 50 (1000 mm/s² of tool acceleration and deceleration) keeps the two ramps of every
/// corner within the joints' limits together, so every corner is blended as planned.
const SQUARE: &str = ".PROGRAM square()
    c0 = TRANS(450, -250, 400, 0, 180, 0)
    MOVE c0
    BREAK
    SPEED 200 MMPS ALWAYS
    ACCEL 50, 50
    MOVES SHIFT(c0 BY 200, 0, 0)
    MOVES SHIFT(c0 BY 200, 200, 0)
    MOVES SHIFT(c0 BY 0, 200, 0)
    MOVES c0
    BREAK
.END
";

fn with_cp_off(source: &str) -> String {
    let at = source.find('\n').unwrap() + 1;
    format!("{}    DISABLE CP\n{}", &source[..at], &source[at..])
}

#[test]
fn a_square_of_four_moves_at_200_mmps_rounds_every_corner_by_the_documented_amount() {
    let robot = load_robot("puma560").unwrap();
    let on = run(SQUARE);
    let off = run(&with_cp_off(SQUARE));
    finished(&on);
    finished(&off);
    // Each side: 200 mm at 200 mm/s with 0.2 s ramps (200 / 1000): 1 + 0.2 = 1.2 s, whole
    // periods. The ramps overlap fully at each corner: T = 0.2 s.
    let (v, a, overlap) = (200.0, 1000.0, 0.2);
    let blends = on.blends();
    assert_eq!(blends.len(), 3, "{blends:?}");
    for blend in &blends {
        assert!((blend["overlap"].as_f64().unwrap() - overlap).abs() < 1e-9);
    }
    assert!(off.blends().is_empty());
    // Cycle time: three overlaps shorter than stopping at every corner.
    assert!((off.duration() - on.duration() - 3.0 * overlap).abs() < 1e-9);
    assert!(on.duration() < off.duration());
    // The corner deviation: sin(θ/2)·a·T²/4 for equal ramps and a turn of θ = 90°, at the
    // middle of the overlap (a control sample here: T/2 = 25 periods).
    let expected = (45f64).to_radians().sin() * a * overlap * overlap / 4.0;
    assert!((expected - 7.0711).abs() < 1e-4);
    let first = on.first_row_of(7);
    for corner in [
        [650.0, -250.0, 400.0],
        [650.0, -50.0, 400.0],
        [450.0, -50.0, 400.0],
    ] {
        let (_, deviation) = on.closest(corner, first);
        assert!(
            (deviation - expected).abs() < 0.01,
            "{corner:?}: {deviation}"
        );
        // With CP off the arm passes through the corner.
        assert!(off.closest(corner, 0).1 < 1e-6);
    }
    // Through every corner the tool keeps at least 70 % of 200 mm/s (at a 90° corner with
    // equal ramps it is v·cos 45° = 141.4 mm/s at the middle) and never goes faster than it.
    let last = on.rows.len() - 1;
    let cruise = first + (overlap / DT) as usize;
    let braking = last - (overlap / DT) as usize;
    for r in cruise..braking {
        let speed = on.speed(r);
        assert!(speed >= 0.7 * v, "row {r}: {speed} mm/s");
        assert!(speed <= v + 1e-3, "row {r}: {speed} mm/s");
    }
    assert!(
        (0.7..0.71).contains(
            &(((cruise..braking).map(|r| on.speed(r))).fold(f64::INFINITY, f64::min) / v)
        )
    );
    assert_joint_limits(&on, &robot);
    // The trace's line column names the motion being entered from the start of its blend.
    for blend in &blends {
        let t = blend["t"].as_f64().unwrap();
        let row = (t / DT).round() as usize;
        assert_eq!(on.line(row), blend["from"].as_u64().unwrap() as u32);
        assert_eq!(on.line(row + 1), blend["line"].as_u64().unwrap() as u32);
    }
}

#[test]
fn statements_between_motions_that_do_not_wait_keep_the_blend() {
    for between in [
        "SIGNAL 1",
        "TYPE \"here\"",
        "x = 1",
        "WAIT TIMER(1) >= 0",
        "SPEED 100 MMPS",
        "CPON",
    ] {
        let source = format!(
            ".PROGRAM main()
    MOVE TRANS(500, -250, 400, 0, 180, 0)
    BREAK
    SPEED 100 MMPS ALWAYS
    MOVES TRANS(600, -250, 400, 0, 180, 0)
    {between}
    MOVES TRANS(600, -150, 400, 0, 180, 0)
    BREAK
.END
"
        );
        let run = run(&source);
        finished(&run);
        assert_eq!(run.blends().len(), 1, "{between}");
        if between == "SIGNAL 1" {
            // Forward processing: the signal goes on as the motion before it starts, before
            // the blend.
            let signal = run.events.iter().find(|e| e["kind"] == "signal").unwrap();
            assert!(signal["t"].as_f64().unwrap() < run.blends()[0]["t"].as_f64().unwrap());
        }
    }
}

/// `MOVES a`, then `statement`, then `MOVES b`: the arm must come to rest exactly on `a`.
fn stops_on_the_target(statement: &str, inputs: &[ScriptedInput]) -> Run {
    let source = format!(
        ".PROGRAM main()
    MOVE TRANS(500, -250, 400, 0, 180, 0)
    BREAK
    SPEED 100 MMPS ALWAYS
    MOVES TRANS(600, -250, 400, 0, 180, 0)
    {statement}
    MOVES TRANS(600, -150, 400, 0, 180, 0)
    BREAK
.END

.PROGRAM handler()
    RETURN
.END
"
    );
    let mut cell = Cell::empty();
    cell.events = inputs.to_vec();
    let (engine, trace, events) = engine(&source, load_robot("puma560").unwrap(), cell);
    finish(engine, trace, events)
}

#[test]
fn each_statement_that_breaks_continuous_path_stops_the_arm_on_its_target() {
    let target = [600.0, -250.0, 400.0];
    for statement in [
        "BREAK",
        "DELAY 0.1",
        "OPENI",
        "CLOSEI",
        "RELAXI",
        "GRASP -1",
        "TOOL TRANS(0, 0, 0)",
        "BASE 0, 0, 0, 0",
        "CPOFF",
        // The robot detached (V+ waits for the motion), then attached again for the last line.
        "DETACH\n    ATTACH",
        "PAUSE",
        // Not satisfied before the motion ends (the line runs from 1.224 s to 2.412 s).
        "WAIT TIMER(1) > 4",
        "HALT",
        "STOP",
    ] {
        let run = stops_on_the_target(statement, &[]);
        finished(&run);
        assert!(run.blends().is_empty(), "{statement}");
        let first = run.first_row_of(5);
        let (row, miss) = run.closest(target, first);
        assert!(miss < 1e-6, "{statement}: {miss} mm from the target");
        // At rest there: the last period of the motion moves less than a period of its
        // ramp's end (1000·dt²/2 mm at 2000 mm/s²), the next nothing or as little.
        assert!(
            run.speed(row) < 2000.0 * DT,
            "{statement}: {} mm/s",
            run.speed(row)
        );
        if matches!(statement, "HALT" | "STOP") {
            assert_eq!(row, run.rows.len() - 1, "{statement}: nothing after it");
        }
    }
    // The end of the program, and a guarded motion (its guard never fires).
    let run = run(".PROGRAM main()
    MOVE TRANS(500, -250, 400, 0, 180, 0)
    SPEED 100 MMPS ALWAYS
    MOVES TRANS(600, -250, 400, 0, 180, 0) UNTIL SIG(1001)
    MOVES TRANS(600, -150, 400, 0, 180, 0)
    MOVES TRANS(600, -250, 400, 0, 180, 0)
.END
");
    finished(&run);
    // The first MOVE blends into the guarded line; nothing blends out of the guarded one.
    let blends = run.blends();
    assert!(blends.iter().all(|b| b["from"] != 4), "{blends:?}");
    let last = run.rows.len() - 1;
    assert!(distance(run.position(last), target) < 1e-6);
}

#[test]
fn cpoff_before_a_motion_makes_it_end_at_rest_and_cpoff_always_every_one() {
    let once = stops_on_the_target("SIGNAL 1", &[]);
    assert_eq!(once.blends().len(), 1);
    let source = |mode: &str| {
        format!(
            ".PROGRAM main()
    MOVE TRANS(500, -250, 400, 0, 180, 0)
    BREAK
    SPEED 100 MMPS ALWAYS
    {mode}
    MOVES TRANS(600, -250, 400, 0, 180, 0)
    MOVES TRANS(600, -150, 400, 0, 180, 0)
    MOVES TRANS(500, -150, 400, 0, 180, 0)
    BREAK
.END
"
        )
    };
    // CPOFF: the next motion ends at rest, the one after it blends again.
    let run_once = run(&source("CPOFF"));
    let blends = run_once.blends();
    assert_eq!(blends.len(), 1);
    assert_eq!(blends[0]["from"], 7);
    assert!(run_once.closest([600.0, -250.0, 400.0], 0).1 < 1e-6);
    // CPOFF ALWAYS: no motion blends, until CPON ALWAYS.
    assert!(run(&source("CPOFF ALWAYS")).blends().is_empty());
    assert_eq!(run(&source("CPON ALWAYS")).blends().len(), 2);
}

#[test]
fn the_cp_switch_is_enabled_and_disabled_by_statements_and_read_by_switch() {
    let run = run(".PROGRAM main()
    TYPE SWITCH(CP)
    DISABLE CP
    TYPE SWITCH(CP)
    MOVE TRANS(500, -250, 400, 0, 180, 0)
    MOVE TRANS(600, -250, 400, 0, 180, 0)
    MOVE TRANS(600, -150, 400, 0, 180, 0)
    BREAK
    ENABLE CP
    TYPE SWITCH(CP)
    MOVE TRANS(500, -250, 400, 0, 180, 0)
    MOVE TRANS(500, -150, 300, 0, 180, 0)
    BREAK
.END
");
    finished(&run);
    assert_eq!(run.output, vec!["-1", "0", "-1"]);
    // Only the pair after ENABLE CP blends.
    let blends = run.blends();
    assert_eq!(blends.len(), 1, "{blends:?}");
    assert_eq!(blends[0]["line"], 12);
}

#[test]
fn reacti_and_brake_stop_the_arm_on_the_path() {
    // An input at 1.5 s, while the first line runs (1.224 s to 2.412 s): REACTI stops the
    // arm on the line and skips the motion statement it interrupted.
    let input = ScriptedInput {
        t: 1.5,
        signal: 1001,
        on: true,
    };
    let run = stops_on_the_target("REACTI 1001, handler", &[input]);
    finished(&run);
    assert!(run.blends().is_empty());
    let stop = run
        .events
        .iter()
        .find(|e| e["kind"] == "stop")
        .expect("a stop");
    assert_eq!(stop["reason"], "reacti");
    // Stopped on the first line, short of its target, and the second never ran.
    let last = run.rows.len() - 1;
    let p = run.position(last);
    assert!((p[1] + 250.0).abs() < 1e-6 && p[0] < 600.0 - 1.0, "{p:?}");
    assert!(run.speed(last) < 2000.0 * DT);
    // BRAKE: the arm stops where it is (a stop event), and the next motion starts from there.
    let run = stops_on_the_target("WAIT TIMER(1) > 1.5\n    BRAKE", &[]);
    finished(&run);
    assert!(run.events.iter().any(|e| e["reason"] == "brake"));
    assert!(run.blends().is_empty());
    let second = run.first_row_of(8);
    let p = run.position(second - 1);
    assert!(p[0] < 600.0 - 1.0, "braked short of the target: {p:?}");
    let last = run.rows.len() - 1;
    assert!(distance(run.position(last), [600.0, -150.0, 400.0]) < 1e-6);
}

#[test]
fn a_joint_move_blends_into_a_line() {
    let robot = load_robot("puma560").unwrap();
    let run = run(".PROGRAM main()
    MOVE TRANS(500, -250, 400, 0, 180, 0)
    SPEED 150 MMPS
    MOVES TRANS(500, -100, 400, 0, 180, 0)
    BREAK
.END
");
    finished(&run);
    let blends = run.blends();
    assert_eq!(blends.len(), 1);
    assert_eq!(
        (blends[0]["from"].clone(), blends[0]["line"].clone()),
        (2.into(), 4.into())
    );
    // The arm does not stop between them: from the joint move's cruise to the end of the
    // blend the tool never comes to rest.
    let t = blends[0]["t"].as_f64().unwrap();
    let overlap = blends[0]["overlap"].as_f64().unwrap();
    let (start, end) = (
        (t / DT).round() as usize,
        ((t + overlap) / DT).round() as usize,
    );
    assert!((start..=end).all(|r| run.speed(r) > 5.0));
    // After the blend the tool is on the line (x = 500, z = 400), up to its target.
    for r in end + 1..run.rows.len() {
        let p = run.position(r);
        assert!(
            (p[0] - 500.0).abs() < 1e-5 && (p[2] - 400.0).abs() < 1e-5,
            "{r}: {p:?}"
        );
    }
    assert!(distance(run.position(run.rows.len() - 1), [500.0, -100.0, 400.0]) < 1e-6);
    assert_joint_limits(&run, &robot);
}

#[test]
fn a_thousand_moves_along_a_one_metre_arc_take_length_over_speed() {
    // A gantry (tests/fixtures/cp/gantry.robot.toml: x, y, z slides) traces 1,000 MOVES
    // through points 20 mm apart on a circle of 1 m radius (0.02 rad of arc apart: chords of
    // 2000·sin(0.01) = 19.9997 mm) at 100 mm/s, from rest on the circle to rest.
    let robot = load_robot(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures/cp/gantry.robot.toml")
            .display()
            .to_string(),
    )
    .unwrap();
    let source = ".PROGRAM arc()
    MOVE TRANS(1000, 0, 500, 0, 90, 0)
    BREAK
    SPEED 100 MMPS ALWAYS
    t0 = TIMER(1)
    FOR k = 1 TO 1000
        a = k * 0.02 * 180 / PI
        MOVES TRANS(1000 * COS(a), 1000 * SIN(a), 500, 0, 90, 0)
    END
    BREAK
    TYPE TIMER(1) - t0
.END
";
    let (engine, trace, events) = engine(source, robot.clone(), Cell::empty());
    let run = finish(engine, trace, events);
    finished(&run);
    assert_eq!(run.blends().len(), 999);
    let took: f64 = run.output[0].parse().unwrap();
    // Length over speed, plus the first acceleration and the last deceleration (each
    // 100 / 2000 = 0.05 s at the nominal tool acceleration).
    let length = 1000.0 * 2000.0 * 0.01f64.sin();
    let expected = length / 100.0 + 0.05 + 0.05;
    assert!(
        (took - expected).abs() <= 0.05 * expected,
        "{took} s against {expected} s"
    );
    // With CP off it stops at every point: about 1000 · (0.2 + 0.05) s.
    assert!(took < 0.85 * 1000.0 * 0.25);
    assert_joint_limits(&run, &robot);
}

#[test]
fn segments_too_short_for_a_transition_stop_momentarily() {
    // Straight lines, one after the other along x: a 0.3 mm segment lasts 2·√(0.3/2000) =
    // 24.5 ms (28 ms in whole periods), under the V+ 32 ms; a 0.6 mm one 34.6 ms (36 ms).
    for (length, blends) in [(0.3, 0), (0.6, 2)] {
        let run = run(&format!(
            ".PROGRAM main()
    MOVE TRANS(500, -250, 400, 0, 180, 0)
    BREAK
    MOVES TRANS(600, -250, 400, 0, 180, 0)
    MOVES TRANS({}, -250, 400, 0, 180, 0)
    MOVES TRANS({}, -250, 400, 0, 180, 0)
    BREAK
.END
",
            600.0 + length,
            700.0 + length
        ));
        finished(&run);
        assert_eq!(run.blends().len(), blends, "{length} mm");
        if blends == 0 {
            // At rest on both ends of the short segment.
            for point in [[600.0, -250.0, 400.0], [600.0 + length, -250.0, 400.0]] {
                assert!(run.closest(point, 0).1 < 1e-6, "{point:?}");
            }
        }
    }
    // Joint-interpolated: 16 ms. DRIVE 1 by 0.01° (joint 1: 300 deg/s²): 11.5 ms, 12 ms in
    // whole periods; by 0.05°: 25.8 ms, 28 ms.
    for (change, blends) in [(0.01, 0), (0.05, 2)] {
        let run = run(&format!(
            ".PROGRAM main()
    DRIVE 1, 20, 100
    DRIVE 1, {change}, 100
    DRIVE 2, -20, 100
    BREAK
.END
"
        ));
        finished(&run);
        assert_eq!(run.blends().len(), blends, "{change}°");
    }
}

#[test]
fn under_the_pid_servo_the_arm_settles_at_a_stop_within_fine_or_coarse() {
    let robot = load_robot("puma560").unwrap();
    let settle = |tolerance: &str| {
        let source = format!(
            ".PROGRAM main()
    MOVE TRANS(500, -250, 400, 0, 180, 0)
    BREAK
    {tolerance}
    MOVES TRANS(600, -250, 400, 0, 180, 0)
    BREAK
    MOVES TRANS(600, -150, 400, 0, 180, 0)
    BREAK
.END
"
        );
        let (mut engine, trace, events) =
            engine_with(&source, robot.clone(), Cell::empty(), ServoMode::Pid);
        // Without feedforward the joints lag the plan enough to need settling at a stop.
        for joint in engine.controller_mut().servo_mut().unwrap().joints_mut() {
            joint.set_feedforward(false);
        }
        let run = finish(engine, trace, events);
        finished(&run);
        // The row before the next motion starts: the joints' tracking errors then.
        let row = run.first_row_of(7) - 1;
        let worst = (1..=6)
            .map(|j| run.rows[row][run.column(&format!("e{j}"))].abs())
            .fold(0.0, f64::max);
        (run.rows[row][0], worst)
    };
    let (t_fine, fine) = settle("FINE");
    let (t_coarse, coarse) = settle("COARSE");
    let (t_nonull, _) = settle("NONULL");
    // FINE: 0.01 deg; COARSE: 0.05 deg (its standard tolerances); NONULL does not wait.
    assert!(fine <= 0.01, "{fine}");
    assert!(coarse <= 0.05, "{coarse}");
    assert!(
        t_nonull <= t_coarse && t_coarse <= t_fine,
        "{t_nonull} {t_coarse} {t_fine}"
    );
    assert!(t_nonull < t_fine);
    // COARSE 20: a fifth of the standard, tighter than FINE here.
    let (_, tight) = settle("COARSE 20");
    assert!(tight <= 0.05 * 0.2 + 1e-12, "{tight}");
}

#[test]
fn after_panic_and_proceed_the_motion_that_was_queued_starts_from_rest() {
    use rpl::monitor::{Session, SessionOptions};
    let dir = std::env::temp_dir().join(format!("rpl-cp-panic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("panic.rpl");
    std::fs::write(
        &file,
        ".PROGRAM main()
    MOVE TRANS(500, -250, 400, 0, 180, 0)
    BREAK
    SPEED 100 MMPS ALWAYS
    MOVES TRANS(600, -250, 400, 0, 180, 0)
    MOVES TRANS(600, -150, 400, 0, 180, 0)
    BREAK
.END
",
    )
    .unwrap();
    let mut session = Session::new(load_robot("puma560").unwrap(), SessionOptions::default());
    for line in [format!("LOAD {}", file.display()), "EXECUTE main".into()] {
        let out = session.handle_line(&line);
        assert_eq!(out.errors, 0, "{}", out.text);
    }
    // 0.2 s into the first line (the second is queued behind it), PANIC, then PROCEED.
    let before = session.engine().controller().ticks();
    while session.engine().controller().motions() < 2 {
        session.advance(1);
    }
    assert!(session.engine().controller().ticks() - before < 1000);
    session.advance(50);
    assert_eq!(session.engine().controller().queued_motion(), Some(3));
    session.handle_line("PANIC");
    assert!(!session.engine().controller().is_moving());
    assert_eq!(session.engine().controller().queued_motion(), None);
    // The program stops before its next statement: the motion statement, again.
    let out = session.advance(1);
    assert!(out.text.contains("MOVES TRANS(600, -150"), "{}", out.text);
    assert!(session.engine().is_paused());
    session.handle_line("PROCEED");
    let out = session.run_until_stopped();
    assert_eq!(out.errors, 0, "{}", out.text);
    // The second motion ran, from where the arm had stopped, to its target.
    let here = session.engine().here().translation.vector;
    assert!((here - nalgebra::Vector3::new(600.0, -150.0, 400.0)).norm() < 1e-6);
    assert_eq!(session.engine().controller().motions(), 3);
    assert_eq!(session.engine().controller().queued_motion(), None);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The example programs' golden traces (re-blessed with blending) keep every joint within its
/// velocity and acceleration limits, by finite differences of the blessed rows.
#[test]
fn the_example_programs_golden_traces_stay_within_the_joint_limits() {
    let robot = load_robot("puma560").unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("programs");
    for program in ["approach", "arc", "feeder", "io", "square", "tower"] {
        let text = std::fs::read_to_string(dir.join(format!("{program}.golden.csv"))).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap().split(',').map(String::from).collect();
        let rows = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        let run = Run {
            header,
            rows,
            events: Vec::new(),
            output: Vec::new(),
            outcome: RunOutcome::Finished(rpl::interp::Finish::End),
        };
        assert_joint_limits(&run, &robot);
    }
}

/// `rpl check`'s dry run blends as `rpl run` does (the same cycle time) and reports each
/// motion once, at its line, analysed from where it starts: the previous motion's target, so
/// the per-motion slowdowns of `programs/square.rpl` (two of its sides are slowed by the
/// joints' limits) are those of the same program with CP off, each motion planned from rest.
#[test]
fn the_dry_run_of_rpl_check_blends_and_reports_each_motion_from_its_start() {
    let dir = std::env::temp_dir().join(format!("rpl-cp-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let check = |name: &str, source: &str| -> serde_json::Value {
        let path = dir.join(name);
        std::fs::write(&path, source).unwrap();
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_rpl"))
            .args(["check", "--format", "json"])
            .arg(&path)
            .output()
            .unwrap();
        assert!(output.status.success(), "{output:?}");
        let report: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
        report["files"][0]["programs"][0].clone()
    };
    let square =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("programs/square.rpl"))
            .unwrap();
    let off_source = square.replacen("    AUTO side\n", "    AUTO side\n    DISABLE CP\n", 1);
    assert_ne!(off_source, square);
    let on = check("square_on.rpl", &square);
    let off = check("square_off.rpl", &off_source);
    let cycle = |report: &serde_json::Value| report["cycle_time"].as_f64().unwrap();
    let (engine, trace, events) = engine(&square, load_robot("puma560").unwrap(), Cell::empty());
    let ran = finish(engine, trace, events);
    finished(&ran);
    assert!((cycle(&on) - ran.duration()).abs() < 1e-9, "{on}");
    assert!(cycle(&on) < cycle(&off));
    let motions = |report: &serde_json::Value| -> Vec<(u64, String, Option<f64>)> {
        report["motion_list"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| {
                (
                    m["line"].as_u64().unwrap(),
                    m["kind"].as_str().unwrap().to_string(),
                    m["slowdown"].as_f64(),
                )
            })
            .collect()
    };
    let (on, off) = (motions(&on), motions(&off));
    let lines: Vec<u64> = on.iter().map(|m| m.0).collect();
    assert_eq!(lines, [13, 16, 17, 18, 20]);
    assert_eq!(
        on.iter().filter(|m| m.2.is_some_and(|s| s > 1.1)).count(),
        2,
        "{on:?}"
    );
    // DISABLE CP is one line more: the same motions a line further down.
    assert_eq!(on.len(), off.len());
    for (a, b) in on.iter().zip(&off) {
        assert_eq!((a.0 + 1, &a.1), (b.0, &b.1));
        match (a.2, b.2) {
            (None, None) => {}
            (Some(x), Some(y)) => assert!((x - y).abs() < 1e-9, "line {}: {x} {y}", a.0),
            other => panic!("line {}: {other:?}", a.0),
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
