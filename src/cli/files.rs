//! The commands' side of [`crate::fsutil`]: their inputs and outputs named for messages, the
//! check that runs before anything else, and the exit status of a file error (2, like bad
//! usage: an output that cannot be written is not "the program failed").

use std::path::Path;

use super::{Status, eprint_diagnostic};
use crate::fsutil::{FileError, InputFile, InputKind, OutputFile, check_outputs, read_text};

/// Prints a file error; its exit status.
pub fn report(err: &FileError) -> Status {
    eprint_diagnostic(err);
    Status::BadInput
}

/// Refuses outputs that cannot be written or that would overwrite one of `inputs` or each
/// other, before the command runs anything.
pub fn check(inputs: &[InputFile], outputs: &[OutputFile]) -> Result<(), Status> {
    check_outputs(inputs, outputs).map_err(|err| report(&err))
}

/// The robot file a `--robot` argument names (none for a built-in robot).
pub fn robot_input(robot: &str) -> Option<InputFile> {
    crate::robot::robot_file(robot).map(|path| InputFile::new("robot file", path))
}

/// The cell file a `--cell` argument names (none for a built-in cell).
pub fn cell_input(cell: &str) -> Option<InputFile> {
    crate::cell::cell_file(cell).map(|path| InputFile::new("cell file", path))
}

/// Reads a module file (program) as every command does: capped, byte order mark dropped.
pub fn read_module(path: &Path) -> Result<String, Status> {
    read_text(path, "program", InputKind::Source).map_err(|err| report(&err))
}
