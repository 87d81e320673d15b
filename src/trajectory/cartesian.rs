//! Cartesian motions: straight lines and circular arcs of the tool point, orientation slerped,
//! planned by the six steps of the notes' section 9.1.
//!
//! 1. The path is analytic: a pose p(u), u ∈ [0, 1] ([`CartesianPath`]).
//! 2. A trapezoidal time law u(t) gives the tool speed along it (SPEED … MMPS, or SPEED % of the
//!    nominal tool speed; the tool's rotation is limited too), sampled at the control period.
//!    The quintic profile may be asked for instead.
//! 3. Each sample is solved by inverse kinematics near the previous sample, so the arm keeps its
//!    configuration (a change is an error, as V+ reports it).
//! 4. Joint speeds and accelerations come from the samples by the chain rule,
//!    q̇ = q′(u)·u̇ and q̈ = q″(u)·u̇² + q′(u)·ü, with q′ and q″ the divided differences of
//!    neighbouring samples; they are checked, together with the plain finite differences of the
//!    samples, against every joint's velocity and acceleration limit.
//! 5. Where a joint would exceed a limit the whole segment is slowed by time scaling: u(t) is
//!    replaced by u(t/k), which divides joint speeds by k and accelerations by k² on the same path.
//!    A segment that would need more than [`super::PlanOptions::max_slowdown`] crosses (or grazes)
//!    a singularity and is refused, with the fraction of the path where it happens. The few
//!    samples at the two ends of the path are checked first (`check_pass.rs`): when they alone
//!    need a slowdown, the segment is slowed by that much before every sample is checked.
//! 6. Samples are produced lazily by the cursor in `sample.rs`, the same code the check ran.

use std::sync::Arc;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::geometry::Pose;
use crate::robot::Robot;

use super::check_pass::Demand;
use super::cursor::Replay;
use super::error::PlanError;
use super::profile::TimeLaw;
use super::{MotionRequest, PlanOptions};

/// An arm configuration as words (`["righty", "above", "noflip"]`; unused slots empty), so that
/// it is cheap to compare on every sample and readable in an error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Configuration(pub [&'static str; 3]);

impl std::fmt::Display for Configuration {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let words: Vec<&str> = self.0.iter().copied().filter(|w| !w.is_empty()).collect();
        write!(f, "{}", words.join(" "))
    }
}

/// A solution found by following the path from the previous sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracked {
    pub q: Vec<f64>,
    /// When the solver followed the path continuously from the seed: the sign of a quantity
    /// that changes only across the singular surfaces between configurations (for a 6-joint
    /// arm, det J > 0). While it stays the same the configuration cannot have changed, so the
    /// planner need not ask. `None`: solved afresh; the planner checks the configuration.
    pub branch_sign: Option<bool>,
    /// The configuration of `q` when the solver knows it (it solved in that configuration's
    /// branch), so the planner need not ask [`CartesianSolver::configuration`].
    pub config: Option<Configuration>,
}

/// The inverse kinematics a Cartesian plan needs.
pub trait CartesianSolver: Send + Sync {
    /// The joint solution (deg, mm) for `target` closest to `seed`, inside the joint limits, in
    /// the configuration the solver was asked for. The error is a reason for the user.
    fn solve_near(&self, target: &Pose, seed: &[f64]) -> Result<Vec<f64>, String>;

    /// The solution for `target` continuing a path from the previous sample's `seed` (a few
    /// millimetres away): by default [`CartesianSolver::solve_near`]; a solver may track faster.
    fn track_near(&self, target: &Pose, seed: &[f64]) -> Result<Tracked, String> {
        self.solve_near(target, seed).map(|q| Tracked {
            q,
            branch_sign: None,
            config: None,
        })
    }

    /// [`CartesianSolver::track_near`] for a path that keeps the configuration `branch` (when
    /// known): a solver with closed-form branches may solve that one alone. `reuse` is a
    /// buffer the solver may return as [`Tracked::q`] (the caller's spare from an earlier
    /// sample, so that stepping a path need not allocate). By default the same as
    /// `track_near`.
    fn track_in_branch(
        &self,
        target: &Pose,
        seed: &[f64],
        _branch: Option<Configuration>,
        _reuse: Vec<f64>,
    ) -> Result<Tracked, String> {
        self.track_near(target, seed)
    }

    /// The solution for `target` in the configuration branch `branch` alone, each joint at the
    /// turn closest to `seed` but with no bound on its distance from `seed`, as
    /// [`CartesianSolver::track_in_branch`] solves it where it takes the branch's answer: for
    /// starting a cursor part-way along a path. `None` for a solver without closed-form
    /// branches (the default), or without a solution there inside the limits.
    fn solve_in_branch(
        &self,
        _target: &Pose,
        _seed: &[f64],
        _branch: Configuration,
    ) -> Option<Vec<f64>> {
        None
    }

    /// The arm configuration of `q`, `None` for arms without configurations.
    fn configuration(&self, q: &[f64]) -> Option<Configuration>;

    /// Whether `q` is at or very near a singular configuration (unknown: false).
    fn is_singular(&self, _q: &[f64]) -> bool {
        false
    }
}

/// APPRO loc, d: the pose `d` mm back along `loc`'s tool Z, `loc:TRANS(0,0,-d)`.
pub fn approach_pose(location: &Pose, distance: f64) -> Pose {
    location * Translation3::new(0.0, 0.0, -distance)
}

/// DEPART d: `d` mm back along the current tool Z, `HERE:TRANS(0,0,-d)`.
pub fn depart_pose(here: &Pose, distance: f64) -> Pose {
    approach_pose(here, distance)
}

/// DRAW dx, dy, dz: the current pose shifted along the world axes.
pub fn draw_pose(here: &Pose, dx: f64, dy: f64, dz: f64) -> Pose {
    Translation3::new(dx, dy, dz) * here
}

/// TDRAW dx, dy, dz: the current pose shifted along its own tool axes.
pub fn tool_draw_pose(here: &Pose, dx: f64, dy: f64, dz: f64) -> Pose {
    here * Translation3::new(dx, dy, dz)
}

/// Orientation interpolation by slerp: R(u) = R0 · exp(u · log(R0⁻¹ R1)), the shortest
/// rotation, written through the relative axis and angle so that a half turn is well defined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slerp {
    from: UnitQuaternion<f64>,
    to: UnitQuaternion<f64>,
    axis: Unit<Vector3<f64>>,
    /// rad, in [0, π].
    angle: f64,
}

impl Slerp {
    pub fn new(from: UnitQuaternion<f64>, to: UnitQuaternion<f64>) -> Self {
        let relative = from.inverse() * to;
        let (axis, angle) = relative.axis_angle().unwrap_or((Vector3::z_axis(), 0.0));
        Self {
            from,
            to,
            axis,
            angle,
        }
    }

    /// Total rotation, degrees.
    pub fn angle_deg(&self) -> f64 {
        self.angle.to_degrees()
    }

    pub fn at(&self, u: f64) -> UnitQuaternion<f64> {
        if u >= 1.0 {
            return self.to;
        }
        if self.angle == 0.0 {
            // A translation only (APPRO, DEPART, DRAW): the orientation stays, without the
            // sine and cosine of a zero angle per sample.
            return self.from;
        }
        self.from * UnitQuaternion::from_axis_angle(&self.axis, u * self.angle)
    }
}

/// The geometry of a Cartesian motion, a pose for every u ∈ [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub enum CartesianPath {
    Line {
        from: Vector3<f64>,
        to: Vector3<f64>,
        orientation: Slerp,
        target: Pose,
    },
    Arc {
        center: Vector3<f64>,
        radius: f64,
        /// Unit vector from the centre to the start.
        e1: Vector3<f64>,
        /// Unit vector in the arc's plane, 90° ahead of e1 in the direction of travel.
        e2: Vector3<f64>,
        /// rad, from the start through the via to the target, in (0, 2π).
        sweep: f64,
        orientation: Slerp,
        target: Pose,
    },
}

/// Below this distance (mm) two arc points count as coincident.
const COINCIDENT_MM: f64 = 1e-6;

impl CartesianPath {
    pub fn line(from: &Pose, to: &Pose) -> Self {
        Self::Line {
            from: from.translation.vector,
            to: to.translation.vector,
            orientation: Slerp::new(from.rotation, to.rotation),
            target: *to,
        }
    }

    /// The circle through the start, the via and the target, travelled start → via → target.
    pub fn arc(from: &Pose, via: &Pose, to: &Pose) -> Result<Self, PlanError> {
        let p0 = from.translation.vector;
        let pv = via.translation.vector;
        let p1 = to.translation.vector;
        let a = pv - p0;
        let b = p1 - p0;
        if a.norm() < COINCIDENT_MM || b.norm() < COINCIDENT_MM || (p1 - pv).norm() < COINCIDENT_MM
        {
            return Err(PlanError::CollinearArc { what: "coincident" });
        }
        let normal = a.cross(&b);
        // Relative test: the sine of the angle at the start between the two chords.
        if normal.norm() <= 1e-9 * a.norm() * b.norm() {
            return Err(PlanError::CollinearArc { what: "collinear" });
        }
        // Circumcentre of the triangle (p0, pv, p1):
        // c = p0 + (|a|² (b × n) + |b|² (n × a)) / (2 |n|²), n = a × b.
        let center = p0
            + (a.norm_squared() * b.cross(&normal) + b.norm_squared() * normal.cross(&a))
                / (2.0 * normal.norm_squared());
        let radius = (p0 - center).norm();
        let e1 = (p0 - center) / radius;
        // n = a × b orients the triangle p0 → pv → p1 counter-clockwise about n, so travelling
        // that way meets the via before the target.
        let e2 = normal.normalize().cross(&e1);
        let angle_of = |p: Vector3<f64>| {
            let r = p - center;
            let angle = r.dot(&e2).atan2(r.dot(&e1));
            if angle < 0.0 {
                angle + std::f64::consts::TAU
            } else {
                angle
            }
        };
        Ok(Self::Arc {
            center,
            radius,
            e1,
            e2,
            sweep: angle_of(p1),
            orientation: Slerp::new(from.rotation, to.rotation),
            target: *to,
        })
    }

    pub fn kind_name(&self) -> &'static str {
        match self {
            Self::Line { .. } => "line",
            Self::Arc { .. } => "arc",
        }
    }

    /// Length of the tool point's path, mm.
    pub fn length(&self) -> f64 {
        match self {
            Self::Line { from, to, .. } => (to - from).norm(),
            Self::Arc { radius, sweep, .. } => radius * sweep,
        }
    }

    pub fn orientation(&self) -> &Slerp {
        match self {
            Self::Line { orientation, .. } | Self::Arc { orientation, .. } => orientation,
        }
    }

    /// The pose at path fraction `u` (exactly the target at u >= 1).
    pub fn pose_at(&self, u: f64) -> Pose {
        match self {
            Self::Line {
                from,
                to,
                orientation,
                target,
            } => {
                if u >= 1.0 {
                    return *target;
                }
                let p = from + (to - from) * u;
                Isometry3::from_parts(Translation3::from(p), orientation.at(u))
            }
            Self::Arc {
                center,
                radius,
                e1,
                e2,
                sweep,
                orientation,
                target,
            } => {
                if u >= 1.0 {
                    return *target;
                }
                let angle = sweep * u;
                let p = center + (e1 * angle.cos() + e2 * angle.sin()) * *radius;
                Isometry3::from_parts(Translation3::from(p), orientation.at(u))
            }
        }
    }
}

/// A planned Cartesian motion: the path, its time law over u, and what stepping it needs.
#[derive(Clone)]
pub(crate) struct CartesianMotion {
    pub path: CartesianPath,
    pub law: TimeLaw,
    pub solver: Arc<dyn CartesianSolver>,
    pub start_q: Vec<f64>,
    pub start_config: Option<Configuration>,
    /// Whether the start is a singular pose (its configuration is then ambiguous).
    pub start_singular: bool,
    /// (sample index, joints) every [`CHECKPOINT_EVERY`] samples, for random access.
    pub checkpoints: Vec<(usize, Vec<f64>)>,
    /// The joints of the first samples as the last check pass solved them (at most
    /// [`super::cursor::REPLAY_SAMPLES`]), so that stepping the motion from its start does not
    /// solve them again.
    pub replay: Replay,
}

/// How often the check pass stores the joints, in samples: random access then solves at most
/// this many inverse kinematics.
pub(crate) const CHECKPOINT_EVERY: usize = 64;

impl CartesianMotion {
    /// A stop on the path from time `t`, at the law's deceleration, made softer where the
    /// joints need it (the brake starts at the speed the motion has at `t`), for the motion
    /// followed `rate` times faster than planned
    /// at `t` (1 as planned; more after a monitor speed raised mid-motion): the brake starts at `rate` times the planned
    /// path speed, and its deceleration is the law's own divided by `rate²` (what the planner's
    /// time scaling allowed at that speed), made softer where the joints need it.
    pub fn stop_from_scaled(&self, robot: &Robot, t: f64, rate: f64, dt: f64) -> CartesianMotion {
        let start_q = super::sample::sample_at_cartesian(self, robot, t, dt).q;
        let mut stop = self.clone();
        stop.replay = Replay::default();
        stop.start_singular = self.solver.is_singular(&start_q);
        stop.start_q = start_q;
        let mut decel = self.law.max_decel();
        if rate > 1.0 {
            decel /= rate * rate;
        }
        let brake = |decel: f64| {
            self.law
                .brake_from_scaled(t, rate, decel)
                .rounded_to_period(dt)
        };
        stop.law = brake(decel);
        for _ in 0..4 {
            match stop.check(robot, dt) {
                Ok(demand) if demand.factor > 1.0 => {
                    decel /= demand.factor * demand.factor * 1.01;
                    stop.law = brake(decel);
                }
                // Within limits, or a failure the original motion would have met anyway.
                _ => break,
            }
        }
        stop
    }

    /// The planned speed of the tool point along the path at `t`, mm/s.
    pub fn tool_speed_at(&self, t: f64) -> f64 {
        self.law.state(t).velocity.abs() * self.path.length()
    }
}

/// Step 1 to 5: time law, per-sample IK, check, time scaling.
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan_path(
    robot: &Robot,
    solver: Arc<dyn CartesianSolver>,
    start: &[f64],
    path: CartesianPath,
    request: &MotionRequest,
    speed: f64,
    accel: f64,
    decel: f64,
    options: &PlanOptions,
) -> Result<CartesianMotion, PlanError> {
    let tool_speed = match request.speed.mmps {
        Some(mmps) if mmps.is_finite() && mmps > 0.0 => mmps,
        Some(mmps) => {
            return Err(PlanError::BadSetting {
                setting: "SPEED ... MMPS",
                value: mmps,
            });
        }
        None => options.nominal_tool_speed.unwrap_or(robot.max_tool_speed) * speed,
    };
    // Limits on u̇ and ü from the tool's linear and rotational limits.
    let length = path.length();
    let rotation = path.orientation().angle_deg();
    if let Some(value) = [length, rotation].into_iter().find(|v| !v.is_finite()) {
        return Err(PlanError::NotFinite {
            what: "the length of the path",
            value,
        });
    }
    let mut nu = f64::INFINITY;
    let mut alpha_accel = f64::INFINITY;
    let mut alpha_decel = f64::INFINITY;
    for (distance, velocity, acceleration) in [
        (length, tool_speed, options.nominal_tool_accel),
        (
            rotation,
            options.nominal_rotation_speed * speed,
            options.nominal_rotation_accel,
        ),
    ] {
        if distance > 1e-9 {
            nu = nu.min(velocity / distance);
            alpha_accel = alpha_accel.min(acceleration * accel / distance);
            alpha_decel = alpha_decel.min(acceleration * decel / distance);
        }
    }
    // The trapezoid (the default) gives constant tool speed in the cruise; the quintic a
    // smooth start and stop along the same path.
    let law = if nu.is_finite() {
        TimeLaw::fastest(request.profile, 1.0, nu, alpha_accel, alpha_decel)
    } else {
        TimeLaw::fastest(request.profile, 0.0, 1.0, 1.0, 1.0)
    };
    // Before any sample is solved: the check of every sample costs in proportion to the
    // duration.
    super::check_duration(law.duration())?;
    let mut motion = CartesianMotion {
        path,
        law: law.rounded_to_period(options.dt),
        start_config: solver.configuration(start),
        start_singular: solver.is_singular(start),
        solver,
        start_q: start.to_vec(),
        checkpoints: Vec::new(),
        replay: Replay::default(),
    };
    // A little headroom so that the re-sampled grid after scaling stays inside the limits.
    const HEADROOM: f64 = 1.002;
    let slowed = |law: &TimeLaw, factor: f64| {
        let law = law
            .time_scaled(factor * HEADROOM)
            .rounded_to_period(options.dt);
        super::check_duration(law.duration()).map(|()| law)
    };
    let mut slowdown = 1.0;
    // The ends first: a line or arc from rest to rest starts and ends its ramps there, where
    // its joint accelerations are usually the largest (on every slowed motion of the sample
    // programs the worst sample is the first or the last). When the ends alone need the motion
    // slowed, the check of every sample at the fastest law could only find that much or more:
    // it is skipped, and the loop below checks the slowed motion (and slows it further if a
    // sample elsewhere needs it). Where the worst sample is at an end, the result is the one the
    // check of every sample would have given, to the bit.
    if let Some(demand) = motion.ends_demand(robot, options.dt)
        && demand.factor > 1.0
        && demand.factor <= options.max_slowdown
    {
        slowdown = demand.factor;
        motion.law = slowed(&motion.law, demand.factor)?;
    }
    for _ in 0..6 {
        let demand = motion
            .check(robot, options.dt)
            .map_err(|failure| failure.into_error(robot, options.max_slowdown))?;
        let factor = demand.factor;
        if factor <= 1.0 {
            return Ok(motion);
        }
        slowdown *= factor;
        if slowdown > options.max_slowdown {
            return Err(too_slow(&demand, slowdown, options.max_slowdown));
        }
        motion.law = slowed(&motion.law, factor)?;
    }
    // Scaling converges in a round or two for a path the solver follows smoothly (joint speeds
    // scale with 1/k, accelerations with 1/k²); one that still needs more is turning a joint
    // back abruptly, which only an unbounded slowdown would make smooth.
    let demand = motion
        .check(robot, options.dt)
        .map_err(|failure| failure.into_error(robot, options.max_slowdown))?;
    if demand.factor <= 1.0 {
        return Ok(motion);
    }
    Err(too_slow(
        &demand,
        slowdown * demand.factor,
        options.max_slowdown,
    ))
}

fn too_slow(demand: &Demand, slowdown: f64, max_slowdown: f64) -> PlanError {
    PlanError::Singular {
        fraction: demand.worst_fraction,
        joint: demand.worst_joint + 1,
        reason: format!(
            "joint {} would need the motion slowed {slowdown:.0} times (at most {max_slowdown} allowed)",
            demand.worst_joint + 1,
            slowdown = crate::numtext::Num(slowdown),
            max_slowdown = crate::numtext::Num(max_slowdown)
        ),
    }
}
