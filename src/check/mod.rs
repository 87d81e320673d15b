//! Static checks: problems found without executing anything (issue 3), reported as
//! [`CheckDiagnostic`]s with stable codes `rpl::check::<what>`.
//!
//! - [`names`]: programs, calls and their argument counts, step labels, duplicate labels;
//! - [`types`]: static types from prefixes, declarations and use (a string where a real is
//!   required, a precision point where a transformation is required, ...);
//! - [`flow`]: variables read before any assignment on every path.
//!
//! Every check reports only what is certain from the module text; anything that depends on run
//! time, or on programs and variables the module does not define, is left to the dry run.
//! The checks expect a module without syntax errors; error nodes are skipped.

mod error;
mod flow;
mod names;
mod types;

pub use error::CheckDiagnostic;

/// The checks' maps and sets, keyed by names: foldhash (a per-process random seed, as std's) in
/// place of SipHash, since a read or a write of a name costs a lookup or two.
type HashMap<K, V> = std::collections::HashMap<K, V, foldhash::fast::RandomState>;
type HashSet<K> = std::collections::HashSet<K, foldhash::fast::RandomState>;

use crate::ast::{DeclClass, Item, Module, Program, Sigil, Span, Stmt, StmtKind};

/// One formal parameter of a program, as the checks need it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParamSignature {
    /// The prefix of the parameter name (`$` string, `#` precision point).
    pub sigil: Sigil,
    /// `a[]`: a whole array.
    pub array: bool,
}

/// The interface of a program: what a `CALL` must match.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProgramSignature {
    /// The program name (any case; compared case-insensitively).
    pub name: String,
    /// The parameters in order.
    pub params: Vec<ParamSignature>,
}

impl ProgramSignature {
    /// The signature of a parsed program.
    pub fn of(program: &Program) -> Self {
        ProgramSignature {
            name: program.name.text.clone(),
            params: program
                .params
                .iter()
                .map(|param| ParamSignature {
                    sigil: param.name.sigil,
                    array: param.array,
                })
                .collect(),
        }
    }
}

/// What is known from outside the module being checked: programs and global variables that
/// other loaded modules (or the monitor) provide.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct External {
    /// Programs defined elsewhere.
    pub programs: Vec<ProgramSignature>,
    /// Global variables assigned elsewhere (names with prefix, any case).
    pub globals: Vec<String>,
}

impl External {
    /// Adds what `module` provides to other modules: its programs, and every variable its
    /// data sections define, its statements may assign or it declares GLOBAL
    /// (over-approximated: fewer reports).
    pub fn add_module(&mut self, module: &Module) {
        for item in &module.items {
            match item {
                Item::Program(program) => {
                    self.programs.push(ProgramSignature::of(program));
                    self.globals.extend(flow::program_writes(program));
                    walk_stmts(&program.body, &mut |stmt| {
                        if let StmtKind::Declare {
                            class: DeclClass::Global,
                            names,
                            ..
                        } = &stmt.kind
                        {
                            self.globals
                                .extend(names.iter().map(|d| d.name.key.clone()));
                        }
                    });
                }
                Item::Data(section) => self
                    .globals
                    .extend(section.entries.iter().map(|entry| entry.name.key.clone())),
                Item::Comment(_) | Item::Blank(_) => {}
            }
        }
    }
}

/// Runs every static check on a module that knows nothing from outside: a `CALL` of a program
/// not in the module is an error.
pub fn check_module(module: &Module) -> Vec<CheckDiagnostic> {
    check_module_with(module, &External::default())
}

/// Runs every static check, with programs and globals known from other modules. Diagnostics come
/// sorted by position.
pub fn check_module_with(module: &Module, external: &External) -> Vec<CheckDiagnostic> {
    let context = Context::new(module, external);
    let mut diagnostics = Vec::new();
    names::check(&context, &mut diagnostics);
    types::check(&context, &mut diagnostics);
    flow::check(&context, &mut diagnostics);
    diagnostics.sort_by_key(|diagnostic| {
        let span = diagnostic.span();
        (span.start, span.end, diagnostic.code())
    });
    diagnostics
}

/// The certain static type of each plain name `program` of `module` uses, as the checks infer
/// it from declarations, data sections and unambiguous use: `("p1", "a transformation")`.
/// Names with no certain type are left out; `$` and `#` names are strings and precision points.
pub fn variable_types(module: &Module, program: &Program) -> Vec<(String, &'static str)> {
    types::variable_types(module, program)
}

/// A program the checks can call: from this module (with its header span) or from outside.
#[derive(Debug, Clone)]
struct Callee {
    signature: ProgramSignature,
    header: Option<Span>,
}

/// What every check needs: the programs of the module and everything callable.
struct Context<'m> {
    module: &'m Module,
    external: &'m External,
    /// Programs of the module, in source order.
    programs: Vec<&'m Program>,
    /// Callable programs by lower-case name; the first definition wins.
    callees: HashMap<String, Callee>,
}

impl<'m> Context<'m> {
    fn new(module: &'m Module, external: &'m External) -> Self {
        let programs: Vec<&Program> = module
            .items
            .iter()
            .filter_map(|item| match item {
                Item::Program(program) => Some(program),
                _ => None,
            })
            .collect();
        let mut callees = HashMap::default();
        for program in &programs {
            callees.entry(program.name.key.clone()).or_insert(Callee {
                signature: ProgramSignature::of(program),
                header: Some(program.header_span),
            });
        }
        for signature in &external.programs {
            callees
                .entry(signature.name.to_ascii_lowercase())
                .or_insert(Callee {
                    signature: signature.clone(),
                    header: None,
                });
        }
        Context {
            module,
            external,
            programs,
            callees,
        }
    }
}

/// Calls `visit` on every statement of `stmts`, blocks included, depth first in source order.
fn walk_stmts<'a>(stmts: &'a [Stmt], visit: &mut impl FnMut(&'a Stmt)) {
    for stmt in stmts {
        visit(stmt);
        // The statement lists nested directly in the statement (no list is built: the checks
        // walk every program several times).
        match &stmt.kind {
            StmtKind::If {
                then_body,
                else_body,
                ..
            } => {
                walk_stmts(then_body, visit);
                if let Some((_, body)) = else_body {
                    walk_stmts(body, visit);
                }
            }
            StmtKind::While { body, .. }
            | StmtKind::DoUntil { body, .. }
            | StmtKind::For { body, .. }
            | StmtKind::Error { body } => walk_stmts(body, visit),
            StmtKind::Case {
                leading, arms, any, ..
            } => {
                walk_stmts(leading, visit);
                for arm in arms {
                    walk_stmts(&arm.body, visit);
                }
                if let Some(any) = any {
                    walk_stmts(&any.body, visit);
                }
            }
            _ => {}
        }
    }
}
