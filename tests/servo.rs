//! The joint servo (`--servo pid`) against the course notes' chapter 10: the PD step response
//! of eq. 10.23/10.29, the steady-state error under gravity (eq. 10.30) and its removal by the
//! integral term (eq. 10.31), encoder quantisation, the stability of every built-in robot's
//! default gains at the 4 ms control period, and the controller's use of the servo.

use std::process::Command;

use rpl::interp::{BufferHost, EngineOptions, RunOutcome, load};
use rpl::robot::{JointKind, ServoParams, builtin_names, builtin_robot};
use rpl::sim::servo::{FINE_TOLERANCE, JointServo, Reference, ServoError, ServoMode};
use rpl::sim::{Controller, ControllerOptions, SharedBuffer, TraceFile};
use rpl::trajectory::MotionKind;

/// J = 1 kg·m², B = 2 N·m·s/rad, kp = 400 N·m/rad, kd = 6 N·m·s/rad, no integral: the PD loop
/// J·θ̈ + (B + kd)·θ̇ + kp·θ = kp·θ_ref (eq. 10.32 with ki = 0).
///
/// Hand calculation: ω_n = √(kp/J) = 20 rad/s; ζ = (B + kd)/(2√(kp·J)) = 8/40 = 0.2;
/// ω_d = ω_n·√(1 − ζ²) = 20·√0.96 = 19.5959 rad/s (the notes' Ω_i/2 of eq. 10.29 with B → B + kd:
/// √(4·400 − 8²)/2 = √1536/2 = 19.5959); decay rate (B + kd)/(2J) = 4 /s.
/// M_p = exp(−ζπ/√(1 − ζ²)) = exp(−0.2π/0.979796) = exp(−0.641275) = 0.526621;
/// t_p = π/ω_d = 0.160320 s; settling (2 %) ≈ 4/(ζ·ω_n) = 1.0 s.
fn pd_params() -> ServoParams {
    ServoParams {
        inertia: 1.0,
        damping: 2.0,
        kp: 400.0,
        ki: 0.0,
        kd: 6.0,
        gravity: 0.0,
        encoder_counts: None,
    }
}

/// The closed-form position after a step of `step` from rest at 0 (eq. 10.29 with the
/// constants fixed by Δθ(0) = step, Δθ'(0) = 0): Δθ = θ_ref − θ =
/// step·e^{−σt}·(cos ω_d t + (σ/ω_d)·sin ω_d t), σ = (B + kd)/(2J).
fn closed_form(step: f64, t: f64) -> f64 {
    let sigma = 4.0;
    let omega_d = 1536f64.sqrt() / 2.0;
    let error =
        step * (-sigma * t).exp() * ((omega_d * t).cos() + sigma / omega_d * (omega_d * t).sin());
    step - error
}

/// Positions of one joint after a reference step of `step` from rest at 0, every period for
/// `duration`; index k is t = k·dt.
fn step_response(params: ServoParams, dt: f64, step: f64, duration: f64) -> Vec<f64> {
    let mut servo = JointServo::new(params, JointKind::Revolute, dt, 0.0);
    servo.set_reference(Reference {
        q: step,
        qd: 0.0,
        qdd: 0.0,
    });
    let periods = (duration / dt).round() as usize;
    let mut positions = vec![servo.position()];
    for _ in 0..periods {
        servo.step();
        positions.push(servo.position());
    }
    positions
}

/// Overshoot fraction, time of the peak, and 2 % settling time of a response to a step.
fn step_figures(positions: &[f64], dt: f64, step: f64) -> (f64, f64, f64) {
    let (peak_index, peak) =
        positions.iter().enumerate().fold(
            (0, f64::MIN),
            |best, (i, &p)| if p > best.1 { (i, p) } else { best },
        );
    let last_outside = positions
        .iter()
        .rposition(|p| (p - step).abs() > 0.02 * step)
        .unwrap_or(0);
    (
        (peak - step) / step,
        peak_index as f64 * dt,
        (last_outside + 1) as f64 * dt,
    )
}

const M_P: f64 = 0.526621;
const T_P: f64 = 0.160320;

#[test]
fn pd_step_response_follows_the_closed_form_of_eq_10_29() {
    // A fine period (0.1 ms, ω_n·T = 0.002) makes the digital loop the continuous one of the
    // notes: the hold's delay T/2 = 50 µs moves the response by at most θ'·T/2 ≈ 10·20·5e-5 =
    // 0.01 deg of a 10 deg step.
    let dt = 1e-4;
    let step = 10.0;
    let positions = step_response(pd_params(), dt, step, 2.0);
    let worst = positions
        .iter()
        .enumerate()
        .map(|(k, &p)| (p - closed_form(step, k as f64 * dt)).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 0.015,
        "largest deviation from eq. 10.29: {worst} deg"
    );

    let (overshoot, peak_time, settling) = step_figures(&positions, dt, step);
    assert!(
        (overshoot - M_P).abs() < 0.003,
        "M_p = {overshoot}, closed form {M_P}"
    );
    assert!(
        (peak_time - T_P).abs() < 0.001,
        "t_p = {peak_time}, closed form {T_P}"
    );
    // The closed form's own 2 % settling time, found on the same grid.
    let exact: Vec<f64> = (0..positions.len())
        .map(|k| closed_form(step, k as f64 * dt))
        .collect();
    let (_, _, exact_settling) = step_figures(&exact, dt, step);
    assert!(
        (settling - exact_settling).abs() < 0.005,
        "settling {settling} s, closed form {exact_settling} s"
    );
    // The notes' estimate 4/(ζ·ω_n) = 1.0 s is the envelope's: the real one is within 10 %.
    assert!(
        (settling - 1.0).abs() < 0.1,
        "settling {settling} s vs 4/(ζω_n) = 1 s"
    );
}

#[test]
fn pd_step_response_at_the_4_ms_period_shows_the_hold_delay() {
    // At T = 4 ms the zero-order hold delays the torque by about T/2 = 2 ms. To first order a
    // delay τ turns kp·θ into kp·θ − kp·τ·θ' and kd·θ' into kd·θ' − kd·τ·θ'': the loop becomes
    // (J − kd·τ)·θ'' + (B + kd − kp·τ)·θ' + kp·θ = kp·θ_ref, with τ = 0.002:
    // J' = 1 − 0.012 = 0.988, damping 8 − 0.8 = 7.2, ω_n' = √(400/0.988) = 20.121,
    // ζ' = 7.2/(2·√(400·0.988)) = 0.181097, M_p' = exp(−ζ'π/√(1 − ζ'²)) = exp(−0.578490) = 0.5608.
    let dt = 0.004;
    let step = 10.0;
    let positions = step_response(pd_params(), dt, step, 2.0);
    let (overshoot, peak_time, settling) = step_figures(&positions, dt, step);
    assert!(
        (overshoot - 0.5608).abs() < 0.01,
        "M_p at 4 ms = {overshoot}"
    );
    // t_p' = π/(ω_n'·√(1 − ζ'²)) = π/19.788 = 0.1588 s, on the 4 ms grid.
    assert!(
        (peak_time - 0.1588).abs() <= 0.004,
        "t_p at 4 ms = {peak_time}"
    );
    // Less damping: settles later than the continuous loop's ≈ 0.97 s, ≈ 4/(ζ'ω_n') = 1.10 s.
    assert!(
        settling > 0.97 && settling < 1.2,
        "settling at 4 ms = {settling}"
    );
}

#[test]
fn default_gains_step_response_is_the_triple_pole_closed_form() {
    // Gains of the triple pole at −ω (ω = 25 rad/s) with the derivative on the measured
    // velocity: θ/θ_ref = (kp·s + ki)/(J·(s + ω)³) = (3ω²s + ω³)/(s + ω)³. For a unit step,
    // partial fractions (ω = 1): (3s + 1)/(s(s + 1)³) = 1/s − 1/(s + 1) − 1/(s + 1)² + 2/(s + 1)³,
    // so y(t) = 1 − e^{−ωt}·(1 + ωt − ω²t²). Its peak: y' = ω·e^{−ωt}·(3ωt − ω²t²) = 0 at
    // ωt = 3, y = 1 + 5e^{−3} = 1.248935 at t = 0.12 s.
    let omega = 25.0;
    let exact = |t: f64| {
        let x = omega * t;
        10.0 * (1.0 - (-x).exp() * (1.0 + x - x * x))
    };
    let dt = 1e-4;
    let positions = step_response(ServoParams::pole_placement(1.0, 1.0), dt, 10.0, 1.0);
    let worst = positions
        .iter()
        .enumerate()
        .map(|(k, &p)| (p - exact(k as f64 * dt)).abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.015, "largest deviation {worst} deg");
    let (overshoot, peak_time, settling) = step_figures(&positions, dt, 10.0);
    assert!((overshoot - 0.248935).abs() < 0.002, "M_p = {overshoot}");
    assert!((peak_time - 0.12).abs() < 0.001, "t_p = {peak_time}");
    let closed: Vec<f64> = (0..positions.len()).map(|k| exact(k as f64 * dt)).collect();
    let (_, _, exact_settling) = step_figures(&closed, dt, 10.0);
    assert!(
        (settling - exact_settling).abs() < 0.005,
        "{settling} vs {exact_settling}"
    );
}

/// A joint with `params` holding its reference at 0 against a constant gravity torque of
/// 10 N·m for 6 s.
fn hold_against_gravity(params: ServoParams) -> JointServo {
    let params = ServoParams {
        gravity: 10.0,
        ..params
    };
    let mut servo = JointServo::new(params, JointKind::Revolute, 0.004, 0.0);
    for _ in 0..(6.0 / 0.004) as usize {
        servo.step();
    }
    servo
}

#[test]
fn pd_alone_leaves_the_steady_state_error_of_eq_10_30() {
    // At rest eq. 10.30 reads kp·Δθ = g: Δθ = 10/400 = 0.025 rad = 1.432394 deg, the joint
    // sagging below its reference (error = reference − measured > 0).
    let servo = hold_against_gravity(pd_params());
    assert!(
        (servo.error() - 1.432394).abs() < 1e-5,
        "error {}",
        servo.error()
    );
}

#[test]
fn the_integral_term_removes_the_gravity_error() {
    // The triple pole at −25 /s for J = 1, B = 2: kp = 1875, ki = 15625, kd = 73. At rest the
    // integral holds the torque g with zero error (eq. 10.31); in 6 s the transient has decayed
    // by e^{−150}. The same gains without the integral would leave 10/1875 rad = 0.306 deg.
    let pid = ServoParams::pole_placement(1.0, 2.0);
    assert_eq!((pid.kp, pid.ki, pid.kd), (1875.0, 15625.0, 73.0));
    let pd = hold_against_gravity(ServoParams { ki: 0.0, ..pid });
    assert!(
        (pd.error() - 0.305577).abs() < 1e-5,
        "PD error {}",
        pd.error()
    );
    let servo = hold_against_gravity(pid);
    assert!(servo.error().abs() < 1e-6, "error {}", servo.error());
    assert!(
        (servo.torque() - 10.0).abs() < 1e-4,
        "torque {}",
        servo.torque()
    );
}

#[test]
fn the_encoder_reads_whole_counts() {
    // 1000 counts per revolution: one count is 0.36 deg.
    let params = ServoParams {
        encoder_counts: Some(1000),
        ..ServoParams::pole_placement(1.0, 1.0)
    };
    let mut servo = JointServo::new(params, JointKind::Revolute, 0.004, 0.0);
    for k in 1..=500 {
        // A ramp at 20 deg/s.
        let t = k as f64 * 0.004;
        servo.set_reference(Reference {
            q: 20.0 * t,
            qd: 20.0,
            qdd: 0.0,
        });
        servo.step();
        let counts = servo.measured() / 0.36;
        assert!(
            (counts - counts.round()).abs() < 1e-9,
            "{} deg",
            servo.measured()
        );
        assert!((servo.measured() - servo.position()).abs() <= 0.18 + 1e-9);
    }
    // A prismatic joint with 10 counts per mm reads multiples of 0.1 mm.
    let prismatic = ServoParams {
        encoder_counts: Some(10),
        ..ServoParams::nominal(JointKind::Prismatic)
    };
    let servo = JointServo::new(prismatic, JointKind::Prismatic, 0.004, 12.34);
    assert!((servo.measured() - 12.3).abs() < 1e-9);
}

#[test]
fn default_gains_are_the_triple_pole_at_25_rad_s() {
    // J = 2, B = 10: kp = 3·2·625 = 3750, ki = 2·15625 = 31250, kd = 3·2·25 − 10 = 140.
    let p = ServoParams::pole_placement(2.0, 10.0);
    assert_eq!((p.kp, p.ki, p.kd), (3750.0, 31250.0, 140.0));
    assert!(p.is_stable());
    // Plant damping above 3Jω: kd is 0, not negative.
    assert_eq!(ServoParams::pole_placement(1.0, 100.0).kd, 0.0);
}

#[test]
fn puma_file_gains_are_the_pole_placement_of_its_model() {
    let robot = builtin_robot("puma560").unwrap();
    for (i, joint) in robot.joints.iter().enumerate() {
        let file = joint.servo.expect("the PUMA file gives every servo");
        let placed = ServoParams::pole_placement(file.inertia, file.damping);
        for (name, given, expected) in [
            ("kp", file.kp, placed.kp),
            ("ki", file.ki, placed.ki),
            ("kd", file.kd, placed.kd),
        ] {
            assert!(
                (given / expected - 1.0).abs() < 0.005,
                "joint {} {name}: file {given}, placement {expected}",
                i + 1
            );
        }
    }
}

#[test]
fn every_builtin_robot_is_stable_at_4_ms_and_settles_a_step_on_each_joint() {
    for name in builtin_names() {
        let robot = builtin_robot(name).unwrap();
        let mut controller = Controller::new(robot.clone(), ControllerOptions::default());
        controller.set_servo(ServoMode::Pid).unwrap();
        for (i, joint) in robot.joints.iter().enumerate() {
            let q = robot.ready[i];
            let mut servo = JointServo::new(joint.servo_params(), joint.kind, 0.004, q);
            assert!(servo.spectral_radius() < 1.0, "{name} joint {}", i + 1);
            // A 10 deg (or mm) step: within 2 % after 1 s and for the second after, never more
            // than twice the step away (the triple pole at −25 /s has e^{−25}·(poly) ≈ 0 by 1 s).
            servo.set_reference(Reference {
                q: q + 10.0,
                qd: 0.0,
                qdd: 0.0,
            });
            for k in 1..=500 {
                servo.step();
                let error = servo.error();
                assert!(
                    error.abs() < 20.0,
                    "{name} joint {} diverges: {error}",
                    i + 1
                );
                if k >= 250 {
                    assert!(error.abs() < 0.2, "{name} joint {} at {k}: {error}", i + 1);
                }
            }
        }
    }
}

#[test]
fn gains_that_are_stable_at_4_ms_are_refused_at_a_long_period() {
    // ω·T = 25 · 0.2 = 5: the hold's delay (0.1 s) exceeds the loop's time scale (40 ms).
    let robot = builtin_robot("puma560").unwrap();
    let mut options = ControllerOptions::default();
    options.plan.dt = 0.2;
    let mut controller = Controller::new(robot, options);
    let err = controller.set_servo(ServoMode::Pid).unwrap_err();
    assert!(
        matches!(err, ServoError::Unstable { joint: 1, .. }),
        "{err:?}"
    );
}

/// A joint move of every joint of the PUMA under the servo; returns the controller and the
/// periods the motion took.
fn servoed_move(mode: ServoMode) -> (Controller, u64, Vec<f64>) {
    let robot = builtin_robot("puma560").unwrap();
    let mut controller = Controller::new(robot, ControllerOptions::default());
    controller.set_servo(mode).unwrap();
    let target: Vec<f64> = controller
        .joints()
        .iter()
        .zip([30.0, -20.0, 25.0, 40.0, -30.0, 60.0])
        .map(|(q, d)| q + d)
        .collect();
    controller
        .start_motion(
            MotionKind::Joint {
                target: target.clone(),
            },
            1,
        )
        .unwrap();
    let mut periods = 0;
    while controller.is_moving() {
        controller.tick(1);
        periods += 1;
    }
    (controller, periods, target)
}

#[test]
fn a_servoed_motion_ends_settled_within_the_fine_tolerance() {
    let (ideal, ideal_periods, target) = servoed_move(ServoMode::Ideal);
    let (mut pid, pid_periods, _) = servoed_move(ServoMode::Pid);
    assert!(pid_periods >= ideal_periods);
    assert_eq!(ideal.joints(), target.as_slice());
    // The reference is at the target; the encoders read it within FINE (or one count).
    assert_eq!(pid.joints(), target.as_slice());
    let servo = pid.servo().unwrap();
    for (i, (m, t)) in servo.measured().iter().zip(&target).enumerate() {
        let tolerance = servo.joints()[i].tolerance(FINE_TOLERANCE);
        assert!((m - t).abs() <= tolerance, "joint {}: {m} vs {t}", i + 1);
    }
    // HERE is the pose of the measured joints, not of the reference.
    let measured_pose = pid.pose_of(servo.measured());
    assert_eq!(pid.here(), measured_pose);
    assert!(pid.take_servo_fault().is_none());
}

#[test]
fn a_joint_that_cannot_settle_ends_its_motion_with_a_fault() {
    let robot = builtin_robot("puma560").unwrap();
    let mut controller = Controller::new(robot, ControllerOptions::default());
    controller.set_servo(ServoMode::Pid).unwrap();
    // A PD joint 1 against 1 N·m: it sags 1/kp = 1/1470 rad = 0.039 deg, above FINE.
    {
        let joint = &mut controller.servo_mut().unwrap().joints_mut()[0];
        let params = ServoParams {
            ki: 0.0,
            gravity: 1.0,
            ..*joint.params()
        };
        *joint = JointServo::new(params, JointKind::Revolute, 0.004, 0.0);
    }
    let mut target = controller.joints().to_vec();
    target[0] += 5.0;
    controller
        .start_motion(MotionKind::Joint { target }, 7)
        .unwrap();
    let mut periods = 0;
    while controller.is_moving() {
        controller.tick(7);
        periods += 1;
    }
    let fault = controller.take_servo_fault().expect("a settling fault");
    match fault {
        ServoError::NotSettled { joint, error, .. } => {
            assert_eq!(joint, 1);
            // The encoder (one count = 360/125222 = 0.002875 deg) makes the loop hunt within
            // one count of the equilibrium error.
            assert!((error - 0.038977).abs() < 0.002875, "{error}");
        }
        other => panic!("{other:?}"),
    }
    // The motion's reference (≈ 0.3 s) plus the 2 s timeout.
    assert!(periods > 500 && periods < 700, "{periods}");
}

const PROGRAM: &str = ".PROGRAM servo()
    MOVE TRANS(450, -250, 300, 0, 180, 0)
    MOVES TRANS(450, 0, 300, 0, 180, 0)
    BREAK
    TYPE DX(HERE), \" \", DY(HERE)
.END
";

fn run_program(mode: ServoMode) -> (Vec<u8>, String) {
    let robot = builtin_robot("puma560").unwrap();
    let (mut engine, _) = load(PROGRAM, "servo.rpl", robot, EngineOptions::default()).unwrap();
    engine.controller_mut().set_servo(mode).unwrap();
    let trace = SharedBuffer::default();
    let sink = match mode {
        ServoMode::Ideal => TraceFile::new(trace.clone(), 6),
        ServoMode::Pid => TraceFile::with_servo_columns(trace.clone(), 6),
    };
    engine
        .controller_mut()
        .set_trace_sink(Box::new(sink.unwrap()));
    engine.start(None, Vec::new()).unwrap();
    let mut host = BufferHost::default();
    let outcome = engine.run_to_end(&mut host, 10_000_000);
    assert!(matches!(outcome, RunOutcome::Finished(_)), "{outcome:?}");
    engine.controller_mut().finish_output().unwrap();
    (trace.bytes(), host.lines.join("\n"))
}

#[test]
fn servoed_runs_are_deterministic_and_carry_the_servo_columns() {
    let (first, typed) = run_program(ServoMode::Pid);
    let (second, _) = run_program(ServoMode::Pid);
    assert_eq!(first, second);
    let text = String::from_utf8(first).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(
        header,
        "t,j1,j2,j3,j4,j5,j6,x,y,z,yaw,pitch,roll,hand,line,\
         m1,m2,m3,m4,m5,m6,e1,e2,e3,e4,e5,e6"
    );
    // e = j − m on every row (both printed with 6 decimals: within 1.5e-6).
    for row in text.lines().skip(1) {
        let v: Vec<f64> = row.split(',').map(|f| f.parse().unwrap()).collect();
        assert_eq!(v.len(), 27);
        for i in 0..6 {
            let (j, m, e) = (v[1 + i], v[15 + i], v[21 + i]);
            assert!((j - m - e).abs() < 1.5e-6, "{row}");
            assert!(e.abs() < 0.1, "tracking error {e} in {row}");
        }
    }
    // HERE reads the encoders: close to the target but not exactly on it.
    let (x, y) = typed.split_once(' ').unwrap();
    let (x, y): (f64, f64) = (x.trim().parse().unwrap(), y.trim().parse().unwrap());
    assert!((x - 450.0).abs() < 0.2 && y.abs() < 0.2, "{typed}");
    let (_, ideal_typed) = run_program(ServoMode::Ideal);
    assert_eq!(ideal_typed.trim(), "450 0");
}

#[test]
fn rpl_run_takes_the_servo_flag() {
    let dir = std::env::temp_dir().join(format!("rpl-servo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let program = dir.join("servo.rpl");
    std::fs::write(&program, PROGRAM).unwrap();
    let trace = dir.join("trace.csv");
    let run = |servo: &str| {
        Command::new(env!("CARGO_BIN_EXE_rpl"))
            .arg("run")
            .arg(&program)
            .args(["--servo", servo, "--trace"])
            .arg(&trace)
            .output()
            .unwrap()
    };
    let output = run("pid");
    assert!(output.status.success(), "{output:?}");
    let text = std::fs::read_to_string(&trace).unwrap();
    assert!(
        text.lines()
            .next()
            .unwrap()
            .ends_with(",line,m1,m2,m3,m4,m5,m6,e1,e2,e3,e4,e5,e6")
    );
    let output = run("ideal");
    assert!(output.status.success());
    let text = std::fs::read_to_string(&trace).unwrap();
    assert!(text.lines().next().unwrap().ends_with(",hand,line"));
    let output = run("pd");
    assert_eq!(output.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn ideal_runs_write_the_golden_trace_byte_for_byte() {
    let root = env!("CARGO_MANIFEST_DIR");
    let golden = std::fs::read(format!("{root}/programs/square.golden.csv")).unwrap();
    let dir = std::env::temp_dir().join(format!("rpl-servo-ideal-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for servo in [None, Some("ideal")] {
        let trace = dir.join("square.csv");
        let mut command = Command::new(env!("CARGO_BIN_EXE_rpl"));
        command
            .arg("run")
            .arg(format!("{root}/programs/square.rpl"))
            .arg("--trace")
            .arg(&trace);
        if let Some(servo) = servo {
            command.args(["--servo", servo]);
        }
        let output = command.output().unwrap();
        assert!(output.status.success(), "{output:?}");
        assert!(
            std::fs::read(&trace).unwrap() == golden,
            "--servo {servo:?}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_servo_that_cannot_settle_fails_the_program_at_its_motion() {
    // The joint of `a_joint_that_cannot_settle_ends_its_motion_with_a_fault` (PD against
    // 1 N·m of gravity: it sags 0.039 deg, above FINE) inside a program: the run fails with
    // rpl::sim::servo_not_settled at the DRIVE's span (line 3) while BREAK waits for it, and
    // the statement after the BREAK never runs.
    let source = ".PROGRAM sag()\n    x = 1\n    DRIVE 1, 5, 100\n    BREAK\n    x = 2\n.END\n";
    let robot = builtin_robot("puma560").unwrap();
    let (mut engine, _) = load(source, "sag.rpl", robot, EngineOptions::default()).unwrap();
    engine.controller_mut().set_servo(ServoMode::Pid).unwrap();
    {
        let joint = &mut engine.controller_mut().servo_mut().unwrap().joints_mut()[0];
        let params = ServoParams {
            ki: 0.0,
            gravity: 1.0,
            ..*joint.params()
        };
        let q = joint.position();
        *joint = JointServo::new(params, JointKind::Revolute, 0.004, q);
    }
    engine.start(None, Vec::new()).unwrap();
    let mut host = BufferHost::default();
    match engine.run_to_end(&mut host, 10_000_000) {
        RunOutcome::Error(err) => {
            assert_eq!(err.code_str(), "rpl::sim::servo_not_settled");
            assert_eq!(err.line, 3);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(engine.global("x").unwrap().to_string(), "1");
}
