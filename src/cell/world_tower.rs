//! The block-tower cell of notes figures 3.6 and 3.8, built in code from the numbers of
//! `programs/tower.rpl`: a fixture for tests that must not depend on the cell-file loader, and
//! the cell the golden runner uses for `programs/tower.rpl` until `--cell` lands.
//!
//! Table top at z = 200 mm; 50 mm cubes A at (550, 150), B on A, C at (550, −150); the big
//! block D, 150 mm high, at (550, 0) between them; a force sensor on input 1001 (on at 2 N)
//! and a part-present sensor on input 1002.

use crate::cell::{Cell, CellBox, Obstacle, Sensor, SensorKind, Table};
use crate::geometry::trans;

/// The tower cell (see the module documentation).
pub fn tower_cell() -> Cell {
    let cube = |name: &str, x: f64, y: f64, z: f64, colour: &str| CellBox {
        name: name.into(),
        size: [50.0, 50.0, 50.0],
        pose: trans(x, y, z, 0.0, 0.0, 0.0),
        mass: 0.1,
        colour: colour.into(),
    };
    let sensor = |name: &str, kind, signal, threshold| Sensor {
        name: name.into(),
        kind,
        signal: Some(signal),
        threshold,
        resolution: 0.0,
        offset: 0.0,
        noise: 0.0,
    };
    Cell {
        name: "tower".into(),
        description: "the block-tower task of notes section 3.6".into(),
        table: Some(Table {
            height: 200.0,
            centre: [500.0, 0.0],
            size: [600.0, 800.0],
            stiffness: 10.0,
        }),
        boxes: vec![
            cube("A", 550.0, 150.0, 225.0, "red"),
            cube("B", 550.0, 150.0, 275.0, "green"),
            cube("C", 550.0, -150.0, 225.0, "blue"),
        ],
        // D is not picked in the task: a fixed obstacle, 100 × 100 × 150 mm on the table.
        obstacles: vec![Obstacle {
            name: "D".into(),
            size: [100.0, 100.0, 150.0],
            pose: trans(550.0, 0.0, 275.0, 0.0, 0.0, 0.0),
        }],
        sensors: vec![
            sensor("wrist force", SensorKind::Force, 1001, 2.0),
            sensor("part present", SensorKind::PartPresent, 1002, 0.5),
        ],
        events: Vec::new(),
    }
}
