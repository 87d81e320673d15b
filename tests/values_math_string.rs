//! Numeric and string built-in functions, with hand-worked or published expected values.

use rpl::interp::functions::{
    EncodeItem, FormatSpec, RandomSource, SplitMix64, call_pure, encode, lookup, parse_format_spec,
};
use rpl::interp::{Value, ValueError};

fn call(name: &str, args: &[Value]) -> Result<Value, ValueError> {
    call_pure(name, args, &mut SplitMix64::new(1))
}

fn f(name: &str, args: &[f64]) -> f64 {
    let args: Vec<Value> = args.iter().map(|x| Value::Real(*x)).collect();
    match call(name, &args) {
        Ok(Value::Real(x)) => x,
        other => panic!("{name}{args:?} gave {other:?}"),
    }
}

fn err(name: &str, args: &[Value]) -> ValueError {
    call(name, args).expect_err("expected an error")
}

fn s(x: &str) -> Value {
    Value::Str(x.to_string())
}

fn r(x: f64) -> Value {
    Value::Real(x)
}

fn text(v: Result<Value, ValueError>) -> String {
    match v {
        Ok(Value::Str(t)) => t,
        other => panic!("expected a string, got {other:?}"),
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn trigonometry_is_in_degrees() {
    // sin 30 = 1/2, cos 60 = 1/2, tan 45 = 1.
    assert!(close(f("SIN", &[30.0]), 0.5));
    assert!(close(f("COS", &[60.0]), 0.5));
    assert!(close(f("TAN", &[45.0]), 1.0));
    assert!(close(f("TAN", &[-45.0]), -1.0));
    // Multiples of 90 degrees are exact, not 1.2e-16.
    assert_eq!(f("SIN", &[180.0]), 0.0);
    assert_eq!(f("SIN", &[-90.0]), -1.0);
    assert_eq!(f("SIN", &[450.0]), 1.0);
    assert_eq!(f("COS", &[90.0]), 0.0);
    assert_eq!(f("COS", &[-180.0]), -1.0);
    assert_eq!(f("TAN", &[180.0]), 0.0);
    // asin 1/2 = 30, acos 1/2 = 60, acos -1 = 180.
    assert!(close(f("ASIN", &[0.5]), 30.0));
    assert!(close(f("ACOS", &[0.5]), 60.0));
    assert!(close(f("ACOS", &[-1.0]), 180.0));
    // ATAN2(y, x): (1,1) at 45, (1,-1) at 135, (-1,0) at -90, (0,-1) at 180.
    assert!(close(f("ATAN2", &[1.0, 1.0]), 45.0));
    assert!(close(f("ATAN2", &[1.0, -1.0]), 135.0));
    assert!(close(f("ATAN2", &[-1.0, 0.0]), -90.0));
    assert!(close(f("ATAN2", &[0.0, -1.0]), 180.0));
}

#[test]
fn other_numeric_functions() {
    assert!(close(f("SQRT", &[2.0]).powi(2), 2.0));
    assert_eq!(f("SQRT", &[144.0]), 12.0);
    assert_eq!(f("ABS", &[-3.25]), 3.25);
    // INT truncates toward zero.
    assert_eq!(f("INT", &[2.7]), 2.0);
    assert_eq!(f("INT", &[-2.7]), -2.0);
    assert_eq!(f("MIN", &[3.0, 1.0, 2.0]), 1.0);
    assert_eq!(f("MAX", &[3.0, -1.0]), 3.0);
    assert_eq!(f("MAX", &[-4.0]), -4.0);
    assert_eq!(f("MOD", &[7.0, 3.0]), 1.0);
    assert_eq!(f("MOD", &[-7.0, 3.0]), -1.0);
    assert_eq!(f("PI", &[]), std::f64::consts::PI);
    assert_eq!(f("pi", &[]), std::f64::consts::PI);
}

#[test]
fn numeric_domain_errors() {
    for (name, args, argument) in [
        ("SQRT", vec![r(-1.0)], 0),
        ("ASIN", vec![r(1.5)], 0),
        ("ACOS", vec![r(-1.0001)], 0),
        ("TAN", vec![r(90.0)], 0),
        ("TAN", vec![r(-270.0)], 0),
    ] {
        let e = err(name, &args);
        assert_eq!(e.code_str(), "rpl::runtime::bad_argument", "{name}");
        assert_eq!(e.argument(), Some(argument));
    }
    let e = err("MOD", &[r(1.0), r(0.0)]);
    assert_eq!(e.code_str(), "rpl::runtime::division_by_zero");
    let e = err("MAX", &[r(1.0), s("2")]);
    assert_eq!(e.code_str(), "rpl::runtime::type_mismatch");
    assert_eq!(e.argument(), Some(1));
    assert_eq!(err("ATAN2", &[r(1.0)]).code_str(), "rpl::runtime::arity");
    assert_eq!(err("PI", &[r(1.0)]).code_str(), "rpl::runtime::arity");
    assert_eq!(
        err("COSH", &[r(1.0)]).code_str(),
        "rpl::runtime::unknown_function"
    );
    // Machine functions are not pure: call_pure refuses them.
    assert_eq!(
        err("HERE", &[]).code_str(),
        "rpl::runtime::unknown_function"
    );
}

#[test]
fn splitmix64_matches_the_published_reference() {
    // Rosetta Code, "Pseudo-random numbers/Splitmix64": seed 1234567.
    let mut g = SplitMix64::new(1234567);
    let want = [
        6457827717110365317u64,
        3203168211198807973,
        9817491932198370423,
        4593380528125082431,
        16408922859458223821,
    ];
    for w in want {
        assert_eq!(g.next_u64(), w);
    }
}

#[test]
fn random_is_seeded_uniform_and_deterministic() {
    // RANDOM maps the top 53 bits of the next output into [0, 1).
    let mut g = SplitMix64::new(1234567);
    let Ok(Value::Real(first)) = call_pure("RANDOM", &[], &mut g) else {
        panic!("RANDOM did not give a real");
    };
    assert_eq!(first, (6457827717110365317u64 >> 11) as f64 / 2f64.powi(53));
    let mut a = SplitMix64::new(42);
    let mut b = SplitMix64::new(42);
    let n = 20_000;
    let mut sum = 0.0;
    for _ in 0..n {
        let x = a.next_unit();
        assert_eq!(x, b.next_unit());
        assert!((0.0..1.0).contains(&x));
        sum += x;
    }
    // The mean of n uniform draws has standard deviation 1/sqrt(12 n) = 0.002; allow 5 sigma.
    assert!(
        (sum / n as f64 - 0.5).abs() < 0.01,
        "mean {}",
        sum / n as f64
    );
}

#[test]
fn mid_is_one_based() {
    assert_eq!(text(call("$MID", &[s("ABCDEFG"), r(3.0), r(2.0)])), "CD");
    assert_eq!(text(call("$mid", &[s("ABCDEFG"), r(1.0), r(1.0)])), "A");
    assert_eq!(text(call("$MID", &[s("ABC"), r(2.0), r(10.0)])), "BC");
    assert_eq!(text(call("$MID", &[s("ABC"), r(5.0), r(2.0)])), "");
    assert_eq!(text(call("$MID", &[s("ABC"), r(2.0)])), "BC");
    assert_eq!(text(call("$MID", &[s("ABC"), r(2.0), r(0.0)])), "");
    let e = err("$MID", &[s("ABC"), r(0.0), r(1.0)]);
    assert_eq!(e.code_str(), "rpl::runtime::bad_argument");
    assert_eq!(e.argument(), Some(1));
    assert_eq!(
        err("$MID", &[s("ABC"), r(1.0), r(-1.0)]).argument(),
        Some(2)
    );
    assert_eq!(err("$MID", &[s("ABC"), r(1.5), r(1.0)]).argument(), Some(1));
    assert_eq!(
        err("$MID", &[r(1.0), r(1.0)]).code_str(),
        "rpl::runtime::type_mismatch"
    );
}

#[test]
fn len_chr_asc() {
    assert_eq!(f_str("LEN", "hello"), 5.0);
    assert_eq!(f_str("LEN", ""), 0.0);
    assert_eq!(text(call("$CHR", &[r(65.0)])), "A");
    assert_eq!(text(call("$CHR", &[r(10.0)])), "\n");
    assert_eq!(
        err("$CHR", &[r(256.0)]).code_str(),
        "rpl::runtime::bad_argument"
    );
    assert_eq!(
        err("$CHR", &[r(65.5)]).code_str(),
        "rpl::runtime::bad_argument"
    );
    assert_eq!(f_str("ASC", "ABC"), 65.0);
    let Ok(Value::Real(c)) = call("ASC", &[s("ABC"), r(3.0)]) else {
        panic!()
    };
    assert_eq!(c, 67.0);
    let Ok(Value::Real(c)) = call("ASC", &[s("ABC"), r(4.0)]) else {
        panic!()
    };
    assert_eq!(c, -1.0);
}

fn f_str(name: &str, arg: &str) -> f64 {
    match call(name, &[s(arg)]) {
        Ok(Value::Real(x)) => x,
        other => panic!("{name}({arg:?}) gave {other:?}"),
    }
}

#[test]
fn val_reads_the_leading_number() {
    assert_eq!(f_str("VAL", "12.5mm"), 12.5);
    assert_eq!(f_str("VAL", "  -3e2"), -300.0);
    assert_eq!(f_str("VAL", "abc"), 0.0);
    assert_eq!(f_str("VAL", ""), 0.0);
    assert_eq!(f_str("VAL", "1e"), 1.0);
    assert_eq!(f_str("VAL", ".5"), 0.5);
    assert_eq!(f_str("VAL", "+7."), 7.0);
    assert_eq!(f_str("VAL", "-"), 0.0);
    assert_eq!(f_str("VAL", "250.9 mm"), 250.9);
}

fn fmt(spec: &str, x: f64) -> String {
    encode(&[
        EncodeItem::Format(parse_format_spec(spec, 0).unwrap()),
        EncodeItem::Value(Value::Real(x)),
    ])
    .unwrap()
}

#[test]
fn encode_formats() {
    // `$ENCODE(/F6.2, x)` as in a public V+ drawing program: 6 columns, 2 decimals.
    assert_eq!(fmt("/F6.2", 4.56789), "  4.57");
    assert_eq!(fmt("/F8.2", 1234.5), " 1234.50");
    assert_eq!(fmt("/f6.2", -0.001), "  0.00");
    assert_eq!(fmt("/F4.2", 123.456), "****");
    assert_eq!(fmt("/F.1", 2.25), "2.2");
    assert_eq!(fmt("/E10.3", 12345.678), " 1.235E+04");
    assert_eq!(fmt("/E.2", 0.00123), "1.23E-03");
    assert_eq!(fmt("/G8.2", 4.56789), "    4.57");
    assert_eq!(fmt("/G8.2", 1e9), "1.00E+09");
    assert_eq!(fmt("/I4", 7.6), "   8");
    assert_eq!(fmt("/I", -12.0), "-12");
    assert_eq!(fmt("/H4", 255.0), "  FF");
    assert_eq!(fmt("/O", 8.0), "10");
    assert_eq!(fmt("/D", 2.5), "2.5");
}

#[test]
fn encode_mixes_strings_numbers_and_layout() {
    let items = [
        EncodeItem::Value(s("x =")),
        EncodeItem::Format(FormatSpec::Spaces(2)),
        EncodeItem::Format(parse_format_spec("/F5.1", 1).unwrap()),
        EncodeItem::Value(r(2.25)),
        EncodeItem::Value(r(-1.0)),
        EncodeItem::Format(FormatSpec::Default),
        EncodeItem::Value(r(3.0)),
        EncodeItem::Format(FormatSpec::NewLines(1)),
    ];
    // The /F5.1 format applies to both numbers after it until /D; 2.25 is exactly
    // representable, and Rust rounds ties to even: 2.2.
    assert_eq!(encode(&items).unwrap(), "x =    2.2 -1.03\n");
    assert_eq!(
        text(call("$ENCODE", &[s("n="), r(4.0), s(" of "), r(0.5)])),
        "n=4 of 0.5"
    );
    let e = call("$ENCODE", &[s("a"), Value::PPoint(vec![1.0])]).unwrap_err();
    assert_eq!(e.code_str(), "rpl::runtime::type_mismatch");
    assert_eq!(e.argument(), Some(1));
}

#[test]
fn format_spec_parsing() {
    assert_eq!(parse_format_spec("/D", 0).unwrap(), FormatSpec::Default);
    assert_eq!(
        parse_format_spec("/f8.3", 0).unwrap(),
        FormatSpec::Fixed {
            width: 8,
            decimals: 3
        }
    );
    assert_eq!(parse_format_spec("/X", 0).unwrap(), FormatSpec::Spaces(1));
    assert_eq!(
        parse_format_spec("/C3", 0).unwrap(),
        FormatSpec::NewLines(3)
    );
    // `/X` is spaces (`/X` alone: one), `/S` (V+'s "suppress", also `/N`) the TYPE line
    // without its line break, `/B` the bell.
    assert_eq!(parse_format_spec("/x4", 0).unwrap(), FormatSpec::Spaces(4));
    assert_eq!(parse_format_spec("/S", 0).unwrap(), FormatSpec::NoNewLine);
    assert_eq!(parse_format_spec("/N", 0).unwrap(), FormatSpec::NoNewLine);
    assert_eq!(parse_format_spec("/B2", 0).unwrap(), FormatSpec::Bell(2));
    for bad in [
        "/Q", "F6", "/D3", "/I4.2", "/", "/Fx", "/N2", "/S4", "/X1.5",
    ] {
        let e = parse_format_spec(bad, 4).unwrap_err();
        assert_eq!(e.code_str(), "rpl::runtime::bad_argument", "{bad}");
        assert_eq!(e.argument(), Some(4));
    }
}

#[test]
fn the_function_table_is_consistent() {
    // Every name of spec section 2 is in the table, and lookup folds case.
    for name in [
        "SIN",
        "COS",
        "TAN",
        "ASIN",
        "ACOS",
        "ATAN2",
        "SQRT",
        "ABS",
        "INT",
        "MIN",
        "MAX",
        "MOD",
        "PI",
        "RANDOM",
        "HERE",
        "TRANS",
        "RPY",
        "RX",
        "RY",
        "RZ",
        "NULL",
        "SHIFT",
        "INVERSE",
        "FRAME",
        "DISTANCE",
        "DX",
        "DY",
        "DZ",
        "#PPOINT",
        "SIG",
        "TIMER",
        "SPEED",
        "DEFINED",
        "HAND",
        "HELD",
        "FORCE",
        "TRIGGERED",
        "$ENCODE",
        "$CHR",
        "LEN",
        "$MID",
        "VAL",
    ] {
        let info = lookup(&name.to_lowercase()).unwrap_or_else(|| panic!("{name} missing"));
        assert_eq!(info.name, name);
    }
}
