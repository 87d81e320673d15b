//! The documented range of every number of a cell file (README, "Robot and cell file ranges"),
//! and the caps on the number of entries.
//!
//! The ranges hold any real cell with a wide margin (a cell up to 100 m across, a box up to
//! 10 t); within them the world's contact forces, sensor readings and layout checks cannot
//! overflow. The caps keep the loader's pairwise rules (every box against every solid, every
//! event against the earlier ones) and the world's per-period work bounded.

use crate::bounds::Range;

/// Positions: `[table]` `height` and `centre`, `xyz` of boxes and obstacles, mm.
pub const POSITION: Range = Range::new(-100_000.0, 100_000.0, "mm");
/// Sizes: `[table]` `size`, `size` of boxes and obstacles, mm.
pub const SIZE: Range = Range::new(0.001, 100_000.0, "mm");
/// Angles: `rpy` of boxes and obstacles, deg.
pub const ANGLE: Range = Range::new(-360.0, 360.0, "deg");
/// `[table]` `stiffness`, N/mm.
pub const STIFFNESS: Range = Range::new(1e-6, 1e6, "N/mm");
/// A box's `mass`, kg.
pub const MASS: Range = Range::new(1e-6, 10_000.0, "kg");
/// A sensor's `threshold`, N (force) or mm (proximity).
pub const THRESHOLD: Range = Range::new(1e-6, 1e6, "N or mm");
/// A proximity sensor's `range`, mm.
pub const SENSING_RANGE: Range = Range::new(0.001, 100_000.0, "mm");
/// A sensor's `resolution` and `noise` (standard deviation), N or mm.
pub const RESOLUTION: Range = Range::new(0.0, 1e6, "N or mm");
/// A sensor's `offset`, N or mm.
pub const OFFSET: Range = Range::new(-1e6, 1e6, "N or mm");
/// An event's time `t`, s (11.6 days: past any run's step budget).
pub const TIME: Range = Range::new(0.0, 1e6, "s");

/// The most `[[boxes]]`, and the most `[[obstacles]]`, a cell file may have.
pub const MAX_SOLIDS: usize = 1000;
/// The most `[[sensors]]` a cell file may have.
pub const MAX_SENSORS: usize = 1000;
/// The most `[[events]]` a cell file may have.
pub const MAX_EVENTS: usize = 10_000;

/// The range a key's numbers are checked against as they are read.
pub fn of_key(key: &str) -> Option<Range> {
    Some(match key {
        "height" | "centre" | "xyz" => POSITION,
        "size" => SIZE,
        "rpy" => ANGLE,
        "stiffness" => STIFFNESS,
        "mass" => MASS,
        "threshold" => THRESHOLD,
        "range" => SENSING_RANGE,
        "resolution" | "noise" => RESOLUTION,
        "offset" => OFFSET,
        "t" => TIME,
        _ => return None,
    })
}

/// The cap on the entries of an array of tables (`boxes`, `obstacles`, `sensors`, `events`).
pub fn max_entries(key: &str) -> usize {
    match key {
        "sensors" => MAX_SENSORS,
        "events" => MAX_EVENTS,
        _ => MAX_SOLIDS,
    }
}
