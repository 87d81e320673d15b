//! Trajectory generation: one motion request → a time-sampled joint trajectory within the
//! robot's limits (the course notes' chapter 9). A library layer: it knows nothing of the
//! language; the interpreter turns MOVE, MOVES, MOVEC, APPRO, DEPART, DRAW, DRIVE, READY into
//! [`MotionRequest`]s and steps the [`Trajectory`] at the control period.
//!
//! - Joint-interpolated moves are coordinated (notes 9.2, type 2): every joint gets its fastest
//!   trapezoid (eq. 9.10–9.11, a triangle when short) or quintic within its velocity and
//!   acceleration limits scaled by SPEED and ACCEL percent; the slowest joint sets the duration
//!   and the others take its shape, so all start and finish together ([`joint`]).
//! - Via-point joint paths are the notes' cubic spline (eq. 9.8) with Craig's via velocities
//!   (eq. 9.9), at rest at both ends ([`spline`]).
//! - Straight lines and circular arcs follow section 9.1's six steps: a trapezoidal speed profile
//!   along the path, inverse kinematics per control sample near the previous sample, joint
//!   velocity and acceleration checked on the samples, and the whole segment slowed by time
//!   scaling where a joint would exceed its limits ([`cartesian`]).
//!
//! Every trajectory lasts a whole number of control periods, starts and ends at rest, and its
//! last sample is exactly the target. Samples are produced lazily ([`Trajectory::samples`]).
//!
//! # Decisions where the spec is silent
//!
//! - The default profile is the trapezoid; [`Profile::Quintic`] is the smooth alternative (no
//!   jerk-limited S-curve). Lines and arcs honour the profile too; via-point paths are splines.
//! - SPEED and ACCEL percentages above 100 are capped at 100 (the robot's limits are hard);
//!   zero, negative or NaN is [`PlanError::BadSetting`]. `SPEED … MMPS` applies to lines and
//!   arcs only; joint moves use the percentage.
//! - A motion's duration is rounded up to a whole number of control periods by slowing it
//!   uniformly (never faster), so the last sample falls on the target at a control tick.
//! - Lines and arcs are limited by the tool's speed (`max_tool_speed` at SPEED 100) and
//!   acceleration ([`PlanOptions::nominal_tool_accel`], scaled by ACCEL), and by the tool's
//!   rotation speed and acceleration; the joints' own limits are then enforced by time scaling.
//! - A line or arc that would need slowing more than [`PlanOptions::max_slowdown`] (10) times,
//!   or whose configuration changes continuously on the way, crosses a singularity:
//!   [`PlanError::Singular`]. A change by a jump is [`PlanError::ConfigurationChange`].
//! - An arc's orientation is slerped from the start to the target; the via's orientation is
//!   not used (only its position defines the circle).
//! - Two printing slips in the notes are corrected: eq. 9.8's c has −1/T·q̇⁽ⁱ⁾ (not −3/T), and
//!   eq. 9.10's first phase is q⁽ⁱ⁻¹⁾ + s·a/2·t² (not a/τ·t²); both are checked in the tests.
//! - A stop ([`Trajectory::stop_from`]) keeps to the path: joint moves and splines brake along
//!   the joint-space tangent, lines and arcs along the Cartesian path, within the limits.
//! - Monitor speed changes mid-motion are not re-planned here: the controller follows the
//!   trajectory on its own clock (`sim::timescale`); [`Trajectory::stop_from_scaled`] brakes a
//!   trajectory followed faster than planned.
//! - A Cartesian motion's check pass keeps the joints, time-law states and poses of its first
//!   1024 samples for the motion's run (a bounded replay; the samples after it are solved
//!   again).

mod blend;
pub mod cartesian;
mod check_pass;
mod cursor;
mod error;
pub mod joint;
pub mod profile;
mod sample;
mod solver;
pub mod spline;

use std::sync::Arc;

use crate::geometry::Pose;
use crate::kinematics::ConfigRequest;
use crate::robot::Robot;

pub use blend::{
    Blend, BlendSpace, MAX_BLEND_PERIODS, MIN_CARTESIAN_SEGMENT, MIN_JOINT_SEGMENT, NoBlend,
    plan_blend,
};
pub use cartesian::{
    CartesianSolver, Configuration, Tracked, approach_pose, depart_pose, draw_pose, tool_draw_pose,
};
pub use error::PlanError;
pub use profile::{Profile, State1d, TimeLaw};
pub use sample::{Sample, Samples};
pub use solver::{RobotIk, configuration_words};

use blend::BlendedMotion;
use cartesian::{CartesianMotion, CartesianPath};
use joint::{JointBrake, JointLine, check_joints, scaled_limits};
use spline::ViaSpline;

/// SPEED: percent of nominal, and optionally the tool speed in mm/s (`SPEED n MMPS`).
///
/// Joint-interpolated motions use `percent` of each joint's maximum velocity (capped at 100:
/// the robot's limits are never exceeded); `mmps` does not apply to them. Straight lines and
/// arcs use `mmps` when given, else `percent` of the nominal tool speed (the robot's
/// `max_tool_speed`, or [`PlanOptions::nominal_tool_speed`] when set).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedSetting {
    pub percent: f64,
    pub mmps: Option<f64>,
}

impl Default for SpeedSetting {
    fn default() -> Self {
        Self {
            percent: 100.0,
            mmps: None,
        }
    }
}

/// What kind of motion, and where to.
#[derive(Debug, Clone, PartialEq)]
pub enum MotionKind {
    /// Joint-interpolated to joint values (MOVE #p, DRIVE, READY, or a pose already solved).
    Joint { target: Vec<f64> },
    /// Joint-interpolated to a pose: the solver picks the joint target near the start
    /// (MOVE loc, APPRO loc, d, DEPART d).
    JointToPose { target: Pose },
    /// A joint-space cubic spline through via points, at rest only at the ends.
    JointVia {
        vias: Vec<Vec<f64>>,
        target: Vec<f64>,
    },
    /// Straight line of the tool point, orientation slerped (MOVES, APPROS, DEPARTS, DRAW, TDRAW).
    Line { target: Pose },
    /// Circular arc from the current pose through `via` to `target` (MOVEC via, target).
    Arc { via: Pose, target: Pose },
}

/// One motion to plan, with the settings that apply to it.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionRequest {
    pub kind: MotionKind,
    pub speed: SpeedSetting,
    /// ACCEL a: percent of maximum acceleration (capped at 100).
    pub accel_percent: f64,
    /// ACCEL a, d: percent of maximum deceleration (capped at 100).
    pub decel_percent: f64,
    pub profile: Profile,
    /// LEFTY/RIGHTY, ABOVE/BELOW, FLIP/NOFLIP for a joint move to a pose. Straight lines and
    /// arcs keep the start's configuration whatever is requested (a change is an error).
    pub config: ConfigRequest,
}

impl MotionRequest {
    /// A request of `kind` at SPEED 100, ACCEL 100, 100, trapezoidal profile.
    pub fn new(kind: MotionKind) -> Self {
        Self {
            kind,
            speed: SpeedSetting::default(),
            accel_percent: 100.0,
            decel_percent: 100.0,
            profile: Profile::default(),
            config: ConfigRequest::default(),
        }
    }

    pub fn joint(target: Vec<f64>) -> Self {
        Self::new(MotionKind::Joint { target })
    }

    pub fn line(target: Pose) -> Self {
        Self::new(MotionKind::Line { target })
    }

    pub fn arc(via: Pose, target: Pose) -> Self {
        Self::new(MotionKind::Arc { via, target })
    }

    pub fn with_speed_percent(mut self, percent: f64) -> Self {
        self.speed.percent = percent;
        self
    }

    pub fn with_mmps(mut self, mmps: f64) -> Self {
        self.speed.mmps = Some(mmps);
        self
    }

    pub fn with_accel(mut self, accel_percent: f64, decel_percent: f64) -> Self {
        self.accel_percent = accel_percent;
        self.decel_percent = decel_percent;
        self
    }

    pub fn with_profile(mut self, profile: Profile) -> Self {
        self.profile = profile;
        self
    }
}

/// The shortest control period, s (0.1 ms): below it a motion's samples (and their inverse
/// kinematics) multiply past any use; a real controller's servo rate is 0.5–2 ms.
pub const MIN_DT: f64 = 1e-4;
/// The longest control period, s (100 ms): beyond it a trajectory sampled at the period no
/// longer describes the motion, and the default servo gains become unstable well before.
pub const MAX_DT: f64 = 0.1;

/// The control period `dt` (s) checked against [`MIN_DT`]..=[`MAX_DT`]: the one rule for
/// `--dt`, a golden test's `dt` and the planner.
pub fn check_dt(dt: f64) -> Result<f64, String> {
    if (MIN_DT..=MAX_DT).contains(&dt) {
        Ok(dt)
    } else {
        Err(format!(
            "the control period {} s is outside {MIN_DT} to {MAX_DT} s (0.1 to 100 ms)",
            crate::bounds::readable(dt)
        ))
    }
}

/// The longest a single motion may last, s (an hour). A motion's plan checks every control
/// sample (inverse kinematics per sample on a line or arc), so the bound keeps planning work in
/// proportion to a run: an hour is 900,000 samples at the default 4 ms period.
pub const MAX_MOTION_DURATION: f64 = 3600.0;

/// Refuses a duration beyond [`MAX_MOTION_DURATION`] (or not a number).
pub(crate) fn check_duration(duration: f64) -> Result<(), PlanError> {
    if duration <= MAX_MOTION_DURATION {
        Ok(())
    } else {
        Err(PlanError::TooLong {
            duration,
            max: MAX_MOTION_DURATION,
        })
    }
}

/// `t` within [0, `duration`], without `f64::clamp`'s panic on a NaN bound: a NaN duration
/// leaves `t` at 0 or above.
pub(crate) fn within(t: f64, duration: f64) -> f64 {
    t.min(duration).max(0.0)
}

/// Planner settings that do not change from motion to motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOptions {
    /// Control period, s (default 0.004).
    pub dt: f64,
    /// Tool-point speed at SPEED 100 for straight lines and arcs, mm/s; `None` (the default)
    /// takes the robot's `max_tool_speed`.
    pub nominal_tool_speed: Option<f64>,
    /// Tool-point acceleration at ACCEL 100, mm/s² (default 2000).
    pub nominal_tool_accel: f64,
    /// Tool rotation speed at SPEED 100, deg/s (default 180): bounds pure or large reorientations.
    pub nominal_rotation_speed: f64,
    /// Tool rotation acceleration at ACCEL 100, deg/s² (default 720).
    pub nominal_rotation_accel: f64,
    /// The most a Cartesian segment may be slowed to respect joint limits (default 10). A
    /// segment that would need more is reported as crossing a singularity.
    pub max_slowdown: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            dt: 0.004,
            nominal_tool_speed: None,
            nominal_tool_accel: 2000.0,
            nominal_rotation_speed: 180.0,
            nominal_rotation_accel: 720.0,
            max_slowdown: 10.0,
        }
    }
}

/// A planned motion: its geometry and time law. Cheap to keep; sampled on demand.
#[derive(Clone)]
pub struct Trajectory {
    robot: Arc<Robot>,
    dt: f64,
    motion: Motion,
}

#[derive(Clone)]
pub(crate) enum Motion {
    Joint(JointLine),
    Brake(JointBrake),
    Via(ViaSpline),
    Cartesian(Arc<CartesianMotion>),
    /// A motion entered by a continuous-path blend from the one before (`blend.rs`).
    Blended(Arc<BlendedMotion>),
}

impl std::fmt::Debug for Trajectory {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kind = match &self.motion {
            Motion::Joint(_) => "joint",
            Motion::Brake(_) => "stop",
            Motion::Via(_) => "via",
            Motion::Cartesian(c) => c.path.kind_name(),
            Motion::Blended(_) => "blended",
        };
        f.debug_struct("Trajectory")
            .field("kind", &kind)
            .field("duration", &self.duration())
            .field("dt", &self.dt)
            .finish()
    }
}

/// Plans any motion with the robot's own inverse kinematics ([`RobotIk`]): joint moves to a
/// pose take the request's configuration; lines and arcs keep the start's.
pub fn plan(
    robot: &Robot,
    start: &[f64],
    request: &MotionRequest,
    options: &PlanOptions,
) -> Result<Trajectory, PlanError> {
    let needs_ik = !matches!(
        request.kind,
        MotionKind::Joint { .. } | MotionKind::JointVia { .. }
    );
    let solver: Option<Arc<dyn CartesianSolver>> = if needs_ik {
        let config = match request.kind {
            MotionKind::JointToPose { .. } => request.config,
            _ => ConfigRequest::default(),
        };
        Some(Arc::new(RobotIk::new(robot, config)))
    } else {
        None
    };
    plan_inner(robot, solver, start, request, options)
}

/// Plans any motion, solving poses with `solver` (tests, or another inverse kinematics).
pub fn plan_with_solver(
    robot: &Robot,
    solver: Arc<dyn CartesianSolver>,
    start: &[f64],
    request: &MotionRequest,
    options: &PlanOptions,
) -> Result<Trajectory, PlanError> {
    plan_inner(robot, Some(solver), start, request, options)
}

fn is_finite_pose(pose: &Pose) -> bool {
    pose.translation.vector.iter().all(|v| v.is_finite())
        && pose.rotation.coords.iter().all(|v| v.is_finite())
}

fn percent_fraction(setting: &'static str, value: f64) -> Result<f64, PlanError> {
    if value.is_finite() && value > 0.0 {
        Ok(value.min(100.0) / 100.0)
    } else {
        Err(PlanError::BadSetting { setting, value })
    }
}

/// A line or arc too long to plan ([`PlanError::TooLong`], or a length that overflows) whose
/// via or target is beyond the arm's reach for certain is reported as unreachable, the reason
/// it is so long (a target at 1e200 mm was planned as a motion that moved nothing). Nearer targets out of reach are found
/// by the check of every sample, with the fraction where the path leaves the workspace.
fn out_of_reach_instead(robot: &Robot, poses: &[&Pose], err: PlanError) -> PlanError {
    if !matches!(err, PlanError::TooLong { .. } | PlanError::NotFinite { .. }) {
        return err;
    }
    poses
        .iter()
        .find_map(|pose| crate::kinematics::beyond_reach(robot, pose))
        .map_or(err, |reason| PlanError::Unreachable {
            fraction: 1.0,
            reason,
        })
}

fn plan_inner(
    robot: &Robot,
    solver: Option<Arc<dyn CartesianSolver>>,
    start: &[f64],
    request: &MotionRequest,
    options: &PlanOptions,
) -> Result<Trajectory, PlanError> {
    if start.len() != robot.dof() {
        return Err(PlanError::WrongJointCount {
            what: "the start",
            got: start.len(),
            expected: robot.dof(),
        });
    }
    if let Some(&value) = start.iter().find(|v| !v.is_finite()) {
        return Err(PlanError::NotFinite {
            what: "a start joint value",
            value,
        });
    }
    if check_dt(options.dt).is_err() {
        return Err(PlanError::BadSetting {
            setting: "the control period",
            value: options.dt,
        });
    }
    robot
        .check_plannable()
        .map_err(|reason| PlanError::BadRobot { reason })?;
    let speed = percent_fraction("SPEED", request.speed.percent)?;
    let accel = percent_fraction("ACCEL", request.accel_percent)?;
    let decel = percent_fraction("ACCEL deceleration", request.decel_percent)?;
    let poses: &[&Pose] = match &request.kind {
        MotionKind::JointToPose { target } | MotionKind::Line { target } => &[target],
        MotionKind::Arc { via, target } => &[via, target],
        _ => &[],
    };
    if let Some(bad) = poses.iter().find(|p| !is_finite_pose(p)) {
        return Err(PlanError::Unreachable {
            fraction: 1.0,
            reason: format!("the pose {bad} is not a number"),
        });
    }
    let robot_arc = Arc::new(robot.clone());
    let joint_move = |target: &[f64]| -> Result<Motion, PlanError> {
        check_joints(robot, target, "the target")?;
        let limits = scaled_limits(robot, speed, accel, decel)?;
        let line = JointLine::fastest(start, target, &limits, request.profile);
        check_duration(line.duration())?;
        Ok(Motion::Joint(line.rounded_to_period(options.dt)))
    };
    let motion = match &request.kind {
        MotionKind::Joint { target } => joint_move(target)?,
        MotionKind::JointToPose { target } => {
            let solver = solver
                .as_ref()
                .ok_or(PlanError::NoSolver { kind: "joint" })?;
            let q = solver
                .solve_near(target, start)
                .map_err(|reason| PlanError::Unreachable {
                    fraction: 1.0,
                    reason,
                })?;
            joint_move(&q)?
        }
        MotionKind::JointVia { vias, target } => {
            let mut points = Vec::with_capacity(vias.len() + 2);
            points.push(start.to_vec());
            for via in vias {
                check_joints(robot, via, "a via point")?;
                points.push(via.clone());
            }
            check_joints(robot, target, "the target")?;
            points.push(target.clone());
            let limits = scaled_limits(robot, speed, accel, decel)?;
            let mut spline = ViaSpline::fastest(&points, &limits);
            let duration = spline.duration();
            check_duration(duration)?;
            if duration > 0.0 {
                let rounded = (duration / options.dt - 1e-9).ceil().max(1.0) * options.dt;
                spline = spline.time_scaled(rounded / duration);
            }
            Motion::Via(spline)
        }
        MotionKind::Line { target } => {
            let solver = solver.ok_or(PlanError::NoSolver {
                kind: "straight-line",
            })?;
            let from = crate::kinematics::forward(robot, start);
            let path = CartesianPath::line(&from, target);
            Motion::Cartesian(Arc::new(
                cartesian::plan_path(
                    robot, solver, start, path, request, speed, accel, decel, options,
                )
                .map_err(|err| out_of_reach_instead(robot, &[target], err))?,
            ))
        }
        MotionKind::Arc { via, target } => {
            let solver = solver.ok_or(PlanError::NoSolver { kind: "circular" })?;
            let from = crate::kinematics::forward(robot, start);
            let path = CartesianPath::arc(&from, via, target)?;
            Motion::Cartesian(Arc::new(
                cartesian::plan_path(
                    robot, solver, start, path, request, speed, accel, decel, options,
                )
                .map_err(|err| out_of_reach_instead(robot, &[via, target], err))?,
            ))
        }
    };
    let trajectory = Trajectory {
        robot: robot_arc,
        dt: options.dt,
        motion,
    };
    // The last guard: whatever the request, a trajectory has a finite duration within the
    // bound and ends on finite joints, so sampling it cannot meet a NaN. (A line's or arc's
    // samples were all solved by its check pass already.)
    check_duration(trajectory.duration())?;
    if !matches!(trajectory.motion, Motion::Cartesian(_)) {
        let end = trajectory.final_joints();
        if let Some(&value) = end.iter().find(|v| !v.is_finite()) {
            return Err(PlanError::NotFinite {
                what: "a joint value of the motion's end",
                value,
            });
        }
    }
    Ok(trajectory)
}

impl Trajectory {
    /// Total time, s: a whole number of control periods.
    pub fn duration(&self) -> f64 {
        match &self.motion {
            Motion::Joint(line) => line.duration(),
            Motion::Brake(brake) => brake.duration,
            Motion::Via(spline) => spline.duration(),
            Motion::Cartesian(c) => c.law.duration(),
            Motion::Blended(b) => b.body.duration(),
        }
    }

    /// The control period the trajectory was planned for, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Number of samples [`Trajectory::samples`] yields: periods + 1 (t = 0 and t = duration
    /// both included).
    pub fn sample_count(&self) -> usize {
        (self.duration() / self.dt).round() as usize + 1
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    pub(crate) fn shared_robot(&self) -> &Arc<Robot> {
        &self.robot
    }

    /// The joint values where the motion ends.
    pub fn final_joints(&self) -> Vec<f64> {
        // A Cartesian motion's last sample as its check pass solved it, when its replay holds
        // it (the joints stepping the motion ends on), without solving the end again.
        if let Motion::Cartesian(c) = &self.motion
            && let Some(q) = c.replayed_joints(self.sample_count() - 1, self.robot.dof())
        {
            return q.to_vec();
        }
        self.sample_at(self.duration()).q
    }

    /// The state at time `t` (clamped to [0, duration]). For Cartesian motions this solves the
    /// inverse kinematics from the nearest stored checkpoint; use [`Trajectory::samples`] to
    /// step through a motion.
    pub fn sample_at(&self, t: f64) -> Sample {
        sample::sample_at(self, t)
    }

    /// [`Trajectory::sample_at`] into `out`, reusing its vectors (joint motions allocate
    /// nothing once `out` has the robot's joint count).
    pub fn sample_into(&self, t: f64, out: &mut Sample) {
        sample::sample_into(self, t, out);
    }

    /// The samples at t = 0, dt, 2·dt, …, duration, computed one at a time. The iterator owns
    /// what it needs (shared, not copied), so it can be kept while the motion runs.
    pub fn samples(&self) -> Samples {
        Samples::new(self)
    }

    /// A stop on the same path from the state at `t`, decelerating at the motion's own
    /// deceleration limit (for `UNTIL` and `REACTI`). The stop starts at time 0 of the new
    /// trajectory, in the state the original had at `t`; it lasts whole control periods.
    pub fn stop_from(&self, t: f64) -> Trajectory {
        self.stop_from_scaled(t, 1.0)
    }

    /// [`Trajectory::stop_from`] for the trajectory followed `rate` times faster than planned
    /// at `t` (its clock sped up by a raised monitor speed): the stop starts at the arm's actual
    /// velocity, `rate` times the planned one, and brakes within the limits; it runs at its
    /// own planned speed (rate 1).
    pub fn stop_from_scaled(&self, t: f64, rate: f64) -> Trajectory {
        let t = within(t, self.duration());
        let motion = match &self.motion {
            Motion::Joint(_) | Motion::Brake(_) | Motion::Via(_) => {
                let mut state = self.sample_at(t);
                if rate != 1.0 {
                    state.qd.iter_mut().for_each(|v| *v *= rate);
                }
                Motion::Brake(JointBrake::new(&self.robot, &state.q, &state.qd, self.dt))
            }
            Motion::Cartesian(c) => {
                Motion::Cartesian(Arc::new(c.stop_from_scaled(&self.robot, t, rate, self.dt)))
            }
            Motion::Blended(b) if t <= b.overlap as f64 * self.dt + 1e-9 => {
                Motion::Brake(b.stop_from(t, rate, self.dt))
            }
            Motion::Blended(b) => return b.body.stop_from_scaled(t, rate),
        };
        Trajectory {
            robot: self.robot.clone(),
            dt: self.dt,
            motion,
        }
    }

    /// For a straight line or arc, the planned speed of the tool point at `t`, mm/s.
    pub fn tool_speed_at(&self, t: f64) -> Option<f64> {
        match &self.motion {
            Motion::Cartesian(c) => Some(c.tool_speed_at(within(t, self.duration()))),
            Motion::Blended(b) if t <= b.overlap as f64 * self.dt => b.tool_speed_at(t.max(0.0)),
            Motion::Blended(b) => b.body.tool_speed_at(t),
            _ => None,
        }
    }

    /// The samples on the control grid from sample `index` (t = index·dt) to the end, computed
    /// one at a time as [`Trajectory::samples`] does (a Cartesian motion starts from its
    /// nearest checkpoint before `index`).
    pub fn samples_from(&self, index: usize) -> Samples {
        Samples::starting_at(self, index)
    }

    /// For a via-point motion, the times at which it passes the start, each via and the target.
    pub fn knot_times(&self) -> Option<&[f64]> {
        match &self.motion {
            Motion::Via(spline) => Some(&spline.times),
            _ => None,
        }
    }

    /// For a motion entered by a continuous-path blend: how long the blend lasts from its
    /// start (t = 0), s. `None` for a motion that starts at rest.
    pub fn blend_overlap(&self) -> Option<f64> {
        match &self.motion {
            Motion::Blended(b) => Some(b.overlap as f64 * self.dt),
            _ => None,
        }
    }

    pub(crate) fn motion(&self) -> &Motion {
        &self.motion
    }
}
