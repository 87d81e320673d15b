//! `rpl check --format sarif` output is valid SARIF 2.1.0: validated against the official
//! schema (`tests/fixtures/sarif/sarif-schema-2.1.0.json`, see its NOTICE.md) with the `boon`
//! JSON-schema crate, and checked for the locations it must carry.

use std::process::Command;

use boon::{Compiler, Schemas};
use serde_json::Value;

const SCHEMA_ID: &str =
    "https://docs.oasis-open.org/sarif/sarif/v2.1.0/errata01/os/schemas/sarif-schema-2.1.0.json";

fn schema() -> (Schemas, boon::SchemaIndex) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/sarif/sarif-schema-2.1.0.json"
    );
    let schema: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(schema["id"], SCHEMA_ID);
    let mut schemas = Schemas::new();
    let mut compiler = Compiler::new();
    compiler.add_resource(SCHEMA_ID, schema).unwrap();
    let index = compiler.compile(SCHEMA_ID, &mut schemas).unwrap();
    (schemas, index)
}

fn sarif_of(files: &[&str], extra: &[&str]) -> (i32, Value) {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut args = vec!["check".to_string(), "--format".into(), "sarif".into()];
    args.extend(extra.iter().map(|s| s.to_string()));
    args.extend(files.iter().map(|f| format!("{root}/{f}")));
    let output = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(&args)
        .output()
        .unwrap();
    let document = serde_json::from_slice(&output.stdout).expect("JSON on stdout");
    (output.status.code().unwrap_or(-1), document)
}

#[test]
fn the_log_of_a_failing_check_is_valid_sarif() {
    let (schemas, index) = schema();
    let (code, log) = sarif_of(
        &[
            "tests/programs/check/out_of_reach.rpl",
            "tests/programs/check/runtime_errors.rpl",
            "tests/programs/check/never_executed.rpl",
        ],
        &[],
    );
    assert_eq!(code, 1);
    if let Err(err) = schemas.validate(&log, index) {
        panic!("{err:#}\n{log:#}");
    }
    assert_eq!(log["version"], "2.1.0");
    let results = log["runs"][0]["results"].as_array().unwrap();
    // out_of_reach.rpl's three targets, each at its line and the target's column.
    let reach: Vec<(u64, u64)> = results
        .iter()
        .filter(|r| r["ruleId"] == "rpl::dryrun::out_of_reach")
        .map(|r| {
            let region = &r["locations"][0]["physicalLocation"]["region"];
            (
                region["startLine"].as_u64().unwrap(),
                region["startColumn"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(reach, [(4, 10), (6, 11), (7, 10)]);
    let levels: Vec<&str> = results
        .iter()
        .map(|r| r["level"].as_str().unwrap())
        .collect();
    assert!(levels.contains(&"error") && levels.contains(&"warning"));
    // Every result's rule is in the driver's rules, at its index.
    let rules = log["runs"][0]["tool"]["driver"]["rules"]
        .as_array()
        .unwrap();
    for r in results {
        let i = r["ruleIndex"].as_u64().unwrap() as usize;
        assert_eq!(rules[i]["id"], r["ruleId"]);
    }
}

#[test]
fn a_clean_check_is_valid_sarif_with_no_results() {
    let (schemas, index) = schema();
    let (code, log) = sarif_of(&["tests/programs/check/joint_limit_ok.rpl"], &["--no-run"]);
    assert_eq!(code, 0);
    schemas.validate(&log, index).unwrap();
    assert_eq!(log["runs"][0]["results"].as_array().unwrap().len(), 0);
}

#[test]
fn the_validator_rejects_what_the_schema_forbids() {
    // The validator is not vacuous: a log without `version`, or with a level SARIF does not
    // have, fails.
    let (schemas, index) = schema();
    let (_, mut log) = sarif_of(&["tests/programs/check/joint_limit.rpl"], &[]);
    schemas.validate(&log, index).unwrap();
    let mut without_version = log.clone();
    without_version.as_object_mut().unwrap().remove("version");
    assert!(schemas.validate(&without_version, index).is_err());
    log["runs"][0]["results"][0]["level"] = "fatal".into();
    assert!(schemas.validate(&log, index).is_err());
}
