//! Format specifiers of TYPE and $ENCODE in the front end: the trees they parse to (each node
//! with its span), `/` as division after an operand, canonical formatting, and the round trip
//! parse(fmt(x)) == parse(x). Their output is tested in tests/programs/run/type_formats.rpl.

mod common;

use rpl::ast::{ExprKind, FormatKind, Item, StmtKind};
use rpl::format::format_module;
use rpl::parser::parse;

fn check(body: &str, expected: &str) {
    let (rendered, codes) = common::program_body(body);
    assert!(codes.is_empty(), "diagnostics {codes:?} for {body:?}");
    assert_eq!(rendered, expected, "source: {body:?}");
}

#[test]
fn format_items_parse_where_an_operand_starts() {
    check("TYPE /F8.2, x", "(TYPE /F8.2 x)");
    check("TYPE \"a\", /c, /n, /s", "(TYPE \"a\" /C /S /S)");
    check("TYPE /e.3, 1, /I5, /x2, /B", "(TYPE /E.3 1 /I5 /X2 /B)");
    // After an operand, `/` divides.
    check("TYPE x / 2, a/b", "(TYPE (/ x 2) (/ a b))");
    check(
        "$s = $ENCODE(/F6.1, x, \" mm\")",
        "(= $s ($ENCODE /F6.1 x \" mm\"))",
    );
}

#[test]
fn a_format_node_spans_its_text() {
    let source = ".PROGRAM t()\n    TYPE \"x\", /F10.3, x\n.END\n";
    let parsed = parse(source);
    assert!(parsed.diagnostics.is_empty(), "{:?}", parsed.diagnostics);
    let Item::Program(program) = &parsed.module.items[0] else {
        panic!("a program")
    };
    let StmtKind::Type { items } = &program.body[0].kind else {
        panic!("TYPE")
    };
    let format = items[1].as_ref().unwrap();
    assert_eq!(format.span.text(source), "/F10.3");
    match &format.kind {
        ExprKind::Format(f) => {
            assert_eq!(f.kind, FormatKind::Fixed);
            assert_eq!((f.width, f.decimals), (Some(10), Some(3)));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn formatting_is_canonical_and_round_trips() {
    let source =
        ".PROGRAM t()\n    type /f8.2,x,/c2 , /n\n    $s = $encode(/i4,n,/x3,\"|\")\n.END\n";
    let formatted = format_module(source).unwrap();
    assert_eq!(
        formatted,
        ".PROGRAM t()\n    TYPE /F8.2, x, /C2, /S\n    $s = $ENCODE(/I4, n, /X3, \"|\")\n.END\n"
    );
    assert_eq!(format_module(&formatted).unwrap(), formatted);
    let before = common::program_body("type /f8.2,x,/c2 , /n").0;
    let after = common::program_body("TYPE /F8.2, x, /C2, /S").0;
    assert_eq!(before, after);
}
