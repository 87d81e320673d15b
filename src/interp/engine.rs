//! The engine: loaded programs, variables, the call stack, the controller, and the step API the
//! command line, the REPL and the pendant all drive.
//!
//! One [`Engine::step`] executes one instruction (a simple statement, or one test of a block:
//! IF, WHILE, UNTIL, FOR, CASE), or, while the current statement waits (for the motion in
//! progress, DELAY, WAIT, the jaws), one control period of the controller. Statements that do
//! not wait take no simulated time. Control flow (RETURN, STOP, HALT, PAUSE, GOTO, CALL) is
//! a `Flow` value, never an error.

use std::collections::HashMap;
use std::rc::Rc;
use std::sync::Arc;

use miette::NamedSource;

use crate::ast::{Module, Span, StmtKind};
use crate::geometry::Pose;
use crate::interp::compile::{CompiledProgram, Instr, LineIndex, Op};
use crate::interp::functions::SplitMix64;
use crate::interp::host::Host;
use crate::interp::runtime_error::{CallSite, RuntimeError, RuntimeErrorKind, STEP_BUDGET_HELP};
use crate::interp::scope::{Binding, Var, VarRef, VarTable, new_var};
use crate::interp::value::Value;
use crate::robot::Robot;
use crate::sim::{Controller, ControllerOptions, EventKind};

/// Steps an immediate statement ([`Engine::execute_statement_now`]) may take: 2 million
/// (over two hours of simulated waiting at the default 4 ms period).
pub const IMMEDIATE_STEP_BUDGET: u64 = 2_000_000;

/// Settings of an engine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EngineOptions {
    /// The controller (control period, gripper).
    pub controller: ControllerOptions,
    /// Deepest CALL nesting (default 100): deeper is `rpl::runtime::recursion_depth`.
    pub max_call_depth: usize,
    /// Seed of RANDOM (default 1).
    pub seed: u64,
}

impl Default for EngineOptions {
    fn default() -> Self {
        EngineOptions {
            controller: ControllerOptions::default(),
            max_call_depth: 100,
            seed: 1,
        }
    }
}

/// Why a program ended normally.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Finish {
    /// RETURN from (or the end of) the top program.
    End,
    /// `STOP`.
    Stop,
    /// `HALT`.
    Halt,
    /// [`Engine::abort`].
    Aborted,
}

/// What one step did.
#[derive(Debug, Clone)]
pub enum StepOutcome {
    /// A statement ran (its 1-based source line).
    Ran { line: u32 },
    /// The statement at `line` waits; one control period passed.
    Waiting { line: u32 },
    /// The program is paused (PAUSE, or [`Engine::pause`]) before `line`.
    Paused { line: u32 },
    /// The program has ended.
    Finished(Finish),
    /// The program stopped with an error.
    Error(Box<RuntimeError>),
}

/// How a whole run ended ([`Engine::run_to_end`]).
#[derive(Debug, Clone)]
pub enum RunOutcome {
    /// The program ended normally.
    Finished(Finish),
    /// The program paused at `line`; [`Engine::resume`] and run again to go on.
    Paused { line: u32 },
    /// The program stopped with an error.
    Error(Box<RuntimeError>),
}

/// The control-flow result of executing one instruction.
#[derive(Debug)]
pub(crate) enum Flow {
    /// Go on with the next instruction.
    Next,
    /// Go to an instruction of the same program.
    Jump(usize),
    /// Stay at this instruction: it waits (one period passed) and runs again next step.
    Stay,
    /// Stay at this instruction in a wait state.
    Wait(Wait),
    /// Enter a program.
    Call(Box<Frame>),
    /// Leave the current program.
    Return,
    /// PAUSE.
    Pause,
    /// STOP.
    Stop,
    /// HALT.
    Halt,
}

/// What the current statement waits for, after it has acted.
#[derive(Debug, Clone)]
pub(crate) enum Wait {
    /// The motion in progress (after an UNTIL fired, or BREAK-like statements).
    Motion,
    /// A motion statement whose motion is queued to blend out of the one in progress
    /// (continuous path): until the controller has started motion number `id`. `held`: the
    /// statement's evaluated motion, started from rest if a stop drops the queued one.
    Queued {
        id: u64,
        span: Span,
        held: Box<crate::interp::exec::HeldMotion>,
    },
    /// A guarded motion: stop when `condition` holds.
    Guard { condition: crate::ast::Expr },
    /// DELAY: until the controller has run `until_tick` control periods. An end time rather
    /// than a count, so a DELAY a REACT handler interrupted ends when it would have.
    Delay { until_tick: u64 },
    /// OPENI / CLOSEI / RELAXI: the jaws, and at least until the control period
    /// `until_tick` (the HAND.TIME parameter after the command).
    Gripper { until_tick: u64 },
    /// WAIT.EVENT: until the task's event is set (`for_event`) or the control period
    /// `until_tick` (a timeout) is reached.
    Event {
        for_event: bool,
        until_tick: Option<u64>,
    },
    /// ATTACH of the robot another task holds: until it is free.
    Attach,
    /// A logical unit's pending operation: a client connecting (FOPEN), a WRITE the peer has
    /// not taken yet.
    Io { lun: i64 },
    /// GRASP: the jaws, then the check.
    Grasp {
        minimum: f64,
        label: Option<crate::ast::LabelRef>,
        span: Span,
    },
}

/// One program activation.
#[derive(Debug)]
pub(crate) struct Frame {
    pub program: Rc<CompiledProgram>,
    pub key: String,
    pub pc: usize,
    /// Parameters and AUTO variables.
    pub vars: HashMap<String, Binding>,
    /// FOR bounds: (limit, step) per loop.
    pub for_state: Vec<(f64, f64)>,
    /// Where it was called from.
    pub called_from: Option<CallSite>,
    /// The priority to restore on RETURN (reactions).
    pub saved_priority: Option<i64>,
    /// A REACT handler's frame: the wait its reaction interrupted, taken up again on RETURN.
    pub resume_wait: Option<Wait>,
}

/// An armed REACT / REACTI.
#[derive(Debug, Clone)]
pub(crate) struct Reaction {
    /// Signal number, negative to react to its turning off.
    pub signal: i64,
    pub program: String,
    pub priority: i64,
    pub immediate: bool,
    /// Whether the condition held at the last check.
    pub last: bool,
}

#[derive(Debug, Clone)]
pub(crate) enum RunState {
    Idle,
    Running,
    Paused,
    Finished(Finish),
    Failed(Box<RuntimeError>),
}

/// The interpreter. See the module documentation.
pub struct Engine {
    pub(crate) programs: HashMap<String, Rc<CompiledProgram>>,
    pub(crate) program_order: Vec<String>,
    pub(crate) globals: VarTable,
    pub(crate) locals: HashMap<String, VarTable>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) controller: Controller,
    pub(crate) rng: SplitMix64,
    pub(crate) source: Arc<NamedSource<String>>,
    pub(crate) lines: LineIndex,
    pub(crate) wait: Option<Wait>,
    pub(crate) state: RunState,
    pub(crate) pause_requested: bool,
    pub(crate) options: EngineOptions,
    pub(crate) error_trap: Option<String>,
    pub(crate) reactions: Vec<Reaction>,
    pub(crate) priority: i64,
    pub(crate) triggered: bool,
    /// The span of the statement of the last motion started, where a collision is reported.
    pub(crate) motion_span: Span,
    pub(crate) steps: u64,
    /// The call stack of a run that failed, kept for the monitor's RETRY and PROCEED.
    pub(crate) failed_frames: Vec<Frame>,
    /// While [`Engine::execute_statement_now`] runs: the depth of the call stack below the
    /// immediate statement's frame. An error above it ends the statement only, never the
    /// (paused) program underneath.
    pub(crate) immediate_base: Option<usize>,
    /// TYPE text after a `/N`, waiting for the rest of its line.
    pub(crate) type_pending: String,
    /// A motion statement reached while the arm moved whose blend could not be planned: its
    /// place (call depth, program counter) and evaluated motion, started when the arm stops
    /// (so that its operands are evaluated once).
    pub(crate) held_motion: Option<crate::interp::exec::HeldMotion>,
    /// Dry-run mode (`interp::dry_run`): `None` in a normal run.
    pub(crate) dry_run: Option<Box<crate::interp::dry_run::DryRunState>>,
    /// The system timers (TIMER), shared by every task.
    pub(crate) timers: crate::interp::exec::system::Timers,
    /// The latest error of each task (`ERROR(task)`), by task number.
    pub(crate) task_errors: [TaskError; TASK_COUNT],
    /// The task whose state the engine's fields hold (the running one).
    pub(crate) current_task: usize,
    /// Every task's parked state (the current one's is in the fields above) and information.
    pub(crate) tasks: Vec<crate::interp::tasks::TaskSlot>,
    /// The task the robot is attached to (task 0 from the start).
    pub(crate) robot_owner: Option<usize>,
    /// The task scheduler's state.
    pub(crate) scheduler: crate::interp::tasks::Scheduler,
    /// The logical units, with the sockets and files behind them.
    pub(crate) io: crate::io::IoSystem,
    /// Called after every control period a statement waits: the period count and whether a
    /// network unit is open (a front-end's real-time pacing).
    pub(crate) period_hook: Option<Box<dyn FnMut(u64, bool)>>,
}

/// Tasks 0..27, as a V+ controller with the V+ Extensions has (V+ Language User's Guide,
/// "Specifying Tasks, Time Slices, and Priorities").
pub const TASK_COUNT: usize = 28;

/// The latest error of a task, as `ERROR(task, select)` reports it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TaskError {
    /// The V+ error code (0: none yet).
    pub code: i32,
    /// Whether it concerned the robot (`ERROR(task, 3)` is then robot 1).
    pub robot: bool,
}

impl Engine {
    /// An engine for `module` (parsed from `source`, shown in diagnostics as `file_name`),
    /// driving `robot`. Data sections become global variables. The module must have parsed
    /// without errors.
    pub fn new(
        module: &Module,
        source: &str,
        file_name: &str,
        robot: Robot,
        options: EngineOptions,
    ) -> Self {
        let mut engine = Engine {
            programs: HashMap::new(),
            program_order: Vec::new(),
            globals: VarTable::new(),
            locals: HashMap::new(),
            frames: Vec::new(),
            controller: Controller::new(robot, options.controller),
            rng: SplitMix64::new(options.seed),
            source: Arc::new(NamedSource::new(
                file_name,
                crate::ast::excerpt_text(source),
            )),
            lines: LineIndex::new(source),
            wait: None,
            state: RunState::Idle,
            pause_requested: false,
            options,
            error_trap: None,
            reactions: Vec::new(),
            priority: 0,
            triggered: false,
            motion_span: Span::at(0),
            steps: 0,
            failed_frames: Vec::new(),
            immediate_base: None,
            type_pending: String::new(),
            held_motion: None,
            dry_run: None,
            timers: Default::default(),
            task_errors: [TaskError::default(); TASK_COUNT],
            current_task: 0,
            tasks: crate::interp::tasks::new_slots(),
            robot_owner: Some(0),
            scheduler: Default::default(),
            io: crate::io::IoSystem::default(),
            period_hook: None,
        };
        engine.add_module(module, source, file_name, &[]);
        engine
    }

    /// The latest error of task `task` (-1: the current task), `None` for a number that is
    /// not a task.
    pub(crate) fn task_error(&self, task: i64) -> Option<TaskError> {
        let index = if task == -1 {
            self.current_task
        } else {
            usize::try_from(task).ok().filter(|&t| t < TASK_COUNT)?
        };
        Some(self.task_errors[index])
    }

    /// The names of the loaded programs, in source order (as written).
    pub fn program_names(&self) -> Vec<String> {
        self.program_order
            .iter()
            .map(|key| self.programs[key].name.clone())
            .collect()
    }

    /// The logical units and devices (TCP, disk).
    pub fn io(&self) -> &crate::io::IoSystem {
        &self.io
    }

    /// Replaces the I/O system (its settings: listen address, sandbox, record, replay).
    /// Units attached to the old one are closed.
    pub fn set_io(&mut self, io: crate::io::IoSystem) {
        self.io = io;
    }

    /// Sets the function called after every control period the program waits, with the
    /// period count and whether a TCP unit is open: where `rpl run --realtime` paces the
    /// simulation to the wall clock (the engine itself never reads a clock).
    pub fn set_period_hook(&mut self, hook: Option<Box<dyn FnMut(u64, bool)>>) {
        self.period_hook = hook;
    }

    /// The I/O system's record so far (`--record-io`), `None` when not recording.
    pub fn io_record(&self) -> Option<Vec<u8>> {
        self.io.record_bytes(self.controller.dt())
    }

    /// The controller (arm, gripper, signals, clock).
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// The controller, to change settings or attach sinks.
    pub fn controller_mut(&mut self) -> &mut Controller {
        &mut self.controller
    }

    /// Steps executed so far (statements and waiting periods).
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The value of global variable `name` (any case), if it has one.
    pub fn global(&self, name: &str) -> Option<Value> {
        let cell = self.globals.get(&name.to_ascii_lowercase())?;
        match &*cell.borrow() {
            Var::Scalar(value) => value.clone(),
            Var::Array(_) => None,
        }
    }

    /// Sets global variable `name`.
    pub fn set_global(&mut self, name: &str, value: Value) {
        let key = name.to_ascii_lowercase();
        self.globals.insert(key, new_var(Var::Scalar(Some(value))));
    }

    /// The call stack, outermost first: each program with the 1-based line it is at (the
    /// monitor's STATUS, the pendant's display).
    pub fn call_stack(&self) -> Vec<(String, u32)> {
        self.frames
            .iter()
            .map(|f| {
                let line = f.program.code.get(f.pc).map_or(0, |i| i.line);
                (f.program.name.clone(), line)
            })
            .collect()
    }

    /// Sets the monitor speed, percent (clamped to 1..=100): it multiplies the program speed
    /// of every motion started from now on, and rescales the timing of the motion in progress
    /// on its path (ramped within the joints' limits; never faster than that motion's plan).
    pub fn set_monitor_speed(&mut self, percent: f64) {
        self.controller.settings_mut().monitor_speed = percent.clamp(1.0, 100.0);
    }

    /// The name of the module (its file) the current task's program belongs to.
    pub fn current_module_name(&self) -> Option<String> {
        self.frames
            .last()
            .map(|f| f.program.source.name().to_string())
    }

    /// The 1-based source line the program is at, if it is running.
    pub fn current_line(&self) -> Option<u32> {
        let frame = self.frames.last()?;
        frame.program.code.get(frame.pc).map(|i| i.line)
    }

    /// Starts `program` (default: the first in the module) with `args` passed by value, at
    /// `SPEED 100 ALWAYS`. Writes the trace row at the current time. Variables, the arm and the
    /// clock keep their state from earlier runs of the same engine (the monitor's EXECUTE).
    pub fn start(&mut self, program: Option<&str>, args: Vec<Value>) -> Result<(), RuntimeError> {
        // A run starts in task 0, which attaches the robot; tasks of an earlier run are over.
        self.switch_task(0);
        let key = match program {
            Some(name) => name.to_ascii_lowercase(),
            None => self.program_order.first().cloned().ok_or_else(|| {
                RuntimeError::new(
                    RuntimeErrorKind::UndefinedProgram {
                        name: "(the module has no program)".into(),
                    },
                    Span::at(0),
                )
            })?,
        };
        let Some(compiled) = self.programs.get(&key).cloned() else {
            return Err(RuntimeError::new(
                RuntimeErrorKind::UndefinedProgram {
                    name: program.unwrap_or_default().to_string(),
                },
                Span::at(0),
            ));
        };
        self.check_runnable(&compiled, args.len(), Span::at(0), || Span::at(0))?;
        let mut vars = HashMap::new();
        for (param, value) in compiled.params.iter().zip(args) {
            vars.insert(
                param.name.key.clone(),
                Binding::Var(new_var(Var::Scalar(Some(value)))),
            );
        }
        self.frames.clear();
        // V+: EXECUTE detaches every logical unit but the robot.
        self.detach_task_units();
        self.frames.push(Frame {
            for_state: vec![(0.0, 0.0); compiled.for_slots],
            program: compiled,
            key,
            pc: 0,
            vars,
            called_from: None,
            saved_priority: None,
            resume_wait: None,
        });
        self.wait = None;
        self.priority = 0;
        self.state = RunState::Running;
        self.robot_owner = Some(0);
        let info = &mut self.tasks[0].info;
        info.program = Some(self.frames[0].key.clone());
        info.cycles_left = 0;
        info.event = false;
        // `SPEED 100 ALWAYS` is assumed at each program start (spec section 3); the monitor
        // speed is the caller's and stays.
        let settings = self.controller.settings_mut();
        settings.speed_always = crate::trajectory::SpeedSetting::default();
        settings.speed_once = None;
        // And `FINE 100 ALWAYS`, `CPON ALWAYS`, `NULL ALWAYS` (V+).
        settings.reset_motion_modes();
        self.held_motion = None;
        self.controller.write_sample(0);
        Ok(())
    }

    /// Asks the program to pause before its next statement. The simulation stands still while
    /// paused (the motion in progress is frozen, not braked).
    pub fn pause(&mut self) {
        self.pause_requested = true;
        for slot in &mut self.tasks {
            if matches!(slot.parked.state, RunState::Running) {
                slot.parked.pause_requested = true;
            }
        }
    }

    /// Resumes a paused program.
    pub fn resume(&mut self) {
        self.pause_requested = false;
        if matches!(self.state, RunState::Paused) {
            self.state = RunState::Running;
        }
        for slot in &mut self.tasks {
            slot.parked.pause_requested = false;
            if matches!(slot.parked.state, RunState::Paused) {
                slot.parked.state = RunState::Running;
            }
        }
    }

    /// After a runtime error, takes the program up again where it failed: at the failing
    /// statement (`retry`, the monitor's RETRY) or after it (PROCEED). The arm stays where it
    /// braked to. False when no failed run can be taken up.
    pub fn recover(&mut self, retry: bool) -> bool {
        if !matches!(self.state, RunState::Failed(_)) || self.failed_frames.is_empty() {
            return false;
        }
        self.frames = std::mem::take(&mut self.failed_frames);
        if !retry && let Some(frame) = self.frames.last_mut() {
            frame.pc = (frame.pc + 1).min(frame.program.code.len() - 1);
        }
        self.wait = None;
        self.pause_requested = false;
        self.state = RunState::Running;
        true
    }

    /// Whether the program is paused.
    pub fn is_paused(&self) -> bool {
        matches!(self.state, RunState::Paused)
    }

    /// Whether a program is running or paused (started and not ended).
    pub fn is_active(&self) -> bool {
        matches!(self.state, RunState::Running | RunState::Paused)
    }

    /// Aborts the program: the motion in progress brakes to a stop within the robot's limits
    /// (the control periods of the stop pass now), the call stack is dropped.
    pub fn abort(&mut self) {
        let line = self.current_line().unwrap_or(0);
        self.controller.abort_motion("abort", line);
        while self.controller.is_moving() {
            self.controller.tick(line);
        }
        self.controller.take_collision();
        self.frames.clear();
        self.wait = None;
        self.state = RunState::Finished(Finish::Aborted);
        // Every other task ends too.
        for slot in &mut self.tasks {
            if matches!(slot.parked.state, RunState::Running | RunState::Paused) {
                slot.parked.frames.clear();
                slot.parked.wait = None;
                slot.parked.state = RunState::Finished(Finish::Aborted);
            }
            slot.info.cycles_left = 0;
        }
        self.scheduler.active = false;
    }

    /// Runs until the program ends, pauses or fails, or `budget` more steps have run
    /// (then `rpl::runtime::step_budget`).
    pub fn run_to_end(&mut self, host: &mut dyn Host, budget: u64) -> RunOutcome {
        let limit = self.steps.saturating_add(budget);
        loop {
            if self.steps >= limit {
                let kind = RuntimeErrorKind::StepBudget {
                    budget,
                    help: STEP_BUDGET_HELP,
                };
                let err = RuntimeError::new(kind, self.here_span());
                return RunOutcome::Error(Box::new(self.fail(err)));
            }
            match self.step(host) {
                StepOutcome::Ran { .. } | StepOutcome::Waiting { .. } => {}
                StepOutcome::Paused { line } => return RunOutcome::Paused { line },
                StepOutcome::Finished(finish) => return RunOutcome::Finished(finish),
                StepOutcome::Error(err) => return RunOutcome::Error(err),
            }
        }
    }

    /// Executes one step. See the module documentation. While several tasks run, the step is
    /// one instruction of the task the scheduler picks, or the end of a control period
    /// (`interp::tasks`).
    pub fn step(&mut self, host: &mut dyn Host) -> StepOutcome {
        if self.scheduler.active && self.immediate_base.is_none() {
            return self.schedule_step(host);
        }
        match self.step_task(host) {
            StepOutcome::Finished(finish)
                if self.immediate_base.is_none()
                    && self.start_next_cycle(self.current_task, finish) =>
            {
                StepOutcome::Ran { line: 0 }
            }
            outcome => outcome,
        }
    }

    /// One step of the current task.
    pub(crate) fn step_task(&mut self, host: &mut dyn Host) -> StepOutcome {
        match &self.state {
            RunState::Idle => return StepOutcome::Finished(Finish::End),
            RunState::Finished(finish) => return StepOutcome::Finished(*finish),
            RunState::Failed(err) => return StepOutcome::Error(err.clone()),
            RunState::Paused => {
                return StepOutcome::Paused {
                    line: self.current_line().unwrap_or(0),
                };
            }
            RunState::Running => {}
        }
        let Some(frame) = self.frames.last() else {
            self.state = RunState::Finished(Finish::End);
            return StepOutcome::Finished(Finish::End);
        };
        let program = frame.program.clone();
        let pc = frame.pc;
        let instr = &program.code[pc];
        if self.wait.is_none() && self.pause_requested {
            self.pause_requested = false;
            self.state = RunState::Paused;
            return StepOutcome::Paused { line: instr.line };
        }
        self.steps += 1;
        let result = match self.wait.take() {
            Some(wait) => self.continue_wait(wait, instr, &program, self.scheduler.after_tick),
            None => {
                if self.needs_idle_arm(instr) && self.controller.is_busy() && !self.may_blend(instr)
                {
                    // One period of the motion the statement waits for; a collision in it is
                    // taken below, at once, not when the motion has ended.
                    self.tick(instr.line);
                    Ok(Flow::Stay)
                } else if self.io.has_units() && !self.getc_ready(instr) {
                    // A GETC that waits for a byte holds its whole statement.
                    self.tick(instr.line);
                    Ok(Flow::Stay)
                } else {
                    self.execute(instr, &program, host)
                }
            }
        };
        if !self.robot_is_ours() {
            // The robot's collisions and servo faults are its owner's.
            let outcome = match result {
                Ok(flow) => self.apply(flow, instr),
                Err(err) => self.handle_error(err, instr),
            };
            return self.flush_type_pending(outcome, host);
        }
        // A queued motion that had to start from rest (after BRAKE) and could not be planned
        // there fails the program at its statement.
        let result = match self.controller.take_queued_failure() {
            Some((_, err)) => Err(RuntimeError::new(err, self.motion_span)),
            None => result,
        };
        let result = match self.controller.take_collision() {
            Some(hit) => self.collision_found(hit, result),
            None => result,
        };
        // Power lost while the arm moved (an emergency stop, DISABLE POWER) fails the
        // robot's task at its motion, like a collision.
        let result = match self.power_fault_error() {
            Some(err) => Err(err),
            None => result,
        };
        // A servo that did not settle fails the program at its motion, like a collision.
        let result = match self.controller.take_servo_fault() {
            Some(fault) => Err(RuntimeError::new(
                RuntimeErrorKind::Servo(fault),
                self.motion_span,
            )),
            None => result,
        };
        let outcome = match result {
            Ok(flow) => self.apply(flow, instr),
            Err(err) => self.handle_error(err, instr),
        };
        self.flush_type_pending(outcome, host)
    }

    /// The error of a power loss while the arm moved, at the motion's statement.
    fn power_fault_error(&mut self) -> Option<RuntimeError> {
        let fault = self.controller.take_power_fault()?;
        let kind = match fault {
            crate::sim::system::PowerFault::EStop(time) => RuntimeErrorKind::EStop {
                time: crate::interp::value::format_real(time),
            },
            crate::sim::system::PowerFault::PowerOff => RuntimeErrorKind::PowerOff,
        };
        Some(RuntimeError::new(kind, self.motion_span))
    }

    /// A run that stops shows the text a `TYPE /N` left on its line.
    fn flush_type_pending(&mut self, outcome: StepOutcome, host: &mut dyn Host) -> StepOutcome {
        if !matches!(
            outcome,
            StepOutcome::Ran { .. } | StepOutcome::Waiting { .. }
        ) && !self.type_pending.is_empty()
        {
            host.type_line(&std::mem::take(&mut self.type_pending));
        }
        outcome
    }

    pub(crate) fn here_span(&self) -> Span {
        self.frames
            .last()
            .and_then(|f| f.program.code.get(f.pc))
            .map_or(Span::at(0), |i| i.span)
    }

    /// Instructions that wait for the motion in progress (and the jaws) before acting, only in
    /// the task the robot is attached to: the V+ statements that break continuous path, and a
    /// motion that cannot blend. WAIT does not (V+: its condition is tested while the arm
    /// moves; the arm stops if the next motion does not come in time).
    fn needs_idle_arm(&self, instr: &Instr) -> bool {
        if !self.owns_robot() {
            return false;
        }
        match &instr.op {
            Op::Stmt(stmt) => {
                matches!(
                    stmt.kind,
                    StmtKind::Motion { .. }
                        | StmtKind::Break
                        | StmtKind::Delay { .. }
                        | StmtKind::Grasp { .. }
                        | StmtKind::MotionMode {
                            mode: crate::ast::MotionMode::CpOff,
                            ..
                        }
                        | StmtKind::Tool { .. }
                        | StmtKind::Base { .. }
                        | StmtKind::Stop
                        | StmtKind::Halt
                        | StmtKind::Pause
                ) || matches!(
                    &stmt.kind,
                    StmtKind::Gripper { op, .. } if matches!(op,
                        crate::ast::GripperOp::OpenI | crate::ast::GripperOp::CloseI | crate::ast::GripperOp::RelaxI)
                ) || (matches!(stmt.kind, StmtKind::Return) && self.frames.len() == 1)
                    || matches!(&stmt.kind, StmtKind::System(crate::ast::SystemStmt::Detach { lun })
                        if detaches_the_robot(lun.as_ref()))
            }
            Op::End => self.frames.len() == 1,
            _ => false,
        }
    }

    /// One control period; the trace row belongs to `line` unless a motion is in progress.
    /// While several tasks run, the task yields instead (the scheduler ticks when every task
    /// has): false then.
    pub(crate) fn tick(&mut self, line: u32) -> bool {
        if self.scheduler.active && self.immediate_base.is_none() {
            self.scheduler.yield_request = Some(line);
            return false;
        }
        self.controller.tick(line);
        self.after_controller_tick();
        true
    }

    pub(crate) fn jump_to_label(
        &self,
        program: &CompiledProgram,
        label: crate::ast::LabelRef,
    ) -> Result<Flow, RuntimeError> {
        match program.labels.get(&label.value) {
            Some(&pc) => Ok(Flow::Jump(pc)),
            None => Err(RuntimeError::new(
                RuntimeErrorKind::UndefinedLabel {
                    program: program.name.clone(),
                    label: label.value,
                },
                label.span,
            )),
        }
    }

    fn apply(&mut self, flow: Flow, instr: &Instr) -> StepOutcome {
        let line = instr.line;
        let frame = self
            .frames
            .last_mut()
            .expect("a running program has a frame");
        match flow {
            Flow::Next => frame.pc += 1,
            Flow::Jump(pc) => frame.pc = pc,
            Flow::Stay => return self.after_waiting_period(instr),
            Flow::Wait(wait) => {
                self.wait = Some(wait);
                return self.after_waiting_period(instr);
            }
            Flow::Call(callee) => {
                frame.pc += 1;
                if self.frames.len() >= self.options.max_call_depth {
                    let err = RuntimeError::new(
                        RuntimeErrorKind::RecursionDepth {
                            limit: self.options.max_call_depth,
                        },
                        instr.span,
                    );
                    self.frames.last_mut().expect("caller").pc -= 1;
                    return self.handle_error(err, instr);
                }
                self.frames.push(*callee);
            }
            Flow::Return => {
                let done = self.frames.pop().expect("frame");
                if let Some(priority) = done.saved_priority {
                    self.priority = priority;
                }
                if let Some(wait) = done.resume_wait {
                    self.wait = Some(wait);
                }
                if self.frames.is_empty() {
                    self.state = RunState::Finished(Finish::End);
                    self.detach_task_units();
                    return StepOutcome::Finished(Finish::End);
                }
            }
            Flow::Pause => {
                frame.pc += 1;
                self.state = RunState::Paused;
                return StepOutcome::Paused { line };
            }
            Flow::Stop => {
                self.frames.clear();
                self.detach_task_units();
                self.state = RunState::Finished(Finish::Stop);
                return StepOutcome::Finished(Finish::Stop);
            }
            Flow::Halt => {
                self.frames.clear();
                self.detach_task_units();
                self.state = RunState::Finished(Finish::Halt);
                return StepOutcome::Finished(Finish::Halt);
            }
        }
        // Between statements; the top frame may still be in a wait a REACT handler's RETURN
        // has just given back.
        let waiting = self.wait.is_some();
        if let Err(err) = self.check_reactions(waiting) {
            return self.handle_error(err, instr);
        }
        StepOutcome::Ran { line }
    }

    /// After a control period in which the statement `instr` waits: reactions are tested every
    /// period, so a REACT or REACTI can interrupt the wait.
    fn after_waiting_period(&mut self, instr: &Instr) -> StepOutcome {
        match self.check_reactions(true) {
            Ok(true) => StepOutcome::Ran { line: instr.line },
            Ok(false) => StepOutcome::Waiting { line: instr.line },
            Err(err) => self.handle_error(err, instr),
        }
    }

    /// The call chain of the current frame, outermost first.
    fn call_chain(&self) -> Vec<CallSite> {
        self.frames
            .iter()
            .filter_map(|f| f.called_from.clone())
            .collect()
    }

    /// Adds the place to an error.
    pub(crate) fn locate(&self, err: RuntimeError) -> RuntimeError {
        // Spans point into the module text of the program running (modules loaded together
        // each keep their own text); without a program, into the engine's first module.
        match self.frames.last() {
            Some(frame) => {
                let line = frame.program.lines.line(err.span.start);
                let source = frame.program.source.clone();
                let mut err = err.located(source, line, &frame.program.name, self.call_chain());
                err.task = self.current_task;
                err
            }
            None => {
                let line = self.lines.line(err.span.start);
                err.located(self.source.clone(), line, "", self.call_chain())
            }
        }
    }

    /// Stops the run with `err`: the arm brakes to a stop where it is, an `error` event is
    /// recorded.
    fn fail(&mut self, err: RuntimeError) -> RuntimeError {
        let err = if err.program.is_empty() {
            self.locate(err)
        } else {
            err
        };
        self.controller.abort_motion("error", err.line);
        while self.controller.is_moving() {
            self.controller.tick(err.line);
        }
        // A collision while braking is part of this failure.
        self.controller.take_collision();
        self.controller.record(
            err.line,
            EventKind::Error {
                code: err.code_str(),
                message: err.message(),
            },
        );
        self.failed_frames = std::mem::take(&mut self.frames);
        self.wait = None;
        self.state = RunState::Failed(Box::new(err.clone()));
        err
    }

    fn handle_error(&mut self, err: RuntimeError, instr: &Instr) -> StepOutcome {
        let err = self.locate(err);
        self.task_errors[self.current_task] = TaskError {
            code: err.kind.vplus_code(),
            robot: err.kind.is_robot_error(),
        };
        if let Some(depth) = self.immediate_base
            && self.frames.len() > depth
        {
            // An immediate statement (or a program it called) failed: the arm brakes, the
            // statement's frames go; the program underneath, if any, stays as it was (paused),
            // and no REACTE trap runs: the monitor reports the error.
            self.controller.abort_motion("error", err.line);
            while self.controller.is_moving() {
                self.controller.tick(err.line);
            }
            self.controller.record(
                err.line,
                EventKind::Error {
                    code: err.code_str(),
                    message: err.message(),
                },
            );
            self.frames.truncate(depth);
            self.wait = None;
            return StepOutcome::Error(Box::new(err));
        }
        if self.error_trap.is_some() && self.frames.len() >= self.options.max_call_depth {
            // A trap that fails again (and re-arms itself) nests one frame per failure: the
            // CALL depth limit ends it, as it ends any runaway recursion.
            self.error_trap = None;
            let depth = RuntimeError::new(
                RuntimeErrorKind::RecursionDepth {
                    limit: self.options.max_call_depth,
                },
                err.span,
            );
            return StepOutcome::Error(Box::new(self.fail(depth)));
        }
        if let Some(trap) = self.error_trap.take()
            && let Some(program) = self.programs.get(&trap).cloned()
        {
            // REACTE: the trap is called as if by a CALL at the failing statement; the arm
            // stops; when the trap returns, the program goes on after that statement. The trap
            // is disarmed (REACTE again to re-arm).
            self.controller.abort_motion("error", err.line);
            self.controller.record(
                err.line,
                EventKind::Error {
                    code: err.code_str(),
                    message: err.message(),
                },
            );
            self.wait = None;
            let caller = self.frames.last_mut().expect("frame");
            caller.pc += 1;
            let called_from = Some(CallSite {
                program: caller.program.name.clone(),
                line: instr.line,
            });
            self.frames.push(Frame {
                for_state: vec![(0.0, 0.0); program.for_slots],
                program,
                key: trap,
                pc: 0,
                vars: HashMap::new(),
                called_from,
                saved_priority: Some(self.priority),
                resume_wait: None,
            });
            return StepOutcome::Ran { line: instr.line };
        }
        StepOutcome::Error(Box::new(self.fail(err)))
    }

    /// Resolves a variable name (case-folded key) in the current frame, the program's LOCALs,
    /// then the globals.
    pub(crate) fn lookup(&self, key: &str) -> Option<Binding> {
        if let Some(frame) = self.frames.last() {
            if let Some(binding) = frame.vars.get(key) {
                return Some(binding.clone());
            }
            if let Some(cell) = self.locals.get(&frame.key).and_then(|t| t.get(key)) {
                return Some(Binding::Var(cell.clone()));
            }
        }
        self.globals.get(key).map(|cell| Binding::Var(cell.clone()))
    }

    /// [`Engine::lookup`], creating an undeclared name as a global (V+).
    pub(crate) fn lookup_or_create(&mut self, key: &str) -> Binding {
        if let Some(binding) = self.lookup(key) {
            return binding;
        }
        let cell: VarRef = new_var(Var::Scalar(None));
        self.globals.insert(key.to_string(), cell.clone());
        Binding::Var(cell)
    }

    /// The current tool pose (`HERE`).
    pub fn here(&self) -> Pose {
        self.controller.here()
    }
}

/// `DETACH` with no logical unit or unit 0 (the robot): V+ waits for the motion to stop first.
/// A unit given by an expression is taken to be the robot's (it is evaluated only when the
/// statement runs).
fn detaches_the_robot(lun: Option<&crate::ast::Expr>) -> bool {
    match lun.map(|e| &e.kind) {
        None => true,
        Some(crate::ast::ExprKind::Number(n)) => *n == 0.0,
        Some(_) => true,
    }
}
