//! Rendered syntax diagnostics (insta snapshots, no colour, width 80) for distinct error cases.
//! Each case also states the codes it must produce, checked independently of the snapshot.

use rpl::parser::parse;

/// Wraps statement lines in a program.
fn program(body: &str) -> String {
    format!(".PROGRAM t()\n{body}\n.END\n")
}

fn render(source: &str) -> (String, Vec<&'static str>) {
    let parse = parse(source);
    let mut out = String::new();
    for diagnostic in &parse.diagnostics {
        out.push_str(&rpl::diagnostic::render_plain(
            &diagnostic.with_source("case.rpl", source),
        ));
    }
    let codes = parse.diagnostics.iter().map(|d| d.code.as_str()).collect();
    (out, codes)
}

fn check(name: &str, source: &str, expected_codes: &[&str]) {
    let (rendered, codes) = render(source);
    let expected: Vec<String> = expected_codes
        .iter()
        .map(|code| format!("rpl::syntax::{code}"))
        .collect();
    assert_eq!(codes, expected, "codes of case {name}:\n{rendered}");
    insta::with_settings!({ prepend_module_to_snapshot => false, omit_expression => true, description => source }, {
        insta::assert_snapshot!(format!("syntax@{name}"), rendered);
    });
}

macro_rules! cases {
    ($($name:ident: $source:expr => [$($code:literal),*];)*) => {
        $(
            #[test]
            fn $name() {
                check(stringify!($name), &$source, &[$($code),*]);
            }
        )*
    };
}

cases! {
    bad_format_letter: program("    TYPE /Q3, x") => ["bad_format"];
    format_decimals_not_taken: program("    TYPE /I5.2, x") => ["bad_format"];
    format_slash_alone: program("    TYPE \"a\", /") => ["bad_format"];
    format_space_after_slash: program("    TYPE / F8.2, x") => ["bad_format"];
    misplaced_format_in_function: program("    x = SIN(/F8.2)") => ["misplaced_format"];
    misplaced_format_operand: program("    DELAY /F3") => ["misplaced_format"];
    missing_expression_after_assign: program("    x = ") => ["expected_expression"];
    motion_without_operand: program("    MOVE") => ["operand_count"];
    misspelled_keyword_transposed: program("    MVOE p1") => ["unknown_statement"];
    keyword_as_set_target: program("    SET grasp = TRANS(500, 0, 300, 0, 180, 0)") => ["keyword_as_name"];
    keyword_as_assigned_name: program("    move = 3") => ["keyword_as_name"];
    keyword_as_indexed_name: program("    speed[2] = 50") => ["keyword_as_name"];
    keyword_as_operand: program("    x = tool + 1") => ["keyword_as_name"];
    misspelled_keyword_signal: program("    SIGANL 1, -2") => ["unknown_statement"];
    if_without_end: program("    IF x > 1 THEN\n        MOVE a") => ["unclosed_block"];
    if_without_then: program("    IF x > 1\n        MOVE a\n    END") => ["expected_token"];
    assign_in_if_condition: program("    IF x = 1 THEN\n        MOVE a\n    END") => ["assign_in_condition"];
    assign_in_while_condition: program("    WHILE n = 0 DO\n        n = n + 1\n    END") => ["assign_in_condition"];
    assign_in_motion_guard: program("    MOVES p UNTIL SIG(1001) = TRUE") => ["assign_in_condition"];
    end_without_block: program("    MOVE a\n    END") => ["unmatched_end"];
    end_closes_do: program("    DO\n        MOVE a\n    END") => ["mismatched_end"];
    until_without_do: program("    MOVE a\n    UNTIL x > 3") => ["unmatched_until"];
    unclosed_for: program("    FOR i = 1 TO 10\n        MOVE a") => ["unclosed_block"];
    unclosed_if_inside_do: program("    DO\n        IF x THEN\n            MOVE a\n    UNTIL done") => ["unclosed_block"];
    missing_program_end: ".PROGRAM t()\n    MOVE a\n" => ["missing_program_end"];
    program_not_ended_before_next: ".PROGRAM a()\n    MOVE p\n.PROGRAM b()\n    MOVE q\n.END\n" => ["missing_program_end"];
    else_outside_if: program("    WHILE run DO\n    ELSE\n    END") => ["misplaced_else"];
    second_else: program("    IF a THEN\n    ELSE\n    ELSE\n    END") => ["misplaced_else"];
    value_outside_case: program("    VALUE 1:\n        MOVE a") => ["misplaced_case_arm"];
    statement_before_value: program("    CASE n OF\n        MOVE a\n    VALUE 1:\n        MOVE b\n    END") => ["statement_before_value"];
    value_after_any: program("    CASE n OF\n    ANY\n        MOVE a\n    VALUE 2:\n        MOVE b\n    END") => ["misplaced_case_arm"];
    declaration_after_statement: program("    MOVE a\n    AUTO REAL n") => ["declaration_after_statement"];
    invalid_character: program("    x = 3 @ 4") => ["invalid_character", "trailing_tokens"];
    unterminated_string: program("    TYPE \"hello") => ["unterminated_string"];
    unknown_function: program("    x = SINN(30)") => ["unknown_function"];
    unsupported_function: program("    IF PENDANT(1) THEN 10") => ["unsupported_function"];
    unsupported_statement_warning: program("    MOVET p, 50\n    MOVE a") => ["unsupported_statement"];
    movec_missing_target: program("    MOVEC via") => ["operand_count"];
    drive_extra_operand: program("    DRIVE 1, 20, 50, 7") => ["operand_count"];
    modifier_on_move: program("    MOVE p ALWAYS") => ["invalid_modifier"];
    until_on_delay: program("    DELAY 1 UNTIL SIG(1001)") => ["until_not_allowed"];
    invalid_assignment_target: program("    SET a + b = 3") => ["invalid_target"];
    label_operand_not_integer: program("    GOTO 1.5") => ["invalid_label"];
    step_label_too_large: program("70000 MOVE a") => ["invalid_label"];
    missing_close_paren: program("    x = SIN(30") => ["expected_token"];
    operand_after_break: program("    BREAK now") => ["operand_count"];
    trailing_tokens_after_else: program("    IF a THEN\n    ELSE MOVE b\n    END") => ["trailing_tokens"];
    two_operands_without_comma: program("    MOVE a b") => ["expected_token"];
    statement_outside_program: "MOVE a\nMOVE b\n.PROGRAM t()\n.END\n" => ["statement_outside_program"];
    end_directive_outside_section: ".END\n" => ["unmatched_directive_end"];
    unknown_directive: ".PROGRAM t()\n.FOO\n.END\n" => ["unknown_directive"];
    bad_program_header: ".PROGRAM (a, b)\n.END\n" => ["invalid_program_header"];
    transformation_short: ".LOCATIONS\n p1  0 -1 0 -1 0 0\n  0 0 -1 480 0\n.END\n" => ["invalid_data_entry"];
    real_with_string: ".REALS\n z  \"high\"\n.END\n" => ["invalid_data_entry"];
    compare_where_assign_expected: program("    x == 5") => ["expected_token"];
    react_program_is_number: program("    REACT 1001, 5") => ["invalid_operand"];
    statement_cannot_start_with_operator: program("    + x") => ["expected_statement"];
    blocks_nested_too_deep: program(&format!("{}    MOVE a\n{}", "    IF a THEN\n".repeat(65), "    END\n".repeat(65))) => ["nesting_too_deep"];
    expression_nested_too_deep: program(&format!("    x = {}1{}", "(".repeat(40), ")".repeat(40))) => ["nesting_too_deep"];
    every_error_in_one_pass: program("    MOVE\n    x = (1 +\n    IF a = b THEN\n    END\n    SIGNAL\n    DELAY") => ["operand_count", "expected_expression", "assign_in_condition", "operand_count", "operand_count"];
}

/// Every keyword that can be mistaken for a name gets `keyword_as_name` where it is assigned or
/// read, and both names its help suggests parse cleanly in its place.
#[test]
fn every_keyword_used_as_a_name_gets_a_working_rename() {
    use rpl::lexer::Kw;
    let structural = [
        "THEN", "ELSE", "END", "DO", "UNTIL", "TO", "STEP", "OF", "BY", "VALUE", "ANY", "OR",
        "XOR", "AND", "BOR", "BXOR", "MOD", "BAND",
    ];
    // Keywords that are values or functions in an expression (TRUE, PI, HERE, SPEED(1),
    // ACCEL(1)) are not misread there.
    let values = [
        "NOT", "TRUE", "FALSE", "ON", "OFF", "PI", "NULL", "HERE", "SPEED", "ACCEL",
    ];
    for keyword in Kw::ALL {
        let word = keyword.as_str().to_ascii_lowercase();
        if structural.contains(&keyword.as_str()) {
            continue;
        }
        let mut sources = vec![program(&format!("    {word} = 3"))];
        if !values.contains(&keyword.as_str()) {
            sources.push(program(&format!("    x = {word} + 1")));
        }
        for source in sources {
            let diagnostics = parse(&source).diagnostics;
            let codes: Vec<&str> = diagnostics.iter().map(|d| d.code.as_str()).collect();
            assert_eq!(codes, ["rpl::syntax::keyword_as_name"], "{source}");
            let help = diagnostics[0].help.clone().unwrap();
            let suggested: Vec<&str> = help.split('`').skip(1).step_by(2).take(2).collect();
            assert_eq!(
                suggested,
                [format!("my.{word}"), format!("{word}.1")],
                "{help}"
            );
            for name in suggested {
                let renamed = source.replacen(&format!(" {word} "), &format!(" {name} "), 1);
                let diagnostics = parse(&renamed).diagnostics;
                assert!(diagnostics.is_empty(), "{renamed}: {diagnostics:?}");
            }
        }
    }
}
