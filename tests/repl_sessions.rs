//! Scripted monitor sessions: every `tests/repl/*.session` is fed to `rpl repl` on stdin (in a
//! fresh working directory, so STORE and LOAD use files of their own) and its output must
//! equal `*.expected` byte for byte, its last line being the exit status. `RPL_BLESS=1`
//! rewrites the expected files (check each by eye). Also: STORE then LOAD gives back the
//! programs (ASTs equal up to spans) and the locations (poses within 1e-9).

mod support;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use rpl::interp::Value;
use rpl::monitor::{Session, SessionOptions};
use rpl::robot::{DEFAULT_ROBOT, load_robot};

/// A fresh, empty directory for one session.
fn work_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("repl")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the session directory");
    dir
}

/// Runs `rpl repl` with `input` on stdin in `dir`; the transcript and the exit status.
fn run_session(dir: &Path, input: &[u8]) -> String {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .arg("repl")
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start rpl repl");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(input)
        .expect("write the session");
    let output = child.wait_with_output().expect("rpl repl ends");
    let mut text = String::from_utf8(output.stdout).expect("utf-8 output");
    text.push_str(&String::from_utf8_lossy(&output.stderr));
    text.push_str(&format!("exit: {}\n", output.status.code().unwrap_or(-1)));
    text
}

#[test]
fn scripted_sessions_match_their_transcripts() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/repl");
    let bless = std::env::var_os("RPL_BLESS").is_some();
    let mut sessions: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("tests/repl")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "session"))
        .collect();
    sessions.sort();
    assert!(sessions.len() >= 5, "sessions: {sessions:?}");
    let mut failures = Vec::new();
    for session in &sessions {
        let name = session.file_stem().unwrap().to_string_lossy().to_string();
        let input = std::fs::read(session).expect("read the session");
        let got = run_session(&work_dir(&name), &input);
        let expected_path = session.with_extension("expected");
        if bless {
            std::fs::write(&expected_path, &got).expect("write the transcript");
            continue;
        }
        let want = std::fs::read_to_string(&expected_path).unwrap_or_default();
        if got != want {
            let line = got
                .lines()
                .zip(want.lines())
                .position(|(a, b)| a != b)
                .unwrap_or(got.lines().count().min(want.lines().count()));
            failures.push(format!(
                "{name}: first difference at line {}:\n  got:  {:?}\n  want: {:?}",
                line + 1,
                got.lines().nth(line).unwrap_or("<end>"),
                want.lines().nth(line).unwrap_or("<end>")
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn session() -> Session {
    Session::new(
        load_robot(DEFAULT_ROBOT).expect("the default robot"),
        SessionOptions::default(),
    )
}

/// Feeds lines to a session, runs what they start, returns the text; panics on an error.
fn feed(session: &mut Session, lines: &str) -> String {
    let mut text = String::new();
    for line in lines.lines() {
        let mut out = session.handle_line(line);
        if session.is_executing() {
            out.append(session.run_until_stopped());
        }
        assert_eq!(out.errors, 0, "{line}: {}", out.text);
        text.push_str(&out.text);
    }
    text
}

const PROGRAMS: &str = r#".PROGRAM pick.place(n, $what)   ; a comment
    AUTO REAL k
    FOR k = 1 TO n
        APPRO pick, 50
        MOVES pick
        CLOSEI
        DEPARTS 50
        IF k MOD 2 == 0 THEN
            MOVE #park
        ELSE
            MOVEC via, place
        END
        OPENI
    END
    TYPE $what, " done: ", n
.END
.PROGRAM helper(a, b[])
    CASE a OF
        VALUE 1, 2:
            b[0] = a * 2.5e-3
        ANY
            FAIL "bad ""a"""
    END
    RETURN
.END
"#;

#[test]
fn store_then_load_gives_back_programs_and_locations() {
    let dir = work_dir("round_trip");
    let file = dir.join("cell.v2");
    let mut first = session();
    feed(&mut first, PROGRAMS);
    feed(
        &mut first,
        "pick = TRANS(450.5, -120.25, 310, 15, 170, -30)\n\
         place = RPY(300, 200, 250, 10, -20, 95):RX(1e-3)\n\
         via = SHIFT(place BY 0, 0, 100)\n\
         #park = #PPOINT(0, -90, 180, 0, 90, 0.333333333333)\n\
         path[0] = HERE\npath[2] = TRANS(1, 2, 3, 4, 5, 6)\n\
         n.parts = 1/3\n$what = \"box \"\"A\"\"\"",
    );
    feed(&mut first, &format!("STORE {}", file.display()));

    let mut second = session();
    feed(&mut second, &format!("LOAD {}", file.display()));
    assert_eq!(second.program_names(), first.program_names());
    assert_eq!(second.variable_names(), first.variable_names());

    // Programs: the stored text parses to the same trees as the original (up to spans).
    let original = rpl::parser::parse(PROGRAMS);
    let stored = rpl::parser::parse(&std::fs::read_to_string(&file).expect("stored file"));
    let programs = |module: &rpl::ast::Module| rpl::ast::Module {
        items: module
            .items
            .iter()
            .filter(|i| matches!(i, rpl::ast::Item::Program(_)))
            .cloned()
            .collect(),
        span: rpl::ast::Span::at(0),
    };
    assert!(!stored.has_errors(), "{:?}", stored.diagnostics);
    assert_eq!(
        support::without_spans(&programs(&stored.module)),
        support::without_spans(&programs(&original.module))
    );

    // Variables: every value back, poses within 1e-9.
    for name in first.variable_names() {
        let a = first.engine().global_entries();
        let b = second.engine().global_entries();
        let pick = |entries: &[rpl::monitor::GlobalEntry]| -> Vec<(Vec<usize>, Value)> {
            entries
                .iter()
                .filter(|e| e.name == name)
                .map(|e| (e.indices.clone(), e.value.clone()))
                .collect()
        };
        let (a, b) = (pick(&a), pick(&b));
        assert_eq!(a.len(), b.len(), "{name}");
        for ((ia, va), (ib, vb)) in a.iter().zip(&b) {
            assert_eq!(ia, ib, "{name}");
            match (va, vb) {
                (Value::Trans(pa), Value::Trans(pb)) => {
                    let diff = (pa.to_homogeneous() - pb.to_homogeneous()).abs().max();
                    assert!(diff < 1e-9, "{name}: {diff}");
                }
                (va, vb) => assert_eq!(va, vb, "{name}"),
            }
        }
    }
    // Storing the loaded memory again writes the same programs. (The location numbers may
    // differ in their 9th decimal: they are rounded there, and re-orthonormalised on LOAD.)
    let again = dir.join("again.v2");
    feed(&mut second, &format!("STORE {}", again.display()));
    let programs_text = |path: &Path| {
        let text = std::fs::read_to_string(path).unwrap();
        text[..text.find(".LOCATIONS").expect("a locations section")].to_string()
    };
    assert_eq!(programs_text(&again), programs_text(&file));
}

#[test]
fn store_of_a_missing_directory_leaves_nothing_behind() {
    let dir = work_dir("store_fails");
    let mut s = session();
    feed(&mut s, "x = 1");
    let out = s.handle_line(&format!("STORE {}", dir.join("no/such/dir/f.v2").display()));
    assert_eq!(out.errors, 1, "{}", out.text);
    assert!(out.text.contains("rpl::file::no_directory"), "{}", out.text);
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

/// A long move; BREAK waits for it (forward processing would run on at once).
const LONG_MOVE: &str = ".PROGRAM far()\n    MOVE TRANS(450, 100, 550, 0, 180, 0)\n    BREAK\n    TYPE \"arrived\"\n.END";

/// The joints of WHERE's last line.
fn where_joints(session: &mut Session) -> Vec<f64> {
    let out = session.handle_line("WHERE");
    assert_eq!(out.errors, 0, "{}", out.text);
    let last = out.text.lines().last().expect("a joints line");
    last.split_whitespace()
        .map(|x| x.parse().expect("a number"))
        .collect()
}

#[test]
fn where_status_abort_work_while_a_program_executes() {
    let mut s = session();
    feed(&mut s, LONG_MOVE);
    let start = where_joints(&mut s);
    assert_eq!(s.handle_line("EXECUTE far").errors, 0);
    assert!(s.is_executing());
    assert_eq!(s.prompt(), "* ");
    // 0.2 s of simulated time: the arm is on its way, neither at the start nor at rest.
    let out = s.advance(50);
    assert!(out.text.is_empty(), "{}", out.text);
    assert!(s.is_executing());
    let mid = where_joints(&mut s);
    assert_ne!(mid, start);
    let status = s.handle_line("STATUS").text;
    assert!(
        status.contains("executing at far, step 2: BREAK"),
        "{status}"
    );
    assert!(status.contains("Time: 0.200 s"), "{status}");
    // Commands that would disturb the run are refused, the run goes on.
    assert_eq!(s.handle_line("EXECUTE far").errors, 1);
    assert_eq!(
        s.handle_line("MOVE TRANS(400, 0, 500, 0, 180, 0)").errors,
        1
    );
    assert!(s.is_executing());
    let out = s.handle_line("ABORT");
    assert!(
        out.text.starts_with("Program aborted at far, step"),
        "{}",
        out.text
    );
    assert!(!s.is_executing());
    assert!(!s.engine().controller().is_moving());
    assert_eq!(s.prompt(), ". ");
}

#[test]
fn monitor_speed_set_at_the_star_prompt_slows_the_motion() {
    // Two identical runs of the same move; the second at monitor speed 50 takes longer.
    // The move is slowed by the speed scaling, so its duration can only grow (it stays
    // within the robot's limits either way).
    let timed = |speed: Option<&str>| {
        let mut s = session();
        feed(&mut s, LONG_MOVE);
        assert_eq!(s.handle_line("EXECUTE far").errors, 0);
        if let Some(speed) = speed {
            // Set while the run is at its first statement (before the motion starts).
            assert_eq!(s.handle_line(speed).errors, 0);
        }
        let out = s.run_until_stopped();
        assert!(out.text.contains("arrived"), "{}", out.text);
        s.engine().controller().time()
    };
    let full = timed(None);
    let half = timed(Some("SPEED 50"));
    assert!(half > full * 1.2, "{half} vs {full}");
}

#[test]
fn panic_stops_the_arm_and_proceed_goes_on() {
    let mut s = session();
    feed(&mut s, LONG_MOVE);
    assert_eq!(s.handle_line("EXECUTE far").errors, 0);
    s.advance(50);
    let out = s.handle_line("PANIC");
    assert!(out.text.contains("PANIC"), "{}", out.text);
    assert!(!s.engine().controller().is_moving());
    let stopped = where_joints(&mut s);
    // The program stops before the statement it was at: BREAK had been waiting for the
    // motion to finish before acting.
    let out = s.advance(10);
    assert!(out.text.contains("(far, step 2: BREAK)"), "{}", out.text);
    assert!(!s.is_executing());
    assert_eq!(where_joints(&mut s), stopped);
    let out = s.handle_line("PROCEED");
    assert_eq!(out.errors, 0);
    let out = s.run_until_stopped();
    assert!(out.text.contains("arrived"), "{}", out.text);
    assert!(out.text.contains("Program completed: far"), "{}", out.text);
}

#[test]
fn random_lines_never_end_the_session() {
    // Lines built from monitor words, names, numbers, punctuation and non-ASCII text, with a
    // fixed seed. Words that wait without end at the prompt (WAIT, DELAY, CALL, PROMPT) and
    // `-` (EXECUTE p, -1 runs until aborted) are left out: the session must answer every
    // line and stay usable.
    use rand::{Rng, SeedableRng};
    let words = [
        "EX",
        "EXECUTE",
        "XSTEP",
        "SSTEP",
        "PROCEED",
        "RETRY",
        "ABORT",
        "PANIC",
        "HERE",
        "WHERE",
        "POINT",
        "TEACH",
        "LISTL",
        "LISTP",
        "LISTR",
        "LISTS",
        "STORE",
        "LOAD",
        "DELETE",
        "SPEED",
        "STATUS",
        "EN",
        "DIS",
        "PO",
        "DRY.RUN",
        "HELP",
        "DO",
        "MOVE",
        "DRAW",
        "READY",
        "TYPE",
        "SET",
        "DONE",
        "RECORD",
        "p",
        "a",
        "#j",
        "$s",
        "pts",
        "go",
        "=",
        ",",
        "(",
        ")",
        "[",
        "]",
        ":",
        "\"",
        "\"x\"",
        "0",
        "1",
        "2",
        "50",
        "1.5",
        "é",
        "€",
        "TRANS(400,0,500,0,180,0)",
        "HERE",
        ";",
        ".END",
        "",
    ];
    let cases: usize = std::env::var("RPL_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300);
    let dir = work_dir("random");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut s = session();
    feed(
        &mut s,
        ".PROGRAM go(x)\n    MOVE TRANS(400, 0, 500, 0, 180, 0)\n    TYPE x\n    PAUSE\n    READY\n.END",
    );
    for _ in 0..cases {
        let n = rng.random_range(1..6);
        let line: Vec<&str> = (0..n)
            .map(|_| words[rng.random_range(0..words.len())])
            .collect();
        let mut line = line.join(" ");
        if line.starts_with("STORE") || line.starts_with("LOAD") {
            line = format!("{line} {}", dir.join("f.v2").display());
        }
        let _ = s.handle_line(&line);
        if s.is_executing() {
            let _ = s.run_until_stopped();
        }
        assert!(!s.is_executing());
        if s.quit_requested() {
            break;
        }
    }
    // Still answering.
    let out = s.handle_line("TYPE 6 * 7");
    assert!(out.text.contains("42"), "{}", out.text);
}
