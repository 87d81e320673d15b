//! Operators of spec section 2 on values, with hand-worked expected results.

use nalgebra::Vector3;
use rpl::geometry::trans;
use rpl::interp::ops::{BinaryOp, UnaryOp, binary, unary};
use rpl::interp::{Value, ValueError};

fn r(x: f64) -> Value {
    Value::Real(x)
}

fn s(x: &str) -> Value {
    Value::Str(x.to_string())
}

fn real(v: Result<Value, ValueError>) -> f64 {
    match v {
        Ok(Value::Real(x)) => x,
        other => panic!("expected a real, got {other:?}"),
    }
}

fn bin(op: BinaryOp, a: f64, b: f64) -> f64 {
    real(binary(op, &r(a), &r(b)))
}

fn code(e: Result<Value, ValueError>) -> String {
    e.expect_err("expected an error").code_str()
}

#[test]
fn arithmetic_on_reals() {
    assert_eq!(bin(BinaryOp::Add, 2.0, 3.5), 5.5);
    assert_eq!(bin(BinaryOp::Sub, 2.0, 3.5), -1.5);
    assert_eq!(bin(BinaryOp::Mul, -4.0, 2.5), -10.0);
    assert_eq!(bin(BinaryOp::Div, 7.0, 2.0), 3.5);
    // 2^10 = 1024; 9^0.5 = 3; (-2)^3 = -8.
    assert_eq!(bin(BinaryOp::Pow, 2.0, 10.0), 1024.0);
    assert_eq!(bin(BinaryOp::Pow, 9.0, 0.5), 3.0);
    assert_eq!(bin(BinaryOp::Pow, -2.0, 3.0), -8.0);
    assert_eq!(real(unary(UnaryOp::Neg, &r(4.25))), -4.25);
}

#[test]
fn mod_keeps_the_sign_of_the_dividend() {
    // 7 = 2*3 + 1; -7 = -2*3 - 1; 7 = -2*-3 + 1; 5.5 = 2*2 + 1.5.
    assert_eq!(bin(BinaryOp::Mod, 7.0, 3.0), 1.0);
    assert_eq!(bin(BinaryOp::Mod, -7.0, 3.0), -1.0);
    assert_eq!(bin(BinaryOp::Mod, 7.0, -3.0), 1.0);
    assert_eq!(bin(BinaryOp::Mod, 5.5, 2.0), 1.5);
}

#[test]
fn comparisons_return_true_minus_one_and_false_zero() {
    let cases = [
        (BinaryOp::Eq, 2.0, 2.0, -1.0),
        (BinaryOp::Eq, 2.0, 3.0, 0.0),
        (BinaryOp::Ne, 2.0, 3.0, -1.0),
        (BinaryOp::Ne, 3.0, 3.0, 0.0),
        (BinaryOp::Lt, 2.0, 3.0, -1.0),
        (BinaryOp::Lt, 3.0, 3.0, 0.0),
        (BinaryOp::Gt, 4.0, 3.0, -1.0),
        (BinaryOp::Gt, 3.0, 3.0, 0.0),
        (BinaryOp::Le, 3.0, 3.0, -1.0),
        (BinaryOp::Le, 4.0, 3.0, 0.0),
        (BinaryOp::Ge, 3.0, 3.0, -1.0),
        (BinaryOp::Ge, 2.0, 3.0, 0.0),
    ];
    for (op, a, b, want) in cases {
        assert_eq!(bin(op, a, b), want, "{a} {} {b}", op.symbol());
    }
}

#[test]
fn string_concatenation_and_comparison() {
    assert_eq!(
        binary(BinaryOp::Add, &s("pick"), &s(".up")),
        Ok(s("pick.up"))
    );
    assert_eq!(real(binary(BinaryOp::Eq, &s("abc"), &s("abc"))), -1.0);
    // Byte order: 'B' (66) < 'a' (97), so comparison is case sensitive.
    assert_eq!(real(binary(BinaryOp::Lt, &s("B"), &s("a"))), -1.0);
    assert_eq!(real(binary(BinaryOp::Lt, &s("ab"), &s("abc"))), -1.0);
    assert_eq!(real(binary(BinaryOp::Ge, &s("b"), &s("abc"))), -1.0);
    assert_eq!(real(binary(BinaryOp::Ne, &s("a"), &s("A"))), -1.0);
}

#[test]
fn logical_operators_use_truth_of_reals() {
    // Any non-zero is true: 5 AND -0.5 is true; results are -1 / 0.
    assert_eq!(bin(BinaryOp::And, 5.0, -0.5), -1.0);
    assert_eq!(bin(BinaryOp::And, 5.0, 0.0), 0.0);
    assert_eq!(bin(BinaryOp::Or, 0.0, 0.0), 0.0);
    assert_eq!(bin(BinaryOp::Or, 0.0, 2.0), -1.0);
    assert_eq!(bin(BinaryOp::Xor, 1.0, 2.0), 0.0);
    assert_eq!(bin(BinaryOp::Xor, 1.0, 0.0), -1.0);
    assert_eq!(real(unary(UnaryOp::Not, &r(0.0))), -1.0);
    assert_eq!(real(unary(UnaryOp::Not, &r(3.0))), 0.0);
    // NOT TRUE = FALSE and NOT FALSE = TRUE.
    assert_eq!(real(unary(UnaryOp::Not, &Value::from_bool(true))), 0.0);
}

#[test]
fn bitwise_operators_on_whole_numbers() {
    // 12 = 0b1100, 10 = 0b1010: AND 0b1000 = 8, OR 0b1110 = 14, XOR 0b0110 = 6.
    assert_eq!(bin(BinaryOp::BAnd, 12.0, 10.0), 8.0);
    assert_eq!(bin(BinaryOp::BOr, 12.0, 10.0), 14.0);
    assert_eq!(bin(BinaryOp::BXor, 12.0, 10.0), 6.0);
    // TRUE is -1, all bits set in two's complement: -1 BAND 4 = 4 (the adept_ros idiom
    // `STATE(4) BAND 4`).
    assert_eq!(bin(BinaryOp::BAnd, -1.0, 4.0), 4.0);
    assert_eq!(
        code(binary(BinaryOp::BAnd, &r(1.5), &r(1.0))),
        "rpl::runtime::bad_argument"
    );
    let e = binary(BinaryOp::BOr, &r(1.0), &r(0.5)).unwrap_err();
    assert_eq!(e.argument(), Some(1));
}

#[test]
fn compose_is_b_in_a_frame() {
    // a = TRANS(100,0,0, 90,0,0): a frame at x=100 turned 90 degrees about Z.
    // b = TRANS(10,0,0): 10 mm along a's x axis, which points along world +y.
    // So a:b is at (100, 10, 0) with a's orientation.
    let a = Value::Trans(trans(100.0, 0.0, 0.0, 90.0, 0.0, 0.0));
    let b = Value::Trans(trans(10.0, 0.0, 0.0, 0.0, 0.0, 0.0));
    let Ok(Value::Trans(c)) = binary(BinaryOp::Compose, &a, &b) else {
        panic!("compose did not give a transformation");
    };
    assert!((c.translation.vector - Vector3::new(100.0, 10.0, 0.0)).norm() < 1e-9);
    assert!((c.rotation * Vector3::x() - Vector3::y()).norm() < 1e-12);
    // Reversed, b:a is at (110, 0, 0): a's offset taken along b's (world-aligned) axes.
    let Ok(Value::Trans(d)) = binary(BinaryOp::Compose, &b, &a) else {
        panic!("compose did not give a transformation");
    };
    assert!((d.translation.vector - Vector3::new(110.0, 0.0, 0.0)).norm() < 1e-9);
}

#[test]
fn type_mismatches_name_the_bad_operand() {
    let t = Value::Trans(trans(1.0, 2.0, 3.0, 0.0, 0.0, 0.0));
    let e = binary(BinaryOp::Add, &r(1.0), &s("x")).unwrap_err();
    assert_eq!(e.code_str(), "rpl::runtime::type_mismatch");
    assert_eq!(e.argument(), Some(1));
    assert_eq!(
        e.to_string(),
        "+: argument 2 must be a real, found a string"
    );
    let e = binary(BinaryOp::Add, &s("x"), &r(1.0)).unwrap_err();
    assert_eq!(e.argument(), Some(1));
    let e = binary(BinaryOp::Compose, &r(1.0), &t).unwrap_err();
    assert_eq!(e.argument(), Some(0));
    let e = binary(BinaryOp::Compose, &t, &Value::PPoint(vec![0.0; 6])).unwrap_err();
    assert_eq!(e.argument(), Some(1));
    let e = binary(BinaryOp::Lt, &t, &t).unwrap_err();
    assert_eq!(e.argument(), Some(0));
    let e = binary(BinaryOp::Eq, &s("a"), &r(1.0)).unwrap_err();
    assert_eq!(e.argument(), Some(1));
    assert_eq!(
        code(unary(UnaryOp::Neg, &s("a"))),
        "rpl::runtime::type_mismatch"
    );
    assert_eq!(code(unary(UnaryOp::Not, &t)), "rpl::runtime::type_mismatch");
    assert_eq!(
        code(binary(BinaryOp::And, &r(1.0), &t)),
        "rpl::runtime::type_mismatch"
    );
}

#[test]
fn division_by_zero_and_overflow_are_errors() {
    assert_eq!(
        code(binary(BinaryOp::Div, &r(1.0), &r(0.0))),
        "rpl::runtime::division_by_zero"
    );
    assert_eq!(
        code(binary(BinaryOp::Mod, &r(1.0), &r(0.0))),
        "rpl::runtime::division_by_zero"
    );
    assert_eq!(
        code(binary(BinaryOp::Pow, &r(0.0), &r(-1.0))),
        "rpl::runtime::division_by_zero"
    );
    // (-8)^(1/3) has no real value in V+'s reals.
    assert_eq!(
        code(binary(BinaryOp::Pow, &r(-8.0), &r(0.5))),
        "rpl::runtime::bad_argument"
    );
    // 1e600 is beyond a double: V+'s *Arithmetic overflow*, one code with the functions'.
    for (op, a, b) in [
        (BinaryOp::Mul, 1e300, 1e300),
        (BinaryOp::Add, 1.7e308, 1.7e308),
        (BinaryOp::Sub, -1.7e308, 1.7e308),
        (BinaryOp::Div, 1e300, 1e-300),
        (BinaryOp::Pow, 10.0, 309.0),
    ] {
        assert_eq!(
            code(binary(op, &r(a), &r(b))),
            "rpl::runtime::overflow",
            "{op:?} {a} {b}"
        );
    }
}

#[test]
fn compose_is_associative() {
    // Matrix products are associative; check it holds numerically on rotated, offset frames.
    let a = trans(10.0, -20.0, 30.0, 30.0, 45.0, 60.0);
    let b = trans(-5.0, 7.0, 1.0, -120.0, 10.0, 5.0);
    let c = trans(3.0, 0.0, -9.0, 170.0, 100.0, -45.0);
    let ab_c = binary(
        BinaryOp::Compose,
        &binary(BinaryOp::Compose, &Value::Trans(a), &Value::Trans(b)).unwrap(),
        &Value::Trans(c),
    )
    .unwrap();
    let a_bc = binary(
        BinaryOp::Compose,
        &Value::Trans(a),
        &binary(BinaryOp::Compose, &Value::Trans(b), &Value::Trans(c)).unwrap(),
    )
    .unwrap();
    let (Value::Trans(x), Value::Trans(y)) = (ab_c, a_bc) else {
        panic!("not transformations");
    };
    assert!((x.translation.vector - y.translation.vector).norm() < 1e-9);
    assert!(x.rotation.angle_to(&y.rotation) < 1e-12);
}

fn cases() -> usize {
    std::env::var("RPL_PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(500)
}

#[test]
fn mod_and_bitwise_identities() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for _ in 0..cases() {
        // a = b*trunc(a/b) + (a MOD b), |a MOD b| < |b|, and the remainder has a's sign.
        let a: f64 = rng.random_range(-1000i32..1000).into();
        let b: f64 = loop {
            let b: f64 = rng.random_range(-50i32..50).into();
            if b != 0.0 {
                break b;
            }
        };
        let m = bin(BinaryOp::Mod, a, b);
        assert_eq!(b * (a / b).trunc() + m, a);
        assert!(m.abs() < b.abs());
        assert!(m == 0.0 || m.signum() == a.signum());
        // For integers: (x AND y) + (x OR y) = x + y, and x XOR y = (x OR y) - (x AND y).
        let x: f64 = rng.random_range(-1_000_000i32..1_000_000).into();
        let y: f64 = rng.random_range(-1_000_000i32..1_000_000).into();
        let and = bin(BinaryOp::BAnd, x, y);
        let or = bin(BinaryOp::BOr, x, y);
        assert_eq!(and + or, x + y);
        assert_eq!(bin(BinaryOp::BXor, x, y), or - and);
    }
}
