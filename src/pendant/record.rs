//! RECORD: the current pose becomes the next location and the taught program gets the lines
//! that go there; then the module is saved.
//!
//! - The location: a precision point (`#p1`, the joints) in JOINT mode, a transformation
//!   (`p1`, HERE) in WORLD, TOOL and FREE mode; named `p1`, `p2`, … or as typed. Recording an
//!   existing name teaches it again.
//! - The lines, in order: the motion to the point, when the arm has moved since the last
//!   RECORD (or a name was typed): `MOVE #p1` for a precision point; for a transformation
//!   `MOVES p1` after a WORLD or TOOL jog (a straight line, as it was jogged), `MOVE p1` in
//!   FREE mode, for the program's first motion (it may start anywhere) and when the planner
//!   finds no straight line from the last point; then `OPENI` or `CLOSEI` when the jaws were
//!   operated since the last line that set them (a taught program starts with them open, as a
//!   run does). So: jog to a block, close the jaws, RECORD gives `MOVES p2` then `CLOSEI`.
//! - Saving: the whole module (programs, then `.LOCATIONS` etc. with every global) through the
//!   monitor's STORE format and an atomic write, so a kill at any moment leaves the old file
//!   or the new one.

use crate::interp::Value;
use crate::trajectory::{MotionRequest, plan};

use super::action::{Hand, Mode};
use super::error::PendantError;
use super::machine::Pendant;
use super::teach::valid_name;

impl Pendant {
    pub(crate) fn record(&mut self, name: Option<&str>) -> Result<(), PendantError> {
        if self.mode == Mode::Comp {
            return Err(PendantError::WrongMode {
                what: "RECORD teaches nothing".into(),
                mode: "COMP",
                help: "record points in JOINT (precision points), WORLD, TOOL or FREE mode (transformations)".into(),
            });
        }
        if self.jog.is_some() || self.controller().is_busy() {
            return Err(PendantError::Busy);
        }
        let typed = match name {
            Some(name) => {
                let bare = name.trim().trim_start_matches('#').to_ascii_lowercase();
                if !valid_name(&bare) {
                    return Err(PendantError::BadName {
                        name: name.to_string(),
                    });
                }
                Some(bare)
            }
            None => None,
        };
        let joints = self.controller().joints().to_vec();
        let moved = self.teaching.last_joints.as_ref().is_none_or(|last| {
            last.len() != joints.len()
                || last.iter().zip(&joints).any(|(a, b)| (a - b).abs() > 1e-9)
        });
        let hand_changed = self.hand != self.teaching.taught_hand;
        let mut lines = Vec::new();
        let mut recorded = None;
        if moved || !hand_changed || typed.is_some() {
            let bare = match typed {
                Some(bare) => bare,
                None => self.teaching.take_auto_name(),
            };
            let precision = self.mode == Mode::Joint;
            let (var, value) = if precision {
                (format!("#{bare}"), Value::PPoint(joints.clone()))
            } else {
                (bare.clone(), Value::Trans(self.controller().here()))
            };
            let line = if precision {
                format!("MOVE {var}")
            } else if self.mode.is_cartesian() && self.teaching.has_motion {
                match self.straight_line_from_last_point(&value) {
                    Ok(()) => format!("MOVES {var}"),
                    Err(reason) => {
                        self.say(format!("{var}: MOVE, not MOVES: {reason}"));
                        format!("MOVE {var}")
                    }
                }
            } else {
                format!("MOVE {var}")
            };
            self.engine.set_global(&var, value);
            self.teaching.note_point(&var);
            self.teaching.has_motion = true;
            self.teaching.last_joints = Some(joints);
            lines.push(line);
            recorded = Some(var);
        }
        if hand_changed {
            lines.push(match self.hand {
                Hand::Open => "OPENI".to_string(),
                Hand::Close => "CLOSEI".to_string(),
            });
            self.teaching.taught_hand = self.hand;
        }
        for line in &lines {
            self.teaching.append_line(line);
        }
        self.sync_engine_programs();
        let saved = self.teaching.save(&self.engine.global_entries());
        let what = match &recorded {
            Some(var) => format!("recorded {var}"),
            None => "recorded".to_string(),
        };
        let file = match (&saved, self.file()) {
            (Ok(()), Some(file)) => format!(", saved {}", file.display()),
            _ => String::new(),
        };
        self.say(format!("{what}: {}{file}", lines.join(", ")));
        saved
    }

    /// Whether the planner finds a straight line to `value` from the joints of the last point.
    fn straight_line_from_last_point(&self, value: &Value) -> Result<(), String> {
        let (Some(start), Value::Trans(target)) = (&self.teaching.last_joints, value) else {
            return Ok(());
        };
        let controller = self.controller();
        let request = MotionRequest::line(*target);
        plan(
            controller.effective_robot(),
            start,
            &request,
            &controller.options().plan,
        )
        .map(|_| ())
        .map_err(|err| err.to_string())
    }
}
