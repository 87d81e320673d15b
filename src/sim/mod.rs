//! The simulation's output: the trace CSV and the events JSON Lines of spec section 6, written
//! byte-for-byte deterministically.

pub mod events;
pub mod trace;

pub use events::{Event, EventKind, EventWriter};
pub use trace::{ServoColumns, TraceSample, TraceWriter};

use miette::Diagnostic;
use thiserror::Error;

/// An error while writing simulation output.
#[derive(Debug, Error, Diagnostic)]
#[non_exhaustive]
pub enum OutputError {
    /// The underlying writer failed.
    #[error("could not write {what}: {source}")]
    #[diagnostic(
        code(rpl::sim::io),
        help("check that the output path is writable and the disk is not full")
    )]
    Io {
        /// "trace" or "events".
        what: &'static str,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },

    /// A trace sample has a different number of joints than the header.
    #[error("trace sample has {found} joints, the trace has {expected}")]
    #[diagnostic(
        code(rpl::sim::joint_count),
        help("every sample of a trace comes from the same robot")
    )]
    JointCount {
        /// Joints in the header.
        expected: usize,
        /// Joints in the sample.
        found: usize,
    },

    /// A number to write is NaN or infinite, which the formats cannot hold.
    #[error("{what}: {field} is not a finite number ({})", crate::numtext::Num(*value))]
    #[diagnostic(
        code(rpl::sim::not_finite),
        help("this is a bug in the simulation; please report it with the program")
    )]
    NotFinite {
        /// "trace" or "events".
        what: &'static str,
        /// The column or key.
        field: String,
        /// The value.
        value: f64,
    },
}

/// `x` with exactly 6 decimals, never `-0.000000`: a value that rounds to zero prints
/// `0.000000`. Rust's formatting rounds the exact binary value to nearest, so the text depends
/// on the bits of `x` alone.
pub fn fixed6(x: f64) -> String {
    let mut text = String::with_capacity(16);
    push_fixed6(&mut text, x);
    text
}

/// Appends [`fixed6`]`(x)` to `out` without allocating.
pub fn push_fixed6(out: &mut String, x: f64) {
    let mut buffer = [0u8; FIXED6_FAST_LEN];
    match fixed6_fast(x, &mut buffer) {
        // Only ASCII digits, '.' and '-' were written.
        Some(len) => out.extend(buffer[..len].iter().map(|&b| char::from(b))),
        None => push_fixed6_slow(out, x),
    }
}

/// [`push_fixed6`] onto bytes (the trace writer's row buffer).
pub fn push_fixed6_bytes(out: &mut Vec<u8>, x: f64) {
    let mut buffer = [0u8; FIXED6_FAST_LEN];
    match fixed6_fast(x, &mut buffer) {
        // The whole buffer (a fixed-size copy, no call to memcpy), then cut to the text.
        Some(len) => {
            let start = out.len();
            out.extend_from_slice(&buffer);
            out.truncate(start + len);
        }
        None => {
            let mut text = String::with_capacity(32);
            push_fixed6_slow(&mut text, x);
            out.extend_from_slice(text.as_bytes());
        }
    }
}

const FIXED6_FAST_LEN: usize = 24;

/// The longest text [`fixed6_into`] writes.
pub(crate) const FIXED6_MAX_LEN: usize = FIXED6_FAST_LEN;

/// [`fixed6`]`(x)` written at the start of `buffer`; its length, or `None` when the text does
/// not fit (|x| of 10¹⁷ and more).
pub(crate) fn fixed6_into(x: f64, buffer: &mut [u8; FIXED6_MAX_LEN]) -> Option<usize> {
    if let Some(len) = fixed6_fast(x, buffer) {
        return Some(len);
    }
    let mut text = String::with_capacity(32);
    push_fixed6_slow(&mut text, x);
    let bytes = text.as_bytes();
    let target = buffer.get_mut(..bytes.len())?;
    target.copy_from_slice(bytes);
    Some(bytes.len())
}

/// "00", "01", …, "99": two decimal digits per table look-up.
const DIGIT_PAIRS: &[u8; 200] = b"\
0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// Fast path, same bytes: x·10⁶ is within half an ulp of the exact product, so when it is not
/// near a rounding tie (more than 10⁻³ away) and its integer part is exact in an f64, rounding
/// it gives the digits Rust's exact formatting gives. Writes the text at the start of `buffer`
/// and returns its length; `None` when the slow path must decide.
///
/// Rounding is done on integers (truncate, then compare the exact fraction with one half),
/// which is `f64::round` (half away from zero) for |x·10⁶| < 10¹⁵ without calling libm.
#[inline]
fn fixed6_fast(x: f64, buffer: &mut [u8; FIXED6_FAST_LEN]) -> Option<usize> {
    let scaled = x * 1e6;
    if scaled.is_nan() || scaled.abs() >= 1e15 {
        return None;
    }
    let truncated = scaled as i64;
    // Exact: both are within 2^53 and `truncated` is `scaled` without its fraction bits.
    let fraction = scaled - truncated as f64;
    if (fraction.abs() - 0.5).abs() <= 1e-3 {
        return None;
    }
    let micros = truncated + i64::from(fraction >= 0.5) - i64::from(fraction <= -0.5);
    // Digits from the right, two at a time: six decimals (in a u32: cheaper division), the
    // point, then at least one integer digit.
    let magnitude = micros.unsigned_abs();
    // |x·10⁶| < 10¹⁵: at most 9 integer digits (a u32), 17 bytes with the sign and decimals.
    let mut whole = (magnitude / 1_000_000) as u32;
    let decimals = (magnitude % 1_000_000) as u32;
    let integer_digits = whole.checked_ilog10().unwrap_or(0) as usize + 1;
    let len = usize::from(micros < 0) + integer_digits + 7;
    let (high, rest) = ((decimals / 10_000) as usize, decimals % 10_000);
    let (middle, low) = ((rest / 100) as usize, (rest % 100) as usize);
    let decimals_at = len - 6;
    buffer[decimals_at..decimals_at + 2].copy_from_slice(&DIGIT_PAIRS[high * 2..high * 2 + 2]);
    buffer[decimals_at + 2..decimals_at + 4]
        .copy_from_slice(&DIGIT_PAIRS[middle * 2..middle * 2 + 2]);
    buffer[decimals_at + 4..decimals_at + 6].copy_from_slice(&DIGIT_PAIRS[low * 2..low * 2 + 2]);
    let mut at = decimals_at - 1;
    buffer[at] = b'.';
    while whole >= 100 {
        let pair = (whole % 100) as usize * 2;
        whole /= 100;
        at -= 2;
        buffer[at..at + 2].copy_from_slice(&DIGIT_PAIRS[pair..pair + 2]);
    }
    if whole >= 10 {
        let pair = whole as usize * 2;
        at -= 2;
        buffer[at..at + 2].copy_from_slice(&DIGIT_PAIRS[pair..pair + 2]);
    } else {
        at -= 1;
        buffer[at] = b'0' + whole as u8;
    }
    if micros < 0 {
        buffer[0] = b'-';
    }
    Some(len)
}

fn push_fixed6_slow(out: &mut String, x: f64) {
    use std::fmt::Write;
    let start = out.len();
    // Writing into a String cannot fail.
    let _ = write!(out, "{x:.6}");
    let written = &out.as_bytes()[start..];
    if written.first() == Some(&b'-') && written[1..].iter().all(|b| *b == b'0' || *b == b'.') {
        out.remove(start);
    }
}

pub mod controller;
pub mod gripper;
pub mod pacing;
pub mod servo;
pub mod signals;
pub mod sink;
pub mod system;
mod timescale;

pub use controller::{
    Controller, ControllerOptions, MIN_MONITOR_SPEED, MotionEnd, MotionError, MotionPhase,
    MotionSettings, SettleMode,
};
pub use gripper::{GripCommand, Gripper, GripperOptions};
pub use pacing::{PaceReport, Pacer};
pub use servo::{JointServo, Servo, ServoError, ServoMode};
pub use signals::{SignalKind, Signals, signal_kind};
pub use sink::{EventFile, EventSink, NullSink, SharedBuffer, TraceFile, TraceSink};

#[cfg(test)]
mod fixed6_tests {
    use super::*;

    /// The fast path gives the same text as Rust's exact formatting (with -0 removed).
    #[test]
    fn fast_path_matches_exact_formatting() {
        let mut state = 0x1234_5678_9abc_def0_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for i in 0..200_000 {
            let unit = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let scale = [1e-7, 1e-3, 1.0, 180.0, 2000.0, 1e6, 1e8, 1e9][i % 8];
            let x = (unit * 2.0 - 1.0) * scale;
            let mut exact = format!("{x:.6}");
            if exact.starts_with('-') && exact[1..].bytes().all(|b| b == b'0' || b == b'.') {
                exact.remove(0);
            }
            assert_eq!(fixed6(x), exact, "x = {x:e}");
            let mut bytes = Vec::new();
            push_fixed6_bytes(&mut bytes, x);
            assert_eq!(bytes, exact.as_bytes(), "bytes, x = {x:e}");
        }
        for x in [
            0.0, -0.0, 0.0000005, -0.0000005, 0.0000015, 1.5e-7, -180.0, 123.4565,
        ] {
            let mut exact = format!("{x:.6}");
            if exact.starts_with('-') && exact[1..].bytes().all(|b| b == b'0' || b == b'.') {
                exact.remove(0);
            }
            assert_eq!(fixed6(x), exact, "x = {x:e}");
        }
    }
}
