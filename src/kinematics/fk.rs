//! Forward kinematics.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

use crate::geometry::Pose;
use crate::robot::{DhConvention, Joint, JointKind, Robot};

/// The transform of one DH row at joint value `q` (deg or mm).
#[inline(always)]
pub fn link_transform(convention: DhConvention, joint: &Joint, q: f64) -> Pose {
    let (theta_deg, d) = match joint.kind {
        JointKind::Revolute => (joint.theta + q, joint.d),
        JointKind::Prismatic => (joint.theta, joint.d + q),
    };
    // Built from half-angle sines and cosines: Rz(θ) = (cos θ/2, 0, 0, sin θ/2) and
    // Rx(α) = (cos α/2, sin α/2, 0, 0) as quaternions (w, i, j, k). One sine-cosine pair per
    // joint value; twists that are multiples of 90° come from a table, so that cos 90° is 0
    // exactly (cos α = cx² − sx² with cx = sx = √½).
    let (sz, cz) = half_sin_cos_deg(theta_deg);
    let (sx, cx) = half_sin_cos_deg(joint.alpha);
    match convention {
        // Rz(θ)·Tz(d)·Tx(a)·Rx(α) = [Rz(θ), Rz(θ)·(a,0,0) + (0,0,d)] · [Rx(α), 0].
        DhConvention::Standard => {
            let (cos_t, sin_t) = (cz * cz - sz * sz, 2.0 * sz * cz);
            let t = Vector3::new(joint.a * cos_t, joint.a * sin_t, d);
            let r = Quaternion::new(cz * cx, cz * sx, sz * sx, sz * cx);
            Isometry3::from_parts(Translation3::from(t), UnitQuaternion::new_unchecked(r))
        }
        // Rx(α)·Tx(a)·Rz(θ)·Tz(d) = [Rx(α), (a,0,0) + Rx(α)·(0,0,d)] · [Rz(θ), 0].
        DhConvention::Modified => {
            let (cos_a, sin_a) = (cx * cx - sx * sx, 2.0 * sx * cx);
            let t = Vector3::new(joint.a, -sin_a * d, cos_a * d);
            let r = Quaternion::new(cx * cz, sx * cz, -sx * sz, cx * sz);
            Isometry3::from_parts(Translation3::from(t), UnitQuaternion::new_unchecked(r))
        }
    }
}

/// `(sin, cos)` of half of `deg` degrees; exact table values when `deg` is a multiple of 90.
#[inline(always)]
fn half_sin_cos_deg(deg: f64) -> (f64, f64) {
    use std::f64::consts::FRAC_1_SQRT_2 as H;
    // The twists of most arms, without the division below (the same table values).
    if deg == 0.0 {
        return (0.0, 1.0);
    } else if deg == 90.0 {
        return (H, H);
    } else if deg == -90.0 {
        return (-H, H);
    }
    let quarter_turns = deg / 90.0;
    if quarter_turns.abs() < 1e6 && quarter_turns == round_nearest(quarter_turns) {
        // Half angles are multiples of 45°: eight cases over a full (half-angle) turn.
        match (quarter_turns as i64).rem_euclid(8) {
            0 => (0.0, 1.0),
            1 => (H, H),
            2 => (1.0, 0.0),
            3 => (H, -H),
            4 => (0.0, -1.0),
            5 => (-H, -H),
            6 => (-1.0, 0.0),
            _ => (-H, H),
        }
    } else {
        sin_cos_deg(0.5 * deg)
    }
}

/// `x` rounded to the nearest integer (ties to even), for |x| < 2⁵¹, without a libm call:
/// adding 1.5·2⁵² pushes the fraction bits out of the mantissa. (`f64::round` is a function call
/// on the baseline x86-64 target, and these run per joint in FK.) Larger |x| is returned as is.
#[inline]
pub(crate) fn round_nearest(x: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    if x.abs() < 2_251_799_813_685_248.0 {
        (x + SHIFT) - SHIFT
    } else {
        x
    }
}

/// `(sin, cos)` of an angle in degrees, accurate to about one ulp.
///
/// The argument is reduced exactly in degrees (to r in [−45°, 45°] plus a quarter-turn count),
/// so no precision is lost to π, then r in radians goes through minimax polynomials on
/// [−π/4, π/4] (the coefficients of FreeBSD msun's `__kernel_sin` / `__kernel_cos`). One call
/// costs about as much as one libm `sin`, where `f64::sin_cos` calls both `sin` and `cos`: FK
/// and the Jacobian spend most of their time here.
#[inline(always)]
pub(crate) fn sin_cos_deg(deg: f64) -> (f64, f64) {
    if !deg.is_finite() || deg.abs() > 1e9 {
        return deg.to_radians().sin_cos();
    }
    let turns = round_nearest(deg / 90.0);
    // Exact: |deg − 90·k| ≤ 45 and both terms are close in magnitude (Sterbenz).
    let r = (deg - 90.0 * turns).to_radians();
    let z = r * r;
    const S1: f64 = -1.666_666_666_666_663_2e-1;
    const S2: f64 = 8.333_333_333_322_49e-3;
    const S3: f64 = -1.984_126_982_985_795e-4;
    const S4: f64 = 2.755_731_370_707_006_8e-6;
    const S5: f64 = -2.505_076_025_340_686_3e-8;
    const S6: f64 = 1.589_690_995_211_55e-10;
    const C1: f64 = 4.166_666_666_666_66e-2;
    const C2: f64 = -1.388_888_888_887_411e-3;
    const C3: f64 = 2.480_158_728_947_673e-5;
    const C4: f64 = -2.755_731_435_139_066_3e-7;
    const C5: f64 = 2.087_572_321_298_175e-9;
    const C6: f64 = -1.135_964_755_778_819_5e-11;
    let sin_r = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    // msun's compensated 1 − z/2: recovers the rounding error of w.
    let cos_r =
        w + (((1.0 - w) - hz) + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))));
    match (turns as i64).rem_euclid(4) {
        0 => (sin_r, cos_r),
        1 => (cos_r, -sin_r),
        2 => (-sin_r, -cos_r),
        _ => (-cos_r, sin_r),
    }
}

/// The tool pose in the world frame: base · A_1(q_1) ··· A_n(q_n) · tool.
///
/// `q` must have one value per joint (deg for revolute, mm for prismatic); extra values are
/// ignored and missing ones are taken as 0.
pub fn forward(robot: &Robot, q: &[f64]) -> Pose {
    let mut pose = robot.base;
    for (i, joint) in robot.joints.iter().enumerate() {
        pose *= link_transform(robot.dh, joint, q.get(i).copied().unwrap_or(0.0));
    }
    pose * robot.tool
}

/// Every frame of the chain in the world: `[base, frame_1, …, frame_n, tool]` (n + 2 poses).
/// With standard DH, frame_i is the frame at the distal end of link i; with modified DH it is
/// the frame on joint i's axis.
pub fn link_frames(robot: &Robot, q: &[f64]) -> Vec<Pose> {
    let mut frames = Vec::with_capacity(robot.dof() + 2);
    let mut pose = robot.base;
    frames.push(pose);
    for (i, joint) in robot.joints.iter().enumerate() {
        pose *= link_transform(robot.dh, joint, q.get(i).copied().unwrap_or(0.0));
        frames.push(pose);
    }
    frames.push(pose * robot.tool);
    frames
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sin_cos_deg_matches_libm() {
        // A dense sweep over ±1000° plus awkward points (multiples of 45°, tiny angles). libm's
        // result carries the rounding of x.to_radians(), up to ½ ulp of x in radians, so the
        // allowed difference grows with |x|: 1 ulp of 1 plus 1 ulp of x (rad).
        let check = |x: f64| {
            let (s, c) = sin_cos_deg(x);
            let (s0, c0) = x.to_radians().sin_cos();
            let tolerance = f64::EPSILON * (1.0 + x.to_radians().abs());
            assert!((s - s0).abs() <= tolerance, "sin {x}: {s} vs {s0}");
            assert!((c - c0).abs() <= tolerance, "cos {x}: {c} vs {c0}");
        };
        let mut x = -1000.0;
        while x < 1000.0 {
            check(x);
            x += 0.013_7;
        }
        for x in [
            0.0,
            1e-12,
            -1e-7,
            45.0,
            -45.0,
            135.0,
            90.0,
            180.0,
            270.0,
            359.999_999,
        ] {
            check(x);
        }
        for x in [0.5, 1.5, 2.5, -0.5, -1.5, 0.49, -0.51, 7.0, -123456.75] {
            assert_eq!(round_nearest(x), x.round_ties_even(), "{x}");
        }
        let (s, c) = sin_cos_deg(90.0);
        assert_eq!((s, c), (1.0, 0.0));
    }
}
