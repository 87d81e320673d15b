//! `rpl run --trace` streams the trace and the events into their files: a long run's memory
//! does not grow with its trace. Its own test binary, so that the peak memory of the waited
//! children (`getrusage(RUSAGE_CHILDREN)`) is that of this one run.
#![cfg(target_os = "linux")]

use std::fs;
use std::process::{Command, Stdio};

/// The largest resident set of any child this process has waited for, in bytes.
fn children_peak_memory() -> u64 {
    // SAFETY: getrusage writes the struct it is given and nothing else.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    assert_eq!(
        unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) },
        0
    );
    // Linux reports ru_maxrss in kibibytes.
    u64::try_from(usage.ru_maxrss).unwrap() * 1024
}

#[test]
fn a_long_trace_is_streamed_not_held_in_memory() {
    let dir = std::env::temp_dir().join(format!("rpl-trace-memory-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    let program = dir.join("wait.rpl");
    // 2,000 s of waiting at 4 ms: 500,000 trace rows (about 72 MB for the PUMA's 6 joints).
    fs::write(
        &program,
        ".PROGRAM main()\n    MOVE #PPOINT(10, 0, 0, 0, 0, 0)\n    DELAY 2000\n.END\n",
    )
    .unwrap();
    let trace = dir.join("wait.csv");
    fs::write(&trace, "the old trace\n").unwrap();
    let events = dir.join("wait.jsonl");
    let out = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(["run", program.to_str().unwrap(), "--cell", "empty"])
        .args(["--trace", trace.to_str().unwrap()])
        .args(["--events", events.to_str().unwrap()])
        .stdin(Stdio::null())
        .output()
        .expect("rpl runs");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let written = fs::read_to_string(&trace).unwrap();
    let rows = written.lines().count() - 1;
    // One row per control period from t = 0 to the end of the delay, inclusive.
    let periods = written
        .lines()
        .last()
        .and_then(|row| row.split(',').next())
        .and_then(|t| t.parse::<f64>().ok())
        .map(|t| (t / 0.004).round() as usize + 1)
        .unwrap();
    assert_eq!(rows, periods);
    assert!(rows > 500_000, "{rows} rows");
    let trace_bytes = fs::metadata(&trace).unwrap().len();
    let peak = children_peak_memory();
    // Held in memory, the trace alone would be its 72 MB (156 MB resident was measured);
    // streamed, the run stays under 20 MB in a debug build.
    assert!(
        peak < trace_bytes / 2,
        "peak memory {peak} B for a trace of {trace_bytes} B"
    );
    // No temporary file is left next to the outputs.
    let left: Vec<_> = fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| name.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    let _ = fs::remove_dir_all(&dir);
}
