//! Numeric comparison of two traces (CSV, spec section 6) and of two events files (JSON Lines).

use std::fmt::Write as _;

use super::GoldenError;
use super::sidecar::TestConfig;
use crate::numtext::{Fixed, Num};

/// A line as quoted in a message: at most 60 characters (a trace row can be long).
fn excerpt(line: &str) -> String {
    let mut chars = line.chars();
    let mut text: String = chars.by_ref().take(60).collect();
    if chars.next().is_some() {
        text.push('…');
    }
    text
}

/// Slack for the last printed digit: the files hold 6 decimals, so two values equal within a
/// tolerance may print a rounding step further apart.
const PRINT_SLACK: f64 = 1e-9;

/// Columns holding angles of the tool orientation: +180 and -180 are the same angle.
const ANGLE_COLUMNS: [&str; 3] = ["yaw", "pitch", "roll"];

/// A trace read back: its header and its rows of numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Column names, `t` first.
    pub columns: Vec<String>,
    /// One row per sample, as many numbers as columns.
    pub rows: Vec<Vec<f64>>,
}

impl Trace {
    /// Parses a trace CSV; `name` is for messages.
    pub fn parse(text: &str, name: &str) -> Result<Trace, GoldenError> {
        let mut lines = text.lines();
        let header = lines.next().ok_or_else(|| GoldenError::Trace {
            path: name.to_string(),
            reason: "the file is empty (no header row)".to_string(),
        })?;
        let columns: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
        if columns.first().map(String::as_str) != Some("t") {
            return Err(GoldenError::Trace {
                path: name.to_string(),
                reason: format!("the first column must be `t`, found `{}`", excerpt(header)),
            });
        }
        let mut rows = Vec::new();
        for (index, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let row: Result<Vec<f64>, _> = line.split(',').map(|v| v.trim().parse()).collect();
            let row = match row {
                Ok(row) if row.len() == columns.len() => row,
                _ => {
                    return Err(GoldenError::Trace {
                        path: name.to_string(),
                        reason: format!(
                            "row {} is not {} numbers: `{}`",
                            index + 2,
                            columns.len(),
                            excerpt(line)
                        ),
                    });
                }
            };
            // RPL never writes one; a NaN would compare equal to anything within a tolerance.
            if let Some(column) = row.iter().position(|v| !v.is_finite()) {
                return Err(GoldenError::Trace {
                    path: name.to_string(),
                    reason: format!(
                        "row {} has a value in column `{}` that is not a finite number",
                        index + 2,
                        columns[column]
                    ),
                });
            }
            rows.push(row);
        }
        Ok(Trace { columns, rows })
    }

    /// Index of a column by name.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// Time of the last sample (0 for an empty trace).
    pub fn duration(&self) -> f64 {
        self.rows.last().map_or(0.0, |row| row[0])
    }
}

/// The first sample where the two traces differ beyond the tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// 1-based sample number (row after the header).
    pub sample: usize,
    /// Time of the sample in the golden trace, s.
    pub time: f64,
    /// The column's name.
    pub column: String,
    /// The golden value.
    pub expected: f64,
    /// The value of this run.
    pub actual: f64,
    /// The tolerance that was exceeded.
    pub tolerance: f64,
}

/// The largest deviation of one column over the samples both traces have.
#[derive(Debug, Clone, PartialEq)]
pub struct Deviation {
    /// The column's name (`j1`, ...).
    pub column: String,
    /// The largest absolute difference, in the column's unit.
    pub max: f64,
    /// The golden time where it occurs, s.
    pub time: f64,
}

/// How a run's trace compares with the golden one.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceComparison {
    /// Set when the headers differ (then nothing else is compared): golden, actual.
    pub header: Option<(Vec<String>, Vec<String>)>,
    /// The first sample beyond the tolerance, among the samples both traces have.
    pub first_divergence: Option<Divergence>,
    /// Per joint column (`j1..jn`), the largest deviation.
    pub joints: Vec<Deviation>,
    /// Samples: golden, actual.
    pub samples: (usize, usize),
    /// Duration (time of the last sample), s: golden, actual.
    pub duration: (f64, f64),
}

impl TraceComparison {
    /// Whether the traces agree: same header, same number of samples, no divergence.
    pub fn passed(&self) -> bool {
        self.header.is_none() && self.first_divergence.is_none() && self.samples.0 == self.samples.1
    }

    /// A human report of the differences (empty when it passed), lines indented by two spaces.
    pub fn report(&self) -> String {
        let mut out = String::new();
        if let Some((expected, actual)) = &self.header {
            let _ = writeln!(
                out,
                "  trace header differs: expected {}, actual {}",
                expected.join(","),
                actual.join(",")
            );
            return out;
        }
        if let Some(d) = &self.first_divergence {
            let _ = writeln!(
                out,
                "  first divergence at t = {} s (sample {}), column {}: expected {}, actual {} (tolerance {})",
                Fixed(d.time, 6),
                d.sample,
                d.column,
                Fixed(d.expected, 6),
                Fixed(d.actual, 6),
                Num(d.tolerance)
            );
        }
        if !self.joints.is_empty() && !self.passed() {
            let parts: Vec<String> = self
                .joints
                .iter()
                .map(|d| {
                    format!(
                        "{} {} (t = {})",
                        d.column,
                        Fixed(d.max, 6),
                        Fixed(d.time, 3)
                    )
                })
                .collect();
            let _ = writeln!(out, "  largest deviation per joint: {}", parts.join(", "));
        }
        let (expected, actual) = self.duration;
        if self.samples.0 != self.samples.1 || (expected - actual).abs() > PRINT_SLACK {
            let _ = writeln!(
                out,
                "  duration changed: {} s -> {} s ({}{} s); samples {} -> {}",
                Fixed(expected, 6),
                Fixed(actual, 6),
                if actual >= expected { "+" } else { "" },
                Fixed(actual - expected, 6),
                self.samples.0,
                self.samples.1
            );
        }
        out
    }
}

/// Difference of two values of a column: angles of the tool orientation wrap at 360.
fn difference(column: &str, expected: f64, actual: f64) -> f64 {
    let diff = (expected - actual).abs();
    if ANGLE_COLUMNS.contains(&column) && diff.is_finite() {
        let wrapped = diff % 360.0;
        wrapped.min(360.0 - wrapped)
    } else {
        diff
    }
}

/// Compares a run's trace with the golden one, column by column, with the tolerances of `config`.
pub fn compare_traces(golden: &Trace, actual: &Trace, config: &TestConfig) -> TraceComparison {
    let samples = (golden.rows.len(), actual.rows.len());
    let duration = (golden.duration(), actual.duration());
    if golden.columns != actual.columns {
        return TraceComparison {
            header: Some((golden.columns.clone(), actual.columns.clone())),
            first_divergence: None,
            joints: Vec::new(),
            samples,
            duration,
        };
    }
    let tolerances: Vec<f64> = golden
        .columns
        .iter()
        .map(|c| config.tolerance_of(c))
        .collect();
    let mut joints: Vec<(usize, Deviation)> = golden
        .columns
        .iter()
        .enumerate()
        .filter(|(_, c)| is_joint_column(c))
        .map(|(i, c)| {
            let deviation = Deviation {
                column: c.clone(),
                max: 0.0,
                time: 0.0,
            };
            (i, deviation)
        })
        .collect();
    let mut first_divergence = None;
    for (index, (want, got)) in golden.rows.iter().zip(&actual.rows).enumerate() {
        if first_divergence.is_none() {
            for (column, name) in golden.columns.iter().enumerate() {
                let diff = difference(name, want[column], got[column]);
                if diff.is_nan() || diff > tolerances[column] + PRINT_SLACK {
                    first_divergence = Some(Divergence {
                        sample: index + 1,
                        time: want[0],
                        column: name.clone(),
                        expected: want[column],
                        actual: got[column],
                        tolerance: tolerances[column],
                    });
                    break;
                }
            }
        }
        for (column, deviation) in &mut joints {
            let diff = (want[*column] - got[*column]).abs();
            if diff > deviation.max {
                deviation.max = diff;
                deviation.time = want[0];
            }
        }
    }
    TraceComparison {
        header: None,
        first_divergence,
        joints: joints.into_iter().map(|(_, d)| d).collect(),
        samples,
        duration,
    }
}

/// `j` followed by a joint number.
pub fn is_joint_column(name: &str) -> bool {
    name.strip_prefix('j')
        .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
}

/// The first difference between two events files (JSON Lines), numbers compared within
/// `tolerance`; `None` when they agree. Lines that are not JSON compare as text.
pub fn compare_events(golden: &str, actual: &str, tolerance: f64) -> Option<String> {
    let want: Vec<&str> = golden.lines().filter(|l| !l.trim().is_empty()).collect();
    let got: Vec<&str> = actual.lines().filter(|l| !l.trim().is_empty()).collect();
    for (index, (w, g)) in want.iter().zip(&got).enumerate() {
        let same = match (
            serde_json::from_str::<serde_json::Value>(w),
            serde_json::from_str::<serde_json::Value>(g),
        ) {
            (Ok(a), Ok(b)) => json_close(&a, &b, tolerance),
            _ => w == g,
        };
        if !same {
            return Some(format!(
                "  event {} differs:\n    expected {w}\n    actual   {g}",
                index + 1
            ));
        }
    }
    match want.len().cmp(&got.len()) {
        std::cmp::Ordering::Equal => None,
        std::cmp::Ordering::Greater => Some(format!(
            "  events: {} expected, {} actual; first missing: {}",
            want.len(),
            got.len(),
            want[got.len()]
        )),
        std::cmp::Ordering::Less => Some(format!(
            "  events: {} expected, {} actual; first extra: {}",
            want.len(),
            got.len(),
            got[want.len()]
        )),
    }
}

fn json_close(a: &serde_json::Value, b: &serde_json::Value, tolerance: f64) -> bool {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => match (x.as_f64(), y.as_f64()) {
            (Some(x), Some(y)) => (x - y).abs() <= tolerance + PRINT_SLACK,
            _ => x == y,
        },
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(x, y)| json_close(x, y, tolerance))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| json_close(v, w, tolerance)))
        }
        _ => a == b,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(text: &str) -> Trace {
        Trace::parse(text, "test").unwrap()
    }

    #[test]
    fn first_divergence_names_time_column_and_values() {
        let golden = trace("t,j1,j2,line\n0.000000,1.0,2.0,0\n0.004000,2.0,3.0,3\n");
        let moved = trace("t,j1,j2,line\n0.000000,1.0,2.0,0\n0.004000,2.0,3.5,3\n");
        let config = TestConfig::default();
        assert!(compare_traces(&golden, &golden, &config).passed());
        let result = compare_traces(&golden, &moved, &config);
        let d = result.first_divergence.clone().unwrap();
        assert_eq!((d.sample, d.time, d.column.as_str()), (2, 0.004, "j2"));
        assert_eq!((d.expected, d.actual), (2.0 + 1.0, 3.5));
        assert_eq!(result.joints[1].max, 0.5);
        assert_eq!(result.joints[0].max, 0.0);
    }

    #[test]
    fn within_the_tolerance_is_equal_and_angles_wrap() {
        let golden = trace("t,j1,yaw\n0.000000,1.000000,180.000000\n");
        let close = trace("t,j1,yaw\n0.000000,1.0000005,-179.9999995\n");
        assert!(compare_traces(&golden, &close, &TestConfig::default()).passed());
        // A joint does not wrap: -180 and 180 are different arm positions.
        let joint = trace("t,j1,yaw\n0.000000,-359.0,180.0\n");
        let wrapped = trace("t,j1,yaw\n0.000000,1.0,180.0\n");
        assert!(!compare_traces(&joint, &wrapped, &TestConfig::default()).passed());
    }

    #[test]
    fn a_shorter_trace_fails_with_the_duration_change() {
        let golden = trace("t,j1\n0.000000,1.0\n0.004000,1.0\n0.008000,1.0\n");
        let short = trace("t,j1\n0.000000,1.0\n0.004000,1.0\n");
        let result = compare_traces(&golden, &short, &TestConfig::default());
        assert!(!result.passed());
        assert_eq!(result.samples, (3, 2));
        assert!(
            result
                .report()
                .contains("0.008000 s -> 0.004000 s (-0.004000 s)")
        );
    }

    #[test]
    fn events_compare_numbers_within_the_tolerance() {
        let golden = r#"{"t":0.100000,"kind":"signal","line":3,"signal":1,"on":true}"#;
        let close = r#"{"t":0.1000004,"kind":"signal","line":3,"signal":1,"on":true}"#;
        let off = r#"{"t":0.100000,"kind":"signal","line":3,"signal":1,"on":false}"#;
        assert_eq!(compare_events(golden, close, 1e-6), None);
        assert!(
            compare_events(golden, off, 1e-6)
                .unwrap()
                .contains("event 1")
        );
        assert!(
            compare_events(golden, "", 1e-6)
                .unwrap()
                .contains("1 expected, 0 actual")
        );
    }
}
