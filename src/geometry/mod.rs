//! Pose conventions shared by every layer: V+ transformations (x, y, z, yaw, pitch, roll with
//! ZYZ′ Euler angles) and the course notes' roll-pitch-yaw (R = Rz(rz)·Ry(ry)·Rx(rx)).
//!
//! Lengths are millimetres and angles degrees at this boundary; nalgebra types inside.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

mod atan;

pub(crate) use atan::atan2;

/// A rigid pose (rotation + translation), millimetres.
pub type Pose = Isometry3<f64>;

/// Below this (degrees) the middle Euler angle is treated as degenerate (gimbal lock), and the
/// first angle is reported as 0, as V+ does (`TRANS(480,0,500,0,180,-90)`).
pub const EULER_DEGENERATE_DEG: f64 = 1e-9;

/// Rotation about the world Z axis by `deg` degrees.
pub fn rot_z(deg: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), deg.to_radians())
}

/// Rotation about the world Y axis by `deg` degrees.
pub fn rot_y(deg: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::y_axis(), deg.to_radians())
}

/// Rotation about the world X axis by `deg` degrees.
pub fn rot_x(deg: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::x_axis(), deg.to_radians())
}

/// Builds a pose from a translation (mm) and a rotation matrix.
pub fn pose_from(translation: Vector3<f64>, rotation: Rotation3<f64>) -> Pose {
    Isometry3::from_parts(
        Translation3::from(translation),
        UnitQuaternion::from_rotation_matrix(&rotation),
    )
}

/// V+ `TRANS(x, y, z, yaw, pitch, roll)`: R = Rz(yaw)·Ry(pitch)·Rz(roll), i.e. yaw about Z,
/// then pitch about the new Y, then roll about the new Z.
pub fn trans(x: f64, y: f64, z: f64, yaw: f64, pitch: f64, roll: f64) -> Pose {
    pose_from(
        Vector3::new(x, y, z),
        rot_z(yaw) * rot_y(pitch) * rot_z(roll),
    )
}

/// The course notes' roll-pitch-yaw pose: R = Rz(rz)·Ry(ry)·Rx(rx) (also the robot file's `rpy`).
pub fn rpy(x: f64, y: f64, z: f64, rx: f64, ry: f64, rz: f64) -> Pose {
    pose_from(Vector3::new(x, y, z), rot_z(rz) * rot_y(ry) * rot_x(rx))
}

/// Splits a pose into V+ components `[x, y, z, yaw, pitch, roll]`, pitch in [0, 180] degrees.
/// At pitch 0 or 180 (gimbal lock) yaw is reported as 0 and the whole turn goes into roll.
pub fn to_trans(pose: &Pose) -> [f64; 6] {
    let r = pose.rotation.to_rotation_matrix();
    let m: &Matrix3<f64> = r.matrix();
    let t = pose.translation.vector;
    let sin_pitch = (m[(0, 2)].powi(2) + m[(1, 2)].powi(2)).sqrt();
    let pitch = atan2(sin_pitch, m[(2, 2)]);
    let (yaw, roll) = if sin_pitch.to_degrees() > EULER_DEGENERATE_DEG {
        (atan2(m[(1, 2)], m[(0, 2)]), atan2(m[(2, 1)], -m[(2, 0)]))
    } else if m[(2, 2)] > 0.0 {
        // R = Rz(yaw + roll): put it all in roll.
        (0.0, atan2(m[(1, 0)], m[(0, 0)]))
    } else {
        // R = Rz(yaw)·Ry(180)·Rz(roll) = Rz(yaw - roll)·Ry(180): with yaw = 0, R = Ry(180)·Rz(roll),
        // whose first row is (-cos roll, sin roll, 0).
        (0.0, atan2(m[(0, 1)], -m[(0, 0)]))
    };
    [
        t.x,
        t.y,
        t.z,
        clean_angle(yaw.to_degrees()),
        clean_angle(pitch.to_degrees()),
        clean_angle(roll.to_degrees()),
    ]
}

/// Splits a pose into `[x, y, z, rx, ry, rz]` with R = Rz(rz)·Ry(ry)·Rx(rx), ry in [-90, 90].
/// At ry = ±90 (gimbal lock) rz is reported as 0.
pub fn to_rpy(pose: &Pose) -> [f64; 6] {
    let r = pose.rotation.to_rotation_matrix();
    let m = r.matrix();
    let t = pose.translation.vector;
    let cos_ry = (m[(0, 0)].powi(2) + m[(1, 0)].powi(2)).sqrt();
    let ry = atan2(-m[(2, 0)], cos_ry);
    let (rx, rz) = if cos_ry.to_degrees() > EULER_DEGENERATE_DEG {
        (atan2(m[(2, 1)], m[(2, 2)]), atan2(m[(1, 0)], m[(0, 0)]))
    } else if m[(2, 0)] < 0.0 {
        // ry = +90: R = Ry(90)·Rx(rx - rz) with rz = 0; row 0 is (0, sin rx, cos rx).
        (atan2(m[(0, 1)], m[(0, 2)]), 0.0)
    } else {
        // ry = -90: R = Ry(-90)·Rx(rx + rz) with rz = 0; row 0 is (0, -sin rx, -cos rx).
        (atan2(-m[(0, 1)], -m[(0, 2)]), 0.0)
    };
    [
        t.x,
        t.y,
        t.z,
        clean_angle(rx.to_degrees()),
        clean_angle(ry.to_degrees()),
        clean_angle(rz.to_degrees()),
    ]
}

/// Maps an angle in degrees to (-180, 180], so that -180 prints as 180 and output is stable.
pub fn clean_angle(deg: f64) -> f64 {
    // `%` is libm's fmod, exact, which leaves |deg| < 360 as it is: atan2's angles skip it.
    let mut a = if deg.abs() < 360.0 { deg } else { deg % 360.0 };
    if a <= -180.0 {
        a += 360.0;
    } else if a > 180.0 {
        a -= 360.0;
    }
    // Values within rounding of +-180 are reported as 180, one canonical form.
    if (a + 180.0).abs() < 1e-12 { 180.0 } else { a }
}

/// Angle between two rotations, degrees.
pub fn rotation_distance_deg(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    a.angle_to(b).to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_pose_eq(a: &Pose, b: &Pose) {
        let da = (a.translation.vector - b.translation.vector).norm();
        let dr = a.rotation.angle_to(&b.rotation);
        assert!(da < 1e-9 && dr < 1e-9, "poses differ: {a} vs {b}");
    }

    #[test]
    fn trans_is_zyz_euler() {
        // Rz(90)·Ry(90)·Rz(0): the tool z axis (third column) points along world -?
        // By hand: Ry(90) maps z to x; Rz(90) maps x to y. So the approach vector is +y.
        let p = trans(0.0, 0.0, 0.0, 90.0, 90.0, 0.0);
        let a = p.rotation * Vector3::z();
        assert!((a - Vector3::y()).norm() < 1e-12);
    }

    #[test]
    fn vplus_module_example_matrix() {
        // The V+ module file stores TRANS(480,0,500,0,180,-90) with rotation 0 -1 0 / -1 0 0 / 0 0 -1.
        let p = trans(480.0, 0.0, 500.0, 0.0, 180.0, -90.0);
        let m = p.rotation.to_rotation_matrix().into_inner();
        let expected = Matrix3::new(0.0, -1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
        assert!((m - expected).norm() < 1e-12);
        let c = to_trans(&p);
        let want = [480.0, 0.0, 500.0, 0.0, 180.0, -90.0];
        for (got, want) in c.iter().zip(want) {
            assert!((got - want).abs() < 1e-9, "{c:?}");
        }
    }

    #[test]
    fn rpy_matches_notes_convention() {
        // Rz(90)·Ry(0)·Rx(90): x stays mapped by Rz to y; z maps by Rx(90) to -y then Rz to +x.
        let p = rpy(0.0, 0.0, 0.0, 90.0, 0.0, 90.0);
        assert!((p.rotation * Vector3::x() - Vector3::y()).norm() < 1e-12);
        assert!((p.rotation * Vector3::z() - Vector3::x()).norm() < 1e-12);
    }

    #[test]
    fn round_trips_over_a_grid() {
        let angles = [
            -179.0, -135.0, -90.0, -30.0, 0.0, 0.5, 45.0, 90.0, 120.0, 180.0,
        ];
        for &a in &angles {
            for &b in &angles {
                for &c in &angles {
                    let p = trans(1.0, -2.0, 3.0, a, b, c);
                    let t = to_trans(&p);
                    assert!(t[4] >= 0.0 && t[4] <= 180.0);
                    assert_pose_eq(&p, &trans(t[0], t[1], t[2], t[3], t[4], t[5]));
                    let q = rpy(1.0, -2.0, 3.0, a, b, c);
                    let r = to_rpy(&q);
                    assert!(r[4] >= -90.0 && r[4] <= 90.0);
                    assert_pose_eq(&q, &rpy(r[0], r[1], r[2], r[3], r[4], r[5]));
                }
            }
        }
    }

    #[test]
    fn clean_angle_range() {
        assert_eq!(clean_angle(-180.0), 180.0);
        assert_eq!(clean_angle(540.0), 180.0);
        assert!((clean_angle(-190.0) - 170.0).abs() < 1e-12);
        assert!((clean_angle(370.0) - 10.0).abs() < 1e-12);
    }
}
