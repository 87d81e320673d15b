//! Statements and expressions run at once, outside the program's own flow: the monitor's
//! `DO` (an immediate statement, to completion) and `rpl eval` / WHERE-like queries.

use std::collections::HashMap;
use std::rc::Rc;

use crate::ast::{Stmt, StmtKind};
use crate::interp::compile::{CompiledProgram, Instr, Op};
use crate::interp::engine::{Engine, Frame, IMMEDIATE_STEP_BUDGET, RunState, StepOutcome};
use crate::interp::host::Host;
use crate::interp::runtime_error::{RuntimeError, RuntimeErrorKind};
use crate::interp::value::Value;

impl Engine {
    /// Runs one statement at once, as the monitor's `DO`: to completion, waiting for its
    /// motion. Variables resolve in the current frame (when a program is paused) or globally.
    pub fn execute_statement_now(
        &mut self,
        stmt: &Stmt,
        host: &mut dyn Host,
    ) -> Result<(), RuntimeError> {
        if matches!(
            stmt.kind,
            StmtKind::If { .. }
                | StmtKind::While { .. }
                | StmtKind::DoUntil { .. }
                | StmtKind::For { .. }
                | StmtKind::Case { .. }
        ) {
            return Err(RuntimeError::new(
                RuntimeErrorKind::Unsupported {
                    keyword: "a block statement as an immediate command".into(),
                },
                stmt.span,
            ));
        }
        let line = self.lines.line(stmt.span.start);
        let program = Rc::new(CompiledProgram {
            name: "(immediate)".into(),
            source: self.source.clone(),
            lines: Rc::new(self.lines.clone()),
            syntax_errors: 0,
            first_line: line,
            params: Vec::new(),
            code: vec![
                Instr {
                    op: Op::Stmt(Box::new(stmt.clone())),
                    span: stmt.span,
                    line,
                },
                Instr {
                    op: Op::End,
                    span: stmt.span,
                    line,
                },
            ],
            labels: HashMap::new(),
            for_slots: 0,
        });
        let saved_state = std::mem::replace(&mut self.state, RunState::Running);
        let saved_wait = self.wait.take();
        let depth = self.frames.len();
        let vars = self
            .frames
            .last()
            .map(|f| f.vars.clone())
            .unwrap_or_default();
        self.frames.push(Frame {
            program,
            key: "(immediate)".into(),
            pc: 0,
            vars,
            for_state: Vec::new(),
            called_from: None,
            saved_priority: None,
            resume_wait: None,
        });
        let mut result = Ok(());
        let mut steps_left = IMMEDIATE_STEP_BUDGET;
        let outer_base = self.immediate_base.replace(depth);
        while self.frames.len() > depth {
            // A statement that never ends (WAIT on a condition that never holds, CALL of an
            // endless program) must not hang the monitor.
            if steps_left == 0 {
                let budget = IMMEDIATE_STEP_BUDGET;
                result = Err(self.locate(RuntimeError::new(
                    RuntimeErrorKind::StepBudget { budget },
                    stmt.span,
                )));
                self.abort_motion_now();
                self.frames.truncate(depth);
                break;
            }
            steps_left -= 1;
            let top = self.frames.last().expect("pushed above");
            let at_end = matches!(top.program.code[top.pc].op, Op::End);
            if at_end && self.wait.is_none() && !self.controller.is_busy() {
                self.frames.pop();
                break;
            }
            match self.step(host) {
                StepOutcome::Error(err) => {
                    // `handle_error` has already dropped the immediate frames (only those).
                    result = Err(*err);
                    break;
                }
                StepOutcome::Finished(_) | StepOutcome::Paused { .. } => break,
                _ => {}
            }
        }
        self.immediate_base = outer_base;
        if !self.type_pending.is_empty() {
            host.type_line(&std::mem::take(&mut self.type_pending));
        }
        self.wait = saved_wait;
        // Success or failure, the program underneath is as it was: paused stays paused (and
        // resumable), running goes on running.
        self.state = saved_state;
        result
    }

    /// Brakes the motion in progress to a stop (the periods of the stop pass now).
    fn abort_motion_now(&mut self) {
        let line = self.current_line().unwrap_or(0);
        self.controller.abort_motion("abort", line);
        while self.controller.is_moving() {
            self.controller.tick(line);
        }
        self.controller.take_collision();
    }

    /// Evaluates an expression now, outside any program (the monitor, `rpl eval`); errors are
    /// placed in this engine's source.
    pub fn evaluate_now(
        &mut self,
        expr: &crate::ast::Expr,
        _host: &mut dyn Host,
    ) -> Result<Value, RuntimeError> {
        self.eval(expr).map_err(|err| self.locate(err))
    }
}
