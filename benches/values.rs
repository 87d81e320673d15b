//! Speed of the value layer and of the trace/events writers: a run at the default 4 ms period
//! writes 250 trace rows per simulated second, and the interpreter evaluates expressions
//! through `ops` and `call_pure` at every step.

use std::hint::black_box;
use std::io;

use criterion::{Criterion, criterion_group, criterion_main};
use rpl::geometry::trans;
use rpl::interp::Value;
use rpl::interp::functions::{SplitMix64, call_pure};
use rpl::interp::ops::{BinaryOp, binary};
use rpl::sim::events::format_event;
use rpl::sim::{Event, EventKind, TraceSample, TraceWriter};

fn trace_rows(c: &mut Criterion) {
    let tool = trans(480.0, 12.5, 500.0, 10.0, 170.0, -90.0);
    let joints = [10.0, -45.0, 120.0, 0.5, 60.0, -170.0];
    let mut writer = TraceWriter::new(io::sink(), 6).unwrap();
    let mut t = 0.0;
    c.bench_function("trace row (6 joints)", |b| {
        b.iter(|| {
            t += 0.004;
            writer
                .write(black_box(&TraceSample {
                    t,
                    joints: &joints,
                    tool: &tool,
                    hand: 40.0,
                    line: 7,
                    servo: None,
                }))
                .unwrap();
        })
    });
}

fn event_lines(c: &mut Criterion) {
    let event = Event {
        t: 1.25,
        line: 9,
        kind: EventKind::Type {
            text: "part \"A\" placed".into(),
        },
    };
    c.bench_function("event line (type)", |b| {
        b.iter(|| format_event(black_box(&event)).unwrap())
    });
}

fn functions(c: &mut Criterion) {
    let mut rng = SplitMix64::new(1);
    let args: Vec<Value> = [480.0, 0.0, 500.0, 0.0, 180.0, -90.0]
        .into_iter()
        .map(Value::Real)
        .collect();
    c.bench_function("call_pure TRANS", |b| {
        b.iter(|| call_pure(black_box("TRANS"), black_box(&args), &mut rng).unwrap())
    });
    let a = Value::Trans(trans(100.0, 0.0, 0.0, 90.0, 0.0, 0.0));
    let z = Value::Trans(trans(0.0, 0.0, 5.0, 0.0, 0.0, 0.0));
    c.bench_function("compose a:b", |b| {
        b.iter(|| binary(BinaryOp::Compose, black_box(&a), black_box(&z)).unwrap())
    });
    let x = Value::Real(2.5);
    let y = Value::Real(4.0);
    c.bench_function("real a*b", |b| {
        b.iter(|| binary(BinaryOp::Mul, black_box(&x), black_box(&y)).unwrap())
    });
}

criterion_group!(benches, trace_rows, event_lines, functions);
criterion_main!(benches);
