//! Speed of `rpl check`. Targets (issue 17): checking the tower program ≤ 20 ms; 1,000 small
//! programs ≤ 10 s on 2 cores.
//!
//! - criterion `check/tower`: what `rpl check programs/tower.rpl` does for the file, in one
//!   thread: parse, static checks, and the dry run in the tower cell (`dryrun::run`: the real
//!   engine, controller and planner, plus the per-period link-collision test, margins and
//!   manipulability, and the slowdown analysis of each straight line).
//! - printed first: 1,000 generated small programs (five motions, a loop, a signal each)
//!   checked the same way in parallel with rayon on all the cores the process may use, median
//!   of 3 rounds; and the `rpl check` binary itself on the same 1,000 programs written to files
//!   (`rpl check DIR/*.rpl`, process start to exit), median of 3.

use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group};
use rayon::prelude::*;

use rpl::cell::load_cell;
use rpl::check::{External, check_module_with};
use rpl::dryrun::{Options, ProgramReport, run};
use rpl::robot::{Robot, load_robot};

fn check_source(source: &str, name: &str, robot: &Robot, cell: &rpl::cell::Cell) -> ProgramReport {
    let parse = rpl::parser::parse(source);
    assert!(!parse.has_errors(), "{name}: {:?}", parse.diagnostics);
    let checks = check_module_with(&parse.module, &External::default());
    assert!(checks.is_empty(), "{name}: {checks:?}");
    run(
        &parse.module,
        source,
        name,
        robot,
        cell,
        &Options::default(),
    )
}

/// Small program number `i`: five motions (joint, straight and back) at a place and speed that
/// vary with `i`, a signal, a delay, a loop and a TYPE, in the empty cell.
fn small_program(i: usize) -> String {
    let x = 400 + (i * 7) % 200;
    let y = -300 + (i as i64 * 13) % 200;
    let speed = 30 + (i * 11) % 70;
    format!(
        ".PROGRAM small{i}()\n\
         \x20   SPEED {speed} ALWAYS\n\
         \x20   SIGNAL 1\n\
         \x20   MOVE TRANS({x}, {y}, 320, 0, 150, 0)\n\
         \x20   MOVES TRANS({x}, {y}, 260, 0, 150, 0)\n\
         \x20   DELAY 0.05\n\
         \x20   n = 0\n\
         \x20   FOR k = 1 TO 5\n\
         \x20       n = n + k\n\
         \x20   END\n\
         \x20   MOVES TRANS({x}, {y}, 320, 0, 150, 0)\n\
         \x20   MOVE TRANS({}, {y}, 320, 0, 150, 0)\n\
         \x20   SIGNAL -1\n\
         \x20   READY\n\
         \x20   TYPE \"done \", n\n\
         .END\n",
        x + 40
    )
}

fn median(mut times: Vec<Duration>) -> Duration {
    times.sort();
    times[times.len() / 2]
}

fn thousand_programs() {
    let robot = load_robot("puma560").unwrap();
    let cell = load_cell("empty").unwrap();
    let sources: Vec<String> = (0..1000).map(small_program).collect();
    let rounds: Vec<Duration> = (0..3)
        .map(|_| {
            let start = Instant::now();
            let errors: usize = sources
                .par_iter()
                .enumerate()
                .map(|(i, s)| check_source(s, &format!("small{i}.rpl"), &robot, &cell).errors())
                .sum();
            assert_eq!(errors, 0, "the small programs run clean");
            start.elapsed()
        })
        .collect();
    println!(
        "check/1000 small programs, library, {} threads: median {:.2} s (rounds {:?})",
        rayon::current_num_threads(),
        median(rounds.clone()).as_secs_f64(),
        rounds
    );
    let dir = std::env::temp_dir().join(format!("rpl-bench-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = Vec::new();
    for (i, source) in sources.iter().enumerate() {
        let path = dir.join(format!("small{i}.rpl"));
        std::fs::write(&path, source).unwrap();
        files.push(path);
    }
    let rounds: Vec<Duration> = (0..3)
        .map(|_| {
            let start = Instant::now();
            let status = std::process::Command::new(env!("CARGO_BIN_EXE_rpl"))
                .arg("check")
                .args(&files)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .status()
                .unwrap();
            let elapsed = start.elapsed();
            assert!(status.success(), "rpl check failed: {status}");
            elapsed
        })
        .collect();
    println!(
        "check/1000 small programs, `rpl check DIR/*.rpl`: median {:.2} s (rounds {:?})",
        median(rounds.clone()).as_secs_f64(),
        rounds
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn tower(c: &mut Criterion) {
    let source =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/programs/tower.rpl"))
            .unwrap();
    let robot = load_robot("puma560").unwrap();
    let cell = load_cell("tower").unwrap();
    let report = check_source(&source, "tower.rpl", &robot, &cell);
    assert_eq!(report.errors(), 0);
    c.bench_function("check/tower", |b| {
        b.iter(|| check_source(&source, "tower.rpl", &robot, &cell))
    });
    // The CPU time of this thread per check, which a loaded machine does not inflate as it
    // does the wall time (Linux only).
    if let Some(before) = thread_cpu_s() {
        const CHECKS: usize = 30;
        for _ in 0..CHECKS {
            std::hint::black_box(check_source(&source, "tower.rpl", &robot, &cell));
        }
        if let Some(after) = thread_cpu_s() {
            println!(
                "check/tower: {:.2} ms CPU per check (mean of {CHECKS})",
                (after - before) / CHECKS as f64 * 1e3
            );
        }
    }
}

/// CPU time of the calling thread so far, s (its schedstat, ns). Linux only; `None` elsewhere.
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 / 1e9)
}

/// One period of the dry run's own link and held-part test (`dryrun::collide::Collider::step`),
/// the arm at the tower program's grasp of B (tool point at B's centre, pointing down): what
/// testing the links would add to every period of `rpl run`.
fn link_test(c: &mut Criterion) {
    use rpl::cell::world::{GripperGeometry, World};
    use rpl::dryrun::collide::{Collider, Context};
    let robot = load_robot("puma560").unwrap();
    let cell = load_cell("tower").unwrap();
    let world = World::new(&cell, GripperGeometry::default());
    let target = rpl::geometry::trans(550.0, 150.0, 275.0, 0.0, 180.0, 0.0);
    let q = rpl::kinematics::solve_near(
        &robot,
        &target,
        &robot.ready,
        &rpl::kinematics::ConfigRequest::default(),
    )
    .unwrap()
    .joints;
    let mut collider = Collider::new(&cell, &GripperGeometry::default());
    let context = Context {
        span: rpl::ast::Span::at(0),
        line: 1,
        motion: 0,
    };
    // Two poses a hair apart, alternating: a test that sees the arm where it was is skipped.
    let mut other = q.clone();
    other[5] += 1e-3;
    let mut flip = false;
    c.bench_function("check/link test, one period", |b| {
        b.iter(|| {
            flip = !flip;
            let pose = if flip { &q } else { &other };
            collider.step(&robot, pose, &world, 0.0, &context)
        })
    });
    assert!(collider.episodes().is_empty());
}

criterion_group!(benches, tower, link_test);

fn main() {
    thousand_programs();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
