//! Coverage: the statements of a module and the lines a dry run executed. The statements are
//! the engine's own instructions (`interp::compile`): simple statements and the tests of
//! blocks, each with its line; comments, blank lines and the structural jumps of blocks are
//! not statements.

use std::collections::{BTreeMap, BTreeSet};

use crate::ast::{Item, Module, Span};
use crate::dryrun::LineRange;
use crate::interp::compile::{LineIndex, Op, compile};

/// A statement: its line and span.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Statement {
    /// The 1-based line.
    pub line: u32,
    /// The span of the statement (or the block's first line).
    pub span: Span,
}

/// The statements of every program of a module, by program, in source order.
#[derive(Debug, Clone, Default)]
pub struct Statements {
    /// (program name as written, its statements).
    pub programs: Vec<(String, Vec<Statement>)>,
    by_line: BTreeMap<u32, Span>,
}

impl Statements {
    /// The statements of `module`, parsed from `source`.
    pub fn of(module: &Module, source: &str) -> Self {
        let lines = LineIndex::new(source);
        let mut programs = Vec::new();
        let mut by_line = BTreeMap::new();
        let mut seen = BTreeSet::new();
        for item in &module.items {
            let Item::Program(program) = item else {
                continue;
            };
            // A program defined twice runs its first definition (the engine's rule).
            if !seen.insert(program.name.key.clone()) {
                continue;
            }
            let compiled = compile(program, &lines);
            let mut statements: Vec<Statement> = Vec::new();
            for instr in &compiled.code {
                let is_statement = matches!(
                    instr.op,
                    Op::Stmt(_)
                        | Op::JumpUnless { .. }
                        | Op::JumpIfLabel { .. }
                        | Op::ForStart { .. }
                        | Op::Case { .. }
                );
                if is_statement && !statements.iter().any(|s| s.line == instr.line) {
                    statements.push(Statement {
                        line: instr.line,
                        span: instr.span,
                    });
                    by_line.entry(instr.line).or_insert(instr.span);
                }
            }
            statements.sort_by_key(|s| s.line);
            programs.push((program.name.text.clone(), statements));
        }
        Statements { programs, by_line }
    }

    /// The span of the first statement on `line` (an empty span at 0 when there is none).
    pub fn span_of(&self, line: u32) -> Span {
        self.by_line.get(&line).copied().unwrap_or(Span::at(0))
    }

    /// The statements never executed, as ranges of consecutive statements, per program: (the
    /// program, the range, the span from the first statement to the end of the last).
    pub fn uncovered(&self, executed: &BTreeSet<u32>) -> Vec<(String, LineRange, Span)> {
        let mut out = Vec::new();
        for (program, statements) in &self.programs {
            let mut run: Option<(LineRange, Span)> = None;
            for s in statements {
                if executed.contains(&s.line) {
                    out.extend(run.take().map(|(r, span)| (program.clone(), r, span)));
                    continue;
                }
                run = Some(match run {
                    Some((range, span)) => (
                        LineRange {
                            first: range.first,
                            last: s.line,
                        },
                        Span::new(span.start, s.span.end.max(span.end)),
                    ),
                    None => (
                        LineRange {
                            first: s.line,
                            last: s.line,
                        },
                        s.span,
                    ),
                });
            }
            out.extend(run.map(|(r, span)| (program.clone(), r, span)));
        }
        out
    }
}
