//! Execution of instructions: assignment, declarations, control flow, calls, I/O. Motion and
//! gripper statements are in [`motion`].

mod controller_state;
mod eval;
mod io;
mod motion;
pub(crate) use motion::HeldMotion;
mod special;
pub(crate) mod system;
mod wait;

use std::collections::HashMap;

use crate::ast::{DeclClass, Expr, Stmt, StmtKind, Target, TargetKind};
use crate::interp::array::Array;
use crate::interp::compile::{CompiledProgram, Instr, Op};
use crate::interp::engine::{Engine, Flow, Frame, Reaction};
use crate::interp::error::ValueError;
use crate::interp::functions::decompose;
use crate::interp::host::Host;
use crate::interp::runtime_error::{CallSite, RuntimeError, RuntimeErrorKind};
use crate::interp::scope::{Binding, Var, check_kind, new_var};
use crate::interp::value::Value;
use crate::sim::{EventKind, SignalKind, signal_kind};

fn bad_operand(what: impl Into<String>, help: impl Into<String>) -> RuntimeErrorKind {
    RuntimeErrorKind::BadOperand {
        what: what.into(),
        help: help.into(),
    }
}

impl Engine {
    /// The text of a TYPE statement and whether a line break ends it (not after `/N`):
    /// composed as a WRITE record is, with `\n` line ends.
    fn type_text(&mut self, items: &[Option<Expr>]) -> Result<(String, bool), RuntimeError> {
        let items: Vec<&Expr> = items.iter().flatten().collect();
        self.record_text(&items, false)
    }

    pub(crate) fn execute(
        &mut self,
        instr: &Instr,
        program: &CompiledProgram,
        host: &mut dyn Host,
    ) -> Result<Flow, RuntimeError> {
        match &instr.op {
            Op::Stmt(stmt) => self.statement(stmt, instr, program, host),
            Op::Jump(pc) => Ok(Flow::Jump(*pc)),
            Op::JumpUnless { condition, target } => {
                if self.condition(condition)? {
                    Ok(Flow::Next)
                } else {
                    Ok(Flow::Jump(*target))
                }
            }
            Op::JumpIfLabel { condition, label } => {
                if self.condition(condition)? {
                    self.jump_to_label(program, *label)
                } else {
                    Ok(Flow::Next)
                }
            }
            Op::ForStart {
                slot,
                variable,
                from,
                to,
                step,
            } => {
                let start = self.eval_real(from, "FOR")?;
                let limit = self.eval_real(to, "FOR")?;
                let step_value = match step {
                    Some(s) => self.eval_real(s, "FOR STEP")?,
                    None => 1.0,
                };
                if step_value == 0.0 {
                    return Err(RuntimeError::new(
                        bad_operand("FOR STEP 0 never ends", "give a non-zero STEP"),
                        step.as_ref().map_or(instr.span, |s| s.span),
                    ));
                }
                self.frames.last_mut().expect("frame").for_state[*slot] = (limit, step_value);
                self.assign(variable, Value::Real(start))?;
                Ok(Flow::Next)
            }
            Op::ForTest {
                slot,
                variable,
                exit,
            } => {
                let (limit, step) = self.frames.last().expect("frame").for_state[*slot];
                let value = self.read_target(variable)?;
                let past = if step > 0.0 {
                    value > limit
                } else {
                    value < limit
                };
                Ok(if past { Flow::Jump(*exit) } else { Flow::Next })
            }
            Op::ForNext {
                slot,
                variable,
                test,
            } => {
                let (_, step) = self.frames.last().expect("frame").for_state[*slot];
                let value = self.read_target(variable)?;
                let next = crate::interp::ops::binary(
                    crate::interp::ops::BinaryOp::Add,
                    &Value::Real(value),
                    &Value::Real(step),
                )
                .map_err(|e| {
                    // The loop's END adds the STEP: say so rather than name a `+` nobody wrote.
                    let e = match e {
                        ValueError::Overflow { .. } => ValueError::Overflow {
                            operation: "FOR (the next value, at the loop's END)".to_string(),
                        },
                        other => other,
                    };
                    RuntimeError::new(e, instr.span)
                })?;
                self.assign(variable, next)?;
                Ok(Flow::Jump(*test))
            }
            Op::Case {
                selector,
                arms,
                any,
            } => {
                let chosen = self.eval(selector)?;
                for (values, target) in arms {
                    for value in values {
                        let candidate = self.eval(value)?;
                        let equal = crate::interp::ops::binary(
                            crate::interp::ops::BinaryOp::Eq,
                            &chosen,
                            &candidate,
                        )
                        .map_err(|e| RuntimeError::new(e, value.span))?;
                        if equal.is_true("CASE", 0).unwrap_or(false) {
                            return Ok(Flow::Jump(*target));
                        }
                    }
                }
                Ok(Flow::Jump(*any))
            }
            Op::End => Ok(Flow::Return),
        }
    }

    pub(crate) fn condition(&mut self, expr: &Expr) -> Result<bool, RuntimeError> {
        let value = self.eval(expr)?;
        value
            .is_true("condition", 0)
            .map_err(|e| RuntimeError::new(e, expr.span))
    }

    fn read_target(&mut self, target: &Target) -> Result<f64, RuntimeError> {
        let expr = match &target.kind {
            TargetKind::Variable(name) => {
                Expr::new(crate::ast::ExprKind::Variable(name.clone()), target.span)
            }
            TargetKind::Element { array, indices } => Expr::new(
                crate::ast::ExprKind::Element {
                    array: array.clone(),
                    indices: indices.clone(),
                },
                target.span,
            ),
            _ => {
                return Err(RuntimeError::new(
                    bad_operand("a FOR variable must be a real variable", "use FOR i = ..."),
                    target.span,
                ));
            }
        };
        self.eval_real(&expr, "FOR")
    }

    /// Stores `value` in `target`, creating an undeclared variable as a global.
    pub(crate) fn assign(&mut self, target: &Target, value: Value) -> Result<(), RuntimeError> {
        match &target.kind {
            TargetKind::Variable(name) => {
                check_kind(&name.text, &value).map_err(|e| RuntimeError::new(e, target.span))?;
                let binding = self.lookup_or_create(&name.key);
                binding
                    .write(&name.text, value)
                    .map_err(|e| RuntimeError::new(e, target.span))
            }
            TargetKind::Element { array, indices } => {
                check_kind(&array.text, &value).map_err(|e| RuntimeError::new(e, target.span))?;
                let index = self.eval_indices(indices)?;
                let Binding::Var(cell) = self.lookup_or_create(&array.key) else {
                    return Err(RuntimeError::new(
                        crate::interp::scope::not_array(&array.text),
                        target.span,
                    ));
                };
                Binding::Element(cell, index)
                    .write(&array.text, value)
                    .map_err(|e| RuntimeError::new(e, target.span))
            }
            TargetKind::WholeArray(name) => Err(RuntimeError::new(
                crate::interp::scope::not_scalar(&name.text),
                target.span,
            )),
            TargetKind::Error => Ok(()),
        }
    }

    fn statement(
        &mut self,
        stmt: &Stmt,
        instr: &Instr,
        program: &CompiledProgram,
        host: &mut dyn Host,
    ) -> Result<Flow, RuntimeError> {
        let line = instr.line;
        match &stmt.kind {
            StmtKind::Assign { target, value, .. } | StmtKind::Point { target, value } => {
                let value = self.eval(value)?;
                self.assign(target, value)?;
                Ok(Flow::Next)
            }
            StmtKind::Here { target } => {
                let value = match target.name().map(|n| n.sigil) {
                    Some(crate::ast::Sigil::PrecisionPoint) => {
                        Value::PPoint(self.controller.joints().to_vec())
                    }
                    _ => Value::Trans(self.controller.here()),
                };
                self.assign(target, value)?;
                Ok(Flow::Next)
            }
            StmtKind::Decompose { target, value } => {
                let location = self.eval(value)?;
                let numbers = decompose(&location).map_err(|e| RuntimeError::new(e, value.span))?;
                let (name, start) = match &target.kind {
                    TargetKind::WholeArray(name) => (name, vec![0.0]),
                    TargetKind::Element { array, indices } => (array, self.eval_indices(indices)?),
                    _ => {
                        return Err(RuntimeError::new(
                            bad_operand("DECOMPOSE needs an array", "write DECOMPOSE a[] = loc"),
                            target.span,
                        ));
                    }
                };
                let Binding::Var(cell) = self.lookup_or_create(&name.key) else {
                    return Err(RuntimeError::new(
                        crate::interp::scope::not_array(&name.text),
                        target.span,
                    ));
                };
                let mut var = cell.borrow_mut();
                if matches!(&*var, Var::Scalar(None)) {
                    *var = Var::Array(Array::new(name.text.clone()));
                }
                match &mut *var {
                    Var::Array(array) => array
                        .fill_from(&start, &numbers)
                        .map_err(|e| RuntimeError::new(e, target.span))?,
                    Var::Scalar(_) => {
                        return Err(RuntimeError::new(
                            crate::interp::scope::not_array(&name.text),
                            target.span,
                        ));
                    }
                }
                Ok(Flow::Next)
            }
            StmtKind::Declare { class, names, .. } => {
                for declarator in names {
                    let fresh = || {
                        new_var(match declarator.dims {
                            Some(_) => Var::Array(Array::new(declarator.name.text.clone())),
                            None => Var::Scalar(None),
                        })
                    };
                    let key = declarator.name.key.clone();
                    match class {
                        DeclClass::Auto => {
                            let frame = self.frames.last_mut().expect("frame");
                            frame.vars.insert(key, Binding::Var(fresh()));
                        }
                        DeclClass::Local => {
                            let program_key = self.frames.last().expect("frame").key.clone();
                            self.locals
                                .entry(program_key)
                                .or_default()
                                .entry(key)
                                .or_insert_with(fresh);
                        }
                        DeclClass::Global => {
                            self.globals.entry(key).or_insert_with(fresh);
                        }
                    }
                }
                Ok(Flow::Next)
            }
            StmtKind::Motion { motion, until } => self.motion(motion, until.as_ref(), stmt, line),
            StmtKind::Break => Ok(Flow::Next),
            StmtKind::Delay { seconds } => {
                let s = self.eval_real(seconds, "DELAY")?;
                if !(s >= 0.0 && s.is_finite()) {
                    return Err(RuntimeError::new(
                        bad_operand(
                            format!("DELAY {s} is not a duration", s = crate::numtext::Num(s)),
                            "DELAY takes seconds, 0 or more",
                        ),
                        seconds.span,
                    ));
                }
                let periods = (s / self.controller.dt() - 1e-9).ceil().max(0.0) as u64;
                Ok(if periods == 0 {
                    Flow::Next
                } else {
                    Flow::Wait(crate::interp::engine::Wait::Delay {
                        until_tick: self.controller.ticks().saturating_add(periods),
                    })
                })
            }
            StmtKind::Speed { .. }
            | StmtKind::Accel { .. }
            | StmtKind::Config(_)
            | StmtKind::Tool { .. }
            | StmtKind::Base { .. }
            | StmtKind::Tolerance { .. }
            | StmtKind::MotionMode { .. }
            | StmtKind::Gripper { .. }
            | StmtKind::Grasp { .. } => self.setting(stmt, line),
            StmtKind::Signal { signals } => {
                for expr in signals {
                    let n = self.whole(expr, "SIGNAL")?;
                    let number = n.abs();
                    match signal_kind(number) {
                        Some(SignalKind::Output | SignalKind::Soft) => {
                            self.controller.set_signal(number, n > 0, line)
                        }
                        Some(SignalKind::Input) => {
                            return Err(RuntimeError::new(
                                RuntimeErrorKind::BadSignal {
                                    number: n,
                                    reason: "is an input",
                                },
                                expr.span,
                            ));
                        }
                        None => {
                            return Err(RuntimeError::new(
                                RuntimeErrorKind::BadSignal {
                                    number: n,
                                    reason: "is not a signal",
                                },
                                expr.span,
                            ));
                        }
                    }
                }
                Ok(Flow::Next)
            }
            StmtKind::Wait { condition: None } => {
                // V+: suspended until the next system cycle, here the next control period.
                Ok(Flow::Wait(crate::interp::engine::Wait::Delay {
                    until_tick: self.controller.ticks() + 1,
                }))
            }
            StmtKind::Wait {
                condition: Some(condition),
            } => {
                if self.condition(condition)? {
                    Ok(Flow::Next)
                } else {
                    self.tick(line);
                    Ok(Flow::Stay)
                }
            }
            StmtKind::React {
                signal,
                program: name,
                priority,
                immediate,
            } => {
                let n = self.whole(signal, "REACT")?;
                if signal_kind(n.abs()).is_none() {
                    return Err(RuntimeError::new(
                        RuntimeErrorKind::BadSignal {
                            number: n,
                            reason: "is not a signal",
                        },
                        signal.span,
                    ));
                }
                let priority = match priority {
                    Some(p) => self.whole(p, "REACT priority")?,
                    None => 1,
                };
                let on = self.controller.signals().is_on(n.abs());
                self.reactions.retain(|r| r.signal.abs() != n.abs());
                self.reactions.push(Reaction {
                    signal: n,
                    program: name.text.clone(),
                    priority,
                    immediate: *immediate,
                    last: on == (n > 0),
                });
                Ok(Flow::Next)
            }
            StmtKind::Ignore { signal } => {
                let n = self.whole(signal, "IGNORE")?;
                self.reactions.retain(|r| r.signal.abs() != n.abs());
                Ok(Flow::Next)
            }
            StmtKind::ReactE { program: name } => {
                self.error_trap = Some(name.key.clone());
                Ok(Flow::Next)
            }
            StmtKind::Lock { priority } => {
                self.priority = self.whole(priority, "LOCK")?;
                Ok(Flow::Next)
            }
            StmtKind::Goto { target } => self.jump_to_label(program, *target),
            StmtKind::Call {
                program: name,
                args,
                ..
            } => self.call(name, args, line),
            StmtKind::Calls {
                program: name,
                args,
            } => {
                let value = self.eval(name)?;
                let text = value
                    .as_str("CALLS", 0)
                    .map_err(|e| RuntimeError::new(e, name.span))?
                    .trim()
                    .to_string();
                let program = crate::ast::Name::new(&text, name.span);
                self.call(&program, args, line)
            }
            StmtKind::LoopJump { exit, count } => Err(RuntimeError::new(
                bad_operand(
                    format!(
                        "{} {count} is not inside {count} FOR, WHILE or DO loop(s)",
                        if *exit { "EXIT" } else { "NEXT" }
                    ),
                    "EXIT n and NEXT n count the loops around them",
                ),
                stmt.span,
            )),
            StmtKind::System(system) => self.system_statement(system, stmt, line, host),
            StmtKind::Io(io) => self.io_statement(io, line, host),
            StmtKind::Return => Ok(Flow::Return),
            StmtKind::Type { items } => {
                let (text, newline) = self.type_text(items)?;
                self.controller
                    .record(line, EventKind::Type { text: text.clone() });
                // Text after a `/N` waits for the rest of its line (the next TYPE, a PROMPT,
                // or the end of the run); a `/C` line break inside ends a host line.
                let mut all = std::mem::take(&mut self.type_pending);
                all.push_str(&text);
                let complete = if newline {
                    all.as_str()
                } else {
                    match all.rfind('\n') {
                        Some(at) => {
                            self.type_pending = all[at + 1..].to_string();
                            &all[..at]
                        }
                        None => {
                            self.type_pending = all;
                            return Ok(Flow::Next);
                        }
                    }
                };
                // DISABLE MESSAGES: TYPE output is not shown (the events keep it).
                if self.controller.system().switch("MESSAGES", None) {
                    for piece in complete.split('\n') {
                        host.type_line(piece);
                    }
                }
                Ok(Flow::Next)
            }
            StmtKind::Prompt { text, targets } => {
                // The question follows what a `TYPE /N, ...` left on the line.
                let question = match text {
                    Some(text) => self.eval(text)?.to_string(),
                    None => String::new(),
                };
                let shown = std::mem::take(&mut self.type_pending) + &question;
                let answer = host
                    .prompt(&shown)
                    .ok_or_else(|| RuntimeError::new(RuntimeErrorKind::NoInput, stmt.span))?;
                let answer = answer.trim_end_matches(['\r', '\n']).to_string();
                if let [target] = targets.as_slice()
                    && target.name().map(|n| n.sigil) == Some(crate::ast::Sigil::String)
                {
                    let value = Value::Str(answer)
                        .checked("PROMPT")
                        .map_err(|e| RuntimeError::new(e, stmt.span))?;
                    self.assign(target, value)?;
                    return Ok(Flow::Next);
                }
                // V+: numbers separated by spaces and/or commas, one per variable in turn;
                // missing ones are 0, extra ones are ignored, anything else (a number too
                // large for a real included) is an error.
                let mut fields = answer
                    .split([' ', '\t', ','])
                    .filter(|field| !field.is_empty());
                for target in targets {
                    let value = match fields.next() {
                        Some(field) => crate::interp::functions::string::parse_number(field)
                            .ok_or_else(|| {
                                RuntimeError::new(
                                    RuntimeErrorKind::BadInput {
                                        text: field.to_string(),
                                    },
                                    target.span,
                                )
                            })?,
                        None => 0.0,
                    };
                    self.assign(target, Value::Real(value))?;
                }
                Ok(Flow::Next)
            }
            StmtKind::Pause => Ok(Flow::Pause),
            StmtKind::Halt => Ok(Flow::Halt),
            StmtKind::Stop => Ok(Flow::Stop),
            StmtKind::Fail { message } => {
                let text = match message {
                    Some(expr) => self.eval(expr)?.to_string(),
                    None => "FAIL".to_string(),
                };
                Err(RuntimeError::new(
                    RuntimeErrorKind::Fail { message: text },
                    stmt.span,
                ))
            }
            StmtKind::Unsupported { keyword, .. }
                if crate::parser::IGNORED_STATEMENTS
                    .contains(&keyword.text.to_ascii_uppercase().as_str()) =>
            {
                Ok(Flow::Next)
            }
            StmtKind::Unsupported { keyword, .. } => Err(RuntimeError::new(
                RuntimeErrorKind::Unsupported {
                    keyword: keyword.text.clone(),
                },
                keyword.span,
            )),
            StmtKind::Empty | StmtKind::Error { .. } => Ok(Flow::Next),
            StmtKind::If { .. }
            | StmtKind::IfGoto { .. }
            | StmtKind::While { .. }
            | StmtKind::DoUntil { .. }
            | StmtKind::For { .. }
            | StmtKind::Case { .. } => Ok(Flow::Next),
        }
    }

    /// A whole-number operand.
    pub(crate) fn whole(&mut self, expr: &Expr, what: &str) -> Result<i64, RuntimeError> {
        let x = self.eval_real(expr, what)?;
        if x.fract() != 0.0 || x.abs() > 1e15 {
            return Err(RuntimeError::new(
                ValueError::BadArgument {
                    operation: what.to_string(),
                    argument: 0,
                    reason: format!("{x} is not a whole number", x = crate::numtext::Num(x)),
                    help: format!("{what} takes a whole number"),
                },
                expr.span,
            ));
        }
        Ok(x as i64)
    }

    /// CALL: bare variables (and elements, whole arrays) by reference, expressions by value,
    /// omitted arguments undefined.
    fn call(
        &mut self,
        name: &crate::ast::Name,
        args: &[Option<Expr>],
        line: u32,
    ) -> Result<Flow, RuntimeError> {
        let Some(callee) = self.programs.get(&name.key).cloned() else {
            return Err(RuntimeError::new(
                RuntimeErrorKind::UndefinedProgram {
                    name: name.text.clone(),
                },
                name.span,
            ));
        };
        // An argument count error points at the extra arguments.
        self.check_runnable(&callee, args.len(), name.span, || {
            args[callee.params.len()..]
                .iter()
                .flatten()
                .map(|e| e.span)
                .reduce(|a, b| a.to(b))
                .unwrap_or(name.span)
        })?;
        let mut vars = HashMap::new();
        for (param, arg) in callee.params.iter().zip(args) {
            let Some(arg) = arg else {
                continue;
            };
            let binding = match &arg.kind {
                crate::ast::ExprKind::Variable(var) => {
                    let binding = self.lookup_or_create(&var.key);
                    if let Binding::Var(cell) = &binding
                        && matches!(&*cell.borrow(), Var::Array(_))
                        && !param.array
                    {
                        return Err(RuntimeError::new(
                            RuntimeErrorKind::ArrayMismatch {
                                name: var.text.clone(),
                                what: "an array, pass it as a[]",
                            },
                            arg.span,
                        ));
                    }
                    binding
                }
                crate::ast::ExprKind::WholeArray(var) => {
                    let binding = self.lookup_or_create(&var.key);
                    if let Binding::Var(cell) = &binding {
                        let mut v = cell.borrow_mut();
                        if matches!(&*v, Var::Scalar(None)) {
                            *v = Var::Array(Array::new(var.text.clone()));
                        }
                    }
                    binding
                }
                crate::ast::ExprKind::Element { array, indices } => {
                    let index = self.eval_indices(indices)?;
                    match self.lookup_or_create(&array.key) {
                        Binding::Var(cell) => Binding::Element(cell, index),
                        Binding::Element(..) => {
                            return Err(RuntimeError::new(
                                crate::interp::scope::not_array(&array.text),
                                arg.span,
                            ));
                        }
                    }
                }
                _ => {
                    let value = self.eval(arg)?;
                    check_kind(&param.name.text, &value)
                        .map_err(|e| RuntimeError::new(e, arg.span))?;
                    Binding::Var(new_var(Var::Scalar(Some(value))))
                }
            };
            vars.insert(param.name.key.clone(), binding);
        }
        let caller = self.frames.last().expect("frame");
        let called_from = Some(CallSite {
            program: caller.program.name.clone(),
            line,
        });
        Ok(Flow::Call(Box::new(Frame {
            for_state: vec![(0.0, 0.0); callee.for_slots],
            key: name.key.clone(),
            program: callee,
            pc: 0,
            vars,
            called_from,
            saved_priority: None,
            resume_wait: None,
        })))
    }
}
