//! Whole-pipeline checks for fuzzing: one input (a program, a robot file or a cell file) taken
//! through every stage a user's command takes it, under a step budget, asserting what must hold
//! whatever the input. The in-suite mutation loop (`tests/fuzz_loop.rs`) and the cargo-fuzz
//! targets (`fuzz/fuzz_targets/`) both call these, so a crash found by one is reproduced by the
//! other. A panic is the failure; a diagnostic is a success (it is rendered, to exercise that too).
//!
//! Not part of RPL's user-facing API (hidden from the documentation).

use crate::cell::{Cell, parse_cell};
use crate::diagnostic::render_plain;
use crate::interp::{BufferHost, EngineOptions, RunOutcome, load};
use crate::kinematics::{forward, solve_all};
use crate::robot::{Robot, builtin_robot, parse_robot};
use crate::sim::{EventFile, ServoMode, SharedBuffer, TraceFile};

/// Steps one fuzzed run may take (the runs of `rpl run` take at most 50 million). A run that
/// uses them up ends with `rpl::runtime::step_budget`, a diagnostic like any other.
pub const STEPS: u64 = 20_000;

/// How a fuzzed run ended, for statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    /// The text did not load (syntax errors, or no program to start).
    NotLoaded,
    /// The program ended normally (END, STOP, HALT).
    Finished,
    /// The program failed with a runtime diagnostic (the step budget included).
    Failed,
}

/// Every number a run exposes is finite, whatever the program did.
fn assert_finite_state(engine: &crate::interp::Engine) {
    let controller = engine.controller();
    assert!(controller.time().is_finite(), "simulated time");
    assert!(
        controller.joints().iter().all(|q| q.is_finite()),
        "joints {:?}",
        controller.joints()
    );
    let here = controller.here();
    assert!(
        here.translation.vector.iter().all(|v| v.is_finite()),
        "HERE {here}"
    );
    assert!(controller.path_length().is_finite(), "tool path length");
}

/// Loads `source` as `rpl run` does and runs its first program on `robot` in `cell` under
/// `servo`, with its trace and events written to memory, for at most `steps` steps (PAUSE
/// continues, as under `rpl run`). Renders every diagnostic.
pub fn run_program(
    source: &str,
    robot: &Robot,
    cell: &Cell,
    servo: ServoMode,
    steps: u64,
) -> Ended {
    let (mut engine, _) = match load(source, "fuzz.rpl", robot.clone(), EngineOptions::default()) {
        Ok(loaded) => loaded,
        Err(parse) => {
            // Rendering is linear in the text; a few diagnostics are enough to exercise it.
            for diagnostic in parse.diagnostics.iter().take(3) {
                let _ = render_plain(&diagnostic.with_source("fuzz.rpl", source));
            }
            return Ended::NotLoaded;
        }
    };
    engine.controller_mut().set_cell(cell.clone());
    if engine.controller_mut().set_servo(servo).is_err() {
        return Ended::NotLoaded;
    }
    let trace = SharedBuffer::default();
    let joints = robot.dof();
    let sink = match servo {
        ServoMode::Pid => TraceFile::with_servo_columns(trace.clone(), joints),
        ServoMode::Ideal => TraceFile::new(trace.clone(), joints),
    }
    .expect("a trace file for a loaded robot");
    engine.controller_mut().set_trace_sink(Box::new(sink));
    let events = SharedBuffer::default();
    engine
        .controller_mut()
        .set_event_sink(Box::new(EventFile::new(events.clone())));
    if let Err(err) = engine.start(None, Vec::new()) {
        let _ = render_plain(&err);
        return Ended::NotLoaded;
    }
    let mut host = BufferHost::default();
    let mut pauses = 0;
    let ended = loop {
        match engine.run_to_end(&mut host, steps) {
            RunOutcome::Paused { .. } if pauses < 10 => {
                pauses += 1;
                engine.resume();
            }
            RunOutcome::Paused { .. } => break Ended::Finished,
            RunOutcome::Error(err) => {
                let text = render_plain(err.as_ref());
                assert!(text.contains("rpl::"), "a diagnostic has its code: {text}");
                break Ended::Failed;
            }
            RunOutcome::Finished(_) => break Ended::Finished,
        }
    };
    assert_finite_state(&engine);
    // The trace writer refuses a non-finite number with an error; none may reach it.
    if let Err(err) = engine.controller_mut().finish_output() {
        panic!("the trace or events could not be written: {err}");
    }
    ended
}

/// The program every fuzzed robot runs: a joint move, a DRIVE, lines, an arc, approach and
/// depart, READY, from wherever READY puts the arm.
const ROBOT_PROGRAM: &str = "\
.PROGRAM main()
    HERE start
    DRIVE 1, 5, 50
    MOVE start
    MOVES SHIFT(start BY 10, 0, -10)
    MOVEC SHIFT(start BY 5, 5, -10), SHIFT(start BY 0, 10, -10)
    APPROS start, 20
    DEPART 20
    SPEED 20 MMPS
    MOVES start
    READY
.END
";

/// Parses a robot file as `--robot` does; a robot that loads has every number within the
/// documented ranges, forward kinematics at READY is finite, inverse kinematics of that pose
/// answers with finite joints (or an error), and a short program of every kind of motion runs
/// on it under the ideal and the PID servo within `steps`.
pub fn robot_file(text: &str, steps: u64) -> Option<Robot> {
    let robot = match parse_robot(text, "fuzz.robot.toml") {
        Ok(robot) => robot,
        Err(err) => {
            let _ = render_plain(&err);
            return None;
        }
    };
    if let Err(reason) = robot.check_numbers() {
        panic!("a loaded robot is outside the ranges: {reason}");
    }
    let pose = forward(&robot, &robot.ready);
    assert!(
        pose.translation.vector.iter().all(|v| v.is_finite()),
        "FK at READY: {pose}"
    );
    if let Ok(solutions) = solve_all(&robot, &pose) {
        for solution in solutions {
            assert!(solution.joints.iter().all(|q| q.is_finite()));
        }
    }
    let cell = crate::cell::builtin_cell("empty").expect("the built-in empty cell");
    for servo in [ServoMode::Ideal, ServoMode::Pid] {
        run_program(ROBOT_PROGRAM, &robot, &cell, servo, steps);
    }
    Some(robot)
}

/// The program every fuzzed cell is run with: down to the table, grip, carry, release, with a
/// guarded motion and the sensor functions.
const CELL_PROGRAM: &str = "\
.PROGRAM main()
    OPENI
    MOVES TRANS(550, 150, 300, 0, 180, 0)
    DRAW 0, 0, -80 UNTIL FORCE() > 2
    CLOSEI
    TYPE HELD(), FORCE(), PROXIMITY(), SIG(1001), SIG(1002)
    DEPARTS 100
    MOVES TRANS(550, -150, 300, 0, 180, 0)
    DRAW 0, 0, -60
    OPENI
    DELAY 0.5
    DEPARTS 50
.END
";

/// Parses a cell file as `--cell` does; a cell that loads has finite numbers, and a program
/// that picks, carries and places runs in it on the PUMA within `steps`.
pub fn cell_file(text: &str, steps: u64) -> Option<Cell> {
    let cell = match parse_cell(text, "fuzz.cell.toml") {
        Ok(cell) => cell,
        Err(err) => {
            let _ = render_plain(&err);
            return None;
        }
    };
    let robot = builtin_robot("puma560").expect("the built-in PUMA");
    run_program(CELL_PROGRAM, &robot, &cell, ServoMode::Ideal, steps);
    Some(cell)
}

/// Dry-runs `source` as `rpl check` and the language server do (parsed, loaded as `rpl run`
/// loads it whatever its syntax errors, its first program in `cell` on `robot`, at most
/// `steps` steps): every problem has a code and a
/// span inside the text on character boundaries, and every number of the report is finite
/// (the JSON and SARIF reports would print a NaN as `null`).
pub fn check_program(source: &str, robot: &Robot, cell: &Cell, steps: u64) -> Ended {
    let (module, syntax) = crate::parser::parse_module(source);
    if !module
        .items
        .iter()
        .any(|item| matches!(item, crate::ast::Item::Program(_)))
    {
        return Ended::NotLoaded;
    }
    let options = crate::dryrun::Options {
        step_budget: steps,
        syntax_errors: syntax.into_iter().filter(|d| d.is_error()).collect(),
        ..crate::dryrun::Options::default()
    };
    let report = crate::dryrun::run(&module, source, "fuzz.rpl", robot, cell, &options);
    for problem in &report.problems {
        assert!(problem.code.starts_with("rpl::"), "{problem:?}");
        let span = problem.span;
        assert!(
            span.start <= span.end
                && span.end <= source.len()
                && source.is_char_boundary(span.start)
                && source.is_char_boundary(span.end),
            "{problem:?}"
        );
        assert!(problem.t.is_none_or(f64::is_finite), "{problem:?}");
    }
    assert!(report.cycle_time.is_finite(), "cycle time");
    assert!(report.path_length.is_finite(), "tool path length");
    if let Some(margin) = &report.joint_margin {
        assert!(
            margin.margin.is_finite() && margin.value.is_finite(),
            "{margin:?}"
        );
    }
    if let Some(lowest) = &report.manipulability {
        assert!(lowest.value.is_finite(), "{lowest:?}");
    }
    if report.errors() == 0 {
        Ended::Finished
    } else {
        Ended::Failed
    }
}
