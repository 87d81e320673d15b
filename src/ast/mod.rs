//! The abstract syntax tree of RPL modules (spec sections 1 and 3).
//!
//! Every node carries a [`Span`] (byte offsets into the source). Names keep the text as written
//! and a case-folded key for lookup. Comments, blank lines and step labels are kept so that the
//! formatter can reproduce a program; [`StmtKind::Empty`] stands for a line without a statement
//! (blank, comment-only or label-only). Nodes built where the parser skipped text are
//! [`StmtKind::Error`] and [`ExprKind::Error`]: they only exist in modules that came with syntax
//! errors, so the interpreter never has to handle them.

mod expr;
mod io;
mod module;
mod operands;
mod span;
mod stmt;

pub use expr::*;
pub use io::*;
pub use module::*;
pub use operands::*;
pub use span::*;
pub use stmt::*;
