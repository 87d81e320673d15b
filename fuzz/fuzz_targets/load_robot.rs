//! Any bytes as a robot file (`rpl::fuzz_support::robot_file`): it loads with every number in
//! its documented range, or is refused with a diagnostic; a robot that loads runs a program of
//! every kind of motion under the ideal and the PID servo within 5,000 steps.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    rpl::fuzz_support::robot_file(&text, 5_000);
});
