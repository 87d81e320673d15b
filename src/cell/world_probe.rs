//! A question the world answers without changing: how deep would the gripper (and the box it
//! holds) be in anything with the tool at a given pose? The teach pendant asks it along a jog's
//! path before the jog starts, so that the jog can end on contact instead of braking into a
//! collision. The geometry is the world's own (`World::step`'s contact points), read here
//! without touching the contact flags, the sensors or the free-space ball.

use nalgebra::{Point3, Vector3};

use crate::cell::contact::floor_penetration;
use crate::cell::world::World;
use crate::geometry::Pose;

/// What a probe of one tool pose found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Probe {
    /// Nothing touched; the tool point can move this far (mm) in any direction before anything
    /// can be within the gripper's reach (0 when something is near but not touched).
    Clear(f64),
    /// The deepest penetration, mm, and the object's id (see [`World::object_name`]).
    Touch { object: usize, depth: f64 },
}

impl World {
    /// How the gripper, with the jaws at `opening` and the held box (if any) carried rigidly,
    /// would touch the cell with the tool at `tool`. The held box is placed from its grip
    /// (`tool · tool_t_box`), not from where it is now.
    pub fn probe(&self, tool: &Pose, opening: f64) -> Probe {
        let g = self.geometry;
        let tool_point = tool.translation.vector;
        let half_span = g.max_opening / 2.0 + g.finger_thickness;
        let mut reach = (g.finger_length * g.finger_length + half_span * half_span).sqrt();
        let held = self.held.map(|h| {
            let b = &self.solids[h.index];
            reach = reach.max(h.tool_t_box.translation.vector.norm() + b.half.norm());
            (h.index, held_bottom(b.half, &(tool * h.tool_t_box)))
        });
        reach += 1.0;
        let fingers = self.gripper_points(tool, opening);
        let mut clearance = f64::INFINITY;
        let mut deepest: Option<(usize, f64)> = None;
        let mut consider = |object: usize, depth: f64| {
            if depth > 0.0 && deepest.is_none_or(|(_, d)| depth > d) {
                deepest = Some((object, depth));
            }
        };
        for (id, solid) in self.solids.iter().enumerate() {
            if held.as_ref().is_some_and(|(index, _)| *index == id) {
                continue;
            }
            let distance = solid.aabb_distance(&tool_point);
            if distance > reach {
                clearance = clearance.min(distance - reach);
                continue;
            }
            clearance = 0.0;
            for p in fingers
                .iter()
                .chain(held.iter().flat_map(|(_, points)| points))
            {
                if let Some(pen) = solid.penetration(p) {
                    consider(id, pen.depth);
                }
            }
        }
        if self.floor {
            let floor = self.solids.len();
            if tool_point.z > reach {
                clearance = clearance.min(tool_point.z - reach);
            } else {
                clearance = 0.0;
                for p in fingers
                    .iter()
                    .chain(held.iter().flat_map(|(_, points)| points))
                {
                    if let Some(pen) = floor_penetration(p) {
                        consider(floor, pen.depth);
                    }
                }
            }
        }
        match deepest {
            Some((object, depth)) => Probe::Touch { object, depth },
            None => Probe::Clear(clearance.max(0.0)),
        }
    }
}

/// The bottom face of a box of half-extents `half` at `pose` (its centre and four corners): the
/// face whose outward normal points most downward, as `World::step` presses it.
fn held_bottom(half: Vector3<f64>, pose: &Pose) -> [Point3<f64>; 5] {
    let r = pose.rotation.to_rotation_matrix();
    let (axis, down) = (0..3)
        .map(|k| (k, r.matrix()[(2, k)]))
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .unwrap_or((2, 1.0));
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    let corner = |su: f64, sv: f64| {
        let mut p = Vector3::zeros();
        p[axis] = -down.signum() * half[axis];
        p[u] = su * half[u];
        p[v] = sv * half[v];
        pose * Point3::from(p)
    };
    [
        corner(0.0, 0.0),
        corner(1.0, 1.0),
        corner(1.0, -1.0),
        corner(-1.0, 1.0),
        corner(-1.0, -1.0),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::builtin_cell;
    use crate::geometry::trans;

    fn tower() -> World {
        World::new(&builtin_cell("tower").unwrap(), Default::default())
    }

    #[test]
    fn the_palm_on_a_block_top_is_as_deep_as_the_tool_point_is_low() {
        let world = tower();
        // Tool pointing down at C's centre (550, -150, 225): the palm is 25 mm above the tool
        // point, on C's top at z = 250. 0.4 mm lower, the palm is 0.4 mm into C.
        let probe = world.probe(&trans(550.0, -150.0, 224.6, 0.0, 180.0, 0.0), 80.0);
        match probe {
            Probe::Touch { object, depth } => {
                assert_eq!(world.object_name(object), "C");
                assert!((depth - 0.4).abs() < 1e-9, "{depth}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn far_from_everything_the_clearance_is_a_lower_bound_of_the_free_distance() {
        let world = tower();
        // High above the table (top at 200): the nearest thing is B's top at 300 and D's top at
        // 350; the tool at z = 700 over x = 300, y = 0.
        let probe = world.probe(&trans(300.0, 0.0, 700.0, 0.0, 180.0, 0.0), 80.0);
        let Probe::Clear(clearance) = probe else {
            panic!("{probe:?}")
        };
        // D's box reaches z = 350 and x = 500: the distance from (300, 0, 700) to it is
        // sqrt(200² + 350²) = 403.1; the gripper's reach is sqrt(25² + 50²) + 1 = 56.9.
        let expected = (200.0f64.powi(2) + 350.0f64.powi(2)).sqrt() - (25.0f64.hypot(50.0) + 1.0);
        assert!(clearance <= expected + 1e-9, "{clearance} vs {expected}");
        assert!(clearance > 300.0, "{clearance}");
    }

    #[test]
    fn probing_changes_nothing() {
        let world = tower();
        let before = format!("{world:?}");
        let _ = world.probe(&trans(550.0, -150.0, 224.0, 0.0, 180.0, 0.0), 80.0);
        assert_eq!(format!("{world:?}"), before);
    }
}
