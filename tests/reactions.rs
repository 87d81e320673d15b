//! REACT / REACTI while a statement waits: reactions are tested every control period of a
//! wait (a motion in progress, BREAK, DELAY, WAIT), with V+ priorities (LOCK, the handler's
//! priority, RETURN), IGNORE, and the `reaction` / `stop` events. Inputs switch by the
//! controller's input script at a given simulated time.

use rpl::cell::ScriptedInput;
use rpl::interp::{BufferHost, Engine, EngineOptions, Finish, RunOutcome, load};
use rpl::robot::load_robot;
use rpl::sim::{EventFile, SharedBuffer, TraceFile};

const DT: f64 = 0.004;

struct Run {
    engine: Engine,
    host: BufferHost,
    trace: SharedBuffer,
    events: SharedBuffer,
}

fn input(t: f64, signal: i64, on: bool) -> ScriptedInput {
    ScriptedInput { t, signal, on }
}

/// Runs the first program of `source` on the PUMA 560 with `script` as its inputs.
fn run(source: &str, script: Vec<ScriptedInput>) -> Run {
    let robot = load_robot("puma560").unwrap();
    let (mut engine, _) = load(source, "reactions.rpl", robot, EngineOptions::default())
        .unwrap_or_else(|p| panic!("{:?}", p.diagnostics));
    let trace = SharedBuffer::default();
    let events = SharedBuffer::default();
    let controller = engine.controller_mut();
    controller.set_trace_sink(Box::new(TraceFile::new(trace.clone(), 6).unwrap()));
    controller.set_event_sink(Box::new(EventFile::new(events.clone())));
    controller.set_input_script(script);
    let mut host = BufferHost::default();
    engine.start(None, Vec::new()).unwrap();
    let outcome = engine.run_to_end(&mut host, 1_000_000);
    assert!(
        matches!(outcome, RunOutcome::Finished(Finish::End)),
        "{outcome:?}"
    );
    engine.controller_mut().finish_output().unwrap();
    Run {
        engine,
        host,
        trace,
        events,
    }
}

/// The trace rows as numbers: t, j1..j6, ...
fn rows(trace: &SharedBuffer) -> Vec<Vec<f64>> {
    String::from_utf8(trace.bytes())
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// The events as JSON values.
fn events(events: &SharedBuffer) -> Vec<serde_json::Value> {
    String::from_utf8(events.bytes())
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn of_kind<'a>(all: &'a [serde_json::Value], kind: &str) -> Vec<&'a serde_json::Value> {
    all.iter().filter(|e| e["kind"] == kind).collect()
}

/// The time of the `type` event with `text`.
fn typed_at(all: &[serde_json::Value], text: &str) -> f64 {
    all.iter()
        .find(|e| e["kind"] == "type" && e["text"] == text)
        .unwrap_or_else(|| panic!("no TYPE {text:?} in {all:?}"))["t"]
        .as_f64()
        .unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

const REACTI_DURING_MOVE: &str = "\
.PROGRAM main()
    REACTI 1001, stopped
    DRIVE 1, 90, 100
    DRIVE 1, -90, 100
    TYPE \"after\"
.END
.PROGRAM stopped()
    TYPE \"handler\"
.END
";

#[test]
fn reacti_during_a_motion_brakes_at_once_and_skips_the_interrupted_statement() {
    // Input 1001 turns on at t = 0.2 s (period 50), while `DRIVE 1, -90` waits for the first
    // DRIVE to finish. Joint 1 of the PUMA: 100 deg/s, 300 deg/s². DRIVE 1, 90 at 100 %
    // accelerates for 100/300 = 0.333 s, so at t = 0.2 it is still speeding up:
    // v = 300 · 0.2 = 60 deg/s, q = 300 · 0.2² / 2 = 6 deg. Braking at 300 deg/s² takes
    // 60/300 = 0.2 s and 60² / (2 · 300) = 6 deg: the arm stops near q = 12 deg, t = 0.4 s.
    let r = run(REACTI_DURING_MOVE, vec![input(0.2, 1001, true)]);
    let trace = rows(&r.trace);
    let q0 = trace[0][1];
    let v = |k: usize| (trace[k][1] - trace[k - 1][1]) / DT;
    assert!(close(trace[50][0], 0.2));
    assert!(v(50) > v(49), "still accelerating at the input's period");
    // v(k) is the mean velocity over period k. Speeding up at +a until t = 0.2 and braking at
    // -a from t = 0.2 makes v(51) = v(50) (both v(0.2) - a·dt/2), and each later period
    // a·dt = 1.2 deg/s slower. Without the stop v(51) would be 1.2 deg/s faster than v(50).
    assert!(
        v(51) <= v(50) + 1e-6,
        "the velocity peaks at the input's period: {} -> {}",
        v(50),
        v(51)
    );
    assert!(
        v(52) < v(51) - 1.0 && v(53) < v(52) - 1.0,
        "braking: {} {} {}",
        v(51),
        v(52),
        v(53)
    );
    // Braking never exceeds the joint's acceleration limit (finite differences of 4 ms rows).
    for k in 51..trace.len() {
        let a = (v(k) - v(k - 1)) / DT;
        assert!(a.abs() <= 300.0 + 1e-6, "period {k}: {a} deg/s²");
    }
    let q_end = trace.last().unwrap()[1];
    assert!((q_end - q0 - 12.0).abs() < 0.2, "stopped at {}", q_end - q0);
    let t_end = trace.last().unwrap()[0];
    assert!(t_end <= 0.4 + 2.0 * DT + 1e-9, "at rest by {t_end}");
    // The interrupted `DRIVE 1, -90` never started; the program went on after it.
    assert_eq!(r.engine.controller().motions(), 1);
    assert_eq!(r.host.lines, ["handler", "after"]);

    let all = events(&r.events);
    let reaction = of_kind(&all, "reaction");
    assert_eq!(reaction.len(), 1);
    assert!(close(reaction[0]["t"].as_f64().unwrap(), 0.2));
    assert_eq!(reaction[0]["signal"], 1001);
    assert_eq!(reaction[0]["program"], "stopped");
    let stop = of_kind(&all, "stop");
    assert_eq!(stop.len(), 1);
    assert_eq!(stop[0]["reason"], "reacti");
    assert!(close(stop[0]["t"].as_f64().unwrap(), 0.2));
    assert!(close(typed_at(&all, "after"), 0.2));
}

#[test]
fn reacti_during_a_delay_ends_the_delay() {
    let source = "\
.PROGRAM main()
    REACTI 1001, h
    DELAY 2
    TYPE \"after\"
.END
.PROGRAM h()
    TYPE \"h\"
.END
";
    let r = run(source, vec![input(0.5, 1001, true)]);
    let all = events(&r.events);
    assert!(close(typed_at(&all, "h"), 0.5));
    assert!(
        close(typed_at(&all, "after"), 0.5),
        "the DELAY was abandoned"
    );
    assert!(of_kind(&all, "stop").is_empty(), "no motion to stop");
}

#[test]
fn react_interrupts_a_delay_which_keeps_its_end_time() {
    // The handler runs at the input's period (0.3 s), inside the DELAY, not after it. Its own
    // DELAY 0.1 ends at 0.4; the main DELAY then waits out the rest and ends at 1.0 s, when it
    // would have without the reaction.
    let source = "\
.PROGRAM main()
    REACT 1002, note
    DELAY 1
    TYPE \"done\"
.END
.PROGRAM note()
    TYPE \"reacted\"
    DELAY 0.1
    TYPE \"back\"
.END
";
    let r = run(source, vec![input(0.3, 1002, true)]);
    let all = events(&r.events);
    assert_eq!(r.host.lines, ["reacted", "back", "done"]);
    assert!(close(typed_at(&all, "reacted"), 0.3));
    assert!(close(typed_at(&all, "back"), 0.4));
    assert!(close(typed_at(&all, "done"), 1.0));

    // A handler that takes longer than the rest of the DELAY: the program goes on at once.
    let long = source.replace("DELAY 0.1", "DELAY 0.9");
    let r = run(&long, vec![input(0.3, 1002, true)]);
    let all = events(&r.events);
    assert!(close(typed_at(&all, "back"), 1.2));
    assert!(close(typed_at(&all, "done"), 1.2));
}

#[test]
fn react_during_a_motion_leaves_the_motion_running() {
    // REACT (not REACTI) does not touch the arm: the handler runs at 0.2 s while the motion
    // goes on to its target; BREAK then waits for the rest of it.
    let source = "\
.PROGRAM main()
    REACT 1001, h
    DRIVE 1, 30, 100
    BREAK
    TYPE \"after\"
.END
.PROGRAM h()
    TYPE \"h\"
.END
";
    let r = run(source, vec![input(0.2, 1001, true)]);
    let all = events(&r.events);
    assert!(close(typed_at(&all, "h"), 0.2));
    // 2 sqrt(30 / 300) = 0.6325 s → 159 periods = 0.636 s (as drive_timing.rpl).
    assert!(close(typed_at(&all, "after"), 159.0 * DT));
    assert!(of_kind(&all, "stop").is_empty());
    let trace = rows(&r.trace);
    assert!((trace.last().unwrap()[1] - trace[0][1] - 30.0).abs() < 1e-6);
}

#[test]
fn react_during_wait_runs_and_the_wait_tests_again() {
    let source = "\
.PROGRAM main()
    REACT 1001, h
    WAIT SIG(1002)
    TYPE \"through\"
.END
.PROGRAM h()
    TYPE \"h\"
.END
";
    let r = run(source, vec![input(0.1, 1001, true), input(0.5, 1002, true)]);
    let all = events(&r.events);
    assert!(close(typed_at(&all, "h"), 0.1));
    assert!(close(typed_at(&all, "through"), 0.5), "the WAIT went on");
}

#[test]
fn lock_defers_a_lower_priority_reaction_until_lock_0() {
    // The input comes at 0.1 s during the DELAY, but the program runs at priority 10 and the
    // reaction has 5: it stays pending and fires as soon as LOCK 0 drops the priority.
    let source = "\
.PROGRAM main()
    REACT 1001, h, 5
    LOCK 10
    DELAY 0.5
    TYPE \"unlocking\"
    LOCK 0
    TYPE \"end\"
.END
.PROGRAM h()
    TYPE \"h\"
.END
";
    let r = run(source, vec![input(0.1, 1001, true)]);
    assert_eq!(r.host.lines, ["unlocking", "h", "end"]);
    let all = events(&r.events);
    let reaction = of_kind(&all, "reaction");
    assert_eq!(reaction.len(), 1);
    assert!(close(reaction[0]["t"].as_f64().unwrap(), 0.5));

    // A reaction with a higher priority than the LOCK fires at once.
    let higher = source.replace("h, 5", "h, 20");
    let r = run(&higher, vec![input(0.1, 1001, true)]);
    assert_eq!(r.host.lines, ["h", "unlocking", "end"]);
    assert!(close(typed_at(&events(&r.events), "h"), 0.1));
}

#[test]
fn ignore_disarms_and_a_reaction_fires_once() {
    let ignored = "\
.PROGRAM main()
    REACT 1001, h
    IGNORE 1001
    DELAY 0.5
.END
.PROGRAM h()
    TYPE \"h\"
.END
";
    let r = run(ignored, vec![input(0.1, 1001, true)]);
    assert!(r.host.lines.is_empty());
    assert!(of_kind(&events(&r.events), "reaction").is_empty());

    // Armed once, the input turns on, off and on again: one call only (V+: re-arm with REACT).
    let once = ignored.replace("    IGNORE 1001\n", "");
    let r = run(
        &once,
        vec![
            input(0.1, 1001, true),
            input(0.2, 1001, false),
            input(0.3, 1001, true),
        ],
    );
    assert_eq!(r.host.lines, ["h"]);
}

#[test]
fn priorities_order_two_simultaneous_reactions() {
    // Both inputs switch at 0.1 s. `high` (7) runs first, at priority 7, so `low` (2) cannot
    // interrupt it; when `high` returns after its DELAY 0.1 the priority is back to 0 and `low`
    // fires at 0.2 s.
    let source = "\
.PROGRAM main()
    REACT 1001, low, 2
    REACT 1002, high, 7
    DELAY 0.5
    TYPE \"main\"
.END
.PROGRAM low()
    TYPE \"low\"
.END
.PROGRAM high()
    TYPE \"high\"
    DELAY 0.1
.END
";
    let r = run(source, vec![input(0.1, 1001, true), input(0.1, 1002, true)]);
    assert_eq!(r.host.lines, ["high", "low", "main"]);
    let all = events(&r.events);
    assert!(close(typed_at(&all, "high"), 0.1));
    assert!(close(typed_at(&all, "low"), 0.2));
    assert!(close(typed_at(&all, "main"), 0.5));
    let order: Vec<_> = of_kind(&all, "reaction")
        .iter()
        .map(|e| e["program"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(order, ["high", "low"]);
}

#[test]
fn a_higher_priority_reaction_interrupts_a_handler() {
    // `low` (2) runs from 0.1 s and waits in its DELAY; `high` (7) on an input at 0.15 s
    // interrupts it; `low` then finishes its DELAY at its own end time, 0.4 s.
    let source = "\
.PROGRAM main()
    REACT 1001, low, 2
    REACT 1002, high, 7
    DELAY 1
.END
.PROGRAM low()
    TYPE \"low\"
    DELAY 0.3
    TYPE \"low done\"
.END
.PROGRAM high()
    TYPE \"high\"
.END
";
    let r = run(
        source,
        vec![input(0.1, 1001, true), input(0.152, 1002, true)],
    );
    assert_eq!(r.host.lines, ["low", "high", "low done"]);
    let all = events(&r.events);
    assert!(close(typed_at(&all, "high"), 0.152));
    assert!(close(typed_at(&all, "low done"), 0.4));
}

#[test]
fn reacti_interrupts_a_guarded_motion_and_a_gripper_wait() {
    // The guard (input 1002) never comes; REACTI on 1001 at 0.2 s brakes the arm. The guarded
    // statement is abandoned, so TRIGGERED() stays false (its UNTIL did not fire).
    let guarded = "\
.PROGRAM main()
    REACTI 1001, h
    DRIVE 1, 90, 100 UNTIL SIG(1002)
    TYPE \"triggered \", TRIGGERED()
.END
.PROGRAM h()
    TYPE \"h\"
.END
";
    let r = run(guarded, vec![input(0.2, 1001, true)]);
    assert_eq!(r.host.lines, ["h", "triggered 0"]);
    let all = events(&r.events);
    let stop = of_kind(&all, "stop");
    assert_eq!(stop.len(), 1);
    assert_eq!(stop[0]["reason"], "reacti");
    // Stopped near 12 degrees, as in the unguarded case above.
    let trace = rows(&r.trace);
    assert!((trace.last().unwrap()[1] - trace[0][1] - 12.0).abs() < 0.2);

    // CLOSEI waits for the jaws (80 mm at 100 mm/s: 0.8 s); REACTI at 0.1 s ends the wait,
    // the program goes on after CLOSEI while the jaws close on.
    let gripper = "\
.PROGRAM main()
    REACTI 1001, h
    CLOSEI
    TYPE \"after\"
.END
.PROGRAM h()
    TYPE \"h\"
.END
";
    let r = run(gripper, vec![input(0.1, 1001, true)]);
    let all = events(&r.events);
    assert!(close(typed_at(&all, "after"), 0.1));
}
