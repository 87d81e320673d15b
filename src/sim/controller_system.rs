//! The controller's side of the system state (`sim::system`): robot power, calibration and
//! the emergency stop, the cell file's scripted controller events, and what STATE() reads
//! about the motion. A power loss while the arm moves brakes it and leaves a fault for the
//! interpreter, which fails the robot's task at its motion (as it does for a collision).

use super::Controller;
use crate::cell::{ControllerEvent, ControllerEventKind, ControllerStart};
use crate::sim::EventKind;
use crate::sim::system::{PowerFault, SystemState};

/// Where the last motion is, for STATE(2) (V+ Language Reference Guide, STATE).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MotionPhase {
    /// No motion has been started.
    #[default]
    None,
    /// A motion is in progress.
    Moving,
    /// The last motion ended at its planned location.
    AtTarget,
    /// Braking or stopped after REACTI, BRAKE or a guard.
    Braked,
    /// Braking or stopped after an emergency stop, a power loss or an abort.
    Halted,
}

impl Controller {
    /// The switches, parameters, power, calibration and emergency stop.
    pub fn system(&self) -> &SystemState {
        &self.system
    }

    /// The switches and parameters, to set (power through [`Controller::set_power`]).
    pub fn system_mut(&mut self) -> &mut SystemState {
        &mut self.system
    }

    /// Turns robot power on or off. Off while the arm moves brakes it (a `stop` event) and
    /// leaves a fault for the robot's task. On is refused (false) while the emergency stop
    /// is pressed.
    pub fn set_power(&mut self, on: bool, line: u32) -> bool {
        if on && self.system.estop {
            return false;
        }
        let was = self.system.power();
        self.system.set_switch("POWER", None, on);
        if was && !on {
            self.power_lost(PowerFault::PowerOff, "power", line);
        }
        true
    }

    /// The emergency stop: power goes off until it is released.
    pub fn emergency_stop(&mut self, line: u32) {
        self.system.estop = true;
        self.system.set_switch("POWER", None, false);
        self.power_lost(PowerFault::EStop(self.time()), "estop", line);
    }

    fn power_lost(&mut self, fault: PowerFault, reason: &str, line: u32) {
        if self.is_moving() {
            self.abort_motion(reason, line);
            self.motion_phase = MotionPhase::Halted;
            self.power_fault.get_or_insert(fault);
        }
    }

    /// The power loss of a motion, if the interpreter has not taken it yet.
    pub fn take_power_fault(&mut self) -> Option<PowerFault> {
        self.power_fault.take()
    }

    /// The state a cell file gives the controller, and its scripted controller events.
    pub fn set_controller_start(
        &mut self,
        start: ControllerStart,
        mut events: Vec<ControllerEvent>,
    ) {
        self.system.set_switch("POWER", None, start.power);
        self.system.set_calibrated(start.calibrated);
        // A stable sort keeps the file's order for events at the same time.
        events.sort_by(|a, b| a.t.total_cmp(&b.t));
        self.controller_script = events;
        self.controller_applied = 0;
    }

    /// Applies the scripted controller events due by now (called once per period).
    pub(super) fn apply_controller_events(&mut self, line: u32) {
        let now = self.time() + 0.5 * self.dt();
        while let Some(event) = self.controller_script.get(self.controller_applied).copied() {
            if event.t >= now {
                break;
            }
            self.controller_applied += 1;
            let word = event.kind.word();
            self.record(
                line,
                EventKind::Stop {
                    reason: format!("controller: {word}"),
                },
            );
            match event.kind {
                ControllerEventKind::EStop => self.emergency_stop(line),
                ControllerEventKind::EStopRelease => self.system.estop = false,
                ControllerEventKind::PowerOff => {
                    self.set_power(false, line);
                }
                ControllerEventKind::PowerOn => {
                    self.set_power(true, line);
                }
            }
        }
    }

    /// Whether scripted controller events are still to come.
    pub(super) fn controller_events_pending(&self) -> bool {
        self.controller_applied < self.controller_script.len()
    }

    /// STATE(2): 0 no motion yet, 1 moving, 2 stopped at its planned location, 5/6 braking or
    /// stopped after REACTI, BRAKE (or a guard), 7/8 braking or stopped after an emergency stop,
    /// a power loss or an abort.
    pub fn motion_state(&self) -> i32 {
        let moving = self.is_moving();
        match self.motion_phase {
            MotionPhase::None => 0,
            MotionPhase::Moving => {
                if moving {
                    1
                } else {
                    2
                }
            }
            MotionPhase::AtTarget => 2,
            MotionPhase::Braked => {
                if moving {
                    5
                } else {
                    6
                }
            }
            MotionPhase::Halted => {
                if moving {
                    7
                } else {
                    8
                }
            }
        }
    }

    /// STATE(9) and STATE(10): the time left of the motion in progress (s) and the percentage
    /// done (0 and 100 without one).
    pub fn motion_progress(&self) -> (f64, f64) {
        match &self.active {
            Some(active) => {
                let duration = active.trajectory.duration();
                let left = (duration - active.elapsed).max(0.0);
                let done = if duration > 0.0 {
                    100.0 * active.elapsed / duration
                } else {
                    100.0
                };
                (left, done)
            }
            None => (0.0, 100.0),
        }
    }
}
