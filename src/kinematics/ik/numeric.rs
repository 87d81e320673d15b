//! Numerical inverse kinematics for any serial chain: Levenberg–Marquardt (damped least
//! squares with adaptive damping) on the geometric Jacobian, joint limits honoured by projecting
//! every step into the joint ranges, restarts from deterministic pseudo-random seeds.
//!
//! Internally the unknowns are radians (revolute) and millimetres divided by the arm's length
//! scale L (prismatic), and position errors are divided by L too, so that the normal equations
//! are well scaled whatever the arm's size: a 1 mm error weighs like a 1/L rad error.

use crate::rng::{RandomSource, SplitMix64};
use nalgebra::{DMatrix, DVector, Vector3};

use super::super::jacobian::jacobian_into;
use crate::geometry::Pose;
use crate::kinematics::forward;
use crate::robot::{JointKind, Robot};

/// Converged when the position error is below this (mm)...
pub(crate) const POSITION_TOLERANCE_MM: f64 = 1e-9;
/// ... and the rotation error below this (rad).
pub(crate) const ROTATION_TOLERANCE_RAD: f64 = 1e-12;
/// A stalled solve this close still counts as converged (rounding floor of FK on large arms).
const STALL_POSITION_MM: f64 = 1e-7;
const STALL_ROTATION_RAD: f64 = 1e-10;
/// Bound on Jacobian evaluations per solve.
const MAX_EVALUATIONS: usize = 150;
/// Seeds tried after the caller's seed fails.
pub(crate) const RESTARTS: usize = 24;

/// The result of one solve.
#[derive(Debug, Clone)]
pub(crate) struct Outcome {
    /// Joint values, deg / mm.
    pub joints: Vec<f64>,
    pub converged: bool,
    pub iterations: usize,
    pub position_error_mm: f64,
}

use crate::kinematics::length_scale;

/// Position (mm) and rotation (rad, world frame) errors from `pose` to `target`.
fn pose_error(target: &Pose, pose: &Pose) -> (Vector3<f64>, Vector3<f64>) {
    let dp = target.translation.vector - pose.translation.vector;
    let dr = (target.rotation * pose.rotation.inverse()).scaled_axis();
    (dp, dr)
}

struct Scaled {
    length: f64,
    /// Per joint: factor from internal unknown to joint value (deg/rad or L).
    to_value: Vec<f64>,
}

impl Scaled {
    fn new(robot: &Robot) -> Scaled {
        let length = length_scale(robot);
        let to_value = robot
            .joints
            .iter()
            .map(|j| match j.kind {
                JointKind::Revolute => 180.0 / std::f64::consts::PI,
                JointKind::Prismatic => length,
            })
            .collect();
        Scaled { length, to_value }
    }
}

/// One Levenberg–Marquardt solve from `seed` (deg / mm). With `honour_limits`, every iterate is
/// kept inside the joint ranges (the seed is clamped first).
pub(crate) fn solve_from(
    robot: &Robot,
    target: &Pose,
    seed: &[f64],
    honour_limits: bool,
) -> Outcome {
    let n = robot.dof();
    let scaled = Scaled::new(robot);
    let clamp = |q: &mut [f64]| {
        if honour_limits {
            for (v, j) in q.iter_mut().zip(&robot.joints) {
                *v = v.clamp(j.limits[0], j.limits[1]);
            }
        }
    };
    let mut q: Vec<f64> = (0..n)
        .map(|i| seed.get(i).copied().unwrap_or(0.0))
        .collect();
    clamp(&mut q);
    let mut jac = vec![0.0; 6 * n];
    let mut trial_jac = vec![0.0; 6 * n];
    let pose = jacobian_into(robot, &q, &mut jac);
    let (mut dp, mut dr) = pose_error(target, &pose);
    let cost = |dp: &Vector3<f64>, dr: &Vector3<f64>| {
        (dp / scaled.length).norm_squared() + dr.norm_squared()
    };
    let mut current_cost = cost(&dp, &dr);
    let mut lambda = 1e-3;
    let mut evaluations = 1;
    let mut normal = DMatrix::<f64>::zeros(n, n);
    let mut gradient = DVector::<f64>::zeros(n);
    let mut trial = q.clone();
    let converged = |dp: &Vector3<f64>, dr: &Vector3<f64>| {
        dp.norm() < POSITION_TOLERANCE_MM && dr.norm() < ROTATION_TOLERANCE_RAD
    };
    let outcome = |q: Vec<f64>, ok: bool, it: usize, dp: &Vector3<f64>| Outcome {
        joints: q,
        converged: ok,
        iterations: it,
        position_error_mm: dp.norm(),
    };
    loop {
        if converged(&dp, &dr) {
            return outcome(q, true, evaluations, &dp);
        }
        // Scaled Jacobian Js: linear rows / L; prismatic columns × L (unknowns in units of L).
        let e = [
            dp.x / scaled.length,
            dp.y / scaled.length,
            dp.z / scaled.length,
            dr.x,
            dr.y,
            dr.z,
        ];
        let col_scale = |c: usize| match robot.joints[c].kind {
            JointKind::Revolute => 1.0,
            JointKind::Prismatic => scaled.length,
        };
        let js = |r: usize, c: usize| {
            let v = jac[6 * c + r] * col_scale(c);
            if r < 3 { v / scaled.length } else { v }
        };
        for c in 0..n {
            gradient[c] = (0..6).map(|r| js(r, c) * e[r]).sum();
            for k in c..n {
                let v: f64 = (0..6).map(|r| js(r, c) * js(r, k)).sum();
                normal[(c, k)] = v;
                normal[(k, c)] = v;
            }
        }
        let mut accepted = false;
        while !accepted {
            if evaluations >= MAX_EVALUATIONS || lambda > 1e10 {
                let near = dp.norm() < STALL_POSITION_MM && dr.norm() < STALL_ROTATION_RAD;
                return outcome(q, near, evaluations, &dp);
            }
            let mut damped = normal.clone();
            for c in 0..n {
                damped[(c, c)] += lambda;
            }
            let Some(chol) = damped.cholesky() else {
                lambda *= 10.0;
                continue;
            };
            let step = chol.solve(&gradient);
            for c in 0..n {
                trial[c] = q[c] + step[c] * scaled.to_value[c];
            }
            clamp(&mut trial);
            let trial_pose = jacobian_into(robot, &trial, &mut trial_jac);
            evaluations += 1;
            let (tdp, tdr) = pose_error(target, &trial_pose);
            let trial_cost = cost(&tdp, &tdr);
            if trial_cost < current_cost {
                accepted = true;
                std::mem::swap(&mut q, &mut trial);
                std::mem::swap(&mut jac, &mut trial_jac);
                dp = tdp;
                dr = tdr;
                current_cost = trial_cost;
                lambda = (lambda * 0.1).max(1e-12);
            } else {
                lambda *= 10.0;
            }
        }
    }
}

/// A deterministic pseudo-random generator for restart seeds ([`SplitMix64`] from a fixed
/// seed), so that a solve is reproducible run to run.
pub(crate) struct SeedGenerator(SplitMix64);

impl SeedGenerator {
    pub fn new() -> SeedGenerator {
        SeedGenerator(SplitMix64::new(0x9E37_79B9_7F4A_7C15))
    }

    fn next_unit(&mut self) -> f64 {
        self.0.next_unit()
    }

    /// A joint vector uniformly within the limits (revolute ranges wider than a turn are
    /// sampled over one turn centred in the range).
    pub fn joints(&mut self, robot: &Robot) -> Vec<f64> {
        robot
            .joints
            .iter()
            .map(|j| {
                let (mut lo, mut hi) = (j.limits[0], j.limits[1]);
                if j.kind == JointKind::Revolute && hi - lo > 360.0 {
                    let mid = 0.5 * (lo + hi);
                    lo = mid - 180.0;
                    hi = mid + 180.0;
                }
                lo + (hi - lo) * self.next_unit()
            })
            .collect()
    }
}

/// Solves from `seed`, then from pseudo-random seeds, until one converges.
pub(crate) fn solve_with_restarts(
    robot: &Robot,
    target: &Pose,
    seed: &[f64],
    honour_limits: bool,
) -> Result<Outcome, Outcome> {
    let first = solve_from(robot, target, seed, honour_limits);
    if first.converged {
        return Ok(first);
    }
    let mut best = first;
    let mut seeds = SeedGenerator::new();
    for _ in 0..RESTARTS {
        let outcome = solve_from(robot, target, &seeds.joints(robot), honour_limits);
        if outcome.converged {
            return Ok(outcome);
        }
        if outcome.position_error_mm < best.position_error_mm {
            best = outcome;
        }
    }
    Err(best)
}

/// The distinct solutions reachable from the caller's seed and from every restart seed.
pub(crate) fn solve_many(robot: &Robot, target: &Pose, seed: &[f64]) -> (Vec<Vec<f64>>, Outcome) {
    let mut found: Vec<Vec<f64>> = Vec::new();
    let mut seeds = SeedGenerator::new();
    let mut best: Option<Outcome> = None;
    let mut next_seed = seed.to_vec();
    for _ in 0..=RESTARTS {
        let outcome = solve_from(robot, target, &next_seed, true);
        next_seed = seeds.joints(robot);
        if outcome.converged {
            let q = outcome.joints.clone();
            if !found.iter().any(|f| same_joints(robot, f, &q)) {
                found.push(q);
            }
        }
        if best
            .as_ref()
            .is_none_or(|b| outcome.position_error_mm < b.position_error_mm)
        {
            best = Some(outcome);
        }
    }
    let best = best.unwrap_or_else(|| solve_from(robot, target, seed, true));
    (found, best)
}

/// Whether two joint vectors are the same solution (within 1e-6 deg / mm, revolute modulo 360).
pub(crate) fn same_joints(robot: &Robot, a: &[f64], b: &[f64]) -> bool {
    robot.joints.iter().zip(a.iter().zip(b)).all(|(j, (x, y))| {
        let d = match j.kind {
            JointKind::Revolute => super::chain::wrap_deg(x - y),
            JointKind::Prismatic => x - y,
        };
        d.abs() < 1e-6
    })
}

/// Upper bound (mm) on the distance from the base origin the tool point can reach: the sum over
/// links of their largest possible length, plus the tool offset.
pub(crate) fn reach_bound(robot: &Robot) -> f64 {
    let links: f64 = robot
        .joints
        .iter()
        .map(|j| {
            let d = match j.kind {
                JointKind::Revolute => j.d.abs(),
                JointKind::Prismatic => (j.d + j.limits[0]).abs().max((j.d + j.limits[1]).abs()),
            };
            j.a.hypot(d)
        })
        .sum();
    links + robot.tool.translation.vector.norm()
}

/// FK check used by callers that need the residual of a finished solution.
pub(crate) fn residual(robot: &Robot, target: &Pose, q: &[f64]) -> (f64, f64) {
    let (dp, dr) = pose_error(target, &forward(robot, q));
    (dp.norm(), dr.norm())
}
