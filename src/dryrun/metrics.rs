//! What the dry run measures each control period: the joints' distance to their limits and the
//! arm's manipulability.

use nalgebra::{DMatrix, Matrix6};

use crate::kinematics::{jacobian_into, length_scale};
use crate::robot::{JointKind, Robot};

/// The distance of `value` to the nearer limit of `[min, max]` (negative outside).
pub fn limit_margin(value: f64, limits: [f64; 2]) -> f64 {
    (value - limits[0]).min(limits[1] - value)
}

/// The joint nearest one of its limits at `q`: (joint index from 0, margin).
pub fn smallest_margin(robot: &Robot, q: &[f64]) -> Option<(usize, f64)> {
    robot
        .joints
        .iter()
        .zip(q)
        .map(|(joint, &v)| limit_margin(v, joint.limits))
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The normalized manipulability of `kinematics::normalized_manipulability` (the product of the
/// singular values of the Jacobian with lengths in units of the arm's length scale), computed
/// as a determinant: |det J| for six joints, √det(JᵀJ) for fewer, √det(JJᵀ) for more. The
/// same number for a fraction of the SVD's cost, which matters at one per control period.
pub fn manipulability(robot: &Robot, q: &[f64]) -> f64 {
    let n = robot.dof();
    let scale = length_scale(robot);
    let normalize = |j: &mut [f64]| {
        for (c, joint) in robot.joints.iter().enumerate() {
            let col = &mut j[6 * c..6 * c + 6];
            for v in &mut col[..3] {
                *v /= scale;
            }
            if joint.kind == JointKind::Prismatic {
                col.iter_mut().for_each(|v| *v *= scale);
            }
        }
    };
    if n == 6 {
        // On the stack: one per control period.
        let mut data = [0.0; 36];
        jacobian_into(robot, q, &mut data);
        normalize(&mut data);
        return Matrix6::from_column_slice(&data).determinant().abs();
    }
    let mut data = vec![0.0; 6 * n];
    jacobian_into(robot, q, &mut data);
    normalize(&mut data);
    let j = DMatrix::from_column_slice(6, n, &data);
    let det = if n < 6 {
        (j.transpose() * &j).determinant()
    } else {
        (&j * j.transpose()).determinant()
    };
    det.max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::normalized_manipulability;
    use crate::robot::builtin_robot;

    #[test]
    fn the_determinant_is_the_product_of_the_singular_values() {
        let mut rng = crate::rng::SplitMix64::new(3);
        for name in [
            "puma560",
            "stanford",
            "scara",
            "planar3",
            "anthro5",
            "ur5",
            "cylindrical",
        ] {
            let robot = builtin_robot(name).unwrap();
            for _ in 0..50 {
                let q: Vec<f64> = robot
                    .joints
                    .iter()
                    .map(|j| {
                        let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
                        j.limits[0] + u * (j.limits[1] - j.limits[0])
                    })
                    .collect();
                let svd = normalized_manipulability(&robot, &q);
                let det = manipulability(&robot, &q);
                assert!(
                    (svd - det).abs() <= 1e-9 * svd.max(1e-6),
                    "{name} {q:?}: {svd} vs {det}"
                );
            }
        }
    }

    #[test]
    fn the_margin_is_to_the_nearer_limit() {
        assert_eq!(limit_margin(150.0, [-160.0, 160.0]), 10.0);
        assert_eq!(limit_margin(-150.0, [-160.0, 160.0]), 10.0);
        assert_eq!(limit_margin(170.0, [-160.0, 160.0]), -10.0);
        let puma = builtin_robot("puma560").unwrap();
        // READY (0, 90, -90, 0, 0, 0): joint 3 is 135 from -225 and 135 from 45; joint 2 is 135
        // from both ends of [-45, 225]; joint 5, 100 from both; joint 4, 110 from -110.
        let (joint, margin) = smallest_margin(&puma, &puma.ready).unwrap();
        assert_eq!((joint, margin), (4, 100.0));
    }
}
