//! "No NaN or infinity is ever a value" (docs/decisions.md) and V+'s 128-character strings
//! (issue 22): a literal that overflows is a located syntax error, an operator, function, FOR
//! loop, VAL or PROMPT whose result would overflow is a runtime error, and a string longer
//! than 128 characters is `rpl::runtime::string_overflow` (V+'s *String variable overflow*).

use rpl::diagnostic::render_plain;
use rpl::interp::{BufferHost, Engine, EngineOptions, RunOutcome, Value, load};
use rpl::parser::{parse, parse_expression};
use rpl::robot::builtin_robot;

/// The value of `source`, or the code of its error (syntax or runtime).
fn eval(source: &str) -> Result<Value, String> {
    let (expr, diagnostics) = parse_expression(source);
    if let Some(error) = diagnostics.iter().find(|d| d.is_error()) {
        return Err(error.code.as_str().to_string());
    }
    let robot = builtin_robot("puma560").unwrap();
    let mut engine = Engine::new(
        &Default::default(),
        source,
        "expression",
        robot,
        EngineOptions::default(),
    );
    engine
        .evaluate_now(&expr.unwrap(), &mut BufferHost::default())
        .map_err(|err| err.code_str())
}

/// TYPE output of a program, or its error's code and rendered text.
fn run(source: &str, inputs: &[&str]) -> Result<Vec<String>, (String, String)> {
    let robot = builtin_robot("puma560").unwrap();
    let (mut engine, _) = match load(source, "values.rpl", robot, EngineOptions::default()) {
        Ok(loaded) => loaded,
        Err(parse) => {
            let first = &parse.diagnostics[0];
            return Err((
                first.code.as_str().to_string(),
                render_plain(&first.with_source("values.rpl", source)),
            ));
        }
    };
    engine.start(None, Vec::new()).unwrap();
    let mut host = BufferHost::with_inputs(inputs.iter().copied());
    match engine.run_to_end(&mut host, 1_000_000) {
        RunOutcome::Error(err) => Err((err.code_str(), render_plain(err.as_ref()))),
        _ => Ok(host.lines),
    }
}

fn assert_finite(value: &Value) {
    match value {
        Value::Real(x) => assert!(x.is_finite(), "{x}"),
        Value::Trans(pose) => assert!(
            pose.to_homogeneous().iter().all(|x| x.is_finite()),
            "{pose}"
        ),
        Value::PPoint(q) => assert!(q.iter().all(|x| x.is_finite()), "{q:?}"),
        Value::Str(_) => {}
    }
}

#[test]
fn a_literal_that_overflows_is_a_located_syntax_error() {
    assert_eq!(
        eval("1e309").unwrap_err(),
        "rpl::syntax::number_out_of_range"
    );
    // `inf - inf` cannot be written: each literal is reported, not an "overflow" of `-`.
    let (_, diagnostics) = parse_expression("1e309 - 1e999");
    let codes: Vec<&str> = diagnostics.iter().map(|d| d.code.as_str()).collect();
    assert_eq!(
        codes,
        [
            "rpl::syntax::number_out_of_range",
            "rpl::syntax::number_out_of_range"
        ]
    );
    assert_eq!((diagnostics[0].span.start, diagnostics[0].span.end), (0, 5));
    assert_eq!(
        (diagnostics[1].span.start, diagnostics[1].span.end),
        (8, 13)
    );
    // The largest double is fine; so is a literal that underflows to 0.
    assert_eq!(
        eval("1.7976931348623157e308").unwrap(),
        Value::Real(f64::MAX)
    );
    assert_eq!(eval("1e-400").unwrap(), Value::Real(0.0));
    // In a program and in a data section.
    let source = ".PROGRAM main()\n    x = 2E400\n.END\n.REALS\nbig 1e500\n.END\n";
    let parse = parse(source);
    let codes: Vec<&str> = parse.diagnostics.iter().map(|d| d.code.as_str()).collect();
    assert_eq!(
        codes,
        [
            "rpl::syntax::number_out_of_range",
            "rpl::syntax::number_out_of_range"
        ]
    );
    insta::assert_snapshot!(render_plain(
        &parse.diagnostics[0].with_source("big.rpl", source)
    ));
}

#[test]
fn transformations_that_overflow_are_errors() {
    for expression in [
        "TRANS(1e308,0,0):TRANS(1e308,0,0)",
        "SHIFT(TRANS(1e308,0,0) BY 1e308, 0, 0)",
        "DISTANCE(TRANS(1e308,0,0), TRANS(-1e308,0,0))",
        "INVERSE(TRANS(1.5e308, 1.5e308, 0, 45, 0, 0))",
        "RPY(1e308,0,0):RPY(1e308,0,0)",
    ] {
        match eval(expression) {
            Ok(value) => panic!("{expression} gave {value:?}"),
            Err(code) => assert_eq!(code, "rpl::runtime::overflow", "{expression}"),
        }
    }
    // Large but finite results are values.
    for expression in [
        "TRANS(1e300,0,0):TRANS(1e300,0,0)",
        "DISTANCE(TRANS(1e150,0,0), NULL)",
        "1e308 + 7e307",
    ] {
        assert_finite(&eval(expression).unwrap());
    }
}

#[test]
fn val_of_a_number_that_overflows_is_an_error() {
    assert_eq!(
        eval("VAL(\"1e309\")").unwrap_err(),
        "rpl::runtime::bad_argument"
    );
    assert_eq!(
        eval("VAL(\"-2e400 mm\")").unwrap_err(),
        "rpl::runtime::bad_argument"
    );
    // Unchanged: the leading number, 0 without one.
    assert_eq!(eval("VAL(\"12.5abc\")").unwrap(), Value::Real(12.5));
    assert_eq!(eval("VAL(\"abc\")").unwrap(), Value::Real(0.0));
    assert_eq!(eval("VAL(\"1e308\")").unwrap(), Value::Real(1e308));
}

#[test]
fn a_prompt_answer_that_overflows_is_an_error() {
    let source = ".PROGRAM main()\n    PROMPT \"How many? \", n\n    TYPE n\n.END\n";
    assert_eq!(run(source, &["42"]).unwrap(), ["42"]);
    let (code, text) = run(source, &["1e999"]).unwrap_err();
    // Not a number a real can hold: PROMPT's bad input (V+ -456), as any other non-number.
    assert_eq!(code, "rpl::runtime::bad_input", "{text}");
    assert!(text.contains("values.rpl:2"), "{text}");
}

#[test]
fn a_for_loop_that_overflows_is_an_error() {
    let source =
        ".PROGRAM main()\n    FOR x = 1e308 TO 1.7e308 STEP 1e308\n        TYPE x\n    END\n.END\n";
    let (code, text) = run(source, &[]).unwrap_err();
    assert_eq!(code, "rpl::runtime::overflow", "{text}");
    assert!(text.contains("FOR (the next value"), "{text}");
    assert!(
        text.contains("values.rpl:4"),
        "at the END that adds the STEP: {text}"
    );
}

#[test]
fn strings_hold_at_most_128_characters() {
    // Doubling in a loop exhausted memory before.
    let source = "\
.PROGRAM main()
    $s = \"ab\"
    WHILE TRUE DO
        $s = $s + $s
    END
.END
";
    let (code, text) = run(source, &[]).unwrap_err();
    assert_eq!(code, "rpl::runtime::string_overflow", "{text}");
    assert!(text.contains("256"), "the length it would have: {text}");
    assert!(text.contains("values.rpl:4"), "{text}");
    insta::assert_snapshot!(text);
    // Exactly 128 is a string.
    let source = format!(
        ".PROGRAM main()\n    $a = \"{}\"\n    $b = $a + \"{}\"\n    TYPE LEN($b)\n.END\n",
        "x".repeat(100),
        "y".repeat(28)
    );
    assert_eq!(run(&source, &[]).unwrap(), ["128"]);
    let longer = source.replace(&"y".repeat(28), &"y".repeat(29));
    assert_eq!(
        run(&longer, &[]).unwrap_err().0,
        "rpl::runtime::string_overflow"
    );
    // Functions that make strings: $ENCODE.
    assert_eq!(
        eval("$ENCODE(/X200)").unwrap_err(),
        "rpl::runtime::string_overflow"
    );
    assert_eq!(eval("LEN($ENCODE(/X128))").unwrap(), Value::Real(128.0));
    // A PROMPT answer longer than 128 characters.
    let source = ".PROGRAM main()\n    PROMPT \"Name? \", $name\n.END\n";
    let long = "n".repeat(129);
    assert_eq!(
        run(source, &[&long]).unwrap_err().0,
        "rpl::runtime::string_overflow"
    );
    assert!(run(source, &[&"n".repeat(128)]).is_ok());
}

#[test]
fn a_string_literal_longer_than_128_characters_is_a_syntax_error() {
    let source = format!(".PROGRAM main()\n    TYPE \"{}\"\n.END\n", "z".repeat(129));
    let parsed = parse(&source);
    let codes: Vec<&str> = parsed.diagnostics.iter().map(|d| d.code.as_str()).collect();
    assert_eq!(codes, ["rpl::syntax::string_too_long"]);
    // A doubled quote is one character of the value.
    let source = format!(
        ".PROGRAM main()\n    TYPE \"{}\"\"\"\n.END\n",
        "z".repeat(127)
    );
    assert!(parse(&source).diagnostics.is_empty());
}
