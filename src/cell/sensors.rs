//! Sensor readings with the non-idealities of notes section 5.5: an offset, Gaussian noise and
//! quantisation to the sensor's resolution, sampled once per control period.
//!
//! The reading of a sensor whose true value is x is
//!
//! `quantise(x + offset + noise · N(0, 1), resolution)`,
//!
//! quantisation last, as an analog-to-digital converter quantises the whole analog signal.
//! `quantise` rounds to the nearest step, halves away from zero (`f64::round`): with a 0.5 N
//! resolution 1.26 N reads 1.5 N and 1.24 N reads 1.0 N. Noise is drawn only for sensors
//! with `noise > 0`, from one generator seeded per run, so a run with noise is still
//! deterministic and a run without it draws nothing.

use crate::cell::{Sensor, SensorKind};
use crate::rng::{RandomSource, SplitMix64};

/// `x` rounded to the nearest multiple of `resolution` (halves away from zero); `x` itself for
/// a resolution of 0 (or less: an exact sensor).
pub fn quantise(x: f64, resolution: f64) -> f64 {
    if resolution > 0.0 {
        (x / resolution).round() * resolution
    } else {
        x
    }
}

/// The seeded Gaussian source of sensor noise (Box–Muller over SplitMix64).
#[derive(Debug, Clone)]
pub struct NoiseSource {
    uniform: SplitMix64,
}

impl NoiseSource {
    /// A source started from `seed`.
    pub fn new(seed: u64) -> Self {
        NoiseSource {
            uniform: SplitMix64::new(seed),
        }
    }

    /// One draw from the standard normal distribution.
    pub fn standard_normal(&mut self) -> f64 {
        // u1 in (0, 1] so that ln(u1) is finite.
        let u1 = 1.0 - self.uniform.next_unit();
        let u2 = self.uniform.next_unit();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// One sensor during a run: its description, its last reading and the state of its signal.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorChannel {
    /// The sensor as described in the cell.
    pub sensor: Sensor,
    /// The last reading (N, mm, or 1/0 for part present).
    pub reading: f64,
    /// Whether its signal is switched on (it reads at or beyond its threshold).
    pub on: bool,
}

impl SensorChannel {
    /// A channel reading 0 with its signal off.
    pub fn new(sensor: Sensor) -> Self {
        SensorChannel {
            sensor,
            reading: 0.0,
            on: false,
        }
    }

    /// Samples the true value `x`; returns true when the signal state changed.
    pub fn sample(&mut self, x: f64, noise: &mut NoiseSource) -> bool {
        let s = &self.sensor;
        let on = match s.kind {
            // A part-present switch is binary: no offset, noise or steps.
            SensorKind::PartPresent => {
                self.reading = x;
                x > 0.5
            }
            SensorKind::Force => {
                self.reading = measure(x, s, noise);
                self.reading >= s.threshold
            }
            SensorKind::Proximity { range } => {
                self.reading = measure(x, s, noise).clamp(0.0, range);
                self.reading <= s.threshold
            }
        };
        let changed = on != self.on;
        self.on = on;
        changed && s.signal.is_some()
    }
}

/// The reading of an analog sensor for the true value `x`.
pub fn measure(x: f64, sensor: &Sensor, noise: &mut NoiseSource) -> f64 {
    let mut v = x + sensor.offset;
    if sensor.noise > 0.0 {
        v += sensor.noise * noise.standard_normal();
    }
    quantise(v, sensor.resolution)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn force_sensor(resolution: f64, offset: f64, noise: f64) -> Sensor {
        Sensor {
            name: "wrist".into(),
            kind: SensorKind::Force,
            signal: Some(1001),
            threshold: 2.0,
            resolution,
            offset,
            noise,
        }
    }

    #[test]
    fn quantisation_rounds_to_the_nearest_step() {
        // 1.26 / 0.5 = 2.52 → 3 steps = 1.5 N; 1.24 / 0.5 = 2.48 → 2 steps = 1.0 N;
        // 1.25 / 0.5 = 2.5 exactly → away from zero, 1.5 N.
        assert_eq!(quantise(1.26, 0.5), 1.5);
        assert_eq!(quantise(1.24, 0.5), 1.0);
        assert_eq!(quantise(1.25, 0.5), 1.5);
        assert_eq!(quantise(-1.26, 0.5), -1.5);
        assert_eq!(quantise(1.26, 0.0), 1.26);
    }

    #[test]
    fn offset_comes_before_the_steps_and_the_signal_switches_at_the_threshold() {
        let mut noise = NoiseSource::new(1);
        let mut ch = SensorChannel::new(force_sensor(0.5, 0.3, 0.0));
        // 1.5 + 0.3 = 1.8 → 2.0 N (3.6 steps → 4): at the 2 N threshold, so on.
        assert!(ch.sample(1.5, &mut noise));
        assert_eq!(ch.reading, 2.0);
        assert!(ch.on);
        // 1.4 + 0.3 = 1.7 → 1.5 N: off again.
        assert!(ch.sample(1.4, &mut noise));
        assert_eq!(ch.reading, 1.5);
        // Same state: no change reported.
        assert!(!ch.sample(1.3, &mut noise));
    }

    #[test]
    fn noise_is_deterministic_and_has_the_given_spread() {
        let draw = |seed| {
            let mut n = NoiseSource::new(seed);
            (0..4000).map(|_| n.standard_normal()).collect::<Vec<_>>()
        };
        let a = draw(7);
        assert_eq!(a, draw(7));
        assert_ne!(a, draw(8));
        // Sample mean and variance of 4000 standard normals: mean within 4.5 standard errors
        // (1/√4000 = 0.0158 → 0.071), variance within 0.1 of 1 (its standard error is
        // √(2/4000) = 0.022).
        let mean = a.iter().sum::<f64>() / a.len() as f64;
        let var = a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (a.len() - 1) as f64;
        assert!(mean.abs() < 0.071, "{mean}");
        assert!((var - 1.0).abs() < 0.1, "{var}");
    }

    #[test]
    fn a_proximity_sensor_clamps_to_its_range_and_switches_below_the_threshold() {
        let sensor = Sensor {
            name: "prox".into(),
            kind: SensorKind::Proximity { range: 100.0 },
            signal: Some(1003),
            threshold: 10.0,
            resolution: 0.0,
            offset: 0.0,
            noise: 0.0,
        };
        let mut noise = NoiseSource::new(1);
        let mut ch = SensorChannel::new(sensor);
        assert!(!ch.sample(250.0, &mut noise));
        assert_eq!(ch.reading, 100.0);
        assert!(ch.sample(9.0, &mut noise));
        assert!(ch.on);
    }
}
