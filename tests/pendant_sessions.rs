//! Scripted pendant sessions through the library: every mode, the enable, E-STOP and speed-cap
//! rules, the limit, singularity, configuration and contact refusals, the jaws. Expected values
//! are hand-derived (DH products written out below, the cell's dimensions) or properties of the
//! trace (speeds by finite differences, limits never exceeded).

use rpl::cell::builtin_cell;
use rpl::geometry::Pose;
use rpl::pendant::script::{apply, parse_line};
use rpl::pendant::{
    Action, Axis, CompState, ENABLE_TIMEOUT, JOG_TIMEOUT, JogBy, MANUAL_TOOL_SPEED, Mode, Pendant,
    PendantOptions,
};
use rpl::robot::builtin_robot;
use rpl::sim::events::format_event;
use rpl::sim::sink::{EventSink, TraceSink};
use rpl::sim::{Event, OutputError, TraceSample};
use std::cell::RefCell;
use std::rc::Rc;

/// Trace rows kept in memory: t, the joints, x, y, z, hand, line.
#[derive(Clone, Default)]
struct Rows(Rc<RefCell<Vec<Vec<f64>>>>);

impl TraceSink for Rows {
    fn sample(&mut self, sample: &TraceSample<'_>) -> Result<(), OutputError> {
        let mut row = vec![sample.t];
        row.extend_from_slice(sample.joints);
        row.extend(sample.tool.translation.vector.iter());
        row.push(sample.hand);
        row.push(f64::from(sample.line));
        self.0.borrow_mut().push(row);
        Ok(())
    }
}

/// Events kept in memory as their JSON lines.
#[derive(Clone, Default)]
struct Events(Rc<RefCell<String>>);

impl EventSink for Events {
    fn event(&mut self, event: &Event) -> Result<(), OutputError> {
        let line = format_event(event)?;
        let mut text = self.0.borrow_mut();
        text.push_str(&line);
        if !line.ends_with('\n') {
            text.push('\n');
        }
        Ok(())
    }
}

struct Session {
    pendant: Pendant,
    trace: Rows,
    events: Events,
}

fn session(robot: &str, cell: &str) -> Session {
    let mut pendant = Pendant::new(
        builtin_robot(robot).unwrap(),
        builtin_cell(cell).unwrap(),
        PendantOptions::default(),
        None,
    )
    .unwrap();
    let trace = Rows::default();
    let events = Events::default();
    pendant
        .controller_mut()
        .set_trace_sink(Box::new(trace.clone()));
    pendant
        .controller_mut()
        .set_event_sink(Box::new(events.clone()));
    pendant.controller_mut().write_sample(0);
    Session {
        pendant,
        trace,
        events,
    }
}

impl Session {
    /// Runs script lines; returns the refusal codes, in order.
    fn run(&mut self, script: &str) -> Vec<String> {
        self.pendant.take_notices();
        let mut codes = Vec::new();
        for line in script.lines() {
            let command = parse_line(line).unwrap_or_else(|e| panic!("{line}: {e:?}"));
            if let Some(command) = command {
                apply(&mut self.pendant, &command);
            }
            for notice in self.pendant.take_notices() {
                if let Some(r) = notice.refusal {
                    codes.push(r.code);
                }
            }
        }
        codes
    }

    fn joints(&self) -> Vec<f64> {
        self.pendant.controller().joints().to_vec()
    }

    fn here(&self) -> Pose {
        self.pendant.controller().here()
    }

    /// The trace rows so far (t, joints..., x, y, z, hand, line).
    fn rows(&self) -> Vec<Vec<f64>> {
        self.trace.0.borrow().clone()
    }

    fn events(&self) -> String {
        self.events.0.borrow().clone()
    }
}

/// The largest tool-point speed between consecutive trace rows, mm/s.
fn max_tool_speed(rows: &[Vec<f64>], joints: usize) -> f64 {
    rows.windows(2)
        .filter(|w| w[1][0] > w[0][0])
        .map(|w| {
            let d: f64 = (0..3)
                .map(|k| (w[1][1 + joints + k] - w[0][1 + joints + k]).powi(2))
                .sum::<f64>()
                .sqrt();
            d / (w[1][0] - w[0][0])
        })
        .fold(0.0, f64::max)
}

/// The largest speed of joint `j` between consecutive rows, deg/s.
fn max_joint_speed(rows: &[Vec<f64>], j: usize) -> f64 {
    rows.windows(2)
        .filter(|w| w[1][0] > w[0][0])
        .map(|w| (w[1][1 + j] - w[0][1 + j]).abs() / (w[1][0] - w[0][0]))
        .fold(0.0, f64::max)
}

/// A PUMA pose with the gripper pointing down in front of the robot (the FREE moves put
/// q2 = 45, q3 = -135, q5 = 90 - ... chosen so that joint 5 is well away from 0).
const PUMA_READY_TO_JOG: &str =
    "enable on\nspeed 100\nmode free\nfree j2 45\nfree j3 -135\nfree j5 45\n";

#[test]
fn no_motion_without_enable() {
    let mut s = session("puma560", "tower");
    let before = s.joints();
    let codes = s.run("jog j2 -5\nmode world\njog +x 10\nmode free\nfree j1 10\nhand close");
    assert_eq!(codes, ["rpl::pendant::not_enabled"; 4]);
    assert_eq!(s.joints(), before);
    assert_eq!(s.pendant.controller().gripper().opening(), 80.0);
}

#[test]
fn a_joint_step_moves_exactly_that_far_and_enable_times_out() {
    let mut s = session("puma560", "tower");
    let codes = s.run("enable on\njog j2 -5\njog j6 +12.5");
    assert!(codes.is_empty(), "{codes:?}");
    // READY is (0, 90, -90, 0, 0, 0).
    assert_eq!(s.joints(), [0.0, 85.0, -90.0, 0.0, 0.0, 12.5]);
    // Enable turns itself off after ENABLE_TIMEOUT s without a key.
    let wait = format!("wait {}s\njog j1 1", ENABLE_TIMEOUT + 0.1);
    assert_eq!(s.run(&wait), ["rpl::pendant::not_enabled"]);
    assert!(!s.pendant.enabled());
    // A key within the timeout keeps it on.
    let wait = format!(
        "enable on\nwait {}s\njog j1 1\nwait {}s\njog j1 1",
        ENABLE_TIMEOUT - 1.0,
        ENABLE_TIMEOUT - 1.0
    );
    assert!(s.run(&wait).is_empty());
    assert!((s.joints()[0] - 2.0).abs() < 1e-12);
}

#[test]
fn a_joint_jog_stops_at_the_limit_with_a_message() {
    let mut s = session("puma560", "empty");
    // Joint 3 of the PUMA: limits [-225, 45]; from -90, -200 would reach -290.
    let codes = s.run("enable on\nspeed 100\njog j3 -200");
    assert_eq!(codes, ["rpl::pendant::joint_limit"]);
    assert_eq!(s.joints()[2], -225.0);
    // At the limit, further jogs that way are refused and move nothing; the other way works.
    assert_eq!(s.run("jog j3 -1"), ["rpl::pendant::joint_limit"]);
    assert_eq!(s.joints()[2], -225.0);
    assert!(s.run("jog j3 +1").is_empty());
    assert_eq!(s.joints()[2], -224.0);
    // A continuous jog toward a limit stops there too (held longer than it takes).
    let codes = s.run("hold +j3 10s");
    assert_eq!(codes, ["rpl::pendant::joint_limit"]);
    assert_eq!(s.joints()[2], 45.0);
    // FREE mode clamps a typed value to the range.
    let codes = s.run("mode free\nfree j1 500");
    assert_eq!(codes, ["rpl::pendant::joint_limit"]);
    assert_eq!(s.joints()[0], 160.0);
    for row in s.rows() {
        assert!((-225.0..=45.0).contains(&row[3]), "{row:?}");
    }
}

#[test]
fn manual_speed_is_capped_at_250_mm_per_s() {
    // WORLD at 100 %: a 200 mm line cruises at the cap (250 mm/s) and never above it.
    let mut s = session("puma560", "empty");
    assert!(s.run(PUMA_READY_TO_JOG).is_empty());
    let start = s.rows().len();
    assert!(s.run("mode world\njog -z 200").is_empty());
    let rows = s.rows();
    let speed = max_tool_speed(&rows[start - 1..], 6);
    assert!(speed <= MANUAL_TOOL_SPEED + 1e-6, "{speed}");
    assert!(speed > MANUAL_TOOL_SPEED - 1.0, "{speed}");
    // The same at 40 %: 100 mm/s.
    let start = rows.len();
    assert!(s.run("speed 40\njog +z 200").is_empty());
    let rows = s.rows();
    let speed = max_tool_speed(&rows[start - 1..], 6);
    assert!(speed <= 100.0 + 1e-6 && speed > 99.0, "{speed}");
}

#[test]
fn a_joint_jog_keeps_the_tool_under_the_cap_and_the_joint_under_its_limit() {
    let mut s = session("puma560", "empty");
    assert!(s.run(PUMA_READY_TO_JOG).is_empty());
    // Joint 1 swings the whole arm: the tool point is r from its axis (the horizontal distance
    // to the base z axis), so joint 1 may turn at most 250 / r rad/s, below its 100 deg/s.
    let p = s.here().translation.vector;
    let r = p.x.hypot(p.y);
    let start = s.rows().len();
    assert!(s.run("mode joint\njog j1 60").is_empty());
    let rows = s.rows();
    let tool = max_tool_speed(&rows[start - 1..], 6);
    let joint = max_joint_speed(&rows[start - 1..], 0);
    assert!(
        tool <= MANUAL_TOOL_SPEED + 1e-6 && tool > MANUAL_TOOL_SPEED - 1.0,
        "{tool}"
    );
    let cap = (MANUAL_TOOL_SPEED / r).to_degrees();
    assert!(joint <= cap + 1e-6 && joint > cap - 0.5, "{joint} vs {cap}");
    // Joint 6 turns about the flange axis, on which the tool point lies: no cap from the tool
    // speed, so it runs at its own limit (110 deg/s) and the tool point stays put.
    let start = rows.len();
    assert!(s.run("jog j6 90").is_empty());
    let rows = s.rows();
    let joint = max_joint_speed(&rows[start - 1..], 5);
    assert!(joint <= 110.0 + 1e-6 && joint > 109.0, "{joint}");
    assert!(max_tool_speed(&rows[start - 1..], 6) < 1e-3);
}

#[test]
fn world_and_tool_jogs_move_along_their_axes() {
    let mut s = session("puma560", "empty");
    assert!(s.run(PUMA_READY_TO_JOG).is_empty());
    let before = s.here();
    assert!(s.run("mode world\njog +y 30").is_empty());
    let moved = s.here().translation.vector - before.translation.vector;
    assert!(
        (moved - nalgebra::Vector3::new(0.0, 30.0, 0.0)).norm() < 1e-6,
        "{moved}"
    );
    assert!(s.here().rotation.angle_to(&before.rotation) < 1e-9);
    // TOOL: along the tool's own z axis (the approach direction).
    let before = s.here();
    assert!(s.run("mode tool\njog +z 20").is_empty());
    let moved = s.here().translation.vector - before.translation.vector;
    let approach = before.rotation * nalgebra::Vector3::z();
    assert!((moved - approach * 20.0).norm() < 1e-6, "{moved}");
    // A rotation about the tool's z keeps the tool point and turns by exactly that much.
    let before = s.here();
    assert!(s.run("jog +rz 30").is_empty());
    assert!((s.here().translation.vector - before.translation.vector).norm() < 1e-6);
    let turn = before.rotation.inverse() * s.here().rotation;
    assert!((turn.angle().to_degrees() - 30.0).abs() < 1e-6);
    assert!((turn.axis().unwrap().z - 1.0).abs() < 1e-9);
}

#[test]
fn a_cartesian_jog_into_a_singularity_is_refused() {
    let mut s = session("puma560", "empty");
    // Joint 5 at 2 deg: the wrist is near its singularity (joint 5 = 0); a TOOL rotation of
    // -10 deg about y would take joint 5 through 0.
    assert!(
        s.run("enable on\nspeed 100\nmode free\nfree j2 45\nfree j3 -135\nfree j5 2")
            .is_empty()
    );
    let codes = s.run("mode tool\njog +ry 10");
    assert_eq!(codes, ["rpl::pendant::singular"]);
    let q5 = s.joints()[4];
    assert!(
        q5 > 0.0 && q5 < 2.0,
        "stopped short of the singular pose, on its side: {q5}"
    );
    for row in s.rows() {
        assert!(row[5] >= 0.0, "joint 5 never crossed 0: {row:?}");
    }
    // Jogging on into it is refused and moves nothing.
    let before = s.joints();
    assert_eq!(s.run("jog +ry 10"), ["rpl::pendant::singular"]);
    assert_eq!(s.joints(), before);
}

#[test]
fn a_cartesian_jog_across_a_configuration_change_is_refused() {
    let mut s = session("puma560", "empty");
    // Joint 4 at 150 deg (limit 170): rotating about world x needs joint 4 past its limit in
    // this configuration; the solver would jump to the other shoulder (lefty).
    assert!(s.run(&format!("{PUMA_READY_TO_JOG}free j4 150")).is_empty());
    let codes = s.run("mode world\njog +rx 40");
    assert_eq!(codes, ["rpl::pendant::configuration_change"]);
    let q = s.joints();
    assert!(q[3] > 150.0 && q[3] < 170.0, "{q:?}");
    let config = rpl::kinematics::configuration(s.pendant.controller().robot(), &q).unwrap();
    assert_eq!(config.to_string(), "righty,above,noflip");
}

#[test]
fn a_jog_stops_on_contact_before_the_collision_depth() {
    let mut s = session("puma560", "tower");
    // The tool pointing down 50 mm above C's centre (550, -150, 225): C's top is at 250 and
    // the palm is 25 mm above the tool point, so the palm touches C with the tool point at 225
    // and stops 0.2 mm (CONTACT_PRESS) into it: z = 224.8.
    let pose = rpl::geometry::trans(550.0, -150.0, 275.0, 0.0, 180.0, 0.0);
    let q = rpl::kinematics::solve_near(
        s.pendant.controller().robot(),
        &pose,
        &[0.0, 45.0, -135.0, 0.0, 45.0, 0.0],
        &Default::default(),
    )
    .unwrap();
    s.pendant.controller_mut().set_joints(q.joints);
    let codes = s.run("enable on\nspeed 100\nmode world\njog -z 100");
    assert_eq!(codes, ["rpl::pendant::contact"]);
    let z = s.here().translation.vector.z;
    assert!(
        (z - (225.0 - rpl::pendant::CONTACT_PRESS)).abs() < 1e-6,
        "{z}"
    );
    let world = s.pendant.controller().world();
    assert!(
        (world.force() - 2.0).abs() < 1e-6,
        "0.2 mm at 10 N/mm: {}",
        world.force()
    );
    let events = s.events();
    assert!(
        events.contains(r#""kind":"contact","line":0,"object":"C""#),
        "{events}"
    );
    assert!(!events.contains("error"), "{events}");
    // Further down is refused at once; up is fine.
    assert_eq!(s.run("jog -z 5"), ["rpl::pendant::contact"]);
    assert!(s.run("jog +z 5").is_empty());
}

#[test]
fn the_jaws_pick_and_release_a_box() {
    let mut s = session("puma560", "tower");
    // The tool point at C's centre (550, -150, 225), pointing down, jaws open.
    let pose = rpl::geometry::trans(550.0, -150.0, 225.0, 0.0, 180.0, 0.0);
    let q = rpl::kinematics::solve_near(
        s.pendant.controller().robot(),
        &pose,
        &[0.0, 45.0, -135.0, 0.0, 45.0, 0.0],
        &Default::default(),
    )
    .unwrap();
    s.pendant.controller_mut().set_joints(q.joints);
    assert!(s.run("enable on\nhand close").is_empty());
    let c = s.pendant.controller();
    assert_eq!(c.world().held_name(), Some("C"));
    assert!((c.gripper().opening() - 50.0).abs() < 1e-9);
    // Up 100 mm and 100 mm along +x: C follows.
    assert!(s.run("mode world\njog +z 100\njog +x 100").is_empty());
    let at = s
        .pendant
        .controller()
        .world()
        .box_pose("C")
        .unwrap()
        .translation
        .vector;
    assert!(
        (at - nalgebra::Vector3::new(650.0, -150.0, 325.0)).norm() < 1e-6,
        "{at}"
    );
    // Open: C lands on the table, its centre 25 mm above the top at 200.
    assert!(s.run("hand open").is_empty());
    let at = s
        .pendant
        .controller()
        .world()
        .box_pose("C")
        .unwrap()
        .translation
        .vector;
    assert!(
        (at - nalgebra::Vector3::new(650.0, -150.0, 225.0)).norm() < 1e-6,
        "{at}"
    );
    assert!(s.pendant.controller().world().held_name().is_none());
    let events = s.events();
    assert!(
        events.contains(r#""kind":"grip","line":0,"opening":50.000000,"held":true"#),
        "{events}"
    );
}

#[test]
fn estop_stops_at_once_and_needs_a_reset() {
    let mut s = session("puma560", "empty");
    assert!(s.run(PUMA_READY_TO_JOG).is_empty());
    s.run("mode world");
    // A held +x jog, E-STOP a quarter second in.
    s.pendant.act(Action::Jog {
        axis: Axis::X,
        positive: true,
        by: JogBy::Hold,
    });
    for _ in 0..6 {
        s.pendant.advance(0.04);
        s.pendant.act(Action::Jog {
            axis: Axis::X,
            positive: true,
            by: JogBy::Hold,
        });
    }
    s.pendant.act(Action::EStop);
    let at_estop = s.here().translation.vector.x;
    s.pendant.advance(1.0);
    assert!(!s.pendant.controller().is_moving());
    let stopped = s.here().translation.vector.x;
    // Braking from at most 250 mm/s at the planner's 2000 mm/s² takes at most 15.6 mm.
    assert!(
        stopped - at_estop < 250.0 * 250.0 / (2.0 * 2000.0) + 1e-6,
        "{at_estop} -> {stopped}"
    );
    assert!(s.pendant.estop() && !s.pendant.power() && !s.pendant.enabled());
    // Nothing moves until reset and enable.
    assert_eq!(s.run("jog +x 10"), ["rpl::pendant::estop"]);
    assert_eq!(s.run("enable on"), ["rpl::pendant::estop"]);
    assert_eq!(s.run("reset\njog +x 10"), ["rpl::pendant::not_enabled"]);
    assert!(s.run("enable on\njog +x 10").is_empty());
    assert!((s.here().translation.vector.x - stopped - 10.0).abs() < 1e-6);
    assert!(
        s.events()
            .contains(r#""kind":"stop","line":0,"reason":"estop""#)
    );
}

#[test]
fn a_continuous_jog_brakes_one_timeout_after_the_last_repeat() {
    let mut s = session("puma560", "empty");
    assert!(s.run(PUMA_READY_TO_JOG).is_empty());
    assert!(s.run("mode world\nspeed 40").is_empty());
    let press = Action::Jog {
        axis: Axis::Y,
        positive: true,
        by: JogBy::Hold,
    };
    let start = s.rows().len();
    s.pendant.act(press.clone());
    // Repeats every 40 ms for 1 s: the arm keeps moving.
    for _ in 0..25 {
        s.pendant.advance(0.04);
        assert!(s.pendant.controller().is_moving());
        s.pendant.act(press.clone());
    }
    while s.pendant.controller().is_moving() {
        s.pendant.advance(0.004);
    }
    let rows = s.rows();
    let motion = &rows[start..];
    // The speed (y per period) starts to fall in the first period after the timeout.
    let speeds: Vec<(f64, f64)> = motion
        .windows(2)
        .map(|w| (w[1][0], (w[1][8] - w[0][8]) / (w[1][0] - w[0][0])))
        .collect();
    // At most 40 % of 250 mm/s (the planner slows this line to keep the joints within their
    // limits, uniformly, so it cruises at one speed).
    let cruise = speeds.iter().map(|(_, v)| *v).fold(0.0, f64::max);
    assert!(cruise <= 100.0 + 1e-6, "{cruise}");
    let first_slower = speeds
        .iter()
        .skip(20)
        .find(|(_, v)| *v < cruise - 0.01)
        .map(|(t, _)| *t)
        .unwrap();
    // The jog started at the first press (its first period is the row after the last idle
    // one); the last key came 1.0 s later, so it brakes in the first period after
    // 1.0 + JOG_TIMEOUT s.
    let t0 = motion[0][0] - 0.004;
    let braking_at = first_slower - t0;
    assert!(
        (braking_at - (1.0 + JOG_TIMEOUT)).abs() <= 0.0081,
        "braking starts {braking_at} s after the first press"
    );
    assert!(speeds.iter().all(|(_, v)| *v <= cruise + 1e-6));
}

#[test]
fn comp_mode_steps_runs_and_holds_the_taught_program() {
    let mut s = session("puma560", "empty");
    assert!(s.run(PUMA_READY_TO_JOG).is_empty());
    let codes = s.run("mode joint\nrecord\njog j1 30\nrecord\njog j1 30\nrecord\nmode comp");
    assert!(codes.is_empty(), "{codes:?}");
    // Lines: 1 .PROGRAM, 2 MOVE #p1, 3 MOVE #p2, 4 MOVE #p3, 5 .END. The arm is at p3.
    let (_, current) = s.pendant.program_lines();
    assert_eq!(current, None);
    assert!(s.run("step").is_empty());
    // MOVE #p1 ran, its motion finished: the arm is at p1, the program held before line 3.
    assert_eq!(s.joints()[0], 0.0);
    assert_eq!(s.pendant.program_lines().1, Some(3));
    assert_eq!(s.pendant.comp_state(), CompState::Held { motion: false });
    assert!(s.run("step").is_empty());
    assert_eq!(s.joints()[0], 30.0);
    assert_eq!(s.pendant.program_lines().1, Some(4));
    // RUN goes on to the end.
    assert!(s.run("run").is_empty());
    assert_eq!(s.joints()[0], 60.0);
    assert_eq!(s.pendant.comp_state(), CompState::Idle);
    // RUN from the start, HOLD part-way: nothing moves while held; RUN finishes it.
    s.pendant.act(Action::Run);
    s.pendant.advance(0.3);
    s.pendant.act(Action::Hold);
    assert!(matches!(s.pendant.comp_state(), CompState::Held { .. }));
    let held = s.joints();
    assert!(held[0] < 60.0 && held[0] > 0.0, "{held:?}");
    s.pendant.advance(2.0);
    assert_eq!(s.joints(), held);
    assert!(s.run("run").is_empty());
    assert_eq!(s.joints()[0], 60.0);
    // Jogs are refused in COMP mode; RECORD too.
    assert_eq!(
        s.run("jog j1 5\nrecord"),
        ["rpl::pendant::wrong_mode", "rpl::pendant::wrong_mode"]
    );
}

#[test]
fn comp_mode_needs_enable_and_estop_aborts_the_program() {
    let mut s = session("puma560", "empty");
    assert!(
        s.run(&format!(
            "{PUMA_READY_TO_JOG}mode joint\nrecord\njog j1 90\nrecord\nmode comp"
        ))
        .is_empty()
    );
    s.pendant.act(Action::Enable { on: false });
    assert_eq!(s.run("run"), ["rpl::pendant::not_enabled"]);
    s.pendant.act(Action::Enable { on: true });
    s.pendant.act(Action::Run);
    s.pendant.advance(0.5);
    s.pendant.act(Action::EStop);
    s.pendant.advance(2.0);
    assert_eq!(s.pendant.comp_state(), CompState::Idle);
    assert!(!s.pendant.engine().is_active());
    assert!(!s.pendant.controller().is_moving());
    assert!(s.events().contains(r#""reason":"estop""#));
}

#[test]
fn a_session_is_deterministic() {
    let script = format!(
        "{PUMA_READY_TO_JOG}mode world\nhold +x 0.7s\njog -z 30\nmode joint\nhold -j1 0.3s\nrecord"
    );
    let mut a = session("puma560", "tower");
    let mut b = session("puma560", "tower");
    a.run(&script);
    b.run(&script);
    assert_eq!(a.rows(), b.rows());
    assert_eq!(a.events(), b.events());
    assert_eq!(a.pendant.mode(), Mode::Joint);
}

/// Random key sessions (seeded): nothing panics, no joint ever leaves its limits, and in the
/// manual modes the tool point never exceeds 250 mm/s. `RPL_PROPTEST_CASES` scales the count.
#[test]
fn random_manual_sessions_keep_every_rule() {
    use rand::{Rng, SeedableRng};
    let cases: usize = std::env::var("RPL_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(6);
    for case in 0..cases {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(case as u64);
        let mut s = session("puma560", "tower");
        s.run("enable on\nspeed 100");
        for _ in 0..40 {
            let axis = match rng.random_range(0..2) {
                0 => Axis::Joint(rng.random_range(0..6)),
                _ => Axis::CARTESIAN[rng.random_range(0..6)],
            };
            let action = match rng.random_range(0..12) {
                0 => Action::Mode {
                    mode: [Mode::Joint, Mode::World, Mode::Tool, Mode::Free]
                        [rng.random_range(0..4)],
                },
                1 => Action::Speed {
                    percent: rng.random_range(1.0..=100.0),
                },
                2 => Action::Hand {
                    hand: if rng.random_bool(0.5) {
                        rpl::pendant::Hand::Open
                    } else {
                        rpl::pendant::Hand::Close
                    },
                },
                3 => Action::Record { name: None },
                4 => Action::Free {
                    joint: rng.random_range(0..6),
                    value: rng.random_range(-300.0..300.0),
                },
                5 => Action::EStop,
                6 => Action::Reset,
                7 => Action::Enable { on: true },
                8 => Action::Jog {
                    axis,
                    positive: rng.random_bool(0.5),
                    by: JogBy::Hold,
                },
                _ => Action::Jog {
                    axis,
                    positive: rng.random_bool(0.5),
                    by: JogBy::Distance(rng.random_range(0.0..150.0)),
                },
            };
            s.pendant.act(action);
            let wait: f64 = rng.random_range(0.0..1.5);
            s.pendant.advance(wait);
        }
        s.pendant.advance(5.0);
        let rows = s.rows();
        let robot = s.pendant.controller().robot().clone();
        for row in &rows {
            for (j, joint) in robot.joints.iter().enumerate() {
                let q = row[1 + j];
                assert!(
                    q >= joint.limits[0] - 1e-9 && q <= joint.limits[1] + 1e-9,
                    "case {case}: joint {} at {q}",
                    j + 1
                );
            }
        }
        let speed = max_tool_speed(&rows, 6);
        assert!(
            speed <= MANUAL_TOOL_SPEED + 1e-6,
            "case {case}: {speed} mm/s"
        );
        assert!(!s.events().contains(r#""kind":"error""#), "case {case}");
    }
}
