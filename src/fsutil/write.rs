//! Writing outputs: regular files replaced atomically (or rewritten in place when they have
//! several hard links), devices and FIFOs written through, several files replaced together.
//!
//! A regular file is replaced in two phases. *Prepare*: the new bytes go to a temporary file
//! next to the target (`.NAME.PID.N.tmp`), which is flushed and synced. *Commit*: the
//! temporary file is renamed over the target (atomic on POSIX file systems and NTFS) and the
//! directory synced. A target with more than one hard link is instead rewritten in place, so
//! that every name of it sees the new bytes: its old bytes are first copied next to it
//! (`.NAME.PID.N.rpl-backup`), then it is overwritten and synced, then the copy removed; a
//! failed overwrite puts the old bytes back from the copy. [`write_together`] prepares every
//! file before it commits any, and puts back the files it already committed when a later one
//! fails.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime};

use super::FileError;
use super::resolve::{Destination, Kind, OutputFile, directory_of, kind_of, resolve};

/// A temporary file of a process that is no longer running is removed once it is this old
/// (a file being written has a recent modification time; the age also covers a writer whose
/// pid this process cannot see, in another pid namespace sharing the directory).
const STALE_AGE: Duration = Duration::from_secs(60);

/// Writes `bytes` to `output`: see the module documentation.
pub fn write(output: &OutputFile, bytes: &[u8]) -> Result<(), FileError> {
    write_together(&[(output, bytes)])
}

/// Writes `output` with bytes produced by `fill` (streamed into the temporary file for a
/// regular file, straight to the device or standard output otherwise).
pub fn write_with<F>(output: &OutputFile, fill: F) -> Result<(), FileError>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    let destination = resolve(output)?;
    match destination {
        Destination::Stdout => {
            let stdout = io::stdout();
            let mut lock = stdout.lock();
            fill(&mut lock)
                .and_then(|()| lock.flush())
                .map_err(|err| failed(output, &err, "standard output may hold part of it"))
        }
        Destination::Through(path) => write_through(output, &path, fill),
        Destination::Regular { path, existing } => {
            let prepared = prepare(output, &path, existing.as_ref(), fill, false)?;
            let mut committed = Vec::new();
            commit_all(vec![prepared], &mut committed, &mut rename_file)
        }
    }
}

/// Writes several outputs as one: either every regular file gets its new bytes or none
/// changes (the golden trace and events of a test). Devices, FIFOs and standard output cannot
/// be taken back: they are written after every regular file is prepared and before any is
/// committed.
pub fn write_together(files: &[(&OutputFile, &[u8])]) -> Result<(), FileError> {
    let mut regular = Vec::new();
    let mut through = Vec::new();
    for (output, bytes) in files {
        match resolve(output)? {
            Destination::Regular { path, existing } => {
                regular.push((*output, *bytes, path, existing));
            }
            other => through.push((*output, *bytes, other)),
        }
    }
    let keep_copies = regular.len() > 1;
    let mut prepared = Vec::new();
    for (output, bytes, path, existing) in &regular {
        match prepare(
            output,
            path,
            existing.as_ref(),
            |out| out.write_all(bytes),
            keep_copies,
        ) {
            Ok(p) => prepared.push(p),
            Err(err) => {
                prepared.iter().for_each(Prepared::discard);
                return Err(err);
            }
        }
    }
    for (output, bytes, destination) in &through {
        let result = match destination {
            Destination::Stdout => {
                let stdout = io::stdout();
                let mut lock = stdout.lock();
                lock.write_all(bytes)
                    .and_then(|()| lock.flush())
                    .map_err(|err| failed(output, &err, "standard output may hold part of it"))
            }
            Destination::Through(path) => write_through(output, path, |out| out.write_all(bytes)),
            Destination::Regular { .. } => unreachable!("regular files are prepared above"),
        };
        if let Err(err) = result {
            prepared.iter().for_each(Prepared::discard);
            return Err(err);
        }
    }
    let mut committed = Vec::new();
    commit_all(prepared, &mut committed, &mut rename_file)
}

pub(super) fn failed(output: &OutputFile, err: &io::Error, detail: &str) -> FileError {
    FileError::WriteFailed {
        role: output.role,
        path: output.shown(),
        reason: err.to_string(),
        detail: detail.to_string(),
    }
}

/// Opens a character device, a FIFO or an open file's name (`/dev/stderr`) for writing and
/// writes to it: no create, no truncate, appending (a file behind `/dev/fd/N` keeps what it
/// holds).
fn write_through<F>(output: &OutputFile, path: &Path, fill: F) -> Result<(), FileError>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    let result = (|| {
        let file = OpenOptions::new().append(true).open(path)?;
        let mut out = BufWriter::new(file);
        fill(&mut out)?;
        out.flush()
    })();
    result.map_err(|err| {
        failed(
            output,
            &err,
            "the device or FIFO may have received part of it",
        )
    })
}

/// How a prepared file reaches its target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Commit {
    /// Rename the temporary file over the target.
    Rename,
    /// Copy the temporary file's bytes into the target (several hard links).
    InPlace,
}

/// A temporary file holding an output's new bytes, ready to commit.
#[derive(Debug)]
pub(super) struct Prepared<'a> {
    output: &'a OutputFile,
    target: PathBuf,
    temp: PathBuf,
    commit: Commit,
    /// The target's old bytes, kept until the commit is done (in place, or when several
    /// files are committed together): a hard link to the old file, or a copy of it.
    backup: Option<PathBuf>,
    /// Whether the target existed (a new file is removed when a later one fails).
    existed: bool,
}

impl Prepared<'_> {
    fn discard(&self) {
        let _ = fs::remove_file(&self.temp);
        if let Some(backup) = &self.backup {
            let _ = fs::remove_file(backup);
        }
    }
}

/// A fresh name next to `target` with `suffix`: `.NAME.PID.N.tmp`.
fn sibling_name(target: &Path, suffix: &str) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = target
        .file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_default();
    target.with_file_name(format!(".{name}.{}.{n}.{suffix}", std::process::id()))
}

/// Writes the new bytes to a temporary file next to `target`, synced, with the target's
/// permissions (and owner, where this process may set it); removes stale temporary files of
/// the same target first.
fn prepare<'a, F>(
    output: &'a OutputFile,
    target: &Path,
    existing: Option<&fs::Metadata>,
    fill: F,
    keep_copy: bool,
) -> Result<Prepared<'a>, FileError>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    let (file, temp) = open_temporary(output, target, existing)?;
    let mut out = BufWriter::new(file);
    let filled = fill(&mut out).and_then(|()| out.into_inner().map_err(|e| e.into_error()));
    match filled {
        Ok(file) => seal(output, target, temp, file, existing, keep_copy),
        Err(err) => {
            let _ = fs::remove_file(&temp);
            Err(failed(output, &err, "the file is unchanged"))
        }
    }
}

/// Opens a fresh temporary file next to `target` for its new bytes (owner-only while it is
/// written when the target exists); removes stale temporary files of the same target first.
pub(super) fn open_temporary(
    output: &OutputFile,
    target: &Path,
    existing: Option<&fs::Metadata>,
) -> Result<(File, PathBuf), FileError> {
    remove_stale_temporaries(target);
    let temp = sibling_name(target, "tmp");
    let mut options = OpenOptions::new();
    options.write(true).create_new(true);
    #[cfg(unix)]
    if existing.is_some() {
        // Owner-only until the target's own permissions are set in `seal`, so that nobody
        // opens the new bytes through a laxer mode meanwhile.
        use std::os::unix::fs::OpenOptionsExt;
        options.mode(0o600);
    }
    match options.open(&temp) {
        Ok(file) => Ok((file, temp)),
        Err(err) => Err(failed(output, &err, "the file is unchanged")),
    }
}

/// Finishes a temporary file holding all of an output's new bytes: the target's permissions
/// and owner, synced, and (in place, or when several files are committed together) a copy of
/// the target's old bytes. Removes the temporary file on failure.
pub(super) fn seal<'a>(
    output: &'a OutputFile,
    target: &Path,
    temp: PathBuf,
    file: File,
    existing: Option<&fs::Metadata>,
    keep_copy: bool,
) -> Result<Prepared<'a>, FileError> {
    let result = (|| {
        if let Some(meta) = existing {
            file.set_permissions(meta.permissions())?;
            keep_owner(&file, meta);
        }
        file.sync_all()
    })();
    if let Err(err) = result {
        let _ = fs::remove_file(&temp);
        return Err(failed(output, &err, "the file is unchanged"));
    }
    let in_place = existing.is_some_and(|meta| link_count(meta) > 1);
    let commit = if in_place {
        Commit::InPlace
    } else {
        Commit::Rename
    };
    let mut backup = None;
    if existing.is_some() && (in_place || keep_copy) {
        let path = sibling_name(target, "rpl-backup");
        let made = if in_place {
            copy_synced(target, &path)
        } else {
            // The old file itself, under a second name: renaming the new one over the
            // target leaves it there, to be put back if a later file fails.
            fs::hard_link(target, &path).or_else(|_| copy_synced(target, &path))
        };
        if let Err(err) = made {
            let _ = fs::remove_file(&temp);
            let _ = fs::remove_file(&path);
            return Err(failed(
                output,
                &err,
                "the file is unchanged (RPL could not keep a copy of its old bytes)",
            ));
        }
        backup = Some(path);
    }
    Ok(Prepared {
        output,
        target: target.to_path_buf(),
        temp,
        commit,
        backup,
        existed: existing.is_some(),
    })
}

#[cfg(unix)]
fn link_count(meta: &fs::Metadata) -> u64 {
    use std::os::unix::fs::MetadataExt;
    meta.nlink()
}

#[cfg(not(unix))]
fn link_count(_meta: &fs::Metadata) -> u64 {
    1
}

/// Gives the new file the old one's owner and group where this process may (root may; a user
/// may keep only their own), so replacing a file does not take it from its owner.
#[cfg(unix)]
fn keep_owner(file: &File, meta: &fs::Metadata) {
    use std::os::unix::fs::MetadataExt;
    if let Ok(now) = file.metadata()
        && (now.uid() != meta.uid() || now.gid() != meta.gid())
    {
        let _ = std::os::unix::fs::fchown(file, Some(meta.uid()), Some(meta.gid()));
    }
}

#[cfg(not(unix))]
fn keep_owner(_file: &File, _meta: &fs::Metadata) {}

fn copy_synced(from: &Path, to: &Path) -> io::Result<()> {
    let mut source = File::open(from)?;
    let mut copy = OpenOptions::new().write(true).create_new(true).open(to)?;
    io::copy(&mut source, &mut copy)?;
    copy.sync_all()
}

/// Overwrites `target` in place with the bytes of `from`, synced.
fn overwrite_in_place(from: &Path, target: &Path) -> io::Result<()> {
    let mut source = File::open(from)?;
    let mut file = OpenOptions::new().write(true).truncate(true).open(target)?;
    io::copy(&mut source, &mut file)?;
    file.sync_all()
}

/// The rename of a commit; a parameter so that a test can make one fail.
pub(super) fn rename_file(from: &Path, to: &Path) -> io::Result<()> {
    // Never rename over anything but a regular file: the destination was checked when the
    // output was resolved, and is checked again here, so that a device node or FIFO put there
    // since is not replaced.
    if let Ok(meta) = fs::symlink_metadata(to)
        && kind_of(&meta) != Kind::Regular
    {
        return Err(io::Error::other(format!(
            "{} is no longer a regular file",
            to.display()
        )));
    }
    fs::rename(from, to)
}

/// Commits every prepared file in order; when one fails, the ones already committed get
/// their old bytes back and the rest are discarded.
pub(super) fn commit_all<'a>(
    prepared: Vec<Prepared<'a>>,
    committed: &mut Vec<Prepared<'a>>,
    rename: &mut dyn FnMut(&Path, &Path) -> io::Result<()>,
) -> Result<(), FileError> {
    let mut pending = prepared.into_iter();
    while let Some(file) = pending.next() {
        let result = match file.commit {
            Commit::Rename => rename(&file.temp, &file.target),
            Commit::InPlace => overwrite_in_place(&file.temp, &file.target),
        };
        if let Err(err) = result {
            let mut detail = String::new();
            if file.commit == Commit::InPlace {
                detail.push_str(&format!("the file {}", restore(&file)));
            } else {
                detail.push_str("the file is unchanged");
                if let Some(backup) = &file.backup {
                    let _ = fs::remove_file(backup);
                }
            }
            let _ = fs::remove_file(&file.temp);
            for done in committed.iter().rev() {
                let note = restore(done);
                detail.push_str(&format!("; the {} {}", done.output.role, note));
            }
            for rest in pending {
                rest.discard();
            }
            return Err(failed(file.output, &err, &detail));
        }
        if file.commit == Commit::InPlace {
            let _ = fs::remove_file(&file.temp);
        }
        committed.push(file);
    }
    for file in committed.iter() {
        if let Some(backup) = &file.backup {
            let _ = fs::remove_file(backup);
        }
        sync_directory(&file.target);
    }
    Ok(())
}

/// Puts a committed (or half-committed) file's old bytes back; says what became of it.
fn restore(file: &Prepared<'_>) -> String {
    match (&file.backup, file.commit) {
        (Some(backup), Commit::Rename) => match fs::rename(backup, &file.target) {
            Ok(()) => "was put back as it was".to_string(),
            Err(err) => format!(
                "could not be put back ({err}): its old bytes are in {}",
                backup.display()
            ),
        },
        (Some(backup), Commit::InPlace) => match overwrite_in_place(backup, &file.target) {
            Ok(()) => {
                let _ = fs::remove_file(backup);
                "was put back as it was".to_string()
            }
            Err(err) => format!(
                "could not be put back ({err}): its old bytes are in {}",
                backup.display()
            ),
        },
        (None, _) if !file.existed => match fs::remove_file(&file.target) {
            Ok(()) => "was removed again (it did not exist before)".to_string(),
            Err(err) => format!("could not be removed again ({err})"),
        },
        (None, _) => "is unchanged".to_string(),
    }
}

/// Makes a rename durable by syncing the directory, where the platform allows opening one.
/// The file itself is complete either way, so a failure here is not an error.
fn sync_directory(path: &Path) {
    if let Ok(directory) = File::open(directory_of(path)) {
        let _ = directory.sync_all();
    }
}

/// The pid in a temporary file name of ours for the target named `target_name`:
/// `.NAME.PID.N.tmp`, or the `rpl fmt` temporary files of earlier versions, `.NAME.rpl-fmt.PID`.
fn temporary_owner(file_name: &str, target_name: &str) -> Option<u64> {
    let rest = file_name
        .strip_prefix('.')?
        .strip_prefix(target_name)?
        .strip_prefix('.')?;
    let all_digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if let Some(pid) = rest.strip_prefix("rpl-fmt.") {
        return all_digits(pid).then(|| pid.parse().ok()).flatten();
    }
    let body = rest.strip_suffix(".tmp")?;
    let (pid, n) = body.split_once('.')?;
    (all_digits(pid) && all_digits(n))
        .then(|| pid.parse().ok())
        .flatten()
}

/// Removes temporary files that an earlier write of `target` left behind when it was killed:
/// ours by name, of a process that is no longer running, and not written to for a while.
fn remove_stale_temporaries(target: &Path) {
    let Some(target_name) = target.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return;
    };
    let Ok(entries) = fs::read_dir(directory_of(target)) else {
        return;
    };
    let now = SystemTime::now();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = temporary_owner(&name.to_string_lossy(), &target_name) else {
            continue;
        };
        if pid == u64::from(std::process::id()) || process_running(pid) {
            continue;
        }
        let Ok(meta) = entry.metadata() else { continue };
        let old = meta
            .modified()
            .ok()
            .and_then(|modified| now.duration_since(modified).ok())
            .is_some_and(|age| age >= STALE_AGE);
        if meta.is_file() && old {
            let _ = fs::remove_file(entry.path());
        }
    }
}

#[cfg(unix)]
fn process_running(pid: u64) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else {
        return false;
    };
    if pid <= 0 {
        return false;
    }
    // SAFETY: signal 0 sends nothing; it only asks whether the process exists.
    let alive = unsafe { libc::kill(pid, 0) } == 0;
    alive || io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

#[cfg(not(unix))]
fn process_running(_pid: u64) -> bool {
    // Without a way to ask, the age alone decides.
    false
}

#[cfg(all(test, unix))]
#[path = "write_tests.rs"]
mod tests;
