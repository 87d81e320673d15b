//! Speed of the interpreter and the simulated controller: the tower program (programs/tower.rpl
//! in the tower cell, 20.7 s of simulated time, 5173 control periods) run to the end with its
//! trace written to a file. Target: at least 5,000 times faster than real time, i.e. one run in
//! under 4.1 ms.

use criterion::{Criterion, criterion_group, criterion_main};

use rpl::interp::{BufferHost, EngineOptions, RunOutcome, load};
use rpl::robot::load_robot;
use rpl::sim::TraceFile;

fn tower(c: &mut Criterion) {
    let source =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/programs/tower.rpl"))
            .expect("programs/tower.rpl");
    let robot = load_robot("puma560").unwrap();
    let path = std::env::temp_dir().join(format!("rpl-bench-tower-{}.csv", std::process::id()));
    let run = || {
        let (mut engine, _) = load(
            &source,
            "tower.rpl",
            robot.clone(),
            EngineOptions::default(),
        )
        .unwrap();
        // The default cell: tower.rpl picks and places its blocks.
        engine
            .controller_mut()
            .set_cell(rpl::cell::builtin_cell("tower").unwrap());
        let file = std::fs::File::create(&path).unwrap();
        let sink = TraceFile::new(file, robot.dof()).unwrap();
        engine.controller_mut().set_trace_sink(Box::new(sink));
        engine.start(None, Vec::new()).unwrap();
        let mut host = BufferHost::default();
        let outcome = engine.run_to_end(&mut host, 10_000_000);
        assert!(matches!(outcome, RunOutcome::Finished(_)));
        engine.controller_mut().finish_output().unwrap();
        engine.controller().time()
    };
    let simulated = run();
    eprintln!("tower: {simulated:.3} s simulated per run");
    // CPU time per run besides criterion's wall time: on a shared machine the wall time
    // includes waiting for a core. Linux only (the thread's schedstat); skipped elsewhere.
    if let Some(before) = cpu_ns() {
        const RUNS: u32 = 200;
        for _ in 0..RUNS {
            run();
        }
        if let Some(after) = cpu_ns() {
            let per_run = (after - before) as f64 / f64::from(RUNS) / 1e6;
            eprintln!(
                "tower: {per_run:.3} ms CPU per run ({RUNS} runs), {:.0}x real time",
                simulated / (per_run / 1e3)
            );
        }
    }
    c.bench_function("run tower.rpl with trace file", |b| b.iter(run));
    let _ = std::fs::remove_file(&path);
}

/// CPU time of this thread so far, ns.
fn cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

criterion_group!(benches, tower);
criterion_main!(benches);
