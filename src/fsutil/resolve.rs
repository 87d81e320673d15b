//! What an output path names once resolved (a regular file to replace atomically, a device or
//! FIFO to write through, standard output) and which file a path is (device and inode), so
//! that a command can refuse to write over one of its own files.

use std::fs::{self, Metadata};
use std::io;
use std::path::{Path, PathBuf};

use super::FileError;

/// Symbolic links followed by hand (for an output that does not exist yet) before giving up,
/// as the kernel's own limit on Linux.
const MAX_LINKS: usize = 40;

/// One file a command writes: what it is for (in messages: "the trace t.csv") and its path as
/// the user gave it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputFile {
    /// What the file is for: "trace", "events", "picture", "golden trace".
    pub role: &'static str,
    /// The path as given.
    pub path: PathBuf,
    /// Whether `-` means standard output (commands that can write there say so).
    pub stdout_allowed: bool,
}

impl OutputFile {
    /// An output file; `-` is a file named `-`.
    pub fn new(role: &'static str, path: impl Into<PathBuf>) -> Self {
        OutputFile {
            role,
            path: path.into(),
            stdout_allowed: false,
        }
    }

    /// An output where `-` means standard output.
    pub fn or_stdout(role: &'static str, path: impl Into<PathBuf>) -> Self {
        OutputFile {
            stdout_allowed: true,
            ..OutputFile::new(role, path)
        }
    }

    /// True when this output is standard output: `-`, or a name of the process's standard
    /// output (`/dev/stdout`, `/dev/fd/1`, `/proc/self/fd/1`), where the command allows it.
    pub fn is_stdout(&self) -> bool {
        self.stdout_allowed
            && ["-", "/dev/stdout", "/dev/fd/1", "/proc/self/fd/1"]
                .iter()
                .any(|name| self.path.as_os_str() == *name)
    }

    pub(crate) fn shown(&self) -> String {
        self.path.display().to_string()
    }
}

/// One file a command reads.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputFile {
    /// What the file is for: "program", "robot file", "cell file".
    pub role: &'static str,
    /// The path as given.
    pub path: PathBuf,
}

impl InputFile {
    /// An input file.
    pub fn new(role: &'static str, path: impl Into<PathBuf>) -> Self {
        InputFile {
            role,
            path: path.into(),
        }
    }
}

/// Where an output's bytes go.
#[derive(Debug, Clone)]
pub enum Destination {
    /// Standard output (`-`).
    Stdout,
    /// A character device or a FIFO, opened and written as it is (never replaced).
    Through(PathBuf),
    /// A regular file, replaced atomically. `path` is the file itself after following
    /// symbolic links (the temporary file goes next to it); `existing` its metadata when it
    /// exists.
    Regular {
        path: PathBuf,
        existing: Option<Metadata>,
    },
}

/// Resolves an output: follows symbolic links, refuses directories, read-only files, missing
/// or unwritable directories, block devices and sockets.
pub fn resolve(output: &OutputFile) -> Result<Destination, FileError> {
    if output.is_stdout() {
        return Ok(Destination::Stdout);
    }
    let path = &output.path;
    let (role, shown) = (output.role, output.shown());
    // A name of one of the process's open files is written through whatever it is: a file
    // behind `/dev/stderr` is the one the shell opened, and replacing it would send the rest
    // of the process's output to a file nobody can see.
    if names_open_file(path) {
        return Ok(Destination::Through(path.clone()));
    }
    match fs::metadata(path) {
        Ok(meta) => {
            let kind = kind_of(&meta);
            match kind {
                Kind::Regular => {
                    let real = fs::canonicalize(path).map_err(|err| write_failed(output, &err))?;
                    if !may_write(&real, &meta) {
                        return Err(FileError::ReadOnly { role, path: shown });
                    }
                    check_directory(output, &real)?;
                    Ok(Destination::Regular {
                        path: real,
                        existing: Some(meta),
                    })
                }
                Kind::Directory => Err(FileError::Directory { role, path: shown }),
                Kind::CharDevice | Kind::Fifo => Ok(Destination::Through(path.clone())),
                Kind::Other(kind) => Err(FileError::UnsupportedKind {
                    role,
                    path: shown,
                    kind,
                }),
            }
        }
        Err(err) if err.kind() == io::ErrorKind::NotFound => {
            // Nothing there, or a link to nothing: the file is created where the last link
            // points, as a shell's `>` would.
            let target = follow_links(path).map_err(|err| write_failed(output, &err))?;
            check_directory(output, &target)?;
            Ok(Destination::Regular {
                path: target,
                existing: None,
            })
        }
        Err(err) => Err(write_failed(output, &err)),
    }
}

/// `/dev/stdin`, `/dev/stdout`, `/dev/stderr`, `/dev/fd/N`, `/proc/self/fd/N`.
/// Refuses a file that a command reads and then rewrites in place (`rpl fmt`) when it is not
/// a regular file (a FIFO, a device, a name of one of the process's open files), before it is
/// read. A file that does not exist passes: reading it reports that.
pub fn check_rewritable(output: &OutputFile) -> Result<(), FileError> {
    let refuse = |kind| FileError::NotRewritable {
        role: output.role,
        path: output.shown(),
        kind,
    };
    if output.is_stdout() || names_open_file(&output.path) {
        return Err(refuse("name of an open stream"));
    }
    match fs::metadata(&output.path) {
        Ok(meta) => match kind_of(&meta) {
            Kind::Regular => Ok(()),
            Kind::Directory => Err(FileError::Directory {
                role: output.role,
                path: output.shown(),
            }),
            Kind::CharDevice => Err(refuse("character device")),
            Kind::Fifo => Err(refuse("FIFO")),
            Kind::Other(kind) => Err(refuse(kind)),
        },
        Err(_) => Ok(()),
    }
}

fn names_open_file(path: &Path) -> bool {
    let text = path.to_string_lossy();
    ["/dev/stdin", "/dev/stdout", "/dev/stderr"].contains(&text.as_ref())
        || text.starts_with("/dev/fd/")
        || text.starts_with("/proc/self/fd/")
}

fn write_failed(output: &OutputFile, err: &io::Error) -> FileError {
    FileError::WriteFailed {
        role: output.role,
        path: output.shown(),
        reason: err.to_string(),
        detail: "nothing was written".to_string(),
    }
}

/// The directory a file is in (`.` for a bare name).
pub(crate) fn directory_of(path: &Path) -> &Path {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    }
}

/// The directory of a regular output must exist and take new files (the temporary file).
fn check_directory(output: &OutputFile, file: &Path) -> Result<(), FileError> {
    let directory = directory_of(file);
    let shown = || directory.display().to_string();
    match fs::metadata(directory) {
        Ok(meta) if meta.is_dir() => {
            if process_may_write(directory) {
                Ok(())
            } else {
                Err(FileError::DirectoryNotWritable {
                    role: output.role,
                    path: output.shown(),
                    directory: shown(),
                })
            }
        }
        _ => Err(FileError::NoDirectory {
            role: output.role,
            path: output.shown(),
            directory: shown(),
        }),
    }
}

/// Follows symbolic links from `path` to the first path that is not a link (which may not
/// exist). A relative link target is relative to the link's directory.
fn follow_links(path: &Path) -> io::Result<PathBuf> {
    let mut current = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match fs::symlink_metadata(&current) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let target = fs::read_link(&current)?;
                current = if target.is_absolute() {
                    target
                } else {
                    directory_of(&current).join(target)
                };
            }
            Ok(_) => return Ok(current),
            Err(err) if err.kind() == io::ErrorKind::NotFound => return Ok(current),
            Err(err) => return Err(err),
        }
    }
    Err(io::Error::other(format!(
        "more than {MAX_LINKS} symbolic links in a row"
    )))
}

/// What a path is, as far as writing it goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Regular,
    Directory,
    CharDevice,
    Fifo,
    /// Block devices, sockets: never written.
    Other(&'static str),
}

pub(crate) fn kind_of(meta: &Metadata) -> Kind {
    let file_type = meta.file_type();
    if file_type.is_file() {
        return Kind::Regular;
    }
    if file_type.is_dir() {
        return Kind::Directory;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_char_device() {
            return Kind::CharDevice;
        }
        if file_type.is_fifo() {
            return Kind::Fifo;
        }
        if file_type.is_block_device() {
            return Kind::Other("block device");
        }
        if file_type.is_socket() {
            return Kind::Other("socket");
        }
    }
    Kind::Other("special file")
}

/// Whether this process may replace an existing regular file: it must have a write bit (a
/// read-only file is refused even where root could write it), and on Unix the process must be
/// allowed to write it (another user's file).
fn may_write(path: &Path, meta: &Metadata) -> bool {
    !meta.permissions().readonly() && process_may_write(path)
}

#[cfg(unix)]
fn process_may_write(path: &Path) -> bool {
    use std::os::unix::ffi::OsStrExt;
    let Ok(c_path) = std::ffi::CString::new(path.as_os_str().as_bytes()) else {
        return false;
    };
    // SAFETY: `c_path` is a valid NUL-terminated string that outlives the call.
    unsafe { libc::access(c_path.as_ptr(), libc::W_OK) == 0 }
}

#[cfg(not(unix))]
fn process_may_write(_path: &Path) -> bool {
    true
}

/// Which file a path names: device and inode when it exists (so links and different spellings
/// compare equal), else the resolved absolute path; `None` for a character device, which any
/// number of outputs may share (`/dev/null`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Identity {
    Stdout,
    #[cfg(unix)]
    Node {
        device: u64,
        inode: u64,
    },
    Path(PathBuf),
}

pub(crate) fn identity(path: &Path, stdout: bool) -> Option<Identity> {
    if stdout {
        return Some(Identity::Stdout);
    }
    match fs::metadata(path) {
        Ok(meta) => {
            if kind_of(&meta) == Kind::CharDevice {
                return None;
            }
            #[cfg(unix)]
            {
                use std::os::unix::fs::MetadataExt;
                Some(Identity::Node {
                    device: meta.dev(),
                    inode: meta.ino(),
                })
            }
            #[cfg(not(unix))]
            {
                fs::canonicalize(path).ok().map(Identity::Path)
            }
        }
        Err(_) => {
            let target = follow_links(path).ok()?;
            let name = target.file_name()?;
            let directory = fs::canonicalize(directory_of(&target)).ok()?;
            Some(Identity::Path(directory.join(name)))
        }
    }
}

/// Which file `path` names, comparable with `==` (device and inode, or the resolved path of a
/// file not there yet); `None` for a character device or a path that cannot be resolved.
pub fn identity_of(path: &Path) -> Option<Identity> {
    identity(path, false)
}

/// Refuses, before anything runs, outputs that cannot be written (see [`resolve`]) and any
/// output that is one of the inputs or another output.
pub fn check_outputs(inputs: &[InputFile], outputs: &[OutputFile]) -> Result<(), FileError> {
    for output in outputs {
        resolve(output)?;
    }
    let input_ids: Vec<(&InputFile, Option<Identity>)> = inputs
        .iter()
        .map(|input| (input, identity(&input.path, false)))
        .collect();
    let mut seen: Vec<(&OutputFile, Identity)> = Vec::new();
    for output in outputs {
        let Some(id) = identity(&output.path, output.is_stdout()) else {
            continue;
        };
        if let Some((input, _)) = input_ids
            .iter()
            .find(|(_, input_id)| input_id.as_ref() == Some(&id))
        {
            return Err(FileError::SameFile {
                role: output.role,
                path: output.shown(),
                other_role: input.role,
                other_path: input.path.display().to_string(),
            });
        }
        if let Some((other, _)) = seen.iter().find(|(_, other_id)| *other_id == id) {
            return Err(FileError::SameFile {
                role: output.role,
                path: output.shown(),
                other_role: other.role,
                other_path: other.shown(),
            });
        }
        seen.push((output, id));
    }
    Ok(())
}
