//! Unit tests of the output module. Device nodes are only written after the test has checked
//! that the path resolves to `Destination::Through` (the old code replaced `/dev/null` with a
//! regular file when run as root); everything else happens in a scratch directory.

use std::fs;
use std::os::unix::fs::{FileTypeExt, MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use super::*;
use crate::fsutil::{InputFile, OutputFile, check_outputs};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-fsutil-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn make_fifo(path: &Path) {
    use std::os::unix::ffi::OsStrExt;
    let c_path = std::ffi::CString::new(path.as_os_str().as_bytes()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c_path.as_ptr(), 0o600) }, 0);
}

#[test]
fn dev_null_resolves_to_a_device_written_through() {
    let output = OutputFile::new("trace", "/dev/null");
    assert!(
        matches!(resolve(&output), Ok(Destination::Through(_))),
        "{:?}",
        resolve(&output)
    );
}

#[test]
fn writing_dev_null_leaves_it_a_character_device() {
    let output = OutputFile::new("trace", "/dev/null");
    // Only through the write-through path, checked first.
    assert!(matches!(resolve(&output), Ok(Destination::Through(_))));
    write(&output, b"t,j1\n0,0\n").unwrap();
    let meta = fs::symlink_metadata("/dev/null").unwrap();
    assert!(meta.file_type().is_char_device());
}

#[test]
fn a_full_device_is_a_write_error_not_a_replacement() {
    let path = Path::new("/dev/full");
    if !path.exists() {
        return;
    }
    let output = OutputFile::new("trace", path);
    assert!(matches!(resolve(&output), Ok(Destination::Through(_))));
    let err = write(&output, &[b'x'; 10_000]).unwrap_err();
    assert!(matches!(err, FileError::WriteFailed { .. }), "{err:?}");
    assert!(
        fs::symlink_metadata(path)
            .unwrap()
            .file_type()
            .is_char_device()
    );
}

#[test]
fn block_devices_and_directories_are_refused() {
    let dir = scratch("kinds");
    let err = resolve(&OutputFile::new("trace", &dir)).unwrap_err();
    assert!(matches!(err, FileError::Directory { .. }), "{err:?}");
    // Any block device the machine has (resolution only: nothing is written).
    let block = fs::read_dir("/dev").ok().and_then(|entries| {
        entries
            .flatten()
            .map(|e| e.path())
            .find(|p| fs::metadata(p).is_ok_and(|m| m.file_type().is_block_device()))
    });
    if let Some(block) = block {
        let err = resolve(&OutputFile::new("trace", &block)).unwrap_err();
        assert!(matches!(err, FileError::UnsupportedKind { .. }), "{err:?}");
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn the_rename_never_replaces_a_fifo() {
    let dir = scratch("rename-guard");
    let fifo = dir.join("f");
    make_fifo(&fifo);
    let temp = dir.join("temp");
    fs::write(&temp, "x").unwrap();
    assert!(rename_file(&temp, &fifo).is_err());
    assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_regular_file_is_replaced_and_keeps_its_permissions() {
    let dir = scratch("replace");
    let path = dir.join("t.csv");
    fs::write(&path, "old").unwrap();
    fs::set_permissions(&path, fs::Permissions::from_mode(0o640)).unwrap();
    write(&OutputFile::new("trace", &path), b"new").unwrap();
    assert_eq!(fs::read_to_string(&path).unwrap(), "new");
    assert_eq!(
        fs::metadata(&path).unwrap().permissions().mode() & 0o777,
        0o640
    );
    assert_eq!(names_in(&dir), ["t.csv"]);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_read_only_file_is_refused_even_for_root() {
    let dir = scratch("read-only");
    let path = dir.join("t.csv");
    fs::write(&path, "old").unwrap();
    fs::set_permissions(&path, fs::Permissions::from_mode(0o444)).unwrap();
    let err = write(&OutputFile::new("trace", &path), b"new").unwrap_err();
    assert!(matches!(err, FileError::ReadOnly { .. }), "{err:?}");
    assert_eq!(fs::read_to_string(&path).unwrap(), "old");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_file_with_several_links_is_rewritten_in_place() {
    let dir = scratch("links");
    let first = dir.join("a");
    let second = dir.join("b");
    fs::write(&first, "old").unwrap();
    fs::hard_link(&first, &second).unwrap();
    let inode = fs::metadata(&first).unwrap().ino();
    write(&OutputFile::new("module", &second), b"new, longer").unwrap();
    assert_eq!(fs::read_to_string(&first).unwrap(), "new, longer");
    assert_eq!(fs::metadata(&first).unwrap().ino(), inode);
    assert_eq!(fs::metadata(&second).unwrap().ino(), inode);
    assert_eq!(names_in(&dir), ["a", "b"]);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn temporary_names_are_recognised_exactly() {
    assert_eq!(temporary_owner(".t.csv.123.4.tmp", "t.csv"), Some(123));
    assert_eq!(temporary_owner(".p.rpl.rpl-fmt.77", "p.rpl"), Some(77));
    assert_eq!(temporary_owner(".t.csv.123.4.tmp", "t.cs"), None);
    assert_eq!(temporary_owner(".t.csv.12x.4.tmp", "t.csv"), None);
    assert_eq!(temporary_owner(".t.csv.123.tmp", "t.csv"), None);
    assert_eq!(temporary_owner("t.csv.123.4.tmp", "t.csv"), None);
    assert_eq!(temporary_owner(".t.csv.1.2.rpl-backup", "t.csv"), None);
}

fn age(path: &Path, seconds: u64) {
    let when = SystemTime::now() - Duration::from_secs(seconds);
    fs::File::options()
        .write(true)
        .open(path)
        .unwrap()
        .set_modified(when)
        .unwrap();
}

#[test]
fn only_old_temporaries_of_finished_processes_are_removed() {
    let dir = scratch("stale");
    let target = dir.join("t.csv");
    let dead_old = dir.join(".t.csv.99999999.1.tmp");
    let dead_fresh = dir.join(".t.csv.99999999.2.tmp");
    let alive_old = dir.join(format!(".t.csv.{}.3.tmp", std::process::id()));
    let other_target = dir.join(".u.csv.99999999.1.tmp");
    for path in [&dead_old, &dead_fresh, &alive_old, &other_target] {
        fs::write(path, "x").unwrap();
    }
    for path in [&dead_old, &alive_old, &other_target] {
        age(path, 3600);
    }
    remove_stale_temporaries(&target);
    assert!(!dead_old.exists());
    assert!(dead_fresh.exists());
    assert!(alive_old.exists());
    assert!(other_target.exists());
    let _ = fs::remove_dir_all(&dir);
}

/// The pair is replaced together: when the second rename fails, the first file gets its old
/// bytes back, a file that did not exist is removed again, and nothing is left behind.
#[test]
fn a_failed_commit_puts_back_the_files_already_committed() {
    let dir = scratch("together");
    let old_file = dir.join("a.csv");
    fs::write(&old_file, "old a").unwrap();
    let new_file = dir.join("b.jsonl");
    let third = dir.join("c.csv");
    fs::write(&third, "old c").unwrap();
    let outputs = [
        OutputFile::new("golden trace", &old_file),
        OutputFile::new("golden events", &new_file),
        OutputFile::new("third", &third),
    ];
    let mut prepared = Vec::new();
    for (output, bytes) in outputs.iter().zip(["new a", "new b", "new c"]) {
        let (path, existing) = match resolve(output).unwrap() {
            Destination::Regular { path, existing } => (path, existing),
            other => panic!("{other:?}"),
        };
        prepared.push(
            prepare(
                output,
                &path,
                existing.as_ref(),
                |out| out.write_all(bytes.as_bytes()),
                true,
            )
            .unwrap(),
        );
    }
    let mut calls = 0;
    let mut rename = |from: &Path, to: &Path| {
        calls += 1;
        if calls == 3 {
            Err(std::io::Error::other("injected failure"))
        } else {
            rename_file(from, to)
        }
    };
    let mut committed = Vec::new();
    let err = commit_all(prepared, &mut committed, &mut rename).unwrap_err();
    let text = format!("{err}");
    assert!(text.contains("injected failure"), "{text}");
    assert_eq!(fs::read_to_string(&old_file).unwrap(), "old a");
    assert!(!new_file.exists());
    assert_eq!(fs::read_to_string(&third).unwrap(), "old c");
    assert_eq!(names_in(&dir), ["a.csv", "c.csv"]);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn write_together_writes_every_file() {
    let dir = scratch("together-ok");
    let a = OutputFile::new("golden trace", dir.join("a.csv"));
    let b = OutputFile::new("golden events", dir.join("a.jsonl"));
    fs::write(&a.path, "old").unwrap();
    write_together(&[(&a, b"trace".as_slice()), (&b, b"events".as_slice())]).unwrap();
    assert_eq!(fs::read_to_string(&a.path).unwrap(), "trace");
    assert_eq!(fs::read_to_string(&b.path).unwrap(), "events");
    assert_eq!(names_in(&dir), ["a.csv", "a.jsonl"]);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn outputs_that_are_inputs_or_each_other_are_refused_and_devices_may_be_shared() {
    let dir = scratch("identity");
    let program = dir.join("p.rpl");
    fs::write(&program, "x").unwrap();
    let input = [InputFile::new("program", &program)];
    let same = OutputFile::new("trace", dir.join("sub/../p.rpl"));
    fs::create_dir(dir.join("sub")).unwrap();
    let err = check_outputs(&input, std::slice::from_ref(&same)).unwrap_err();
    assert!(matches!(err, FileError::SameFile { .. }), "{err:?}");
    // Two outputs that do not exist yet, spelled differently.
    let first = OutputFile::new("trace", dir.join("new.csv"));
    let second = OutputFile::new("events", dir.join("./new.csv"));
    let err = check_outputs(&input, &[first.clone(), second]).unwrap_err();
    assert!(matches!(err, FileError::SameFile { .. }), "{err:?}");
    // Standard output twice.
    let err = check_outputs(
        &[],
        &[
            OutputFile::or_stdout("trace", "-"),
            OutputFile::or_stdout("events", "-"),
        ],
    )
    .unwrap_err();
    assert!(matches!(err, FileError::SameFile { .. }), "{err:?}");
    // /dev/null for both is fine (identity only: nothing is written here).
    check_outputs(
        &input,
        &[
            OutputFile::new("trace", "/dev/null"),
            OutputFile::new("events", "/dev/null"),
        ],
    )
    .unwrap();
    check_outputs(&input, &[first]).unwrap();
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_directory_is_refused() {
    let dir = scratch("no-dir");
    let err = resolve(&OutputFile::new("trace", dir.join("none/t.csv"))).unwrap_err();
    assert!(matches!(err, FileError::NoDirectory { .. }), "{err:?}");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn names_of_open_files_are_written_through_and_stdout_names_are_stdout() {
    for path in ["/dev/stderr", "/dev/fd/2", "/proc/self/fd/2", "/dev/stdout"] {
        let output = OutputFile::new("trace", path);
        assert!(
            matches!(resolve(&output), Ok(Destination::Through(_))),
            "{path}: {:?}",
            resolve(&output)
        );
    }
    for path in ["-", "/dev/stdout", "/dev/fd/1", "/proc/self/fd/1"] {
        assert!(OutputFile::or_stdout("trace", path).is_stdout(), "{path}");
        assert!(!OutputFile::new("trace", path).is_stdout(), "{path}");
    }
    assert!(!OutputFile::or_stdout("trace", "/dev/fd/2").is_stdout());
}
