//! The controller's own unit tests.

use super::*;
use crate::geometry::trans;
use crate::robot::builtin_robot;

fn puma() -> Controller {
    Controller::new(
        builtin_robot("puma560").unwrap(),
        ControllerOptions::default(),
    )
}

fn run_out(c: &mut Controller) -> u64 {
    let mut periods = 0;
    while c.is_moving() {
        c.tick(0);
        periods += 1;
    }
    periods
}

#[test]
fn a_one_shot_speed_is_used_once() {
    let mut c = puma();
    c.settings_mut().speed_once = Some(SpeedSetting {
        percent: 50.0,
        mmps: None,
    });
    let mut q = c.joints().to_vec();
    q[0] += 30.0;
    c.start_motion(MotionKind::Joint { target: q.clone() }, 1)
        .unwrap();
    assert!(c.settings().speed_once.is_none());
    // 50 % of 100 deg/s with 300 deg/s²: 30/50 + 50/300 = 0.7667 s → 192 periods.
    assert_eq!(run_out(&mut c), 192);
    q[0] -= 30.0;
    c.start_motion(MotionKind::Joint { target: q }, 2).unwrap();
    // Full speed: a triangle, 2·sqrt(30/300) = 0.6325 s → 159 periods.
    assert_eq!(run_out(&mut c), 159);
    assert_eq!(c.motions(), 2);
    assert!((c.time() - 351.0 * 0.004).abs() < 1e-12);
}

#[test]
fn the_tool_transformation_moves_here_along_the_flange_z() {
    let mut c = puma();
    let flange = c.here();
    c.set_tool(trans(0.0, 0.0, 100.0, 0.0, 0.0, 0.0));
    let with_tool = c.here();
    let offset = with_tool.translation.vector - flange.translation.vector;
    let flange_z = flange.rotation * nalgebra::Vector3::z();
    assert!((offset - flange_z * 100.0).norm() < 1e-9);
    // A location is reached by the tool point: plan to it and check HERE.
    let target = trans(550.0, -100.0, 300.0, 0.0, 180.0, 0.0);
    c.start_motion(MotionKind::JointToPose { target }, 1)
        .unwrap();
    run_out(&mut c);
    let error = (c.here().to_homogeneous() - target.to_homogeneous())
        .abs()
        .max();
    assert!(error < 1e-6, "{error}");
}

#[test]
fn a_pending_grip_acts_when_the_next_motion_starts() {
    let mut c = puma();
    c.grip_at_next_motion(GripCommand::To(0.0));
    c.tick(0);
    assert_eq!(c.gripper().opening(), 80.0);
    let mut q = c.joints().to_vec();
    q[5] += 90.0;
    c.start_motion(MotionKind::Joint { target: q }, 1).unwrap();
    assert!(c.gripper().is_moving());
    c.tick(1);
    assert!((c.gripper().opening() - 79.6).abs() < 1e-9);
}

#[test]
fn a_straight_line_refuses_a_configuration_change_and_keeps_the_request() {
    let mut c = puma();
    let start = trans(500.0, -150.0, 300.0, 0.0, 180.0, 0.0);
    c.start_motion(MotionKind::JointToPose { target: start }, 1)
        .unwrap();
    run_out(&mut c);
    c.settings_mut().config.shoulder = Some(crate::kinematics::Shoulder::Lefty);
    let target = trans(500.0, 0.0, 300.0, 0.0, 180.0, 0.0);
    let err = c.start_motion(MotionKind::Line { target }, 2).unwrap_err();
    assert!(matches!(
        err,
        MotionError::IllegalConfigurationChange { .. }
    ));
    assert_eq!(c.motions(), 1);
    assert!(!c.is_moving());
}

#[test]
fn scripted_inputs_switch_at_their_period() {
    let mut c = puma();
    // dt = 4 ms; an event applies at the first period whose time + dt/2 is past its t:
    // t = 0.004 at period 1 (0.006 > 0.004); t = 0.010 not at period 2 (0.010 is not past
    // 0.010) but at period 3 (0.014).
    c.set_input_script(vec![
        ScriptedInput {
            t: 0.010,
            signal: 1001,
            on: true,
        },
        ScriptedInput {
            t: 0.004,
            signal: 1002,
            on: true,
        },
    ]);
    c.tick(0);
    assert!(
        c.signals().is_on(1002),
        "t = 0.004 applies at the first period"
    );
    assert!(!c.signals().is_on(1001));
    c.tick(0);
    assert!(!c.signals().is_on(1001), "not yet at t = 0.008");
    c.tick(0);
    assert!(c.signals().is_on(1001), "at t = 0.012");
}

#[test]
fn stopping_brakes_within_the_joint_limits() {
    let mut c = puma();
    let mut q = c.joints().to_vec();
    q[0] += 90.0;
    c.start_motion(MotionKind::Joint { target: q }, 1).unwrap();
    for _ in 0..100 {
        c.tick(1);
    }
    let mut previous = c.joints()[0];
    let mut speed = f64::INFINITY;
    c.stop_motion();
    while c.is_moving() {
        c.tick(1);
        let now = c.joints()[0];
        speed = (now - previous) / 0.004;
        assert!(speed.abs() <= 100.0 + 1e-9);
        previous = now;
    }
    assert!(speed.abs() < 2.0, "ends at rest: {speed}");
    assert!(previous < 90.0);
}
