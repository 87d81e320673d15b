//! The teach pendant's two speed targets (issue 15):
//!
//! - one frame's render for the PUMA in the tower cell ≤ 2 ms: the whole screen (both canvases,
//!   the panels) drawn into a ratatui `TestBackend` of 120 × 40 and of 200 × 60 cells, as the
//!   terminal front-end draws it every 33 ms while anything moves;
//! - a jog key to the first moved sample ≤ one frame (33 ms): from the key's action reaching
//!   the state machine (planning the jog: contact probe, planner, shortening) to the first
//!   control period in which the joints have moved, for a continuous WORLD jog, a continuous
//!   JOINT jog and a WORLD step jog onto a block (contact probe) in the tower cell.

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

use rpl::cell::builtin_cell;
use rpl::pendant::screen::{Ui, draw};
use rpl::pendant::script::{apply, parse_line};
use rpl::pendant::{Action, Axis, JogBy, Pendant, PendantOptions};
use rpl::robot::builtin_robot;

/// The PUMA in the tower cell after teaching three points, jaws open, in WORLD mode.
fn taught() -> Pendant {
    let mut p = Pendant::new(
        builtin_robot("puma560").unwrap(),
        builtin_cell("tower").unwrap(),
        PendantOptions::default(),
        None,
    )
    .unwrap();
    let script = "enable on\nspeed 100\nmode free\nfree j2 45\nfree j3 -135\nfree j5 45\n\
                  mode joint\nrecord\nmode world\njog +z 50\nrecord\njog -x 100\nrecord\n";
    for line in script.lines() {
        if let Some(command) = parse_line(line).unwrap() {
            apply(&mut p, &command);
        }
    }
    p
}

fn render(c: &mut Criterion) {
    // Two states of the arm 5 mm apart: alternating them, every frame redraws the canvases as
    // while the arm moves (the panels' numbers change too).
    let a = taught();
    let mut b = taught();
    for line in ["jog +x 5", "jog j6 5"] {
        apply(&mut b, &parse_line(line).unwrap().unwrap());
    }
    for (width, height) in [(120u16, 40u16), (200, 60)] {
        let mut ui = Ui::new(&a);
        let mut terminal = Terminal::new(TestBackend::new(width, height)).unwrap();
        let mut flip = false;
        let name = format!("pendant frame, puma in tower, {width}x{height}");
        c.bench_function(&name, |bench| {
            bench.iter(|| {
                flip = !flip;
                let p = if flip { &a } else { &b };
                terminal
                    .draw(|frame| draw(frame, black_box(p), &mut ui))
                    .unwrap();
            })
        });
        // The CPU time of this thread per frame, which a loaded machine does not inflate as it
        // does the wall time (Linux only).
        if let Some(before) = thread_cpu_s() {
            const FRAMES: usize = 400;
            for i in 0..FRAMES {
                let p = if i % 2 == 0 { &a } else { &b };
                terminal.draw(|frame| draw(frame, p, &mut ui)).unwrap();
            }
            if let Some(after) = thread_cpu_s() {
                println!(
                    "{name}: {:.3} ms CPU per frame (mean of {FRAMES})",
                    (after - before) / FRAMES as f64 * 1e3
                );
            }
        }
    }
}

/// CPU time of the calling thread so far, s (its schedstat, ns). Linux only; `None` elsewhere.
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 / 1e9)
}

/// Periods until the joints have moved after `action`.
fn first_moved_sample(p: &mut Pendant, action: Action) -> usize {
    let before = p.controller().joints().to_vec();
    p.act(action);
    let dt = p.controller().dt();
    for period in 1..=100 {
        p.advance(dt);
        if p.controller().joints() != before.as_slice() {
            return period;
        }
    }
    panic!("the jog did not move");
}

fn jog_latency(c: &mut Criterion) {
    let cases = [
        (
            "world +x, continuous",
            "",
            Action::Jog {
                axis: Axis::X,
                positive: true,
                by: JogBy::Hold,
            },
        ),
        (
            "joint 1, continuous",
            "mode joint",
            Action::Jog {
                axis: Axis::Joint(0),
                positive: true,
                by: JogBy::Hold,
            },
        ),
        (
            "world -z 800 mm onto the table (contact probe)",
            "jog +x 200",
            Action::Jog {
                axis: Axis::Z,
                positive: false,
                by: JogBy::Distance(800.0),
            },
        ),
    ];
    for (name, setup, action) in cases {
        let mut base = taught();
        for line in setup.lines() {
            if let Some(command) = parse_line(line).unwrap() {
                apply(&mut base, &command);
            }
        }
        // A pendant per iteration, at the same state (the setup is not timed).
        let script = format!(
            "enable on\nspeed 100\nmode free\nfree j2 45\nfree j3 -135\nfree j5 45\nmode joint\nrecord\nmode world\njog +z 50\nrecord\njog -x 100\nrecord\n{setup}\n"
        );
        let fresh = || {
            let mut p = Pendant::new(
                builtin_robot("puma560").unwrap(),
                builtin_cell("tower").unwrap(),
                PendantOptions::default(),
                None,
            )
            .unwrap();
            for line in script.lines() {
                if let Some(command) = parse_line(line).unwrap() {
                    apply(&mut p, &command);
                }
            }
            p
        };
        assert_eq!(first_moved_sample(&mut base, action.clone()), 1);
        c.bench_function(
            &format!("pendant jog key to first moved sample, {name}"),
            |b| {
                b.iter_batched(
                    fresh,
                    |mut p| black_box(first_moved_sample(&mut p, action.clone())),
                    BatchSize::PerIteration,
                )
            },
        );
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = render, jog_latency
}
criterion_main!(benches);
