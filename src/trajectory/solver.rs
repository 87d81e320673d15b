//! The robot's own inverse kinematics as the Cartesian planner's solver, with fast solves for
//! consecutive samples of a path.
//!
//! Branch solve (arms with a closed form, while the path's configuration is settled): the
//! sample is solved exactly in that configuration alone ([`BranchIk`]), accepted when no joint
//! moved more than [`TRACK_MAX_STEP`] from the guess; a larger move is the branch jumping at a
//! singular surface the path crosses, and the Newton tracking below answers instead, following
//! the arm across it so that the planner sees the change of configuration.
//!
//! Tracking (the notes' step 4, the inverse Jacobian relation): from the previous sample's
//! joints, Newton steps J(q)·Δq = e on the pose error e converge in one to three iterations,
//! since consecutive samples are a few millimetres apart; the answer is checked by forward
//! kinematics to 1e-8 mm and 1e-10 rad. It stays on the branch it starts on, which is what
//! "closest solution" means along a path. Where it does not converge (near a singularity, at a
//! joint limit) the full closed-form or numerical [`kinematics::solve_near`] answers instead.

use nalgebra::{Matrix6, SMatrix, Vector6};

use crate::geometry::Pose;
use crate::kinematics::ik::BranchIk;
use crate::kinematics::{self, ArmConfig, ConfigRequest, Elbow, Shoulder, Wrist, length_scale};
use crate::robot::{JointKind, Robot};

use super::cartesian::{CartesianSolver, Configuration, Tracked};

/// [`kinematics::solve_near`] for one robot with one configuration request (LEFTY, ABOVE, …):
/// the closest solution to the seed that the request accepts.
#[derive(Debug, Clone)]
pub struct RobotIk {
    robot: Robot,
    request: ConfigRequest,
    /// Weight of the rotation error against the position error: the arm's length scale, mm.
    rotation_weight: f64,
    /// Whether the arm has configurations at all (checked once: the query costs a chain scan).
    has_configurations: bool,
    /// The arm's closed form, analysed once, when it has one.
    branch_ik: Option<BranchIk>,
}

/// Newton tracking stops at these errors (the numerical solver's own are 1e-9 mm, 1e-12 rad).
const TRACK_POSITION_MM: f64 = 1e-8;
const TRACK_ROTATION_RAD: f64 = 1e-10;
const TRACK_ITERATIONS: usize = 4;
/// The most (deg or mm) a tracked joint may move from the guess: consecutive samples are
/// close, so a larger move means the iteration jumped branches.
const TRACK_MAX_STEP: f64 = 5.0;

impl RobotIk {
    pub fn new(robot: &Robot, request: ConfigRequest) -> Self {
        let branch_ik = BranchIk::new(robot);
        let zeros = vec![0.0; robot.dof()];
        Self {
            has_configurations: branch_ik
                .as_ref()
                .is_some_and(|ik| ik.configuration(&zeros).is_some()),
            branch_ik,
            rotation_weight: length_scale(robot),
            robot: robot.clone(),
            request,
        }
    }

    /// Newton iterations from `seed` to `target`, or `None` if they do not converge inside the
    /// joint limits. Arms of up to six joints (weighted least squares for fewer than six). With
    /// six joints, also the sign of det J at the answer: it flips exactly where the path crosses
    /// a singular surface, the boundary between configurations.
    fn newton(&self, target: &Pose, seed: &[f64]) -> Option<(Vec<f64>, Option<bool>)> {
        let n = self.robot.dof();
        if n > 6 || n == 0 {
            return None;
        }
        let mut q = seed.to_vec();
        let mut columns = [0.0; 36];
        let weight = self.rotation_weight;
        // The Jacobian is needed to step, not to test convergence: after the first step the
        // error is tested by forward kinematics alone, and the step's own factorization gives
        // the sign of det J (at a point within the last step of the answer).
        let mut sign = None;
        let mut need_jacobian = true;
        for _ in 0..=TRACK_ITERATIONS {
            let pose = if need_jacobian {
                kinematics::jacobian_into(&self.robot, &q, &mut columns[..6 * n])
            } else {
                kinematics::forward(&self.robot, &q)
            };
            let dp = target.translation.vector - pose.translation.vector;
            let dr = (target.rotation * pose.rotation.inverse()).scaled_axis();
            let converged = dp.norm() < TRACK_POSITION_MM && dr.norm() < TRACK_ROTATION_RAD;
            if converged && (sign.is_some() || n != 6) {
                let inside = q
                    .iter()
                    .zip(&self.robot.joints)
                    .all(|(v, joint)| joint.within_limits(*v));
                // Near a singularity a Newton step can leap to a distant solution; the path's
                // continuation is then the closest one, which the full solver finds.
                let near = q
                    .iter()
                    .zip(seed)
                    .all(|(a, b)| (a - b).abs() <= TRACK_MAX_STEP);
                return (inside && near).then_some((q, sign));
            }
            if !need_jacobian {
                kinematics::jacobian_into(&self.robot, &q, &mut columns[..6 * n]);
            }
            let jacobian = SMatrix::<f64, 6, 6>::from_column_slice(&columns);
            let error = Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
            let step = if n == 6 {
                let lu = jacobian.lu();
                sign = Some(lu.determinant() > 0.0);
                lu.solve(&error)?
            } else {
                // Normal equations of the weighted problem, padded to 6 × 6 with identity rows
                // for the missing joints: (Jᵀ W J) Δ = Jᵀ W e, W = diag(1, 1, 1, L², L², L²).
                let mut weighted = jacobian;
                for row in 3..6 {
                    for col in 0..n {
                        weighted[(row, col)] *= weight * weight;
                    }
                }
                let mut normal: Matrix6<f64> = jacobian.transpose() * weighted;
                for k in n..6 {
                    normal[(k, k)] = 1.0;
                }
                normal.cholesky()?.solve(&(weighted.transpose() * error))
            };
            for (i, joint) in self.robot.joints.iter().enumerate() {
                q[i] += match joint.kind {
                    JointKind::Revolute => step[i].to_degrees(),
                    JointKind::Prismatic => step[i],
                };
            }
            need_jacobian = false;
        }
        None
    }
}

/// The configuration a [`Configuration`]'s words name (empty words: no such choice).
fn config_of_words(words: &Configuration) -> ArmConfig {
    let [shoulder, elbow, wrist] = words.0;
    ArmConfig {
        shoulder: match shoulder {
            "lefty" => Some(Shoulder::Lefty),
            "righty" => Some(Shoulder::Righty),
            _ => None,
        },
        elbow: match elbow {
            "above" => Some(Elbow::Above),
            "below" => Some(Elbow::Below),
            _ => None,
        },
        wrist: match wrist {
            "flip" => Some(Wrist::Flip),
            "noflip" => Some(Wrist::NoFlip),
            _ => None,
        },
    }
}

/// The configuration as the three words of the spec's JSON (`righty above noflip`).
pub fn configuration_words(config: &ArmConfig) -> Configuration {
    Configuration([
        match config.shoulder {
            Some(Shoulder::Lefty) => "lefty",
            Some(Shoulder::Righty) => "righty",
            None => "",
        },
        match config.elbow {
            Some(Elbow::Above) => "above",
            Some(Elbow::Below) => "below",
            None => "",
        },
        match config.wrist {
            Some(Wrist::Flip) => "flip",
            Some(Wrist::NoFlip) => "noflip",
            None => "",
        },
    ])
}

impl CartesianSolver for RobotIk {
    fn solve_near(&self, target: &Pose, seed: &[f64]) -> Result<Vec<f64>, String> {
        kinematics::solve_near(&self.robot, target, seed, &self.request)
            .map(|solution| solution.joints)
            .map_err(|err| err.to_string())
    }

    fn track_near(&self, target: &Pose, seed: &[f64]) -> Result<Tracked, String> {
        match self.newton(target, seed) {
            Some((q, branch_sign)) => Ok(Tracked {
                q,
                branch_sign,
                config: None,
            }),
            None => self.solve_near(target, seed).map(|q| Tracked {
                q,
                branch_sign: None,
                config: None,
            }),
        }
    }

    /// With a closed form and a known configuration, the sample is solved exactly in that
    /// configuration's branch alone (cheaper than a Newton step and its FK check). The answer
    /// is taken only if it continues the path: a joint that moved more than `TRACK_MAX_STEP`
    /// (5 deg or mm) from the guess means the branch itself jumps there (the path crosses a
    /// singular surface into another configuration), and Newton tracking, which follows the
    /// arm continuously across it, answers instead, so the planner sees the change.
    fn track_in_branch(
        &self,
        target: &Pose,
        seed: &[f64],
        branch: Option<Configuration>,
        reuse: Vec<f64>,
    ) -> Result<Tracked, String> {
        if let (Some(ik), Some(words)) = (&self.branch_ik, branch) {
            let config = config_of_words(&words);
            let mut q = reuse;
            q.clear();
            q.resize(seed.len(), 0.0);
            if self.request.accepts(Some(&config))
                && let Ok(solved) = ik.solve_into(target, &config, seed, &mut q)
                && q.iter()
                    .zip(seed)
                    .all(|(a, b)| (a - b).abs() <= TRACK_MAX_STEP)
            {
                return Ok(Tracked {
                    config: solved.map(|c| configuration_words(&c)),
                    q,
                    branch_sign: None,
                });
            }
        }
        self.track_near(target, seed)
    }

    fn solve_in_branch(
        &self,
        target: &Pose,
        seed: &[f64],
        branch: Configuration,
    ) -> Option<Vec<f64>> {
        // The closed form `track_in_branch` takes in the branch, without its bound on the step
        // from the seed (once per motion: the allocating `BranchIk::solve` will do).
        let ik = self.branch_ik.as_ref()?;
        let config = config_of_words(&branch);
        if !self.request.accepts(Some(&config)) {
            return None;
        }
        ik.solve(target, &config, seed)
            .ok()
            .map(|solution| solution.joints)
    }

    fn configuration(&self, q: &[f64]) -> Option<Configuration> {
        if !self.has_configurations {
            return None;
        }
        let ik = self.branch_ik.as_ref()?;
        ik.configuration(q).map(|c| configuration_words(&c))
    }

    fn is_singular(&self, q: &[f64]) -> bool {
        kinematics::is_singular(&self.robot, q)
    }
}
