//! Any bytes as a cell file (`rpl::fuzz_support::cell_file`): it loads or is refused with a
//! diagnostic; a cell that loads runs a pick-and-place program on the PUMA 560 within 5,000
//! steps.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    rpl::fuzz_support::cell_file(&text, 5_000);
});
