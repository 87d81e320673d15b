//! The joint servo (`rpl run --servo pid`): per joint the linear model of the course notes'
//! chapter 10 under a digital PID controller that tracks the planned reference.
//!
//! # The plant
//!
//! Each joint is the decoupled linear system of eq. 10.16 with the disturbance of eq. 10.30,
//!
//! `J·θ̈ + B·θ̇ = τ − g`,
//!
//! J and B the effective inertia and damping at the joint (the high-reduction hypothesis of
//! eq. 10.14 makes the joints independent and J constant), g a constant disturbance torque
//! (gravity or a payload, [`ServoParams::gravity`]). SI units inside: radians (revolute) or
//! metres (prismatic); degrees and millimetres at the boundary.
//!
//! # The controller
//!
//! A digital servo: once per control period T (the controller's `dt`, 4 ms by default) it reads
//! the encoder and the tachometer, computes the torque, and holds it constant until the next
//! period (zero-order hold). The law is the notes' PID of eq. 10.32 with the feedforward
//! compensation of section 10.2.6 (fig. 10.9, the model's own J and B, the notes' ideal
//! "estimated = real" case):
//!
//! `τ_k = kp·e_k + ki·Σ e_j·T + kd·(θ̇_ref − θ̇_meas) + J·θ̈_ref + B·θ̇_ref`, `e = θ_ref − θ_meas`.
//!
//! For a set-point (θ̇_ref = θ̈_ref = 0) this is eq. 10.32 exactly: the derivative acts on the
//! measured velocity, so a step of the reference does not kick the torque. While the reference
//! moves, the feedforward makes the tracking error obey J·ë + (B + kd)·ė + kp·e + ki·∫e = g
//! (eq. 10.34): it is driven only by the disturbance and the hold's discretisation. The velocity
//! comes from a tachometer (the speed sensor of section 10.2.5, the common choice the notes
//! describe), not from differencing the quantised encoder.
//!
//! The torque is not saturated: chapter 10 does not model actuator limits, and the planner's
//! velocity and acceleration limits keep the feedforward within the arm's capacity.
//!
//! # Integration
//!
//! With the torque constant over a period the plant's motion over the period is exact: the
//! zero-order-hold discretisation x_{k+1} = Φ·x_k + Γ·(τ_k − g), Φ and Γ the matrix exponential
//! of the augmented system, in closed form (computed once per joint). No sub-step and
//! no integration error: the only approximation is the controller's own sampling, as in a real
//! digital servo. The loop's stability at T is checked when the servo is built (the spectral
//! radius of the sampled closed loop, [`JointServo::spectral_radius`]).
//!
//! # Encoder
//!
//! With `encoder_counts` = N the measured position is the true one rounded to a whole number of
//! counts, a multiple of 360/N degrees (revolute) or 1/N mm (prismatic).

use nalgebra::{Matrix2, Matrix3, Vector2};

use crate::robot::{JointKind, Robot, ServoParams};

/// How the arm follows the planned reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ServoMode {
    /// The arm is exactly at the reference every period (the default; the spec's traces).
    #[default]
    Ideal,
    /// The joints are servoed by [`Servo`]: they lag the reference by the tracking error.
    Pid,
}

/// FINE settling tolerance, deg (revolute) or mm (prismatic) per joint: the joint error at which
/// a motion under `--servo pid` counts as ended at its target. About the 0.1 mm repeatability of
/// an arm of the PUMA's class at 0.6 m reach (0.01° · 0.6 m = 0.1 mm).
pub const FINE_TOLERANCE: f64 = 0.01;
/// COARSE settling tolerance: 5 × FINE (V+'s COARSE is 2–10 × FINE).
pub const COARSE_TOLERANCE: f64 = 0.05;
/// How long after its reference ends a motion may take to settle, s; then it ends with
/// [`ServoError::NotSettled`].
pub const SETTLE_TIMEOUT: f64 = 2.0;

/// A servo that cannot run, or did not do its job.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum ServoError {
    /// The sampled loop of a joint diverges at this control period.
    #[error(
        "the servo of joint {joint} is unstable at a control period of {} s (spectral radius {})",
        crate::numtext::Num(*dt),
        crate::numtext::Fixed(*radius, 4),
    )]
    #[diagnostic(
        code(rpl::sim::servo_unstable),
        help(
            "lower the joint's gains (kp, ki, kd in its [joints.servo]) or the control period (--dt); the default gains are stable at 4 ms"
        )
    )]
    Unstable {
        /// The joint, from 1.
        joint: usize,
        /// Spectral radius of the sampled closed loop (≥ 1).
        radius: f64,
        /// The control period, s.
        dt: f64,
    },

    /// A joint's state stopped being a number (a model or reference beyond any physical
    /// range): the servo cannot go on.
    #[error("the servo of joint {joint} diverged: its position is not a number")]
    #[diagnostic(
        code(rpl::sim::servo_diverged),
        help(
            "the joint's model, gains or reference are beyond any physical range: check its [joints.servo] and the robot's numbers"
        )
    )]
    Diverged {
        /// The joint, from 1.
        joint: usize,
    },

    /// A motion's tracking error did not settle within the tolerance in time.
    #[error(
        "joint {joint} did not settle within {} of its target in {timeout} s (error {})",
        crate::numtext::Num(*tolerance),
        crate::numtext::Fixed(*error, 6), timeout = crate::numtext::Num(*timeout),
    )]
    #[diagnostic(
        code(rpl::sim::servo_not_settled),
        help(
            "the joint's servo is too slow or fights a disturbance it cannot cancel: raise ki (integral action) or kp in its [joints.servo]"
        )
    )]
    NotSettled {
        /// The joint, from 1.
        joint: usize,
        /// Its tracking error, deg or mm.
        error: f64,
        /// The tolerance, deg or mm.
        tolerance: f64,
        /// The timeout, s.
        timeout: f64,
    },
}

/// The reference of one joint at a sample instant: position, velocity, acceleration (deg, deg/s,
/// deg/s², or mm, mm/s, mm/s²).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference {
    /// Position.
    pub q: f64,
    /// Velocity.
    pub qd: f64,
    /// Acceleration.
    pub qdd: f64,
}

/// One joint under its digital PID servo. See the module documentation.
#[derive(Debug, Clone)]
pub struct JointServo {
    params: ServoParams,
    /// Joint unit → SI: π/180 (deg → rad) or 1e-3 (mm → m).
    to_si: f64,
    /// Encoder count, deg or mm.
    quantum: Option<f64>,
    dt: f64,
    /// Zero-order-hold discretisation of the plant over one period.
    phi: Matrix2<f64>,
    gamma: Vector2<f64>,
    feedforward: bool,
    /// True position (rad or m) and velocity (rad/s or m/s).
    position: f64,
    velocity: f64,
    /// Σ e·T, rad·s or m·s.
    integral: f64,
    /// Encoder reading, deg or mm.
    measured: f64,
    /// The reference at the current sample instant.
    reference: Reference,
    /// The torque of the last period, N·m or N.
    torque: f64,
}

impl JointServo {
    /// A joint of `kind` with `params`, at rest at `q` (deg or mm), its reference `q`, under a
    /// controller with period `dt` (s), with feedforward.
    pub fn new(params: ServoParams, kind: JointKind, dt: f64, q: f64) -> Self {
        let to_si = match kind {
            JointKind::Revolute => std::f64::consts::PI / 180.0,
            JointKind::Prismatic => 1e-3,
        };
        let quantum = params.encoder_counts.map(|n| match kind {
            JointKind::Revolute => 360.0 / n as f64,
            JointKind::Prismatic => 1.0 / n as f64,
        });
        let (phi, gamma) = hold_discretisation(params.inertia, params.damping, dt);
        let mut servo = JointServo {
            params,
            to_si,
            quantum,
            dt,
            phi,
            gamma,
            feedforward: true,
            position: 0.0,
            velocity: 0.0,
            integral: 0.0,
            measured: 0.0,
            reference: Reference::default(),
            torque: 0.0,
        };
        servo.reset(q);
        servo
    }

    /// Turns the feedforward of the reference's velocity and acceleration on or off (on by
    /// default; off: the plain PID of eq. 10.32).
    pub fn set_feedforward(&mut self, on: bool) {
        self.feedforward = on;
    }

    /// Places the joint at rest at `q`, its reference `q`, the integral cleared.
    pub fn reset(&mut self, q: f64) {
        self.position = q * self.to_si;
        self.velocity = 0.0;
        self.integral = 0.0;
        self.measured = self.quantise(q);
        self.reference = Reference {
            q,
            qd: 0.0,
            qdd: 0.0,
        };
        self.torque = 0.0;
    }

    /// The model and gains.
    pub fn params(&self) -> &ServoParams {
        &self.params
    }

    /// The reference the next period tracks.
    pub fn reference(&self) -> Reference {
        self.reference
    }

    /// Sets the reference for the next period.
    pub fn set_reference(&mut self, reference: Reference) {
        self.reference = reference;
    }

    /// One control period: reads the sensors, computes the torque with the current reference,
    /// holds it for `dt` while the plant moves.
    pub fn step(&mut self) {
        let p = &self.params;
        let error = (self.reference.q - self.measured) * self.to_si;
        let qd = self.reference.qd * self.to_si;
        let qdd = self.reference.qdd * self.to_si;
        self.integral += error * self.dt;
        let mut torque = p.kp * error + p.ki * self.integral + p.kd * (qd - self.velocity);
        if self.feedforward {
            torque += p.inertia * qdd + p.damping * qd;
        }
        self.torque = torque;
        let state = self.phi * Vector2::new(self.position, self.velocity)
            + self.gamma * (torque - p.gravity);
        self.position = state.x;
        self.velocity = state.y;
        self.measured = self.quantise(self.position / self.to_si);
    }

    fn quantise(&self, q: f64) -> f64 {
        match self.quantum {
            Some(count) => (q / count).round() * count,
            None => q,
        }
    }

    /// The true position, deg or mm.
    pub fn position(&self) -> f64 {
        self.position / self.to_si
    }

    /// The true velocity (the tachometer's reading), deg/s or mm/s.
    pub fn velocity(&self) -> f64 {
        self.velocity / self.to_si
    }

    /// The encoder's reading, deg or mm.
    pub fn measured(&self) -> f64 {
        self.measured
    }

    /// Tracking error, reference − measured, deg or mm.
    pub fn error(&self) -> f64 {
        self.reference.q - self.measured
    }

    /// The torque held over the last period, N·m or N.
    pub fn torque(&self) -> f64 {
        self.torque
    }

    /// One encoder count, deg or mm (`None`: an exact encoder).
    pub fn quantum(&self) -> Option<f64> {
        self.quantum
    }

    /// The settling tolerance of this joint for a requested `tolerance`: at least one count.
    pub fn tolerance(&self, tolerance: f64) -> f64 {
        tolerance.max(self.quantum.unwrap_or(0.0))
    }

    /// Whether the joint is at rest at its reference: |error| within the tolerance, and moving
    /// less than ten tolerances per second.
    pub fn settled(&self, tolerance: f64) -> bool {
        let tolerance = self.tolerance(tolerance);
        self.error().abs() <= tolerance && self.velocity().abs() <= 10.0 * tolerance
    }

    /// Spectral radius of the sampled closed loop (reference still, no disturbance, encoder
    /// exact): below 1 iff the joint's servo is stable at this control period.
    ///
    /// State z_k = (θ_k, θ̇_k, I_{k−1}), I the error sum: with e_k = −θ_k, I_k = I_{k−1} − T·θ_k
    /// and τ_k = kp·e_k + ki·I_k − kd·θ̇_k, z_{k+1} = M·z_k with
    /// M = [[Φ − Γ·(kp + ki·T, kd), Γ·ki], [−T, 0, 1]].
    pub fn spectral_radius(&self) -> f64 {
        let p = &self.params;
        let gain = [p.kp + p.ki * self.dt, p.kd];
        let mut m = Matrix3::zeros();
        for row in 0..2 {
            for col in 0..2 {
                m[(row, col)] = self.phi[(row, col)] - self.gamma[row] * gain[col];
            }
            m[(row, 2)] = self.gamma[row] * p.ki;
        }
        m[(2, 0)] = -self.dt;
        m[(2, 2)] = 1.0;
        if !m.iter().all(|x| x.is_finite()) {
            return f64::INFINITY;
        }
        // A bounded Schur iteration: a loop too ill-conditioned to converge counts as unstable.
        match nalgebra::Schur::try_new(m, f64::EPSILON, 10_000) {
            Some(schur) => schur
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max),
            None => f64::INFINITY,
        }
    }
}

/// The plant J·θ̈ + B·θ̇ = u over one period T with u held: x_{k+1} = Φ·x_k + Γ·u_k, x = (θ, θ̇).
///
/// The matrix exponential of the augmented system [[A, b], [0, 0]]·T in closed form: with
/// a = B/J and E = e^{−aT},
/// Φ = [[1, (1 − E)/a], [0, E]], Γ = [(aT − (1 − E))/(a²·J), (1 − E)/(a·J)],
/// which tend to [[1, T], [0, 1]] and [T²/(2J), T/J] as a → 0 (no damping). `expm1` keeps 1 − E
/// exact for small aT; below aT = 10⁻³ the first entry of Γ uses its series
/// T²/J·(1/2 − x/6 + x²/24 − x³/120), x = aT (the next term is x⁴/720 < 2·10⁻¹⁵ of it).
fn hold_discretisation(inertia: f64, damping: f64, dt: f64) -> (Matrix2<f64>, Vector2<f64>) {
    let a = damping / inertia;
    let x = a * dt;
    if x < 1e-3 {
        let decayed = dt * (1.0 - x / 2.0 + x * x / 6.0 - x * x * x / 24.0);
        let lagged = dt * dt * (0.5 - x / 6.0 + x * x / 24.0 - x * x * x / 120.0);
        let phi = Matrix2::new(1.0, decayed, 0.0, 1.0 - a * decayed);
        (phi, Vector2::new(lagged / inertia, decayed / inertia))
    } else {
        // a·J = B: dividing by B rather than a²·J keeps extreme models from overflowing.
        let one_minus_e = -(-x).exp_m1();
        let phi = Matrix2::new(1.0, one_minus_e / a, 0.0, 1.0 - one_minus_e);
        let gamma = Vector2::new((x - one_minus_e) / a / damping, one_minus_e / damping);
        (phi, gamma)
    }
}

/// Every joint's servo, with the measured positions and errors as slices for the trace.
#[derive(Debug, Clone)]
pub struct Servo {
    joints: Vec<JointServo>,
    measured: Vec<f64>,
    errors: Vec<f64>,
    /// The reference of the next sample instant, valid when `has_next` (a motion supplied one
    /// this period).
    next: Vec<Reference>,
    has_next: bool,
}

impl Servo {
    /// The servo of `robot`'s joints (their [`ServoParams`], the nominal ones where the file
    /// gives none) at rest at `q`, period `dt`; fails when a joint's loop is unstable at `dt`.
    pub fn new(robot: &Robot, dt: f64, q: &[f64]) -> Result<Self, ServoError> {
        let joints = robot
            .joints
            .iter()
            .zip(q)
            .enumerate()
            .map(|(i, (joint, &q))| {
                let servo = JointServo::new(joint.servo_params(), joint.kind, dt, q);
                let radius = servo.spectral_radius();
                if radius.is_finite() && radius < 1.0 {
                    Ok(servo)
                } else {
                    Err(ServoError::Unstable {
                        joint: i + 1,
                        radius,
                        dt,
                    })
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut servo = Servo {
            measured: Vec::with_capacity(joints.len()),
            errors: Vec::with_capacity(joints.len()),
            next: Vec::with_capacity(joints.len()),
            joints,
            has_next: false,
        };
        servo.refresh();
        Ok(servo)
    }

    /// The joints' servos.
    pub fn joints(&self) -> &[JointServo] {
        &self.joints
    }

    /// The joints' servos, to change (tests: feedforward, disturbances).
    pub fn joints_mut(&mut self) -> &mut [JointServo] {
        &mut self.joints
    }

    /// Places the arm at rest at `q`.
    pub fn reset(&mut self, q: &[f64]) {
        for (joint, &q) in self.joints.iter_mut().zip(q) {
            joint.reset(q);
        }
        self.has_next = false;
        self.refresh();
    }

    /// The planned state at the end of this period (`q`, `qd`, `qdd` per joint): the reference
    /// from the next period on.
    pub fn set_next_reference(&mut self, q: &[f64], qd: &[f64], qdd: &[f64]) {
        self.next.clear();
        self.has_next = true;
        self.next.extend(
            q.iter()
                .zip(qd)
                .zip(qdd)
                .map(|((&q, &qd), &qdd)| Reference { q, qd, qdd }),
        );
    }

    /// Sets the velocity and acceleration of the current reference (a motion starting from the
    /// held position), keeping its position.
    pub fn set_reference_rates(&mut self, qd: &[f64], qdd: &[f64]) {
        for ((joint, &qd), &qdd) in self.joints.iter_mut().zip(qd).zip(qdd) {
            joint.reference.qd = qd;
            joint.reference.qdd = qdd;
        }
    }

    /// One control period: every joint moves under the torque computed from the current
    /// reference; then the reference becomes the one set by
    /// [`Servo::set_next_reference`], or, without one, the current position held at rest.
    pub fn step(&mut self) {
        for (i, joint) in self.joints.iter_mut().enumerate() {
            joint.step();
            let next = self.next.get(i).filter(|_| self.has_next);
            let reference = next.copied().unwrap_or(Reference {
                q: joint.reference.q,
                qd: 0.0,
                qdd: 0.0,
            });
            joint.set_reference(reference);
        }
        self.has_next = false;
        self.refresh();
    }

    fn refresh(&mut self) {
        self.measured.clear();
        self.measured
            .extend(self.joints.iter().map(JointServo::measured));
        self.errors.clear();
        self.errors
            .extend(self.joints.iter().map(JointServo::error));
    }

    /// Encoder readings, deg or mm.
    pub fn measured(&self) -> &[f64] {
        &self.measured
    }

    /// Tracking errors, reference − measured, deg or mm.
    pub fn errors(&self) -> &[f64] {
        &self.errors
    }

    /// Whether every joint is at rest within `tolerance` of its reference.
    pub fn settled(&self, tolerance: f64) -> bool {
        self.joints.iter().all(|j| j.settled(tolerance))
    }

    /// The joint farthest outside `tolerance` (from 1), its error and its tolerance.
    pub fn worst(&self, tolerance: f64) -> (usize, f64, f64) {
        self.joints
            .iter()
            .enumerate()
            .map(|(i, j)| (i + 1, j.error(), j.tolerance(tolerance)))
            .max_by(|a, b| (a.1.abs() / a.2).total_cmp(&(b.1.abs() / b.2)))
            .unwrap_or((0, 0.0, tolerance))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A joint with no feedback and no feedforward, pushed by the constant torque `torque`
    /// (a negative `gravity`).
    fn pushed(inertia: f64, damping: f64, torque: f64) -> JointServo {
        let params = ServoParams {
            inertia,
            damping,
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
            gravity: -torque,
            encoder_counts: None,
        };
        let mut servo = JointServo::new(params, JointKind::Revolute, 0.004, 0.0);
        servo.set_feedforward(false);
        servo
    }

    #[test]
    fn the_undamped_plant_moves_exactly_as_constant_acceleration() {
        // J = 4, τ = 2: θ'' = 0.5 rad/s²; after 1 s θ' = 0.5 rad/s = 28.647890 deg/s and
        // θ = 0.25 rad = 14.323945 deg, whatever the number of periods.
        let mut servo = pushed(4.0, 0.0, 2.0);
        for _ in 0..250 {
            servo.step();
        }
        assert!((servo.velocity() - 0.5f64.to_degrees()).abs() < 1e-9);
        assert!((servo.position() - 0.25f64.to_degrees()).abs() < 1e-9);
    }

    #[test]
    fn the_damped_plant_follows_its_exponential_solution() {
        // J = 2, B = 4, τ = 8 from rest: θ' = (τ/B)(1 − e^{−Bt/J}) = 2(1 − e^{−2t}),
        // θ = (τ/B)(t − (J/B)(1 − e^{−Bt/J})) = 2t − (1 − e^{−2t}). At t = 1 s:
        // θ' = 2(1 − 0.135335) = 1.729329 rad/s, θ = 2 − 0.864665 = 1.135335 rad.
        let mut servo = pushed(2.0, 4.0, 8.0);
        for _ in 0..250 {
            servo.step();
        }
        let decay = (-2.0f64).exp();
        assert!((servo.velocity().to_radians() - 2.0 * (1.0 - decay)).abs() < 1e-12);
        assert!((servo.position().to_radians() - (2.0 - (1.0 - decay))).abs() < 1e-12);
    }

    #[test]
    fn a_prismatic_joint_works_in_millimetres() {
        // m = 10 kg, no damping, 5 N: 0.5 m/s² → after 0.4 s (100 periods) 0.04 m = 40 mm.
        let params = ServoParams {
            inertia: 10.0,
            damping: 0.0,
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
            gravity: -5.0,
            encoder_counts: None,
        };
        let mut servo = JointServo::new(params, JointKind::Prismatic, 0.004, 100.0);
        servo.set_feedforward(false);
        for _ in 0..100 {
            servo.step();
        }
        assert!((servo.position() - 140.0).abs() < 1e-9);
    }

    #[test]
    fn feedforward_alone_tracks_a_constant_acceleration_reference_exactly() {
        // With θ'' = a held, the feedforward torque J·a + B·θ'_ref on the exact plant keeps
        // the joint on the parabola when it starts on it — except for the damping term, which
        // uses the reference velocity at the sample instant: so B = 0 here, and the error
        // stays at rounding level.
        let params = ServoParams {
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
            damping: 0.0,
            ..ServoParams::nominal(JointKind::Revolute)
        };
        let mut servo = JointServo::new(params, JointKind::Revolute, 0.004, 0.0);
        let a = 100.0;
        for k in 0..200 {
            let t = k as f64 * 0.004;
            servo.set_reference(Reference {
                q: 0.5 * a * t * t,
                qd: a * t,
                qdd: a,
            });
            servo.step();
            let t = t + 0.004;
            assert!((servo.position() - 0.5 * a * t * t).abs() < 1e-9, "k = {k}");
        }
    }

    #[test]
    fn an_extreme_model_is_reported_unstable() {
        // J = 1e-300 with the nominal gains (kp = 1875, B = 1): a massless damped joint, whose
        // velocity is u/B within a period, so θ_{k+1} ≈ θ_k − (kp·T/B)·θ_k = θ_k·(1 − 7.5):
        // divergent. J = 1e-320 makes 1/J overflow: a NaN loop, reported unstable too.
        for inertia in [1e-300, 1e-320] {
            let params = ServoParams {
                inertia,
                ..ServoParams::nominal(JointKind::Revolute)
            };
            let servo = JointServo::new(params, JointKind::Revolute, 0.004, 0.0);
            let radius = servo.spectral_radius();
            assert!(radius >= 1.0, "J = {inertia}: radius {radius}");
        }
    }

    #[test]
    fn the_closed_form_hold_matches_the_undamped_limit() {
        // a → 0: Φ = [[1, T], [0, 1]], Γ = [T²/(2J), T/J]; a = 1e-12 is on the series branch.
        // Φ₁₁ = e^{−aT} = 1 − 4e-15 here.
        let (phi, gamma) = hold_discretisation(2.0, 2e-12, 0.004);
        assert!((phi - Matrix2::new(1.0, 0.004, 0.0, 1.0)).abs().max() < 1e-12);
        assert!((gamma - Vector2::new(0.000004, 0.002)).abs().max() < 1e-12);
        // Both branches agree where they meet (aT = 1e-3 from either side).
        let (p1, g1) = hold_discretisation(1.0, 0.25 * (1.0 - 1e-13), 0.004);
        let (p2, g2) = hold_discretisation(1.0, 0.25 * (1.0 + 1e-13), 0.004);
        assert!(
            (p1 - p2).abs().max() < 1e-12 && (g1 - g2).abs().max() < 1e-12,
            "{p1} {p2} {g1} {g2}"
        );
    }

    #[test]
    fn a_servo_holds_its_reference_at_rest_without_a_new_one() {
        let robot = crate::robot::builtin_robot("planar3").unwrap();
        let q = robot.ready.clone();
        let mut servo = Servo::new(&robot, 0.004, &q).unwrap();
        let target: Vec<f64> = q.iter().map(|v| v + 1.0).collect();
        let zeros = vec![0.0; q.len()];
        servo.set_next_reference(&target, &zeros, &zeros);
        servo.step();
        // The first period moved under the old reference (at rest: no torque, no motion).
        assert_eq!(servo.measured(), q.as_slice());
        assert_eq!(servo.errors(), vec![1.0; q.len()].as_slice());
        for _ in 0..500 {
            servo.step();
        }
        assert!(servo.settled(FINE_TOLERANCE));
        for (m, t) in servo.measured().iter().zip(&target) {
            assert!((m - t).abs() < 1e-6);
        }
    }
}
