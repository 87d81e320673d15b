//! With the CP switch disabled, RPL stops at every point exactly as it did before
//! continuous-path blending existed: the example programs (as they were then) give the same
//! trace and events bytes as the code of that time wrote (`tests/fixtures/cp_off/`, see its
//! README), with `DISABLE CP` given as an immediate statement before the run (what the
//! monitor's DO does) and through a monitor session's `DISABLE CP` command.

use std::path::{Path, PathBuf};

use rpl::cell::load_cell;
use rpl::interp::{BufferHost, EngineOptions, RunOutcome, load};
use rpl::monitor::{Session, SessionOptions};
use rpl::robot::load_robot;
use rpl::sim::{EventFile, SharedBuffer, TraceFile};

const PROGRAMS: [&str; 6] = ["approach", "arc", "feeder", "io", "square", "tower"];

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/cp_off")
}

fn cell_of(program: &str) -> rpl::cell::Cell {
    let file = if program == "feeder" {
        "feeder.cell.toml"
    } else {
        "tower.cell.toml"
    };
    load_cell(&fixtures().join(file).display().to_string()).unwrap()
}

struct Run {
    trace: String,
    events: String,
}

/// Runs `program`'s fixture copy as `rpl run` does (its name as the file name of the time),
/// with `before` executed as an immediate statement first.
fn run(program: &str, before: Option<&str>) -> Run {
    let source = std::fs::read_to_string(fixtures().join(format!("{program}.rpl"))).unwrap();
    let robot = load_robot("puma560").unwrap();
    let joints = robot.dof();
    let name = format!("programs/{program}.rpl");
    let (mut engine, _) = load(&source, &name, robot, EngineOptions::default()).unwrap();
    engine.controller_mut().set_cell(cell_of(program));
    let trace = SharedBuffer::default();
    let events = SharedBuffer::default();
    engine
        .controller_mut()
        .set_trace_sink(Box::new(TraceFile::new(trace.clone(), joints).unwrap()));
    engine
        .controller_mut()
        .set_event_sink(Box::new(EventFile::new(events.clone())));
    let mut host = BufferHost::default();
    if let Some(text) = before {
        let (stmt, diagnostics) = rpl::parser::parse_statement_line(text);
        assert!(diagnostics.is_empty(), "{diagnostics:?}");
        engine
            .execute_statement_now(&stmt.unwrap(), &mut host)
            .unwrap();
    }
    engine.start(None, Vec::new()).unwrap();
    let outcome = engine.run_to_end(&mut host, 50_000_000);
    assert!(matches!(outcome, RunOutcome::Finished(_)), "{outcome:?}");
    engine.controller_mut().finish_output().unwrap();
    Run {
        trace: String::from_utf8(trace.bytes()).unwrap(),
        events: String::from_utf8(events.bytes()).unwrap(),
    }
}

fn fixture(program: &str, extension: &str) -> String {
    std::fs::read_to_string(fixtures().join(format!("{program}.{extension}"))).unwrap()
}

#[test]
fn disable_cp_gives_the_traces_of_before_blending_byte_for_byte() {
    for program in PROGRAMS {
        let run = run(program, Some("DISABLE CP"));
        assert!(
            run.trace == fixture(program, "csv"),
            "{program}: the trace differs from the one before blending"
        );
        assert_eq!(run.events, fixture(program, "jsonl"), "{program}: events");
    }
}

#[test]
fn with_cp_enabled_the_programs_with_consecutive_motions_blend() {
    // The switch matters: programs whose motions follow one another now differ.
    for program in ["square", "tower", "arc"] {
        let run = run(program, None);
        assert!(run.trace != fixture(program, "csv"), "{program}");
        assert!(run.events.contains("\"kind\":\"blend\""), "{program}");
    }
}

/// The monitor: `DISABLE CP`, load a program, EXECUTE it. The monitor keeps programs in its
/// own memory (other line numbers), so the `line` column and the events' lines are left out;
/// every other byte of every row is compared.
#[test]
fn the_monitor_command_disable_cp_stops_at_every_point_as_before() {
    for program in ["square", "tower", "approach"] {
        let robot = load_robot("puma560").unwrap();
        let joints = robot.dof();
        let mut session = Session::new(robot, SessionOptions::default());
        let trace = SharedBuffer::default();
        let controller = session.engine_mut().controller_mut();
        controller.set_cell(cell_of(program));
        controller.set_trace_sink(Box::new(TraceFile::new(trace.clone(), joints).unwrap()));
        for line in [
            "DISABLE CP".to_string(),
            format!(
                "LOAD {}",
                fixtures().join(format!("{program}.rpl")).display()
            ),
            format!("EXECUTE {program}"),
        ] {
            let out = session.handle_line(&line);
            assert_eq!(out.errors, 0, "{line}: {}", out.text);
        }
        // As the scripted monitor does: the program runs to its end before the next line.
        let out = session.run_until_stopped();
        assert_eq!(out.errors, 0, "{}", out.text);
        assert!(!session.engine().controller().cp_enabled());
        session
            .engine_mut()
            .controller_mut()
            .finish_output()
            .unwrap();
        let without_line = |text: &str| -> Vec<String> {
            text.lines()
                .map(|row| {
                    let mut cells: Vec<&str> = row.split(',').collect();
                    cells.pop();
                    cells.join(",")
                })
                .collect()
        };
        let actual = String::from_utf8(trace.bytes()).unwrap();
        assert!(
            without_line(&actual) == without_line(&fixture(program, "csv")),
            "{program}: the monitor's run differs from the one before blending"
        );
    }
}
