//! Hostile motions and runs (issue 22): the planner and the servo never panic on non-finite
//! numbers, a motion's duration is bounded, an out-of-reach line is unreachable rather than a
//! motion that moves nothing, the control period has a documented range, ACCEL refuses zero and
//! negative percentages, and a REACTE handler that fails again and again ends at the CALL depth
//! limit. Every run here is in a watchdog thread: a hang fails the test instead of stalling
//! the suite.

use std::sync::mpsc;
use std::time::Duration;

use rpl::diagnostic::render_plain;
use rpl::interp::{BufferHost, EngineOptions, RunOutcome, load};
use rpl::robot::{Robot, builtin_robot};
use rpl::sim::servo::ServoMode;
use rpl::trajectory::{MotionRequest, PlanOptions, plan};

/// How a run ended: `Ok(summary)` or `Err((code, rendered diagnostic))`.
type Ended = Result<String, (String, String)>;

/// Runs `source` on `robot` under `servo` with control period `dt` in a thread, at most
/// `seconds` of wall time; a panic or a hang fails the test.
fn run_within(seconds: u64, source: &str, robot: Robot, servo: ServoMode, dt: f64) -> Ended {
    let source = source.to_string();
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        let outcome = std::panic::catch_unwind(move || {
            let mut options = EngineOptions::default();
            options.controller.plan.dt = dt;
            let (mut engine, _) = load(&source, "hostile.rpl", robot, options)
                .unwrap_or_else(|p| panic!("{:?}", p.diagnostics));
            engine.controller_mut().set_servo(servo).expect("servo");
            engine.start(None, Vec::new()).expect("start");
            let mut host = BufferHost::default();
            match engine.run_to_end(&mut host, 5_000_000) {
                RunOutcome::Error(err) => Err((err.code_str(), render_plain(err.as_ref()))),
                other => Ok(format!(
                    "{other:?} after {:.3} s, path {:.1} mm",
                    engine.controller().time(),
                    engine.controller().path_length()
                )),
            }
        });
        let _ = send.send(outcome.map_err(|_| "panicked".to_string()));
    });
    match receive.recv_timeout(Duration::from_secs(seconds)) {
        Ok(Ok(ended)) => ended,
        Ok(Err(why)) => panic!("the run {why}"),
        Err(_) => panic!("the run did not end within {seconds} s"),
    }
}

fn puma() -> Robot {
    builtin_robot("puma560").unwrap()
}

fn code_of(ended: &Ended) -> &str {
    match ended {
        Ok(summary) => panic!("expected an error, the run ended: {summary}"),
        Err((code, _)) => code,
    }
}

/// A robot no file can give (the loader bounds every number): `a = 1e308` on joint 1, the
/// numbers of the panic.
fn huge_robot() -> Robot {
    let mut robot = puma();
    robot.joints[0].a = 1e308;
    robot
}

#[test]
fn a_non_finite_path_is_an_error_at_the_motion_not_a_panic() {
    // The program: FK of the huge arm gives infinities, so HERE and the line are not
    // numbers; the planner and the servo must say so at the motion.
    let source = ".PROGRAM main()\n    MOVE #PPOINT(10, 10, 10, 10, 10, 10)\n    HERE p\n    MOVES p\n.END\n";
    for servo in [ServoMode::Ideal, ServoMode::Pid] {
        let ended = run_within(60, source, huge_robot(), servo, 0.004);
        let code = code_of(&ended).to_string();
        assert!(code.starts_with("rpl::motion::"), "{servo:?}: {ended:?}");
        let (_, text) = ended.unwrap_err();
        assert!(
            text.contains("hostile.rpl:2") || text.contains("hostile.rpl:4"),
            "{text}"
        );
    }
}

#[test]
fn the_planner_refuses_every_non_finite_request() {
    let robot = huge_robot();
    let options = PlanOptions::default();
    let start = robot.ready.clone();
    let far = rpl::geometry::trans(400.0, 0.0, 400.0, 0.0, 180.0, 0.0);
    for request in [
        MotionRequest::line(far),
        MotionRequest::joint(vec![10.0; 6]),
        MotionRequest::new(rpl::trajectory::MotionKind::JointToPose { target: far }),
    ] {
        let result = std::panic::catch_unwind(|| plan(&robot, &start, &request, &options));
        let Ok(result) = result else {
            panic!("the planner panicked on {request:?}");
        };
        if let Ok(trajectory) = result {
            // A joint move of a huge arm is fine in joint space; every sample must be finite.
            let duration = trajectory.duration();
            assert!(duration.is_finite(), "{request:?}");
            for sample in trajectory.samples() {
                assert!(sample.q.iter().all(|q| q.is_finite()), "{request:?}");
            }
        }
    }
}

#[test]
fn the_planner_takes_models_a_millionfold_beyond_the_file_ranges_and_no_further() {
    // The dry run plans a line again with the joints' speed limits multiplied by 10^6 (its
    // "slowed" and path-joint-limit findings); the planner's own guard must let that model
    // through while still refusing one whose kinematics overflow.
    let mut lifted = puma();
    for joint in &mut lifted.joints {
        joint.max_velocity *= 1e6;
        joint.max_acceleration *= 1e6;
    }
    assert!(lifted.check_numbers().is_err(), "beyond a file's ranges");
    let from = rpl::geometry::trans(500.0, 0.0, 400.0, 0.0, 180.0, 0.0);
    let start = rpl::kinematics::solve_near(&lifted, &from, &lifted.ready, &Default::default())
        .expect("reachable")
        .joints;
    let to = rpl::geometry::trans(500.0, 100.0, 400.0, 0.0, 180.0, 0.0);
    let request = MotionRequest::line(to);
    let trajectory = plan(&lifted, &start, &request, &PlanOptions::default()).expect("planned");
    // 100 mm at the PUMA's nominal tool speed, the joints no longer binding: at least
    // 100 / max_tool_speed seconds.
    assert!(trajectory.duration() >= 100.0 / lifted.max_tool_speed);
    // 10^11 mm is the widened length bound; 10^12 is past it.
    let mut long = puma();
    long.joints[1].a = 1e12;
    let err = plan(
        &long,
        &long.ready.clone(),
        &request,
        &PlanOptions::default(),
    )
    .expect_err("refused");
    let code = miette::Diagnostic::code(&err).unwrap().to_string();
    assert_eq!(code, "rpl::motion::bad_robot", "{err}");
    assert!(
        err.to_string()
            .contains("joint 2's a 1000000000000 is outside"),
        "{err}"
    );
}

#[test]
fn a_line_far_out_of_reach_is_unreachable() {
    // Accepted before as a motion of 0 s that moved nothing (exit 0).
    let source = ".PROGRAM main()\n    MOVES TRANS(1e200, 0, 400, 0, 180, 0)\n.END\n";
    let ended = run_within(60, source, puma(), ServoMode::Ideal, 0.004);
    assert_eq!(code_of(&ended), "rpl::motion::unreachable", "{ended:?}");
    let (_, text) = ended.unwrap_err();
    assert!(text.contains("reach"), "{text}");
    // An arc whose target is out of reach, too.
    let source = ".PROGRAM main()\n    MOVEC TRANS(500, 100, 400, 0, 180, 0), TRANS(1e9, 0, 400, 0, 180, 0)\n.END\n";
    let ended = run_within(60, source, puma(), ServoMode::Ideal, 0.004);
    assert_eq!(code_of(&ended), "rpl::motion::unreachable", "{ended:?}");
}

#[test]
fn a_motion_longer_than_an_hour_is_refused_with_its_duration() {
    // 100 mm at 1e-4 mm/s is 10^6 s: planned for minutes before.
    let source = ".PROGRAM main()\n    SPEED 1E-4 MMPS\n    MOVES SHIFT(HERE BY 100, 0, 0)\n.END\n";
    let robot = puma();
    let ended = run_within(60, source, robot, ServoMode::Ideal, 0.004);
    assert_eq!(code_of(&ended), "rpl::motion::too_long", "{ended:?}");
    let (_, text) = ended.unwrap_err();
    // Hand calculation: the cruise is 100 mm / 1e-4 mm/s = 10^6 s (the ramps add 5e-8 s).
    assert!(text.contains("would take 1000000.000 s"), "{text}");
    assert!(text.contains("3600"), "{text}");
    // A joint move too: 10 degrees at 0.00001 % of 100 deg/s is 10^6 s.
    let source =
        ".PROGRAM main()\n    SPEED 0.00001\n    MOVE #PPOINT(10, 90, -90, 0, 0, 0)\n.END\n";
    let ended = run_within(60, source, puma(), ServoMode::Ideal, 0.004);
    assert_eq!(code_of(&ended), "rpl::motion::too_long", "{ended:?}");
}

#[test]
fn a_motion_of_nearly_an_hour_is_still_planned() {
    // 100 mm at 0.03 mm/s: 3333 s, within the bound. At the longest control period (0.1 s)
    // the check pass solves 33,000 samples.
    let robot = puma();
    let options = PlanOptions {
        dt: 0.1,
        ..PlanOptions::default()
    };
    let from = rpl::geometry::trans(500.0, 0.0, 400.0, 0.0, 180.0, 0.0);
    let start = rpl::kinematics::solve_near(&robot, &from, &robot.ready, &Default::default())
        .expect("reachable")
        .joints;
    let to = rpl::geometry::trans(500.0, 100.0, 400.0, 0.0, 180.0, 0.0);
    let request = MotionRequest::line(to).with_mmps(0.03);
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = send.send(plan(&robot, &start, &request, &options).map(|t| t.duration()));
    });
    let duration = receive
        .recv_timeout(Duration::from_secs(120))
        .expect("planned in time")
        .expect("within the bound");
    // Hand calculation: 100 / 0.03 = 3333.33 s of cruise, the ramps at 2000 mm/s² add 1.5e-5 s;
    // rounded up to whole periods of 0.1 s.
    assert!((duration - 3333.4).abs() < 0.11, "{duration}");
}

#[test]
fn the_control_period_has_a_documented_range() {
    use rpl::trajectory::{MAX_DT, MIN_DT};
    // 0.1 ms to 100 ms, written out by hand.
    assert_eq!((MIN_DT, MAX_DT), (1e-4, 0.1));
    let robot = puma();
    let start = robot.ready.clone();
    let request = MotionRequest::joint(vec![10.0, 90.0, -90.0, 0.0, 0.0, 0.0]);
    for dt in [1e-9, 9.9e-5, 0.1001, 1.0, -1.0, f64::NAN] {
        let options = PlanOptions {
            dt,
            ..PlanOptions::default()
        };
        let err = plan(&robot, &start, &request, &options).expect_err("refused");
        let code = miette::Diagnostic::code(&err).unwrap().to_string();
        assert_eq!(code, "rpl::motion::bad_setting", "{dt}: {err}");
    }
    for dt in [1e-4, 0.004, 0.1] {
        let options = PlanOptions {
            dt,
            ..PlanOptions::default()
        };
        plan(&robot, &start, &request, &options).expect("in range");
    }
}

#[test]
fn accel_refuses_zero_and_negative_percentages() {
    for (statement, column) in [
        ("ACCEL 0, 0", 11),
        ("ACCEL -5, -5", 11),
        ("ACCEL 50, 0", 15),
    ] {
        let source = format!(".PROGRAM main()\n    {statement}\n    TYPE \"not reached\"\n.END\n");
        let ended = run_within(60, &source, puma(), ServoMode::Ideal, 0.004);
        assert_eq!(
            code_of(&ended),
            "rpl::runtime::bad_operand",
            "{statement}: {ended:?}"
        );
        let (_, text) = ended.unwrap_err();
        assert!(
            text.contains(&format!("hostile.rpl:2:{column}")),
            "{statement}:\n{text}"
        );
    }
    // Within (0, 1] the nearest extreme, 1 %, as V+ does; above 100, 100 %.
    let source = ".PROGRAM main()\n    ACCEL 0.5, 250\n    DRIVE 1, 10, 100\n.END\n";
    assert!(run_within(60, source, puma(), ServoMode::Ideal, 0.004).is_ok());
}

#[test]
fn a_reacte_handler_that_fails_again_hits_the_call_depth_limit() {
    // It ran for minutes before, slowing down as its CALL chain grew.
    let source = "\
.PROGRAM main()
    REACTE handler
    x = 1/0
.END
.PROGRAM handler()
    REACTE handler
    y = 1/0
.END
";
    let ended = run_within(60, source, puma(), ServoMode::Ideal, 0.004);
    assert_eq!(
        code_of(&ended),
        "rpl::runtime::recursion_depth",
        "{ended:?}"
    );
    let (_, text) = ended.unwrap_err();
    assert!(text.contains("REACTE"), "{text}");
}

#[test]
fn a_reacte_handler_that_returns_still_continues() {
    // The limit counts nesting, not traps: a handler that returns each time runs on.
    let source = "\
.PROGRAM main()
    FOR i = 1 TO 300
        REACTE handler
        x = 1/0
    END
    TYPE \"done\", count
.END
.PROGRAM handler()
    count = count + 1
.END
";
    let source = source.replace(".PROGRAM main()\n", ".PROGRAM main()\n    count = 0\n");
    assert!(run_within(60, &source, puma(), ServoMode::Ideal, 0.004).is_ok());
}
