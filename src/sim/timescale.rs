//! The trajectory clock of the motion in progress, so that a monitor SPEED change acts on it
//! (V+: the monitor speed "takes effect immediately, including the current motion", keeping
//! the path and scaling the timing).
//!
//! The controller follows a trajectory `q(τ)` by a clock τ that advances `s·dt` per control
//! period, where `s` (the *rate*) heads for the monitor speed now over the monitor speed the
//! motion was planned with. The arm's joint velocity is then `q̇(τ)·s` and its acceleration
//! `q̈(τ)·s² + q̇(τ)·ṡ`, so:
//!
//! - at or below 1 (the plan, or slower) `s` ramps toward its target at most
//!   [`MAX_RATE_CHANGE`] per second, and each period only as fast as keeps every joint's
//!   `|q̈·s² + q̇·ṡ|` within [`ACCEL_MARGIN`] of its limit at the current clock; when no ramp
//!   fits (the arm already brakes at its limit) `s` holds: the plan's own accelerations,
//!   scaled by `s² ≤ 1`, are within the limits;
//! - above 1 (the monitor speed raised above the planned one) `s` changes at most
//!   [`MAX_RATE_CHANGE`]·`s` per second, and only where the robot allows it: every joint's
//!   `|q̇·s|` within its velocity limit, `|q̈·s² + q̇·ṡ|` within [`ACCEL_MARGIN`] of its
//!   acceleration limit, and for straight lines and arcs the tool speed within the robot's
//!   `max_tool_speed`. Since the plan's accelerations scale by `s²`, the clock looks ahead
//!   along the plan's grid ([`Lookahead`], at most [`LOOKAHEAD_SAMPLES`] samples) and keeps
//!   `s` low enough that braking it back to 1 at the full ramp (`ṡ = −MAX_RATE_CHANGE·s`,
//!   i.e. `s` falls by `MAX_RATE_CHANGE` per second of τ) meets every later limit: so it is
//!   back at 1 when the plan's deceleration begins.

use std::collections::VecDeque;

use crate::robot::Robot;
use crate::trajectory::{Sample, Samples, Trajectory};

/// The fastest the rate changes, per second: from 1 to 0.5 in 0.25 s at the least; above 1,
/// this much times the rate (from 1 to 2 in ln 2 / 2 = 0.35 s).
pub const MAX_RATE_CHANGE: f64 = 2.0;

/// The share of a joint's acceleration limit a rate ramp may use (the rest absorbs the change
/// of `q̇` and `q̈` within one control period).
pub const ACCEL_MARGIN: f64 = 0.9;

/// How many of the plan's grid samples ahead a rate above 1 may look at: 1024 (4.1 s of the
/// plan at 4 ms). Braking `s` to 1 takes `(s − 1)/MAX_RATE_CHANGE` seconds of τ, so the rate
/// stays below `1 + MAX_RATE_CHANGE · 1024 · dt` (9.2 at 4 ms).
pub const LOOKAHEAD_SAMPLES: usize = 1024;

/// The clock of one motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TimeScale {
    /// Monitor speed the motion was planned with, percent.
    planned_monitor: f64,
    /// Trajectory seconds per real second.
    rate: f64,
    /// Whether the rate ever left 1: from then on the clock is off the planned sample grid.
    engaged: bool,
}

impl TimeScale {
    /// The clock of a motion planned at monitor speed `planned_monitor`, running at its plan.
    pub(crate) fn new(planned_monitor: f64) -> Self {
        TimeScale {
            planned_monitor,
            rate: 1.0,
            engaged: false,
        }
    }

    /// The rate now.
    pub(crate) fn rate(&self) -> f64 {
        self.rate
    }

    /// The rate wanted at monitor speed `monitor`.
    pub(crate) fn target(&self, monitor: f64) -> f64 {
        let target = monitor / self.planned_monitor;
        if target.is_finite() {
            target.max(0.0)
        } else {
            1.0
        }
    }

    /// Whether the clock follows the planned grid (rate 1 ever since the start, no change
    /// wanted): the controller then steps the planned samples.
    pub(crate) fn on_plan(&self, monitor: f64) -> bool {
        !self.engaged && self.target(monitor) == 1.0
    }

    /// Advances the rate by one period `dt` toward the rate for `monitor`, with the clock at
    /// `tau` of `trajectory`, where its velocity and acceleration (per joint, unscaled) are
    /// `qd` and `qdd`; returns how far the clock advances this period, s of trajectory time.
    pub(crate) fn advance(
        &mut self,
        monitor: f64,
        trajectory: &Trajectory,
        lookahead: &mut Lookahead,
        (tau, qd, qdd): (f64, &[f64], &[f64]),
        dt: f64,
    ) -> f64 {
        self.engaged = true;
        let target = self.target(monitor);
        let robot = trajectory.robot();
        let next = if target <= 1.0 && self.rate <= 1.0 {
            self.rate + self.change_within_plan(target, robot, qd, qdd, dt) * dt
        } else {
            self.rate_above_plan(target, trajectory, lookahead, (tau, qd, qdd), dt)
        };
        let previous = self.rate;
        self.rate = next.max(0.0);
        // The clock integrates the rate over the period (trapezoid: exact for a linear ramp).
        0.5 * (previous + self.rate) * dt
    }

    /// ṡ toward `target` ≤ 1 from a rate ≤ 1 (see the module documentation).
    fn change_within_plan(
        &self,
        target: f64,
        robot: &Robot,
        qd: &[f64],
        qdd: &[f64],
        dt: f64,
    ) -> f64 {
        let wanted = ((target - self.rate) / dt).clamp(-MAX_RATE_CHANGE, MAX_RATE_CHANGE);
        if wanted == 0.0 {
            return 0.0;
        }
        let (low, high) = allowed_rate_change(robot, qd, qdd, self.rate);
        if wanted >= low && wanted <= high {
            wanted
        } else if wanted > high && high > 0.0 {
            high
        } else if wanted < low && low < 0.0 {
            low
        } else {
            // No ramp toward the target fits now; holding the rate keeps the plan's own
            // acceleration, scaled by s² ≤ 1.
            0.0
        }
    }

    /// The next rate when the rate or its target is above 1: toward the target if the robot
    /// allows it now and along the look-ahead, else held if that is allowed, else braked at
    /// the full ramp (toward 1, which the look-ahead made sure is reached in time).
    fn rate_above_plan(
        &self,
        target: f64,
        trajectory: &Trajectory,
        lookahead: &mut Lookahead,
        (tau, qd, qdd): (f64, &[f64], &[f64]),
        dt: f64,
    ) -> f64 {
        let step = MAX_RATE_CHANGE * self.rate.max(1.0) * dt;
        let wanted = target.clamp(self.rate - step, self.rate + step);
        let down = (self.rate - step).max(target.min(1.0));
        let robot = trajectory.robot();
        let allowed = |candidate: f64, lookahead: &mut Lookahead| {
            if candidate <= 1.0 && self.rate <= 1.0 {
                // Within the plan: the rules below 1.
                let change = (candidate - self.rate) / dt;
                let (low, high) = allowed_rate_change(robot, qd, qdd, self.rate);
                return change == 0.0 || (change >= low && change <= high);
            }
            let change = (candidate - self.rate) / dt;
            let tool = trajectory.tool_speed_at(tau);
            within_limits(robot, candidate, change, qd, qdd, tool)
                && lookahead.allows(trajectory, tau, candidate, dt)
        };
        if wanted > self.rate {
            if allowed(wanted, lookahead) {
                return wanted;
            }
        } else if wanted < self.rate {
            // Slowing down is always taken (at most the full ramp, toward the target).
            return wanted;
        }
        if self.rate <= 1.0 || allowed(self.rate, lookahead) {
            return self.rate;
        }
        down
    }
}

/// Whether running at rate `s` with rate change `ds` (per second) at a clock where the plan
/// has joint velocities `qd`, accelerations `qdd` (and tool speed `tool`, for lines) keeps
/// every joint within its velocity limit and [`ACCEL_MARGIN`] of its acceleration limit, and
/// the tool within the robot's `max_tool_speed`.
fn within_limits(
    robot: &Robot,
    s: f64,
    ds: f64,
    qd: &[f64],
    qdd: &[f64],
    tool: Option<f64>,
) -> bool {
    let joints_ok = robot
        .joints
        .iter()
        .zip(qd)
        .zip(qdd)
        .all(|((joint, &v), &a)| {
            (v * s).abs() <= joint.max_velocity
                && (a * s * s + v * ds).abs() <= ACCEL_MARGIN * joint.max_acceleration
        });
    joints_ok && tool.is_none_or(|speed| speed * s <= robot.max_tool_speed)
}

/// The plan's grid samples ahead of the clock (velocity, acceleration and tool speed at
/// t = k·dt), read one at a time from the trajectory as the clock moves on and kept for at most
/// [`LOOKAHEAD_SAMPLES`]: a bounded window, not the motion.
#[derive(Default)]
pub(crate) struct Lookahead {
    samples: Option<Samples>,
    /// Grid index of the next sample `samples` gives.
    next_index: usize,
    window: VecDeque<Ahead>,
    buffer: Option<Sample>,
}

struct Ahead {
    t: f64,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tool: Option<f64>,
}

impl Lookahead {
    /// Whether the rate `s` at clock `tau` can be braked back to 1 at the full ramp
    /// (`s` falling by [`MAX_RATE_CHANGE`] per second of τ) within every joint's and the tool's
    /// limits at the plan's grid samples ahead; false when the window ends first.
    fn allows(&mut self, trajectory: &Trajectory, tau: f64, s: f64, dt: f64) -> bool {
        let duration = trajectory.duration();
        // The brake could start two periods on at the earliest (this period runs at `s`, and
        // the ramp down must end a period before a limit that needs it, so that the ramp's
        // q̇·ṡ and the plan's q̈·s² do not add up within one period).
        let from = tau + 2.0 * s * dt;
        let horizon = from + (s - 1.0).max(0.0) / MAX_RATE_CHANGE;
        self.fill(trajectory, tau, horizon.min(duration), dt);
        let robot = trajectory.robot();
        for ahead in &self.window {
            if ahead.t <= tau {
                continue;
            }
            let rate = (s - MAX_RATE_CHANGE * (ahead.t - from)).min(s);
            if rate <= 1.0 {
                return true;
            }
            // Braking: ṡ = −MAX_RATE_CHANGE·s.
            let change = -MAX_RATE_CHANGE * rate;
            if !within_limits(robot, rate, change, &ahead.qd, &ahead.qdd, ahead.tool) {
                return false;
            }
        }
        // The window covers the horizon, or the motion ends within it (it ends at rest, and
        // its last samples are in the window).
        self.window
            .back()
            .is_some_and(|last| last.t >= horizon.min(duration) - 1e-9)
    }

    /// Drops the samples behind `tau` and reads those up to `until`, within the bound.
    fn fill(&mut self, trajectory: &Trajectory, tau: f64, until: f64, dt: f64) {
        while self.window.len() > 1 && self.window[1].t <= tau {
            self.window.pop_front();
        }
        let first = (tau / dt).floor() as usize;
        if self.samples.is_none() || self.next_index < first {
            self.samples = Some(trajectory.samples_from(first));
            self.next_index = first;
            self.window.clear();
        }
        let samples = self.samples.as_mut().expect("set above");
        let buffer = self.buffer.get_or_insert_with(Sample::empty);
        while self.window.len() < LOOKAHEAD_SAMPLES
            && self.window.back().is_none_or(|last| last.t < until)
        {
            if !samples.next_into(buffer) {
                break;
            }
            self.next_index += 1;
            self.window.push_back(Ahead {
                t: buffer.t,
                qd: buffer.qd.clone(),
                qdd: buffer.qdd.clone(),
                tool: trajectory.tool_speed_at(buffer.t),
            });
        }
    }
}

/// The interval of rate changes ṡ, per second, that keep `|q̈_j·s² + q̇_j·ṡ|` within
/// [`ACCEL_MARGIN`] of every joint's acceleration limit. Joints at rest do not bound it (ṡ does
/// not change their acceleration). The interval may be empty or exclude 0.
fn allowed_rate_change(robot: &Robot, qd: &[f64], qdd: &[f64], rate: f64) -> (f64, f64) {
    let (mut low, mut high) = (f64::NEG_INFINITY, f64::INFINITY);
    for ((joint, &velocity), &acceleration) in robot.joints.iter().zip(qd).zip(qdd) {
        if velocity.abs() < 1e-9 {
            continue;
        }
        let limit = ACCEL_MARGIN * joint.max_acceleration;
        let planned = acceleration * rate * rate;
        // −limit ≤ planned + velocity·ṡ ≤ limit, solved for ṡ.
        let a = (-limit - planned) / velocity;
        let b = (limit - planned) / velocity;
        low = low.max(a.min(b));
        high = high.min(a.max(b));
    }
    (low, high)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::builtin_robot;
    use crate::trajectory::{MotionRequest, PlanOptions, plan};

    /// A joint move of joint 1 alone, 120° at `speed` percent (PUMA 560: 100 deg/s, 300 deg/s²).
    fn joint_one(speed: f64) -> Trajectory {
        let robot = builtin_robot("puma560").unwrap();
        let mut target = robot.ready.clone();
        target[0] += 120.0;
        let request = MotionRequest::joint(target).with_speed_percent(speed);
        plan(&robot, &robot.ready, &request, &PlanOptions::default()).unwrap()
    }

    #[test]
    fn a_cruising_joint_ramps_at_the_rate_cap() {
        let trajectory = joint_one(100.0);
        let mut lookahead = Lookahead::default();
        let mut clock = TimeScale::new(100.0);
        assert!(clock.on_plan(100.0));
        let qd = [100.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let qdd = [0.0; 6];
        // ṡ = −2/s (the cap; the joint allows 0.9·300/100 = 2.7/s): the rate drops by 0.008
        // and the clock advances (1 + 0.992)/2 · 0.004 s.
        let step = clock.advance(50.0, &trajectory, &mut lookahead, (0.6, &qd, &qdd), 0.004);
        assert!((clock.rate - 0.992).abs() < 1e-12);
        assert!((step - 0.996 * 0.004).abs() < 1e-15);
        assert!(!clock.on_plan(100.0));
    }

    #[test]
    fn braking_at_the_limit_holds_the_rate() {
        let trajectory = joint_one(100.0);
        let mut lookahead = Lookahead::default();
        let mut clock = TimeScale::new(100.0);
        // Joint 1 decelerates at its full 300 deg/s²: slowing the clock would brake harder.
        let qd = [50.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let qdd = [-300.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        clock.advance(50.0, &trajectory, &mut lookahead, (1.4, &qd, &qdd), 0.004);
        assert_eq!(clock.rate, 1.0);
    }

    #[test]
    fn above_the_plan_the_rate_rises_while_cruising_only() {
        // Planned at 50 %: joint 1 cruises at 50 deg/s (stretched a little to whole periods)
        // from 1/6 s, accelerating at 300 deg/s² before.
        let trajectory = joint_one(50.0);
        let mut lookahead = Lookahead::default();
        let accelerating = trajectory.sample_at(0.1);
        let mut clock = TimeScale::new(50.0);
        // While accelerating at the limit, q̈·s² would exceed it: the rate holds at 1.
        let step = clock.advance(
            100.0,
            &trajectory,
            &mut lookahead,
            (0.1, &accelerating.qd, &accelerating.qdd),
            0.004,
        );
        assert_eq!(clock.rate, 1.0);
        assert_eq!(step, 0.004);
        // Cruising: up by 2·s·dt = 0.008 (q̇·ṡ = 50 · 2 = 100 deg/s² ≤ 270).
        let cruising = trajectory.sample_at(0.5);
        clock.advance(
            100.0,
            &trajectory,
            &mut lookahead,
            (0.5, &cruising.qd, &cruising.qdd),
            0.004,
        );
        assert!((clock.rate - 1.008).abs() < 1e-12, "{}", clock.rate);
    }
}
