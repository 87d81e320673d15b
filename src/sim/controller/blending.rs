//! The controller's side of continuous-path motion (V+ `CP`): the CP system switch, how each
//! motion ends (CPON/CPOFF, FINE/COARSE, NULL/NONULL, one-shot or ALWAYS), the next motion
//! planned while one runs and queued to blend out of it (`trajectory::plan_blend`), and the
//! switch into it when the blend starts.
//!
//! One motion may be queued behind the active one. It is entered in `tick` at the blend's
//! start: the active motion becomes the blended trajectory (whose first samples are the
//! blend), a `blend` event is recorded, and a pending OPEN/CLOSE/RELAX acts, as at any
//! motion's start. The trace's `line` is then the entered motion's.

use super::{ActiveMotion, Controller, MotionError};
use crate::geometry::Pose;
use crate::kinematics::configuration;
use crate::sim::EventKind;
use crate::sim::servo::{COARSE_TOLERANCE, FINE_TOLERANCE};
use crate::trajectory::{Blend, MotionKind, MotionRequest, SpeedSetting, plan, plan_blend};

use super::TimeScale;

/// How a motion that ends at rest settles under a servo (FINE/COARSE, NULL/NONULL).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettleMode {
    /// FINE (true) or COARSE.
    pub fine: bool,
    /// The tolerance, percent of the standard FINE or COARSE one.
    pub percent: f64,
    /// NULL (true): the motion ends when every joint has settled within the tolerance;
    /// NONULL: when its reference ends.
    pub null: bool,
}

impl SettleMode {
    /// The tolerance, deg or mm (FINE 0.01, COARSE 0.05 at 100 %).
    pub fn tolerance(&self) -> f64 {
        let standard = if self.fine {
            FINE_TOLERANCE
        } else {
            COARSE_TOLERANCE
        };
        standard * self.percent / 100.0
    }
}

/// How a motion ends, fixed when it starts (the one-shot settings taken).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionEnd {
    /// Whether the next motion may blend out of it (CP switch on and CPON, not a guarded
    /// motion or a stop).
    pub blend_out: bool,
    /// How it settles where it ends at rest.
    pub settle: SettleMode,
}

/// The next motion, planned to blend out of the active one.
pub(super) struct QueuedMotion {
    blend: Blend,
    /// The request it was planned by, at monitor speed `monitor`.
    request: MotionRequest,
    monitor: f64,
    line: u32,
    /// Its number in [`Controller::motions`] once started.
    id: u64,
    end: MotionEnd,
    /// The blend cannot be entered any more (BRAKE stopped the active motion, or a monitor
    /// speed change took its clock off the plan): the motion is planned again from where the
    /// arm comes to rest, and starts from there.
    from_rest: bool,
}

impl Controller {
    /// The CP system switch: whether consecutive motions blend (on by default).
    /// The switch is the system state's `CP` (`crate::sim::system`), so ENABLE, DISABLE and
    /// SWITCH, from programs and the monitor, all set and read this one switch.
    pub fn cp_enabled(&self) -> bool {
        self.system.switch("CP", None)
    }

    /// `ENABLE CP` / `DISABLE CP`. Disabled, every motion ends at rest, whatever CPON says;
    /// a blend already planned still takes place.
    pub fn set_cp(&mut self, on: bool) {
        self.system.set_switch("CP", None, on);
    }

    /// How the next motion will end, taking the one-shot CPON/CPOFF, FINE/COARSE and
    /// NULL/NONULL.
    pub(super) fn take_motion_end(&mut self) -> MotionEnd {
        let cp_switch = self.cp_enabled();
        let settings = &mut self.settings;
        let cp = settings.cp_once.take().unwrap_or(settings.cp);
        let fine = settings.fine_once.take().unwrap_or(settings.fine);
        let null = settings.null_once.take().unwrap_or(settings.null);
        MotionEnd {
            blend_out: cp_switch && cp,
            settle: SettleMode {
                fine,
                percent: if fine {
                    settings.fine_percent
                } else {
                    settings.coarse_percent
                },
                null,
            },
        }
    }

    /// How the motion in progress ends (settling: the last one's, also after it ended).
    pub fn motion_end(&self) -> Option<MotionEnd> {
        self.active.as_ref().map(|a| a.end)
    }

    /// Makes the motion in progress end at rest (a guarded motion: the program waits in it).
    pub fn end_at_rest(&mut self) {
        if let Some(active) = &mut self.active {
            active.end.blend_out = false;
        }
    }

    /// Whether a motion statement reached now may be planned to blend out of the motion in
    /// progress ([`Controller::queue_motion`]): the CP switch on, a motion in progress that
    /// may be blended out of, on its planned clock, and none queued yet.
    pub fn can_queue(&self) -> bool {
        self.cp_enabled()
            && self.queued.is_none()
            && self.settling.is_none()
            && self.active.as_ref().is_some_and(|active| {
                active.end.blend_out && active.clock.on_plan(self.settings.monitor_speed)
            })
    }

    /// The number (as [`Controller::motions`] will count it) of the motion queued to blend out
    /// of the active one, if any.
    pub fn queued_motion(&self) -> Option<u64> {
        self.queued.as_ref().map(|q| q.id)
    }

    fn active_final_joints(&mut self) -> Option<Vec<f64>> {
        let active = self.active.as_mut()?;
        Some(
            active
                .final_joints
                .get_or_insert_with(|| active.trajectory.final_joints())
                .clone(),
        )
    }

    /// Where the arm will be when the motion in progress (or the one queued after it) has
    /// ended: the joints the next motion starts from, now when it is at rest.
    pub fn planned_joints(&mut self) -> Vec<f64> {
        if let Some(queued) = &self.queued {
            return queued.blend.trajectory.final_joints();
        }
        self.active_final_joints()
            .unwrap_or_else(|| self.joints.clone())
    }

    /// The tool pose at [`Controller::planned_joints`] (with TOOL and BASE): what DEPART, DRAW
    /// and TDRAW are relative to.
    pub fn planned_pose(&mut self) -> Pose {
        if self.active.is_none() {
            return self.here();
        }
        let q = self.planned_joints();
        self.pose_of(&q)
    }

    /// Plans a motion of `kind` (at `speed`, else the next motion's speed) from where the
    /// motion in progress ends and queues it to blend out of it. `Some(number)` when queued
    /// (the one-shot settings are then taken, as a start takes them); `None`, changing
    /// nothing, when it cannot blend (see [`Controller::can_queue`] and
    /// `trajectory::plan_blend`) or cannot be planned: the caller waits for the arm to stop
    /// and starts it then, which reports any error as before.
    pub fn queue_motion(
        &mut self,
        kind: MotionKind,
        line: u32,
        speed: Option<SpeedSetting>,
    ) -> Option<u64> {
        if !self.can_queue() {
            return None;
        }
        let start = self.active_final_joints()?;
        let straight = matches!(kind, MotionKind::Line { .. } | MotionKind::Arc { .. });
        if straight && !self.settings.config.is_empty() {
            let current = configuration(&self.effective, &start);
            if !self.settings.config.accepts(current.as_ref()) {
                return None;
            }
        }
        let speed = speed.unwrap_or_else(|| self.settings.next_speed());
        let request = self.request_for(kind, speed);
        let next = plan(&self.effective, &start, &request, &self.options.plan).ok()?;
        let active = self.active.as_ref()?;
        let mut blend = plan_blend(
            &active.trajectory,
            active.request.as_ref(),
            active.elapsed,
            &next,
            &request,
            &self.options.plan,
        )
        .ok()?;
        if let Some(gentler) = blend.replaces_previous.take()
            && let Some(active) = self.active.as_mut()
        {
            // Nothing of it has run yet: the arm follows its gentler plan from now on.
            active.final_joints = None;
            active.samples = gentler.samples();
            active.samples.next_into(&mut active.sample);
            active.trajectory = gentler;
        }
        self.settings.speed_once = None;
        self.settings.config = Default::default();
        let end = self.take_motion_end();
        let id = self.motions + 1;
        self.queued = Some(QueuedMotion {
            blend,
            request,
            monitor: self.settings.monitor_speed,
            line,
            id,
            end,
            from_rest: false,
        });
        Some(id)
    }

    /// `BRAKE`: the motion in progress stops on its path (a `stop` event); a motion queued to
    /// blend out of it starts from where the arm comes to rest instead (planned again there).
    /// The program does not wait.
    pub fn brake(&mut self, line: u32) {
        if !self.is_moving() {
            return;
        }
        let queued = self.queued.take();
        self.abort_motion("brake", line);
        self.queued = queued.map(|q| QueuedMotion {
            from_rest: true,
            ..q
        });
    }

    /// A queued motion whose active motion has ended without entering it: planned from the
    /// joints the arm is at and started (a planning failure is kept for the engine, see
    /// [`Controller::take_queued_failure`]).
    pub(super) fn start_queued_from_rest(&mut self) {
        let Some(mut queued) = self.queued.take() else {
            return;
        };
        let scale = self.settings.monitor_speed / queued.monitor;
        queued.request.speed.percent *= scale;
        queued.request.speed.mmps = queued.request.speed.mmps.map(|v| v * scale);
        match plan(
            &self.effective,
            &self.joints,
            &queued.request,
            &self.options.plan,
        ) {
            Ok(trajectory) => {
                self.motions += 1;
                if let Some(command) = self.gripper.take_pending() {
                    self.grip_now(command, queued.line);
                }
                let clock = TimeScale::new(self.settings.monitor_speed);
                self.servo_motion_start(&trajectory);
                self.active = ActiveMotion::new(trajectory, queued.line, clock, queued.end);
                if let Some(active) = &mut self.active {
                    active.request = Some(queued.request);
                }
                self.motion_phase = super::MotionPhase::Moving;
            }
            Err(err) => self.queued_failure = Some((queued.id, err.into())),
        }
    }

    /// A queued motion that could not be planned when it had to start from rest: its number
    /// and the error, taken.
    pub fn take_queued_failure(&mut self) -> Option<(u64, MotionError)> {
        self.queued_failure.take()
    }

    /// After a period: enters the queued motion when the active one's clock has reached the
    /// blend's start; when the clock has left the plan (a monitor speed change), the queued
    /// motion starts from rest after the active one instead.
    pub(super) fn enter_queued(&mut self) {
        let (Some(active), Some(queued)) = (&self.active, &self.queued) else {
            return;
        };
        if queued.from_rest {
            return;
        }
        if !active.clock.on_plan(self.settings.monitor_speed) {
            if let Some(queued) = &mut self.queued {
                queued.from_rest = true;
            }
            return;
        }
        if active.elapsed < queued.blend.start - 1e-9 {
            return;
        }
        let Some(queued) = self.queued.take() else {
            return;
        };
        let Some(left) = self.active.take() else {
            return;
        };
        // The blend starts in the state the arm is in (the planner's promise).
        debug_assert!(
            queued.blend.trajectory.samples().next().is_some_and(|s| s
                .q
                .iter()
                .zip(&self.joints)
                .all(|(a, b)| (a - b).abs() < 1e-6)),
            "a blend that does not start where the arm is"
        );
        self.motions += 1;
        let overlap = queued.blend.overlap;
        self.active =
            ActiveMotion::new(queued.blend.trajectory, queued.line, left.clock, queued.end);
        self.record(
            queued.line,
            EventKind::Blend {
                from: left.line,
                overlap,
            },
        );
        if let Some(command) = self.gripper.take_pending() {
            self.grip_now(command, queued.line);
        }
    }
}
