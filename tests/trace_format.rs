//! The trace's fast number formatting gives exactly the text of Rust's exact `{:.6}` formatting
//! (with `-0.000000` written `0.000000`), on random and edge values: round-half-to-even on exact
//! binary ties, values a hair either side of a tie, negative values that round to zero, the
//! fast path's range limits. And the trace writer's per-column memo (a repeated value's text is
//! copied, not formatted again) writes the same rows as formatting every field afresh.
//!
//! Fixed seed (rand_chacha); `RPL_PROPTEST_CASES` scales the number of random cases.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use rpl::geometry::{Pose, to_trans, trans};
use rpl::sim::{TraceSample, TraceWriter, fixed6, push_fixed6, push_fixed6_bytes};

fn cases(default: usize) -> usize {
    std::env::var("RPL_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The reference: Rust's `{:.6}` (exact decimal expansion of the binary value, ties to even),
/// with a negative value that rounds to zero written without its sign.
fn reference(x: f64) -> String {
    let text = format!("{x:.6}");
    match text.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
        _ => text,
    }
}

fn assert_formats(x: f64) {
    let expected = reference(x);
    assert_eq!(fixed6(x), expected, "fixed6({x:e}) bits {:#x}", x.to_bits());
    let mut text = String::from("a,");
    push_fixed6(&mut text, x);
    assert_eq!(text[2..], expected, "push_fixed6({x:e})");
    let mut bytes = b"a,".to_vec();
    push_fixed6_bytes(&mut bytes, x);
    assert_eq!(&bytes[2..], expected.as_bytes(), "push_fixed6_bytes({x:e})");
}

/// The next representable value above and below `x`.
fn neighbours(x: f64) -> [f64; 2] {
    let up = |v: f64| {
        if v == 0.0 {
            f64::from_bits(1)
        } else if v > 0.0 {
            f64::from_bits(v.to_bits() + 1)
        } else {
            f64::from_bits(v.to_bits() - 1)
        }
    };
    let down = |v: f64| -up(-v);
    [up(x), down(x)]
}

#[test]
fn edge_values_format_as_rust_does() {
    // Exact binary ties at the 7th decimal: k/128 has the decimal expansion k·0.0078125, whose
    // 7th decimal is 5 for odd k; Rust rounds them to even. 284.5703125 (= 36425/128) prints
    // 284.570312, 293.5546875 prints 293.554688 (the digits before the 5 are 2 and 7).
    assert_eq!(reference(284.5703125), "284.570312");
    assert_eq!(reference(293.5546875), "293.554688");
    assert_eq!(reference(-0.0000004), "0.000000");
    assert_eq!(reference(-0.0000006), "-0.000001");
    let mut values = vec![
        0.0,
        -0.0,
        5e-7,
        -5e-7,
        4.999_999_999e-7,
        -4.999_999_999e-7,
        1.5e-6,
        2.5e-6,
        1e-300,
        -1e-300,
        f64::MIN_POSITIVE,
        -180.0,
        180.0,
        -179.999_999_5,
        -179.999_999_49,
        999_999.999_999_5,
        -999_999.999_999_5,
        999_999_999.999_999,
        1e9 - 0.5e-6,
        1e9,
        -1e9,
        1e15,
        1e17,
        -1.234_567_890_123e20,
        f64::MAX,
        f64::MIN,
        0.1,
        0.7,
        12.345_678_9,
        123.456_5,
    ];
    for k in -600..600 {
        values.push(f64::from(k) / 128.0 + 284.0);
        values.push(f64::from(k) / 128.0);
        values.push(f64::from(k) / 1024.0 * 1e3);
        values.push(f64::from(k) * 1e-6 + 5e-7);
    }
    let mut all = values.clone();
    for &x in &values {
        all.extend(neighbours(x));
    }
    for x in all {
        assert_formats(x);
    }
}

#[test]
fn random_values_format_as_rust_does() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x7261_6365);
    for _ in 0..cases(20_000) {
        let x = match rng.random_range(0..5) {
            // Uniform over the trace's usual ranges.
            0 => rng.random_range(-2000.0..2000.0),
            // Any magnitude.
            1 => {
                let exponent = rng.random_range(-12..20);
                rng.random_range(-1.0..1.0) * 10f64.powi(exponent)
            }
            // Exact ties k/2^m (m ≤ 12: a terminating expansion past the 6th decimal).
            2 => {
                let m: u32 = rng.random_range(7..=12);
                f64::from(rng.random_range(-1_000_000..1_000_000_i32)) / f64::from(1u32 << m)
            }
            // A value a few ulps from a 7th-decimal half.
            3 => {
                let micros = rng.random_range(-2_000_000_000_i64..2_000_000_000);
                let tie = (micros as f64 + 0.5) / 1e6;
                let ulps = rng.random_range(-4_i64..=4);
                f64::from_bits((tie.to_bits() as i64 + ulps) as u64)
            }
            // Any bit pattern that is a finite number.
            _ => loop {
                let x = f64::from_bits(rng.random());
                if x.is_finite() {
                    break x;
                }
            },
        };
        assert_formats(x);
    }
}

/// A row as the spec writes it, every field formatted afresh.
fn reference_row(t: f64, joints: &[f64], tool: &Pose, hand: f64, line: u32) -> String {
    let [x, y, z, yaw, pitch, roll] = to_trans(tool);
    let mut fields = vec![reference(t)];
    fields.extend(joints.iter().map(|&j| reference(j)));
    fields.extend([x, y, z].map(reference));
    for angle in [yaw, pitch, roll] {
        let text = reference(angle);
        fields.push(if text == "-180.000000" {
            "180.000000".to_string()
        } else {
            text
        });
    }
    fields.push(reference(hand));
    fields.push(line.to_string());
    fields.join(",")
}

#[test]
fn remembered_columns_write_the_same_rows() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x726f_7773);
    let mut writer = TraceWriter::new(Vec::new(), 3).unwrap();
    let mut expected = String::from("t,j1,j2,j3,x,y,z,yaw,pitch,roll,hand,line\n");
    let mut joints = [0.0, 90.0, -90.0];
    let mut tool = trans(500.0, 0.0, 300.0, 0.0, 180.0, 0.0);
    let mut hand = 80.0;
    for k in 0..cases(3_000) {
        // Each column changes with probability 1/3 per row, so rows mix remembered and new
        // texts; some values are ties, negative zeros or -180-ish angles.
        let pick = |rng: &mut ChaCha8Rng| match rng.random_range(0..4) {
            0 => -0.0,
            1 => f64::from(rng.random_range(-100_000..100_000_i32)) / 128.0,
            2 => -179.999_999_7,
            _ => rng.random_range(-400.0..400.0),
        };
        for j in &mut joints {
            if rng.random_range(0..3) == 0 {
                *j = pick(&mut rng);
            }
        }
        if rng.random_range(0..3) == 0 {
            let [x, y, z] = [0; 3].map(|_| pick(&mut rng));
            let [a, b, c] = [0; 3].map(|_| pick(&mut rng));
            tool = if rng.random_range(0..2) == 0 {
                trans(x, y, z, a, b, c)
            } else {
                // Same orientation, new position.
                let mut moved = tool;
                moved.translation.vector = nalgebra::Vector3::new(x, y, z);
                moved
            };
        }
        if rng.random_range(0..3) == 0 {
            hand = pick(&mut rng);
        }
        let t = k as f64 * 0.004;
        let line = rng.random_range(0..1000);
        writer
            .write(&TraceSample {
                t,
                joints: &joints,
                tool: &tool,
                hand,
                line,
                servo: None,
            })
            .unwrap();
        expected.push_str(&reference_row(t, &joints, &tool, hand, line));
        expected.push('\n');
    }
    let written = String::from_utf8(writer.finish().unwrap()).unwrap();
    let mismatch = written
        .lines()
        .zip(expected.lines())
        .position(|(a, b)| a != b);
    assert_eq!(mismatch, None, "first differing row");
    assert_eq!(written, expected);
}
