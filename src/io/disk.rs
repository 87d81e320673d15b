//! The disk: V+ file specifications mapped into one sandbox directory, and the files open on
//! disk units (V+ Language User's Guide, "Disk I/O"; Reference Guide, FOPEN_, READ, WRITE,
//! GETC, FCMND, FDELETE).
//!
//! A specification is `[DISK>|NFS>][unit:]path\name.ext` (`\` or `/` between directories).
//! The device and the unit name are accepted and ignored: every unit is the sandbox. No path
//! leaves it: a `..` component, a leading separator (an absolute path), an empty or
//! control-character component are *File or subdirectory name error* (-514); a symbolic link
//! anywhere on the path, even one pointing back inside, is *Protection error* (-530), and so
//! is writing, appending to, renaming or deleting one of the command's own files (its program
//! modules, robot and cell files, trace, events, I/O record) when the sandbox holds one. The
//! sandbox directory is created on first use.
//!
//! An open file lives in memory: a read opens with the whole file; a write keeps what the
//! program wrote and replaces the file atomically when the file is closed (FCLOSE, DETACH,
//! the program's normal end), so a run that stops in the middle leaves the old file.

use std::path::{Component, Path, PathBuf};

use super::codes;
use crate::ast::FileAccess;

/// The largest file RPL opens or lets a program write (64 MiB): beyond it *Device full*.
pub const MAX_FILE_BYTES: usize = 64 << 20;

/// The sandbox: where disk specifications lead.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Sandbox {
    root: PathBuf,
    /// Files the program may read but not write, append to, rename or delete: the command's
    /// own inputs and outputs (its modules, robot and cell files, trace, events, I/O record).
    protected: Vec<PathBuf>,
}

impl Sandbox {
    /// A sandbox at `root` (created when a file is first opened).
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Sandbox {
            root: root.into(),
            protected: Vec::new(),
        }
    }

    /// The sandbox with `paths` protected from the program's writes.
    pub fn with_protected(mut self, paths: Vec<PathBuf>) -> Self {
        self.protected = paths;
        self
    }

    /// *Protection error* when `path` is one of the protected files (the same file by device
    /// and inode, or by resolved path for one that does not exist yet: the trace is written
    /// under its own name only when the run ends).
    fn guard(&self, path: &Path) -> Result<(), i32> {
        let Some(target) = crate::fsutil::identity_of(path) else {
            return Ok(());
        };
        let hit = self
            .protected
            .iter()
            .any(|p| crate::fsutil::identity_of(p).as_ref() == Some(&target));
        if hit {
            Err(codes::PROTECTION_ERROR)
        } else {
            Ok(())
        }
    }

    /// The sandbox directory.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The host path of `spec`, checked as the module documentation says; the sandbox
    /// directory exists afterwards. Error: a V+ status code.
    pub fn resolve(&self, spec: &str) -> Result<(PathBuf, String), i32> {
        let relative = relative_components(spec)?;
        std::fs::create_dir_all(&self.root).map_err(|_| codes::DEVICE_NOT_READY)?;
        let mut path = self.root.clone();
        for part in &relative {
            path.push(part);
            if let Ok(meta) = std::fs::symlink_metadata(&path)
                && meta.file_type().is_symlink()
            {
                return Err(codes::PROTECTION_ERROR);
            }
        }
        Ok((path, relative.join("/")))
    }
}

/// The directory components of a V+ specification, sandbox-relative; see the module
/// documentation.
pub(crate) fn relative_components(spec: &str) -> Result<Vec<String>, i32> {
    let mut rest = spec.trim();
    for device in ["DISK>", "NFS>"] {
        if rest.len() >= device.len() && rest[..device.len()].eq_ignore_ascii_case(device) {
            rest = &rest[device.len()..];
        }
    }
    if rest.contains('>') {
        // Another physical device (KERMIT>, ...): the spec may name only the disk.
        return Err(codes::NAME_ERROR);
    }
    // A unit name (`A:`, `C:`, an NFS mount name) before the path.
    if let Some(colon) = rest.find(':') {
        let unit = &rest[..colon];
        if unit.is_empty()
            || !unit
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.')
        {
            return Err(codes::NAME_ERROR);
        }
        rest = &rest[colon + 1..];
    }
    if rest.starts_with(['\\', '/']) {
        return Err(codes::NAME_ERROR);
    }
    let mut parts = Vec::new();
    for part in rest.split(['\\', '/']) {
        match part {
            "" => return Err(codes::NAME_ERROR),
            "." => {}
            ".." => return Err(codes::NAME_ERROR),
            _ if part.chars().any(|c| c.is_control() || c == ':') => {
                return Err(codes::NAME_ERROR);
            }
            _ => parts.push(part.to_string()),
        }
    }
    // `Path` agrees that nothing is left that could climb or root it.
    let joined: PathBuf = parts.iter().collect();
    if joined
        .components()
        .any(|c| !matches!(c, Component::Normal(_)))
    {
        return Err(codes::NAME_ERROR);
    }
    Ok(parts)
}

/// What the unit's READs return.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FileRecords {
    /// A file's bytes.
    Bytes,
    /// FOPEND: the directory's records, one per entry.
    Directory(Vec<Vec<u8>>),
}

/// A file open on a disk unit.
#[derive(Debug, Clone)]
pub struct DiskFile {
    /// The host path.
    pub path: PathBuf,
    /// The sandbox-relative name (for STATUS and diagnostics).
    pub name: String,
    pub access: FileAccess,
    /// Fixed record length; 0: variable-length records.
    pub record_length: usize,
    /// Random access (mode bit 2).
    pub random: bool,
    /// The file's content as the program sees it.
    pub content: Vec<u8>,
    /// The next byte to read or write.
    pub position: usize,
    /// Whether the program wrote (the file is replaced on close).
    pub dirty: bool,
    /// FOPEND's records and the next one.
    pub records: FileRecords,
    pub next_record: usize,
    /// GETC returned the Ctrl+Z that marks the end already.
    pub end_reported: bool,
}

/// The result of opening: the file, or a V+ status code.
pub fn open(
    sandbox: &Sandbox,
    access: FileAccess,
    spec: &str,
    record_length: i64,
    mode: i64,
) -> Result<DiskFile, i32> {
    if !(0..=codes::MAX_RECORD as i64).contains(&record_length) {
        return Err(codes::ILLEGAL_RECORD_LENGTH);
    }
    let random = mode & 2 != 0;
    if random && record_length == 0 {
        return Err(codes::ILLEGAL_RECORD_LENGTH);
    }
    let mut file = DiskFile {
        path: PathBuf::new(),
        name: String::new(),
        access,
        record_length: record_length as usize,
        random,
        content: Vec::new(),
        position: 0,
        dirty: false,
        records: FileRecords::Bytes,
        next_record: 0,
        end_reported: false,
    };
    if access == FileAccess::Directory {
        let (directory, pattern) = directory_and_pattern(spec)?;
        let (path, name) = if directory.is_empty() {
            std::fs::create_dir_all(sandbox.root()).map_err(|_| codes::DEVICE_NOT_READY)?;
            (sandbox.root().to_path_buf(), String::new())
        } else {
            sandbox.resolve(&directory)?
        };
        if !path.is_dir() {
            return Err(if path.exists() {
                codes::NOT_A_DIRECTORY
            } else {
                codes::NONEXISTENT_SUBDIRECTORY
            });
        }
        file.records = FileRecords::Directory(directory_records(&path, &pattern)?);
        file.path = path;
        file.name = name;
        return Ok(file);
    }
    let (path, name) = sandbox.resolve(spec)?;
    if let Some(parent) = path.parent()
        && !parent.is_dir()
    {
        return Err(codes::NONEXISTENT_SUBDIRECTORY);
    }
    if path.is_dir() {
        return Err(codes::IS_A_DIRECTORY);
    }
    if access != FileAccess::Read {
        sandbox.guard(&path)?;
    }
    let exists = path.exists();
    match access {
        FileAccess::Read if !exists => return Err(codes::NONEXISTENT_FILE),
        FileAccess::Write if exists => return Err(codes::FILE_EXISTS),
        _ => {}
    }
    if exists {
        let meta = std::fs::metadata(&path).map_err(|_| codes::COMMUNICATION_ERROR)?;
        if meta.len() > MAX_FILE_BYTES as u64 {
            return Err(codes::DEVICE_FULL);
        }
        file.content = std::fs::read(&path).map_err(|err| match err.kind() {
            std::io::ErrorKind::PermissionDenied => codes::PROTECTION_ERROR,
            _ => codes::COMMUNICATION_ERROR,
        })?;
    }
    if access == FileAccess::Append {
        file.position = file.content.len();
    }
    // A new file exists (empty) from FOPENW/FOPENA on, as V+ creates it; its content is
    // written when it is closed.
    file.dirty = !exists;
    file.path = path;
    file.name = name;
    Ok(file)
}

/// FOPEND's specification: the directory and the name template (`*.*` when omitted).
fn directory_and_pattern(spec: &str) -> Result<(String, String), i32> {
    let spec = spec.trim();
    let cut = spec.rfind(['\\', '/', ':', '>']).map_or(0, |at| at + 1);
    let (directory, pattern) = spec.split_at(cut);
    let directory = directory.trim_end_matches(['\\', '/']);
    // A bare device or unit ("DISK>", "A:") is the sandbox's top.
    let directory = match relative_components(directory) {
        Ok(parts) => parts.join("/"),
        Err(_) if directory.ends_with([':', '>']) || directory.is_empty() => String::new(),
        Err(code) => return Err(code),
    };
    let pattern = match pattern {
        "" => "*.*".to_string(),
        p if !p.contains('.') => format!("{p}.*"),
        p => p.to_string(),
    };
    Ok((directory, pattern))
}

/// Whether `text` matches a V+ template part: `*` as a whole or at the end matches any rest,
/// elsewhere any one character (case ignored).
fn template_matches(template: &str, text: &str) -> bool {
    let t: Vec<char> = template.to_ascii_uppercase().chars().collect();
    let s: Vec<char> = text.to_ascii_uppercase().chars().collect();
    let mut i = 0;
    while i < t.len() {
        if t[i] == '*' && i == t.len() - 1 {
            return true;
        }
        match s.get(i) {
            Some(c) if t[i] == '*' || t[i] == *c => i += 1,
            _ => return false,
        }
    }
    i == s.len()
}

/// The directory records of Table 9-4 of the User's Guide: name padded to 8, `.`, extension
/// padded to 3, size in 512-byte sectors right-justified in 8, a space, the attributes
/// padded to 7 (`D` a subdirectory, `R` read-only), then the revision date and time, left
/// blank as V+ leaves them when the system clock was never set (so listings do not depend on
/// the host's clock). Sorted by name.
fn directory_records(path: &Path, pattern: &str) -> Result<Vec<Vec<u8>>, i32> {
    let (name_template, ext_template) = pattern.split_once('.').unwrap_or((pattern, "*"));
    let mut entries = Vec::new();
    let listing = std::fs::read_dir(path).map_err(|_| codes::COMMUNICATION_ERROR)?;
    for entry in listing.flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        if file_name.starts_with('.') {
            continue;
        }
        let Ok(meta) = std::fs::symlink_metadata(entry.path()) else {
            continue;
        };
        let (name, ext) = file_name.split_once('.').unwrap_or((&file_name, ""));
        if !(template_matches(name_template, name) && template_matches(ext_template, ext)) {
            continue;
        }
        let mut attributes = String::new();
        if meta.is_dir() {
            attributes.push('D');
        }
        if meta.permissions().readonly() {
            attributes.push('R');
        }
        let sectors = meta.len().div_ceil(512);
        let record = format!(
            "{name:<8}.{ext:<3}{sectors:>8} {attributes:<7}{:9} {:8}",
            "", ""
        );
        entries.push((file_name.to_ascii_uppercase(), record.into_bytes()));
    }
    entries.sort();
    Ok(entries.into_iter().map(|(_, record)| record).collect())
}

impl DiskFile {
    /// Whether the program may write.
    pub fn writable(&self) -> bool {
        matches!(self.access, FileAccess::Write | FileAccess::Append)
    }

    /// Positions at a 1-based fixed-length record (0: the next one).
    fn seek_record(&mut self, record: i64) -> Result<(), i32> {
        if record == 0 {
            return Ok(());
        }
        if !self.random || !(0..=16_777_216).contains(&record) {
            return Err(codes::ILLEGAL_COMMAND);
        }
        self.position = (record as usize - 1) * self.record_length;
        Ok(())
    }

    /// FSEEK.
    pub fn seek(&mut self, record: i64) -> Result<(), i32> {
        if record <= 0 {
            return Err(codes::ILLEGAL_VALUE);
        }
        self.seek_record(record)
    }

    /// READ: one record without its CR-LF (variable length) or exactly `record_length`
    /// bytes, zero-padded at the end of the file (fixed length). At the end: -504.
    pub fn read_record(&mut self, record: i64) -> Result<Vec<u8>, i32> {
        if let FileRecords::Directory(records) = &self.records {
            let Some(next) = records.get(self.next_record) else {
                return Err(codes::END_OF_FILE);
            };
            self.next_record += 1;
            return Ok(next.clone());
        }
        self.seek_record(record)?;
        let rest = &self.content[self.position.min(self.content.len())..];
        if self.record_length > 0 {
            if rest.is_empty() {
                return Err(codes::END_OF_FILE);
            }
            let take = rest.len().min(self.record_length);
            let mut out = rest[..take].to_vec();
            out.resize(self.record_length, 0);
            self.position += take;
            return Ok(out);
        }
        if rest.is_empty() || rest[0] == codes::CTRL_Z {
            return Err(codes::END_OF_FILE);
        }
        let end = rest
            .iter()
            .position(|&b| b == b'\n' || b == codes::CTRL_Z)
            .unwrap_or(rest.len());
        let mut record = rest[..end].to_vec();
        // The line feed ends the record and is consumed; a Ctrl+Z stays (the end).
        let consumed = if rest.get(end) == Some(&b'\n') {
            end + 1
        } else {
            end
        };
        if record.last() == Some(&b'\r') {
            record.pop();
        }
        self.position += consumed;
        Ok(record)
    }

    /// The size of the last record read including its line end (IOSTAT(lun, 2)).
    pub fn last_record_size(&self, record: &[u8]) -> usize {
        if self.record_length > 0 || matches!(self.records, FileRecords::Directory(_)) {
            record.len()
        } else {
            record.len() + 2
        }
    }

    /// GETC: the next byte, a Ctrl+Z once at the end, then -504.
    pub fn getc(&mut self) -> i32 {
        if let FileRecords::Directory(_) = self.records {
            return codes::ILLEGAL_COMMAND;
        }
        if self.random {
            return codes::ILLEGAL_COMMAND;
        }
        match self.content.get(self.position) {
            Some(&byte) if byte != codes::CTRL_Z => {
                self.position += 1;
                i32::from(byte)
            }
            _ if !self.end_reported => {
                self.end_reported = true;
                i32::from(codes::CTRL_Z)
            }
            _ => codes::END_OF_FILE,
        }
    }

    /// WRITE: `bytes` as one record (fixed length: padded with NULs or cut; variable length:
    /// the caller has appended the CR-LF unless `/S`).
    pub fn write_record(&mut self, record: i64, bytes: &[u8]) -> Result<(), i32> {
        if !self.writable() {
            return Err(codes::ILLEGAL_COMMAND);
        }
        self.seek_record(record)?;
        if self.access == FileAccess::Append && !self.random {
            // Append writes go to the end, wherever reads left the position.
            self.position = self.content.len();
        }
        let mut data = bytes.to_vec();
        if self.record_length > 0 {
            data.resize(self.record_length, 0);
        }
        let end = self.position + data.len();
        if end > MAX_FILE_BYTES {
            return Err(codes::DEVICE_FULL);
        }
        if self.content.len() < end {
            self.content.resize(end, 0);
        }
        self.content[self.position..end].copy_from_slice(&data);
        self.position = end;
        self.dirty = true;
        Ok(())
    }

    /// Writes the file out (atomically) if the program changed it.
    pub fn commit(&mut self) -> Result<(), i32> {
        if !self.dirty {
            return Ok(());
        }
        // The path was checked when the file was opened; check again, so that a link put in
        // its place since is not written through.
        if let Ok(meta) = std::fs::symlink_metadata(&self.path)
            && meta.file_type().is_symlink()
        {
            return Err(codes::PROTECTION_ERROR);
        }
        crate::fsutil::write_atomic(&self.path, &self.content).map_err(|err| match err.kind() {
            std::io::ErrorKind::PermissionDenied => codes::PROTECTION_ERROR,
            _ => codes::COMMUNICATION_ERROR,
        })?;
        self.dirty = false;
        Ok(())
    }
}

/// FDELETE of `spec`.
pub fn delete(sandbox: &Sandbox, spec: &str) -> i32 {
    match sandbox.resolve(spec) {
        Err(code) => code,
        Ok((path, _)) if path.is_dir() => codes::IS_A_DIRECTORY,
        Ok((path, _)) if !path.exists() => codes::NONEXISTENT_FILE,
        Ok((path, _)) if sandbox.guard(&path).is_err() => codes::PROTECTION_ERROR,
        Ok((path, _)) => match std::fs::remove_file(&path) {
            Ok(()) => codes::SUCCESS,
            Err(err) if err.kind() == std::io::ErrorKind::PermissionDenied => {
                codes::PROTECTION_ERROR
            }
            Err(_) => codes::COMMUNICATION_ERROR,
        },
    }
}

/// FCMND on a disk unit: 6 rename (`"new old"`), 14 create a subdirectory, 15 delete one;
/// other codes are *Illegal I/O device command*.
pub fn command(sandbox: &Sandbox, code: i64, out: &str) -> i32 {
    match code {
        6 => {
            let mut words = out.split_whitespace();
            let (Some(new), Some(old), None) = (words.next(), words.next(), words.next()) else {
                return codes::NAME_ERROR;
            };
            // The old name has no directory of its own: it is in the new name's directory.
            if old.contains(['\\', '/', ':', '>']) {
                return codes::NAME_ERROR;
            }
            let (new_path, _) = match sandbox.resolve(new) {
                Ok(resolved) => resolved,
                Err(code) => return code,
            };
            let old_path = new_path.with_file_name(old);
            if std::fs::symlink_metadata(&old_path).is_ok_and(|m| m.file_type().is_symlink()) {
                return codes::PROTECTION_ERROR;
            }
            if !old_path.is_file() {
                return codes::NONEXISTENT_FILE;
            }
            if sandbox.guard(&old_path).is_err() || sandbox.guard(&new_path).is_err() {
                return codes::PROTECTION_ERROR;
            }
            if new_path.exists() {
                return codes::FILE_EXISTS;
            }
            match std::fs::rename(&old_path, &new_path) {
                Ok(()) => codes::SUCCESS,
                Err(_) => codes::COMMUNICATION_ERROR,
            }
        }
        14 => match sandbox.resolve(out) {
            Err(code) => code,
            Ok((path, _)) if path.exists() => codes::FILE_EXISTS,
            Ok((path, _)) => match std::fs::create_dir(&path) {
                Ok(()) => codes::SUCCESS,
                Err(err) if err.kind() == std::io::ErrorKind::NotFound => {
                    codes::NONEXISTENT_SUBDIRECTORY
                }
                Err(_) => codes::COMMUNICATION_ERROR,
            },
        },
        15 => match sandbox.resolve(out) {
            Err(code) => code,
            Ok((path, _)) if !path.is_dir() => codes::NONEXISTENT_SUBDIRECTORY,
            Ok((path, _)) => match std::fs::remove_dir(&path) {
                Ok(()) => codes::SUCCESS,
                Err(_) => codes::DIRECTORY_NOT_EMPTY,
            },
        },
        _ => codes::ILLEGAL_COMMAND,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specifications_stay_inside_the_sandbox() {
        let parts = |s: &str| relative_components(s);
        assert_eq!(parts("data.dat"), Ok(vec!["data.dat".to_string()]));
        assert_eq!(
            parts("DISK>A:logs\\run1.txt"),
            Ok(vec!["logs".to_string(), "run1.txt".to_string()])
        );
        assert_eq!(parts("nfs>share:a/b.c").unwrap().len(), 2);
        assert_eq!(parts("./x.dat"), Ok(vec!["x.dat".to_string()]));
        for escape in [
            "..\\secret.txt",
            "logs/../../x",
            "\\etc\\passwd",
            "/etc/passwd",
            "C:\\windows\\x",
            "a//b",
            "",
            "KERMIT>x.dat",
            "bad\u{1}name",
        ] {
            assert_eq!(parts(escape), Err(codes::NAME_ERROR), "{escape:?}");
        }
    }

    #[test]
    fn templates_follow_fopend() {
        assert!(template_matches("*", "anything"));
        assert!(template_matches("DA*", "data"));
        assert!(template_matches("D*TA", "DATA"));
        assert!(!template_matches("D*TA", "DXXTA"));
        assert!(template_matches("", ""));
        assert!(!template_matches("dat", "data"));
    }

    fn file(content: &[u8], record_length: usize) -> DiskFile {
        DiskFile {
            path: PathBuf::new(),
            name: String::new(),
            access: FileAccess::Read,
            record_length,
            random: false,
            content: content.to_vec(),
            position: 0,
            dirty: false,
            records: FileRecords::Bytes,
            next_record: 0,
            end_reported: false,
        }
    }

    #[test]
    fn variable_length_records_end_at_line_feeds_and_ctrl_z() {
        let mut f = file(b"Line 1\r\nLine 2\nlast\x1atrailing", 0);
        assert_eq!(f.read_record(0), Ok(b"Line 1".to_vec()));
        assert_eq!(f.read_record(0), Ok(b"Line 2".to_vec()));
        assert_eq!(f.read_record(0), Ok(b"last".to_vec()));
        assert_eq!(f.read_record(0), Err(codes::END_OF_FILE));
        let mut g = file(b"ab\r\n", 0);
        assert_eq!(g.getc(), i32::from(b'a'));
        assert_eq!(g.getc(), i32::from(b'b'));
        assert_eq!(g.getc(), 13);
        assert_eq!(g.getc(), 10);
        assert_eq!(g.getc(), 26);
        assert_eq!(g.getc(), codes::END_OF_FILE);
    }

    #[test]
    fn fixed_length_records_are_padded_and_random_access_seeks() {
        let mut f = file(b"abcdefgh", 3);
        assert_eq!(f.read_record(0), Ok(b"abc".to_vec()));
        assert_eq!(f.read_record(0), Ok(b"def".to_vec()));
        assert_eq!(f.read_record(0), Ok(b"gh\0".to_vec()));
        assert_eq!(f.read_record(0), Err(codes::END_OF_FILE));
        f.random = true;
        // byte_position = 1 + (record - 1) * length (UG, Random-Access Files).
        assert_eq!(f.read_record(2), Ok(b"def".to_vec()));
        assert_eq!(f.read_record(1), Ok(b"abc".to_vec()));
        f.access = FileAccess::Append;
        f.write_record(4, b"xy").unwrap();
        assert_eq!(f.content, b"abcdefgh\0xy\0");
    }
}
