//! `rpl lsp` driven over stdio by a client in the test (tests/lsp/client.rs) against the
//! fixture workspace tests/fixtures/lsp/workspace: every feature's answer is checked against
//! what the fixture text says, counted by hand (lines are 0-based as in LSP).

#[path = "lsp/client.rs"]
mod client;

use client::{Client, fixture, fixtures, position_of, uri};
use serde_json::{Value, json};

fn doc(uri: &str, text: &str, needle: &str, skip: usize) -> Value {
    json!({"textDocument": {"uri": uri}, "position": position_of(text, needle, skip)})
}

fn codes(diagnostics: &[Value]) -> Vec<(String, u64, u64)> {
    diagnostics
        .iter()
        .map(|d| {
            (
                d["code"].as_str().unwrap_or("").to_string(),
                d["range"]["start"]["line"].as_u64().unwrap(),
                d["severity"].as_u64().unwrap(),
            )
        })
        .collect()
}

fn started() -> (Client, String, String) {
    let mut client = Client::start();
    let result = client.initialize(&fixtures(), Value::Null);
    let capabilities = &result["capabilities"];
    for provider in [
        "hoverProvider",
        "definitionProvider",
        "referencesProvider",
        "completionProvider",
        "documentFormattingProvider",
        "documentRangeFormattingProvider",
        "renameProvider",
        "semanticTokensProvider",
        "signatureHelpProvider",
        "documentSymbolProvider",
        "workspaceSymbolProvider",
        "codeActionProvider",
    ] {
        assert!(!capabilities[provider].is_null(), "no {provider}");
    }
    // The client offered no encoding: LSP's default.
    assert_eq!(capabilities["positionEncoding"], "utf-16");
    let main = uri(&fixtures().join("main.rpl"));
    let lib = uri(&fixtures().join("lib.rpl"));
    (client, main, lib)
}

#[test]
fn diagnostics_on_open_and_change_know_the_workspace() {
    let (mut client, main, _) = started();
    // main.rpl CALLs pick, which only lib.rpl defines: in the workspace, no error.
    client.open(&main, &fixture("main.rpl"));
    assert_eq!(client.diagnostics(&main), Vec::<Value>::new());

    let scratch = uri(&fixtures().join("scratch.rpl"));
    let text = ".PROGRAM s()\n    MOVE\n    FSET (5) \"x\"\n.END\n";
    client.open(&scratch, text);
    let diagnostics = client.diagnostics(&scratch);
    // Line 1: MOVE without its operand (error 1); line 2: a V+ statement RPL does not run
    // (warning 2).
    assert_eq!(
        codes(&diagnostics),
        vec![
            ("rpl::syntax::operand_count".to_string(), 1, 1),
            ("rpl::syntax::unsupported_statement".to_string(), 2, 2),
        ]
    );
    assert_eq!(diagnostics[0]["source"], "rpl");
    assert!(
        diagnostics[1]["message"]
            .as_str()
            .unwrap()
            .contains("\nhelp: "),
        "{}",
        diagnostics[1]
    );

    // An incremental edit: `MOVE` becomes `MOVE here.p` (line 1, after column 8); then the
    // static checks run: `here.p` is read before any assignment.
    client.notify(
        "textDocument/didChange",
        json!({
            "textDocument": {"uri": scratch, "version": 2},
            "contentChanges": [{"range": {"start": {"line": 1, "character": 8}, "end": {"line": 1, "character": 8}}, "text": " here.p"}],
        }),
    );
    let diagnostics = client.diagnostics(&scratch);
    assert_eq!(
        codes(&diagnostics),
        vec![
            ("rpl::check::read_before_assignment".to_string(), 1, 1),
            ("rpl::syntax::unsupported_statement".to_string(), 2, 2),
        ]
    );
    // The check's range is the name, columns 9 to 15.
    assert_eq!(
        diagnostics[0]["range"],
        json!({"start": {"line": 1, "character": 9}, "end": {"line": 1, "character": 15}})
    );

    // A CALL of a program no module defines.
    let orphan = uri(&fixtures().join("orphan.rpl"));
    client.open(&orphan, ".PROGRAM o()\n    CALL nowhere()\n.END\n");
    assert_eq!(
        codes(&client.diagnostics(&orphan)),
        vec![("rpl::check::undefined_program".to_string(), 1, 1)]
    );
    assert!(client.shutdown().success());
}

#[test]
fn hover_shows_help_types_assignments_and_poses() {
    let (mut client, main, _) = started();
    let text = fixture("main.rpl");
    client.open(&main, &text);

    let hover = client.request("textDocument/hover", doc(&main, &text, "MOVE", 0));
    let value = hover["contents"]["value"].as_str().unwrap();
    assert!(value.contains("MOVE loc [UNTIL cond]"), "{value}");
    assert!(value.contains("joint-interpolated"), "{value}");
    // The hover's range is the keyword: line 6, columns 4..8.
    assert_eq!(
        hover["range"],
        json!({"start": {"line": 6, "character": 4}, "end": {"line": 6, "character": 8}})
    );

    // `n` at `IF n < 3`: an AUTO real of main, assigned on lines 4 and 5 (1-based: `n = 0`,
    // and by reference in the CALL).
    let hover = client.request("textDocument/hover", doc(&main, &text, "n < 3", 0));
    let value = hover["contents"]["value"].as_str().unwrap();
    assert!(value.contains("AUTO variable of `main`, a real"), "{value}");
    assert!(value.contains("line 4: `n = 0`"), "{value}");
    assert!(
        value.contains("line 5: `10  CALL pick(p1, n)` (passed to a CALL by reference)"),
        "{value}"
    );

    // p1's stored numbers: x axis (0,-1,0), y axis (-1,0,0), z axis (0,0,-1) at (480,0,500):
    // Rz(0)·Ry(180)·Rz(-90) has exactly these columns, so TRANS(480,0,500,0,180,-90).
    let hover = client.request("textDocument/hover", doc(&main, &text, "p1", 1));
    let value = hover["contents"]["value"].as_str().unwrap();
    assert!(value.contains("TRANS(480, 0, 500, 0, 180, -90)"), "{value}");
    assert!(value.contains("reachable by `puma560`"), "{value}");
    // Each listed configuration's joints put the tool on p1 (forward kinematics).
    let robot = rpl::robot::load_robot("puma560").unwrap();
    let target = rpl::geometry::trans(480.0, 0.0, 500.0, 0.0, 180.0, -90.0);
    let mut solutions = 0;
    for line in value.lines().filter(|l| l.contains(": joints ")) {
        let joints: Vec<f64> = line
            .split(": joints ")
            .nth(1)
            .unwrap()
            .split(", ")
            .map(|v| v.parse().unwrap())
            .collect();
        let pose = rpl::kinematics::forward(&robot, &joints);
        // Joints are shown with 3 decimals: within a millimetre of the target.
        assert!(
            (pose.translation.vector - target.translation.vector).norm() < 1.0,
            "{line}"
        );
        solutions += 1;
    }
    assert!(solutions >= 1, "{value}");

    // #park: a precision point of 6 joint values.
    let hover = client.request("textDocument/hover", doc(&main, &text, "#park", 0));
    let value = hover["contents"]["value"].as_str().unwrap();
    assert!(value.contains("#PPOINT(0, -90, 180, 0, 90, 0)"), "{value}");

    // A function: the built-in table's line.
    let lib = uri(&fixtures().join("lib.rpl"));
    let lib_text = fixture("lib.rpl");
    client.open(&lib, &lib_text);
    let hover = client.request("textDocument/hover", doc(&lib, &lib_text, "pick", 0));
    let value = hover["contents"]["value"].as_str().unwrap();
    assert!(
        value.contains(".PROGRAM pick(loc, count)   ; approach, grip, depart"),
        "{value}"
    );
    // Nothing to say on a comment.
    let hover = client.request("textDocument/hover", doc(&lib, &lib_text, "grip", 0));
    assert_eq!(hover, Value::Null);
    assert!(client.shutdown().success());
}

#[test]
fn definition_references_symbols_and_rename_span_the_workspace() {
    let (mut client, main, lib) = started();
    let text = fixture("main.rpl");
    client.open(&main, &text);

    // CALL pick → lib.rpl, line 0, `pick` at columns 9..13.
    let definition = client.request("textDocument/definition", doc(&main, &text, "pick(", 0));
    assert_eq!(
        definition,
        json!([{"uri": lib, "range": {"start": {"line": 0, "character": 9}, "end": {"line": 0, "character": 13}}}])
    );
    // GOTO-style label: `THEN 10` → the step label on line 4.
    let definition = client.request("textDocument/definition", doc(&main, &text, "10", 1));
    assert_eq!(
        definition[0]["range"]["start"],
        json!({"line": 4, "character": 0})
    );
    // A local variable: its AUTO declaration on line 2.
    let definition = client.request("textDocument/definition", doc(&main, &text, "n < 3", 0));
    assert_eq!(
        definition[0]["range"]["start"],
        json!({"line": 2, "character": 14})
    );

    // References of `pick`: its header in lib.rpl, the CALLs in main.rpl and legacy.v2.
    let references = client.request(
        "textDocument/references",
        json!({"textDocument": {"uri": main}, "position": position_of(&text, "pick(", 0), "context": {"includeDeclaration": true}}),
    );
    let mut files: Vec<(String, u64)> = references
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["uri"]
                    .as_str()
                    .unwrap()
                    .rsplit('/')
                    .next()
                    .unwrap()
                    .to_string(),
                r["range"]["start"]["line"].as_u64().unwrap(),
            )
        })
        .collect();
    files.sort();
    assert_eq!(
        files,
        vec![
            ("legacy.v2".to_string(), 3),
            ("lib.rpl".to_string(), 0),
            ("main.rpl".to_string(), 4)
        ]
    );
    // `n`: declared on line 2, then lines 3, 4, 5, 7: five places, four without the declaration.
    let references = client.request(
        "textDocument/references",
        json!({"textDocument": {"uri": main}, "position": position_of(&text, "n = 0", 0), "context": {"includeDeclaration": false}}),
    );
    let lines: Vec<u64> = references
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["range"]["start"]["line"].as_u64().unwrap())
        .collect();
    assert_eq!(lines, vec![3, 4, 5, 7]);

    // The outline: the program (with its label) and the data section (with its entries).
    let symbols = client.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": main}}),
    );
    assert_eq!(symbols[0]["name"], "main()");
    assert_eq!(symbols[0]["children"][0]["name"], "10");
    assert_eq!(symbols[1]["name"], ".LOCATIONS");
    assert_eq!(symbols[1]["children"][0]["name"], "p1");
    assert_eq!(symbols[1]["children"][1]["name"], "#park");
    let symbols = client.request("workspace/symbol", json!({"query": "pck"}));
    assert_eq!(symbols.as_array().unwrap().len(), 1, "{symbols}");
    assert_eq!(symbols[0]["name"], "pick(loc, count)");

    // Rename pick → grab: the header in lib.rpl and both CALLs.
    let edit = client.request(
        "textDocument/rename",
        json!({"textDocument": {"uri": main}, "position": position_of(&text, "pick(", 0), "newName": "grab"}),
    );
    let changes = edit["changes"].as_object().unwrap();
    assert_eq!(changes.len(), 3, "{edit}");
    assert_eq!(
        changes[&lib],
        json!([{"range": {"start": {"line": 0, "character": 9}, "end": {"line": 0, "character": 13}}, "newText": "grab"}])
    );
    // A keyword is not a name; renaming the label to a number in use elsewhere is fine, to a
    // word is not.
    let id = client.send_request(
        "textDocument/rename",
        json!({"textDocument": {"uri": main}, "position": position_of(&text, "pick(", 0), "newName": "MOVE"}),
    );
    let response = client.response(id);
    assert_eq!(response["error"]["code"], -32803, "{response}");
    let edit = client.request(
        "textDocument/rename",
        json!({"textDocument": {"uri": main}, "position": position_of(&text, "10", 0), "newName": "20"}),
    );
    assert_eq!(
        edit["changes"][&main].as_array().unwrap().len(),
        2,
        "{edit}"
    );
    // A local variable: only main's occurrences.
    let edit = client.request(
        "textDocument/rename",
        json!({"textDocument": {"uri": main}, "position": position_of(&text, "n = 0", 0), "newName": "count.parts"}),
    );
    let changes = edit["changes"].as_object().unwrap();
    assert_eq!(changes.len(), 1);
    assert_eq!(changes[&main].as_array().unwrap().len(), 5);
    assert!(client.shutdown().success());
}

#[test]
fn completion_signature_help_formatting_and_tokens() {
    let (mut client, _, _) = started();
    let main = uri(&fixtures().join("typing.rpl"));
    let text = ".PROGRAM t(a)\n    CALL \n    x = SIN(\n    CALL pick(p1, \n.END\n";
    client.open(&main, text);
    let labels = |result: &Value| -> Vec<String> {
        result
            .as_array()
            .unwrap()
            .iter()
            .map(|item| item["label"].as_str().unwrap().to_string())
            .collect()
    };
    // After CALL: the workspace's programs with their parameters.
    let items = client.request(
        "textDocument/completion",
        json!({"textDocument": {"uri": main}, "position": {"line": 1, "character": 9}}),
    );
    let pick = items
        .as_array()
        .unwrap()
        .iter()
        .find(|item| item["label"] == "pick")
        .expect("pick offered");
    assert_eq!(pick["detail"], "pick(loc, count)");
    assert!(!labels(&items).contains(&"MOVE".to_string()));
    // At the start of a line: statements (and the program's variables).
    let items = client.request(
        "textDocument/completion",
        json!({"textDocument": {"uri": main}, "position": {"line": 1, "character": 4}}),
    );
    let names = labels(&items);
    assert!(names.contains(&"MOVE".to_string()) && names.contains(&"a".to_string()));
    // In an expression: functions, variables, the workspace's locations.
    let items = client.request(
        "textDocument/completion",
        json!({"textDocument": {"uri": main}, "position": {"line": 2, "character": 12}}),
    );
    let names = labels(&items);
    for wanted in ["SIN", "TRANS", "a", "p1", "#park"] {
        assert!(
            names.contains(&wanted.to_string()),
            "{wanted} not in {names:?}"
        );
    }

    // Signature help: SIN's one parameter; pick's second.
    let help = client.request(
        "textDocument/signatureHelp",
        json!({"textDocument": {"uri": main}, "position": {"line": 2, "character": 12}}),
    );
    assert_eq!(help["signatures"][0]["label"], "SIN(deg)");
    let help = client.request(
        "textDocument/signatureHelp",
        json!({"textDocument": {"uri": main}, "position": {"line": 3, "character": 18}}),
    );
    assert_eq!(help["signatures"][0]["label"], "CALL pick(loc, count)");
    assert_eq!(help["activeParameter"], 1);

    // Formatting: the canonical layout (keywords upper case, names lower case, 4 spaces).
    let messy = uri(&fixtures().join("messy.rpl"));
    let source = ".program Pick2()\nmove A\n  if sig(1001) then\nopeni\n end\n.end\n";
    client.open(&messy, source);
    let edits = client.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": messy}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    let formatted = apply(source, &edits);
    assert_eq!(
        formatted,
        ".PROGRAM pick2()\n    MOVE a\n    IF SIG(1001) THEN\n        OPENI\n    END\n.END\n"
    );
    // A range in the program formats the program.
    let edits = client.request(
        "textDocument/rangeFormatting",
        json!({"textDocument": {"uri": messy}, "range": {"start": {"line": 1, "character": 0}, "end": {"line": 1, "character": 3}}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    assert_eq!(apply(source, &edits), formatted);

    // Semantic tokens: `.PROGRAM` (keyword, 8 long), then `pick2` declared (function) at
    // column 9 of the same line.
    let tokens = client.request(
        "textDocument/semanticTokens/full",
        json!({"textDocument": {"uri": messy}}),
    );
    let data: Vec<u64> = tokens["data"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert_eq!(&data[..10], &[0, 0, 8, 0, 0, 0, 9, 5, 1, 1]);
    assert!(client.shutdown().success());
}

/// Applies LSP text edits (non-overlapping, any order) to a text of ASCII lines.
fn apply(text: &str, edits: &Value) -> String {
    let offset = |position: &Value| {
        let line = position["line"].as_u64().unwrap() as usize;
        let start: usize = text.split_inclusive('\n').take(line).map(str::len).sum();
        start + position["character"].as_u64().unwrap() as usize
    };
    let mut edits: Vec<(usize, usize, String)> = edits
        .as_array()
        .unwrap()
        .iter()
        .map(|edit| {
            (
                offset(&edit["range"]["start"]),
                offset(&edit["range"]["end"]),
                edit["newText"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    edits.sort_by_key(|edit| std::cmp::Reverse(edit.0));
    let mut out = text.to_string();
    for (start, end, new_text) in edits {
        out.replace_range(start..end, &new_text);
    }
    out
}

#[test]
fn malformed_messages_unknown_methods_and_lifecycle_errors_do_not_stop_it() {
    let mut client = Client::start();
    // Before initialize: ServerNotInitialized.
    let id = client.send_request("textDocument/hover", json!({}));
    assert_eq!(client.response(id)["error"]["code"], -32002);
    client.initialize(&fixtures(), json!({"robot": "scara"}));
    // Not JSON: a parse error with a null id.
    client.send_raw(b"Content-Length: 9\r\n\r\n{not json");
    let error = client.wait_for("parse error", |m| m["error"]["code"] == -32700);
    assert_eq!(error["id"], Value::Null);
    // A garbled header block, then JSON that is no message.
    client.send_raw(b"Nonsense\r\n\r\n");
    client.wait_for("header error", |m| m["error"]["code"] == -32700);
    client.send_raw(b"Content-Length: 11\r\n\r\n{\"id\": 99}\n");
    let error = client.wait_for("invalid request", |m| m["error"]["code"] == -32600);
    assert_eq!(error["id"], 99);
    // Unknown methods: an error for a request, silence for a notification.
    let id = client.send_request("rpl/unknown", json!({}));
    assert_eq!(client.response(id)["error"]["code"], -32601);
    client.notify("rpl/whatever", json!({"x": 1}));
    // Bad parameters of a known method.
    let id = client.send_request("textDocument/hover", json!({"textDocument": 5}));
    assert_eq!(client.response(id)["error"]["code"], -32602);
    // A document nobody opened and that is not on disk.
    let id = client.send_request(
        "textDocument/hover",
        json!({"textDocument": {"uri": "file:///nowhere/x.rpl"}, "position": {"line": 0, "character": 0}}),
    );
    assert_eq!(client.response(id)["error"]["code"], -32602);
    // Positions past the end of the text are clamped.
    let main = uri(&fixtures().join("main.rpl"));
    client.open(&main, &fixture("main.rpl"));
    let result = client.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": main}, "position": {"line": 4000, "character": 99}}),
    );
    assert_eq!(result, Value::Null);
    // Still answering.
    let result = client.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": main}}),
    );
    assert_eq!(result[0]["name"], "main()");
    // The code action "dry-run this program" is offered and runs `rpl check`'s dry run.
    let actions = client.request(
        "textDocument/codeAction",
        json!({"textDocument": {"uri": main}, "range": {"start": {"line": 3, "character": 0}, "end": {"line": 3, "character": 0}}, "context": {"diagnostics": []}}),
    );
    assert_eq!(actions[0]["command"]["command"], "rpl.dryRun");
    let arguments = actions[0]["command"]["arguments"].clone();
    let result = client.request(
        "workspace/executeCommand",
        json!({"command": "rpl.dryRun", "arguments": arguments}),
    );
    assert_eq!(result["ran"], true, "{result}");
    // After shutdown, requests are refused; exit then ends the process with status 0.
    let id = client.send_request("shutdown", Value::Null);
    client.response(id);
    let id = client.send_request("textDocument/hover", json!({}));
    assert_eq!(client.response(id)["error"]["code"], -32600);
    client.notify("exit", Value::Null);
    assert!(client.wait_exit().success());
}

#[test]
fn exit_without_shutdown_is_status_1_and_a_closed_input_ends_it() {
    let mut client = Client::start();
    client.initialize(&fixtures(), Value::Null);
    client.notify("exit", Value::Null);
    assert_eq!(client.wait_exit().code(), Some(1));
    let client = Client::start();
    assert_eq!(client.wait_exit().code(), Some(1));
}

#[test]
fn a_file_of_50000_lines_is_analysed_and_the_server_keeps_answering() {
    let (mut client, _, _) = started();
    let big = uri(&fixtures().join("big.rpl"));
    let mut text = String::from(".PROGRAM big()\n    AUTO REAL i\n    i = 0\n");
    for line in 0..49_996 {
        if line % 1000 == 999 {
            // Some broken lines: errors all through the file.
            text.push_str("    MOVE\n");
        } else {
            text.push_str(&format!("    i = i + {line} ; step {line}\n"));
        }
    }
    text.push_str(".END\n");
    assert_eq!(text.lines().count(), 50_000);
    client.open(&big, &text);
    let diagnostics = client.diagnostics(&big);
    // One operand_count per thousand lines.
    assert_eq!(diagnostics.len(), 49, "{:?}", codes(&diagnostics));
    assert!(
        diagnostics
            .iter()
            .all(|d| d["code"] == "rpl::syntax::operand_count")
    );
    let hover = client.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": big}, "position": {"line": 40_000, "character": 4}}),
    );
    assert!(
        hover["contents"]["value"]
            .as_str()
            .unwrap()
            .contains("AUTO variable of `big`, a real")
    );
    assert!(client.shutdown().success());
}

#[test]
fn the_dry_run_code_action_publishes_rpl_checks_problems_at_their_lines() {
    // The program of tests/programs/check/out_of_reach.rpl: its `; expect:` comments name the
    // three unreachable targets (0-based lines 3, 5 and 6), as `rpl check` reports them.
    let dir = std::env::temp_dir().join(format!("rpl-lsp-dry-run-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("reach.rpl");
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/programs/check/out_of_reach.rpl"),
    )
    .unwrap();
    std::fs::write(&path, &text).unwrap();
    let mut client = Client::start();
    client.initialize(&dir, json!({"robot": "puma560"}));
    let reach = uri(&path);
    client.open(&reach, &text);
    assert_eq!(client.diagnostics(&reach), Vec::<Value>::new());
    let result = client.request(
        "workspace/executeCommand",
        json!({"command": "rpl.dryRun", "arguments": [reach, "main"]}),
    );
    assert_eq!(result, json!({"ran": true, "problems": 3}));
    let published = client.diagnostics(&reach);
    let found: Vec<(String, u64)> = published
        .iter()
        .map(|d| {
            assert_eq!(d["source"], "rpl dry run", "{d}");
            (
                d["code"].as_str().unwrap().to_string(),
                d["range"]["start"]["line"].as_u64().unwrap(),
            )
        })
        .collect();
    let expected: Vec<(String, u64)> = [3, 5, 6]
        .into_iter()
        .map(|line| ("rpl::dryrun::out_of_reach".to_string(), line))
        .collect();
    assert_eq!(found, expected);
    assert!(client.shutdown().success());
    let _ = std::fs::remove_dir_all(&dir);
}
