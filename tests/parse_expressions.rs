//! Expressions: the spec's precedence (section 2, loosest first: `OR XOR`, `AND`, `NOT`,
//! comparisons, `+ - BOR BXOR`, `* / MOD BAND`, `^`, unary `-`, `:`), literals, calls, arrays.

mod common;

use rpl::parser::{parse_expression, parse_statement_line};

fn check(source: &str, expected: &str) {
    let (expr, diagnostics) = parse_expression(source);
    let codes: Vec<_> = diagnostics.iter().map(|d| d.code.as_str()).collect();
    assert!(codes.is_empty(), "diagnostics {codes:?} for {source:?}");
    let rendered = expr.as_ref().map(common::expr).unwrap_or_default();
    assert_eq!(rendered, expected, "source: {source:?}");
}

fn codes(source: &str) -> Vec<&'static str> {
    parse_expression(source)
        .1
        .iter()
        .map(|d| d.code.as_str())
        .collect()
}

#[test]
fn precedence_levels_loosest_first() {
    check("a OR b AND c", "(OR a (AND b c))");
    check("a XOR b OR c", "(OR (XOR a b) c)");
    check("NOT a == b", "(NOT (== a b))");
    check("a AND NOT b OR c", "(OR (AND a (NOT b)) c)");
    check("a == b + c", "(== a (+ b c))");
    check("1 + 2 * 3", "(+ 1 (* 2 3))");
    check("a BOR b BAND c", "(BOR a (BAND b c))");
    check("a BXOR b * c", "(BXOR a (* b c))");
    check("x MOD 3 == 0", "(== (MOD x 3) 0)");
    check("2 * 3 ^ 2", "(* 2 (^ 3 2))");
    // Unary minus binds tighter than `^` (spec order), `:` tighter still.
    check("-2 ^ 2", "(^ (neg 2) 2)");
    check("-a:b", "(neg (: a b))");
    check("a:b ^ 2", "(^ (: a b) 2)");
}

#[test]
fn associativity() {
    check("a - b - c", "(- (- a b) c)");
    check("a / b * c", "(* (/ a b) c)");
    check("2 ^ 3 ^ 2", "(^ 2 (^ 3 2))");
    check("a:b:c", "(: (: a b) c)");
    check("a < b == c", "(== (< a b) c)");
    check("NOT NOT a", "(NOT (NOT a))");
    check("- -a", "(neg (neg a))");
}

#[test]
fn comparison_operators() {
    check(
        "a <> b AND c <= d AND e >= f",
        "(AND (AND (<> a b) (<= c d)) (>= e f))",
    );
    check("a < b OR a > b", "(OR (< a b) (> a b))");
}

#[test]
fn literals_and_constants() {
    check("12", "12");
    check("3.5", "3.5");
    check(".5", "0.5");
    check("1e-3", "0.001");
    check("\"say \"\"hi\"\"\"", "\"say \\\"hi\\\"\"");
    check("TRUE", "TRUE");
    check("off", "OFF");
    check("PI", "PI");
}

#[test]
fn calls_and_built_ins() {
    check("SIN(30) + COS(60)", "(+ (SIN 30) (COS 60))");
    check(
        "TRANS(480,0,500,0,180,-90)",
        "(TRANS 480 0 500 0 180 (neg 90))",
    );
    check("SHIFT(t BY 10, 0, -5)", "(SHIFT t BY 10 0 (neg 5))");
    check("SHIFT(t BY , , 10)", "(SHIFT t BY _ _ 10)");
    check("$MID($s, 1, 2)", "($MID $s 1 2)");
    check("#PPOINT(1,2)", "(#PPOINT 1 2)");
    check("HAND()", "(HAND)");
    check("HERE", "HERE");
    check("HERE()", "(HERE)");
    check("NULL", "NULL");
    check("RANDOM", "RANDOM");
    check("SPEED(2)", "(SPEED 2)");
    check("MOD(7, 3)", "(MOD 7 3)");
    check("$ENCODE(\"x=\", x)", "($ENCODE \"x=\" x)");
    check("INVERSE(frame):part", "(: (INVERSE frame) part)");
    check("DISTANCE(HERE, pick)", "(DISTANCE HERE pick)");
    check("LEN($s) > 0", "(> (LEN $s) 0)");
}

#[test]
fn arrays() {
    check("a[1]", "(index a 1)");
    check("a[i, j + 1, 2]", "(index a i (+ j 1) 2)");
    check("$names[0] + \"x\"", "(+ (index $names 0) \"x\")");
    check("#pts[n]", "(index #pts n)");
}

#[test]
fn unknown_functions_are_reported_and_kept() {
    let (expr, diagnostics) = parse_expression("FOO(1) + 2");
    assert_eq!(
        expr.as_ref().map(common::expr).as_deref(),
        Some("(+ (?FOO 1) 2)")
    );
    assert_eq!(diagnostics.len(), 1);
    assert_eq!(
        diagnostics[0].code.as_str(),
        "rpl::syntax::unknown_function"
    );
    assert_eq!(codes("PENDANT(1)"), ["rpl::syntax::unsupported_function"]);
    assert!(codes("STATE(1)").is_empty());
}

#[test]
fn malformed_expressions_are_reported() {
    assert_eq!(codes("1 +"), ["rpl::syntax::expected_expression"]);
    assert_eq!(codes(""), ["rpl::syntax::expected_expression"]);
    assert_eq!(codes("SIN(30"), ["rpl::syntax::expected_token"]);
    assert_eq!(codes("1 2"), ["rpl::syntax::trailing_tokens"]);
    assert_eq!(codes("a[1,2,3,4]"), ["rpl::syntax::expected_token"]);
}

#[test]
fn spans_cover_the_source_text() {
    let source = "a + SIN(30)";
    let (expr, _) = parse_expression(source);
    let expr = expr.expect("parses");
    assert_eq!(expr.span.text(source), "a + SIN(30)");
    let rpl::ast::ExprKind::Binary { rhs, op_span, .. } = &expr.kind else {
        panic!("expected a binary expression")
    };
    assert_eq!(op_span.text(source), "+");
    assert_eq!(rhs.span.text(source), "SIN(30)");
}

#[test]
fn one_statement_lines_for_the_monitor() {
    let (stmt, diagnostics) = parse_statement_line("MOVE p1");
    assert!(diagnostics.is_empty());
    assert_eq!(
        stmt.as_ref().map(common::stmt).as_deref(),
        Some("(MOVE p1)")
    );
    let (stmt, _) = parse_statement_line("IF a THEN 10");
    assert_eq!(
        stmt.as_ref().map(common::stmt).as_deref(),
        Some("(IF a GOTO 10)")
    );
    let (_, diagnostics) = parse_statement_line("WHILE a DO");
    assert_eq!(diagnostics[0].code.as_str(), "rpl::syntax::unclosed_block");
}
