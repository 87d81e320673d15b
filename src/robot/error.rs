//! Errors of loading a robot file: each one names the file and, where the fault is in the text,
//! points at the TOML span, with a help line saying how to fix it.

use std::sync::Arc;

use miette::{Diagnostic, NamedSource, SourceSpan};
use thiserror::Error;

/// The source text of a robot file, named after the file, for the diagnostic's snippet. Shared
/// (`Arc`) so that the error stays small: callers embed `RobotFileError` in their own errors.
pub type RobotSource = Arc<NamedSource<String>>;

/// Why a robot file (or a robot name) could not be turned into a [`crate::robot::Robot`].
#[derive(Debug, Error, Diagnostic)]
pub enum RobotFileError {
    /// The text is not valid TOML.
    #[error("{file}: not valid TOML: {message}")]
    #[diagnostic(
        code(rpl::robot::syntax),
        help("robot files are TOML; see spec section 5 for the layout")
    )]
    Syntax {
        file: Arc<str>,
        message: String,
        #[source_code]
        src: RobotSource,
        #[label("here")]
        span: SourceSpan,
    },

    /// A required key is absent.
    #[error("{file}: missing field `{field}` in {table}")]
    #[diagnostic(code(rpl::robot::missing_field))]
    MissingField {
        file: Arc<str>,
        field: String,
        /// Where the key was expected, such as `the top level` or `joint 2`.
        table: String,
        #[source_code]
        src: RobotSource,
        #[label("`{field}` is missing here")]
        span: SourceSpan,
        #[help]
        help: &'static str,
    },

    /// A value has the wrong TOML type (a string where a number was expected, ...).
    #[error("{file}: {field} must be {expected}, found {found}")]
    #[diagnostic(code(rpl::robot::wrong_type))]
    WrongType {
        file: Arc<str>,
        field: String,
        expected: &'static str,
        found: &'static str,
        #[source_code]
        src: RobotSource,
        #[label("expected {expected}")]
        span: SourceSpan,
        #[help]
        help: &'static str,
    },

    /// An array has the wrong number of elements (`xyz` not 3 numbers, `limits` not 2, ...).
    #[error("{file}: {field} must have {expected} elements, found {found}")]
    #[diagnostic(code(rpl::robot::wrong_length))]
    WrongLength {
        file: Arc<str>,
        field: String,
        expected: usize,
        found: usize,
        #[source_code]
        src: RobotSource,
        #[label("{found} elements")]
        span: SourceSpan,
        #[help]
        help: &'static str,
    },

    /// A joint's lower limit is above its upper limit.
    #[error(
        "{file}: joint {joint} limits are reversed: min {min} > max {max}",
        min = crate::numtext::Num(*min),
        max = crate::numtext::Num(*max)
    )]
    #[diagnostic(
        code(rpl::robot::limits_reversed),
        help("write the limits as [min, max], the lower bound first")
    )]
    LimitsReversed {
        file: Arc<str>,
        joint: usize,
        min: f64,
        max: f64,
        #[source_code]
        src: RobotSource,
        #[label("min > max")]
        span: SourceSpan,
    },

    /// A joint `type` other than `revolute` or `prismatic`.
    #[error("{file}: joint {joint} has unknown type `{found}`")]
    #[diagnostic(
        code(rpl::robot::unknown_joint_type),
        help("a joint type is \"revolute\" or \"prismatic\"")
    )]
    UnknownJointType {
        file: Arc<str>,
        joint: usize,
        found: String,
        #[source_code]
        src: RobotSource,
        #[label("not a joint type")]
        span: SourceSpan,
    },

    /// The robot has no `[[joints]]`.
    #[error("{file}: the robot has no joints")]
    #[diagnostic(
        code(rpl::robot::no_joints),
        help("add one [[joints]] table per joint, from the base outwards")
    )]
    NoJoints {
        file: Arc<str>,
        #[source_code]
        src: RobotSource,
        #[label("no joints here")]
        span: SourceSpan,
    },

    /// A `dh` convention other than `standard` or `modified`.
    #[error("{file}: unknown DH convention `{found}`")]
    #[diagnostic(
        code(rpl::robot::unknown_dh),
        help(
            "dh is \"standard\" (distal, Corke's toolbox) or \"modified\" (proximal, Craig's, the course notes')"
        )
    )]
    UnknownDh {
        file: Arc<str>,
        found: String,
        #[source_code]
        src: RobotSource,
        #[label("not a DH convention")]
        span: SourceSpan,
    },

    /// A key the format does not know (usually a typo).
    #[error("{file}: unknown key `{key}` in {table}")]
    #[diagnostic(code(rpl::robot::unknown_key))]
    UnknownKey {
        file: Arc<str>,
        key: String,
        table: String,
        #[source_code]
        src: RobotSource,
        #[label("unknown key")]
        span: SourceSpan,
        #[help]
        help: String,
    },

    /// A number out of its domain: not finite, a non-positive speed, a READY pose outside the
    /// joint limits, ...
    #[error("{file}: invalid {field}: {reason}")]
    #[diagnostic(code(rpl::robot::invalid_value))]
    InvalidValue {
        file: Arc<str>,
        field: String,
        reason: String,
        #[source_code]
        src: RobotSource,
        #[label("{reason}")]
        span: SourceSpan,
        #[help]
        help: &'static str,
    },

    /// A number outside its documented physical range (`robot::ranges`).
    #[error("{file}: {field} is out of range: {reason}")]
    #[diagnostic(code(rpl::robot::out_of_range))]
    OutOfRange {
        file: Arc<str>,
        field: String,
        /// The value (readable: `1e308`, not 309 digits) and the range it is outside of.
        reason: String,
        #[source_code]
        src: RobotSource,
        #[label("out of range")]
        span: SourceSpan,
        #[help]
        help: &'static str,
    },

    /// More joints than RPL drives (`robot::MAX_JOINTS`).
    #[error("{file}: the robot has {count} joints, more than the {max} a robot file may have")]
    #[diagnostic(
        code(rpl::robot::too_many_joints),
        help(
            "V+ drives a robot's joints from servo boards of 8 or 9 channels: model at most {max} joints"
        )
    )]
    TooManyJoints {
        file: Arc<str>,
        count: usize,
        max: usize,
        #[source_code]
        src: RobotSource,
        #[label("joint {} and the ones after it are too many", max + 1)]
        span: SourceSpan,
    },

    /// The robot file could not be read.
    #[error("cannot read robot file `{path}`: {reason}")]
    #[diagnostic(code(rpl::robot::unreadable))]
    Unreadable {
        path: String,
        reason: String,
        #[help]
        help: String,
    },

    /// The robot file is a directory, or larger than RPL reads (`rpl::file::*`).
    #[error(transparent)]
    #[diagnostic(transparent)]
    File(crate::fsutil::FileError),

    /// Neither a built-in robot nor an existing file.
    #[error("unknown robot `{name}`")]
    #[diagnostic(code(rpl::robot::unknown_robot))]
    UnknownRobot {
        name: String,
        #[help]
        help: String,
    },
}
