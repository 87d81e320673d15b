//! Shared helpers of the trajectory tests: hand-built robots, an analytic planar-3R inverse
//! kinematics written independently of the planner, property checks on sampled trajectories.
#![allow(dead_code, clippy::needless_range_loop)]

use nalgebra::{UnitQuaternion, Vector3};
use rpl::geometry::{Pose, pose_from, rot_z};
use rpl::kinematics::forward;
use rpl::robot::{DhConvention, Joint, JointKind, Robot};
use rpl::trajectory::{CartesianSolver, Configuration, Sample, Trajectory};

pub fn revolute(a: f64, alpha: f64, d: f64, limits: [f64; 2], v: f64, acc: f64) -> Joint {
    Joint {
        kind: JointKind::Revolute,
        a,
        alpha,
        d,
        theta: 0.0,
        limits,
        max_velocity: v,
        max_acceleration: acc,
        servo: None,
        radius: 0.0,
    }
}

pub fn robot(name: &str, joints: Vec<Joint>) -> Robot {
    Robot {
        name: name.to_string(),
        dh: DhConvention::Standard,
        base: Pose::identity(),
        tool: Pose::identity(),
        description: String::new(),
        ready: vec![0.0; joints.len()],
        joints,
        max_tool_speed: 500.0,
    }
}

/// Planar 3R arm, links 300, 250, 100 mm; joints ±170, ±180 (the elbow may fold), ±170 deg.
pub const PLANAR_LINKS: [f64; 3] = [300.0, 250.0, 100.0];

pub fn planar3() -> Robot {
    robot(
        "planar3",
        PLANAR_LINKS
            .iter()
            .enumerate()
            .map(|(i, &a)| {
                let limit = if i == 1 { 180.0 } else { 170.0 };
                revolute(a, 0.0, 0.0, [-limit, limit], 120.0, 600.0)
            })
            .collect(),
    )
}

/// The planar pose (x, y, heading phi deg) of the planar arm.
pub fn planar_pose(x: f64, y: f64, phi: f64) -> Pose {
    pose_from(Vector3::new(x, y, 0.0), rot_z(phi))
}

/// Closed-form IK of the planar 3R arm: wrist w = p − a3·(cos φ, sin φ); elbow by the law of
/// cosines; two branches, elbow "up" (θ2 < 0) and "down" (θ2 > 0).
pub struct PlanarIk;

fn wrap_near(angle: f64, reference: f64) -> f64 {
    angle - 360.0 * ((angle - reference) / 360.0).round()
}

impl PlanarIk {
    pub fn solutions(target: &Pose) -> Result<Vec<[f64; 3]>, String> {
        let p = target.translation.vector;
        let axis = target.rotation * Vector3::z();
        if p.z.abs() > 1e-6 || (axis - Vector3::z()).norm() > 1e-9 {
            return Err("pose is outside the arm's plane".into());
        }
        let x_axis = target.rotation * Vector3::x();
        let phi = x_axis.y.atan2(x_axis.x);
        let [a1, a2, a3] = PLANAR_LINKS;
        let (wx, wy) = (p.x - a3 * phi.cos(), p.y - a3 * phi.sin());
        let c2 = (wx * wx + wy * wy - a1 * a1 - a2 * a2) / (2.0 * a1 * a2);
        if c2.abs() > 1.0 + 1e-12 {
            return Err(format!(
                "the wrist is {:.1} mm away, beyond reach",
                wx.hypot(wy)
            ));
        }
        let c2 = c2.clamp(-1.0, 1.0);
        let mut out = Vec::new();
        for sign in [1.0, -1.0] {
            let t2 = sign * c2.acos();
            let t1 = wy.atan2(wx) - (a2 * t2.sin()).atan2(a1 + a2 * t2.cos());
            let t3 = phi - t1 - t2;
            out.push([t1.to_degrees(), t2.to_degrees(), t3.to_degrees()]);
        }
        Ok(out)
    }
}

impl CartesianSolver for PlanarIk {
    fn solve_near(&self, target: &Pose, seed: &[f64]) -> Result<Vec<f64>, String> {
        let mut best: Option<(f64, Vec<f64>)> = None;
        for solution in Self::solutions(target)? {
            let q: Vec<f64> = solution
                .iter()
                .zip(seed)
                .map(|(&a, &s)| wrap_near(a, s))
                .collect();
            if q[0].abs() > 170.0 || q[1].abs() > 180.0 || q[2].abs() > 170.0 {
                continue;
            }
            let distance: f64 = q.iter().zip(seed).map(|(a, b)| (a - b).powi(2)).sum();
            if best.as_ref().is_none_or(|(d, _)| distance < *d) {
                best = Some((distance, q));
            }
        }
        best.map(|(_, q)| q)
            .ok_or_else(|| "no solution inside the joint limits".into())
    }

    fn configuration(&self, q: &[f64]) -> Option<Configuration> {
        Some(Configuration([
            if q[1] >= 0.0 {
                "elbow-down"
            } else {
                "elbow-up"
            },
            "",
            "",
        ]))
    }

    fn is_singular(&self, q: &[f64]) -> bool {
        q[1].abs() < 0.5
    }
}

/// Number of random cases: modest by default, more with RPL_PROPTEST_CASES.
pub fn cases(default: usize) -> usize {
    std::env::var("RPL_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

pub fn collect(trajectory: &Trajectory) -> Vec<Sample> {
    trajectory.samples().collect()
}

/// Relative slack for limit checks: floating rounding only.
pub const SLACK: f64 = 1e-9;

/// The properties every trajectory must have: samples every dt, starting at rest at `start`,
/// ending at rest; q̇, q̈ and the finite differences of q (rest before and after) within every
/// joint's velocity and acceleration limits; positions inside the joint ranges.
pub fn check_limits(robot: &Robot, trajectory: &Trajectory, start: &[f64]) -> Vec<Sample> {
    let samples = collect(trajectory);
    let dt = trajectory.dt();
    assert_eq!(samples.len(), trajectory.sample_count());
    let periods = trajectory.duration() / dt;
    assert!(
        (periods - periods.round()).abs() < 1e-6,
        "duration {} not whole periods",
        trajectory.duration()
    );
    for (k, s) in samples.iter().enumerate() {
        assert!(
            (s.t - k as f64 * dt).abs() < 1e-9,
            "sample {k} at t = {}",
            s.t
        );
    }
    let first = &samples[0];
    let last = samples.last().unwrap();
    for j in 0..robot.dof() {
        assert!((first.q[j] - start[j]).abs() < 1e-9, "start joint {j}");
        assert_eq!(first.qd[j], 0.0, "start at rest");
        assert_eq!(last.qd[j], 0.0, "end at rest");
        assert_eq!(last.qdd[j], 0.0, "end at rest");
    }
    let n = samples.len();
    for k in 0..n {
        let before = if k == 0 {
            &samples[0].q
        } else {
            &samples[k - 1].q
        };
        let after = if k + 1 == n {
            &samples[n - 1].q
        } else {
            &samples[k + 1].q
        };
        for (j, joint) in robot.joints.iter().enumerate() {
            let v = joint.max_velocity * (1.0 + SLACK);
            let a = joint.max_acceleration * (1.0 + SLACK);
            let q = samples[k].q[j];
            assert!(joint.within_limits(q), "joint {j} at {q} out of range");
            assert!(
                samples[k].qd[j].abs() <= v,
                "sample {k} joint {j} speed {} > {v}",
                samples[k].qd[j]
            );
            assert!(
                samples[k].qdd[j].abs() <= a,
                "sample {k} joint {j} accel {} > {a}",
                samples[k].qdd[j]
            );
            let fd_speed = (q - before[j]).abs() / dt;
            let fd_accel = (after[j] - 2.0 * q + before[j]).abs() / (dt * dt);
            assert!(
                fd_speed <= v,
                "sample {k} joint {j} finite-difference speed {fd_speed} > {v}"
            );
            assert!(
                fd_accel <= a,
                "sample {k} joint {j} finite-difference accel {fd_accel} > {a}"
            );
        }
    }
    samples
}

pub fn assert_pose_close(a: &Pose, b: &Pose, mm: f64, deg: f64) {
    let dp = (a.translation.vector - b.translation.vector).norm();
    let dr = a.rotation.angle_to(&b.rotation).to_degrees();
    assert!(
        dp <= mm && dr <= deg,
        "poses differ by {dp} mm, {dr} deg:\n{a}\n{b}"
    );
}

/// FK of the sample's joints (not the sample's own pose), so the check is independent.
pub fn fk(robot: &Robot, q: &[f64]) -> Pose {
    forward(robot, q)
}

pub fn quaternion_close(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>, deg: f64) -> bool {
    a.angle_to(b).to_degrees() <= deg
}
