//! The language server's speed on a 5,000-line module (issue 19): diagnostics after a
//! one-character edit (target ≤ 20 ms), hover and completion (≤ 5 ms). The server is driven
//! through its message API, as `rpl lsp` drives it, without the stdio framing.

use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use lsp_server::{Message, Notification, Request, RequestId};
use rpl::lsp::Server;
use rpl::lsp::dry_run::Unavailable;
use rpl::lsp::transport::Incoming;
use serde_json::{Value, json};

const URI: &str = "file:///bench/cell.rpl";

/// A module of exactly `lines` lines: programs of 101 lines (declarations, loops, IF blocks,
/// CALLs, motions, TYPE) and a `.LOCATIONS` section.
fn module(lines: usize) -> String {
    let mut text = String::new();
    let push = |text: &mut String, line: String| {
        text.push_str(&line);
        text.push('\n');
    };
    let programs = (lines - 52) / 101;
    for p in 0..programs {
        push(
            &mut text,
            format!(".PROGRAM cell.{p}(n, $why)   ; station {p}"),
        );
        push(&mut text, "    AUTO REAL i, total".to_string());
        push(&mut text, "    total = 0".to_string());
        for k in 0..12 {
            push(&mut text, format!("{}  FOR i = 1 TO n", 10 + k));
            push(&mut text, format!("        total = total + i * {k}.5"));
            push(&mut text, format!("        IF total > {} THEN", 100 * k));
            push(
                &mut text,
                format!("            MOVE SHIFT(p{} BY 0, 0, i)", k % 50),
            );
            push(&mut text, "        ELSE".to_string());
            push(
                &mut text,
                format!("            CALL cell.{}(i, $why)", (p + 1) % programs),
            );
            push(&mut text, "        END".to_string());
            push(&mut text, "    END".to_string());
        }
        push(&mut text, "    TYPE $why, total".to_string());
        push(&mut text, ".END".to_string());
    }
    push(&mut text, ".LOCATIONS".to_string());
    for k in 0..50 {
        push(
            &mut text,
            format!("p{k}  0 -1 0  -1 0 0  0 0 -1  {} 0 500", 400 + k),
        );
    }
    push(&mut text, ".END".to_string());
    while text.lines().count() < lines {
        push(&mut text, "; padding".to_string());
    }
    text
}

fn message(method: &str, id: Option<i32>, params: Value) -> Incoming {
    Incoming::Message(match id {
        Some(id) => Message::Request(Request::new(
            RequestId::from(id),
            method.to_string(),
            params,
        )),
        None => Message::Notification(Notification::new(method.to_string(), params)),
    })
}

fn open_server(text: &str) -> Server {
    let mut server = Server::new(Box::new(Unavailable));
    server.set_debounce(std::time::Duration::ZERO);
    let now = Instant::now();
    server.handle(
        message("initialize", Some(0), json!({"capabilities": {}})),
        now,
    );
    server.handle(message("initialized", None, json!({})), now);
    server.handle(
        message(
            "textDocument/didOpen",
            None,
            json!({"textDocument": {"uri": URI, "languageId": "rpl", "version": 1, "text": text}}),
        ),
        now,
    );
    server.flush(now);
    server.take_output();
    server
}

fn bench(c: &mut Criterion) {
    let text = module(5_000);
    assert_eq!(text.lines().count(), 5_000);
    // Where an edit's time goes: the parse, the whole analysis (parse, index, exports), the
    // static checks.
    c.bench_function("lsp phase: parse, 5,000 lines", |b| {
        b.iter(|| black_box(rpl::parser::parse(&text)))
    });
    c.bench_function("lsp phase: analysis, 5,000 lines", |b| {
        b.iter(|| black_box(rpl::lsp::workspace::Analysis::new(&text)))
    });
    let parsed = rpl::parser::parse(&text);
    let external = rpl::check::External::default();
    c.bench_function("lsp phase: static checks, 5,000 lines", |b| {
        b.iter(|| black_box(rpl::check::check_module_with(&parsed.module, &external)))
    });
    let mut server = open_server(&text);
    // The edit: a digit added to, then removed from, a `total = total + i * 9.5` line in the
    // middle of the module.
    let line = (2_500..)
        .find(|&n| text.lines().nth(n).unwrap().contains("total = total + i *"))
        .unwrap();
    let line_text = text.lines().nth(line).unwrap();
    let column = line_text.find('*').unwrap() + 2;
    let mut version = 1;
    let mut grow = true;
    c.bench_function("lsp diagnostics after a one-character edit, 5,000 lines", |b| {
        b.iter(|| {
            version += 1;
            let range = if grow {
                json!({"start": {"line": line, "character": column}, "end": {"line": line, "character": column}})
            } else {
                json!({"start": {"line": line, "character": column}, "end": {"line": line, "character": column + 1}})
            };
            let change = json!({"range": range, "text": if grow { "1" } else { "" }});
            grow = !grow;
            let now = Instant::now();
            server.handle(
                message(
                    "textDocument/didChange",
                    None,
                    json!({"textDocument": {"uri": URI, "version": version}, "contentChanges": [change]}),
                ),
                now,
            );
            server.flush(now);
            black_box(server.take_output())
        })
    });
    // The published diagnostics are those of the module (no error: a clean module).
    let published = server.diagnostics(&URI.parse().unwrap());
    assert!(published.is_empty(), "{published:?}");
    // A digit typed into a location's x in `.LOCATIONS`: the section is re-parsed alone, the
    // static checks run whole (the sections give the programs' types).
    let data_line = text.lines().position(|l| l.starts_with("p25 ")).unwrap();
    let data_column = text.lines().nth(data_line).unwrap().find("425").unwrap() + 1;
    let mut grow = true;
    c.bench_function("lsp diagnostics after a one-character edit in .LOCATIONS, 5,000 lines", |b| {
        b.iter(|| {
            version += 1;
            let end = data_column + usize::from(!grow);
            let change = json!({
                "range": {"start": {"line": data_line, "character": data_column}, "end": {"line": data_line, "character": end}},
                "text": if grow { "1" } else { "" },
            });
            grow = !grow;
            let now = Instant::now();
            server.handle(
                message(
                    "textDocument/didChange",
                    None,
                    json!({"textDocument": {"uri": URI, "version": version}, "contentChanges": [change]}),
                ),
                now,
            );
            server.flush(now);
            black_box(server.take_output())
        })
    });

    let mut id = 1;
    // `total` in `total = total + ...`.
    let hover_column = line_text.find("total +").unwrap();
    c.bench_function("lsp hover on a variable, 5,000 lines", |b| {
        b.iter(|| {
            id += 1;
            server.handle(
                message(
                    "textDocument/hover",
                    Some(id),
                    json!({"textDocument": {"uri": URI}, "position": {"line": line, "character": hover_column}}),
                ),
                Instant::now(),
            );
            black_box(server.take_output())
        })
    });
    let move_line = (line..)
        .find(|&n| text.lines().nth(n).unwrap().contains("MOVE SHIFT"))
        .unwrap();
    c.bench_function("lsp hover on a location (pose and IK), 5,000 lines", |b| {
        let column = text.lines().nth(move_line).unwrap().find("(p").unwrap() + 1;
        b.iter(|| {
            id += 1;
            server.handle(
                message(
                    "textDocument/hover",
                    Some(id),
                    json!({"textDocument": {"uri": URI}, "position": {"line": move_line, "character": column}}),
                ),
                Instant::now(),
            );
            black_box(server.take_output())
        })
    });
    c.bench_function("lsp completion in an expression, 5,000 lines", |b| {
        b.iter(|| {
            id += 1;
            server.handle(
                message(
                    "textDocument/completion",
                    Some(id),
                    json!({"textDocument": {"uri": URI}, "position": {"line": line, "character": column}}),
                ),
                Instant::now(),
            );
            black_box(server.take_output())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
