//! The dry run's collision test of the arm's links and the held part, once per control period.
//!
//! Tested: every link capsule (`links.rs`) against the boxes (where they are now, the held one
//! excepted), the obstacles, the table (a slab from its top to the floor) and, in a cell with a
//! table, the floor; the held part (a cuboid) against the same. The first link is mounted on
//! the floor (or on whatever the robot stands on): it is not tested against the floor or the
//! table. The gripper itself stays the world's (`cell::world`), as in a run.
//!
//! A collision is a penetration deeper than `cell::world::COLLISION_DEPTH` (3 mm), the world's
//! rule for the gripper. Each (part, object) pair is one *episode* from the period its
//! penetration exceeds that depth to the period it no longer does; the episode keeps its
//! deepest penetration and where it started.

use nalgebra::{Point3, Vector3};

use crate::ast::Span;
use crate::cell::Cell;
use crate::cell::capsule::solids_overlap;
use crate::cell::contact::Solid;
use crate::cell::world::{COLLISION_DEPTH, GripperGeometry, World};
use crate::dryrun::links::{LinkCapsule, link_capsules, wrist_zone};
use crate::geometry::{pose_from, rot_z};
use crate::robot::Robot;

/// What hit something.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Part {
    /// Link n of the arm (a DH row, from 1).
    Link(usize),
    /// The part in the jaws.
    Held,
}

/// Where a collision episode started: the motion in progress.
#[derive(Debug, Clone, PartialEq)]
pub struct Context {
    /// The motion statement's span.
    pub span: Span,
    /// Its line.
    pub line: u32,
    /// The index of the motion in the run (`ProgramReport::motions`).
    pub motion: usize,
}

/// One collision episode.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// What hit.
    pub part: Part,
    /// The name of the held part, for [`Part::Held`].
    pub part_name: String,
    /// The object hit (a box, an obstacle, `table`, `floor`).
    pub object: String,
    /// The deepest penetration, mm.
    pub depth: f64,
    /// When it started, s.
    pub t: f64,
    /// Where it started.
    pub context: Context,
    /// Whether it is still going on.
    open: bool,
    /// The object's id (box index, then static solids, then the floor).
    object_id: usize,
}

/// The collision tester of one dry run.
#[derive(Debug, Clone)]
pub struct Collider {
    /// Obstacles, then the table slab.
    statics: Vec<Solid>,
    /// The table slab's index in `statics`.
    table: Option<usize>,
    /// Whether the floor is a contact surface (in a cell with a table, as for the world).
    floor: bool,
    zone: f64,
    capsules: Vec<LinkCapsule>,
    /// Penetrations of this period: (part, object id, depth).
    now: Vec<(Part, usize, f64)>,
    episodes: Vec<Episode>,
    /// What the last test saw: the joints, the boxes' positions summed, the held box. While it
    /// stays the same (the arm waits), the answer is the same and the test is skipped.
    last: Option<(Vec<f64>, Vector3<f64>, Option<usize>)>,
}

impl Collider {
    /// A tester for `cell`, with a gripper of shape `gripper`.
    pub fn new(cell: &Cell, gripper: &GripperGeometry) -> Self {
        let mut statics: Vec<Solid> = cell
            .obstacles
            .iter()
            .map(|o| Solid::new(&o.name, o.size, o.pose, 0.0))
            .collect();
        let mut table_index = None;
        if let Some(table) = &cell.table
            && table.height > 0.0
        {
            let centre = Vector3::new(table.centre[0], table.centre[1], table.height / 2.0);
            let size = [table.size[0], table.size[1], table.height];
            table_index = Some(statics.len());
            statics.push(Solid::new(
                "table",
                size,
                pose_from(centre, rot_z(0.0)),
                0.0,
            ));
        }
        Collider {
            statics,
            table: table_index,
            floor: cell.table.is_some(),
            zone: wrist_zone(gripper),
            capsules: Vec::new(),
            now: Vec::new(),
            episodes: Vec::new(),
            last: None,
        }
    }

    /// The obstacles and the table slab.
    pub fn statics(&self) -> &[Solid] {
        &self.statics
    }

    /// Every episode so far, in the order they started.
    pub fn episodes(&self) -> &[Episode] {
        &self.episodes
    }

    /// Whether an episode of the held part with object `name` is going on.
    pub fn held_part_hits(&self, name: &str) -> bool {
        self.episodes
            .iter()
            .any(|e| e.open && e.part == Part::Held && e.object.eq_ignore_ascii_case(name))
    }

    /// Tests one control period: the arm (the robot with BASE and TOOL) at joints `q`, the
    /// world as it is now, at time `t`, during the motion `context`.
    pub fn step(&mut self, robot: &Robot, q: &[f64], world: &World, t: f64, context: &Context) {
        let boxes = world.boxes();
        let held = world.held().map(|h| h.index);
        let placed: Vector3<f64> = boxes.iter().map(|b| b.pose.translation.vector).sum();
        if let Some((last_q, last_placed, last_held)) = &self.last
            && last_q.as_slice() == q
            && *last_placed == placed
            && *last_held == held
        {
            return;
        }
        match &mut self.last {
            Some((last_q, last_placed, last_held)) => {
                last_q.clear();
                last_q.extend_from_slice(q);
                *last_placed = placed;
                *last_held = held;
            }
            None => self.last = Some((q.to_vec(), placed, held)),
        }
        self.now.clear();
        let floor_id = boxes.len() + self.statics.len();
        link_capsules(robot, q, self.zone, &mut self.capsules);
        for lc in &self.capsules {
            let part = Part::Link(lc.link);
            let mounted = lc.link == 1;
            for (i, solid) in boxes.iter().enumerate() {
                if Some(i) != held
                    && let Some((depth, _)) = lc.capsule.penetration(solid)
                {
                    self.now.push((part, i, depth));
                }
            }
            for (k, solid) in self.statics.iter().enumerate() {
                let id = boxes.len() + k;
                if mounted && Some(k) == self.table {
                    continue;
                }
                if let Some((depth, _)) = lc.capsule.penetration(solid) {
                    self.now.push((part, id, depth));
                }
            }
            if self.floor
                && !mounted
                && let Some(depth) = lc.capsule.floor_penetration()
            {
                self.now.push((part, floor_id, depth));
            }
        }
        if let Some(index) = held {
            let part = &boxes[index];
            for (i, other) in boxes.iter().enumerate() {
                if i != index
                    && let Some(depth) = solids_overlap(part, other)
                {
                    self.now.push((Part::Held, i, depth));
                }
            }
            for (k, solid) in self.statics.iter().enumerate() {
                if let Some(depth) = solids_overlap(part, solid) {
                    self.now.push((Part::Held, boxes.len() + k, depth));
                }
            }
            if self.floor {
                let lowest = lowest_corner(part);
                if lowest < 0.0 {
                    self.now.push((Part::Held, floor_id, -lowest));
                }
            }
        }
        // Close the episodes that ended, deepen the open ones, open the new ones.
        for episode in self.episodes.iter_mut().filter(|e| e.open) {
            let depth = self
                .now
                .iter()
                .filter(|(p, o, d)| {
                    *p == episode.part && *o == episode.object_id && *d > COLLISION_DEPTH
                })
                .map(|(_, _, d)| *d)
                .fold(f64::NAN, f64::max);
            if depth.is_nan() {
                episode.open = false;
            } else {
                episode.depth = episode.depth.max(depth);
            }
        }
        for &(part, object_id, depth) in &self.now {
            if depth <= COLLISION_DEPTH {
                continue;
            }
            if let Some(open) = self
                .episodes
                .iter_mut()
                .find(|e| e.open && e.part == part && e.object_id == object_id)
            {
                open.depth = open.depth.max(depth);
                continue;
            }
            let object = if object_id < boxes.len() {
                boxes[object_id].name.clone()
            } else if object_id < floor_id {
                self.statics[object_id - boxes.len()].name.clone()
            } else {
                crate::cell::world::FLOOR.to_string()
            };
            let part_name = match (part, held) {
                (Part::Held, Some(index)) => boxes[index].name.clone(),
                _ => String::new(),
            };
            self.episodes.push(Episode {
                part,
                part_name,
                object,
                depth,
                t,
                context: context.clone(),
                open: true,
                object_id,
            });
        }
    }
}

/// The z of the lowest corner of a cuboid.
fn lowest_corner(solid: &Solid) -> f64 {
    let mut lowest = f64::INFINITY;
    for corner in 0..8 {
        let sign = |bit: usize| if corner & bit == 0 { -1.0 } else { 1.0 };
        let local = Point3::new(
            sign(1) * solid.half.x,
            sign(2) * solid.half.y,
            sign(4) * solid.half.z,
        );
        lowest = lowest.min((solid.pose * local).z);
    }
    lowest
}
