//! A robot's chain rewritten in standard DH, the form the closed-form solvers read.
//!
//! A modified-DH chain base · Π Rx(α'ᵢ)·Tx(a'ᵢ)·Rz(θᵢ)·Tz(dᵢ) · tool regroups exactly into
//! base·Rx(α'₁)·Tx(a'₁) · Π Rz(θᵢ)·Tz(dᵢ)·Tx(a'ᵢ₊₁)·Rx(α'ᵢ₊₁) · tool (Tx and Rx commute), i.e. a
//! standard-DH chain with the same joint values, the first row's twist and length moved into the
//! base, and a last row with a = α = 0. So every closed form is written once, for standard DH.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::geometry::Pose;
use crate::kinematics::fk::{round_nearest, sin_cos_deg};
use crate::kinematics::link_transform;
use crate::robot::{DhConvention, Joint, Robot};

/// A kinematically identical standard-DH chain: `base · A₁(q₁) ··· Aₙ(qₙ) · tool`.
#[derive(Debug, Clone)]
pub(crate) struct StdChain {
    pub base: Pose,
    pub tool: Pose,
    pub rows: Vec<Joint>,
}

impl StdChain {
    pub fn from_robot(robot: &Robot) -> StdChain {
        match robot.dh {
            DhConvention::Standard => StdChain {
                base: robot.base,
                tool: robot.tool,
                rows: robot.joints.clone(),
            },
            DhConvention::Modified => {
                let mut rows = robot.joints.clone();
                let (first_a, first_alpha) =
                    rows.first().map(|j| (j.a, j.alpha)).unwrap_or((0.0, 0.0));
                let shift = Isometry3::from_parts(
                    Translation3::new(first_a, 0.0, 0.0),
                    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), first_alpha.to_radians()),
                );
                for (i, row) in rows.iter_mut().enumerate() {
                    let (a, alpha) = robot
                        .joints
                        .get(i + 1)
                        .map(|j| (j.a, j.alpha))
                        .unwrap_or((0.0, 0.0));
                    row.a = a;
                    row.alpha = alpha;
                }
                StdChain {
                    base: robot.base * shift,
                    tool: robot.tool,
                    rows,
                }
            }
        }
    }

    /// The flange pose (last link frame) in the chain's base frame for a world tool target.
    pub fn flange_target(&self, target: &Pose) -> Pose {
        self.base.inverse() * target * self.tool.inverse()
    }

    /// The pose of frame `k` (after rows 1..=k) in the chain's base frame.
    pub fn frame(&self, q: &[f64], k: usize) -> Pose {
        let mut pose = Pose::identity();
        for (row, value) in self.rows.iter().zip(q).take(k) {
            pose *= link_transform(DhConvention::Standard, row, *value);
        }
        pose
    }
}

/// An angle in degrees wrapped to (−180, 180] without `fmod` (this runs per joint per
/// candidate in the closed forms' hot path).
pub(crate) fn wrap_deg(deg: f64) -> f64 {
    let r = deg - 360.0 * round_nearest(deg / 360.0);
    if r <= -180.0 { r + 360.0 } else { r }
}

/// Rotation about z by `deg` degrees (exact at multiples of 90°).
pub(crate) fn rz(deg: f64) -> Rotation3<f64> {
    let (s, c) = sin_cos_deg(deg);
    rz_sin_cos(s, c)
}

/// Rotation about z by the angle whose sine is `s` and cosine `c`.
#[inline]
pub(crate) fn rz_sin_cos(s: f64, c: f64) -> Rotation3<f64> {
    Rotation3::from_matrix_unchecked(Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0))
}

/// Rotation about x by `deg` degrees (exact at multiples of 90°).
pub(crate) fn rx(deg: f64) -> Rotation3<f64> {
    let (s, c) = sin_cos_deg(deg);
    Rotation3::from_matrix_unchecked(Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c))
}

/// `m · Rx(sign · 90°)` with `sign` = ±1: the same as the product with [`rx`] (whose entries
/// are then exactly 0 and ±1), as a permutation and negation of columns.
#[inline]
pub(crate) fn times_rx_right_angle(m: &Rotation3<f64>, sign: f64) -> Rotation3<f64> {
    let a = m.matrix();
    Rotation3::from_matrix_unchecked(Matrix3::new(
        a[(0, 0)],
        a[(0, 2)] * sign,
        -a[(0, 1)] * sign,
        a[(1, 0)],
        a[(1, 2)] * sign,
        -a[(1, 1)] * sign,
        a[(2, 0)],
        a[(2, 2)] * sign,
        -a[(2, 1)] * sign,
    ))
}

/// `m · Rz(θ)` for θ given by its sine `s` and cosine `c`: the product with [`rz`] without
/// its zero terms (the third column is kept).
#[inline]
pub(crate) fn times_rz(m: &Rotation3<f64>, s: f64, c: f64) -> Rotation3<f64> {
    let a = m.matrix();
    let mut out = *a;
    out.set_column(0, &(a.column(0) * c + a.column(1) * s));
    out.set_column(1, &(a.column(1) * c - a.column(0) * s));
    Rotation3::from_matrix_unchecked(out)
}

/// Whether an angle in degrees equals `target` degrees modulo 360, within `1e-9` deg.
pub(crate) fn angle_is(deg: f64, target: f64) -> bool {
    let d = (deg - target).rem_euclid(360.0);
    !(1e-9..=360.0 - 1e-9).contains(&d)
}

/// +1 for a twist of +90°, -1 for -90°, None otherwise.
pub(crate) fn right_angle_sign(deg: f64) -> Option<f64> {
    if angle_is(deg, 90.0) {
        Some(1.0)
    } else if angle_is(deg, -90.0) {
        Some(-1.0)
    } else {
        None
    }
}

/// Whether a length is zero for the purpose of shape detection (1e-9 mm).
pub(crate) fn is_zero(mm: f64) -> bool {
    mm.abs() < 1e-9
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::forward;
    use crate::robot::JointKind;

    #[test]
    fn modified_chain_rewrites_to_the_same_kinematics() {
        let row = |a: f64, alpha: f64, d: f64, theta: f64, kind| Joint {
            kind,
            a,
            alpha,
            d,
            theta,
            limits: [-360.0, 360.0],
            max_velocity: 1.0,
            max_acceleration: 1.0,
            servo: None,
            radius: 0.0,
        };
        let robot = Robot {
            name: "m".into(),
            dh: DhConvention::Modified,
            base: crate::geometry::rpy(10.0, 20.0, 30.0, 5.0, -7.0, 40.0),
            tool: crate::geometry::rpy(0.0, 5.0, 80.0, 0.0, 30.0, 0.0),
            joints: vec![
                row(15.0, 30.0, 100.0, 10.0, JointKind::Revolute),
                row(200.0, -90.0, 0.0, 0.0, JointKind::Prismatic),
                row(50.0, 45.0, 30.0, -20.0, JointKind::Revolute),
            ],
            description: String::new(),
            ready: vec![0.0; 3],
            max_tool_speed: 1000.0,
        };
        let chain = StdChain::from_robot(&robot);
        let q = [33.0, 120.0, -71.0];
        let via_chain = chain.base * chain.frame(&q, 3) * chain.tool;
        let direct = forward(&robot, &q);
        assert!((via_chain.translation.vector - direct.translation.vector).norm() < 1e-9);
        assert!(via_chain.rotation.angle_to(&direct.rotation) < 1e-12);
    }
}
