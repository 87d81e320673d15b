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

#[cfg(test)]
mod tests {
    use crate::cell::builtin_cell;
    use crate::geometry::trans;
    use crate::robot::builtin_robot;
    use crate::sim::{Controller, ControllerOptions, EventFile, GripCommand, SharedBuffer};

    /// A PUMA in the tower cell with its tool point at B's centre (550, 150, 275), pointing
    /// down, jaws open; events into the returned buffer.
    fn at_b() -> (Controller, SharedBuffer) {
        let mut c = Controller::new(
            builtin_robot("puma560").unwrap(),
            ControllerOptions::default(),
        );
        c.set_cell(builtin_cell("tower").unwrap());
        let target = trans(550.0, 150.0, 275.0, 0.0, 180.0, 0.0);
        let request = crate::kinematics::ConfigRequest::default();
        let q = crate::kinematics::solve_near(c.effective_robot(), &target, c.joints(), &request)
            .unwrap();
        c.set_joints(q.joints);
        let events = SharedBuffer::default();
        c.set_event_sink(Box::new(EventFile::new(events.clone())));
        (c, events)
    }

    fn settle(c: &mut Controller) {
        while c.is_busy() {
            c.tick(7);
        }
    }

    #[test]
    fn closing_on_b_holds_it_and_closing_again_changes_nothing() {
        let (mut c, events) = at_b();
        c.grip_now(GripCommand::To(0.0), 7);
        settle(&mut c);
        // 80 → 50 mm at 100 mm/s: 0.3 s = 75 periods.
        assert_eq!(c.ticks(), 75);
        assert!((c.gripper().opening() - 50.0).abs() < 1e-9);
        assert_eq!(c.world().held_name(), Some("B"));
        c.grip_now(GripCommand::To(0.0), 8);
        assert!(!c.is_busy());
        assert!((c.gripper().opening() - 50.0).abs() < 1e-9);
        c.finish_output().unwrap();
        let text = String::from_utf8(events.bytes()).unwrap();
        let grips: Vec<&str> = text.lines().filter(|l| l.contains("grip")).collect();
        assert_eq!(
            grips,
            [
                r#"{"t":0.300000,"kind":"grip","line":7,"opening":50.000000,"held":true}"#,
                r#"{"t":0.300000,"kind":"grip","line":8,"opening":50.000000,"held":true}"#,
            ]
        );
    }

    #[test]
    fn relax_lets_go_where_the_jaws_are() {
        let (mut c, events) = at_b();
        c.grip_now(GripCommand::To(0.0), 7);
        settle(&mut c);
        c.grip_now(GripCommand::Relax, 9);
        assert!(c.world().held().is_none());
        assert!((c.gripper().opening() - 50.0).abs() < 1e-9);
        // B was resting on A: it lands there again, centre 275.
        let b = c.world().box_pose("B").unwrap().translation.vector;
        assert!((b.z - 275.0).abs() < 1e-6, "{b:?}");
        c.finish_output().unwrap();
        let text = String::from_utf8(events.bytes()).unwrap();
        assert_eq!(
            text.lines()
                .filter(|l| l.contains(r#""held":false"#))
                .count(),
            1
        );
    }
}
