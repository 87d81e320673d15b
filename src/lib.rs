//! RPL: a VAL II / V+ style robot programming language with a simulated arm.
//!
//! See `ARCHITECTURE.md` for the map of the modules.

pub mod ast;
pub mod bounds;
pub mod cell;
pub mod check;
pub mod cli;
pub mod diagnostic;
pub mod dryrun;
pub mod format;
pub mod fsutil;
#[doc(hidden)]
pub mod fuzz_support;
pub mod geometry;
pub mod golden;
pub mod interp;
pub mod io;
pub mod kinematics;
pub mod lexer;
pub mod lsp;
pub mod monitor;
pub mod numtext;
pub mod parser;
pub mod pendant;
pub mod plot;
pub mod rng;
pub mod robot;
pub mod sim;
pub mod suggest;
#[cfg(test)]
mod test_support;
pub mod trajectory;
