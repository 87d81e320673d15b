//! Statements that wait (motion, guarded motion, DELAY, the jaws, GRASP) and the reactions
//! (REACT, REACTI), tested after every statement and every control period of a wait.

use std::collections::HashMap;

use crate::ast::StmtKind;
use crate::interp::compile::{CompiledProgram, Instr, Op};
use crate::interp::engine::{Engine, Flow, Frame, Wait};
use crate::interp::runtime_error::{CallSite, RuntimeError, RuntimeErrorKind};
use crate::sim::EventKind;

impl Engine {
    /// One step of a statement that waits. As one task runs alone: the check before the
    /// period, the period (a tick), and for some waits the check after it, as before. While
    /// several tasks run the tick is the scheduler's: the task yields after the first check,
    /// and its next step starts with the check after the tick (`after_tick`).
    pub(crate) fn continue_wait(
        &mut self,
        wait: Wait,
        instr: &Instr,
        program: &CompiledProgram,
        after_tick: bool,
    ) -> Result<Flow, RuntimeError> {
        let line = instr.line;
        match wait {
            Wait::Motion => {
                if !self.controller.is_moving() {
                    return Ok(Flow::Next);
                }
                self.tick(line);
                Ok(Flow::Wait(Wait::Motion))
            }
            Wait::Queued { id, span, held } => {
                // Started: the statement is done and the program goes on (at the start of the
                // blend).
                if self.controller.motions() >= id {
                    // A collision from now on is this motion's.
                    self.motion_span = span;
                    self.dry_run_started(span, line);
                    return Ok(Flow::Next);
                }
                if self.controller.queued_motion() != Some(id) {
                    // A stop dropped it (PANIC; REACTI and errors drop the wait too): the
                    // statement starts its motion from rest when the arm has stopped.
                    self.held_motion = Some(*held);
                    return Ok(Flow::Stay);
                }
                self.tick(line);
                Ok(Flow::Wait(Wait::Queued { id, span, held }))
            }
            Wait::Guard { condition } => {
                if after_tick && let Some(flow) = self.guard_check(&condition, line)? {
                    return Ok(flow);
                }
                if !self.controller.is_moving() {
                    return Ok(Flow::Next);
                }
                if !self.tick(line) {
                    return Ok(Flow::Wait(Wait::Guard { condition }));
                }
                if let Some(flow) = self.guard_check(&condition, line)? {
                    return Ok(flow);
                }
                Ok(Flow::Wait(Wait::Guard { condition }))
            }
            Wait::Delay { until_tick } => {
                // A DELAY taken up again after a REACT handler may already be over.
                if self.controller.ticks() >= until_tick {
                    return Ok(Flow::Next);
                }
                self.tick(line);
                if self.controller.ticks() >= until_tick {
                    Ok(Flow::Next)
                } else {
                    Ok(Flow::Wait(Wait::Delay { until_tick }))
                }
            }
            Wait::Io { lun } => self.continue_io(lun, line),
            Wait::Gripper { until_tick } => {
                if !self.controller.gripper().is_moving() && self.controller.ticks() >= until_tick {
                    return Ok(Flow::Next);
                }
                self.tick(line);
                Ok(Flow::Wait(Wait::Gripper { until_tick }))
            }
            Wait::Grasp {
                minimum,
                label,
                span,
            } => {
                if self.controller.gripper().is_moving() {
                    self.tick(line);
                    return Ok(Flow::Wait(Wait::Grasp {
                        minimum,
                        label,
                        span,
                    }));
                }
                let opening = self.controller.gripper().opening();
                if opening >= minimum {
                    return Ok(Flow::Next);
                }
                match label {
                    Some(label) => self.jump_to_label(program, label),
                    None => Err(RuntimeError::new(
                        RuntimeErrorKind::GraspFailed { opening, minimum },
                        span,
                    )),
                }
            }
            Wait::Event {
                for_event,
                until_tick,
            } => {
                if self.event_wait_over(for_event, until_tick) {
                    return Ok(Flow::Next);
                }
                self.tick(line);
                if self.event_wait_over(for_event, until_tick) {
                    return Ok(Flow::Next);
                }
                Ok(Flow::Wait(Wait::Event {
                    for_event,
                    until_tick,
                }))
            }
            Wait::Attach => {
                if self.attach_wait_over() {
                    return Ok(Flow::Next);
                }
                self.tick(line);
                Ok(Flow::Wait(Wait::Attach))
            }
        }
    }

    /// A guarded motion's test after a control period: when the condition holds, the arm
    /// brakes on its path and the statement waits for the stop.
    fn guard_check(
        &mut self,
        condition: &crate::ast::Expr,
        line: u32,
    ) -> Result<Option<Flow>, RuntimeError> {
        if self
            .eval(condition)?
            .is_true("UNTIL", 0)
            .map_err(|e| RuntimeError::new(e, condition.span))?
        {
            self.triggered = true;
            self.controller.stop_motion();
            self.controller.record(
                line,
                EventKind::Stop {
                    reason: "until".into(),
                },
            );
            return Ok(Some(Flow::Wait(Wait::Motion)));
        }
        Ok(None)
    }

    /// Fires the armed reaction of highest priority whose signal condition became true, if its
    /// priority exceeds the program's (V+: LOCK raises the program priority; the handler runs
    /// at the reaction's priority; RETURN restores the old one). A reaction fires once and is
    /// disarmed. `waiting` says the top frame is stuck in its current statement (a motion in
    /// progress it waits for, BREAK, DELAY, WAIT, the jaws, a guarded motion):
    ///
    /// - REACTI brakes the arm (a `stop` event, reason `reacti`), drops the motion and the
    ///   wait, and the program goes on *after* the interrupted statement when the handler
    ///   returns (the end of the program, RETURN, STOP, HALT and PAUSE are not skipped: they run
    ///   after the handler);
    /// - REACT leaves the arm alone and suspends the wait in the handler's frame: after RETURN
    ///   the interrupted statement waits again (a WAIT re-tests its condition, a DELAY keeps its
    ///   end time, a motion statement waits for the motion in progress).
    ///
    /// Returns whether a handler was entered.
    pub(crate) fn check_reactions(&mut self, waiting: bool) -> Result<bool, RuntimeError> {
        if self.reactions.is_empty() {
            return Ok(false);
        }
        let mut fire = None;
        for (i, reaction) in self.reactions.iter_mut().enumerate() {
            let on = self.controller.signals().is_on(reaction.signal.abs());
            let now = on == (reaction.signal > 0);
            let rising = now && !reaction.last;
            // A transition blocked by a higher program priority (LOCK) stays pending until the
            // priority drops; only a return to the idle state re-arms the edge detection.
            if !now {
                reaction.last = false;
            }
            if rising && reaction.priority > self.priority {
                // The first armed wins a tie of priorities.
                match fire {
                    Some((_, priority)) if priority >= reaction.priority => {}
                    _ => fire = Some((i, reaction.priority)),
                }
            }
        }
        let Some((index, _)) = fire else {
            return Ok(false);
        };
        let reaction = self.reactions.remove(index);
        let line = self.current_line().unwrap_or(0);
        self.controller.record(
            line,
            EventKind::Reaction {
                signal: reaction.signal,
                program: reaction.program.clone(),
            },
        );
        let key = reaction.program.to_ascii_lowercase();
        let Some(program) = self.programs.get(&key).cloned() else {
            return Err(RuntimeError::new(
                RuntimeErrorKind::UndefinedProgram {
                    name: reaction.program,
                },
                self.here_span(),
            ));
        };
        let resume_wait = if reaction.immediate {
            self.controller.abort_motion("reacti", line);
            if waiting {
                self.wait = None;
                let frame = self.frames.last_mut().expect("frame");
                if !ends_run(&frame.program.code[frame.pc].op) {
                    frame.pc += 1;
                }
            }
            None
        } else {
            self.wait.take()
        };
        let caller = self.frames.last().expect("frame");
        let called_from = Some(CallSite {
            program: caller.program.name.clone(),
            line,
        });
        let saved = self.priority;
        self.priority = reaction.priority;
        self.frames.push(Frame {
            for_state: vec![(0.0, 0.0); program.for_slots],
            program,
            key,
            pc: 0,
            vars: HashMap::new(),
            called_from,
            saved_priority: Some(saved),
            resume_wait,
        });
        Ok(true)
    }
}

/// Instructions a REACTI does not skip when it interrupts their wait for the motion: they end
/// or suspend the run, which must still happen after the handler.
fn ends_run(op: &Op) -> bool {
    match op {
        Op::End => true,
        Op::Stmt(stmt) => matches!(
            stmt.kind,
            StmtKind::Return | StmtKind::Stop | StmtKind::Halt | StmtKind::Pause
        ),
        _ => false,
    }
}
