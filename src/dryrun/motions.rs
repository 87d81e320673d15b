//! Motions in the dry run: why one was refused, in the user's terms (by how much a target is
//! out of reach, which configurations do reach it, which joint passes its limit by how much,
//! where along the path), and whether one was slowed by the joints' limits.
//!
//! A refused target is solved again by the kinematics (`kinematics::solve_near` with the
//! motion's configuration request, from the joints the motion would have started at), whose
//! errors carry the numbers: too far or too close by how many millimetres (the wrist centre's
//! distance beyond the workspace boundary for a decoupled arm), the configurations that have
//! solutions, the joint and its excess.
//!
//! A straight line or arc is *slowed* when the joints' velocity or acceleration limits made
//! the planner stretch its time law: the dry run plans it again with the joints' limits lifted
//! (the same path, the same tool speed and acceleration) and compares the durations; the
//! joint whose limit binds is the one nearest its velocity or acceleration limit on the
//! planned samples. Joint-interpolated motions are planned as a percentage of the joints' own
//! speeds, so the limits never slow them below what was programmed.

use crate::geometry::Pose;
use crate::interp::RuntimeErrorKind;
use crate::kinematics::{ConfigRequest, IkError, forward, solve_near};
use crate::robot::Robot;
use crate::sim::MotionError;
use crate::trajectory::cartesian::CartesianPath;
use crate::trajectory::{MotionKind, MotionRequest, PlanError, PlanOptions, plan};

/// A refused motion explained: code (`rpl::dryrun::*`), message and help.
#[derive(Debug, Clone, PartialEq)]
pub struct Explanation {
    /// The code.
    pub code: &'static str,
    /// One line, with the numbers.
    pub message: String,
    /// What to do.
    pub help: String,
}

fn explained(code: &'static str, message: String, help: &str) -> Explanation {
    Explanation {
        code,
        message,
        help: help.to_string(),
    }
}

/// How far `value` lies outside `[min, max]`, and which limit.
fn excess(value: f64, min: f64, max: f64) -> (f64, f64) {
    if value > max {
        (value - max, max)
    } else {
        (min - value, min)
    }
}

/// The motion's target pose, if it has one.
pub fn target_pose(kind: &MotionKind) -> Option<&Pose> {
    match kind {
        MotionKind::JointToPose { target }
        | MotionKind::Line { target }
        | MotionKind::Arc { target, .. } => Some(target),
        MotionKind::Joint { .. } | MotionKind::JointVia { .. } => None,
    }
}

/// The tool position `fraction` along a straight or circular motion from `start`.
fn position_along(
    robot: &Robot,
    kind: &MotionKind,
    start: &[f64],
    fraction: f64,
) -> Option<[f64; 3]> {
    let from = forward(robot, start);
    let path = match kind {
        MotionKind::Line { target } => CartesianPath::line(&from, target),
        MotionKind::Arc { via, target } => CartesianPath::arc(&from, via, target).ok()?,
        _ => return None,
    };
    let p = path.pose_at(fraction.clamp(0.0, 1.0)).translation.vector;
    Some([p.x, p.y, p.z])
}

fn at_position(p: Option<[f64; 3]>) -> String {
    p.map_or_else(String::new, |[x, y, z]| {
        format!(
            " (tool at {x}, {y}, {z})",
            x = crate::numtext::Fixed(x, 1),
            y = crate::numtext::Fixed(y, 1),
            z = crate::numtext::Fixed(z, 1)
        )
    })
}

/// Why the target `pose` cannot be reached from `start` with `config`, or `None` when it can.
pub fn target_problem(
    robot: &Robot,
    pose: &Pose,
    start: &[f64],
    config: &ConfigRequest,
) -> Option<Explanation> {
    let error = solve_near(robot, pose, start, config).err()?;
    let p = pose.translation.vector;
    let at = format!(
        "({:.1}, {:.1}, {:.1})",
        crate::numtext::Num(p.x),
        crate::numtext::Num(p.y),
        crate::numtext::Num(p.z)
    );
    Some(match error {
        IkError::OutOfReach { excess_mm } => explained(
            "rpl::dryrun::out_of_reach",
            format!(
                "the target {at} is out of reach: too far by {excess_mm:.1} mm",
                excess_mm = crate::numtext::Num(excess_mm)
            ),
            "move the location closer to the robot, or check BASE and TOOL",
        ),
        IkError::TooClose { deficit_mm } => explained(
            "rpl::dryrun::out_of_reach",
            format!(
                "the target {at} is out of reach: too close by {deficit_mm:.1} mm",
                deficit_mm = crate::numtext::Num(deficit_mm)
            ),
            "move the location away from the robot's base and shoulder",
        ),
        IkError::OrientationUnreachable { error_deg } => explained(
            "rpl::dryrun::out_of_reach",
            format!(
                "the target {at} has an orientation this arm cannot take: off by {error_deg:.1} deg",
                error_deg = crate::numtext::Num(error_deg)
            ),
            "give the location an orientation the arm can take",
        ),
        IkError::NoSolutionForConfig {
            requested,
            available,
        } => explained(
            "rpl::dryrun::other_configuration",
            format!(
                "the target {at} is reachable only in other configurations than {requested}: {available}"
            ),
            "change or drop the LEFTY/RIGHTY, ABOVE/BELOW, FLIP/NOFLIP request before this motion",
        ),
        IkError::JointLimit {
            joint,
            value,
            min,
            max,
        } => {
            let (by, limit) = excess(value, min, max);
            explained(
                "rpl::dryrun::joint_limit",
                format!(
                    "the target {at} needs joint {joint} at {value:.1}, {by:.1} beyond its limit {limit}",
                    value = crate::numtext::Num(value),
                    by = crate::numtext::Num(by),
                    limit = crate::numtext::Num(limit)
                ),
                "choose a target the arm reaches within its joint ranges, or another configuration",
            )
        }
        IkError::Singular { manipulability } => explained(
            "rpl::dryrun::singular",
            format!(
                "the target {at} is a singular pose (normalized manipulability {manipulability:.2e})"
            ),
            "move the target away from the singular pose (stretched arm, aligned wrist axes)",
        ),
        IkError::NotConverged {
            position_error_mm,
            rotation_error_deg,
            ..
        } => explained(
            "rpl::dryrun::out_of_reach",
            format!(
                "the target {at} is out of reach: the nearest pose found is {position_error_mm:.1} mm and {rotation_error_deg:.1} deg away",
                position_error_mm = crate::numtext::Num(position_error_mm),
                rotation_error_deg = crate::numtext::Num(rotation_error_deg)
            ),
            "move the location into the robot's workspace, or check BASE and TOOL",
        ),
        IkError::WrongJointCount { expected, got } => explained(
            "rpl::dryrun::bad_motion",
            format!("the motion has {got} joint values, the robot {expected} joints"),
            "give one value per joint",
        ),
    })
}

/// Explains a refused motion: `kind` from `start` with `config`, refused with `error`.
/// `None` for errors that are not the planner's, and for the planner's that need no
/// explanation beyond their own (the caller keeps the engine's message, code and help).
pub fn explain_refusal(
    robot: &Robot,
    kind: &MotionKind,
    start: &[f64],
    config: &ConfigRequest,
    error: &RuntimeErrorKind,
) -> Option<Explanation> {
    let RuntimeErrorKind::Motion(error) = error else {
        return None;
    };
    let plan_error = match error {
        MotionError::IllegalConfigurationChange { requested, current } => {
            return Some(explained(
                "rpl::dryrun::configuration_change",
                format!(
                    "a straight-line motion cannot change the configuration from {current} to {requested}"
                ),
                "only a joint-interpolated motion (MOVE, APPRO, DEPART) can change the configuration",
            ));
        }
        MotionError::Plan(plan_error) => plan_error,
    };
    // A target that cannot be reached says so first, whatever the path did.
    if let Some(pose) = target_pose(kind)
        && let Some(explanation) = target_problem(robot, pose, start, config)
    {
        return Some(explanation);
    }
    // A path that passes a joint limit part-way: how far, at worst, on the same path planned
    // with the limits lifted.
    if let PlanError::PathJointLimit { .. } | PlanError::Unreachable { .. } = plan_error
        && let Some(excess) = path_limit_excess(robot, kind, start)
    {
        return Some(explained(
            "rpl::dryrun::path_joint_limit",
            format!(
                "the path takes joint {} to {:.1} at {:.1}% of its length{}, {:.1} beyond its limit {}",
                excess.joint,
                crate::numtext::Num(excess.value),
                crate::numtext::Num(excess.fraction * 100.0),
                at_position(position_along(robot, kind, start, excess.fraction)),
                crate::numtext::Num(excess.by),
                crate::numtext::Num(excess.limit)
            ),
            "the straight or circular path leaves the joint range: use a joint move, or another path",
        ));
    }
    // Errors the dry run has no better words for (a motion longer than an hour, a control
    // period or a setting out of range, a robot model beyond what can be planned) keep the
    // planner's own code and help.
    let explanation = match plan_error {
        PlanError::JointLimit {
            joint,
            value,
            min,
            max,
        } => {
            let (by, limit) = excess(*value, *min, *max);
            explained(
                "rpl::dryrun::joint_limit",
                format!(
                    "joint {joint} target {value:.1} is {by:.1} beyond its limit {limit}",
                    by = crate::numtext::Num(by),
                    limit = crate::numtext::Num(limit),
                    value = crate::numtext::Num(*value)
                ),
                "choose a target inside the joint's range",
            )
        }
        PlanError::PathJointLimit {
            fraction,
            joint,
            value,
            min,
            max,
        } => {
            let (by, limit) = excess(*value, *min, *max);
            explained(
                "rpl::dryrun::path_joint_limit",
                format!(
                    "at {:.1}% of the path{} joint {joint} would reach {value:.1}, {by:.1} beyond its limit {limit}",
                    crate::numtext::Num(fraction * 100.0),
                    at_position(position_along(robot, kind, start, *fraction)),
                    by = crate::numtext::Num(by),
                    limit = crate::numtext::Num(limit),
                    value = crate::numtext::Num(*value)
                ),
                "the straight or circular path leaves the joint range: use a joint move, or another path",
            )
        }
        PlanError::Singular {
            fraction, reason, ..
        } => explained(
            "rpl::dryrun::singular",
            format!(
                "the path crosses a singularity at {:.1}% of its length{}: {reason}",
                crate::numtext::Num(fraction * 100.0),
                at_position(position_along(robot, kind, start, *fraction))
            ),
            "move around the singular pose, or use a joint-interpolated motion (MOVE) for this segment",
        ),
        PlanError::ConfigurationChange { fraction, from, to } => explained(
            "rpl::dryrun::configuration_change",
            format!(
                "the straight path needs a configuration change from {from} to {to} at {:.1}% of its length{}",
                crate::numtext::Num(fraction * 100.0),
                at_position(position_along(robot, kind, start, *fraction))
            ),
            "a straight-line motion keeps the arm configuration: use a joint move (MOVE) to change it",
        ),
        PlanError::Unreachable { fraction, reason } => explained(
            "rpl::dryrun::out_of_reach",
            format!(
                "the path leaves the workspace at {:.1}% of its length{}: {reason}",
                crate::numtext::Num(fraction * 100.0),
                at_position(position_along(robot, kind, start, *fraction))
            ),
            "keep the straight or circular path inside the robot's workspace",
        ),
        _ => return None,
    };
    Some(explanation)
}

/// The worst joint-limit excess along a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathExcess {
    /// The joint, from 1.
    pub joint: usize,
    /// Its value there.
    pub value: f64,
    /// How far beyond the limit.
    pub by: f64,
    /// The limit passed.
    pub limit: f64,
    /// Where along the path, 0 to 1.
    pub fraction: f64,
}

/// Plans the straight line or arc `kind` from `start` with every joint's range widened by a
/// turn (revolute) or 10 m (prismatic) on each side, and finds the joint that goes furthest
/// beyond its real limits on it. `None` when that plan fails too (the path leaves the
/// workspace itself) or stays within the limits.
pub fn path_limit_excess(robot: &Robot, kind: &MotionKind, start: &[f64]) -> Option<PathExcess> {
    if !matches!(kind, MotionKind::Line { .. } | MotionKind::Arc { .. }) {
        return None;
    }
    let mut wide = robot.clone();
    for joint in &mut wide.joints {
        let widen = match joint.kind {
            crate::robot::JointKind::Revolute => 360.0,
            crate::robot::JointKind::Prismatic => 10_000.0,
        };
        joint.limits = [joint.limits[0] - widen, joint.limits[1] + widen];
        // Geometry only: a slow, smooth law, so that no speed limit can refuse the path.
        joint.max_velocity *= 1e6;
        joint.max_acceleration *= 1e6;
    }
    let trajectory = plan(
        &wide,
        start,
        &MotionRequest::new(kind.clone()),
        &PlanOptions::default(),
    )
    .ok()?;
    let mut worst: Option<PathExcess> = None;
    for sample in trajectory.samples() {
        for (j, joint) in robot.joints.iter().enumerate() {
            let value = sample.q[j];
            if joint.within_limits(value) {
                continue;
            }
            let (by, limit) = excess(value, joint.limits[0], joint.limits[1]);
            if worst.is_none_or(|w| by > w.by) {
                worst = Some(PathExcess {
                    joint: j + 1,
                    value,
                    by,
                    limit,
                    fraction: sample.fraction,
                });
            }
        }
    }
    worst
}

/// A straight line or arc slowed by the joints' limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Slowdown {
    /// How many times longer the motion takes than its programmed speed would need.
    pub factor: f64,
    /// The planned duration, s.
    pub duration: f64,
    /// The duration at the programmed speed, s.
    pub programmed: f64,
    /// The joint (from 1) nearest its limit.
    pub joint: usize,
    /// `velocity` or `acceleration`.
    pub limit: &'static str,
}

/// The slowdown from which a warning is given: a motion taking half as long again as its
/// programmed speed would. Smaller ones are common and not worth a warning: the planner's
/// headroom and the rounding of a duration to whole control periods add a little to every
/// motion, and on short lines the ramps of the tool's nominal acceleration (ACCEL 100) often
/// exceed the PUMA's elbow acceleration limit, which the planner's uniform time scaling turns
/// into a 10 to 40 % longer motion. Every Cartesian motion's factor is in the report
/// (`MotionRecord::slowdown`) whatever its size.
pub const SLOWDOWN_REPORTED: f64 = 1.5;

/// How much the joints' limits slowed the straight line or arc `request` from `start` (`None`
/// for other motions); a warning is due from [`SLOWDOWN_REPORTED`].
pub fn slowdown(
    robot: &Robot,
    request: &MotionRequest,
    start: &[f64],
    options: &PlanOptions,
) -> Option<Slowdown> {
    if !matches!(
        request.kind,
        MotionKind::Line { .. } | MotionKind::Arc { .. }
    ) {
        return None;
    }
    let planned = plan(robot, start, request, options).ok()?;
    let mut free = robot.clone();
    for joint in &mut free.joints {
        joint.max_velocity *= 1e6;
        joint.max_acceleration *= 1e6;
    }
    let programmed = plan(&free, start, request, options).ok()?.duration();
    let duration = planned.duration();
    if programmed <= 0.0 {
        return None;
    }
    let mut worst = (0.0, 0, "velocity");
    for sample in planned.samples() {
        for (j, joint) in robot.joints.iter().enumerate() {
            let v = sample.qd[j].abs() / joint.max_velocity;
            let a = sample.qdd[j].abs() / joint.max_acceleration;
            if v > worst.0 {
                worst = (v, j, "velocity");
            }
            if a > worst.0 {
                worst = (a, j, "acceleration");
            }
        }
    }
    Some(Slowdown {
        factor: duration / programmed,
        duration,
        programmed,
        joint: worst.1 + 1,
        limit: worst.2,
    })
}
