//! The program memory: modules loaded into one engine, as the V+ monitor's LOAD does — every
//! module's programs and data sections go into one memory (programs and globals shared), and
//! a program with a syntax error is kept but marked not executable while the rest of its
//! module loads (V+ Language User's Guide: the editor "marks the program not executable").

use std::rc::Rc;

use crate::ast::{Item, Module, Span};
use crate::interp::compile::{ModuleSource, compile_in};
use crate::interp::engine::{Engine, EngineOptions};
use crate::interp::runtime_error::{RuntimeError, RuntimeErrorKind};
use crate::parser::{self, Parse, SyntaxError};
use crate::robot::Robot;

/// One module file to load: its text and the name diagnostics show for it.
#[derive(Debug, Clone, Copy)]
pub struct ModuleText<'a> {
    /// The file's text.
    pub source: &'a str,
    /// Its name in diagnostics (the path as given).
    pub name: &'a str,
}

/// What loading one module did.
#[derive(Debug, Clone)]
pub struct LoadedModule {
    /// The parse: the tree and every diagnostic.
    pub parse: Parse,
    /// Programs of the module kept as not executable (they have syntax errors), as written.
    pub not_executable: Vec<String>,
    /// Programs of the module not loaded because a module before it (or this one, earlier)
    /// defines a program of the same name: the first definition wins.
    pub duplicates: Vec<String>,
}

/// Parses every module and loads them, in order, into one new engine driving `robot`. Never
/// fails: syntax errors come back in each module's parse, and programs that have them are not
/// executable (see [`Engine::add_module`]).
pub fn load_modules(
    modules: &[ModuleText<'_>],
    robot: Robot,
    options: EngineOptions,
) -> (Engine, Vec<LoadedModule>) {
    let first = modules.first().copied().unwrap_or(ModuleText {
        source: "",
        name: "",
    });
    let mut engine = Engine::new(&Module::default(), first.source, first.name, robot, options);
    let loaded = modules
        .iter()
        .map(|module| {
            let parse = parser::parse(module.source);
            let (not_executable, duplicates) = engine.add_module(
                &parse.module,
                module.source,
                module.name,
                &parse.diagnostics,
            );
            LoadedModule {
                parse,
                not_executable,
                duplicates,
            }
        })
        .collect();
    (engine, loaded)
}

impl Engine {
    /// Loads `module` (parsed from `source`, shown as `file_name` in diagnostics, with the
    /// parse's `diagnostics`) into the memory: its programs and its data sections. A program
    /// already in memory keeps its first definition. A program with a syntax error inside it
    /// is loaded as not executable: calling or starting it is `rpl::runtime::not_executable`.
    /// Returns the programs kept as not executable and those not loaded as duplicates.
    pub fn add_module(
        &mut self,
        module: &Module,
        source: &str,
        file_name: &str,
        diagnostics: &[SyntaxError],
    ) -> (Vec<String>, Vec<String>) {
        let text = ModuleSource::new(source, file_name);
        let errors: Vec<Span> = diagnostics
            .iter()
            .filter(|d| d.is_error())
            .map(|d| d.span)
            .collect();
        let mut not_executable = Vec::new();
        let mut duplicates = Vec::new();
        for item in &module.items {
            match item {
                Item::Program(program) => {
                    let inside = errors
                        .iter()
                        .filter(|span| program.encloses(**span))
                        .count();
                    let key = program.name.key.clone();
                    if self.programs.contains_key(&key) {
                        duplicates.push(program.name.text.clone());
                        continue;
                    }
                    if inside > 0 {
                        not_executable.push(program.name.text.clone());
                    }
                    self.program_order.push(key.clone());
                    self.programs
                        .insert(key, Rc::new(compile_in(program, &text, inside)));
                }
                Item::Data(section) => {
                    crate::interp::data::load_section(section, &mut self.globals)
                }
                _ => {}
            }
        }
        (not_executable, duplicates)
    }

    /// Whether program `name` (any case) is loaded and executable.
    pub fn is_executable(&self, name: &str) -> Option<bool> {
        self.programs
            .get(&name.to_ascii_lowercase())
            .map(|program| program.syntax_errors == 0)
    }

    /// Whether `program` may be called, started or EXECUTEd with `given` arguments: no syntax
    /// error in it (`rpl::runtime::not_executable` at `blame`) and no more arguments than it
    /// has parameters (`rpl::runtime::argument_count` at `count_at()`).
    pub(crate) fn check_runnable(
        &self,
        program: &crate::interp::compile::CompiledProgram,
        given: usize,
        blame: Span,
        count_at: impl FnOnce() -> Span,
    ) -> Result<(), RuntimeError> {
        if program.syntax_errors > 0 {
            return Err(self.not_executable(program, blame));
        }
        if given > program.params.len() {
            return Err(RuntimeError::new(
                RuntimeErrorKind::ArgumentCount {
                    program: program.name.clone(),
                    expected: program.params.len(),
                    found: given,
                },
                count_at(),
            ));
        }
        Ok(())
    }

    /// The error for calling or starting a program that is not executable, at `span`.
    pub(crate) fn not_executable(
        &self,
        program: &crate::interp::compile::CompiledProgram,
        span: Span,
    ) -> RuntimeError {
        RuntimeError::new(
            RuntimeErrorKind::NotExecutable {
                name: program.name.clone(),
                errors: program.syntax_errors,
            },
            span,
        )
    }
}
