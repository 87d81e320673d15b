//! What the monitor needs from the engine beyond its public step API: replacing the loaded
//! programs of a live engine (the arm, the globals and the clock stay), loading data sections
//! into it, and reading the global variables for LISTL/LISTR/LISTS and STORE. These are
//! inherent methods written here, next to their only user, so the interpreter's files stay
//! untouched.

use std::collections::HashMap;
use std::rc::Rc;
use std::sync::Arc;

use miette::NamedSource;

use crate::ast::{DataSection, Item, Module};
use crate::interp::Engine;
use crate::interp::compile::{LineIndex, ModuleSource, compile_in};
use crate::interp::scope::Var;
use crate::interp::value::Value;

/// One global value: a scalar, or an element of an array (`indices` not empty).
#[derive(Debug, Clone, PartialEq)]
pub struct GlobalEntry {
    /// The case-folded name, prefix included.
    pub name: String,
    /// Array indices, empty for a scalar.
    pub indices: Vec<usize>,
    /// The value.
    pub value: Value,
}

impl Engine {
    /// Replaces every loaded program with those of `module` (parsed from `source`, named
    /// `file_name` in diagnostics). Globals, the arm and the clock are kept. The engine must
    /// not be running a program (the monitor checks).
    /// Programs containing one of the `diagnostics`' errors are not executable.
    pub fn replace_programs(
        &mut self,
        module: &Module,
        source: &str,
        file_name: &str,
        diagnostics: &[crate::parser::SyntaxError],
    ) {
        let lines = LineIndex::new(source);
        let text = ModuleSource::new(source, file_name);
        let mut programs = HashMap::new();
        let mut order = Vec::new();
        for item in &module.items {
            if let Item::Program(program) = item {
                let key = program.name.key.clone();
                if let std::collections::hash_map::Entry::Vacant(slot) = programs.entry(key.clone())
                {
                    order.push(key);
                    let errors = diagnostics
                        .iter()
                        .filter(|d| d.is_error() && program.encloses(d.span))
                        .count();
                    slot.insert(Rc::new(compile_in(program, &text, errors)));
                }
            }
        }
        self.programs = programs;
        self.program_order = order;
        self.lines = lines;
        self.source = Arc::new(NamedSource::new(
            file_name,
            crate::ast::excerpt_text(source),
        ));
    }

    /// Adds the entries of a data section to the globals (replacing same-named ones).
    pub fn load_data_section(&mut self, section: &DataSection) {
        crate::interp::data::load_section(section, &mut self.globals);
    }

    /// Every defined global value, sorted by name then indices.
    pub fn global_entries(&self) -> Vec<GlobalEntry> {
        let mut entries = Vec::new();
        for (name, cell) in &self.globals {
            match &*cell.borrow() {
                Var::Scalar(Some(value)) => entries.push(GlobalEntry {
                    name: name.clone(),
                    indices: Vec::new(),
                    value: value.clone(),
                }),
                Var::Scalar(None) => {}
                Var::Array(array) => {
                    for (index, value) in array.iter() {
                        entries.push(GlobalEntry {
                            name: name.clone(),
                            indices: index.to_vec(),
                            value: value.clone(),
                        });
                    }
                }
            }
        }
        entries.sort_by(|a, b| (&a.name, &a.indices).cmp(&(&b.name, &b.indices)));
        entries
    }

    /// Removes global variable `name` (any case); false when there was none.
    pub fn remove_global(&mut self, name: &str) -> bool {
        self.globals.remove(&name.to_ascii_lowercase()).is_some()
    }

    /// Depth of the call stack of the running program (0 when none).
    pub fn call_depth(&self) -> usize {
        self.frames.len()
    }

    /// The name of the program the current statement belongs to.
    pub fn current_program(&self) -> Option<String> {
        self.frames.last().map(|f| f.program.name.clone())
    }
}
