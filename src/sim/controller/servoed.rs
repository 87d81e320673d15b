//! The controller's side of the joint servo (`sim::servo`): choosing it, reading the measured
//! joints, and the settling of a motion at its target.

use super::Controller;
use super::SettleMode;
use crate::sim::servo::{FINE_TOLERANCE, SETTLE_TIMEOUT, Servo, ServoError, ServoMode};
use crate::trajectory::Trajectory;

/// A motion's reference has ended; the joints are settling.
#[derive(Debug, Clone, Copy)]
pub(super) struct Settling {
    pub(super) line: u32,
    pub(super) periods: u64,
    /// The tolerance of the motion that ended (FINE/COARSE), deg or mm.
    pub(super) tolerance: f64,
}

impl Controller {
    /// Chooses how the joints follow the reference (before a run; the ideal servo by
    /// default). `Pid` builds the robot's joint servos at rest at the current joints; fails
    /// when a joint's loop is unstable at the control period.
    pub fn set_servo(&mut self, mode: ServoMode) -> Result<(), ServoError> {
        self.settling = None;
        match mode {
            ServoMode::Ideal => {
                self.servo = None;
            }
            ServoMode::Pid => {
                self.servo = Some(Servo::new(&self.robot, self.dt(), &self.joints)?);
            }
        }
        Ok(())
    }

    /// The joint servos, when servoed.
    pub fn servo(&self) -> Option<&Servo> {
        self.servo.as_ref()
    }

    /// The joint servos, to change (tests: disturbances, feedforward).
    pub fn servo_mut(&mut self) -> Option<&mut Servo> {
        self.servo.as_mut()
    }

    /// The joints as the encoders read them: the reference under the ideal servo.
    pub fn measured_joints(&self) -> &[f64] {
        match &self.servo {
            Some(servo) => servo.measured(),
            None => &self.joints,
        }
    }

    /// The first servo failure of the run (a motion that did not settle), taken.
    pub fn take_servo_fault(&mut self) -> Option<ServoError> {
        self.servo_fault.take()
    }

    /// A motion starts: the servo's first period tracks the trajectory's t = 0 state (its
    /// acceleration, fed forward), not the at-rest hold, so the joints leave with the plan.
    pub(super) fn servo_motion_start(&mut self, trajectory: &Trajectory) {
        if let Some(servo) = &mut self.servo {
            let start = trajectory.sample_at(0.0);
            servo.set_reference_rates(&start.qd, &start.qdd);
        }
    }

    /// One servo period (after the reference of the period is applied): the joints move; a
    /// motion whose reference `ended` waits until they settle. Returns whether the motion in
    /// progress ends this period.
    pub(super) fn servo_period(&mut self, ended: bool) -> bool {
        let Some(servo) = &mut self.servo else {
            return ended;
        };
        servo.step();
        if let Some(joint) = servo.measured().iter().position(|q| !q.is_finite()) {
            // Nothing sensible follows from a non-number: fail the motion now, and hold the
            // arm at the plan so that the state stays finite.
            self.servo_fault
                .get_or_insert(ServoError::Diverged { joint: joint + 1 });
            servo.reset(&self.joints);
            self.settling = None;
            return true;
        }
        // The motion's own FINE/COARSE and NULL/NONULL (taken when it started).
        let settle = match (&self.settling, &self.active) {
            (Some(settling), _) => SettleMode {
                fine: true,
                percent: 100.0 * settling.tolerance / FINE_TOLERANCE,
                null: true,
            },
            (None, Some(active)) => active.end.settle,
            (None, None) => SettleMode {
                fine: true,
                percent: 100.0,
                null: true,
            },
        };
        let tolerance = settle.tolerance();
        let settled = servo.settled(tolerance);
        let worst = servo.worst(tolerance);
        if ended && !settled && settle.null {
            let line = self.motion_line().unwrap_or(0);
            self.settling = Some(Settling {
                line,
                periods: 0,
                tolerance,
            });
            return true;
        }
        if let Some(settling) = &mut self.settling {
            settling.periods += 1;
            if settled {
                self.settling = None;
            } else if settling.periods as f64 * self.options.plan.dt >= SETTLE_TIMEOUT {
                self.settling = None;
                let (joint, error, tolerance) = worst;
                let fault = ServoError::NotSettled {
                    joint,
                    error,
                    tolerance,
                    timeout: SETTLE_TIMEOUT,
                };
                // The engine takes the fault and fails the program at the motion's span
                // (which records the `error` event).
                self.servo_fault.get_or_insert(fault);
            }
        }
        ended
    }
}
