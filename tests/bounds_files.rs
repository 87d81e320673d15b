//! Hostile numbers in robot and cell files (issue 22): every number is bounded to a documented
//! physical range, and a number outside it is a located `out_of_range` diagnostic naming the
//! range; the joint count and the number of cell objects are capped.
//!
//! The ranges asserted here are the documented ones (README, "Robot and cell file ranges"),
//! written out by hand, not read from the code.

use rpl::cell::{CellFileError, parse_cell};
use rpl::diagnostic::render_plain;
use rpl::robot::{RobotFileError, builtin_names, builtin_robot, parse_robot};

/// A small valid robot (two revolute joints, one prismatic) whose numbers the cases replace.
const ROBOT: &str = r#"name = "bounded"
dh = "standard"
max_tool_speed = 500

[base]
xyz = [0, 0, 0]
rpy = [0, 0, 0]

[tool]
xyz = [0, 0, 50]
rpy = [0, 0, 0]

[[joints]]
type = "revolute"
a = 300
alpha = 0
d = 400
theta = 0
limits = [-170, 170]
max_velocity = 180
max_acceleration = 720

[[joints]]
type = "revolute"
a = 250
alpha = 180
d = 0
theta = 0
limits = [-150, 150]
max_velocity = 180
max_acceleration = 720
servo = { inertia = 1, damping = 1, kp = 1875, ki = 15625, kd = 74, gravity = 0, encoder_counts = 4096 }

[[joints]]
type = "prismatic"
a = 0
alpha = 0
d = 0
theta = 0
limits = [0, 200]
max_velocity = 500
max_acceleration = 2000
"#;

fn robot_error(text: &str) -> RobotFileError {
    match parse_robot(text, "bad.robot.toml") {
        Ok(robot) => panic!("expected an error, loaded robot `{}`", robot.name),
        Err(err) => err,
    }
}

fn code<E: miette::Diagnostic>(err: &E) -> String {
    err.code().map(|c| c.to_string()).unwrap_or_default()
}

/// Replaces the `nth` (from 0) occurrence of `from` in `text` by `to`.
fn replace_nth(text: &str, from: &str, to: &str, nth: usize) -> String {
    let (at, _) = text
        .match_indices(from)
        .nth(nth)
        .unwrap_or_else(|| panic!("`{from}` #{nth} not in the text"));
    format!("{}{to}{}", &text[..at], &text[at + from.len()..])
}

#[test]
fn the_base_robot_loads() {
    let robot = parse_robot(ROBOT, "bounded.robot.toml").unwrap();
    assert_eq!(robot.dof(), 3);
}

/// Each key pushed just outside its documented range is `rpl::robot::out_of_range`, located at
/// the value; pushed onto the bound it loads.
#[test]
fn every_robot_number_has_a_documented_range() {
    // (text to replace, occurrence, outside, on the bound)
    let cases: &[(&str, usize, &str, &str)] = &[
        ("a = 300", 0, "a = 100001", "a = 100000"),
        ("a = 300", 0, "a = -1e308", "a = -100000"),
        ("d = 400", 0, "d = 1e308", "d = 100000"),
        ("alpha = 180", 0, "alpha = 361", "alpha = 360"),
        ("theta = 0", 0, "theta = -1e300", "theta = -360"),
        (
            "limits = [-170, 170]",
            0,
            "limits = [-3601, 170]",
            "limits = [-3600, 170]",
        ),
        (
            "limits = [0, 200]",
            0,
            "limits = [0, 100001]",
            "limits = [0, 100000]",
        ),
        (
            "max_velocity = 180",
            0,
            "max_velocity = 10001",
            "max_velocity = 10000",
        ),
        (
            "max_velocity = 180",
            0,
            "max_velocity = 0.0009",
            "max_velocity = 0.001",
        ),
        (
            "max_velocity = 500",
            0,
            "max_velocity = 100001",
            "max_velocity = 100000",
        ),
        (
            "max_acceleration = 720",
            0,
            "max_acceleration = 1000001",
            "max_acceleration = 1000000",
        ),
        (
            "max_acceleration = 2000",
            0,
            "max_acceleration = 1e7",
            "max_acceleration = 1e7",
        ),
        (
            "max_acceleration = 2000",
            0,
            "max_acceleration = 1.1e7",
            "max_acceleration = 1e7",
        ),
        (
            "max_tool_speed = 500",
            0,
            "max_tool_speed = 1e300",
            "max_tool_speed = 100000",
        ),
        (
            "xyz = [0, 0, 0]",
            0,
            "xyz = [0, 1e308, 0]",
            "xyz = [0, 100000, 0]",
        ),
        (
            "rpy = [0, 0, 0]",
            1,
            "rpy = [0, 0, 400]",
            "rpy = [0, 0, 360]",
        ),
        // Without gains, the pole-placement defaults follow J and B (stable at any J).
        (
            "inertia = 1, damping = 1, kp = 1875, ki = 15625, kd = 74,",
            0,
            "inertia = 1e7, damping = 1,",
            "inertia = 1e6, damping = 1,",
        ),
        (
            "inertia = 1, damping = 1, kp = 1875, ki = 15625, kd = 74,",
            0,
            "inertia = 1, damping = 1e10,",
            "inertia = 1, damping = 1e9,",
        ),
        ("kp = 1875,", 0, "kp = 1e13,", "kp = 1875,"),
        ("gravity = 0,", 0, "gravity = -1e10,", "gravity = -1e9,"),
        (
            "encoder_counts = 4096",
            0,
            "encoder_counts = 2000000000000",
            "encoder_counts = 1000000000000",
        ),
    ];
    for &(from, nth, outside, bound) in cases {
        if outside != bound {
            let text = replace_nth(ROBOT, from, outside, nth);
            let err = robot_error(&text);
            assert_eq!(
                code(&err),
                "rpl::robot::out_of_range",
                "{outside}: {}",
                render_plain(&err)
            );
            let rendered = render_plain(&err);
            let value = outside
                .split('=')
                .nth(1)
                .unwrap()
                .trim()
                .trim_end_matches(',');
            let line = text
                .lines()
                .position(|l| l.contains(value.trim_start_matches('[')))
                .unwrap()
                + 1;
            assert!(
                rendered.contains(&format!("bad.robot.toml:{line}:")),
                "{outside} located on line {line}:\n{rendered}"
            );
        }
        let text = replace_nth(ROBOT, from, bound, nth);
        if let Err(err) = parse_robot(&text, "bound.robot.toml") {
            panic!("{bound} is on the bound and loads:\n{}", render_plain(&err));
        }
    }
}

#[test]
fn a_huge_link_is_refused_with_its_range() {
    // The issue's case: `a = 1e308` made `rpl run --servo pid` panic in the planner.
    let text = replace_nth(ROBOT, "a = 300", "a = 1e308", 0);
    let rendered = render_plain(&robot_error(&text));
    insta::assert_snapshot!(rendered);
}

/// A robot of `n` identical revolute joints.
fn chain(n: usize) -> String {
    let mut text = String::from("name = \"chain\"\ndh = \"standard\"\n");
    for _ in 0..n {
        text.push_str(
            "[[joints]]\ntype = \"revolute\"\na = 10\nalpha = 90\nd = 0\ntheta = 0\nlimits = [-170, 170]\n",
        );
    }
    text
}

#[test]
fn the_joint_count_is_capped_at_32() {
    assert_eq!(parse_robot(&chain(32), "chain.toml").unwrap().dof(), 32);
    let err = robot_error(&chain(33));
    assert_eq!(
        code(&err),
        "rpl::robot::too_many_joints",
        "{}",
        render_plain(&err)
    );
    let err = robot_error(&chain(1000));
    let rendered = render_plain(&err);
    assert!(rendered.contains("1000 joints"), "{rendered}");
    assert!(rendered.contains("32"), "{rendered}");
    // The longest chain's numerical IK answers a target beyond its reach (32 links of 10 mm)
    // at once, by how far, instead of after every restart.
    let robot = parse_robot(&chain(32), "chain.toml").unwrap();
    let far = rpl::geometry::trans(1000.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let seed = robot.ready.clone();
    match rpl::kinematics::solve_near(&robot, &far, &seed, &Default::default()) {
        Err(rpl::kinematics::IkError::OutOfReach { excess_mm }) => {
            // Hand calculation: 1000 mm against 32 · 10 mm.
            assert!((excess_mm - 680.0).abs() < 1e-9, "{excess_mm}");
        }
        other => panic!("expected out of reach, got {other:?}"),
    }
}

#[test]
fn every_built_in_robot_is_within_the_ranges() {
    for name in builtin_names() {
        builtin_robot(name).unwrap_or_else(|| panic!("{name} loads"));
    }
}

// ---- cell files ----

const CELL: &str = r#"name = "bounded"

[table]
height = 200
centre = [500, 0]
size = [800, 1000]
stiffness = 10

[[boxes]]
name = "A"
size = [50, 50, 50]
xyz = [550, 150, 225]
rpy = [0, 0, 30]
mass = 0.1

[[obstacles]]
name = "D"
size = [100, 100, 150]
xyz = [550, -200, 275]
rpy = [0, 0, 0]

[[sensors]]
name = "wrist"
kind = "force"
signal = 1001
threshold = 5
resolution = 0.1
offset = 0
noise = 0

[[sensors]]
name = "eye"
kind = "proximity"
signal = 1002
range = 300
threshold = 10

[[events]]
signal = 1003
t = 1.0
on = true
"#;

fn cell_error(text: &str) -> CellFileError {
    match parse_cell(text, "bad.cell.toml") {
        Ok(cell) => panic!("expected an error, loaded cell `{}`", cell.name),
        Err(err) => err,
    }
}

#[test]
fn the_base_cell_loads() {
    let cell = parse_cell(CELL, "bounded.cell.toml").unwrap();
    assert_eq!(cell.boxes.len(), 1);
}

const TABLE_KEYS: &[&str] = &["height", "centre", "size = [800", "stiffness"];

#[test]
fn every_cell_number_has_a_documented_range() {
    // (text to replace, occurrence, outside, on the bound); a box moved stays on the table.
    let cases: &[(&str, usize, &str, &str)] = &[
        ("height = 200", 0, "height = 1e308", "height = 100000"),
        (
            "centre = [500, 0]",
            0,
            "centre = [500, -1e300]",
            "centre = [500, -100000]",
        ),
        (
            "size = [800, 1000]",
            0,
            "size = [800, 100001]",
            "size = [800, 100000]",
        ),
        (
            "stiffness = 10",
            0,
            "stiffness = 1e300",
            "stiffness = 1000000",
        ),
        (
            "size = [50, 50, 50]",
            0,
            "size = [50, 50, 0.0009]",
            "size = [50, 50, 50]",
        ),
        (
            "xyz = [550, -200, 275]",
            0,
            "xyz = [1e308, -200, 275]",
            "xyz = [100000, -200, 275]",
        ),
        (
            "size = [100, 100, 150]",
            0,
            "size = [100, 100, 100001]",
            "size = [100, 100, 100000]",
        ),
        (
            "rpy = [0, 0, 30]",
            0,
            "rpy = [0, 0, 1e300]",
            "rpy = [0, 0, -360]",
        ),
        ("mass = 0.1", 0, "mass = 10001", "mass = 10000"),
        ("mass = 0.1", 0, "mass = 1e-7", "mass = 1e-6"),
        ("threshold = 5", 0, "threshold = 1e7", "threshold = 1000000"),
        (
            "resolution = 0.1",
            0,
            "resolution = 1e300",
            "resolution = 1000000",
        ),
        ("offset = 0", 0, "offset = -1e7", "offset = -1000000"),
        ("noise = 0", 0, "noise = 1e300", "noise = 1000000"),
        ("range = 300", 0, "range = 100001", "range = 100000"),
        ("t = 1.0", 0, "t = 1e300", "t = 1000000"),
    ];
    // The table alone, for the table's own keys (a box would no longer rest on a table moved
    // to its bounds).
    let table = CELL.split("[[boxes]]").next().unwrap();
    for &(from, nth, outside, bound) in cases {
        let base = if TABLE_KEYS.iter().any(|k| from.starts_with(k)) {
            table
        } else {
            CELL
        };
        let text = replace_nth(base, from, outside, nth);
        let err = cell_error(&text);
        assert_eq!(
            code(&err),
            "rpl::cell::out_of_range",
            "{outside}: {}",
            render_plain(&err)
        );
        let text = replace_nth(base, from, bound, nth);
        if let Err(err) = parse_cell(&text, "bound.cell.toml") {
            panic!("{bound} is on the bound and loads:\n{}", render_plain(&err));
        }
    }
}

#[test]
fn a_huge_table_is_refused_with_its_range() {
    let text = replace_nth(CELL, "height = 200", "height = 1e308", 0);
    insta::assert_snapshot!(render_plain(&cell_error(&text)));
}

#[test]
fn the_number_of_cell_entries_is_capped() {
    // 1,001 obstacles (obstacles may overlap, so only the cap can refuse them).
    let mut text = String::new();
    for i in 0..1001 {
        text.push_str(&format!(
            "[[obstacles]]\nname = \"o{i}\"\nsize = [1, 1, 1]\nxyz = [{i}, 0, 0]\n"
        ));
    }
    let started = std::time::Instant::now();
    let err = cell_error(&text);
    assert_eq!(code(&err), "rpl::cell::too_many", "{}", render_plain(&err));
    assert!(render_plain(&err).contains("1000"));
    // The cap comes before the pairwise rules: refusing is quick.
    assert!(started.elapsed().as_secs() < 10);

    let mut events = String::new();
    for i in 0..10_001 {
        events.push_str(&format!("[[events]]\nsignal = 1001\nt = {i}\non = true\n"));
    }
    let err = cell_error(&events);
    assert_eq!(code(&err), "rpl::cell::too_many", "{}", render_plain(&err));
}
