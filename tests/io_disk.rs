//! Disk I/O through the interpreter: the V+ programs of `tests/vplus/io/` run with a fresh
//! sandbox each and print what the comments `; expect: text` say, in order (the convention of
//! `tests/run_programs.rs`). Then what the sandbox holds afterwards: files written on close
//! only, nothing outside it, and a replay that touches no file.

use std::path::{Path, PathBuf};

use rpl::interp::{BufferHost, EngineOptions, RunOutcome, Value, load};
use rpl::io::{IoOptions, IoSystem};
use rpl::robot::load_robot;

fn program(name: &str) -> (String, PathBuf) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/vplus/io")
        .join(name);
    (std::fs::read_to_string(&path).expect("the program"), path)
}

fn expected_lines(source: &str) -> Vec<String> {
    source
        .lines()
        .filter_map(|line| {
            let at = line.find("; expect:")?;
            let text = &line[at + "; expect:".len()..];
            Some(text.strip_prefix(' ').unwrap_or(text).to_string())
        })
        .collect()
}

fn sandbox(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-io-disk-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `name` with `options` (its disk already set); the TYPE lines and the outcome.
fn run(
    name: &str,
    options: IoOptions,
    args: Vec<Value>,
) -> (Vec<String>, RunOutcome, Option<Vec<u8>>) {
    let (source, _) = program(name);
    let robot = load_robot("puma560").unwrap();
    let (mut engine, _) = load(&source, name, robot, EngineOptions::default())
        .unwrap_or_else(|parse| panic!("{name}: {:?}", parse.diagnostics));
    engine.set_io(IoSystem::new(options));
    let mut host = BufferHost::default();
    engine.start(None, args).unwrap();
    let outcome = engine.run_to_end(&mut host, 1_000_000);
    (host.lines, outcome, engine.io_record())
}

fn check_program(name: &str, disk: &Path) {
    let (source, _) = program(name);
    let options = IoOptions {
        disk: disk.join("disk"),
        ..IoOptions::default()
    };
    let (lines, outcome, _) = run(name, options, Vec::new());
    assert!(
        matches!(outcome, RunOutcome::Finished(_)),
        "{name}: {outcome:?}\n{lines:#?}"
    );
    assert_eq!(lines, expected_lines(&source), "{name}");
}

#[test]
fn records_status_codes_and_bytes() {
    let dir = sandbox("records");
    check_program("disk_records.v2", &dir);
    // What the program wrote, CR-LF record ends included.
    let bytes = std::fs::read(dir.join("disk/data.tst")).unwrap();
    assert_eq!(
        bytes,
        b"Line 1\r\nLine 2\r\nLine 3\r\nhalf and half\r\nmore\r\n".to_vec()
    );
}

#[test]
fn fixed_length_records_and_random_access() {
    let dir = sandbox("random");
    check_program("disk_random.v2", &dir);
    let bytes = std::fs::read(dir.join("disk/table.dat")).unwrap();
    assert_eq!(bytes, b"rec1\0\0secondrec3\0\0rec4\0\0".to_vec());
}

#[test]
fn directories_renames_and_deletes() {
    let dir = sandbox("directory");
    check_program("disk_directory.v2", &dir);
    assert!(dir.join("disk/logs/run3.log").is_file());
    assert!(!dir.join("disk/logs/run1.log").exists());
}

#[test]
fn nothing_outside_the_sandbox_is_reachable() {
    let dir = sandbox("escape");
    let outside = dir.join("outside.dat");
    std::fs::write(&outside, "secret").unwrap();
    std::fs::create_dir_all(dir.join("disk")).unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(&outside, dir.join("disk/link.dat")).unwrap();
    #[cfg(not(unix))]
    {
        // Without symbolic links the protection error cannot be set up: skip that program.
        return;
    }
    check_program("disk_sandbox.v2", &dir);
    assert_eq!(std::fs::read_to_string(&outside).unwrap(), "secret");
    assert!(!dir.join("escape.dat").exists());
    assert!(dir.join("disk/inside.dat").is_file());
}

#[test]
fn files_are_written_when_closed_and_a_failed_run_writes_none() {
    let dir = sandbox("atomic");
    let disk = dir.join("disk");
    let options = || IoOptions {
        disk: disk.clone(),
        ..IoOptions::default()
    };
    let (_, outcome, _) = run("disk_atomic.v2", options(), vec![Value::Real(-1.0)]);
    assert!(matches!(outcome, RunOutcome::Error(_)), "{outcome:?}");
    assert!(
        !disk.join("result.dat").exists(),
        "a failed run left the file"
    );
    // The normal end closes the file.
    let (_, outcome, _) = run("disk_atomic.v2", options(), vec![Value::Real(0.0)]);
    assert!(matches!(outcome, RunOutcome::Finished(_)), "{outcome:?}");
    assert_eq!(
        std::fs::read(disk.join("result.dat")).unwrap(),
        b"complete\r\n"
    );
    // A run that fails leaves the previous file as it was, and no temporary file.
    let (_, outcome, _) = run("disk_atomic.v2", options(), vec![Value::Real(-1.0)]);
    assert!(matches!(outcome, RunOutcome::Error(_)));
    assert_eq!(
        std::fs::read(disk.join("result.dat")).unwrap(),
        b"complete\r\n"
    );
    let names: Vec<_> = std::fs::read_dir(&disk)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

#[test]
fn a_disk_session_replays_without_touching_the_disk() {
    let dir = sandbox("replay");
    let options = IoOptions {
        disk: dir.join("disk"),
        record: true,
        ..IoOptions::default()
    };
    let (lines, _, record) = run("disk_records.v2", options, Vec::new());
    let record = String::from_utf8(record.expect("a record")).unwrap();
    assert!(
        record.starts_with("{\"rpl_io\":1,\"dt\":0.004}\n"),
        "{record}"
    );
    assert!(
        record.contains("\"op\":\"write\",\"status\":1,\"data\":\"Line 1\\r\\n\""),
        "{record}"
    );
    let replay = rpl::io::record::Replayer::parse(&record).unwrap();
    let empty = dir.join("elsewhere");
    let options = IoOptions {
        disk: empty.clone(),
        replay: Some(replay),
        ..IoOptions::default()
    };
    let (replayed, outcome, _) = run("disk_records.v2", options, Vec::new());
    assert!(matches!(outcome, RunOutcome::Finished(_)), "{outcome:?}");
    assert_eq!(replayed, lines);
    assert!(!empty.exists(), "the replay touched the disk");
}

#[test]
fn a_changed_program_is_caught_by_its_replay() {
    let dir = sandbox("diverge");
    let options = IoOptions {
        disk: dir.join("disk"),
        record: true,
        ..IoOptions::default()
    };
    let (_, _, record) = run("disk_records.v2", options, Vec::new());
    let record = String::from_utf8(record.unwrap())
        .unwrap()
        .replace("Line 2", "Line 9");
    let options = IoOptions {
        disk: dir.join("elsewhere"),
        replay: Some(rpl::io::record::Replayer::parse(&record).unwrap()),
        ..IoOptions::default()
    };
    let (_, outcome, _) = run("disk_records.v2", options, Vec::new());
    let RunOutcome::Error(err) = outcome else {
        panic!("the replay did not diverge: {outcome:?}");
    };
    assert_eq!(err.code_str(), "rpl::io::replay_diverged");
    assert!(err.to_string().contains("Line 9"), "{err}");
}

#[test]
fn a_program_cannot_write_over_the_commands_own_files() {
    // The sandbox is the program's own directory, and the trace goes there too: FOPENW of
    // the trace's name would be replaced by the trace when the run ends (or replace it), and
    // FOPENA or FDELETE of the module would change the program being run.
    let dir = sandbox("own-files");
    let program = dir.join("own.v2");
    std::fs::write(
        &program,
        ".PROGRAM own()\n\
         \x20   AUTO dlun\n\
         \x20   ATTACH (dlun, 4) \"DISK\"\n\
         \x20   FOPENW (dlun) \"trace.csv\"\n\
         \x20   TYPE \"trace \", IOSTAT(dlun)\n\
         \x20   FOPENA (dlun) \"own.v2\"\n\
         \x20   TYPE \"module \", IOSTAT(dlun)\n\
         \x20   FDELETE (dlun) \"own.v2\"\n\
         \x20   TYPE \"delete \", IOSTAT(dlun)\n\
         \x20   FOPENR (dlun) \"own.v2\"\n\
         \x20   TYPE \"read \", IOSTAT(dlun)\n\
         \x20   FCLOSE (dlun)\n\
         \x20   FOPENW (dlun) \"other.txt\"\n\
         \x20   WRITE (dlun) \"mine\"\n\
         \x20   FCLOSE (dlun)\n\
         \x20   TYPE \"other \", IOSTAT(dlun)\n\
         \x20   DETACH (dlun)\n\
         .END\n",
    )
    .unwrap();
    let source = std::fs::read_to_string(&program).unwrap();
    let trace = dir.join("trace.csv");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(["run", program.to_str().unwrap(), "--cell", "empty"])
        .args(["--disk", dir.to_str().unwrap()])
        .args(["--trace", trace.to_str().unwrap()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        stdout.lines().take(5).collect::<Vec<_>>(),
        [
            "trace -530",
            "module -530",
            "delete -530",
            "read 1",
            "other 1"
        ],
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The module is untouched, the trace is the run's, the program's own file is written.
    assert_eq!(std::fs::read_to_string(&program).unwrap(), source);
    assert!(std::fs::read_to_string(&trace).unwrap().starts_with("t,"));
    assert_eq!(
        std::fs::read_to_string(dir.join("other.txt")).unwrap(),
        "mine\r\n"
    );
}
