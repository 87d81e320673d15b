//! The simulated cell during a run: gripping, releasing, contact force, collisions, guarded
//! motions and the tower program's end state, read from the world.

use std::path::Path;

use rpl::cell::builtin_cell;
use rpl::cell::{Cell, SensorKind};
use rpl::interp::{BufferHost, Engine, EngineOptions, RunOutcome, Value, load};
use rpl::robot::load_robot;
use rpl::sim::{EventFile, SharedBuffer, TraceFile};

fn tower_source() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("programs/tower.rpl"))
        .unwrap()
}

/// An engine for `source` in the tower cell, trace and events into memory.
fn in_tower(source: &str) -> (Engine, SharedBuffer, SharedBuffer) {
    in_cell(source, builtin_cell("tower").unwrap())
}

/// An engine for `source` in `cell`, trace and events into memory.
fn in_cell(source: &str, cell: Cell) -> (Engine, SharedBuffer, SharedBuffer) {
    let robot = load_robot("puma560").unwrap();
    let (mut e, _) = load(source, "test.rpl", robot, EngineOptions::default())
        .unwrap_or_else(|p| panic!("{:?}", p.diagnostics));
    e.controller_mut().set_cell(cell);
    let trace = SharedBuffer::default();
    let events = SharedBuffer::default();
    e.controller_mut()
        .set_trace_sink(Box::new(TraceFile::new(trace.clone(), 6).unwrap()));
    e.controller_mut()
        .set_event_sink(Box::new(EventFile::new(events.clone())));
    (e, trace, events)
}

fn run(e: &mut Engine, program: Option<&str>) -> RunOutcome {
    let mut host = BufferHost::default();
    e.start(program, Vec::new()).unwrap();
    let outcome = e.run_to_end(&mut host, 10_000_000);
    e.controller_mut().finish_output().unwrap();
    outcome
}

fn real(e: &Engine, name: &str) -> f64 {
    match e.global(name) {
        Some(Value::Real(x)) => x,
        other => panic!("{name} = {other:?}"),
    }
}

fn text(buffer: &SharedBuffer) -> String {
    String::from_utf8(buffer.bytes()).unwrap()
}

fn finished(outcome: &RunOutcome) {
    assert!(matches!(outcome, RunOutcome::Finished(_)), "{outcome:?}");
}

/// Bare table, nothing above it: (450, −300) is 150 mm or more from every block of the
/// tower cell (C spans x 525..575, y −175..−125).
const FREE: &str = "450, -300";

#[test]
fn the_tower_program_stacks_c_a_b_in_the_cell() {
    let (mut e, _, events) = in_tower(&tower_source());
    finished(&run(&mut e, None));
    // By hand: C stays on the table, centre 200 + 25 = 225; A on C's top (250), centre 275; B
    // on A's top (300), centre 325; all at C's (x, y) = (550, −150), level (no rotation).
    let world = e.controller().world();
    for (name, z) in [("C", 225.0), ("A", 275.0), ("B", 325.0)] {
        let pose = world.box_pose(name).unwrap();
        let c = pose.translation.vector;
        assert!(
            (c - nalgebra::Vector3::new(550.0, -150.0, z)).norm() < 1e-6,
            "{name} at {c:?}"
        );
        assert!(pose.rotation.angle() < 1e-9, "{name} is tilted");
    }
    assert!(world.held().is_none());
    // Three blocks caught (the jaws stop at the 50 mm width), three contacts found by the
    // guarded descents (B, A, B again), each stopped by its UNTIL.
    let events = text(&events);
    let count = |needle: &str| events.lines().filter(|l| l.contains(needle)).count();
    assert_eq!(count(r#""opening":50.000000,"held":true"#), 3);
    assert_eq!(count(r#""opening":50.000000,"held":false"#), 3);
    assert_eq!(count(r#""reason":"until""#), 3);
    let contacts: Vec<&str> = events
        .lines()
        .filter(|l| l.contains(r#""kind":"contact""#))
        .collect();
    assert_eq!(contacts.len(), 3, "{contacts:?}");
    for (contact, object) in contacts.iter().zip(["B", "A", "B"]) {
        assert!(
            contact.contains(&format!(r#""object":"{object}""#)),
            "{contact}"
        );
    }
    assert!(!events.contains("error"));
}

#[test]
fn a_misplaced_location_shows_in_the_final_state_of_the_cell() {
    // P_A1 taught 60 mm off in x: A is let go over the bare table beside C, at (610, −150),
    // 26 mm above it (A's bottom at 275 − 25 = 250), and lands on the table (centre 225); B,
    // put at P_B2 over C, falls onto C's top (250): centre 275. The tower is not built, and
    // the cell shows it.
    let taught = " p.a1  -1 0 0   0 1 0   0 0 -1   550 -150 275";
    let tower = tower_source();
    assert!(tower.contains(taught));
    let wrong = tower.replace(taught, " p.a1  -1 0 0   0 1 0   0 0 -1   610 -150 275");
    let (mut e, _, _) = in_tower(&wrong);
    finished(&run(&mut e, None));
    let world = e.controller().world();
    let at = |name: &str| world.box_pose(name).unwrap().translation.vector;
    assert!((at("A") - nalgebra::Vector3::new(610.0, -150.0, 225.0)).norm() < 1e-6);
    assert!((at("B") - nalgebra::Vector3::new(550.0, -150.0, 275.0)).norm() < 1e-6);
    assert!((at("C") - nalgebra::Vector3::new(550.0, -150.0, 225.0)).norm() < 1e-9);
}

#[test]
fn a_guarded_descent_onto_the_table_stops_within_one_period_of_contact() {
    let source = format!(
        ".PROGRAM main()
    MOVE TRANS({FREE}, 250, 0, 180, 0)
    SPEED 20 MMPS
    DRAW 0, 0, -100 UNTIL FORCE() > 2
    BREAK
    hit = TRIGGERED()
    z = DZ(HERE)
    switched = SIG(1001)
.END
"
    );
    let (mut e, _, events) = in_tower(&source);
    finished(&run(&mut e, None));
    // By hand: both fingertips (at the tool point) press into the table (top z = 200,
    // 10 N/mm): FORCE = 2 × 10 × d > 2 N once d > 0.1 mm. Sampled every 4 ms at 20 mm/s the
    // tool moves 0.08 mm per period, so the UNTIL fires at d ≤ 0.1 + 0.08 = 0.18 mm. The brake
    // at the planner's 2000 mm/s² takes 20/2000 = 0.01 s, rounded up to 3 periods (0.012 s),
    // covering at most 20 × 0.012 / 2 = 0.12 mm. So the tool stops with 0.1 < d ≤ 0.30 mm.
    assert_eq!(real(&e, "hit"), -1.0);
    let z = real(&e, "z");
    assert!((200.0 - 0.30..200.0 - 0.1).contains(&z), "z = {z}");
    assert!((e.controller().here().translation.z - z).abs() < 1e-12);
    // The force sensor of the tower cell is wired to input 1001, on at 2 N.
    assert_eq!(real(&e, "switched"), -1.0);
    let events = text(&events);
    assert!(
        events.contains(r#""kind":"contact","line":4,"object":"table""#),
        "{events}"
    );
    assert!(events.contains(r#""kind":"signal","line":4,"signal":1001,"on":true"#));
}

#[test]
fn a_guarded_descent_on_proximity_stops_within_its_braking_distance() {
    let source = format!(
        ".PROGRAM main()
    MOVE TRANS({FREE}, 300, 0, 180, 0)
    BREAK
    start = PROXIMITY()
    SPEED 100 MMPS
    DRAW 0, 0, -90 UNTIL PROXIMITY() < 20
    BREAK
    z = DZ(HERE)
.END
"
    );
    let (mut e, _, _) = in_tower(&source);
    finished(&run(&mut e, None));
    // From z = 300 the table top (200) is 100 mm along the tool z.
    assert!((real(&e, "start") - 100.0).abs() < 1e-9);
    // Fires at the first sample below z = 220 (at most 100 mm/s × 4 ms = 0.4 mm below), then
    // brakes from 100 mm/s at 2000 mm/s²: 0.05 s, rounded up to 13 periods (0.052 s), at
    // most 100 × 0.052 / 2 = 2.6 mm. So 217.0 ≤ z < 220.
    let z = real(&e, "z");
    assert!((217.0..220.0).contains(&z), "z = {z}");
}

#[test]
fn contact_force_is_stiffness_times_penetration() {
    let source = format!(
        ".PROGRAM main()
    MOVE TRANS({FREE}, 199, 0, 180, 0)
    BREAK
    f = FORCE()
.END
"
    );
    let (mut e, _, events) = in_tower(&source);
    finished(&run(&mut e, None));
    // Tool point 1 mm below the table top: two fingertips × 10 N/mm × 1 mm = 20 N.
    assert!((real(&e, "f") - 20.0).abs() < 1e-6, "{}", real(&e, "f"));
    assert!(text(&events).contains(r#""object":"table""#));
}

#[test]
fn a_force_sensor_reads_in_steps_of_its_resolution() {
    // Resolution 0.5 N: 2 × 10 N/mm × 0.063 mm = 1.26 N reads 1.5 N (2.52 steps round to 3);
    // 0.062 mm gives 1.24 N, read as 1.0 N (2.48 steps round to 2).
    let mut cell = builtin_cell("tower").unwrap();
    let force = cell
        .sensors
        .iter_mut()
        .find(|s| s.kind == SensorKind::Force)
        .unwrap();
    force.resolution = 0.5;
    let source = format!(
        ".PROGRAM main()
    MOVE TRANS({FREE}, 199.937, 0, 180, 0)
    BREAK
    high = FORCE()
    MOVES TRANS({FREE}, 199.938, 0, 180, 0)
    BREAK
    low = FORCE()
.END
"
    );
    let (mut e, _, _) = in_cell(&source, cell);
    finished(&run(&mut e, None));
    assert_eq!(real(&e, "high"), 1.5);
    assert_eq!(real(&e, "low"), 1.0);
    assert!((e.controller().world().force() - 1.24).abs() < 1e-6);
}

#[test]
fn a_picked_and_placed_block_ends_where_the_program_put_it() {
    // Take C from the table (tool point at its centre, palm on its top), put it down 1 mm
    // above the table at (450, −300): it drops to 200 + 25 = 225 there.
    let source = format!(
        ".PROGRAM main()
    MOVE TRANS(550, -150, 300, 0, 180, 0)
    MOVES TRANS(550, -150, 225, 0, 180, 0)
    CLOSEI
    gripped = HELD()
    width = HAND()
    MOVES TRANS(550, -150, 300, 0, 180, 0)
    MOVE TRANS({FREE}, 300, 0, 180, 0)
    MOVES TRANS({FREE}, 226, 0, 180, 0)
    OPENI
    after = HELD()
    DEPARTS 50
.END
"
    );
    let (mut e, _, events) = in_tower(&source);
    finished(&run(&mut e, None));
    assert_eq!(real(&e, "gripped"), -1.0);
    assert_eq!(real(&e, "width"), 50.0);
    assert_eq!(real(&e, "after"), 0.0);
    let c = e
        .controller()
        .world()
        .box_pose("C")
        .unwrap()
        .translation
        .vector;
    assert!(
        (c - nalgebra::Vector3::new(450.0, -300.0, 225.0)).norm() < 1e-6,
        "{c:?}"
    );
    let events = text(&events);
    assert!(events.contains(r#""kind":"grip","line":4,"opening":50.000000,"held":true"#));
    assert!(events.contains(r#""kind":"grip","line":10,"opening":50.000000,"held":false"#));
}

#[test]
fn a_block_released_over_nothing_falls_to_the_table() {
    // B (on A, centre 275) carried over block D (top 350) in straight lines at z = 450 and let
    // go over bare table 75 mm up: it falls to 225. (A joint move straight there would swing
    // B through D: a collision.)
    let source = format!(
        ".PROGRAM main()
    MOVE TRANS(550, 150, 350, 0, 180, 0)
    MOVES TRANS(550, 150, 275, 0, 180, 0)
    CLOSEI
    MOVES TRANS(550, 150, 450, 0, 180, 0)
    MOVES TRANS({FREE}, 450, 0, 180, 0)
    MOVES TRANS({FREE}, 300, 0, 180, 0)
    OPENI
.END
"
    );
    let (mut e, _, _) = in_tower(&source);
    finished(&run(&mut e, None));
    let b = e
        .controller()
        .world()
        .box_pose("B")
        .unwrap()
        .translation
        .vector;
    assert!(
        (b - nalgebra::Vector3::new(450.0, -300.0, 225.0)).norm() < 1e-6,
        "{b:?}"
    );
    // A, under B before, has not moved.
    let a = e
        .controller()
        .world()
        .box_pose("A")
        .unwrap()
        .translation
        .vector;
    assert!((a - nalgebra::Vector3::new(550.0, 150.0, 225.0)).norm() < 1e-9);
}

#[test]
fn closing_on_nothing_closes_fully_and_grasp_branches() {
    let source = format!(
        ".PROGRAM main()
    MOVE TRANS({FREE}, 300, 0, 180, 0)
    CLOSEI
    gripped = HELD()
    width = HAND()
    OPENI
    missed = 0
    GRASP 10, 100
    missed = -1
100 missed = missed + 1
.END
"
    );
    let (mut e, _, _) = in_tower(&source);
    finished(&run(&mut e, None));
    assert_eq!(real(&e, "gripped"), 0.0);
    assert_eq!(real(&e, "width"), 0.0);
    // GRASP closed below 10 mm: it jumped to 100, skipping `missed = -1`.
    assert_eq!(real(&e, "missed"), 1.0);
}

#[test]
fn put_with_nothing_held_fails_at_the_fail_line_of_get_put() {
    let tower = tower_source();
    let source = format!(
        "{tower}
.PROGRAM bad()
    MOVE p.3
    CALL get.put(p.3, p.b1, \"PUT\")
.END
"
    );
    // The line of `FAIL "Nothing in gripper!"` in tower.rpl, found in the text.
    let fail_line = tower
        .lines()
        .position(|l| l.contains("FAIL \"Nothing in gripper!\""))
        .unwrap() as u32
        + 1;
    let (mut e, _, _) = in_tower(&source);
    let RunOutcome::Error(err) = run(&mut e, Some("bad")) else {
        panic!("PUT with nothing held did not fail");
    };
    assert_eq!(err.code_str(), "rpl::runtime::fail");
    assert_eq!(err.message(), "Nothing in gripper!");
    assert_eq!(err.line, fail_line);
    assert_eq!(err.program, "get.put");
}

#[test]
fn driving_into_the_table_is_a_collision_at_the_motion_statement() {
    let source = format!(
        ".PROGRAM main()
    MOVE TRANS({FREE}, 250, 0, 180, 0)
    MOVES TRANS({FREE}, 150, 0, 180, 0)
    x = 1
    BREAK
.END
"
    );
    let (mut e, _, events) = in_tower(&source);
    let RunOutcome::Error(err) = run(&mut e, None) else {
        panic!("no collision");
    };
    // Forward processing: the program waits in BREAK (line 5) when the MOVES (line 3) hits;
    // the error belongs to the MOVES.
    assert_eq!(err.code_str(), "rpl::runtime::collision");
    assert_eq!(err.line, 3);
    assert_eq!(
        &source[err.span.start..err.span.end],
        format!("MOVES TRANS({FREE}, 150, 0, 180, 0)")
    );
    // Detected at the first period past 3 mm: at most 3 + one period's travel (the line runs
    // at 500 mm/s at most: 2 mm per period) deep.
    let depth = match &*err.kind {
        rpl::interp::RuntimeErrorKind::Collision {
            object,
            depth,
            cell,
        } => {
            assert_eq!(object, "table");
            // The message names the cell the table belongs to.
            assert_eq!(cell, "tower, built in");
            *depth
        }
        other => panic!("{other:?}"),
    };
    assert!(depth > 3.0 && depth <= 5.0, "{depth}");
    assert!(err.message().starts_with("collision with table: "));
    assert!(
        err.message().ends_with("mm deep (cell tower, built in)"),
        "{}",
        err.message()
    );
    assert!(text(&events).contains(r#""code":"rpl::runtime::collision""#));
    insta::assert_snapshot!(rpl::diagnostic::render_plain(err.as_ref()));
}

#[test]
fn runs_with_sensor_noise_are_deterministic_to_the_byte() {
    let mut cell = builtin_cell("tower").unwrap();
    for sensor in &mut cell.sensors {
        sensor.noise = 0.2;
    }
    let run_once = || {
        let (mut e, trace, events) = in_cell(&tower_source(), cell.clone());
        finished(&run(&mut e, None));
        (trace.bytes(), events.bytes())
    };
    let first = run_once();
    assert!(first == run_once());
}

#[test]
fn force_noise_has_the_given_spread_around_the_true_force() {
    let mut cell = builtin_cell("tower").unwrap();
    for sensor in &mut cell.sensors {
        sensor.noise = 0.5;
    }
    // Pressing the table 1 mm deep (true force 20 N, see the stiffness test), read FORCE()
    // once per control period 400 times.
    let source = format!(
        ".PROGRAM main()
    AUTO i, f
    MOVE TRANS({FREE}, 199, 0, 180, 0)
    BREAK
    first = FORCE()
    sum = 0
    squares = 0
    FOR i = 1 TO 400
        DELAY 0.004
        f = FORCE()
        sum = sum + f
        squares = squares + (f - 20) * (f - 20)
    END
.END
"
    );
    let (mut e, _, _) = in_cell(&source, cell);
    finished(&run(&mut e, None));
    // Mean of 400 draws with σ = 0.5: within 4 standard errors, 4 × 0.5 / 20 = 0.1 N of 20;
    // mean square deviation within 25 % of σ² = 0.25 (its standard error is σ²·√(2/400)
    // = 0.018).
    let mean = real(&e, "sum") / 400.0;
    assert!((mean - 20.0).abs() < 0.1, "{mean}");
    let variance = real(&e, "squares") / 400.0;
    assert!((variance - 0.25).abs() < 0.0625, "{variance}");
    assert!(real(&e, "first") != 20.0);
}
