//! A trace sink that formats and writes the CSV on a worker thread, so the control loop goes on
//! while rows are turned into text (on a machine with a free core the run's wall time loses the
//! formatting and the `write` calls).
//!
//! The caller's thread checks each sample exactly as [`TraceWriter::write`] would (joint count,
//! finite numbers, the servo columns), so an invalid sample is refused at that sample with the
//! same error, and copies the row's raw numbers into a batch. Full batches go to the worker over
//! a bounded channel; the worker rebuilds each [`TraceSample`] from the numbers (bit for bit)
//! and hands it to a [`TraceWriter`], so the bytes are those of the single-threaded
//! [`TraceFile`](crate::sim::TraceFile). Emptied batches come back over a second channel: a
//! steady run allocates nothing per row or per batch.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector4};

use crate::geometry::{Pose, to_trans};
use crate::sim::sink::TraceSink;
use crate::sim::trace::check_sample;
use crate::sim::{OutputError, ServoColumns, TraceSample, TraceWriter};

/// Rows per batch sent to the worker: large enough that the channel's cost per batch is
/// negligible per row (the polling worker takes it without a wake-up), small enough (about
/// 30 KiB for six joints) to stay in cache and to leave the worker little to do after the
/// run's last row (tower.rpl's run with a trace file: 256 rows about 0.1–0.25 ms faster than
/// 512 or 1024 in paired rounds on the 2-core VM; 64 and 128 no better).
pub const BATCH_ROWS: usize = 256;

/// Full batches that may wait for the worker before `sample` blocks (back-pressure when the
/// worker cannot keep up, which bounds the memory held: about 0.5 MiB for six joints). 4096
/// rows, 16 s of simulated time at the default period: enough that the run loop does not stop
/// when the worker's core is taken from it for a while (on a shared machine, for a few ms).
const QUEUED_BATCHES: usize = 16;

/// A rotation coordinate at most this large in magnitude (and finite) gives a finite rotation
/// matrix (products of two coordinates ≤ 10³⁰⁰, sums of four of them ≤ 4·10³⁰⁰ < f64::MAX), so
/// finite yaw, pitch and roll: `atan2` of finite or infinite arguments is finite, and
/// `clean_angle` of a finite angle is finite. Beyond it the angles are computed to check them.
const SAFE_ROTATION_COORD: f64 = 1e150;

/// The numbers of up to [`BATCH_ROWS`] rows, one after another, [`Layout::stride`] per row.
#[derive(Debug, Default)]
struct Batch {
    values: Vec<f64>,
    lines: Vec<u32>,
}

/// Where a row's numbers sit in a batch: `t`, the joints, the tool's translation (x, y, z) and
/// rotation quaternion coordinates (i, j, k, w), the hand, then (servo columns only) the
/// measured joints and the errors.
#[derive(Debug, Clone, Copy)]
struct Layout {
    joints: usize,
    servo_columns: bool,
}

impl Layout {
    fn stride(self) -> usize {
        let servo = if self.servo_columns {
            2 * self.joints
        } else {
            0
        };
        1 + self.joints + 3 + 4 + 1 + servo
    }

    fn new_batch(self) -> Batch {
        Batch {
            values: Vec::with_capacity(BATCH_ROWS * self.stride()),
            lines: Vec::with_capacity(BATCH_ROWS),
        }
    }

    /// Refuses `sample` as [`TraceWriter::write`] would, with the same error: by the same
    /// check ([`check_sample`]). Only rows that [`Layout::push_if_valid`] does not take come
    /// here, so the angles are computed in full.
    fn check(self, sample: &TraceSample<'_>) -> Result<(), OutputError> {
        let position = sample.tool.translation.vector;
        let [_, _, _, yaw, pitch, roll] = to_trans(sample.tool);
        let pose = [position.x, position.y, position.z, yaw, pitch, roll];
        check_sample(sample, &pose, self.joints, self.servo_columns).map(|_| ())
    }

    /// Appends a checked sample's numbers to `batch`.
    fn push(self, batch: &mut Batch, sample: &TraceSample<'_>) {
        let values = &mut batch.values;
        values.push(sample.t);
        values.extend_from_slice(sample.joints);
        values.extend_from_slice(sample.tool.translation.vector.as_slice());
        values.extend_from_slice(sample.tool.rotation.coords.as_slice());
        values.push(sample.hand);
        if self.servo_columns
            && let Some(servo) = sample.servo
        {
            values.extend_from_slice(servo.measured);
            values.extend_from_slice(servo.error);
        }
        batch.lines.push(sample.line);
    }

    /// Appends `sample`'s numbers to `batch` if it is valid (the right joint count, every
    /// number finite, a rotation whose angles are finite), in one pass without per-column
    /// branches; false, with `batch` unchanged, when [`Layout::check`] must look closer.
    fn push_if_valid(self, batch: &mut Batch, sample: &TraceSample<'_>) -> bool {
        if sample.joints.len() != self.joints || self.servo_columns {
            return false;
        }
        let position = &sample.tool.translation.vector;
        let coords = &sample.tool.rotation.coords;
        // The row after `t` and the joints, in the batch's order (see `push`).
        let rest = [
            position.x,
            position.y,
            position.z,
            coords.x,
            coords.y,
            coords.z,
            coords.w,
            sample.hand,
        ];
        let finite = (rest.iter().chain(sample.joints))
            .fold(sample.t.is_finite(), |ok, v| ok & v.is_finite());
        let bounded = rest[3..7]
            .iter()
            .fold(true, |ok, c| ok & (c.abs() <= SAFE_ROTATION_COORD));
        if !(finite && bounded) {
            return false;
        }
        let values = &mut batch.values;
        values.push(sample.t);
        values.extend_from_slice(sample.joints);
        values.extend_from_slice(&rest);
        batch.lines.push(sample.line);
        true
    }

    /// Rebuilds the sample of one row (`row` is one stride of a batch) and gives it to `write`.
    fn replay<T>(self, row: &[f64], line: u32, write: impl FnOnce(&TraceSample<'_>) -> T) -> T {
        let n = self.joints;
        let at = 1 + n;
        let tool: Pose = Isometry3::from_parts(
            Translation3::new(row[at], row[at + 1], row[at + 2]),
            // The coordinates as stored: the same bits, so the same yaw, pitch and roll.
            UnitQuaternion::new_unchecked(Quaternion::from_vector(Vector4::new(
                row[at + 3],
                row[at + 4],
                row[at + 5],
                row[at + 6],
            ))),
        );
        let hand = row[at + 7];
        let servo = self.servo_columns.then(|| ServoColumns {
            measured: &row[at + 8..at + 8 + n],
            error: &row[at + 8 + n..at + 8 + 2 * n],
        });
        write(&TraceSample {
            t: row[0],
            joints: &row[1..at],
            tool: &tool,
            hand,
            line,
            servo,
        })
    }
}

/// What the worker tells the caller's thread: that it failed, and its first error.
#[derive(Debug, Default)]
struct WorkerState {
    failed: AtomicBool,
    error: Mutex<Option<OutputError>>,
}

impl WorkerState {
    fn fail(&self, err: OutputError) {
        let mut slot = self.error.lock().unwrap_or_else(|e| e.into_inner());
        slot.get_or_insert(err);
        self.failed.store(true, Ordering::Release);
    }

    fn take_error(&self) -> Option<OutputError> {
        self.error.lock().unwrap_or_else(|e| e.into_inner()).take()
    }

    /// A copy of the worker's error, leaving the original for `finish`.
    fn copy_error(&self) -> Option<OutputError> {
        let slot = self.error.lock().unwrap_or_else(|e| e.into_inner());
        slot.as_ref().map(copy_error)
    }
}

/// `err` again (an `io::Error` is not `Clone`: its kind and message are kept).
fn copy_error(err: &OutputError) -> OutputError {
    match err {
        OutputError::Io { what, source } => OutputError::Io {
            what,
            source: std::io::Error::new(source.kind(), source.to_string()),
        },
        OutputError::JointCount { expected, found } => OutputError::JointCount {
            expected: *expected,
            found: *found,
        },
        OutputError::NotFinite { what, field, value } => OutputError::NotFinite {
            what,
            field: field.clone(),
            value: *value,
        },
        OutputError::WriterThread { what, message } => OutputError::WriterThread {
            what,
            message: message.clone(),
        },
    }
}

/// A trace written by a worker thread: same checks, same errors, same bytes as
/// [`TraceFile`](crate::sim::TraceFile).
///
/// Worth it only with a second CPU for the worker: between batches it polls, and on a single
/// CPU that time is taken from the run loop (tower.rpl with its trace, pinned to one CPU: 7.9
/// ms per run against 3.4 ms with `TraceFile`). `rpl run` picks `TraceFile` there.
///
/// Errors of the worker (the writer's I/O errors) are reported by the next [`sample`] call (a
/// copy, once) and by [`finish`] (the original); after one, later rows are dropped. A panic of
/// the worker is [`OutputError::WriterThread`], never a panic of the caller. Dropped without
/// `finish`, it still writes every row and waits for the worker; errors are then lost.
///
/// [`sample`]: TraceSink::sample
/// [`finish`]: TraceSink::finish
pub struct TraceThread<W: Write + Send + 'static> {
    layout: Layout,
    /// The batch being filled.
    batch: Batch,
    /// `None` once finished or once the worker has gone.
    to_worker: Option<mpsc::SyncSender<Batch>>,
    /// Emptied batches, back from the worker.
    spare: mpsc::Receiver<Batch>,
    /// The worker; `None` once it has ended (it is not joined when it hands its writer back).
    worker: Option<JoinHandle<()>>,
    /// The worker's last word: its writer, or `None` after its error.
    outcome: mpsc::Receiver<Option<W>>,
    state: Arc<WorkerState>,
    /// Whether the worker's failure has been reported by `sample`.
    reported: bool,
    /// A panic of the worker found by `sample`, for `finish` to report again.
    panic: Option<String>,
    /// The writer, back from the worker after `finish`.
    finished: Option<W>,
    /// Batches allocated so far (bounded: see `send_batch`).
    allocated: usize,
}

impl<W: Write + Send + 'static> TraceThread<W> {
    /// Starts the worker and the trace (header, and `m1..mn,e1..en` when `servo_columns`) on
    /// `out`, for a robot with `joints` joints.
    pub fn spawn(out: W, joints: usize, servo_columns: bool) -> Result<Self, OutputError> {
        let writer = if servo_columns {
            TraceWriter::with_servo_columns(out, joints)?
        } else {
            TraceWriter::new(out, joints)?
        };
        let layout = Layout {
            joints,
            servo_columns,
        };
        let (to_worker, from_caller) = mpsc::sync_channel(QUEUED_BATCHES);
        let (to_caller, spare) = mpsc::channel();
        let (to_finisher, outcome) = mpsc::sync_channel(1);
        let state = Arc::new(WorkerState::default());
        let worker_state = Arc::clone(&state);
        let worker = std::thread::Builder::new()
            .name("rpl-trace".into())
            .spawn(move || {
                let out = work(writer, layout, from_caller, to_caller, &worker_state);
                // The caller waits for this (or for the channel to close if it panicked).
                let _ = to_finisher.send(out);
            })
            .map_err(|source| OutputError::Io {
                what: "trace",
                source,
            })?;
        Ok(TraceThread {
            layout,
            batch: layout.new_batch(),
            to_worker: Some(to_worker),
            spare,
            worker: Some(worker),
            outcome,
            state,
            reported: false,
            panic: None,
            finished: None,
            allocated: 1,
        })
    }

    /// Finishes the trace (if not yet) and returns the writer.
    pub fn finish_into_inner(mut self) -> Result<W, OutputError> {
        if let Some(out) = self.shutdown()? {
            return Ok(out);
        }
        // Finished before: the writer came back then (or was lost with the worker's error,
        // which that `finish` returned).
        self.finished
            .take()
            .ok_or_else(|| OutputError::WriterThread {
                what: "trace",
                message: "the writer was lost with an earlier error".into(),
            })
    }

    /// Sends the batch being filled to the worker and takes an emptied one. A new batch is
    /// allocated only when none has come back, i.e. when every batch is in the channel (at most
    /// `QUEUED_BATCHES`) or with the worker (one): so at most `QUEUED_BATCHES + 2` are ever
    /// allocated, counting the caller's.
    fn send_batch(&mut self) -> Result<(), OutputError> {
        let Some(to_worker) = &self.to_worker else {
            return Ok(());
        };
        // Sent first, then the next batch taken: a send that waits for room holds no batch
        // besides the one it sends.
        let full = std::mem::take(&mut self.batch);
        if to_worker.send(full).is_ok() {
            self.batch = match self.spare.try_recv() {
                Ok(batch) => batch,
                Err(_) => {
                    self.allocated += 1;
                    self.layout.new_batch()
                }
            };
            return Ok(());
        }
        // The worker has gone: it failed (its error is in the state) or panicked.
        self.to_worker = None;
        if self.state.failed.load(Ordering::Acquire) {
            return self.report_failure();
        }
        let message = match self.worker.take().map(JoinHandle::join) {
            Some(Err(payload)) => panic_message(payload.as_ref()),
            _ => STOPPED.into(),
        };
        self.panic = Some(message.clone());
        Err(OutputError::WriterThread {
            what: "trace",
            message,
        })
    }

    /// The worker's error, once, for `sample`; rows are dropped from now on.
    fn report_failure(&mut self) -> Result<(), OutputError> {
        self.to_worker = None;
        if self.reported {
            return Ok(());
        }
        self.reported = true;
        match self.state.copy_error() {
            Some(err) => Err(err),
            None => Ok(()),
        }
    }

    /// Sends the last rows, closes the channel and waits for the worker; the writer, or the
    /// first error of the worker. `Ok(None)` when finished before.
    fn shutdown(&mut self) -> Result<Option<W>, OutputError> {
        if let Some(to_worker) = self.to_worker.take()
            && !self.batch.lines.is_empty()
        {
            // A worker that has gone reports why below.
            let _ = to_worker.send(std::mem::take(&mut self.batch));
        }
        let joined = self.await_worker();
        if let Some(err) = self.state.take_error() {
            return Err(err);
        }
        if let Some(message) = self.panic.take() {
            return Err(OutputError::WriterThread {
                what: "trace",
                message,
            });
        }
        match joined {
            None => Ok(None),
            Some(Ok(out)) => Ok(out),
            Some(Err(message)) => Err(OutputError::WriterThread {
                what: "trace",
                message,
            }),
        }
    }

    /// Waits for the worker to hand back its writer (`None` after its error), polling first
    /// as the worker does for batches; or, when it ended without (it panicked), joins it for
    /// its panic's message. `None` when the worker has already been waited for.
    ///
    /// A worker that handed its writer back has nothing left to do but end, so it is not
    /// joined: joining would make the caller sleep until the thread's exit wakes it, which on
    /// a virtual machine costs tens of µs after the last row.
    fn await_worker(&mut self) -> Option<Result<Option<W>, String>> {
        let worker = self.worker.take()?;
        if let Some(out) = poll_then_wait(&self.outcome) {
            return Some(Ok(out));
        }
        Some(match worker.join() {
            Ok(()) => Err(STOPPED.into()),
            Err(payload) => Err(panic_message(payload.as_ref())),
        })
    }
}

/// Why the worker stopped when it neither handed back its writer nor panicked.
const STOPPED: &str = "the writer thread stopped";

impl<W: Write + Send + 'static> TraceSink for TraceThread<W> {
    fn sample(&mut self, sample: &TraceSample<'_>) -> Result<(), OutputError> {
        if self.state.failed.load(Ordering::Relaxed) {
            return self.report_failure();
        }
        if self.to_worker.is_none() {
            return self.layout.check(sample);
        }
        if !self.layout.push_if_valid(&mut self.batch, sample) {
            // Something to refuse: the column-by-column check says what, as `TraceWriter`.
            self.layout.check(sample)?;
            self.layout.push(&mut self.batch, sample);
        }
        if self.batch.lines.len() >= BATCH_ROWS {
            self.send_batch()?;
        }
        Ok(())
    }

    /// Writes the last rows and joins the worker; the writer is kept for
    /// [`TraceThread::finish_into_inner`].
    fn finish(&mut self) -> Result<(), OutputError> {
        let out = self.shutdown()?;
        if out.is_some() {
            self.finished = out;
        }
        Ok(())
    }
}

impl<W: Write + Send + 'static> Drop for TraceThread<W> {
    fn drop(&mut self) {
        let _ = self.shutdown();
    }
}

/// The worker: writes every row of every batch, gives the batches back, and at the end
/// finishes the writer. On the first error it records it and stops (dropping the channel, so
/// the caller's next send fails).
fn work<W: Write>(
    mut writer: TraceWriter<W>,
    layout: Layout,
    batches: mpsc::Receiver<Batch>,
    spare: mpsc::Sender<Batch>,
    state: &WorkerState,
) -> Option<W> {
    let stride = layout.stride();
    // `None` once the caller has finished: every sender gone and the channel empty.
    let mut next = poll_then_wait(&batches);
    while let Some(mut batch) = next {
        for (row, &line) in batch.values.chunks_exact(stride).zip(&batch.lines) {
            if let Err(err) = layout.replay(row, line, |sample| writer.write(sample)) {
                state.fail(err);
                return None;
            }
        }
        batch.values.clear();
        batch.lines.clear();
        // The caller may have finished and stopped taking batches back.
        let _ = spare.send(batch);
        next = match batches.try_recv() {
            Ok(batch) => Some(batch),
            Err(mpsc::TryRecvError::Disconnected) => None,
            Err(mpsc::TryRecvError::Empty) => {
                // Nothing waiting: the rows so far go to the file now, while the caller is
                // busy, so that the run's end leaves only its last batch to write.
                if let Err(err) = writer.flush_buffer() {
                    state.fail(err);
                    return None;
                }
                poll_then_wait(&batches)
            }
        };
    }
    match writer.finish() {
        Ok(out) => Some(out),
        Err(err) => {
            state.fail(err);
            None
        }
    }
}

/// How long the worker polls for the next batch before it sleeps on the channel.
///
/// A sleeping worker costs the caller a wake-up (a futex call, and on a virtual machine the
/// host waking a halted vCPU: tens of µs) on its next send; a polling one costs nothing but a
/// core it was given for the trace anyway. A run's gaps between batches (a motion's plan, an
/// interpreter stretch) are well under this, so a run to the end never wakes the worker; a
/// program waiting on PROMPT sleeps it after this long.
const POLL_BEFORE_SLEEP: Duration = Duration::from_millis(2);

/// The next message, or `None` once every sender has gone and the channel is empty: polled
/// for [`POLL_BEFORE_SLEEP`], then waited for.
fn poll_then_wait<T>(channel: &mpsc::Receiver<T>) -> Option<T> {
    let started = Instant::now();
    loop {
        // The clock is read every so many polls: it costs more than a poll.
        for _ in 0..64 {
            match channel.try_recv() {
                Ok(message) => return Some(message),
                Err(mpsc::TryRecvError::Disconnected) => return None,
                Err(mpsc::TryRecvError::Empty) => std::hint::spin_loop(),
            }
        }
        if started.elapsed() >= POLL_BEFORE_SLEEP {
            return channel.recv().ok();
        }
    }
}

/// The text of a panic's payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(text) = payload.downcast_ref::<&str>() {
        format!("it panicked: {text}")
    } else if let Some(text) = payload.downcast_ref::<String>() {
        format!("it panicked: {text}")
    } else {
        "it panicked".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::trans;

    /// A long run allocates at most `QUEUED_BATCHES + 2` batches (the bound `send_batch`
    /// argues), however many batches pass through.
    #[test]
    fn batches_are_reused() {
        let mut sink = TraceThread::spawn(std::io::sink(), 6, false).unwrap();
        let tool = trans(100.0, 200.0, 300.0, 10.0, 20.0, 30.0);
        let joints = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        for k in 0..100 * BATCH_ROWS {
            let sample = TraceSample {
                t: k as f64 * 0.004,
                joints: &joints,
                tool: &tool,
                hand: 0.0,
                line: 1,
                servo: None,
            };
            sink.sample(&sample).unwrap();
        }
        assert!(
            sink.allocated <= QUEUED_BATCHES + 2,
            "{} batches allocated",
            sink.allocated
        );
        sink.finish().unwrap();
    }

    /// The one-pass `push_if_valid` appends what `push` appends for a valid row, and leaves
    /// the batch as it was for a row with a non-finite number or a huge rotation coordinate.
    #[test]
    fn push_if_valid_is_push_for_valid_rows() {
        let layout = Layout {
            joints: 3,
            servo_columns: false,
        };
        let tool = trans(1.0, 2.0, 3.0, 10.0, 90.0, -30.0);
        let sample = |joints: &'static [f64], t: f64, hand: f64| TraceSample {
            t,
            joints,
            tool: &tool,
            hand,
            line: 9,
            servo: None,
        };
        let valid = sample(&[1.0, -2.0, 3.5], 0.004, 40.0);
        let (mut by_push, mut by_check) = (Batch::default(), Batch::default());
        layout.push(&mut by_push, &valid);
        assert!(layout.push_if_valid(&mut by_check, &valid));
        assert_eq!(by_push.values, by_check.values);
        assert_eq!(by_push.lines, by_check.lines);
        for bad in [
            sample(&[1.0, f64::NAN, 3.0], 0.0, 0.0),
            sample(&[1.0, 2.0, 3.0], f64::INFINITY, 0.0),
            sample(&[1.0, 2.0, 3.0], 0.0, f64::NEG_INFINITY),
        ] {
            assert!(!layout.push_if_valid(&mut by_check, &bad));
        }
        let huge = nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(0.0, 0.0, 0.0),
            nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(
                1e200, 0.0, 0.0, 0.0,
            )),
        );
        let huge_row = TraceSample {
            tool: &huge,
            ..valid
        };
        assert!(!layout.push_if_valid(&mut by_check, &huge_row));
        assert_eq!(by_push.values, by_check.values, "refused rows left nothing");
        assert_eq!(by_push.lines, by_check.lines);
    }

    /// The stride covers exactly what `push` appends.
    #[test]
    fn push_fills_one_stride() {
        for servo_columns in [false, true] {
            let layout = Layout {
                joints: 3,
                servo_columns,
            };
            let tool = trans(1.0, 2.0, 3.0, 0.0, 90.0, 0.0);
            let measured = [0.5; 3];
            let error = [0.25; 3];
            let sample = TraceSample {
                t: 0.0,
                joints: &[1.0, 2.0, 3.0],
                tool: &tool,
                hand: 7.0,
                line: 3,
                servo: Some(ServoColumns {
                    measured: &measured,
                    error: &error,
                }),
            };
            let mut batch = Batch::default();
            layout.push(&mut batch, &sample);
            // 1 (t) + 3 joints + 3 translation + 4 quaternion + 1 hand (+ 6 servo).
            let expected = if servo_columns { 18 } else { 12 };
            assert_eq!(batch.values.len(), expected);
            assert_eq!(layout.stride(), expected);
        }
    }
}
