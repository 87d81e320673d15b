//! Coordinated (synchronous) joint-interpolated motion, the notes' section 9.2 type 2.
//!
//! Every joint gets the fastest trapezoid (eq. 9.10–9.11; a triangle when its move is short)
//! or quintic within its own velocity and acceleration limits, scaled by SPEED and ACCEL. The
//! slowest joint sets the duration T; every other joint is given a profile of the same T, all
//! starting and finishing together. With the trapezoid each faster joint takes the slowest
//! joint's shape (the same times accelerating, cruising, decelerating), so all joints move in
//! proportion and the joint-space path is a straight line; where that shape would exceed a
//! joint's own acceleration it ramps at its limit and cruises slower instead. With the quintic
//! every joint has the same shape s(t/T), always a straight line.

use crate::robot::Robot;

use super::error::PlanError;
use super::profile::{Profile, Quintic, State1d, TimeLaw, Trapezoid};

/// Per-joint limits after SPEED and ACCEL scaling: velocity, acceleration, deceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ScaledLimits {
    pub velocity: f64,
    pub accel: f64,
    pub decel: f64,
}

/// Every joint's limits scaled by `speed`, `accel` and `decel` fractions (each in (0, 1]).
pub(crate) fn scaled_limits(
    robot: &Robot,
    speed: f64,
    accel: f64,
    decel: f64,
) -> Result<Vec<ScaledLimits>, PlanError> {
    robot
        .joints
        .iter()
        .enumerate()
        .map(|(i, joint)| {
            usable(i, "velocity", joint.max_velocity)?;
            usable(i, "acceleration", joint.max_acceleration)?;
            Ok(ScaledLimits {
                velocity: joint.max_velocity * speed,
                accel: joint.max_acceleration * accel,
                decel: joint.max_acceleration * decel,
            })
        })
        .collect()
}

fn usable(index: usize, which: &'static str, value: f64) -> Result<(), PlanError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(PlanError::NoLimit {
            joint: index + 1,
            which,
            value,
        })
    }
}

/// Checks a joint vector's length and that every value is inside its joint's range.
pub(crate) fn check_joints(robot: &Robot, q: &[f64], what: &'static str) -> Result<(), PlanError> {
    if q.len() != robot.dof() {
        return Err(PlanError::WrongJointCount {
            what,
            got: q.len(),
            expected: robot.dof(),
        });
    }
    for (i, (joint, &value)) in robot.joints.iter().zip(q).enumerate() {
        if !value.is_finite() || !joint.within_limits(value) {
            return Err(PlanError::JointLimit {
                joint: i + 1,
                value,
                min: joint.limits[0],
                max: joint.limits[1],
            });
        }
    }
    Ok(())
}

/// A coordinated joint move: one profile per joint (over |Δq_j|), all of the same duration.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JointLine {
    pub start: Vec<f64>,
    pub target: Vec<f64>,
    pub laws: Vec<TimeLaw>,
    /// The joint with the longest move, whose progress is the motion's `fraction`.
    pub lead: usize,
}

impl JointLine {
    /// The fastest coordinated move from `start` to `target` within `limits`.
    pub fn fastest(
        start: &[f64],
        target: &[f64],
        limits: &[ScaledLimits],
        profile: Profile,
    ) -> Self {
        let distances: Vec<f64> = start
            .iter()
            .zip(target)
            .map(|(a, b)| (b - a).abs())
            .collect();
        let own: Vec<TimeLaw> = distances
            .iter()
            .zip(limits)
            .map(|(&d, l)| TimeLaw::fastest(profile, d, l.velocity, l.accel, l.decel))
            .collect();
        let (slowest, duration) =
            own.iter()
                .map(TimeLaw::duration)
                .enumerate()
                .fold(
                    (0, 0.0),
                    |best, (j, t)| if t > best.1 { (j, t) } else { best },
                );
        let shape = match own.get(slowest) {
            Some(TimeLaw::Trapezoid(p)) if duration > 0.0 => {
                (p.t_accel / duration, p.t_decel / duration)
            }
            _ => (0.5, 0.5),
        };
        let laws = own
            .iter()
            .enumerate()
            .map(|(j, law)| {
                if j == slowest || distances[j] == 0.0 {
                    return *law;
                }
                let l = limits[j];
                match profile {
                    Profile::Trapezoid => TimeLaw::Trapezoid(Trapezoid::with_duration(
                        distances[j],
                        duration,
                        shape,
                        l.velocity,
                        l.accel,
                        l.decel,
                    )),
                    Profile::Quintic => TimeLaw::Quintic(Quintic {
                        distance: distances[j],
                        duration,
                    }),
                }
            })
            .collect();
        let lead = distances.iter().enumerate().fold(
            0,
            |best, (j, &d)| if d > distances[best] { j } else { best },
        );
        Self {
            start: start.to_vec(),
            target: target.to_vec(),
            laws,
            lead,
        }
    }

    pub fn duration(&self) -> f64 {
        self.laws.iter().map(TimeLaw::duration).fold(0.0, f64::max)
    }

    /// Every joint's profile stretched by one factor so the motion lasts whole periods.
    pub fn rounded_to_period(mut self, dt: f64) -> Self {
        let duration = self.duration();
        if duration > 0.0 {
            let periods = (duration / dt - 1e-9).ceil().max(1.0);
            let factor = periods * dt / duration;
            for law in &mut self.laws {
                *law = law.time_scaled(factor);
            }
        }
        self
    }

    /// Joint positions, velocities and accelerations at `t`; exactly the target at the end.
    /// Returns the path fraction (the longest-moving joint's progress).
    pub fn eval(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) -> f64 {
        if t >= self.duration() {
            q.copy_from_slice(&self.target);
            qd.fill(0.0);
            qdd.fill(0.0);
            return 1.0;
        }
        let mut fraction = 1.0;
        for (j, law) in self.laws.iter().enumerate() {
            let State1d {
                position,
                velocity,
                acceleration,
            } = law.state(t);
            let sign = if self.target[j] >= self.start[j] {
                1.0
            } else {
                -1.0
            };
            q[j] = self.start[j] + sign * position;
            qd[j] = sign * velocity;
            qdd[j] = sign * acceleration;
            if j == self.lead && law.end() > 0.0 {
                fraction = position / law.end();
            }
        }
        fraction
    }
}

/// A stop from joint state (q0, q̇0) on the straight line tangent to q̇0: every joint
/// decelerates uniformly to rest in one common time T, the time the joint with the largest
/// |q̇_j| / A_j needs at its full acceleration: q(t) = q0 + q̇0·t − q̇0·t²/(2T).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JointBrake {
    pub start: Vec<f64>,
    pub velocity: Vec<f64>,
    pub duration: f64,
}

impl JointBrake {
    pub fn new(robot: &Robot, q: &[f64], qd: &[f64], dt: f64) -> Self {
        let mut stop_time: f64 = 0.0;
        for (joint, &speed) in robot.joints.iter().zip(qd) {
            if joint.max_acceleration > 0.0 {
                stop_time = stop_time.max(speed.abs() / joint.max_acceleration);
            }
        }
        if stop_time > 0.0 {
            // Whole periods, so braking a little more softly.
            stop_time = (stop_time / dt - 1e-9).ceil().max(1.0) * dt;
        }
        Self {
            start: q.to_vec(),
            velocity: qd.to_vec(),
            duration: stop_time,
        }
    }

    /// Returns the fraction of the stop done.
    pub fn eval(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) -> f64 {
        let t = super::within(t, self.duration);
        if self.duration <= 0.0 {
            q.copy_from_slice(&self.start);
            qd.fill(0.0);
            qdd.fill(0.0);
            return 1.0;
        }
        let at_end = t >= self.duration;
        for j in 0..q.len() {
            let v = self.velocity[j];
            q[j] = self.start[j] + v * t - v * t * t / (2.0 * self.duration);
            qd[j] = if at_end {
                0.0
            } else {
                v * (1.0 - t / self.duration)
            };
            qdd[j] = if at_end { 0.0 } else { -v / self.duration };
        }
        let tau = t / self.duration;
        tau * (2.0 - tau)
    }
}
