use super::*;
use crate::cell::{CellBox, Table};
use crate::geometry::trans;

/// A table (top z = 200, stiffness 10 N/mm, x 200..800, y −400..400) with cube A
/// (50 mm, centre (550, 150, 225)) on it.
fn one_cube() -> Cell {
    let mut cell = Cell::empty();
    cell.table = Some(Table {
        height: 200.0,
        centre: [500.0, 0.0],
        size: [600.0, 800.0],
        stiffness: 10.0,
    });
    cell.boxes.push(CellBox {
        name: "A".into(),
        size: [50.0, 50.0, 50.0],
        pose: trans(550.0, 150.0, 225.0, 0.0, 0.0, 0.0),
        mass: 0.1,
        colour: "red".into(),
    });
    cell
}

/// The tool pointing straight down at (x, y, z).
fn down(x: f64, y: f64, z: f64) -> Pose {
    trans(x, y, z, 0.0, 180.0, 0.0)
}

fn world() -> World {
    World::new(&one_cube(), GripperGeometry::default())
}

#[test]
fn the_palm_on_a_cube_pushes_back_with_stiffness_times_depth() {
    // Jaws open 80: fingertips at y = 150 ± (40 + 5) = 105 and 195, outside A (125..175).
    // Tool point at z = 223.5: the palm 25 mm up at 248.5, 1.5 mm into A's top (250), so
    // FORCE = 10 N/mm × 1.5 mm = 15 N. The fingertips at 223.5 are above the table.
    let mut w = world();
    w.step(&down(550.0, 150.0, 223.5), 80.0);
    assert!((w.force() - 15.0).abs() < 1e-9, "{}", w.force());
    assert_eq!(w.contacts_started().len(), 1);
    assert_eq!(w.object_name(w.contacts_started()[0].object), "A");
    assert!(w.collision().is_none());
    // The same contact in the next period is not a new one.
    w.step(&down(550.0, 150.0, 223.4), 80.0);
    assert!(w.contacts_started().is_empty());
    assert!((w.force() - 16.0).abs() < 1e-9);
}

#[test]
fn fingertips_on_the_table_push_back_twice() {
    // Over bare table at (400, 0), tool point 1 mm into the top: both fingertips 1 mm deep,
    // 2 × 10 × 1 = 20 N; the palm at z = 224 touches nothing.
    let mut w = world();
    w.step(&down(400.0, 0.0, 199.0), 80.0);
    assert!((w.force() - 20.0).abs() < 1e-9);
    assert_eq!(w.object_name(w.contacts_started()[0].object), "table");
    // Far above: nothing, and the contact ends.
    w.step(&down(400.0, 0.0, 400.0), 80.0);
    assert_eq!(w.force(), 0.0);
}

#[test]
fn narrow_jaws_touch_the_top_with_their_tips() {
    // Jaws at 20 mm: tips at y = 150 ± 15, over A. Tool point at z = 249: both tips 1 mm into
    // A's top: 20 N.
    let mut w = world();
    w.step(&down(550.0, 150.0, 249.0), 20.0);
    assert!((w.force() - 20.0).abs() < 1e-9);
}

#[test]
fn a_deep_penetration_is_a_collision_reported_once() {
    let mut w = world();
    w.step(&down(400.0, 0.0, 196.0), 80.0);
    let c = w.collision().unwrap();
    assert_eq!(c.object, "table");
    assert!((c.depth - 4.0).abs() < 1e-9);
    w.step(&down(400.0, 0.0, 195.0), 80.0);
    assert!(w.collision().is_none());
}

#[test]
fn closing_on_a_cube_stops_at_its_width_and_carries_it() {
    let mut w = world();
    let at = down(550.0, 152.0, 225.0);
    // The jaws pass 60 → 55 mm: the 50 mm cube is not reached yet.
    assert_eq!(w.try_grip(&at, 60.0, 55.0), None);
    assert_eq!(w.try_grip(&at, 50.2, 49.8), Some(50.0));
    assert_eq!(w.held_name(), Some("A"));
    // Centred between the jaws: the 2 mm offset along the tool y (= world −y here) is gone.
    let a = w.box_pose("a").unwrap();
    assert!((a.translation.vector - Vector3::new(550.0, 152.0, 225.0)).norm() < 1e-9);
    // Lift by 100 mm: the cube follows.
    w.step(&down(550.0, 152.0, 325.0), 50.0);
    let a = w.box_pose("A").unwrap();
    assert!((a.translation.z - 325.0).abs() < 1e-9);
}

#[test]
fn nothing_between_the_jaws_is_not_caught() {
    let mut w = world();
    assert_eq!(w.try_grip(&down(400.0, 0.0, 300.0), 0.4, 0.0), None);
    assert!(!w.held_reading());
}

#[test]
fn a_released_cube_lands_level_on_what_is_below_its_centre() {
    let mut w = world();
    w.try_grip(&down(550.0, 150.0, 225.0), 50.2, 49.8).unwrap();
    // Carried to (300, 0, 280.3) with the tool yawed by 30°: released, it falls onto the
    // table, centre at 200 + 25 = 225, with the yaw it had in the jaws.
    let carry = trans(300.0, 0.0, 280.3, 30.0, 180.0, 0.0);
    w.step(&carry, 50.0);
    let before = w.box_pose("A").unwrap();
    let x_before = before.rotation * Vector3::x();
    w.release().unwrap();
    let a = w.box_pose("A").unwrap();
    assert!((a.translation.vector - Vector3::new(300.0, 0.0, 225.0)).norm() < 1e-9);
    let x_after = a.rotation * Vector3::x();
    assert!(x_after.z.abs() < 1e-12 && (a.rotation * Vector3::z() - Vector3::z()).norm() < 1e-9);
    let yaw = |v: Vector3<f64>| v.y.atan2(v.x);
    assert!((yaw(x_before) - yaw(x_after)).abs() < 1e-9);
}

#[test]
fn a_cube_released_beyond_the_table_falls_to_the_floor() {
    let mut w = world();
    w.try_grip(&down(550.0, 150.0, 225.0), 50.2, 49.8).unwrap();
    // x = 900 is past the table's edge at 800.
    w.step(&down(900.0, 0.0, 300.0), 50.0);
    w.release();
    let a = w.box_pose("A").unwrap();
    assert!((a.translation.vector - Vector3::new(900.0, 0.0, 25.0)).norm() < 1e-9);
}

#[test]
fn a_cube_released_with_its_centre_over_another_lands_on_it() {
    let mut cell = one_cube();
    let mut c = cell.boxes[0].clone();
    c.name = "C".into();
    c.pose = trans(550.0, -150.0, 225.0, 0.0, 0.0, 0.0);
    cell.boxes.push(c);
    let mut w = World::new(&cell, GripperGeometry::default());
    w.try_grip(&down(550.0, 150.0, 225.0), 50.2, 49.8).unwrap();
    // 20 mm off C's centre (C spans y −175..−125): the centre y = −130 is over C; 1 mm above.
    w.step(&down(550.0, -130.0, 276.0), 50.0);
    w.release();
    let a = w.box_pose("A").unwrap();
    assert!((a.translation.vector - Vector3::new(550.0, -130.0, 275.0)).norm() < 1e-9);
    // 30 mm off: y = −120 is past C's edge: on the table.
    w.try_grip(&down(550.0, -130.0, 275.0), 50.2, 49.8).unwrap();
    w.step(&down(550.0, -120.0, 276.0), 50.0);
    w.release();
    let a = w.box_pose("A").unwrap();
    assert!((a.translation.z - 225.0).abs() < 1e-9);
}

#[test]
fn a_held_cube_pressed_onto_another_pushes_back() {
    let mut cell = one_cube();
    let mut c = cell.boxes[0].clone();
    c.name = "C".into();
    c.pose = trans(550.0, -150.0, 225.0, 0.0, 0.0, 0.0);
    cell.boxes.push(c);
    let mut w = World::new(&cell, GripperGeometry::default());
    w.try_grip(&down(550.0, 150.0, 225.0), 50.2, 49.8).unwrap();
    // A's centre at 274.2: its bottom at 249.2, 0.8 mm into C's top: 10 × 0.8 = 8 N. The
    // fingertips at y = −150 ± 30 and z = 274.2 are beside C and above the table.
    w.step(&down(550.0, -150.0, 274.2), 50.0);
    assert!((w.force() - 8.0).abs() < 1e-9, "{}", w.force());
    assert_eq!(w.object_name(w.contacts_started()[0].object), "C");
}

#[test]
fn proximity_is_the_distance_along_the_tool_z() {
    let w = world();
    // 100 mm above the bare table; above A's top (250) from 300: 50; beyond the range: 300.
    assert!((w.proximity(&down(400.0, 0.0, 300.0), 300.0) - 100.0).abs() < 1e-9);
    assert!((w.proximity(&down(550.0, 150.0, 300.0), 300.0) - 50.0).abs() < 1e-9);
    assert_eq!(w.proximity(&down(400.0, 0.0, 900.0), 300.0), 300.0);
    assert_eq!(
        w.proximity_reading(&down(400.0, 0.0, 900.0)),
        DEFAULT_PROXIMITY_RANGE
    );
}

#[test]
fn skipping_far_periods_never_misses_a_contact() {
    // Down from z = 400 to 196 over the table, then up and sideways into A's side with the
    // jaws at 20 mm (fingertips at y = 150 ± 15, inside A's y range), in 0.5 mm steps: the
    // stepped world (which skips the test while the tool stays in its free ball) finds the
    // force a fresh world finds at every point, and each contact and collision once.
    let mut stepped = world();
    let mut path: Vec<(Pose, f64)> = (0..=408)
        .map(|k| (down(500.0, 150.0, 400.0 - 0.5 * f64::from(k)), 80.0))
        .collect();
    path.extend((0..=100).map(|k| (down(400.0 + 1.5 * f64::from(k), 150.0, 240.0), 20.0)));
    let (mut contacts, mut collisions) = (0, 0);
    for (tool, opening) in &path {
        stepped.step(tool, *opening);
        let mut fresh = world();
        fresh.step(tool, *opening);
        assert_eq!(stepped.force(), fresh.force(), "at {:?}", tool.translation);
        if !stepped.contacts_started().is_empty() {
            contacts += 1;
        }
        collisions += usize::from(stepped.collision().is_some());
    }
    // The table (at z < 200) and A's side (at x > 525): two contacts, two collisions.
    assert_eq!((contacts, collisions), (2, 2));
}

#[test]
fn a_cell_without_a_table_has_no_floor_to_touch() {
    // Below z = 0 in the empty cell: no force, no contact, nothing in sight.
    let mut w = World::new(&Cell::empty(), GripperGeometry::default());
    w.step(&down(400.0, 0.0, -50.0), 80.0);
    assert_eq!(w.force(), 0.0);
    assert!(w.contacts_started().is_empty() && w.collision().is_none());
    assert_eq!(w.proximity(&down(400.0, 0.0, 100.0), 300.0), 300.0);
    // With the table, the floor beyond its edge (x = 900 > 800) pushes back like the table.
    let mut w = world();
    w.step(&down(900.0, 0.0, -1.0), 80.0);
    assert!((w.force() - 20.0).abs() < 1e-9);
    assert_eq!(w.object_name(w.contacts_started()[0].object), FLOOR);
}
