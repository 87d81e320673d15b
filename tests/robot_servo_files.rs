//! The `[joints.servo]` table of robot files: values load as written, omitted gains come from
//! pole placement, and every kind of bad servo table gives its own located diagnostic (insta
//! snapshots of the rendered text).

use rpl::diagnostic::render_plain;
use rpl::robot::{JointKind, RobotFileError, ServoParams, parse_robot};

/// A one-joint robot whose servo table is `servo`.
fn robot_with_servo(servo: &str) -> String {
    format!(
        r#"name = "one-link"
dh = "modified"

[[joints]]
type = "revolute"
a = 0
alpha = 0
d = 0
theta = 0
limits = [-170, 170]

[joints.servo]
{servo}
"#
    )
}

fn diagnostic(text: &str, code: &str) -> String {
    let err: RobotFileError = match parse_robot(text, "bad.toml") {
        Ok(robot) => panic!("expected an error, loaded {robot:?}"),
        Err(err) => err,
    };
    let found = miette::Diagnostic::code(&err)
        .map(|c| c.to_string())
        .unwrap_or_default();
    assert_eq!(found, code, "{}", render_plain(&err));
    render_plain(&err)
}

#[test]
fn a_full_servo_table_loads_as_written() {
    let text = robot_with_servo(
        "inertia = 0.5\ndamping = 2\nkp = 300\nki = 1000\nkd = 20\ngravity = -4.5\nencoder_counts = 4096",
    );
    let robot = parse_robot(&text, "servo.toml").unwrap();
    assert_eq!(
        robot.joints[0].servo,
        Some(ServoParams {
            inertia: 0.5,
            damping: 2.0,
            kp: 300.0,
            ki: 1000.0,
            kd: 20.0,
            gravity: -4.5,
            encoder_counts: Some(4096),
        })
    );
}

#[test]
fn omitted_gains_come_from_pole_placement() {
    // J = 0.5, B = 2, ω = 25: kp = 3·0.5·625 = 937.5, ki = 0.5·15625 = 7812.5,
    // kd = 3·0.5·25 − 2 = 35.5.
    let robot = parse_robot(&robot_with_servo("inertia = 0.5\ndamping = 2"), "s.toml").unwrap();
    let servo = robot.joints[0].servo.unwrap();
    assert_eq!((servo.kp, servo.ki, servo.kd), (937.5, 7812.5, 35.5));
    assert_eq!(servo.gravity, 0.0);
    assert_eq!(servo.encoder_counts, None);
    // No table at all: the nominal model J = 1, B = 1 (kd = 74), resolved when the servo is
    // built.
    let bare = parse_robot(
        &robot_with_servo("").replace("[joints.servo]\n", ""),
        "b.toml",
    )
    .unwrap();
    assert_eq!(bare.joints[0].servo, None);
    assert_eq!(bare.joints[0].servo_params().kd, 74.0);
    assert_eq!(
        ServoParams::nominal(JointKind::Prismatic).inertia,
        10.0,
        "prismatic nominal mass"
    );
}

#[test]
fn an_inline_servo_table_is_the_same() {
    let inline = robot_with_servo("").replace(
        "[joints.servo]\n",
        "servo = { inertia = 0.5, damping = 2 }\n",
    );
    let table = robot_with_servo("inertia = 0.5\ndamping = 2");
    assert_eq!(
        parse_robot(&inline, "a.toml").unwrap(),
        parse_robot(&table, "b.toml").unwrap()
    );
}

#[test]
fn servo_negative_inertia() {
    let text = robot_with_servo("inertia = -2");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::invalid_value"));
}

#[test]
fn servo_negative_damping() {
    let text = robot_with_servo("damping = -0.1");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::invalid_value"));
}

#[test]
fn servo_unknown_key_suggests_nearest() {
    let text = robot_with_servo("kpp = 10");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::unknown_key"));
}

#[test]
fn servo_not_a_table() {
    let text = robot_with_servo("").replace("[joints.servo]\n", "servo = 5\n");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::wrong_type"));
}

#[test]
fn servo_gain_not_a_number() {
    let text = robot_with_servo("kp = \"high\"\nki = 0\nkd = 1");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::wrong_type"));
}

#[test]
fn servo_gains_given_in_part() {
    let text = robot_with_servo("inertia = 1\nkd = 10");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::invalid_value"));
}

#[test]
fn servo_gains_unstable() {
    // J = 1, B = 0: (B + kd)·kp = 1·100 = 100 < J·ki = 1000.
    let text = robot_with_servo("inertia = 1\ndamping = 0\nkp = 100\nki = 1000\nkd = 1");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::invalid_value"));
}

#[test]
fn servo_encoder_counts_not_an_integer() {
    let text = robot_with_servo("encoder_counts = 2.5");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::wrong_type"));
}

#[test]
fn servo_encoder_counts_zero() {
    let text = robot_with_servo("encoder_counts = 0");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::invalid_value"));
}
