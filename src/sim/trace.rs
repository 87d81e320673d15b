//! The trace CSV (spec section 6): a header row, then one row per control period with `t` (s),
//! the joints `j1..jn` (deg or mm), the tool pose `x,y,z,yaw,pitch,roll` (mm, V+ angles in
//! degrees), `hand` (mm) and `line` (the source line the sample belongs to, 0 for none).
//!
//! Every real has exactly 6 decimals and never prints as `-0.000000`; an angle that prints as
//! `-180.000000` is written `180.000000`, the one form [`clean_angle`](crate::geometry::clean_angle)
//! also uses. `line` is a whole number. Lines end with `\n`.

use std::io::Write;

use crate::geometry::{Pose, to_trans};
use crate::sim::{FIXED6_MAX_LEN, OutputError, fixed6, fixed6_into, push_fixed6};

/// One sample of the arm's state.
#[derive(Debug, Clone, Copy)]
pub struct TraceSample<'a> {
    /// Simulated time, s.
    pub t: f64,
    /// Joint values, deg or mm.
    pub joints: &'a [f64],
    /// The tool pose in the world.
    pub tool: &'a Pose,
    /// Jaw opening, mm.
    pub hand: f64,
    /// The source line the sample belongs to; 0 when there is none.
    pub line: u32,
    /// Under `--servo pid`: the measured joints and the tracking errors.
    pub servo: Option<ServoColumns<'a>>,
}

/// The extra columns of a servoed run.
#[derive(Debug, Clone, Copy)]
pub struct ServoColumns<'a> {
    /// Encoder readings, deg or mm.
    pub measured: &'a [f64],
    /// Reference − measured, deg or mm.
    pub error: &'a [f64],
}

/// Writes a trace to any writer, buffered.
pub struct TraceWriter<W: Write> {
    /// The writer; `None` once finished.
    out: Option<W>,
    joints: usize,
    /// Whole rows not yet given to `out` (rows are formatted straight into it; a row that
    /// fails is cut off again, so `out` gets rows whole or not at all).
    buffer: Vec<u8>,
    /// Per column after `t` (joints, x..roll, hand): the last value written and its text.
    /// Most columns repeat from row to row (a joint at rest, the orientation along a line,
    /// the jaws), and a repeated value's text is copied instead of formatted again.
    memo: Vec<ColumnMemo>,
    /// The last orientation converted to yaw, pitch, roll (quaternion bits) and the angles.
    last_rotation: Option<([u64; 4], [f64; 3])>,
    /// Whether rows carry the servo columns `m1..mn,e1..en`.
    servo_columns: bool,
    /// Where a row is put together, [`max_row_len`] bytes.
    row_text: Vec<u8>,
    /// The last line number written, its digits right-aligned and their count (0: none yet).
    line_memo: (u32, [u8; 10], u8),
}

/// The servo columns' header, `m1,..,mn,e1,..,en`, without a leading comma.
pub fn servo_header(joints: usize) -> String {
    let measured = (1..=joints).map(|i| format!("m{i}"));
    let errors = (1..=joints).map(|i| format!("e{i}"));
    measured.chain(errors).collect::<Vec<_>>().join(",")
}

/// The text of a column's last value, when it fitted the fast formatter's buffer.
#[derive(Debug, Clone, Copy)]
struct ColumnMemo {
    bits: u64,
    len: u8,
    text: [u8; FIXED6_MAX_LEN],
}

impl ColumnMemo {
    const EMPTY: ColumnMemo = ColumnMemo {
        bits: 0,
        len: 0,
        text: [0; FIXED6_MAX_LEN],
    };
}

/// The header row for a robot with `joints` joints, without the line break.
pub fn header(joints: usize) -> String {
    let mut columns = vec!["t".to_string()];
    columns.extend((1..=joints).map(|i| format!("j{i}")));
    columns.extend(
        ["x", "y", "z", "yaw", "pitch", "roll", "hand", "line"]
            .iter()
            .map(|c| c.to_string()),
    );
    columns.join(",")
}

impl<W: Write> TraceWriter<W> {
    /// Starts a trace for a robot with `joints` joints and writes the header.
    pub fn new(out: W, joints: usize) -> Result<Self, OutputError> {
        let mut writer = TraceWriter {
            out: Some(out),
            joints,
            buffer: Vec::with_capacity(BUFFER_BYTES + 1024),
            memo: vec![ColumnMemo::EMPTY; joints + 7],
            last_rotation: None,
            servo_columns: false,
            row_text: vec![0; max_row_len(joints, false)],
            line_memo: (0, [0; 10], 0),
        };
        writer.buffer.extend_from_slice(header(joints).as_bytes());
        writer.buffer.push(b'\n');
        Ok(writer)
    }

    /// A trace with the servo columns `m1..mn,e1..en` (measured joints, tracking errors) after
    /// the spec's columns.
    pub fn with_servo_columns(out: W, joints: usize) -> Result<Self, OutputError> {
        let mut writer = Self::new(out, joints)?;
        writer.servo_columns = true;
        writer.row_text = vec![0; max_row_len(joints, true)];
        writer.buffer.clear();
        let head = format!("{},{}\n", header(joints), servo_header(joints));
        writer.buffer.extend_from_slice(head.as_bytes());
        Ok(writer)
    }

    /// Appends one row.
    pub fn write(&mut self, sample: &TraceSample<'_>) -> Result<(), OutputError> {
        let position = sample.tool.translation.vector;
        let angles = self.angles(sample.tool);
        let pose = [
            position.x, position.y, position.z, angles[0], angles[1], angles[2],
        ];
        let servo = check_sample(sample, &pose, self.joints, self.servo_columns)?;
        match self.fill_row(sample, &pose, servo) {
            Some(len) => self.buffer.extend_from_slice(&self.row_text[..len]),
            None => {
                let row = row_text_exact(sample, &pose, servo);
                self.buffer.extend_from_slice(row.as_bytes());
            }
        }
        if self.buffer.len() >= BUFFER_BYTES {
            self.flush_buffer()?;
        }
        Ok(())
    }

    /// Formats a checked row, with its line break, at the start of `row_text`; its length, or
    /// `None` when a number's text is too long for the column memos (|x| ≥ 10¹⁷), which
    /// [`row_text_exact`] then writes.
    ///
    /// The row is put together in a slice of fixed length rather than pushed onto a `Vec`:
    /// each byte stored through a `Vec` makes the compiler load its length and pointer again.
    fn fill_row(
        &mut self,
        sample: &TraceSample<'_>,
        pose: &[f64; 6],
        servo: Option<ServoColumns<'_>>,
    ) -> Option<usize> {
        let joints = self.joints;
        let text = &mut self.row_text[..];
        let memo = &mut self.memo[..];
        let mut at = put_fixed6(text, 0, sample.t)?;
        for (i, &j) in sample.joints.iter().enumerate() {
            *text.get_mut(at)? = b',';
            at = put_memo(text, at + 1, memo.get_mut(i)?, j, false)?;
        }
        for (i, &c) in pose.iter().enumerate() {
            *text.get_mut(at)? = b',';
            at = put_memo(text, at + 1, memo.get_mut(joints + i)?, c, i >= 3)?;
        }
        *text.get_mut(at)? = b',';
        at = put_memo(text, at + 1, memo.get_mut(joints + 6)?, sample.hand, false)?;
        *text.get_mut(at)? = b',';
        at += 1;
        if self.line_memo.0 != sample.line || self.line_memo.2 == 0 {
            let line = sample.line;
            self.line_memo = (line, decimal_text(line), decimal_len(line));
        }
        let (_, digits, len) = self.line_memo;
        let len = usize::from(len);
        text.get_mut(at..at + len)?
            .copy_from_slice(&digits[digits.len() - len..]);
        at += len;
        if let Some(servo) = servo {
            for &x in servo.measured.iter().chain(servo.error) {
                *text.get_mut(at)? = b',';
                at = put_fixed6(text, at + 1, x)?;
            }
        }
        *text.get_mut(at)? = b'\n';
        Some(at + 1)
    }

    /// Yaw, pitch, roll of `tool` as [`to_trans`] gives them, converted again only when the
    /// orientation changed since the last row.
    fn angles(&mut self, tool: &Pose) -> [f64; 3] {
        let bits = tool.rotation.coords.map(f64::to_bits);
        let key = [bits[0], bits[1], bits[2], bits[3]];
        if let Some((last, angles)) = self.last_rotation
            && last == key
        {
            return angles;
        }
        let [_, _, _, yaw, pitch, roll] = to_trans(tool);
        let angles = [yaw, pitch, roll];
        self.last_rotation = Some((key, angles));
        angles
    }

    /// Flushes the buffer and returns the writer.
    pub fn finish(mut self) -> Result<W, OutputError> {
        self.flush_buffer()?;
        Ok(self.out.take().expect("a trace writer is finished once"))
    }

    /// Gives the buffered rows to the writer (without flushing the writer itself).
    pub(crate) fn flush_buffer(&mut self) -> Result<(), OutputError> {
        let Some(out) = &mut self.out else {
            return Ok(());
        };
        let result = out.write_all(&self.buffer);
        self.buffer.clear();
        result.map_err(|source| OutputError::Io {
            what: "trace",
            source,
        })
    }
}

/// Rows are given to the writer in chunks of about this many bytes.
const BUFFER_BYTES: usize = 64 * 1024;

impl<W: Write> Drop for TraceWriter<W> {
    /// A writer dropped without [`TraceWriter::finish`] still writes its rows (errors are
    /// lost, as with a dropped `BufWriter`).
    fn drop(&mut self) {
        let _ = self.flush_buffer();
    }
}

/// Refuses a row of a trace with `joints` joints (and the servo columns when `servo_columns`)
/// as [`TraceWriter::write`] does: a wrong joint count, a non-finite number (the first column
/// that has one is named; `pose` is the row's x, y, z, yaw, pitch, roll), or servo columns
/// without a measured joint and an error per joint. Returns the servo columns to write. The
/// trace thread checks its samples with it too, so both refuse the same sample alike.
pub(crate) fn check_sample<'s>(
    sample: &TraceSample<'s>,
    pose: &[f64; 6],
    joints: usize,
    servo_columns: bool,
) -> Result<Option<ServoColumns<'s>>, OutputError> {
    if sample.joints.len() != joints {
        return Err(OutputError::JointCount {
            expected: joints,
            found: sample.joints.len(),
        });
    }
    let all_finite = sample.t.is_finite()
        & sample.joints.iter().fold(true, |ok, j| ok & j.is_finite())
        & pose.iter().fold(true, |ok, c| ok & c.is_finite())
        & sample.hand.is_finite();
    if !all_finite {
        const POSE: [&str; 6] = ["x", "y", "z", "yaw", "pitch", "roll"];
        let named = std::iter::once(("t".to_string(), sample.t))
            .chain((sample.joints.iter().enumerate()).map(|(i, &j)| (format!("j{}", i + 1), j)))
            .chain(POSE.iter().zip(pose).map(|(n, &c)| (n.to_string(), c)))
            .chain(std::iter::once(("hand".to_string(), sample.hand)));
        for (field, value) in named {
            if !value.is_finite() {
                return Err(OutputError::NotFinite {
                    what: "trace",
                    field,
                    value,
                });
            }
        }
    }
    if !servo_columns {
        return Ok(None);
    }
    // Both must have a column per joint (the first that does not is reported).
    let found = sample.servo.map_or(0, |s| {
        if s.measured.len() != joints {
            s.measured.len()
        } else {
            s.error.len()
        }
    });
    let Some(servo) = sample.servo.filter(|_| found == joints) else {
        return Err(OutputError::JointCount {
            expected: joints,
            found,
        });
    };
    for (prefix, values) in [("m", servo.measured), ("e", servo.error)] {
        for (i, &x) in values.iter().enumerate() {
            if !x.is_finite() {
                return Err(OutputError::NotFinite {
                    what: "trace",
                    field: format!("{prefix}{}", i + 1),
                    value: x,
                });
            }
        }
    }
    Ok(Some(servo))
}

/// Writes the text of `x` (finite) at `text[at..]`, from the column's memo when `x` is its
/// last value; the position after it, or `None` when the text does not fit the memo.
#[inline(always)]
fn put_memo(
    text: &mut [u8],
    at: usize,
    memo: &mut ColumnMemo,
    x: f64,
    angle: bool,
) -> Option<usize> {
    if memo.len == 0 || memo.bits != x.to_bits() {
        refill_memo(memo, x, angle)?;
    }
    // The whole memo (a fixed-size copy, no call to memcpy); the row goes on after its text.
    text.get_mut(at..at + FIXED6_MAX_LEN)?
        .copy_from_slice(&memo.text);
    Some(at + usize::from(memo.len))
}

/// Formats `x` into `memo`; `None` (and an empty memo) when the text does not fit. An angle
/// that prints as `-180.000000` is written `180.000000`.
#[inline(never)]
fn refill_memo(memo: &mut ColumnMemo, x: f64, angle: bool) -> Option<()> {
    memo.len = 0;
    let mut len = fixed6_into(x, &mut memo.text)?;
    if angle && &memo.text[..len] == b"-180.000000" {
        memo.text.copy_within(1..len, 0);
        len -= 1;
    }
    memo.bits = x.to_bits();
    memo.len = len as u8;
    Some(())
}

/// Writes [`fixed6`](crate::sim::fixed6)`(x)` at `text[at..]`; the position after it, or
/// `None` when it does not fit [`FIXED6_MAX_LEN`] bytes.
#[inline(always)]
fn put_fixed6(text: &mut [u8], at: usize, x: f64) -> Option<usize> {
    let buffer = text.get_mut(at..)?.first_chunk_mut::<FIXED6_MAX_LEN>()?;
    Some(at + fixed6_into(x, buffer)?)
}

/// `n` in decimal, as `n.to_string()` writes it, right-aligned in ten bytes.
fn decimal_text(mut n: u32) -> [u8; 10] {
    let mut digits = [b'0'; 10];
    let mut at = digits.len();
    loop {
        at -= 1;
        digits[at] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    digits
}

/// The number of decimal digits of `n` (1 for 0).
fn decimal_len(n: u32) -> u8 {
    n.checked_ilog10().unwrap_or(0) as u8 + 1
}

/// The longest row of a trace with `joints` joints: every number at the memo's length plus its
/// comma, the line number and the line break.
fn max_row_len(joints: usize, servo_columns: bool) -> usize {
    let numbers = 1 + joints + 7 + if servo_columns { 2 * joints } else { 0 };
    numbers * (FIXED6_MAX_LEN + 1) + 10 + 1
}

/// A row written with the exact formatter alone, for rows with numbers too long for the
/// memos (|x| ≥ 10¹⁷): the same text [`TraceWriter::write`] gives any row, built the slow way.
fn row_text_exact(
    sample: &TraceSample<'_>,
    pose: &[f64; 6],
    servo: Option<ServoColumns<'_>>,
) -> String {
    let mut row = fixed6(sample.t);
    let pose_columns = pose.iter().enumerate().map(|(i, &c)| (c, i >= 3));
    let columns = (sample.joints.iter().map(|&j| (j, false)))
        .chain(pose_columns)
        .chain(std::iter::once((sample.hand, false)));
    for (x, angle) in columns {
        row.push(',');
        let text = fixed6(x);
        row.push_str(if angle && text == "-180.000000" {
            &text[1..]
        } else {
            &text
        });
    }
    row.push(',');
    row.push_str(&sample.line.to_string());
    for &x in servo.iter().flat_map(|s| s.measured.iter().chain(s.error)) {
        row.push(',');
        push_fixed6(&mut row, x);
    }
    row.push('\n');
    row
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::geometry::trans;

    /// The spec's rule for one real, from Rust's exact formatting: 6 decimals, no `-0.000000`,
    /// and for an angle no `-180.000000`.
    fn reference_text(x: f64, angle: bool) -> String {
        let mut text = format!("{x:.6}");
        if text.starts_with('-') && text[1..].bytes().all(|b| b == b'0' || b == b'.') {
            text.remove(0);
        }
        if angle && text == "-180.000000" {
            text.remove(0);
        }
        text
    }

    fn reference_row(sample: &TraceSample<'_>) -> String {
        let pose = to_trans(sample.tool);
        let mut columns = vec![reference_text(sample.t, false)];
        columns.extend(sample.joints.iter().map(|&j| reference_text(j, false)));
        columns.extend((0..6).map(|i| reference_text(pose[i], i >= 3)));
        columns.push(reference_text(sample.hand, false));
        columns.push(sample.line.to_string());
        if let Some(servo) = sample.servo {
            let extra = servo.measured.iter().chain(servo.error);
            columns.extend(extra.map(|&x| reference_text(x, false)));
        }
        columns.join(",") + "\n"
    }

    /// Rows written through the column memos and the row buffer are the reference's bytes:
    /// values that repeat from row to row (memo hits), that change, that are too long for a
    /// memo (|x| ≥ 10¹⁷, the exact formatter's row), that round to −0 or to −180, and line
    /// numbers that repeat and change, with and without servo columns.
    #[test]
    fn rows_are_the_reference_formatting_of_their_numbers() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x7ace);
        let rows = crate::test_support::cases(4000);
        let pick = |rng: &mut ChaCha8Rng| -> f64 {
            match rng.random_range(0..10) {
                0 => 0.0,
                1 => -4e-7,
                2 => 123.4565,
                3 => rng.random_range(-1e-6..1e-6),
                4 => rng.random_range(-1e9..1e9),
                5 => [1e17, -2.5e18, 1e300, 9.999_999_999e16][rng.random_range(0..4)],
                _ => rng.random_range(-2000.0..2000.0),
            }
        };
        for servo_columns in [false, true] {
            let joints = 6;
            let mut writer = if servo_columns {
                TraceWriter::with_servo_columns(Vec::new(), joints).unwrap()
            } else {
                TraceWriter::new(Vec::new(), joints).unwrap()
            };
            let mut want = if servo_columns {
                format!("{},{}\n", header(joints), servo_header(joints))
            } else {
                format!("{}\n", header(joints))
            };
            let mut values = [0.0; 6 + 12];
            let (mut tool, mut line, mut hand) = (trans(0.0, 0.0, 0.0, 0.0, 0.0, 0.0), 0, 0.0);
            for k in 0..rows {
                // About half the columns keep their value from the last row.
                for v in values.iter_mut() {
                    if rng.random_bool(0.5) {
                        *v = pick(&mut rng);
                    }
                }
                if rng.random_bool(0.3) {
                    let roll = if rng.random_bool(0.2) {
                        -179.999_999_9
                    } else {
                        rng.random_range(-180.0..180.0)
                    };
                    let (x, y, z) = (pick(&mut rng), pick(&mut rng), pick(&mut rng));
                    let pitch = rng.random_range(0.0..180.0);
                    tool = trans(x, y, z, rng.random_range(-180.0..180.0), pitch, roll);
                }
                if rng.random_bool(0.1) {
                    line = rng.random_range(0..100_000);
                }
                if rng.random_bool(0.1) {
                    hand = pick(&mut rng);
                }
                let (measured, error) = values[6..].split_at(6);
                let sample = TraceSample {
                    t: k as f64 * 0.004,
                    joints: &values[..6],
                    tool: &tool,
                    hand,
                    line,
                    servo: servo_columns.then_some(ServoColumns { measured, error }),
                };
                writer.write(&sample).unwrap();
                want.push_str(&reference_row(&sample));
            }
            let got = String::from_utf8(writer.finish().unwrap()).unwrap();
            for (n, (got, want)) in got.lines().zip(want.lines()).enumerate() {
                assert_eq!(got, want, "row {n}, servo columns {servo_columns}");
            }
            assert_eq!(got.len(), want.len());
        }
    }
}
