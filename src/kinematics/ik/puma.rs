//! Closed-form inverse kinematics of PUMA-type 6R arms with a spherical wrist, by kinematic
//! decoupling (notes section 7.6.2): the wrist centre fixes joints 1–3 (the positioner), the
//! remaining rotation fixes joints 4–6 (the wrist). Up to 8 solutions (notes table 7.11,
//! a₁ = a₃ = a₅ = 0 row: 2 shoulders × 2 elbows × 2 wrists).
//!
//! Accepted shape, on the standard-DH form of the chain (modified-DH robots are rewritten first,
//! see `chain.rs`): six revolute joints; α₁ = ±90°, α₂ = 0, α₃ = ±90°, α₄ = ±90°, α₅ = ±90°,
//! α₆ and d₆ any; a₄ = a₅ = a₆ = 0 and d₅ = 0 (axes 4, 5, 6 meet at the wrist centre); a₁, a₂,
//! a₃, d₁, d₂, d₃, d₄ and the θ offsets any. The Puma 560 (Corke's standard DH) is one such arm.
//!
//! Derivation (standard DH, θᵢ = qᵢ + offsetᵢ). The wrist centre is (0, 0, d₄) in frame 3. With
//! α₂ = 0 and α₃ = s₃·90°, frame 1 sees it at v = (Rot(θ₂)·[(a₂, 0) + Rot(θ₃)·(a₃, −s₃d₄)],
//! d₂ + d₃): a planar two-link arm of lengths a₂ and √(a₃² + d₄²) plus a constant offset
//! D = d₂ + d₃ along z₁. With α₁ = s₁·90°, the base sees w = Rz(θ₁)·(a₁ + vₓ, −s₁D, d₁ + s₁v_y).

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::chain::{StdChain, is_zero, right_angle_sign, rx, rz, times_rx_right_angle, wrap_deg};
use super::{ArmConfig, Candidate, Elbow, Shoulder, Wrist};
use crate::kinematics::IkError;
use crate::robot::JointKind;

/// The parameters of a PUMA-type chain that the closed form uses.
#[derive(Debug, Clone)]
pub(crate) struct PumaShape {
    pub(super) s1: f64,
    pub(super) s5: f64,
    pub(super) a1: f64,
    pub(super) d1: f64,
    /// d₂ + d₃: the shoulder offset along z₁.
    pub(super) offset: f64,
    pub(super) a2: f64,
    /// The forearm as a planar vector in frame 2: (a₃, −s₃·d₄).
    pub(super) forearm: (f64, f64),
    pub(super) d6: f64,
    pub(super) alpha6: f64,
    /// θ offsets, degrees.
    pub(super) theta0: [f64; 6],
    /// Signs of α₃ and α₄ (±90°).
    pub(super) s3: f64,
    pub(super) s4: f64,
    /// Constants of the one-branch solve (`puma_branch.rs`): the forearm's angle
    /// atan2(−s₃d₄, a₃) (rad), its sine and cosine, its length, and Rx(−α₆) unless α₆ = 0.
    pub(super) forearm_angle: f64,
    pub(super) forearm_sin: f64,
    pub(super) forearm_cos: f64,
    pub(super) forearm_length: f64,
    pub(super) rx_minus_alpha6: Option<Rotation3<f64>>,
}

/// Tolerance on cosines before they count as out of range (rounding at the reach boundary).
pub(super) const COS_SLACK: f64 = 1e-12;

pub(crate) fn detect(chain: &StdChain) -> Option<PumaShape> {
    let r = &chain.rows;
    if r.len() != 6 || r.iter().any(|j| j.kind != JointKind::Revolute) {
        return None;
    }
    let s1 = right_angle_sign(r[0].alpha)?;
    if !super::chain::angle_is(r[1].alpha, 0.0) {
        return None;
    }
    let s3 = right_angle_sign(r[2].alpha)?;
    let s4 = right_angle_sign(r[3].alpha)?;
    let s5 = right_angle_sign(r[4].alpha)?;
    if !(is_zero(r[3].a) && is_zero(r[4].a) && is_zero(r[5].a) && is_zero(r[4].d)) {
        return None;
    }
    let forearm = (r[2].a, -s3 * r[3].d);
    let forearm_length = forearm.0.hypot(forearm.1);
    if is_zero(r[1].a) || is_zero(forearm_length) {
        return None;
    }
    Some(PumaShape {
        s1,
        s5,
        a1: r[0].a,
        d1: r[0].d,
        offset: r[1].d + r[2].d,
        a2: r[1].a,
        forearm,
        d6: r[5].d,
        alpha6: r[5].alpha,
        theta0: std::array::from_fn(|i| r[i].theta),
        forearm_angle: forearm.1.atan2(forearm.0),
        s3,
        s4,
        forearm_length,
        forearm_sin: forearm.1 / forearm_length,
        forearm_cos: forearm.0 / forearm_length,
        rx_minus_alpha6: (!super::chain::angle_is(r[5].alpha, 0.0)).then(|| rx(-r[5].alpha)),
    })
}

/// Every solution (up to 8) for a flange pose, in the chain's base frame. `hint` supplies the
/// values of joints left free at a singularity (joint 1 with the wrist centre on its axis,
/// joint 4 with the wrist axes aligned); without one they are taken as 0.
///
/// With `branch`, only the solutions with that configuration: the labels are known before the
/// costly parts (shoulder from θ₁, elbow from ψ, wrist from θ₅), so the others are skipped
/// early, and what is kept is computed exactly as without a branch.
pub(crate) fn solve(
    shape: &PumaShape,
    chain: &StdChain,
    flange: &nalgebra::Isometry3<f64>,
    hint: Option<&[f64]>,
    branch: Option<&ArmConfig>,
) -> Result<Vec<Candidate>, IkError> {
    let r06 = flange.rotation.to_rotation_matrix();
    // M₆ = R₀₆·Rx(−α₆) = R₀₅·Rz(θ₆): its z axis is joint 6's axis through the wrist centre.
    let m6 = r06 * rx(-shape.alpha6);
    let z5 = m6 * Vector3::z();
    let wc = flange.translation.vector - shape.d6 * z5;

    let hint_theta =
        |i: usize| hint.and_then(|h| h.get(i)).copied().unwrap_or(0.0) + shape.theta0[i];
    let mut candidates = Vec::with_capacity(if branch.is_some() { 1 } else { 8 });
    let mut first_error = None;
    for theta1 in shoulder_angles(shape.s1, shape.offset, &wc, hint_theta(0).to_radians())? {
        let (c1, s1) = (theta1.cos(), theta1.sin());
        let reach = c1 * wc.x + s1 * wc.y;
        // The shoulder label as `arm_labels` gives it (reach ≥ 0: righty).
        let shoulder = if reach >= 0.0 {
            Shoulder::Righty
        } else {
            Shoulder::Lefty
        };
        if branch.is_some_and(|b| b.shoulder.is_some_and(|want| want != shoulder)) {
            continue;
        }
        let vx = reach - shape.a1;
        let vy = shape.s1 * (wc.z - shape.d1);
        let elbows = match elbow_angles(shape.a2, shape.forearm, vx, vy) {
            Ok(e) => e,
            Err(err) => {
                first_error.get_or_insert(err);
                continue;
            }
        };
        for (theta2, theta3) in elbows {
            // The labels from the quantities at hand (as `configuration` computes them from
            // the joints, without another FK).
            let psi = theta3 + shape.forearm.1.atan2(shape.forearm.0);
            let (shoulder, elbow) = arm_labels(shape.s1, shape.a1, shape.a2, &wc, theta1, psi);
            if branch.is_some_and(|b| b.elbow.is_some_and(|want| want != elbow)) {
                continue;
            }
            let mut q = [0.0; 6];
            q[0] = theta1.to_degrees() - shape.theta0[0];
            q[1] = theta2.to_degrees() - shape.theta0[1];
            q[2] = theta3.to_degrees() - shape.theta0[2];
            let r03 = chain.frame(&q, 3).rotation.to_rotation_matrix();
            let m = r03.transpose() * m6;
            let (wrists, count) = wrist_angles(shape, &m, hint_theta(3));
            for wrist_q in &wrists[..count] {
                let mut joints = q;
                joints[3..].copy_from_slice(wrist_q);
                let config = ArmConfig {
                    shoulder: Some(shoulder),
                    elbow: Some(elbow),
                    wrist: Some(wrist_label(joints[4])),
                };
                if branch.is_some_and(|b| b.wrist.is_some_and(|want| Some(want) != config.wrist)) {
                    continue;
                }
                candidates.push(Candidate {
                    joints: joints.iter().map(|v| wrap_deg(*v)).collect(),
                    config: Some(config),
                });
            }
        }
    }
    match first_error {
        Some(err) if candidates.is_empty() => Err(err),
        _ => Ok(candidates),
    }
}

/// The two joint-1 angles (radians) that put the wrist centre `wc` in the arm's plane, given
/// the sign s₁ of α₁ and the offset D of the arm's plane along z₁: first the righty one (wrist
/// centre ahead of joint 1's axis along the arm's reach, the notes' RIGHT-ARM
/// θ₁ = atan2(y, x)), then the lefty one (behind). With the wrist centre on joint 1's axis
/// (possible only when D = 0) joint 1 is free and keeps `theta1_hint`.
pub(crate) fn shoulder_angles(
    s1: f64,
    offset: f64,
    wc: &Vector3<f64>,
    theta1_hint: f64,
) -> Result<[f64; 2], IkError> {
    let radial = wc.x.hypot(wc.y);
    let needed = offset.abs();
    if radial < needed - 1e-9 {
        return Err(IkError::TooClose {
            deficit_mm: needed - radial,
        });
    }
    if radial < 1e-9 {
        return Ok([theta1_hint, theta1_hint + std::f64::consts::PI]);
    }
    // In the rotated frame the wrist centre's y₁ component must be −s₁·D:
    // r·sin(φ − θ₁) = −s₁·D.
    let phi = wc.y.atan2(wc.x);
    let delta = (-s1 * offset / radial).clamp(-1.0, 1.0).asin();
    Ok([phi - delta, phi - std::f64::consts::PI + delta])
}

/// The planar two-link solutions (θ₂, θ₃ in radians) that put the wrist centre at (vx, vy) in
/// frame 1, for an upper arm (a₂, 0) in frame 2 and a forearm vector `forearm` in frame 3's
/// predecessor (the notes' eqs. 7.41–7.47 with the forearm's constant angle folded in).
pub(crate) fn elbow_angles(
    a2: f64,
    forearm: (f64, f64),
    vx: f64,
    vy: f64,
) -> Result<[(f64, f64); 2], IkError> {
    let l2 = a2.abs();
    let (fx, fy) = forearm;
    let l3 = fx.hypot(fy);
    let forearm_angle = fy.atan2(fx);
    let rho = vx.hypot(vy);
    // |(a₂, 0) + l₃·(cos ψ, sin ψ)|² = a₂² + l₃² + 2·a₂·l₃·cos ψ, with the signed a₂.
    let c = (rho * rho - a2 * a2 - l3 * l3) / (2.0 * a2 * l3);
    if c > 1.0 + COS_SLACK {
        return Err(IkError::OutOfReach {
            excess_mm: rho - (l2 + l3),
        });
    }
    if c < -1.0 - COS_SLACK {
        return Err(IkError::TooClose {
            deficit_mm: (l2 - l3).abs() - rho,
        });
    }
    let psi = c.clamp(-1.0, 1.0).acos();
    let target_angle = vy.atan2(vx);
    Ok([psi, -psi].map(|psi| {
        // ψ = θ₃ + forearm angle; (a₂,0) + l₃·(cos ψ, sin ψ) rotated by θ₂ reaches (vx, vy).
        let theta3 = psi - forearm_angle;
        let theta2 = target_angle - (l3 * psi.sin()).atan2(a2 + l3 * psi.cos());
        (theta2, theta3)
    }))
}

/// Shoulder and elbow labels of a decoupled arm from its wrist centre `wc` (chain base frame),
/// joint 1's angle θ₁ and the elbow's ψ (θ₃ plus the forearm's constant angle), radians.
/// In frame 1 the wrist centre's cross product with the elbow is −a₂·l₃·sin ψ; "up" is s₁
/// times frame 1's y, and a wrist reaching backwards (vx < 0) mirrors the sense.
pub(crate) fn arm_labels(
    s1: f64,
    a1: f64,
    a2: f64,
    wc: &Vector3<f64>,
    theta1: f64,
    psi: f64,
) -> (Shoulder, Elbow) {
    let reach = theta1.cos() * wc.x + theta1.sin() * wc.y;
    let shoulder = if reach >= 0.0 {
        Shoulder::Righty
    } else {
        Shoulder::Lefty
    };
    let vx = reach - a1;
    let side = if vx >= 0.0 { 1.0 } else { -1.0 };
    let above = -s1 * a2.signum() * psi.sin() * side > 0.0;
    (shoulder, if above { Elbow::Above } else { Elbow::Below })
}

/// Wrist solutions (degrees, joint values 4–6) for M = R₀₃ᵀ·R₀₆·Rx(−α₆) =
/// Rz(θ₄)·Rx(α₄)·Rz(θ₅)·Rx(α₅)·Rz(θ₆). Its third column is
/// (s₅·sin θ₅·cos θ₄, s₅·sin θ₅·sin θ₄, −s₄·s₅·cos θ₅): θ₄ comes from it (two values, 180°
/// apart); θ₅ and then θ₆ are solved from θ₄ so that the three are consistent even near the
/// wrist singularity (θ₅ → 0), where θ₄ is free and `theta4_hint` (degrees, with offset) is used.
fn wrist_angles(shape: &PumaShape, m: &Rotation3<f64>, theta4_hint: f64) -> ([[f64; 3]; 2], usize) {
    let mm: &Matrix3<f64> = m.matrix();
    let horizontal = mm[(0, 2)].hypot(mm[(1, 2)]);
    let (theta4, count) = if horizontal < 1e-12 {
        (theta4_hint, 1)
    } else {
        let t = (shape.s5 * mm[(1, 2)])
            .atan2(shape.s5 * mm[(0, 2)])
            .to_degrees();
        (t, 2)
    };
    let solve = |theta4: f64| {
        // K = (Rz(θ₄)·Rx(α₄))ᵀ·M = Rz(θ₅)·Rx(α₅)·Rz(θ₆); K·z = (s₅ sin θ₅, −s₅ cos θ₅, 0).
        let k = times_rx_right_angle(&rz(theta4), shape.s4).transpose() * m;
        let kz = k * Vector3::z();
        let theta5 = (shape.s5 * kz.x).atan2(-shape.s5 * kz.y).to_degrees();
        // N = Rx(α₅)ᵀ·Rz(θ₅)ᵀ·K = Rz(θ₆).
        let n = times_rx_right_angle(&rz(theta5), shape.s5).transpose() * k;
        let theta6 = n[(1, 0)].atan2(n[(0, 0)]).to_degrees();
        [
            theta4 - shape.theta0[3],
            theta5 - shape.theta0[4],
            theta6 - shape.theta0[5],
        ]
    };
    let first = solve(theta4);
    // The other wrist: (θ₄ + 180°, −θ₅, θ₆ + 180°). Rz(180°) carries Rx(α) to Rx(−α), and with
    // α₄, α₅ = ±90° Rx(−α₄)·Rz(−θ₅)·Rx(−α₅) = Rx(α₄)·Rz(θ₅)·Rx(α₅) (conjugation by Rx(180°)).
    let theta5 = first[1] + shape.theta0[4];
    let second = [
        first[0] + 180.0,
        -theta5 - shape.theta0[4],
        first[2] + 180.0,
    ];
    ([first, second], count)
}

/// The configuration of a joint vector (degrees) of a PUMA-type arm.
///
/// - Shoulder: righty when the wrist centre lies ahead of joint 1's axis along the arm's reach
///   direction x₁ (for the Puma 560 this puts the shoulder offset on the right of the arm seen
///   from above, as a human right arm), lefty when behind.
/// - Elbow: above when the elbow lies above the line from the shoulder (joint 2's axis) to the
///   wrist centre, measured along the base z axis.
/// - Wrist: flip when joint 5's value, taken in (−180°, 180°], is negative (V+ FLIP: negative
///   wrist pitch), noflip otherwise.
pub(crate) fn configuration(shape: &PumaShape, chain: &StdChain, q: &[f64]) -> ArmConfig {
    let theta1 = (q[0] + shape.theta0[0]).to_radians();
    let wc = chain.frame(q, 4).translation.vector;
    let (fx, fy) = shape.forearm;
    let psi = (q[2] + shape.theta0[2]).to_radians() + fy.atan2(fx);
    let (shoulder, elbow) = arm_labels(shape.s1, shape.a1, shape.a2, &wc, theta1, psi);
    ArmConfig {
        shoulder: Some(shoulder),
        elbow: Some(elbow),
        wrist: Some(wrist_label(q[4])),
    }
}

/// V+ FLIP: joint 5 negative, taken in (−180°, 180°].
pub(super) fn wrist_label(q5: f64) -> Wrist {
    if wrap_deg(q5) < 0.0 {
        Wrist::Flip
    } else {
        Wrist::NoFlip
    }
}
