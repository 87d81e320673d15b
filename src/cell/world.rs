//! The cell's state during a run: where the boxes are now, which one the gripper holds, the
//! contact force along the tool z, and the sensors' readings. The controller steps it once per
//! control period after the arm and the jaws have moved ([`World::step`]).
//!
//! # The gripper's geometry
//!
//! Parallel jaws closing along the tool's **y axis**. Each finger is a bar of length
//! [`GripperGeometry::finger_length`] (L, default 25 mm) along the tool z, ending at the tool
//! point, and [`GripperGeometry::finger_thickness`] thick (10 mm) outside its inner face; the
//! inner faces are `opening` apart. The palm is L back along the tool z from the tool point.
//! Contact is tested at three points: the two fingertips (the middle of each finger's end,
//! `(0, ±(opening/2 + thickness/2), 0)` in the tool frame) and the palm's centre `(0, 0, −L)`.
//! With the jaws open wider than a box, the fingertips pass beside it and the palm meets its
//! top; with them narrower, the fingertips meet it. L = 25 mm puts the palm on the top of a
//! 50 mm cube when the tool point is at the cube's centre, the grasp situation of notes
//! table 3.2.
//!
//! # Gripping and releasing
//!
//! While the jaws close, a box (not held) is caught when the tool point is inside it and its
//! width across the jaw axis (its extent along the tool y) lies between the opening before and
//! after the period: the jaws stop at that width, the box is centred between them (its offset
//! along the tool y is removed) and from then on moves rigidly with the tool. Opening the jaws
//! (or RELAX) releases it: it lands at once, level, on the highest surface under its centre
//! whose top is not above its bottom by more than the collision depth (the table, another box,
//! an obstacle), or on the floor z = 0 when there is none; it keeps its yaw, and its own z axis
//! ends vertical. A box released half over another thus lands on the other box when its centre
//! is over it, and on the table otherwise: simple, and a misplacement shows in its final pose.
//!
//! # Contact
//!
//! Every solid (boxes other than the held one, obstacles, the table as a slab from its top
//! down to the floor) and the floor push a point inside them out along the normal of their
//! nearest face, as a stiff spring: force = stiffness × depth. The held box's bottom face
//! (centre and corners; the deepest point per object counts) is pressed against what is below
//! it the same way. `FORCE()` is the sum of these forces projected on −(tool z): positive when
//! something pushes the tool back, as when it presses down on the table. A depth beyond
//! [`COLLISION_DEPTH`] is a collision, reported once per object as it starts.

use nalgebra::{Point3, Vector3};

use crate::cell::contact::{Solid, floor_penetration, floor_ray};
use crate::cell::sensors::{NoiseSource, SensorChannel};
use crate::cell::{Cell, SensorKind};
use crate::geometry::{Pose, pose_from, rot_z};

/// Penetration beyond which a contact is a collision, mm.
pub const COLLISION_DEPTH: f64 = 3.0;

/// Contact stiffness of boxes and obstacles (the cell description gives one only for the
/// table), and of the floor when there is no table, N/mm.
pub const DEFAULT_STIFFNESS: f64 = 10.0;

/// The range of `PROXIMITY()` in a cell without a proximity sensor, mm.
pub const DEFAULT_PROXIMITY_RANGE: f64 = 300.0;

/// Penetration below which a touch does not count as a contact, mm (rounding noise of a
/// surface reached exactly).
pub const CONTACT_DEPTH: f64 = 1e-6;

/// The name contacts with the floor report (the floor, z = 0, is a contact surface in cells
/// with a table; a released box with nothing under it lands on it in any cell).
pub const FLOOR: &str = "floor";

/// The seed of the sensor noise generator unless set otherwise.
pub const DEFAULT_NOISE_SEED: u64 = 1;

/// The gripper's shape (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperGeometry {
    /// Length of the fingers along the tool z, from the palm to the tool point, mm.
    pub finger_length: f64,
    /// Thickness of each finger along the jaw axis, mm.
    pub finger_thickness: f64,
    /// The widest opening, mm.
    pub max_opening: f64,
}

impl Default for GripperGeometry {
    fn default() -> Self {
        GripperGeometry {
            finger_length: 25.0,
            finger_thickness: 10.0,
            max_opening: 80.0,
        }
    }
}

/// The box in the jaws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Held {
    /// Index of the box in [`World::boxes`].
    pub index: usize,
    /// The box's centre pose in the tool frame.
    pub tool_t_box: Pose,
    /// Its width across the jaws, where they stopped, mm.
    pub width: f64,
}

/// A collision: a penetration deeper than [`COLLISION_DEPTH`].
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// What was hit.
    pub object: String,
    /// How deep, mm.
    pub depth: f64,
}

/// A contact that started in the last period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactStart {
    /// The object's id (see [`World::object_name`]).
    pub object: usize,
    /// Its share of `FORCE()`, N.
    pub force: f64,
}

/// The cell's state during a run. See the module documentation.
#[derive(Debug, Clone)]
pub struct World {
    /// Boxes first (`0..n_boxes`, in the cell's order), then obstacles, then the table.
    solids: Vec<Solid>,
    n_boxes: usize,
    /// Whether the floor z = 0 is a contact surface: in a cell with a table (a cell without
    /// one has nothing around the arm, whatever its reach below z = 0).
    floor: bool,
    floor_stiffness: f64,
    geometry: GripperGeometry,
    held: Option<Held>,
    /// Per object (solids, then the floor): touching and colliding in the last period.
    touching: Vec<bool>,
    colliding: Vec<bool>,
    started: Vec<ContactStart>,
    collision: Option<Collision>,
    force: f64,
    sensors: Vec<SensorChannel>,
    signal_changes: Vec<(i64, bool)>,
    noise: NoiseSource,
    /// A ball (centre, radius) the tool point can move in without the gripper (or the held
    /// box) reaching any object: while it stays inside, the contact test is skipped. Found by
    /// the last full test that found nothing near; dropped when a box is caught or let go.
    free_ball: Option<(Vector3<f64>, f64)>,
}

impl World {
    /// The world of `cell` at the start of a run, with a gripper of shape `geometry`.
    pub fn new(cell: &Cell, geometry: GripperGeometry) -> Self {
        let mut solids = Vec::with_capacity(cell.boxes.len() + cell.obstacles.len() + 1);
        for b in &cell.boxes {
            solids.push(Solid::new(&b.name, b.size, b.pose, DEFAULT_STIFFNESS));
        }
        for o in &cell.obstacles {
            solids.push(Solid::new(&o.name, o.size, o.pose, DEFAULT_STIFFNESS));
        }
        let mut floor_stiffness = DEFAULT_STIFFNESS;
        if let Some(table) = &cell.table {
            floor_stiffness = table.stiffness;
            // The table is a slab from its top down to the floor.
            if table.height > 0.0 {
                let centre = Vector3::new(table.centre[0], table.centre[1], table.height / 2.0);
                let pose = pose_from(centre, rot_z(0.0));
                let size = [table.size[0], table.size[1], table.height];
                solids.push(Solid::new("table", size, pose, table.stiffness));
            }
        }
        let objects = solids.len() + 1;
        World {
            n_boxes: cell.boxes.len(),
            floor: cell.table.is_some(),
            solids,
            floor_stiffness,
            geometry,
            held: None,
            touching: vec![false; objects],
            colliding: vec![false; objects],
            started: Vec::with_capacity(objects),
            collision: None,
            force: 0.0,
            sensors: cell
                .sensors
                .iter()
                .cloned()
                .map(SensorChannel::new)
                .collect(),
            signal_changes: Vec::with_capacity(cell.sensors.len()),
            noise: NoiseSource::new(DEFAULT_NOISE_SEED),
            free_ball: None,
        }
    }

    /// Restarts the sensor noise from `seed`.
    pub fn set_noise_seed(&mut self, seed: u64) {
        self.noise = NoiseSource::new(seed);
    }

    /// The gripper's shape.
    pub fn geometry(&self) -> &GripperGeometry {
        &self.geometry
    }

    /// The boxes, in the cell's order, at their current poses.
    pub fn boxes(&self) -> &[Solid] {
        &self.solids[..self.n_boxes]
    }

    /// The current pose of the centre of box `name` (any case).
    pub fn box_pose(&self, name: &str) -> Option<Pose> {
        self.boxes()
            .iter()
            .find(|b| b.name.eq_ignore_ascii_case(name))
            .map(|b| b.pose)
    }

    /// The box in the jaws.
    pub fn held(&self) -> Option<&Held> {
        self.held.as_ref()
    }

    /// The name of the box in the jaws.
    pub fn held_name(&self) -> Option<&str> {
        self.held.map(|h| self.solids[h.index].name.as_str())
    }

    /// The name of object `id` (a box, an obstacle, `table` or `floor`).
    pub fn object_name(&self, id: usize) -> &str {
        self.solids.get(id).map_or(FLOOR, |s| s.name.as_str())
    }

    /// The true force along −(tool z) of the last period, N.
    pub fn force(&self) -> f64 {
        self.force
    }

    /// What `FORCE()` reads: the first force sensor's reading, or the true force in a cell
    /// without one.
    pub fn force_reading(&self) -> f64 {
        self.reading_of(|k| matches!(k, SensorKind::Force))
            .unwrap_or(self.force)
    }

    /// What `HELD()` reads: whether a part is in the jaws (a part-present switch has no
    /// non-idealities, so with or without one this is the truth).
    pub fn held_reading(&self) -> bool {
        self.held.is_some()
    }

    /// What `PROXIMITY()` reads with the tool at `tool`: the first proximity sensor's reading,
    /// or the true distance within [`DEFAULT_PROXIMITY_RANGE`] in a cell without one.
    pub fn proximity_reading(&self, tool: &Pose) -> f64 {
        self.reading_of(|k| matches!(k, SensorKind::Proximity { .. }))
            .unwrap_or_else(|| self.proximity(tool, DEFAULT_PROXIMITY_RANGE))
    }

    fn reading_of(&self, kind: impl Fn(&SensorKind) -> bool) -> Option<f64> {
        self.sensors
            .iter()
            .find(|c| kind(&c.sensor.kind))
            .map(|c| c.reading)
    }

    /// The sensors with their last readings.
    pub fn sensors(&self) -> &[SensorChannel] {
        &self.sensors
    }

    /// Contacts that started in the last period.
    pub fn contacts_started(&self) -> &[ContactStart] {
        &self.started
    }

    /// The collision of the last period, if one started.
    pub fn collision(&self) -> Option<&Collision> {
        self.collision.as_ref()
    }

    /// Wired sensor signals that changed in the last period: (signal, on).
    pub fn signal_changes(&self) -> &[(i64, bool)] {
        &self.signal_changes
    }

    /// The true distance along the tool z from the tool point to the nearest surface (not the
    /// held box's), at most `range`; 0 when the tool point is inside something.
    pub fn proximity(&self, tool: &Pose, range: f64) -> f64 {
        let origin = Point3::from(tool.translation.vector);
        let dir = tool.rotation * Vector3::z();
        let held = self.held.map(|h| h.index);
        let mut nearest = if self.floor {
            floor_ray(&origin, &dir).unwrap_or(f64::INFINITY)
        } else {
            f64::INFINITY
        };
        for (i, solid) in self.solids.iter().enumerate() {
            if Some(i) != held
                && let Some(t) = solid.ray(&origin, &dir)
            {
                nearest = nearest.min(t);
            }
        }
        nearest.min(range)
    }

    /// The jaws closed from `before` to `after` (mm) in this period with the tool at `tool`:
    /// catches a box between them. Returns the width the jaws stop at.
    pub fn try_grip(&mut self, tool: &Pose, before: f64, after: f64) -> Option<f64> {
        if self.held.is_some() || after >= before {
            return None;
        }
        let point = Point3::from(tool.translation.vector);
        let jaw_axis = tool.rotation * Vector3::y();
        for index in 0..self.n_boxes {
            let b = &self.solids[index];
            let local = b.local(&point);
            let inside = (0..3).all(|k| local[k].abs() <= b.half[k]);
            if !inside {
                continue;
            }
            // Extent along the jaw axis: Σ_k |jaw · box axis k| · edge k.
            let axes = b.pose.rotation.to_rotation_matrix();
            let width: f64 = (0..3)
                .map(|k| jaw_axis.dot(&axes.matrix().column(k)).abs() * 2.0 * b.half[k])
                .sum();
            if width <= before + 1e-9 && width >= after - 1e-9 {
                let mut tool_t_box = tool.inverse() * b.pose;
                // The closing jaws centre the box between them.
                tool_t_box.translation.vector.y = 0.0;
                self.solids[index].set_pose(tool * tool_t_box);
                self.free_ball = None;
                self.held = Some(Held {
                    index,
                    tool_t_box,
                    width,
                });
                return Some(width);
            }
        }
        None
    }

    /// Lets go of the held box, which lands (see the module documentation). Returns its
    /// index.
    pub fn release(&mut self) -> Option<usize> {
        let held = self.held.take()?;
        self.free_ball = None;
        let landed = self.landing_pose(held.index);
        self.solids[held.index].set_pose(landed);
        Some(held.index)
    }

    fn landing_pose(&self, index: usize) -> Pose {
        let b = &self.solids[index];
        let c = b.pose.translation.vector;
        let x_axis = b.pose.rotation * Vector3::x();
        let yaw = x_axis.y.atan2(x_axis.x).to_degrees();
        let bottom = c.z - b.half.z;
        let mut surface = 0.0;
        for (i, other) in self.solids.iter().enumerate() {
            if i != index
                && other.top() <= bottom + COLLISION_DEPTH
                && other.top() > surface
                && other.covers(c.x, c.y)
            {
                surface = other.top();
            }
        }
        pose_from(Vector3::new(c.x, c.y, surface + b.half.z), rot_z(yaw))
    }

    /// One control period with the tool at `tool` and the jaws at `opening` (after the arm and
    /// the jaws moved): the held box follows the tool, contacts, force, collisions and the
    /// sensors are updated.
    pub fn step(&mut self, tool: &Pose, opening: f64) {
        self.started.clear();
        self.signal_changes.clear();
        self.collision = None;
        if let Some(h) = self.held {
            self.solids[h.index].set_pose(tool * h.tool_t_box);
        }
        self.force = self.contacts(tool, opening);
        if !self.sensors.is_empty() {
            self.sample_sensors(tool);
        }
    }

    /// The contact points of the gripper (two fingertips, the palm) in the world.
    fn gripper_points(&self, tool: &Pose, opening: f64) -> [Point3<f64>; 3] {
        let g = &self.geometry;
        let y = opening / 2.0 + g.finger_thickness / 2.0;
        [
            tool * Point3::new(0.0, y, 0.0),
            tool * Point3::new(0.0, -y, 0.0),
            tool * Point3::new(0.0, 0.0, -g.finger_length),
        ]
    }

    /// The held box's bottom face: its centre and four corners in the world.
    fn held_points(&self) -> Option<(usize, [Point3<f64>; 5])> {
        let h = self.held?;
        let b = &self.solids[h.index];
        // The face whose outward normal points most downward.
        let r = b.pose.rotation.to_rotation_matrix();
        let (axis, down) = (0..3)
            .map(|k| (k, r.matrix()[(2, k)]))
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .unwrap_or((2, 1.0));
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let corner = |su: f64, sv: f64| {
            let mut p = Vector3::zeros();
            p[axis] = -down.signum() * b.half[axis];
            p[u] = su * b.half[u];
            p[v] = sv * b.half[v];
            b.pose * Point3::from(p)
        };
        let points = [
            corner(0.0, 0.0),
            corner(1.0, 1.0),
            corner(1.0, -1.0),
            corner(-1.0, 1.0),
            corner(-1.0, -1.0),
        ];
        Some((h.index, points))
    }

    /// Contact forces, contact starts and collisions; returns the force along −(tool z).
    fn contacts(&mut self, tool: &Pose, opening: f64) -> f64 {
        let g = self.geometry;
        let tool_point = tool.translation.vector;
        if let Some((centre, radius)) = self.free_ball
            && (tool_point - centre).norm_squared() < radius * radius
        {
            // Nothing within reach, as at the last full test: no contact flag is set.
            return 0.0;
        }
        // The farthest gripper point from the tool point: a palm corner.
        let half_span = g.max_opening / 2.0 + g.finger_thickness;
        let mut reach = (g.finger_length * g.finger_length + half_span * half_span).sqrt();
        let held = self.held_points();
        if let Some(h) = self.held {
            let b = &self.solids[h.index];
            reach = reach.max(h.tool_t_box.translation.vector.norm() + b.half.norm());
        }
        reach += 1.0;
        let reach_squared = reach * reach;
        let mut fingers = None;
        let mut total = 0.0;
        // How far the tool point can move before anything is within reach, while all is far.
        let mut clearance = f64::INFINITY;
        let mut near = false;
        for id in 0..=self.solids.len() {
            let is_floor = id == self.solids.len();
            let skip = match held {
                Some((index, _)) if index == id => true,
                _ if is_floor && !self.floor => true,
                _ if is_floor => {
                    clearance = clearance.min(tool_point.z - reach);
                    tool_point.z > reach
                }
                _ => {
                    let d2 = self.solids[id].aabb_distance_squared(&tool_point);
                    if d2 > reach_squared {
                        clearance = clearance.min(d2.sqrt() - reach);
                    }
                    d2 > reach_squared
                }
            };
            near |= !skip;
            if skip {
                self.touching[id] = false;
                self.colliding[id] = false;
                continue;
            }
            let (stiffness, penetrate) = if is_floor {
                (self.floor_stiffness, None)
            } else {
                (self.solids[id].stiffness, Some(&self.solids[id]))
            };
            let pen = |p: &Point3<f64>| match penetrate {
                Some(solid) => solid.penetration(p),
                None => floor_penetration(p),
            };
            let mut depth: f64 = 0.0;
            let mut push = Vector3::zeros();
            // The fingertips and palm, computed once a solid is near.
            let fingers = *fingers.get_or_insert_with(|| self.gripper_points(tool, opening));
            for p in &fingers {
                if let Some(c) = pen(p) {
                    push += c.normal * (stiffness * c.depth);
                    depth = depth.max(c.depth);
                }
            }
            if let Some((_, points)) = &held {
                let deepest = points
                    .iter()
                    .filter_map(pen)
                    .max_by(|a, b| a.depth.total_cmp(&b.depth));
                if let Some(c) = deepest {
                    push += c.normal * (stiffness * c.depth);
                    depth = depth.max(c.depth);
                }
            }
            let force = -push.dot(&(tool.rotation * Vector3::z()));
            total += force;
            let touching = depth > CONTACT_DEPTH;
            if touching && !self.touching[id] {
                self.started.push(ContactStart { object: id, force });
            }
            self.touching[id] = touching;
            let colliding = depth > COLLISION_DEPTH;
            if colliding && !self.colliding[id] && self.collision.is_none() {
                self.collision = Some(Collision {
                    object: self.object_name(id).to_string(),
                    depth,
                });
            }
            self.colliding[id] = colliding;
        }
        self.free_ball = (!near).then_some((tool_point, clearance));
        total
    }

    fn sample_sensors(&mut self, tool: &Pose) {
        for i in 0..self.sensors.len() {
            let x = match self.sensors[i].sensor.kind {
                SensorKind::Force => self.force,
                SensorKind::PartPresent => f64::from(u8::from(self.held.is_some())),
                SensorKind::Proximity { range } => self.proximity(tool, range),
            };
            let channel = &mut self.sensors[i];
            if channel.sample(x, &mut self.noise)
                && let Some(signal) = channel.sensor.signal
            {
                self.signal_changes.push((signal, channel.on));
            }
        }
    }
}

// What the gripper would touch at a given pose, without stepping the world (the pendant's jogs).
#[path = "world_probe.rs"]
mod probe;
pub use probe::Probe;

#[cfg(test)]
#[path = "world_tests.rs"]
mod tests;
