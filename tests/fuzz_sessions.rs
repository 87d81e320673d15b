//! Robustness of what a user types at the interactive front ends: random scripted monitor
//! sessions (`rpl repl` on standard input), random pendant scripts (`rpl pendant --script
//! -`) and random editor sessions of the language server (`rpl lsp`: broken edits, positions
//! past the end, every request), built from every command with hostile arguments (1e308, NaN, missing operands, files
//! that are devices or absent, programs entered half-way). Each runs as the binary a user runs,
//! under a wall-clock cap: it ends with exit status 0, 1 or 2 (never a panic, a signal or a
//! hang) and says nothing in Rust's debug form.
//!
//! Fixed seed; `RPL_PROPTEST_CASES` scales the number of sessions (default 300: 7 monitor
//! sessions, about a second each in a debug build, 80 pendant scripts, 30 editor sessions).

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn cases() -> usize {
    std::env::var("RPL_PROPTEST_CASES")
        .ok()
        .and_then(|value| value.parse().ok())
        .unwrap_or(300)
}

/// A session may take this long (the slowest seen takes under a second).
const WALL_CAP: Duration = Duration::from_secs(60);

fn scratch(test: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-fuzz-sessions-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `rpl ARGS` in `dir` with `input` on standard input; its exit status and output, or a
/// panic of the test when it outlives [`WALL_CAP`].
fn run_session(dir: &std::path::Path, args: &[&str], input: &str) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rpl runs");
    // The script is small: it fits the pipe, and the child reads it as it goes.
    let mut stdin = child.stdin.take().unwrap();
    let _ = stdin.write_all(input.as_bytes());
    drop(stdin);
    let started = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if started.elapsed() > WALL_CAP {
            let _ = child.kill();
            panic!("rpl {args:?} took more than {WALL_CAP:?} on:\n{input}");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let output = child.wait_with_output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    (output.status.code(), text)
}

fn assert_ended_well(what: &str, input: &str, (code, text): (Option<i32>, String)) {
    assert!(
        matches!(code, Some(0..=2)),
        "{what} ended with {code:?} on:\n{input}\n--- output ---\n{text}"
    );
    for debug in ["panicked", "Isometry {", "Some(", "RefCell"] {
        assert!(
            !text.contains(debug),
            "{what} printed `{debug}` on:\n{input}\n--- output ---\n{text}"
        );
    }
}

const NUMBERS: &[&str] = &[
    "0", "1", "2", "10", "-5", "0.5", "50", "100", "1e308", "-1e308", "1e-300", "1e309", "NaN", "",
];

const MONITOR_LINES: &[&str] = &[
    "EXECUTE",
    "EXECUTE main",
    "EXECUTE 1 main",
    "EXECUTE main, 3",
    "EXECUTE nosuch",
    "XSTEP",
    "XSTEP main",
    "SSTEP main",
    "PROCEED",
    "RETRY",
    "ABORT",
    "ABORT 1",
    "PANIC",
    "HERE a",
    "HERE #p",
    "HERE",
    "WHERE",
    "POINT a",
    "POINT a = b",
    "POINT #q",
    "TEACH a",
    "LISTL",
    "LISTP",
    "LISTP main",
    "LISTR",
    "LISTS",
    "STORE s.v2",
    "STORE /dev/null",
    "STORE",
    "LOAD s.v2",
    "LOAD /dev/zero",
    "LOAD missing.v2",
    "LOAD",
    "DELETE main",
    "DELETE a",
    "STATUS",
    "ENABLE POWER",
    "DISABLE POWER",
    "ENABLE DRY.RUN",
    "HELP",
    "HELP MOVE",
    "DO MOVE a",
    "DO MOVES a",
    "DO READY",
    "DO DELAY 0.1",
    "DO TYPE 1/0",
    "DO SIGNAL 1",
    "DO OPENI",
    "DO CLOSEI",
    "DO SET a = TRANS(500, 0, 400, 0, 180, 0)",
    "DO SET a = HERE",
    "DO PAUSE",
    "DO HALT",
    "DO WAIT SIG(1001)",
    "DO CALL main()",
    "DO TOOL TRANS(0, 0, 100)",
    "DO MOVE #PPOINT(0, 0, 0, 0, 0, 0)",
    "DO MOVES TRANS(1e300, 0, 0)",
    "DO x[1e300] = 1",
    "DO $s = $s + $s",
    "DO",
    ".PROGRAM main()",
    ".PROGRAM sub(a, b)",
    ".PROGRAM main(",
    ".END",
    "  MOVE a",
    "  TYPE \"hi\"",
    "  CALL sub(1)",
    "  WAIT",
    "  DELAY 100",
    "  GOTO 10",
    "10 TYPE \"x\"",
    "  WHILE TRUE DO",
    "  END",
    "  PAUSE",
    "  PROMPT \"q\", y",
    "  REACTE sub",
    "  FOR i = 1 TO 1e9",
    "  x = x + 1",
    "  RETURN",
    "  EXECUTE 2 sub()",
    "\"unterminated",
    "&&&",
    "",
    "E",
    "L",
];

fn monitor_session(rng: &mut ChaCha8Rng) -> String {
    let lines = rng.random_range(1..40);
    let mut session = String::new();
    for _ in 0..lines {
        let line = if rng.random_bool(0.1) {
            format!("SPEED {}", NUMBERS.choose(rng).unwrap())
        } else {
            MONITOR_LINES.choose(rng).unwrap().to_string()
        };
        session.push_str(&line);
        session.push('\n');
    }
    session
}

#[test]
fn random_monitor_sessions_end_with_a_status() {
    let dir = scratch("monitor");
    let mut rng = ChaCha8Rng::seed_from_u64(0x5250_4c30);
    for _ in 0..(cases() / 40).max(1) {
        let session = monitor_session(&mut rng);
        let ended = run_session(&dir, &["repl"], &session);
        assert_ended_well("rpl repl", &session, ended);
    }
}

const AXES: &[&str] = &[
    "+x", "-x", "+y", "-z", "+rx", "-ry", "+rz", "j1", "j2", "j6", "j7", "j0", "+j1", "q", "",
];

fn pendant_line(rng: &mut ChaCha8Rng) -> String {
    let number = |rng: &mut ChaCha8Rng| NUMBERS.choose(rng).unwrap().to_string();
    let axis = |rng: &mut ChaCha8Rng| AXES.choose(rng).unwrap().to_string();
    match rng.random_range(0..16) {
        0 => format!("enable {}", ["on", "off", "x"].choose(rng).unwrap()),
        1 => format!(
            "mode {}",
            ["joint", "world", "tool", "free", "comp", "x"]
                .choose(rng)
                .unwrap()
        ),
        2 => format!("speed {}", number(rng)),
        3 => format!("increment {}", number(rng)),
        4 | 5 => format!("jog {} {}", axis(rng), number(rng)),
        6 => format!("hold {} {}s", axis(rng), number(rng)),
        7 => format!("free {} {}", axis(rng), number(rng)),
        8 => format!(
            "record {}",
            ["", "pick", "p1", "#p", "x y", "1a"].choose(rng).unwrap()
        ),
        9 => format!("hand {}", ["open", "close", "x"].choose(rng).unwrap()),
        10 => format!("wait {}s", number(rng)),
        11 => "increment continuous".to_string(),
        _ => ["estop", "reset", "step", "run", "hold", "garbage", ""]
            .choose(rng)
            .unwrap()
            .to_string(),
    }
}

#[test]
fn random_pendant_scripts_end_with_a_status() {
    let dir = scratch("pendant");
    let mut rng = ChaCha8Rng::seed_from_u64(0x5250_4c31);
    for _ in 0..(cases() * 4 / 15).max(1) {
        let lines = rng.random_range(1..30);
        let script: String = (0..lines).map(|_| pendant_line(&mut rng) + "\n").collect();
        // Half the scripts teach into the module the one before left.
        if rng.random_bool(0.5) {
            let _ = std::fs::remove_file(dir.join("taught.v2"));
        }
        let ended = run_session(
            &dir,
            &["pendant", "taught.v2", "--script", "-", "--json"],
            &script,
        );
        assert_ended_well("rpl pendant --script", &script, ended);
    }
}

/// One framed JSON-RPC message.
fn lsp_message(value: serde_json::Value) -> String {
    let body = value.to_string();
    format!("Content-Length: {}\r\n\r\n{body}", body.len())
}

/// A program of `programs/` with a few characters cut, inserted or replaced.
fn edited_program(rng: &mut ChaCha8Rng, programs: &[String]) -> String {
    let mut chars: Vec<char> = programs.choose(rng).unwrap().chars().collect();
    for _ in 0..rng.random_range(0..6) {
        if chars.is_empty() {
            break;
        }
        let at = rng.random_range(0..chars.len());
        match rng.random_range(0..3) {
            0 => {
                let end = (at + rng.random_range(1..50)).min(chars.len());
                chars.drain(at..end);
            }
            1 => {
                let piece = ["(", "\"", ".END", "\n", "MOVE ", "1e309", "é", "\r", ":"]
                    .choose(rng)
                    .unwrap();
                chars.splice(at..at, piece.chars());
            }
            _ => chars[at] = char::from_u32(rng.random_range(1..0x2fff)).unwrap_or('?'),
        }
    }
    chars.into_iter().collect()
}

fn lsp_position(rng: &mut ChaCha8Rng) -> serde_json::Value {
    let line = *[0, 1, 5, 20, 100, 1_000_000].choose(rng).unwrap();
    let character = *[0, 1, 3, 10, 200, 1_000_000].choose(rng).unwrap();
    serde_json::json!({"line": line, "character": character})
}

fn lsp_session(rng: &mut ChaCha8Rng, programs: &[String], uri: &str) -> String {
    use serde_json::json;
    let mut out = lsp_message(json!({"jsonrpc": "2.0", "id": 1, "method": "initialize",
        "params": {"capabilities": {}}}));
    out += &lsp_message(json!({"jsonrpc": "2.0", "method": "initialized", "params": {}}));
    let text = edited_program(rng, programs);
    out += &lsp_message(json!({"jsonrpc": "2.0", "method": "textDocument/didOpen",
        "params": {"textDocument": {"uri": uri, "languageId": "rpl", "version": 1, "text": text}}}));
    let requests = [
        "hover",
        "completion",
        "definition",
        "references",
        "rename",
        "prepareRename",
        "signatureHelp",
        "documentSymbol",
        "formatting",
        "rangeFormatting",
        "codeAction",
        "semanticTokens/full",
    ];
    let mut id = 2;
    for _ in 0..rng.random_range(1..25) {
        id += 1;
        let document = json!({"uri": uri});
        let inserted = *["", "x", "\n", ".PROGRAM b()\n", "é"].choose(rng).unwrap();
        let new_name = *["x", "", "1a", "a b"].choose(rng).unwrap();
        let message = match rng.random_range(0..5) {
            0 => json!({"jsonrpc": "2.0", "method": "textDocument/didChange",
                "params": {"textDocument": {"uri": uri, "version": id},
                    "contentChanges": [{"range": {"start": lsp_position(rng), "end": lsp_position(rng)},
                        "text": inserted}]}}),
            1 => json!({"jsonrpc": "2.0", "method": "textDocument/didChange",
                "params": {"textDocument": {"uri": uri, "version": id},
                    "contentChanges": [{"text": edited_program(rng, programs)}]}}),
            2 => json!({"jsonrpc": "2.0", "id": id, "method": "workspace/executeCommand",
                "params": {"command": "rpl.dryRun", "arguments": [uri, "main"]}}),
            _ => {
                let method = *requests.choose(rng).unwrap();
                let range = json!({"start": lsp_position(rng), "end": lsp_position(rng)});
                json!({"jsonrpc": "2.0", "id": id, "method": format!("textDocument/{method}"),
                    "params": {"textDocument": document, "position": lsp_position(rng),
                        "range": range, "newName": new_name,
                        "context": {"diagnostics": [], "includeDeclaration": true},
                        "options": {"tabSize": 4, "insertSpaces": true}}})
            }
        };
        out += &lsp_message(message);
    }
    out += &lsp_message(json!({"jsonrpc": "2.0", "id": id + 1, "method": "shutdown"}));
    out += &lsp_message(json!({"jsonrpc": "2.0", "method": "exit"}));
    out
}

#[test]
fn random_editor_sessions_keep_the_language_server_up() {
    // Edits that break the program anywhere, requests at positions past the end, ranges
    // backwards: the server answers each and exits 0 at `exit` after `shutdown`.
    let dir = scratch("lsp");
    let programs: Vec<String> =
        std::fs::read_dir(format!("{}/programs", env!("CARGO_MANIFEST_DIR")))
            .unwrap()
            .flatten()
            .filter(|e| e.path().extension().is_some_and(|x| x == "rpl"))
            .map(|e| std::fs::read_to_string(e.path()).unwrap())
            .collect();
    let uri = format!("file://{}/a.rpl", dir.display());
    let mut rng = ChaCha8Rng::seed_from_u64(0x5250_4c32);
    for _ in 0..(cases() / 10).max(1) {
        let session = lsp_session(&mut rng, &programs, &uri);
        let (code, text) = run_session(&dir, &["lsp"], &session);
        assert!(
            code == Some(0) && !text.contains("panicked"),
            "rpl lsp ended with {code:?} on:\n{session}\n--- output ---\n{text}"
        );
    }
}
