//! `rpl check` as a user runs it: exit status, the summary lines, the JSON, JUnit and SARIF
//! forms, `--program`, `--syntax-only` against `--no-run`, `--perturb`, `--configs all`, and
//! output that does not depend on the number of threads.

use std::process::Command;

fn root() -> &'static str {
    env!("CARGO_MANIFEST_DIR")
}

fn program(name: &str) -> String {
    format!("{}/tests/programs/check/{name}", root())
}

fn rpl(args: &[&str], threads: Option<&str>) -> (i32, String, String) {
    let mut command = Command::new(env!("CARGO_BIN_EXE_rpl"));
    command.args(args);
    if let Some(n) = threads {
        command.env("RAYON_NUM_THREADS", n);
    }
    let output = command.output().expect("run rpl");
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

fn temp_file(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("rpl-cli-check-dry-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

#[test]
fn errors_fail_the_check_warnings_do_not() {
    let (code, stdout, stderr) = rpl(&["check", &program("out_of_reach.rpl")], None);
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(stdout.contains("3 errors, 0 warnings"), "{stdout}");
    assert!(stderr.contains("too far by 2155.2 mm"), "{stderr}");
    let (code, stdout, _) = rpl(&["check", &program("never_executed.rpl")], None);
    assert_eq!(code, 0, "{stdout}");
    assert!(stdout.contains("0 errors, 2 warnings"), "{stdout}");
    // A summary line per file and one for the run.
    let (_, stdout, _) = rpl(
        &[
            "check",
            &program("out_of_reach.rpl"),
            &program("never_executed.rpl"),
        ],
        None,
    );
    assert!(
        stdout.contains("rpl check: 2 files checked: 3 errors, 2 warnings"),
        "{stdout}"
    );
    assert!(
        // Five motion statements, three of them refused: two ran (as `rpl run` counts).
        stdout.contains("main: cycle time 1.604 s, 2 motions (3 refused)"),
        "{stdout}"
    );
}

#[test]
fn bad_usage_and_unreadable_input_exit_two() {
    let file = program("joint_limit_ok.rpl");
    for args in [
        vec!["check", &file, "--syntax-only", "--no-run"],
        vec!["check", &file, "--perturb", "tool=2cm"],
        vec!["check", &file, "--robot", "no-such-robot"],
        vec!["check", &file, "--samples", "0"],
        vec!["check", "/nonexistent/prog.rpl"],
    ] {
        let (code, _, stderr) = rpl(&args, None);
        assert_eq!(code, 2, "{args:?}: {stderr}");
    }
}

#[test]
fn syntax_only_is_the_parser_alone_and_no_run_adds_the_static_checks() {
    let file = temp_file("static.rpl", ".PROGRAM main()\n    CALL nowhere()\n.END\n");
    let (code, stdout, _) = rpl(&["check", &file, "--syntax-only"], None);
    assert_eq!(code, 0, "{stdout}");
    let (code, _, stderr) = rpl(&["check", &file, "--no-run"], None);
    assert_eq!(code, 1);
    assert!(stderr.contains("rpl::check::undefined_program"), "{stderr}");
    // The dry run meets the same CALL, and does not report it twice.
    let (code, stdout, _) = rpl(&["check", &file, "--format", "json"], None);
    assert_eq!(code, 1);
    let document: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(document["errors"], 1, "{document:#}");
}

#[test]
fn json_has_one_object_per_problem_and_each_program_s_report() {
    let file = temp_file(
        "calls.rpl",
        ".PROGRAM main()\n    MOVE TRANS(500, 0, 300, 0, 180, 0)\n    CALL far(3000)\n.END\n\
         .PROGRAM far(x)\n    MOVE TRANS(x, 0, 300, 0, 180, 0)\n.END\n",
    );
    let (code, stdout, _) = rpl(&["check", &file, "--format", "json"], None);
    assert_eq!(code, 1);
    let document: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let problems = document["diagnostics"].as_array().unwrap();
    assert_eq!(problems.len(), 1, "{document:#}");
    let p = &problems[0];
    assert_eq!(p["code"], "rpl::dryrun::out_of_reach");
    assert_eq!(p["severity"], "error");
    assert_eq!(p["file"], file.as_str());
    // `x, 0, ...` of line 6: the target expression starts at column 10.
    assert_eq!(
        (p["line"].as_u64(), p["column"].as_u64()),
        (Some(6), Some(10))
    );
    assert!(p["span"]["start"].as_u64().unwrap() < p["span"]["end"].as_u64().unwrap());
    assert!(p["help"].as_str().unwrap().contains("closer"));
    assert_eq!(p["program"], "far");
    assert_eq!(
        p["calls"],
        serde_json::json!([{"program": "main", "line": 3}])
    );
    let report = &document["files"][0]["programs"][0];
    assert_eq!(report["program"], "main");
    // Two motions: the first ran, the one in `far` was refused.
    assert_eq!(report["motions"], 1);
    assert_eq!(report["refused_motions"], 1);
    assert!(report["cycle_time"].as_f64().unwrap() > 0.0);
    assert!(report["tool_path"].as_f64().unwrap() > 0.0);
    assert!(report["joint_margin"]["joint"].as_u64().is_some());
    assert!(report["manipulability"]["value"].as_f64().is_some());
    assert_eq!(report["never_executed"], serde_json::json!([]));
}

#[test]
fn junit_has_one_test_case_per_program() {
    let (code, stdout, _) = rpl(
        &[
            "check",
            "--format",
            "junit",
            &program("out_of_reach.rpl"),
            &program("out_of_reach_ok.rpl"),
        ],
        None,
    );
    assert_eq!(code, 1);
    let xml = roxmltree::Document::parse(&stdout).expect("well-formed XML");
    let root = xml.root_element();
    assert_eq!(root.tag_name().name(), "testsuites");
    assert_eq!(root.attribute("tests"), Some("2"));
    assert_eq!(root.attribute("failures"), Some("1"));
    let cases: Vec<_> = root
        .descendants()
        .filter(|n| n.has_tag_name("testcase"))
        .collect();
    assert_eq!(cases.len(), 2);
    assert_eq!(cases[0].attribute("name"), Some("main"));
    let failure = cases[0]
        .children()
        .find(|n| n.has_tag_name("failure"))
        .expect("a failure");
    assert_eq!(failure.attribute("message"), Some("3 errors"));
    assert!(
        failure
            .text()
            .unwrap()
            .contains(":4:10: error[rpl::dryrun::out_of_reach]")
    );
    assert!(cases[1].children().all(|n| !n.has_tag_name("failure")));
}

#[test]
fn the_output_does_not_depend_on_the_thread_count() {
    let files: Vec<String> = [
        "out_of_reach.rpl",
        "runtime_errors.rpl",
        "never_executed.rpl",
        "grip_nothing.rpl",
        "joint_limit.rpl",
    ]
    .iter()
    .map(|f| program(f))
    .collect();
    for format in ["json", "human"] {
        let mut args = vec!["check", "--format", format];
        args.extend(files.iter().map(String::as_str));
        let one = rpl(&args, Some("1"));
        let two = rpl(&args, Some("2"));
        let four = rpl(&args, Some("4"));
        assert_eq!(one, two, "{format}");
        assert_eq!(one, four, "{format}");
    }
}

#[test]
fn program_picks_the_program_to_dry_run() {
    let file = temp_file(
        "two.rpl",
        ".PROGRAM good()\n    MOVE TRANS(500, 0, 300, 0, 180, 0)\n.END\n\
         .PROGRAM bad()\n    MOVE TRANS(3000, 0, 300, 0, 180, 0)\n.END\n",
    );
    let (code, stdout, _) = rpl(&["check", &file, "--format", "json"], None);
    // Without --program the first runs; bad() is never executed (a warning).
    assert_eq!(code, 0, "{stdout}");
    let (code, stdout, _) = rpl(
        &["check", &file, "--program", "BAD", "--format", "json"],
        None,
    );
    assert_eq!(code, 1);
    let document: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(document["files"][0]["programs"][0]["program"], "bad");
    let (code, _, stderr) = rpl(&["check", &file, "--program", "ugly"], None);
    assert_eq!(code, 1);
    assert!(stderr.contains("rpl::dryrun::no_program"), "{stderr}");
    assert!(stderr.contains("good, bad"), "{stderr}");
}

#[test]
fn perturb_finds_a_motion_that_needs_a_perfect_calibration() {
    // 2 mm inside the reach: clean as taught, out of reach with the base 5 mm off in some
    // directions, and never with a 0.1 mm error.
    let file = temp_file(
        "edge.rpl",
        ".PROGRAM edge()\n    MOVE TRANS(859, 150, 600, 0, 90, 0)\n    MOVE TRANS(500, 0, 300, 0, 180, 0)\n.END\n",
    );
    let (code, _, _) = rpl(&["check", &file], None);
    assert_eq!(code, 0);
    let (code, stdout, _) = rpl(
        &[
            "check",
            &file,
            "--perturb",
            "base=5mm",
            "--samples",
            "6",
            "--format",
            "json",
        ],
        None,
    );
    assert_eq!(code, 1);
    let document: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let perturb = &document["files"][0]["perturb"];
    assert_eq!(perturb["samples"].as_array().unwrap().len(), 6);
    let motions = perturb["motions"].as_array().unwrap();
    assert_eq!(motions.len(), 2);
    let clean = |i: usize| motions[i]["clean_samples"].as_u64().unwrap();
    assert!(clean(0) < 6, "{perturb:#}");
    assert_eq!(clean(1), 6);
    let codes: Vec<&str> = document["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["code"].as_str().unwrap())
        .collect();
    assert_eq!(codes, ["rpl::dryrun::not_robust"]);
    let (code, _, _) = rpl(
        &["check", &file, "--perturb", "base=0.1mm", "--samples", "6"],
        None,
    );
    assert_eq!(code, 0);
}

#[test]
fn the_files_after_perturb_are_files_not_frames() {
    // Two files after `--perturb`'s frames: both checked, neither taken for a frame.
    let edge = temp_file(
        "edge_after.rpl",
        ".PROGRAM edge()\n    MOVE TRANS(859, 150, 600, 0, 90, 0)\n.END\n",
    );
    let safe = temp_file(
        "safe_after.rpl",
        ".PROGRAM safe()\n    MOVE TRANS(500, 0, 300, 0, 180, 0)\n.END\n",
    );
    let (code, stdout, stderr) = rpl(
        &[
            "check",
            "--samples",
            "6",
            "--format",
            "json",
            "--perturb",
            "base=5mm",
            "tool=0mm",
            &edge,
            &safe,
        ],
        None,
    );
    assert_eq!(code, 1, "{stderr}");
    let document: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let files = document["files"].as_array().unwrap();
    assert_eq!(files.len(), 2, "{document:#}");
    let robust = |i: usize| {
        files[i]["perturb"]["motions"].as_array().unwrap()[0]["clean_samples"]
            .as_u64()
            .unwrap()
    };
    assert!(robust(0) < 6);
    assert_eq!(robust(1), 6);
    // Only frames and no file: bad usage.
    let (code, _, stderr) = rpl(&["check", "--perturb", "base=5mm"], None);
    assert_eq!(code, 2, "{stderr}");
}

#[test]
fn configs_all_reports_which_configuration_sets_run_clean() {
    // (500, 0, 300) pointing down is reachable only righty, above, flip.
    let file = temp_file(
        "configs.rpl",
        ".PROGRAM main()\n    MOVE TRANS(500, 0, 300, 0, 180, 0)\n.END\n",
    );
    let (_, stdout, _) = rpl(
        &["check", &file, "--configs", "all", "--format", "json"],
        None,
    );
    let document: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let configs = document["files"][0]["configs"].as_array().unwrap();
    assert_eq!(configs.len(), 8);
    let clean: Vec<&str> = configs
        .iter()
        .filter(|c| c["clean"] == true)
        .map(|c| c["config"].as_str().unwrap())
        .collect();
    assert_eq!(clean, ["righty,above,flip"]);
    let (_, stdout, _) = rpl(&["check", &file, "--configs", "all"], None);
    assert!(
        stdout.contains("configuration righty,above,flip: clean"),
        "{stdout}"
    );
    assert!(
        stdout.contains("configuration lefty,below,noflip: 1 error"),
        "{stdout}"
    );
    // A program that chooses its configuration is left alone.
    let (_, stdout, _) = rpl(
        &[
            "check",
            &program("other_configuration.rpl"),
            "--configs",
            "all",
        ],
        None,
    );
    assert!(
        stdout.contains("the program sets its own configurations"),
        "{stdout}"
    );
}

#[test]
fn a_file_that_cannot_be_read_is_not_counted_as_checked() {
    // "1 file checked: 0 errors" said a missing file was clean (the exit status 2 was right).
    let missing = format!("{}/no/such/file.rpl", root());
    let (code, stdout, stderr) = rpl(&["check", &missing], None);
    assert_eq!(code, 2, "{stdout}{stderr}");
    assert_eq!(
        stdout.trim_end(),
        "rpl check: 0 files checked: 0 errors, 0 warnings (1 file not checked: could not be read or loaded)"
    );
    assert!(stderr.contains("rpl::file::unreadable"), "{stderr}");
    let (code, stdout, _) = rpl(&["check", &program("never_executed.rpl"), &missing], None);
    assert_eq!(code, 2);
    assert!(
        stdout.contains(
            "rpl check: 1 file checked: 0 errors, 2 warnings (1 file not checked: could not be read or loaded)"
        ),
        "{stdout}"
    );
}
