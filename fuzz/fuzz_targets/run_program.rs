//! Any bytes as a program, run as `rpl run` runs it (`rpl::fuzz_support::run_program`): on the
//! PUMA 560 in the tower cell, under the ideal servo, within 20,000 steps. Nothing panics, every
//! number of the run stays finite, the trace and events are written.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use rpl::cell::Cell;
use rpl::robot::Robot;
use rpl::sim::servo::ServoMode;

fn world() -> &'static (Robot, Cell) {
    static WORLD: OnceLock<(Robot, Cell)> = OnceLock::new();
    WORLD.get_or_init(|| {
        (
            rpl::robot::builtin_robot("puma560").expect("puma560"),
            rpl::cell::builtin_cell("tower").expect("tower"),
        )
    })
}

fuzz_target!(|data: &[u8]| {
    let source = String::from_utf8_lossy(data);
    let (robot, cell) = world();
    rpl::fuzz_support::run_program(&source, robot, cell, ServoMode::Ideal, rpl::fuzz_support::STEPS);
});
