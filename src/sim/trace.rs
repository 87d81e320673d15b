//! The trace CSV (spec section 6): a header row, then one row per control period with `t` (s),
//! the joints `j1..jn` (deg or mm), the tool pose `x,y,z,yaw,pitch,roll` (mm, V+ angles in
//! degrees), `hand` (mm) and `line` (the source line the sample belongs to, 0 for none).
//!
//! Every real has exactly 6 decimals and never prints as `-0.000000`; an angle that prints as
//! `-180.000000` is written `180.000000`, the one form [`clean_angle`](crate::geometry::clean_angle)
//! also uses. `line` is a whole number. Lines end with `\n`.

use std::io::Write;

use crate::geometry::{Pose, to_trans};
use crate::sim::{FIXED6_MAX_LEN, OutputError, fixed6_into, push_fixed6_bytes};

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
        writer.buffer.clear();
        let head = format!("{},{}\n", header(joints), servo_header(joints));
        writer.buffer.extend_from_slice(head.as_bytes());
        Ok(writer)
    }

    /// Appends one row.
    pub fn write(&mut self, sample: &TraceSample<'_>) -> Result<(), OutputError> {
        if sample.joints.len() != self.joints {
            return Err(OutputError::JointCount {
                expected: self.joints,
                found: sample.joints.len(),
            });
        }
        let mut buffer = std::mem::take(&mut self.buffer);
        let start = buffer.len();
        let filled = self.fill_row(&mut buffer, sample);
        if filled.is_err() {
            buffer.truncate(start);
        } else {
            buffer.push(b'\n');
        }
        self.buffer = buffer;
        filled?;
        if self.buffer.len() >= BUFFER_BYTES {
            self.flush_buffer()?;
        }
        Ok(())
    }

    fn fill_row(&mut self, row: &mut Vec<u8>, sample: &TraceSample<'_>) -> Result<(), OutputError> {
        const POSE: [&str; 6] = ["x", "y", "z", "yaw", "pitch", "roll"];
        let check = |field: &dyn Fn() -> String, x: f64| {
            if x.is_finite() {
                Ok(())
            } else {
                Err(OutputError::NotFinite {
                    what: "trace",
                    field: field(),
                    value: x,
                })
            }
        };
        check(&|| "t".into(), sample.t)?;
        push_fixed6_bytes(row, sample.t);
        for (i, &j) in sample.joints.iter().enumerate() {
            check(&|| format!("j{}", i + 1), j)?;
            row.push(b',');
            push_memo(row, &mut self.memo[i], j, false);
        }
        let position = sample.tool.translation.vector;
        let angles = self.angles(sample.tool);
        let pose = [
            position.x, position.y, position.z, angles[0], angles[1], angles[2],
        ];
        for (i, &c) in pose.iter().enumerate() {
            check(&|| POSE[i].into(), c)?;
            row.push(b',');
            push_memo(row, &mut self.memo[self.joints + i], c, i >= 3);
        }
        check(&|| "hand".into(), sample.hand)?;
        row.push(b',');
        push_memo(row, &mut self.memo[self.joints + 6], sample.hand, false);
        row.push(b',');
        push_decimal(row, sample.line);
        if self.servo_columns {
            self.push_servo_columns(row, sample.servo)?;
        }
        Ok(())
    }

    fn push_servo_columns(
        &self,
        row: &mut Vec<u8>,
        servo: Option<ServoColumns<'_>>,
    ) -> Result<(), OutputError> {
        // Both must have a column per joint (the first that does not is reported).
        let found = servo.map_or(0, |s| {
            if s.measured.len() != self.joints {
                s.measured.len()
            } else {
                s.error.len()
            }
        });
        let Some(servo) = servo.filter(|_| found == self.joints) else {
            return Err(OutputError::JointCount {
                expected: self.joints,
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
                row.push(b',');
                push_fixed6_bytes(row, x);
            }
        }
        Ok(())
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

/// Appends the text of `x` (finite), from the column's memo when `x` is its last value. An
/// angle that prints as `-180.000000` is written `180.000000`.
#[inline(always)]
fn push_memo(row: &mut Vec<u8>, memo: &mut ColumnMemo, x: f64, angle: bool) {
    let bits = x.to_bits();
    if (memo.len == 0 || memo.bits != bits) && !refill_memo(row, memo, x, angle) {
        return;
    }
    // The whole buffer (a fixed-size copy, no call to memcpy), then cut to the text.
    let start = row.len();
    row.extend_from_slice(&memo.text);
    row.truncate(start + usize::from(memo.len));
}

/// Formats `x` into `memo`; false when the text does not fit (|x| ≥ 10¹⁷), which is then
/// formatted straight into `row` and not remembered.
#[inline(never)]
fn refill_memo(row: &mut Vec<u8>, memo: &mut ColumnMemo, x: f64, angle: bool) -> bool {
    let Some(mut len) = fixed6_into(x, &mut memo.text) else {
        let start = row.len();
        push_fixed6_bytes(row, x);
        if angle && &row[start..] == b"-180.000000" {
            row.remove(start);
        }
        memo.len = 0;
        return false;
    };
    if angle && &memo.text[..len] == b"-180.000000" {
        memo.text.copy_within(1..len, 0);
        len -= 1;
    }
    memo.bits = x.to_bits();
    memo.len = len as u8;
    true
}

/// Appends `n` in decimal, as `n.to_string()` writes it.
fn push_decimal(out: &mut Vec<u8>, mut n: u32) {
    let mut digits = [0u8; 10];
    let mut at = digits.len();
    loop {
        at -= 1;
        digits[at] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    out.extend_from_slice(&digits[at..]);
}
