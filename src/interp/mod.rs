//! The interpreter (spec sections 2 to 4).
//!
//! - The value layer — [`value`], [`mod@array`], [`ops`], [`functions`], [`error`]: values,
//!   operators and built-in functions. It knows nothing of the AST or of source spans; the
//!   engine evaluates expressions through it and attaches spans to its errors.
//! - The engine — [`engine`] (step API, call stack, reactions), [`compile`] (statement trees
//!   flattened to instructions with jumps), [`scope`] (variables, by-reference bindings),
//!   [`data`] (data sections), [`runtime_error`], [`host`] (TYPE and PROMPT), [`mod@load`]. It
//!   drives a [`crate::sim::Controller`], which owns the arm, and never touches the terminal.

pub mod array;
pub mod error;
pub mod functions;
pub mod ops;
pub mod value;

pub use array::Array;
pub use error::ValueError;
pub use value::{Value, ValueType};

pub mod compile;
pub mod data;
pub mod dry_run;
pub mod engine;
mod exec;
pub mod host;
mod immediate;
pub mod load;
pub mod memory;
pub mod runtime_error;
pub mod scope;
pub mod tasks;

pub use dry_run::{DryRunRecord, DryRunSettings, Placement};
pub use engine::{Engine, EngineOptions, Finish, RunOutcome, StepOutcome};
pub use host::{BufferHost, Host};
pub use load::load;
pub use memory::{LoadedModule, ModuleText, load_modules};
pub use runtime_error::{CallSite, RuntimeError, RuntimeErrorKind};
