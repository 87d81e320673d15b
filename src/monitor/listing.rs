//! LISTL, LISTP, LISTR, LISTS and STATUS.

use crate::geometry::to_trans;
use crate::interp::Value;
use crate::interp::value::format_real;
use crate::monitor::locations::fixed;
use crate::monitor::{GlobalEntry, MonitorError, Output, RunState, Session};

/// Which variables a listing shows.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Locations,
    Reals,
    Strings,
}

impl Kind {
    fn holds(self, value: &Value) -> bool {
        match self {
            Kind::Locations => matches!(value, Value::Trans(_) | Value::PPoint(_)),
            Kind::Reals => matches!(value, Value::Real(_)),
            Kind::Strings => matches!(value, Value::Str(_)),
        }
    }
}

/// `name` or `name[i,j]`.
pub(crate) fn entry_name(entry: &GlobalEntry) -> String {
    if entry.indices.is_empty() {
        entry.name.clone()
    } else {
        let indices: Vec<String> = entry.indices.iter().map(|i| i.to_string()).collect();
        format!("{}[{}]", entry.name, indices.join(","))
    }
}

impl Session {
    /// LISTL: each location as `name  X Y Z y p r` (mm, degrees), a precision point as
    /// `#name` and its joints.
    pub(crate) fn listl(&mut self, args: &str, out: &mut Output) {
        if let Some(entries) = self.selected(args, Kind::Locations, out) {
            let width = entries
                .iter()
                .map(|e| entry_name(e).len())
                .max()
                .unwrap_or(0)
                + 2;
            for entry in entries {
                let numbers: Vec<f64> = match &entry.value {
                    Value::Trans(pose) => to_trans(pose).to_vec(),
                    Value::PPoint(joints) => joints.clone(),
                    _ => continue,
                };
                let mut line = format!("{:<width$}", entry_name(&entry));
                for x in numbers {
                    line.push_str(&format!("{:>10}", fixed(x, 3)));
                }
                out.line(line);
            }
        }
    }

    /// LISTR: `name = value`.
    pub(crate) fn listr(&mut self, args: &str, out: &mut Output) {
        if let Some(entries) = self.selected(args, Kind::Reals, out) {
            for entry in entries {
                if let Value::Real(x) = entry.value {
                    out.line(format!("{} = {}", entry_name(&entry), format_real(x)));
                }
            }
        }
    }

    /// LISTS: `$name = "text"`.
    pub(crate) fn lists(&mut self, args: &str, out: &mut Output) {
        if let Some(entries) = self.selected(args, Kind::Strings, out) {
            for entry in entries {
                if let Value::Str(s) = &entry.value {
                    out.line(format!("{} = {}", entry_name(&entry), quote(s)));
                }
            }
        }
    }

    /// The globals of `kind`, all or those named in `args`; an unknown name is an error.
    fn selected(&mut self, args: &str, kind: Kind, out: &mut Output) -> Option<Vec<GlobalEntry>> {
        let all: Vec<GlobalEntry> = self
            .engine
            .global_entries()
            .into_iter()
            .filter(|e| kind.holds(&e.value))
            .collect();
        let names: Vec<String> = args
            .split(',')
            .map(|s| s.trim().to_ascii_lowercase())
            .filter(|s| !s.is_empty())
            .collect();
        if names.is_empty() {
            return Some(all);
        }
        let mut chosen = Vec::new();
        for name in names {
            let found: Vec<GlobalEntry> = all.iter().filter(|e| e.name == name).cloned().collect();
            if found.is_empty() {
                self.error(out, &MonitorError::UndefinedValue { name });
                return None;
            }
            chosen.extend(found);
        }
        Some(chosen)
    }

    /// LISTP [prog, ...]: the programs in canonical form.
    pub(crate) fn listp(&mut self, args: &str, out: &mut Output) {
        let names: Vec<String> = args
            .split(',')
            .map(|s| s.trim().to_ascii_lowercase())
            .filter(|s| !s.is_empty())
            .collect();
        if names.is_empty() {
            for program in &self.programs {
                out.text.push_str(&program.text);
            }
            return;
        }
        for name in names {
            match self.programs.iter().find(|p| p.key == name) {
                Some(program) => out.text.push_str(&program.text),
                None => {
                    self.error(out, &MonitorError::UndefinedProgram { name });
                    return;
                }
            }
        }
    }

    /// STATUS: the program and its state, the cycles left, the monitor speed, the switches,
    /// the simulated time.
    pub(crate) fn status(&mut self, out: &mut Output) {
        let program = self
            .started
            .as_ref()
            .map_or("(none)".to_string(), |s| s.0.clone());
        let state = match self.run {
            RunState::Idle => "idle".to_string(),
            RunState::Executing => match self.engine.current_line() {
                Some(line) => format!("executing at {}", self.describe_line(line)),
                None => "executing".to_string(),
            },
            RunState::Paused => match self.engine.current_line() {
                Some(line) => format!("stopped before {}", self.describe_line(line)),
                None => "stopped".to_string(),
            },
            RunState::Failed => "stopped by an error".to_string(),
        };
        out.line(format!("Program: {program}   Status: {state}"));
        let cycles = match (self.run == RunState::Idle, self.cycles_left) {
            (true, _) => "0".to_string(),
            (false, n) if n < 0 => "unlimited".to_string(),
            (false, n) => n.to_string(),
        };
        let controller = self.engine.controller();
        out.line(format!(
            "Cycles left: {cycles}   Monitor speed: {}   Power: {}   Dry run: {}",
            format_real(controller.settings().monitor_speed),
            if self.power() { "on" } else { "off" },
            if self.dry_run() { "on" } else { "off" }
        ));
        out.line(format!(
            "Time: {:.3} s   Motions: {}   Robot: {}",
            crate::numtext::Num(controller.time()),
            controller.motions(),
            controller.robot().name
        ));
        // The program tasks, once a program has started one besides task 0.
        let tasks = self.engine.task_statuses();
        if tasks.iter().any(|task| task.task != 0) {
            for task in tasks {
                let at = match task.line {
                    Some(line) if task.code >= 2 => format!(" at {}", self.describe_line(line)),
                    _ => String::new(),
                };
                out.line(format!(
                    "Task {:>2}: {:<16} {}{at}{}",
                    task.task,
                    task.program.as_deref().unwrap_or("(none)"),
                    task.state,
                    if task.robot { "   robot attached" } else { "" }
                ));
            }
        }
        // The logical units the programs attached (TCP servers and clients, disk files).
        for unit in self.engine.io().summaries() {
            out.line(format!("Logical {}", unit.describe()));
        }
    }
}

/// A string literal: in quotes, a quote doubled.
fn quote(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\"\""))
}
