//! Real-time pacing of the control period (`rpl run --realtime`, and any run while a TCP unit
//! is open): the state at simulated time n·dt is released no earlier than n·dt after the
//! pacer started, on a monotonic clock. After the simulation has computed period n, the
//! pacer sleeps until that period's deadline; a period whose work ended after its deadline
//! is an overrun (no sleep), and one late by more than a whole period moves the schedule on
//! (the missed deadlines are not made up by running periods back to back).
//!
//! The pacer only waits: it never changes what the simulation computes, so a paced run gives
//! the same trace as an unpaced one with the same inputs.

use std::time::{Duration, Instant};

/// Lateness is kept in a histogram of 10 µs bins up to 100 ms (later counts in the last bin).
const BIN: Duration = Duration::from_micros(10);
const BINS: usize = 10_000;

/// See the module documentation.
#[derive(Debug, Clone)]
pub struct Pacer {
    period: Duration,
    /// The wall-clock time of `anchor_tick`'s deadline.
    start: Option<Instant>,
    anchor_tick: u64,
    last_tick: u64,
    periods: u64,
    overruns: u64,
    max_late: Duration,
    histogram: Vec<u32>,
}

/// What a pacer measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaceReport {
    /// Control periods paced.
    pub periods: u64,
    /// Periods whose work ended after their deadline.
    pub overruns: u64,
    /// How late periods were released (wake-up time minus deadline), milliseconds: the
    /// median, the 99th percentile and the largest.
    pub median_late_ms: f64,
    pub p99_late_ms: f64,
    pub max_late_ms: f64,
}

impl Pacer {
    /// A pacer for a control period of `dt` seconds.
    pub fn new(dt: f64) -> Self {
        Pacer {
            period: Duration::from_secs_f64(dt),
            start: None,
            anchor_tick: 0,
            last_tick: 0,
            periods: 0,
            overruns: 0,
            max_late: Duration::ZERO,
            histogram: vec![0; BINS],
        }
    }

    /// The simulation has computed up to period `tick`: waits until that period's deadline.
    /// The first call starts the schedule (its period is released at once, and counted).
    pub fn pace(&mut self, tick: u64) {
        let Some(start) = self.start else {
            self.start = Some(Instant::now());
            self.anchor_tick = tick;
            self.last_tick = tick;
            self.periods += 1;
            return;
        };
        if tick <= self.last_tick {
            return;
        }
        self.periods += tick - self.last_tick;
        self.last_tick = tick;
        let offset = self.period.mul_f64((tick - self.anchor_tick) as f64);
        let deadline = start + offset;
        let now = Instant::now();
        if now < deadline {
            std::thread::sleep(deadline - now);
        } else {
            self.overruns += 1;
        }
        let late = Instant::now().saturating_duration_since(deadline);
        self.note(late);
        if late > self.period {
            // Too late to catch up: the next periods are due a period apart from now.
            self.start = Some(Instant::now());
            self.anchor_tick = tick;
        }
    }

    fn note(&mut self, late: Duration) {
        self.max_late = self.max_late.max(late);
        let bin = ((late.as_nanos() / BIN.as_nanos()) as usize).min(BINS - 1);
        self.histogram[bin] += 1;
    }

    /// Pacing pauses (no TCP unit open any more): the next [`Pacer::pace`] starts a new
    /// schedule instead of counting the time in between as lateness.
    pub fn suspend(&mut self) {
        self.start = None;
    }

    /// Whether any period was paced.
    pub fn started(&self) -> bool {
        self.start.is_some()
    }

    /// The figures so far.
    pub fn report(&self) -> PaceReport {
        let samples: u64 = self.histogram.iter().map(|&n| u64::from(n)).sum();
        let quantile = |q: f64| -> f64 {
            if samples == 0 {
                return 0.0;
            }
            let rank = ((q * samples as f64).ceil() as u64).max(1);
            let mut seen = 0u64;
            for (bin, &count) in self.histogram.iter().enumerate() {
                seen += u64::from(count);
                if seen >= rank {
                    // The bin's upper edge: a bound, never an underestimate.
                    return (bin as f64 + 1.0) * BIN.as_secs_f64() * 1000.0;
                }
            }
            self.max_late.as_secs_f64() * 1000.0
        };
        PaceReport {
            periods: self.periods,
            overruns: self.overruns,
            median_late_ms: quantile(0.5),
            p99_late_ms: quantile(0.99),
            max_late_ms: self.max_late.as_secs_f64() * 1000.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_come_from_the_histogram() {
        let mut pacer = Pacer::new(0.004);
        for micros in 1..=100 {
            pacer.note(Duration::from_micros(micros * 10 - 5));
        }
        let report = pacer.report();
        // 100 samples at 5, 15, ..., 995 µs: the median is in the 50th bin (490..500 µs),
        // the 99th percentile in the 99th (980..990 µs).
        assert!((report.median_late_ms - 0.5).abs() < 1e-9, "{report:?}");
        assert!((report.p99_late_ms - 0.99).abs() < 1e-9, "{report:?}");
        assert!((report.max_late_ms - 0.995).abs() < 1e-9, "{report:?}");
    }

    #[test]
    fn a_paced_run_takes_its_simulated_time() {
        let mut pacer = Pacer::new(0.002);
        let start = Instant::now();
        for tick in 0..=25 {
            pacer.pace(tick);
        }
        // 25 periods of 2 ms after the first: at least 50 ms of wall time; 26 paced.
        assert!(start.elapsed() >= Duration::from_millis(50));
        assert_eq!(pacer.report().periods, 26);
    }

    #[test]
    fn a_late_schedule_moves_on_instead_of_racing() {
        let mut pacer = Pacer::new(0.001);
        pacer.pace(0);
        std::thread::sleep(Duration::from_millis(20));
        pacer.pace(1);
        assert_eq!(pacer.report().overruns, 1);
        // The next period is due a period after the late one, not 19 periods ago.
        assert_eq!(pacer.anchor_tick, 1);
        assert!(pacer.start.unwrap().elapsed() < Duration::from_secs(1));
    }
}
