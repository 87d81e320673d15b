//! Continuous-path blending (V+ `CP`): the next motion starts while the previous one
//! decelerates, and the two velocity profiles overlap.
//!
//! Over the overlap of `n` control periods the commanded motion is the superposition of the
//! two planned motions, the previous one's deceleration and the next one's acceleration
//! running at the same time (the notes' parabolic link between two trapezoids, figure 9.17):
//!
//! - two straight lines or arcs blend in Cartesian space: the tool position is
//!   `p1(t) + p2(τ) − p2(0)` and its orientation `R1(t) · R2(0)⁻¹ · R2(τ)` (the next motion's
//!   rotation so far, applied after the previous one's), solved by inverse kinematics per
//!   sample in the path's configuration;
//! - any pair with a joint-interpolated motion blends in joint space: `q1(t) + q2(τ) − q2(0)`.
//!
//! Here `t` runs over the previous motion's last `n` periods and `τ = t − t_s` over the next
//! motion's first `n`, where `t_s` is the time (in the previous motion's clock) at which the
//! next motion starts. The overlap is the shorter of the previous motion's deceleration and the
//! next motion's acceleration, in whole periods, so that each ramp overlaps only the other's
//! ramp; a blend is thus a pure sum of two planned motions, with no new profile.
//!
//! The blended samples are checked like every other sample: each joint's velocity and
//! acceleration (planned and by finite differences, across both ends of the blend), and the
//! tool speed, which may never exceed its speed at the two ends of the blend. A blend that does
//! not pass is first made gentler (both ramps longer and softer, see [`plan_blend`]: on
//! trapezoids the two ramps' accelerations add up over the overlap, which no shorter overlap
//! changes), then shortened (the overlap halved) until one passes; when not even one period
//! passes, there is no blend and the previous motion ends at rest. So is a motion that takes
//! less than the V+ minimum segment times (32 ms straight, 16 ms joint-interpolated).
//!
//! The corner: for two lines whose ramps are at tool accelerations `d` (the previous one's
//! deceleration) and `a` (the next one's acceleration), overlapping for `T`, the tool passes the
//! corner at a distance of at most `|e2 − e1| · a·d·T² / (2 (√a + √d)²)`, where `e1`, `e2` are
//! the unit directions of the two lines: `sin(θ/2) · a·T²/4` for `a = d` and a turn of θ, with
//! equality then (the closest point is the middle of the overlap).

use std::sync::Arc;

use nalgebra::{Isometry3, Translation3};

use crate::geometry::Pose;
use crate::kinematics::forward;

use super::cartesian::CartesianMotion;
use super::check_pass::DemandScan;
use super::joint::{JointBrake, JointLine};
use super::profile::{TimeLaw, Trapezoid};
use super::sample::Sample;
use super::{Motion, MotionRequest, PlanOptions, Trajectory};

/// The shortest straight-line or circular motion that takes part in a transition, s (the V+
/// Language User's Guide: straight-line segments of less than about 32 ms each stop
/// momentarily).
pub const MIN_CARTESIAN_SEGMENT: f64 = 0.032;
/// The shortest joint-interpolated motion that takes part in a transition, s (about 16 ms).
pub const MIN_JOINT_SEGMENT: f64 = 0.016;
/// The longest overlap kept, in control periods (4.1 s at 4 ms): its samples are stored.
pub const MAX_BLEND_PERIODS: usize = 1024;

/// How a blend is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlendSpace {
    /// Joint values summed (a joint-interpolated motion takes part).
    Joint,
    /// Tool poses composed, inverse kinematics per sample (two lines or arcs).
    Cartesian,
}

/// Why two motions are not blended (the previous one then ends at rest).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoBlend {
    /// One of them cannot take part: a stop, a via-point spline, a motion of no length.
    NotBlendable,
    /// One of them takes less than [`MIN_CARTESIAN_SEGMENT`] or [`MIN_JOINT_SEGMENT`].
    TooShort,
    /// No whole period of overlap is left before the previous motion ends (or it is still in
    /// its own blend).
    NoRoom,
    /// Not even one period of overlap stays within the limits (or in the configuration).
    Limits,
}

/// A planned transition: enter [`Blend::trajectory`] when the previous motion's clock
/// reaches [`Blend::start`].
#[derive(Clone)]
pub struct Blend {
    /// When the next motion starts, in the previous motion's clock (whole periods), s.
    pub start: f64,
    /// How long the two motions overlap, s.
    pub overlap: f64,
    /// The next motion entered from the previous one at `start`: its first `overlap` seconds
    /// are the blend, the rest is the next motion as planned. It starts in the state the
    /// previous motion has at `start` and lasts as long as the next motion.
    pub trajectory: Trajectory,
    /// The previous motion planned again (a gentler deceleration) to be followed from now on
    /// instead of the one in progress, whose clock is still at 0; `None`: keep it.
    pub replaces_previous: Option<Trajectory>,
}

/// The next motion with the blend it is entered by (see the module documentation).
pub(crate) struct BlendedMotion {
    /// The next motion as planned (never itself blended).
    pub body: Trajectory,
    /// The previous motion (the one it was entered from, never itself blended).
    pub previous: Trajectory,
    /// `t_s`: the start of the blend in `previous`'s clock.
    pub start: f64,
    /// The overlap, periods.
    pub overlap: usize,
    pub space: BlendSpace,
    /// The samples at t = k·dt for k = 0..=overlap (k = 0: the previous motion's state at
    /// `start`), as checked.
    pub samples: Vec<Sample>,
}

/// What a motion is, for blending.
#[derive(Clone, Copy)]
enum Segment<'a> {
    Joint(&'a JointLine),
    Cartesian(&'a CartesianMotion),
}

fn segment(trajectory: &Trajectory) -> Option<Segment<'_>> {
    match trajectory.motion() {
        Motion::Joint(line) => Some(Segment::Joint(line)),
        Motion::Cartesian(c) if !matches!(c.law, TimeLaw::Brake(_)) => Some(Segment::Cartesian(c)),
        _ => None,
    }
}

fn ramp(law: &TimeLaw, decelerating: bool) -> f64 {
    match law {
        TimeLaw::Trapezoid(p) if decelerating => p.t_decel,
        TimeLaw::Trapezoid(p) => p.t_accel,
        TimeLaw::Quintic(q) => 0.5 * q.duration,
        TimeLaw::Brake(b) => b.duration(),
    }
}

impl Segment<'_> {
    /// The time the motion's profile takes to decelerate (or accelerate), s.
    fn ramp(&self, decelerating: bool) -> f64 {
        match self {
            Segment::Joint(line) => line
                .laws
                .iter()
                .map(|law| ramp(law, decelerating))
                .fold(0.0, f64::max),
            Segment::Cartesian(c) => ramp(&c.law, decelerating),
        }
    }

    /// Whether the motion never cruises (a triangle: its ramps meet).
    fn is_triangle(&self) -> bool {
        let triangle = |law: &TimeLaw| matches!(law, TimeLaw::Trapezoid(p) if p.distance > 0.0 && p.is_triangle());
        match self {
            Segment::Joint(line) => line.laws.iter().any(triangle),
            Segment::Cartesian(c) => triangle(&c.law),
        }
    }

    fn shortest(&self) -> f64 {
        match self {
            Segment::Joint(_) => MIN_JOINT_SEGMENT,
            Segment::Cartesian(_) => MIN_CARTESIAN_SEGMENT,
        }
    }
}

/// Plans the transition from `previous` into `next`, which must have been planned by `request`
/// (with `options`) from the joints where `previous` ends. `earliest`: the previous motion's
/// clock now (a blend cannot start in the past). `previous` may itself have been entered by a
/// blend; the new one then starts after that one has ended. `previous_request`: the request
/// `previous` was planned by, if known (a plain motion), so that it may be planned again
/// while its clock is still at 0.
///
/// The attempts, the first within the limits wins: the two motions as planned, overlapping
/// for the shorter of the two ramps; the same with both ramps made gentler, about twice, then
/// four times as long as the longer of them (the previous motion planned again with a lower
/// deceleration, or, under way, decelerating sooner and more softly from its cruise; the next
/// one planned again with a lower acceleration; their other ramps as asked); the planned
/// motions with the overlap halved again and again.
pub fn plan_blend(
    previous: &Trajectory,
    previous_request: Option<&MotionRequest>,
    earliest: f64,
    next: &Trajectory,
    request: &MotionRequest,
    options: &PlanOptions,
) -> Result<Blend, NoBlend> {
    let (prev, entry_end) = match previous.motion() {
        Motion::Blended(b) => (&b.body, b.overlap as f64 * previous.dt()),
        _ => (previous, 0.0),
    };
    let dt = prev.dt();
    let (Some(first), Some(second)) = (segment(prev), segment(next)) else {
        return Err(NoBlend::NotBlendable);
    };
    if prev.duration() <= 0.0 || next.duration() <= 0.0 || (next.dt() - dt).abs() > 1e-12 {
        return Err(NoBlend::NotBlendable);
    }
    // The durations are whole periods: compare with half a period of slack.
    if prev.duration() < first.shortest() - 1e-9 || next.duration() < second.shortest() - 1e-9 {
        return Err(NoBlend::TooShort);
    }
    let lower = earliest.max(entry_end);
    let space = match (first, second) {
        (Segment::Cartesian(_), Segment::Cartesian(_)) => BlendSpace::Cartesian,
        _ => BlendSpace::Joint,
    };
    let (decel, accel) = (first.ramp(true), second.ramp(false));
    let ideal = decel.min(accel);
    let plain = |overlap: usize| Candidate {
        prev: prev.clone(),
        next: next.clone(),
        start_index: periods(prev, dt) - overlap,
        overlap,
    };
    let mut overlap = overlap_bound(prev, next, ideal, lower, dt);
    if overlap == 0 {
        return Err(NoBlend::NoRoom);
    }
    if let Some(blend) = plain(overlap).attempt(space) {
        return Ok(blend);
    }
    let replanning = Replanning {
        previous: previous_request
            .filter(|_| earliest <= 0.0 && entry_end == 0.0)
            .map(|request| (request, prev.sample_at(0.0).q)),
        next: request,
        next_start: next.sample_at(0.0).q,
        options,
    };
    let triangles = (first.is_triangle(), second.is_triangle());
    let stop_between = prev.duration() + next.duration();
    for stretch in [2.0, 4.0] {
        let Some((prev, replaced, next)) =
            gentler(prev, &replanning, (decel, accel, stretch), triangles)
        else {
            continue;
        };
        let (Some(first), Some(second)) = (segment(&prev), segment(&next)) else {
            continue;
        };
        let overlap = if replaced {
            overlap_bound(
                &prev,
                &next,
                first.ramp(true).min(second.ramp(false)),
                lower,
                dt,
            )
        } else {
            // Decelerating sooner, the previous motion leaves the one under way where its
            // gentler ramp starts: the blend must start no later, so it covers that ramp.
            let covering = (first.ramp(true) / dt - 1e-9).ceil() as usize;
            let bound = overlap_bound(&prev, &next, covering as f64 * dt, lower, dt);
            if bound < covering {
                continue;
            }
            covering
        };
        // Gentler ramps take longer: worth it only if the pair still ends sooner than with a
        // stop between the motions as planned.
        let together = prev.duration() + next.duration() - overlap as f64 * dt;
        if overlap == 0 || together > stop_between - 1e-9 {
            continue;
        }
        let candidate = Candidate {
            start_index: periods(&prev, dt) - overlap,
            prev: prev.clone(),
            next,
            overlap,
        };
        if let Some(mut blend) = candidate.attempt(space) {
            blend.replaces_previous = replaced.then_some(prev);
            return Ok(blend);
        }
    }
    loop {
        overlap /= 2;
        if overlap == 0 {
            return Err(NoBlend::Limits);
        }
        if let Some(blend) = plain(overlap).attempt(space) {
            return Ok(blend);
        }
    }
}

fn periods(trajectory: &Trajectory, dt: f64) -> usize {
    (trajectory.duration() / dt).round() as usize
}

/// The overlap for a blend of `ideal` seconds ending where `prev` ends, in whole periods: not
/// before `lower`, with a sample of each motion on both sides, at most [`MAX_BLEND_PERIODS`].
fn overlap_bound(prev: &Trajectory, next: &Trajectory, ideal: f64, lower: f64, dt: f64) -> usize {
    let room = ((prev.duration() - lower) / dt + 1e-9).floor();
    ((ideal / dt + 1e-9).floor().min(room).max(0.0) as usize)
        .min(MAX_BLEND_PERIODS)
        .min(periods(prev, dt).saturating_sub(1))
        .min(periods(next, dt).saturating_sub(2))
}

/// Two motions to blend: `prev` (which ends at sample `start_index + overlap`) and `next`,
/// overlapping for `overlap` periods.
struct Candidate {
    prev: Trajectory,
    next: Trajectory,
    start_index: usize,
    overlap: usize,
}

impl Candidate {
    fn attempt(self, space: BlendSpace) -> Option<Blend> {
        let dt = self.prev.dt();
        let samples = blended_samples(
            &self.prev,
            &self.next,
            self.start_index,
            self.overlap,
            space,
        )?;
        let start = self.start_index as f64 * dt;
        let motion = BlendedMotion {
            body: self.next,
            start,
            overlap: self.overlap,
            space,
            samples,
            previous: self.prev,
        };
        Some(Blend {
            start,
            replaces_previous: None,
            overlap: self.overlap as f64 * dt,
            trajectory: Trajectory {
                robot: motion.previous.shared_robot().clone(),
                dt,
                motion: Motion::Blended(Arc::new(motion)),
            },
        })
    }
}

/// A trapezoid that starts decelerating `earlier` seconds sooner and stops `earlier` later, as
/// gently as that takes (the same acceleration and cruise before; `None` when the cruise is too
/// short for it, or for another profile). A law of no distance is kept.
fn decelerating_sooner(law: &TimeLaw, earlier: f64) -> Option<TimeLaw> {
    let TimeLaw::Trapezoid(p) = law else {
        return None;
    };
    if p.distance == 0.0 || p.peak_velocity == 0.0 {
        return Some(*law);
    }
    let t_cruise = p.t_cruise - earlier;
    if t_cruise < 0.0 {
        return None;
    }
    // The same distance: the longer ramp covers v·earlier more, the cruise v·earlier less.
    let t_decel = p.t_decel + 2.0 * earlier;
    Some(TimeLaw::Trapezoid(Trapezoid {
        t_cruise,
        t_decel,
        decel: p.peak_velocity / t_decel,
        ..*p
    }))
}

/// Where the motions of the gentler attempts come from.
struct Replanning<'a> {
    /// The request that planned the previous motion, when it may be planned again (its
    /// clock still at 0: nothing of it has run), and the joints it starts from.
    previous: Option<(&'a MotionRequest, Vec<f64>)>,
    /// The request of the next motion and the joints it starts from.
    next: &'a MotionRequest,
    next_start: Vec<f64>,
    options: &'a PlanOptions,
}

/// The gentler attempt: both ramps made to take about `stretch` times the longer of `decel`
/// (the previous motion's deceleration) and `accel` (the next one's acceleration). The
/// previous motion is planned again with a lower deceleration when nothing of it has run yet,
/// else it decelerates sooner and more gently from its cruise; the next one is planned again
/// with a lower acceleration. `None` when that cannot be done (a previous motion under way
/// without the cruise for it, a plan that fails).
fn gentler(
    prev: &Trajectory,
    replanning: &Replanning,
    (decel, accel, stretch): (f64, f64, f64),
    (prev_is_triangle, next_is_triangle): (bool, bool),
) -> Option<(Trajectory, bool, Trajectory)> {
    let dt = prev.dt();
    let target = stretch * decel.max(accel);
    // An acceleration lower by `ratio` of the ramp's time: in proportion with a cruise (the
    // same speed reached), squared for a triangle (whose ramp grows with the square root).
    let lowered = |percent: f64, ratio: f64, triangle: bool| {
        let ratio = ratio.min(1.0);
        percent.min(100.0) * if triangle { ratio * ratio } else { ratio }
    };
    let (prev, replaced) = if target <= decel {
        (prev.clone(), false)
    } else if let Some((request, start)) = &replanning.previous {
        let mut gentle = (*request).clone();
        gentle.decel_percent = lowered(request.decel_percent, decel / target, prev_is_triangle);
        (
            super::plan(prev.robot(), start, &gentle, replanning.options).ok()?,
            true,
        )
    } else {
        // Under way: start decelerating `later` whole periods sooner, ending as much later.
        let later = ((target - decel) / (2.0 * dt) - 1e-9).ceil().max(1.0) * dt;
        let motion = match prev.motion() {
            Motion::Joint(line) => Motion::Joint(JointLine {
                laws: line
                    .laws
                    .iter()
                    .map(|law| decelerating_sooner(law, later))
                    .collect::<Option<Vec<_>>>()?,
                ..line.clone()
            }),
            Motion::Cartesian(c) => {
                let mut softer = (**c).clone();
                softer.law = decelerating_sooner(&c.law, later)?;
                softer.replay = Default::default();
                Motion::Cartesian(Arc::new(softer))
            }
            _ => return None,
        };
        let prev = Trajectory {
            robot: prev.shared_robot().clone(),
            dt,
            motion,
        };
        (prev, false)
    };
    let next = if target <= accel {
        super::plan(
            prev.robot(),
            &replanning.next_start,
            replanning.next,
            replanning.options,
        )
        .ok()?
    } else {
        let mut gentle = replanning.next.clone();
        gentle.accel_percent = lowered(gentle.accel_percent, accel / target, next_is_triangle);
        super::plan(
            prev.robot(),
            &replanning.next_start,
            &gentle,
            replanning.options,
        )
        .ok()?
    };
    Some((prev, replaced, next))
}

/// The pose of a Cartesian motion's path at `t` of its clock.
fn path_pose(motion: &CartesianMotion, t: f64) -> Pose {
    motion.path.pose_at(motion.law.state(t).position)
}

/// The previous motion's pose `first` with the next one's progress from `next_start` to
/// `second` added: translation summed, rotation applied after.
fn compose(first: &Pose, second: &Pose, next_start: &Pose) -> Pose {
    let translation =
        first.translation.vector + (second.translation.vector - next_start.translation.vector);
    let rotation = first.rotation * (next_start.rotation.inverse() * second.rotation);
    Isometry3::from_parts(Translation3::from(translation), rotation)
}

/// The blend's samples k = 0..=overlap when every one is within the limits, the path
/// solvable in the configuration and the tool no faster than at the blend's two ends.
fn blended_samples(
    prev: &Trajectory,
    next: &Trajectory,
    start_index: usize,
    overlap: usize,
    space: BlendSpace,
) -> Option<Vec<Sample>> {
    let dt = prev.dt();
    let robot = prev.robot();
    let dof = robot.dof();
    // The previous motion from one period before the blend (k = -1) to its end (k = overlap),
    // the next from its start to two periods after the blend (τ index overlap + 2). A
    // Cartesian blend reads the previous motion's two samples before it, the next one's start
    // and two samples after it (the poses in between come from the paths).
    let (before, after, tail) = match space {
        BlendSpace::Joint => {
            let before: Vec<Sample> = prev
                .samples_from(start_index - 1)
                .take(overlap + 2)
                .collect();
            let after: Vec<Sample> = next.samples().take(overlap + 3).collect();
            if before.len() < overlap + 2 || after.len() < overlap + 3 {
                return None;
            }
            let tail = after[overlap + 1..].to_vec();
            (before, after, tail)
        }
        BlendSpace::Cartesian => {
            let before: Vec<Sample> = prev.samples_from(start_index - 1).take(2).collect();
            let after: Vec<Sample> = next.samples().take(1).collect();
            let tail: Vec<Sample> = next.samples_from(overlap + 1).take(2).collect();
            if before.len() < 2 || after.is_empty() || tail.len() < 2 {
                return None;
            }
            (before, after, tail)
        }
    };
    let next_start = &after[0];
    let mut samples = Vec::with_capacity(overlap + 1);
    let mut first = before[1].clone();
    first.t = 0.0;
    samples.push(first);
    match space {
        BlendSpace::Joint => {
            for k in 1..=overlap {
                let (a, b) = (&before[k + 1], &after[k]);
                let mut q = vec![0.0; dof];
                let mut qd = vec![0.0; dof];
                let mut qdd = vec![0.0; dof];
                for j in 0..dof {
                    q[j] = a.q[j] + (b.q[j] - next_start.q[j]);
                    qd[j] = a.qd[j] + b.qd[j];
                    qdd[j] = a.qdd[j] + b.qdd[j];
                }
                if !q
                    .iter()
                    .zip(&robot.joints)
                    .all(|(v, j)| j.within_limits(*v))
                {
                    return None;
                }
                samples.push(Sample {
                    t: k as f64 * dt,
                    tool_pose: forward(robot, &q),
                    q,
                    qd,
                    qdd,
                    fraction: b.fraction,
                });
            }
        }
        BlendSpace::Cartesian => {
            let (Motion::Cartesian(c1), Motion::Cartesian(c2)) = (prev.motion(), next.motion())
            else {
                return None;
            };
            let start = start_index as f64 * dt;
            let reference = if c2.start_singular {
                None
            } else {
                c2.start_config
            };
            let solver = &c2.solver;
            let mut guess = vec![0.0; dof];
            for k in 1..=overlap {
                let tau = k as f64 * dt;
                // The next motion's state at τ, as its own samples have it (its fraction).
                let state = c2.law.state(tau);
                let pose = compose(
                    &path_pose(c1, start + tau),
                    &c2.path.pose_at(state.position),
                    &next_start.tool_pose,
                );
                // The guess: the line through the two samples before.
                let seed = &samples[k - 1].q;
                let earlier = if k >= 2 {
                    &samples[k - 2].q
                } else {
                    &before[0].q
                };
                for ((g, s), e) in guess.iter_mut().zip(seed).zip(earlier) {
                    *g = 2.0 * s - e;
                }
                let tracked = solver
                    .track_in_branch(&pose, &guess, reference, Vec::with_capacity(dof))
                    .ok()?;
                let q = tracked.q;
                if !q
                    .iter()
                    .zip(&robot.joints)
                    .all(|(v, j)| v.is_finite() && j.within_limits(*v))
                {
                    return None;
                }
                if let Some(reference) = reference {
                    let now = tracked.config.or_else(|| solver.configuration(&q));
                    if now.is_some_and(|now| now != reference) {
                        return None;
                    }
                }
                samples.push(Sample {
                    t: tau,
                    q,
                    qd: vec![0.0; dof],
                    qdd: vec![0.0; dof],
                    tool_pose: pose,
                    fraction: state.position,
                });
            }
            // Speeds and accelerations by central differences over the neighbouring samples.
            for k in 1..=overlap {
                let (done, rest) = samples.split_at_mut(k);
                let minus = &done[k - 1].q;
                let (sample, later) = rest.split_first_mut()?;
                let plus = later.first().map_or(&tail[0].q, |s| &s.q);
                for j in 0..dof {
                    sample.qd[j] = (plus[j] - minus[j]) / (2.0 * dt);
                    sample.qdd[j] = (plus[j] - 2.0 * sample.q[j] + minus[j]) / (dt * dt);
                }
            }
        }
    }
    within_limits(prev, &before[..2], &samples, &tail).then_some(samples)
}

/// Every joint within its velocity and acceleration limits at every blended sample and at the
/// samples on both sides of the blend (whose finite differences now reach into it), and the
/// tool no faster during the blend than just before and just after it. `before`: the previous
/// motion's samples at k = -1 and 0; `tail`: the next motion's at k = overlap + 1 and + 2.
fn within_limits(
    prev: &Trajectory,
    before: &[Sample],
    samples: &[Sample],
    tail: &[Sample],
) -> bool {
    let robot = prev.robot();
    let dt = prev.dt();
    let overlap = samples.len() - 1;
    // k = -1, 0 (before), 1..=overlap (samples), overlap + 1, overlap + 2 (tail).
    let at = |k: usize| -> &Sample {
        match k {
            0 => &before[0],
            1 => &before[1],
            k if k <= overlap + 1 => &samples[k - 1],
            k => &tail[k - overlap - 2],
        }
    };
    let last = overlap + 3;
    let mut scan = DemandScan::for_robot(robot, dt, false);
    scan.seed(&at(0).q, &at(0).qd);
    for k in 1..last {
        let sample = at(k);
        scan.sample(
            &sample.q,
            &at(k + 1).q,
            &sample.qd,
            &sample.qdd,
            sample.fraction,
        );
    }
    if scan.demand().factor > 1.0 {
        return false;
    }
    let speed = |k: usize| {
        (at(k).tool_pose.translation.vector - at(k - 1).tool_pose.translation.vector).norm() / dt
    };
    let bound = speed(1).max(speed(last)) * (1.0 + 1e-6) + 1e-9;
    (2..last).all(|k| speed(k) <= bound)
}

impl BlendedMotion {
    /// The joint values where the next motion started from (the previous motion's end).
    fn next_start(&self) -> Sample {
        self.body.sample_at(0.0)
    }

    /// The state at `t` (0..=overlap·dt) of the composite clock, into `out`: the checked
    /// sample on the grid, else the blend evaluated there (a clock slowed by the monitor
    /// speed).
    pub(super) fn sample_into(&self, t: f64, dt: f64, out: &mut Sample) {
        let on_grid = (t / dt).round();
        if (t - on_grid * dt).abs() < 1e-9 && (on_grid as usize) < self.samples.len() {
            out.clone_from(&self.samples[on_grid as usize]);
            return;
        }
        let robot = self.body.robot();
        let below = ((t / dt).floor() as usize).min(self.overlap.saturating_sub(1));
        let (low, high) = (&self.samples[below], &self.samples[below + 1]);
        let weight = ((t - low.t) / dt).clamp(0.0, 1.0);
        let mix = |a: &[f64], b: &[f64]| -> Vec<f64> {
            a.iter().zip(b).map(|(x, y)| x + (y - x) * weight).collect()
        };
        let (q, tool_pose) = match (self.space, self.previous.motion(), self.body.motion()) {
            (BlendSpace::Cartesian, Motion::Cartesian(c1), Motion::Cartesian(c2)) => {
                let start = path_pose(c2, 0.0);
                let pose = compose(&path_pose(c1, self.start + t), &path_pose(c2, t), &start);
                let q = c2
                    .solver
                    .solve_near(&pose, &low.q)
                    .unwrap_or_else(|_| mix(&low.q, &high.q));
                (q, pose)
            }
            _ => {
                let (a, b, s) = (
                    self.previous.sample_at(self.start + t),
                    self.body.sample_at(t),
                    self.next_start(),
                );
                let q: Vec<f64> = (0..a.q.len()).map(|j| a.q[j] + b.q[j] - s.q[j]).collect();
                let pose = forward(robot, &q);
                (q, pose)
            }
        };
        *out = Sample {
            t,
            q,
            qd: mix(&low.qd, &high.qd),
            qdd: mix(&low.qdd, &high.qdd),
            tool_pose,
            fraction: low.fraction + (high.fraction - low.fraction) * weight,
        };
    }

    /// A stop from `t` within the blend: every joint brakes along its current velocity
    /// (`rate` times the planned one) in joint space.
    pub(super) fn stop_from(&self, t: f64, rate: f64, dt: f64) -> JointBrake {
        let mut state = Sample::empty();
        self.sample_into(t, dt, &mut state);
        state.qd.iter_mut().for_each(|v| *v *= rate);
        JointBrake::new(self.body.robot(), &state.q, &state.qd, dt)
    }

    /// The tool speed at `t` within the blend, mm/s, for a Cartesian blend.
    pub(super) fn tool_speed_at(&self, t: f64) -> Option<f64> {
        let (Motion::Cartesian(c1), Motion::Cartesian(c2)) =
            (self.previous.motion(), self.body.motion())
        else {
            return None;
        };
        let start = path_pose(c2, 0.0);
        let at = |t: f64| {
            compose(&path_pose(c1, self.start + t), &path_pose(c2, t), &start)
                .translation
                .vector
        };
        let h = 1e-6;
        let (low, high) = ((t - h).max(0.0), t + h);
        Some((at(high) - at(low)).norm() / (high - low))
    }
}

#[cfg(test)]
#[path = "blend_tests.rs"]
mod tests;
