//! EXECUTE, XSTEP, SSTEP, PROCEED, RETRY, ABORT, PANIC, and the driving of a running program.

use crate::interp::{Finish, Host, StepOutcome, Value};
use crate::monitor::command::Command;
use crate::monitor::{MonitorError, Output, RunState, STEP_BUDGET, Session, bad};

/// Statements one [`Session::advance`] runs at most.
const STEPS_PER_ADVANCE: u64 = 100_000;

/// How far [`Session::drive`] may go.
#[derive(Debug, Clone, Copy)]
enum Limit {
    /// At most this many control periods of simulated time.
    Periods(u64),
    /// Until the program stops (with the step budget).
    ToStop,
    /// One statement (XSTEP), or one statement of the current program (SSTEP: over CALLs).
    Statement { over_calls: bool },
}

impl Session {
    /// Advances the executing program by at most `periods` control periods of simulated time
    /// (statements that wait for nothing take none). Returns its TYPE output and what ended it.
    pub fn advance(&mut self, periods: u64) -> Output {
        let mut out = Output::default();
        if self.run == RunState::Executing {
            self.drive(Limit::Periods(periods), &mut out);
        }
        out
    }

    /// Runs the executing program until it ends, pauses or fails.
    pub fn run_until_stopped(&mut self) -> Output {
        let mut out = Output::default();
        if self.run == RunState::Executing {
            self.drive(Limit::ToStop, &mut out);
        }
        out
    }

    /// `EXECUTE prog[(args)] [, cycles]`.
    pub(crate) fn execute(&mut self, args: &str, out: &mut Output) {
        if self.run == RunState::Executing {
            self.error(out, &MonitorError::Busy { command: "EXECUTE" });
            return;
        }
        let (call, cycles) = split_top_level(args);
        let cycles = match cycles {
            None => 1,
            Some(text) => match self.eval_text(text.trim()) {
                Ok(Value::Real(n)) if n.fract() == 0.0 && (n >= 1.0 || n == -1.0) => n as i64,
                Ok(other) => {
                    let err = bad(
                        Command::Execute,
                        format!("cycles must be a whole number from 1 up, or -1, not {other}"),
                    );
                    self.error(out, &err);
                    return;
                }
                Err(diagnostics) => {
                    out.append(diagnostics);
                    return;
                }
            },
        };
        if self.start_call(call, Command::Execute, out) {
            self.cycles_left = if cycles < 0 { -1 } else { cycles - 1 };
            self.run = RunState::Executing;
        }
    }

    /// Parses `prog[(args)]`, evaluates the arguments and starts the program (the last one
    /// started when `call` is empty). False (with the error in `out`) when it cannot start.
    fn start_call(&mut self, call: &str, command: Command, out: &mut Output) -> bool {
        let call = call.trim();
        let (name, arg_text) = match call.find('(') {
            Some(open) => {
                let Some(close) = call.rfind(')').filter(|&c| c > open) else {
                    self.error(out, &bad(command, "missing `)` after the arguments"));
                    return false;
                };
                if !call[close + 1..].trim().is_empty() {
                    self.error(out, &bad(command, "text after the arguments"));
                    return false;
                }
                (call[..open].trim(), Some(&call[open + 1..close]))
            }
            None => (call, None),
        };
        let (name, args) = if name.is_empty() {
            match &self.started {
                Some((name, args)) if arg_text.is_none() => (name.clone(), args.clone()),
                _ => {
                    self.error(out, &bad(command, "which program?"));
                    return false;
                }
            }
        } else {
            let mut args = Vec::new();
            for arg in arg_text.map(split_arguments).unwrap_or_default() {
                match self.eval_text(arg) {
                    Ok(value) => args.push(value),
                    Err(diagnostics) => {
                        out.append(diagnostics);
                        return false;
                    }
                }
            }
            (name.to_ascii_lowercase(), args)
        };
        if !self.programs.iter().any(|p| p.key == name) {
            self.error(out, &MonitorError::UndefinedProgram { name });
            return false;
        }
        if let Err(err) = self.engine.start(Some(&name), args.clone()) {
            self.error(out, &err);
            return false;
        }
        self.dry_start = self
            .dry_run()
            .then(|| self.engine.controller().joints().to_vec());
        self.started = Some((name, args));
        true
    }

    /// `XSTEP [prog]` / `SSTEP [prog]`.
    pub(crate) fn step_command(&mut self, args: &str, over_calls: bool, out: &mut Output) {
        let command = if over_calls {
            Command::Sstep
        } else {
            Command::Xstep
        };
        match self.run {
            RunState::Executing => {
                let word = if over_calls { "SSTEP" } else { "XSTEP" };
                self.error(out, &MonitorError::Busy { command: word });
                return;
            }
            _ if !args.is_empty() || self.run == RunState::Idle => {
                if args.is_empty() {
                    self.error(out, &bad(command, "no program is stopped: which program?"));
                    return;
                }
                if !self.start_call(args, command, out) {
                    return;
                }
                self.cycles_left = 0;
                // Stopped before its first statement.
                self.engine.pause();
                let mut host = std::mem::take(&mut self.host);
                let outcome = self.engine.step(&mut host as &mut dyn Host);
                self.host = host;
                self.after_step_outcome(outcome, out);
                return;
            }
            RunState::Failed => {
                self.engine.recover(true);
            }
            RunState::Paused => self.engine.resume(),
            RunState::Idle => unreachable!("handled above"),
        }
        self.run = RunState::Executing;
        self.drive(Limit::Statement { over_calls }, out);
    }

    /// PROCEED (`retry` false) and RETRY.
    pub(crate) fn proceed(&mut self, retry: bool, out: &mut Output) {
        let command = if retry { "RETRY" } else { "PROCEED" };
        match self.run {
            RunState::Paused => self.engine.resume(),
            RunState::Failed => {
                self.engine.recover(retry);
            }
            RunState::Executing => {
                self.error(out, &MonitorError::Busy { command });
                return;
            }
            RunState::Idle => {
                self.error(out, &MonitorError::NothingToContinue { command });
                return;
            }
        }
        self.run = RunState::Executing;
    }

    /// ABORT: the program ends; the arm brakes to a stop.
    pub(crate) fn abort(&mut self, out: &mut Output) {
        if self.run == RunState::Idle {
            return;
        }
        let line = self.engine.current_line();
        self.engine.abort();
        self.finish_run();
        match line {
            Some(line) => out.line(format!("Program aborted at {}", self.describe_line(line))),
            None => out.line("Program aborted"),
        }
    }

    /// PANIC: the arm brakes at once; the program stops before its next statement (PROCEED
    /// goes on from there).
    pub(crate) fn panic(&mut self, out: &mut Output) {
        let line = self.engine.current_line().unwrap_or(0);
        self.engine.controller_mut().abort_motion("panic", line);
        while self.engine.controller().is_moving() {
            self.engine.controller_mut().tick(line);
        }
        if self.run == RunState::Executing {
            // It stops before its next statement; the next advance reports where.
            self.engine.pause();
        }
        out.line("PANIC: the arm is stopped");
    }

    /// Runs the engine within `limit`, reporting how the run stopped.
    fn drive(&mut self, limit: Limit, out: &mut Output) {
        let start_ticks = self.engine.controller().ticks();
        let start_depth = self.engine.call_depth();
        let mut steps = 0u64;
        let mut host = std::mem::take(&mut self.host);
        loop {
            if let Limit::Periods(n) = limit
                && self.engine.controller().ticks() - start_ticks >= n
            {
                break;
            }
            steps += 1;
            // An advance returns after a bounded number of statements even when they take no
            // simulated time, so the monitor stays responsive.
            if matches!(limit, Limit::Periods(_)) && steps > STEPS_PER_ADVANCE {
                break;
            }
            if steps > STEP_BUDGET {
                let line = self.engine.current_line().unwrap_or(0);
                self.engine.pause();
                self.engine.step(&mut host as &mut dyn Host);
                self.run = RunState::Paused;
                out.line(format!(
                    "Program stopped after {STEP_BUDGET} steps at {}",
                    self.describe_line(line)
                ));
                break;
            }
            // The output so far goes into the host for the step: a terminal PROMPT shows it
            // (and takes it) before its question.
            host.pending = std::mem::take(&mut out.text);
            let outcome = self.engine.step(&mut host as &mut dyn Host);
            out.text = std::mem::take(&mut host.pending);
            for text in host.lines.drain(..) {
                out.line(text);
            }
            if !self.power() && self.engine.controller().is_moving() {
                let controller = self.engine.controller();
                let line = controller
                    .motion_line()
                    .or(self.engine.current_line())
                    .unwrap_or(0);
                self.engine.abort();
                self.finish_run();
                self.error(out, &MonitorError::PowerOff);
                out.line(format!("Program aborted at {}", self.describe_line(line)));
                break;
            }
            let ran = matches!(outcome, StepOutcome::Ran { .. });
            let stopped = !matches!(
                outcome,
                StepOutcome::Ran { .. } | StepOutcome::Waiting { .. }
            );
            if stopped {
                self.host = host;
                self.after_step_outcome(outcome, out);
                host = std::mem::take(&mut self.host);
                if self.run != RunState::Executing {
                    break;
                }
                continue;
            }
            if let Limit::Statement { over_calls } = limit
                && ran
                && (!over_calls || self.engine.call_depth() <= start_depth)
            {
                // A stepped motion statement completes its motion before the program stops
                // (the pause would freeze it half-way).
                let line = self.engine.current_line().unwrap_or(0);
                while self.engine.controller().is_busy() {
                    self.engine.controller_mut().tick(line);
                }
                self.engine.pause();
                let outcome = self.engine.step(&mut host as &mut dyn Host);
                self.host = host;
                self.after_step_outcome(outcome, out);
                return;
            }
        }
        self.host = host;
    }

    /// Reports a step that did not just run or wait, and sets the monitor's state.
    fn after_step_outcome(&mut self, outcome: StepOutcome, out: &mut Output) {
        match outcome {
            StepOutcome::Ran { .. } | StepOutcome::Waiting { .. } => {}
            StepOutcome::Paused { line } => {
                self.run = RunState::Paused;
                // Show the statement it will go on with (after a PAUSE, the next one).
                let line = self.engine.current_line().unwrap_or(line);
                out.line(format!("({})", self.describe_line(line)));
            }
            StepOutcome::Finished(finish) => {
                let name = self
                    .started
                    .as_ref()
                    .map(|s| s.0.clone())
                    .unwrap_or_default();
                if finish == Finish::End && self.cycles_left != 0 {
                    if self.cycles_left > 0 {
                        self.cycles_left -= 1;
                    }
                    let args = self
                        .started
                        .as_ref()
                        .map(|s| s.1.clone())
                        .unwrap_or_default();
                    if let Err(err) = self.engine.start(Some(&name), args) {
                        self.error(out, &err);
                        self.finish_run();
                    }
                    return;
                }
                self.finish_run();
                out.line(match finish {
                    Finish::End => format!("Program completed: {name}"),
                    Finish::Stop => format!("Program stopped (STOP): {name}"),
                    Finish::Halt => format!("Program halted (HALT): {name}"),
                    Finish::Aborted => format!("Program aborted: {name}"),
                });
            }
            StepOutcome::Error(err) => {
                self.error(out, err.as_ref());
                self.run = RunState::Failed;
                out.line(format!(
                    "Program stopped by an error at {} (RETRY, PROCEED or ABORT)",
                    self.describe_line(err.line)
                ));
            }
        }
    }

    /// The run is over: back to idle; under DRY.RUN the arm goes back where it started.
    pub(crate) fn finish_run(&mut self) {
        self.run = RunState::Idle;
        self.cycles_left = 0;
        if let Some(joints) = self.dry_start.take() {
            self.engine.controller_mut().set_joints(joints);
        }
    }
}

/// Splits `a(b, c), d` at its first top-level comma: (`a(b, c)`, Some(` d`)).
fn split_top_level(text: &str) -> (&str, Option<&str>) {
    let mut depth = 0i32;
    let mut quoted = false;
    for (i, c) in text.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '(' | '[' if !quoted => depth += 1,
            ')' | ']' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => return (&text[..i], Some(&text[i + 1..])),
            _ => {}
        }
    }
    (text, None)
}

/// Splits an argument list at its top-level commas.
fn split_arguments(text: &str) -> Vec<&str> {
    let mut parts = Vec::new();
    let mut rest = text;
    if rest.trim().is_empty() {
        return parts;
    }
    loop {
        let (head, tail) = split_top_level(rest);
        parts.push(head.trim());
        match tail {
            Some(tail) => rest = tail,
            None => return parts,
        }
    }
}
