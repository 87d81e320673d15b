//! One-dimensional time laws: how far along a path (joint-space line, Cartesian segment) the
//! motion is at time `t`. Every law starts at rest at position 0 and, except a brake, ends at
//! rest at its `distance` (the notes' section 9.3.3, eq. 9.10–9.11, and a quintic polynomial).
//!
//! Units are whatever the caller's path uses (deg, mm, or a path fraction 0..1) and seconds.

/// Which velocity profile a point-to-point motion uses.
///
/// The default is [`Profile::Trapezoid`]: constant acceleration, cruise, constant deceleration
/// (a triangle when the move is too short to reach the cruise speed), the fastest law within
/// velocity and acceleration limits. [`Profile::Quintic`] is the smooth alternative: the
/// rest-to-rest quintic s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, continuous acceleration, zero acceleration at
/// both ends, about 1.2–1.9 times slower for the same limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Profile {
    #[default]
    Trapezoid,
    Quintic,
}

/// Position, velocity and acceleration of a 1-D law at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State1d {
    pub position: f64,
    pub velocity: f64,
    pub acceleration: f64,
}

/// A trapezoidal (or triangular) velocity profile from rest at 0 to rest at `distance`, with
/// possibly different acceleration and deceleration (V+ `ACCEL a, d`).
///
/// Phases: accelerate at `accel` for `t_accel`, cruise at `peak_velocity` for `t_cruise`,
/// decelerate at `decel` for `t_decel`. With one acceleration a and the cruise speed v reached
/// this is the notes' eq. 9.10 with τ = v/a and T = Δq/v + τ (eq. 9.11). (The notes print the
/// first phase as q + s·a/τ·t²; the parabola that meets the cruise line at τ with speed v is
/// q + s·a/2·t², as the second phase's q − s·v²/(2a) + s·v·t requires.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trapezoid {
    pub distance: f64,
    pub peak_velocity: f64,
    pub accel: f64,
    pub decel: f64,
    pub t_accel: f64,
    pub t_cruise: f64,
    pub t_decel: f64,
}

impl Trapezoid {
    /// The fastest trapezoid covering `distance >= 0` within `max_velocity`, `accel` and `decel`
    /// (all > 0). A triangle when the distance is shorter than the ramps up to `max_velocity`
    /// and down again: v²/(2a) + v²/(2d).
    pub fn new(distance: f64, max_velocity: f64, accel: f64, decel: f64) -> Self {
        let distance = distance.max(0.0);
        if distance == 0.0 {
            return Self {
                distance,
                peak_velocity: 0.0,
                accel,
                decel,
                t_accel: 0.0,
                t_cruise: 0.0,
                t_decel: 0.0,
            };
        }
        let ramps = max_velocity * max_velocity * (0.5 / accel + 0.5 / decel);
        let (peak_velocity, t_cruise) = if ramps <= distance {
            (max_velocity, (distance - ramps) / max_velocity)
        } else {
            // Triangle: D = v²/(2a) + v²/(2d)  =>  v = sqrt(2 D a d / (a + d)).
            (
                (2.0 * distance * accel * decel / (accel + decel)).sqrt(),
                0.0,
            )
        };
        Self {
            distance,
            peak_velocity,
            accel,
            decel,
            t_accel: peak_velocity / accel,
            t_cruise,
            t_decel: peak_velocity / decel,
        }
    }

    /// A trapezoid over `distance` lasting exactly `duration`, for a joint that must finish
    /// with a slower one. First try the leading joint's shape (the same fractions of the time
    /// accelerating and decelerating, so that the joints move in proportion); where that would
    /// exceed this joint's limits, accelerate and decelerate at its full limits and cruise
    /// slower. `duration` must be at least this joint's own fastest time.
    pub fn with_duration(
        distance: f64,
        duration: f64,
        shape: (f64, f64),
        max_velocity: f64,
        accel: f64,
        decel: f64,
    ) -> Self {
        let distance = distance.max(0.0);
        if distance == 0.0 || duration <= 0.0 {
            return Self::new(0.0, max_velocity, accel, decel);
        }
        let (accel_fraction, decel_fraction) = shape;
        // Area of the trapezoid: D = v · T · (1 − (fa + fd) / 2).
        let peak = distance / (duration * (1.0 - 0.5 * (accel_fraction + decel_fraction)));
        let t_accel = accel_fraction * duration;
        let t_decel = decel_fraction * duration;
        let slack = 1.0 + 1e-12;
        if t_accel > 0.0
            && t_decel > 0.0
            && peak <= max_velocity * slack
            && peak / t_accel <= accel * slack
            && peak / t_decel <= decel * slack
        {
            return Self {
                distance,
                peak_velocity: peak,
                accel: peak / t_accel,
                decel: peak / t_decel,
                t_accel,
                t_cruise: (duration - t_accel - t_decel).max(0.0),
                t_decel,
            };
        }
        // Full accelerations: D = v T − v²/(2a) − v²/(2d), the smaller root for v.
        let k = 0.5 / accel + 0.5 / decel;
        let discriminant = (duration * duration - 4.0 * k * distance).max(0.0);
        let peak = (duration - discriminant.sqrt()) / (2.0 * k);
        let t_accel = peak / accel;
        let t_decel = peak / decel;
        Self {
            distance,
            peak_velocity: peak,
            accel,
            decel,
            t_accel,
            t_cruise: (duration - t_accel - t_decel).max(0.0),
            t_decel,
        }
    }

    pub fn duration(&self) -> f64 {
        self.t_accel + self.t_cruise + self.t_decel
    }

    /// Whether the cruise speed is never reached (no constant-velocity phase).
    pub fn is_triangle(&self) -> bool {
        self.t_cruise == 0.0
    }

    pub fn state(&self, t: f64) -> State1d {
        let end_of_accel = self.t_accel;
        let start_of_decel = self.t_accel + self.t_cruise;
        let duration = self.duration();
        if t <= 0.0 || self.distance == 0.0 {
            return State1d {
                position: 0.0,
                velocity: 0.0,
                acceleration: if self.distance == 0.0 {
                    0.0
                } else {
                    self.accel
                },
            };
        }
        if t >= duration {
            return State1d {
                position: self.distance,
                velocity: 0.0,
                acceleration: 0.0,
            };
        }
        if t < end_of_accel {
            State1d {
                position: 0.5 * self.accel * t * t,
                velocity: self.accel * t,
                acceleration: self.accel,
            }
        } else if t < start_of_decel {
            let ramp = 0.5 * self.accel * end_of_accel * end_of_accel;
            State1d {
                position: ramp + self.peak_velocity * (t - end_of_accel),
                velocity: self.peak_velocity,
                acceleration: 0.0,
            }
        } else {
            // Measured back from the end: distance - d (T - t)² / 2 (eq. 9.10, third case).
            let remaining = duration - t;
            State1d {
                position: self.distance - 0.5 * self.decel * remaining * remaining,
                velocity: self.decel * remaining,
                acceleration: -self.decel,
            }
        }
    }

    /// The same profile run `factor >= 1` times slower: times × factor, speeds ÷ factor,
    /// accelerations ÷ factor².
    pub fn time_scaled(&self, factor: f64) -> Self {
        Self {
            distance: self.distance,
            peak_velocity: self.peak_velocity / factor,
            accel: self.accel / (factor * factor),
            decel: self.decel / (factor * factor),
            t_accel: self.t_accel * factor,
            t_cruise: self.t_cruise * factor,
            t_decel: self.t_decel * factor,
        }
    }
}

/// Peak velocity of the rest-to-rest quintic over distance D and time T: s'(1/2) = 15/8 · D/T.
pub const QUINTIC_PEAK_VELOCITY: f64 = 15.0 / 8.0;
/// Peak |acceleration| of the quintic: s''(τ) = 60τ − 180τ² + 120τ³ peaks at τ = 1/2 ∓ √3/6 with
/// 10/√3 · D/T².
pub const QUINTIC_PEAK_ACCELERATION: f64 = 5.773_502_691_896_258; // 10 / sqrt(3)

/// The rest-to-rest quintic polynomial from 0 to `distance` in `duration`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quintic {
    pub distance: f64,
    pub duration: f64,
}

impl Quintic {
    /// The fastest quintic within `max_velocity` and `max_acceleration`.
    pub fn new(distance: f64, max_velocity: f64, max_acceleration: f64) -> Self {
        let distance = distance.max(0.0);
        let by_velocity = QUINTIC_PEAK_VELOCITY * distance / max_velocity;
        let by_acceleration = (QUINTIC_PEAK_ACCELERATION * distance / max_acceleration).sqrt();
        Self {
            distance,
            duration: by_velocity.max(by_acceleration),
        }
    }

    pub fn state(&self, t: f64) -> State1d {
        if self.duration <= 0.0 || t >= self.duration {
            return State1d {
                position: self.distance,
                velocity: 0.0,
                acceleration: 0.0,
            };
        }
        if t <= 0.0 {
            return State1d {
                position: 0.0,
                velocity: 0.0,
                acceleration: 0.0,
            };
        }
        let tau = t / self.duration;
        let (t2, t3) = (tau * tau, tau * tau * tau);
        let scale = self.distance;
        State1d {
            position: scale * (10.0 * t3 - 15.0 * t3 * tau + 6.0 * t3 * t2),
            velocity: scale * (30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2) / self.duration,
            acceleration: scale * (60.0 * tau - 180.0 * t2 + 120.0 * t3)
                / (self.duration * self.duration),
        }
    }
}

/// Constant deceleration from position `start` at speed `speed` to rest (a stop on the path).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Brake {
    pub start: f64,
    pub speed: f64,
    pub decel: f64,
}

impl Brake {
    pub fn duration(&self) -> f64 {
        if self.speed <= 0.0 {
            0.0
        } else {
            self.speed / self.decel
        }
    }

    pub fn state(&self, t: f64) -> State1d {
        let duration = self.duration();
        let t = super::within(t, duration);
        if t >= duration {
            return State1d {
                position: self.start + 0.5 * self.speed * duration,
                velocity: 0.0,
                acceleration: 0.0,
            };
        }
        State1d {
            position: self.start + self.speed * t - 0.5 * self.decel * t * t,
            velocity: self.speed - self.decel * t,
            acceleration: -self.decel,
        }
    }
}

/// A time law of any kind, optionally run slower by a constant time scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeLaw {
    Trapezoid(Trapezoid),
    Quintic(Quintic),
    Brake(Brake),
}

impl TimeLaw {
    /// The fastest law of the given profile over `distance` within the limits. The quintic
    /// has one acceleration bound, the smaller of `accel` and `decel`.
    pub fn fastest(profile: Profile, distance: f64, velocity: f64, accel: f64, decel: f64) -> Self {
        match profile {
            Profile::Trapezoid => Self::Trapezoid(Trapezoid::new(distance, velocity, accel, decel)),
            Profile::Quintic => Self::Quintic(Quintic::new(distance, velocity, accel.min(decel))),
        }
    }

    pub fn duration(&self) -> f64 {
        match self {
            Self::Trapezoid(p) => p.duration(),
            Self::Quintic(p) => p.duration,
            Self::Brake(p) => p.duration(),
        }
    }

    pub fn state(&self, t: f64) -> State1d {
        match self {
            Self::Trapezoid(p) => p.state(t),
            Self::Quintic(p) => p.state(t),
            Self::Brake(p) => p.state(t),
        }
    }

    /// The final position.
    pub fn end(&self) -> f64 {
        self.state(self.duration()).position
    }

    /// The same law `factor >= 1` times slower (speeds ÷ factor, accelerations ÷ factor²).
    pub fn time_scaled(&self, factor: f64) -> Self {
        match self {
            Self::Trapezoid(p) => Self::Trapezoid(p.time_scaled(factor)),
            Self::Quintic(p) => Self::Quintic(Quintic {
                distance: p.distance,
                duration: p.duration * factor,
            }),
            Self::Brake(p) => Self::Brake(Brake {
                start: p.start,
                speed: p.speed / factor,
                decel: p.decel / (factor * factor),
            }),
        }
    }

    /// Stretched so that it lasts a whole number of control periods `dt` (never shorter): the
    /// last control sample then falls exactly on the end.
    pub fn rounded_to_period(&self, dt: f64) -> Self {
        let duration = self.duration();
        if duration <= 0.0 || dt <= 0.0 {
            return *self;
        }
        // The small tolerance keeps 0.2 s at dt 0.004 at 50 periods despite rounding.
        let periods = (duration / dt - 1e-9).ceil().max(1.0);
        match self {
            // A brake's initial speed is given: stretch it by braking more softly.
            Self::Brake(b) => Self::Brake(Brake {
                start: b.start,
                speed: b.speed,
                decel: b.speed / (periods * dt),
            }),
            _ => self.time_scaled(periods * dt / duration),
        }
    }

    /// A stop from the state at `t` with constant deceleration `decel`.
    pub fn brake_from(&self, t: f64, decel: f64) -> Self {
        self.brake_from_scaled(t, 1.0, decel)
    }

    /// [`TimeLaw::brake_from`] for the law followed `rate` times faster than planned: the stop
    /// starts at the position at `t` with `rate` times its speed.
    pub fn brake_from_scaled(&self, t: f64, rate: f64, decel: f64) -> Self {
        let state = self.state(t);
        Self::Brake(Brake {
            start: state.position,
            speed: (state.velocity * rate).max(0.0),
            decel,
        })
    }

    /// The deceleration bound of this law (for braking within the same limits).
    pub fn max_decel(&self) -> f64 {
        match self {
            Self::Trapezoid(p) => p.decel,
            Self::Quintic(p) => {
                if p.duration > 0.0 {
                    QUINTIC_PEAK_ACCELERATION * p.distance / (p.duration * p.duration)
                } else {
                    0.0
                }
            }
            Self::Brake(p) => p.decel,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn trapezoid_by_hand() {
        // 90 deg at v = 60 deg/s, a = 120 deg/s²: τ = v/a = 0.5 s, ramps cover v²/a = 30 deg,
        // cruise 60 deg at 60 deg/s = 1 s, T = Δq/v + τ = 1.5 + 0.5 = 2 s (eq. 9.11).
        let p = Trapezoid::new(90.0, 60.0, 120.0, 120.0);
        assert!(close(p.duration(), 2.0, 1e-12));
        assert!(close(p.t_accel, 0.5, 1e-12) && close(p.t_cruise, 1.0, 1e-12));
        assert!(!p.is_triangle());
        // At τ: a τ²/2 = 15 deg; mid-way 45 deg at 60 deg/s; at T - 0.25: 90 - 120·0.0625/2.
        assert!(close(p.state(0.5).position, 15.0, 1e-12));
        let mid = p.state(1.0);
        assert!(close(mid.position, 45.0, 1e-12) && close(mid.velocity, 60.0, 1e-12));
        assert!(close(p.state(1.75).position, 86.25, 1e-12));
        assert!(close(p.state(1.75).velocity, 30.0, 1e-12));
        assert_eq!(p.state(2.0).position, 90.0);
    }

    #[test]
    fn triangle_by_hand() {
        // 10 deg with v = 60, a = 120: ramps would need 30 deg, so a triangle with
        // v_peak = sqrt(D a) = sqrt(1200) ≈ 34.641 deg/s and T = 2 v_peak / a ≈ 0.57735 s.
        let p = Trapezoid::new(10.0, 60.0, 120.0, 120.0);
        assert!(p.is_triangle());
        assert!(close(p.peak_velocity, 1200f64.sqrt(), 1e-12));
        assert!(close(p.duration(), 2.0 * 1200f64.sqrt() / 120.0, 1e-12));
        assert!(close(p.state(p.duration() / 2.0).position, 5.0, 1e-12));
    }

    #[test]
    fn asymmetric_trapezoid_by_hand() {
        // 100 mm, v = 50 mm/s, accel 100, decel 50: ramps 12.5 + 25 = 37.5 mm, cruise 62.5 mm
        // = 1.25 s; t_accel 0.5 s, t_decel 1 s; T = 2.75 s.
        let p = Trapezoid::new(100.0, 50.0, 100.0, 50.0);
        assert!(close(p.duration(), 2.75, 1e-12));
        assert!(close(p.state(2.75 - 1.0).position, 100.0 - 25.0, 1e-12));
    }

    #[test]
    fn quintic_by_hand() {
        // D = 1, T = 2: s(1) = 1/2, s'(1) = 15/8 / 2 = 0.9375, s''(1) = 0.
        let q = Quintic {
            distance: 1.0,
            duration: 2.0,
        };
        let mid = q.state(1.0);
        assert!(close(mid.position, 0.5, 1e-12));
        assert!(close(mid.velocity, 0.9375, 1e-12));
        assert!(close(mid.acceleration, 0.0, 1e-12));
        // Peak acceleration at τ = 1/2 − √3/6: 10/√3 · D/T².
        let tau = 0.5 - 3f64.sqrt() / 6.0;
        assert!(close(
            q.state(2.0 * tau).acceleration,
            10.0 / 3f64.sqrt() / 4.0,
            1e-12
        ));
        // Fastest within v = 1, a = 100: velocity bound T = 15/8.
        assert!(close(Quintic::new(1.0, 1.0, 100.0).duration, 1.875, 1e-12));
    }

    #[test]
    fn rounding_to_period_is_a_slowdown() {
        let law = TimeLaw::Trapezoid(Trapezoid::new(10.0, 60.0, 120.0, 120.0));
        let rounded = law.rounded_to_period(0.004);
        let periods = rounded.duration() / 0.004;
        assert!(close(periods, periods.round(), 1e-9));
        assert!(rounded.duration() >= law.duration());
        assert!(rounded.duration() < law.duration() + 0.004);
        assert!(close(rounded.end(), 10.0, 1e-12));
    }

    #[test]
    fn brake_stops_within_decel() {
        let law = TimeLaw::Trapezoid(Trapezoid::new(90.0, 60.0, 120.0, 120.0));
        let brake = law.brake_from(1.0, 120.0);
        // From 45 deg at 60 deg/s with 120 deg/s²: 0.5 s and 15 deg more.
        assert!(close(brake.duration(), 0.5, 1e-12));
        assert!(close(brake.end(), 60.0, 1e-12));
    }
}
