//! The simulated robot controller: it owns the arm state (joints, TOOL, BASE, motion settings,
//! configuration request), the gripper, the signals and the simulated clock, and executes
//! motions through the planner one control period at a time ([`Controller::tick`]).
//!
//! Time advances only in `tick`: one call is one control period, one trace row. The
//! interpreter calls it while a statement waits (for a motion, DELAY, WAIT, the jaws);
//! statements that do not wait take no simulated time, as in V+.
//!
//! # Frames
//!
//! A location is the pose of the tool point in the world. The controller plans with an
//! *effective robot*: the robot file's model with its base and tool composed with the BASE and
//! TOOL statements,
//!
//! `world_T_tool = BASE · robot.base · A1(q1) ··· An(qn) · robot.tool · TOOL`,
//!
//! so inverse kinematics of a location solves `robot.base⁻¹ · BASE⁻¹ · loc · TOOL⁻¹ ·
//! robot.tool⁻¹` for the chain, and `HERE` (and the trace's x..roll) is the tool point with the
//! current TOOL. Precision points are joint values and bypass both.
//!
//! # Servo
//!
//! By default the arm is exactly at the planned reference every period. With
//! [`Controller::set_servo`]`(ServoMode::Pid)` the joints follow it through their servos
//! (`sim::servo`): [`Controller::joints`] and the trace's `j1..jn`/pose stay the reference (the
//! set-point the next motion is planned from), `HERE` is the pose of the encoder readings
//! ([`Controller::measured_joints`]), as V+'s HERE reads the encoders, and a motion ends only
//! when every joint has settled at its target within the FINE (or COARSE) tolerance.

use crate::cell::world::{Collision, World};
use crate::cell::{Cell, ScriptedInput};
use crate::geometry::Pose;
use crate::kinematics::{ConfigRequest, configuration, forward};
use crate::robot::Robot;
use crate::sim::gripper::{GripCommand, Gripper, GripperOptions};
use crate::sim::servo::{Servo, ServoError};
use crate::sim::signals::Signals;
use crate::sim::sink::{EventSink, NullSink, TraceSink};
use crate::sim::timescale::{Lookahead, TimeScale};
use crate::sim::{Event, EventKind, OutputError, ServoColumns, TraceSample};
mod servoed;
use servoed::Settling;
// Continuous-path blending: the CP switch, the queued next motion and the switch into it.
mod blending;
use blending::QueuedMotion;
pub use blending::{MotionEnd, SettleMode};

use crate::trajectory::{
    MotionKind, MotionRequest, PlanError, PlanOptions, Sample, Samples, SpeedSetting, Trajectory,
    plan,
};

// The controller's side of the cell's world: accessors and the world's events.
#[path = "controller_system.rs"]
mod system_state;
#[path = "controller_world.rs"]
mod world;
pub use system_state::MotionPhase;
use world::geometry_of;

/// The lowest monitor speed, percent: V+'s ("The speed cannot be set lower than 0.000001",
/// eV+ OS Reference Guide, SPEED monitor command).
pub const MIN_MONITOR_SPEED: f64 = 1e-6;

/// Settings of a controller that do not change during a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControllerOptions {
    /// Planner settings; `plan.dt` is the control period, s (default 0.004).
    pub plan: PlanOptions,
    /// The gripper.
    pub gripper: GripperOptions,
}

/// A motion that cannot be started.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum MotionError {
    /// The planner refused it (unreachable, joint limit, singular, ...).
    #[error(transparent)]
    #[diagnostic(transparent)]
    Plan(#[from] PlanError),

    /// A straight-line or circular motion asked for a configuration the arm is not in.
    #[error(
        "a straight-line motion cannot change the arm configuration from {current} to {requested}"
    )]
    #[diagnostic(
        code(rpl::runtime::illegal_configuration_change),
        help(
            "only a joint-interpolated motion (MOVE, APPRO, DEPART) can change LEFTY/RIGHTY, ABOVE/BELOW, FLIP/NOFLIP"
        )
    )]
    IllegalConfigurationChange {
        /// The configuration asked for.
        requested: String,
        /// The arm's configuration.
        current: String,
    },
}

/// SPEED, ACCEL, configuration and tolerance settings.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionSettings {
    /// `SPEED n ALWAYS` (and `SPEED n MMPS ALWAYS`): the speed of every motion.
    pub speed_always: SpeedSetting,
    /// `SPEED n` without ALWAYS: the next motion only.
    pub speed_once: Option<SpeedSetting>,
    /// Monitor speed, percent (default 100, at least [`MIN_MONITOR_SPEED`]): multiplies the
    /// program speed; a change also rescales the motion in progress (see `sim::timescale`).
    pub monitor_speed: f64,
    /// `ACCEL a, d`, percent.
    pub accel: f64,
    /// Deceleration, percent.
    pub decel: f64,
    /// `ACCEL (profile)`: 0 is V+'s square-wave acceleration (the planner's trapezoidal
    /// velocity); 1..8 are V+'s defined jerk-limited profiles, all planned with the smooth
    /// quintic law (continuous acceleration). RPL starts at 0.
    pub profile: i64,
    /// LEFTY, RIGHTY, ... for the next joint motion to a pose.
    pub config: ConfigRequest,
    /// `FINE ALWAYS` (true, the default) or `COARSE ALWAYS`: the tolerance a motion that ends
    /// at rest settles to under a servo (`--servo pid`); under the ideal servo every motion
    /// ends exactly on its target.
    pub fine: bool,
    /// `FINE` or `COARSE` without ALWAYS: the next motion only.
    pub fine_once: Option<bool>,
    /// `FINE n` / `COARSE n`: the tolerances, percent of the standard ones (default 100).
    pub fine_percent: f64,
    pub coarse_percent: f64,
    /// `CPON ALWAYS` (true, the default) / `CPOFF ALWAYS`: whether a motion may be blended
    /// into the next (with the CP switch on, see [`Controller::cp_enabled`]).
    pub cp: bool,
    /// `CPON` / `CPOFF` without ALWAYS: the next motion only.
    pub cp_once: Option<bool>,
    /// `NULL ALWAYS` (true, the default) / `NONULL ALWAYS`: whether a motion that ends at
    /// rest waits for the servos to settle.
    pub null: bool,
    /// `NULL` / `NONULL` without ALWAYS: the next motion only.
    pub null_once: Option<bool>,
}

impl Default for MotionSettings {
    fn default() -> Self {
        MotionSettings {
            speed_always: SpeedSetting::default(),
            speed_once: None,
            monitor_speed: 100.0,
            accel: 100.0,
            decel: 100.0,
            profile: 0,
            config: ConfigRequest::default(),
            fine: true,
            fine_once: None,
            fine_percent: 100.0,
            coarse_percent: 100.0,
            cp: true,
            cp_once: None,
            null: true,
            null_once: None,
        }
    }
}

impl MotionSettings {
    /// The speed the next motion will run at (program speed, before the monitor speed).
    pub fn next_speed(&self) -> SpeedSetting {
        self.speed_once.unwrap_or(self.speed_always)
    }

    /// The V+ state at the start of a program: `FINE 100 ALWAYS`, `CPON ALWAYS`,
    /// `NULL ALWAYS` (SPEED is the engine's; the CP switch is the controller's).
    pub fn reset_motion_modes(&mut self) {
        self.fine = true;
        self.fine_once = None;
        self.fine_percent = 100.0;
        self.coarse_percent = 100.0;
        self.cp = true;
        self.cp_once = None;
        self.null = true;
        self.null_once = None;
    }
}

struct ActiveMotion {
    trajectory: Trajectory,
    /// The samples still to apply, computed one per period (lazily: a motion cut short by a
    /// stop never computes the rest).
    samples: Samples,
    /// The state of the last sample applied (a buffer reused every period).
    sample: Sample,
    /// Whether `sample` holds the trajectory's velocity and acceleration at `elapsed` off the
    /// planned grid (the clock's rates for the next step).
    rates_valid: bool,
    /// Time within the trajectory of the last sample applied (the trajectory clock τ).
    elapsed: f64,
    /// How fast τ runs: a monitor SPEED change during the motion rescales it.
    clock: TimeScale,
    /// The plan ahead of τ, read once the clock runs faster than planned.
    lookahead: Lookahead,
    line: u32,
    /// How it ends: whether a next motion may blend out of it, how it settles.
    end: MotionEnd,
    /// The joints where it ends, once asked for (a Cartesian motion solves them).
    final_joints: Option<Vec<f64>>,
    /// The request it was planned by from rest, so that a blend may plan it again while its
    /// clock is at 0 (`None` for a stop or a motion entered by a blend).
    request: Option<MotionRequest>,
}

impl ActiveMotion {
    /// The motion, unless it has no sample after t = 0.
    fn new(trajectory: Trajectory, line: u32, clock: TimeScale, end: MotionEnd) -> Option<Self> {
        let mut samples = trajectory.samples();
        let mut sample = Sample::empty();
        // The sample at t = 0 is the state the arm is already in.
        samples.next_into(&mut sample);
        if samples.size_hint().0 == 0 {
            return None;
        }
        Some(ActiveMotion {
            trajectory,
            samples,
            sample,
            rates_valid: false,
            elapsed: 0.0,
            clock,
            lookahead: Lookahead::default(),
            line,
            end,
            final_joints: None,
            request: None,
        })
    }

    /// Moves `sample` one control period `dt` on at monitor speed `monitor`; whether there
    /// was a next state, and whether it is the motion's last.
    fn step(&mut self, monitor: f64, dt: f64) -> Option<bool> {
        if self.clock.on_plan(monitor) {
            if !self.samples.next_into(&mut self.sample) {
                return None;
            }
            return Some(self.samples.size_hint().0 == 0);
        }
        let trajectory = &self.trajectory;
        if !self.rates_valid {
            trajectory.sample_into(self.elapsed, &mut self.sample);
        }
        let advance = self.clock.advance(
            monitor,
            trajectory,
            &mut self.lookahead,
            (self.elapsed, &self.sample.qd, &self.sample.qdd),
            dt,
        );
        let duration = trajectory.duration();
        // The last period lands exactly on the target (possibly a shorter step of τ).
        let t = self.elapsed + advance;
        let last = t >= duration - 1e-9;
        let t = if last { duration } else { t };
        trajectory.sample_into(t, &mut self.sample);
        self.sample.t = t;
        self.rates_valid = true;
        Some(last)
    }
}

/// The simulated controller. See the module documentation.
pub struct Controller {
    robot: Robot,
    effective: Robot,
    options: ControllerOptions,
    joints: Vec<f64>,
    tool_pose: Pose,
    tool_setting: Pose,
    base_setting: Pose,
    settings: MotionSettings,
    active: Option<ActiveMotion>,
    gripper: Gripper,
    signals: Signals,
    ticks: u64,
    motions: u64,
    path_length: f64,
    trace: Box<dyn TraceSink>,
    events: Box<dyn EventSink>,
    output_error: Option<OutputError>,
    /// The cell around the arm (empty by default).
    cell: Cell,
    /// Scripted input events, in time order, and how many have been applied.
    input_script: Vec<ScriptedInput>,
    inputs_applied: usize,
    /// The cell's state: box poses, the held box, contact, sensors.
    world: World,
    /// A collision the interpreter has not taken yet.
    collision: Option<Collision>,
    /// The joint servos (`None`: the ideal servo, the arm at the reference).
    servo: Option<Servo>,
    /// A motion whose reference has ended, waiting for the joints to settle.
    settling: Option<Settling>,
    /// The first servo failure of the run.
    servo_fault: Option<ServoError>,
    /// The next motion, planned to blend out of the active one.
    queued: Option<QueuedMotion>,
    /// A queued motion that had to start from rest and could not be planned there.
    queued_failure: Option<(u64, MotionError)>,
    /// Power, calibration, the emergency stop, the system switches and parameters.
    system: crate::sim::system::SystemState,
    /// Scripted controller events, in time order, and how many have been applied.
    controller_script: Vec<crate::cell::ControllerEvent>,
    controller_applied: usize,
    /// A power loss while the arm moved, not yet taken by the interpreter.
    power_fault: Option<crate::sim::system::PowerFault>,
    /// Where the last motion is (STATE(2)).
    motion_phase: MotionPhase,
}

impl Controller {
    /// A controller with the arm at the robot's READY pose, jaws open, all signals off, time 0,
    /// output to nowhere.
    pub fn new(robot: Robot, options: ControllerOptions) -> Self {
        let joints = robot.ready.clone();
        let tool_pose = forward(&robot, &joints);
        Controller {
            effective: robot.clone(),
            robot,
            options,
            joints,
            tool_pose,
            tool_setting: Pose::identity(),
            base_setting: Pose::identity(),
            settings: MotionSettings::default(),
            active: None,
            gripper: Gripper::new(options.gripper),
            signals: Signals::default(),
            ticks: 0,
            motions: 0,
            path_length: 0.0,
            trace: Box::new(NullSink),
            events: Box::new(NullSink),
            output_error: None,
            cell: Cell::empty(),
            input_script: Vec::new(),
            inputs_applied: 0,
            world: World::new(&Cell::empty(), geometry_of(&options.gripper)),
            collision: None,
            servo: None,
            settling: None,
            servo_fault: None,
            queued: None,
            queued_failure: None,
            system: Default::default(),
            controller_script: Vec::new(),
            controller_applied: 0,
            power_fault: None,
            motion_phase: MotionPhase::None,
        }
    }

    /// Sends trace rows to `sink` from now on.
    pub fn set_trace_sink(&mut self, sink: Box<dyn TraceSink>) {
        self.trace = sink;
    }

    /// Sends events to `sink` from now on.
    pub fn set_event_sink(&mut self, sink: Box<dyn EventSink>) {
        self.events = sink;
    }

    /// Flushes both sinks; returns the first output error of the run, if any.
    pub fn finish_output(&mut self) -> Result<(), OutputError> {
        let trace = self.trace.finish();
        let events = self.events.finish();
        if let Some(err) = self.output_error.take() {
            return Err(err);
        }
        trace.and(events)
    }

    /// The robot as loaded (without TOOL and BASE).
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The robot with BASE and TOOL composed in: the model every motion is planned with.
    pub fn effective_robot(&self) -> &Robot {
        &self.effective
    }

    /// The options.
    pub fn options(&self) -> &ControllerOptions {
        &self.options
    }

    /// The control period, s.
    pub fn dt(&self) -> f64 {
        self.options.plan.dt
    }

    /// Simulated time, s: periods elapsed × dt.
    pub fn time(&self) -> f64 {
        self.ticks as f64 * self.dt()
    }

    /// Control periods elapsed.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Current joint values, deg or mm.
    pub fn joints(&self) -> &[f64] {
        &self.joints
    }

    /// Current tool pose in the world (with TOOL and BASE): `HERE`; servoed, the pose of the
    /// measured joints.
    pub fn here(&self) -> Pose {
        match &self.servo {
            // Computed when asked: HERE is read far less often than once a period.
            Some(servo) => forward(&self.effective, servo.measured()),
            None => self.tool_pose,
        }
    }

    /// The pose of joint values `q` with the current TOOL and BASE.
    pub fn pose_of(&self, q: &[f64]) -> Pose {
        forward(&self.effective, q)
    }

    /// Places the arm at `q` at rest (the REPL's teaching; tests). Drops any motion.
    pub fn set_joints(&mut self, q: Vec<f64>) {
        self.active = None;
        self.queued = None;
        self.tool_pose = forward(&self.effective, &q);
        if let Some(servo) = &mut self.servo {
            servo.reset(&q);
            self.settling = None;
        }
        self.joints = q;
    }

    /// Motion settings.
    pub fn settings(&self) -> &MotionSettings {
        &self.settings
    }

    /// Motion settings, to change.
    pub fn settings_mut(&mut self) -> &mut MotionSettings {
        &mut self.settings
    }

    /// The TOOL transformation (identity by default).
    pub fn tool(&self) -> Pose {
        self.tool_setting
    }

    /// The BASE transformation (identity by default).
    pub fn base(&self) -> Pose {
        self.base_setting
    }

    /// `TOOL t`: takes effect for the next motion; HERE changes at once.
    pub fn set_tool(&mut self, tool: Pose) {
        self.tool_setting = tool;
        self.rebuild_effective();
    }

    /// `BASE t`.
    pub fn set_base(&mut self, base: Pose) {
        self.base_setting = base;
        self.rebuild_effective();
    }

    fn rebuild_effective(&mut self) {
        self.effective.base = self.base_setting * self.robot.base;
        self.effective.tool = self.robot.tool * self.tool_setting;
        self.tool_pose = forward(&self.effective, &self.joints);
    }

    /// The gripper.
    pub fn gripper(&self) -> &Gripper {
        &self.gripper
    }

    /// OPEN / CLOSE / RELAX: acts when the next motion starts.
    pub fn grip_at_next_motion(&mut self, command: GripCommand) {
        self.gripper.set_pending(command);
    }

    /// OPENI / CLOSEI / RELAXI / GRASP: acts now (the caller has waited for the motion).
    ///
    /// Opening the jaws (or RELAX) lets go of a held box, which lands at once (a `grip` event
    /// with `held` false at the opening it was held at); closing them further on a held box
    /// does nothing (they are already closed on it).
    pub fn grip_now(&mut self, command: GripCommand, line: u32) {
        let mut released = false;
        if self.world.held().is_some() {
            let opens = match command {
                GripCommand::To(width) => width > self.gripper.opening() + 1e-9,
                GripCommand::Relax => true,
            };
            if !opens {
                self.grip_event(line);
                return;
            }
            self.world.release();
            self.grip_event(line);
            released = true;
        }
        self.gripper.command(command);
        if !self.gripper.is_moving() && !released {
            self.grip_event(line);
        }
    }

    fn grip_event(&mut self, line: u32) {
        let opening = self.gripper.opening();
        let held = self.world.held_reading();
        self.record(line, EventKind::Grip { opening, held });
    }

    /// Signals.
    pub fn signals(&self) -> &Signals {
        &self.signals
    }

    /// Switches a signal; records a `signal` event when its state changes.
    pub fn set_signal(&mut self, number: i64, on: bool, line: u32) {
        if self.signals.set(number, on) {
            self.record(line, EventKind::Signal { signal: number, on });
        }
    }

    /// The cell around the arm.
    pub fn cell(&self) -> &Cell {
        &self.cell
    }

    /// Puts the arm in `cell` (before a run starts): its scripted input events replace the
    /// input script.
    pub fn set_cell(&mut self, cell: Cell) {
        self.set_input_script(cell.events.clone());
        self.set_controller_start(cell.controller, cell.controller_events.clone());
        self.world = World::new(&cell, geometry_of(&self.options.gripper));
        self.collision = None;
        self.cell = cell;
    }

    /// Scripted input events (a cell's `[[events]]`): each switches its input signal at the
    /// first control period whose time is at or after its `t`. Replaces any earlier script;
    /// events already past are applied at the next period.
    pub fn set_input_script(&mut self, mut script: Vec<ScriptedInput>) {
        // A stable sort keeps the file's order for events at the same time.
        script.sort_by(|a, b| a.t.total_cmp(&b.t));
        self.input_script = script;
        self.inputs_applied = 0;
    }

    fn apply_scripted_inputs(&mut self, line: u32) {
        // Half a period of slack so that t = k·dt written in a file lands on period k.
        let now = self.time() + 0.5 * self.dt();
        while let Some(input) = self.input_script.get(self.inputs_applied).copied() {
            if input.t >= now {
                break;
            }
            self.inputs_applied += 1;
            self.set_signal(input.signal, input.on, line);
        }
    }

    /// Number of motions started.
    pub fn motions(&self) -> u64 {
        self.motions
    }

    /// Length of the path of the tool point so far, mm (summed over control periods).
    pub fn path_length(&self) -> f64 {
        self.path_length
    }

    /// Whether a motion is in progress.
    pub fn is_moving(&self) -> bool {
        self.active.is_some() || self.settling.is_some()
    }

    /// Whether the arm or the jaws are moving.
    pub fn is_busy(&self) -> bool {
        self.is_moving() || self.gripper.is_moving()
    }

    /// The source line of the motion in progress.
    pub fn motion_line(&self) -> Option<u32> {
        self.active
            .as_ref()
            .map(|m| m.line)
            .or(self.settling.map(|s| s.line))
    }

    /// Records an event at the current time.
    pub fn record(&mut self, line: u32, kind: EventKind) {
        let event = Event {
            t: self.time(),
            line,
            kind,
        };
        if let Err(err) = self.events.event(&event) {
            self.output_error.get_or_insert(err);
        }
    }

    /// Writes the trace row of the current state (the t = 0 row at the start of a run).
    pub fn write_sample(&mut self, line: u32) {
        let line = self.motion_line().unwrap_or(line);
        let sample = TraceSample {
            t: self.time(),
            joints: &self.joints,
            tool: &self.tool_pose,
            hand: self.gripper.opening(),
            line,
            servo: self.servo.as_ref().map(|servo| ServoColumns {
                measured: servo.measured(),
                error: servo.errors(),
            }),
        };
        if let Err(err) = self.trace.sample(&sample) {
            self.output_error.get_or_insert(err);
        }
    }

    /// Starts a motion of `kind` with the current settings (consuming a one-shot SPEED and the
    /// configuration request); a pending OPEN/CLOSE/RELAX acts now. `line` is the statement's
    /// source line, for the trace. The caller makes sure no motion is in progress.
    pub fn start_motion(&mut self, kind: MotionKind, line: u32) -> Result<(), MotionError> {
        let speed = self.settings.next_speed();
        self.start_motion_at(kind, line, speed)
    }

    /// [`Controller::start_motion`] at a given program speed (DRIVE's own speed).
    pub fn start_motion_at(
        &mut self,
        kind: MotionKind,
        line: u32,
        speed: SpeedSetting,
    ) -> Result<(), MotionError> {
        let straight = matches!(kind, MotionKind::Line { .. } | MotionKind::Arc { .. });
        if straight && !self.settings.config.is_empty() {
            let current = configuration(&self.effective, &self.joints);
            if !self.settings.config.accepts(current.as_ref()) {
                return Err(MotionError::IllegalConfigurationChange {
                    requested: self.settings.config.to_string(),
                    current: current.map(|c| c.to_string()).unwrap_or_default(),
                });
            }
        }
        let request = self.request_for(kind, speed);
        self.start_request(&request, line)?;
        self.settings.speed_once = None;
        self.settings.config = ConfigRequest::default();
        Ok(())
    }

    /// The request for a motion of `kind` at program speed `speed` with the current settings
    /// (the monitor speed applied).
    fn request_for(&self, kind: MotionKind, speed: SpeedSetting) -> MotionRequest {
        let monitor = self.settings.monitor_speed / 100.0;
        let mut request = MotionRequest::new(kind);
        request.speed = SpeedSetting {
            percent: speed.percent * monitor,
            mmps: speed.mmps.map(|v| v * monitor),
        };
        request.accel_percent = self.settings.accel;
        request.decel_percent = self.settings.decel;
        request.profile = if self.settings.profile == 0 {
            crate::trajectory::Profile::Trapezoid
        } else {
            crate::trajectory::Profile::Quintic
        };
        request.config = self.settings.config;
        request
    }

    /// Plans `request` from the current joints with the effective robot and starts it.
    pub fn start_request(&mut self, request: &MotionRequest, line: u32) -> Result<(), MotionError> {
        let trajectory = plan(&self.effective, &self.joints, request, &self.options.plan)?;
        self.motions += 1;
        if let Some(command) = self.gripper.take_pending() {
            self.grip_now(command, line);
        }
        let clock = TimeScale::new(self.settings.monitor_speed);
        self.servo_motion_start(&trajectory);
        let end = self.take_motion_end();
        self.active = ActiveMotion::new(trajectory, line, clock, end);
        if let Some(active) = &mut self.active {
            active.request = Some(request.clone());
        }
        self.motion_phase = MotionPhase::Moving;
        Ok(())
    }

    /// Ends the motion in progress early, braking on its path within the robot's limits (the
    /// planner's stop). The stop itself takes control periods; `is_moving` stays true until
    /// the arm is at rest. Used for UNTIL, REACTI and abort.
    pub fn stop_motion(&mut self) {
        /// Below this clock rate a stop brakes from the arm's actual velocity (see below).
        const SLOW_STOP_RATE: f64 = 1e-3;
        // A motion queued to blend out of this one is dropped with it.
        self.queued = None;
        if let Some(active) = self.active.take() {
            let rate = active.clock.rate();
            // A stop ends at rest, and settles as the motion it stops would have.
            let end = MotionEnd {
                blend_out: false,
                ..active.end
            };
            // Far slower than planned (a monitor speed of a thousandth of the plan's, V+ allows
            // down to 1e-6 %), the stop played on the motion's clock would last as much longer:
            // days of braking from a crawl. It starts at the arm's actual velocity instead,
            // a thousandth of the plan's at most, and stops within a few periods.
            self.active = if !(SLOW_STOP_RATE..=1.0).contains(&rate) {
                // Faster than planned: the stop starts at the arm's actual velocity (rate
                // times the plan's) and brakes at its own planned pace.
                let stop = active.trajectory.stop_from_scaled(active.elapsed, rate);
                let clock = TimeScale::new(self.settings.monitor_speed);
                ActiveMotion::new(stop, active.line, clock, end)
            } else {
                // The stop runs on the motion's clock: it starts at the arm's actual velocity.
                let stop = active.trajectory.stop_from(active.elapsed);
                ActiveMotion::new(stop, active.line, active.clock, end)
            };
        }
    }

    /// Brakes the motion in progress and records a `stop` event with `reason`.
    pub fn abort_motion(&mut self, reason: &str, line: u32) {
        if self.is_moving() {
            self.motion_phase = if matches!(reason, "reacti" | "brake") {
                MotionPhase::Braked
            } else {
                MotionPhase::Halted
            };
            self.stop_motion();
            self.record(
                line,
                EventKind::Stop {
                    reason: reason.to_string(),
                },
            );
        }
    }

    /// Advances one control period: the arm along the active trajectory, the jaws toward their
    /// target; then writes one trace row. `line` is the waiting statement's line, used when no
    /// motion is in progress.
    pub fn tick(&mut self, line: u32) {
        self.ticks += 1;
        if self.inputs_applied < self.input_script.len() {
            let at = self.motion_line().unwrap_or(line);
            self.apply_scripted_inputs(at);
        }
        if self.controller_events_pending() {
            let at = self.motion_line().unwrap_or(line);
            self.apply_controller_events(at);
        }
        let mut finished = false;
        let monitor = self.settings.monitor_speed;
        let dt = self.dt();
        if let Some(active) = &mut self.active {
            match active.step(monitor, dt) {
                Some(last) => {
                    let sample = &active.sample;
                    active.elapsed = sample.t;
                    if let Some(servo) = &mut self.servo {
                        servo.set_next_reference(&sample.q, &sample.qd, &sample.qdd);
                    }
                    self.joints.clear();
                    self.joints.extend_from_slice(&sample.q);
                    let previous = self.tool_pose.translation.vector;
                    self.tool_pose = sample.tool_pose;
                    self.path_length += (self.tool_pose.translation.vector - previous).norm();
                    finished = last;
                }
                // The planner checked every sample, so the samples do not end early; if they
                // did, the motion ends where it is.
                None => finished = true,
            }
        }
        finished = self.servo_period(finished);
        // What touches the cell is the arm where it is: under a servo the measured joints.
        let tool = self.here();
        let at = self.motion_line().unwrap_or(line);
        let before = self.gripper.opening();
        let mut rested = self.gripper.tick(dt);
        let after = self.gripper.opening();
        if after < before
            && let Some(width) = self.world.try_grip(&tool, before, after)
        {
            self.gripper.stop_at(width);
            rested = true;
        }
        if rested {
            self.grip_event(at);
        }
        self.world.step(&tool, self.gripper.opening());
        self.world_events(at);
        self.write_sample(line);
        if finished {
            self.active = None;
            // A blend starts before the motion it leaves ends; a queued motion still here
            // could not be entered (BRAKE, a monitor speed change) and starts from rest.
            if self.queued.is_some() && self.settling.is_none() {
                self.start_queued_from_rest();
            }
        } else if self.queued.is_some() && self.active.is_some() {
            self.enter_queued();
        } else if self.queued.is_some() && self.settling.is_none() {
            self.start_queued_from_rest();
        }
    }
}

#[cfg(test)]
mod tests;
