//! The geometric Jacobian and manipulability (course notes, chapter 8, eq. 8.18).
//!
//! The Jacobian relates joint velocities to the velocity of the tool point in the **world
//! frame** (the frame FK reports poses in; it is the robot base frame when the robot file gives
//! no `[base]`):
//!
//! ```text
//! [v; ω] = J(q) · q̇
//! ```
//!
//! Rows 0–2 are the linear velocity of the tool point (vx, vy, vz), rows 3–5 the angular
//! velocity (wx, wy, wz). Columns are per joint, in SI-like internal units: a revolute column is
//! per **radian** (mm/rad, rad/rad), a prismatic column per **millimetre** (mm/mm, rad/mm = 0).

use nalgebra::{Matrix6xX, Vector3};

use super::fk::link_transform;
use crate::geometry::Pose;
use crate::robot::{DhConvention, JointKind, Robot};

/// Normalized manipulability below which a configuration counts as singular.
///
/// The plain manipulability sqrt(det(J·Jᵀ)) has units that depend on the arm (mm³ for a 6R arm,
/// mixed for prismatic joints) and scales with its size cubed, so no single threshold on it fits
/// every arm. [`is_singular`] therefore tests the *normalized* manipulability
/// ([`normalized_manipulability`]): the same measure with lengths divided by the arm's length
/// scale L (sum of the DH |a| and |d| plus the tool offset), which is dimensionless and equals
/// w / L³ for a 6R arm.
///
/// For the Puma 560 (L ≈ 1706 mm) the normalized value is 0.016 at the Toolbox's nominal pose
/// qn = (0, 45, 180, 0, 45, 0) and falls as |sin q5| as the wrist axes align; 1e-5 is reached at
/// q5 ≈ 0.03°, where joints 4 and 6 must turn about 2000°/s for each °/s of tool rotation about
/// the aligned axis — more than any arm follows. The same value flags an elbow within a similar
/// fraction of full stretch. It is a practical cut for "numerically singular", not a physical
/// constant.
pub const SINGULARITY_THRESHOLD: f64 = 1e-5;

/// The joint axes and origins of a chain at `q`, and the tool pose, all in the world frame.
/// Writes axis/origin pairs into `axes` (one per joint) and returns the tool pose.
pub(crate) fn joint_axes(
    robot: &Robot,
    q: &[f64],
    axes: &mut [(Vector3<f64>, Vector3<f64>)],
) -> Pose {
    let mut pose = robot.base;
    for (i, joint) in robot.joints.iter().enumerate() {
        let value = q.get(i).copied().unwrap_or(0.0);
        match robot.dh {
            // Standard DH: joint i turns about z of frame i-1, the frame before its row.
            DhConvention::Standard => {
                axes[i] = (pose.rotation * Vector3::z(), pose.translation.vector);
                pose *= link_transform(robot.dh, joint, value);
            }
            // Modified DH: joint i turns about z of frame i, the frame after its row.
            DhConvention::Modified => {
                pose *= link_transform(robot.dh, joint, value);
                axes[i] = (pose.rotation * Vector3::z(), pose.translation.vector);
            }
        }
    }
    pose * robot.tool
}

/// Fills the 6 × n geometric Jacobian for `q` into `out` (column-major, 6 rows) and returns the
/// tool pose. `out` must hold `6 * dof` values. Internal fast path for the numeric solver.
pub(crate) fn jacobian_into(robot: &Robot, q: &[f64], out: &mut [f64]) -> Pose {
    let n = robot.dof();
    let mut axes = [(Vector3::zeros(), Vector3::zeros()); MAX_STACK_JOINTS];
    let mut heap;
    let axes: &mut [(Vector3<f64>, Vector3<f64>)] = if n <= MAX_STACK_JOINTS {
        &mut axes[..n]
    } else {
        heap = vec![(Vector3::zeros(), Vector3::zeros()); n];
        &mut heap[..]
    };
    let tool = joint_axes(robot, q, axes);
    let p = tool.translation.vector;
    for (i, (joint, (z, o))) in robot.joints.iter().zip(axes.iter()).enumerate() {
        let col = &mut out[6 * i..6 * i + 6];
        match joint.kind {
            JointKind::Revolute => {
                let v = z.cross(&(p - o));
                col.copy_from_slice(&[v.x, v.y, v.z, z.x, z.y, z.z]);
            }
            JointKind::Prismatic => col.copy_from_slice(&[z.x, z.y, z.z, 0.0, 0.0, 0.0]),
        }
    }
    tool
}

/// Chains up to this many joints use stack storage in the hot paths.
pub(crate) const MAX_STACK_JOINTS: usize = 8;

/// The geometric Jacobian of the tool point in the world frame at `q` (deg / mm), 6 × n.
///
/// Rows: vx, vy, vz (mm per rad for a revolute column, mm per mm for a prismatic one), then
/// wx, wy, wz (rad per rad, or 0 per mm). Missing joint values are taken as 0.
pub fn jacobian(robot: &Robot, q: &[f64]) -> Matrix6xX<f64> {
    let n = robot.dof();
    let mut data = vec![0.0; 6 * n];
    jacobian_into(robot, q, &mut data);
    Matrix6xX::from_vec(data)
}

/// Yoshikawa's manipulability at `q` (notes eq. 8.18), in the Jacobian's units.
///
/// For n ≥ 6 joints: sqrt(det(J·Jᵀ)) with the full 6 × n Jacobian. For n < 6, J·Jᵀ is always
/// singular, so the measure is taken over the joint space instead: sqrt(det(Jᵀ·J)) (the product
/// of J's n singular values), which is 0 exactly when the arm loses one of its n motions. Mixed
/// revolute/prismatic chains mix units (mm and rad); the measure is still 0 exactly at a
/// singularity.
pub fn manipulability(robot: &Robot, q: &[f64]) -> f64 {
    // Both forms equal the product of J's min(6, n) singular values; the SVD computes that
    // product without squaring J's condition number, so a singular pose gives ~0 rather than
    // the rounding noise of a 6 × 6 determinant with entries of order 1e6.
    jacobian(robot, q)
        .svd(false, false)
        .singular_values
        .iter()
        .product()
}

/// The manipulability of the Jacobian with lengths in units of the arm's length scale L: linear
/// rows divided by L, prismatic columns multiplied by L. Dimensionless; 0 exactly where
/// [`manipulability`] is 0.
pub fn normalized_manipulability(robot: &Robot, q: &[f64]) -> f64 {
    let scale = length_scale(robot);
    let mut j = jacobian(robot, q);
    for (c, joint) in robot.joints.iter().enumerate() {
        let mut col = j.column_mut(c);
        for r in 0..3 {
            col[r] /= scale;
        }
        if joint.kind == JointKind::Prismatic {
            col *= scale;
        }
    }
    j.svd(false, false).singular_values.iter().product()
}

/// The arm's length scale L (mm): the sum of its DH |a| and |d| and the tool offset, at least 1.
pub fn length_scale(robot: &Robot) -> f64 {
    let links: f64 = robot.joints.iter().map(|j| j.a.abs() + j.d.abs()).sum();
    (links + robot.tool.translation.vector.norm()).max(1.0)
}

/// Whether `q` is a singular configuration: normalized manipulability below
/// [`SINGULARITY_THRESHOLD`].
pub fn is_singular(robot: &Robot, q: &[f64]) -> bool {
    normalized_manipulability(robot, q) < SINGULARITY_THRESHOLD
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::Joint;

    fn revolute(a: f64, alpha: f64, d: f64) -> Joint {
        Joint {
            kind: JointKind::Revolute,
            a,
            alpha,
            d,
            theta: 0.0,
            limits: [-180.0, 180.0],
            max_velocity: 100.0,
            max_acceleration: 100.0,
            servo: None,
            radius: 0.0,
        }
    }

    #[test]
    fn planar_two_link_jacobian_by_hand() {
        // Planar 2R, a1 = 300, a2 = 200, q = (90°, -90°): link 1 points along +y to (0, 300),
        // link 2 along +x to (200, 300). By hand, column 1 = z × (p − 0) = (-300, 200, 0),
        // column 2 = z × (p − (0, 300)) = (0, 200, 0), both with ω = (0, 0, 1).
        let robot = Robot {
            name: "2r".into(),
            dh: DhConvention::Standard,
            base: Pose::identity(),
            tool: Pose::identity(),
            joints: vec![revolute(300.0, 0.0, 0.0), revolute(200.0, 0.0, 0.0)],
            description: String::new(),
            ready: vec![0.0, 0.0],
            max_tool_speed: 1000.0,
        };
        let j = jacobian(&robot, &[90.0, -90.0]);
        let want = [
            [-300.0, 200.0, 0.0, 0.0, 0.0, 1.0],
            [0.0, 200.0, 0.0, 0.0, 0.0, 1.0],
        ];
        for (c, col) in want.iter().enumerate() {
            for (r, v) in col.iter().enumerate() {
                assert!((j[(r, c)] - v).abs() < 1e-9, "J = {j}");
            }
        }
        // n < 6: sqrt(det(JᵀJ)); JᵀJ = [[130001, 40001], [40001, 40001]] (the ω rows add 1 each):
        // det = 130001·40001 − 40001² = 40001·90000, sqrt = 60000.25…
        let w = manipulability(&robot, &[90.0, -90.0]);
        assert!((w - (40001.0_f64 * 90000.0).sqrt()).abs() < 1e-6, "{w}");
    }
}
