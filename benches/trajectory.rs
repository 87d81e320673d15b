//! Planner speed: a 6-DoF coordinated joint move, and a 250-sample straight line with inverse
//! kinematics per sample (the targets: 2 µs and 300 µs), and one sample's inverse
//! kinematics; a pair of 250-sample lines stopped between and blended (continuous path: the
//! blended pair at most 1.2 times the other).

use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use rpl::kinematics::forward;
use rpl::robot::builtin_robot;
use rpl::trajectory::{MotionRequest, PlanOptions, plan, plan_blend};

fn joint_move(c: &mut Criterion) {
    let robot = builtin_robot("puma560").unwrap();
    let start = [0.0, 45.0, -120.0, 10.0, 30.0, 0.0];
    let request = MotionRequest::joint(vec![60.0, 10.0, -60.0, -40.0, 70.0, 90.0]);
    let options = PlanOptions::default();
    c.bench_function("plan 6-DoF coordinated joint move", |b| {
        b.iter(|| plan(black_box(&robot), black_box(&start), &request, &options).unwrap())
    });
}

fn straight_line(c: &mut Criterion) {
    let robot = builtin_robot("puma560").unwrap();
    let start = [0.0, 45.0, -150.0, 0.0, 45.0, 0.0];
    // 375 mm at the nominal 500 mm/s and 2000 mm/s²: 375/500 + 500/2000 = 1 s = 250 periods.
    let target = rpl::geometry::Pose::from_parts(
        (forward(&robot, &start).translation.vector + nalgebra::Vector3::new(0.0, 375.0, 0.0))
            .into(),
        forward(&robot, &start).rotation,
    );
    let request = MotionRequest::line(target);
    let options = PlanOptions::default();
    let planned = plan(&robot, &start, &request, &options).unwrap();
    assert_eq!(
        planned.sample_count(),
        251,
        "the benchmark line should have 250 periods"
    );
    c.bench_function(
        "plan 250-sample straight line (IK per sample, checked)",
        |b| b.iter(|| plan(black_box(&robot), black_box(&start), &request, &options).unwrap()),
    );
    c.bench_function("plan and step 250-sample straight line", |b| {
        b.iter(|| {
            let t = plan(black_box(&robot), black_box(&start), &request, &options).unwrap();
            t.samples().map(|s| s.q[0]).sum::<f64>()
        })
    });
}

/// One sample's inverse kinematics as the line planner solves it: the closed form of the path's
/// configuration alone (`BranchIk::solve`), against the full closed form choosing among all
/// eight solutions (`solve_near`), from the previous sample's joints.
fn one_sample_ik(c: &mut Criterion) {
    let robot = builtin_robot("puma560").unwrap();
    let seed = [0.0, 45.0, -150.0, 0.0, 45.0, 0.0];
    let near = [0.5, 45.2, -149.8, 0.1, 44.9, 0.2];
    let target = forward(&robot, &near);
    let config = rpl::kinematics::configuration(&robot, &seed).unwrap();
    let branch = rpl::kinematics::ik::BranchIk::new(&robot).unwrap();
    c.bench_function(
        "one path sample: solve in its configuration (BranchIk)",
        |b| {
            b.iter(|| {
                branch
                    .solve(black_box(&target), &config, black_box(&seed))
                    .unwrap()
            })
        },
    );
    let any = rpl::kinematics::ConfigRequest::default();
    c.bench_function("one path sample: solve_near (all 8 solutions)", |b| {
        b.iter(|| {
            rpl::kinematics::solve_near(&robot, black_box(&target), black_box(&seed), &any).unwrap()
        })
    });
}

/// Two 250-sample lines at 500 mm/s (375 mm each, the second turning 37° from the first), from
/// rest to rest: planned and stepped one after the other, the second planned from where the
/// first ended (as the controller does without CP), against the same pair blended (as the
/// controller does with CP: the second planned from the first's end while it runs, the
/// blend planned and checked, the first stepped up to the blend and the blended motion after).
fn line_pair(c: &mut Criterion) {
    let robot = builtin_robot("puma560").unwrap();
    let start = [0.0, 45.0, -150.0, 0.0, 45.0, 0.0];
    let from = forward(&robot, &start);
    let at = |dx: f64, dy: f64| {
        rpl::geometry::Pose::from_parts(
            (from.translation.vector + nalgebra::Vector3::new(dx, dy, 0.0)).into(),
            from.rotation,
        )
    };
    let first = MotionRequest::line(at(0.0, 375.0));
    let second = MotionRequest::line(at(-225.0, 675.0));
    let options = PlanOptions::default();
    let a = plan(&robot, &start, &first, &options).unwrap();
    let b = plan(&robot, &a.final_joints(), &second, &options).unwrap();
    assert_eq!((a.sample_count(), b.sample_count()), (251, 251));
    let blend = plan_blend(&a, Some(&first), 0.0, &b, &second, &options).unwrap();
    assert!(blend.replaces_previous.is_none() && (blend.overlap - 0.248).abs() < 1e-9);
    let dt = options.dt;
    let stopping_between = || {
        let a = plan(black_box(&robot), black_box(&start), &first, &options).unwrap();
        let mut sum = 0.0;
        let mut end = Vec::new();
        for sample in a.samples() {
            sum += sample.q[0];
            end = sample.q;
        }
        let b = plan(&robot, &end, &second, &options).unwrap();
        sum + b.samples().map(|s| s.q[0]).sum::<f64>()
    };
    let blended = || {
        let a = plan(black_box(&robot), black_box(&start), &first, &options).unwrap();
        let b = plan(&robot, &a.final_joints(), &second, &options).unwrap();
        let blend = plan_blend(&a, Some(&first), 0.0, &b, &second, &options).unwrap();
        let until = (blend.start / dt).round() as usize;
        let sum: f64 = a.samples().take(until + 1).map(|s| s.q[0]).sum();
        sum + blend
            .trajectory
            .samples()
            .skip(1)
            .map(|s| s.q[0])
            .sum::<f64>()
    };
    // The ratio, from rounds that alternate the two (this machine's speed drifts by up to
    // 1.5 times within minutes, more under other builds): each round times 20 of each.
    let time = |f: &dyn Fn() -> f64| {
        let start = Instant::now();
        for _ in 0..20 {
            black_box(f());
        }
        start.elapsed().as_secs_f64() / 20.0
    };
    let (mut stops, mut blends, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..21 {
        let (stop, blend) = if round % 2 == 0 {
            let stop = time(&stopping_between);
            (stop, time(&blended))
        } else {
            let blend = time(&blended);
            (time(&stopping_between), blend)
        };
        stops.push(stop);
        blends.push(blend);
        ratios.push(blend / stop);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (low, high) = (
        ratios.iter().copied().fold(f64::INFINITY, f64::min),
        ratios.iter().copied().fold(0.0, f64::max),
    );
    println!(
        "line pair, 21 alternating rounds of 20: stopping between {:.1} µs, blended {:.1} µs \
         (medians); blended / stopping between: median {:.3} (rounds {low:.3} to {high:.3})",
        median(&mut stops) * 1e6,
        median(&mut blends) * 1e6,
        median(&mut ratios),
    );
    c.bench_function(
        "plan and step two 250-sample lines, stopping between",
        |bench| bench.iter(stopping_between),
    );
    c.bench_function("plan and step the same two lines blended", |bench| {
        bench.iter(blended)
    });
}

criterion_group!(benches, joint_move, straight_line, one_sample_ik, line_pair);
criterion_main!(benches);
