//! The engine's dry-run mode (`rpl check`'s dry run, `crate::dryrun`): a motion the planner
//! refuses, and a collision of the gripper or the part it holds, are recorded instead of
//! ending the program, and the program goes on.
//!
//! A refused motion puts the arm at the motion's target where that target is reachable (the
//! joint target within the limits; a pose solved near the arm, in the requested configuration
//! or, failing that, in any), else leaves it where it is, and takes no simulated time. The
//! settings the motion would have consumed (a one-shot SPEED, the configuration request, a
//! pending OPEN/CLOSE/RELAX) are consumed as if it had run, by a zero-length joint motion at
//! the place the arm was put. A collision lets the motion go on through the object; the world
//! reports each object once as the collision starts.
//!
//! Outside dry-run mode none of this runs and the engine behaves exactly as before.

use crate::ast::Span;
use crate::cell::world::Collision;
use crate::interp::engine::{Engine, Flow};
use crate::interp::runtime_error::{CallSite, RuntimeError, RuntimeErrorKind};
use crate::kinematics::{ConfigRequest, solve_all, solve_near};
use crate::sim::MotionError;
use crate::trajectory::{MotionKind, MotionRequest, SpeedSetting};

/// What the dry run does where the program does not choose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DryRunSettings {
    /// The configuration every joint-interpolated motion to a pose asks for when the program
    /// asks for none (`rpl check --configs all` tries each one).
    pub config: Option<ConfigRequest>,
}

/// Where a refused motion left the arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Placement {
    /// At the motion's target (the dry run goes on from there).
    AtTarget,
    /// Where it was: the target itself is not reachable.
    Stayed,
}

/// One thing the engine recorded in dry-run mode instead of failing.
#[derive(Debug, Clone)]
pub enum DryRunRecord {
    /// A motion the planner refused: the error (located at the statement's target) and what
    /// the dry run did with the arm.
    MotionRefused {
        /// The planner's error, with its place and call chain.
        error: RuntimeError,
        /// The motion that was asked for.
        kind: MotionKind,
        /// The joints it would have started from.
        start: Vec<f64>,
        /// The configuration requested for it.
        config: ConfigRequest,
        /// Where the arm was put.
        placement: Placement,
    },
    /// A motion started: what the planner was asked (the request as the controller built
    /// it, from the joints it started at), for the dry run's own analysis of the motion.
    MotionStarted {
        /// The request.
        request: MotionRequest,
        /// The joints at the start.
        start: Vec<f64>,
        /// The motion statement.
        span: Span,
        /// Its line.
        line: u32,
        /// The program it is in.
        program: String,
        /// The calls that led there, outermost first.
        calls: Vec<CallSite>,
    },
    /// A statement that does what V+ does but likely not what was meant (a warning).
    Advice(DryRunAdvice),
    /// The gripper or the held part went into an object (`rpl::runtime::collision`), at the
    /// statement of the motion in progress.
    Collision {
        /// The error the run would have stopped with.
        error: RuntimeError,
        /// Simulated time, s.
        t: f64,
    },
}

/// Worth a warning in the dry run, and nothing at all in a run (V+ does it without a word).
#[derive(Debug, Clone)]
pub struct DryRunAdvice {
    /// The dry run's code (`rpl::dryrun::*`).
    pub code: &'static str,
    /// What happened and what to do (message and help), located with its call chain.
    pub error: RuntimeError,
    /// Simulated time, s.
    pub t: f64,
}

/// The engine's dry-run state.
#[derive(Debug, Default)]
pub(crate) struct DryRunState {
    settings: DryRunSettings,
    records: Vec<DryRunRecord>,
    /// The request of the motion being started, until it has started.
    pending: Option<(MotionRequest, Vec<f64>)>,
}

impl Engine {
    /// Turns dry-run mode on (see the module documentation) with `settings`.
    pub fn set_dry_run(&mut self, settings: DryRunSettings) {
        self.dry_run = Some(Box::new(DryRunState {
            settings,
            records: Vec::new(),
            pending: None,
        }));
    }

    /// Whether dry-run mode is on.
    pub fn is_dry_run(&self) -> bool {
        self.dry_run.is_some()
    }

    /// The records since the last call, in the order they happened.
    pub fn take_dry_run_records(&mut self) -> Vec<DryRunRecord> {
        self.dry_run
            .as_mut()
            .map(|state| std::mem::take(&mut state.records))
            .unwrap_or_default()
    }

    /// Before a motion of `kind` starts at program speed `speed` (DRIVE's own, else the
    /// settings'): in dry-run mode, the configuration to try where the program asks for none,
    /// and the request the controller is about to plan, kept for [`DryRunRecord::MotionStarted`].
    pub(crate) fn dry_run_before_motion(&mut self, kind: &MotionKind, speed: Option<SpeedSetting>) {
        let Some(state) = self.dry_run.as_mut() else {
            return;
        };
        let settings = self.controller.settings_mut();
        if let Some(config) = state.settings.config
            && matches!(kind, MotionKind::JointToPose { .. })
            && settings.config.is_empty()
        {
            settings.config = config;
        }
        // As `Controller::start_motion_at` builds it.
        let speed = speed.unwrap_or_else(|| settings.next_speed());
        let monitor = settings.monitor_speed / 100.0;
        let mut request = MotionRequest::new(kind.clone());
        request.speed = SpeedSetting {
            percent: speed.percent * monitor,
            mmps: speed.mmps.map(|v| v * monitor),
        };
        request.accel_percent = settings.accel;
        request.decel_percent = settings.decel;
        request.config = settings.config;
        // A motion reached while the arm moves starts (blended or not) where that one ends.
        let start = if self.controller.is_busy() {
            self.controller.planned_joints()
        } else {
            self.controller.joints().to_vec()
        };
        state.pending = Some((request, start));
    }

    /// After the motion announced by [`Engine::dry_run_before_motion`] started.
    pub(crate) fn dry_run_started(&mut self, span: Span, line: u32) {
        let program = self
            .frames
            .last()
            .map(|f| f.program.name.clone())
            .unwrap_or_default();
        let calls = self.call_sites();
        if let Some(state) = self.dry_run.as_mut()
            && let Some((request, start)) = state.pending.take()
        {
            state.records.push(DryRunRecord::MotionStarted {
                request,
                start,
                span,
                line,
                program,
                calls,
            });
        }
    }

    /// The calls that led to the current statement, outermost first.
    pub fn call_sites(&self) -> Vec<CallSite> {
        self.frames
            .iter()
            .filter_map(|f| f.called_from.clone())
            .collect()
    }

    /// A motion that could not start: outside dry-run mode the program's error; in it, the
    /// error is recorded, the arm put at the target where it can be, and the program goes on.
    pub(crate) fn motion_refused(
        &mut self,
        kind: Option<MotionKind>,
        error: MotionError,
        blame: Span,
        line: u32,
    ) -> Result<Flow, RuntimeError> {
        let error = RuntimeError::new(error, blame);
        let Some(kind) = kind.filter(|_| self.dry_run.is_some()) else {
            return Err(error);
        };
        let error = self.locate(error);
        if let Some(state) = self.dry_run.as_mut() {
            state.pending = None;
        }
        let start = self.controller.joints().to_vec();
        let config = self.controller.settings().config;
        let target = self.reachable_target(&kind);
        let placement = match target {
            Some(q) => {
                self.controller.set_joints(q.clone());
                // Consumes the one-shot settings and acts a pending OPEN/CLOSE, as the motion
                // would have; it has zero length, so it takes no time.
                let _ = self
                    .controller
                    .start_motion(MotionKind::Joint { target: q }, line);
                Placement::AtTarget
            }
            None => {
                let settings = self.controller.settings_mut();
                settings.speed_once = None;
                settings.config = ConfigRequest::default();
                Placement::Stayed
            }
        };
        if let Some(state) = &mut self.dry_run {
            state.records.push(DryRunRecord::MotionRefused {
                error,
                kind,
                start,
                config,
                placement,
            });
        }
        Ok(Flow::Next)
    }

    /// A collision the world reported: outside dry-run mode the program's error; in it, it is
    /// recorded and `result` (what the step did) stands.
    pub(crate) fn collision_found(
        &mut self,
        hit: Collision,
        result: Result<Flow, RuntimeError>,
    ) -> Result<Flow, RuntimeError> {
        let error = RuntimeError::new(
            RuntimeErrorKind::Collision {
                object: hit.object,
                cell: self.controller.cell().origin.clone(),
                depth: hit.depth,
            },
            self.motion_span,
        );
        if self.dry_run.is_none() {
            return Err(error);
        }
        let error = self.locate(error);
        let t = self.controller.time();
        if let Some(state) = &mut self.dry_run {
            state.records.push(DryRunRecord::Collision { error, t });
        }
        result
    }

    /// In dry-run mode, records a warning `code` with `kind`'s message and help at `span`;
    /// outside it, nothing.
    pub(crate) fn dry_run_advice(
        &mut self,
        code: &'static str,
        kind: RuntimeErrorKind,
        span: Span,
    ) {
        if self.dry_run.is_none() {
            return;
        }
        let error = self.locate(RuntimeError::new(kind, span));
        let t = self.controller.time();
        if let Some(state) = &mut self.dry_run {
            state
                .records
                .push(DryRunRecord::Advice(DryRunAdvice { code, error, t }));
        }
    }

    /// The joints of the motion's target, where it is reachable within the limits.
    fn reachable_target(&self, kind: &MotionKind) -> Option<Vec<f64>> {
        let robot = self.controller.effective_robot();
        let joints = self.controller.joints();
        let within = |q: &[f64]| {
            q.len() == robot.dof()
                && q.iter()
                    .zip(&robot.joints)
                    .all(|(v, j)| v.is_finite() && j.within_limits(*v))
        };
        let pose = match kind {
            MotionKind::Joint { target } | MotionKind::JointVia { target, .. } => {
                return within(target).then(|| target.clone());
            }
            MotionKind::JointToPose { target }
            | MotionKind::Line { target }
            | MotionKind::Arc { target, .. } => target,
        };
        let request = self.controller.settings().config;
        if let Ok(solution) = solve_near(robot, pose, joints, &request) {
            return Some(solution.joints);
        }
        // Reachable in another configuration: the nearest solution.
        let distance =
            |q: &[f64]| -> f64 { q.iter().zip(joints).map(|(a, b)| (a - b).abs()).sum() };
        solve_all(robot, pose)
            .ok()?
            .into_iter()
            .map(|s| s.joints)
            .filter(|q| within(q))
            .min_by(|a, b| distance(a).total_cmp(&distance(b)))
    }
}
