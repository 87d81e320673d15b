//! Teaching: the module being taught (its programs as canonical text, the taught program's
//! lines appended by RECORD), the recorded points, and the module's text in the V+ module
//! format of the monitor's STORE (`monitor::storage::module_text`), saved atomically after every
//! RECORD. Reopening a saved file reads it back with the project's parser.

use std::path::{Path, PathBuf};

use crate::ast::{DataKind, DataValue, ExprKind, Item, Module};
use crate::interp::Value;
use crate::monitor::GlobalEntry;
use crate::parser::{Parse, parse, parse_expression};

use super::action::Hand;
use super::error::PendantError;

/// One program of the module: its canonical text, `.PROGRAM …` to `.END` and a line break.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ProgramText {
    pub key: String,
    pub text: String,
}

/// The module being taught. See the module documentation.
#[derive(Debug, Clone)]
pub(crate) struct Teaching {
    /// Where it is saved after every RECORD (`None`: taught in memory only).
    pub file: Option<PathBuf>,
    /// Every program of the module, in file order.
    pub programs: Vec<ProgramText>,
    /// The index of the program RECORD appends to.
    pub taught: usize,
    /// Location names in the order they were loaded or first recorded, `#` for precision
    /// points.
    pub points: Vec<String>,
    /// The next automatic name is `p{next_number}`.
    pub next_number: usize,
    /// The jaws as the taught program leaves them so far (it starts with them open, as a run
    /// does).
    pub taught_hand: Hand,
    /// The joints at the last recorded point: a RECORD that has not moved adds no motion line.
    pub last_joints: Option<Vec<f64>>,
    /// Whether the taught program has a motion line yet (the first one is always a MOVE).
    pub has_motion: bool,
}

/// The name of the program taught for `file` (its stem, made a valid name), or `taught`.
pub(crate) fn program_name_for(file: Option<&Path>) -> String {
    let stem = file
        .and_then(|f| f.file_name())
        .map(|n| n.to_string_lossy().to_string())
        .map(|n| n.split('.').next().unwrap_or_default().to_string())
        .unwrap_or_default()
        .to_ascii_lowercase();
    let cleaned: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '.'
            }
        })
        .collect();
    if valid_name(&cleaned) {
        cleaned
    } else {
        "taught".to_string()
    }
}

/// Whether `name` (without a `#`) reads back as a plain variable name.
pub(crate) fn valid_name(name: &str) -> bool {
    if name.is_empty() || name.starts_with(['#', '$']) || !name.is_ascii() {
        return false;
    }
    let (expr, errors) = parse_expression(name);
    errors.is_empty()
        && matches!(expr.map(|e| e.kind), Some(ExprKind::Variable(n)) if n.text == name)
}

impl Teaching {
    /// A new module with one empty program named `program`.
    pub fn new(file: Option<PathBuf>, program: &str) -> Self {
        Teaching {
            file,
            programs: vec![ProgramText {
                key: program.to_ascii_lowercase(),
                text: format!(".PROGRAM {program}()\n.END\n"),
            }],
            taught: 0,
            points: Vec::new(),
            next_number: 1,
            taught_hand: Hand::Open,
            last_joints: None,
            has_motion: false,
        }
    }

    /// The module of a parsed file (`parse` has no errors): its programs, its locations; the
    /// taught program is the one named `program` if there is one, else the first, else a new
    /// one named `program`.
    pub fn from_parse(file: PathBuf, source: &str, parse: &Parse, program: &str) -> Self {
        let mut teaching = Teaching::new(Some(file), program);
        teaching.programs.clear();
        let mut points = Vec::new();
        for item in &parse.module.items {
            match item {
                Item::Program(p) => {
                    let key = p.name.key.clone();
                    if teaching.programs.iter().any(|t| t.key == key) {
                        continue;
                    }
                    let single = Module {
                        items: vec![Item::Program(p.clone())],
                        span: p.span,
                    };
                    let text = crate::format::print_module(&single, source);
                    teaching.programs.push(ProgramText { key, text });
                }
                Item::Data(section) if section.kind == DataKind::Locations => {
                    for entry in &section.entries {
                        if !entry.indices.is_empty() {
                            continue;
                        }
                        let name = match entry.value {
                            DataValue::PrecisionPoint(_) => {
                                format!("#{}", entry.name.key.trim_start_matches('#'))
                            }
                            _ => entry.name.key.clone(),
                        };
                        if !points.contains(&name) {
                            points.push(name);
                        }
                    }
                }
                _ => {}
            }
        }
        let key = program.to_ascii_lowercase();
        teaching.taught = match teaching.programs.iter().position(|p| p.key == key) {
            Some(i) => i,
            None if !teaching.programs.is_empty() => 0,
            None => {
                teaching.programs.push(ProgramText {
                    key,
                    text: format!(".PROGRAM {program}()\n.END\n"),
                });
                0
            }
        };
        teaching.has_motion = teaching.programs[teaching.taught].text.lines().any(|l| {
            let w = l.trim_start().to_ascii_uppercase();
            w.starts_with("MOVE") || w.starts_with("MOVES")
        });
        teaching.next_number = points
            .iter()
            .filter_map(|n| n.trim_start_matches('#').strip_prefix('p'))
            .filter_map(|n| n.parse::<usize>().ok())
            .max()
            .map_or(1, |n| n + 1);
        teaching.points = points;
        teaching
    }

    /// The taught program's name, as its key.
    pub fn program_key(&self) -> &str {
        &self.programs[self.taught].key
    }

    /// Appends a statement line to the taught program (before its `.END`).
    pub fn append_line(&mut self, statement: &str) {
        let text = &mut self.programs[self.taught].text;
        let end = text.trim_end_matches('\n').rfind('\n').map_or(0, |i| i + 1);
        text.insert_str(end, &format!("    {statement}\n"));
    }

    /// The next automatic point name (`p3`), taken.
    pub fn take_auto_name(&mut self) -> String {
        loop {
            let name = format!("p{}", self.next_number);
            self.next_number += 1;
            if !self
                .points
                .iter()
                .any(|p| p.trim_start_matches('#') == name)
            {
                return name;
            }
        }
    }

    /// Notes a recorded point's name (`#` for a precision point) for the display order.
    pub fn note_point(&mut self, name: &str) {
        if !self.points.iter().any(|p| p == name) {
            self.points.push(name.to_string());
        }
    }

    /// The whole module's text: every program, then the data sections of `globals`.
    pub fn module_text(&self, globals: &[GlobalEntry]) -> String {
        crate::monitor::storage::module_text(self.programs.iter().map(|p| p.text.as_str()), globals)
    }

    /// The first line (1-based) of the taught program in [`Teaching::module_text`].
    pub fn taught_first_line(&self) -> u32 {
        1 + self.programs[..self.taught]
            .iter()
            .map(|p| p.text.matches('\n').count() as u32)
            .sum::<u32>()
    }

    /// The taught program's text.
    pub fn taught_text(&self) -> &str {
        &self.programs[self.taught].text
    }

    /// Whether the taught program has a statement to run.
    pub fn taught_is_empty(&self) -> bool {
        self.taught_text().lines().count() <= 2
    }

    /// Writes the module to its file atomically (nothing to do without a file).
    pub fn save(&self, globals: &[GlobalEntry]) -> Result<(), PendantError> {
        let Some(path) = &self.file else {
            return Ok(());
        };
        let text = self.module_text(globals);
        crate::fsutil::write_atomic(path, text.as_bytes()).map_err(|err| PendantError::Save {
            path: path.display().to_string(),
            message: err.to_string(),
        })
    }
}

/// The module text parsed back: the engine runs the taught program from this text, so its
/// line numbers are the display's.
pub(crate) fn parse_module_text(text: &str) -> Parse {
    parse(text)
}

/// Whether a global value is a recorded point (a location the display lists).
pub(crate) fn is_point(value: &Value) -> bool {
    matches!(value, Value::Trans(_) | Value::PPoint(_))
}
