//! Errors of the motion planner. Joints are numbered from 1 in messages and fields, as the
//! user counts them; a `fraction` is how far along the path (0 = start, 1 = target).

use miette::Diagnostic;
use thiserror::Error;

use crate::numtext::{Fixed, Num};

#[derive(Debug, Clone, PartialEq, Error, Diagnostic)]
#[non_exhaustive]
pub enum PlanError {
    /// A joint vector with the wrong number of values.
    #[error("{what} has {got} joint values, the robot has {expected} joints")]
    #[diagnostic(
        code(rpl::motion::wrong_joint_count),
        help("give one value per joint (degrees, or mm for a prismatic joint)")
    )]
    WrongJointCount {
        what: &'static str,
        got: usize,
        expected: usize,
    },

    /// A target (start, via or final) outside a joint's range.
    #[error(
        "joint {joint} target {} is outside its limits [{}, {}]",
        Fixed(*value, 3),
        Num(*min),
        Num(*max),
    )]
    #[diagnostic(
        code(rpl::motion::joint_limit),
        help("choose a target inside the joint's range")
    )]
    JointLimit {
        joint: usize,
        value: f64,
        min: f64,
        max: f64,
    },

    /// A sample of a Cartesian path needs a joint outside its range.
    #[error(
        "at {:.1}% of the path joint {joint} would reach {}, outside its limits [{}, {}]",
        crate::numtext::Num(fraction * 100.0),
        Fixed(*value, 3),
        Num(*min),
        Num(*max),
    )]
    #[diagnostic(
        code(rpl::motion::path_joint_limit),
        help(
            "the straight or circular path leaves the joint range: use a joint move, or another path"
        )
    )]
    PathJointLimit {
        fraction: f64,
        joint: usize,
        value: f64,
        min: f64,
        max: f64,
    },

    /// A Cartesian path passes through (or too near) a singular configuration: some joint
    /// would have to move so fast there that the whole segment would need slowing down more
    /// than the planner allows (a joint flipping or turning back abruptly needs unbounded
    /// acceleration), or the arm's configuration changes continuously on the path, which
    /// happens only across a singular pose (the wrist, elbow or shoulder singularity).
    #[error(
        "the path crosses a singularity at {:.1}% of its length: {reason}",
        crate::numtext::Num(fraction * 100.0)
    )]
    #[diagnostic(
        code(rpl::motion::singular),
        help(
            "move around the singular pose, or use a joint-interpolated motion (MOVE) for this segment"
        )
    )]
    Singular {
        fraction: f64,
        /// The joint (from 1) that moves fastest there.
        joint: usize,
        reason: String,
    },

    /// A straight-line or circular path would need another arm configuration part-way.
    #[error(
        "the path needs a configuration change at {:.1}% of its length: {from} to {to}",
        crate::numtext::Num(fraction * 100.0),
    )]
    #[diagnostic(
        code(rpl::motion::configuration_change),
        help(
            "a straight-line motion keeps the arm configuration: use a joint move (MOVE) to change it"
        )
    )]
    ConfigurationChange {
        fraction: f64,
        from: String,
        to: String,
    },

    /// A pose on the path (or the target) has no inverse-kinematics solution.
    #[error("{}", unreachable_message(*fraction, reason))]
    #[diagnostic(
        code(rpl::motion::unreachable),
        help("keep the path inside the robot's workspace")
    )]
    Unreachable { fraction: f64, reason: String },

    /// The three points of a circular move do not define a circle.
    #[error("the arc's start, via and target points are {what}: no circle passes through them")]
    #[diagnostic(
        code(rpl::motion::collinear_arc),
        help("choose a via point off the line from the start to the target")
    )]
    CollinearArc { what: &'static str },

    /// A speed or acceleration setting that is zero, negative or not a number.
    #[error("{setting} must be a positive number, got {}", Num(*value))]
    #[diagnostic(
        code(rpl::motion::bad_setting),
        help(
            "SPEED and ACCEL take positive percentages, SPEED ... MMPS a positive mm/s; joint values and the control period must be finite numbers"
        )
    )]
    BadSetting { setting: &'static str, value: f64 },

    /// A joint value that is not a number (NaN or infinite).
    #[error("{what} is not a number ({})", Num(*value))]
    #[diagnostic(
        code(rpl::motion::not_finite),
        help("joint values must be finite numbers of degrees or millimetres")
    )]
    NotFinite { what: &'static str, value: f64 },

    /// A joint's velocity or acceleration limit is zero or missing, so no motion can move it.
    #[error("joint {joint} has no usable {which} limit ({})", Num(*value))]
    #[diagnostic(
        code(rpl::motion::no_limit),
        help("set max_velocity and max_acceleration for every joint in the robot file")
    )]
    NoLimit {
        joint: usize,
        which: &'static str,
        value: f64,
    },

    /// A motion that would last longer than a motion may ([`super::MAX_MOTION_DURATION`]).
    #[error(
        "the motion would take {} s, more than the {max} s a motion may last",
        seconds(*duration), max = crate::numtext::Num(*max),
    )]
    #[diagnostic(
        code(rpl::motion::too_long),
        help(
            "raise SPEED (or SPEED ... MMPS, ACCEL), or split the motion: one motion lasts at most an hour"
        )
    )]
    TooLong {
        /// The planned duration, s (may be infinite for a speed that rounds to zero).
        duration: f64,
        /// The bound, s.
        max: f64,
    },

    /// A robot model whose numbers are outside the robot-file ranges (built in code: a file
    /// cannot give one), so that its kinematics could overflow.
    #[error("the robot model cannot be planned for: {reason}")]
    #[diagnostic(
        code(rpl::motion::bad_robot),
        help("every number of a robot lies within the documented robot-file ranges (README)")
    )]
    BadRobot { reason: String },

    /// A motion needing inverse kinematics was planned without a solver.
    #[error("a {kind} motion needs inverse kinematics, and none was given")]
    #[diagnostic(
        code(rpl::motion::no_solver),
        help("plan Cartesian motions with a solver for the robot")
    )]
    NoSolver { kind: &'static str },
}

/// A duration as a message gives it: to the millisecond (`1000000.000`), or in exponent form
/// when that would be a long row of digits (`1e300`); `inf` for a speed that rounds to zero.
fn seconds(duration: f64) -> String {
    if duration.is_finite() && duration.abs() < 1e12 {
        format!("{duration}", duration = crate::numtext::Fixed(duration, 3))
    } else {
        crate::bounds::readable(duration)
    }
}

/// The target (a joint move's, or the end of a path) or the pose part-way along a path that
/// has no solution: "of the path" said of a joint move's target read as if it had one.
fn unreachable_message(fraction: f64, reason: &str) -> String {
    // The kinematics' reasons start "target out of reach: ...", of the pose it was given.
    let reason = reason.strip_prefix("target ").unwrap_or(reason);
    if fraction >= 1.0 {
        format!("the target is unreachable: {reason}")
    } else {
        format!(
            "the pose at {:.1}% of the path is unreachable: {reason}",
            crate::numtext::Num(fraction * 100.0)
        )
    }
}
