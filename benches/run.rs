//! Speed of the interpreter and the simulated controller: the tower program (programs/tower.rpl
//! in the tower cell, 20.7 s of simulated time, 5173 control periods) run to the end with its
//! trace written to a file by a worker thread (`TraceThread`, as `rpl run --trace` does).
//! Target: at least 5,000 times faster than real time in wall-clock time, i.e. one run in under
//! 4.1 ms wall, on a machine with a free second core for the trace's thread (on a loaded
//! machine the wall time includes waiting for a core). A run is: loading the program and the
//! cell, creating the trace file, running to the end, and writing and closing the whole trace;
//! the removal of the previous run's file before it is not counted (its median is printed).
//!
//! Besides criterion's wall time per run it prints, from 21 rounds of 10 runs with the two
//! sinks alternating, the median and the best round's wall time per run with the real-time
//! factor, the process's CPU time per run over all threads (the trace worker's too:
//! the work done, whichever core did it) and the run loop's thread's own CPU time (the wall
//! time with a free core for the worker); CPU times on Linux only, skipped elsewhere. A second
//! criterion benchmark runs the same with the single-threaded `TraceFile`, for comparison under
//! the same load.

use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};

use rpl::interp::{BufferHost, EngineOptions, RunOutcome, load};
use rpl::robot::load_robot;
use rpl::sim::{TraceFile, TraceSink, TraceThread};

fn tower(c: &mut Criterion) {
    let source =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/programs/tower.rpl"))
            .expect("programs/tower.rpl");
    let robot = load_robot("puma560").unwrap();
    let path = std::env::temp_dir().join(format!("rpl-bench-tower-{}.csv", std::process::id()));
    let run_with = |threaded: bool| {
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
        // A new file each run, as one `rpl run --trace` writes it (the caller has removed the
        // last run's, untimed: see `remove_previous`).
        let file = std::fs::File::create_new(&path).unwrap();
        let sink: Box<dyn TraceSink> = if threaded {
            Box::new(TraceThread::spawn(file, robot.dof(), false).unwrap())
        } else {
            Box::new(TraceFile::new(file, robot.dof()).unwrap())
        };
        engine.controller_mut().set_trace_sink(sink);
        engine.start(None, Vec::new()).unwrap();
        let mut host = BufferHost::default();
        let outcome = engine.run_to_end(&mut host, 10_000_000);
        assert!(matches!(outcome, RunOutcome::Finished(_)));
        // Joins the trace's thread: the run's wall time includes writing the whole trace.
        engine.controller_mut().finish_output().unwrap();
        engine.controller().time()
    };
    // Removing the last run's file before each run, outside the timed part: it is the cost of
    // re-running into one path, not of a run (a user's `rpl run --trace` replaces its old file
    // by a rename after an fsync, both of which this benchmark leaves out too). Truncating the
    // file in place instead would make ext4 start writing the old contents back before the
    // truncation (its `auto_da_alloc` heuristic). The removal's own time is printed.
    let remove_previous = || {
        let started = Instant::now();
        let _ = std::fs::remove_file(&path);
        started.elapsed().as_secs_f64()
    };
    // One run's wall time, without the removal before it.
    let timed_run = |threaded: bool| {
        remove_previous();
        let started = Instant::now();
        run_with(threaded);
        started.elapsed().as_secs_f64()
    };
    remove_previous();
    let simulated = run_with(true);
    eprintln!("tower: {simulated:.3} s simulated per run");
    // Rounds of RUNS_PER_ROUND runs, the two sinks alternating, so that both see the same
    // drift of a shared machine's speed; the median round is the figure to quote, the best
    // round what the machine gives when it is quiet.
    const ROUNDS: usize = 21;
    const RUNS_PER_ROUND: u32 = 10;
    let variants = [(true, "trace thread"), (false, "single-threaded")];
    let mut walls = [Vec::new(), Vec::new()];
    let mut process_cpu = [0.0, 0.0];
    let mut thread_cpu = [0.0, 0.0];
    let mut removals = Vec::new();
    for _ in 0..ROUNDS {
        for (k, &(threaded, _)) in variants.iter().enumerate() {
            let mut wall = 0.0;
            for _ in 0..RUNS_PER_ROUND {
                removals.push(remove_previous());
                // CPU times read around the run alone (the reads themselves are not timed).
                let process_before = process_cpu_s();
                let thread_before = thread_cpu_s();
                let started = Instant::now();
                run_with(threaded);
                wall += started.elapsed().as_secs_f64();
                if let (Some(before), Some(after)) = (process_before, process_cpu_s()) {
                    process_cpu[k] += after - before;
                }
                if let (Some(before), Some(after)) = (thread_before, thread_cpu_s()) {
                    thread_cpu[k] += after - before;
                }
            }
            walls[k].push(wall / f64::from(RUNS_PER_ROUND));
        }
    }
    let runs = (ROUNDS as f64) * f64::from(RUNS_PER_ROUND);
    for (k, &(_, label)) in variants.iter().enumerate() {
        let mut wall = walls[k].clone();
        wall.sort_by(f64::total_cmp);
        let (median, best) = (wall[ROUNDS / 2], wall[0]);
        eprintln!(
            "tower ({label}): {:.3} ms wall per run, median of {ROUNDS} rounds of \
             {RUNS_PER_ROUND} ({:.0}x real time); best round {:.3} ms ({:.0}x)",
            median * 1e3,
            simulated / median,
            best * 1e3,
            simulated / best
        );
        if process_cpu[k] > 0.0 {
            eprintln!(
                "tower ({label}): {:.3} ms CPU per run over all threads (mean)",
                process_cpu[k] / runs * 1e3
            );
        }
        // The run loop's own thread: with a free core for the trace's thread, about the wall
        // time such a machine would see.
        if thread_cpu[k] > 0.0 {
            eprintln!(
                "tower ({label}): {:.3} ms CPU per run on the run loop's thread (mean)",
                thread_cpu[k] / runs * 1e3
            );
        }
    }
    removals.sort_by(f64::total_cmp);
    eprintln!(
        "removing the last run's file before a run (not counted above): median {:.3} ms",
        removals[removals.len() / 2] * 1e3
    );
    let timed = |iterations: u64, threaded: bool| {
        Duration::from_secs_f64((0..iterations).map(|_| timed_run(threaded)).sum::<f64>())
    };
    c.bench_function("run tower.rpl with trace file", |b| {
        b.iter_custom(|iterations| timed(iterations, true))
    });
    c.bench_function("run tower.rpl with trace file, single-threaded", |b| {
        b.iter_custom(|iterations| timed(iterations, false))
    });
    let _ = std::fs::remove_file(&path);
}

/// CPU time (user + system) of this process so far over all its threads, joined ones
/// included, s: fields 14 and 15 of /proc/self/stat, in clock ticks of 1/100 s (USER_HZ,
/// which Linux fixes at 100 on x86 and ARM). Linux only; `None` elsewhere.
fn process_cpu_s() -> Option<f64> {
    const TICKS_PER_S: f64 = 100.0;
    let text = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) is in parentheses and may hold spaces: count after it.
    let after_name = &text[text.rfind(')')? + 1..];
    let mut fields = after_name.split_whitespace().skip(11);
    let user: u64 = fields.next()?.parse().ok()?;
    let system: u64 = fields.next()?.parse().ok()?;
    Some((user + system) as f64 / TICKS_PER_S)
}

/// CPU time of the calling thread so far, s (its schedstat, ns). Linux only; `None` elsewhere.
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 / 1e9)
}

criterion_group!(benches, tower);
criterion_main!(benches);
