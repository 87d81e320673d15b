//! STORE, LOAD and DELETE, and the V+ module text of the monitor's memory: the programs, then
//! `.LOCATIONS`, `.REALS` and `.STRINGS` sections with every global variable. A
//! transformation is written as its 12 stored numbers (the rotation column by column, the
//! frame's x, y and z axes n, o, a, then x y z in mm), the exact inverse of
//! [`crate::interp::data::pose_from_stored`]; numbers are in their shortest round-trip form,
//! so STORE then LOAD gives back the same values.

use std::path::Path;

use crate::ast::{DataEntry, DataKind, DataSection, DataValue, Item, Module, Name, Span};
use crate::geometry::Pose;
use crate::interp::Value;
use crate::monitor::command::Command;
use crate::monitor::{GlobalEntry, MonitorError, Output, RunState, Session, bad};

/// The 12 stored numbers of a transformation: n, o, a (the rotation's columns), then x y z.
pub fn stored_numbers(pose: &Pose) -> [f64; 12] {
    let rotation = pose.rotation.to_rotation_matrix();
    let m = rotation.matrix();
    let t = pose.translation.vector;
    // Floating-point noise (1.0000000000000013) is rounded off at 1e-9: far below anything
    // physical, and the file stays readable.
    [
        m[(0, 0)],
        m[(1, 0)],
        m[(2, 0)],
        m[(0, 1)],
        m[(1, 1)],
        m[(2, 1)],
        m[(0, 2)],
        m[(1, 2)],
        m[(2, 2)],
        t.x,
        t.y,
        t.z,
    ]
    .map(crate::cli::output::clean)
}

/// The data sections holding `entries` (empty sections are left out).
pub fn data_sections(entries: &[GlobalEntry]) -> Vec<DataSection> {
    let mut sections = Vec::new();
    for kind in [DataKind::Locations, DataKind::Reals, DataKind::Strings] {
        let mut rows = Vec::new();
        for entry in entries {
            let value = match (&entry.value, kind) {
                (Value::Trans(pose), DataKind::Locations) => {
                    DataValue::Transformation(stored_numbers(pose))
                }
                (Value::PPoint(joints), DataKind::Locations) => {
                    DataValue::PrecisionPoint(joints.clone())
                }
                (Value::Real(x), DataKind::Reals) => DataValue::Real(*x),
                (Value::Str(s), DataKind::Strings) => DataValue::String(s.clone()),
                _ => continue,
            };
            rows.push(DataEntry {
                name: Name::new(&entry.name, Span::at(0)),
                indices: entry.indices.iter().map(|&i| i as u32).collect(),
                value,
                comment: None,
                span: Span::at(0),
            });
        }
        if !rows.is_empty() {
            sections.push(DataSection {
                kind,
                entries: rows,
                comments: Vec::new(),
                end: Some(Span::at(0)),
                header_span: Span::at(0),
                span: Span::at(0),
            });
        }
    }
    sections
}

/// The V+ module text STORE writes: the programs' texts (each a canonical `.PROGRAM … .END`
/// ending in a line break), one after the other, then the data sections of `globals`. The
/// teach pendant saves its module with the same function.
pub fn module_text<'a>(
    programs: impl IntoIterator<Item = &'a str>,
    globals: &[GlobalEntry],
) -> String {
    let mut text: String = programs.into_iter().collect();
    let module = Module {
        items: data_sections(globals).into_iter().map(Item::Data).collect(),
        span: Span::at(0),
    };
    text.push_str(&crate::format::print_module(&module, ""));
    text
}

impl Session {
    /// The module text of the programs with keys `programs` (in memory order) and every
    /// global variable.
    pub fn module_text(&self, programs: &[String]) -> String {
        let texts = self
            .programs
            .iter()
            .filter(|p| programs.contains(&p.key))
            .map(|p| p.text.as_str());
        module_text(texts, &self.engine.global_entries())
    }

    /// `STORE file [= prog, ...]`: all programs (or those named) and all variables, written
    /// atomically.
    pub(crate) fn store(&mut self, args: &str, out: &mut Output) {
        let (file, names) = match args.split_once('=') {
            Some((file, names)) => (file.trim(), Some(names)),
            None => (args.trim(), None),
        };
        if file.is_empty() {
            self.error(out, &bad(Command::Store, "a file name is needed"));
            return;
        }
        let keys: Vec<String> = match names {
            None => self.programs.iter().map(|p| p.key.clone()).collect(),
            Some(names) => {
                let mut keys = Vec::new();
                for name in names.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                    let key = name.to_ascii_lowercase();
                    if !self.programs.iter().any(|p| p.key == key) {
                        self.error(out, &MonitorError::UndefinedProgram { name: key });
                        return;
                    }
                    keys.push(key);
                }
                keys
            }
        };
        let text = self.module_text(&keys);
        match crate::fsutil::write_atomic(Path::new(file), text.as_bytes()) {
            Ok(()) => out.line(format!(
                "Stored {} program{} and {} variable{} in {file}",
                keys.len(),
                if keys.len() == 1 { "" } else { "s" },
                self.variable_names().len(),
                if self.variable_names().len() == 1 {
                    ""
                } else {
                    "s"
                },
            )),
            Err(err) => self.error(
                out,
                &MonitorError::File {
                    action: "write",
                    path: file.to_string(),
                    message: err.to_string(),
                },
            ),
        }
    }

    /// `LOAD file`: its programs (replacing same-named ones) and data sections.
    pub(crate) fn load(&mut self, args: &str, out: &mut Output) {
        let file = args.trim();
        if file.is_empty() {
            self.error(out, &bad(Command::Load, "a file name is needed"));
            return;
        }
        self.load_file(Path::new(file), out);
    }

    /// Loads a module file (LOAD, and the files named on `rpl repl`'s command line).
    pub fn load_file(&mut self, path: &Path, out: &mut Output) -> bool {
        let name = path.display().to_string();
        let source = match std::fs::read(path) {
            Ok(bytes) => String::from_utf8_lossy(&bytes).into_owned(),
            Err(err) => {
                self.error(
                    out,
                    &MonitorError::File {
                        action: "read",
                        path: name,
                        message: err.to_string(),
                    },
                );
                return false;
            }
        };
        self.define_programs(&source, &name, out)
    }

    /// `DELETE name, ...`: programs, or variables when no program has the name.
    pub(crate) fn delete(&mut self, args: &str, out: &mut Output) {
        let names: Vec<String> = args
            .split(',')
            .map(|s| s.trim().to_ascii_lowercase())
            .filter(|s| !s.is_empty())
            .collect();
        if names.is_empty() {
            self.error(out, &bad(Command::Delete, "which program or variable?"));
            return;
        }
        if self.run != RunState::Idle {
            self.error(out, &MonitorError::Busy { command: "DELETE" });
            return;
        }
        for name in names {
            if let Some(index) = self.programs.iter().position(|p| p.key == name) {
                self.programs.remove(index);
                self.rebuild_memory();
                out.line(format!("Program {name} deleted"));
            } else if self.engine.remove_global(&name) {
                out.line(format!("{name} deleted"));
            } else {
                self.error(out, &MonitorError::UndefinedValue { name });
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::trans;
    use crate::interp::data::pose_from_stored;

    #[test]
    fn stored_numbers_invert_pose_from_stored() {
        // The spec's example: TRANS(480,0,500,0,180,-90) is stored as 0 -1 0 -1 0 0 0 0 -1
        // 480 0 500. Hand check: Rz(0)Ry(180)Rz(-90) maps x to (0,-1,0), y to (-1,0,0), z to
        // (0,0,-1).
        let pose = trans(480.0, 0.0, 500.0, 0.0, 180.0, -90.0);
        let numbers = stored_numbers(&pose);
        let want = [
            0.0, -1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 480.0, 0.0, 500.0,
        ];
        for (got, want) in numbers.iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{numbers:?}");
        }
        let back = pose_from_stored(&numbers);
        let diff = (back.to_homogeneous() - pose.to_homogeneous()).abs().max();
        assert!(diff < 1e-12);
    }
}
