//! The `rpl fk` and `rpl robots` commands, run as the built binary.

use std::process::{Command, Output};

use rpl::geometry::{to_rpy, to_trans};
use rpl::kinematics::forward;
use rpl::robot::{builtin_names, builtin_robot};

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

fn numbers(value: &serde_json::Value) -> Vec<f64> {
    value
        .as_array()
        .expect("an array")
        .iter()
        .map(|v| v.as_f64().expect("a number"))
        .collect()
}

/// Runs `rpl fk --json` and checks its output against the library.
fn check_json(robot_name: &str, q: &[f64]) {
    let joints: Vec<String> = q.iter().map(|v| v.to_string()).collect();
    let joints = joints.join(",");
    let output = rpl(&["fk", "--robot", robot_name, "--joints", &joints, "--json"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let json: serde_json::Value = serde_json::from_str(&stdout(&output)).expect("valid JSON");
    let robot = builtin_robot(robot_name).unwrap();
    let pose = forward(&robot, q);
    let m = pose.to_homogeneous();
    let rows = json["matrix"].as_array().expect("matrix rows");
    assert_eq!(rows.len(), 4);
    for (r, row) in rows.iter().enumerate() {
        let row = numbers(row);
        assert_eq!(row.len(), 4);
        for (col, v) in row.iter().enumerate() {
            // Output is rounded to 1e-9.
            assert!(
                (v - m[(r, col)]).abs() < 1e-8,
                "{robot_name} {q:?} [{r},{col}]"
            );
        }
    }
    for (key, expected) in [("trans", to_trans(&pose)), ("rpy", to_rpy(&pose))] {
        let got = numbers(&json[key]);
        assert_eq!(got.len(), 6, "{key}");
        for (g, e) in got.iter().zip(expected) {
            // Angles near ±180 may come out on either side of the cut.
            let diff = (g - e).abs();
            assert!(
                diff < 1e-8 || (diff - 360.0).abs() < 1e-8,
                "{key}: {got:?} vs {expected:?}"
            );
        }
    }
}

#[test]
fn fk_json_matches_the_library() {
    check_json("puma560", &[0.0; 6]);
    check_json("puma560", &[10.0, 45.0, -120.0, 30.0, -45.0, 90.0]);
    check_json("ur5", &[0.0, -90.0, 0.0, -90.0, 0.0, 0.0]);
    check_json("stanford", &[20.0, -30.0, 700.0, 10.0, 20.0, 30.0]);
    check_json("scara", &[30.0, -60.0, -100.0, 45.0]);
    check_json("planar3", &[10.0, 20.0, 30.0]);
    check_json("cylindrical", &[45.0, 100.0, 250.0, -30.0]);
    check_json("anthro5", &[0.0, 90.0, -90.0, -90.0, 0.0]);
}

#[test]
fn fk_json_puma_qz_published_numbers() {
    // Corke's p560.fkine(qz): (452.1, -150.05, 431.8) from the shoulder, plus d1 = 671.83.
    let output = rpl(&["fk", "--joints", "0,0,0,0,0,0", "--json"]);
    assert_eq!(output.status.code(), Some(0));
    let json: serde_json::Value = serde_json::from_str(&stdout(&output)).unwrap();
    assert_eq!(
        numbers(&json["trans"]),
        vec![452.1, -150.05, 1103.63, 0.0, 0.0, 0.0]
    );
    assert_eq!(
        numbers(&json["rpy"]),
        vec![452.1, -150.05, 1103.63, 0.0, 0.0, 0.0]
    );
    assert_eq!(numbers(&json["matrix"][0]), vec![1.0, 0.0, 0.0, 452.1]);
    assert_eq!(numbers(&json["matrix"][3]), vec![0.0, 0.0, 0.0, 1.0]);
}

#[test]
fn fk_human_output() {
    let output = rpl(&["fk", "--joints", "0, 0, 0, 0, 0, 0"]);
    assert_eq!(output.status.code(), Some(0));
    let text = stdout(&output);
    assert!(text.contains("452.100") && text.contains("-150.050") && text.contains("1103.630"));
    assert!(!text.contains("-0.000"), "{text}");
    assert!(text.contains("trans") && text.contains("rpy"));
}

#[test]
fn fk_accepts_a_robot_file_and_leading_negative_values() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/planar3.toml");
    let output = rpl(&["fk", "--robot", path, "--joints", "-90,90,0", "--json"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let json: serde_json::Value = serde_json::from_str(&stdout(&output)).unwrap();
    // Eq. 7.15 with L0..L3 = 100, 400, 300, 100 and θ = (-90, 90, 0):
    // x = 100 c0 + 300 c0 + 400 c(-90) + 100 = 500, y = 100 s0 + 300 s0 + 400 s(-90) = -400.
    let trans = numbers(&json["trans"]);
    assert!(
        (trans[0] - 500.0).abs() < 1e-9 && (trans[1] + 400.0).abs() < 1e-9,
        "{trans:?}"
    );
}

#[test]
fn fk_outside_limits_warns_but_answers() {
    let output = rpl(&["fk", "--robot", "planar3", "--joints", "0,0,175"]);
    assert_eq!(output.status.code(), Some(0));
    assert!(stderr(&output).contains("joint 3 value 175 is outside its limits"));
}

#[test]
fn fk_bad_input_exits_2() {
    let wrong_count = rpl(&["fk", "--joints", "1,2,3"]);
    assert_eq!(wrong_count.status.code(), Some(2));
    assert!(stderr(&wrong_count).contains("puma560 has 6 joints, got 3 values"));

    let not_a_number = rpl(&["fk", "--joints", "0,0,abc,0,0,0"]);
    assert_eq!(not_a_number.status.code(), Some(2));
    assert!(stderr(&not_a_number).contains("value 3 `abc` is not a finite number"));

    let unknown_robot = rpl(&["fk", "--robot", "nosuch", "--joints", "0"]);
    assert_eq!(unknown_robot.status.code(), Some(2));
    assert!(stderr(&unknown_robot).contains("rpl::robot::unknown_robot"));

    let missing_joints = rpl(&["fk"]);
    assert_eq!(missing_joints.status.code(), Some(2));
}

#[test]
fn fk_bad_robot_file_exits_2_with_its_diagnostic() {
    let dir = std::env::temp_dir().join(format!("rpl-cli-fk-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, "name = \"bad\"\ndh = \"sideways\"\n").unwrap();
    let output = rpl(&["fk", "--robot", path.to_str().unwrap(), "--joints", "0"]);
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(output.status.code(), Some(2));
    let text = stderr(&output);
    assert!(
        text.contains("rpl::robot::unknown_dh") && text.contains("bad.toml"),
        "{text}"
    );
}

#[test]
fn robots_lists_every_builtin() {
    let output = rpl(&["robots"]);
    assert_eq!(output.status.code(), Some(0));
    let text = stdout(&output);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 9, "{text}");
    for (line, name) in lines.iter().zip(builtin_names()) {
        assert!(line.starts_with(name), "{line}");
        let dof = builtin_robot(name).unwrap().dof();
        assert!(line.contains(&format!("{dof} DoF")), "{line}");
    }
    assert!(lines[0].contains("(default)"));
}

#[test]
fn robots_name_prints_the_dh_table() {
    let output = rpl(&["robots", "puma560"]);
    assert_eq!(output.status.code(), Some(0));
    let text = stdout(&output);
    assert!(text.contains("standard"));
    assert!(text.contains("671.830") && text.contains("431.800") && text.contains("150.050"));
    assert!(text.contains("[-45, 225] deg"));
    assert!(text.contains("ready  [0, 90, -90, 0, 0, 0]"));
    assert!(text.contains("500 mm/s"));

    let scara = stdout(&rpl(&["robots", "scara"]));
    assert!(
        scara.contains("modified") && scara.contains("prismatic") && scara.contains("[-210, 0] mm")
    );

    let unknown = rpl(&["robots", "nosuch"]);
    assert_eq!(unknown.status.code(), Some(2));
}
