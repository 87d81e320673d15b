//! Samples of a trajectory and the lazy cursor that produces them one control period at a time.

use std::sync::Arc;

use crate::geometry::Pose;
use crate::kinematics::forward;
use crate::robot::Robot;

use super::blend::BlendedMotion;
use super::cartesian::CartesianMotion;
use super::cursor::CartesianCursor;
use super::{Motion, Trajectory};

/// The commanded state at one instant. Units: s, deg or mm, deg/s or mm/s, deg/s² or mm/s².
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    /// The tool pose in the world: forward kinematics of `q` for joint motions; for lines and
    /// arcs the commanded pose on the path, which `q` reaches within the inverse kinematics'
    /// tolerance (1e-8 mm).
    pub tool_pose: Pose,
    /// How far along the motion's path, 0 at the start, 1 at the target.
    pub fraction: f64,
}

/// The samples of a trajectory at t = 0, dt, …, duration, computed on demand: joint motions
/// evaluate their closed form, Cartesian ones solve one inverse kinematics per sample near the
/// previous one, the same computation the planner checked.
pub struct Samples {
    trajectory: Trajectory,
    index: usize,
    count: usize,
    cursor: Option<CartesianCursor<Arc<CartesianMotion>, Arc<Robot>>>,
    /// For a motion entered by a blend: the blend's checked samples, then the motion's own.
    blend: Option<Box<BlendSamples>>,
}

/// The samples of a blended motion: the stored blend first (the motion's own samples are
/// stepped alongside, so that its cursor is where the blend leaves it), then the motion's own.
struct BlendSamples {
    motion: Arc<BlendedMotion>,
    body: Samples,
    scratch: Sample,
}

impl Samples {
    pub(crate) fn new(trajectory: &Trajectory) -> Self {
        let cursor = match trajectory.motion() {
            Motion::Cartesian(c) => Some(CartesianCursor::new(
                c.clone(),
                trajectory.shared_robot().clone(),
                trajectory.dt(),
            )),
            _ => None,
        };
        let blend = match trajectory.motion() {
            Motion::Blended(b) => Some(Box::new(BlendSamples {
                motion: b.clone(),
                body: b.body.samples(),
                scratch: Sample::empty(),
            })),
            _ => None,
        };
        Self {
            trajectory: trajectory.clone(),
            index: 0,
            count: trajectory.sample_count(),
            cursor,
            blend,
        }
    }
}

impl Samples {
    /// The samples from grid index `index` on (see [`Trajectory::samples_from`]).
    pub(crate) fn starting_at(trajectory: &Trajectory, index: usize) -> Self {
        let count = trajectory.sample_count();
        let index = index.min(count);
        let mut samples = Self::new(trajectory);
        match trajectory.motion() {
            Motion::Blended(b) => {
                samples.blend = Some(Box::new(BlendSamples {
                    motion: b.clone(),
                    body: b.body.samples_from(index),
                    scratch: Sample::empty(),
                }));
                samples.index = index;
            }
            // Within the check pass's replay: the cursor put where stepping from the start
            // leaves it (the very samples stepping gives, and no inverse kinematics).
            Motion::Cartesian(c)
                if index > 0 && index <= c.replayed_samples(trajectory.robot().dof()) =>
            {
                samples.cursor = CartesianCursor::in_replay(
                    c.clone(),
                    trajectory.shared_robot().clone(),
                    trajectory.dt(),
                    index,
                );
            }
            Motion::Cartesian(c) if index > 0 => {
                let (start_index, start_q) = c
                    .checkpoints
                    .iter()
                    .rev()
                    .find(|(i, _)| *i <= index)
                    .map_or((0, c.start_q.clone()), |(i, q)| (*i, q.clone()));
                samples.cursor = Some(CartesianCursor::starting_at(
                    c.clone(),
                    trajectory.shared_robot().clone(),
                    trajectory.dt(),
                    start_index,
                    start_q,
                ));
                let mut skipped = Sample::empty();
                for _ in start_index..index {
                    if !samples.next_into(&mut skipped) {
                        break;
                    }
                }
            }
            _ => samples.index = index,
        }
        samples
    }

    /// The next sample written into `out`, reusing its vectors (no allocation once they have
    /// the robot's joint count); false after the last, `out` then unchanged. The same samples
    /// as [`Iterator::next`].
    pub fn next_into(&mut self, out: &mut Sample) -> bool {
        if let Some(blend) = &mut self.blend {
            let k = self.index;
            if let Some(stored) = blend.motion.samples.get(k) {
                if !blend.body.next_into(&mut blend.scratch) {
                    return false;
                }
                copy_sample(stored, out);
            } else if !blend.body.next_into(out) {
                return false;
            }
            self.index += 1;
            return true;
        }
        if let Some(cursor) = &mut self.cursor {
            let dof = cursor.robot.dof();
            out.qd.resize(dof, 0.0);
            out.qdd.resize(dof, 0.0);
            // The planner ran this very cursor to the end without a failure, and the solver is
            // deterministic, so a failure here cannot happen; if it did, the motion ends.
            let Some(Ok(step)) = cursor.advance(&mut out.qd, &mut out.qdd) else {
                return false;
            };
            out.q.clear();
            out.q.extend_from_slice(cursor.last_q());
            out.t = step.t;
            out.tool_pose = step.tool_pose;
            out.fraction = step.fraction;
            return true;
        }
        if self.index >= self.count {
            return false;
        }
        let t = if self.index + 1 == self.count {
            self.trajectory.duration()
        } else {
            self.index as f64 * self.trajectory.dt()
        };
        self.index += 1;
        sample_into(&self.trajectory, t, out);
        true
    }
}

impl Iterator for Samples {
    type Item = Sample;

    fn next(&mut self) -> Option<Sample> {
        let mut sample = Sample::empty();
        self.next_into(&mut sample).then_some(sample)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = match (&self.blend, &self.cursor) {
            (Some(blend), _) => blend.body.size_hint().0,
            (None, Some(cursor)) => (cursor.last_index + 1).saturating_sub(cursor.index),
            (None, None) => self.count.saturating_sub(self.index),
        };
        (left, Some(left))
    }
}

/// `from` into `out`, reusing `out`'s vectors.
fn copy_sample(from: &Sample, out: &mut Sample) {
    for (to, from) in [
        (&mut out.q, &from.q),
        (&mut out.qd, &from.qd),
        (&mut out.qdd, &from.qdd),
    ] {
        to.clear();
        to.extend_from_slice(from);
    }
    out.t = from.t;
    out.tool_pose = from.tool_pose;
    out.fraction = from.fraction;
}

impl Sample {
    /// A sample with no joints, at t = 0: a buffer for [`Samples::next_into`].
    pub fn empty() -> Self {
        Sample {
            t: 0.0,
            q: Vec::new(),
            qd: Vec::new(),
            qdd: Vec::new(),
            tool_pose: Pose::identity(),
            fraction: 0.0,
        }
    }
}

/// [`sample_at`] into `out`'s vectors (allocating only for Cartesian motions, whose random
/// access solves from a checkpoint).
pub(crate) fn sample_into(trajectory: &Trajectory, t: f64, out: &mut Sample) {
    let robot = trajectory.robot();
    let t = super::within(t, trajectory.duration());
    let dof = robot.dof();
    for v in [&mut out.q, &mut out.qd, &mut out.qdd] {
        v.resize(dof, 0.0);
    }
    let fraction = match trajectory.motion() {
        Motion::Joint(line) => line.eval(t, &mut out.q, &mut out.qd, &mut out.qdd),
        Motion::Brake(brake) => brake.eval(t, &mut out.q, &mut out.qd, &mut out.qdd),
        Motion::Via(spline) => {
            spline.eval(t, &mut out.q, &mut out.qd, &mut out.qdd);
            let duration = spline.duration();
            if duration > 0.0 { t / duration } else { 1.0 }
        }
        Motion::Cartesian(c) => {
            *out = sample_at_cartesian(c, robot, t, trajectory.dt());
            return;
        }
        Motion::Blended(b) => {
            if t <= b.overlap as f64 * trajectory.dt() + 1e-9 {
                b.sample_into(t, trajectory.dt(), out);
            } else {
                b.body.sample_into(t, out);
            }
            return;
        }
    };
    out.t = t;
    out.tool_pose = forward(robot, &out.q);
    out.fraction = fraction;
}

pub(crate) fn sample_at(trajectory: &Trajectory, t: f64) -> Sample {
    let mut sample = Sample::empty();
    sample_into(trajectory, t, &mut sample);
    sample
}

/// Random access into a Cartesian motion: step from the nearest checkpoint to the control
/// sample at or before `t`, then solve `t` itself near it.
pub(crate) fn sample_at_cartesian(
    motion: &CartesianMotion,
    robot: &Robot,
    t: f64,
    dt: f64,
) -> Sample {
    let duration = motion.law.duration();
    let t = super::within(t, duration);
    let last_index = (duration / dt).round() as usize;
    let on_grid = (t / dt).round();
    let index = if (t - on_grid * dt).abs() < 1e-9 {
        on_grid as usize
    } else {
        (t / dt).floor() as usize
    }
    .min(last_index);
    let (start_index, start_q) = motion
        .checkpoints
        .iter()
        .rev()
        .find(|(i, _)| *i <= index)
        .map_or((0, motion.start_q.clone()), |(i, q)| (*i, q.clone()));
    let mut cursor = CartesianCursor::starting_at(motion, robot, dt, start_index, start_q);
    let mut grid_sample = None;
    while let Some(Ok(sample)) = cursor.next_checked() {
        if cursor.index > index {
            grid_sample = Some(sample);
            break;
        }
    }
    let Some(grid_sample) = grid_sample else {
        // Unreachable after a successful plan; keep the start.
        return rest_sample(robot, motion.start_q.clone(), t);
    };
    if (t - grid_sample.t).abs() < 1e-9 {
        return grid_sample;
    }
    // Off the grid: solve t near the grid sample; derivatives by central differences in u.
    let state = motion.law.state(t);
    let u = state.position;
    let solve = |u: f64| {
        motion
            .solver
            .solve_near(&motion.path.pose_at(u), &grid_sample.q)
            .unwrap_or_else(|_| grid_sample.q.clone())
    };
    let q = solve(u);
    let h = 1e-5;
    let (u_minus, u_plus) = ((u - h).max(0.0), (u + h).min(1.0));
    let (q_minus, q_plus) = (solve(u_minus), solve(u_plus));
    let mut qd = vec![0.0; q.len()];
    let mut qdd = vec![0.0; q.len()];
    for j in 0..q.len() {
        let slope = (q_plus[j] - q_minus[j]) / (u_plus - u_minus);
        let curvature = if u_minus < u && u < u_plus {
            (q_plus[j] - 2.0 * q[j] + q_minus[j]) / (h * h)
        } else {
            0.0
        };
        qd[j] = slope * state.velocity;
        qdd[j] = curvature * state.velocity * state.velocity + slope * state.acceleration;
    }
    Sample {
        t,
        tool_pose: forward(robot, &q),
        q,
        qd,
        qdd,
        fraction: u,
    }
}

fn rest_sample(robot: &Robot, q: Vec<f64>, t: f64) -> Sample {
    let dof = q.len();
    Sample {
        t,
        tool_pose: forward(robot, &q),
        q,
        qd: vec![0.0; dof],
        qdd: vec![0.0; dof],
        fraction: 0.0,
    }
}
