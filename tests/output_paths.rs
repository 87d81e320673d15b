//! Output paths of every command that writes (issue 22): an output equal to an input or to
//! another output is refused before anything runs; read-only outputs are refused; symbolic
//! links are followed; permissions and hard links are kept; FIFOs are written through; golden
//! pairs are replaced together; stale temporary files are removed.
//!
//! No test here writes to a device node: RPL's old code replaced `/dev/null` by a regular file
//! when run as root, so devices are exercised through a FIFO made in a scratch directory, with
//! a reader thread whose wait is bounded, and through the unit tests of `rpl::fsutil`.

#![cfg(unix)]

use std::fs;
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::mpsc;
use std::time::Duration;

fn rpl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("the rpl binary runs")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// A fresh scratch directory for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-output-paths-{}-{test}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

const PROGRAM: &str = ".PROGRAM p()\n    TYPE \"ran\"\n    MOVE #PPOINT(10, 0, 0, 0, 0, 0)\n.END\n";

fn program_in(dir: &Path) -> PathBuf {
    let path = dir.join("p.rpl");
    fs::write(&path, PROGRAM).unwrap();
    path
}

#[test]
fn a_trace_onto_the_program_is_refused_before_the_run() {
    let dir = scratch("trace-onto-program");
    let program = program_in(&dir);
    let out = rpl(&["run", s(&program), "--trace", s(&program)]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("rpl::file::same_file"),
        "{}",
        stderr(&out)
    );
    // Nothing ran: no TYPE output, no summary.
    assert!(!stdout(&out).contains("ran"), "{}", stdout(&out));
    assert_eq!(fs::read_to_string(&program).unwrap(), PROGRAM);
}

/// With several modules every one of them is an input: a trace onto the second is refused.
#[test]
fn a_trace_onto_any_loaded_module_is_refused() {
    let dir = scratch("trace-onto-module");
    let program = program_in(&dir);
    let library = dir.join("lib.rpl");
    let text = ".PROGRAM helper()\n    TYPE \"helped\"\n.END\n";
    fs::write(&library, text).unwrap();
    let out = rpl(&["run", s(&program), s(&library), "--trace", s(&library)]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("rpl::file::same_file"),
        "{}",
        stderr(&out)
    );
    assert!(!stdout(&out).contains("ran"), "{}", stdout(&out));
    assert_eq!(fs::read_to_string(&library).unwrap(), text);
}

#[test]
fn the_same_file_for_trace_and_events_is_refused() {
    let dir = scratch("trace-and-events");
    let program = program_in(&dir);
    let both = dir.join("out.txt");
    // Spelled differently: the comparison is after resolving the path.
    let other_spelling = dir.join(".").join("out.txt");
    let out = rpl(&[
        "run",
        s(&program),
        "--trace",
        s(&both),
        "--events",
        s(&other_spelling),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("rpl::file::same_file"),
        "{}",
        stderr(&out)
    );
    assert!(!both.exists());
}

#[test]
fn a_trace_through_a_link_to_the_robot_file_is_refused() {
    let dir = scratch("link-to-robot");
    let program = program_in(&dir);
    let robot = dir.join("arm.robot.toml");
    let builtin = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/puma560.toml");
    fs::copy(builtin, &robot).unwrap();
    let link = dir.join("trace.csv");
    std::os::unix::fs::symlink(&robot, &link).unwrap();
    let before = fs::read(&robot).unwrap();
    let out = rpl(&[
        "run",
        s(&program),
        "--robot",
        s(&robot),
        "--trace",
        s(&link),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("rpl::file::same_file"),
        "{}",
        stderr(&out)
    );
    assert_eq!(fs::read(&robot).unwrap(), before);
}

#[test]
fn plot_refuses_to_write_over_its_trace() {
    let dir = scratch("plot-over-input");
    let program = program_in(&dir);
    let trace = dir.join("t.csv");
    let out = rpl(&["run", s(&program), "--trace", s(&trace)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let before = fs::read(&trace).unwrap();
    // `-o` names a link to the trace: writing it would replace the trace with the picture.
    let picture = dir.join("t.svg");
    std::os::unix::fs::symlink(&trace, &picture).unwrap();
    let out = rpl(&["plot", s(&trace), "-o", s(&picture)]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("rpl::file::same_file"),
        "{}",
        stderr(&out)
    );
    assert_eq!(fs::read(&trace).unwrap(), before);
}

#[test]
fn a_read_only_output_is_refused_and_kept() {
    let dir = scratch("read-only");
    let program = program_in(&dir);
    let trace = dir.join("t.csv");
    fs::write(&trace, "keep me\n").unwrap();
    fs::set_permissions(&trace, fs::Permissions::from_mode(0o444)).unwrap();
    let out = rpl(&["run", s(&program), "--trace", s(&trace)]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("rpl::file::read_only"),
        "{}",
        stderr(&out)
    );
    assert!(
        !stdout(&out).contains("ran"),
        "refused before the run: {}",
        stdout(&out)
    );
    assert_eq!(fs::read_to_string(&trace).unwrap(), "keep me\n");
}

#[test]
fn a_missing_output_directory_is_refused_before_the_run() {
    let dir = scratch("missing-dir");
    let program = program_in(&dir);
    let trace = dir.join("no").join("such").join("t.csv");
    let out = rpl(&["run", s(&program), "--trace", s(&trace)]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("rpl::file::no_directory"),
        "{}",
        stderr(&out)
    );
    assert!(!stdout(&out).contains("ran"), "{}", stdout(&out));
}

#[test]
fn a_symlinked_output_writes_its_target_and_stays_a_link() {
    let dir = scratch("symlink");
    let program = program_in(&dir);
    let real = dir.join("real.csv");
    fs::write(&real, "old\n").unwrap();
    fs::set_permissions(&real, fs::Permissions::from_mode(0o640)).unwrap();
    let link = dir.join("link.csv");
    std::os::unix::fs::symlink("real.csv", &link).unwrap();
    let out = rpl(&["run", s(&program), "--trace", s(&link)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    let text = fs::read_to_string(&real).unwrap();
    assert!(text.starts_with("t,j1,"), "{text}");
    // The target kept its permissions.
    let mode = fs::metadata(&real).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640);
}

#[test]
fn a_dangling_symlink_output_creates_its_target() {
    let dir = scratch("dangling");
    let program = program_in(&dir);
    let link = dir.join("link.csv");
    std::os::unix::fs::symlink("made.csv", &link).unwrap();
    let out = rpl(&["run", s(&program), "--events", s(&link)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(dir.join("made.csv").is_file());
}

#[test]
fn fmt_keeps_hard_links() {
    let dir = scratch("hard-links");
    let first = dir.join("a.rpl");
    let second = dir.join("b.rpl");
    fs::write(&first, ".program a()\ntype   \"x\"\n.end\n").unwrap();
    fs::hard_link(&first, &second).unwrap();
    let inode = fs::metadata(&first).unwrap().ino();
    let out = rpl(&["fmt", s(&first)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let formatted = fs::read_to_string(&first).unwrap();
    assert!(formatted.starts_with(".PROGRAM a()"), "{formatted}");
    // Both names are still one file, and both show the new text.
    assert_eq!(fs::metadata(&first).unwrap().ino(), inode);
    assert_eq!(fs::metadata(&second).unwrap().ino(), inode);
    assert_eq!(fs::read_to_string(&second).unwrap(), formatted);
    // No backup or temporary file is left behind.
    let names: Vec<String> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn a_stale_temporary_file_is_removed_on_the_next_write() {
    let dir = scratch("stale");
    let program = program_in(&dir);
    let trace = dir.join("t.csv");
    // What a killed writer leaves: `.NAME.PID.N.tmp` of a process that no longer runs (no
    // pid reaches 99999999: Linux's pid_max is at most 2^22), written a while ago.
    let stale = dir.join(".t.csv.99999999.0.tmp");
    fs::write(&stale, "half a trace").unwrap();
    let old = std::time::SystemTime::now() - Duration::from_secs(3600);
    fs::File::options()
        .write(true)
        .open(&stale)
        .unwrap()
        .set_modified(old)
        .unwrap();
    // Files that are not ours, or belong to a running process, are left alone.
    let running = dir.join(format!(".t.csv.{}.0.tmp", std::process::id()));
    fs::write(&running, "in flight").unwrap();
    let unrelated = dir.join(".t.csv.backup");
    fs::write(&unrelated, "mine").unwrap();
    let out = rpl(&["run", s(&program), "--trace", s(&trace)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(!stale.exists(), "the stale temporary file is still there");
    assert!(running.exists());
    assert!(unrelated.exists());
    assert!(trace.is_file());
}

#[test]
fn store_removes_a_stale_temporary_file_of_a_killed_store() {
    let dir = scratch("stale-store");
    let target = dir.join("saved.v2");
    let stale = dir.join(".saved.v2.99999999.3.tmp");
    fs::write(&stale, "x".repeat(1000)).unwrap();
    let old = std::time::SystemTime::now() - Duration::from_secs(3600);
    fs::File::options()
        .write(true)
        .open(&stale)
        .unwrap()
        .set_modified(old)
        .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .arg("repl")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    let script = format!("x = 5\nSTORE {}\n", target.display());
    child
        .stdin
        .take()
        .unwrap()
        .write_all(script.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stdout(&out));
    assert!(fs::read_to_string(&target).unwrap().contains("x"));
    assert!(!stale.exists());
}

/// The monitor's robot and cell files are its inputs: STORE refuses to write over them (by
/// any spelling), keeps them as they were and the session goes on; storing back into the
/// module it LOADed is what STORE is for.
#[test]
fn store_refuses_the_sessions_robot_and_cell_files() {
    let dir = scratch("store-inputs");
    let robot = dir.join("arm.toml");
    let robot_text =
        fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/puma560.toml")).unwrap();
    fs::write(&robot, &robot_text).unwrap();
    let program = program_in(&dir);
    let cell = dir.join("p.cell.toml");
    let cell_text = "name = \"bench\"\n";
    fs::write(&cell, cell_text).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(["repl", "--robot", s(&robot), s(&program)])
        .current_dir(&dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(b"STORE arm.toml\nSTORE ./p.cell.toml\nSTORE p.rpl\n")
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let transcript = stdout(&out);
    assert_eq!(out.status.code(), Some(1), "{transcript}");
    assert_eq!(
        transcript.matches("rpl::file::same_file").count(),
        2,
        "{transcript}"
    );
    assert!(transcript.contains("the robot file"), "{transcript}");
    assert!(transcript.contains("the cell file"), "{transcript}");
    assert_eq!(fs::read_to_string(&robot).unwrap(), robot_text);
    assert_eq!(fs::read_to_string(&cell).unwrap(), cell_text);
    assert!(transcript.contains("Stored 1 program"), "{transcript}");
    assert!(
        fs::read_to_string(&program)
            .unwrap()
            .starts_with(".PROGRAM p()")
    );
}

/// Reads a FIFO on a thread: the bytes arrive on the channel when the writer closes it.
fn fifo_reader(path: &Path) -> mpsc::Receiver<Vec<u8>> {
    let (send, receive) = mpsc::channel();
    let path = path.to_path_buf();
    std::thread::spawn(move || {
        let bytes = fs::read(&path).unwrap_or_default();
        let _ = send.send(bytes);
    });
    receive
}

fn make_fifo(path: &Path) {
    let status = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(status.success());
}

#[test]
fn a_fifo_output_is_written_through_and_stays_a_fifo() {
    let dir = scratch("fifo");
    let program = program_in(&dir);
    let fifo = dir.join("trace.fifo");
    make_fifo(&fifo);
    let received = fifo_reader(&fifo);
    let out = rpl(&["run", s(&program), "--trace", s(&fifo)]);
    // Bounded wait: if RPL never opened the FIFO, the reader still waits; it is left behind
    // and the test fails.
    let bytes = received.recv_timeout(Duration::from_secs(30));
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let bytes = bytes.expect("the FIFO's reader got the trace");
    let text = String::from_utf8(bytes).unwrap();
    assert!(text.starts_with("t,j1,"), "{text}");
    assert!(
        fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo_like()
    );
}

/// `rpl fmt` rewrites a file in place: a FIFO is refused before it is opened (reading it would
/// wait for a writer, and writing the result back would wait for a reader), and it stays a
/// FIFO. `--check` writes nothing, so it may read one.
#[test]
fn fmt_refuses_to_rewrite_a_fifo() {
    let dir = scratch("fmt-fifo");
    let fifo = dir.join("module.rpl");
    make_fifo(&fifo);
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(["fmt", s(&fifo)])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Bounded wait: a command that opened the FIFO would block; it is killed and the test
    // fails.
    let started = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() && started.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(20));
    }
    if child.try_wait().unwrap().is_none() {
        let _ = child.kill();
        let _ = child.wait();
        panic!("rpl fmt waited on the FIFO");
    }
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("rpl::file::not_rewritable"),
        "{}",
        stderr(&out)
    );
    assert!(
        fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo_like()
    );

    // --check reads what a writer puts in the FIFO and shows the changes.
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || fs::write(&fifo, ".PROGRAM p()\nx=1\n.END\n"))
    };
    let out = rpl(&["fmt", "--check", s(&fifo)]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stdout(&out).contains("+    x = 1"), "{}", stdout(&out));
    writer.join().unwrap().unwrap();
}

/// `FileType::is_fifo` through the unix extension trait, named for the assertion above.
trait FifoLike {
    fn is_fifo_like(&self) -> bool;
}

impl FifoLike for fs::FileType {
    fn is_fifo_like(&self) -> bool {
        use std::os::unix::fs::FileTypeExt;
        self.is_fifo()
    }
}

#[test]
fn a_trace_on_stdout_moves_the_run_output_to_stderr() {
    let dir = scratch("stdout");
    let program = program_in(&dir);
    let out = rpl(&["run", s(&program), "--trace", "-"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.starts_with("t,j1,"), "{text}");
    assert!(!text.contains("ran"), "{text}");
    assert!(stderr(&out).contains("ran"), "{}", stderr(&out));
    assert!(stderr(&out).contains("finished:"), "{}", stderr(&out));
}

#[test]
fn trace_and_events_both_on_stdout_are_refused() {
    let dir = scratch("stdout-twice");
    let program = program_in(&dir);
    let out = rpl(&["run", s(&program), "--trace", "-", "--events", "-"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("rpl::file::same_file"),
        "{}",
        stderr(&out)
    );
}

/// A golden pair is replaced together or not at all: when the events golden cannot be
/// written, the trace golden keeps its old bytes.
#[test]
fn bless_writes_both_golden_files_or_neither() {
    let dir = scratch("bless-pair");
    let program = dir.join("io.rpl");
    fs::write(
        &program,
        ".PROGRAM io()\n    SIGNAL 1\n    MOVE #PPOINT(10, 0, 0, 0, 0, 0)\n.END\n",
    )
    .unwrap();
    let golden = dir.join("io.golden.csv");
    fs::write(&golden, "t,j1\n0,0\n").unwrap();
    // Something that is not a file where the events golden goes.
    fs::create_dir(dir.join("io.golden.jsonl")).unwrap();
    let out = rpl(&["test", s(&dir), "--bless"]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}{}",
        stdout(&out),
        stderr(&out)
    );
    assert_eq!(fs::read_to_string(&golden).unwrap(), "t,j1\n0,0\n");
    let report = format!("{}{}", stdout(&out), stderr(&out));
    assert!(report.contains("rpl::file::directory"), "{report}");
}

#[test]
fn dev_stdout_is_standard_output() {
    let dir = scratch("dev-stdout");
    let program = program_in(&dir);
    let out = rpl(&["run", s(&program), "--trace", "/dev/stdout"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stdout(&out).starts_with("t,j1,"), "{}", stdout(&out));
    assert!(stderr(&out).contains("finished:"), "{}", stderr(&out));
}

/// `--trace /dev/stderr 2> log`: the trace goes into the log the shell opened (appended after
/// what the run wrote there), which stays the same file.
#[test]
fn a_file_behind_dev_stderr_is_written_through_not_replaced() {
    let dir = scratch("dev-stderr");
    let program = program_in(&dir);
    let log = dir.join("log.txt");
    let file = fs::File::create(&log).unwrap();
    let inode = file.metadata().unwrap().ino();
    let status = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(["run", s(&program), "--events", "/dev/stderr"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(file)
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0));
    assert_eq!(fs::metadata(&log).unwrap().ino(), inode);
    let text = fs::read_to_string(&log).unwrap();
    assert!(text.contains("\"kind\":\"type\""), "{text}");
}

/// `--record-io` is an output like `--trace`: onto the program, onto the trace (spelled
/// differently) or read-only, it is refused before the run, exit status 2, nothing written.
#[test]
fn an_io_record_is_checked_with_the_other_outputs() {
    let dir = scratch("record-io");
    let program = program_in(&dir);
    let trace = dir.join("t.csv");
    let trace_again = dir.join(".").join("t.csv");
    for extra in [
        vec!["--record-io", s(&program)],
        vec!["--record-io", s(&trace), "--trace", s(&trace_again)],
    ] {
        let mut args = vec!["run", s(&program)];
        args.extend(extra);
        let out = rpl(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains("rpl::file::same_file"),
            "{}",
            stderr(&out)
        );
        assert!(stderr(&out).contains("the I/O record"), "{}", stderr(&out));
        assert!(!stdout(&out).contains("ran"), "{}", stdout(&out));
        assert_eq!(fs::read_to_string(&program).unwrap(), PROGRAM);
        assert!(!trace.exists());
    }
    let record = dir.join("r.jsonl");
    fs::write(&record, "keep me\n").unwrap();
    fs::set_permissions(&record, fs::Permissions::from_mode(0o444)).unwrap();
    let out = rpl(&["run", s(&program), "--record-io", s(&record)]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("rpl::file::read_only"),
        "{}",
        stderr(&out)
    );
    assert!(!stdout(&out).contains("ran"), "{}", stdout(&out));
    assert_eq!(fs::read_to_string(&record).unwrap(), "keep me\n");
}

/// `--replay-io`'s record is an input: a trace onto it is refused, and it is read as every
/// input is (a byte order mark at its start is not part of its first line).
#[test]
fn a_replayed_record_is_an_input() {
    let dir = scratch("replay-io");
    let program = program_in(&dir);
    let record = dir.join("r.jsonl");
    let out = rpl(&["run", s(&program), "--record-io", s(&record)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let recorded = fs::read_to_string(&record).unwrap();
    assert!(recorded.starts_with("{\"rpl_io\":1"), "{recorded}");
    let out = rpl(&[
        "run",
        s(&program),
        "--replay-io",
        s(&record),
        "--trace",
        s(&record),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("rpl::file::same_file"),
        "{}",
        stderr(&out)
    );
    assert_eq!(fs::read_to_string(&record).unwrap(), recorded);
    let with_bom = dir.join("bom.jsonl");
    fs::write(&with_bom, format!("\u{feff}{recorded}")).unwrap();
    let trace = dir.join("t.csv");
    let out = rpl(&[
        "run",
        s(&program),
        "--replay-io",
        s(&with_bom),
        "--trace",
        s(&trace),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stdout(&out).contains("ran"), "{}", stdout(&out));
}
