//! Robot files: every built-in loads with the numbers its file states, and every kind of bad
//! file gives its own located diagnostic (insta snapshots of the rendered text).

use rpl::diagnostic::render_plain;
use rpl::robot::{
    DEFAULT_ROBOT, DhConvention, JointKind, RobotFileError, builtin_names, builtin_robot,
    load_robot, parse_robot,
};

/// A small valid file that the bad-file cases below each break in one way.
const GOOD: &str = r#"name = "two-link"
dh = "modified"

[[joints]]
type = "revolute"
a = 0
alpha = 0
d = 0
theta = 0
limits = [-170, 170]

[[joints]]
type = "revolute"
a = 300
alpha = 0
d = 0
theta = 0
limits = [-150, 150]
"#;

fn error_of(text: &str) -> RobotFileError {
    match parse_robot(text, "bad.toml") {
        Ok(robot) => panic!("expected an error, loaded {robot:?}"),
        Err(err) => err,
    }
}

#[test]
fn good_file_loads_with_defaults() {
    let robot = parse_robot(GOOD, "good.toml").unwrap();
    assert_eq!(robot.name, "two-link");
    assert_eq!(robot.dh, DhConvention::Modified);
    assert_eq!(robot.dof(), 2);
    assert_eq!(robot.joints[1].a, 300.0);
    assert_eq!(robot.joints[1].limits, [-150.0, 150.0]);
    // Documented defaults for omitted optional fields.
    assert_eq!(robot.joints[0].max_velocity, 180.0);
    assert_eq!(robot.joints[0].max_acceleration, 720.0);
    assert_eq!(robot.ready, vec![0.0, 0.0]);
    assert_eq!(robot.max_tool_speed, 500.0);
    assert_eq!(robot.description, "");
    assert_eq!(robot.base, rpl::geometry::Pose::identity());
    assert_eq!(robot.tool, rpl::geometry::Pose::identity());
}

fn code_of(err: &RobotFileError) -> String {
    miette::Diagnostic::code(err)
        .map(|c| c.to_string())
        .unwrap_or_default()
}

/// Renders the diagnostic of `text` and checks its stable code.
fn diagnostic(text: &str, code: &str) -> String {
    let err = error_of(text);
    assert_eq!(code_of(&err), code, "{}", render_plain(&err));
    render_plain(&err)
}

#[test]
fn missing_joint_field() {
    let text = GOOD.replace("a = 300\n", "");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::missing_field"));
}

#[test]
fn missing_top_level_field() {
    let text = GOOD.replace("name = \"two-link\"\n", "");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::missing_field"));
}

#[test]
fn missing_dh() {
    let text = GOOD.replace("dh = \"modified\"\n", "");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::missing_field"));
}

#[test]
fn wrong_type_string_for_number() {
    let text = GOOD.replace("a = 300", "a = \"300\"");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::wrong_type"));
}

#[test]
fn wrong_type_joints_as_single_table() {
    let text = "name = \"x\"\ndh = \"standard\"\n[joints]\ntype = \"revolute\"\n";
    insta::assert_snapshot!(diagnostic(text, "rpl::robot::wrong_type"));
}

#[test]
fn base_xyz_not_three_numbers() {
    let text = GOOD.replace(
        "dh = \"modified\"\n",
        "dh = \"modified\"\n[base]\nxyz = [0, 100]\n",
    );
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::wrong_length"));
}

#[test]
fn tool_rpy_element_not_a_number() {
    let text = GOOD.replace(
        "dh = \"modified\"\n",
        "dh = \"modified\"\n[tool]\nrpy = [0, \"90\", 0]\n",
    );
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::wrong_type"));
}

#[test]
fn limits_min_above_max() {
    let text = GOOD.replace("[-150, 150]", "[150, -150]");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::limits_reversed"));
}

#[test]
fn limits_not_a_pair() {
    let text = GOOD.replace("[-150, 150]", "[-150, 0, 150]");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::wrong_length"));
}

#[test]
fn unknown_joint_type() {
    let text = GOOD.replace("type = \"revolute\"\na = 300", "type = \"rotary\"\na = 300");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::unknown_joint_type"));
}

#[test]
fn no_joints_at_all() {
    let text = "name = \"x\"\ndh = \"standard\"\n";
    insta::assert_snapshot!(diagnostic(text, "rpl::robot::no_joints"));
}

#[test]
fn empty_joints_array() {
    let text = "name = \"x\"\ndh = \"standard\"\njoints = []\n";
    insta::assert_snapshot!(diagnostic(text, "rpl::robot::no_joints"));
}

#[test]
fn unknown_dh_convention() {
    let text = GOOD.replace("modified", "craig");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::unknown_dh"));
}

#[test]
fn unknown_joint_key_suggests_nearest() {
    let text = GOOD.replace("a = 300\nalpha = 0", "a = 300\nalfa = 0\nalpha = 0");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::unknown_key"));
}

#[test]
fn unknown_top_level_key_suggests_nearest() {
    let text = GOOD.replace(
        "dh = \"modified\"\n",
        "dh = \"modified\"\nmax_tool_sped = 400\n",
    );
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::unknown_key"));
}

#[test]
fn unknown_key_without_near_match() {
    let text = GOOD.replace("dh = \"modified\"\n", "dh = \"modified\"\npayload = 5\n");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::unknown_key"));
}

#[test]
fn negative_max_velocity() {
    let text = GOOD.replace(
        "limits = [-150, 150]",
        "limits = [-150, 150]\nmax_velocity = -90",
    );
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::invalid_value"));
}

#[test]
fn non_finite_number() {
    let text = GOOD.replace("a = 300", "a = nan");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::invalid_value"));
    let text = GOOD.replace("a = 300", "a = -inf");
    assert_eq!(code_of(&error_of(&text)), "rpl::robot::invalid_value");
}

#[test]
fn ready_outside_limits() {
    let text = GOOD.replace(
        "dh = \"modified\"\n",
        "dh = \"modified\"\nready = [0, 160]\n",
    );
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::invalid_value"));
}

#[test]
fn ready_wrong_count() {
    let text = GOOD.replace(
        "dh = \"modified\"\n",
        "dh = \"modified\"\nready = [0, 10, 20]\n",
    );
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::wrong_length"));
}

/// Without `ready`, a joint whose range excludes zero waits at the end of its range nearest
/// zero; the others stay at zero.
#[test]
fn default_ready_clamps_each_zero_into_its_limits() {
    let text = GOOD.replace("[-150, 150]", "[10, 150]");
    let robot = parse_robot(&text, "bad.toml").unwrap();
    assert_eq!(robot.ready, vec![0.0, 10.0]);
    let text = GOOD.replace("[-150, 150]", "[-150, -20]");
    assert_eq!(
        parse_robot(&text, "r.toml").unwrap().ready,
        vec![0.0, -20.0]
    );
}

#[test]
fn toml_syntax_error() {
    let text = GOOD.replace("a = 300", "a = = 300");
    insta::assert_snapshot!(diagnostic(&text, "rpl::robot::syntax"));
}

#[test]
fn unreadable_file() {
    let err = load_robot("no/such/dir/robot.toml").unwrap_err();
    assert_eq!(code_of(&err), "rpl::robot::unreadable");
    insta::assert_snapshot!(render_plain(&err));
}

#[test]
fn unknown_robot_name_lists_builtins() {
    let err = load_robot("pumaa").unwrap_err();
    assert_eq!(code_of(&err), "rpl::robot::unknown_robot");
    let text = render_plain(&err);
    for name in builtin_names() {
        assert!(text.contains(name), "{text}");
    }
    insta::assert_snapshot!(text);
}

#[test]
fn every_builtin_loads() {
    // (name, DoF, convention, joint kinds as R/P)
    let expected = [
        ("puma560", DhConvention::Standard, "RRRRRR"),
        ("stanford", DhConvention::Standard, "RRPRRR"),
        ("scara", DhConvention::Modified, "RRPR"),
        ("planar3", DhConvention::Modified, "RRR"),
        ("cylindrical", DhConvention::Modified, "RPPR"),
        ("anthro5", DhConvention::Standard, "RRRRR"),
        ("ur5", DhConvention::Standard, "RRRRRR"),
        ("viper_s850", DhConvention::Standard, "RRRRRR"),
        ("cobra_s600", DhConvention::Standard, "RRPR"),
    ];
    let names: Vec<&str> = expected.iter().map(|(n, _, _)| *n).collect();
    assert_eq!(builtin_names(), names.as_slice());
    for (name, dh, kinds) in expected {
        let robot = builtin_robot(name).unwrap_or_else(|| panic!("{name} does not load"));
        assert_eq!(robot.name, name);
        assert_eq!(robot.dh, dh, "{name}");
        let got: String = robot
            .joints
            .iter()
            .map(|j| match j.kind {
                JointKind::Revolute => 'R',
                JointKind::Prismatic => 'P',
            })
            .collect();
        assert_eq!(got, kinds, "{name}");
        assert!(!robot.description.is_empty(), "{name}");
        assert_eq!(robot.ready.len(), robot.dof(), "{name}");
        for (q, joint) in robot.ready.iter().zip(&robot.joints) {
            assert!(
                joint.within_limits(*q),
                "{name}: READY {q} outside {:?}",
                joint.limits
            );
            assert!(joint.max_velocity > 0.0 && joint.max_acceleration > 0.0);
        }
        assert!(robot.max_tool_speed > 0.0);
        // load_robot resolves the same name (any case) to the same robot.
        assert_eq!(load_robot(&name.to_uppercase()).unwrap(), robot);
    }
    assert!(builtin_robot(DEFAULT_ROBOT).is_some());
}

#[test]
fn load_robot_reads_a_file_path() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/puma560.toml");
    assert_eq!(load_robot(path).unwrap(), builtin_robot("puma560").unwrap());
}

#[test]
fn puma_file_states_corke_numbers() {
    // The numbers of Corke's Puma560.py (converted to mm and deg), typed in by hand here.
    let robot = builtin_robot("puma560").unwrap();
    let rows: Vec<[f64; 4]> = robot
        .joints
        .iter()
        .map(|j| [j.a, j.alpha, j.d, j.theta])
        .collect();
    assert_eq!(
        rows,
        vec![
            [0.0, 90.0, 671.83, 0.0],
            [431.8, 0.0, 0.0, 0.0],
            [20.3, -90.0, 150.05, 0.0],
            [0.0, 90.0, 431.8, 0.0],
            [0.0, -90.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
        ]
    );
    let limits: Vec<[f64; 2]> = robot.joints.iter().map(|j| j.limits).collect();
    assert_eq!(
        limits,
        vec![
            [-160.0, 160.0],
            [-45.0, 225.0],
            [-225.0, 45.0],
            [-110.0, 170.0],
            [-100.0, 100.0],
            [-266.0, 266.0]
        ]
    );
    assert_eq!(robot.ready, vec![0.0, 90.0, -90.0, 0.0, 0.0, 0.0]);
}

#[test]
fn frames_use_rz_ry_rx() {
    use nalgebra::Vector3;
    let text = GOOD.replace(
        "dh = \"modified\"\n",
        "dh = \"modified\"\n[base]\nxyz = [100, 0, 0]\nrpy = [0, 0, 90]\n[tool]\nrpy = [90, 0, 90]\n",
    );
    let robot = parse_robot(&text, "frames.toml").unwrap();
    // Base: Rz(90) maps world x onto y; the origin sits at (100, 0, 0).
    assert!((robot.base.rotation * Vector3::x() - Vector3::y()).norm() < 1e-12);
    assert!((robot.base.translation.vector - Vector3::new(100.0, 0.0, 0.0)).norm() < 1e-12);
    // Tool: R = Rz(90)·Rx(90): z goes by Rx(90) to -y, then by Rz(90) to +x; x stays x under
    // Rx, then Rz turns it to y. The other order, Rx(90)·Rz(90), would send z to -y and x to z.
    assert!((robot.tool.rotation * Vector3::z() - Vector3::x()).norm() < 1e-12);
    assert!((robot.tool.rotation * Vector3::x() - Vector3::y()).norm() < 1e-12);
}

#[test]
fn integer_and_float_numbers_both_accepted() {
    let text = GOOD.replace("a = 300", "a = 3_00.5e0");
    assert_eq!(parse_robot(&text, "f.toml").unwrap().joints[1].a, 300.5);
    let text = GOOD.replace("a = 300", "a = 0x12C");
    assert_eq!(parse_robot(&text, "h.toml").unwrap().joints[1].a, 300.0);
}

#[test]
fn error_stays_small_enough_to_return_by_value() {
    // Clippy's result_large_err fires at 128 bytes; callers return and wrap RobotFileError, so
    // it keeps its bulk (the file text) behind an Arc.
    assert!(std::mem::size_of::<RobotFileError>() < 128);
}
