//! Jogs: what one jog key (or FREE entry) asks of the controller. Every jog is a motion request
//! planned by the project's planner and stepped by the controller, like a program's motion:
//! a joint move for JOINT and FREE, a straight line (translation, or rotation about the tool
//! point) for WORLD and TOOL.
//!
//! - Speed: the override times the manual speed: 250 mm/s of the tool point (ISO 10218-1's
//!   reduced speed) for translations, [`MANUAL_ROTATION_SPEED`] for rotations. A joint jog
//!   moves one joint, so the tool point turns on a circle about that joint's axis at a constant
//!   radius r (the norm of the joint's linear Jacobian column): the joint runs at most at
//!   250 mm/s ÷ r, and at most at its own velocity limit.
//! - How far: a step (or a script's distance) exactly; a continuous jog to its *horizon*, the
//!   joint's limit, or a line as long as the arm can reach in a minute at the jog speed, and is
//!   braked on its path when the key stops repeating.
//! - Contact: before it starts, the jog's path is probed against the cell ([`World::probe`]);
//!   it ends where the gripper (or the held box) would press [`CONTACT_PRESS`] deep into
//!   something, so it stops on contact, far short of the collision depth.
//! - A planner refusal part-way (a joint limit on a line, a singularity, a configuration change,
//!   the workspace's edge) shortens the jog to 90 % of the way to it, as many times as needed
//!   (bounded); a jog that cannot move at all is refused. The reason of a shortened jog is
//!   reported when the arm stops at its end.

use nalgebra::{Translation3, Unit, UnitQuaternion, Vector3};

use crate::cell::world::{Probe, World};
use crate::geometry::Pose;
use crate::kinematics::{forward, jacobian, length_scale};
use crate::robot::JointKind;
use crate::sim::{Controller, MotionError};
use crate::trajectory::{MotionRequest, PlanError};

use super::action::{Axis, Mode};
use super::error::PendantError;

/// The tool-point speed of a jog at 100 % override, mm/s (the reduced speed of ISO 10218-1).
pub const MANUAL_TOOL_SPEED: f64 = 250.0;

/// The rotation speed of a WORLD or TOOL rotation jog at 100 % override, deg/s.
pub const MANUAL_ROTATION_SPEED: f64 = 60.0;

/// How deep a jog may press into what it touches, mm (a contact force of 2 N on a 10 N/mm
/// surface); the collision depth is 3 mm.
pub const CONTACT_PRESS: f64 = 0.2;

/// The longest a continuous jog is planned for before it must be renewed, s of motion.
const HORIZON_TIME: f64 = 60.0;

/// The largest rotation of one continuous rotation jog, deg (a slerp turns the short way).
const ROTATION_HORIZON: f64 = 170.0;

/// A jog shorter than this (mm or deg) is refused instead of started.
const MIN_JOG: f64 = 1e-3;

/// A Cartesian jog the planner refuses part-way is shortened to 90 % of the way to the
/// refusal; when that leaves less than this (mm or deg) it is refused instead, so that jogging
/// on toward a singularity stops for good rather than creeping ever closer.
const MIN_SHORTENED_JOG: f64 = 0.5;

/// How many times a refused line is shortened before the jog is refused.
const SHORTEN_ATTEMPTS: usize = 8;

/// Gripper points move at most this far between two contact probes, mm.
const PROBE_STEP: f64 = 0.5;

/// A jog to start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct JogRequest {
    pub mode: Mode,
    pub axis: Axis,
    pub positive: bool,
    /// Exactly this far (mm or deg); `None`: to the horizon (continuous).
    pub distance: Option<f64>,
    /// Speed override, percent.
    pub speed: f64,
}

/// A jog that was refused, with what its refusal depended on: the joints, the tool pose (TOOL
/// and BASE in it) and the jaws' opening (the contact probe). The cell's boxes move only with
/// the arm or the jaws, so the same request from the same state is refused the same way.
#[derive(Debug, Clone)]
pub(crate) struct RefusedJog {
    request: JogRequest,
    joints: Vec<f64>,
    here: Pose,
    opening: f64,
    /// The refusal.
    pub error: PendantError,
}

impl RefusedJog {
    pub(crate) fn new(request: JogRequest, controller: &Controller, error: PendantError) -> Self {
        RefusedJog {
            request,
            joints: controller.joints().to_vec(),
            here: controller.here(),
            opening: controller.gripper().opening(),
            error,
        }
    }

    /// Whether `request` from `controller`'s state is the refused one.
    pub(crate) fn is_same(&self, request: &JogRequest, controller: &Controller) -> bool {
        self.request == *request
            && self.joints == controller.joints()
            && self.here == controller.here()
            && self.opening == controller.gripper().opening()
    }
}

/// Starts a jog on `controller` (which must be at rest). `Ok(reason)`: started; `reason` is
/// why it ends short of what was asked (reported when it gets there). `Err`: refused.
pub(crate) fn start_jog(
    controller: &mut Controller,
    jog: &JogRequest,
) -> Result<Option<PendantError>, PendantError> {
    match jog.axis {
        Axis::Joint(joint) => {
            let q = controller.joints().to_vec();
            let robot = controller.effective_robot();
            let Some(spec) = robot.joints.get(joint) else {
                return Err(PendantError::NoSuchJoint {
                    joint: joint + 1,
                    count: robot.dof(),
                });
            };
            let sign = if jog.positive { 1.0 } else { -1.0 };
            let wanted = match jog.distance {
                Some(d) => q[joint] + sign * d,
                None => spec.limits[usize::from(jog.positive)],
            };
            move_joint(controller, joint, wanted, jog.speed, jog.distance.is_none())
        }
        axis => start_cartesian(controller, jog, axis),
    }
}

/// FREE mode, and joint jogs: joint `joint` to `wanted` (clamped to its limits) at jog speed.
/// `to_limit`: the target is the limit itself (a continuous jog), reported when reached.
pub(crate) fn move_joint(
    controller: &mut Controller,
    joint: usize,
    wanted: f64,
    speed: f64,
    to_limit: bool,
) -> Result<Option<PendantError>, PendantError> {
    let robot = controller.effective_robot();
    let Some(spec) = robot.joints.get(joint) else {
        return Err(PendantError::NoSuchJoint {
            joint: joint + 1,
            count: robot.dof(),
        });
    };
    let q0 = controller.joints().to_vec();
    let [lo, hi] = spec.limits;
    let target = wanted.clamp(lo, hi);
    let at_limit = PendantError::JointLimit {
        joint: joint + 1,
        limit: target,
    };
    let mut reason = (to_limit || target != wanted).then(|| at_limit.clone());
    if (target - q0[joint]).abs() < MIN_JOG {
        return match reason {
            Some(reason) => Err(reason),
            None => Ok(None),
        };
    }
    // The tool point's radius about the joint's axis (mm per rad), or 1 for a prismatic joint.
    let radius = jacobian(robot, &q0)
        .column(joint)
        .rows(0, 3)
        .norm()
        .max(1e-9);
    let revolute = spec.kind == JointKind::Revolute;
    let sweep = (target - q0[joint]).abs();
    let sweep_rad = if revolute { sweep.to_radians() } else { sweep };
    let at = |u: f64| {
        let mut q = q0.clone();
        q[joint] = q0[joint] + (target - q0[joint]) * u;
        forward(robot, &q)
    };
    let reach = gripper_reach(controller.world());
    let travel = Travel {
        tool: radius * sweep_rad,
        point: (radius + if revolute { reach } else { 0.0 }) * sweep_rad,
    };
    let opening = controller.gripper().opening();
    let mut target = target;
    if let Some((u, object)) = first_contact(controller.world(), opening, travel, at) {
        if u * sweep < MIN_JOG {
            return Err(PendantError::Contact { object });
        }
        target = q0[joint] + (target - q0[joint]) * u;
        reason = Some(PendantError::Contact { object });
    }
    // Joint speed: the override of the slower of the joint's own limit and the speed that
    // keeps the tool point at 250 mm/s.
    let cap = if revolute {
        (MANUAL_TOOL_SPEED / radius).to_degrees()
    } else {
        MANUAL_TOOL_SPEED
    };
    let percent = speed * (cap / spec.max_velocity).min(1.0);
    let mut q = q0;
    q[joint] = target;
    let request = MotionRequest::joint(q).with_speed_percent(percent);
    start_request(controller, &request).map_err(|err| err.0)?;
    Ok(reason)
}

/// A WORLD or TOOL jog along or about `axis`.
fn start_cartesian(
    controller: &mut Controller,
    jog: &JogRequest,
    axis: Axis,
) -> Result<Option<PendantError>, PendantError> {
    if !jog.mode.is_cartesian() {
        return Err(PendantError::WrongMode {
            what: format!("the {} axis cannot be jogged", axis.name()),
            mode: jog.mode.label(),
            help:
                "Cartesian axes are jogged in WORLD or TOOL mode; in JOINT mode the keys jog joints"
                    .into(),
        });
    }
    let start = controller.here();
    let component = axis.component().unwrap_or(0);
    let mut unit = Vector3::zeros();
    unit[component] = 1.0;
    // World axes, or the tool's axes at the start (fixed during the jog).
    let direction = match jog.mode {
        Mode::Tool => start.rotation * unit,
        _ => unit,
    };
    let sign = if jog.positive { 1.0 } else { -1.0 };
    let translation = axis.is_translation();
    let (tool_speed, rotation_speed) = (
        MANUAL_TOOL_SPEED * jog.speed / 100.0,
        MANUAL_ROTATION_SPEED * jog.speed / 100.0,
    );
    let mut length = match jog.distance {
        Some(d) => d,
        None if translation => {
            (2.0 * length_scale(controller.effective_robot())).min(tool_speed * HORIZON_TIME)
        }
        None => ROTATION_HORIZON.min(rotation_speed * HORIZON_TIME),
    };
    let pose_at = move |s: f64| -> Pose {
        if translation {
            let mut pose = start;
            pose.translation = Translation3::from(start.translation.vector + direction * s);
            pose
        } else {
            let turn =
                UnitQuaternion::from_axis_angle(&Unit::new_normalize(direction), s.to_radians());
            Pose::from_parts(start.translation, turn * start.rotation)
        }
    };
    let reach = gripper_reach(controller.world());
    let travel = if translation {
        Travel {
            tool: length,
            point: length,
        }
    } else {
        Travel {
            tool: 0.0,
            point: reach * length.to_radians(),
        }
    };
    let opening = controller.gripper().opening();
    let mut reason = None;
    if let Some((u, object)) = first_contact(controller.world(), opening, travel, |u| {
        pose_at(sign * length * u)
    }) {
        if u * length < MIN_JOG {
            return Err(PendantError::Contact { object });
        }
        length *= u;
        reason = Some(PendantError::Contact { object });
    }
    // The planner's rotation speed is a percentage of its nominal rotation speed.
    let nominal_rotation = crate::trajectory::PlanOptions::default().nominal_rotation_speed;
    let percent = (rotation_speed / nominal_rotation * 100.0).min(100.0);
    for _ in 0..SHORTEN_ATTEMPTS {
        let request = MotionRequest::line(pose_at(sign * length))
            .with_mmps(tool_speed)
            .with_speed_percent(percent);
        match start_request(controller, &request) {
            Ok(()) => return Ok(reason),
            Err(Refused(err, Some(fraction))) => {
                let shorter = length * fraction * 0.9;
                if shorter < MIN_SHORTENED_JOG || shorter >= length {
                    return Err(err);
                }
                length = shorter;
                reason = Some(err);
            }
            Err(Refused(err, None)) => return Err(err),
        }
    }
    Err(reason.unwrap_or(PendantError::Refused {
        reason: "the planner refused every shorter jog".into(),
    }))
}

/// A planner refusal, with the path fraction where it happens when there is one.
struct Refused(PendantError, Option<f64>);

fn start_request(controller: &mut Controller, request: &MotionRequest) -> Result<(), Refused> {
    match controller.start_request(request, 0) {
        Ok(()) => Ok(()),
        Err(MotionError::Plan(err)) => Err(refusal_of(err)),
        Err(other) => Err(Refused(
            PendantError::Refused {
                reason: other.to_string(),
            },
            None,
        )),
    }
}

fn refusal_of(err: PlanError) -> Refused {
    match err {
        PlanError::JointLimit {
            joint,
            min,
            max,
            value,
            ..
        } => Refused(
            PendantError::JointLimit {
                joint,
                limit: if value < min { min } else { max },
            },
            None,
        ),
        PlanError::PathJointLimit {
            fraction, joint, ..
        } => Refused(PendantError::PathJointLimit { joint }, Some(fraction)),
        PlanError::Singular {
            fraction, reason, ..
        } => Refused(PendantError::Singular { reason }, Some(fraction)),
        PlanError::ConfigurationChange {
            fraction, from, to, ..
        } => Refused(
            PendantError::ConfigurationChange { from, to },
            Some(fraction),
        ),
        PlanError::Unreachable { fraction, reason } => {
            Refused(PendantError::Unreachable { reason }, Some(fraction))
        }
        other => Refused(
            PendantError::Refused {
                reason: other.to_string(),
            },
            None,
        ),
    }
}

/// How far the tool point and any gripper point move (at most) over the whole path, mm.
#[derive(Debug, Clone, Copy)]
struct Travel {
    tool: f64,
    point: f64,
}

/// The farthest a gripper point (or the held box) is from the tool point, mm.
fn gripper_reach(world: &World) -> f64 {
    let g = world.geometry();
    let span = g.max_opening / 2.0 + g.finger_thickness;
    let fingers = g.finger_length.hypot(span);
    let held = world.held().map_or(0.0, |h| {
        let b = &world.boxes()[h.index];
        h.tool_t_box.translation.vector.norm() + b.half.norm()
    });
    fingers.max(held) + 1.0
}

/// The first point of the path `pose_at(u)`, u in [0, 1], where the gripper would press deeper
/// than [`CONTACT_PRESS`] (or than it already is at the start) into something: the largest u
/// before it, and the object's name. `None`: the whole path is free.
fn first_contact(
    world: &World,
    opening: f64,
    travel: Travel,
    pose_at: impl Fn(f64) -> Pose,
) -> Option<(f64, String)> {
    let depth = |u: f64| match world.probe(&pose_at(u), opening) {
        Probe::Touch { object, depth } => (depth, Some(object), 0.0),
        Probe::Clear(clearance) => (0.0, None, clearance),
    };
    let (start_depth, _, _) = depth(0.0);
    let limit = CONTACT_PRESS.max(start_depth + 1e-6);
    let fine = if travel.point > 0.0 {
        PROBE_STEP / travel.point
    } else {
        1.0
    };
    let mut u = 0.0;
    // The probes are bounded: each step is at least `fine` of the path (at most 2 · travel /
    // PROBE_STEP + 1 of them).
    while u < 1.0 {
        let (_, _, clearance) = depth(u);
        let step = if clearance > 0.0 {
            if travel.tool <= 0.0 {
                return None;
            }
            (clearance / travel.tool).max(fine)
        } else {
            fine
        };
        let next = (u + step).min(1.0);
        let (d, object, _) = depth(next);
        if d > limit {
            // Bisect for the last u at or under the limit (the depth is continuous along the
            // path).
            let (mut low, mut high) = (u, next);
            for _ in 0..40 {
                let mid = 0.5 * (low + high);
                if depth(mid).0 > limit {
                    high = mid;
                } else {
                    low = mid;
                }
            }
            let object = object.map(|o| world.object_name(o).to_string());
            return Some((low, object.unwrap_or_default()));
        }
        u = next;
    }
    None
}
