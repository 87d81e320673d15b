//! Robot models: the kinematic chain (Denavit–Hartenberg rows, joint types, offsets, limits,
//! speed limits), base and tool frames, as loaded from a robot file (spec section 5).
//!
//! Units at this boundary: millimetres, degrees, seconds. A joint value is degrees for a
//! revolute joint and millimetres for a prismatic one.
//!
//! Loading: [`parse_robot`] (text → robot, errors located in the TOML), [`load_robot`] (a
//! built-in name or a file path), [`builtin_robot`] / [`builtin_names`] (the files under
//! `robots/`, embedded). Beyond spec section 5 a robot file may give `description`, `ready`
//! (the READY pose; default [`default_ready`], each joint's zero clamped into its limits) and
//! `max_tool_speed` (mm/s meant by `SPEED 100` on straight lines, default 500); a joint without
//! `max_velocity` / `max_acceleration` gets 180 deg/s and 720 deg/s² (revolute) or 500 mm/s and
//! 2000 mm/s² (prismatic). Unknown keys are errors.
//!
//! A joint may also give its servo (`[joints.servo]`, see [`ServoParams`]): the linear joint
//! model of the notes' chapter 10 and the PID gains the `--servo pid` simulation uses.

use crate::geometry::Pose;

mod builtin;
mod error;
mod file;
pub mod ranges;

pub use builtin::{
    DEFAULT_ROBOT, builtin_names, builtin_robot, builtin_source, load_robot, robot_file,
};
pub use error::{RobotFileError, RobotSource};
pub use file::{
    DEFAULT_MAX_TOOL_SPEED, DEFAULT_PRISMATIC_MAX_ACCELERATION, DEFAULT_PRISMATIC_MAX_VELOCITY,
    DEFAULT_REVOLUTE_MAX_ACCELERATION, DEFAULT_REVOLUTE_MAX_VELOCITY, default_ready, parse_robot,
};
pub use ranges::MAX_JOINTS;

/// Which Denavit–Hartenberg convention the rows of a robot use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DhConvention {
    /// Standard (distal) DH, as in Corke's Robotics Toolbox: A_i = Rz(θ_i)·Tz(d_i)·Tx(a_i)·Rx(α_i).
    Standard,
    /// Modified (proximal, Craig's) DH, the course notes' convention:
    /// A_i = Rx(α_{i-1})·Tx(a_{i-1})·Rz(θ_i)·Tz(d_i).
    Modified,
}

/// The kind of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotates about its z axis; value in degrees, added to `theta`.
    Revolute,
    /// Slides along its z axis; value in millimetres, added to `d`.
    Prismatic,
}

/// One row of the DH table and the joint's limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub kind: JointKind,
    /// mm: a_i (standard) or a_{i-1} (modified).
    pub a: f64,
    /// deg: α_i (standard) or α_{i-1} (modified).
    pub alpha: f64,
    /// mm; for a prismatic joint, the offset added to the joint value.
    pub d: f64,
    /// deg; for a revolute joint, the offset added to the joint value.
    pub theta: f64,
    /// Joint range `[min, max]`, deg or mm; `min <= max`.
    pub limits: [f64; 2],
    /// deg/s or mm/s.
    pub max_velocity: f64,
    /// deg/s² or mm/s².
    pub max_acceleration: f64,
    /// The joint's servo model and gains (robot file `[joints.servo]`); `None`: the nominal
    /// model of [`ServoParams::nominal`].
    pub servo: Option<ServoParams>,
    /// Radius of the link's capsule, mm (robot file `radius`, optional, ≥ 0; default 0: the
    /// link's axis alone). `rpl check`'s dry run tests the link (the segments of this DH row,
    /// see `crate::dryrun::links`) against the cell with it.
    pub radius: f64,
}

impl Joint {
    /// Whether `value` lies within the joint's limits (inclusive).
    pub fn within_limits(&self, value: f64) -> bool {
        value >= self.limits[0] && value <= self.limits[1]
    }

    /// The servo model and gains: the file's, or the nominal ones for the joint's kind.
    pub fn servo_params(&self) -> ServoParams {
        self.servo
            .unwrap_or_else(|| ServoParams::nominal(self.kind))
    }
}

/// Closed-loop bandwidth of the default gains, rad/s: the triple pole of
/// [`ServoParams::pole_placement`]. At the 4 ms control period ω·T = 0.1, the pole 1/31 of the
/// Nyquist frequency π/T = 785 rad/s, where the sampled loop behaves like the continuous one.
pub const DEFAULT_SERVO_BANDWIDTH: f64 = 25.0;

/// One joint's servo (notes ch. 10): the linear model J·θ̈ + B·θ̇ = τ − g at the joint (the
/// output of the reduction: J = η²·J_m + J_L and B = η²·B_m + B_L in the notes' eq. 10.13
/// multiplied through by η), and the gains of the PID law of eq. 10.32 (see `sim::servo`).
///
/// Units are SI at the joint, per radian for a revolute joint and per metre for a prismatic
/// one (the robot's torques and forces are SI, as in the literature the numbers come from):
/// inertia kg·m² or kg, damping and kd N·m·s/rad or N·s/m, kp N·m/rad or N/m, ki N·m/(rad·s)
/// or N/(m·s), gravity N·m or N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoParams {
    /// Effective inertia J at the joint, > 0.
    pub inertia: f64,
    /// Effective viscous damping B at the joint, ≥ 0.
    pub damping: f64,
    /// Proportional gain, > 0.
    pub kp: f64,
    /// Integral gain, ≥ 0 (0: a PD controller).
    pub ki: f64,
    /// Derivative gain on the measured velocity (eq. 10.32), ≥ 0.
    pub kd: f64,
    /// A constant disturbance torque (the gravity/payload term g_i of eq. 10.30), default 0.
    pub gravity: f64,
    /// Encoder counts per joint revolution (revolute) or per millimetre (prismatic); the
    /// measured position is a whole number of counts. `None`: an exact encoder.
    pub encoder_counts: Option<u64>,
}

impl ServoParams {
    /// The model of a joint whose file gives none: J = 1 kg·m², B = 1 N·m·s/rad (revolute) or
    /// 10 kg, 100 N·s/m (prismatic), nominal values of a small arm's joint, with the gains of
    /// [`ServoParams::pole_placement`], no disturbance and an exact encoder.
    pub fn nominal(kind: JointKind) -> Self {
        let (inertia, damping) = match kind {
            JointKind::Revolute => (1.0, 1.0),
            JointKind::Prismatic => (10.0, 100.0),
        };
        Self::pole_placement(inertia, damping)
    }

    /// Gains that put the three closed-loop poles of the PID loop at s = −ω, ω =
    /// [`DEFAULT_SERVO_BANDWIDTH`] (critically damped, no oscillation):
    ///
    /// with τ = kp·e + ki·∫e − kd·θ̇ on J·θ̈ + B·θ̇ = τ the characteristic polynomial is
    /// J·s³ + (B + kd)·s² + kp·s + ki; equal to J·(s + ω)³ = J·s³ + 3Jω·s² + 3Jω²·s + Jω³ it
    /// gives kp = 3Jω², ki = Jω³, kd = 3Jω − B (0 when the plant's own damping exceeds 3Jω).
    pub fn pole_placement(inertia: f64, damping: f64) -> Self {
        let omega = DEFAULT_SERVO_BANDWIDTH;
        ServoParams {
            inertia,
            damping,
            kp: 3.0 * inertia * omega * omega,
            ki: inertia * omega.powi(3),
            kd: (3.0 * inertia * omega - damping).max(0.0),
            gravity: 0.0,
            encoder_counts: None,
        }
    }

    /// Whether the continuous closed loop is stable (Routh–Hurwitz on J·s³ + (B + kd)·s² +
    /// kp·s + ki: every coefficient positive and (B + kd)·kp > J·ki; with ki = 0, B + kd > 0).
    pub fn is_stable(&self) -> bool {
        let damping = self.damping + self.kd;
        if self.ki == 0.0 {
            return self.inertia > 0.0 && self.kp > 0.0 && damping > 0.0;
        }
        self.inertia > 0.0
            && self.kp > 0.0
            && self.ki > 0.0
            && damping * self.kp > self.inertia * self.ki
    }
}

/// A serial robot arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    pub name: String,
    pub dh: DhConvention,
    /// The robot base in the world frame.
    pub base: Pose,
    /// The tool point relative to the last link frame.
    pub tool: Pose,
    pub joints: Vec<Joint>,
    /// One-line description (robot file `description`, optional; empty when absent).
    pub description: String,
    /// Joint values of the READY pose, one per joint, deg or mm (robot file `ready`, optional;
    /// default [`default_ready`]: each joint's zero clamped into its limits). Always within
    /// the joint limits.
    pub ready: Vec<f64>,
    /// Nominal tool-point speed, mm/s: what `SPEED 100` means for straight-line motions (robot
    /// file `max_tool_speed`, optional; default [`DEFAULT_MAX_TOOL_SPEED`]).
    pub max_tool_speed: f64,
}

impl Robot {
    /// Number of joints (degrees of freedom).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Whether every number of the model lies within the robot-file ranges
    /// ([`ranges`]; the base and tool frames within ±10¹² mm, since the planner's model has
    /// the program's BASE and TOOL in them), as every robot a file gives does; the first one
    /// outside, as a reason.
    pub fn check_numbers(&self) -> Result<(), String> {
        self.check_ranges(|range| range)
    }

    /// Whether the planner can plan for the model without overflowing: every number within
    /// the robot-file ranges widened a millionfold ([`ranges::widened`]; the base and tool
    /// frames within ±10¹² mm), the first one outside as a reason. Wider than a file's ranges
    /// because models built in code go beyond them on purpose: the dry run plans a path again
    /// with the joints' speed limits multiplied by 10⁶ to see what they cost.
    pub fn check_plannable(&self) -> Result<(), String> {
        self.check_ranges(ranges::widened)
    }

    fn check_ranges(
        &self,
        adjust: impl Fn(crate::bounds::Range) -> crate::bounds::Range,
    ) -> Result<(), String> {
        use crate::bounds::Range;
        let within = |what: String, n: f64, range: Range| {
            if range.contains(n) {
                Ok(())
            } else {
                Err(format!("{what} {}", range.refusal(n)))
            }
        };
        let check = |what: String, n: f64, range: Range| within(what, n, adjust(range));
        if self.joints.is_empty() || self.joints.len() > MAX_JOINTS {
            return Err(format!(
                "{} joints (a robot has 1 to {MAX_JOINTS})",
                self.joints.len()
            ));
        }
        for (i, joint) in self.joints.iter().enumerate() {
            let name = |key: &str| format!("joint {}'s {key}", i + 1);
            check(name("a"), joint.a, ranges::LENGTH)?;
            check(name("d"), joint.d, ranges::LENGTH)?;
            check(name("alpha"), joint.alpha, ranges::ANGLE)?;
            check(name("theta"), joint.theta, ranges::ANGLE)?;
            for key in ["limits", "max_velocity", "max_acceleration"] {
                let range = ranges::for_joint(key, joint.kind).unwrap_or(ranges::LENGTH);
                let values: &[f64] = match key {
                    "limits" => &joint.limits,
                    "max_velocity" => std::slice::from_ref(&joint.max_velocity),
                    _ => std::slice::from_ref(&joint.max_acceleration),
                };
                for &n in values {
                    check(name(key), n, range)?;
                }
            }
            if joint.limits[0] > joint.limits[1] {
                return Err(format!("{} are reversed", name("limits")));
            }
        }
        // The planner's robot has the program's BASE and TOOL composed into these frames, so
        // they are held to a wider bound than a file's: far enough for any cell, near enough
        // that squares of coordinates stay finite.
        let frame_range = Range::new(-1e12, 1e12, "mm");
        for (what, frame) in [
            ("the base (the robot file's [base] with BASE)", &self.base),
            ("the tool (the robot file's [tool] with TOOL)", &self.tool),
        ] {
            for &n in frame.translation.vector.iter() {
                within(format!("{what} at"), n, frame_range)?;
            }
            if !frame.rotation.coords.iter().all(|c| c.is_finite()) {
                return Err(format!("{what}'s rotation is not a number"));
            }
        }
        check(
            "max_tool_speed".to_string(),
            self.max_tool_speed,
            ranges::TOOL_SPEED,
        )?;
        if self.ready.len() != self.joints.len()
            || !self
                .ready
                .iter()
                .zip(&self.joints)
                .all(|(q, j)| j.within_limits(*q))
        {
            return Err("the READY pose is not within the joint limits".to_string());
        }
        Ok(())
    }
}
