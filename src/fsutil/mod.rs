//! The files RPL reads and writes, for every command: one place that decides how a user file
//! is read (a size cap, FIFOs read up to it, a byte order mark dropped) and how an output is
//! written.
//!
//! Outputs (`rpl run --trace/--events`, `rpl plot -o`, `rpl fmt`, `rpl test --bless`, the
//! monitor's STORE):
//! - a regular file is replaced atomically: a temporary file in the same directory, synced,
//!   renamed over it, the directory synced; symbolic links are followed (the file they point
//!   to is written, the link stays); the file keeps its permissions (and owner, where the
//!   process may set it); a read-only file is refused; a file with several hard links is
//!   rewritten in place, after a copy of its old bytes is kept next to it, so that every name
//!   sees the new bytes (see [`write`]'s module);
//! - a character device (`/dev/null`) or a FIFO is opened and written as it is, never
//!   replaced; `-` is standard output where a command allows it; block devices and sockets
//!   are refused;
//! - [`check_outputs`] refuses, before a command runs anything, an output that cannot be
//!   written and an output that is one of the command's inputs or another of its outputs
//!   (the same device and inode, or the same resolved path for files that do not exist yet;
//!   character devices may be shared);
//! - [`write_together`] replaces several files as one (a golden trace and its events);
//! - [`stream`] writes an output as it is produced (`rpl run`'s trace and events), with the
//!   same rules: a regular file is replaced only when the stream is finished;
//! - temporary files that a killed writer left next to a target (ours by name, of a process
//!   that no longer runs) are removed by the next write of that target.

mod error;
mod input;
mod resolve;
mod stream;
mod write;

pub use error::FileError;
pub use input::{DATA_LIMIT, InputKind, LINE_LIMIT, Lines, SOURCE_LIMIT, read_text, text_of};
pub use resolve::{
    Destination, Identity, InputFile, OutputFile, check_outputs, check_rewritable, identity_of,
    resolve,
};
pub use stream::{StreamingOutput, stream};
pub use write::{write, write_together, write_with};

use std::io::{self, Write};
use std::path::Path;

/// Writes `bytes` to the file `path` as [`write`] does, for callers that want an
/// [`io::Error`] (the message is the [`FileError`]'s).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write(&OutputFile::new("file", path), bytes).map_err(io::Error::from)
}

/// Writes the file `path` with bytes produced by `fill`, as [`write_with`] does, for callers
/// that want an [`io::Error`]: `fill`'s own error comes back as it was.
pub fn write_atomic_with<F>(path: &Path, fill: F) -> io::Result<()>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    let mut own_error = None;
    let result = write_with(&OutputFile::new("file", path), |out| {
        fill(out).map_err(|err| {
            let stand_in = io::Error::new(err.kind(), err.to_string());
            own_error = Some(err);
            stand_in
        })
    });
    result.map_err(|err| own_error.unwrap_or_else(|| io::Error::from(err)))
}
