//! Messages (issue 22): huge numbers print readably, no Rust debug output in messages, the
//! step budget's help names a flag that exists, contradictory `--config` is refused, a scripted
//! monitor session that ends inside `.PROGRAM` fails.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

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

fn rpl(args: &[&str]) -> Output {
    rpl_with_input(args, "")
}

fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-messages-{}-{test}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// The longest run of digits in a text (a number printed in full has hundreds).
fn longest_digit_run(text: &str) -> usize {
    text.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

#[test]
fn eval_and_type_print_huge_numbers_in_exponent_form() {
    let out = rpl(&["eval", "1.7e308"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "1.7e308");
    let out = rpl(&["eval", "-2 * 1e20"]);
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "-2e20");
    // Below 1e15 every integer still prints in full.
    let out = rpl(&["eval", "999999999999999"]);
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).trim(),
        "999999999999999"
    );
    let dir = scratch("type");
    let program = dir.join("p.rpl");
    fs::write(
        &program,
        ".PROGRAM p()\n    TYPE 1e300, \" \", TRANS(1e200, 0, 0)\n.END\n",
    )
    .unwrap();
    let out = rpl(&["run", program.to_str().unwrap(), "--cell", "empty"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(
        text(&out).starts_with("1e300 1e200 0 0 0 0 0\n"),
        "{}",
        text(&out)
    );
}

#[test]
fn diagnostics_and_tables_print_huge_numbers_in_exponent_form() {
    let out = rpl(&["ik", "--pose", "1e300,0,0,0,180,0"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(text(&out).contains("too far by 1e300 mm"), "{}", text(&out));
    assert!(longest_digit_run(&text(&out)) < 20, "{}", text(&out));
    // A prismatic joint far out: the pose table.
    let out = rpl(&["fk", "--robot", "cylindrical", "--joints", "0,1e300,300,0"]);
    assert!(longest_digit_run(&text(&out)) < 20, "{}", text(&out));
    assert!(text(&out).contains("1e300"), "{}", text(&out));
    // A setting refused at run time.
    let dir = scratch("setting");
    let program = dir.join("p.rpl");
    fs::write(
        &program,
        ".PROGRAM p()\n    MOVE TRANS(1e300, 0, 500, 0, 180, 0)\n.END\n",
    )
    .unwrap();
    let out = rpl(&["run", program.to_str().unwrap(), "--cell", "empty"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(longest_digit_run(&text(&out)) < 20, "{}", text(&out));
}

#[test]
fn run_and_check_print_huge_operands_in_exponent_form_and_never_panic() {
    // Each statement gets a huge operand where a message quotes it back: a joint target, a
    // target position, an array index, a time. `DELAY 1e300` overflowed the tick count (a
    // panic in a debug build, a delay that ended at once in a release build).
    let statements = [
        "MOVE #PPOINT(1e300, 0, 0, 0, 0, 0)",
        "DRIVE 1, 1e300, 50",
        "MOVES TRANS(1e300, 0, 0)",
        "APPRO TRANS(500, 0, 400, 0, 180, 0), 1e300",
        "DEPARTS -1e300",
        "MOVEC TRANS(500, 0, 400, 0, 180, 0), TRANS(1e300, 0, 0)",
        "x[1e300] = 1",
        "TYPE SQRT(-1e300)",
        "TYPE $CHR(1e300)",
        "DELAY 1e300",
    ];
    let dir = scratch("operands");
    let program = dir.join("p.rpl");
    for statement in statements {
        fs::write(
            &program,
            format!(
                ".PROGRAM p()\n    MOVE TRANS(500, 0, 400, 0, 180, 0)\n    {statement}\n.END\n"
            ),
        )
        .unwrap();
        let path = program.to_str().unwrap();
        for args in [
            vec!["run", path, "--cell", "empty", "--max-steps", "100000"],
            vec!["check", path, "--cell", "empty", "--steps", "100000"],
        ] {
            let out = rpl(&args);
            assert!(
                matches!(out.status.code(), Some(0..=2)),
                "{statement}: {args:?}: {}",
                text(&out)
            );
            assert!(
                longest_digit_run(&text(&out)) < 20,
                "{statement}: {args:?}: {}",
                text(&out)
            );
        }
    }
    // The delay is a wait that does not end, not one that ends at once: the step budget.
    fs::write(
        &program,
        ".PROGRAM p()\n    DELAY 1e300\n    TYPE \"after\"\n.END\n",
    )
    .unwrap();
    let out = rpl(&["run", program.to_str().unwrap(), "--max-steps", "1000"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(
        !String::from_utf8_lossy(&out.stdout).contains("after"),
        "{}",
        text(&out)
    );
    assert!(
        text(&out).contains("rpl::runtime::step_budget"),
        "{}",
        text(&out)
    );
}

/// Debug formatting (`{:?}`) prints Rust's view of a value (`Isometry { translation: ... }`,
/// strings with escapes): no message a user sees may use it. Test modules and assertions
/// are exempt.
#[test]
fn no_debug_formatting_in_user_facing_code() {
    fn visit(dir: &Path, found: &mut Vec<String>) {
        for entry in fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                visit(&path, found);
                continue;
            }
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            // `fuzz_support.rs` is the fuzzers' assertions (no user sees its messages), many
            // spread over several lines, where this line-by-line scan cannot see the assert.
            if !name.ends_with(".rs")
                || name.ends_with("_tests.rs")
                || name == "test_support.rs"
                || name == "fuzz_support.rs"
            {
                continue;
            }
            let source = fs::read_to_string(&path).unwrap();
            // A `Debug` implementation is where Debug formatting belongs (it is what `{:?}`
            // calls, never a message); its block ends at the first `}` in column 0.
            let mut in_debug_impl = false;
            for (number, line) in source.lines().enumerate() {
                // Test modules come last in a file.
                if line.trim_start().starts_with("#[cfg(test)]") {
                    break;
                }
                if line.starts_with("impl") && line.contains("Debug for ") {
                    in_debug_impl = true;
                }
                if in_debug_impl {
                    in_debug_impl = !line.starts_with('}');
                    continue;
                }
                let exempt = [
                    "assert",
                    "panic!",
                    "unreachable!",
                    "debug_assert",
                    "expect(",
                ]
                .iter()
                .any(|word| line.contains(word));
                if !exempt && (line.contains(":?}") || line.contains(":#?}")) {
                    found.push(format!(
                        "{}:{}: {}",
                        path.display(),
                        number + 1,
                        line.trim()
                    ));
                }
            }
        }
    }
    let mut found = Vec::new();
    visit(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        &mut found,
    );
    assert!(
        found.is_empty(),
        "debug formatting in messages:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_step_budget_help_names_a_flag_that_raises_it() {
    let dir = scratch("budget");
    let program = dir.join("p.rpl");
    fs::write(
        &program,
        ".PROGRAM p()\n    FOR i = 1 TO 2000\n        x = i\n    END\n    TYPE \"done\"\n.END\n",
    )
    .unwrap();
    let path = program.to_str().unwrap();
    let out = rpl(&["run", path, "--cell", "empty", "--max-steps", "500"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let report = text(&out);
    assert!(report.contains("rpl::runtime::step_budget"), "{report}");
    assert!(report.contains("step budget of 500 steps"), "{report}");
    assert!(report.contains("--max-steps"), "{report}");
    // The flag the help names does raise it.
    let out = rpl(&["run", path, "--cell", "empty", "--max-steps", "100000"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(text(&out).starts_with("done\n"), "{}", text(&out));
    let out = rpl(&["run", path, "--max-steps", "0"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
}

#[test]
fn rpl_test_takes_the_step_budget_from_the_flag_or_the_sidecar() {
    let dir = scratch("budget-test");
    let program = dir.join("loop.rpl");
    fs::write(
        &program,
        ".PROGRAM loop()\n    FOR i = 1 TO 2000\n        x = i\n    END\n.END\n",
    )
    .unwrap();
    let dir_arg = dir.to_str().unwrap();
    // Named on the command line: a test before it has golden files.
    let program_arg = program.to_str().unwrap();
    let out = rpl(&["test", program_arg, "--bless", "--max-steps", "500"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(
        text(&out).contains("step budget of 500 steps"),
        "{}",
        text(&out)
    );
    let out = rpl(&["test", program_arg, "--bless"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    fs::write(dir.join("loop.test.toml"), "max_steps = 500\n").unwrap();
    let out = rpl(&["test", dir_arg]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(
        text(&out).contains("step budget of 500 steps"),
        "{}",
        text(&out)
    );
    fs::write(dir.join("loop.test.toml"), "max_steps = 0\n").unwrap();
    let out = rpl(&["test", dir_arg]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(text(&out).contains("max_steps"), "{}", text(&out));
}

#[test]
fn contradictory_configurations_are_refused() {
    for config in [
        "lefty,righty",
        "above,below",
        "FLIP,noflip",
        "righty,above,lefty",
    ] {
        let out = rpl(&["ik", "--pose", "400,0,400,0,180,0", "--config", config]);
        assert_eq!(out.status.code(), Some(2), "{config}: {}", text(&out));
        assert!(
            text(&out).contains("contradict"),
            "{config}: {}",
            text(&out)
        );
    }
    // Saying the same twice is not a contradiction.
    let out = rpl(&[
        "ik",
        "--pose",
        "400,0,400,0,180,0",
        "--config",
        "righty,righty",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
}

#[test]
fn a_script_that_ends_inside_a_program_fails() {
    let out = rpl_with_input(&["repl"], ".PROGRAM half()\n    TYPE \"x\"\n");
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let report = text(&out);
    assert!(
        report.contains("rpl::monitor::unfinished_program"),
        "{report}"
    );
    assert!(report.contains("half"), "{report}");
    // A complete one is fine.
    let out = rpl_with_input(&["repl"], ".PROGRAM whole()\n    TYPE \"x\"\n.END\n");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
}
