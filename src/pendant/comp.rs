//! COMP mode: the taught program under program control, through the engine's step API.
//!
//! - STEP runs the next statement (`Engine::step` until one has run), then lets the motion it
//!   started finish (the controller's periods, the arm moving on screen), then holds: the
//!   monitor's XSTEP. The first STEP starts the program.
//! - RUN starts the program (or takes a held one up again) and steps the engine every period;
//!   its motions run at the speed override as the monitor speed.
//! - HOLD stops stepping the engine: the program and its motion stand still where they are
//!   (the engine's pause semantics); RUN or STEP goes on from there.
//! - The program's TYPE output goes to the message line; a runtime error ends the run and is
//!   reported with its `rpl::runtime::*` code.

use crate::interp::{Finish, StepOutcome};

use super::action::Mode;
use super::error::{PendantError, Refusal};
use super::machine::{CompState, Pendant};

impl Pendant {
    fn comp_mode(&self, what: &str) -> Result<(), PendantError> {
        if self.mode != Mode::Comp {
            return Err(PendantError::WrongMode {
                what: format!("{what} runs no program"),
                mode: self.mode.label(),
                help: "select COMP mode to STEP, RUN or HOLD the program".into(),
            });
        }
        if self.estop {
            return Err(PendantError::EStopped);
        }
        Ok(())
    }

    fn program_may_move(&self) -> Result<(), PendantError> {
        if !self.enabled {
            return Err(PendantError::NotEnabled {
                timeout: super::machine::ENABLE_TIMEOUT,
            });
        }
        Ok(())
    }

    /// Starts the taught program from its first line.
    fn start_program(&mut self) -> Result<(), PendantError> {
        if self.teaching.taught_is_empty() {
            return Err(PendantError::EmptyProgram {
                program: self.teaching.program_key().to_string(),
            });
        }
        if self.jog.is_some() || self.controller().is_busy() {
            return Err(PendantError::Busy);
        }
        self.engine.set_monitor_speed(self.speed);
        let key = self.teaching.program_key().to_string();
        if let Err(err) = self.engine.start(Some(&key), Vec::new()) {
            self.refuse_with(Refusal::of(&err));
            return Ok(());
        }
        self.say(format!("program {key} started"));
        Ok(())
    }

    pub(crate) fn comp_step(&mut self) -> Result<(), PendantError> {
        self.comp_mode("STEP")?;
        self.program_may_move()?;
        match self.comp {
            CompState::Idle => {
                self.start_program()?;
                if self.engine.is_active() {
                    self.comp = CompState::Stepping { motion: false };
                }
            }
            CompState::Held { motion } => self.comp = CompState::Stepping { motion },
            CompState::Running | CompState::Stepping { .. } => return Err(PendantError::Busy),
        }
        Ok(())
    }

    pub(crate) fn comp_run(&mut self) -> Result<(), PendantError> {
        self.comp_mode("RUN")?;
        self.program_may_move()?;
        match self.comp {
            CompState::Idle => {
                self.start_program()?;
                if self.engine.is_active() {
                    self.comp = CompState::Running;
                }
            }
            CompState::Held { .. } => {
                self.comp = CompState::Running;
                self.say("program running");
            }
            CompState::Running => {}
            CompState::Stepping { .. } => self.comp = CompState::Running,
        }
        Ok(())
    }

    pub(crate) fn comp_hold(&mut self) -> Result<(), PendantError> {
        if self.mode != Mode::Comp {
            return Err(PendantError::WrongMode {
                what: "HOLD holds no program".into(),
                mode: self.mode.label(),
                help: "HOLD is for a program run in COMP mode".into(),
            });
        }
        if matches!(self.comp, CompState::Running | CompState::Stepping { .. }) {
            self.hold_program();
            let line = self.engine.current_line().unwrap_or(0);
            self.say(format!("program held at line {line}"));
        }
        Ok(())
    }

    /// Stops stepping the program where it is.
    pub(crate) fn hold_program(&mut self) {
        self.comp = match self.comp {
            CompState::Stepping { motion } => CompState::Held { motion },
            CompState::Running => CompState::Held { motion: false },
            other => other,
        };
    }

    /// One control period of the program.
    pub(crate) fn comp_period(&mut self) {
        match self.comp {
            CompState::Stepping { motion: true } => self.finish_stepped_motion(),
            CompState::Stepping { motion: false } | CompState::Running => {
                let stepping = self.comp != CompState::Running;
                for _ in 0..STATEMENTS_PER_PERIOD {
                    let outcome = self.engine.step(&mut self.host);
                    match outcome {
                        StepOutcome::Ran { line } if stepping => {
                            self.comp = CompState::Stepping { motion: true };
                            if !self.controller().is_busy() {
                                self.step_done(line);
                            } else {
                                self.stepped_line = line;
                            }
                            break;
                        }
                        StepOutcome::Ran { .. } => {}
                        StepOutcome::Waiting { .. } => break,
                        other => {
                            self.program_stopped(other);
                            break;
                        }
                    }
                }
            }
            _ => {}
        }
        self.take_type_output();
    }

    /// STEP is over: the program is held before its next line.
    fn step_done(&mut self, stepped: u32) {
        self.comp = CompState::Held { motion: false };
        match self.engine.current_line() {
            Some(next) if self.engine.is_active() => {
                self.say(format!("stepped line {stepped}; held at line {next}"));
            }
            _ => self.say(format!("stepped line {stepped}")),
        }
    }

    /// A stepped statement's motion: one period, then hold when it is over.
    fn finish_stepped_motion(&mut self) {
        if !self.controller().is_busy() {
            self.step_done(self.stepped_line);
            return;
        }
        let line = self.engine.current_line().unwrap_or(0);
        self.engine.controller_mut().tick(line);
        if let Some(hit) = self.controller().world().collision().cloned() {
            // The program would fail here: it is aborted and the collision reported.
            self.engine.abort();
            self.comp = CompState::Idle;
            self.refuse(&PendantError::Collision {
                object: hit.object,
                depth: hit.depth,
            });
            return;
        }
        if !self.controller().is_busy() {
            self.step_done(self.stepped_line);
        }
    }

    fn program_stopped(&mut self, outcome: StepOutcome) {
        let name = self.teaching.program_key().to_string();
        self.comp = CompState::Idle;
        match outcome {
            StepOutcome::Paused { line } => {
                self.comp = CompState::Held { motion: false };
                self.say(format!("program paused at line {line}"));
            }
            StepOutcome::Finished(finish) => self.say(match finish {
                Finish::End => format!("program {name} completed"),
                Finish::Stop => format!("program {name} stopped (STOP)"),
                Finish::Halt => format!("program {name} halted (HALT)"),
                Finish::Aborted => format!("program {name} aborted"),
            }),
            StepOutcome::Error(err) => {
                let mut refusal = Refusal::of(err.as_ref());
                refusal.message = format!("line {}: {}", err.line, refusal.message);
                self.refuse_with(refusal);
            }
            StepOutcome::Ran { .. } | StepOutcome::Waiting { .. } => {}
        }
    }

    fn take_type_output(&mut self) {
        let lines: Vec<String> = self.host.lines.drain(..).collect();
        for line in lines {
            self.say(format!("TYPE {line}"));
        }
    }
}

/// How many statements one control period of a running program may execute (statements that
/// do not wait take no simulated time; this keeps a loop of them from freezing the pendant).
const STATEMENTS_PER_PERIOD: usize = 100_000;
