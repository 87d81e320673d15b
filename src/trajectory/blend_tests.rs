//! Tests of continuous-path blending against the superposition it is defined as, the corner
//! formula of the module documentation (derived by hand: with `s1 = d(T − τ)²/2` left of the
//! previous line and `s2 = aτ²/2` done of the next, the distance to the corner is
//! `|s2·e2 − s1·e1|`), the robot's limits and the V+ minimum segment times.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::geometry::trans;
use crate::kinematics::solve_near;
use crate::robot::{Robot, builtin_robot};
use crate::test_support::cases;
use crate::trajectory::{MotionKind, plan};

fn puma() -> Robot {
    builtin_robot("puma560").unwrap()
}

fn joints_at(robot: &Robot, pose: &Pose) -> Vec<f64> {
    solve_near(robot, pose, &robot.ready, &Default::default())
        .unwrap()
        .joints
}

/// `first` from `start`, then `second` from where it ends, and their blend at the first
/// chance (the previous motion's clock at 0, as forward processing reaches the next motion).
fn pair(
    robot: &Robot,
    start: &[f64],
    first: &MotionRequest,
    second: &MotionRequest,
) -> (Trajectory, Trajectory, Result<Blend, NoBlend>) {
    let options = PlanOptions::default();
    let a = plan(robot, start, first, &options).unwrap_or_else(|e| panic!("{e}"));
    let b = plan(robot, &a.final_joints(), second, &options).unwrap();
    let blend = plan_blend(&a, Some(first), 0.0, &b, second, &options);
    (a, b, blend)
}

/// Every sample of a trajectory, from the start to the end.
fn all(trajectory: &Trajectory) -> Vec<Sample> {
    trajectory.samples().collect()
}

/// Every joint within its velocity and acceleration limits by finite differences of the
/// samples `path` (first and last at rest).
fn assert_within_limits(robot: &Robot, path: &[Vec<f64>], dt: f64) {
    for k in 1..path.len() {
        for (j, joint) in robot.joints.iter().enumerate() {
            let speed = (path[k][j] - path[k - 1][j]).abs() / dt;
            assert!(
                speed <= joint.max_velocity * (1.0 + 1e-9),
                "joint {} at sample {k}: {speed} deg/s",
                j + 1
            );
            if k + 1 < path.len() {
                let accel = (path[k + 1][j] - 2.0 * path[k][j] + path[k - 1][j]).abs() / (dt * dt);
                assert!(
                    accel <= joint.max_acceleration * (1.0 + 1e-9),
                    "joint {} at sample {k}: {accel} deg/s²",
                    j + 1
                );
            }
        }
    }
}

/// The arm's joints through the previous motion up to the blend, then the blended motion.
fn joined(a: &Trajectory, blend: &Blend) -> Vec<Vec<f64>> {
    let dt = a.dt();
    let until = (blend.start / dt).round() as usize;
    let mut path: Vec<Vec<f64>> = a.samples().take(until + 1).map(|s| s.q).collect();
    path.extend(blend.trajectory.samples().skip(1).map(|s| s.q));
    path
}

#[test]
fn two_joint_moves_overlap_by_the_shorter_ramp_and_add_up() {
    let robot = puma();
    // Joint 1 sweeps on in the same direction, joint 2 turns back: the sum stays within the
    // limits at SPEED 50.
    let first =
        MotionRequest::joint(vec![40.0, 80.0, -90.0, 0.0, 0.0, 0.0]).with_speed_percent(50.0);
    let second =
        MotionRequest::joint(vec![90.0, 70.0, -100.0, 10.0, 0.0, 0.0]).with_speed_percent(50.0);
    let (a, b, blend) = pair(&robot, &robot.ready, &first, &second);
    let blend = blend.unwrap();
    let dt = a.dt();
    // The shorter of the two ramps, in whole periods (the laws are trapezoids of one shape).
    let ramp = |t: &Trajectory, decel: bool| match t.motion() {
        Motion::Joint(line) => line
            .laws
            .iter()
            .map(|law| match law {
                TimeLaw::Trapezoid(p) if decel => p.t_decel,
                TimeLaw::Trapezoid(p) => p.t_accel,
                _ => 0.0,
            })
            .fold(0.0, f64::max),
        _ => panic!("a joint move"),
    };
    let expected = ((ramp(&a, true).min(ramp(&b, false))) / dt + 1e-9).floor() * dt;
    assert!(
        (blend.overlap - expected).abs() < 1e-12,
        "{}",
        blend.overlap
    );
    assert!((blend.start - (a.duration() - blend.overlap)).abs() < 1e-12);
    assert!(blend.replaces_previous.is_none());
    // Over the overlap the joints are the sum of the two motions' progress.
    let entered = all(&blend.trajectory);
    let q_at = b.sample_at(0.0).q;
    for (k, sample) in entered
        .iter()
        .enumerate()
        .take((blend.overlap / dt) as usize + 1)
    {
        let t = k as f64 * dt;
        let (qa, qb) = (a.sample_at(blend.start + t), b.sample_at(t));
        for (j, at) in q_at.iter().enumerate() {
            let sum = qa.q[j] + qb.q[j] - at;
            assert!((sample.q[j] - sum).abs() < 1e-9, "sample {k} joint {j}");
            assert!((sample.qd[j] - (qa.qd[j] + qb.qd[j])).abs() < 1e-9);
        }
    }
    // After it, the next motion as planned, to its target.
    assert_eq!(entered.len(), b.sample_count());
    assert!((blend.trajectory.duration() - b.duration()).abs() < 1e-12);
    let last = entered.last().unwrap();
    assert_eq!(last.q, vec![90.0, 70.0, -100.0, 10.0, 0.0, 0.0]);
    assert!(last.qd.iter().all(|v| *v == 0.0));
    assert_within_limits(&robot, &joined(&a, &blend), dt);
    // The pair takes the overlap less than the two motions one after the other.
    let together = blend.start + blend.trajectory.duration();
    assert!((together - (a.duration() + b.duration() - blend.overlap)).abs() < 1e-12);
}

/// The closest approach of the blended path to the corner: a scan of the blend in 50 steps,
/// then a golden-section search between the neighbours of the closest step.
fn closest_to(trajectory: &Trajectory, overlap: f64, corner: &Vector3<f64>) -> f64 {
    let distance = |t: f64| (trajectory.sample_at(t).tool_pose.translation.vector - corner).norm();
    let steps = 50;
    let step = overlap / steps as f64;
    let best = (0..=steps)
        .min_by(|&i, &j| distance(i as f64 * step).total_cmp(&distance(j as f64 * step)))
        .unwrap_or(0);
    let (mut low, mut high) = (
        (best as f64 - 1.0).max(0.0) * step,
        (best as f64 + 1.0).min(steps as f64) * step,
    );
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..60 {
        let (a, b) = (high - ratio * (high - low), low + ratio * (high - low));
        if distance(a) < distance(b) {
            high = b;
        } else {
            low = a;
        }
    }
    distance(0.5 * (low + high))
}

use nalgebra::Vector3;

#[test]
fn the_corner_deviation_is_the_formula_of_speeds_accelerations_and_overlap() {
    let robot = puma();
    let mut rng = ChaCha8Rng::seed_from_u64(0x636f_726e);
    let mut equal = 0;
    for case in 0..cases(12) {
        let corner = trans(
            rng.random_range(560.0..600.0),
            -250.0,
            350.0,
            0.0,
            180.0,
            0.0,
        );
        let turn: f64 = rng.random_range(20.0..160.0);
        let heading: f64 = rng.random_range(-30.0..30.0);
        let direction =
            |deg: f64| Vector3::new(deg.to_radians().cos(), deg.to_radians().sin(), 0.0);
        let (e1, e2) = (direction(heading), direction(heading + turn));
        let from = corner.translation.vector - e1 * 100.0;
        let to = corner.translation.vector + e2 * 100.0;
        let pose = |p: Vector3<f64>| trans(p.x, p.y, p.z, 0.0, 180.0, 0.0);
        let start = joints_at(&robot, &pose(from));
        // The same ramps, or (every other case) a softer deceleration than acceleration.
        let (accel, decel) = if case % 2 == 0 {
            (40.0, 40.0)
        } else {
            (40.0, rng.random_range(15.0..40.0))
        };
        let speed = rng.random_range(60.0..120.0);
        let first = MotionRequest::line(pose(corner.translation.vector))
            .with_mmps(speed)
            .with_accel(accel, decel);
        let second = MotionRequest::line(pose(to))
            .with_mmps(speed)
            .with_accel(accel, decel);
        let (_, _, blend) = pair(&robot, &start, &first, &second);
        let Ok(blend) = blend else {
            panic!("case {case}: no blend");
        };
        let Motion::Blended(motion) = blend.trajectory.motion() else {
            panic!("a blended motion");
        };
        assert_eq!(motion.space, BlendSpace::Cartesian);
        let law = |t: &Trajectory| match t.motion() {
            Motion::Cartesian(c) => (c.law, c.path.length()),
            _ => panic!("a line"),
        };
        let ((law1, length1), (law2, length2)) = (law(&motion.previous), law(&motion.body));
        let (TimeLaw::Trapezoid(p1), TimeLaw::Trapezoid(p2)) = (law1, law2) else {
            panic!("trapezoids");
        };
        // Tool accelerations: the laws' (in path fractions) times the path lengths.
        let (d, a) = (p1.decel * length1, p2.accel * length2);
        let overlap = blend.overlap;
        let bound =
            (e2 - e1).norm() * a * d * overlap * overlap / (2.0 * (a.sqrt() + d.sqrt()).powi(2));
        let deviation = closest_to(&blend.trajectory, overlap, &corner.translation.vector);
        assert!(
            deviation <= bound + 1e-6,
            "case {case}: {deviation} > {bound}"
        );
        if (a - d).abs() < 1e-9 * a {
            equal += 1;
            // a = d: sin(θ/2)·a·T²/4, reached at the middle of the overlap.
            let formula = (turn / 2.0).to_radians().sin() * a * overlap * overlap / 4.0;
            assert!((bound - formula).abs() < 1e-9);
            assert!(
                (deviation - formula).abs() < 1e-5,
                "case {case}: {deviation} vs {formula}"
            );
        }
    }
    assert!(equal >= cases(12) / 2);
}

#[test]
fn blended_samples_never_exceed_a_limit_and_a_blend_that_would_is_made_gentler_or_shorter() {
    let robot = puma();
    let mut rng = ChaCha8Rng::seed_from_u64(0x6c69_6d69);
    let (mut gentler, mut plain, mut refused) = (0, 0, 0);
    for case in 0..cases(24) {
        let q = |rng: &mut ChaCha8Rng| -> Vec<f64> {
            vec![
                rng.random_range(-60.0..60.0),
                rng.random_range(40.0..110.0),
                rng.random_range(-150.0..-60.0),
                rng.random_range(-40.0..40.0),
                rng.random_range(-40.0..40.0),
                rng.random_range(-40.0..40.0),
            ]
        };
        let start = q(&mut rng);
        // Every other case at ACCEL 50: two ramps then fit together, whichever way the joints
        // go.
        let accel = if case % 2 == 0 { 100.0 } else { 50.0 };
        let first = MotionRequest::joint(q(&mut rng)).with_accel(accel, accel);
        let second = MotionRequest::joint(q(&mut rng)).with_accel(accel, accel);
        let (a, _, blend) = pair(&robot, &start, &first, &second);
        match blend {
            Ok(blend) => {
                let path = match &blend.replaces_previous {
                    Some(gentle) => {
                        gentler += 1;
                        joined(gentle, &blend)
                    }
                    None => {
                        plain += 1;
                        joined(&a, &blend)
                    }
                };
                assert_within_limits(&robot, &path, a.dt());
            }
            Err(NoBlend::Limits) => refused += 1,
            Err(other) => panic!("case {case}: {other:?}"),
        }
    }
    // At full acceleration random joint moves often turn joints back at their limit, at half
    // they fit: both kinds of blend happen.
    assert!(
        plain > 0 && gentler + refused > 0,
        "{plain} {gentler} {refused}"
    );
}

#[test]
fn motions_under_the_v_plus_segment_times_do_not_blend() {
    let robot = puma();
    let corner = trans(500.0, -200.0, 350.0, 0.0, 180.0, 0.0);
    let start = joints_at(&robot, &trans(400.0, -200.0, 350.0, 0.0, 180.0, 0.0));
    let long = MotionRequest::line(corner);
    // 0.3 mm at the nominal tool acceleration: a triangle of 2·√(0.3/2000) = 24.5 ms, 28 ms
    // in whole periods; 0.6 mm: 34.6 ms, 36 ms.
    for (length, blends) in [(0.3, false), (0.6, true)] {
        let short = MotionRequest::line(trans(500.0 + length, -200.0, 350.0, 0.0, 180.0, 0.0));
        let (_, b, blend) = pair(&robot, &start, &long, &short);
        assert_eq!(
            b.duration() >= MIN_CARTESIAN_SEGMENT - 1e-9,
            blends,
            "{}",
            b.duration()
        );
        if blends {
            assert!(blend.is_ok(), "{length} mm: {:?}", blend.err());
        } else {
            assert_eq!(blend.err(), Some(NoBlend::TooShort), "{length} mm");
        }
    }
    // Joint-interpolated: 16 ms. 0.01° of joint 1 (300 deg/s²): 2·√(0.01/300) = 11.5 ms, 12 ms;
    // 0.05°: 25.8 ms, 28 ms.
    let first = MotionRequest::joint(vec![20.0, 90.0, -90.0, 0.0, 0.0, 0.0]);
    for (change, blends) in [(0.01, false), (0.05, true)] {
        let second = MotionRequest::joint(vec![20.0 + change, 90.0, -90.0, 0.0, 0.0, 0.0]);
        let (_, b, blend) = pair(&robot, &robot.ready, &first, &second);
        assert_eq!(b.duration() >= MIN_JOINT_SEGMENT - 1e-9, blends);
        assert_eq!(blend.err() == Some(NoBlend::TooShort), !blends, "{change}°");
    }
}

#[test]
fn a_blend_starts_no_sooner_than_now_and_not_inside_the_blend_before() {
    let robot = puma();
    let first =
        MotionRequest::joint(vec![40.0, 80.0, -90.0, 0.0, 0.0, 0.0]).with_speed_percent(50.0);
    let second =
        MotionRequest::joint(vec![80.0, 80.0, -90.0, 0.0, 0.0, 0.0]).with_speed_percent(50.0);
    let third =
        MotionRequest::joint(vec![120.0, 80.0, -90.0, 0.0, 0.0, 0.0]).with_speed_percent(50.0);
    let options = PlanOptions::default();
    let a = plan(&robot, &robot.ready, &first, &options).unwrap();
    let b = plan(&robot, &a.final_joints(), &second, &options).unwrap();
    // Asked for when only 2 periods of the first motion are left: an overlap of 2 periods.
    let late = a.duration() - 2.0 * a.dt();
    let blend = plan_blend(&a, None, late, &b, &second, &options).unwrap();
    assert!((blend.overlap - 2.0 * a.dt()).abs() < 1e-12);
    assert_eq!(
        plan_blend(&a, None, a.duration(), &b, &second, &options).err(),
        Some(NoBlend::NoRoom)
    );
    // A third motion blends out of the second after the first blend has ended.
    let blend = plan_blend(&a, None, 0.0, &b, &second, &options).unwrap();
    let c = plan(&robot, &b.final_joints(), &third, &options).unwrap();
    let next = plan_blend(&blend.trajectory, None, 0.0, &c, &third, &options).unwrap();
    assert!(next.start >= blend.overlap - 1e-12);
    assert!((next.trajectory.final_joints()[0] - 120.0).abs() < 1e-12);
    // A stop cannot be blended out of.
    let stop = a.stop_from(0.5);
    assert_eq!(
        plan_blend(&stop, None, 0.0, &b, &second, &options).err(),
        Some(NoBlend::NotBlendable)
    );
}

#[test]
fn a_joint_move_blends_into_a_line_in_joint_space_and_the_line_goes_on_as_planned() {
    let robot = puma();
    let above = trans(500.0, -100.0, 400.0, 0.0, 180.0, 0.0);
    let first =
        MotionRequest::new(MotionKind::JointToPose { target: above }).with_speed_percent(30.0);
    let second = MotionRequest::line(trans(500.0, 100.0, 400.0, 0.0, 180.0, 0.0)).with_mmps(150.0);
    let (a, b, blend) = pair(&robot, &robot.ready, &first, &second);
    let blend = blend.unwrap();
    let Motion::Blended(motion) = blend.trajectory.motion() else {
        panic!("blended");
    };
    assert_eq!(motion.space, BlendSpace::Joint);
    let previous = blend.replaces_previous.as_ref().unwrap_or(&a);
    assert_within_limits(&robot, &joined(previous, &blend), a.dt());
    // After the overlap, the samples are the line's own: on the line, to its target.
    let body = &motion.body;
    let n = (blend.overlap / a.dt()).round() as usize;
    for (entered, own) in all(&blend.trajectory).iter().zip(all(body)).skip(n + 1) {
        assert_eq!(entered, &own);
        let p = entered.tool_pose.translation.vector;
        assert!(
            (p.x - 500.0).abs() < 1e-6 && (p.z - 400.0).abs() < 1e-6,
            "{p:?}"
        );
    }
    let _ = b;
}

#[test]
fn blends_are_deterministic() {
    let robot = puma();
    let first = MotionRequest::line(trans(500.0, -200.0, 350.0, 0.0, 180.0, 0.0)).with_mmps(200.0);
    let second =
        MotionRequest::line(trans(500.0, -100.0, 300.0, 0.0, 180.0, 30.0)).with_mmps(200.0);
    let start = joints_at(&robot, &trans(400.0, -200.0, 350.0, 0.0, 180.0, 0.0));
    let (_, _, one) = pair(&robot, &start, &first, &second);
    let (_, _, two) = pair(&robot, &start, &first, &second);
    let (one, two) = (one.unwrap(), two.unwrap());
    assert_eq!(one.start.to_bits(), two.start.to_bits());
    assert_eq!(all(&one.trajectory), all(&two.trajectory));
}

/// The previous motion under way (no request to plan it again): a gentler blend decelerates
/// it sooner, and must start where the motion being followed still agrees with it.
#[test]
fn a_gentler_blend_out_of_a_motion_under_way_starts_on_the_motion_followed() {
    let robot = puma();
    let options = PlanOptions::default();
    let mut rng = ChaCha8Rng::seed_from_u64(0x7761_7921);
    let mut gentler = 0;
    for case in 0..cases(24) {
        let q = |rng: &mut ChaCha8Rng| -> Vec<f64> {
            vec![
                rng.random_range(-60.0..60.0),
                rng.random_range(40.0..110.0),
                rng.random_range(-150.0..-60.0),
                0.0,
                rng.random_range(-40.0..40.0),
                0.0,
            ]
        };
        let start = q(&mut rng);
        let first = MotionRequest::joint(q(&mut rng));
        let second = MotionRequest::joint(q(&mut rng));
        let a = plan(&robot, &start, &first, &options).unwrap();
        let b = plan(&robot, &a.final_joints(), &second, &options).unwrap();
        let Ok(blend) = plan_blend(&a, None, 0.0, &b, &second, &options) else {
            continue;
        };
        assert!(blend.replaces_previous.is_none(), "case {case}");
        let Motion::Blended(motion) = blend.trajectory.motion() else {
            panic!("blended");
        };
        if motion.previous.duration() > a.duration() {
            gentler += 1;
        }
        let here = a.sample_at(blend.start).q;
        let entered = blend.trajectory.sample_at(0.0).q;
        for (j, (h, e)) in here.iter().zip(&entered).enumerate() {
            assert!((h - e).abs() < 1e-9, "case {case} joint {j}");
        }
        assert_within_limits(&robot, &joined(&a, &blend), a.dt());
    }
    assert!(gentler > 0, "no gentler blend in {} cases", cases(24));
}

/// What a blend reads of a line from the middle (its samples from an index, its end joints)
/// is what stepping the line from its start gives, to the bit.
#[test]
fn a_lines_samples_from_the_middle_and_its_end_are_the_stepped_ones() {
    let robot = puma();
    let start = joints_at(&robot, &trans(450.0, -250.0, 400.0, 0.0, 180.0, 0.0));
    let line = plan(
        &robot,
        &start,
        &MotionRequest::line(trans(650.0, -150.0, 350.0, 0.0, 180.0, 20.0)),
        &PlanOptions::default(),
    )
    .unwrap();
    let stepped = all(&line);
    assert_eq!(line.final_joints(), stepped.last().unwrap().q);
    for index in [
        1,
        2,
        63,
        64,
        65,
        stepped.len() - 3,
        stepped.len() - 2,
        stepped.len() - 1,
    ] {
        let from: Vec<Sample> = line.samples_from(index).collect();
        assert_eq!(from, stepped[index..], "from {index}");
    }
}
