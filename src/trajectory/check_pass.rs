//! The planner's check of a Cartesian motion against the joint limits: the joint speeds and
//! accelerations of its samples (chain rule and plain finite differences, step 4 of
//! `cartesian.rs`), the worst of them as the time scale the motion needs.
//!
//! [`CartesianMotion::check`] goes over every sample; [`CartesianMotion::ends_demand`] over a
//! few at each end of the path only, where a line or arc from rest to rest starts and ends its
//! ramps and so usually makes its largest joint accelerations: when those alone need the motion
//! slowed, the planner slows it before the check of every sample, which would only have found
//! the same (see `plan_path`).

use crate::robot::Robot;

use super::cartesian::{CHECKPOINT_EVERY, CartesianMotion};
use super::cursor::{CartesianCursor, CursorFailure, Step};

/// Worst joint demands found over a pass of the samples.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Demand {
    /// The time scale that would bring every joint within its limits: max over samples and
    /// joints of |q̇|/V and sqrt(|q̈|/A) (chain rule or finite differences).
    pub factor: f64,
    /// Where the worst sample is: path fraction and joint index.
    pub worst_fraction: f64,
    pub worst_joint: usize,
}

/// Samples taken at each end of the path by [`CartesianMotion::ends_demand`].
const END_SAMPLES: usize = 3;

/// The running worst demand over samples given one after another (also the check of a blend's
/// samples, `blend.rs`).
pub(super) struct DemandScan {
    /// Reciprocals of each joint's velocity and acceleration limits: the scan multiplies
    /// (divisions are slow).
    per_limit: Vec<(f64, f64)>,
    per_dt: f64,
    per_dt2: f64,
    /// Whether the motion is at rest before its first sample (a stop is not).
    starts_at_rest: bool,
    /// The sample before, once there is one.
    before_q: Vec<f64>,
    before_qd: Vec<f64>,
    first: bool,
    worst_squared: f64,
    demand: Demand,
}

impl DemandScan {
    fn new(motion: &CartesianMotion, robot: &Robot, dt: f64) -> Self {
        // A motion from rest is at rest before its first sample; a stop starts moving.
        Self::for_robot(robot, dt, motion.law.state(0.0).velocity == 0.0)
    }

    /// A scan against `robot`'s limits at control period `dt`; `starts_at_rest`: whether the
    /// arm is at rest before the first sample (when no [`DemandScan::seed`] gives one).
    pub(super) fn for_robot(robot: &Robot, dt: f64, starts_at_rest: bool) -> Self {
        let dof = robot.dof();
        DemandScan {
            per_limit: robot
                .joints
                .iter()
                .map(|joint| (1.0 / joint.max_velocity, 1.0 / joint.max_acceleration))
                .collect(),
            per_dt: 1.0 / dt,
            per_dt2: 1.0 / (dt * dt),
            starts_at_rest,
            before_q: vec![0.0; dof],
            before_qd: vec![0.0; dof],
            first: true,
            worst_squared: 0.0,
            demand: Demand::default(),
        }
    }

    /// Takes the sample `q` (speeds `qd`, accelerations `qdd`) at path fraction `fraction`,
    /// followed by `next` (`q` itself after the last: rest).
    #[inline(always)]
    pub(super) fn sample(
        &mut self,
        q: &[f64],
        next: &[f64],
        qd: &[f64],
        qdd: &[f64],
        fraction: f64,
    ) {
        // Equal lengths (one per joint) up front, so the loop indexes without checks.
        let n = self.per_limit.len();
        let (q, next, qd, qdd) = (&q[..n], &next[..n], &qd[..n], &qdd[..n]);
        let (earlier_q, earlier_qd) = (&self.before_q[..n], &self.before_qd[..n]);
        let (per_dt, per_dt2) = (self.per_dt, self.per_dt2);
        // The scan's state in locals: stores into `self` inside the loop would make the
        // compiler read the flags and the worst so far again for every joint.
        let (first, starts_at_rest) = (self.first, self.starts_at_rest);
        let mut worst_squared = self.worst_squared;
        let mut worst_joint = None;
        for (j, &(per_v_limit, per_a_limit)) in self.per_limit.iter().enumerate() {
            // Rest before the first sample of a motion from rest.
            let before = if !first {
                earlier_q[j]
            } else if starts_at_rest {
                q[j]
            } else {
                // No sample before a stop's first: its second difference is unknown.
                2.0 * q[j] - next[j]
            };
            let after = next[j];
            let difference_speed = (q[j] - before).abs() * per_dt;
            let difference_accel = (after - 2.0 * q[j] + before).abs() * per_dt2;
            let speed = qd[j].abs().max(difference_speed);
            let mut accel = qdd[j].abs().max(difference_accel);
            if !first {
                // A change of speed faster than the limit over one period counts as
                // acceleration too.
                accel = accel.max((qd[j] - earlier_qd[j]).abs() * per_dt);
            }
            // Squared, so that no square root is taken per joint and sample: the root of the
            // largest square is the largest factor, to the bit (a correctly rounded √(x²) is
            // x).
            let velocity_factor = speed * per_v_limit;
            let factor_squared = (velocity_factor * velocity_factor).max(accel * per_a_limit);
            if factor_squared > worst_squared {
                worst_squared = factor_squared;
                worst_joint = Some(j);
            }
        }
        if let Some(j) = worst_joint {
            self.worst_squared = worst_squared;
            self.demand.worst_fraction = fraction;
            self.demand.worst_joint = j;
        }
        self.seed(q, qd);
    }

    /// Takes `q` and `qd` as the sample before the next one, without its own demands.
    pub(super) fn seed(&mut self, q: &[f64], qd: &[f64]) {
        self.before_q.copy_from_slice(q);
        self.before_qd.copy_from_slice(qd);
        self.first = false;
    }

    pub(super) fn demand(&self) -> Demand {
        Demand {
            factor: f64::sqrt(self.worst_squared),
            ..self.demand
        }
    }
}

impl CartesianMotion {
    /// One pass over every sample: the worst demands, the checkpoints and the replay of the
    /// first samples, or the first failure.
    pub(super) fn check(&mut self, robot: &Robot, dt: f64) -> Result<Demand, CursorFailure> {
        self.checkpoints.clear();
        self.replay = Default::default();
        let mut checkpoints = Vec::new();
        let mut scan = DemandScan::new(self, robot, dt);
        let replay = {
            let mut cursor = CartesianCursor::recording(&*self, robot, dt);
            // Buffers for the whole pass: nothing is allocated per sample.
            let dof = robot.dof();
            let (mut qd, mut qdd) = (vec![0.0; dof], vec![0.0; dof]);
            while let Some(step) = cursor.advance(&mut qd, &mut qdd) {
                let step = step?;
                let q = cursor.last_q();
                // t is a whole number of periods (or the end): no ties, so rounding to even
                // is `round`, without its libm call per sample.
                let index = crate::kinematics::fk::round_nearest(step.t / dt) as usize;
                if index.is_multiple_of(CHECKPOINT_EVERY) {
                    checkpoints.push((index, q.to_vec()));
                }
                // Rest after the last sample: the next is the sample itself.
                let next = cursor.upcoming_q().unwrap_or(q);
                scan.sample(q, next, &qd, &qdd, step.fraction);
            }
            cursor.into_recording()
        };
        self.checkpoints = checkpoints;
        self.replay = replay;
        Ok(scan.demand())
    }

    /// The worst demands over the first and the last [`END_SAMPLES`] samples, as
    /// [`CartesianMotion::check`] computes them there: the start by the same cursor from the
    /// start, the end by a cursor from a few samples before it, whose first joints are solved
    /// in the start's configuration branch. `None` when the motion is too short to have two
    /// separate ends, when the solver has no closed-form branch (or the start is singular, so
    /// that the branch is not yet known), or when solving fails: the check of every sample
    /// then says why.
    pub(super) fn ends_demand(&self, robot: &Robot, dt: f64) -> Option<Demand> {
        // The cursor from the start knows the index of the last sample.
        let mut start = CartesianCursor::starting_at(self, robot, dt, 0, self.start_q.clone());
        let last = start.last_index;
        if last < 4 * END_SAMPLES || self.start_singular {
            return None;
        }
        let branch = self.start_config?;
        let mut scan = DemandScan::new(self, robot, dt);
        let dof = robot.dof();
        let (mut qd, mut qdd) = (vec![0.0; dof], vec![0.0; dof]);
        let mut take = |cursor: &mut CartesianCursor<&CartesianMotion, &Robot>,
                        scan: &mut DemandScan,
                        counted: bool|
         -> Option<()> {
            let step: Step = cursor.advance(&mut qd, &mut qdd)?.ok()?;
            let q = cursor.last_q();
            let next = cursor.upcoming_q().unwrap_or(q);
            if counted {
                scan.sample(q, next, &qd, &qdd, step.fraction);
            } else {
                scan.seed(q, &qd);
            }
            Some(())
        };
        for _ in 0..END_SAMPLES {
            take(&mut start, &mut scan, true)?;
        }
        // The end: samples from + 1 ..= last, after sample `from` (which only gives the speeds
        // before them).
        let from = last - END_SAMPLES;
        let u = self.law.state(from as f64 * dt).position;
        let q = self
            .solver
            .solve_in_branch(&self.path.pose_at(u), &self.start_q, branch)?;
        let mut end = CartesianCursor::starting_at(self, robot, dt, from, q);
        take(&mut end, &mut scan, false)?;
        for _ in 0..END_SAMPLES {
            take(&mut end, &mut scan, true)?;
        }
        Some(scan.demand())
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::geometry::trans;
    use crate::robot::builtin_robot;
    use crate::test_support::cases;
    use crate::trajectory::{Motion, MotionRequest, PlanOptions, plan};

    /// Random lines and arcs of the Puma 560 in front of it, at random speeds, each checked at
    /// its planned law and at a law 1.4 times faster (so that the ends need a slowdown): the
    /// ends' demand is at most the check of every sample's (it takes a few of the same
    /// samples), and where that check's worst sample is the first or the last one, it is the
    /// same to the bit, joint and fraction too.
    #[test]
    fn the_ends_demand_is_the_full_checks_at_the_ends() {
        let robot = builtin_robot("puma560").unwrap();
        let options = PlanOptions::default();
        let dt = options.dt;
        let mut rng = ChaCha8Rng::seed_from_u64(0x656e_6473);
        let (mut compared, mut at_ends, mut slowed) = (0, 0, 0);
        for case in 0..cases(60) {
            let start_pose = trans(
                rng.random_range(400.0..600.0),
                rng.random_range(-200.0..200.0),
                rng.random_range(100.0..400.0),
                rng.random_range(-30.0..30.0),
                180.0,
                0.0,
            );
            let Ok(start) = crate::kinematics::solve_near(
                &robot,
                &start_pose,
                &robot.ready,
                &Default::default(),
            ) else {
                continue;
            };
            let offset = |rng: &mut ChaCha8Rng| rng.random_range(-120.0..120.0);
            let target = start_pose
                * trans(
                    offset(&mut rng),
                    offset(&mut rng),
                    offset(&mut rng),
                    rng.random_range(-20.0..20.0),
                    0.0,
                    0.0,
                );
            let request = if case % 3 == 2 {
                let via =
                    start_pose * trans(offset(&mut rng), offset(&mut rng), 0.0, 0.0, 0.0, 0.0);
                MotionRequest::arc(via, target)
            } else {
                MotionRequest::line(target)
            }
            .with_speed_percent(rng.random_range(10.0..100.0));
            let Ok(trajectory) = plan(&robot, &start.joints, &request, &options) else {
                continue;
            };
            let Motion::Cartesian(planned) = trajectory.motion() else {
                panic!("a line or arc plans as a Cartesian motion");
            };
            for speedup in [1.0, 1.4] {
                let mut motion = (**planned).clone();
                motion.law = motion.law.time_scaled(1.0 / speedup).rounded_to_period(dt);
                let Some(ends) = motion.ends_demand(&robot, dt) else {
                    continue;
                };
                let Ok(full) = motion.clone().check(&robot, dt) else {
                    continue;
                };
                compared += 1;
                assert!(
                    ends.factor <= full.factor,
                    "case {case}: ends {ends:?}, every sample {full:?}"
                );
                if full.worst_fraction == 0.0 || full.worst_fraction == 1.0 {
                    at_ends += 1;
                    assert_eq!(ends.factor.to_bits(), full.factor.to_bits(), "case {case}");
                    assert_eq!(ends.worst_joint, full.worst_joint, "case {case}");
                    assert_eq!(ends.worst_fraction, full.worst_fraction, "case {case}");
                }
                slowed += usize::from(ends.factor > 1.0);
            }
        }
        // The cases must exercise both: lines whose worst sample is at an end, and ends that
        // need a slowdown.
        assert!(compared >= cases(60), "{compared} compared");
        assert!(
            at_ends >= compared / 4,
            "{at_ends} of {compared} at the ends"
        );
        assert!(slowed >= compared / 4, "{slowed} of {compared} slowed");
    }

    /// A motion too short for two separate ends, and one from a singular start (whose branch
    /// is not known yet), have no ends' demand: the check of every sample decides alone.
    #[test]
    fn short_motions_and_singular_starts_have_no_ends_demand() {
        let robot = builtin_robot("puma560").unwrap();
        let options = PlanOptions::default();
        let start_pose = trans(500.0, 0.0, 300.0, 0.0, 180.0, 0.0);
        let start =
            crate::kinematics::solve_near(&robot, &start_pose, &robot.ready, &Default::default())
                .unwrap()
                .joints;
        let short = MotionRequest::line(start_pose * trans(0.0, 0.0, 0.5, 0.0, 0.0, 0.0));
        let trajectory = plan(&robot, &start, &short, &options).unwrap();
        let Motion::Cartesian(motion) = trajectory.motion() else {
            panic!("a line plans as a Cartesian motion");
        };
        assert!(trajectory.sample_count() < 4 * END_SAMPLES + 1);
        assert!(motion.ends_demand(&robot, options.dt).is_none());
        let long = MotionRequest::line(start_pose * trans(0.0, 100.0, 0.0, 0.0, 0.0, 0.0));
        let trajectory = plan(&robot, &start, &long, &options).unwrap();
        let Motion::Cartesian(motion) = trajectory.motion() else {
            panic!("a line plans as a Cartesian motion");
        };
        assert!(motion.ends_demand(&robot, options.dt).is_some());
        let mut singular = (**motion).clone();
        singular.start_singular = true;
        assert!(singular.ends_demand(&robot, options.dt).is_none());
    }
}
