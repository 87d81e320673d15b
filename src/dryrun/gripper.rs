//! Gripper logic in the dry run: jaws that close on nothing where the program then carries
//! the part it thinks it holds, and parts let go with nothing close under them.
//!
//! - The jaws come to rest closed (narrower than they were when they started) with nothing
//!   between them: a *grip on nothing*. If the arm then moves and the jaws open again, still
//!   holding nothing, the program has carried a part it never had: an error at the closing
//!   statement (`rpl::dryrun::grip_nothing`), saying where it let go. A grip on nothing the
//!   program never follows up (the jaws stay shut to the end) is a warning. GRASP reports its
//!   own failure (`rpl::runtime::grasp_failed`), unless the program handles it with a label.
//! - A part let go lands at once on the highest surface under its centre (`cell::world`); when
//!   its bottom was more than [`DROP_TOLERANCE`] above that surface, it fell that far
//!   (`rpl::dryrun::part_dropped`, an error: a real part would bounce, tip over or break).

use crate::cell::contact::Solid;
use crate::cell::world::World;
use crate::sim::Gripper;

/// How far above its support a part may be let go without it counting as dropped, mm (the
/// notes' tower program lets a block go 1 mm above the table, section 3.6.2).
pub const DROP_TOLERANCE: f64 = 5.0;

/// What the gripper watch found in one step.
#[derive(Debug, Clone, PartialEq)]
pub enum GripFinding {
    /// The jaws closed on nothing (at the line the watch was given), then the arm moved and
    /// they opened at `released_line` without having held anything.
    CarriedNothing {
        /// The line the jaws closed at.
        closed_line: u32,
        /// Simulated time of the closing, s.
        t: f64,
        /// The line they opened at.
        released_line: u32,
    },
    /// The jaws closed on nothing and stayed shut to the end of the run.
    ClosedOnNothing {
        /// The line the jaws closed at.
        closed_line: u32,
        /// Simulated time, s.
        t: f64,
    },
    /// A part fell when let go.
    Dropped {
        /// The part.
        part: String,
        /// How far it fell, mm.
        height: f64,
        /// What it landed on (`floor` when nothing else).
        onto: String,
        /// The line it was let go at.
        line: u32,
        /// Simulated time, s.
        t: f64,
    },
}

/// Follows the jaws and the held part from step to step.
#[derive(Debug, Clone, Default)]
pub struct GripWatch {
    jaws_moving: bool,
    /// Opening when the jaws last started moving.
    opening_at_start: f64,
    /// A grip on nothing not yet followed up: its line, time, and whether the arm moved since.
    empty_grip: Option<(u32, f64, bool)>,
    /// The held part before the step: index, bottom z.
    held: Option<(usize, f64)>,
    /// The opening at the end of the last step.
    last_opening: Option<f64>,
}

impl GripWatch {
    /// Before a step: remembers the held part and the jaws.
    pub fn before(&mut self, world: &World, gripper: &Gripper) {
        self.held = world
            .held()
            .map(|h| (h.index, bottom(&world.boxes()[h.index])));
        self.last_opening.get_or_insert(gripper.opening());
    }

    /// After a step at `line` (the motion's line while one runs), time `t`; `arm_moving`:
    /// whether the arm moved in the step; `statics`: the cell's obstacles and table (what a
    /// part may land on besides the boxes). Findings go to `out`.
    #[allow(clippy::too_many_arguments)]
    pub fn after(
        &mut self,
        world: &World,
        gripper: &Gripper,
        line: u32,
        t: f64,
        arm_moving: bool,
        statics: &[Solid],
        out: &mut Vec<GripFinding>,
    ) {
        if let Some((_, _, moved)) = &mut self.empty_grip {
            *moved |= arm_moving;
        }
        let moving = gripper.is_moving();
        let opening = gripper.opening();
        if moving && !self.jaws_moving {
            self.opening_at_start = self.last_opening.unwrap_or(opening);
            // The jaws start opening: a grip on nothing followed by a carry is let go here.
            if gripper.target() > self.opening_at_start + 1e-9
                && world.held().is_none()
                && let Some((closed_line, t_closed, true)) = self.empty_grip
            {
                out.push(GripFinding::CarriedNothing {
                    closed_line,
                    t: t_closed,
                    released_line: line,
                });
                self.empty_grip = None;
            }
        }
        if !moving && self.jaws_moving {
            let closed = opening < self.opening_at_start - 1e-9;
            if closed && world.held().is_none() {
                self.empty_grip = Some((line, t, false));
            } else if !closed {
                // Opened (or stopped where they were): nothing carried from an older grip.
                if world.held().is_none()
                    && let Some((closed_line, t_closed, true)) = self.empty_grip.take()
                {
                    out.push(GripFinding::CarriedNothing {
                        closed_line,
                        t: t_closed,
                        released_line: line,
                    });
                }
                self.empty_grip = None;
            }
        }
        if world.held().is_some() {
            self.empty_grip = None;
        }
        self.jaws_moving = moving;
        self.last_opening = Some(opening);
        // A part let go in this step.
        if let Some((index, before)) = self.held.take()
            && world.held().is_none()
        {
            let part = &world.boxes()[index];
            let height = before - bottom(part);
            if height > DROP_TOLERANCE {
                out.push(GripFinding::Dropped {
                    part: part.name.clone(),
                    height,
                    onto: support_of(world, statics, index),
                    line,
                    t,
                });
            }
        }
    }

    /// At the end of the run: a grip on nothing never followed up.
    pub fn finish(&mut self, out: &mut Vec<GripFinding>) {
        if let Some((closed_line, t, _)) = self.empty_grip.take() {
            out.push(GripFinding::ClosedOnNothing { closed_line, t });
        }
    }
}

/// The z of a cuboid's lowest point.
fn bottom(solid: &Solid) -> f64 {
    let r = solid.pose.rotation.to_rotation_matrix();
    let extent: f64 = (0..3)
        .map(|k| r.matrix()[(2, k)].abs() * solid.half[k])
        .sum();
    solid.pose.translation.z - extent
}

/// What box `index` rests on now: the box, obstacle or table (`statics`) under its centre
/// whose top meets its bottom, else the floor.
fn support_of(world: &World, statics: &[Solid], index: usize) -> String {
    let part = &world.boxes()[index];
    let b = bottom(part);
    let (x, y) = (part.pose.translation.x, part.pose.translation.y);
    world
        .boxes()
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != index)
        .map(|(_, s)| s)
        .chain(statics)
        .find(|other| (other.top() - b).abs() < 1e-6 && other.covers(x, y))
        .map_or_else(|| crate::cell::world::FLOOR.to_string(), |s| s.name.clone())
}
