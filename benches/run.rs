//! Speed of the interpreter and the simulated controller, with the trace written as
//! `rpl run --trace` writes it (one thread, `TraceFile`).
//!
//! - `run tower.rpl with trace file`: programs/tower.rpl in its cell (20.7 s of simulated time,
//!   5174 control periods) run to the end in-process: loading the program and the cell,
//!   creating the trace file, running, writing and closing the trace. Target: at least 5,000
//!   times faster than real time, i.e. under 4.1 ms per run. The removal of the previous run's
//!   file before it is not counted.
//! - `rpl run --trace, long program (process)`: the whole `rpl run FILE --trace T.csv` process
//!   (start, load, run, the trace written atomically with its fsync, exit) on a generated long
//!   program: the square of programs/square.rpl driven 20 times round (177.8 s simulated,
//!   100 motions, 44,444 trace rows).
//!
//! Besides criterion's figures it prints the median of 21 rounds of 10 in-process runs with
//! its real-time factor, the figure to quote on a shared machine.

use std::process::Command;
use std::time::{Duration, Instant};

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
        engine
            .controller_mut()
            .set_cell(rpl::cell::builtin_cell("tower").unwrap());
        // A new file each run, as one `rpl run --trace` writes it (the caller has removed the
        // last run's, untimed).
        let file = std::fs::File::create_new(&path).unwrap();
        let sink = TraceFile::new(file, robot.dof()).unwrap();
        engine.controller_mut().set_trace_sink(Box::new(sink));
        engine.start(None, Vec::new()).unwrap();
        let mut host = BufferHost::default();
        let outcome = engine.run_to_end(&mut host, 10_000_000);
        assert!(matches!(outcome, RunOutcome::Finished(_)));
        engine.controller_mut().finish_output().unwrap();
        engine.controller().time()
    };
    let timed_run = || {
        let _ = std::fs::remove_file(&path);
        let started = Instant::now();
        run();
        started.elapsed().as_secs_f64()
    };
    let _ = std::fs::remove_file(&path);
    let simulated = run();
    const ROUNDS: usize = 21;
    const RUNS_PER_ROUND: u32 = 10;
    let mut rounds: Vec<f64> = (0..ROUNDS)
        .map(|_| (0..RUNS_PER_ROUND).map(|_| timed_run()).sum::<f64>() / f64::from(RUNS_PER_ROUND))
        .collect();
    rounds.sort_by(f64::total_cmp);
    let median = rounds[ROUNDS / 2];
    eprintln!(
        "tower: {:.3} ms wall per run, median of {ROUNDS} rounds of {RUNS_PER_ROUND} \
         ({:.0}x real time, {simulated:.3} s simulated)",
        median * 1e3,
        simulated / median
    );
    c.bench_function("run tower.rpl with trace file", |b| {
        b.iter_custom(|iterations| {
            Duration::from_secs_f64((0..iterations).map(|_| timed_run()).sum::<f64>())
        })
    });
    let _ = std::fs::remove_file(&path);
}

/// programs/square.rpl's square, driven `laps` times round.
fn long_program(laps: u32) -> String {
    let square =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/programs/square.rpl"))
            .expect("programs/square.rpl");
    let body: Vec<&str> = square
        .lines()
        .skip_while(|line| !line.starts_with(".PROGRAM"))
        .skip(1)
        .take_while(|line| !line.starts_with(".END"))
        .filter(|line| !line.trim_start().starts_with(';') && !line.trim().is_empty())
        .collect();
    // Declarations first, then the statements inside the loop.
    let (declarations, statements): (Vec<&str>, Vec<&str>) = body
        .into_iter()
        .partition(|line| line.trim_start().starts_with("AUTO"));
    let mut text = String::from(".PROGRAM long()\n    AUTO REAL lap\n");
    for line in &declarations {
        text.push_str(&format!("{line}\n"));
    }
    text.push_str(&format!("    FOR lap = 1 TO {laps}\n"));
    for line in &statements {
        text.push_str(&format!("    {line}\n"));
    }
    text.push_str("    END\n.END\n");
    text
}

fn process(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("rpl-bench-process-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let program = dir.join("long.rpl");
    std::fs::write(&program, long_program(20)).unwrap();
    let trace = dir.join("long.csv");
    let run = || {
        let status = Command::new(env!("CARGO_BIN_EXE_rpl"))
            .arg("run")
            .arg(&program)
            .arg("--trace")
            .arg(&trace)
            .stdout(std::process::Stdio::null())
            .status()
            .unwrap();
        assert!(status.success());
    };
    run();
    let rows = std::fs::read_to_string(&trace).unwrap().lines().count() - 1;
    eprintln!("long program: {rows} trace rows");
    let mut group = c.benchmark_group("process");
    group.sample_size(20);
    group.bench_function("rpl run --trace, long program (process)", |b| b.iter(run));
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, tower, process);
criterion_main!(benches);
