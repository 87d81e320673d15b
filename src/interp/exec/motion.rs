//! Motion, motion settings and gripper statements: values to motion requests for the
//! controller (spec sections 3 and 4).

use crate::ast::{Config, Expr, GripperOp, Modifier, Motion, MotionMode, Stmt, StmtKind};
use crate::geometry::{Pose, rot_z};
use crate::interp::compile::{Instr, Op};
use crate::interp::engine::{Engine, Flow, Wait};
use crate::interp::runtime_error::{RuntimeError, RuntimeErrorKind};
use crate::interp::value::Value;
use crate::kinematics::{Elbow, Shoulder, Wrist};
use crate::sim::GripCommand;
use crate::trajectory::{
    MotionKind, SpeedSetting, approach_pose, depart_pose, draw_pose, tool_draw_pose,
};

/// See [`Engine::held_motion`].
#[derive(Debug, Clone)]
pub(crate) struct HeldMotion {
    pub at: (usize, usize),
    pub kind: MotionKind,
    pub speed: Option<SpeedSetting>,
    pub blame: crate::ast::Span,
}

/// A location operand: a transformation, or a precision point (joint values).
enum Location {
    Pose(Pose),
    Joints(Vec<f64>),
}

impl Engine {
    /// Whether the motion statement `instr`, reached while the arm moves, is to be planned
    /// as a continuous-path blend out of the motion in progress (once: a blend that could not
    /// be planned leaves the statement waiting for the arm to stop). A guarded motion never
    /// blends (the program waits in it).
    pub(crate) fn may_blend(&self, instr: &Instr) -> bool {
        let Op::Stmt(stmt) = &instr.op else {
            return false;
        };
        let StmtKind::Motion { until: None, .. } = &stmt.kind else {
            return false;
        };
        let held_here = self
            .held_motion
            .as_ref()
            .is_some_and(|held| held.at == self.position());
        !held_here && self.controller.can_queue()
    }

    /// The current statement's place: call depth and program counter.
    pub(crate) fn position(&self) -> (usize, usize) {
        (self.frames.len(), self.frames.last().map_or(0, |f| f.pc))
    }

    fn location(&mut self, expr: &Expr) -> Result<Location, RuntimeError> {
        match self.eval(expr)? {
            Value::Trans(pose) => Ok(Location::Pose(pose)),
            Value::PPoint(joints) => Ok(Location::Joints(joints)),
            other => Err(RuntimeError::new(
                crate::interp::error::ValueError::TypeMismatch {
                    operation: "motion target".into(),
                    argument: 0,
                    expected: "transformation or precision point",
                    found: other.type_name(),
                },
                expr.span,
            )),
        }
    }

    fn pose(&mut self, expr: &Expr) -> Result<Pose, RuntimeError> {
        Ok(match self.location(expr)? {
            Location::Pose(pose) => pose,
            Location::Joints(q) => self.controller.pose_of(&q),
        })
    }

    fn offsets(&mut self, offsets: &[Option<Expr>]) -> Result<[f64; 3], RuntimeError> {
        let mut out = [0.0; 3];
        for (slot, offset) in out.iter_mut().zip(offsets) {
            if let Some(expr) = offset {
                *slot = self.eval_real(expr, "DRAW")?;
            }
        }
        Ok(out)
    }

    pub(crate) fn motion(
        &mut self,
        motion: &Motion,
        until: Option<&Expr>,
        stmt: &Stmt,
        line: u32,
    ) -> Result<Flow, RuntimeError> {
        self.require_robot(true, stmt.span)?;
        self.check_robot_ready(stmt.span)?;
        let at = self.position();
        let (kind, blame, speed) = match self.held_motion.take() {
            Some(held) if held.at == at => (held.kind, held.blame, held.speed),
            _ => self.motion_kind(motion, stmt)?,
        };
        // The dry run keeps the request to put the arm at its target if it is refused.
        let refused = self.is_dry_run().then(|| kind.clone());
        if refused.is_some() {
            self.dry_run_before_motion(&kind, speed);
        }
        if self.controller.is_busy() {
            // Reached while the arm moves (see `Engine::may_blend`): planned to blend out of
            // the motion in progress, the statement waits until it starts. When it cannot
            // blend, it waits for the arm to stop and starts then, as without CP (a motion
            // the planner refuses is refused then, with the arm at rest).
            if until.is_none()
                && let Some(id) = self.controller.queue_motion(kind.clone(), line, speed)
            {
                return Ok(Flow::Wait(Wait::Queued {
                    id,
                    span: stmt.span,
                    held: Box::new(HeldMotion {
                        at,
                        kind,
                        speed,
                        blame,
                    }),
                }));
            }
            self.held_motion = Some(HeldMotion {
                at,
                kind,
                speed,
                blame,
            });
            return Ok(Flow::Stay);
        }
        let started = match speed {
            Some(speed) => self.controller.start_motion_at(kind, line, speed),
            None => self.controller.start_motion(kind, line),
        };
        if let Err(error) = started {
            if refused.is_some() {
                self.motion_span = stmt.span;
            }
            return self.motion_refused(refused, error, blame, line);
        }
        if refused.is_some() {
            self.dry_run_started(stmt.span, line);
        }
        // A collision during this motion is reported at its statement.
        self.motion_span = stmt.span;
        match until {
            Some(condition) => {
                // The program waits in a guarded motion: nothing blends out of it.
                self.controller.end_at_rest();
                self.triggered = false;
                Ok(Flow::Wait(Wait::Guard {
                    condition: condition.clone(),
                }))
            }
            None => Ok(Flow::Next),
        }
    }

    /// What a motion statement asks for: the motion, the operand its errors point at, and
    /// DRIVE's own speed. Relative motions (DEPART, DRAW, TDRAW, DRIVE) are relative to where
    /// the motion in progress ends, the arm's pose when it is at rest.
    fn motion_kind(
        &mut self,
        motion: &Motion,
        stmt: &Stmt,
    ) -> Result<(MotionKind, crate::ast::Span, Option<SpeedSetting>), RuntimeError> {
        let here = self.controller.planned_pose();
        let mut speed = None;
        let (kind, blame) = match motion {
            Motion::Move { target } => match self.location(target)? {
                Location::Pose(pose) => (MotionKind::JointToPose { target: pose }, target.span),
                Location::Joints(q) => (MotionKind::Joint { target: q }, target.span),
            },
            Motion::Moves { target } => (
                MotionKind::Line {
                    target: self.pose(target)?,
                },
                target.span,
            ),
            Motion::MoveC { via, target } => (
                MotionKind::Arc {
                    via: self.pose(via)?,
                    target: self.pose(target)?,
                },
                target.span,
            ),
            Motion::Appro {
                target,
                distance,
                straight,
            } => {
                let pose = self.pose(target)?;
                let d = self.eval_real(distance, "APPRO")?;
                let goal = approach_pose(&pose, d);
                let kind = if *straight {
                    MotionKind::Line { target: goal }
                } else {
                    MotionKind::JointToPose { target: goal }
                };
                (kind, target.span)
            }
            Motion::Depart { distance, straight } => {
                let d = self.eval_real(distance, "DEPART")?;
                let goal = depart_pose(&here, d);
                let kind = if *straight {
                    MotionKind::Line { target: goal }
                } else {
                    MotionKind::JointToPose { target: goal }
                };
                (kind, distance.span)
            }
            Motion::Draw { offsets, tool } => {
                let [dx, dy, dz] = self.offsets(offsets)?;
                let goal = if *tool {
                    tool_draw_pose(&here, dx, dy, dz)
                } else {
                    draw_pose(&here, dx, dy, dz)
                };
                (MotionKind::Line { target: goal }, stmt.span)
            }
            Motion::Drive {
                joint,
                change,
                speed: percent,
            } => {
                let j = self.whole(joint, "DRIVE")?;
                let dof = self.controller.robot().dof() as i64;
                if !(1..=dof).contains(&j) {
                    return Err(RuntimeError::new(
                        RuntimeErrorKind::BadOperand {
                            what: format!("DRIVE: the robot has no joint {j}"),
                            help: format!("joints are 1..{dof}"),
                        },
                        joint.span,
                    ));
                }
                let delta = self.eval_real(change, "DRIVE")?;
                let percent = self.eval_real(percent, "DRIVE")?;
                speed = Some(SpeedSetting {
                    percent,
                    mmps: None,
                });
                let mut q = self.controller.planned_joints();
                q[(j - 1) as usize] += delta;
                (MotionKind::Joint { target: q }, change.span)
            }
            Motion::Ready => (
                MotionKind::Joint {
                    target: self.controller.robot().ready.clone(),
                },
                stmt.span,
            ),
        };
        Ok((kind, blame, speed))
    }

    /// V+: a motion, and OPENI, CLOSEI, RELAXI and GRASP, need the robot attached to the task
    /// (`attached`); the settings only that no other task has it.
    fn require_robot(&self, attached: bool, span: crate::ast::Span) -> Result<(), RuntimeError> {
        let ok = if attached {
            self.owns_robot()
        } else {
            self.robot_is_ours()
        };
        if ok {
            return Ok(());
        }
        Err(RuntimeError::new(
            RuntimeErrorKind::NotAttached {
                task: self.current_task,
                owner: match self.robot_owner {
                    Some(owner) => format!(", it is attached to task {owner}"),
                    None => ", nobody has it attached".into(),
                },
            },
            span,
        ))
    }

    pub(crate) fn setting(&mut self, stmt: &Stmt, line: u32) -> Result<Flow, RuntimeError> {
        let immediate = matches!(
            &stmt.kind,
            StmtKind::Grasp { .. }
                | StmtKind::Gripper {
                    op: GripperOp::OpenI | GripperOp::CloseI | GripperOp::RelaxI,
                    ..
                }
        );
        self.require_robot(immediate, stmt.span)?;
        match &stmt.kind {
            StmtKind::Speed {
                speed,
                rotation: _,
                modifiers,
            } => {
                let value = self.eval_real(speed, "SPEED")?;
                if !(value > 0.0 && value.is_finite()) {
                    return Err(RuntimeError::new(
                        RuntimeErrorKind::BadOperand {
                            what: format!(
                                "SPEED {value} is not a positive speed",
                                value = crate::numtext::Num(value)
                            ),
                            help: "SPEED takes a positive percentage (or mm/s with MMPS)".into(),
                        },
                        speed.span,
                    ));
                }
                let has = |m: Modifier| modifiers.contains(&m);
                let settings = self.controller.settings_mut();
                if has(Modifier::Monitor) {
                    // V+'s range: at most 100, at least 1e-6 (eV+ OS Reference Guide, SPEED).
                    settings.monitor_speed = value.clamp(crate::sim::MIN_MONITOR_SPEED, 100.0);
                    return Ok(Flow::Next);
                }
                let setting = if has(Modifier::Mmps) || has(Modifier::Ips) {
                    let mmps = if has(Modifier::Ips) {
                        value * 25.4
                    } else {
                        value
                    };
                    SpeedSetting {
                        percent: 100.0,
                        mmps: Some(mmps),
                    }
                } else {
                    SpeedSetting {
                        percent: value,
                        mmps: None,
                    }
                };
                if has(Modifier::Always) {
                    settings.speed_always = setting;
                    settings.speed_once = None;
                } else {
                    settings.speed_once = Some(setting);
                }
            }
            StmtKind::Accel {
                profile,
                accel,
                decel,
            } => {
                let profile = match profile {
                    Some(e) => Some(self.whole(e, "ACCEL profile")?),
                    None => None,
                };
                // Zero or less would never move: refused, as SPEED refuses it (V+ takes the
                // nearest extreme of 1..100 %, which turns a mistaken 0 or -5 into 1 %).
                let mut percent = |operand: &Option<Expr>| -> Result<Option<f64>, RuntimeError> {
                    let Some(e) = operand else {
                        return Ok(None);
                    };
                    let value = self.eval_real(e, "ACCEL")?;
                    if value > 0.0 && value.is_finite() {
                        Ok(Some(value))
                    } else {
                        Err(RuntimeError::new(
                            RuntimeErrorKind::BadOperand {
                                what: format!(
                                    "ACCEL {} is not a positive percentage",
                                    crate::bounds::readable(value)),
                                help: "ACCEL takes positive percentages of the maximum acceleration and deceleration (values below 1 count as 1, above 100 as 100)".into(),
                            },
                            e.span,
                        ))
                    }
                };
                let a = percent(accel)?;
                let d = percent(decel)?;
                let settings = self.controller.settings_mut();
                // V+ profiles are 0..8; one that is not defined is profile 0.
                if let Some(profile) = profile {
                    settings.profile = if (0..=8).contains(&profile) {
                        profile
                    } else {
                        0
                    };
                }
                // V+ takes the nearest extreme of an out-of-range percentage.
                if let Some(a) = a {
                    settings.accel = a.clamp(1.0, 100.0);
                }
                if let Some(d) = d {
                    settings.decel = d.clamp(1.0, 100.0);
                }
            }
            StmtKind::Config(config) => {
                let request = &mut self.controller.settings_mut().config;
                match config {
                    Config::Lefty => request.shoulder = Some(Shoulder::Lefty),
                    Config::Righty => request.shoulder = Some(Shoulder::Righty),
                    Config::Above => request.elbow = Some(Elbow::Above),
                    Config::Below => request.elbow = Some(Elbow::Below),
                    Config::Flip => request.wrist = Some(Wrist::Flip),
                    Config::NoFlip => request.wrist = Some(Wrist::NoFlip),
                }
            }
            StmtKind::Tool { location } => {
                let tool = self.eval(location)?;
                let pose = tool
                    .as_trans("TOOL", 0)
                    .map_err(|e| RuntimeError::new(e, location.span))?;
                self.controller.set_tool(*pose);
            }
            StmtKind::Base { args } => {
                let base = if args.len() == 1
                    && let Some(expr) = &args[0]
                    && let Value::Trans(pose) = self.eval(expr)?
                {
                    pose
                } else {
                    let mut v = [0.0; 4];
                    for (slot, arg) in v.iter_mut().zip(args) {
                        if let Some(expr) = arg {
                            *slot = self.eval_real(expr, "BASE")?;
                        }
                    }
                    crate::geometry::pose_from(
                        nalgebra::Vector3::new(v[0], v[1], v[2]),
                        rot_z(v[3]),
                    )
                };
                self.controller.set_base(base);
            }
            StmtKind::Tolerance {
                fine,
                always,
                tolerance,
            } => {
                let percent = match tolerance {
                    Some(expr) => {
                        let percent =
                            self.eval_real(expr, if *fine { "FINE" } else { "COARSE" })?;
                        if !(percent > 0.0 && percent.is_finite()) {
                            return Err(RuntimeError::new(
                                RuntimeErrorKind::BadOperand {
                                    what: format!("tolerance {percent} % is not positive", percent = crate::numtext::Num(percent)),
                                    help: "FINE and COARSE take a percentage of the standard tolerance, more than 0".into(),
                                },
                                expr.span,
                            ));
                        }
                        Some(percent)
                    }
                    None => None,
                };
                let settings = self.controller.settings_mut();
                // V+: the percentage becomes the default of later FINE (or COARSE) statements,
                // ALWAYS or not.
                match (fine, percent) {
                    (true, Some(p)) => settings.fine_percent = p,
                    (false, Some(p)) => settings.coarse_percent = p,
                    _ => {}
                }
                if *always {
                    settings.fine = *fine;
                    settings.fine_once = None;
                } else {
                    settings.fine_once = Some(*fine);
                }
            }
            StmtKind::MotionMode { mode, always } => {
                let settings = self.controller.settings_mut();
                let (slot, once, on) = match mode {
                    MotionMode::CpOn => (&mut settings.cp, &mut settings.cp_once, true),
                    MotionMode::CpOff => (&mut settings.cp, &mut settings.cp_once, false),
                    MotionMode::Null => (&mut settings.null, &mut settings.null_once, true),
                    MotionMode::NoNull => (&mut settings.null, &mut settings.null_once, false),
                };
                if *always {
                    *slot = on;
                    *once = None;
                } else {
                    *once = Some(on);
                }
            }
            StmtKind::Gripper { op, width } => {
                let width = match width {
                    Some(e) => Some(self.eval_real(e, "gripper width")?),
                    None => None,
                };
                let max = self.controller.gripper().options().max_opening;
                let command = match op {
                    GripperOp::Open | GripperOp::OpenI => GripCommand::To(width.unwrap_or(max)),
                    GripperOp::Close | GripperOp::CloseI => GripCommand::To(width.unwrap_or(0.0)),
                    GripperOp::Relax | GripperOp::RelaxI => GripCommand::Relax,
                };
                match op {
                    GripperOp::Open | GripperOp::Close | GripperOp::Relax => {
                        self.controller.grip_at_next_motion(command)
                    }
                    _ => {
                        self.controller.grip_now(command, line);
                        // V+: the motions wait HAND.TIME for the hand to act; RPL's jaws take
                        // their own time too, and the longer of the two counts.
                        let hand_time = self.controller.system().parameter("HAND.TIME");
                        let periods = (hand_time / self.controller.dt() - 1e-9).ceil().max(0.0);
                        let until_tick = self.controller.ticks().saturating_add(periods as u64);
                        return Ok(Flow::Wait(Wait::Gripper { until_tick }));
                    }
                }
            }
            StmtKind::Grasp { min_width, label } => {
                let minimum = self.eval_real(min_width, "GRASP")?;
                self.controller.grip_now(GripCommand::To(0.0), line);
                return Ok(Flow::Wait(Wait::Grasp {
                    minimum,
                    label: *label,
                    span: min_width.span,
                }));
            }
            _ => {}
        }
        Ok(Flow::Next)
    }
}
