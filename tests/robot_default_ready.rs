//! Robot files without `ready`, taken from published DH tables whose all-zero joint vector lies
//! outside a limit: every command loads them, READY is each joint's zero clamped into its
//! limits (shown by `rpl robots`), and `rpl fk` / `rpl ik` answer with poses checked against
//! hand calculations.
//!
//! Sources (also in each file's header):
//! - Stanford arm: the built-in `robots/stanford.toml` without its `ready` line: Corke's Robotics
//!   Toolbox model (`roboticstoolbox/models/DH/Stanford.py`) after Stanford AIM-177, fig. 2.3;
//!   prismatic boom in [304.8, 1270] mm.
//! - Franka Emika Panda: `tests/robots/panda.toml`, Franka Emika's "Robot and interface
//!   specifications" (https://frankaemika.github.io/docs/control_parameters.html).
//! - KUKA LWR 4: `tests/robots/lwr4.toml`, A. De Luca's DH exercise for the KUKA LWR4
//!   (http://www.diag.uniroma1.it/~deluca/rob1_en/09_Exercise_DH_KukaLWR4.pdf) as modelled in
//!   Corke's toolbox (`roboticstoolbox/models/DH/LWR4.py`), with that model's limits.
//! - RAWR Orion5: `tests/robots/orion5.toml`, Corke's toolbox (`roboticstoolbox/models/DH/
//!   Orion5.py`) after the Orion5 user manual.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use rpl::robot::{Robot, builtin_source, load_robot, parse_robot};

fn rpl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .output()
        .expect("the rpl binary runs")
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn robot_file(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/robots")
        .join(name)
        .display()
        .to_string()
}

/// The built-in Stanford arm's file without its `ready` line, written to a scratch directory.
fn stanford_without_ready() -> String {
    let text: String = builtin_source("stanford")
        .unwrap()
        .lines()
        .filter(|line| !line.starts_with("ready"))
        .map(|line| format!("{line}\n"))
        .collect();
    assert!(!text.contains("\nready"), "the ready line is gone");
    let dir: PathBuf =
        std::env::temp_dir().join(format!("rpl-default-ready-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("stanford.toml");
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// The numbers of `rpl fk --json`'s `trans` [x, y, z, yaw, pitch, roll] and its matrix.
fn fk_json(robot: &str, joints: &str) -> (Vec<f64>, Vec<Vec<f64>>) {
    let out = rpl(&["fk", "--robot", robot, "--joints", joints, "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let value: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let numbers = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let matrix = value["matrix"]
        .as_array()
        .unwrap()
        .iter()
        .map(numbers)
        .collect();
    (numbers(&value["trans"]), matrix)
}

fn assert_near(actual: f64, expected: f64, what: &str) {
    assert!(
        (actual - expected).abs() < 1e-3,
        "{what}: {actual} != {expected}"
    );
}

fn assert_position(robot: &str, joints: &str, expected: [f64; 3]) {
    let (trans, _) = fk_json(robot, joints);
    for (axis, (a, e)) in ["x", "y", "z"].iter().zip(trans.iter().zip(expected)) {
        assert_near(*a, e, &format!("{robot} at [{joints}], {axis}"));
    }
}

fn joints_text(q: &[f64]) -> String {
    q.iter().map(f64::to_string).collect::<Vec<_>>().join(",")
}

fn loaded(path: &str) -> Robot {
    match load_robot(path) {
        Ok(robot) => robot,
        Err(err) => panic!("{}", rpl::diagnostic::render_plain(&err)),
    }
}

#[test]
fn every_file_loads_with_the_clamped_zero_as_ready() {
    let cases: [(String, Vec<f64>); 4] = [
        (
            stanford_without_ready(),
            vec![0.0, 0.0, 304.8, 0.0, 0.0, 0.0],
        ),
        (
            robot_file("panda.toml"),
            vec![0.0, 0.0, 0.0, -3.9992, 0.0, 0.0, 0.0],
        ),
        (
            robot_file("lwr4.toml"),
            vec![0.0, 0.0, 0.0, -3.9992, 0.0, 0.0, 0.0],
        ),
        (robot_file("orion5.toml"), vec![0.0, 10.0, 20.0, 45.0]),
    ];
    for (path, ready) in cases {
        let robot = loaded(&path);
        assert_eq!(robot.ready, ready, "{path}");
        for (q, joint) in robot.ready.iter().zip(&robot.joints) {
            assert!(joint.within_limits(*q), "{path}: {q}");
        }
        // `rpl robots FILE` shows it, and says it is the default.
        let out = rpl(&["robots", &path]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        let text = stdout(&out);
        let shown: Vec<String> = ready.iter().map(f64::to_string).collect();
        assert!(
            text.contains(&format!(
                "ready  [{}] (the default: each joint's zero clamped into its limits)",
                shown.join(", ")
            )),
            "{text}"
        );
    }
    // A file that gives another `ready` keeps it, not marked as the default.
    let stanford = parse_robot(builtin_source("stanford").unwrap(), "stanford.toml").unwrap();
    assert_eq!(stanford.ready, [0.0, 0.0, 508.0, 0.0, 0.0, 0.0]);
    let listing = stdout(&rpl(&["robots", "stanford"]));
    assert!(
        listing.contains("ready  [0, 0, 508, 0, 0, 0]\n"),
        "{listing}"
    );
}

/// Stanford arm (standard DH): with q1 = q2 = 0 frame 2 is the world frame at (0, 154, 412);
/// joint 3 (theta = -90) points x3 along -y, slides the boom d3 up z and a3 = 20.3 along x3; the
/// wrist rows at zero cancel (Rx(-90)·Rx(90)). So the tool is at (0, 154 - 20.3, 412 + d3).
#[test]
fn stanford_fk_and_ik_without_ready() {
    let path = stanford_without_ready();
    assert_position(&path, "0,0,304.8,0,0,0", [0.0, 133.7, 716.8]);
    assert_position(&path, "0,0,1270,0,0,0", [0.0, 133.7, 1682.0]);
    // q1 = 90 turns the whole arm about the world z: (x, y) = (-133.7, 0).
    assert_position(&path, "90,0,508,0,0,0", [-133.7, 0.0, 920.0]);
    round_trip(&path, &[20.0, -30.0, 700.0, 10.0, 40.0, -15.0]);
}

/// Panda, planar poses (q1 = q3 = q5 = 0): joint 2 turns about +y, joints 4 and 6 about -y. With
/// angles measured from +z towards +x, the shoulder is at z = 333, the elbow axis at
/// S + R(q2)·(82.5, 316), the wrist axis at E + R(q2 - q4)·(-82.5, 384) and the flange at
/// W + R(q2 - q4 - q6)·(88, -107), where R(b)·(x, z) = (x cos b + z sin b, z cos b - x sin b).
fn panda_planar_flange(q2: f64, q4: f64, q6: f64) -> [f64; 3] {
    let turn = |b: f64, x: f64, z: f64| {
        let (s, c) = b.to_radians().sin_cos();
        (x * c + z * s, z * c - x * s)
    };
    let (ex, ez) = turn(q2, 82.5, 316.0);
    let (wx, wz) = turn(q2 - q4, -82.5, 384.0);
    let (fx, fz) = turn(q2 - q4 - q6, 88.0, -107.0);
    [ex + wx + fx, 0.0, 333.0 + ez + wz + fz]
}

#[test]
fn panda_fk_and_ik_without_ready() {
    let path = robot_file("panda.toml");
    // All zeros (outside joint 4's limits: fk warns but answers): the flange at
    // (88, 0, 333 + 316 + 384 - 107) = (88, 0, 926), pointing down.
    let out = rpl(&["fk", "--robot", &path, "--joints", "0,0,0,0,0,0,0"]);
    assert!(stderr(&out).contains("joint 4 value 0 is outside its limits"));
    let (trans, matrix) = fk_json(&path, "0,0,0,0,0,0,0");
    assert_eq!(panda_planar_flange(0.0, 0.0, 0.0), [88.0, 0.0, 926.0]);
    for (a, e) in trans.iter().zip([88.0, 0.0, 926.0]) {
        assert_near(*a, e, "panda zero");
    }
    assert_near(matrix[2][2], -1.0, "the flange z points down");
    // The default READY (joint 4 at -3.9992) and Franka's start pose
    // q = [0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4] (flange at (306.891, 0, 590.282): 333 + (316 + 82.5)·cos 45 + 82.5 - 107 up,
    // (82.5 - 316)·sin 45 + 384 + 88 forward).
    assert_position(
        &path,
        "0,0,0,-3.9992,0,0,0",
        panda_planar_flange(0.0, -3.9992, 0.0),
    );
    let start = panda_planar_flange(-45.0, -135.0, 90.0);
    assert_near(start[0], 306.891, "start x");
    assert_near(start[2], 590.282, "start z");
    assert_position(&path, "0,-45,0,-135,0,90,45", start);
    round_trip(&path, &[10.0, -40.0, 15.0, -120.0, 5.0, 95.0, 30.0]);
}

/// LWR 4 (standard DH): at zero the chain is straight up, tool at 400 + 390 + 103 = 893; joint 4
/// turns about z3 = +y through (0, 0, 400), so the tip goes to (493 sin q4, 0, 400 + 493 cos q4).
#[test]
fn lwr4_fk_and_ik_without_ready() {
    let path = robot_file("lwr4.toml");
    assert_position(&path, "0,0,0,0,0,0,0", [0.0, 0.0, 893.0]);
    for q4 in [-3.9992_f64, -90.0] {
        let (s, c) = q4.to_radians().sin_cos();
        assert_position(
            &path,
            &format!("0,0,0,{q4},0,0,0"),
            [493.0 * s, 0.0, 400.0 + 493.0 * c],
        );
    }
    round_trip(&path, &[15.0, 30.0, -20.0, -70.0, 25.0, 60.0, -10.0]);
}

/// Orion5: the turret (alpha = 90) stands the arm's plane up in the world x-z plane; in it the
/// shoulder, elbow and wrist links (170.384, -136.307, 126 mm) add up at angles q2, q2 + q3,
/// q2 + q3 + q4 from the world x towards z, from the shoulder at (30.309, 0, 53).
fn orion5_tool(q2: f64, q3: f64, q4: f64) -> [f64; 3] {
    let link = |length: f64, angle: f64| {
        let (s, c) = angle.to_radians().sin_cos();
        (length * c, length * s)
    };
    let parts = [
        link(170.384, q2),
        link(-136.307, q2 + q3),
        link(126.0, q2 + q3 + q4),
    ];
    let x: f64 = parts.iter().map(|p| p.0).sum();
    let z: f64 = parts.iter().map(|p| p.1).sum();
    [30.309 + x, 0.0, 53.0 + z]
}

#[test]
fn orion5_fk_and_ik_without_ready() {
    let path = robot_file("orion5.toml");
    // The toolbox's "stretched out vertically" qv = [0, 90, 180, 180]:
    // z = 53 + 170.384 + 136.307 + 126 = 485.691 above x = 30.309.
    assert_position(&path, "0,90,180,180", [30.309, 0.0, 485.691]);
    assert_position(&path, "0,10,20,45", orion5_tool(10.0, 20.0, 45.0));
    round_trip(&path, &[30.0, 60.0, 120.0, 150.0]);
}

/// `rpl ik` of the pose `rpl fk` gives for `q`, near the default READY: a solution within the
/// limits whose pose is that pose (for a 7R arm, any of the redundant solutions).
fn round_trip(path: &str, q: &[f64]) {
    let robot = loaded(path);
    let (trans, _) = fk_json(path, &joints_text(q));
    let pose = joints_text(&trans);
    let out = rpl(&["ik", "--robot", path, "--pose", &pose, "--json"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{path} at {pose}: {}",
        stderr(&out)
    );
    let value: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let solutions = value["solutions"].as_array().unwrap();
    assert!(!solutions.is_empty(), "{path}: no solution");
    for solution in solutions {
        let joints: Vec<f64> = solution["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        for (value, joint) in joints.iter().zip(&robot.joints) {
            assert!(joint.within_limits(*value), "{path}: {joints:?}");
        }
        let (back, _) = fk_json(path, &joints_text(&joints));
        for (b, t) in back.iter().zip(&trans).take(3) {
            assert_near(*b, *t, &format!("{path}: ik then fk"));
        }
    }
}

/// A program runs on a robot file without `ready`: READY goes to the default pose.
#[test]
fn ready_statement_goes_to_the_default_pose() {
    let dir = std::env::temp_dir().join(format!("rpl-default-ready-run-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let program = dir.join("ready.rpl");
    std::fs::write(
        &program,
        ".PROGRAM main()\n    MOVE #PPOINT(10, -40, 15, -120, 5, 95, 30)\n    READY\n    BREAK\n    HERE #now\n    DECOMPOSE q[] = #now\n    TYPE q[3]\n.END\n",
    )
    .unwrap();
    let out = rpl(&[
        "run",
        program.to_str().unwrap(),
        "--robot",
        &robot_file("panda.toml"),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stdout(&out).starts_with("-3.9992"), "{}", stdout(&out));
}
