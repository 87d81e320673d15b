//! The server driven in-process through its message API (no stdio): what depends on several
//! documents, on the dry-run boundary, or on positions outside ASCII.

use std::time::{Duration, Instant};

use lsp_server::{Message, Notification, Request, RequestId};
use serde_json::{Value, json};

use super::dry_run::{DryRun, DryRunProblem, DryRunRequest, DryRunSeverity, Unavailable};
use super::transport::Incoming;
use super::{Output, Server};
use crate::ast::Span;

struct Harness {
    server: Server,
    now: Instant,
    next_id: i32,
}

impl Harness {
    fn new(dry_run: Box<dyn DryRun>) -> Self {
        let mut server = Server::new(dry_run);
        server.set_debounce(Duration::from_millis(50));
        let mut harness = Harness {
            server,
            now: Instant::now(),
            next_id: 1,
        };
        harness
            .request("initialize", json!({"capabilities": {}}))
            .expect("initialize");
        harness.notify("initialized", json!({}));
        harness
    }

    fn notify(&mut self, method: &str, params: Value) {
        let message = Notification::new(method.to_string(), params);
        self.server
            .handle(Incoming::Message(Message::Notification(message)), self.now);
    }

    /// Sends a request, returns its result or error.
    fn request(&mut self, method: &str, params: Value) -> Result<Value, Value> {
        let id = self.next_id;
        self.next_id += 1;
        let request = Request::new(RequestId::from(id), method.to_string(), params);
        self.server
            .handle(Incoming::Message(Message::Request(request)), self.now);
        for output in self.server.take_output() {
            if let Output::Message(Message::Response(response)) = output
                && response.id == RequestId::from(id)
            {
                return response
                    .response_result
                    .map_err(|error| json!({"code": error.code, "message": error.message}));
            }
        }
        panic!("no response to {method}");
    }

    fn open(&mut self, uri: &str, text: &str) {
        self.notify(
            "textDocument/didOpen",
            json!({"textDocument": {"uri": uri, "languageId": "rpl", "version": 1, "text": text}}),
        );
    }

    /// Lets time pass and returns the diagnostics published, by URI, in order.
    fn published(&mut self, after: Duration) -> Vec<(String, Vec<Value>)> {
        self.now += after;
        self.server.flush(self.now);
        self.server
            .take_output()
            .into_iter()
            .filter_map(|output| match output {
                Output::Message(Message::Notification(n))
                    if n.method == "textDocument/publishDiagnostics" =>
                {
                    Some((
                        n.params["uri"].as_str().unwrap().to_string(),
                        n.params["diagnostics"].as_array().unwrap().clone(),
                    ))
                }
                _ => None,
            })
            .collect()
    }
}

fn codes(diagnostics: &[Value]) -> Vec<&str> {
    diagnostics
        .iter()
        .map(|d| d["code"].as_str().unwrap_or(""))
        .collect()
}

#[test]
fn defining_a_program_in_one_document_clears_the_error_in_another() {
    let mut h = Harness::new(Box::new(Unavailable));
    h.open("untitled:a", ".PROGRAM a()\n    CALL b(1)\n.END\n");
    let published = h.published(Duration::ZERO);
    assert_eq!(published.len(), 1);
    assert_eq!(
        codes(&published[0].1),
        vec!["rpl::check::undefined_program"]
    );
    h.open("untitled:b", ".PROGRAM b(x)\n    TYPE x\n.END\n");
    // b is published at once; a again, now clean, because the programs changed.
    let published = h.published(Duration::ZERO);
    assert_eq!(
        published,
        vec![
            ("untitled:b".to_string(), vec![]),
            ("untitled:a".to_string(), vec![])
        ]
    );
    // Typing in b (debounced): nothing before the delay, then b alone (its exports did not
    // change, so a is not re-sent).
    h.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": "untitled:b", "version": 2}, "contentChanges": [{"range": {"start": {"line": 1, "character": 10}, "end": {"line": 1, "character": 10}}, "text": ", 2"}]}),
    );
    assert!(h.published(Duration::from_millis(10)).is_empty());
    assert!(
        h.published(Duration::from_millis(60)).is_empty(),
        "unchanged: not re-sent"
    );
    // Closing b (not a file): its program is gone and a's error is back.
    h.notify(
        "textDocument/didClose",
        json!({"textDocument": {"uri": "untitled:b"}}),
    );
    let published = h.published(Duration::ZERO);
    assert!(published.contains(&("untitled:b".to_string(), vec![])));
    let a = published
        .iter()
        .find(|(uri, _)| uri == "untitled:a")
        .unwrap();
    assert_eq!(codes(&a.1), vec!["rpl::check::undefined_program"]);
}

#[test]
fn positions_count_utf16_units_after_non_ascii_text() {
    let mut h = Harness::new(Box::new(Unavailable));
    // "é" and "𝄞" are 1 and 2 UTF-16 units: `zz` starts at unit 16 of line 1.
    h.open("untitled:u", ".PROGRAM u()\n    TYPE \"é𝄞\", zz\n.END\n");
    let published = h.published(Duration::ZERO);
    let diagnostic = &published[0].1[0];
    assert_eq!(diagnostic["code"], "rpl::check::read_before_assignment");
    assert_eq!(
        diagnostic["range"],
        json!({"start": {"line": 1, "character": 16}, "end": {"line": 1, "character": 18}})
    );
    let hover = h
        .request(
            "textDocument/hover",
            json!({"textDocument": {"uri": "untitled:u"}, "position": {"line": 1, "character": 17}}),
        )
        .unwrap();
    assert!(
        hover["contents"]["value"]
            .as_str()
            .unwrap()
            .contains("```rpl\nzz\n```")
    );
}

#[test]
fn range_formatting_touches_only_the_program_in_the_range() {
    let mut h = Harness::new(Box::new(Unavailable));
    let text = ".program one()\nmove a\n.end\n.program two()\nmove b\n.end\n";
    h.open("untitled:f", text);
    let edits = h
        .request(
            "textDocument/rangeFormatting",
            json!({"textDocument": {"uri": "untitled:f"}, "range": {"start": {"line": 4, "character": 0}, "end": {"line": 4, "character": 1}}, "options": {"tabSize": 4, "insertSpaces": true}}),
        )
        .unwrap();
    // Lines 3..5 (program two) only: the whole program's lines differ.
    assert_eq!(
        edits,
        json!([{"range": {"start": {"line": 3, "character": 0}, "end": {"line": 6, "character": 0}}, "newText": ".PROGRAM two()\n    MOVE b\n.END\n"}])
    );
    // A module with a syntax error is not formatted (null, and a message).
    h.open("untitled:g", ".PROGRAM g()\n    MOVE\n.END\n");
    let answer = h
        .request(
            "textDocument/formatting",
            json!({"textDocument": {"uri": "untitled:g"}, "options": {"tabSize": 4, "insertSpaces": true}}),
        )
        .unwrap();
    assert_eq!(answer, Value::Null);
}

#[test]
fn rename_refuses_a_name_in_use_and_goto_completes_labels() {
    let mut h = Harness::new(Box::new(Unavailable));
    let text = ".PROGRAM r()\n    AUTO n, total\n    n = 1\n    total = n\n20  GOTO \n.END\n";
    h.open("untitled:r", text);
    let error = h
        .request(
            "textDocument/rename",
            json!({"textDocument": {"uri": "untitled:r"}, "position": {"line": 2, "character": 4}, "newName": "total"}),
        )
        .unwrap_err();
    assert!(
        error["message"].as_str().unwrap().contains("already used"),
        "{error}"
    );
    let error = h
        .request(
            "textDocument/rename",
            json!({"textDocument": {"uri": "untitled:r"}, "position": {"line": 2, "character": 4}, "newName": "$n"}),
        )
        .unwrap_err();
    assert!(
        error["message"].as_str().unwrap().contains("must be"),
        "{error}"
    );
    let items = h
        .request(
            "textDocument/completion",
            json!({"textDocument": {"uri": "untitled:r"}, "position": {"line": 4, "character": 9}}),
        )
        .unwrap();
    let labels: Vec<&str> = items
        .as_array()
        .unwrap()
        .iter()
        .map(|item| item["label"].as_str().unwrap())
        .collect();
    assert_eq!(labels, vec!["20"]);
}

/// A dry run that reports one problem at the first MOVE of the first module.
struct FakeDryRun;

impl DryRun for FakeDryRun {
    fn run(&self, request: &DryRunRequest) -> Result<Vec<DryRunProblem>, String> {
        let source = &request.modules[0].source;
        let start = source.find("MOVE").ok_or("no MOVE")?;
        assert_eq!(request.robot, "puma560");
        assert_eq!(request.cell, "empty");
        Ok(vec![DryRunProblem {
            module: 0,
            span: Span::new(start, start + 4),
            code: "rpl::runtime::unreachable".to_string(),
            severity: DryRunSeverity::Error,
            message: format!("`{}` cannot reach its target", request.program),
            help: None,
        }])
    }
}

#[test]
fn the_dry_run_setting_publishes_the_dry_runs_problems_at_their_lines() {
    let mut h = Harness::new(Box::new(FakeDryRun));
    h.notify(
        "workspace/didChangeConfiguration",
        json!({"settings": {"rpl": {"dryRun": true}}}),
    );
    h.open(
        "untitled:d",
        ".PROGRAM d()\n    SPEED 50\n    MOVE TRANS(9000, 0, 0, 0, 0, 0)\n.END\n",
    );
    let published = h.published(Duration::ZERO);
    let (_, diagnostics) = published.last().unwrap();
    assert_eq!(codes(diagnostics), vec!["rpl::runtime::unreachable"]);
    assert_eq!(
        diagnostics[0]["range"]["start"],
        json!({"line": 2, "character": 4})
    );
    assert_eq!(diagnostics[0]["source"], "rpl dry run");
    // An edit drops the dry run's (now stale) results until the next save.
    h.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": "untitled:d", "version": 2}, "contentChanges": [{"range": {"start": {"line": 1, "character": 10}, "end": {"line": 1, "character": 10}}, "text": "0"}]}),
    );
    let published = h.published(Duration::from_millis(60));
    assert_eq!(published, vec![("untitled:d".to_string(), vec![])]);
    // The code action runs it again.
    let answer = h
        .request(
            "workspace/executeCommand",
            json!({"command": "rpl.dryRun", "arguments": ["untitled:d", "d"]}),
        )
        .unwrap();
    assert_eq!(answer, json!({"ran": true, "problems": 1}));
}

#[test]
fn typing_in_one_program_keeps_the_others_diagnostics_at_their_moved_lines() {
    let mut h = Harness::new(Box::new(Unavailable));
    let text = ".PROGRAM one()\n    DELAY 1\n.END\n.PROGRAM two()\n    TYPE zz\n.END\n";
    h.open("untitled:t", text);
    let published = h.published(Duration::ZERO);
    assert_eq!(
        published[0].1[0]["range"]["start"],
        json!({"line": 4, "character": 9})
    );
    // A new line typed into one's body: two's diagnostic moves one line down.
    h.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": "untitled:t", "version": 2}, "contentChanges": [{"range": {"start": {"line": 1, "character": 11}, "end": {"line": 1, "character": 11}}, "text": "\n    DELAY 2"}]}),
    );
    let published = h.published(Duration::from_millis(60));
    let diagnostics = &published[0].1;
    assert_eq!(
        codes(diagnostics),
        vec!["rpl::check::read_before_assignment"]
    );
    assert_eq!(
        diagnostics[0]["range"]["start"],
        json!({"line": 5, "character": 9})
    );
    // Hover sees the new text.
    let hover = h
        .request(
            "textDocument/hover",
            json!({"textDocument": {"uri": "untitled:t"}, "position": {"line": 2, "character": 5}}),
        )
        .unwrap();
    assert!(
        hover["contents"]["value"]
            .as_str()
            .unwrap()
            .contains("DELAY s")
    );
}

/// Every request at random positions of randomly mutated modules (non-ASCII text included):
/// each is answered, and none by a handler that failed (`InternalError`).
#[test]
fn requests_at_random_positions_of_mutated_modules_never_fail() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1919);
    let samples: Vec<String> = ["tower", "io", "feeder"]
        .iter()
        .map(|name| {
            std::fs::read_to_string(format!(
                "{}/programs/{name}.rpl",
                env!("CARGO_MANIFEST_DIR")
            ))
            .unwrap()
        })
        .collect();
    let pieces = [
        "é", "𝄞", "(", ")", "\"", "\n", ".END\n", "CALL ", "GOTO ", "#", "$", ",", "10 ",
    ];
    let methods = [
        "textDocument/hover",
        "textDocument/definition",
        "textDocument/references",
        "textDocument/completion",
        "textDocument/signatureHelp",
        "textDocument/prepareRename",
        "textDocument/rename",
        "textDocument/codeAction",
        "textDocument/rangeFormatting",
    ];
    let mut h = Harness::new(Box::new(Unavailable));
    let rounds = crate::test_support::cases(40);
    for round in 0..rounds {
        let mut text = samples[round % samples.len()].clone();
        for _ in 0..rng.random_range(0..6) {
            let mut at = rng.random_range(0..=text.len());
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            text.insert_str(at, pieces[rng.random_range(0..pieces.len())]);
        }
        let uri = format!("untitled:m{round}");
        h.open(&uri, &text);
        h.published(Duration::ZERO);
        let lines = text.lines().count() as u32 + 2;
        for method in methods {
            for _ in 0..6 {
                let position = json!({"line": rng.random_range(0..lines), "character": rng.random_range(0..90)});
                let params = json!({
                    "textDocument": {"uri": uri},
                    "position": position,
                    "newName": "renamed",
                    "context": {"includeDeclaration": true, "diagnostics": []},
                    "range": {"start": position, "end": {"line": rng.random_range(0..lines), "character": 0}},
                    "options": {"tabSize": 4, "insertSpaces": true},
                });
                if let Err(error) = h.request(method, params) {
                    assert_ne!(
                        error["code"],
                        super::codes::INTERNAL_ERROR,
                        "{method}: {error}"
                    );
                }
            }
        }
        for method in [
            "textDocument/documentSymbol",
            "textDocument/semanticTokens/full",
            "textDocument/formatting",
        ] {
            let params = json!({"textDocument": {"uri": uri}, "options": {"tabSize": 4, "insertSpaces": true}});
            if let Err(error) = h.request(method, params) {
                assert_ne!(
                    error["code"],
                    super::codes::INTERNAL_ERROR,
                    "{method}: {error}"
                );
            }
        }
    }
}
