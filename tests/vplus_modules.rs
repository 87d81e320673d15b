//! Several modules in one program memory (`rpl run a.v2 b.v2 --program P`, `rpl check a b`),
//! a module whose broken program does not sink the rest, and module files as Adept tools
//! write them (CR LF line ends, a form feed after each program, a final SUB character).

use std::path::PathBuf;
use std::process::{Command, Output};

use rpl::interp::{BufferHost, EngineOptions, ModuleText, RunOutcome, load_modules};
use rpl::robot::load_robot;

fn rpl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .output()
        .expect("run rpl")
}

fn module(name: &str) -> String {
    format!("{}/tests/vplus/modules/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("vplus_modules");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn two_modules_share_one_memory_of_programs_and_globals() {
    let setup = module("cell_setup.v2");
    let main = module("cell_main.v2");
    let out = rpl(&[
        "run",
        &setup,
        &main,
        "--program",
        "cell.main",
        "--cell",
        "empty",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = stdout(&out);
    // The setup module's data section (approach.height) and programs serve the main module.
    assert!(
        text.starts_with("setup: 50 mm approach\nplaced 2 parts\n"),
        "{text}"
    );
    // Each cycle: APPRO, MOVES, DEPARTS twice (pick and place): 6 motions a part.
    assert!(text.contains("12 motions"), "{text}");
    // The order of the files does not matter to the calls.
    let out = rpl(&[
        "run",
        &main,
        &setup,
        "--program",
        "cell.main",
        "--cell",
        "empty",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    // Without --program the first program of the first file runs.
    let out = rpl(&["run", &setup, &main, "--cell", "empty"]);
    assert_eq!(stdout(&out).lines().next(), Some("setup: 50 mm approach"));
    // Checked together, the main module's calls resolve in the setup module, statically and
    // in the dry run (one program memory): the parts are moved in the sibling cell, clean.
    let out = rpl(&["check", &setup, &main, "--no-run"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let out = rpl(&["check", &setup, &main]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let summary = stdout(&out);
    assert!(
        summary.contains("cell.main: cycle time 6.532 s, 12 motions"),
        "{summary}"
    );
    // The setup module's helpers, which only the main module calls, count as executed: the
    // set checks without a warning.
    assert!(
        summary.ends_with("2 files checked: 0 errors, 0 warnings\n"),
        "{summary}"
    );
    // Alone, they do not.
    let out = rpl(&["check", &main, "--no-run"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("rpl::check::undefined_program"));
}

#[test]
fn a_dry_run_reports_another_modules_error_at_the_call_that_led_there() {
    let lib = scratch("lib.v2");
    std::fs::write(
        &lib,
        ".PROGRAM lib.first()\n    TYPE \"lib\"\n.END\n.PROGRAM lib.broken()\n    x = 1\n    TYPE missing.value\n.END\n",
    )
    .unwrap();
    let app = scratch("app.v2");
    std::fs::write(
        &app,
        ".PROGRAM app()\n    TYPE \"start\"\n    CALL lib.broken()\n    TYPE \"after\"\n.END\n",
    )
    .unwrap();
    let (lib, app) = (lib.display().to_string(), app.display().to_string());
    let out = rpl(&["check", &lib, &app, "--cell", "empty", "--format", "json"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let problems: Vec<&serde_json::Value> = json["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|d| d["file"].as_str().unwrap().ends_with("app.v2"))
        .collect();
    let undefined = problems
        .iter()
        .find(|p| p["code"] == "rpl::runtime::undefined_value")
        .unwrap_or_else(|| panic!("{problems:#?}"));
    // At the CALL (app.v2 line 3), saying where in lib.v2 it happened (line 6).
    assert_eq!(undefined["line"], 3, "{undefined:#}");
    assert_eq!(undefined["program"], "app", "{undefined:#}");
    let message = undefined["message"].as_str().unwrap();
    assert!(
        message.contains("in lib.broken at") && message.ends_with("lib.v2:6)"),
        "{message}"
    );
    // Nothing of lib.v2's lines is counted in app.v2's coverage: app.v2 ran every line; and
    // lib.broken, which only app.v2 calls, is covered by app.v2's dry run.
    let never: Vec<&serde_json::Value> = json["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|d| d["code"] == "rpl::dryrun::never_executed")
        .collect();
    assert!(never.is_empty(), "{never:#?}");
    let lib_only = rpl(&["check", &lib, "--cell", "empty", "--format", "json"]);
    let json: serde_json::Value = serde_json::from_slice(&lib_only.stdout).unwrap();
    assert!(
        json["diagnostics"]
            .as_array()
            .unwrap()
            .iter()
            .any(|d| d["code"] == "rpl::dryrun::never_executed" && d["line"] == 5),
        "alone, lib.broken is never executed: {json:#}"
    );
}

#[test]
fn a_broken_program_is_not_executable_and_the_rest_runs() {
    let file = module("bad_program.v2");
    let out = rpl(&["run", &file, "--cell", "empty"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    // The syntax errors are shown, the good program runs until it calls the broken one.
    assert!(err.contains("rpl::syntax::operand_count"), "{err}");
    assert!(err.contains("rpl::syntax::unclosed_block"), "{err}");
    assert!(
        err.contains("not executable (syntax errors above): helper.bad"),
        "{err}"
    );
    assert_eq!(stdout(&out).lines().next(), Some("helper.ok gave 6"));
    assert!(err.contains("rpl::runtime::not_executable"), "{err}");
    assert!(
        err.contains("bad_program.v2:6:10"),
        "the error is at the CALL: {err}"
    );
    // Another program of the module runs alone.
    let out = rpl(&["run", &file, "--program", "other", "--cell", "empty"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stdout(&out).starts_with("other runs\n"));
    // Starting the broken one is refused like a bad input file.
    let out = rpl(&["run", &file, "--program", "helper.bad", "--cell", "empty"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("rpl::runtime::not_executable"));
}

#[test]
fn check_reports_the_syntax_errors_and_still_checks_the_other_programs() {
    let out = rpl(&["check", &module("bad_program.v2")]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1));
    assert!(err.contains("rpl::syntax::operand_count"), "{err}");
    assert!(err.contains("rpl::syntax::unclosed_block"), "{err}");
    // helper.ok's call of a program that exists nowhere is found although the module has
    // syntax errors elsewhere; main's call of helper.bad is not reported as undefined.
    assert!(err.contains("rpl::check::undefined_program"), "{err}");
    assert_eq!(
        err.matches("rpl::check::undefined_program").count(),
        1,
        "{err}"
    );
    assert!(err.contains("no.such.program"), "{err}");
}

#[test]
fn modules_as_adept_tools_write_them_load_unchanged() {
    // CR LF line ends, a form feed after each program's .END, a SUB at the end of the file.
    let text = ".PROGRAM first()\r\n\tTYPE \"first\"\r\n\tCALL second(2)\r\n.END\r\n\x0c\
                .PROGRAM second(n)\r\n\tTYPE \"second \", n * factor\r\n.END\r\n\x0c\
                .REALS\r\n factor 21\r\n.END\r\n\x1a";
    let path = scratch("adept.v2");
    std::fs::write(&path, text).unwrap();
    let path = path.to_str().unwrap();
    let out = rpl(&["run", path, "--cell", "empty"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stdout(&out).starts_with("first\nsecond 42\n"),
        "{}",
        stdout(&out)
    );
    let out = rpl(&["check", path]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stdout(&out).contains("ok"), "{}", stdout(&out));
}

#[test]
fn the_library_loads_modules_into_one_engine() {
    let setup = std::fs::read_to_string(module("cell_setup.v2")).unwrap();
    let main = std::fs::read_to_string(module("cell_main.v2")).unwrap();
    let bad = std::fs::read_to_string(module("bad_program.v2")).unwrap();
    let texts = [
        ModuleText {
            source: &setup,
            name: "cell_setup.v2",
        },
        ModuleText {
            source: &main,
            name: "cell_main.v2",
        },
        ModuleText {
            source: &bad,
            name: "bad_program.v2",
        },
    ];
    let (mut engine, loaded) = load_modules(
        &texts,
        load_robot("puma560").unwrap(),
        EngineOptions::default(),
    );
    assert_eq!(loaded.len(), 3);
    assert!(loaded[0].not_executable.is_empty() && loaded[1].not_executable.is_empty());
    assert_eq!(loaded[2].not_executable, ["helper.bad"]);
    assert_eq!(engine.is_executable("helper.bad"), Some(false));
    assert_eq!(engine.is_executable("HELPER.OK"), Some(true));
    assert_eq!(engine.is_executable("nothing"), None);
    assert_eq!(
        engine.program_names()[..2],
        ["cell.setup".to_string(), "pick.part".to_string()]
    );
    engine.start(Some("cell.main"), Vec::new()).unwrap();
    let mut host = BufferHost::default();
    let outcome = engine.run_to_end(&mut host, 5_000_000);
    assert!(matches!(outcome, RunOutcome::Finished(_)), "{outcome:?}");
    assert_eq!(host.lines, ["setup: 50 mm approach", "placed 2 parts"]);
    // A program defined twice: the first definition stays.
    let twice = ".PROGRAM cell.main()\n    TYPE \"again\"\n.END\n";
    let (_, loaded) = load_modules(
        &[
            texts[1],
            ModuleText {
                source: twice,
                name: "twice.v2",
            },
        ],
        load_robot("puma560").unwrap(),
        EngineOptions::default(),
    );
    assert_eq!(loaded[1].duplicates, ["cell.main"]);
}
