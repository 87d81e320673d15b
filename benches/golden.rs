//! Speed of `rpl test` and `rpl plot` on the longest example (tower: 5555 samples of 15
//! columns): parsing a trace, comparing it with the golden one, the whole test (run + compare),
//! and rendering its plot as SVG and PNG. Target: the whole `rpl test programs/` (six examples)
//! under 1 s in release, so the CI runner stays a few seconds in debug. `rpl test programs/`
//! with one test per core against one test at a time (`--jobs 1`): target, on 2 cores, the
//! parallel run in at most 0.6 times the sequential one's wall time.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};

use rpl::golden::{RunOptions, TestCase, TestConfig, Trace, compare_traces, run_test, run_tests};
use rpl::plot::{Plot, PlotData};
use rpl::robot::load_robot;

fn golden(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("programs");
    let text = std::fs::read_to_string(dir.join("tower.golden.csv")).unwrap();
    let events = std::fs::read_to_string(dir.join("tower.golden.jsonl")).unwrap();
    let trace = Trace::parse(&text, "tower").unwrap();
    let config = TestConfig::default();
    c.bench_function("parse tower trace", |b| {
        b.iter(|| Trace::parse(&text, "tower").unwrap())
    });
    c.bench_function("compare tower traces", |b| {
        b.iter(|| assert!(compare_traces(&trace, &trace, &config).passed()))
    });
    let case = TestCase::for_program(&dir.join("tower.rpl"));
    c.bench_function("rpl test tower (run + compare)", |b| {
        b.iter(|| run_test(&case, false))
    });
    let suite = [dir.clone()];
    for (name, jobs) in [
        ("rpl test programs/, one test per core", None),
        ("rpl test programs/, --jobs 1", Some(1)),
    ] {
        let options = RunOptions {
            jobs,
            ..RunOptions::default()
        };
        c.bench_function(name, |b| {
            b.iter(|| {
                let summary = run_tests(&suite, &options).unwrap();
                assert_eq!(summary.failed(), 0);
            })
        });
    }
    let robot = load_robot("puma560").unwrap();
    let plot = Plot::new(
        "tower",
        PlotData::new(&trace, Some(&events)).unwrap(),
        &robot,
    )
    .unwrap();
    c.bench_function("plot tower svg 1600x1100", |b| {
        b.iter(|| plot.to_svg((1600, 1100)).unwrap())
    });
    c.bench_function("plot tower png 1600x1100", |b| {
        b.iter(|| plot.to_png((1600, 1100)).unwrap())
    });
}

criterion_group!(benches, golden);
criterion_main!(benches);
