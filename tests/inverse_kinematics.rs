//! Inverse kinematics: round trips FK(IK(FK(q))) = FK(q) over random joint vectors, the closed
//! forms return the original configuration, configuration labels, the choice of the solution
//! nearest a seed, the numerical solver's success rate, and every error.

#[path = "support/ik_robots.rs"]
mod ik_robots;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rpl::geometry::{Pose, clean_angle, trans};
use rpl::kinematics::ik::{BranchIk, Solver, solve_branch};
use rpl::kinematics::{
    ArmConfig, ConfigRequest, Elbow, IkError, Shoulder, Wrist, configuration, forward, solve_all,
    solve_near, solve_numeric, solver_for,
};
use rpl::robot::{JointKind, Robot};

fn cases(default: usize) -> usize {
    std::env::var("RPL_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn random_joints(rng: &mut ChaCha8Rng, robot: &Robot) -> Vec<f64> {
    robot
        .joints
        .iter()
        .map(|j| rng.random_range(j.limits[0]..=j.limits[1]))
        .collect()
}

/// Position (mm) and rotation (rad) distance between two poses.
fn pose_distance(a: &Pose, b: &Pose) -> (f64, f64) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        a.rotation.angle_to(&b.rotation),
    )
}

fn assert_reaches(robot: &Robot, q: &[f64], target: &Pose) {
    let (dp, dr) = pose_distance(&forward(robot, q), target);
    assert!(
        dp < 1e-6 && dr < 1e-9,
        "{}: FK({q:?}) misses the target by {dp} mm, {dr} rad",
        robot.name
    );
    for (v, j) in q.iter().zip(&robot.joints) {
        assert!(j.within_limits(*v), "{}: {q:?} outside limits", robot.name);
    }
}

fn same_joints(robot: &Robot, a: &[f64], b: &[f64], tol: f64) -> bool {
    robot.joints.iter().zip(a.iter().zip(b)).all(|(j, (x, y))| {
        let d = match j.kind {
            JointKind::Revolute => clean_angle(x - y),
            JointKind::Prismatic => x - y,
        };
        d.abs() < tol
    })
}

fn closed_form_robots() -> Vec<(Robot, Solver)> {
    vec![
        (ik_robots::puma560(), Solver::Puma),
        (ik_robots::puma560_with_frames(), Solver::Puma),
        (ik_robots::puma560_modified(), Solver::Puma),
        (ik_robots::scara(), Solver::Parallel),
        (ik_robots::planar3(), Solver::Parallel),
        (ik_robots::planar3_modified(), Solver::Parallel),
    ]
}

#[test]
fn solvers_are_chosen_from_the_chain_structure() {
    for (robot, solver) in closed_form_robots() {
        assert_eq!(solver_for(&robot), solver, "{}", robot.name);
    }
    assert_eq!(solver_for(&ik_robots::ur5()), Solver::Numeric);
    assert_eq!(solver_for(&ik_robots::stanford()), Solver::Numeric);
}

#[test]
fn closed_forms_round_trip_and_contain_the_original_joints() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for (robot, _) in closed_form_robots() {
        for _ in 0..cases(1000) {
            let q = random_joints(&mut rng, &robot);
            let target = forward(&robot, &q);
            let solutions = solve_all(&robot, &target).expect("FK of an in-limit q is reachable");
            for s in &solutions {
                assert_reaches(&robot, &s.joints, &target);
                assert_eq!(s.config, configuration(&robot, &s.joints));
            }
            let original = solutions
                .iter()
                .find(|s| same_joints(&robot, &s.joints, &q, 1e-6))
                .unwrap_or_else(|| panic!("{}: {q:?} not among {solutions:?}", robot.name));
            assert_eq!(original.config, configuration(&robot, &q));
            // Nearest to the original joints is the original joints.
            let near = solve_near(&robot, &target, &q, &ConfigRequest::default()).unwrap();
            assert!(
                same_joints(&robot, &near.joints, &q, 1e-6),
                "{near:?} vs {q:?}"
            );
            for (a, b) in near.joints.iter().zip(&q) {
                assert!(
                    (a - b).abs() < 1e-6,
                    "not the seed's turn: {near:?} vs {q:?}"
                );
            }
        }
    }
}

fn unlimited(mut robot: Robot) -> Robot {
    for j in &mut robot.joints {
        j.limits = [-360.0, 360.0];
    }
    robot
}

#[test]
fn puma_has_eight_solutions_with_eight_distinct_configurations() {
    // Notes table 7.11: a₅ = 0 with the wrist axes meeting gives up to 8 solutions. Away from
    // the reach boundary and singularities all 8 are real.
    let robot = unlimited(ik_robots::puma560());
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let mut counted = 0;
    for _ in 0..cases(300) {
        let q = random_joints(&mut rng, &ik_robots::puma560());
        if rpl::kinematics::is_singular(&robot, &q) {
            continue;
        }
        let solutions = solve_all(&robot, &forward(&robot, &q)).unwrap();
        assert_eq!(solutions.len(), 8, "{q:?}: {solutions:?}");
        let mut labels: Vec<ArmConfig> = solutions.iter().map(|s| s.config.unwrap()).collect();
        labels.sort_by_key(|c| c.to_string());
        labels.dedup();
        assert_eq!(labels.len(), 8, "{labels:?}");
        counted += 1;
    }
    assert!(counted > cases(300) / 2);
}

#[test]
fn puma_zero_pose_by_hand() {
    // Corke's Puma at q = 0: all twists cancel (Rx(90)·Rx(−90)·Rx(90)·Rx(−90) = I); the wrist
    // centre is at x = a₂ + a₃ = 452.12, y = −d₃ = −150.05 (z₁ = −y₀), z = d₁ + d₄ = 1103.63
    // (α₃ = −90° turns d₄ along +z₀). The wrist is singular (q5 = 0): joints 4 and 6 share an
    // axis; the solver keeps joint 4 at the seed's value.
    let robot = ik_robots::puma560();
    let target = trans(452.12, -150.05, 1103.63, 0.0, 0.0, 0.0);
    let (dp, dr) = pose_distance(&forward(&robot, &[0.0; 6]), &target);
    assert!(dp < 1e-9 && dr < 1e-12);
    let near = solve_near(&robot, &target, &[0.0; 6], &ConfigRequest::default()).unwrap();
    for v in &near.joints {
        assert!(v.abs() < 1e-9, "{near:?}");
    }
    // Wrist centre ahead of joint 1: righty. In the arm's plane the shoulder is at height
    // 671.83, the elbow at (431.8, 671.83) (upper arm horizontal), the wrist centre at
    // (452.12, 1103.63) (forearm pointing up): the elbow is below the shoulder–wrist line.
    assert_eq!(
        near.config,
        Some(ArmConfig {
            shoulder: Some(Shoulder::Righty),
            elbow: Some(Elbow::Below),
            wrist: Some(Wrist::NoFlip),
        })
    );
    // With joint 4 seeded at 30°, joint 6 takes −30°: the same pose.
    let seed = [0.0, 0.0, 0.0, 30.0, 0.0, 0.0];
    let near = solve_near(&robot, &target, &seed, &ConfigRequest::default()).unwrap();
    assert!((near.joints[3] - 30.0).abs() < 1e-9 && (near.joints[5] + 30.0).abs() < 1e-9);
}

#[test]
fn configuration_requests_select_the_matching_solution() {
    let robot = unlimited(ik_robots::puma560());
    let q = [20.0, 30.0, -60.0, 40.0, 50.0, 60.0];
    let target = forward(&robot, &q);
    for shoulder in [Shoulder::Lefty, Shoulder::Righty] {
        for elbow in [Elbow::Above, Elbow::Below] {
            for wrist in [Wrist::Flip, Wrist::NoFlip] {
                let request = ConfigRequest {
                    shoulder: Some(shoulder),
                    elbow: Some(elbow),
                    wrist: Some(wrist),
                };
                let s = solve_near(&robot, &target, &q, &request).unwrap();
                let c = s.config.unwrap();
                assert_eq!(
                    (c.shoulder, c.elbow, c.wrist),
                    (Some(shoulder), Some(elbow), Some(wrist))
                );
                assert_reaches(&robot, &s.joints, &target);
                // FLIP is a negative joint 5 (V+).
                assert_eq!(clean_angle(s.joints[4]) < 0.0, wrist == Wrist::Flip);
            }
        }
    }
}

#[test]
fn scara_configurations_follow_the_elbow_sign() {
    // Righty: the forearm turns counter-clockwise from the upper arm seen from above, i.e.
    // joint 2 positive for this SCARA (α₁ = 0, so joint 2 turns about +z).
    let robot = ik_robots::scara();
    let right = configuration(&robot, &[10.0, 40.0, 50.0, 0.0]).unwrap();
    let left = configuration(&robot, &[10.0, -40.0, 50.0, 0.0]).unwrap();
    assert_eq!(right.shoulder, Some(Shoulder::Righty));
    assert_eq!(left.shoulder, Some(Shoulder::Lefty));
    assert_eq!((right.elbow, right.wrist), (None, None));
    let target = forward(&robot, &[10.0, 40.0, 50.0, 0.0]);
    let request = ConfigRequest {
        shoulder: Some(Shoulder::Lefty),
        ..Default::default()
    };
    let s = solve_near(&robot, &target, &[10.0, 40.0, 50.0, 0.0], &request).unwrap();
    assert!(s.joints[1] < 0.0);
    assert_reaches(&robot, &s.joints, &target);
}

fn numeric_success_rate(robot: &Robot, seed: u64, n: usize, spread_deg: f64) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut ok = 0;
    for _ in 0..n {
        let q = random_joints(&mut rng, robot);
        let target = forward(robot, &q);
        let near: Vec<f64> = q
            .iter()
            .zip(&robot.joints)
            .map(|(v, j)| {
                let step = match j.kind {
                    JointKind::Revolute => spread_deg,
                    JointKind::Prismatic => spread_deg * 5.0,
                };
                (v + rng.random_range(-step..=step)).clamp(j.limits[0], j.limits[1])
            })
            .collect();
        if let Ok(s) = solve_numeric(robot, &target, &near) {
            assert_reaches(robot, &s.joints, &target);
            ok += 1;
        }
    }
    ok as f64 / n as f64
}

#[test]
fn numeric_solver_succeeds_from_neighbouring_seeds() {
    // The speed target's success criterion: ≥ 99.5 % over random reachable poses, seeds within
    // ±10° (±50 mm) of the generating joints.
    for robot in [
        ik_robots::ur5(),
        ik_robots::puma560(),
        ik_robots::stanford(),
    ] {
        let rate = numeric_success_rate(&robot, 23, cases(400), 10.0);
        assert!(rate >= 0.995, "{}: success rate {rate}", robot.name);
    }
}

#[test]
fn numeric_solve_all_finds_several_distinct_solutions() {
    let robot = ik_robots::ur5();
    let q = [10.0, -60.0, 80.0, -110.0, -90.0, 30.0];
    let target = forward(&robot, &q);
    let solutions = solve_all(&robot, &target).unwrap();
    assert!(solutions.len() >= 2, "{solutions:?}");
    for s in &solutions {
        assert_reaches(&robot, &s.joints, &target);
        assert_eq!(s.config, None);
    }
}

#[test]
fn out_of_reach_reports_the_excess() {
    // Puma, tool along +x at (2000, 0, d₁): the wrist centre is the target point (d₆ = 0).
    // Joint 1 turns it into the arm plane: in-plane reach X = √(2000² − d₃²) with the shoulder
    // offset d₃ = 150.05, height above the shoulder 0; the arm reaches a₂ + √(a₃² + d₄²).
    let robot = ik_robots::puma560();
    let target = trans(2000.0, 0.0, 671.83, 0.0, 90.0, 0.0);
    let reach = (2000.0f64.powi(2) - 150.05f64.powi(2)).sqrt();
    let arm = 431.8 + (20.32f64.powi(2) + 431.8f64.powi(2)).sqrt();
    match solve_near(&robot, &target, &[0.0; 6], &ConfigRequest::default()) {
        Err(IkError::OutOfReach { excess_mm }) => {
            assert!((excess_mm - (reach - arm)).abs() < 1e-6, "{excess_mm}")
        }
        other => panic!("{other:?}"),
    }
    // Numerical arm: beyond the bound Σ √(aᵢ² + dᵢ²) + tool.
    let ur5 = ik_robots::ur5();
    let err = solve_near(
        &ur5,
        &trans(5000.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        &[0.0; 6],
        &ConfigRequest::default(),
    )
    .unwrap_err();
    let bound: f64 = ur5.joints.iter().map(|j| j.a.hypot(j.d)).sum();
    assert_eq!(
        err,
        IkError::OutOfReach {
            excess_mm: 5000.0 - bound
        }
    );
}

#[test]
fn joint_limits_are_reported_by_joint() {
    // Joint 1 limited to ±10°: the target made with q1 = 90° needs joint 1 near 90° on the
    // righty branch and near 90 − 180 + 2·asin(d₃/r) on the lefty branch; the best candidate
    // is the righty one, 80° out of range.
    let mut robot = unlimited(ik_robots::puma560());
    robot.joints[0].limits = [-10.0, 10.0];
    let q = [90.0, 30.0, -60.0, 40.0, 50.0, 60.0];
    let target = forward(&robot, &q);
    match solve_near(&robot, &target, &[0.0; 6], &ConfigRequest::default()) {
        Err(IkError::JointLimit {
            joint,
            value,
            min,
            max,
        }) => {
            assert_eq!((joint, min, max), (1, -10.0, 10.0));
            assert!((value - 90.0).abs() < 1e-6, "{value}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_configuration_only_out_of_range_is_reported() {
    // Corke's limits allow joint 3 only in [−225, 45]: the above/below pair of a target differ
    // in joint 3; pick a pose whose other elbow needs joint 3 > 45.
    let robot = ik_robots::puma560();
    let q = [0.0, 30.0, 20.0, 0.0, 40.0, 0.0];
    let target = forward(&robot, &q);
    let all = solve_all(&robot, &target).unwrap();
    let have = configuration(&robot, &q).unwrap();
    let other_elbow = match have.elbow {
        Some(Elbow::Above) => Elbow::Below,
        _ => Elbow::Above,
    };
    let request = ConfigRequest {
        shoulder: have.shoulder,
        elbow: Some(other_elbow),
        wrist: None,
    };
    if all.iter().any(|s| request.accepts(s.config.as_ref())) {
        panic!("expected the other elbow out of range: {all:?}");
    }
    let err = solve_near(&robot, &target, &q, &request).unwrap_err();
    assert!(
        matches!(err, IkError::NoSolutionForConfig { .. }),
        "{err:?}"
    );
}

#[test]
fn underactuated_arms_reject_orientations_they_cannot_take() {
    // A SCARA can only turn about the vertical: a 10° tilt is off by 10°.
    let robot = ik_robots::scara();
    let target = forward(&robot, &[0.0, 30.0, 50.0, 0.0]) * trans(0.0, 0.0, 0.0, 0.0, 10.0, 0.0);
    match solve_all(&robot, &target) {
        Err(IkError::OrientationUnreachable { error_deg }) => {
            assert!((error_deg - 10.0).abs() < 1e-9, "{error_deg}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn wrong_seed_length_is_an_error() {
    let robot = ik_robots::puma560();
    let target = forward(&robot, &[0.0; 6]);
    let err = solve_near(&robot, &target, &[0.0; 5], &ConfigRequest::default()).unwrap_err();
    assert_eq!(
        err,
        IkError::WrongJointCount {
            expected: 6,
            got: 5
        }
    );
}

#[test]
fn seed_turn_selection_for_wide_wrist_ranges() {
    // Joint 6 ranges over ±266°: a seed at 250° gets the solution's 250° equivalent, not −110°.
    let robot = ik_robots::puma560();
    let q = [10.0, 40.0, -120.0, 20.0, 30.0, -110.0];
    let target = forward(&robot, &q);
    let mut seed = q;
    seed[5] = 245.0;
    let s = solve_near(&robot, &target, &seed, &ConfigRequest::default()).unwrap();
    assert!((s.joints[5] - 250.0).abs() < 1e-6, "{s:?}");
}

#[test]
fn every_builtin_robot_gets_its_solver_and_round_trips() {
    let expected = [
        ("puma560", Solver::Puma),
        ("stanford", Solver::Numeric),
        ("scara", Solver::Parallel),
        ("planar3", Solver::Parallel),
        ("cylindrical", Solver::Numeric),
        ("anthro5", Solver::Anthro5),
        ("ur5", Solver::Numeric),
        ("viper_s850", Solver::Puma),
        ("cobra_s600", Solver::Parallel),
    ];
    for name in rpl::robot::builtin_names() {
        assert!(
            expected.iter().any(|(n, _)| n == name),
            "untested built-in {name}"
        );
    }
    let mut rng = ChaCha8Rng::seed_from_u64(24);
    for (name, solver) in expected {
        let robot = rpl::robot::builtin_robot(name).unwrap();
        assert_eq!(solver_for(&robot), solver, "{name}");
        let n = if solver == Solver::Numeric {
            cases(150)
        } else {
            cases(1000)
        };
        let mut numeric_ok = 0;
        for _ in 0..n {
            let q = random_joints(&mut rng, &robot);
            let target = forward(&robot, &q);
            if solver == Solver::Numeric {
                // From a neighbouring seed (±5°, ±25 mm).
                let seed: Vec<f64> = q
                    .iter()
                    .zip(&robot.joints)
                    .map(|(v, j)| {
                        let step = if j.kind == JointKind::Revolute {
                            5.0
                        } else {
                            25.0
                        };
                        (v + rng.random_range(-step..=step)).clamp(j.limits[0], j.limits[1])
                    })
                    .collect();
                if let Ok(s) = solve_near(&robot, &target, &seed, &ConfigRequest::default()) {
                    assert_reaches(&robot, &s.joints, &target);
                    numeric_ok += 1;
                }
                continue;
            }
            let solutions =
                solve_all(&robot, &target).unwrap_or_else(|e| panic!("{name} {q:?}: {e}"));
            for s in &solutions {
                assert_reaches(&robot, &s.joints, &target);
            }
            assert!(
                solutions
                    .iter()
                    .any(|s| same_joints(&robot, &s.joints, &q, 1e-6)),
                "{name}: {q:?} not among {solutions:?}"
            );
            let near = solve_near(&robot, &target, &q, &ConfigRequest::default()).unwrap();
            assert!(
                same_joints(&robot, &near.joints, &q, 1e-6),
                "{name}: {near:?} vs {q:?}"
            );
            assert_eq!(near.config, configuration(&robot, &q));
        }
        if solver == Solver::Numeric {
            assert!(
                numeric_ok as f64 >= 0.995 * n as f64,
                "{name}: {numeric_ok}/{n}"
            );
        }
    }
}

#[test]
fn anthro5_rejects_an_approach_outside_its_plane() {
    // The notes' 5-DoF arm: the wrist point P₄ = Pₑ − L₄·ẑₑ (eq. 7.33, L₄ = 251 mm) fixes the
    // waist, so the arm's plane is the vertical plane through joint 1's axis and P₄ (the file's
    // d₂ = d₃ = d₄ = 0); the approach ẑₑ must lie in it. At q = (0, 60, −30, −60, 0) the plane is
    // xz and frame 5's y axis is ±y₀, normal to it.
    let robot = rpl::robot::builtin_robot("anthro5").unwrap();
    let q = [0.0, 60.0, -30.0, -60.0, 0.0];
    let pose = forward(&robot, &q);
    let y_axis = pose.rotation * nalgebra::Vector3::y();
    assert!((y_axis.y.abs() - 1.0).abs() < 1e-12, "{y_axis}");
    // Turning the tool 5° about its x axis (which lies in the plane) tilts ẑₑ out of it.
    let out = pose * rpl::geometry::rpy(0.0, 0.0, 0.0, 5.0, 0.0, 0.0);
    let z = out.rotation * nalgebra::Vector3::z();
    let wrist = out.translation.vector - 251.0 * z;
    let normal = nalgebra::Vector3::new(-wrist.y, wrist.x, 0.0).normalize();
    let want = z.dot(&normal).abs().asin().to_degrees();
    assert!(want > 4.0, "{want}");
    match solve_all(&robot, &out) {
        Err(IkError::OrientationUnreachable { error_deg }) => {
            assert!((error_deg - want).abs() < 1e-6, "{error_deg} vs {want}")
        }
        other => panic!("{other:?}"),
    }
    // Turning about the tool's y axis (the plane's normal) keeps ẑₑ and P₄ in the plane:
    // reachable, with the same waist (plane) and roll (the turn is about the plane's normal).
    let inside = pose * rpl::geometry::rpy(0.0, 0.0, 0.0, 0.0, 5.0, 0.0);
    let s = solve_near(&robot, &inside, &q, &ConfigRequest::default()).unwrap();
    assert_reaches(&robot, &s.joints, &inside);
    for i in [0, 4] {
        assert!((s.joints[i] - q[i]).abs() < 1e-6, "{s:?}");
    }
}

#[test]
fn numeric_solver_reports_an_orientation_a_4_dof_arm_cannot_take() {
    // The cylindrical arm (RPPR, notes Table 7.9) can only turn its tool about the column and
    // about the tool axis: a target tilted 20° about the tool's x axis has a reachable position
    // and an unreachable orientation. No joint vector reaches it, so the solver must report
    // non-convergence with a clear rotation residual (not a solution, not a reach error).
    let robot = rpl::robot::builtin_robot("cylindrical").unwrap();
    let q = [20.0, 200.0, 300.0, 10.0];
    let target = forward(&robot, &q) * rpl::geometry::rpy(0.0, 0.0, 0.0, 20.0, 0.0, 0.0);
    match solve_near(&robot, &target, &q, &ConfigRequest::default()) {
        Err(IkError::NotConverged {
            rotation_error_deg, ..
        }) => assert!(rotation_error_deg > 1.0, "{rotation_error_deg}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn joint_limit_diagnostic_text() {
    let err = IkError::JointLimit {
        joint: 5,
        value: 112.5,
        min: -100.0,
        max: 100.0,
    };
    insta::assert_snapshot!(rpl::diagnostic::render_plain(&err));
}

#[test]
fn puma_labels_match_the_arm_geometry() {
    // An independent reading of ABOVE/BELOW from the FK link frames alone: the shoulder is the
    // origin of frame 1 (on joint 2's axis), the elbow the origin of frame 2 (on joint 3's axis),
    // the wrist centre the origin of frame 4. Shoulder and elbow lie in one vertical plane, the
    // wrist centre in a parallel one d₃ away along joint 2's (horizontal) axis z₁: project that
    // offset out. Along the horizontal direction u from the shoulder towards the wrist centre,
    // "above" means the elbow is higher than the shoulder–wrist line at the elbow's horizontal
    // position.
    let robot = ik_robots::puma560();
    let mut rng = ChaCha8Rng::seed_from_u64(25);
    let mut checked = 0;
    for _ in 0..cases(2000) {
        let q = random_joints(&mut rng, &robot);
        let frames = rpl::kinematics::link_frames(&robot, &q);
        let (s, e, w) = (
            frames[1].translation.vector,
            frames[2].translation.vector,
            frames[4].translation.vector,
        );
        let z1 = frames[1].rotation * nalgebra::Vector3::z();
        let offset = z1 * (w - s).dot(&z1);
        let w = w - offset;
        let mut u = w - s;
        u.z = 0.0;
        // Skip nearly vertical shoulder–wrist lines, where "above the line" is ill-conditioned.
        if u.norm() < 100.0 {
            continue;
        }
        let u = u.normalize();
        let (hs, he, hw) = (s.dot(&u), e.dot(&u), w.dot(&u));
        let line_z = s.z + (w.z - s.z) * (he - hs) / (hw - hs);
        if (e.z - line_z).abs() < 1.0 {
            continue;
        }
        let want = if e.z > line_z {
            Elbow::Above
        } else {
            Elbow::Below
        };
        let config = configuration(&robot, &q).unwrap();
        assert_eq!(config.elbow, Some(want), "{q:?}");
        // RIGHTY as a human right arm: seen from above, facing along u, the shoulder offset d₃
        // lies to the right (u × ẑ points right).
        let right = u.cross(&nalgebra::Vector3::z());
        let shoulder = if offset.dot(&right) > 0.0 {
            Shoulder::Righty
        } else {
            Shoulder::Lefty
        };
        assert_eq!(config.shoulder, Some(shoulder), "{q:?}");
        checked += 1;
    }
    assert!(checked > cases(2000) / 2, "{checked}");
}

/// The closed-form arms `solve_branch` is tested on: the fixtures (chain rewrites, base and
/// tool frames) and the built-in 5-DoF arm.
fn branch_robots() -> Vec<Robot> {
    let mut robots: Vec<Robot> = closed_form_robots().into_iter().map(|(r, _)| r).collect();
    robots.push(rpl::robot::builtin_robot("anthro5").unwrap());
    robots
}

#[test]
fn solve_branch_returns_the_solution_solve_all_labels_with_that_configuration() {
    // Over random poses: for every configuration solve_all reports, solve_branch in that
    // configuration gives the same joints (mod 360°) with the same label, reaching the target;
    // seeded with solve_all's own joints it keeps their turns.
    let mut rng = ChaCha8Rng::seed_from_u64(26);
    for robot in branch_robots() {
        for _ in 0..cases(300) {
            let q = random_joints(&mut rng, &robot);
            let target = forward(&robot, &q);
            let all = solve_all(&robot, &target).expect("FK of an in-limit q is reachable");
            let seed = random_joints(&mut rng, &robot);
            for s in &all {
                let config = s.config.expect("closed forms label their solutions");
                // Singular poses can give two solutions one label (a free joint); skip those.
                if all.iter().filter(|o| o.config == s.config).count() > 1 {
                    continue;
                }
                let from_own = solve_branch(&robot, &target, &config, &s.joints).unwrap();
                assert_eq!(from_own.config, Some(config), "{}", robot.name);
                for (a, b) in from_own.joints.iter().zip(&s.joints) {
                    assert!(
                        (a - b).abs() < 1e-6,
                        "{} {config}: {from_own:?} vs {s:?}",
                        robot.name
                    );
                }
                let from_seed = solve_branch(&robot, &target, &config, &seed).unwrap();
                assert_eq!(from_seed.config, Some(config), "{}", robot.name);
                assert!(
                    same_joints(&robot, &from_seed.joints, &s.joints, 1e-6),
                    "{} {config}: {from_seed:?} vs {s:?}",
                    robot.name
                );
                assert_reaches(&robot, &from_seed.joints, &target);
                assert_eq!(configuration(&robot, &from_seed.joints), Some(config));
            }
        }
    }
}

#[test]
fn solve_branch_takes_the_turn_nearest_the_seed() {
    // Joint 6 of the Puma ranges over ±266°: seeded at 245° the branch answer is 250°, the
    // 250° = −110° + 360° equivalent of the pose's joint 6, as solve_near picks it.
    let robot = ik_robots::puma560();
    let q = [10.0, 40.0, -120.0, 20.0, 30.0, -110.0];
    let target = forward(&robot, &q);
    let config = configuration(&robot, &q).unwrap();
    let mut seed = q;
    seed[5] = 245.0;
    let s = solve_branch(&robot, &target, &config, &seed).unwrap();
    assert!((s.joints[5] - 250.0).abs() < 1e-6, "{s:?}");
    let near = solve_near(&robot, &target, &seed, &ConfigRequest::default()).unwrap();
    assert!(same_joints(&robot, &s.joints, &near.joints, 1e-9));
    assert!((s.joints[5] - near.joints[5]).abs() < 1e-9);
    // The prepared form writes the same joints into a buffer of one value per joint.
    let prepared = BranchIk::new(&robot).unwrap();
    let mut out = [0.0; 6];
    let got = prepared.solve_into(&target, &config, &seed, &mut out);
    assert_eq!(got, Ok(Some(config)));
    assert_eq!(out.to_vec(), s.joints);
    assert!(matches!(
        prepared.solve_into(&target, &config, &seed, &mut [0.0; 5]),
        Err(IkError::WrongJointCount {
            expected: 6,
            got: 5
        })
    ));
    // Arms without a closed form have no prepared branches.
    assert!(BranchIk::new(&ik_robots::ur5()).is_none());
}

#[test]
fn solve_branch_errors() {
    let robot = ik_robots::puma560();
    // q5 = 0: the wrist axes align and each arm branch has one wrist solution (joint 4 free,
    // taken from the seed); solve_branch finds it under the label solve_all gives it.
    let q = [10.0, 40.0, -120.0, 20.0, 0.0, -30.0];
    let target = forward(&robot, &q);
    let all = solve_all(&robot, &target).unwrap();
    let present = all[0].config.unwrap();
    let same_arm = |c: &ArmConfig| c.shoulder == present.shoulder && c.elbow == present.elbow;
    assert_eq!(
        all.iter().filter(|s| same_arm(&s.config.unwrap())).count(),
        1,
        "{all:?}"
    );
    let found = solve_branch(&robot, &target, &present, &all[0].joints).unwrap();
    assert_reaches(&robot, &found.joints, &target);
    assert_eq!(found.config, Some(present));
    // Out of reach: the same error as solve_near gives.
    let far = trans(5000.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let any = ArmConfig {
        shoulder: Some(Shoulder::Righty),
        elbow: Some(Elbow::Above),
        wrist: Some(Wrist::NoFlip),
    };
    let seed = [0.0; 6];
    assert!(matches!(
        solve_branch(&robot, &far, &any, &seed),
        Err(IkError::OutOfReach { .. })
    ));
    assert_eq!(
        solve_branch(&robot, &far, &any, &seed).unwrap_err(),
        solve_near(&robot, &far, &seed, &ConfigRequest::default()).unwrap_err()
    );
    // A numerical arm has no configurations: solve_branch is solve_near.
    let ur5 = ik_robots::ur5();
    let q = [10.0, -60.0, 80.0, -30.0, 50.0, 20.0];
    let target = forward(&ur5, &q);
    let s = solve_branch(&ur5, &target, &any, &q).unwrap();
    assert_reaches(&ur5, &s.joints, &target);
    assert!(same_joints(&ur5, &s.joints, &q, 1e-6), "{s:?}");
    // Wrong seed length.
    assert!(matches!(
        solve_branch(&robot, &target, &any, &[0.0; 5]),
        Err(IkError::WrongJointCount {
            expected: 6,
            got: 5
        })
    ));
}
