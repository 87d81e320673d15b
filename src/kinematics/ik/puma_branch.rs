//! One configuration of the PUMA closed form ([`super::puma::solve`]), for the planner's
//! sample-by-sample tracking: the same decoupling and the same labels, but each angle is
//! carried as its sine and cosine, read off the vectors the closed form already has (a
//! normalised vector *is* the cosine and sine of its angle), and the angle itself is taken
//! once, for the joint value. Where the general solver takes an angle with `atan2` and then
//! builds a rotation from its `sin_cos`, this takes the pair straight from the vector: five
//! `atan2` and one `acos` per pose, no other trigonometry (about twice as fast as solving the
//! branch the general way; the planner's check pass spends most of its time here).

use nalgebra::{Isometry3, Rotation3, Vector3};

use super::chain::{rz_sin_cos, times_rx_right_angle, times_rz, wrap_deg};
use super::puma::{COS_SLACK, PumaShape, wrist_label};
use super::{Elbow, Shoulder, Wrist};
use crate::geometry::atan2;
use crate::kinematics::IkError;
use crate::kinematics::fk::sin_cos_deg;

/// An angle with its sine and cosine.
#[derive(Debug, Clone, Copy)]
struct Angle {
    rad: f64,
    sin: f64,
    cos: f64,
}

impl Angle {
    /// The angle of the vector (x, y), which must not be zero.
    fn of(x: f64, y: f64) -> Angle {
        let length = (x * x + y * y).sqrt();
        Angle {
            rad: atan2(y, x),
            sin: y / length,
            cos: x / length,
        }
    }

    fn from_deg(deg: f64) -> Angle {
        let (sin, cos) = sin_cos_deg(deg);
        Angle {
            rad: deg.to_radians(),
            sin,
            cos,
        }
    }
}

/// The one solution (joint values in degrees, wrapped to (−180°, 180°]) with the configuration
/// (`shoulder`, `elbow`, `wrist`), or `None` when the pose has none in that configuration
/// (only one wrist solution at θ₅ = 0, or a label that rounding gives to the other side at a
/// boundary). The labels follow [`super::puma::solve`]'s rules; `hint` gives the joints left
/// free at a singularity (joint 1 with the wrist centre on its axis, joint 4 with the wrist
/// axes aligned), as there. Errors are the general solver's: out of reach, too close.
pub(crate) fn solve_one(
    shape: &PumaShape,
    flange: &Isometry3<f64>,
    hint: &[f64],
    (want_shoulder, want_elbow, want_wrist): (Shoulder, Elbow, Wrist),
) -> Result<Option<[f64; 6]>, IkError> {
    let r06 = flange.rotation.to_rotation_matrix();
    // M₆ = R₀₆·Rx(−α₆) = R₀₅·Rz(θ₆): its z axis is joint 6's axis through the wrist centre.
    let m6 = match &shape.rx_minus_alpha6 {
        Some(rx) => r06 * rx,
        None => r06,
    };
    let z5 = m6.matrix().column(2).into_owned();
    let wc = flange.translation.vector - shape.d6 * z5;
    let hint_theta = |i: usize| hint.get(i).copied().unwrap_or(0.0) + shape.theta0[i];

    let Some(theta1) = shoulder(shape, &wc, hint_theta(0), want_shoulder)? else {
        return Ok(None);
    };
    let reach = theta1.cos * wc.x + theta1.sin * wc.y;
    let vx = reach - shape.a1;
    let vy = shape.s1 * (wc.z - shape.d1);
    let Some((theta2, psi)) = elbow(shape, vx, vy, want_elbow)? else {
        return Ok(None);
    };
    let theta3_rad = psi.rad - shape.forearm_angle;
    let mut q = [0.0; 6];
    q[0] = theta1.rad.to_degrees() - shape.theta0[0];
    q[1] = theta2.rad.to_degrees() - shape.theta0[1];
    q[2] = theta3_rad.to_degrees() - shape.theta0[2];

    // θ₂ + θ₃ = θ₂ + ψ − (forearm angle), by the sum formulas.
    let (s2p, c2p) = (
        theta2.sin * psi.cos + theta2.cos * psi.sin,
        theta2.cos * psi.cos - theta2.sin * psi.sin,
    );
    let (sf, cf) = (shape.forearm_sin, shape.forearm_cos);
    let (s23, c23) = (s2p * cf - c2p * sf, c2p * cf + s2p * sf);
    // α₂ = 0: R₀₃ = Rz(θ₁)·Rx(α₁)·Rz(θ₂ + θ₃)·Rx(α₃).
    let r01 = times_rx_right_angle(&rz_sin_cos(theta1.sin, theta1.cos), shape.s1);
    let r03 = times_rx_right_angle(&times_rz(&r01, s23, c23), shape.s3);
    let m = r03.transpose() * m6;
    let Some(wrist) = wrist(shape, &m, hint_theta(3), want_wrist) else {
        return Ok(None);
    };
    q[3..].copy_from_slice(&wrist);
    Ok(Some(q.map(wrap_deg)))
}

/// Joint 1 (with its offset) for the wanted shoulder: the wrist centre's y₁ component must be
/// −s₁·D, r·sin(φ − θ₁) = −s₁·D, so θ₁ = φ − δ (righty: the wrist centre ahead along x₁) or
/// φ − π + δ (lefty), with sin δ = −s₁·D/r. The label is checked from the reach, as
/// [`super::puma::solve`] labels (the two agree but where the reach rounds to 0).
fn shoulder(
    shape: &PumaShape,
    wc: &Vector3<f64>,
    theta1_hint_deg: f64,
    want: Shoulder,
) -> Result<Option<Angle>, IkError> {
    let radial = (wc.x * wc.x + wc.y * wc.y).sqrt();
    let needed = shape.offset.abs();
    if radial < needed - 1e-9 {
        return Err(IkError::TooClose {
            deficit_mm: needed - radial,
        });
    }
    if radial < 1e-9 {
        // On joint 1's axis (D = 0): joint 1 is free and keeps the hint.
        let hint = Angle::from_deg(theta1_hint_deg);
        let behind = Angle {
            rad: hint.rad + std::f64::consts::PI,
            sin: -hint.sin,
            cos: -hint.cos,
        };
        return Ok([hint, behind]
            .into_iter()
            .find(|theta1| shoulder_label(theta1.cos, theta1.sin, wc) == want));
    }
    let (cos_phi, sin_phi) = (wc.x / radial, wc.y / radial);
    let sin_delta = (-shape.s1 * shape.offset / radial).clamp(-1.0, 1.0);
    let cos_delta = (1.0 - sin_delta * sin_delta).sqrt();
    // cos and sin of φ − δ, and of φ − π + δ = −(cos, sin) of φ + δ.
    let ahead = (
        cos_phi * cos_delta + sin_phi * sin_delta,
        sin_phi * cos_delta - cos_phi * sin_delta,
    );
    let behind = (
        -(cos_phi * cos_delta - sin_phi * sin_delta),
        -(sin_phi * cos_delta + cos_phi * sin_delta),
    );
    // The label first, from the sine and cosine alone: only the wanted one's angle is taken.
    let wanted = [ahead, behind]
        .into_iter()
        .find(|&(cos, sin)| shoulder_label(cos, sin, wc) == want);
    Ok(wanted.map(|(cos, sin)| Angle {
        rad: atan2(sin, cos),
        sin,
        cos,
    }))
}

/// The shoulder of joint 1 at the angle with cosine `cos` and sine `sin`: righty when the wrist
/// centre `wc` is ahead along x₁ (its reach is not negative).
fn shoulder_label(cos: f64, sin: f64, wc: &Vector3<f64>) -> Shoulder {
    let reach = cos * wc.x + sin * wc.y;
    if reach >= 0.0 {
        Shoulder::Righty
    } else {
        Shoulder::Lefty
    }
}

/// θ₂ and ψ (θ₃ plus the forearm's constant angle) of the planar two-link arm that puts the
/// wrist centre at (vx, vy) in frame 1 (notes eqs. 7.41–7.47), for the wanted elbow: cos ψ from
/// the law of cosines, sin ψ = ±√(1 − cos²ψ), and θ₂ the angle of (vx, vy) less the angle of
/// (a₂ + l₃ cos ψ, l₃ sin ψ), taken as one angle of their rotated difference.
fn elbow(
    shape: &PumaShape,
    vx: f64,
    vy: f64,
    want: Elbow,
) -> Result<Option<(Angle, Angle)>, IkError> {
    let a2 = shape.a2;
    let l3 = shape.forearm_length;
    let rho_squared = vx * vx + vy * vy;
    let c = (rho_squared - a2 * a2 - l3 * l3) / (2.0 * a2 * l3);
    if c > 1.0 + COS_SLACK {
        return Err(IkError::OutOfReach {
            excess_mm: rho_squared.sqrt() - (a2.abs() + l3),
        });
    }
    if c < -1.0 - COS_SLACK {
        return Err(IkError::TooClose {
            deficit_mm: (a2.abs() - l3).abs() - rho_squared.sqrt(),
        });
    }
    let cos_psi = c.clamp(-1.0, 1.0);
    let sin_magnitude = (1.0 - cos_psi * cos_psi).sqrt();
    let angle = cos_psi.acos();
    let side = if vx >= 0.0 { 1.0 } else { -1.0 };
    for sign in [1.0, -1.0] {
        let sin_psi = sign * sin_magnitude;
        // `arm_labels`: the elbow is above when −s₁·sign(a₂)·sin ψ·side > 0.
        let above = -shape.s1 * a2.signum() * sin_psi * side > 0.0;
        let elbow = if above { Elbow::Above } else { Elbow::Below };
        if elbow != want {
            continue;
        }
        let psi = Angle {
            rad: sign * angle,
            sin: sin_psi,
            cos: cos_psi,
        };
        // θ₂ = angle(vx, vy) − angle(x, y) = angle of (vx·x + vy·y, vy·x − vx·y).
        let (x, y) = (a2 + l3 * cos_psi, l3 * sin_psi);
        let theta2 = Angle::of(vx * x + vy * y, vy * x - vx * y);
        return Ok(Some((theta2, psi)));
    }
    Ok(None)
}

/// Joints 4–6 (degrees, without offsets) of the wanted wrist for M = R₀₃ᵀ·R₀₆·Rx(−α₆) =
/// Rz(θ₄)·Rx(α₄)·Rz(θ₅)·Rx(α₅)·Rz(θ₆), as [`super::puma::solve`]'s wrist: θ₄ from M's third
/// column (or the hint where the wrist axes align), θ₅ from K = (Rz(θ₄)·Rx(α₄))ᵀ·M, whose
/// third column is (s₅ sin θ₅, −s₅ cos θ₅, 0), and θ₆ from N = (Rz(θ₅)·Rx(α₅))ᵀ·K = Rz(θ₆).
/// The other wrist is (θ₄ + 180°, −θ₅, θ₆ + 180°).
fn wrist(
    shape: &PumaShape,
    m: &Rotation3<f64>,
    theta4_hint_deg: f64,
    want: Wrist,
) -> Option<[f64; 3]> {
    let mm = m.matrix();
    let (x, y) = (shape.s5 * mm[(0, 2)], shape.s5 * mm[(1, 2)]);
    let horizontal = (x * x + y * y).sqrt();
    let (theta4, both) = if horizontal < 1e-12 {
        (Angle::from_deg(theta4_hint_deg), false)
    } else {
        (
            Angle {
                rad: atan2(y, x),
                sin: y / horizontal,
                cos: x / horizontal,
            },
            true,
        )
    };
    let a = times_rx_right_angle(&rz_sin_cos(theta4.sin, theta4.cos), shape.s4);
    let k_z = a.transpose() * mm.column(2);
    let k_x = a.transpose() * mm.column(0);
    let theta5 = Angle::of(-shape.s5 * k_z.y, shape.s5 * k_z.x);
    let b = times_rx_right_angle(&rz_sin_cos(theta5.sin, theta5.cos), shape.s5);
    let n_x = b.transpose() * k_x;
    let theta6_deg = atan2(n_x.y, n_x.x).to_degrees();
    let theta4_deg = theta4.rad.to_degrees();
    let theta5_deg = theta5.rad.to_degrees();
    let first = [
        theta4_deg - shape.theta0[3],
        theta5_deg - shape.theta0[4],
        theta6_deg - shape.theta0[5],
    ];
    if wrist_label(first[1]) == want {
        return Some(first);
    }
    let second = [
        first[0] + 180.0,
        -theta5_deg - shape.theta0[4],
        first[2] + 180.0,
    ];
    (both && wrist_label(second[1]) == want).then_some(second)
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::kinematics::forward;
    use crate::kinematics::ik::chain::StdChain;
    use crate::kinematics::ik::{ArmConfig, puma};
    use crate::robot::{Robot, builtin_robot};
    use crate::test_support::cases;

    /// The Puma 560 and a variant with every sign and offset the shape allows changed:
    /// α₁ = α₃ = α₄ = −90°, α₅ = +90° kept, α₆ = 30°, d₆ = 60 mm, a shoulder offset and θ
    /// offsets on every joint.
    fn arms() -> Vec<Robot> {
        let puma = builtin_robot("puma560").unwrap();
        let mut variant = puma.clone();
        let rows = &mut variant.joints;
        rows[0].alpha = -90.0;
        rows[0].a = 40.0;
        rows[0].d = 300.0;
        rows[2].alpha = -90.0;
        rows[3].alpha = -90.0;
        rows[5].alpha = 30.0;
        rows[5].d = 60.0;
        for (row, offset) in rows.iter_mut().zip([10.0, -20.0, 15.0, 5.0, -7.0, 25.0]) {
            row.theta = offset;
            row.limits = [-180.0, 180.0];
        }
        vec![puma, variant]
    }

    fn angle_gap(a: f64, b: f64) -> f64 {
        wrap_deg(a - b).abs()
    }

    /// For random joints, every configuration the general closed form finds is found by the
    /// one-branch solve with the same joints (to 1e-9°), and the joints reach the pose (FK, an
    /// independent computation) — the two share no code past the shape's constants.
    #[test]
    fn every_branch_matches_the_general_closed_form() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_b4a7);
        for robot in arms() {
            let chain = StdChain::from_robot(&robot);
            let shape = puma::detect(&chain).expect("a PUMA-type chain");
            let mut compared = 0;
            for _ in 0..cases(300) {
                let q: Vec<f64> = (0..6).map(|_| rng.random_range(-170.0..170.0)).collect();
                let flange = chain.frame(&q, 6);
                let target = chain.base * flange * chain.tool;
                let all = puma::solve(&shape, &chain, &flange, Some(&q), None).unwrap();
                for candidate in &all {
                    let config: ArmConfig = candidate.config.unwrap();
                    let wanted = (
                        config.shoulder.unwrap(),
                        config.elbow.unwrap(),
                        config.wrist.unwrap(),
                    );
                    let one = solve_one(&shape, &flange, &q, wanted)
                        .unwrap()
                        .unwrap_or_else(|| panic!("{}: no {config} for {q:?}", robot.name));
                    // With a θ offset on joint 5 both wrists may carry one label: then the
                    // answer is one of them.
                    let matches = all.iter().filter(|c| c.config == Some(config)).any(|c| {
                        one.iter()
                            .zip(&c.joints)
                            .all(|(a, b)| angle_gap(*a, *b) < 1e-9)
                    });
                    assert!(matches, "{one:?} vs {all:?}");
                    let reached = forward(&robot, &one);
                    let gap = (reached.translation.vector - target.translation.vector).norm();
                    assert!(gap < 1e-9, "{gap} mm");
                    assert!(reached.rotation.angle_to(&target.rotation) < 1e-12);
                    compared += 1;
                }
            }
            // Away from singular poses every one of the 8 configurations exists.
            assert!(compared > 6 * cases(300), "{compared}");
        }
    }

    /// Out of reach and too close: the general solver's errors, with its distances.
    #[test]
    fn reach_errors_are_the_general_ones() {
        let robot = builtin_robot("puma560").unwrap();
        let chain = StdChain::from_robot(&robot);
        let shape = puma::detect(&chain).unwrap();
        let wanted = (Shoulder::Righty, Elbow::Above, Wrist::NoFlip);
        let seed = [0.0; 6];
        for target in [
            crate::geometry::trans(2000.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            crate::geometry::trans(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        ] {
            let flange = chain.flange_target(&target);
            let general = puma::solve(&shape, &chain, &flange, Some(&seed), None).unwrap_err();
            let one = solve_one(&shape, &flange, &seed, wanted).unwrap_err();
            match (&general, &one) {
                (IkError::OutOfReach { excess_mm: a }, IkError::OutOfReach { excess_mm: b })
                | (IkError::TooClose { deficit_mm: a }, IkError::TooClose { deficit_mm: b }) => {
                    assert!((a - b).abs() < 1e-9, "{general:?} vs {one:?}")
                }
                _ => panic!("{general:?} vs {one:?}"),
            }
        }
    }

    /// At the wrist singularity (θ₅ = 0) only one wrist exists; joint 4 keeps the hint and
    /// joint 6 takes the rest of the rotation about the aligned axes.
    #[test]
    fn aligned_wrist_keeps_joint_4_from_the_hint() {
        let robot = builtin_robot("puma560").unwrap();
        let chain = StdChain::from_robot(&robot);
        let shape = puma::detect(&chain).unwrap();
        let q = [20.0, -30.0, 40.0, 25.0, 0.0, 35.0];
        let flange = chain.frame(&q, 6);
        let config = crate::kinematics::configuration(&robot, &q).unwrap();
        let (shoulder, elbow) = (config.shoulder.unwrap(), config.elbow.unwrap());
        let hint = [20.0, -30.0, 40.0, 50.0, 0.0, 0.0];
        let one = solve_one(&shape, &flange, &hint, (shoulder, elbow, Wrist::NoFlip))
            .unwrap()
            .unwrap();
        assert!(angle_gap(one[3], 50.0) < 1e-9, "{one:?}");
        assert!(angle_gap(one[4], 0.0) < 1e-9, "{one:?}");
        // Joints 4 and 6 turn about one axis: θ₄ + θ₆ = 25° + 35° = 50° + θ₆, θ₆ = 10°.
        assert!(angle_gap(one[5], 10.0) < 1e-9, "{one:?}");
        // Only one wrist: the flipped one is not offered.
        assert_eq!(
            solve_one(&shape, &flange, &hint, (shoulder, elbow, Wrist::Flip)).unwrap(),
            None
        );
    }
}
