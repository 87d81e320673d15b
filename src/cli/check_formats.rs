//! `rpl check`'s CI formats: JUnit XML (one test case per program checked, failing with its
//! errors) and SARIF 2.1.0 (every finding a result at its source region, the call chain as
//! related locations; validated against the official schema in `tests/check_sarif.rs`).

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::check_output::{FileResult, Finding};
use crate::dryrun::Severity;

/// XML text with `& < > " '` escaped, and characters XML 1.0 cannot carry replaced by U+FFFD.
fn xml_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => out.push(c),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

fn finding_line(f: &Finding) -> String {
    format!(
        "{}:{}:{}: {}[{}]: {}",
        f.file,
        f.line,
        f.column,
        f.severity.as_str(),
        f.code,
        f.message
    )
}

/// The JUnit XML document. A test case per program dry-run (named after it, class name the
/// file; `time` is the program's simulated cycle time, so that the document is the same on
/// every run), or per file when no dry run ran (named after the last stage); its errors make a
/// `failure`, its warnings go to `system-out`. An unreadable file is a test case with an
/// `error`.
pub fn junit(results: &[FileResult]) -> String {
    let mut suites = String::new();
    let (mut tests, mut failures, mut errors) = (0, 0, 0);
    for result in results {
        let (name, time) = match result.programs.first() {
            Some(report) => (report.program.clone(), report.cycle_time),
            None => (result.stage.to_string(), 0.0),
        };
        let mut case = format!(
            "    <testcase name=\"{}\" classname=\"{}\" time=\"{time:.3}\">\n",
            xml_escape(&name),
            xml_escape(&result.name)
        );
        let (mut suite_failures, mut suite_errors) = (0, 0);
        if let Some(message) = &result.bad_input {
            suite_errors = 1;
            let _ = writeln!(
                case,
                "      <error message=\"the file could not be checked\" type=\"bad_input\">{}</error>",
                xml_escape(message)
            );
        } else {
            let error_lines: Vec<String> = result
                .findings
                .iter()
                .filter(|f| f.severity == Severity::Error)
                .map(finding_line)
                .collect();
            if let Some(first) = result
                .findings
                .iter()
                .find(|f| f.severity == Severity::Error)
            {
                suite_failures = 1;
                let _ = writeln!(
                    case,
                    "      <failure message=\"{} error{}\" type=\"{}\">{}</failure>",
                    error_lines.len(),
                    if error_lines.len() == 1 { "" } else { "s" },
                    xml_escape(&first.code),
                    xml_escape(&error_lines.join("\n"))
                );
            }
            let mut out: Vec<String> = result
                .findings
                .iter()
                .filter(|f| f.severity == Severity::Warning)
                .map(finding_line)
                .collect();
            for report in &result.programs {
                out.push(super::check_output::program_summary(report));
            }
            if !out.is_empty() {
                let _ = writeln!(
                    case,
                    "      <system-out>{}</system-out>",
                    xml_escape(&out.join("\n"))
                );
            }
        }
        case.push_str("    </testcase>\n");
        tests += 1;
        failures += suite_failures;
        errors += suite_errors;
        let _ = write!(
            suites,
            "  <testsuite name=\"{}\" tests=\"1\" failures=\"{suite_failures}\" errors=\"{suite_errors}\" skipped=\"0\" time=\"{time:.3}\">\n{case}  </testsuite>\n",
            xml_escape(&result.name)
        );
    }
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"rpl check\" tests=\"{tests}\" failures=\"{failures}\" errors=\"{errors}\">\n{suites}</testsuites>\n"
    )
}

/// A file path as a URI reference: relative paths stay relative, absolute ones become `file://`
/// URIs; characters outside the unreserved set and `/` are percent-encoded.
fn uri_of(path: &str) -> String {
    let path = path.replace('\\', "/");
    let mut out = String::new();
    if path.starts_with('/') {
        out.push_str("file://");
    }
    for byte in path.bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' | b'/' => {
                out.push(byte as char)
            }
            b => {
                let _ = write!(out, "%{b:02X}");
            }
        }
    }
    out
}

/// What a rule checks, for SARIF's rule descriptions.
fn rule_description(code: &str) -> String {
    let known = match code {
        "rpl::dryrun::out_of_reach" => "a motion's target or path is out of the robot's reach",
        "rpl::dryrun::other_configuration" => {
            "a target is reachable only in other configurations than the one requested"
        }
        "rpl::dryrun::joint_limit" => "a motion's target needs a joint beyond its limit",
        "rpl::dryrun::path_joint_limit" => {
            "a straight or circular path takes a joint beyond its limit"
        }
        "rpl::dryrun::singular" => "a motion passes through a singularity",
        "rpl::dryrun::near_singular" => "a straight or circular path passes near a singularity",
        "rpl::dryrun::configuration_change" => {
            "a straight-line motion would need a configuration change"
        }
        "rpl::dryrun::slowed" => "a motion is slowed below its programmed speed by joint limits",
        "rpl::dryrun::collision" => "the gripper or the held part hits something in the cell",
        "rpl::dryrun::link_collision" => "a link of the arm hits something in the cell",
        "rpl::dryrun::grip_nothing" => "the jaws close on nothing",
        "rpl::dryrun::part_dropped" => "a part is let go above its support and falls",
        "rpl::dryrun::no_end" => "the program does not end within the step budget",
        "rpl::dryrun::never_executed" => "statements the dry run never executed",
        "rpl::dryrun::waits_for_nothing" => {
            "a WAIT.EVENT with neither a mask nor a timeout, which does not wait"
        }
        "rpl::dryrun::not_robust" => "a motion fails with the tool or base frame slightly off",
        "rpl::dryrun::no_program" => "the program to check is not in the file",
        _ => "",
    };
    if known.is_empty() {
        let (layer, what) = code
            .strip_prefix("rpl::")
            .and_then(|rest| rest.split_once("::"))
            .unwrap_or(("rpl", code));
        format!("{layer}: {}", what.replace('_', " "))
    } else {
        known.to_string()
    }
}

fn level(severity: Severity) -> &'static str {
    match severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
    }
}

/// The SARIF 2.1.0 log: one run of the tool `rpl check`, its rules (one per code found), the
/// files as artifacts, every finding as a result.
pub fn sarif(results: &[FileResult]) -> Value {
    let mut rules: Vec<(String, Severity)> = Vec::new();
    for f in results.iter().flat_map(|r| &r.findings) {
        if !rules.iter().any(|(code, _)| code == &f.code) {
            rules.push((f.code.clone(), f.severity));
        }
    }
    let artifacts: Vec<Value> = results
        .iter()
        .map(|r| json!({"location": {"uri": uri_of(&r.name)}}))
        .collect();
    let mut out = Vec::new();
    for (artifact, result) in results.iter().enumerate() {
        for f in &result.findings {
            let rule = rules
                .iter()
                .position(|(code, _)| code == &f.code)
                .expect("every code has a rule");
            let location = json!({
                "physicalLocation": {
                    "artifactLocation": {"uri": uri_of(&f.file), "index": artifact},
                    "region": {
                        "startLine": f.line,
                        "startColumn": f.column,
                        "endLine": f.end_line,
                        "endColumn": f.end_column,
                    },
                },
            });
            let related: Vec<Value> = f
                .calls
                .iter()
                .rev()
                .enumerate()
                .map(|(id, call)| {
                    json!({
                        "id": id,
                        "message": {"text": format!("called from {} at line {}", call.program, call.line)},
                        "physicalLocation": {
                            "artifactLocation": {"uri": uri_of(&f.file), "index": artifact},
                            "region": {"startLine": call.line},
                        },
                    })
                })
                .collect();
            let mut text = f.message.clone();
            if let Some(help) = &f.help {
                text.push_str("\nhelp: ");
                text.push_str(help);
            }
            let mut entry = json!({
                "ruleId": f.code,
                "ruleIndex": rule,
                "level": level(f.severity),
                "message": {"text": text},
                "locations": [location],
            });
            if !related.is_empty() {
                entry["relatedLocations"] = json!(related);
            }
            let mut properties = serde_json::Map::new();
            if let Some(program) = &f.program {
                properties.insert("program".into(), json!(program));
            }
            if let Some(t) = f.t {
                properties.insert("t".into(), json!(t));
            }
            if !properties.is_empty() {
                entry["properties"] = Value::Object(properties);
            }
            out.push(entry);
        }
    }
    let rules: Vec<Value> = rules
        .iter()
        .map(|(code, severity)| {
            json!({
                "id": code,
                "shortDescription": {"text": rule_description(code)},
                "defaultConfiguration": {"level": level(*severity)},
            })
        })
        .collect();
    json!({
        "$schema": "https://json.schemastore.org/sarif-2.1.0.json",
        "version": "2.1.0",
        "runs": [{
            "tool": {"driver": {
                "name": "rpl check",
                "version": env!("CARGO_PKG_VERSION"),
                "rules": rules,
            }},
            "columnKind": "unicodeCodePoints",
            "artifacts": artifacts,
            "results": out,
        }],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xml_text_is_escaped() {
        assert_eq!(
            xml_escape("a<b & \"c\"'"),
            "a&lt;b &amp; &quot;c&quot;&apos;"
        );
        assert_eq!(xml_escape("x\u{1}y"), "x\u{FFFD}y");
    }

    #[test]
    fn paths_become_uri_references() {
        assert_eq!(uri_of("programs/tower.rpl"), "programs/tower.rpl");
        assert_eq!(uri_of("/tmp/my prog.rpl"), "file:///tmp/my%20prog.rpl");
        assert_eq!(uri_of("a#b.rpl"), "a%23b.rpl");
    }
}
