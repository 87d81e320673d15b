//! Static checks: each check with cases that must be reported and cases that must not, and
//! snapshots of the rendered diagnostics.

use rpl::ast::Sigil;
use rpl::check::{
    CheckDiagnostic, External, ParamSignature, ProgramSignature, check_module, check_module_with,
};
use rpl::diagnostic::render_plain;
use rpl::parser::parse;

fn checked(source: &str, external: &External) -> Vec<CheckDiagnostic> {
    let parse = parse(source);
    assert!(
        !parse.has_errors(),
        "syntax errors: {:?}",
        parse.diagnostics
    );
    check_module_with(&parse.module, external)
}

/// The codes reported, in source order.
fn codes(source: &str) -> Vec<&'static str> {
    checked(source, &External::default())
        .iter()
        .map(CheckDiagnostic::code)
        .collect()
}

/// Every diagnostic rendered as the user sees it.
fn rendered(source: &str) -> String {
    checked(source, &External::default())
        .iter()
        .map(|diagnostic| render_plain(&*diagnostic.with_source("cell.rpl", source)))
        .collect()
}

/// A one-program module around `body` (each line indented by the caller).
fn program(body: &str) -> String {
    format!(".PROGRAM main(p)\n{body}.END\n")
}

// ---- undefined_program ----

#[test]
fn undefined_program_is_reported_with_the_nearest_name() {
    let source = ".PROGRAM main()\n    CALL get.pt()\n.END\n.PROGRAM get.put()\n.END\n";
    assert_eq!(codes(source), ["rpl::check::undefined_program"]);
    insta::assert_snapshot!("undefined_program_nearest", rendered(source));
}

#[test]
fn undefined_program_far_from_every_name_says_how_to_define_it() {
    let source = ".PROGRAM main()\n    REACT 1001, on.alarm\n    REACTE trap\n.END\n";
    let diagnostics = checked(source, &External::default());
    assert_eq!(diagnostics.len(), 2);
    insta::assert_snapshot!("undefined_program_no_nearest", rendered(source));
}

#[test]
fn programs_in_the_module_or_known_from_outside_are_defined() {
    // Case-insensitive, and a program may call itself.
    let source = ".PROGRAM main()\n    CALL GET.PUT\n    CALL main\n    CALL from.lib(1)\n.END\n\
                  .PROGRAM get.put()\n.END\n";
    assert_eq!(codes(source), ["rpl::check::undefined_program"]);
    let external = External {
        programs: vec![ProgramSignature {
            name: "FROM.LIB".to_string(),
            params: vec![ParamSignature {
                sigil: Sigil::None,
                array: false,
            }],
        }],
        globals: Vec::new(),
    };
    assert!(checked(source, &external).is_empty());
}

// ---- argument_count ----

#[test]
fn too_many_arguments_are_reported_fewer_are_allowed() {
    let source = ".PROGRAM main()\n    CALL two(1, 2, 3)\n    CALL two(1)\n    CALL two(1, 2)\n\
                  CALL two\n.END\n.PROGRAM two(a, b)\n.END\n";
    // V+ leaves omitted parameters undefined, so only the first call is wrong.
    assert_eq!(codes(source), ["rpl::check::argument_count"]);
    insta::assert_snapshot!("argument_count", rendered(source));
}

#[test]
fn argument_count_of_an_external_program_is_checked_too() {
    let source = ".PROGRAM main()\n    CALL lib.none(1)\n.END\n";
    let external = External {
        programs: vec![ProgramSignature {
            name: "lib.none".to_string(),
            params: Vec::new(),
        }],
        globals: Vec::new(),
    };
    let diagnostics = checked(source, &external);
    assert_eq!(diagnostics.len(), 1);
    assert!(matches!(
        diagnostics[0],
        CheckDiagnostic::ArgumentCount {
            expected: 0,
            given: 1,
            definition: None,
            ..
        }
    ));
}

// ---- missing_label / duplicate_label ----

#[test]
fn jumps_to_missing_labels_are_reported() {
    let source = program("    GOTO 10\n    IF p THEN 20\n    GRASP 5, 30\n    40 TYPE \"x\"\n");
    assert_eq!(codes(&source), ["rpl::check::missing_label"; 3]);
    insta::assert_snapshot!("missing_label", rendered(&source));
}

#[test]
fn labels_on_clause_lines_and_plain_lines_are_jump_targets() {
    let source = program(
        "    IF p THEN\n        GOTO 20\n    10 ELSE\n        GOTO 10\n    20 END\n    30\n    GOTO 30\n",
    );
    assert!(codes(&source).is_empty());
}

#[test]
fn a_label_used_twice_in_one_program_is_reported_not_across_programs() {
    let source = ".PROGRAM a()\n10 TYPE 1\n10 TYPE 2\n.END\n.PROGRAM b()\n10 TYPE 3\n.END\n";
    assert_eq!(codes(source), ["rpl::check::duplicate_label"]);
    insta::assert_snapshot!("duplicate_label", rendered(source));
}

// ---- duplicate_program ----

#[test]
fn a_program_defined_twice_is_a_syntax_error_at_the_second_definition() {
    // One rule for every command: the module does not load (V+'s LOAD: *Program already
    // exists*), so the static checks never see it.
    let source = ".PROGRAM pick()\n.END\n.PROGRAM place()\n.END\n.PROGRAM PICK()\n.END\n";
    let parse = parse(source);
    assert_eq!(parse.diagnostics.len(), 1);
    let error = &parse.diagnostics[0];
    assert_eq!(error.code.as_str(), "rpl::syntax::duplicate_program");
    assert_eq!(error.span.text(source), "PICK");
    assert_eq!(error.secondary[0].0.text(source), "pick");
    assert!(check_module_with(&parse.module, &External::default()).is_empty());
    insta::assert_snapshot!(
        "duplicate_program",
        render_plain(&error.with_source("cell.rpl", source))
    );
}

// ---- type_mismatch ----

#[test]
fn strings_where_reals_are_required_are_reported() {
    let source = program(
        "    AUTO $s\n    $s = \"1\"\n    DELAY $s\n    x = \"a\" - 1\n    y = SIN($s)\n    \
         SPEED $s ALWAYS\n",
    );
    assert_eq!(codes(&source), ["rpl::check::type_mismatch"; 4]);
    insta::assert_snapshot!("type_mismatch_string_for_real", rendered(&source));
}

#[test]
fn reals_where_strings_or_locations_are_required_are_reported() {
    let source = ".PROGRAM main()\n    AUTO REAL r\n    r = 1\n    $s = 5\n    n = LEN(r)\n    \
                  MOVE r\n    CALL say(r)\n.END\n.PROGRAM say($text)\n.END\n";
    let found: Vec<(&str, &str)> = checked(source, &External::default())
        .iter()
        .map(|d| match d {
            CheckDiagnostic::TypeMismatch {
                expected, found, ..
            } => (*expected, *found),
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(
        found,
        [
            ("a string", "a real"),
            ("a string", "a real"),
            ("a location", "a real"),
            ("a string", "a real"),
        ]
    );
}

#[test]
fn well_typed_and_uncertain_expressions_are_not_reported() {
    // `+` joins strings, VAL and $ENCODE convert, a declared LOC is a location, and a plain
    // name with no evidence (`q`, a parameter) could be anything: none is reported.
    let source = program(
        "    AUTO LOC spot\n    AUTO $s\n    $s = \"a\" + $ENCODE(1)\n    x = VAL($s) + 1\n    \
         SET spot = TRANS(1, 2, 3)\n    MOVE spot\n    MOVE p\n    TYPE $s, x, p\n    \
         IF $s == \"a\" THEN\n    END\n",
    );
    assert!(codes(&source).is_empty(), "{}", rendered(&source));
}

#[test]
fn conflicting_evidence_about_a_plain_name_is_not_reported() {
    // `v` is assigned a real and also SET as a location: its type is not certain.
    let source = program("    v = 1\n    SET v = HERE\n    MOVE v\n    DELAY v\n");
    assert!(codes(&source).is_empty(), "{}", rendered(&source));
}

// ---- precision_point_as_transformation ----

#[test]
fn precision_points_where_transformations_are_required_are_reported() {
    let source = program(
        "    HERE #p\n    TOOL #p\n    MOVE #p:TRANS(0, 0, 5)\n    SET t = INVERSE(#p)\n    \
         SET u = SHIFT(#p BY 0, 0, 10)\n",
    );
    assert_eq!(
        codes(&source),
        ["rpl::check::precision_point_as_transformation"; 4]
    );
    insta::assert_snapshot!("precision_point_as_transformation", rendered(&source));
}

#[test]
fn precision_points_as_motion_targets_and_decompose_sources_are_fine() {
    let source = program(
        "    AUTO REAL j[6]\n    HERE #p\n    MOVE #p\n    MOVES #p\n    APPRO #p, 50\n    \
         DECOMPOSE j[] = #p\n    SET #q = #PPOINT(0, -90, 180, 0, 90, 0)\n    \
         z = DZ(#p) + DISTANCE(#p, HERE)\n",
    );
    assert!(codes(&source).is_empty(), "{}", rendered(&source));
}

// ---- read_before_assignment ----

#[test]
fn an_auto_variable_read_before_any_assignment_is_reported_once() {
    let source = program("    AUTO REAL a, b\n    b = a + 1\n    TYPE a\n    a = 2\n    TYPE a\n");
    assert_eq!(codes(&source), ["rpl::check::read_before_assignment"]);
    insta::assert_snapshot!("read_before_assignment", rendered(&source));
}

#[test]
fn assignment_on_some_path_is_enough() {
    // Assigned in one IF branch, in a loop body (read after the loop, or in the next
    // iteration), by FOR, by PROMPT, or by a CALL passing it by reference: all may be assigned.
    let source = program(
        "    AUTO a, b, c, d, e, f\n    IF p THEN\n        a = 1\n    END\n    TYPE a\n    \
         WHILE p DO\n        TYPE b\n        b = 1\n    END\n    FOR c = 1 TO 3\n    END\n    \
         TYPE c\n    PROMPT \"d?\", d\n    TYPE d\n    CALL fill(e, f[])\n    TYPE e, f[1]\n",
    ) + ".PROGRAM fill(x, y[])\n.END\n";
    assert!(codes(&source).is_empty(), "{}", rendered(&source));
}

#[test]
fn a_while_condition_is_read_on_entry_before_the_body_assigns() {
    // The body assigns x, but the first evaluation of the condition comes before it.
    let source = program("    AUTO x\n    WHILE x < 3 DO\n        x = 1\n    END\n");
    assert_eq!(codes(&source), ["rpl::check::read_before_assignment"]);
    // A DO body runs first: its UNTIL condition sees the assignment.
    let source = program("    AUTO x\n    DO\n        x = 1\n    UNTIL x > 0\n");
    assert!(codes(&source).is_empty(), "{}", rendered(&source));
}

#[test]
fn deeply_nested_loops_are_checked_in_linear_time() {
    // 60 nested WHILE loops: a fixpoint per loop would take 2^60 walks.
    let depth = 60;
    let mut body = String::from("    AUTO x, y\n    y = 0\n");
    body.push_str(&"    WHILE y DO\n".repeat(depth));
    body.push_str("    TYPE x\n    x = 1\n");
    body.push_str(&"    END\n".repeat(depth));
    // x is read in the innermost body before its assignment, but an earlier iteration of that
    // loop may have assigned it: no report.
    assert!(codes(&program(&body)).is_empty());
}

#[test]
fn defined_is_not_a_read_and_parameters_are_assigned() {
    let source =
        program("    AUTO x\n    IF DEFINED(x) THEN\n        TYPE \"set\"\n    END\n    TYPE p\n");
    assert!(codes(&source).is_empty(), "{}", rendered(&source));
}

#[test]
fn a_goto_over_the_assignment_is_followed() {
    // Forward jump skips `x = 1`: at label 10 no path has assigned x.
    let forward = program("    AUTO x\n    GOTO 10\n    x = 1\n10  TYPE x\n");
    assert_eq!(codes(&forward), ["rpl::check::read_before_assignment"]);
    // Backward jump after `x = 1`: the second arrival at label 10 has x assigned.
    let backward =
        program("    AUTO x\n10  IF p THEN\n        TYPE x\n    END\n    x = 1\n    GOTO 10\n");
    assert!(codes(&backward).is_empty(), "{}", rendered(&backward));
    // Code after an unconditional jump is reachable only through its label.
    let dead = program("    AUTO x\n    RETURN\n    TYPE x\n");
    assert!(codes(&dead).is_empty(), "{}", rendered(&dead));
}

#[test]
fn a_global_is_reported_only_when_nothing_can_assign_it() {
    let source = ".PROGRAM main()\n    TYPE never.set, set.elsewhere, target.z, from.monitor\n\
                  .END\n.PROGRAM other()\n    set.elsewhere = 1\n.END\n.REALS\n target.z 1\n.END\n";
    assert_eq!(codes(source), ["rpl::check::read_before_assignment"; 2]);
    let external = External {
        programs: Vec::new(),
        globals: vec!["FROM.MONITOR".to_string()],
    };
    let names: Vec<String> = checked(source, &external)
        .iter()
        .map(|d| match d {
            CheckDiagnostic::ReadBeforeAssignment { name, .. } => name.clone(),
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(names, ["never.set"]);
    insta::assert_snapshot!("read_before_assignment_global", rendered(source));
}

// ---- a clean module ----

#[test]
fn a_clean_pick_and_place_module_has_no_diagnostics() {
    let source = "\
.PROGRAM get.put(q.init, q.getput, $action)
    AUTO REAL tries
    tries = 0
10  APPRO q.getput, 50
    MOVES q.getput
    IF $action == \"get\" THEN
        CLOSEI
        GRASP 5, 20
    ELSE
        OPENI
    END
    DEPARTS 50
    MOVE q.init
    RETURN
20  tries = tries + 1
    IF tries < 3 THEN 10
    FAIL \"nothing caught\"
.END
.PROGRAM main()
    CALL get.put(start, pick, \"get\")
    CALL get.put(start, place, \"put\")
.END
.LOCATIONS
 start   1 0 0 0 1 0
         0 0 1 400 0 300
 pick    1 0 0 0 1 0
         0 0 1 400 200 100
 place   1 0 0 0 1 0
         0 0 1 400 -200 100
.END
";
    assert!(
        check_module(&parse(source).module).is_empty(),
        "{}",
        rendered(source)
    );
}

// ---- robustness ----

mod support;

#[test]
fn checks_and_formatter_survive_mangled_programs() {
    use rand::{Rng, SeedableRng};
    // Pieces that break structure: unbalanced blocks and brackets, stray prefixes, labels.
    const PIECES: &[&str] = &[
        "(",
        ")",
        "[",
        "]",
        "END\n",
        "\n",
        "GOTO 10",
        "10 ",
        "$",
        "#",
        ",",
        "\"",
        ";",
        "IF x THEN\n",
        "DO\n",
        "CALL q(a[], , (b))\n",
        ":",
        "NOT",
        "-",
        "UNTIL",
        ".END\n",
        ".REALS\n",
        "\x0c",
    ];
    let cases: usize = std::env::var("RPL_PROPTEST_CASES")
        .ok()
        .and_then(|text| text.parse().ok())
        .unwrap_or(100);
    let seeds: Vec<String> = support::program_files(&["programs", "tests"])
        .iter()
        .map(|path| std::fs::read_to_string(path).unwrap())
        .collect();
    assert!(!seeds.is_empty());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0xC4EC);
    let mut formatted = 0;
    for _ in 0..cases {
        let mut text = seeds[rng.random_range(0..seeds.len())].clone();
        for _ in 0..rng.random_range(1..6) {
            let mut at = rng.random_range(0..=text.len());
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            if rng.random_range(0..2) == 0 {
                text.insert_str(at, PIECES[rng.random_range(0..PIECES.len())]);
            } else {
                let mut end = (at + rng.random_range(1..20)).min(text.len());
                while !text.is_char_boundary(end) {
                    end -= 1;
                }
                text.replace_range(at..end, "");
            }
        }
        let parsed = parse(&text);
        // The checks run on any tree, error nodes included (they skip them), without panicking.
        let _ = check_module(&parsed.module);
        if let Ok(once) = rpl::format::format_module(&text) {
            formatted += 1;
            assert_eq!(rpl::format::format_module(&once).unwrap(), once, "{text}");
            assert!(
                support::without_spans(&parse(&once).module)
                    == support::without_spans(&parsed.module),
                "formatting changed the meaning of\n{text}"
            );
        }
    }
    // Some mutations keep the module valid, so the idempotence branch is exercised.
    assert!(formatted > 0);
}
