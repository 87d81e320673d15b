//! What each key action does to the pendant's state (see `machine.rs`).

use crate::sim::GripCommand;

use super::action::{Action, Axis, Hand, Increment, JogBy, Mode};
use super::error::PendantError;
use super::jog::{JogRequest, RefusedJog, move_joint, start_jog};
use super::machine::{ActiveJog, CompState, ENABLE_TIMEOUT, Pendant, SPEED_NOTCHES};

impl Pendant {
    /// Carries out `action`, or says why not.
    pub(crate) fn respond(&mut self, action: Action) -> Result<(), PendantError> {
        self.activity();
        match action {
            Action::Mode { mode } => {
                self.set_mode(mode);
                Ok(())
            }
            Action::CycleMode { forward } => {
                self.set_mode(self.mode.cycled(forward));
                Ok(())
            }
            Action::ToggleEnable => self.set_enable(!self.enabled),
            Action::Enable { on } => self.set_enable(on),
            Action::Jog { axis, positive, by } => self.jog(axis, positive, by),
            Action::JogRelease => {
                if self.jog.as_ref().is_some_and(|j| j.continuous) {
                    self.brake_jog();
                }
                Ok(())
            }
            Action::Free { joint, value } => self.free(joint, value),
            Action::Speed { percent } => {
                self.set_speed(percent);
                Ok(())
            }
            Action::SpeedStep { up } => {
                let next = if up {
                    SPEED_NOTCHES
                        .iter()
                        .copied()
                        .find(|&n| n > self.speed + 1e-9)
                } else {
                    SPEED_NOTCHES
                        .iter()
                        .rev()
                        .copied()
                        .find(|&n| n < self.speed - 1e-9)
                };
                self.set_speed(next.unwrap_or(self.speed));
                Ok(())
            }
            Action::CycleIncrement => {
                self.set_increment(self.increment.cycled());
                Ok(())
            }
            Action::Increment { increment } => {
                self.set_increment(increment);
                Ok(())
            }
            Action::Record { name } => self.record(name.as_deref()),
            Action::Hand { hand } => self.hand_action(hand),
            Action::EStop => {
                self.emergency_stop();
                Ok(())
            }
            Action::Reset => {
                self.reset();
                Ok(())
            }
            Action::Step => self.comp_step(),
            Action::Run => self.comp_run(),
            Action::Hold => self.comp_hold(),
        }
    }

    fn set_mode(&mut self, mode: Mode) {
        if mode == self.mode {
            return;
        }
        if self.mode == Mode::Comp && self.engine.is_active() {
            self.abort_program("left COMP mode");
        }
        self.brake_jog();
        self.mode = mode;
        self.say(format!("mode {}", mode.label()));
    }

    fn set_enable(&mut self, on: bool) -> Result<(), PendantError> {
        if on == self.enabled {
            return Ok(());
        }
        if on {
            if self.estop {
                return Err(PendantError::EStopped);
            }
            self.enabled = true;
            self.say(format!(
                "enable on (off after {ENABLE_TIMEOUT} s without a key)"
            ));
        } else {
            self.enabled = false;
            self.brake_jog();
            if matches!(self.comp, CompState::Running | CompState::Stepping { .. }) {
                self.hold_program();
                self.say("enable off: program held");
            } else {
                self.say("enable off");
            }
        }
        Ok(())
    }

    /// No motion without enable and power.
    fn motion_allowed(&self) -> Result<(), PendantError> {
        if self.estop {
            return Err(PendantError::EStopped);
        }
        if !self.enabled {
            return Err(PendantError::NotEnabled {
                timeout: ENABLE_TIMEOUT,
            });
        }
        Ok(())
    }

    fn set_speed(&mut self, percent: f64) {
        let percent = if percent.is_finite() {
            percent.clamp(1.0, 100.0)
        } else {
            self.speed
        };
        self.speed = percent;
        // A program's motions follow the override at once (the monitor speed); a manual jog
        // keeps the speed it was planned with (raising the monitor speed would speed it past
        // the manual cap) and the next jog takes the new one.
        if self.mode == Mode::Comp {
            self.engine.set_monitor_speed(percent);
        }
        self.say(format!(
            "speed {percent} %",
            percent = crate::numtext::Num(percent)
        ));
    }

    fn set_increment(&mut self, increment: Increment) {
        self.increment = increment;
        self.say(match increment {
            Increment::Continuous => "jog continuous (while the key repeats)".to_string(),
            Increment::Step(step) => {
                format!("jog by steps of {step}", step = crate::numtext::Num(step))
            }
        });
    }

    fn jog(&mut self, axis: Axis, positive: bool, by: JogBy) -> Result<(), PendantError> {
        self.motion_allowed()?;
        match (self.mode, axis) {
            (Mode::Comp, _) => {
                return Err(PendantError::WrongMode {
                    what: "jog keys move nothing".into(),
                    mode: "COMP",
                    help: "COMP mode runs the program (STEP, RUN, HOLD); select JOINT, WORLD, TOOL or FREE to jog".into(),
                });
            }
            (Mode::World | Mode::Tool, Axis::Joint(j)) => {
                return Err(PendantError::WrongMode {
                    what: format!("joint {} cannot be jogged", j + 1),
                    mode: self.mode.label(),
                    help: "joints are jogged in JOINT (or FREE) mode; WORLD and TOOL jog x, y, z, rx, ry, rz".into(),
                });
            }
            _ => {}
        }
        if let Axis::Joint(j) = axis {
            let count = self.controller().robot().dof();
            if j >= count {
                return Err(PendantError::NoSuchJoint {
                    joint: j + 1,
                    count,
                });
            }
        }
        let continuous = match by {
            JogBy::Hold => true,
            JogBy::Distance(_) => false,
            JogBy::Increment => self.increment == Increment::Continuous,
        };
        if let Some(jog) = &mut self.jog {
            if continuous
                && jog.continuous
                && !jog.braking
                && jog.axis == axis
                && jog.positive == positive
            {
                jog.last_key = self.now;
                return Ok(());
            }
            // Another key while jogging: the jog brakes; the new key's repeats start its jog
            // once the arm is at rest.
            if jog.continuous {
                self.brake_jog();
            }
            return Ok(());
        }
        if self.controller().is_busy() {
            return Err(PendantError::Busy);
        }
        let distance = match by {
            JogBy::Distance(d) => Some(d.abs()),
            JogBy::Hold => None,
            JogBy::Increment => match self.increment {
                Increment::Continuous => None,
                Increment::Step(step) => Some(step),
            },
        };
        let request = JogRequest {
            mode: self.mode,
            axis,
            positive,
            distance,
            speed: self.speed,
        };
        // The same request from the same state is refused again without planning it again.
        if let Some(refused) = &self.refused_jog
            && refused.is_same(&request, self.engine.controller())
        {
            return Err(refused.error.clone());
        }
        let reason = match start_jog(self.engine.controller_mut(), &request) {
            Ok(reason) => {
                self.refused_jog = None;
                reason
            }
            Err(error) => {
                self.refused_jog = Some(RefusedJog::new(
                    request,
                    self.engine.controller(),
                    error.clone(),
                ));
                return Err(error);
            }
        };
        self.jog = Some(ActiveJog {
            axis,
            positive,
            continuous,
            last_key: self.now,
            braking: false,
            reason,
        });
        Ok(())
    }

    fn free(&mut self, joint: usize, value: f64) -> Result<(), PendantError> {
        self.motion_allowed()?;
        if self.mode != Mode::Free {
            return Err(PendantError::WrongMode {
                what: "a joint value cannot be typed".into(),
                mode: self.mode.label(),
                help: "select FREE mode to move a joint to a typed value".into(),
            });
        }
        if self.jog.is_some() || self.controller().is_busy() {
            return Err(PendantError::Busy);
        }
        let reason = move_joint(
            self.engine.controller_mut(),
            joint,
            value,
            self.speed,
            false,
        )?;
        self.jog = Some(ActiveJog {
            axis: Axis::Joint(joint),
            positive: true,
            continuous: false,
            last_key: self.now,
            braking: false,
            reason,
        });
        Ok(())
    }

    fn hand_action(&mut self, hand: Hand) -> Result<(), PendantError> {
        self.motion_allowed()?;
        if self.engine.is_active() {
            return Err(PendantError::WrongMode {
                what: "the jaws are the program's".into(),
                mode: self.mode.label(),
                help: "the program being run opens and closes the jaws; let it end, or leave COMP mode".into(),
            });
        }
        if self.jog.is_some() || self.controller().is_moving() {
            return Err(PendantError::Busy);
        }
        let width = match hand {
            Hand::Open => self.controller().gripper().options().max_opening,
            Hand::Close => 0.0,
        };
        self.engine
            .controller_mut()
            .grip_now(GripCommand::To(width), 0);
        self.hand = hand;
        Ok(())
    }

    fn emergency_stop(&mut self) {
        self.estop = true;
        self.power = false;
        self.enabled = false;
        let line = self.engine.current_line().unwrap_or(0);
        self.engine.controller_mut().abort_motion("estop", line);
        if let Some(jog) = &mut self.jog {
            jog.braking = true;
        }
        if self.engine.is_active() {
            // The arm brakes over the next periods; the program is aborted at rest.
            self.comp = CompState::Held { motion: false };
            self.abort_when_stopped = true;
        }
        self.say("E-STOP: the arm brakes, power off");
    }

    fn reset(&mut self) {
        if !self.estop {
            self.say("nothing to reset");
            return;
        }
        self.estop = false;
        self.power = true;
        self.say("E-STOP reset: power on (enable to move)");
    }

    /// Aborts the running or held program (the arm brakes now).
    pub(crate) fn abort_program(&mut self, why: &str) {
        self.engine.abort();
        self.comp = CompState::Idle;
        self.say(format!("program aborted: {why}"));
    }
}
