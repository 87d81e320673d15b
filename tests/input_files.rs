//! Input files as users have them (issue 22): a UTF-8 byte order mark at the start, CR-only
//! line endings (old Mac editors), files far too large (`/dev/zero`), FIFOs; every command
//! that reads a user file reads it through one helper.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn rpl(args: &[&str]) -> Output {
    rpl_with_input(args, "")
}

fn rpl_with_input(args: &[&str], input: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the rpl binary runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-input-files-{}-{test}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

const BOM: &str = "\u{feff}";

#[test]
fn a_program_with_a_byte_order_mark_runs_and_formats() {
    let dir = scratch("bom-program");
    let program = dir.join("p.rpl");
    fs::write(
        &program,
        format!("{BOM}.PROGRAM p()\n    TYPE \"bom\"\n.END\n"),
    )
    .unwrap();
    let out = rpl(&["run", s(&program)]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(text(&out).starts_with("bom\n"), "{}", text(&out));
    let out = rpl(&["check", s(&program), "--syntax-only"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
}

#[test]
fn robot_and_cell_files_with_a_byte_order_mark_load() {
    let dir = scratch("bom-toml");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let robot = dir.join("arm.toml");
    let robot_text = fs::read_to_string(root.join("robots/puma560.toml")).unwrap();
    fs::write(&robot, format!("{BOM}{robot_text}")).unwrap();
    let cell = dir.join("c.cell.toml");
    let cell_text = fs::read_to_string(root.join("programs/tower.cell.toml")).unwrap();
    fs::write(&cell, format!("{BOM}{cell_text}")).unwrap();
    let program = dir.join("p.rpl");
    fs::write(&program, ".PROGRAM p()\n    TYPE \"ok\"\n.END\n").unwrap();
    let out = rpl(&["run", s(&program), "--robot", s(&robot), "--cell", s(&cell)]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
}

#[test]
fn the_monitor_loads_a_file_with_a_byte_order_mark() {
    let dir = scratch("bom-load");
    let module = dir.join("m.v2");
    fs::write(
        &module,
        format!("{BOM}.PROGRAM hello()\n    TYPE \"hi\"\n.END\n"),
    )
    .unwrap();
    let out = rpl_with_input(
        &["repl"],
        &format!("LOAD {}\nEXECUTE hello\n", module.display()),
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(
        text(&out).contains(".PROGRAM hello defined"),
        "{}",
        text(&out)
    );
    assert!(text(&out).contains("\nhi\n"), "{}", text(&out));
}

/// CR-only line endings: three lines, not one; the error on line 3 is reported there, and
/// the trace's `line` column says 3 for the motion on line 3.
#[test]
fn carriage_returns_alone_end_lines() {
    let dir = scratch("cr");
    let program = dir.join("p.rpl");
    fs::write(
        &program,
        ".PROGRAM p()\r    TYPE \"one\"\r    MOVE #PPOINT(10, 0, 0, 0, 0, 0)\r.END\r",
    )
    .unwrap();
    let trace = dir.join("t.csv");
    let out = rpl(&["run", s(&program), "--trace", s(&trace)]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(text(&out).starts_with("one\n"), "{}", text(&out));
    let csv = fs::read_to_string(&trace).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let line_column = header.iter().position(|c| *c == "line").unwrap();
    let second_row: Vec<&str> = csv.lines().nth(2).unwrap().split(',').collect();
    assert_eq!(second_row[line_column], "3", "{csv}");

    let broken = dir.join("broken.rpl");
    fs::write(&broken, ".PROGRAM p()\r    x = 1\r    MVOE a\r.END\r").unwrap();
    let out = rpl(&["check", s(&broken), "--syntax-only", "--format", "json"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let document: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(document["errors"], 1, "{document:#}");
    assert_eq!(document["diagnostics"][0]["line"], 3, "{document:#}");
    assert_eq!(document["diagnostics"][0]["column"], 5, "{document:#}");
    // The rendered diagnostic names line 3 as well.
    let out = rpl(&["run", s(&broken)]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(text(&out).contains("broken.rpl:3:5"), "{}", text(&out));
}

/// The excerpts of a CR-only file show each line on its own, numbered as an editor numbers it,
/// with no carriage return left in them (a terminal would draw the lines over each other):
/// syntax errors (`rpl run`, `rpl check`, the monitor's LOAD) and runtime errors alike.
#[test]
fn excerpts_of_cr_only_files_show_their_lines() {
    let dir = scratch("cr-excerpt");
    let broken = dir.join("broken.rpl");
    fs::write(&broken, ".PROGRAM p()\r    x = 1\r    MVOE a\r.END\r").unwrap();
    let failing = dir.join("failing.rpl");
    fs::write(&failing, ".PROGRAM p()\r    x = 1\r    TYPE y\r.END\r").unwrap();
    let load = format!("LOAD {}\n", s(&broken));
    let reports = [
        ("run", rpl(&["run", s(&broken)]), "MVOE a"),
        ("check", rpl(&["check", s(&broken)]), "MVOE a"),
        ("LOAD", rpl_with_input(&["repl"], &load), "MVOE a"),
        ("runtime", rpl(&["run", s(&failing)]), "TYPE y"),
    ];
    for (what, out, bad_line) in reports {
        let report = text(&out);
        assert!(!report.contains('\r'), "{what}: {report:?}");
        // miette shows one line of context each side.
        for line in [
            "2 │     x = 1".to_string(),
            format!("3 │     {bad_line}"),
            "4 │ .END".to_string(),
        ] {
            assert!(report.contains(&line), "{what}: no `{line}` in\n{report}");
        }
    }
}

#[cfg(target_os = "linux")]
#[test]
fn endless_and_huge_inputs_are_refused_at_the_cap() {
    let dir = scratch("cap");
    let program = dir.join("p.rpl");
    fs::write(&program, ".PROGRAM p()\n.END\n").unwrap();
    let huge = dir.join("huge.rpl");
    fs::File::create(&huge)
        .unwrap()
        .set_len(17 * 1024 * 1024)
        .unwrap();
    for args in [
        vec!["run", s(&huge)],
        vec!["check", s(&huge)],
        vec!["fmt", s(&huge)],
        vec!["run", "/dev/zero"],
        // Several modules: each read through the cap.
        vec!["run", s(&program), "/dev/zero"],
        vec!["check", "/dev/zero"],
        vec!["check", s(&program), "/dev/zero"],
        vec!["run", s(&program), "--robot", "/dev/zero"],
        vec!["run", s(&program), "--cell", "/dev/zero"],
    ] {
        let started = std::time::Instant::now();
        let out = rpl(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out));
        assert!(
            text(&out).contains("rpl::file::too_large"),
            "{args:?}: {}",
            text(&out)
        );
        // Refused without reading gigabytes (generous for a debug build on a busy machine).
        assert!(started.elapsed().as_secs() < 30, "{args:?}");
    }
    let out = rpl_with_input(&["repl"], &format!("LOAD {}\n", huge.display()));
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(
        text(&out).contains("rpl::file::too_large"),
        "{}",
        text(&out)
    );
}

#[cfg(unix)]
#[test]
fn a_program_can_be_read_from_a_fifo() {
    let dir = scratch("fifo");
    let fifo = dir.join("p.rpl");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let writer_path = fifo.clone();
    let (done, written) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        // Blocks until RPL opens the FIFO for reading.
        let result = fs::write(&writer_path, ".PROGRAM p()\n    TYPE \"piped\"\n.END\n");
        let _ = done.send(result.is_ok());
    });
    let out = rpl(&["run", s(&fifo), "--cell", "empty"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(text(&out).starts_with("piped\n"), "{}", text(&out));
    // Bounded: a writer that was never read from is left behind and the test fails.
    assert_eq!(
        written.recv_timeout(std::time::Duration::from_secs(10)),
        Ok(true)
    );
}

/// `rpl fmt` of a CR-only file gives the bytes it gives for the same file with LF (comments
/// stay on their lines: the formatter finds them by line).
#[test]
fn fmt_reads_cr_only_files_as_lines() {
    let dir = scratch("cr-fmt");
    let lf_text = ".program a() ; head\n    type \"x\" ; c\n\n    x = 1\n.end ; tail\n";
    let lf = dir.join("lf.rpl");
    let cr = dir.join("cr.rpl");
    fs::write(&lf, lf_text).unwrap();
    fs::write(&cr, lf_text.replace('\n', "\r")).unwrap();
    for path in [&lf, &cr] {
        let out = rpl(&["fmt", s(path)]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    }
    let formatted = fs::read_to_string(&lf).unwrap();
    assert_eq!(
        formatted,
        ".PROGRAM a() ; head\n    TYPE \"x\" ; c\n\n    x = 1\n.END ; tail\n"
    );
    assert_eq!(fs::read_to_string(&cr).unwrap(), formatted);
}

fn rpl_with_bytes(args: &[&str], input: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the rpl binary runs");
    child.stdin.take().unwrap().write_all(input).unwrap();
    child.wait_with_output().unwrap()
}

/// A scripted monitor session reads its standard input as RPL reads a file: lines end at a CR
/// alone too (a PROMPT's answer included), a byte order mark at the start is dropped, and a
/// line with a stray byte is run with U+FFFD in it, the lines after it still read (they were
/// silently dropped, the session ending with status 0).
#[test]
fn a_monitor_script_reads_as_a_file_reads() {
    let script = b"\xef\xbb\xbfTYPE 1\r.PROGRAM a()\r    PROMPT \"n? \", n\r    TYPE n * 2\r.END\rEXECUTE a\r21\rTYPE \"\xff\"\rTYPE 3\r";
    let out = rpl_with_bytes(&["repl"], script);
    let transcript = text(&out);
    assert_eq!(out.status.code(), Some(0), "{transcript}");
    assert!(transcript.starts_with(". TYPE 1\n1\n"), "{transcript:?}");
    assert!(transcript.contains("n? 21\n42\n"), "{transcript}");
    assert!(
        transcript.contains(". TYPE \"\u{fffd}\"\n\u{fffd}\n"),
        "{transcript}"
    );
    assert!(transcript.contains(". TYPE 3\n3\n"), "{transcript}");
    assert!(!transcript.contains('\r'), "{transcript:?}");
}

/// `rpl repl < /dev/zero`: one endless line, refused after 1 MiB (it took all the memory,
/// then aborted), exit status 2.
#[cfg(target_os = "linux")]
#[test]
fn a_monitor_script_with_an_endless_line_stops_at_the_cap() {
    let out = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .arg("repl")
        .stdin(fs::File::open("/dev/zero").unwrap())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(
        text(&out).contains("rpl::file::line_too_long"),
        "{}",
        text(&out)
    );
}

/// `rpl run`'s PROMPT answers come from standard input read as a file is: a CR alone ends an
/// answer, and an endless line (`< /dev/zero`) is refused after 1 MiB instead of filling the
/// memory: the PROMPT then has no input.
#[test]
fn prompt_answers_are_lines_of_any_break_and_capped() {
    let dir = scratch("prompt");
    let program = dir.join("p.rpl");
    fs::write(
        &program,
        ".PROGRAM p()\n    PROMPT \"n? \", n\n    TYPE n * 2\n    PROMPT \"m? \", m\n    TYPE m\n.END\n",
    )
    .unwrap();
    let out = rpl_with_bytes(&["run", s(&program)], b"21\r5\r");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(
        text(&out).starts_with("n? 21\n42\nm? 5\n5\n"),
        "{}",
        text(&out)
    );
    #[cfg(target_os = "linux")]
    {
        let out = Command::new(env!("CARGO_BIN_EXE_rpl"))
            .args(["run", s(&program)])
            .stdin(fs::File::open("/dev/zero").unwrap())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{}", text(&out));
        assert!(
            text(&out).contains("rpl::file::line_too_long"),
            "{}",
            text(&out)
        );
        assert!(
            text(&out).contains("rpl::runtime::no_input"),
            "{}",
            text(&out)
        );
    }
}
