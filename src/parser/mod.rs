//! The parser: tokens to [`crate::ast`], with error recovery. Parsing never fails: every entry
//! point returns a tree (with [`crate::ast::StmtKind::Error`] / [`crate::ast::ExprKind::Error`]
//! nodes where text was skipped) and every diagnostic of the input, in one pass.
//!
//! Two levels, because the language is line based:
//! 1. `module` lexes, drops and reports invalid characters, splits the tokens into lines and
//!    walks them: `.PROGRAM`/`.END`, data sections (`data`), program lines.
//! 2. `stmt` parses one line: the step label, then the statement chosen by its first token;
//!    operands are parsed by chumsky parsers (`line`, expressions with chumsky's pratt parser
//!    in `expr`) and typed nodes are built with operand checks (`simple`). Each line is
//!    parsed first without error details and again with rich errors only when it fails.
//! 3. `blocks` assembles IF/ELSE/END, WHILE, DO/UNTIL, FOR and CASE from the lines with an
//!    explicit stack, reporting mismatches at both ends.
//!
//! Diagnostics are [`SyntaxError`]s with a stable [`Code`] (table in `codes.rs`). Limits:
//! [`MAX_BLOCK_DEPTH`], [`MAX_EXPRESSION_DEPTH`], [`MAX_LINE_OPERATORS`].
//!
//! Decisions: a name followed by `(` must be a [`Builtin`] (unknown: `unknown_function`, a V+
//! function RPL lacks: `unsupported_function`; the node is kept with `builtin: None`). Lines
//! starting with a V+ statement RPL does not run ([`UNSUPPORTED_STATEMENTS`]) become
//! `StmtKind::Unsupported` with a warning. Keywords are reserved (case-insensitive); `REAL`,
//! `LOC`, `DOUBLE`, `SHIFT` are soft words; `ALWAYS`, `MMPS`, `IPS`, `MONITOR` are reserved.

mod blocks;
mod builtins;
mod codes;
mod data;
mod error;
mod expr;
mod format_spec;
mod io_stmt;
mod line;
mod modes;
mod module;
mod recovery;
mod rich;
mod simple;
mod stmt;
mod vplus;

pub use builtins::{Builtin, UNSUPPORTED_FUNCTIONS};
pub use error::{Code, Level, SyntaxError, WithSource};
pub use expr::MODIFIER_WORDS;
pub use io_stmt::IO_STATEMENTS;
pub use modes::MODE_STATEMENTS;
pub(crate) use module::duplicate_programs;
pub use module::{
    MAX_STRING_LENGTH, Parse, parse, parse_expression, parse_module, parse_statement_line,
};
pub use recovery::{MAX_BLOCK_DEPTH, MAX_EXPRESSION_DEPTH, MAX_LINE_OPERATORS, edit_distance};
pub use stmt::{IGNORED_STATEMENTS, UNSUPPORTED_STATEMENTS};
pub use vplus::VPLUS_STATEMENTS;

/// Nearest-name suggestions, shared with the static checks (`crate::check`).
pub use recovery::nearest;
