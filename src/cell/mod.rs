//! The simulated cell (spec section 5, notes sections 3.6 and 5.5): the table, the boxes the
//! gripper can pick, fixed obstacles, sensors wired to input signals and scripted input events.
//!
//! This module owns the *description* of a cell ([`Cell`], loaded from a cell file or built in)
//! and, in its submodules, the world's state during a run. It knows nothing of the interpreter
//! or the terminal; the controller (`sim`) owns a world and steps it once per control period.
//!
//! Units: mm, degrees (in files), kg, N, s. Poses are world poses of a box's centre.

pub mod capsule;
pub mod contact;
pub mod sensors;
pub mod world;

use crate::geometry::Pose;

mod builtin;
mod choice;
mod colour;
mod error;
mod file;
mod layout;
pub mod ranges;
mod rules;
mod walk;

pub use builtin::{
    DEFAULT_CELL, builtin_cell, builtin_cell_names, builtin_cell_source, cell_file, load_cell,
};
pub use choice::{CellChoice, program_cell_choice, resolve_program_cell, sibling_cell_file};
pub use colour::{COLOUR_NAMES, DEFAULT_COLOUR, colour_rgb};
pub use error::{CellFileError, CellSource};
pub use file::{DEFAULT_BOX_MASS, DEFAULT_TABLE_STIFFNESS, SENSOR_KINDS, parse_cell};
pub use layout::{CONTACT_TOLERANCE, Upright};

/// A cell: everything around the arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// The cell's name (`tower`, `empty` for the built-ins).
    pub name: String,
    /// Where the cell was loaded from, for messages that name the cell: the cell file's path
    /// (`programs/tower.cell.toml`), or `empty, built in` for a built-in cell.
    pub origin: String,
    /// One line saying what the cell is (listed by `rpl run --help`).
    pub description: String,
    /// The table, or `None` for a cell without one (nothing below the arm).
    pub table: Option<Table>,
    /// Objects the gripper can pick.
    pub boxes: Vec<CellBox>,
    /// Fixed objects: the arm may touch them (contact force) but never move them.
    pub obstacles: Vec<Obstacle>,
    /// Sensors, each read by a function and optionally wired to an input signal.
    pub sensors: Vec<Sensor>,
    /// Input signals switched at given simulated times.
    pub events: Vec<ScriptedInput>,
    /// The controller's state at the start of a run (`[controller]`).
    pub controller: ControllerStart,
    /// Scripted changes of the controller's state: emergency stop, power (`[[controller_events]]`).
    pub controller_events: Vec<ControllerEvent>,
}

/// The controller's state when a run starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ControllerStart {
    /// Robot power on (default true).
    pub power: bool,
    /// The robot calibrated (default true).
    pub calibrated: bool,
}

impl Default for ControllerStart {
    fn default() -> Self {
        ControllerStart {
            power: true,
            calibrated: true,
        }
    }
}

/// A scripted change of the controller's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerEvent {
    /// Simulated time, s.
    pub t: f64,
    /// What happens.
    pub kind: ControllerEventKind,
}

/// The scripted changes of the controller's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerEventKind {
    /// The emergency stop is pressed: power goes off and cannot be enabled until it is
    /// released.
    EStop,
    /// The emergency stop is released (power stays off).
    EStopRelease,
    /// Robot power goes off (the HIGH POWER button).
    PowerOff,
    /// Robot power comes on (unless the emergency stop is pressed).
    PowerOn,
}

impl ControllerEventKind {
    /// Every kind.
    pub const ALL: [ControllerEventKind; 4] = [
        ControllerEventKind::EStop,
        ControllerEventKind::EStopRelease,
        ControllerEventKind::PowerOff,
        ControllerEventKind::PowerOn,
    ];

    /// The cell file's word for it.
    pub const fn word(self) -> &'static str {
        match self {
            ControllerEventKind::EStop => "estop",
            ControllerEventKind::EStopRelease => "estop_release",
            ControllerEventKind::PowerOff => "power_off",
            ControllerEventKind::PowerOn => "power_on",
        }
    }

    /// The kind a cell file's word names.
    pub fn from_word(word: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|kind| kind.word() == word)
    }
}

impl Cell {
    /// A cell with nothing in it: no table, no boxes, no sensors, no events.
    pub fn empty() -> Self {
        Cell {
            name: "empty".into(),
            origin: "empty, built in".into(),
            description: "nothing around the arm".into(),
            table: None,
            boxes: Vec::new(),
            obstacles: Vec::new(),
            sensors: Vec::new(),
            events: Vec::new(),
            controller: ControllerStart::default(),
            controller_events: Vec::new(),
        }
    }
}

/// The table: a horizontal surface, its top at `height` above the world origin.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// z of the table top in the world, mm.
    pub height: f64,
    /// Centre of the top surface in the world's x, y, mm.
    pub centre: [f64; 2],
    /// Extent along the world x and y, mm.
    pub size: [f64; 2],
    /// Contact stiffness, N/mm (force per mm of penetration).
    pub stiffness: f64,
}

/// A box the gripper can pick: a cuboid with its centre at `pose`.
#[derive(Debug, Clone, PartialEq)]
pub struct CellBox {
    /// Name, unique in the cell (case kept for listings, compared case-insensitively).
    pub name: String,
    /// Edge lengths along the box's own x, y, z, mm.
    pub size: [f64; 3],
    /// World pose of the box's centre.
    pub pose: Pose,
    /// Mass, kg.
    pub mass: f64,
    /// Colour for plots, as written in the file (a CSS name or `#rrggbb`).
    pub colour: String,
}

/// A fixed cuboid obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Name, unique in the cell.
    pub name: String,
    /// Edge lengths, mm.
    pub size: [f64; 3],
    /// World pose of the centre.
    pub pose: Pose,
}

/// What a sensor measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SensorKind {
    /// Force along the tool z, N (contact as a stiff spring on penetration). Read by `FORCE()`.
    Force,
    /// A part between the jaws (held). Read by `HELD()`.
    PartPresent,
    /// Distance along the tool z to the nearest surface, mm, within `range`. Read by
    /// `PROXIMITY()`.
    Proximity {
        /// Largest distance measured, mm; beyond it the sensor reads `range`.
        range: f64,
    },
}

/// A sensor, with the non-idealities of notes section 5.5.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensor {
    /// Name, unique in the cell.
    pub name: String,
    /// What it measures.
    pub kind: SensorKind,
    /// The input signal (1001..1999) it switches on while its reading is at or above
    /// `threshold` (a part-present sensor: while a part is held), if wired.
    pub signal: Option<i64>,
    /// Switching threshold for the signal (N or mm; a proximity sensor switches on at or
    /// *below* it).
    pub threshold: f64,
    /// Quantisation step of the reading (0: exact).
    pub resolution: f64,
    /// Constant offset added to the reading.
    pub offset: f64,
    /// Standard deviation of Gaussian noise added to the reading (0, the default: none, so
    /// traces stay deterministic; with noise the generator is seeded and still deterministic).
    pub noise: f64,
}

/// An input signal switched by the cell at a simulated time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScriptedInput {
    /// Simulated time, s.
    pub t: f64,
    /// Input signal number, 1001..1999.
    pub signal: i64,
    /// On or off.
    pub on: bool,
}
