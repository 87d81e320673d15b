//! Robot fixtures for the kinematics tests, written out in code so the tests do not depend on
//! the robot files. DH values from published models (see each function).
#![allow(dead_code)]

use rpl::geometry::{Pose, rpy};
use rpl::robot::{DhConvention, Joint, JointKind, Robot};

pub fn joint(kind: JointKind, a: f64, alpha: f64, d: f64, theta: f64, limits: [f64; 2]) -> Joint {
    Joint {
        kind,
        a,
        alpha,
        d,
        theta,
        limits,
        max_velocity: 180.0,
        max_acceleration: 720.0,
        servo: None,
        radius: 0.0,
    }
}

fn rev(a: f64, alpha: f64, d: f64, limits: [f64; 2]) -> Joint {
    joint(JointKind::Revolute, a, alpha, d, 0.0, limits)
}

fn robot(name: &str, dh: DhConvention, joints: Vec<Joint>) -> Robot {
    Robot {
        name: name.into(),
        dh,
        base: Pose::identity(),
        tool: Pose::identity(),
        ready: vec![0.0; joints.len()],
        joints,
        description: String::new(),
        max_tool_speed: 1000.0,
    }
}

/// Corke's Puma 560, standard DH (Robotics Toolbox `Puma560`), mm / deg.
pub fn puma560() -> Robot {
    robot(
        "puma560",
        DhConvention::Standard,
        vec![
            rev(0.0, 90.0, 671.83, [-160.0, 160.0]),
            rev(431.8, 0.0, 0.0, [-45.0, 225.0]),
            rev(20.32, -90.0, 150.05, [-225.0, 45.0]),
            rev(0.0, 90.0, 431.8, [-110.0, 170.0]),
            rev(0.0, -90.0, 0.0, [-100.0, 100.0]),
            rev(0.0, 0.0, 0.0, [-266.0, 266.0]),
        ],
    )
}

/// The Puma 560 with a base offset and a tool, to check that every solver honours both.
pub fn puma560_with_frames() -> Robot {
    let mut r = puma560();
    r.base = rpy(100.0, -50.0, 20.0, 0.0, 0.0, 30.0);
    r.tool = rpy(10.0, 0.0, 120.0, 0.0, 15.0, 0.0);
    r
}

/// Craig's Puma 560, modified DH (Craig, *Introduction to Robotics*, table 3.4), mm / deg:
/// a₂ = 431.8, a₃ = 20.32, d₃ = 149.09, d₄ = 433.07.
pub fn puma560_modified() -> Robot {
    robot(
        "puma560-mdh",
        DhConvention::Modified,
        vec![
            rev(0.0, 0.0, 0.0, [-160.0, 160.0]),
            rev(0.0, -90.0, 0.0, [-225.0, 45.0]),
            rev(431.8, 0.0, 149.09, [-45.0, 225.0]),
            rev(20.32, -90.0, 433.07, [-110.0, 170.0]),
            rev(0.0, 90.0, 0.0, [-100.0, 100.0]),
            rev(0.0, -90.0, 0.0, [-266.0, 266.0]),
        ],
    )
}

/// UR5, standard DH (Universal Robots' published parameters), mm / deg. No spherical wrist:
/// solved numerically.
pub fn ur5() -> Robot {
    robot(
        "ur5",
        DhConvention::Standard,
        vec![
            rev(0.0, 90.0, 89.159, [-360.0, 360.0]),
            rev(-425.0, 0.0, 0.0, [-360.0, 360.0]),
            rev(-392.25, 0.0, 0.0, [-360.0, 360.0]),
            rev(0.0, 90.0, 109.15, [-360.0, 360.0]),
            rev(0.0, -90.0, 94.65, [-360.0, 360.0]),
            rev(0.0, 0.0, 82.3, [-360.0, 360.0]),
        ],
    )
}

/// Stanford arm, standard DH (Corke's `Stanford`: d₂ = 154 mm, prismatic joint 3), mm / deg.
pub fn stanford() -> Robot {
    robot(
        "stanford",
        DhConvention::Standard,
        vec![
            rev(0.0, -90.0, 412.0, [-170.0, 170.0]),
            rev(0.0, 90.0, 154.0, [-170.0, 170.0]),
            joint(JointKind::Prismatic, 0.0, 0.0, 0.0, -90.0, [300.0, 1000.0]),
            rev(0.0, -90.0, 0.0, [-170.0, 170.0]),
            rev(0.0, 90.0, 0.0, [-90.0, 90.0]),
            rev(0.0, 0.0, 263.0, [-170.0, 170.0]),
        ],
    )
}

/// A SCARA (Adept Cobra-like proportions), standard DH: joints R, R, P, R with α₂ = 180° so
/// the quill points down.
pub fn scara() -> Robot {
    robot(
        "scara",
        DhConvention::Standard,
        vec![
            rev(325.0, 0.0, 387.0, [-105.0, 105.0]),
            rev(275.0, 180.0, 0.0, [-150.0, 150.0]),
            joint(JointKind::Prismatic, 0.0, 0.0, 0.0, 0.0, [0.0, 210.0]),
            rev(0.0, 0.0, 0.0, [-360.0, 360.0]),
        ],
    )
}

/// A planar 3R arm in the base xy plane, standard DH.
pub fn planar3() -> Robot {
    robot(
        "planar3",
        DhConvention::Standard,
        vec![
            rev(400.0, 0.0, 0.0, [-170.0, 170.0]),
            rev(300.0, 0.0, 0.0, [-170.0, 170.0]),
            rev(100.0, 0.0, 0.0, [-170.0, 170.0]),
        ],
    )
}

/// A planar 3R arm in modified DH (Craig's form, the notes' convention), with a tool offset.
pub fn planar3_modified() -> Robot {
    let mut r = robot(
        "planar3-mdh",
        DhConvention::Modified,
        vec![
            rev(0.0, 0.0, 0.0, [-170.0, 170.0]),
            rev(400.0, 0.0, 0.0, [-170.0, 170.0]),
            rev(300.0, 0.0, 0.0, [-170.0, 170.0]),
        ],
    );
    r.tool = rpy(100.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    r
}

/// Every fixture with its name.
pub fn all() -> Vec<Robot> {
    vec![
        puma560(),
        puma560_with_frames(),
        puma560_modified(),
        ur5(),
        stanford(),
        scara(),
        planar3(),
        planar3_modified(),
    ]
}
