//! The lazy cursor over a Cartesian motion's samples: one inverse kinematics per control period
//! near the previous sample, the configuration kept, the derivatives from neighbouring samples,
//! and the check pass's replay of the first samples.

use std::ops::Deref;

use crate::geometry::Pose;
use crate::robot::Robot;

use super::cartesian::{CartesianMotion, Configuration};
use super::error::PlanError;
use super::profile::{State1d, TimeLaw};
use super::sample::Sample;

/// Why a Cartesian sample could not be produced, before it becomes a [`PlanError`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum CursorFailure {
    Unreachable {
        fraction: f64,
        reason: String,
    },
    OutOfRange {
        fraction: f64,
        joint: usize,
        value: f64,
    },
    ConfigurationChange {
        fraction: f64,
        from: Configuration,
        to: Configuration,
        singular: bool,
        /// The joint that moved most from the previous sample, and its speed.
        joint: usize,
        speed: f64,
    },
}

impl CursorFailure {
    pub fn into_error(self, robot: &Robot, max_slowdown: f64) -> PlanError {
        match self {
            Self::Unreachable { fraction, reason } => PlanError::Unreachable { fraction, reason },
            Self::OutOfRange {
                fraction,
                joint,
                value,
            } => PlanError::PathJointLimit {
                fraction,
                joint: joint + 1,
                value,
                min: robot.joints[joint].limits[0],
                max: robot.joints[joint].limits[1],
            },
            Self::ConfigurationChange {
                fraction,
                from,
                to,
                singular,
                joint,
                speed,
            } => {
                // Configurations are separated by singular poses: a change between two close
                // samples (a step the joints could make, slowed at most `max_slowdown` times)
                // is the path crossing one. A larger step is the solver jumping to another
                // branch: a change of configuration the line would need.
                let ratio = speed / robot.joints[joint].max_velocity;
                if singular || ratio <= max_slowdown {
                    PlanError::Singular {
                        fraction,
                        joint: joint + 1,
                        reason: format!("the arm would pass from {from} to {to} there"),
                    }
                } else {
                    PlanError::ConfigurationChange {
                        fraction,
                        from: from.to_string(),
                        to: to.to_string(),
                    }
                }
            }
        }
    }
}

/// `a == b`, first by address: the words are `'static` literals, so equal ones are mostly the
/// same literal and the comparison of their text is skipped.
fn same_configuration(a: &Configuration, b: &Configuration) -> bool {
    a.0.iter()
        .zip(&b.0)
        .all(|(x, y)| std::ptr::eq(*x, *y) || x == y)
}

/// Guesses for chains up to this many joints are built on the stack.
const GUESS_ON_STACK: usize = 8;

/// How many of a Cartesian motion's first samples the check pass keeps for the motion's run:
/// 1024 samples (4.1 s at the default 4 ms period; 48 KiB of joints for a six-joint arm and
/// 80 KiB of time-law states and poses). A
/// bound, not the whole motion: the samples after it are solved again one per period.
pub(crate) const REPLAY_SAMPLES: usize = 1024;

/// The first samples of a Cartesian motion as its check pass solved them: stepping the motion
/// from its start takes them from here instead of solving the same inverse kinematics again,
/// then continues from the cursor state the check pass had there. The cursor is deterministic,
/// so the samples are the same bits either way.
#[derive(Clone, Debug, Default)]
pub(crate) struct Replay {
    /// The time law the samples belong to; a motion with another law ignores them.
    law: Option<TimeLaw>,
    /// Joints of samples 1, 2, …, `signs.len()`, one row of `dof` values each.
    joints: Vec<f64>,
    /// Each sample's [`Knot::branch_sign`].
    signs: Vec<Option<bool>>,
    /// Each sample's time-law state and pose on the path, so that a replay does not evaluate
    /// them again.
    states: Vec<(State1d, Pose)>,
    /// The cursor's configuration state after solving the last of them.
    reference: Option<Configuration>,
    recheck: Option<f64>,
}

impl Replay {
    fn len(&self) -> usize {
        self.signs.len()
    }
}

impl CartesianMotion {
    /// How many of the first samples (after the start) the check pass's replay holds for the
    /// motion's time law: 0 when it has none for it.
    pub(crate) fn replayed_samples(&self, dof: usize) -> usize {
        let replay = &self.replay;
        let valid = replay.law == Some(self.law)
            && replay.joints.len() == replay.len() * dof
            && replay.states.len() == replay.len();
        if valid { replay.len() } else { 0 }
    }

    /// The joints of sample `index` (1 ..= [`CartesianMotion::replayed_samples`]) as the check
    /// pass solved them, the very ones stepping the motion gives.
    pub(crate) fn replayed_joints(&self, index: usize, dof: usize) -> Option<&[f64]> {
        if index == 0 || index > self.replayed_samples(dof) {
            return None;
        }
        self.replay.joints.get((index - 1) * dof..index * dof)
    }
}

/// What [`CartesianCursor::advance`] tells of a sample besides its joints and derivatives.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Step {
    pub t: f64,
    /// The commanded pose on the path.
    pub tool_pose: Pose,
    pub fraction: f64,
}

/// One solved sample of the path.
struct Knot {
    u: f64,
    state: State1d,
    q: Vec<f64>,
    /// The commanded pose on the path, which `q` reaches within the solver's tolerance.
    pose: Pose,
    /// See [`super::cartesian::Tracked::branch_sign`].
    branch_sign: Option<bool>,
}

/// Steps a Cartesian motion sample by sample, holding only the previous, current and next
/// solutions (the next one gives the current one's derivatives).
///
/// Generic over how it holds the motion and the robot: borrowed while planning, shared (`Arc`)
/// in [`Samples`].
pub(crate) struct CartesianCursor<M, R> {
    motion: M,
    pub(super) robot: R,
    dt: f64,
    pub(super) last_index: usize,
    /// Index of `current`.
    pub(super) index: usize,
    previous: Option<Knot>,
    current: Option<Knot>,
    next: Option<Knot>,
    failed: bool,
    /// The configuration the path keeps (the start's; `None` until known when the start is
    /// singular), whether the arm has configurations at all, and where (path fraction) samples
    /// at a singular pose in another configuration began to be let pass.
    reference: Option<Configuration>,
    has_configurations: bool,
    recheck: Option<f64>,
    /// The joints buffer of a sample no longer needed, for the solver to fill again.
    spare: Option<Vec<f64>>,
    /// Whether samples come from the motion's [`Replay`] while it has them.
    replaying: bool,
    /// The check pass's record of the first samples (see [`Replay`]).
    recording: Option<Replay>,
}

impl<M: Deref<Target = CartesianMotion>, R: Deref<Target = Robot>> CartesianCursor<M, R> {
    /// A cursor from the motion's start, taking the first samples from the motion's
    /// [`Replay`] when it has one for its time law.
    pub fn new(motion: M, robot: R, dt: f64) -> Self {
        let start = motion.start_q.clone();
        let mut cursor = Self::starting_at(motion, robot, dt, 0, start);
        cursor.replaying = cursor.motion.replay.law == Some(cursor.motion.law)
            && cursor.motion.replay.joints.len() == cursor.motion.replay.len() * cursor.robot.dof()
            && cursor.motion.replay.states.len() == cursor.motion.replay.len();
        cursor
    }

    /// A cursor from the motion's start that solves every sample and records the first ones
    /// ([`CartesianCursor::into_recording`]): the check pass.
    pub fn recording(motion: M, robot: R, dt: f64) -> Self {
        let start = motion.start_q.clone();
        let mut cursor = Self::starting_at(motion, robot, dt, 0, start);
        // The samples it will keep are known: room for them at once (no regrowth copies).
        let kept = cursor.last_index.min(REPLAY_SAMPLES);
        cursor.recording = Some(Replay {
            law: Some(cursor.motion.law),
            joints: Vec::with_capacity(kept * cursor.robot.dof()),
            signs: Vec::with_capacity(kept),
            states: Vec::with_capacity(kept),
            ..Replay::default()
        });
        cursor
    }

    /// What a [`CartesianCursor::recording`] cursor recorded.
    pub fn into_recording(self) -> Replay {
        self.recording.unwrap_or_default()
    }

    /// A cursor at sample `index` of the motion's [`Replay`] (1 ..= its length) in the state
    /// stepping it from the start through `index` samples leaves it in (the replay's knots are
    /// the ones stepping gives, and no configuration is checked within the replay), without
    /// stepping: `None` when the replay does not hold that sample.
    pub fn in_replay(motion: M, robot: R, dt: f64, index: usize) -> Option<Self> {
        if index == 0 || index > motion.replayed_samples(robot.dof()) {
            return None;
        }
        let start = motion.start_q.clone();
        let mut cursor = Self::starting_at(motion, robot, dt, 0, start);
        cursor.replaying = true;
        let previous = if index == 1 {
            cursor.current.take()
        } else {
            cursor.replayed(index - 1)
        };
        cursor.current = cursor.replayed(index);
        cursor.previous = previous;
        cursor.index = index;
        Some(cursor)
    }

    /// A cursor whose first sample is `index`, with joints `q` there (the start or a checkpoint).
    pub fn starting_at(motion: M, robot: R, dt: f64, index: usize, q: Vec<f64>) -> Self {
        let last_index = (motion.law.duration() / dt).round() as usize;
        let mut cursor = Self {
            motion,
            robot,
            dt,
            last_index,
            index,
            previous: None,
            current: None,
            next: None,
            failed: false,
            reference: None,
            has_configurations: false,
            recheck: None,
            spare: None,
            replaying: false,
            recording: None,
        };
        cursor.has_configurations = cursor.motion.start_config.is_some();
        if !cursor.motion.start_singular {
            cursor.reference = cursor.motion.start_config;
        }
        let t = cursor.time_of(index);
        let state = cursor.motion.law.state(t);
        let pose = cursor.motion.path.pose_at(state.position);
        let current = Knot {
            u: state.position,
            state,
            q,
            pose,
            branch_sign: None,
        };
        if index > 0 {
            cursor.previous = cursor.solve(index - 1, &current, None, false).ok();
        }
        cursor.current = Some(current);
        cursor
    }

    fn time_of(&self, index: usize) -> f64 {
        if index >= self.last_index {
            self.motion.law.duration()
        } else {
            index as f64 * self.dt
        }
    }

    /// Solves sample `index`, continuing from `seed`, the sample before it; with the one before
    /// that too (`earlier`), the guess is extrapolated along the path. (The cursor's first
    /// sample also seeds the one before it, with neither an extrapolation nor a check.)
    fn solve(
        &mut self,
        index: usize,
        seed_knot: &Knot,
        earlier: Option<&Knot>,
        check_config: bool,
    ) -> Result<Knot, CursorFailure> {
        if self.replaying {
            if let Some(knot) = self.replayed(index) {
                return Ok(knot);
            }
            self.replaying = false;
        }
        let seed = seed_knot.q.as_slice();
        let seed_sign = seed_knot.branch_sign;
        let seed_u = seed_knot.u;
        let state = self.motion.law.state(self.time_of(index));
        let u = state.position;
        let pose = self.motion.path.pose_at(u);
        let mut guess_buffer = [0.0; GUESS_ON_STACK];
        let mut guess_heap = Vec::new();
        let guess = if seed.len() <= GUESS_ON_STACK {
            &mut guess_buffer[..seed.len()]
        } else {
            guess_heap.resize(seed.len(), 0.0);
            &mut guess_heap[..]
        };
        let extrapolated = self.extrapolate(seed, seed_u, earlier, u, guess);
        // While the configuration is settled, the solver may solve in its branch alone.
        let branch = if self.recheck.is_none() {
            self.reference
        } else {
            None
        };
        let tracked = self
            .motion
            .solver
            .track_in_branch(
                &pose,
                if extrapolated { guess } else { seed },
                branch,
                self.spare.take().unwrap_or_default(),
            )
            .map_err(|reason| CursorFailure::Unreachable {
                fraction: u,
                reason,
            })?;
        let q = tracked.q;
        // Asking for the configuration is skipped while the solver vouches that the path has
        // not crossed a configuration boundary since the previous sample.
        let unchanged = matches!(
            (tracked.branch_sign, seed_sign),
            (Some(now), Some(before)) if now == before
        );
        for (j, joint) in self.robot.joints.iter().enumerate() {
            if !q[j].is_finite() || !joint.within_limits(q[j]) {
                return Err(CursorFailure::OutOfRange {
                    fraction: u,
                    joint: j,
                    value: q[j],
                });
            }
        }
        if check_config && (!unchanged || self.recheck.is_some() || self.reference.is_none()) {
            self.check_configuration(&q, tracked.config, seed, seed_u, u)?;
        }
        if let Some(record) = &mut self.recording
            && index == record.len() + 1
            && index <= REPLAY_SAMPLES
        {
            record.joints.extend_from_slice(&q);
            record.signs.push(tracked.branch_sign);
            record.states.push((state, pose));
            record.reference = self.reference;
            record.recheck = self.recheck;
        }
        Ok(Knot {
            u,
            state,
            q,
            pose,
            branch_sign: tracked.branch_sign,
        })
    }

    /// Sample `index` from the motion's [`Replay`], if it has it: the knot [`Self::solve`]
    /// would make, and after the last one the configuration state the check pass had there.
    fn replayed(&mut self, index: usize) -> Option<Knot> {
        let replay = &self.motion.replay;
        if index == 0 || index > replay.len() {
            return None;
        }
        let dof = self.robot.dof();
        let mut q = self.spare.take().unwrap_or_default();
        q.clear();
        q.extend_from_slice(&replay.joints[(index - 1) * dof..index * dof]);
        let branch_sign = replay.signs[index - 1];
        if index == replay.len() {
            self.reference = replay.reference;
            self.recheck = replay.recheck;
        }
        let (state, pose) = replay.states[index - 1];
        Some(Knot {
            u: state.position,
            state,
            q,
            pose,
            branch_sign,
        })
    }

    /// The arm must keep its configuration along the path. Configurations meet only at singular
    /// poses, so a sample *at* a singular pose may read as either: it is let pass, and the next
    /// samples are compared until one off the singular pose settles it. A path that starts at a
    /// singular pose takes its configuration from its first sample off it.
    ///
    /// `known`: the configuration of `q` when the solver reported it (solved in its branch).
    fn check_configuration(
        &mut self,
        q: &[f64],
        known: Option<Configuration>,
        seed: &[f64],
        seed_u: f64,
        u: f64,
    ) -> Result<(), CursorFailure> {
        if !self.has_configurations {
            return Ok(());
        }
        let Some(now) = known.or_else(|| self.motion.solver.configuration(q)) else {
            return Ok(());
        };
        let Some(reference) = self.reference else {
            if !self.motion.solver.is_singular(q) {
                self.reference = Some(now);
            }
            return Ok(());
        };
        if same_configuration(&now, &reference) {
            self.recheck = None;
            return Ok(());
        }
        if self.motion.solver.is_singular(q) {
            self.recheck.get_or_insert(u);
            return Ok(());
        }
        // Where the crossing is: the singular sample let pass, or the singular sample just
        // before this one, or (a jump) here.
        let seed_singular = self.motion.solver.is_singular(seed);
        let fraction = match (self.recheck, seed_singular) {
            (Some(at), _) => at,
            (None, true) => seed_u,
            (None, false) => u,
        };
        let (joint, step) = q
            .iter()
            .zip(seed)
            .map(|(a, b)| (a - b).abs())
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (j, step)| if step > best.1 { (j, step) } else { best },
            );
        Err(CursorFailure::ConfigurationChange {
            fraction,
            from: reference,
            to: now,
            singular: self.recheck.is_some() || seed_singular,
            joint,
            speed: step / self.dt,
        })
    }

    /// A first guess for the sample at path fraction `u`: the line through the two samples
    /// before it (the one at `seed`, index − 1, and `earlier`), so that the tracking solver
    /// starts within the path's curvature of the answer.
    ///
    /// Written into `guess` (one value per joint); false when there is no guess but the seed.
    fn extrapolate(
        &self,
        seed: &[f64],
        seed_u: f64,
        earlier: Option<&Knot>,
        u: f64,
        guess: &mut [f64],
    ) -> bool {
        let Some(earlier) = earlier else {
            return false;
        };
        let step = seed_u - earlier.u;
        if step <= 0.0 {
            return false;
        }
        let ratio = (u - seed_u) / step;
        for ((g, s), e) in guess.iter_mut().zip(seed).zip(&earlier.q) {
            *g = s + (s - e) * ratio;
        }
        true
    }

    /// The joints of the sample after the one last returned, if any.
    pub fn upcoming_q(&self) -> Option<&[f64]> {
        self.current.as_ref().map(|k| k.q.as_slice())
    }

    /// The next sample, or the reason it cannot be made; `None` after the last.
    pub fn next_checked(&mut self) -> Option<Result<Sample, CursorFailure>> {
        let dof = self.robot.dof();
        let (mut qd, mut qdd) = (vec![0.0; dof], vec![0.0; dof]);
        let step = match self.advance(&mut qd, &mut qdd)? {
            Ok(step) => step,
            Err(failure) => return Some(Err(failure)),
        };
        Some(Ok(Sample {
            t: step.t,
            q: self.last_q().to_vec(),
            qd,
            qdd,
            tool_pose: step.tool_pose,
            fraction: step.fraction,
        }))
    }

    /// The joints of the sample [`CartesianCursor::advance`] last produced.
    pub fn last_q(&self) -> &[f64] {
        self.previous.as_ref().map_or(&[], |k| k.q.as_slice())
    }

    /// [`CartesianCursor::next_checked`] without building a [`Sample`]: the joint speeds and
    /// accelerations go into `qd` and `qdd` (one value per joint), the joints are then
    /// [`CartesianCursor::last_q`]. For the planner's check pass, which allocates nothing per
    /// sample this way.
    pub fn advance(
        &mut self,
        qd: &mut [f64],
        qdd: &mut [f64],
    ) -> Option<Result<Step, CursorFailure>> {
        if self.failed || self.index > self.last_index {
            return None;
        }
        let current = self.current.take()?;
        if self.index < self.last_index && self.next.is_none() {
            let previous = self.previous.take();
            let solved = self.solve(self.index + 1, &current, previous.as_ref(), true);
            self.previous = previous;
            match solved {
                Ok(knot) => self.next = Some(knot),
                Err(failure) => {
                    self.failed = true;
                    return Some(Err(failure));
                }
            }
        }
        self.derivatives(&current, qd, qdd);
        let step = Step {
            t: self.time_of(self.index),
            tool_pose: current.pose,
            fraction: current.u,
        };
        if let Some(done) = self.previous.replace(current) {
            self.spare = Some(done.q);
        }
        self.current = self.next.take();
        self.index += 1;
        Some(Ok(step))
    }

    /// q̇ = q′·u̇ and q̈ = q″·u̇² + q′·ü, with q′ and q″ the divided differences over the
    /// neighbouring samples (one-sided at the ends, where the motion is at rest).
    fn derivatives(&self, current: &Knot, qd: &mut [f64], qdd: &mut [f64]) {
        let dof = current.q.len();
        let before = self.previous.as_ref().filter(|k| current.u - k.u > 0.0);
        let after = self.next.as_ref().filter(|k| k.u - current.u > 0.0);
        let velocity = current.state.velocity;
        let acceleration = current.state.acceleration;
        // The three-point weights depend on the spacing only: computed once for all joints
        // (divisions are slow, and this runs for every sample of every check pass).
        let weights = before.zip(after).map(|(b, a)| {
            let h1 = current.u - b.u;
            let h2 = a.u - current.u;
            let slope = [
                -h2 / (h1 * (h1 + h2)),
                (h2 - h1) / (h1 * h2),
                h1 / (h2 * (h1 + h2)),
            ];
            let curvature = [
                2.0 / (h1 * (h1 + h2)),
                -2.0 / (h1 * h2),
                2.0 / (h2 * (h1 + h2)),
            ];
            (slope, curvature)
        });
        for j in 0..dof {
            let (slope, curvature) = match (before, after) {
                (Some(b), Some(a)) => {
                    let (ws, wc) = weights.unwrap_or_default();
                    let (qm, q0, qp) = (b.q[j], current.q[j], a.q[j]);
                    let slope = ws[0] * qm + ws[1] * q0 + ws[2] * qp;
                    let curvature = wc[0] * qm + wc[1] * q0 + wc[2] * qp;
                    (slope, curvature)
                }
                (None, Some(a)) => ((a.q[j] - current.q[j]) / (a.u - current.u), 0.0),
                (Some(b), None) => ((current.q[j] - b.q[j]) / (current.u - b.u), 0.0),
                (None, None) => (0.0, 0.0),
            };
            qd[j] = slope * velocity;
            qdd[j] = curvature * velocity * velocity + slope * acceleration;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::trans;
    use crate::robot::builtin_robot;
    use crate::trajectory::{Motion, MotionRequest, PlanOptions, plan};

    /// A line stepped from the start takes its first samples from the check pass's replay and
    /// solves the rest; both give the bits a cursor that solves every sample gives, across the
    /// replay's end too.
    #[test]
    fn replayed_samples_are_the_solved_ones() {
        let robot = builtin_robot("puma560").unwrap();
        let options = PlanOptions::default();
        let start_pose = trans(500.0, -150.0, 300.0, 0.0, 180.0, 0.0);
        let start =
            crate::kinematics::solve_near(&robot, &start_pose, &robot.ready, &Default::default())
                .unwrap()
                .joints;
        // 300 mm at SPEED 10 (50 mm/s): 6 s and more, about 1525 samples, past the replay.
        let request = MotionRequest::line(trans(500.0, 150.0, 300.0, 0.0, 180.0, 0.0))
            .with_speed_percent(10.0);
        let trajectory = plan(&robot, &start, &request, &options).unwrap();
        let Motion::Cartesian(motion) = trajectory.motion() else {
            panic!("a line plans as a Cartesian motion");
        };
        assert!(trajectory.sample_count() > REPLAY_SAMPLES + 100);
        assert_eq!(motion.replay.len(), REPLAY_SAMPLES);
        let replayed: Vec<Sample> = trajectory.samples().collect();
        let mut solving = CartesianCursor::starting_at(
            &**motion,
            trajectory.robot(),
            options.dt,
            0,
            motion.start_q.clone(),
        );
        assert!(!solving.replaying);
        let mut solved = Vec::new();
        while let Some(sample) = solving.next_checked() {
            solved.push(sample.unwrap());
        }
        assert_eq!(replayed.len(), trajectory.sample_count());
        assert_eq!(replayed, solved);
    }

    /// A replay recorded for another time law is not used.
    #[test]
    fn a_replay_of_another_law_is_ignored() {
        let robot = builtin_robot("puma560").unwrap();
        let start_pose = trans(500.0, -150.0, 300.0, 0.0, 180.0, 0.0);
        let start =
            crate::kinematics::solve_near(&robot, &start_pose, &robot.ready, &Default::default())
                .unwrap()
                .joints;
        let request = MotionRequest::line(trans(500.0, 0.0, 300.0, 0.0, 180.0, 0.0));
        let trajectory = plan(&robot, &start, &request, &PlanOptions::default()).unwrap();
        let Motion::Cartesian(motion) = trajectory.motion() else {
            panic!("a line plans as a Cartesian motion");
        };
        let mut other = (**motion).clone();
        other.law = other.law.time_scaled(2.0);
        let cursor = CartesianCursor::new(&other, &robot, 0.004);
        assert!(!cursor.replaying);
        let cursor = CartesianCursor::new(&**motion, &robot, 0.004);
        assert!(cursor.replaying);
    }
}
