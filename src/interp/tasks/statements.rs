//! The task statements and functions (V+ Language Reference Guide, under each name): EXECUTE,
//! ABORT, KILL, SET.EVENT, CLEAR.EVENT, WAIT.EVENT, RELEASE, ATTACH, DETACH, SELECT; TASK,
//! STATUS, GET.EVENT, PRIORITY, IOSTAT.

use std::collections::HashMap;
use std::rc::Rc;

use crate::ast::{Expr, Name, Span, SystemStmt};
use crate::interp::compile::CompiledProgram;
use crate::interp::engine::{Engine, Finish, Flow, Frame, RunState, TASK_COUNT, Wait};
use crate::interp::error::ValueError;
use crate::interp::runtime_error::{RuntimeError, RuntimeErrorKind};
use crate::interp::scope::{Binding, Var, new_var};
use crate::interp::tasks::{TaskState, TaskStatus};
use crate::interp::value::Value;

fn expr_span(expr: Option<&Expr>) -> Span {
    expr.map_or(Span::at(0), |e| e.span)
}

/// The V+ code IOSTAT reports when the robot is attached to another task.
const ROBOT_ALREADY_ATTACHED: i32 = -602;

impl Engine {
    /// A task number operand: 0..27; `None` is `default`.
    fn task_number(&mut self, expr: Option<&Expr>, default: usize) -> Result<usize, RuntimeError> {
        let Some(expr) = expr else {
            return Ok(default);
        };
        let n = self.whole(expr, "task number")?;
        usize::try_from(n)
            .ok()
            .filter(|&task| task < TASK_COUNT)
            .ok_or_else(|| {
                RuntimeError::new(
                    RuntimeErrorKind::Task {
                        task: n,
                        reason: "is not a task".into(),
                        help: format!("tasks are 0 to {}", TASK_COUNT - 1),
                    },
                    expr.span,
                )
            })
    }

    /// The task statements of [`SystemStmt`]; `None` for the others.
    pub(crate) fn task_statement(
        &mut self,
        system: &SystemStmt,
        span: Span,
        line: u32,
    ) -> Option<Result<Flow, RuntimeError>> {
        Some(match system {
            SystemStmt::Execute {
                conditional,
                task,
                program,
                args,
                cycles,
                step,
            } => self.execute_statement(
                *conditional,
                task.as_ref(),
                program.as_ref(),
                args,
                cycles.as_ref(),
                step.as_ref(),
                span,
            ),
            SystemStmt::Abort { task } => self
                .task_number(task.as_ref(), 0)
                .map(|task| self.abort_task(task, line)),
            SystemStmt::Kill { task } => match self.task_number(task.as_ref(), 0) {
                Ok(task) => self.kill_task(task, span),
                Err(err) => Err(err),
            },
            SystemStmt::Event { set, task } => {
                let current = self.current_task;
                match self.task_number(task.as_ref(), current) {
                    Ok(task) => {
                        self.tasks[task].info.event = *set;
                        Ok(Flow::Next)
                    }
                    Err(err) => Err(err),
                }
            }
            SystemStmt::WaitEvent { mask, timeout } => {
                self.wait_event(mask.as_ref(), timeout.as_ref(), span)
            }
            SystemStmt::Release { task } => {
                // Let the other tasks run now: this one has used its share of the slice.
                let current = self.current_task;
                match self.task_number(task.as_ref(), current) {
                    Ok(_) => {
                        if self.scheduler.active {
                            self.tasks[current].info.out_of_slice = true;
                        }
                        Ok(Flow::Next)
                    }
                    Err(err) => Err(err),
                }
            }
            SystemStmt::Attach { lun, mode, device } => {
                self.attach(lun.as_ref(), mode.as_ref(), device.as_ref())
            }
            SystemStmt::Detach { lun } => self.detach(lun.as_ref()),
            SystemStmt::Select { device, unit } => self.select(device, unit),
            _ => return None,
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn execute_statement(
        &mut self,
        conditional: bool,
        task: Option<&Expr>,
        program: Option<&Name>,
        args: &[Option<Expr>],
        cycles: Option<&Expr>,
        step: Option<&Expr>,
        span: Span,
    ) -> Result<Flow, RuntimeError> {
        let task = self.task_number(task, 0)?;
        if task == self.current_task || self.task_is_live(task) {
            return Err(RuntimeError::new(
                RuntimeErrorKind::Task {
                    task: task as i64,
                    reason: "is executing a program".into(),
                    help: "V+: *Invalid when program task active*. ABORT the task (and wait for it to stop) before EXECUTE".into(),
                },
                span,
            ));
        }
        let key = match program {
            Some(name) => name.key.clone(),
            None => self.tasks[task].info.program.clone().ok_or_else(|| {
                RuntimeError::new(
                    RuntimeErrorKind::UndefinedProgram {
                        name: format!("(task {task} has run no program)"),
                    },
                    span,
                )
            })?,
        };
        let blame = program.map_or(span, |name| name.span);
        let Some(compiled) = self.programs.get(&key).cloned() else {
            return Err(RuntimeError::new(
                RuntimeErrorKind::UndefinedProgram {
                    name: program.map_or(key.clone(), |name| name.text.clone()),
                },
                blame,
            ));
        };
        self.check_runnable(&compiled, args.len(), blame, || span)?;
        // Arguments by value (V+: AUTO variables cannot be passed by reference to another
        // task), evaluated here in the calling task.
        let mut values = Vec::with_capacity(args.len());
        for arg in args {
            values.push(match arg {
                Some(expr) => Some(self.eval(expr)?),
                None => None,
            });
        }
        let cycles = match cycles {
            Some(expr) => self.whole(expr, "EXECUTE cycles")?,
            None => 1,
        };
        let step = match step {
            Some(expr) => Some(self.whole(expr, "EXECUTE step")?),
            None => None,
        };
        if task == 0 {
            // Task 0 attaches the robot when it starts; without /C it must be free.
            match self.robot_owner {
                Some(owner) if owner != 0 && !conditional => {
                    return Err(RuntimeError::new(
                        RuntimeErrorKind::NotAttached {
                            task: 0,
                            owner: format!(", it is attached to task {owner}"),
                        },
                        span,
                    ));
                }
                Some(owner) if owner != 0 => {}
                _ => self.robot_owner = Some(0),
            }
        }
        let info = &mut self.tasks[task].info;
        info.program = Some(key.clone());
        info.args = values
            .iter()
            .map(|v| v.clone().unwrap_or(Value::Real(0.0)))
            .collect();
        info.cycles_left = if cycles < 0 { -1 } else { (cycles - 1).max(0) };
        info.event = false;
        info.yielded = false;
        info.out_of_slice = false;
        info.after_tick = false;
        // EXECUTE detaches every logical unit of the task but the robot.
        self.detach_units_of(task);
        let frame = start_frame(&compiled, key, values, step);
        self.tasks[task].parked = TaskState {
            frames: vec![frame],
            state: RunState::Running,
            ..TaskState::default()
        };
        self.task_errors[task] = Default::default();
        self.scheduler.active = true;
        Ok(Flow::Next)
    }

    /// ABORT task: the task stops after its current statement (a motion it owns brakes).
    fn abort_task(&mut self, task: usize, line: u32) -> Flow {
        if !self.task_is_live(task) {
            return Flow::Next;
        }
        if self.robot_owner == Some(task) && self.controller.is_moving() {
            self.controller.abort_motion("abort", line);
        }
        if task == self.current_task {
            return Flow::Halt;
        }
        let parked = &mut self.tasks[task].parked;
        parked.wait = None;
        parked.state = RunState::Finished(Finish::Aborted);
        parked.failed_frames = std::mem::take(&mut parked.frames);
        self.tasks[task].info.cycles_left = 0;
        if task != 0 && self.robot_owner == Some(task) {
            self.robot_owner = None;
        }
        Flow::Next
    }

    /// KILL task: clears the stack of a task that is not executing, detaches its devices.
    fn kill_task(&mut self, task: usize, span: Span) -> Result<Flow, RuntimeError> {
        if matches!(self.task_run_state(task), RunState::Running) {
            return Err(RuntimeError::new(
                RuntimeErrorKind::Task {
                    task: task as i64,
                    reason: "is executing".into(),
                    help: "KILL clears a stopped task; ABORT it first".into(),
                },
                span,
            ));
        }
        if task == self.current_task {
            return Ok(Flow::Next);
        }
        self.tasks[task].parked = TaskState::default();
        self.detach_units_of(task);
        if task != 0 && self.robot_owner == Some(task) {
            self.robot_owner = None;
        }
        Ok(Flow::Next)
    }

    /// WAIT.EVENT mask, timeout: until the task's event is set (mask bit 1) or the timeout
    /// (seconds, when positive) has passed; with neither it does nothing.
    fn wait_event(
        &mut self,
        mask: Option<&Expr>,
        timeout: Option<&Expr>,
        span: Span,
    ) -> Result<Flow, RuntimeError> {
        let mask = match mask {
            Some(expr) => self.whole(expr, "WAIT.EVENT mask")?,
            None => 0,
        };
        let timeout = match timeout {
            Some(expr) => self.eval_real(expr, "WAIT.EVENT timeout")?,
            None => 0.0,
        };
        let for_event = mask & 1 != 0;
        let until_tick = (timeout > 0.0).then(|| {
            let periods = (timeout / self.controller.dt() - 1e-9).ceil().max(1.0) as u64;
            self.controller.ticks().saturating_add(periods)
        });
        if !for_event && until_tick.is_none() {
            // V+: "If both mask and timeout are zero or omitted, this instruction does
            // nothing" — a loop around it spins; the dry run says so.
            self.dry_run_advice(
                "rpl::dryrun::waits_for_nothing",
                RuntimeErrorKind::BadOperand {
                    what: "WAIT.EVENT with no mask and no timeout does nothing: the program does not wait".into(),
                    help: "give the mask 1 to wait for SET.EVENT or an I/O completion, or a timeout in seconds (WAIT.EVENT , 0.5)".into(),
                },
                span,
            );
            return Ok(Flow::Next);
        }
        if for_event && self.tasks[self.current_task].info.event {
            return Ok(Flow::Next);
        }
        Ok(Flow::Wait(Wait::Event {
            for_event,
            until_tick,
        }))
    }

    /// Whether a WAIT.EVENT is over (for its wait check).
    pub(crate) fn event_wait_over(&self, for_event: bool, until_tick: Option<u64>) -> bool {
        (for_event && self.tasks[self.current_task].info.event)
            || until_tick.is_some_and(|tick| self.controller.ticks() >= tick)
    }

    /// ATTACH (lun, mode) $device: logical unit 0 (the default) is the robot.
    fn attach(
        &mut self,
        lun: Option<&Expr>,
        mode: Option<&Expr>,
        device: Option<&Expr>,
    ) -> Result<Flow, RuntimeError> {
        // A logical unit other than the robot's, or one the controller allocates (mode bit
        // 3): the I/O system's.
        if let Some(flow) = self.attach_unit(lun, mode, device)? {
            return Ok(flow);
        }
        let lun = match lun {
            Some(expr) => self.whole(expr, "ATTACH logical unit")?,
            None => 0,
        };
        let mode = match mode {
            Some(expr) => self.whole(expr, "ATTACH mode")?,
            None => 0,
        };
        let task = self.current_task;
        if lun != 0 {
            // Other devices (terminal, disk, serial, TCP) are reserved for the task; their
            // input and output are not simulated yet.
            let name = match device {
                Some(expr) => self.eval(expr)?.to_string(),
                None => format!("LUN {lun}"),
            };
            self.tasks[task].info.attached.insert(lun, name);
            self.tasks[task].info.io_status.insert(lun, 1);
            return Ok(Flow::Next);
        }
        match self.robot_owner {
            None => {
                self.robot_owner = Some(task);
                self.tasks[task].info.io_status.insert(0, 1);
                Ok(Flow::Next)
            }
            Some(owner) if owner == task => {
                self.tasks[task].info.io_status.insert(0, 1);
                Ok(Flow::Next)
            }
            Some(_) if mode & 1 != 0 => {
                // Fail (mode bit 1): IOSTAT(0) says why.
                self.tasks[task]
                    .info
                    .io_status
                    .insert(0, ROBOT_ALREADY_ATTACHED);
                Ok(Flow::Next)
            }
            Some(_) if mode & 2 != 0 => {
                // No wait (mode bit 2): pending; IOSTAT(0) is 0 until the robot is free.
                self.tasks[task].info.io_status.insert(0, 0);
                Ok(Flow::Next)
            }
            // Queue and wait (the default) until the robot is free.
            Some(_) => Ok(Flow::Wait(Wait::Attach)),
        }
    }

    /// The robot is free for a queued ATTACH: take it.
    pub(crate) fn attach_wait_over(&mut self) -> bool {
        if self.robot_owner.is_none() {
            self.robot_owner = Some(self.current_task);
            self.tasks[self.current_task].info.io_status.insert(0, 1);
            return true;
        }
        self.robot_owner == Some(self.current_task)
    }

    fn detach(&mut self, lun: Option<&Expr>) -> Result<Flow, RuntimeError> {
        let lun_expr = lun;
        let lun = match lun {
            Some(expr) => self.whole(expr, "DETACH logical unit")?,
            None => 0,
        };
        let task = self.current_task;
        if lun == 0 {
            // No error when the robot was not attached (RG DETACH).
            if self.robot_owner == Some(task) {
                self.robot_owner = None;
            }
        } else {
            return self.detach_unit(lun, expr_span(lun_expr));
        }
        Ok(Flow::Next)
    }

    fn select(&mut self, device: &Name, unit: &Expr) -> Result<Flow, RuntimeError> {
        let n = self.whole(unit, "SELECT unit")?;
        let word = device.text.to_ascii_uppercase();
        if !"ROBOT".starts_with(word.as_str()) || word.is_empty() {
            return Err(RuntimeError::new(
                RuntimeErrorKind::Unsupported {
                    keyword: format!("SELECT {word}"),
                },
                device.span,
            ));
        }
        if n != 1 {
            return Err(RuntimeError::new(
                RuntimeErrorKind::BadOperand {
                    what: format!("there is no robot {n}: the controller has one"),
                    help: "SELECT ROBOT = 1".into(),
                },
                unit.span,
            ));
        }
        Ok(Flow::Next)
    }

    /// The next cycle of `task`'s program after it ended with `finish` (EXECUTE ..., cycles;
    /// V+: STOP and the end of the program end a cycle, HALT ends them all). True when it
    /// started again.
    pub(crate) fn start_next_cycle(&mut self, task: usize, finish: Finish) -> bool {
        let info = &mut self.tasks[task].info;
        if !matches!(finish, Finish::End | Finish::Stop) || info.cycles_left == 0 {
            info.cycles_left = 0;
            return false;
        }
        if info.cycles_left > 0 {
            info.cycles_left -= 1;
        }
        let Some(key) = info.program.clone() else {
            return false;
        };
        let args = info.args.clone();
        let Some(compiled) = self.programs.get(&key).cloned() else {
            return false;
        };
        let frame = start_frame(&compiled, key, args.into_iter().map(Some).collect(), None);
        if task == self.current_task {
            self.frames = vec![frame];
            self.wait = None;
            self.priority = 0;
            self.state = RunState::Running;
        } else {
            let parked = &mut self.tasks[task].parked;
            parked.frames = vec![frame];
            parked.wait = None;
            parked.priority = 0;
            parked.state = RunState::Running;
        }
        true
    }

    /// Every task's state, for the monitor's STATUS: the tasks that have run a program.
    pub fn task_statuses(&self) -> Vec<TaskStatus> {
        (0..TASK_COUNT)
            .filter_map(|task| {
                let frames = self.task_frames(task);
                let program = frames
                    .first()
                    .map(|frame| frame.program.name.clone())
                    .or_else(|| {
                        self.tasks[task]
                            .info
                            .program
                            .as_ref()
                            .and_then(|key| self.programs.get(key))
                            .map(|p| p.name.clone())
                    });
                let code = self.task_state_code(task);
                if code == 0 && program.is_none() && self.robot_owner != Some(task) {
                    return None;
                }
                let line = frames
                    .last()
                    .and_then(|frame| frame.program.code.get(frame.pc))
                    .map(|instr| instr.line);
                Some(TaskStatus {
                    task,
                    program,
                    state: match code {
                        0 => "idle",
                        1 => "completed",
                        2 => "error",
                        3 => "stopped",
                        _ => "executing",
                    },
                    code,
                    line,
                    robot: self.robot_owner == Some(task),
                    devices: self.tasks[task]
                        .info
                        .attached
                        .iter()
                        .map(|(lun, device)| (*lun, device.clone()))
                        .collect(),
                })
            })
            .collect()
    }

    /// `TASK(1, n)`: 0 idle, 1 completed, 2 stopped by an error, 3 aborted or paused,
    /// 4 executing.
    fn task_state_code(&self, task: usize) -> i32 {
        match self.task_run_state(task) {
            RunState::Idle => 0,
            RunState::Finished(Finish::End | Finish::Stop | Finish::Halt) => 1,
            RunState::Failed(_) => 2,
            RunState::Finished(Finish::Aborted) | RunState::Paused => 3,
            RunState::Running => 4,
        }
    }

    /// The task functions: TASK, STATUS, GET.EVENT, PRIORITY, IOSTAT. `None` for others.
    pub(crate) fn task_function(
        &self,
        name: &str,
        args: &[Value],
    ) -> Option<Result<Value, ValueError>> {
        use crate::interp::exec::system::whole_argument as whole;
        if !matches!(
            name,
            "TASK" | "STATUS" | "GET.EVENT" | "PRIORITY" | "IOSTAT"
        ) {
            return None;
        }
        let task_arg = |index: usize, default: usize| -> Result<Option<usize>, ValueError> {
            match args.get(index) {
                None => Ok(Some(default)),
                Some(_) => {
                    let n = whole(name, args, index)?;
                    if n == -1 {
                        return Ok(Some(self.current_task));
                    }
                    Ok(usize::try_from(n).ok().filter(|&t| t < TASK_COUNT))
                }
            }
        };
        Some((|| match name {
            "TASK" => {
                let select = match args.first() {
                    Some(_) => whole(name, args, 0)?,
                    None => 0,
                };
                let task = task_arg(1, self.current_task)?;
                Ok(Value::Real(match (select, task) {
                    (0, _) => self.current_task as f64,
                    (_, None) => -1.0,
                    (1, Some(task)) => f64::from(self.task_state_code(task)),
                    (2, Some(task)) => {
                        if self.robot_owner == Some(task) {
                            2.0
                        } else {
                            0.0
                        }
                    }
                    (other, _) => {
                        return Err(ValueError::bad_argument(
                            name,
                            0,
                            format!("{other} is not a TASK selector"),
                            "TASK(0) this task's number, TASK(1, n) task n's state, TASK(2, n) its status bits",
                        ));
                    }
                }))
            }
            "STATUS" => {
                let program = args[0].as_str(name, 0)?.trim().to_ascii_lowercase();
                if program.is_empty() {
                    return Ok(Value::Real(self.current_task as f64));
                }
                let value = match self.programs.get(&program) {
                    None => -2.0,
                    Some(compiled) if compiled.syntax_errors > 0 => -4.0,
                    Some(_) => {
                        let running = (0..TASK_COUNT).any(|task| {
                            self.task_is_live(task)
                                && self
                                    .task_frames(task)
                                    .iter()
                                    .any(|frame| frame.key == program)
                        });
                        if running { -5.0 } else { -1.0 }
                    }
                };
                Ok(Value::Real(value))
            }
            "GET.EVENT" => match task_arg(0, self.current_task)? {
                Some(task) => Ok(Value::Real(if self.tasks[task].info.event {
                    1.0
                } else {
                    0.0
                })),
                None => Err(ValueError::bad_argument(
                    name,
                    0,
                    "not a task",
                    format!("GET.EVENT(task): -1 this task, 0 to {}", TASK_COUNT - 1),
                )),
            },
            "PRIORITY" => Ok(Value::Real(self.priority as f64)),
            "IOSTAT" => {
                let lun = whole(name, args, 0)?;
                let status = self.tasks[self.current_task]
                    .info
                    .io_status
                    .get(&lun)
                    .copied()
                    .unwrap_or(0);
                Ok(Value::Real(f64::from(status)))
            }
            _ => Err(ValueError::UnknownFunction {
                name: name.to_string(),
            }),
        })())
    }
}

/// The bottom frame of a task starting `program` with `args` by value (omitted ones undefined),
/// at V+ step `step` (the step-th line after `.PROGRAM`) for its first cycle.
fn start_frame(
    program: &Rc<CompiledProgram>,
    key: String,
    args: Vec<Option<Value>>,
    step: Option<i64>,
) -> Frame {
    let mut vars = HashMap::new();
    for (param, value) in program.params.iter().zip(args) {
        if let Some(value) = value {
            vars.insert(
                param.name.key.clone(),
                Binding::Var(new_var(Var::Scalar(Some(value)))),
            );
        }
    }
    let pc = match step {
        Some(step) if step > 1 => {
            let first = program.code.first().map_or(0, |instr| instr.line);
            let wanted = program.first_line + step as u32;
            program
                .code
                .iter()
                .position(|instr| instr.line >= wanted.max(first))
                .unwrap_or(program.code.len() - 1)
        }
        _ => 0,
    };
    Frame {
        for_state: vec![(0.0, 0.0); program.for_slots],
        program: program.clone(),
        key,
        pc,
        vars,
        called_from: None,
        saved_priority: None,
        resume_wait: None,
    }
}
