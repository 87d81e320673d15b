//! What a plot shows, computed from a trace: joint positions, velocities and accelerations by
//! finite differences, the tool path, and the events of the run.

use crate::golden::{Trace, is_joint_column};

use super::PlotError;

/// One series per joint, sampled at [`PlotData::time`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlotData {
    /// Sample times, s.
    pub time: Vec<f64>,
    /// Joint names (`j1..jn`), in column order.
    pub joint_names: Vec<String>,
    /// Per joint, positions (deg or mm).
    pub position: Vec<Vec<f64>>,
    /// Per joint, velocities (deg/s or mm/s): central differences.
    pub velocity: Vec<Vec<f64>>,
    /// Per joint, accelerations (deg/s² or mm/s²): second differences of the positions.
    pub acceleration: Vec<Vec<f64>>,
    /// Tool point per sample, mm.
    pub tool: Vec<[f64; 3]>,
    /// Events to mark.
    pub events: Vec<Marker>,
}

/// An event marked on the plots.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Time, s.
    pub time: f64,
    /// `grip`, `signal`, `contact` or `error`.
    pub kind: String,
    /// A short label (`grip 0`, `signal 1 on`, ...).
    pub label: String,
}

/// The largest magnitude a plot shows (deg, mm, s and their rates), far beyond any real trace.
/// Every number of [`PlotData`] is clamped to it (a NaN of a difference of overflowing rates
/// becomes 0), so that plotters' axes and pixel mapping never meet a width or a coordinate
/// that overflows: a trace with one value of 1e303 used to make `rpl plot` loop without end.
/// Values beyond it are drawn at the frame's edge.
pub const AXIS_LIMIT: f64 = 1e12;

/// `x` within ±[`AXIS_LIMIT`], NaN as 0.
fn shown(x: f64) -> f64 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(-AXIS_LIMIT, AXIS_LIMIT)
    }
}

fn shown_all(values: Vec<f64>) -> Vec<f64> {
    values.into_iter().map(shown).collect()
}

/// Event kinds marked on the plots.
const MARKED_KINDS: [&str; 4] = ["grip", "signal", "contact", "error"];

impl PlotData {
    /// Plot data of a trace and, optionally, the events file (JSON Lines) of the same run.
    pub fn new(trace: &Trace, events: Option<&str>) -> Result<PlotData, PlotError> {
        let joints: Vec<usize> = (0..trace.columns.len())
            .filter(|&c| is_joint_column(&trace.columns[c]))
            .collect();
        let tool: Vec<usize> = ["x", "y", "z"]
            .iter()
            .filter_map(|c| trace.column(c))
            .collect();
        if joints.is_empty() || tool.len() != 3 {
            return Err(PlotError::Columns {
                found: trace.columns.join(","),
            });
        }
        if trace.rows.is_empty() {
            return Err(PlotError::Empty);
        }
        let time: Vec<f64> = trace.rows.iter().map(|r| r[0]).collect();
        let position: Vec<Vec<f64>> = joints
            .iter()
            .map(|&c| trace.rows.iter().map(|r| r[c]).collect())
            .collect();
        let velocity = position
            .iter()
            .map(|q| shown_all(first_derivative(&time, q)))
            .collect();
        let acceleration = position
            .iter()
            .map(|q| shown_all(second_derivative(&time, q)))
            .collect();
        let mut events = events.map(parse_events).transpose()?.unwrap_or_default();
        for event in &mut events {
            event.time = shown(event.time);
        }
        Ok(PlotData {
            joint_names: joints.iter().map(|&c| trace.columns[c].clone()).collect(),
            tool: trace
                .rows
                .iter()
                .map(|r| [shown(r[tool[0]]), shown(r[tool[1]]), shown(r[tool[2]])])
                .collect(),
            events,
            time: shown_all(time),
            position: position.into_iter().map(shown_all).collect(),
            velocity,
            acceleration,
        })
    }

    /// The tool point at time `t` (the last sample at or before it).
    pub fn tool_at(&self, t: f64) -> [f64; 3] {
        let index = self.time.partition_point(|&s| s <= t + 1e-9);
        self.tool[index.saturating_sub(1)]
    }
}

/// Central differences inside, one-sided at the ends; zero for a single sample.
pub fn first_derivative(time: &[f64], values: &[f64]) -> Vec<f64> {
    let n = values.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let dt = time[b] - time[a];
            if dt > 0.0 {
                (values[b] - values[a]) / dt
            } else {
                0.0
            }
        })
        .collect()
}

/// Second differences on a possibly uneven grid; the end samples take their neighbour's value.
pub fn second_derivative(time: &[f64], values: &[f64]) -> Vec<f64> {
    let n = values.len();
    if n < 3 {
        return vec![0.0; n];
    }
    let mut out = vec![0.0; n];
    for i in 1..n - 1 {
        let (h1, h2) = (time[i] - time[i - 1], time[i + 1] - time[i]);
        if h1 > 0.0 && h2 > 0.0 {
            let slope_in = (values[i] - values[i - 1]) / h1;
            let slope_out = (values[i + 1] - values[i]) / h2;
            out[i] = 2.0 * (slope_out - slope_in) / (h1 + h2);
        }
    }
    out[0] = out[1];
    out[n - 1] = out[n - 2];
    out
}

/// Grip, signal, contact and error events of an events file; lines that are not events are
/// left out.
/// The markers of an events file: every non-blank line an event object with a time `t` and a
/// `kind` (kinds that are not marked are skipped); anything else is refused, so that a trace
/// given as the events file is not read as "no events".
fn parse_events(text: &str) -> Result<Vec<Marker>, PlotError> {
    let mut markers = Vec::new();
    for (index, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let bad = |reason: &str| PlotError::Events {
            line: index + 1,
            reason: reason.to_string(),
        };
        let event: serde_json::Value =
            serde_json::from_str(line).map_err(|_| bad("it is not a JSON object"))?;
        let time = event
            .get("t")
            .and_then(serde_json::Value::as_f64)
            .ok_or_else(|| bad("it has no time `t`"))?;
        let kind = event
            .get("kind")
            .and_then(serde_json::Value::as_str)
            .ok_or_else(|| bad("it has no `kind`"))?
            .to_string();
        if !MARKED_KINDS.contains(&kind.as_str()) {
            continue;
        }
        let label = match kind.as_str() {
            "grip" => format!(
                "grip {}",
                crate::numtext::Num(event.get("opening").and_then(|v| v.as_f64()).unwrap_or(0.0))
            ),
            "signal" => format!(
                "signal {} {}",
                event.get("signal").and_then(|v| v.as_i64()).unwrap_or(0),
                if event.get("on").and_then(|v| v.as_bool()) == Some(true) {
                    "on"
                } else {
                    "off"
                }
            ),
            "contact" => format!(
                "contact {}",
                event.get("object").and_then(|v| v.as_str()).unwrap_or("?")
            ),
            _ => kind.clone(),
        };
        markers.push(Marker { time, kind, label });
    }
    Ok(markers)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_of_a_parabola_are_exact() {
        // q = 3 t² sampled every 4 ms: q' = 6 t, q'' = 6 (central differences are exact for a
        // parabola).
        let time: Vec<f64> = (0..10).map(|k| 0.004 * k as f64).collect();
        let q: Vec<f64> = time.iter().map(|t| 3.0 * t * t).collect();
        let v = first_derivative(&time, &q);
        let a = second_derivative(&time, &q);
        for i in 1..9 {
            assert!((v[i] - 6.0 * time[i]).abs() < 1e-9);
            assert!((a[i] - 6.0).abs() < 1e-6);
        }
        assert!((a[0] - 6.0).abs() < 1e-6 && (a[9] - 6.0).abs() < 1e-6);
    }

    #[test]
    fn events_become_markers() {
        let events = "{\"t\":0.5,\"kind\":\"signal\",\"line\":3,\"signal\":2,\"on\":true}\n\
                      {\"t\":0.6,\"kind\":\"type\",\"line\":4,\"text\":\"hi\"}\n\
                      {\"t\":0.7,\"kind\":\"grip\",\"line\":5,\"opening\":0.0,\"held\":true}\n";
        let markers = parse_events(events).unwrap();
        assert_eq!(markers.len(), 2);
        assert_eq!(markers[0].label, "signal 2 on");
        assert_eq!(
            (markers[1].time, markers[1].label.as_str()),
            (0.7, "grip 0")
        );
    }
}
