//! Output shapes shared by the commands: the spec's JSON of a transformation (section 6) and
//! fixed-decimal text, both with near-zero values cleaned so that `-0` and `1e-17` never show.

use serde_json::{Value, json};

use crate::geometry::{Pose, to_rpy, to_trans};

/// Below this magnitude a value is printed as 0.
pub const NEAR_ZERO: f64 = 1e-9;

/// Output resolution: values are rounded to multiples of [`NEAR_ZERO`].
const STEPS_PER_UNIT: f64 = 1e9;

/// `v` for output: exactly 0 when |v| < [`NEAR_ZERO`] (never -0.0), otherwise rounded to a
/// multiple of NEAR_ZERO. A nanometre or nano-degree is far below anything physical, and the
/// rounding keeps floating-point noise (`-0.9999999999999998`) out of the output.
pub fn clean(v: f64) -> f64 {
    if v.abs() < NEAR_ZERO {
        return 0.0;
    }
    let steps = (v * STEPS_PER_UNIT).round();
    // Dividing (rather than multiplying by NEAR_ZERO) gives the double nearest to the decimal,
    // so 452.1 prints as 452.1.
    if steps.is_finite() {
        steps / STEPS_PER_UNIT
    } else {
        v
    }
}

/// A value with `decimals` decimals, never printed as `-0.000`; from 1e15 on in the shortest
/// exponent form (`1.7e308`), where decimals say nothing.
pub fn fixed(v: f64, decimals: usize) -> String {
    if crate::numtext::is_huge(v) {
        return crate::numtext::exponent(v);
    }
    let text = format!("{:.*}", decimals, clean(v));
    // Values that round to zero but are not near-zero (-0.0004 with 3 decimals) keep their sign
    // in `format!`; drop it.
    if text.starts_with('-') && text[1..].chars().all(|c| c == '0' || c == '.') {
        text[1..].to_owned()
    } else {
        text
    }
}

/// The spec's JSON of a transformation:
/// `{"matrix": [[4 rows of 4]], "trans": [x,y,z,yaw,pitch,roll], "rpy": [x,y,z,rx,ry,rz]}`.
/// Millimetres and degrees; near-zero values are 0.
pub fn pose_json(pose: &Pose) -> Value {
    let m = pose.to_homogeneous();
    let matrix: Vec<Vec<f64>> = (0..4)
        .map(|r| (0..4).map(|c| clean(m[(r, c)])).collect())
        .collect();
    let trans: Vec<f64> = to_trans(pose).iter().copied().map(clean).collect();
    let rpy: Vec<f64> = to_rpy(pose).iter().copied().map(clean).collect();
    json!({ "matrix": matrix, "trans": trans, "rpy": rpy })
}

/// Human-readable transformation: the 4×4 matrix, then the `trans` and `rpy` components, 3
/// decimals.
pub fn pose_text(pose: &Pose) -> String {
    let m = pose.to_homogeneous();
    let mut out = String::new();
    for r in 0..4 {
        let row: Vec<String> = (0..4)
            .map(|c| format!("{:>10}", fixed(m[(r, c)], 3)))
            .collect();
        out.push_str(&row.join(""));
        out.push('\n');
    }
    let t = to_trans(pose);
    let e = to_rpy(pose);
    out.push_str(&format!(
        "trans  x {}  y {}  z {}  yaw {}  pitch {}  roll {}\n",
        fixed(t[0], 3),
        fixed(t[1], 3),
        fixed(t[2], 3),
        fixed(t[3], 3),
        fixed(t[4], 3),
        fixed(t[5], 3)
    ));
    out.push_str(&format!(
        "rpy    x {}  y {}  z {}  rx {}  ry {}  rz {}\n",
        fixed(e[0], 3),
        fixed(e[1], 3),
        fixed(e[2], 3),
        fixed(e[3], 3),
        fixed(e[4], 3),
        fixed(e[5], 3)
    ));
    out
}

/// Parses a comma-separated list of numbers such as `--joints "0, 90, -90"`. The error says
/// which item is wrong.
pub fn parse_numbers(text: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .enumerate()
        .map(|(i, item)| {
            let item = item.trim();
            match item.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(format!("value {} `{item}` is not a finite number", i + 1)),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::trans;

    #[test]
    fn fixed_never_prints_negative_zero() {
        assert_eq!(fixed(-0.0, 3), "0.000");
        assert_eq!(fixed(-1e-12, 3), "0.000");
        assert_eq!(fixed(-0.0004, 3), "0.000");
        assert_eq!(fixed(-0.0006, 3), "-0.001");
        assert_eq!(fixed(452.1, 3), "452.100");
    }

    #[test]
    fn pose_json_shape() {
        // TRANS(480, 0, 500, 0, 180, -90): rotation 0 -1 0 / -1 0 0 / 0 0 -1 (the V+ module example).
        let v = pose_json(&trans(480.0, 0.0, 500.0, 0.0, 180.0, -90.0));
        assert_eq!(v["matrix"][0], json!([0.0, -1.0, 0.0, 480.0]));
        assert_eq!(v["matrix"][1], json!([-1.0, 0.0, 0.0, 0.0]));
        assert_eq!(v["matrix"][2], json!([0.0, 0.0, -1.0, 500.0]));
        assert_eq!(v["matrix"][3], json!([0.0, 0.0, 0.0, 1.0]));
        assert_eq!(v["trans"], json!([480.0, 0.0, 500.0, 0.0, 180.0, -90.0]));
        assert_eq!(v["rpy"].as_array().unwrap().len(), 6);
    }

    #[test]
    fn parse_numbers_reports_the_bad_item() {
        assert_eq!(parse_numbers("0, -90,1e1").unwrap(), vec![0.0, -90.0, 10.0]);
        assert_eq!(
            parse_numbers("0,x,1").unwrap_err(),
            "value 2 `x` is not a finite number"
        );
        assert!(parse_numbers("0,,1").is_err());
        assert!(parse_numbers("inf").is_err());
    }
}
