//! Inverse kinematics: closed forms where the chain has one, the numerical solver elsewhere,
//! and the choice among multiple solutions (course notes section 7.6).
//!
//! Solver selection ([`solver_for`]) reads the chain's structure on its standard-DH form (a
//! modified-DH robot is rewritten exactly, see `chain.rs`):
//! - [`Solver::Puma`]: 6R with a spherical wrist in the PUMA layout (`puma.rs` lists the shape),
//!   up to 8 solutions labelled shoulder/elbow/wrist.
//! - [`Solver::Anthro5`]: the 5-DoF anthropomorphic arm (waist, shoulder, elbow, pitch, roll)
//!   by the notes' kinematic decoupling (section 7.6.2), up to 4 solutions labelled
//!   shoulder/elbow (`anthro5.rs` lists the shape).
//! - [`Solver::Parallel`]: all joint axes parallel, three revolute joints and at most one
//!   prismatic: the SCARA and the planar 3R; 2 solutions labelled lefty/righty.
//! - [`Solver::Numeric`]: everything else (Stanford arm, cylindrical, UR5, user files).
//!
//! [`solve_branch`] (and [`BranchIk`], the same with the chain analysed once) solves one
//! configuration alone, for following a path in the configuration it keeps.
//!
//! Joint values at this boundary are degrees (revolute) and millimetres (prismatic); poses are
//! the world pose of the tool point, as [`crate::kinematics::forward`] returns. Base and tool
//! frames are honoured by every solver (the closed forms solve for the flange in the chain's
//! base frame, the numerical solver works on the full FK).
//!
//! Singularities: the closed forms solve through them; a joint left free (joint 1 with the wrist
//! centre on its axis, joint 4 with the wrist axes aligned) keeps the seed's value (0 in
//! [`solve_all`]). [`IkError::Singular`] comes only from a failed numerical solve that ends at
//! a singular configuration close to the target.
//!
//! Accuracy: closed-form solutions reproduce the target to rounding (≈1e-12 mm); the numerical
//! solver stops below 1e-9 mm and 1e-12 rad.

mod anthro5;
mod chain;
mod numeric;
pub(crate) use numeric::reach_bound;
mod parallel;
mod puma;
mod puma_branch;

use std::fmt;

use chain::{StdChain, wrap_deg};

use crate::geometry::Pose;
use crate::kinematics::IkError;
use crate::kinematics::error::joint_excess;
use crate::robot::{JointKind, Robot};

/// Shoulder configuration (V+ `LEFTY` / `RIGHTY`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shoulder {
    Lefty,
    Righty,
}

/// Elbow configuration (V+ `ABOVE` / `BELOW`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Elbow {
    Above,
    Below,
}

/// Wrist configuration (V+ `FLIP` / `NOFLIP`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Wrist {
    Flip,
    NoFlip,
}

/// The configuration of a joint vector, for the arms that have one. A field is `None` when the
/// arm has no such choice: a SCARA or planar 3R arm has only a shoulder (lefty/righty); a
/// PUMA-type arm has all three.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ArmConfig {
    pub shoulder: Option<Shoulder>,
    pub elbow: Option<Elbow>,
    pub wrist: Option<Wrist>,
}

impl ArmConfig {
    /// Lower-case labels in the spec's JSON order, e.g. `["righty", "above", "noflip"]`.
    pub fn labels(&self) -> Vec<&'static str> {
        let mut out = Vec::new();
        if let Some(s) = self.shoulder {
            out.push(match s {
                Shoulder::Lefty => "lefty",
                Shoulder::Righty => "righty",
            });
        }
        if let Some(e) = self.elbow {
            out.push(match e {
                Elbow::Above => "above",
                Elbow::Below => "below",
            });
        }
        if let Some(w) = self.wrist {
            out.push(match w {
                Wrist::Flip => "flip",
                Wrist::NoFlip => "noflip",
            });
        }
        out
    }
}

impl fmt::Display for ArmConfig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.labels().join(","))
    }
}

/// What `LEFTY`/`RIGHTY`, `ABOVE`/`BELOW`, `FLIP`/`NOFLIP` ask of the next solution; `None`
/// fields are free. A request for a choice the arm does not have (e.g. `ABOVE` on a SCARA) is
/// ignored, as V+ ignores configuration statements that do not apply to a robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct ConfigRequest {
    pub shoulder: Option<Shoulder>,
    pub elbow: Option<Elbow>,
    pub wrist: Option<Wrist>,
}

impl ConfigRequest {
    /// Whether a solution's configuration satisfies the request.
    pub fn accepts(&self, config: Option<&ArmConfig>) -> bool {
        let Some(c) = config else { return true };
        fn ok<T: PartialEq>(want: Option<T>, have: Option<T>) -> bool {
            match (want, have) {
                (Some(w), Some(h)) => w == h,
                _ => true,
            }
        }
        ok(self.shoulder, c.shoulder) && ok(self.elbow, c.elbow) && ok(self.wrist, c.wrist)
    }

    /// Whether nothing is requested.
    pub fn is_empty(&self) -> bool {
        self.shoulder.is_none() && self.elbow.is_none() && self.wrist.is_none()
    }
}

impl fmt::Display for ConfigRequest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let as_config = ArmConfig {
            shoulder: self.shoulder,
            elbow: self.elbow,
            wrist: self.wrist,
        };
        write!(f, "{as_config}")
    }
}

/// One inverse-kinematics solution: joint values (deg / mm) and, where the arm has one, its
/// configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    pub joints: Vec<f64>,
    pub config: Option<ArmConfig>,
}

/// A solver's raw answer before limits are applied.
#[derive(Debug, Clone)]
pub(crate) struct Candidate {
    pub joints: Vec<f64>,
    pub config: Option<ArmConfig>,
}

/// Which inverse-kinematics method a robot gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solver {
    /// Closed form for a PUMA-type 6R arm with a spherical wrist (8 solutions).
    Puma,
    /// Closed form for the 5-DoF anthropomorphic arm (4 solutions).
    Anthro5,
    /// Closed form for all-parallel-axis arms: SCARA, planar 3R (2 solutions).
    Parallel,
    /// Levenberg–Marquardt with restarts.
    Numeric,
}

impl Solver {
    /// Lower-case name for messages and reports.
    pub fn name(self) -> &'static str {
        match self {
            Solver::Puma => "closed form (PUMA-type spherical wrist)",
            Solver::Anthro5 => "closed form (5-DoF anthropomorphic, kinematic decoupling)",
            Solver::Parallel => "closed form (parallel axes: SCARA / planar)",
            Solver::Numeric => "numerical (Levenberg-Marquardt)",
        }
    }
}

#[derive(Debug, Clone)]
enum Shape {
    Puma(Box<puma::PumaShape>),
    Anthro5(anthro5::Anthro5Shape),
    Parallel(parallel::ParallelShape),
    Numeric,
}

fn shape_of(chain: &StdChain) -> Shape {
    if let Some(s) = puma::detect(chain) {
        Shape::Puma(Box::new(s))
    } else if let Some(s) = anthro5::detect(chain) {
        Shape::Anthro5(s)
    } else if let Some(s) = parallel::detect(chain) {
        Shape::Parallel(s)
    } else {
        Shape::Numeric
    }
}

/// The solver chosen for a robot from its chain's structure.
pub fn solver_for(robot: &Robot) -> Solver {
    match shape_of(&StdChain::from_robot(robot)) {
        Shape::Puma(_) => Solver::Puma,
        Shape::Anthro5(_) => Solver::Anthro5,
        Shape::Parallel(_) => Solver::Parallel,
        Shape::Numeric => Solver::Numeric,
    }
}

/// The configuration of joint vector `q` (deg / mm), or `None` for arms without one (those
/// solved numerically). Used to detect a configuration change along a straight-line motion.
pub fn configuration(robot: &Robot, q: &[f64]) -> Option<ArmConfig> {
    if q.len() != robot.dof() {
        return None;
    }
    let chain = StdChain::from_robot(robot);
    match shape_of(&chain) {
        Shape::Puma(s) => Some(puma::configuration(&s, &chain, q)),
        Shape::Anthro5(s) => Some(anthro5::configuration(&s, &chain, q)),
        Shape::Parallel(s) => Some(parallel::configuration(&s, q)),
        Shape::Numeric => None,
    }
}

/// Every solution of a closed-form arm, or the distinct ones a numerical solve finds from
/// several restarts, each within the joint limits (revolute values shifted by whole turns into
/// the range where possible, preferring the value in (−180°, 180°]).
///
/// Errors: out of reach / too close / orientation the arm cannot take; or, when solutions exist
/// but none within the limits, [`IkError::JointLimit`] for the candidate closest to feasible.
pub fn solve_all(robot: &Robot, target: &Pose) -> Result<Vec<IkSolution>, IkError> {
    far_beyond_reach(robot, target)?;
    let chain = StdChain::from_robot(robot);
    let zeros = vec![0.0; robot.dof()];
    let candidates = match closed_form(&chain, target, None)? {
        Some(c) => c,
        None => return numeric_all(robot, target, &zeros),
    };
    let (feasible, best_violation) = within_limits(robot, &candidates, None);
    if feasible.is_empty() {
        return Err(best_violation.unwrap_or(IkError::NotConverged {
            iterations: 0,
            position_error_mm: f64::NAN,
            rotation_error_deg: f64::NAN,
        }));
    }
    Ok(feasible)
}

/// The solution closest to `seed` (deg / mm, one value per joint) within the joint limits that
/// satisfies `request` (notes section 7.6.1). Revolute values are taken modulo 360° to the
/// equivalent within the limits closest to the seed. Distance is the Euclidean norm of the joint
/// differences in degrees and millimetres.
pub fn solve_near(
    robot: &Robot,
    target: &Pose,
    seed: &[f64],
    request: &ConfigRequest,
) -> Result<IkSolution, IkError> {
    if seed.len() != robot.dof() {
        return Err(IkError::WrongJointCount {
            expected: robot.dof(),
            got: seed.len(),
        });
    }
    far_beyond_reach(robot, target)?;
    let chain = StdChain::from_robot(robot);
    let candidates = match closed_form(&chain, target, Some(seed))? {
        Some(c) => c,
        None => return numeric_near(robot, target, seed),
    };
    let (feasible, best_violation) = within_limits(robot, &candidates, Some(seed));
    if feasible.is_empty() {
        return Err(best_violation.unwrap_or(IkError::NotConverged {
            iterations: 0,
            position_error_mm: f64::NAN,
            rotation_error_deg: f64::NAN,
        }));
    }
    let matching = feasible
        .iter()
        .filter(|s| request.accepts(s.config.as_ref()))
        .min_by(|a, b| joint_distance(&a.joints, seed).total_cmp(&joint_distance(&b.joints, seed)));
    match matching {
        Some(s) => Ok(s.clone()),
        None => {
            let mut available: Vec<String> = feasible
                .iter()
                .filter_map(|s| s.config.map(|c| c.to_string()))
                .collect();
            available.sort();
            available.dedup();
            Err(IkError::NoSolutionForConfig {
                requested: request.to_string(),
                available: available.join("; "),
            })
        }
    }
}

/// The solution in one configuration `config` (its `None` fields free) closest to `seed`,
/// within the joint limits, revolute values taken to the turn closest to the seed: the member
/// of [`solve_all`]'s answer that carries this configuration, but computed alone (a PUMA-type
/// arm skips the other seven branches' trigonometry). For following a path in the
/// configuration it keeps.
///
/// Arms without a closed form have no configurations, so `config` does not apply to them (as
/// [`ConfigRequest`]s that do not apply are ignored): they get [`solve_near`].
///
/// Errors: those of [`solve_near`]; [`IkError::NoSolutionForConfig`] when the pose has
/// solutions, but none in this configuration (a wrist exactly at θ₅ = 0 has only one).
pub fn solve_branch(
    robot: &Robot,
    target: &Pose,
    config: &ArmConfig,
    seed: &[f64],
) -> Result<IkSolution, IkError> {
    match BranchIk::new(robot) {
        Some(ik) => ik.solve(target, config, seed),
        None => solve_near(robot, target, seed, &ConfigRequest::default()),
    }
}

/// A robot's closed form, analysed once, for solving many poses one configuration at a time
/// ([`solve_branch`] without re-reading the chain's shape on every call).
#[derive(Debug, Clone)]
pub struct BranchIk {
    robot: Robot,
    chain: StdChain,
    shape: Shape,
    /// The chain's base and tool frames inverted, for the flange target; `None` when the frame
    /// is the identity (no product to take per pose).
    base_inverse: Option<Pose>,
    tool_inverse: Option<Pose>,
}

impl BranchIk {
    /// `None` for arms without a closed form (solved numerically).
    pub fn new(robot: &Robot) -> Option<Self> {
        let chain = StdChain::from_robot(robot);
        let shape = shape_of(&chain);
        if matches!(shape, Shape::Numeric) {
            return None;
        }
        Some(Self {
            robot: robot.clone(),
            base_inverse: (chain.base != Pose::identity()).then(|| chain.base.inverse()),
            tool_inverse: (chain.tool != Pose::identity()).then(|| chain.tool.inverse()),
            chain,
            shape,
        })
    }

    /// [`solve_branch`] for this arm.
    pub fn solve(
        &self,
        target: &Pose,
        config: &ArmConfig,
        seed: &[f64],
    ) -> Result<IkSolution, IkError> {
        let mut joints = vec![0.0; self.robot.dof()];
        let config = self.solve_into(target, config, seed, &mut joints)?;
        Ok(IkSolution { joints, config })
    }

    /// [`BranchIk::solve`] writing the joints into `out` (one value per joint) and returning
    /// the solution's configuration: no allocation for a PUMA-type arm inside its limits, for
    /// callers solving sample after sample.
    pub fn solve_into(
        &self,
        target: &Pose,
        config: &ArmConfig,
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<Option<ArmConfig>, IkError> {
        let robot = &self.robot;
        for got in [seed.len(), out.len()] {
            if got != robot.dof() {
                return Err(IkError::WrongJointCount {
                    expected: robot.dof(),
                    got,
                });
            }
        }
        if let (Shape::Puma(shape), Some(shoulder), Some(elbow), Some(wrist)) =
            (&self.shape, config.shoulder, config.elbow, config.wrist)
            && let Some(raw) = puma_branch::solve_one(
                shape,
                &self.flange_target(target),
                seed,
                (shoulder, elbow, wrist),
            )?
        {
            // The turn of each joint (all six revolute) closest to the seed, as `within_limits`
            // takes it; a joint outside its range goes the general way, which explains the
            // failure.
            let mut joints = raw;
            let mut inside = true;
            for ((v, joint), s) in joints.iter_mut().zip(&robot.joints).zip(seed) {
                *v = nearest_turn(*v, *s, joint.limits);
                inside &= joint.within_limits(*v);
            }
            if inside {
                out.copy_from_slice(&joints);
                return Ok(Some(*config));
            }
        }
        let candidates =
            closed_form_shaped(&self.chain, &self.shape, target, Some(seed), Some(config))?
                .unwrap_or_default();
        let (feasible, best_violation) = within_limits(robot, &candidates, Some(seed));
        if let Some(best) = feasible.into_iter().min_by(|a, b| {
            joint_distance(&a.joints, seed).total_cmp(&joint_distance(&b.joints, seed))
        }) {
            out.copy_from_slice(&best.joints);
            return Ok(best.config);
        }
        if let Some(violation) = best_violation {
            return Err(violation);
        }
        // No candidate in this configuration at all: say which the pose has.
        let all = closed_form_shaped(&self.chain, &self.shape, target, Some(seed), None)?
            .unwrap_or_default();
        let mut available: Vec<String> = within_limits(robot, &all, Some(seed))
            .0
            .iter()
            .filter_map(|s| s.config.map(|c| c.to_string()))
            .collect();
        available.sort();
        available.dedup();
        Err(IkError::NoSolutionForConfig {
            requested: config.to_string(),
            available: available.join("; "),
        })
    }

    /// The flange pose in the chain's base frame for a world tool pose (as
    /// `StdChain::flange_target`, with the inverses taken once).
    fn flange_target(&self, target: &Pose) -> Pose {
        let in_base = match &self.base_inverse {
            Some(inverse) => inverse * target,
            None => *target,
        };
        match &self.tool_inverse {
            Some(inverse) => in_base * inverse,
            None => in_base,
        }
    }

    /// [`configuration`] for this arm.
    pub fn configuration(&self, q: &[f64]) -> Option<ArmConfig> {
        if q.len() != self.robot.dof() {
            return None;
        }
        match &self.shape {
            Shape::Puma(s) => Some(puma::configuration(s, &self.chain, q)),
            Shape::Anthro5(s) => Some(anthro5::configuration(s, &self.chain, q)),
            Shape::Parallel(s) => Some(parallel::configuration(s, q)),
            Shape::Numeric => None,
        }
    }
}

/// The numerical solver on its own, from `seed` (then restarts), whatever the robot's shape.
/// Used for arms without a closed form, and by benchmarks and tests to exercise it on any arm.
pub fn solve_numeric(robot: &Robot, target: &Pose, seed: &[f64]) -> Result<IkSolution, IkError> {
    if seed.len() != robot.dof() {
        return Err(IkError::WrongJointCount {
            expected: robot.dof(),
            got: seed.len(),
        });
    }
    far_beyond_reach(robot, target)?;
    numeric_near(robot, target, seed)
}

/// Above this coordinate (mm) a target is out of reach of any robot a file can describe
/// (`robot::ranges`: 32 links of at most 100 m), and squaring it could overflow.
const FAR_COORDINATE: f64 = 1e12;

/// A target so far away (or not a number) that the solvers' distances would overflow: out of
/// reach, by its distance (scaled, so that it is finite) beyond the reach bound.
fn far_beyond_reach(robot: &Robot, target: &Pose) -> Result<(), IkError> {
    let position = target.translation.vector;
    let rotation_ok = target.rotation.coords.iter().all(|c| c.is_finite());
    let largest = position.amax();
    if largest <= FAR_COORDINATE && rotation_ok {
        return Ok(());
    }
    let distance = if largest.is_finite() {
        largest * (position / largest).norm()
    } else {
        f64::MAX
    };
    Err(IkError::OutOfReach {
        excess_mm: (distance - reach_bound(robot)).max(0.0),
    })
}

fn joint_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Closed-form candidates, or `None` when the robot has no closed form.
fn closed_form(
    chain: &StdChain,
    target: &Pose,
    hint: Option<&[f64]>,
) -> Result<Option<Vec<Candidate>>, IkError> {
    closed_form_shaped(chain, &shape_of(chain), target, hint, None)
}

/// [`closed_form`] for a chain whose shape is known, optionally only the solutions with the
/// configuration `branch` (its `None` fields free).
fn closed_form_shaped(
    chain: &StdChain,
    shape: &Shape,
    target: &Pose,
    hint: Option<&[f64]>,
    branch: Option<&ArmConfig>,
) -> Result<Option<Vec<Candidate>>, IkError> {
    let flange = chain.flange_target(target);
    let mut candidates = match shape {
        Shape::Puma(s) => puma::solve(s, chain, &flange, hint, branch)?,
        Shape::Anthro5(s) => anthro5::solve(s, chain, &flange, hint)?,
        Shape::Parallel(s) => parallel::solve(s, &flange, hint)?,
        Shape::Numeric => return Ok(None),
    };
    if let Some(branch) = branch {
        let request = ConfigRequest {
            shoulder: branch.shoulder,
            elbow: branch.elbow,
            wrist: branch.wrist,
        };
        candidates.retain(|c| request.accepts(c.config.as_ref()));
    }
    Ok(Some(candidates))
}

/// Shifts each revolute value by whole turns into the joint range, closest to the reference
/// (`seed`, else the value in (−180, 180]); returns the in-limit solutions and, if none, the
/// limit error of the candidate whose worst joint is least out of range.
fn within_limits(
    robot: &Robot,
    candidates: &[Candidate],
    seed: Option<&[f64]>,
) -> (Vec<IkSolution>, Option<IkError>) {
    let mut feasible = Vec::new();
    let mut best: Option<(f64, IkError)> = None;
    for cand in candidates {
        let mut joints = cand.joints.clone();
        let mut worst: Option<(f64, IkError)> = None;
        for (i, (v, joint)) in joints.iter_mut().zip(&robot.joints).enumerate() {
            let reference = seed.map_or_else(|| wrap_deg(*v), |s| s[i]);
            if joint.kind == JointKind::Revolute {
                *v = nearest_turn(*v, reference, joint.limits);
            }
            let excess = joint_excess(*v, joint.limits[0], joint.limits[1]);
            if excess > 0.0 && worst.as_ref().is_none_or(|(w, _)| excess > *w) {
                worst = Some((
                    excess,
                    IkError::JointLimit {
                        joint: i + 1,
                        value: *v,
                        min: joint.limits[0],
                        max: joint.limits[1],
                    },
                ));
            }
        }
        match worst {
            None => {
                let config = cand.config;
                if !feasible
                    .iter()
                    .any(|s: &IkSolution| numeric::same_joints(robot, &s.joints, &joints))
                {
                    feasible.push(IkSolution { joints, config });
                }
            }
            Some((excess, err)) => {
                if best.as_ref().is_none_or(|(b, _)| excess < *b) {
                    best = Some((excess, err));
                }
            }
        }
    }
    (feasible, best.map(|(_, e)| e))
}

/// The value `v + 360k` within `limits` closest to `reference`; if none is within the limits,
/// the one closest to the range.
fn nearest_turn(v: f64, reference: f64, limits: [f64; 2]) -> f64 {
    // Within half a turn of the reference (sample after sample, the usual case) the turn is
    // v's own: the quotient below rounds to 0. (`+ 0.0` as there: −0 becomes +0.)
    let nearest = if (reference - v).abs() < 180.0 {
        v + 0.0
    } else {
        v + 360.0 * crate::kinematics::fk::round_nearest((reference - v) / 360.0)
    };
    let inside = |x: f64| x >= limits[0] && x <= limits[1];
    if inside(nearest) {
        return nearest;
    }
    // The nearest turn is outside: the next turns either side, the closer to the reference
    // first; a joint range spans at most a few turns, so ±2 covers every case that can fit.
    let mut best: Option<f64> = None;
    for k in [-1.0, 1.0, -2.0, 2.0] {
        let x = nearest + 360.0 * k;
        if inside(x) && best.is_none_or(|b| (x - reference).abs() < (b - reference).abs()) {
            best = Some(x);
        }
    }
    // Shifting by turns and back rounds: a value inside a range whose bound is a hair from it
    // (a limit of 4.9e-324) may land outside; the value itself is then the answer.
    if best.is_none() && inside(v) {
        return v;
    }
    best.unwrap_or_else(|| {
        [nearest - 360.0, nearest, nearest + 360.0]
            .into_iter()
            .min_by(|a, b| {
                joint_excess(*a, limits[0], limits[1])
                    .total_cmp(&joint_excess(*b, limits[0], limits[1]))
            })
            .unwrap_or(nearest)
    })
}

/// A target certainly beyond the reach bound fails at once, with the error the restarts would
/// end in (25 solves of a long chain for nothing, seconds for 32 joints). The margin keeps a
/// target on the boundary, a stretched arm, for the solver.
fn certainly_out_of_reach(robot: &Robot, target: &Pose) -> Result<(), IkError> {
    let distance = (robot.base.inverse() * target).translation.vector.norm();
    let bound = numeric::reach_bound(robot);
    if distance > bound * (1.0 + 1e-9) + 1e-6 {
        Err(IkError::OutOfReach {
            excess_mm: distance - bound,
        })
    } else {
        Ok(())
    }
}

fn numeric_near(robot: &Robot, target: &Pose, seed: &[f64]) -> Result<IkSolution, IkError> {
    certainly_out_of_reach(robot, target)?;
    match numeric::solve_with_restarts(robot, target, seed, true) {
        Ok(outcome) => {
            let cand = Candidate {
                joints: outcome.joints,
                config: None,
            };
            // The solver keeps every joint within its limits; should the turn shifting of
            // `within_limits` still refuse one, that is its limit error, never a panic.
            let (mut feasible, violation) = within_limits(robot, &[cand], Some(seed));
            if feasible.is_empty() {
                return Err(violation.unwrap_or(IkError::NotConverged {
                    iterations: 0,
                    position_error_mm: f64::NAN,
                    rotation_error_deg: f64::NAN,
                }));
            }
            Ok(feasible.remove(0))
        }
        Err(best) => Err(numeric_failure(robot, target, seed, &best)),
    }
}

fn numeric_all(robot: &Robot, target: &Pose, seed: &[f64]) -> Result<Vec<IkSolution>, IkError> {
    certainly_out_of_reach(robot, target)?;
    let (found, best) = numeric::solve_many(robot, target, seed);
    if found.is_empty() {
        return Err(numeric_failure(robot, target, seed, &best));
    }
    let candidates: Vec<Candidate> = found
        .into_iter()
        .map(|joints| Candidate {
            joints,
            config: None,
        })
        .collect();
    Ok(within_limits(robot, &candidates, None).0)
}

/// Explains a failed numerical solve: beyond the reach bound; or reachable only outside the
/// joint limits (an unconstrained solve converges); or not converged.
fn numeric_failure(robot: &Robot, target: &Pose, seed: &[f64], best: &numeric::Outcome) -> IkError {
    let local = robot.base.inverse() * target;
    let distance = local.translation.vector.norm();
    let bound = numeric::reach_bound(robot);
    if distance > bound {
        return IkError::OutOfReach {
            excess_mm: distance - bound,
        };
    }
    if let Ok(free) = numeric::solve_with_restarts(robot, target, seed, false) {
        let cand = Candidate {
            joints: free.joints,
            config: None,
        };
        if let (_, Some(err)) = within_limits(robot, &[cand], Some(seed)) {
            return err;
        }
    }
    let q = &best.joints;
    if crate::kinematics::is_singular(robot, q) && best.position_error_mm < 1.0 {
        return IkError::Singular {
            manipulability: crate::kinematics::normalized_manipulability(robot, q),
        };
    }
    let (pos, rot) = numeric::residual(robot, target, q);
    IkError::NotConverged {
        iterations: best.iterations,
        position_error_mm: pos,
        rotation_error_deg: rot.to_degrees(),
    }
}
