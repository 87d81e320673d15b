//! A monitor SPEED change acts on the motion in progress (V+: "takes effect immediately,
//! including the current motion"): the path stays, the timing scales, the joints' velocity and
//! acceleration limits hold, the motion ends exactly on its target, deterministically.
//!
//! The PUMA 560 file's joint 1 has 100 deg/s and 300 deg/s²; dt = 0.004 s. The time scale
//! ramps at its cap of 2 per second (`rpl::sim` time scale: from rate 1 to 0.5 in 0.25 s), as
//! a joint cruising at 100 deg/s allows 0.9·300/100 = 2.7 per second.

use rpl::robot::load_robot;
use rpl::sim::{Controller, ControllerOptions};
use rpl::trajectory::MotionKind;

const DT: f64 = 0.004;

fn puma() -> Controller {
    Controller::new(load_robot("puma560").unwrap(), ControllerOptions::default())
}

/// Runs a joint move from `start` to `target`, applying `changes` (tick number, monitor
/// speed) as the ticks go, and an optional stop at a tick; returns the joints of every period,
/// the start first, and three periods of rest after the end.
fn run(
    start: &[f64],
    target: &[f64],
    changes: &[(u64, f64)],
    stop_at: Option<u64>,
) -> Vec<Vec<f64>> {
    let mut c = puma();
    c.set_joints(start.to_vec());
    c.start_motion(
        MotionKind::Joint {
            target: target.to_vec(),
        },
        1,
    )
    .unwrap();
    let mut rows = vec![c.joints().to_vec()];
    let mut tick = 0;
    while c.is_moving() {
        for &(at, speed) in changes {
            if at == tick {
                c.settings_mut().monitor_speed = speed;
            }
        }
        if stop_at == Some(tick) {
            c.stop_motion();
        }
        c.tick(1);
        tick += 1;
        rows.push(c.joints().to_vec());
        assert!(tick < 100_000, "the motion never ends");
    }
    for _ in 0..3 {
        c.tick(1);
        rows.push(c.joints().to_vec());
    }
    rows
}

/// Periods the motion took (rows minus the start and the three rest rows).
fn periods(rows: &[Vec<f64>]) -> usize {
    rows.len() - 4
}

fn assert_within_limits(rows: &[Vec<f64>]) {
    let robot = load_robot("puma560").unwrap();
    for (j, joint) in robot.joints.iter().enumerate() {
        for k in 1..rows.len() {
            let v = (rows[k][j] - rows[k - 1][j]) / DT;
            assert!(
                v.abs() <= joint.max_velocity * (1.0 + 1e-9),
                "joint {} velocity {v} at period {k}",
                j + 1
            );
            if k + 1 < rows.len() {
                let a = (rows[k + 1][j] - 2.0 * rows[k][j] + rows[k - 1][j]) / (DT * DT);
                assert!(
                    a.abs() <= joint.max_acceleration * (1.0 + 1e-6),
                    "joint {} acceleration {a} at period {k}",
                    j + 1
                );
            }
        }
    }
}

/// Every row lies on the joint move's straight joint-space path, moving forward.
fn assert_on_joint_path(rows: &[Vec<f64>], start: &[f64], target: &[f64]) {
    let mut previous = 0.0;
    // Progress measured on the joint that moves farthest (all move in proportion).
    let lead = (0..start.len())
        .max_by(|&a, &b| {
            (target[a] - start[a])
                .abs()
                .total_cmp(&(target[b] - start[b]).abs())
        })
        .unwrap();
    for (k, q) in rows.iter().enumerate() {
        let progress = (q[lead] - start[lead]) / (target[lead] - start[lead]);
        for j in 0..q.len() {
            let expected = start[j] + progress * (target[j] - start[j]);
            assert!(
                (q[j] - expected).abs() < 1e-9,
                "row {k} joint {} off the path: {} vs {expected}",
                j + 1,
                q[j]
            );
        }
        assert!(progress >= previous - 1e-12, "row {k} goes back");
        previous = progress;
    }
}

fn three_joint_move() -> (Vec<f64>, Vec<f64>) {
    let start = vec![0.0, 90.0, -90.0, 0.0, 0.0, 0.0];
    let target = vec![120.0, 120.0, -130.0, 0.0, 0.0, 0.0];
    (start, target)
}

#[test]
fn half_speed_halfway_lengthens_the_rest_keeps_the_path_and_the_limits() {
    let (start, target) = three_joint_move();
    let plain = run(&start, &target, &[], None);
    // Joint 1 leads (120° at 100 deg/s vs 30° at 95 and 40° at 100): accelerating 1/3 s over
    // 16.67°, cruising 86.67° in 0.8667 s, braking 1/3 s: 1.5333 s, 383.3 → 384 periods.
    assert_eq!(periods(&plain), 384);
    let planned = 384.0 * DT;

    let slowed = run(&start, &target, &[(192, 50.0)], None);
    // At tick 192 (τ = 0.768 s, cruising until 1.536 − 1/3 = 1.203 s) the rate ramps from 1
    // to 0.5 in 0.25 s, covering (1 + 0.5)/2 · 0.25 = 0.1875 s of the plan (τ = 0.9555 s,
    // still cruising); the remaining 1.536 − 0.9555 s run at half speed:
    // 0.768 + 0.25 + 2 · 0.5805 = 2.179 s = 1.5 · planned − 0.125 s.
    let expected = 1.5 * planned - 0.125;
    let took = periods(&slowed) as f64 * DT;
    assert!(
        (took - expected).abs() <= 2.0 * DT,
        "took {took} s, expected {expected} s"
    );
    // Half speed after the ramp: joint 1 steps 50 deg/s · dt while cruising (tick 300,
    // τ ≈ 0.9555 + 0.5 · (1.2 − 1.018) s), the plan's 100 deg/s being slowed uniformly by its
    // stretch to whole periods, 1.5333 s → 1.536 s.
    let cruise = 100.0 * (23.0 / 15.0) / planned;
    let step = slowed[301][0] - slowed[300][0];
    assert!((step - 0.5 * cruise * DT).abs() < 1e-9, "{step}");

    // Ends exactly where the unchanged motion ends: on the target.
    let last = &slowed[slowed.len() - 1];
    assert_eq!(last, &plain[plain.len() - 1]);
    for j in 0..6 {
        assert!((last[j] - target[j]).abs() < 1e-9);
    }
    assert_on_joint_path(&plain, &start, &target);
    assert_on_joint_path(&slowed, &start, &target);
    assert_within_limits(&plain);
    assert_within_limits(&slowed);
}

#[test]
fn speed_back_to_100_restores_the_planned_speed() {
    let start = vec![-150.0, 90.0, -90.0, 0.0, 0.0, 0.0];
    let target = vec![150.0, 90.0, -90.0, 0.0, 0.0, 0.0];
    let plain = run(&start, &target, &[], None);
    // 300° at 100 deg/s, 300 deg/s²: 3 + 1/3 s = 833.3 → 834 periods (3.336 s).
    assert_eq!(periods(&plain), 834);
    let restored = run(&start, &target, &[(200, 50.0), (400, 100.0)], None);
    // τ: 0.8 s at tick 200; +0.1875 over the 0.25 s ramp down (to real 1.05 s); +0.5 · 0.55
    // until real 1.6 s (τ = 1.2625); +0.1875 over the ramp up (real 1.85 s, τ = 1.45); the
    // remaining 3.336 − 1.45 = 1.886 s at full speed: 3.736 s in all.
    let took = periods(&restored) as f64 * DT;
    assert!((took - 3.736).abs() <= 2.0 * DT, "took {took} s");
    // Full speed again after the ramp up (real 1.85 s = tick 462.5) at tick 600: 100 deg/s
    // slowed by the plan's stretch to whole periods, 3.3333 s → 3.336 s.
    let cruise = 100.0 * (10.0 / 3.0) / 3.336;
    let step = restored[601][0] - restored[600][0];
    assert!((step - cruise * DT).abs() < 1e-9, "{step}");
    // And half of it at tick 300, on the slowed clock.
    let step = restored[301][0] - restored[300][0];
    assert!((step - 0.5 * cruise * DT).abs() < 1e-9, "{step}");
    assert_eq!(restored[restored.len() - 1], plain[plain.len() - 1]);
    assert!((restored[restored.len() - 1][0] - 150.0).abs() < 1e-9);
    assert_on_joint_path(&restored, &start, &target);
    assert_within_limits(&restored);
}

#[test]
fn a_change_while_braking_or_accelerating_stays_within_the_limits() {
    let (start, target) = three_joint_move();
    // During the acceleration (tick 20), during the braking (tick 330) and a stop on the
    // slowed clock (tick 150 then stop at 250).
    for (changes, stop) in [
        (vec![(20, 30.0)], None),
        (vec![(330, 10.0)], None),
        (vec![(330, 10.0), (345, 100.0)], None),
        (vec![(150, 40.0)], Some(250)),
    ] {
        let rows = run(&start, &target, &changes, stop);
        assert_within_limits(&rows);
        assert_on_joint_path(&rows, &start, &target);
        let last = &rows[rows.len() - 1];
        if stop.is_none() {
            for j in 0..6 {
                assert!((last[j] - target[j]).abs() < 1e-9, "{changes:?}");
            }
        } else {
            // At rest short of the target.
            assert_eq!(rows[rows.len() - 1], rows[rows.len() - 2]);
            assert!(last[0] < target[0]);
        }
    }
}

#[test]
fn monitor_speed_changes_are_deterministic() {
    let (start, target) = three_joint_move();
    let changes = [(50, 37.0), (200, 80.0), (260, 5.0)];
    let a = run(&start, &target, &changes, None);
    let b = run(&start, &target, &changes, None);
    assert_eq!(a, b);
}

/// Runs the three-joint move planned at monitor speed `planned`, applying `changes` (tick,
/// monitor speed) and an optional stop; returns the joints of every period (start first, three
/// rest periods after the end).
fn run_planned_at(
    planned: f64,
    start: &[f64],
    target: &[f64],
    changes: &[(u64, f64)],
    stop_at: Option<u64>,
) -> Vec<Vec<f64>> {
    let mut c = puma();
    c.settings_mut().monitor_speed = planned;
    c.set_joints(start.to_vec());
    c.start_motion(
        MotionKind::Joint {
            target: target.to_vec(),
        },
        1,
    )
    .unwrap();
    let mut rows = vec![c.joints().to_vec()];
    let mut tick = 0;
    while c.is_moving() {
        for &(at, speed) in changes {
            if at == tick {
                c.settings_mut().monitor_speed = speed;
            }
        }
        if stop_at == Some(tick) {
            c.stop_motion();
        }
        c.tick(1);
        tick += 1;
        rows.push(c.joints().to_vec());
        assert!(tick < 100_000, "the motion never ends");
    }
    for _ in 0..3 {
        c.tick(1);
        rows.push(c.joints().to_vec());
    }
    rows
}

#[test]
fn raising_the_speed_above_the_plan_shortens_the_motion_in_progress() {
    let (start, target) = three_joint_move();
    // Planned at monitor speed 50: joint 1 (leading) 120° at 50 deg/s, 300 deg/s²: 1/6 s
    // accelerating over 4.1667°, 111.667° cruising in 2.2333 s, 1/6 s braking: 2.5667 s →
    // 642 periods (2.568 s, stretched by k = 2.568/2.5667 = 1.000519). The acceleration phase
    // ends at τa = k/6 = 0.166753 s, the braking begins at τd = 2.568 − k/6 = 2.401247 s.
    let plain = run_planned_at(50.0, &start, &target, &[], None);
    assert_eq!(periods(&plain), 642);

    // Raised to 100 at tick 100 (t = τ = 0.4 s, cruising): the rate may reach 100/50 = 2
    // (joint 1 then at 2 · 49.974 = 99.95 deg/s ≤ 100). It ramps at ṡ = 2·s (q̇·ṡ = 50 · 4 =
    // 200 deg/s² ≤ 0.9 · 300), s = e^(2t): 1 → 2 in ln 2 / 2 = 0.346574 s of real time while τ
    // gains ∫s dt = (2 − 1)/2 = 0.5 s (τ = 0.9 s at t = 0.746574 s). At s > 1 the plan's
    // braking (q̈ = −300) would exceed the limit, so the rate must be back at 1 by τd: braking
    // it at the same ramp takes 0.5 s of τ, from τ = 1.901247 s. Cruising at s = 2 from τ 0.9
    // to 1.901247 s takes 1.001247 / 2 = 0.500624 s (t = 1.247198 s); the ramp down 0.346574 s
    // (t = 1.593772 s); the braking at s = 1 k/6 = 0.166753 s: t = 1.760525 s, 440.1 periods,
    // 0.8075 s shorter than the plan's 2.568 s.
    let raised = run_planned_at(50.0, &start, &target, &[(100, 100.0)], None);
    let took = periods(&raised) as f64 * DT;
    assert!((took - 1.760525).abs() <= 2.0 * DT, "took {took} s");
    assert!(
        ((2.568 - took) - 0.8075).abs() <= 2.0 * DT,
        "saved {}",
        2.568 - took
    );
    // At s = 2 (t = 1.0 s is tick 250, between 0.7466 and 1.2472 s) joint 1 steps twice the
    // plan's cruise, 2 · 50/k deg/s · dt.
    let cruise = 50.0 * (120.0 / 50.0 + 50.0 / 300.0) / 2.568;
    let step = raised[251][0] - raised[250][0];
    assert!((step - 2.0 * cruise * DT).abs() < 1e-9, "{step}");

    // Raised from the start (tick 0, accelerating at the limit): the rate holds at 1 until
    // the cruise begins (τa = 0.166753 s), then as above: ramp to 2 (τ 0.666753 s at
    // t = 0.513327 s), cruise to τ = 1.901247 s (t = 1.130574 s), ramp down (t = 1.477148 s),
    // brake (t = 1.643901 s): 411 periods.
    let early = run_planned_at(50.0, &start, &target, &[(0, 100.0)], None);
    let took = periods(&early) as f64 * DT;
    assert!((took - 1.643901).abs() <= 2.0 * DT, "took {took} s");

    for rows in [&raised, &early] {
        let last = &rows[rows.len() - 1];
        for j in 0..6 {
            assert!((last[j] - target[j]).abs() < 1e-9);
        }
        assert_on_joint_path(rows, &start, &target);
        assert_within_limits(rows);
    }
}

#[test]
fn raised_speeds_never_exceed_the_limits() {
    use rand::{Rng, SeedableRng};
    let cases: usize = std::env::var("RPL_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(12);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x0053_5045_4544);
    let robot = load_robot("puma560").unwrap();
    for case in 0..cases {
        let start: Vec<f64> = robot
            .joints
            .iter()
            .map(|j| rng.random_range(j.limits[0] * 0.5..j.limits[1] * 0.5))
            .collect();
        let target: Vec<f64> = robot
            .joints
            .iter()
            .map(|j| rng.random_range(j.limits[0] * 0.5..j.limits[1] * 0.5))
            .collect();
        let planned = rng.random_range(10.0..60.0);
        let mut changes = Vec::new();
        let mut tick = 0;
        for _ in 0..rng.random_range(1..4) {
            tick += rng.random_range(0..150);
            changes.push((tick, rng.random_range(planned..100.0)));
        }
        let stop = (rng.random_range(0..4) == 0).then(|| tick + rng.random_range(0..200));
        let rows = run_planned_at(planned, &start, &target, &changes, stop);
        // (The path is kept as in the hand-picked moves above; a random coordinated move need
        // not be a straight joint-space line, its joints' shapes differing.)
        assert_within_limits(&rows);
        let last = &rows[rows.len() - 1];
        if stop.is_none() {
            for j in 0..6 {
                assert!(
                    (last[j] - target[j]).abs() < 1e-9,
                    "case {case}: {changes:?} ends at {last:?}"
                );
            }
        }
        assert_eq!(rows[rows.len() - 1], rows[rows.len() - 2], "at rest");
    }
}

#[test]
fn a_straight_line_sped_up_keeps_the_tool_speed_and_the_joint_limits() {
    use rpl::geometry::trans;
    let robot = load_robot("puma560").unwrap();
    let start = trans(500.0, -150.0, 300.0, 0.0, 180.0, 0.0);
    let target = trans(500.0, 150.0, 300.0, 0.0, 180.0, 0.0);
    for (planned, changes, stop) in [
        (30.0, vec![(60, 100.0)], None),
        (20.0, vec![(30, 100.0), (200, 60.0)], None),
        (25.0, vec![(40, 100.0)], Some(150)),
    ] {
        let mut c = puma();
        c.start_motion(MotionKind::JointToPose { target: start }, 1)
            .unwrap();
        while c.is_moving() {
            c.tick(1);
        }
        c.settings_mut().monitor_speed = planned;
        c.start_motion(MotionKind::Line { target }, 2).unwrap();
        let mut rows = vec![c.joints().to_vec()];
        let mut positions = vec![c.here().translation.vector];
        let mut tick = 0;
        while c.is_moving() {
            for &(at, speed) in &changes {
                if at == tick {
                    c.settings_mut().monitor_speed = speed;
                }
            }
            if stop == Some(tick) {
                c.stop_motion();
            }
            c.tick(2);
            tick += 1;
            let p = c.pose_of(c.joints()).translation.vector;
            assert!(
                (p.x - 500.0).abs() < 1e-6 && (p.z - 300.0).abs() < 1e-6,
                "{p:?}"
            );
            rows.push(c.joints().to_vec());
            positions.push(c.here().translation.vector);
        }
        for _ in 0..3 {
            c.tick(2);
            rows.push(c.joints().to_vec());
        }
        assert_within_limits(&rows);
        let mut fastest: f64 = 0.0;
        for w in positions.windows(2) {
            let speed = (w[1] - w[0]).norm() / DT;
            assert!(
                speed <= robot.max_tool_speed * (1.0 + 1e-9),
                "tool at {speed} mm/s ({planned} → {changes:?})"
            );
            fastest = fastest.max(speed);
        }
        // Faster than the plan's own tool speed (the planned percent of 500 mm/s).
        assert!(
            fastest > planned / 100.0 * robot.max_tool_speed * 1.5,
            "{fastest}"
        );
        if stop.is_none() {
            let error = (c.here().to_homogeneous() - target.to_homogeneous())
                .abs()
                .max();
            assert!(error < 1e-6, "{error}");
        }
    }
}

#[test]
fn a_straight_line_slowed_midway_stays_on_its_line() {
    use rpl::geometry::trans;
    let mut c = puma();
    let start = trans(500.0, -150.0, 300.0, 0.0, 180.0, 0.0);
    let target = trans(500.0, 150.0, 300.0, 0.0, 180.0, 0.0);
    c.start_motion(MotionKind::JointToPose { target: start }, 1)
        .unwrap();
    while c.is_moving() {
        c.tick(1);
    }
    c.start_motion(MotionKind::Line { target }, 2).unwrap();
    let mut rows = vec![c.joints().to_vec()];
    let mut tick = 0;
    while c.is_moving() {
        match tick {
            100 => c.settings_mut().monitor_speed = 30.0,
            250 => c.settings_mut().monitor_speed = 100.0,
            _ => {}
        }
        c.tick(2);
        tick += 1;
        // The tool point stays on the segment x = 500, z = 300 (the joints reach the
        // commanded pose within the inverse kinematics' tolerance).
        let p = c.pose_of(c.joints()).translation.vector;
        assert!(
            (p.x - 500.0).abs() < 1e-6 && (p.z - 300.0).abs() < 1e-6,
            "{p:?}"
        );
        assert!(p.y >= -150.0 - 1e-6 && p.y <= 150.0 + 1e-6, "{p:?}");
        rows.push(c.joints().to_vec());
    }
    for _ in 0..3 {
        c.tick(2);
        rows.push(c.joints().to_vec());
    }
    let error = (c.here().to_homogeneous() - target.to_homogeneous())
        .abs()
        .max();
    assert!(error < 1e-6, "{error}");
    assert_within_limits(&rows);
}

#[test]
fn engine_set_monitor_speed_slows_the_running_drive() {
    use rpl::interp::{BufferHost, EngineOptions, Finish, StepOutcome, load};
    let source = ".PROGRAM main()\n    DRIVE 1, 120, 100\n    BREAK\n.END\n";
    let run = |change: Option<(u64, f64)>| {
        let (mut e, _) = load(
            source,
            "t.rpl",
            load_robot("puma560").unwrap(),
            EngineOptions::default(),
        )
        .unwrap_or_else(|p| panic!("{:?}", p.diagnostics));
        let mut host = BufferHost::default();
        e.start(None, Vec::new()).unwrap();
        loop {
            if let Some((at, speed)) = change
                && e.controller().ticks() == at
            {
                e.set_monitor_speed(speed);
            }
            match e.step(&mut host) {
                StepOutcome::Finished(f) => break assert_eq!(f, Finish::End),
                StepOutcome::Ran { .. } | StepOutcome::Waiting { .. } => {}
                other => panic!("{other:?}"),
            }
        }
        (e.controller().ticks(), e.controller().joints()[0])
    };
    // Joint 1 alone, 120° at 100 deg/s: 1.5333 s → 384 periods, as in the joint move above;
    // halved at tick 192: 1.5 · 1.536 − 0.125 = 2.179 s ≈ 544.75 periods.
    let (plain, plain_end) = run(None);
    assert_eq!(plain, 384);
    let (slowed, slowed_end) = run(Some((192, 50.0)));
    assert!((slowed as f64 * DT - 2.179).abs() <= 2.0 * DT, "{slowed}");
    assert_eq!(slowed_end, plain_end);
    assert!((plain_end - 120.0).abs() < 1e-9);
}

#[test]
fn a_stop_at_a_crawl_ends_within_a_few_periods_on_the_path() {
    // V+'s lowest monitor speed is 1e-6 %. At it the clock slows toward 1e-8 of the plan; a
    // stop played on that clock braked for days of simulated time (the monitor's ABORT of an
    // immediate MOVE spun without end). Below a thousandth of the plan's rate the stop brakes
    // from the arm's actual velocity: a few periods, still on the path and within the limits.
    let (start, target) = three_joint_move();
    // Cruising (tick 150), then the crawl; the clock ramps down at 2 per second, so by tick
    // 300 (0.6 s later) the rate is at its floor; the stop comes then.
    let rows = run(&start, &target, &[(150, 1e-6)], Some(300));
    assert!(periods(&rows) < 310, "{} periods", periods(&rows));
    assert_within_limits(&rows);
    assert_on_joint_path(&rows, &start, &target);
    // At rest at the end, short of the target.
    let last = rows.last().unwrap();
    assert_eq!(last, &rows[rows.len() - 2]);
    assert!(last[0] < target[0] - 1.0, "{last:?}");
}
