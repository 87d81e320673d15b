//! The pendant's state at the end of a headless session: as text, and as the one JSON object
//! of `rpl pendant --script … --json`:
//!
//! ```text
//! {"mode", "enabled", "estop", "speed", "joints": [...],
//!  "pose": {"x","y","z","yaw","pitch","roll"}, "hand": {"opening","held"},
//!  "points": [{"name", "kind": "transformation"|"precision", "value": [...]}],
//!  "refusals": [{"line","action","code","message"}]}
//! ```
//!
//! Lengths in mm, angles in degrees (the pose in V+'s yaw, pitch, roll), numbers rounded to
//! 1e-9 as every RPL JSON output.

use serde_json::{Value as Json, json};

use crate::cli::output::{clean, fixed};
use crate::geometry::to_trans;
use crate::interp::Value;

use super::action::Increment;
use super::machine::Pendant;
use super::script::ScriptRefusal;

/// A point's kind and numbers: a transformation's x y z yaw pitch roll, a precision point's
/// joints.
fn point_numbers(value: &Value) -> (&'static str, Vec<f64>) {
    match value {
        Value::Trans(pose) => ("transformation", to_trans(pose).to_vec()),
        Value::PPoint(joints) => ("precision", joints.clone()),
        _ => ("other", Vec::new()),
    }
}

/// The state as one JSON object (see the module documentation).
pub fn state_json(pendant: &Pendant, refusals: &[ScriptRefusal]) -> Json {
    let controller = pendant.controller();
    let pose = to_trans(&controller.here());
    let joints: Vec<f64> = controller.joints().iter().copied().map(clean).collect();
    let points: Vec<Json> = pendant
        .points()
        .iter()
        .map(|p| {
            let (kind, numbers) = point_numbers(&p.value);
            let numbers: Vec<f64> = numbers.into_iter().map(clean).collect();
            json!({"name": p.name, "kind": kind, "value": numbers})
        })
        .collect();
    let refusals: Vec<Json> = refusals
        .iter()
        .map(|r| json!({"line": r.line, "action": r.action, "code": r.code, "message": r.message}))
        .collect();
    json!({
        "mode": pendant.mode().name(),
        "enabled": pendant.enabled(),
        "estop": pendant.estop(),
        "speed": clean(pendant.speed()),
        "joints": joints,
        "pose": {
            "x": clean(pose[0]), "y": clean(pose[1]), "z": clean(pose[2]),
            "yaw": clean(pose[3]), "pitch": clean(pose[4]), "roll": clean(pose[5]),
        },
        "hand": {
            "opening": clean(controller.gripper().opening()),
            "held": controller.world().held_reading(),
        },
        "points": points,
        "refusals": refusals,
    })
}

/// The state as text: the display's values, then the recorded points.
pub fn state_text(pendant: &Pendant, refusals: usize) -> String {
    let controller = pendant.controller();
    let mut out = String::new();
    let increment = match pendant.increment() {
        Increment::Continuous => "continuous".to_string(),
        Increment::Step(step) => format!("step {step}", step = crate::numtext::Num(step)),
    };
    out.push_str(&format!(
        "mode {}, speed {} %, jog {increment}, enable {}, E-STOP {}, power {}\n",
        pendant.mode().label(),
        crate::numtext::Num(pendant.speed()),
        on_off(pendant.enabled()),
        on_off(pendant.estop()),
        on_off(pendant.power())
    ));
    let joints: Vec<String> = controller.joints().iter().map(|&q| fixed(q, 3)).collect();
    out.push_str(&format!("joints  {}\n", joints.join(" ")));
    let pose = to_trans(&controller.here());
    out.push_str(&format!(
        "pose    x {} y {} z {} yaw {} pitch {} roll {}\n",
        fixed(pose[0], 3),
        fixed(pose[1], 3),
        fixed(pose[2], 3),
        fixed(pose[3], 3),
        fixed(pose[4], 3),
        fixed(pose[5], 3)
    ));
    let held = match controller.world().held_name() {
        Some(name) => format!("holding {name}"),
        None => "holding nothing".to_string(),
    };
    out.push_str(&format!(
        "hand    {} mm, {held}\n",
        fixed(controller.gripper().opening(), 3)
    ));
    let points = pendant.points();
    out.push_str(&format!("points  {}\n", points.len()));
    let width = points.iter().map(|p| p.name.len()).max().unwrap_or(0);
    for p in &points {
        let (kind, numbers) = point_numbers(&p.value);
        let numbers: Vec<String> = numbers.iter().map(|&v| fixed(v, 3)).collect();
        out.push_str(&format!(
            "  {:<width$}  {:<14}  {}\n",
            p.name,
            kind,
            numbers.join(" ")
        ));
    }
    out.push_str(&format!("cell    {}\n", controller.cell().name));
    out.push_str(&format!("refusals {refusals}\n"));
    if let Some(file) = pendant.file() {
        out.push_str(&format!("module  {}\n", file.display()));
    }
    out
}

fn on_off(on: bool) -> &'static str {
    if on { "on" } else { "off" }
}
