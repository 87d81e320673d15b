//! The editor extension under editors/vscode: its TextMate grammar names every keyword and
//! function of the lexer and parser tables, its manifest declares the server's file
//! extensions, and (when node is installed) its grammar tests (vscode-tmgrammar-test) and
//! indentation rules pass. The node parts skip, saying why, where node or the extension's
//! node_modules (`npm ci` in editors/vscode) are missing, as on a fresh clone in CI.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rpl::lexer::Kw;
use rpl::parser::{Builtin, UNSUPPORTED_FUNCTIONS, UNSUPPORTED_STATEMENTS};

fn extension() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("editors/vscode")
}

fn json(name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(extension().join(name)).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Every `match`/`begin` regex of the grammar.
fn regexes(value: &serde_json::Value, out: &mut Vec<String>) {
    match value {
        serde_json::Value::Object(map) => {
            for (key, value) in map {
                match (key.as_str(), value) {
                    ("match" | "begin" | "end", serde_json::Value::String(text)) => {
                        out.push(text.clone())
                    }
                    _ => regexes(value, out),
                }
            }
        }
        serde_json::Value::Array(items) => items.iter().for_each(|item| regexes(item, out)),
        _ => {}
    }
}

/// Whether some regex has `word` as one alternative of a group (`(A|word|B)`).
fn names(patterns: &[String], word: &str) -> bool {
    let escaped = word.replace('$', "\\$").replace('.', "\\.");
    patterns.iter().any(|pattern| {
        pattern
            .split(['(', ')', '|', ':'])
            .any(|part| part == escaped)
    })
}

#[test]
fn the_grammar_names_every_keyword_and_function() {
    let mut patterns = Vec::new();
    regexes(&json("syntaxes/rpl.tmLanguage.json"), &mut patterns);
    let mut missing = Vec::new();
    for kw in Kw::ALL {
        if !names(&patterns, kw.as_str()) {
            missing.push(kw.as_str().to_string());
        }
    }
    for builtin in Builtin::ALL {
        if !names(&patterns, builtin.name()) {
            missing.push(builtin.name().to_string());
        }
    }
    for word in UNSUPPORTED_STATEMENTS.iter().chain(UNSUPPORTED_FUNCTIONS) {
        if !names(&patterns, word) {
            missing.push(word.to_string());
        }
    }
    assert!(missing.is_empty(), "not in the grammar: {missing:?}");
}

#[test]
fn the_manifest_declares_the_servers_extensions_and_settings() {
    let manifest = json("package.json");
    let languages = &manifest["contributes"]["languages"][0];
    let extensions: Vec<&str> = languages["extensions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_str().unwrap().trim_start_matches('.'))
        .collect();
    assert_eq!(extensions, rpl::lsp::workspace::EXTENSIONS);
    let properties = &manifest["contributes"]["configuration"]["properties"];
    // The settings the server reads (rpl::lsp::settings::Settings, camelCase).
    for key in ["rpl.robot", "rpl.cell", "rpl.dryRun", "rpl.server.path"] {
        assert!(properties[key].is_object(), "{key}");
    }
    assert_eq!(
        properties["rpl.robot"]["default"],
        rpl::robot::DEFAULT_ROBOT
    );
    let configuration = json("language-configuration.json");
    assert_eq!(configuration["comments"]["lineComment"], ";");
    // The lockfile is committed next to the manifest.
    assert!(extension().join("package-lock.json").is_file());
}

/// Runs `node ARGS` in the extension folder, bounded in time; `None` (with the reason printed)
/// when node is not installed.
fn node(args: &[&str]) -> Option<std::process::Output> {
    let child = Command::new("node")
        .args(args)
        .current_dir(extension())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn();
    let mut child = match child {
        Ok(child) => child,
        Err(err) => {
            println!("skipped: node is not installed ({err})");
            return None;
        }
    };
    let deadline = Instant::now() + Duration::from_secs(120);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("node {args:?} did not finish within 120 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    Some(child.wait_with_output().unwrap())
}

#[test]
fn indentation_rules_fit_rpl_blocks() {
    let Some(output) = node(&["test/indent.js"]) else {
        return;
    };
    assert!(
        output.status.success(),
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn textmate_grammar_tests_pass() {
    let runner = extension().join("node_modules/vscode-tmgrammar-test/dist/unit.js");
    if !runner.is_file() {
        println!(
            "skipped: {} is missing; run `npm ci` in editors/vscode to test the grammar",
            runner.display()
        );
        return;
    }
    let Some(output) = node(&[runner.to_str().unwrap(), "test/grammar/*.rpl"]) else {
        return;
    };
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success() && !stdout.contains("missing required scopes"),
        "{stdout}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    // Both sample files ran.
    assert_eq!(stdout.matches("run successfuly").count(), 2, "{stdout}");
}
