//! The logical-unit I/O statements of V+ (V+ Language Reference Guide, under each name):
//! opening, reading, writing and closing files and TCP connections on a logical unit that
//! `ATTACH (lun, mode) $device` attached ([`super::SystemStmt::Attach`]).

use super::{Expr, Target};

/// Which `FOPEN_` a disk file is opened with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FileAccess {
    /// `FOPENR`: read only; the file must exist.
    Read,
    /// `FOPENW`: read-write; the file must not exist.
    Write,
    /// `FOPENA`: read-write-append; created when missing.
    Append,
    /// `FOPEND`: a directory, read only.
    Directory,
}

impl FileAccess {
    /// The statement keyword.
    pub fn keyword(self) -> &'static str {
        match self {
            FileAccess::Read => "FOPENR",
            FileAccess::Write => "FOPENW",
            FileAccess::Append => "FOPENA",
            FileAccess::Directory => "FOPEND",
        }
    }
}

/// One I/O statement ([`super::StmtKind::Io`]).
#[derive(Debug, Clone, PartialEq)]
pub enum IoStmt {
    /// `FOPEN (lun, mode) attribute_list`: a TCP server (mode 16) or client (mode 0) on a TCP
    /// unit. The attribute list is composed like TYPE output into one string.
    Open {
        lun: Expr,
        mode: Option<Expr>,
        attributes: Vec<Option<Expr>>,
    },
    /// `FOPENR/W/A/D (lun, record_length, mode) file_spec`.
    OpenFile {
        access: FileAccess,
        lun: Expr,
        record_length: Option<Expr>,
        mode: Option<Expr>,
        spec: Expr,
    },
    /// `FCLOSE (lun)`.
    Close { lun: Expr },
    /// `FEMPTY (lun)`: write out the unit's buffered data now.
    Empty { lun: Expr },
    /// `FSEEK (lun, record)`: position a random-access file at a record.
    Seek { lun: Expr, record: Expr },
    /// `FCMND (lun, code) $out, $in`.
    Command {
        lun: Expr,
        code: Expr,
        out: Option<Expr>,
        reply: Option<Target>,
    },
    /// `FDELETE (lun) object`.
    Delete { lun: Expr, object: Expr },
    /// `READ (lun, record, mode) var, ...`. For a TCP server, `record` is a real variable
    /// that receives the client's handle; for a random-access file, the record number.
    Read {
        lun: Expr,
        record: Option<Expr>,
        mode: Option<Expr>,
        targets: Vec<Target>,
    },
    /// `WRITE (lun, record, mode) format_list`: the list is processed like TYPE's. `/N` in
    /// the list is V+'s no-wait specifier (kept as `no_wait`, not among the items).
    Write {
        lun: Expr,
        record: Option<Expr>,
        mode: Option<Expr>,
        items: Vec<Option<Expr>>,
        no_wait: bool,
    },
}
