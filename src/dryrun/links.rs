//! The arm's links as capsules, for the dry run's collision test.
//!
//! Each DH row i is one link, drawn along the frames as the row builds them: with standard DH
//! (A_i = Rz(θ)·Tz(d)·Tx(a)·Rx(α)) a segment along z_{i−1} by d_i, then along x_i by a_i;
//! with modified DH (A_i = Rx(α_{i−1})·Tx(a_{i−1})·Rz(θ)·Tz(d)) along x_{i−1} by a_{i−1}, then
//! along z_i by d_i. Both segments get the row's `radius` (robot file `[[joints]] radius`).
//!
//! The gripper is the world's (`cell::world`: fingers and palm within `finger_length` of the
//! tool point, tested there); the chain's last stretch, within [`wrist_zone`] of the tool
//! point measured back along the links, is the wrist and the gripper's mounting, which carry
//! the fingers into every grasp, so the link test stops there.

use nalgebra::Point3;

use crate::cell::capsule::Capsule;
use crate::cell::world::GripperGeometry;
use crate::kinematics::link_frames;
use crate::robot::{DhConvention, JointKind, Robot};

/// One tested stretch of a link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkCapsule {
    /// The DH row, from 1.
    pub link: usize,
    /// Its capsule in the world.
    pub capsule: Capsule,
}

/// The length of the chain next to the tool point that the link test leaves to the gripper
/// (mm, measured back along the links from the tool point, plus the radius of the link where
/// the cut falls): the gripper's own extent from the tool point, from the tool point to a
/// corner of the palm (`finger_length` back, half its widest span across the jaws aside).
pub fn wrist_zone(gripper: &GripperGeometry) -> f64 {
    let half_span = gripper.max_opening / 2.0 + gripper.finger_thickness;
    (gripper.finger_length.powi(2) + half_span.powi(2)).sqrt()
}

/// The capsules of `robot`'s links at joints `q` (the robot with its BASE and TOOL, as the
/// controller plans with), without the last `zone` mm of the chain before the tool point
/// (see [`wrist_zone`]), into `out` (cleared first).
pub fn link_capsules(robot: &Robot, q: &[f64], zone: f64, out: &mut Vec<LinkCapsule>) {
    out.clear();
    let frames = link_frames(robot, q);
    // Segments in chain order, from the base to the last link frame, then the tool offset.
    let mut segments: Vec<(usize, Point3<f64>, Point3<f64>)> =
        Vec::with_capacity(2 * robot.dof() + 1);
    for (i, joint) in robot.joints.iter().enumerate() {
        let from = Point3::from(frames[i].translation.vector);
        let to = Point3::from(frames[i + 1].translation.vector);
        let frame = &frames[i + 1];
        let value = q.get(i).copied().unwrap_or(0.0);
        let mid = match robot.dh {
            DhConvention::Standard => to - frame.rotation * nalgebra::Vector3::x() * joint.a,
            DhConvention::Modified => {
                let d = match joint.kind {
                    JointKind::Prismatic => joint.d + value,
                    JointKind::Revolute => joint.d,
                };
                to - frame.rotation * nalgebra::Vector3::z() * d
            }
        };
        segments.push((i, from, mid));
        segments.push((i, mid, to));
    }
    // Walk back from the tool point (the flange-to-tool-point offset is the tool's: it only
    // counts towards the zone), cutting `zone` mm plus the radius of the link cut, so that
    // the capsule that is left stays `zone` away from the tool point along the chain.
    let flange = Point3::from(frames[robot.dof()].translation.vector);
    let tool = Point3::from(frames[robot.dof() + 1].translation.vector);
    let mut walked = (tool - flange).norm();
    let mut keep = segments.len();
    let mut cut_end: Option<Point3<f64>> = None;
    while keep > 0 {
        let (row, a, b) = segments[keep - 1];
        let length = (b - a).norm();
        let need = zone + robot.joints[row].radius - walked;
        if need <= 0.0 {
            break;
        }
        if length > need {
            cut_end = Some(b + (a - b) * (need / length));
            break;
        }
        walked += length;
        keep -= 1;
    }
    for (k, &(row, a, b)) in segments[..keep].iter().enumerate() {
        let b = if k + 1 == keep {
            cut_end.unwrap_or(b)
        } else {
            b
        };
        if (b - a).norm() > 1e-9 {
            out.push(LinkCapsule {
                link: row + 1,
                capsule: Capsule::new(a, b, robot.joints[row].radius),
            });
        }
    }
}
