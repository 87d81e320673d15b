//! Errors of reading and writing user files: stable codes `rpl::file::*`, the path as the user
//! gave it, and what the file was for (`the trace`, `the program`).

use miette::Diagnostic;
use thiserror::Error;

/// Why a file could not be read or written. `role` says what the file is for ("trace",
/// "program", "golden trace"); `path` is as the user gave it.
#[derive(Debug, Clone, PartialEq, Eq, Error, Diagnostic)]
pub enum FileError {
    /// An input that cannot be opened or read.
    #[error("cannot read the {role} {path}: {reason}")]
    #[diagnostic(
        code(rpl::file::unreadable),
        help("check the path, and that the file exists and is readable")
    )]
    Unreadable {
        role: &'static str,
        path: String,
        reason: String,
    },

    /// An input larger than RPL reads for its kind.
    #[error("the {role} {path} is larger than {limit}, the most RPL reads from a {kind}")]
    #[diagnostic(
        code(rpl::file::too_large),
        help(
            "programs, robot, cell and test files are read up to 16 MiB, traces and event files up to 256 MiB: is this the right file?"
        )
    )]
    TooLarge {
        role: &'static str,
        path: String,
        limit: &'static str,
        kind: &'static str,
    },

    /// A line of a stream of commands (the monitor's standard input) longer than RPL reads.
    #[error("line {line} of the {role} on {path} is longer than {limit}")]
    #[diagnostic(
        code(rpl::file::line_too_long),
        help(
            "standard input is read one line at a time, each line up to 1 MiB: is this the right input? Nothing after it was read"
        )
    )]
    LineTooLong {
        role: &'static str,
        path: String,
        line: usize,
        limit: &'static str,
    },

    /// A directory where a file was expected (to read or to write).
    #[error("the {role} {path} is a directory, not a file")]
    #[diagnostic(code(rpl::file::directory), help("give the path of a file"))]
    Directory { role: &'static str, path: String },

    /// An output that exists and may not be written.
    #[error("the {role} {path} is read-only")]
    #[diagnostic(
        code(rpl::file::read_only),
        help(
            "RPL does not replace a file it may not write: make it writable (chmod u+w) or write elsewhere"
        )
    )]
    ReadOnly { role: &'static str, path: String },

    /// An output whose directory does not exist.
    #[error("cannot write the {role} {path}: the directory {directory} does not exist")]
    #[diagnostic(
        code(rpl::file::no_directory),
        help("create the directory first, or write elsewhere")
    )]
    NoDirectory {
        role: &'static str,
        path: String,
        directory: String,
    },

    /// An output in a directory RPL may not create files in (the temporary file of an atomic
    /// replacement goes there).
    #[error("cannot write the {role} {path}: the directory {directory} is not writable")]
    #[diagnostic(
        code(rpl::file::directory_not_writable),
        help(
            "RPL replaces a file through a temporary file next to it, so its directory must be writable"
        )
    )]
    DirectoryNotWritable {
        role: &'static str,
        path: String,
        directory: String,
    },

    /// An output of a kind RPL does not write (a block device, a socket).
    #[error("the {role} {path} is a {kind}")]
    #[diagnostic(
        code(rpl::file::unsupported_kind),
        help(
            "outputs are regular files, character devices such as /dev/null, FIFOs, or `-` for standard output"
        )
    )]
    UnsupportedKind {
        role: &'static str,
        path: String,
        kind: &'static str,
    },

    /// A file a command rewrites in place (`rpl fmt`) that is not a regular file: reading a
    /// FIFO or a device and writing the result back into it means nothing (a FIFO would wait
    /// for a reader that never comes).
    #[error("the {role} {path} is a {kind}: rpl fmt rewrites a regular file in place")]
    #[diagnostic(
        code(rpl::file::not_rewritable),
        help("format a regular file; `rpl fmt --check` reads any file and shows the changes")
    )]
    NotRewritable {
        role: &'static str,
        path: String,
        kind: &'static str,
    },

    /// Two of a command's files are one file: writing one would destroy the other.
    #[error("the {role} {path} is the same file as the {other_role} {other_path}")]
    #[diagnostic(
        code(rpl::file::same_file),
        help("choose another path: nothing was run and nothing was written")
    )]
    SameFile {
        role: &'static str,
        path: String,
        other_role: &'static str,
        other_path: String,
    },

    /// Writing failed (disk full, I/O error, a failed rename); `detail` says what became of
    /// the file: unchanged, or put back from its copy.
    #[error("cannot write the {role} {path}: {reason}")]
    #[diagnostic(code(rpl::file::write_failed), help("{detail}"))]
    WriteFailed {
        role: &'static str,
        path: String,
        reason: String,
        detail: String,
    },
}

impl FileError {
    /// The I/O error kind closest to this error, for [`std::io::Error`] callers.
    fn io_kind(&self) -> std::io::ErrorKind {
        use std::io::ErrorKind;
        match self {
            FileError::Unreadable { .. } | FileError::WriteFailed { .. } => ErrorKind::Other,
            FileError::TooLarge { .. } | FileError::LineTooLong { .. } => ErrorKind::FileTooLarge,
            FileError::Directory { .. } => ErrorKind::IsADirectory,
            FileError::ReadOnly { .. } | FileError::DirectoryNotWritable { .. } => {
                ErrorKind::PermissionDenied
            }
            FileError::NoDirectory { .. } => ErrorKind::NotFound,
            FileError::UnsupportedKind { .. } | FileError::NotRewritable { .. } => {
                ErrorKind::Unsupported
            }
            FileError::SameFile { .. } => ErrorKind::InvalidInput,
        }
    }
}

impl From<FileError> for std::io::Error {
    fn from(err: FileError) -> Self {
        std::io::Error::new(err.io_kind(), err.to_string())
    }
}
