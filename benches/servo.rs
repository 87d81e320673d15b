//! Cost of the joint servo (`--servo pid`): one control period of the PUMA 560's six joint
//! servos, and the tower program (programs/tower.rpl, 5554 control periods) run to the end under
//! the PID servo with its trace (servo columns included) written to a file — to compare with the
//! ideal servo's run in `benches/run.rs` (target there: under 4.4 ms per run).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};

use rpl::interp::{BufferHost, EngineOptions, RunOutcome, load};
use rpl::robot::load_robot;
use rpl::sim::{Servo, ServoMode, TraceFile};

fn servo_period(c: &mut Criterion) {
    let robot = load_robot("puma560").unwrap();
    let mut servo = Servo::new(&robot, 0.004, &robot.ready).unwrap();
    let q: Vec<f64> = robot.ready.iter().map(|q| q + 1.0).collect();
    let rates = vec![0.0; q.len()];
    c.bench_function("servo period, 6 joints", |b| {
        b.iter(|| {
            servo.set_next_reference(black_box(&q), &rates, &rates);
            servo.step();
            black_box(servo.measured()[0])
        })
    });
}

fn tower_pid(c: &mut Criterion) {
    let source =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/programs/tower.rpl"))
            .expect("programs/tower.rpl");
    let robot = load_robot("puma560").unwrap();
    let path = std::env::temp_dir().join(format!("rpl-bench-servo-{}.csv", std::process::id()));
    let run = || {
        let (mut engine, _) = load(
            &source,
            "tower.rpl",
            robot.clone(),
            EngineOptions::default(),
        )
        .unwrap();
        engine.controller_mut().set_servo(ServoMode::Pid).unwrap();
        let file = std::fs::File::create(&path).unwrap();
        let sink = TraceFile::with_servo_columns(file, robot.dof()).unwrap();
        engine.controller_mut().set_trace_sink(Box::new(sink));
        engine.start(None, Vec::new()).unwrap();
        let mut host = BufferHost::default();
        let outcome = engine.run_to_end(&mut host, 10_000_000);
        assert!(matches!(outcome, RunOutcome::Finished(_)));
        engine.controller_mut().finish_output().unwrap();
        engine.controller().ticks()
    };
    eprintln!("tower under the PID servo: {} control periods", run());
    c.bench_function("run tower.rpl, PID servo, trace file", |b| b.iter(run));
    let _ = std::fs::remove_file(&path);
}

criterion_group!(benches, servo_period, tower_pid);
criterion_main!(benches);
