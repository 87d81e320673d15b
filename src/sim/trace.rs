//! The trace CSV (spec section 6): a header row, then one row per control period with `t` (s),
//! the joints `j1..jn` (deg or mm), the tool pose `x,y,z,yaw,pitch,roll` (mm, V+ angles in
//! degrees), `hand` (mm) and `line` (the source line the sample belongs to, 0 for none).
//!
//! Every real has exactly 6 decimals and never prints as `-0.000000`; an angle that prints as
//! `-180.000000` is written `180.000000`, the one form [`clean_angle`](crate::geometry::clean_angle)
//! also uses. `line` is a whole number. Lines end with `\n`.

use std::io::{BufWriter, Write};

use crate::geometry::{Pose, to_trans};
use crate::sim::{OutputError, push_fixed6_bytes};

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
    out: BufWriter<W>,
    joints: usize,
    /// One row's bytes, reused: a row goes to `out` whole or not at all.
    row: Vec<u8>,
    /// Whether rows carry the servo columns `m1..mn,e1..en`.
    servo_columns: bool,
}

/// The servo columns' header, `m1,..,mn,e1,..,en`, without a leading comma.
pub fn servo_header(joints: usize) -> String {
    let measured = (1..=joints).map(|i| format!("m{i}"));
    let errors = (1..=joints).map(|i| format!("e{i}"));
    measured.chain(errors).collect::<Vec<_>>().join(",")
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
            out: BufWriter::with_capacity(64 * 1024, out),
            joints,
            row: Vec::with_capacity(256),
            servo_columns: false,
        };
        let head = header(joints);
        writer.write_line(head.as_bytes())?;
        Ok(writer)
    }

    /// A trace with the servo columns after the spec's (see the module documentation).
    pub fn with_servo_columns(out: W, joints: usize) -> Result<Self, OutputError> {
        let mut writer = TraceWriter {
            out: BufWriter::with_capacity(64 * 1024, out),
            joints,
            row: Vec::with_capacity(512),
            servo_columns: true,
        };
        let head = format!("{},{}", header(joints), servo_header(joints));
        writer.write_line(head.as_bytes())?;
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
        let pose = to_trans(sample.tool);
        let mut row = std::mem::take(&mut self.row);
        row.clear();
        let push = |row: &mut Vec<u8>, field: &dyn Fn() -> String, x: f64, angle: bool| {
            if !x.is_finite() {
                return Err(OutputError::NotFinite {
                    what: "trace",
                    field: field(),
                    value: x,
                });
            }
            if !row.is_empty() {
                row.push(b',');
            }
            let start = row.len();
            push_fixed6_bytes(row, x);
            if angle && &row[start..] == b"-180.000000" {
                row.remove(start);
            }
            Ok(())
        };
        push(&mut row, &|| "t".into(), sample.t, false)?;
        for (i, &j) in sample.joints.iter().enumerate() {
            push(&mut row, &|| format!("j{}", i + 1), j, false)?;
        }
        const POSE: [&str; 6] = ["x", "y", "z", "yaw", "pitch", "roll"];
        for (i, &c) in pose.iter().enumerate() {
            push(&mut row, &|| POSE[i].into(), c, i >= 3)?;
        }
        push(&mut row, &|| "hand".into(), sample.hand, false)?;
        row.push(b',');
        push_decimal(&mut row, sample.line);
        if self.servo_columns {
            self.push_servo_columns(&mut row, sample.servo)?;
        }
        let result = self.write_line(&row);
        self.row = row;
        result
    }

    fn push_servo_columns(
        &self,
        row: &mut Vec<u8>,
        servo: Option<ServoColumns<'_>>,
    ) -> Result<(), OutputError> {
        let found = servo.map_or(0, |s| s.measured.len().min(s.error.len()));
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

    /// Flushes the buffer and returns the writer.
    pub fn finish(self) -> Result<W, OutputError> {
        self.out.into_inner().map_err(|e| OutputError::Io {
            what: "trace",
            source: e.into_error(),
        })
    }

    fn write_line(&mut self, line: &[u8]) -> Result<(), OutputError> {
        self.out
            .write_all(line)
            .and_then(|_| self.out.write_all(b"\n"))
            .map_err(|source| OutputError::Io {
                what: "trace",
                source,
            })
    }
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
