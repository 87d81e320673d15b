//! The built-in Adept robots (`robots/viper_s850.toml`, `robots/cobra_s600.toml`) against
//! closed forms written independently of RPL's DH chain: ViSP's forward kinematics of the
//! Viper 850 (`vpViper::get_fMe`, in the controller's joint angles) and the SCARA's plane
//! geometry, at seeded random joint values; the V+ software limits ViSP sets.

use nalgebra::{Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rpl::kinematics::forward;
use rpl::robot::{Robot, builtin_robot};

fn robot(name: &str) -> Robot {
    builtin_robot(name).unwrap_or_else(|| panic!("{name} is a built-in"))
}

fn random_q(rng: &mut ChaCha8Rng, robot: &Robot) -> Vec<f64> {
    robot
        .joints
        .iter()
        .map(|j| rng.random_range(j.limits[0]..=j.limits[1]))
        .collect()
}

/// ViSP's closed-form forward kinematics of the Viper 850 (flange at d6 = 80 mm beyond the
/// wrist centre), joint angles in degrees as the controller reports them.
fn visp_viper850(q: &[f64]) -> (Matrix3<f64>, Vector3<f64>) {
    let (a1, a2, a3, d1, d4, d6) = (75.0, 365.0, 90.0, 335.0, 405.0, 80.0);
    let r: Vec<f64> = q.iter().map(|v| v.to_radians()).collect();
    let (c1, s1) = (r[0].cos(), r[0].sin());
    let (c2, s2) = (r[1].cos(), r[1].sin());
    let (c4, s4) = (r[3].cos(), r[3].sin());
    let (c5, s5) = (r[4].cos(), r[4].sin());
    let (c6, s6) = (r[5].cos(), r[5].sin());
    let (c23, s23) = ((r[1] + r[2]).cos(), (r[1] + r[2]).sin());
    let rot = Matrix3::new(
        c1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) - s1 * (s4 * c5 * c6 + c4 * s6),
        -c1 * (c23 * (c4 * c5 * s6 + s4 * c6) - s23 * s5 * s6) + s1 * (s4 * c5 * s6 - c4 * c6),
        c1 * (c23 * c4 * s5 + s23 * c5) - s1 * s4 * s5,
        -s1 * (c23 * (-c4 * c5 * c6 + s4 * s6) + s23 * s5 * c6) + c1 * (s4 * c5 * c6 + c4 * s6),
        -s1 * (c23 * (c4 * c5 * s6 + s4 * c6) - s23 * s5 * s6) - c1 * (s4 * c5 * s6 - c4 * c6),
        s1 * (c23 * c4 * s5 + s23 * c5) + c1 * s4 * s5,
        s23 * (s4 * s6 - c4 * c5 * c6) - c23 * s5 * c6,
        s23 * (c4 * c5 * s6 + s4 * c6) + c23 * s5 * s6,
        -s23 * c4 * s5 + c23 * c5,
    );
    let reach = c23 * (c4 * s5 * d6 - a3) + s23 * (c5 * d6 + d4) + a1 + a2 * c2;
    let t = Vector3::new(
        c1 * reach - s1 * s4 * s5 * d6,
        s1 * reach + c1 * s4 * s5 * d6,
        s23 * (a3 - c4 * s5 * d6) + c23 * (c5 * d6 + d4) - a2 * s2 + d1,
    );
    (rot, t)
}

#[test]
fn the_viper_s850_is_visps_viper_850_at_random_joints() {
    let viper = robot("viper_s850");
    let mut rng = ChaCha8Rng::seed_from_u64(850);
    for _ in 0..500 {
        let q = random_q(&mut rng, &viper);
        let pose = forward(&viper, &q);
        let (rot, t) = visp_viper850(&q);
        let m = pose.rotation.to_rotation_matrix();
        assert!(
            (pose.translation.vector - t).norm() < 1e-9,
            "{q:?}: {} vs {t}",
            pose.translation.vector
        );
        assert!((m.matrix() - rot).norm() < 1e-12, "{q:?}");
    }
}

#[test]
fn the_viper_s850_has_the_v_plus_software_limits() {
    // ViSP's vpViper850: joint_min / joint_max, the controller's limits in degrees.
    let expected = [
        [-170.0, 170.0],
        [-190.0, 45.0],
        [-29.0, 256.0],
        [-190.0, 190.0],
        [-120.0, 120.0],
        [-360.0, 360.0],
    ];
    let viper = robot("viper_s850");
    let limits: Vec<[f64; 2]> = viper.joints.iter().map(|j| j.limits).collect();
    assert_eq!(limits, expected);
}

#[test]
fn a_common_viper_precision_point_is_the_arm_up_and_the_flange_down() {
    // #PPOINT(0, -90, 180, 0, 90, 0): x = a1 + d4, z = d1 + a2 + a3 - d6, approach -z.
    let pose = forward(&robot("viper_s850"), &[0.0, -90.0, 180.0, 0.0, 90.0, 0.0]);
    let p = pose.translation.vector;
    assert!((p - Vector3::new(480.0, 0.0, 710.0)).norm() < 1e-9, "{p}");
    let approach = pose.rotation * Vector3::z();
    assert!((approach + Vector3::z()).norm() < 1e-12, "{approach}");
}

#[test]
fn the_cobra_s600_is_a_planar_arm_with_a_quill_counting_down() {
    let cobra = robot("cobra_s600");
    let mut rng = ChaCha8Rng::seed_from_u64(600);
    for _ in 0..500 {
        let q = random_q(&mut rng, &cobra);
        let pose = forward(&cobra, &q);
        let (t1, t12) = (q[0].to_radians(), (q[0] + q[1]).to_radians());
        let expected = Vector3::new(
            325.0 * t1.cos() + 275.0 * t12.cos(),
            325.0 * t1.sin() + 275.0 * t12.sin(),
            387.0 - q[2],
        );
        let p = pose.translation.vector;
        assert!((p - expected).norm() < 1e-9, "{q:?}: {p} vs {expected}");
        // The flange points down; its x axis is at q1 + q2 - q4 in the plane.
        let z = pose.rotation * Vector3::z();
        assert!((z + Vector3::z()).norm() < 1e-12, "{q:?}: {z}");
        let x = pose.rotation * Vector3::x();
        let angle = (q[0] + q[1] - q[3]).to_radians();
        assert!(
            (x - Vector3::new(angle.cos(), angle.sin(), 0.0)).norm() < 1e-12,
            "{q:?}: {x}"
        );
    }
    // V+'s quill range: 0 (top) to 210 mm down.
    assert_eq!(cobra.joints[2].limits, [0.0, 210.0]);
}
