//! Flattening of a program's statement tree into a list of instructions with jumps.
//!
//! The engine executes one instruction per step, so a program counter is a plain index: GOTO
//! can reach any label of the program (inside or outside a block), and a paused program is just
//! a frame with an index. Simple statements are kept as they are; blocks become tests and jumps.

use std::collections::HashMap;
use std::rc::Rc;
use std::sync::Arc;

use miette::NamedSource;

use crate::ast::{ClauseLine, Expr, LabelRef, Param, Program, Span, Stmt, StmtKind, Target};

/// Byte offset → 1-based line number.
#[derive(Debug, Clone, Default)]
pub struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    /// The index of `source`.
    pub fn new(source: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(source.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { starts }
    }

    /// The 1-based line holding byte `offset`.
    pub fn line(&self, offset: usize) -> u32 {
        self.starts.partition_point(|&start| start <= offset) as u32
    }
}

/// One instruction: what it does, the span and line of its statement.
#[derive(Debug, Clone)]
pub struct Instr {
    /// The operation.
    pub op: Op,
    /// The statement (or block line) it comes from.
    pub span: Span,
    /// The 1-based source line.
    pub line: u32,
}

/// The operations.
// Instructions are built once per program and kept in a Vec: the size of the large FOR
// variants does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Op {
    /// A statement without a body.
    Stmt(Box<Stmt>),
    /// Go to an instruction (the end of a WHILE body, the end of an IF arm).
    Jump(usize),
    /// IF / WHILE / UNTIL test: go to `target` when `condition` is false.
    JumpUnless { condition: Expr, target: usize },
    /// `IF c THEN label`.
    JumpIfLabel { condition: Expr, label: LabelRef },
    /// FOR: evaluates the bounds once, assigns the start value.
    ForStart {
        slot: usize,
        variable: Target,
        from: Expr,
        to: Expr,
        step: Option<Expr>,
    },
    /// FOR: leave the loop when the variable is past the bound.
    ForTest {
        slot: usize,
        variable: Target,
        exit: usize,
    },
    /// FOR: add the step, go back to the test.
    ForNext {
        slot: usize,
        variable: Target,
        test: usize,
    },
    /// CASE: go to the first arm with a matching value, else to `any`.
    Case {
        selector: Expr,
        arms: Vec<(Vec<Expr>, usize)>,
        any: usize,
    },
    /// The end of the program: an implicit RETURN.
    End,
}

/// A program ready to run.
#[derive(Debug, Clone)]
pub struct CompiledProgram {
    /// The name as written.
    pub name: String,
    /// The formal parameters.
    pub params: Vec<Param>,
    /// The instructions; the last is [`Op::End`].
    pub code: Vec<Instr>,
    /// Step label → instruction index.
    pub labels: HashMap<u32, usize>,
    /// Number of FOR loops (each has a slot for its bounds).
    pub for_slots: usize,
    /// The module text the program's spans point into, named by its file, for diagnostics.
    pub source: Arc<NamedSource<String>>,
    /// Line starts of `source`.
    pub lines: Rc<LineIndex>,
    /// How many syntax errors the program has: a program with any is not executable (V+
    /// marks it so on LOAD); calling or starting it is `rpl::runtime::not_executable`.
    pub syntax_errors: usize,
    /// The 1-based line of its `.PROGRAM` (V+ numbers the steps from it).
    pub first_line: u32,
}

/// Where a module's programs come from: its text and name, shared by all its programs.
#[derive(Debug, Clone)]
pub struct ModuleSource {
    /// The text, named by its file.
    pub source: Arc<NamedSource<String>>,
    /// Its line starts.
    pub lines: Rc<LineIndex>,
}

impl ModuleSource {
    /// The source of `text`, shown as `file_name` in diagnostics.
    pub fn new(text: &str, file_name: &str) -> Self {
        ModuleSource {
            source: Arc::new(NamedSource::new(file_name, text.to_string())),
            lines: Rc::new(LineIndex::new(text)),
        }
    }
}

/// Compiles one program of `module`, which has `syntax_errors` syntax errors inside it.
pub fn compile_in(
    program: &Program,
    module: &ModuleSource,
    syntax_errors: usize,
) -> CompiledProgram {
    let mut compiled = compile(program, &module.lines);
    compiled.source = module.source.clone();
    compiled.lines = module.lines.clone();
    compiled.syntax_errors = syntax_errors;
    compiled
}

/// Compiles one program (no source attached: diagnostics show no text).
pub fn compile(program: &Program, lines: &LineIndex) -> CompiledProgram {
    let mut c = Compiler {
        lines,
        code: Vec::new(),
        labels: HashMap::new(),
        for_slots: 0,
        loops: Vec::new(),
    };
    c.block(&program.body);
    let end_span = program.end.unwrap_or(Span::at(program.span.end));
    c.emit(Op::End, end_span);
    CompiledProgram {
        name: program.name.text.clone(),
        params: program.params.clone(),
        code: c.code,
        labels: c.labels,
        for_slots: c.for_slots,
        source: Arc::new(NamedSource::new("", String::new())),
        lines: Rc::new(LineIndex::default()),
        syntax_errors: 0,
        first_line: lines.line(program.span.start),
    }
}

struct Compiler<'a> {
    lines: &'a LineIndex,
    code: Vec<Instr>,
    labels: HashMap<u32, usize>,
    for_slots: usize,
    /// The enclosing FOR, WHILE and DO loops, innermost last: the jumps of their NEXT and
    /// EXIT statements, patched when the loop's end is known.
    loops: Vec<LoopJumps>,
}

#[derive(Default)]
struct LoopJumps {
    /// Jumps to the loop's END (its test).
    next: Vec<usize>,
    /// Jumps past the loop.
    exit: Vec<usize>,
}

impl Compiler<'_> {
    fn emit(&mut self, op: Op, span: Span) -> usize {
        let line = self.lines.line(span.start);
        self.code.push(Instr { op, span, line });
        self.code.len() - 1
    }

    fn here(&self) -> usize {
        self.code.len()
    }

    fn clause(&mut self, clause: &ClauseLine) {
        if let Some(label) = clause.label {
            self.labels.entry(label.value).or_insert(self.code.len());
        }
    }

    fn patch(&mut self, at: usize, to: usize) {
        match &mut self.code[at].op {
            Op::Jump(target) | Op::JumpUnless { target, .. } | Op::ForTest { exit: target, .. } => {
                *target = to
            }
            _ => {}
        }
    }

    /// Closes the innermost loop: its NEXT jumps go to `test`, its EXIT jumps to `after`.
    fn close_loop(&mut self, test: usize, after: usize) {
        let jumps = self.loops.pop().unwrap_or_default();
        for at in jumps.next {
            self.patch(at, test);
        }
        for at in jumps.exit {
            self.patch(at, after);
        }
    }

    fn block(&mut self, stmts: &[Stmt]) {
        for stmt in stmts {
            self.stmt(stmt);
        }
    }

    fn stmt(&mut self, stmt: &Stmt) {
        if let Some(label) = stmt.label {
            self.labels.entry(label.value).or_insert(self.code.len());
        }
        // The first line of a block statement, for its test's line number.
        let head = Span::new(stmt.span.start, stmt.span.start);
        match &stmt.kind {
            StmtKind::Empty | StmtKind::Error { .. } => {}
            StmtKind::If {
                condition,
                then_body,
                else_body,
                end,
            } => {
                let test = self.emit(
                    Op::JumpUnless {
                        condition: condition.clone(),
                        target: 0,
                    },
                    head.to(condition.span),
                );
                self.block(then_body);
                match else_body {
                    Some((line, body)) => {
                        let skip = self.emit(Op::Jump(0), line.span);
                        self.clause(line);
                        let else_start = self.here();
                        self.patch(test, else_start);
                        self.block(body);
                        self.clause(end);
                        let after = self.here();
                        self.patch(skip, after);
                    }
                    None => {
                        self.clause(end);
                        let after = self.here();
                        self.patch(test, after);
                    }
                }
            }
            StmtKind::IfGoto {
                condition, target, ..
            } => {
                self.emit(
                    Op::JumpIfLabel {
                        condition: condition.clone(),
                        label: *target,
                    },
                    stmt.span,
                );
            }
            StmtKind::While {
                condition,
                body,
                end,
            } => {
                let test = self.emit(
                    Op::JumpUnless {
                        condition: condition.clone(),
                        target: 0,
                    },
                    head.to(condition.span),
                );
                self.loops.push(LoopJumps::default());
                self.block(body);
                self.clause(end);
                self.emit(Op::Jump(test), end.span);
                let after = self.here();
                self.patch(test, after);
                self.close_loop(test, after);
            }
            StmtKind::DoUntil {
                body,
                condition,
                until,
            } => {
                let start = self.here();
                self.loops.push(LoopJumps::default());
                self.block(body);
                self.clause(until);
                let test = self.emit(
                    Op::JumpUnless {
                        condition: condition.clone(),
                        target: start,
                    },
                    until.span,
                );
                let after = self.here();
                self.close_loop(test, after);
            }
            StmtKind::For {
                variable,
                from,
                to,
                step,
                body,
                end,
            } => {
                let slot = self.for_slots;
                self.for_slots += 1;
                let head_span = head.to(step.as_ref().map_or(to.span, |s| s.span));
                self.emit(
                    Op::ForStart {
                        slot,
                        variable: variable.clone(),
                        from: from.clone(),
                        to: to.clone(),
                        step: step.clone(),
                    },
                    head_span,
                );
                let test = self.emit(
                    Op::ForTest {
                        slot,
                        variable: variable.clone(),
                        exit: 0,
                    },
                    head_span,
                );
                self.loops.push(LoopJumps::default());
                self.block(body);
                self.clause(end);
                let next = self.emit(
                    Op::ForNext {
                        slot,
                        variable: variable.clone(),
                        test,
                    },
                    end.span,
                );
                let after = self.here();
                self.patch(test, after);
                self.close_loop(next, after);
            }
            StmtKind::Case {
                selector,
                arms,
                any,
                end,
                ..
            } => {
                let case = self.emit(
                    Op::Case {
                        selector: selector.clone(),
                        arms: Vec::new(),
                        any: 0,
                    },
                    head.to(selector.span),
                );
                let mut targets = Vec::new();
                let mut exits = Vec::new();
                for arm in arms {
                    self.clause(&arm.line);
                    targets.push((arm.values.clone(), self.here()));
                    self.block(&arm.body);
                    exits.push(self.emit(Op::Jump(0), arm.line.span));
                }
                let mut any_target = None;
                if let Some(any) = any {
                    self.clause(&any.line);
                    any_target = Some(self.here());
                    self.block(&any.body);
                }
                self.clause(end);
                let after = self.here();
                for exit in exits {
                    self.patch(exit, after);
                }
                if let Op::Case { arms, any, .. } = &mut self.code[case].op {
                    *arms = targets;
                    *any = any_target.unwrap_or(after);
                }
            }
            // The parser has checked that the count does not exceed the enclosing loops; a
            // statement that would is kept, and fails when it runs.
            StmtKind::LoopJump { exit, count }
                if (*count as usize) <= self.loops.len() && *count >= 1 =>
            {
                let jump = self.emit(Op::Jump(0), stmt.span);
                let depth = self.loops.len() - *count as usize;
                let jumps = &mut self.loops[depth];
                if *exit {
                    jumps.exit.push(jump);
                } else {
                    jumps.next.push(jump);
                }
            }
            _ => {
                self.emit(Op::Stmt(Box::new(stmt.clone())), stmt.span);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_numbers_are_one_based() {
        let index = LineIndex::new("a\nbc\n\nd");
        assert_eq!(index.line(0), 1);
        assert_eq!(index.line(1), 1);
        assert_eq!(index.line(2), 2);
        assert_eq!(index.line(5), 3);
        assert_eq!(index.line(6), 4);
    }
}
