//! Robustness: mutated programs (truncations, byte flips, token splices, line shuffles, deep
//! nesting) never make the lexer or parser panic, overflow the stack or hang, and every
//! diagnostic points inside the source on character boundaries (so it renders).
//!
//! The whole pipeline too: mutated programs run as `rpl run` runs them (under a step budget and
//! a wall-clock cap per input) and dry-run as `rpl check` and the language server dry-run them,
//! and mutated robot and cell files load or are refused, a loaded
//! one then running a program of every kind of motion (`rpl::fuzz_support`, shared with the
//! cargo-fuzz targets). Mutants include hostile numbers (1e308, 1e309, NaN, -0, ...).
//!
//! Fixed seed; `RPL_PROPTEST_CASES` scales the number of mutants (default 300 for the front
//! end, a tenth of that for each whole-pipeline loop).

use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use rpl::parser::{parse, parse_expression, parse_statement_line};

fn corpus() -> Vec<String> {
    let dir = format!("{}/tests/programs", env!("CARGO_MANIFEST_DIR"));
    let mut sources: Vec<String> = std::fs::read_dir(dir)
        .expect("programs directory")
        .filter_map(|entry| std::fs::read_to_string(entry.ok()?.path()).ok())
        .collect();
    sources.sort();
    sources.push(
        ".PROGRAM t(a, $b, c[])\n  x = SIN(30) + a[1,2]:TRANS(1,2,3)\n  IF x = 1 THEN\n    MOVES SHIFT(p BY 1, , 3) UNTIL SIG(1001)\n  ELSE\n    CASE x OF\n     VALUE 1, 2:\n      GOTO 10\n     ANY\n    END\n  END\n10 DO\n  UNTIL NOT done\n.END\n"
            .to_string(),
    );
    sources
}

const FRAGMENTS: &[&str] = &[
    "(", ")", "[", "]", ",", ":", "=", "==", "\"", ";", "\n", ".END", ".PROGRAM", "IF", "THEN",
    "END", "DO", "UNTIL", "CASE", "VALUE", "ANY", "ELSE", "FOR", "TO", "STEP", "-", "NOT", "^",
    "$", "#", "@", "\u{c}", "\u{1a}", "é", "1e", "65536", ".5", "\"\"", "SHIFT(", "BY",
];

fn mutate(rng: &mut ChaCha8Rng, sources: &[String]) -> String {
    let base = sources.choose(rng).expect("corpus").clone();
    let mut bytes = base.into_bytes();
    for _ in 0..rng.random_range(1..4) {
        match rng.random_range(0..6) {
            // Truncation.
            0 => {
                let cut = rng.random_range(0..=bytes.len());
                bytes.truncate(cut);
            }
            // Byte flips, including non-ASCII and control bytes.
            1 => {
                for _ in 0..rng.random_range(1..8) {
                    if !bytes.is_empty() {
                        let at = rng.random_range(0..bytes.len());
                        bytes[at] = rng.random();
                    }
                }
            }
            // Token splice: insert a fragment.
            2 => {
                let at = rng.random_range(0..=bytes.len());
                let fragment = FRAGMENTS.choose(rng).expect("fragments");
                bytes.splice(at..at, fragment.bytes());
            }
            // Line splice from another program.
            3 => {
                let other = sources.choose(rng).expect("corpus");
                let lines: Vec<&str> = other.lines().collect();
                if let Some(line) = lines.choose(rng) {
                    let at = rng.random_range(0..=bytes.len());
                    let text = format!("\n{line}\n");
                    bytes.splice(at..at, text.bytes());
                }
            }
            // Delete a range.
            4 => {
                if !bytes.is_empty() {
                    let start = rng.random_range(0..bytes.len());
                    let end = (start + rng.random_range(1..40)).min(bytes.len());
                    bytes.drain(start..end);
                }
            }
            // Duplicate a range.
            _ => {
                if !bytes.is_empty() {
                    let start = rng.random_range(0..bytes.len());
                    let end = (start + rng.random_range(1..80)).min(bytes.len());
                    let copy: Vec<u8> = bytes[start..end].to_vec();
                    bytes.splice(start..start, copy);
                }
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Parses `source` and checks the invariants; returns the parse.
fn check(source: &str, render: bool) -> rpl::parser::Parse {
    let first = parse(source);
    let second = parse(source);
    assert_eq!(first, second, "parsing is deterministic");
    for diagnostic in &first.diagnostics {
        for span in
            std::iter::once(diagnostic.span).chain(diagnostic.secondary.iter().map(|(s, _)| *s))
        {
            assert!(
                span.start <= span.end && span.end <= source.len(),
                "span {span} in bounds"
            );
            assert!(
                source.is_char_boundary(span.start) && source.is_char_boundary(span.end),
                "span {span} on char boundaries"
            );
        }
        if render {
            let text = rpl::diagnostic::render_plain(&diagnostic.with_source("fuzz.rpl", source));
            assert!(text.contains(diagnostic.code.as_str()));
        }
    }
    first
}

fn cases() -> usize {
    std::env::var("RPL_PROPTEST_CASES")
        .ok()
        .and_then(|value| value.parse().ok())
        .unwrap_or(300)
}

#[test]
fn mutated_programs_never_panic_and_diagnostics_stay_in_bounds() {
    let sources = corpus();
    let mut rng = ChaCha8Rng::seed_from_u64(0x5250_4c21);
    let mut with_errors = 0;
    for case in 0..cases() {
        let source = mutate(&mut rng, &sources);
        let outcome = std::panic::catch_unwind(|| check(&source, case % 10 == 0));
        match outcome {
            Ok(parse) => with_errors += usize::from(parse.has_errors()),
            Err(_) => panic!("parser panicked on mutant {case}:\n{source:?}"),
        }
        // The one-line entry points see the same text.
        let first_line = source.lines().nth(1).unwrap_or("");
        let _ = parse_expression(first_line);
        let _ = parse_statement_line(first_line);
    }
    // The mutations are strong enough to break most programs: the loop exercises recovery.
    assert!(
        with_errors * 2 > cases(),
        "{with_errors} of {} mutants had errors",
        cases()
    );
}

#[test]
fn deep_nesting_is_reported_not_overflowed() {
    // Far beyond every limit, and deep enough to overflow a 2 MiB test thread's stack if any
    // stage recursed per level.
    let depth = 3_000;
    let cases = [
        format!(
            ".PROGRAM t()\nx = {}1{}\n.END\n",
            "(".repeat(depth),
            ")".repeat(depth)
        ),
        format!(".PROGRAM t()\nx = {}1\n.END\n", "- ".repeat(depth)),
        format!(".PROGRAM t()\nx = {}1\n.END\n", "NOT ".repeat(depth)),
        format!(".PROGRAM t()\nx = 2{}\n.END\n", " ^ 2".repeat(depth)),
        format!(".PROGRAM t()\nx = 1{}\n.END\n", " + 1".repeat(depth)),
        format!(".PROGRAM t()\nx = a{}\n.END\n", "[1".repeat(depth)),
        format!(
            ".PROGRAM t()\n{}{}\n.END\n",
            "IF a THEN\n".repeat(depth),
            "END\n".repeat(depth)
        ),
        format!(
            ".PROGRAM t()\n{}{}\n.END\n",
            "DO\n".repeat(depth),
            "UNTIL a\n".repeat(depth)
        ),
        format!(".PROGRAM t()\n{}\n.END\n", "WHILE a DO\n".repeat(depth)),
        format!(".PROGRAM t()\n{}\n.END\n", "END\n".repeat(depth)),
        format!(".PROGRAM t()\nTYPE {}\n.END\n", "1, ".repeat(depth)),
        ".PROGRAM t()\n".repeat(depth),
        "\"".repeat(depth),
        "\n".repeat(depth),
    ];
    for source in &cases {
        let parse = check(source, false);
        let nested = source.contains("((")
            || source.contains("- -")
            || source.contains("NOT NOT")
            || source.contains("^ 2 ^")
            || source.contains("+ 1 +")
            || source.contains("[1[1")
            || source.contains("IF a THEN\nIF")
            || source.contains("DO\nDO")
            || source.contains("WHILE a DO\nWHILE");
        if nested {
            assert!(
                parse
                    .diagnostics
                    .iter()
                    .any(|d| d.code.as_str() == "rpl::syntax::nesting_too_deep"),
                "nesting reported for {:?}...",
                &source[..60.min(source.len())]
            );
        }
    }
}

#[test]
fn nesting_at_the_limits_parses_cleanly() {
    // 32 levels of brackets and 64 nested blocks are accepted.
    let limit = rpl::parser::MAX_EXPRESSION_DEPTH;
    let source = format!(
        ".PROGRAM t()\nx = {}1{}\n.END\n",
        "(".repeat(limit),
        ")".repeat(limit)
    );
    assert!(parse(&source).diagnostics.is_empty());
    let blocks = rpl::parser::MAX_BLOCK_DEPTH;
    let source = format!(
        ".PROGRAM t()\n{}MOVE a\n{}.END\n",
        "WHILE a DO\n".repeat(blocks),
        "END\n".repeat(blocks)
    );
    assert!(parse(&source).diagnostics.is_empty());
}

// ---- the whole pipeline: `rpl run`, robot files, cell files ----

/// Numbers that have broken things: the largest and smallest doubles, values that overflow to
/// infinity, zero of both signs, NaN and infinity spelled out, huge integers, and numbers just
/// past the documented file ranges.
const HOSTILE_NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e309",
    "-1e999",
    "4.9e-324",
    "1e-300",
    "0",
    "-0",
    "-0.0",
    "nan",
    "inf",
    "-inf",
    "1e200",
    "99999999999999999999",
    "9007199254740993",
    "0x7fffffffffffffff",
    "100001",
    "-100001",
    "3601",
    "1e7",
    "0.0001",
    "-1",
    "1e-9",
    "360.5",
];

/// Replaces one number of `text` (a run of digits, with its sign, point and exponent) by a
/// hostile one.
fn hostile_number(rng: &mut ChaCha8Rng, text: &str) -> String {
    let bytes = text.as_bytes();
    let starts: Vec<usize> = (0..bytes.len())
        .filter(|&i| bytes[i].is_ascii_digit() && (i == 0 || !bytes[i - 1].is_ascii_alphanumeric()))
        .collect();
    let Some(&start) = starts.choose(rng) else {
        return text.to_string();
    };
    let mut end = start;
    while end < bytes.len() && (bytes[end].is_ascii_alphanumeric() || b".+-_".contains(&bytes[end]))
    {
        end += 1;
    }
    let start = if start > 0 && bytes[start - 1] == b'-' {
        start - 1
    } else {
        start
    };
    let number = HOSTILE_NUMBERS.choose(rng).expect("numbers");
    format!("{}{number}{}", &text[..start], &text[end..])
}

/// One mutant of a file of `sources`: hostile numbers (one to three), or the byte-level
/// mutations of the front-end loop, or both.
fn mutant(rng: &mut ChaCha8Rng, sources: &[String]) -> String {
    match rng.random_range(0..3) {
        0 => {
            let mut text = sources.choose(rng).expect("corpus").clone();
            for _ in 0..rng.random_range(1..4) {
                text = hostile_number(rng, &text);
            }
            text
        }
        1 => mutate(rng, sources),
        _ => {
            let text = mutate(rng, sources);
            hostile_number(rng, &text)
        }
    }
}

/// The files of `dir` (relative to the crate) whose names end in one of `suffixes`, sorted.
fn files(dir: &str, suffixes: &[&str]) -> Vec<String> {
    let dir = format!("{}/{dir}", env!("CARGO_MANIFEST_DIR"));
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .expect("a corpus directory")
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| {
            let name = path.to_string_lossy();
            suffixes.iter().any(|suffix| name.ends_with(suffix))
        })
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|path| std::fs::read_to_string(path).expect("a corpus file"))
        .collect()
}

/// Wall-clock cap of one input (a debug build on a shared 2-core machine): a run of 20,000
/// steps takes well under a second; one that takes this long is a hang.
const WALL_CAP: std::time::Duration = std::time::Duration::from_secs(30);

/// Runs `check(input)` in its own thread within [`WALL_CAP`]; a panic or a hang fails the
/// test with the input.
fn within_cap<T: Send + 'static>(
    what: &str,
    input: String,
    check: impl FnOnce(&str) -> T + Send + 'static,
) -> T {
    let (send, receive) = std::sync::mpsc::channel();
    let shown = input.clone();
    let worker = std::thread::spawn(move || {
        let out = check(&input);
        let _ = send.send(());
        out
    });
    match receive.recv_timeout(WALL_CAP) {
        Ok(()) => worker.join().expect("finished"),
        Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
            panic!("{what} panicked on:\n{shown}")
        }
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
            panic!("{what} took more than {WALL_CAP:?} on:\n{shown}")
        }
    }
}

#[test]
fn mutated_programs_run_within_the_step_budget() {
    use rpl::fuzz_support::{Ended, STEPS, run_program};
    let mut sources = files("programs", &[".rpl"]);
    sources.extend(files("tests/programs/run", &[".rpl"]));
    sources.extend(files("tests/programs", &[".rpl", ".v2"]));
    let robot = rpl::robot::builtin_robot("puma560").unwrap();
    let cell = rpl::cell::builtin_cell("tower").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0x5250_4c22);
    // A run is dearer than a parse: a tenth of the front end's cases (30 by default).
    let cases = (cases() / 10).max(1);
    let (mut finished, mut failed) = (0, 0);
    for case in 0..cases {
        let source = mutant(&mut rng, &sources);
        let servo = if case % 4 == 3 {
            rpl::sim::servo::ServoMode::Pid
        } else {
            rpl::sim::servo::ServoMode::Ideal
        };
        let (robot, cell) = (robot.clone(), cell.clone());
        let ended = within_cap("rpl run", source, move |source| {
            run_program(source, &robot, &cell, servo, STEPS)
        });
        match ended {
            Ended::Finished => finished += 1,
            Ended::Failed => failed += 1,
            Ended::NotLoaded => {}
        }
    }
    // The mutants must reach the interpreter, not only the parser.
    assert!(
        finished + failed > cases / 4,
        "{finished} finished, {failed} failed of {cases}"
    );
}

#[test]
fn mutated_programs_dry_run_within_the_step_budget() {
    // `rpl check` and the language server (on every edit) dry-run what the user typed.
    use rpl::fuzz_support::{Ended, STEPS, check_program};
    let mut sources = files("programs", &[".rpl"]);
    sources.extend(files("tests/programs/check", &[".rpl"]));
    let robot = rpl::robot::builtin_robot("puma560").unwrap();
    let cell = rpl::cell::builtin_cell("tower").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0x5250_4c25);
    let cases = (cases() / 10).max(1);
    let mut reached = 0;
    for _ in 0..cases {
        let source = mutant(&mut rng, &sources);
        let (robot, cell) = (robot.clone(), cell.clone());
        let ended = within_cap("rpl check", source, move |source| {
            check_program(source, &robot, &cell, STEPS)
        });
        reached += usize::from(ended != Ended::NotLoaded);
    }
    assert!(reached > cases / 4, "{reached} of {cases} dry-run");
}

#[test]
fn mutated_robot_files_load_or_are_refused_with_a_diagnostic() {
    let sources = files("robots", &[".toml"]);
    let mut rng = ChaCha8Rng::seed_from_u64(0x5250_4c23);
    let cases = (cases() / 10).max(1);
    let mut loaded = 0;
    for _ in 0..cases {
        let text = mutant(&mut rng, &sources);
        let robot = within_cap("a robot file", text, |text| {
            rpl::fuzz_support::robot_file(text, 5_000).is_some()
        });
        loaded += usize::from(robot);
    }
    // Some mutants keep a loadable robot (a number changed within its range).
    assert!(loaded > 0 || cases < 10, "{loaded} of {cases} loaded");
}

#[test]
fn mutated_cell_files_load_or_are_refused_with_a_diagnostic() {
    let mut sources = files("cells", &[".toml"]);
    sources.extend(files("programs", &[".cell.toml"]));
    let mut rng = ChaCha8Rng::seed_from_u64(0x5250_4c24);
    let cases = (cases() / 10).max(1);
    let mut loaded = 0;
    for _ in 0..cases {
        let text = mutant(&mut rng, &sources);
        let cell = within_cap("a cell file", text, |text| {
            rpl::fuzz_support::cell_file(text, 5_000).is_some()
        });
        loaded += usize::from(cell);
    }
    assert!(loaded > 0 || cases < 10, "{loaded} of {cases} loaded");
}

/// Inputs the loops (or cargo fuzz) once crashed on, kept as regression tests:
/// `tests/fuzz_regressions/*.robot.toml`, `*.cell.toml` and `*.rpl`.
#[test]
fn inputs_found_by_fuzzing_stay_fixed() {
    let dir = format!("{}/tests/fuzz_regressions", env!("CARGO_MANIFEST_DIR"));
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .expect("the regressions directory")
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .collect();
    paths.sort();
    assert!(!paths.is_empty());
    let robot = rpl::robot::builtin_robot("puma560").unwrap();
    let cell = rpl::cell::builtin_cell("tower").unwrap();
    for path in paths {
        let text = std::fs::read_to_string(&path).unwrap();
        let name = path.display().to_string();
        let (robot, cell) = (robot.clone(), cell.clone());
        within_cap(&name.clone(), text, move |text| {
            if name.ends_with(".robot.toml") {
                rpl::fuzz_support::robot_file(text, 5_000);
            } else if name.ends_with(".cell.toml") {
                rpl::fuzz_support::cell_file(text, 5_000);
            } else {
                for servo in [
                    rpl::sim::servo::ServoMode::Ideal,
                    rpl::sim::servo::ServoMode::Pid,
                ] {
                    rpl::fuzz_support::run_program(text, &robot, &cell, servo, 20_000);
                }
            }
        });
    }
}
