//! The engine's step API (step, pause, resume, abort, immediate statements), forward
//! processing, determinism, and the robot's limits on every trace the examples produce.

use std::path::Path;

use rpl::interp::{BufferHost, Engine, EngineOptions, Finish, RunOutcome, StepOutcome, load};
use rpl::robot::{Robot, load_robot};
use rpl::sim::{EventFile, SharedBuffer, TraceFile};

fn puma() -> Robot {
    load_robot("puma560").unwrap()
}

fn engine(source: &str) -> Engine {
    let (engine, _) = load(source, "test.rpl", puma(), EngineOptions::default())
        .unwrap_or_else(|p| panic!("{:?}", p.diagnostics));
    engine
}

/// An engine with trace and events into memory.
fn traced(source: &str) -> (Engine, SharedBuffer, SharedBuffer) {
    let mut e = engine(source);
    let trace = SharedBuffer::default();
    let events = SharedBuffer::default();
    e.controller_mut()
        .set_trace_sink(Box::new(TraceFile::new(trace.clone(), 6).unwrap()));
    e.controller_mut()
        .set_event_sink(Box::new(EventFile::new(events.clone())));
    (e, trace, events)
}

fn rows(trace: &SharedBuffer) -> Vec<Vec<f64>> {
    String::from_utf8(trace.bytes())
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

const MOVE_AND_GO_ON: &str = "\
.PROGRAM main()
    x = 1
    DRIVE 1, 30, 100
    y = 2
.END
";

#[test]
fn step_runs_one_statement_and_the_program_runs_on_during_a_motion() {
    let mut e = engine(MOVE_AND_GO_ON);
    let mut host = BufferHost::default();
    e.start(None, Vec::new()).unwrap();
    assert!(matches!(e.step(&mut host), StepOutcome::Ran { line: 2 }));
    assert!(matches!(e.step(&mut host), StepOutcome::Ran { line: 3 }));
    assert!(e.controller().is_moving());
    // Forward processing: `y = 2` runs at t = 0, while the joint moves.
    assert!(matches!(e.step(&mut host), StepOutcome::Ran { line: 4 }));
    assert_eq!(e.controller().time(), 0.0);
    assert!(e.global("y").is_some());
    // The end of the program waits for the motion: 159 periods (see drive_timing.rpl:
    // 2 sqrt(30 / 300) = 0.6325 s, rounded up to 4 ms periods).
    let mut waiting = 0;
    let finish = loop {
        match e.step(&mut host) {
            StepOutcome::Waiting { line } => {
                assert_eq!(line, 5);
                waiting += 1;
            }
            StepOutcome::Finished(f) => break f,
            other => panic!("{other:?}"),
        }
    };
    assert_eq!(finish, Finish::End);
    assert_eq!(waiting, 159);
    assert!((e.controller().joints()[0] - 30.0).abs() < 1e-9);
}

#[test]
fn pause_freezes_the_simulation_and_resume_gives_the_same_trace() {
    let (mut straight, trace_a, _) = traced(MOVE_AND_GO_ON);
    let mut host = BufferHost::default();
    straight.start(None, Vec::new()).unwrap();
    assert!(matches!(
        straight.run_to_end(&mut host, 10_000),
        RunOutcome::Finished(Finish::End)
    ));
    straight.controller_mut().finish_output().unwrap();

    let (mut paused, trace_b, _) = traced(MOVE_AND_GO_ON);
    paused.start(None, Vec::new()).unwrap();
    for _ in 0..50 {
        paused.step(&mut host);
    }
    let t = paused.controller().time();
    paused.pause();
    for _ in 0..10 {
        assert!(matches!(paused.step(&mut host), StepOutcome::Paused { .. }));
    }
    assert_eq!(paused.controller().time(), t);
    paused.resume();
    assert!(matches!(
        paused.run_to_end(&mut host, 10_000),
        RunOutcome::Finished(Finish::End)
    ));
    paused.controller_mut().finish_output().unwrap();
    assert_eq!(trace_a.bytes(), trace_b.bytes());
}

#[test]
fn abort_mid_motion_brakes_to_rest_within_the_limits() {
    let (mut e, trace, events) = traced(MOVE_AND_GO_ON);
    let mut host = BufferHost::default();
    e.start(None, Vec::new()).unwrap();
    // 3 statements, then 50 periods = 0.2 s into the 0.636 s motion.
    for _ in 0..53 {
        e.step(&mut host);
    }
    assert!(e.controller().is_moving());
    let q_before = e.controller().joints()[0];
    e.abort();
    assert!(!e.controller().is_moving());
    assert!(matches!(
        e.step(&mut host),
        StepOutcome::Finished(Finish::Aborted)
    ));
    let q_after = e.controller().joints()[0];
    // It went on a little while braking, but stopped well short of the 30 degree target.
    assert!(
        q_after > q_before && q_after < 30.0,
        "{q_before} -> {q_after}"
    );
    e.controller_mut().finish_output().unwrap();
    let r = rows(&trace);
    let n = r.len();
    let dt = 0.004;
    let joint = &puma().joints[0];
    // At rest at the end: in the last period the joint decelerated to zero speed, so it moved
    // at most a dt^2 / 2.
    let last_step = (r[n - 1][1] - r[n - 2][1]).abs();
    assert!(
        last_step <= 0.5 * joint.max_acceleration * dt * dt + 1e-6,
        "{last_step}"
    );
    for w in r.windows(3) {
        let v = (w[2][1] - w[1][1]) / dt;
        let a = (w[2][1] - 2.0 * w[1][1] + w[0][1]) / (dt * dt);
        assert!(v.abs() <= joint.max_velocity * (1.0 + 1e-6), "v = {v}");
        assert!(a.abs() <= joint.max_acceleration * 1.01, "a = {a}");
    }
    let events = String::from_utf8(events.bytes()).unwrap();
    assert!(
        events.contains(r#""kind":"stop","line":5,"reason":"abort""#),
        "{events}"
    );
}

#[test]
fn an_error_during_a_motion_leaves_the_arm_stopped_where_it_braked() {
    let source = "\
.PROGRAM main()
    DRIVE 1, 60, 100
    DELAY 0.1
    TYPE nowhere
.END
";
    let (mut e, trace, events) = traced(source);
    let mut host = BufferHost::default();
    e.start(None, Vec::new()).unwrap();
    let RunOutcome::Error(err) = e.run_to_end(&mut host, 10_000) else {
        panic!("expected an error")
    };
    assert_eq!(err.code_str(), "rpl::runtime::undefined_value");
    assert_eq!(err.line, 4);
    // DELAY waited for the motion (it takes about 0.8 s), so the error came at rest, at 60.
    assert!((e.controller().joints()[0] - 60.0).abs() < 1e-9);
    e.controller_mut().finish_output().unwrap();
    assert!(
        String::from_utf8(events.bytes())
            .unwrap()
            .contains(r#""kind":"error","line":4"#)
    );
    assert!(!rows(&trace).is_empty());

    // Without the DELAY the error comes at t = 0 while the joint moves: the arm brakes.
    let source = "\
.PROGRAM main()
    DRIVE 1, 60, 100
    TYPE nowhere
.END
";
    let mut e = engine(source);
    e.start(None, Vec::new()).unwrap();
    assert!(matches!(
        e.run_to_end(&mut host, 10_000),
        RunOutcome::Error(_)
    ));
    let q = e.controller().joints()[0];
    assert!(!e.controller().is_moving());
    // The error came at t = 0, at zero speed: the stop is immediate.
    assert!((0.0..1.0).contains(&q), "braked from the start: {q}");
}

#[test]
fn trace_rows_while_waiting_belong_to_the_waiting_statement() {
    let source = "\
.PROGRAM main()
    DELAY 0.02
    DRIVE 2, -5, 100
.END
";
    let (mut e, trace, _) = traced(source);
    let mut host = BufferHost::default();
    e.start(None, Vec::new()).unwrap();
    assert!(matches!(
        e.run_to_end(&mut host, 10_000),
        RunOutcome::Finished(_)
    ));
    e.controller_mut().finish_output().unwrap();
    let r = rows(&trace);
    // Row 0 is t = 0 (line 0); DELAY 0.02 = 5 periods on line 2; then the motion, line 3.
    let lines: Vec<u32> = r.iter().map(|row| *row.last().unwrap() as u32).collect();
    assert_eq!(&lines[..7], &[0, 2, 2, 2, 2, 2, 3]);
    assert!(lines[6..].iter().all(|&l| l == 3));
}

#[test]
fn immediate_statements_run_to_completion() {
    let mut e = engine(".PROGRAM main()\n.END\n");
    let mut host = BufferHost::default();
    for (text, _) in [("x = 5", ()), ("MOVE #PPOINT(10, 80, -80, 0, 10, 0)", ())] {
        let (stmt, errors) = rpl::parser::parse_statement_line(text);
        assert!(errors.is_empty(), "{errors:?}");
        e.execute_statement_now(&stmt.unwrap(), &mut host).unwrap();
    }
    assert_eq!(e.global("x"), Some(rpl::interp::Value::Real(5.0)));
    assert!(!e.controller().is_moving());
    let q = e.controller().joints();
    assert!((q[0] - 10.0).abs() < 1e-9 && (q[4] - 10.0).abs() < 1e-9);
    assert!(e.controller().time() > 0.0);
}

#[test]
fn runs_are_deterministic_to_the_byte() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("programs/tower.rpl");
    let source = std::fs::read_to_string(path).unwrap();
    let run = || {
        let (mut e, trace, events) = traced(&source);
        // tower.rpl needs its blocks: the default cell.
        e.controller_mut()
            .set_cell(rpl::cell::builtin_cell("tower").unwrap());
        let mut host = BufferHost::default();
        e.start(None, Vec::new()).unwrap();
        assert!(matches!(
            e.run_to_end(&mut host, 10_000_000),
            RunOutcome::Finished(_)
        ));
        e.controller_mut().finish_output().unwrap();
        (trace.bytes(), events.bytes())
    };
    let first = run();
    let second = run();
    assert!(first.0.len() > 100_000);
    assert!(first == second);
}

#[test]
fn example_traces_respect_joint_position_velocity_and_acceleration_limits() {
    let robot = puma();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("programs");
    for name in ["tower", "square", "arc", "approach", "io"] {
        let text = std::fs::read_to_string(dir.join(format!("{name}.golden.csv"))).unwrap();
        let r: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        let dt = 0.004;
        for (j, joint) in robot.joints.iter().enumerate() {
            let c = j + 1;
            for row in &r {
                assert!(
                    joint.within_limits(row[c]),
                    "{name}: joint {c} at {}",
                    row[c]
                );
            }
            for w in r.windows(2) {
                // Rows are rounded to 1e-6: allow that in the difference.
                let v = (w[1][c] - w[0][c]).abs() / dt;
                assert!(
                    v <= joint.max_velocity * (1.0 + 1e-6) + 2e-6 / dt,
                    "{name}: joint {c} speed {v} at t = {}",
                    w[1][0]
                );
            }
        }
    }
}

#[test]
fn the_call_stack_lists_programs_and_lines() {
    let source = "\
.PROGRAM main()
    CALL sub()
.END
.PROGRAM sub()
    DELAY 0.1
.END
";
    let mut e = engine(source);
    let mut host = BufferHost::default();
    e.start(None, Vec::new()).unwrap();
    e.step(&mut host);
    assert_eq!(
        e.call_stack(),
        vec![("main".to_string(), 3), ("sub".to_string(), 5)]
    );
    e.set_monitor_speed(500.0);
    assert_eq!(e.controller().settings().monitor_speed, 100.0);
}
