//! Errors of the kinematics layer (inverse kinematics and joint-vector checks).
//!
//! Units in every field: millimetres and degrees; joint numbers are 1-based, as the user counts.

use miette::Diagnostic;
use thiserror::Error;

use crate::numtext::Fixed;

/// Why an inverse-kinematics request has no answer.
#[derive(Debug, Clone, PartialEq, Error, Diagnostic)]
pub enum IkError {
    /// The target lies beyond the arm's reach.
    #[error("target out of reach: too far by {} mm", Fixed(*excess_mm, 3))]
    #[diagnostic(
        code(rpl::kinematics::out_of_reach),
        help(
            "move the target closer to the robot base, or check the BASE and TOOL transformations"
        )
    )]
    OutOfReach {
        /// How far beyond the reachable boundary the target (wrist centre for a decoupled arm) is.
        excess_mm: f64,
    },

    /// The target lies inside the region the arm cannot fold into (too close to the base or
    /// to the shoulder axis).
    #[error("target out of reach: too close by {} mm", Fixed(*deficit_mm, 3))]
    #[diagnostic(
        code(rpl::kinematics::too_close),
        help(
            "move the target away from the robot's shoulder, or check the BASE and TOOL transformations"
        )
    )]
    TooClose {
        /// How far inside the unreachable inner region the target (or wrist centre) is.
        deficit_mm: f64,
    },

    /// The target orientation cannot be taken by an arm with fewer than six degrees of freedom
    /// (a SCARA or planar arm can only turn about its vertical axis, a 5-DoF arm has no free roll).
    #[error("orientation not reachable by this arm: off by {} deg", Fixed(*error_deg, 3))]
    #[diagnostic(
        code(rpl::kinematics::orientation_unreachable),
        help(
            "this arm has fewer than six degrees of freedom; give a target orientation it can take"
        )
    )]
    OrientationUnreachable {
        /// Angle between the requested orientation and the nearest one the arm can take.
        error_deg: f64,
    },

    /// Every solution needs a joint outside its range. Reports the candidate that is closest to
    /// being feasible, and its worst joint.
    #[error(
        "joint {joint} out of range by {excess}: needs {needs}, range [{low}, {high}]",
        excess = Fixed(joint_excess(*value, *min, *max), 3),
        needs = Fixed(*value, 3),
        low = Fixed(*min, 3),
        high = Fixed(*max, 3)
    )]
    #[diagnostic(
        code(rpl::kinematics::joint_limit),
        help(
            "choose a target the arm can reach within its joint ranges, or another configuration"
        )
    )]
    JointLimit {
        /// 1-based joint number.
        joint: usize,
        /// The value the solution needs (deg or mm).
        value: f64,
        min: f64,
        max: f64,
    },

    /// The target is at (or numerically too close to) a singular configuration where no joint
    /// velocity reaches it in a well-defined way.
    #[error(
        "target is at a singular configuration (normalized manipulability {manipulability:.3e})"
    )]
    #[diagnostic(
        code(rpl::kinematics::singular),
        help(
            "move the target away from the singularity (e.g. a stretched arm or aligned wrist axes)"
        )
    )]
    Singular { manipulability: f64 },

    /// The numerical solver did not reach the target.
    #[error(
        "inverse kinematics did not converge after {iterations} iterations \
         (position error {} mm, rotation error {} deg)",
        Fixed(*position_error_mm, 3),
        Fixed(*rotation_error_deg, 3),
    )]
    #[diagnostic(
        code(rpl::kinematics::not_converged),
        help("the target may be unreachable; try a seed (--near) closer to the expected solution")
    )]
    NotConverged {
        iterations: usize,
        position_error_mm: f64,
        rotation_error_deg: f64,
    },

    /// Solutions exist, but none with the requested arm configuration within the joint ranges.
    #[error("no solution with the requested configuration {requested} (available: {available})")]
    #[diagnostic(
        code(rpl::kinematics::no_solution_for_config),
        help("drop or change the LEFTY/RIGHTY, ABOVE/BELOW, FLIP/NOFLIP request")
    )]
    NoSolutionForConfig {
        /// The requested flags, e.g. `lefty,below`.
        requested: String,
        /// The configurations that do have solutions, e.g. `righty,above,noflip; …`.
        available: String,
    },

    /// A joint vector (seed) with the wrong number of values.
    #[error("expected {expected} joint values, got {got}")]
    #[diagnostic(
        code(rpl::kinematics::wrong_joint_count),
        help(
            "give one value per joint: degrees for revolute joints, millimetres for prismatic ones"
        )
    )]
    WrongJointCount { expected: usize, got: usize },
}

/// How far `value` lies outside `[min, max]` (0 inside).
pub(crate) fn joint_excess(value: f64, min: f64, max: f64) -> f64 {
    if value < min {
        min - value
    } else if value > max {
        value - max
    } else {
        0.0
    }
}
