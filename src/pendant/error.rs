//! Why the pendant refused an action or stopped a jog early: one error enum with stable
//! `rpl::pendant::*` codes, and the [`Refusal`] record the state machine keeps of each (code,
//! message, help), which front-ends show on the message line and scripts print.

use miette::Diagnostic;
use thiserror::Error;

/// Why an action was refused, or a jog ended before it went as far as asked.
#[derive(Debug, Clone, PartialEq, Error, Diagnostic)]
#[non_exhaustive]
pub enum PendantError {
    /// No motion without enable.
    #[error("motion needs enable: the enable (deadman) switch is off")]
    #[diagnostic(
        code(rpl::pendant::not_enabled),
        help(
            "press the enable key (Space; `enable on` in a script) first; it turns itself off after {timeout} s without a key"
        )
    )]
    NotEnabled { timeout: f64 },

    /// E-STOP is on.
    #[error("E-STOP is on: nothing moves until it is reset")]
    #[diagnostic(
        code(rpl::pendant::estop),
        help("reset it (R; `reset` in a script), then enable again")
    )]
    EStopped,

    /// The action does nothing in this mode.
    #[error("{what} in {mode} mode")]
    #[diagnostic(code(rpl::pendant::wrong_mode), help("{help}"))]
    WrongMode {
        what: String,
        mode: &'static str,
        help: String,
    },

    /// A joint the robot does not have.
    #[error("the robot has {count} joints, there is no joint {joint}")]
    #[diagnostic(
        code(rpl::pendant::no_such_joint),
        help("joints are numbered from 1 to {count}")
    )]
    NoSuchJoint { joint: usize, count: usize },

    /// The arm (or the jaws) are still moving.
    #[error("the arm is still moving")]
    #[diagnostic(
        code(rpl::pendant::busy),
        help("wait for the motion in progress to end (or HOLD the program)")
    )]
    Busy,

    /// A jog that went to (or started at) a joint limit.
    #[error("joint {joint} stopped at its limit {limit}", limit = crate::numtext::Num(*limit))]
    #[diagnostic(
        code(rpl::pendant::joint_limit),
        help("jog the joint the other way, or reach the pose another way")
    )]
    JointLimit { joint: usize, limit: f64 },

    /// A straight jog would leave a joint's range part-way.
    #[error("the jog would take joint {joint} out of its limits")]
    #[diagnostic(
        code(rpl::pendant::joint_limit),
        help("jog in JOINT mode to bring the joint back into its range first")
    )]
    PathJointLimit { joint: usize },

    /// A Cartesian jog into a singularity.
    #[error("the jog would cross a singularity: {reason}")]
    #[diagnostic(
        code(rpl::pendant::singular),
        help("jog in JOINT mode away from the singular pose (on a PUMA: joint 5 away from 0)")
    )]
    Singular { reason: String },

    /// A Cartesian jog across a configuration change.
    #[error("the jog would change the arm configuration from {from} to {to}")]
    #[diagnostic(
        code(rpl::pendant::configuration_change),
        help("a Cartesian jog keeps the configuration: change it with a JOINT jog")
    )]
    ConfigurationChange { from: String, to: String },

    /// A Cartesian jog out of the workspace.
    #[error("the jog would leave the workspace: {reason}")]
    #[diagnostic(
        code(rpl::pendant::unreachable),
        help("jog back toward the robot, or in JOINT mode")
    )]
    Unreachable { reason: String },

    /// The planner refused the jog for another reason.
    #[error("the jog cannot be planned: {reason}")]
    #[diagnostic(
        code(rpl::pendant::refused),
        help("try a smaller step or another axis")
    )]
    Refused { reason: String },

    /// A jog stopped when the gripper touched something.
    #[error("stopped on contact with {object}")]
    #[diagnostic(
        code(rpl::pendant::contact),
        help("jog away from {object} (the other direction, or up)")
    )]
    Contact { object: String },

    /// A collision (deeper than the collision depth) during a manual motion.
    #[error("collision with {object} ({depth:.2} mm deep)", depth = crate::numtext::Num(*depth))]
    #[diagnostic(code(rpl::pendant::collision), help("jog away from {object}"))]
    Collision { object: String, depth: f64 },

    /// RECORD with a name that cannot be a location variable.
    #[error("`{name}` cannot be a location name")]
    #[diagnostic(
        code(rpl::pendant::bad_name),
        help(
            "a name is a letter followed by letters, digits, `.` or `_`, and not a keyword (p1, pick, place.2)"
        )
    )]
    BadName { name: String },

    /// The program has nothing to run.
    #[error("the program {program} has no statements yet")]
    #[diagnostic(
        code(rpl::pendant::empty_program),
        help("RECORD points in a manual mode first")
    )]
    EmptyProgram { program: String },

    /// The module could not be saved.
    #[error("could not save {path}: {message}")]
    #[diagnostic(
        code(rpl::pendant::save_failed),
        help("check that the directory exists and is writable; the points are kept in memory")
    )]
    Save { path: String, message: String },
}

/// A refusal or an early stop, as kept and shown: the code, the message and the help line.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Refusal {
    /// The stable code (`rpl::pendant::not_enabled`, or a program's `rpl::runtime::*`).
    pub code: String,
    /// What happened.
    pub message: String,
    /// What to do about it.
    pub help: Option<String>,
}

impl Refusal {
    /// The refusal of a diagnostic (a pendant error, or a program's runtime error).
    pub fn of(diagnostic: &dyn Diagnostic) -> Refusal {
        Refusal {
            code: diagnostic
                .code()
                .map(|c| c.to_string())
                .unwrap_or_else(|| "rpl::pendant::refused".into()),
            message: diagnostic.to_string(),
            help: diagnostic.help().map(|h| h.to_string()),
        }
    }
}

impl From<&PendantError> for Refusal {
    fn from(err: &PendantError) -> Refusal {
        Refusal::of(err)
    }
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} [{}]", self.message, self.code)
    }
}
