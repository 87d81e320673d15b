//! Data-driven tests of `rpl check`'s dry run: every `tests/programs/check/*.rpl` is dry-run on
//! its robot (a sibling `NAME.robot.toml`, else `; robot: R`, else `puma560`) in its cell (a
//! sibling `NAME.cell.toml`, else `; cell: C`, else `empty`), and the problems found, as
//! (code, line) pairs, must be exactly those its `; expect: code, code` comments list, each at
//! the line of its comment. `; steps: N` sets the step budget, `; configs: lefty,below` the
//! configuration tried where the program sets none. For each detection there is a program that
//! triggers it and one (`NAME_ok.rpl`, expecting nothing) that does not.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use rpl::cell::load_cell;
use rpl::dryrun::configs::parse_request;
use rpl::dryrun::{Options, ProgramReport, run};
use rpl::robot::load_robot;

struct Case {
    expected: BTreeSet<(String, u32)>,
    robot: String,
    cell: String,
    options: Options,
}

fn directive<'a>(source: &'a str, key: &str) -> Option<&'a str> {
    source.lines().find_map(|line| {
        line.trim_start()
            .strip_prefix(';')
            .map(str::trim_start)
            .and_then(|c| c.strip_prefix(key))
            .map(str::trim)
    })
}

fn case(path: &Path, source: &str) -> Case {
    let mut expected = BTreeSet::new();
    for (index, line) in source.lines().enumerate() {
        if let Some(at) = line.find("; expect:") {
            for code in line[at + "; expect:".len()..].split(',') {
                expected.insert((code.trim().to_string(), index as u32 + 1));
            }
        }
    }
    let sibling = |ext: &str| {
        let p = path.with_extension(ext);
        p.is_file().then(|| p.display().to_string())
    };
    // The cell by the rule every command uses (`cell::program_cell_choice`): the sibling file,
    // else the `; cell:` directive (in the place of --cell), else `empty`.
    let cell = rpl::cell::program_cell_choice(Some(path), directive(source, "cell:")).spec();
    let robot = sibling("robot.toml")
        .or_else(|| directive(source, "robot:").map(str::to_string))
        .unwrap_or_else(|| "puma560".into());
    let mut options = Options::default();
    if let Some(steps) = directive(source, "steps:") {
        options.step_budget = steps.parse().expect("a step count");
    }
    if let Some(words) = directive(source, "configs:") {
        options.config = Some(parse_request(words).expect("configuration words"));
    }
    Case {
        expected,
        robot,
        cell,
        options,
    }
}

fn check(path: &Path) -> Result<(), String> {
    let source = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let case = case(path, &source);
    let parse = rpl::parser::parse(&source);
    if parse.has_errors() {
        return Err(format!("syntax errors: {:?}", parse.diagnostics));
    }
    let robot = load_robot(&case.robot).map_err(|e| e.to_string())?;
    let cell = load_cell(&case.cell).map_err(|e| e.to_string())?;
    let name = path.display().to_string();
    let report: ProgramReport = run(&parse.module, &source, &name, &robot, &cell, &case.options);
    let found: BTreeSet<(String, u32)> = report
        .problems
        .iter()
        .map(|p| (p.code.clone(), p.line))
        .collect();
    if found != case.expected {
        let listing: Vec<String> = report
            .problems
            .iter()
            .map(|p| format!("  line {} {}: {}", p.line, p.code, p.message))
            .collect();
        return Err(format!(
            "expected {:?}\n  found {:?}\n{}",
            case.expected,
            found,
            listing.join("\n")
        ));
    }
    Ok(())
}

#[test]
fn every_check_program_reports_exactly_its_expected_problems() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/programs/check");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "rpl"))
        .collect();
    files.sort();
    assert!(files.len() >= 20, "only {} programs", files.len());
    // Two workers: the programs are independent.
    let failures: Vec<String> = std::thread::scope(|scope| {
        let (first, second) = files.split_at(files.len() / 2);
        let worker = |part: &[PathBuf]| {
            part.iter()
                .filter_map(|p| check(p).err().map(|e| format!("{}: {e}", p.display())))
                .collect::<Vec<_>>()
        };
        let a = scope.spawn(move || worker(first));
        let b = scope.spawn(move || worker(second));
        let mut out = a.join().unwrap();
        out.extend(b.join().unwrap());
        out
    });
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn every_detection_has_a_program_that_triggers_it_and_one_that_does_not() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/programs/check");
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let Some(stem) = path.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        if path.extension().is_some_and(|e| e == "rpl") && !stem.ends_with("_ok") {
            let ok = dir.join(format!("{stem}_ok.rpl"));
            assert!(ok.is_file(), "{} has no {}", path.display(), ok.display());
            let source = std::fs::read_to_string(&ok).unwrap();
            assert!(
                !source.contains("; expect:"),
                "{} must expect nothing",
                ok.display()
            );
        }
    }
}
