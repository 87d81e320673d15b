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
