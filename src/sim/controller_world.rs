//! The controller's side of the cell's world (`cell::world`): reading it, and turning what
//! happened in a period into events and a pending collision.

use crate::cell::world::{Collision, GripperGeometry, World};
use crate::sim::EventKind;
use crate::sim::controller::Controller;
use crate::sim::gripper::GripperOptions;

/// The gripper's shape for the jaws of `options` (fingers as in `cell::world`).
pub(super) fn geometry_of(options: &GripperOptions) -> GripperGeometry {
    GripperGeometry {
        max_opening: options.max_opening,
        ..GripperGeometry::default()
    }
}

impl Controller {
    /// The cell's state now: box poses, the held box, contact force, sensor readings.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Restarts the sensor noise generator from `seed` (the default seed is 1).
    pub fn set_sensor_seed(&mut self, seed: u64) {
        self.world.set_noise_seed(seed);
    }

    /// What `PROXIMITY()` reads now, mm.
    pub fn proximity(&self) -> f64 {
        self.world.proximity_reading(&self.tool_pose)
    }

    /// The first collision since the last call, taken: the interpreter turns it into
    /// `rpl::runtime::collision` at the motion's statement.
    pub fn take_collision(&mut self) -> Option<Collision> {
        self.collision.take()
    }

    /// Events of the world's last period: contacts that started, wired sensor signals that
    /// switched, and the first collision (kept for the interpreter).
    pub(super) fn world_events(&mut self, line: u32) {
        for i in 0..self.world.contacts_started().len() {
            let contact = self.world.contacts_started()[i];
            let object = self.world.object_name(contact.object).to_string();
            let force = contact.force;
            self.record(line, EventKind::Contact { object, force });
        }
        for i in 0..self.world.signal_changes().len() {
            let (signal, on) = self.world.signal_changes()[i];
            self.set_signal(signal, on, line);
        }
        if self.collision.is_none()
            && let Some(collision) = self.world.collision()
        {
            self.collision = Some(collision.clone());
        }
    }
}
