//! Cost of one control period of the cell's world (`World::step`) in the tower cell: far from
//! everything (the common case, a cheap bounding-box test per object), with the palm pressing
//! on a block, and carrying a block pressed onto another. The world's share of the tick budget
//! of the 5,000× real-time target (4 ms / 5000 = 800 ns per period) must stay small.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

use rpl::cell::builtin_cell;
use rpl::cell::world::{GripperGeometry, World};
use rpl::geometry::trans;

fn world_step(c: &mut Criterion) {
    let cell = builtin_cell("tower").unwrap();
    let far = trans(450.0, -300.0, 500.0, 0.0, 180.0, 0.0);
    let mut world = World::new(&cell, GripperGeometry::default());
    c.bench_function("world step, far from everything", |b| {
        b.iter(|| world.step(black_box(&far), 80.0))
    });
    // The palm 0.2 mm into B's top (B's centre at 275, top at 300).
    let pressing = trans(550.0, 150.0, 274.8, 0.0, 180.0, 0.0);
    let mut world = World::new(&cell, GripperGeometry::default());
    c.bench_function("world step, palm on a block", |b| {
        b.iter(|| world.step(black_box(&pressing), 80.0))
    });
    // Carrying B, its bottom 0.2 mm into C's top (C's top at 250).
    let mut world = World::new(&cell, GripperGeometry::default());
    world
        .try_grip(&trans(550.0, 150.0, 275.0, 0.0, 180.0, 0.0), 50.2, 49.8)
        .expect("B is between the jaws");
    let placing = trans(550.0, -150.0, 274.8, 0.0, 180.0, 0.0);
    c.bench_function("world step, carrying a block onto another", |b| {
        b.iter(|| world.step(black_box(&placing), 50.0))
    });
}

criterion_group!(benches, world_step);
criterion_main!(benches);
