//! The threaded trace sink (`TraceThread`) against the single-threaded one (`TraceFile`), which
//! is the reference: the same bytes for whole programs (ideal and under `--servo pid`) and for
//! direct samples of every length around the batch size, the same error at the same sample for
//! invalid samples (random ones too), and the writer's failures (I/O errors, a panic) reported
//! as errors, never as a panic of the caller.
//!
//! Fixed seed (rand_chacha); `RPL_PROPTEST_CASES` scales the number of random cases.

use std::io::Write;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use rpl::geometry::{Pose, trans};
use rpl::interp::{BufferHost, EngineOptions, RunOutcome, load};
use rpl::robot::load_robot;
use rpl::sim::{
    BATCH_ROWS, OutputError, ServoColumns, ServoMode, SharedBuffer, SyncBuffer, TraceFile,
    TraceSample, TraceSink, TraceThread, TraceWriter,
};

fn cases(default: usize) -> usize {
    std::env::var("RPL_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Runs `programs/<name>.rpl` on the PUMA 560 in the tower cell, its trace into `sink`; the
/// controller's output result.
fn run_program(name: &str, servo: ServoMode, sink: Box<dyn TraceSink>) {
    let path = format!("{}/programs/{name}.rpl", env!("CARGO_MANIFEST_DIR"));
    let source = std::fs::read_to_string(&path).unwrap();
    let robot = load_robot("puma560").unwrap();
    let (mut engine, _) = load(&source, name, robot, EngineOptions::default()).unwrap();
    let controller = engine.controller_mut();
    controller.set_cell(rpl::cell::builtin_cell("tower").unwrap());
    controller.set_servo(servo).unwrap();
    controller.set_trace_sink(sink);
    engine.start(None, Vec::new()).unwrap();
    let outcome = engine.run_to_end(&mut BufferHost::default(), 10_000_000);
    assert!(matches!(outcome, RunOutcome::Finished(_)), "{name}");
    engine.controller_mut().finish_output().unwrap();
}

fn single_threaded(name: &str, servo: ServoMode) -> Vec<u8> {
    let buffer = SharedBuffer::default();
    let sink = match servo {
        ServoMode::Ideal => TraceFile::new(buffer.clone(), 6),
        ServoMode::Pid => TraceFile::with_servo_columns(buffer.clone(), 6),
    };
    run_program(name, servo, Box::new(sink.unwrap()));
    buffer.bytes()
}

fn threaded(name: &str, servo: ServoMode) -> Vec<u8> {
    let buffer = SyncBuffer::default();
    let sink = TraceThread::spawn(buffer.clone(), 6, servo == ServoMode::Pid).unwrap();
    run_program(name, servo, Box::new(sink));
    buffer.bytes()
}

fn row_count(bytes: &[u8]) -> usize {
    bytes.iter().filter(|&&b| b == b'\n').count() - 1
}

/// The tower program (thousands of rows: many batches) gives the same bytes threaded, and two
/// threaded runs give the same bytes.
#[test]
fn tower_trace_is_the_single_threaded_trace() {
    let reference = single_threaded("tower", ServoMode::Ideal);
    let first = threaded("tower", ServoMode::Ideal);
    let second = threaded("tower", ServoMode::Ideal);
    assert!(
        row_count(&reference) > 4 * BATCH_ROWS,
        "{} rows",
        row_count(&reference)
    );
    assert!(
        first == reference,
        "threaded trace differs from TraceFile's"
    );
    assert!(second == first, "two threaded runs differ");
}

/// Under `--servo pid` the rows carry m1..m6 and e1..e6; same bytes.
#[test]
fn servo_trace_is_the_single_threaded_trace() {
    let reference = single_threaded("io", ServoMode::Pid);
    let header = reference.split(|&b| b == b'\n').next().unwrap();
    assert!(header.ends_with(b",line,m1,m2,m3,m4,m5,m6,e1,e2,e3,e4,e5,e6"));
    assert!(threaded("io", ServoMode::Pid) == reference);
}

/// A random but plausible sample: joints and pose in their usual ranges, some values repeated
/// from row to row (the writer's memo) and angles near ±180.
struct Row {
    t: f64,
    joints: Vec<f64>,
    tool: Pose,
    hand: f64,
    line: u32,
    measured: Vec<f64>,
    error: Vec<f64>,
}

impl Row {
    fn random(rng: &mut ChaCha8Rng, k: usize, joints: usize) -> Row {
        let value = |rng: &mut ChaCha8Rng, range: f64| {
            if rng.random_bool(0.3) {
                // Repeats across rows.
                10.0
            } else {
                rng.random_range(-range..range)
            }
        };
        let q: Vec<f64> = (0..joints).map(|_| value(rng, 180.0)).collect();
        let position = [value(rng, 900.0), value(rng, 900.0), value(rng, 900.0)];
        let near_180 = 180.0 - 1e-7 * f64::from(rng.random_range(0..3));
        let yaw = if rng.random_bool(0.2) {
            -near_180
        } else {
            value(rng, 180.0)
        };
        let tool = trans(
            position[0],
            position[1],
            position[2],
            yaw,
            value(rng, 90.0),
            value(rng, 180.0),
        );
        let hand = value(rng, 50.0);
        let measured: Vec<f64> = q.iter().map(|x| x + value(rng, 0.01)).collect();
        let error: Vec<f64> = q.iter().zip(&measured).map(|(a, b)| a - b).collect();
        Row {
            t: k as f64 * 0.004,
            joints: q,
            tool,
            hand,
            line: rng.random_range(0..200),
            measured,
            error,
        }
    }

    fn sample(&self) -> TraceSample<'_> {
        TraceSample {
            t: self.t,
            joints: &self.joints,
            tool: &self.tool,
            hand: self.hand,
            line: self.line,
            servo: Some(ServoColumns {
                measured: &self.measured,
                error: &self.error,
            }),
        }
    }
}

/// Feeds `rows` to a `TraceFile` and to a `TraceThread`; each sample's result must agree
/// (compared by their Debug text: variant, field and value). Returns both traces.
fn feed_both(rows: &[Row], joints: usize, servo_columns: bool) -> (Vec<u8>, Vec<u8>) {
    let reference = SharedBuffer::default();
    let mut file = if servo_columns {
        TraceFile::with_servo_columns(reference.clone(), joints).unwrap()
    } else {
        TraceFile::new(reference.clone(), joints).unwrap()
    };
    let buffer = SyncBuffer::default();
    let mut thread = TraceThread::spawn(buffer.clone(), joints, servo_columns).unwrap();
    for (k, row) in rows.iter().enumerate() {
        let sample = row.sample();
        let expected = file.sample(&sample).map_err(|e| format!("{e:?}"));
        let found = thread.sample(&sample).map_err(|e| format!("{e:?}"));
        assert_eq!(found, expected, "sample {k}");
    }
    file.finish().unwrap();
    thread.finish().unwrap();
    (reference.bytes(), buffer.bytes())
}

/// Runs shorter than one batch, of exactly one and several batches, and one row either side.
#[test]
fn batch_boundaries_give_the_same_bytes() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x7468_7264);
    let lengths = [
        0,
        1,
        BATCH_ROWS - 1,
        BATCH_ROWS,
        BATCH_ROWS + 1,
        3 * BATCH_ROWS,
        3 * BATCH_ROWS + 7,
    ];
    for joints in [4, 6] {
        for servo_columns in [false, true] {
            for &len in &lengths {
                let rows: Vec<Row> = (0..len).map(|k| Row::random(&mut rng, k, joints)).collect();
                let (reference, threaded) = feed_both(&rows, joints, servo_columns);
                assert_eq!(row_count(&reference), len, "{joints} joints, {len} rows");
                assert!(
                    threaded == reference,
                    "{joints} joints, servo {servo_columns}, {len} rows"
                );
            }
        }
    }
}

/// Pauses longer than the worker polls (so that it goes to sleep on the channel and is woken
/// by the next batch), between rows and between batches, lose and reorder nothing.
#[test]
fn pauses_that_put_the_worker_to_sleep_lose_nothing() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x736c_6570);
    let rows: Vec<Row> = (0..3 * BATCH_ROWS + 5)
        .map(|k| Row::random(&mut rng, k, 6))
        .collect();
    let reference = SharedBuffer::default();
    let mut file = TraceFile::new(reference.clone(), 6).unwrap();
    let buffer = SyncBuffer::default();
    let mut thread = TraceThread::spawn(buffer.clone(), 6, false).unwrap();
    for (k, row) in rows.iter().enumerate() {
        let sample = TraceSample {
            servo: None,
            ..row.sample()
        };
        file.sample(&sample).unwrap();
        thread.sample(&sample).unwrap();
        // After the first batch is sent, in the middle of the second, and after the third.
        if [BATCH_ROWS, BATCH_ROWS + BATCH_ROWS / 2, 3 * BATCH_ROWS].contains(&(k + 1)) {
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
    }
    file.finish().unwrap();
    thread.finish().unwrap();
    assert_eq!(row_count(&reference.bytes()), rows.len());
    assert!(buffer.bytes() == reference.bytes());
}

/// A NaN second joint is refused at that sample with field `j2`; every other row, before it
/// (in earlier batches) and after it, is written.
#[test]
fn nan_joint_is_refused_at_its_sample() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x6e61_6e32);
    let bad = BATCH_ROWS + 17;
    let mut rows: Vec<Row> = (0..2 * BATCH_ROWS)
        .map(|k| Row::random(&mut rng, k, 6))
        .collect();
    rows[bad].joints[1] = f64::NAN;
    let buffer = SyncBuffer::default();
    let mut sink = TraceThread::spawn(buffer.clone(), 6, false).unwrap();
    for (k, row) in rows.iter().enumerate() {
        let result = sink.sample(&row.sample());
        if k == bad {
            match result {
                Err(OutputError::NotFinite { what, field, value }) => {
                    assert_eq!((what, field.as_str()), ("trace", "j2"));
                    assert!(value.is_nan());
                }
                other => panic!("sample {k}: {other:?}"),
            }
        } else {
            assert!(result.is_ok(), "sample {k}: {result:?}");
        }
    }
    sink.finish().unwrap();
    let bytes = buffer.bytes();
    assert_eq!(row_count(&bytes), rows.len() - 1);
    // Row k of the trace has t = k·0.004 (k < bad) or (k + 1)·0.004 after the gap.
    let times: Vec<String> = String::from_utf8(bytes)
        .unwrap()
        .lines()
        .skip(1)
        .map(|line| line.split(',').next().unwrap().to_string())
        .collect();
    assert_eq!(times[bad - 1], format!("{:.6}", (bad - 1) as f64 * 0.004));
    assert_eq!(times[bad], format!("{:.6}", (bad + 1) as f64 * 0.004));
    let (reference, threaded) = feed_both(&rows, 6, false);
    assert!(threaded == reference);
}

#[test]
fn wrong_joint_count_is_refused() {
    let mut sink = TraceThread::spawn(SyncBuffer::default(), 6, false).unwrap();
    let tool = trans(0.0, 0.0, 500.0, 0.0, 180.0, 0.0);
    let sample = TraceSample {
        t: 0.0,
        joints: &[0.0; 5],
        tool: &tool,
        hand: 0.0,
        line: 0,
        servo: None,
    };
    assert!(matches!(
        sink.sample(&sample),
        Err(OutputError::JointCount {
            expected: 6,
            found: 5
        })
    ));
    sink.finish().unwrap();
}

/// Random invalid samples (a non-finite number in any column, a rotation that is not finite
/// or is huge, missing or short servo columns, a wrong joint count), mixed with valid ones:
/// the threaded sink refuses each with the writer's own error and writes the same bytes.
#[test]
fn invalid_samples_are_refused_as_the_writer_refuses_them() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x6261_6473);
    let joints = 6;
    for servo_columns in [false, true] {
        let mut rows = Vec::new();
        for k in 0..cases(3 * BATCH_ROWS) {
            let mut row = Row::random(&mut rng, k, joints);
            if rng.random_bool(0.3) {
                let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][rng.random_range(0..3)];
                match rng.random_range(0..10) {
                    0 => row.t = bad,
                    1 => row.joints[rng.random_range(0..joints)] = bad,
                    2 => {
                        let mut v = row.tool.translation.vector;
                        v[rng.random_range(0..3)] = bad;
                        row.tool.translation.vector = v;
                    }
                    3 => {
                        let mut q = row.tool.rotation.into_inner();
                        q.coords[rng.random_range(0..4)] = bad;
                        row.tool.rotation = nalgebra::UnitQuaternion::new_unchecked(q);
                    }
                    4 => {
                        // Finite but huge: the rotation matrix overflows.
                        let mut q = row.tool.rotation.into_inner();
                        q.coords *= 1e200;
                        row.tool.rotation = nalgebra::UnitQuaternion::new_unchecked(q);
                    }
                    5 => row.hand = bad,
                    6 => row.measured[rng.random_range(0..joints)] = bad,
                    7 => row.error[rng.random_range(0..joints)] = bad,
                    8 => {
                        if rng.random_bool(0.5) {
                            row.measured.pop();
                        } else {
                            row.error.push(0.0);
                        }
                    }
                    _ => row.joints.push(0.0),
                }
            }
            rows.push(row);
        }
        let (reference, threaded) = feed_both(&rows, joints, servo_columns);
        assert!(threaded == reference, "servo columns {servo_columns}");
    }
}

/// A sample without servo columns in a trace that has them, and measured and error columns
/// of different lengths, are `JointCount` (the writer's rule, which the thread follows).
#[test]
fn servo_columns_must_match_the_joints() {
    let tool = trans(0.0, 0.0, 500.0, 0.0, 180.0, 0.0);
    let joints = [0.0; 6];
    let measured = [0.0; 7];
    let error = [0.0; 6];
    for (servo, found) in [
        (None, 0),
        (
            Some(ServoColumns {
                measured: &measured,
                error: &error,
            }),
            7,
        ),
        (
            Some(ServoColumns {
                measured: &error,
                error: &measured,
            }),
            7,
        ),
        (
            Some(ServoColumns {
                measured: &error,
                error: &error[..3],
            }),
            3,
        ),
    ] {
        let sample = TraceSample {
            t: 0.0,
            joints: &joints,
            tool: &tool,
            hand: 0.0,
            line: 0,
            servo,
        };
        let mut writer = TraceWriter::with_servo_columns(Vec::new(), 6).unwrap();
        let mut thread = TraceThread::spawn(SyncBuffer::default(), 6, true).unwrap();
        for result in [writer.write(&sample), thread.sample(&sample)] {
            assert!(
                matches!(result, Err(OutputError::JointCount { expected: 6, found: f }) if f == found),
                "{result:?}"
            );
        }
        // Nothing but the header was written.
        assert_eq!(row_count(&writer.finish().unwrap()), 0);
    }
}

/// Accepts `ok_bytes` bytes, then fails every write.
struct FailingWriter {
    ok_bytes: usize,
}

impl Write for FailingWriter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.ok_bytes == 0 {
            return Err(std::io::Error::other("disk full (test)"));
        }
        let n = buf.len().min(self.ok_bytes);
        self.ok_bytes -= n;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

fn assert_io(result: Result<(), OutputError>) {
    match result {
        Err(OutputError::Io {
            what: "trace",
            source,
        }) => {
            assert_eq!(source.to_string(), "disk full (test)");
        }
        other => panic!("expected the writer's I/O error: {other:?}"),
    }
}

/// A writer that fails while the run goes on: a later `sample` reports the error (once), and
/// `finish` reports it too.
#[test]
fn writer_error_reaches_sample_and_finish() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x696f_6572);
    let mut sink = TraceThread::spawn(FailingWriter { ok_bytes: 1000 }, 6, false).unwrap();
    let mut errors = Vec::new();
    // 40 batches, about 6 MB of text: the writer (64 KiB chunks) fails at its first chunk, and
    // the worker's failure is seen while the caller still sends batches.
    for k in 0..40 * BATCH_ROWS {
        let row = Row::random(&mut rng, k, 6);
        if let Err(err) = sink.sample(&row.sample()) {
            errors.push((k, err));
        }
    }
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert_io(Err(errors.pop().unwrap().1));
    assert_io(sink.finish());
}

/// A writer that fails only at the end (the rows fit its buffer): `finish` reports it.
#[test]
fn writer_error_at_the_end_reaches_finish() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x656e_6465);
    let mut sink = TraceThread::spawn(FailingWriter { ok_bytes: 0 }, 6, false).unwrap();
    for k in 0..10 {
        let row = Row::random(&mut rng, k, 6);
        sink.sample(&row.sample()).unwrap();
    }
    assert_io(sink.finish());
}

/// A writer whose first write panics: the worker's panic comes back as `WriterThread`, the
/// caller does not panic. (Later writes succeed: the trace writer's `Drop` writes again while
/// the worker unwinds, and a second panic then would abort the process.)
struct PanickingWriter {
    panicked: bool,
}

impl Write for PanickingWriter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if !self.panicked {
            self.panicked = true;
            panic!("the test's writer panics");
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn writer_panic_is_an_error() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x7061_6e69);
    let mut sink = TraceThread::spawn(PanickingWriter { panicked: false }, 6, false).unwrap();
    let mut errors = Vec::new();
    for k in 0..40 * BATCH_ROWS {
        let row = Row::random(&mut rng, k, 6);
        if let Err(err) = sink.sample(&row.sample()) {
            errors.push(err);
        }
    }
    assert_eq!(errors.len(), 1, "{errors:?}");
    let finished = sink.finish();
    for err in [errors.pop().unwrap(), finished.unwrap_err()] {
        match err {
            OutputError::WriterThread { what, message } => {
                assert_eq!(what, "trace");
                assert!(message.contains("the test's writer panics"), "{message}");
            }
            other => panic!("{other:?}"),
        }
    }
}

/// The writer comes back after the run, and a sink dropped without `finish` still writes
/// every row.
#[test]
fn writer_comes_back_and_drop_writes_everything() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x6472_6f70);
    let rows: Vec<Row> = (0..BATCH_ROWS + 5)
        .map(|k| Row::random(&mut rng, k, 6))
        .collect();
    let (reference, _) = feed_both(&rows, 6, false);

    let mut sink = TraceThread::spawn(Vec::new(), 6, false).unwrap();
    for row in &rows {
        sink.sample(&row.sample()).unwrap();
    }
    assert!(sink.finish_into_inner().unwrap() == reference);

    let mut sink = TraceThread::spawn(Vec::new(), 6, false).unwrap();
    for row in &rows {
        sink.sample(&row.sample()).unwrap();
    }
    sink.finish().unwrap();
    assert!(sink.finish_into_inner().unwrap() == reference);

    let buffer = SyncBuffer::default();
    let mut sink = TraceThread::spawn(buffer.clone(), 6, false).unwrap();
    for row in &rows {
        sink.sample(&row.sample()).unwrap();
    }
    drop(sink);
    assert!(buffer.bytes() == reference);
}
