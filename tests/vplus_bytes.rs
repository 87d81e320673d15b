//! V+'s byte packers and unpackers (`$INTB`/`INTB`, `$LNGB`/`LNGB`, `$FLTB`/`FLTB`,
//! `$DBLB`/`DBLB`) byte for byte against Python's `struct` module: big-endian `>H` of the low 16
//! bits, `>I` of the low 32 bits of the integer part, `>f`, `>d`.
//!
//! When `python3` is on the PATH the expected bytes come from running it; the table below is
//! its output (Python 3, `struct.pack`, computed when this test was written), used when there
//! is no Python, and checked against Python when there is.

use std::process::Command;

use rpl::interp::{BufferHost, Engine, EngineOptions, Value};
use rpl::parser::parse_expression;
use rpl::robot::load_robot;

/// (value as written, `>H` of int(v) & 0xFFFF, `>I` of int(v) & 0xFFFFFFFF, `>f`, `>d`);
/// "overflow" where `struct.pack('>f', v)` raises OverflowError.
const VECTORS: &[(&str, &str, &str, &str, &str)] = &[
    ("0", "0000", "00000000", "00000000", "0000000000000000"),
    ("-0.0", "0000", "00000000", "80000000", "8000000000000000"),
    ("1.215", "0001", "00000001", "3f9b851f", "3ff370a3d70a3d71"),
    ("-3", "fffd", "fffffffd", "c0400000", "c008000000000000"),
    ("1", "0001", "00000001", "3f800000", "3ff0000000000000"),
    ("-1", "ffff", "ffffffff", "bf800000", "bff0000000000000"),
    ("16707", "4143", "00004143", "46828600", "40d050c000000000"),
    ("2565", "0a05", "00000a05", "45205000", "40a40a0000000000"),
    ("32767", "7fff", "00007fff", "46fffe00", "40dfffc000000000"),
    ("-32768", "8000", "ffff8000", "c7000000", "c0e0000000000000"),
    (
        "70000.5",
        "1170",
        "00011170",
        "4788b840",
        "40f1170800000000",
    ),
    (
        "-70000.5",
        "ee90",
        "fffeee90",
        "c788b840",
        "c0f1170800000000",
    ),
    (
        "2147483647",
        "ffff",
        "7fffffff",
        "4f000000",
        "41dfffffffc00000",
    ),
    (
        "-2147483648",
        "0000",
        "80000000",
        "cf000000",
        "c1e0000000000000",
    ),
    (
        "2147483653",
        "0005",
        "80000005",
        "4f000000",
        "41e0000000a00000",
    ),
    (
        "12345.678",
        "3039",
        "00003039",
        "4640e6b6",
        "40c81cd6c8b43958",
    ),
    (
        "3.141592653589793",
        "0003",
        "00000003",
        "40490fdb",
        "400921fb54442d18",
    ),
    ("1e-40", "0000", "00000000", "000116c2", "37a16c262777579c"),
    ("3.4e38", "0000", "00000000", "7f7fc99e", "47eff933c78cdfad"),
    (
        "-1e-300",
        "0000",
        "00000000",
        "80000000",
        "81a56e1fc2f8f359",
    ),
    ("1e300", "0000", "00000000", "overflow", "7e37e43c8800759c"),
    ("5e-324", "0000", "00000000", "00000000", "0000000000000001"),
    (
        "123456789.123",
        "cd15",
        "075bcd15",
        "4ceb79a3",
        "419d6f34547df3b6",
    ),
    ("-0.5", "0000", "00000000", "bf000000", "bfe0000000000000"),
    (
        "9007199254740992",
        "0000",
        "00000000",
        "5a000000",
        "4340000000000000",
    ),
    ("3.5e38", "0000", "00000000", "overflow", "47f074f8c4d3cd7b"),
];

const PYTHON: &str = r#"
import struct, sys
for t in sys.argv[1:]:
    v = float(t)
    i = int(v)
    try:
        f = struct.pack('>f', v).hex()
    except OverflowError:
        f = 'overflow'
    print(t, struct.pack('>H', i & 0xFFFF).hex(), struct.pack('>I', i & 0xFFFFFFFF).hex(), f,
          struct.pack('>d', v).hex())
"#;

fn engine() -> Engine {
    let robot = load_robot("puma560").expect("robot");
    Engine::new(
        &rpl::ast::Module::default(),
        "",
        "bytes",
        robot,
        EngineOptions::default(),
    )
}

fn eval(engine: &mut Engine, text: &str) -> Result<Value, String> {
    let (expr, errors) = parse_expression(text);
    assert!(errors.is_empty(), "{text}: {errors:?}");
    engine
        .evaluate_now(&expr.expect("expression"), &mut BufferHost::default())
        .map_err(|e| e.code_str())
}

/// The bytes of a string value, each character a byte.
fn hex_of(value: &Value) -> String {
    match value {
        Value::Str(s) => s
            .chars()
            .map(|c| {
                let code = u32::from(c);
                assert!(code < 256, "character {code} is not a byte");
                format!("{code:02x}")
            })
            .collect(),
        other => panic!("not a string: {other:?}"),
    }
}

/// The expected rows: from Python when it runs, else the table.
fn expected_rows() -> Vec<[String; 5]> {
    let table: Vec<[String; 5]> = VECTORS
        .iter()
        .map(|(a, b, c, d, e)| [a, b, c, d, e].map(|s| s.to_string()))
        .collect();
    let output = Command::new("python3")
        .arg("-c")
        .arg(PYTHON)
        .args(VECTORS.iter().map(|row| row.0))
        .output();
    match output {
        Ok(output) if output.status.success() => {
            let text = String::from_utf8(output.stdout).expect("utf-8");
            let rows: Vec<[String; 5]> = text
                .lines()
                .map(|line| {
                    let fields: Vec<String> = line.split(' ').map(str::to_string).collect();
                    fields.try_into().expect("five fields")
                })
                .collect();
            assert_eq!(rows, table, "the table no longer matches Python's struct");
            rows
        }
        _ => {
            eprintln!("python3 not available: using the recorded struct vectors");
            table
        }
    }
}

#[test]
fn packers_match_pythons_struct_byte_for_byte() {
    let mut engine = engine();
    for [text, int16, int32, single, double] in expected_rows() {
        let packed = |engine: &mut Engine, function: &str| {
            eval(engine, &format!("{function}({text})")).map(|value| hex_of(&value))
        };
        assert_eq!(
            packed(&mut engine, "$INTB").as_deref(),
            Ok(int16.as_str()),
            "$INTB({text})"
        );
        assert_eq!(
            packed(&mut engine, "$LNGB").as_deref(),
            Ok(int32.as_str()),
            "$LNGB({text})"
        );
        assert_eq!(
            packed(&mut engine, "$DBLB").as_deref(),
            Ok(double.as_str()),
            "$DBLB({text})"
        );
        let single_packed = packed(&mut engine, "$FLTB");
        if single == "overflow" {
            assert_eq!(
                single_packed,
                Err("rpl::runtime::bad_argument".to_string()),
                "$FLTB({text})"
            );
        } else {
            assert_eq!(
                single_packed.as_deref(),
                Ok(single.as_str()),
                "$FLTB({text})"
            );
        }
    }
}

/// A string expression whose characters are the bytes of `hex`.
fn chr_string(hex: &str) -> String {
    let parts: Vec<String> = (0..hex.len())
        .step_by(2)
        .map(|i| format!("$CHR({})", u8::from_str_radix(&hex[i..i + 2], 16).unwrap()))
        .collect();
    parts.join(" + ")
}

fn real(value: Value) -> f64 {
    match value {
        Value::Real(x) => x,
        other => panic!("not a real: {other:?}"),
    }
}

#[test]
fn unpackers_read_the_same_bytes_back() {
    let mut engine = engine();
    for [text, int16, int32, single, double] in expected_rows() {
        let v: f64 = text.parse().unwrap();
        let read = |engine: &mut Engine, function: &str, hex: &str| {
            real(eval(engine, &format!("{function}({})", chr_string(hex))).unwrap())
        };
        // Python's struct.unpack('>h') and ('>i') of the same bytes.
        let int16_value = u16::from_str_radix(&int16, 16).unwrap() as i16;
        let int32_value = u32::from_str_radix(&int32, 16).unwrap() as i32;
        assert_eq!(
            read(&mut engine, "INTB", &int16),
            f64::from(int16_value),
            "INTB of {text}"
        );
        assert_eq!(
            read(&mut engine, "LNGB", &int32),
            f64::from(int32_value),
            "LNGB of {text}"
        );
        assert_eq!(
            read(&mut engine, "DBLB", &double).to_bits(),
            v.to_bits(),
            "DBLB of {text}"
        );
        if single != "overflow" {
            let expected = v as f32;
            // V+ reads an exponent field of 0 (zero and subnormal numbers) as 0.
            let expected = if expected.to_bits() & 0x7F80_0000 == 0 {
                0.0
            } else {
                f64::from(expected)
            };
            assert_eq!(
                read(&mut engine, "FLTB", &single),
                expected,
                "FLTB of {text}"
            );
        }
    }
}

#[test]
fn the_reference_guides_examples() {
    let mut engine = engine();
    let mut check = |text: &str, expected: Value| {
        assert_eq!(eval(&mut engine, text), Ok(expected), "{text}");
    };
    check("$INTB(65*256+67)", Value::Str("AC".into()));
    check("INTB($CHR(10)+$CHR(5))", Value::Real(2565.0));
    check("INTB($CHR(255)+$CHR(255))", Value::Real(-1.0));
    check("LNGB($INTB(1)+$INTB(5))", Value::Real(65541.0));
    check(
        "$LNGB(67*65536+12345) == $INTB(67)+$INTB(12345)",
        Value::Real(-1.0),
    );
    check(
        "FLTB($CHR(^H3F)+$CHR(^H80)+$CHR(0)+$CHR(0))",
        Value::Real(1.0),
    );
    check(
        "FLTB($CHR(^HC0)+$CHR(^H40)+$CHR(0)+$CHR(0))",
        Value::Real(-3.0),
    );
    check(
        "DBLB($CHR(^H3F)+$CHR(^HF0)+$CHR(0)+$CHR(0)+$CHR(0)+$CHR(0)+$CHR(0)+$CHR(0))",
        Value::Real(1.0),
    );
    // The guide prints $DBLB(1.215) as 3F 3F 70 A3 D7 0A 3D 71: its second byte is a typo
    // (IEEE and Python give 3F F3, as the table above has).
    check(
        "$FLTB(1.215) == $CHR(^H3F)+$CHR(^H9B)+$CHR(^H85)+$CHR(^H1F)",
        Value::Real(-1.0),
    );
    // The position of the first byte counts from 1; 0 is 1.
    check("INTB($CHR(0)+$CHR(1)+$CHR(2), 2)", Value::Real(258.0));
    check("INTB($CHR(1)+$CHR(2), 0)", Value::Real(258.0));
}

#[test]
fn bad_byte_strings_are_errors_not_values() {
    let mut engine = engine();
    // Too short from the position asked for.
    assert_eq!(
        eval(&mut engine, "INTB($CHR(1)+$CHR(2), 2)"),
        Err("rpl::runtime::bad_argument".into())
    );
    assert_eq!(
        eval(&mut engine, "DBLB(\"abc\")"),
        Err("rpl::runtime::bad_argument".into())
    );
    // An infinity or a NaN is never a value.
    let infinity = "$CHR(^H7F)+$CHR(^HF0)+$CHR(0)+$CHR(0)+$CHR(0)+$CHR(0)+$CHR(0)+$CHR(0)";
    assert_eq!(
        eval(&mut engine, &format!("DBLB({infinity})")),
        Err("rpl::runtime::bad_argument".into())
    );
    assert_eq!(
        eval(&mut engine, "FLTB($CHR(^H7F)+$CHR(^HC0)+$CHR(0)+$CHR(0))"),
        Err("rpl::runtime::bad_argument".into())
    );
}
