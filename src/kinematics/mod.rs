//! Kinematics of serial arms: forward kinematics (standard and modified DH, base and tool
//! included, every link frame), the geometric Jacobian and manipulability, inverse kinematics.

mod error;
pub(crate) mod fk;
pub mod ik;
mod jacobian;

pub use error::IkError;
pub use fk::*;
pub use ik::{
    ArmConfig, ConfigRequest, Elbow, IkSolution, Shoulder, Solver, Wrist, configuration, solve_all,
    solve_near, solve_numeric, solver_for,
};
pub(crate) use jacobian::jacobian_into;
pub use jacobian::{
    SINGULARITY_THRESHOLD, is_singular, jacobian, length_scale, manipulability,
    normalized_manipulability,
};

/// Why `target` (a world pose) is out of the arm's reach for certain, or `None`: its tool
/// point lies farther from the robot base than the sum of the arm's link lengths and tool
/// offset (an upper bound on the reach, so a `None` says nothing about reaching it).
pub fn beyond_reach(robot: &crate::robot::Robot, target: &crate::geometry::Pose) -> Option<String> {
    let reach = ik::reach_bound(robot);
    let local = robot
        .base
        .inverse_transform_point(&target.translation.vector.into());
    // Scaled, so that a coordinate of 1e200 does not square to infinity.
    let largest = local.coords.amax();
    let distance = if largest > 0.0 {
        largest * (local.coords / largest).norm()
    } else {
        0.0
    };
    // A relative margin: the bound is a sum of lengths, the distance a norm, both rounded.
    (distance > reach * (1.0 + 1e-9) + 1e-6).then(|| {
        format!(
            "the target is {} mm from the robot base, beyond the arm's reach of at most {} mm",
            crate::bounds::readable(distance),
            crate::bounds::readable((reach * 1000.0).round() / 1000.0)
        )
    })
}
