//! The I/O errors that stop a program: mistakes in the statement itself, not failures of the
//! operation (those are V+ status codes for IOSTAT).

use miette::Diagnostic;
use thiserror::Error;

/// An I/O statement that cannot be carried out as written.
#[derive(Debug, Clone, PartialEq, Error, Diagnostic)]
#[non_exhaustive]
pub enum IoError {
    /// A unit number outside 0..31.
    #[error("{lun} is not a logical unit")]
    #[diagnostic(
        code(rpl::io::bad_unit),
        help("logical units are 0 to 31; ATTACH (lun, 4) \"TCP\" lets the controller pick one")
    )]
    BadUnit { lun: i64 },

    /// I/O on a unit the task has not attached.
    #[error("logical unit {lun} is not attached")]
    #[diagnostic(
        code(rpl::io::not_attached),
        help("attach it first: ATTACH (lun, 4) \"TCP\" (or \"DISK\", \"NFS\")")
    )]
    NotAttached { lun: i64 },

    /// A device RPL does not simulate.
    #[error("{device} is not a device RPL simulates")]
    #[diagnostic(
        code(rpl::io::no_such_device),
        help(
            "RPL's devices are TCP, DISK (also SYSTEM), NFS and the terminal (MONITOR, units 2 to 4)"
        )
    )]
    NoDevice { device: String },

    /// A statement for another kind of device.
    #[error("{operation} does not apply to the {device} device on logical unit {lun}")]
    #[diagnostic(
        code(rpl::io::wrong_device),
        help(
            "FOPEN opens TCP connections; FOPENR, FOPENW, FOPENA, FOPEND and FDELETE work on DISK and NFS units"
        )
    )]
    WrongDevice {
        operation: &'static str,
        device: &'static str,
        lun: i64,
    },

    /// A mode operand with a value the statement does not have.
    #[error("{operation} has no mode {mode}")]
    #[diagnostic(code(rpl::io::bad_mode), help("{help}"))]
    BadMode {
        operation: &'static str,
        mode: i64,
        help: &'static str,
    },

    /// READ into real variables of a record that holds something else than numbers.
    #[error("READ into real variables: `{text}` is not a number")]
    #[diagnostic(
        code(rpl::io::not_a_number),
        help(
            "real variables take numbers separated by spaces or commas; read into a string variable to take any text (then VAL)"
        )
    )]
    NotANumber { text: String },

    /// `--replay-io`: the program did something the record does not hold.
    #[error("the I/O replay diverged: {message}")]
    #[diagnostic(
        code(rpl::io::replay_diverged),
        help(
            "the program no longer does what it did in the recorded session; record the session again with --record-io"
        )
    )]
    ReplayDiverged { message: String },
}

impl IoError {
    /// The V+ error code of the error (`ERROR()`, `$ERROR`).
    pub fn vplus_code(&self) -> i32 {
        use super::codes;
        match self {
            IoError::BadUnit { .. } => codes::ILLEGAL_LUN,
            IoError::NotAttached { .. } => codes::NOT_ATTACHED,
            IoError::NoDevice { .. } | IoError::WrongDevice { .. } => codes::ILLEGAL_COMMAND,
            IoError::BadMode { .. } => codes::ILLEGAL_VALUE,
            IoError::NotANumber { .. } => -456,
            IoError::ReplayDiverged { .. } => codes::COMMUNICATION_ERROR,
        }
    }
}
