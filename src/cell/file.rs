//! Cell files: TOML text → [`Cell`], with every error located at its TOML span.
//!
//! As for robot files, the document is parsed into toml's span-keeping tree and walked by hand
//! (`walk.rs`), so that unknown keys, types, array lengths and the semantic rules (`rules.rs`:
//! names, layout, signals) can all point at the key or value they are about.
//!
//! ```toml
//! name = "pick"                       # optional, default: the file's stem
//! description = "one block"           # optional
//! [table]                             # optional: no table, nothing below the arm
//! height = 200                        # mm, z of the table top
//! centre = [500, 0]                   # mm, optional, default [0, 0]
//! size = [800, 1000]                  # mm, extent along x and y
//! stiffness = 10                      # N/mm, optional
//! [[boxes]]                           # objects the gripper can pick
//! name = "A"
//! size = [50, 50, 50]                 # mm, edges along the box's own x, y, z
//! xyz = [550, 150, 225]               # mm, the box's centre
//! rpy = [0, 0, 0]                     # deg, optional; R = Rz·Ry·Rx, one edge must stay vertical
//! mass = 0.1                          # kg, optional
//! colour = "red"                      # optional, a colour name or "#rrggbb"
//! [[obstacles]]                       # fixed: name, size, xyz, rpy as boxes
//! [[sensors]]
//! name = "wrist"
//! kind = "force"                      # "force", "part_present" or "proximity"
//! signal = 1001                       # optional: the input it switches
//! threshold = 5                       # N (force) or mm (proximity); required with a signal
//! range = 100                         # mm, proximity only, required
//! resolution = 0.1                    # optional: quantisation step
//! offset = 0                          # optional
//! noise = 0                           # optional: standard deviation
//! [[events]]
//! signal = 1003
//! t = 1.0                             # s
//! on = true
//! ```

use std::ops::Range;
use std::sync::Arc;

use toml::de::DeTable;

use super::colour::{COLOUR_NAMES, DEFAULT_COLOUR, colour_rgb};
use super::error::CellFileError;
use super::layout::Upright;
use super::rules::{self, Spans};
use super::walk::{Ctx, entry, span};
use super::{Cell, CellBox, Obstacle, ScriptedInput, Sensor, SensorKind, Table};
use crate::geometry::{Pose, rpy};
use crate::suggest::nearest_key;

/// Mass of a box whose file gives none, kg (a 50 mm wooden cube is about 0.08 kg).
pub const DEFAULT_BOX_MASS: f64 = 0.1;
/// Contact stiffness of a table whose file gives none, N/mm: 1 mm of penetration reads 10 N, the
/// same stiffness the world gives boxes and obstacles.
pub const DEFAULT_TABLE_STIFFNESS: f64 = crate::cell::world::DEFAULT_STIFFNESS;

const TOP_KEYS: &[&str] = &[
    "name",
    "description",
    "table",
    "boxes",
    "obstacles",
    "sensors",
    "events",
    "controller",
    "controller_events",
];
const CONTROLLER_KEYS: &[&str] = &["power", "calibrated"];
const CONTROLLER_EVENT_KEYS: &[&str] = &["t", "event"];
const TABLE_KEYS: &[&str] = &["height", "centre", "size", "stiffness"];
const BOX_KEYS: &[&str] = &["name", "size", "xyz", "rpy", "mass", "colour"];
const OBSTACLE_KEYS: &[&str] = &["name", "size", "xyz", "rpy"];
const SENSOR_KEYS: &[&str] = &[
    "name",
    "kind",
    "signal",
    "threshold",
    "range",
    "resolution",
    "offset",
    "noise",
];
const FORCE_KEYS: &[&str] = &[
    "name",
    "kind",
    "signal",
    "threshold",
    "resolution",
    "offset",
    "noise",
];
const PART_PRESENT_KEYS: &[&str] = &["name", "kind", "signal"];
const EVENT_KEYS: &[&str] = &["signal", "t", "on"];
/// Sensor kinds as the file spells them.
pub const SENSOR_KINDS: &[&str] = &["force", "part_present", "proximity"];

/// What a key means, as a help line.
fn meaning(key: &str) -> &'static str {
    match key {
        "name" => "`name` is a string, unique among the cell's boxes, obstacles and sensors",
        "description" => "`description` is a one-line description, a string",
        "table" => "`table` is the table: `height` (mm, z of its top) and `size` [x, y] (mm)",
        "boxes" => "`boxes` is one [[boxes]] table per box: name, size, xyz, rpy, mass, colour",
        "obstacles" => {
            "`obstacles` is one [[obstacles]] table per fixed object: name, size, xyz, rpy"
        }
        "sensors" => "`sensors` is one [[sensors]] table per sensor: name, kind, signal, ...",
        "events" => "`events` is one [[events]] table per scripted input: signal, t, on",
        "controller" => {
            "`controller` is the controller's state at the start: `power` and `calibrated` (booleans, default true)"
        }
        "controller_events" => {
            "`controller_events` is one [[controller_events]] table per scripted change: t, event"
        }
        "power" => "`power` is whether robot power is on when the run starts (true or false)",
        "calibrated" => {
            "`calibrated` is whether the robot is calibrated when the run starts (true or false)"
        }
        "event" => "`event` is \"estop\", \"estop_release\", \"power_off\" or \"power_on\"",
        "height" => "`height` is the z of the table top in the world, mm",
        "centre" => "`centre` is the centre [x, y] of the table top, mm",
        "size" => "`size` is the extent: [x, y] of the table, [x, y, z] edges of a box, mm",
        "stiffness" => "`stiffness` is the contact stiffness, N per mm of penetration",
        "xyz" => "`xyz` is the position [x, y, z] of the centre, mm",
        "rpy" => {
            "`rpy` is the orientation [rx, ry, rz], deg, R = Rz(rz)·Ry(ry)·Rx(rx); rx and ry must leave one edge vertical (multiples of 90)"
        }
        "mass" => "`mass` is the box's mass, kg",
        "colour" => "`colour` is the colour in plots: a colour name or \"#rrggbb\"",
        "kind" => {
            "`kind` is what the sensor measures: \"force\", \"part_present\" or \"proximity\""
        }
        "signal" => "`signal` is an input signal number, 1001 to 1999",
        "threshold" => {
            "`threshold` is where the sensor switches its signal: on at or above it (force, N), at or below it (proximity, mm)"
        }
        "range" => "`range` is the proximity sensor's largest distance, mm",
        "resolution" => "`resolution` is the reading's quantisation step (0: exact)",
        "offset" => "`offset` is a constant added to the reading",
        "noise" => "`noise` is the standard deviation of the reading's Gaussian noise (0: none)",
        "t" => "`t` is the simulated time of the event, s, from the start of the run",
        "on" => "`on` is true to switch the signal on, false to switch it off",
        _ => "not a cell-file key",
    }
}

/// Parses a cell file. `file_name` names the file in diagnostics; a file without `name` takes
/// its stem (`pick.cell.toml` → `pick`).
pub fn parse_cell(text: &str, file_name: &str) -> Result<Cell, CellFileError> {
    let ctx = Ctx {
        text,
        file: Arc::from(file_name),
        meaning,
        range: super::ranges::of_key,
    };
    let root = DeTable::parse(text).map_err(|err| CellFileError::Syntax {
        file: ctx.file.clone(),
        message: err.message().trim().to_owned(),
        src: ctx.src(),
        span: span(err.span().unwrap_or(0..0)),
    })?;
    let mut spans = Spans::default();
    let cell = ctx.cell(root.get_ref(), file_name, &mut spans)?;
    rules::check(&ctx, &cell, &spans)?;
    Ok(cell)
}

/// The cell name a file without `name` gets: its file name without directories and without
/// `.cell.toml` / `.toml`.
fn stem_name(file_name: &str) -> String {
    let base = file_name.rsplit(['/', '\\']).next().unwrap_or(file_name);
    let base = base
        .strip_suffix(".cell.toml")
        .or_else(|| base.strip_suffix(".toml"))
        .unwrap_or(base);
    base.to_owned()
}

impl Ctx<'_> {
    fn cell(
        &self,
        root: &DeTable<'_>,
        file_name: &str,
        spans: &mut Spans,
    ) -> Result<Cell, CellFileError> {
        self.check_keys(root, TOP_KEYS, "the top level", |_| None)?;
        let name = match entry(root, "name") {
            Some((_, v)) => self.name("name", "`name`", v)?,
            None => stem_name(file_name),
        };
        let description = match entry(root, "description") {
            Some((_, v)) => self.string("description", "`description`", v)?.to_owned(),
            None => String::new(),
        };
        let table = match entry(root, "table") {
            Some((_, v)) => Some(self.table(v, spans)?),
            None => None,
        };
        let mut boxes = Vec::new();
        for (number, (table, at)) in self.tables(root, "boxes")?.into_iter().enumerate() {
            let (cell_box, located) = self.cell_box(number + 1, table, at)?;
            boxes.push(cell_box);
            spans.boxes.push(located);
        }
        let mut obstacles = Vec::new();
        for (number, (table, at)) in self.tables(root, "obstacles")?.into_iter().enumerate() {
            let (obstacle, located) = self.obstacle(number + 1, table, at)?;
            obstacles.push(obstacle);
            spans.obstacles.push(located);
        }
        let mut sensors = Vec::new();
        for (number, (table, at)) in self.tables(root, "sensors")?.into_iter().enumerate() {
            sensors.push(self.sensor(number + 1, table, at, spans)?);
        }
        let mut events = Vec::new();
        for (number, (table, at)) in self.tables(root, "events")?.into_iter().enumerate() {
            events.push(self.event(number + 1, table, at, spans)?);
        }
        let controller = match entry(root, "controller") {
            Some((_, v)) => self.controller_start(v)?,
            None => super::ControllerStart::default(),
        };
        let mut controller_events = Vec::new();
        for (number, (table, at)) in self
            .tables(root, "controller_events")?
            .into_iter()
            .enumerate()
        {
            controller_events.push(self.controller_event(number + 1, table, at)?);
        }
        Ok(Cell {
            name,
            origin: file_name.to_owned(),
            description,
            table,
            boxes,
            obstacles,
            sensors,
            events,
            controller,
            controller_events,
        })
    }

    fn controller_start(
        &self,
        value: &super::walk::Value<'_>,
    ) -> Result<super::ControllerStart, CellFileError> {
        let Some(table) = value.get_ref().as_table() else {
            return Err(self.wrong_type(
                "controller",
                "`controller`",
                "a table ([controller])",
                value,
            ));
        };
        self.check_keys(table, CONTROLLER_KEYS, "[controller]", |_| None)?;
        let mut start = super::ControllerStart::default();
        if let Some((_, v)) = entry(table, "power") {
            start.power = self.boolean("power", "`power` of [controller]", v)?;
        }
        if let Some((_, v)) = entry(table, "calibrated") {
            start.calibrated = self.boolean("calibrated", "`calibrated` of [controller]", v)?;
        }
        Ok(start)
    }

    fn controller_event(
        &self,
        number: usize,
        table: &DeTable<'_>,
        at: Range<usize>,
    ) -> Result<super::ControllerEvent, CellFileError> {
        let where_ = format!("controller event {number}");
        self.check_keys(table, CONTROLLER_EVENT_KEYS, &where_, |_| None)?;
        let label = |key: &str| format!("`{key}` of {where_}");
        let required = |key: &str| {
            entry(table, key)
                .map(|(_, v)| v)
                .ok_or_else(|| self.missing(key, &where_, at.clone()))
        };
        let t = self.non_negative("t", &label("t"), required("t")?)?;
        let word_value = required("event")?;
        let word = self.string("event", &label("event"), word_value)?;
        let Some(kind) = super::ControllerEventKind::from_word(word) else {
            return Err(self.invalid(
                "event",
                &label("event"),
                format!("`{word}` is not a controller event"),
                word_value.span(),
            ));
        };
        Ok(super::ControllerEvent { t, kind })
    }

    /// A non-empty name without surrounding blanks.
    fn name(
        &self,
        key: &str,
        label: &str,
        value: &super::walk::Value<'_>,
    ) -> Result<String, CellFileError> {
        let text = self.string(key, label, value)?;
        if text.trim().is_empty() || text.trim() != text {
            return Err(self.invalid(
                key,
                label,
                "a name is not empty and has no leading or trailing blanks".to_owned(),
                value.span(),
            ));
        }
        Ok(text.to_owned())
    }

    fn table(
        &self,
        value: &super::walk::Value<'_>,
        spans: &mut Spans,
    ) -> Result<Table, CellFileError> {
        let Some(table) = value.get_ref().as_table() else {
            return Err(self.wrong_type("table", "`table`", "a table ([table])", value));
        };
        self.check_keys(table, TABLE_KEYS, "[table]", |_| None)?;
        let at = value.span();
        let required = |key: &str| {
            entry(table, key)
                .map(|(_, v)| v)
                .ok_or_else(|| self.missing(key, "[table]", at.clone()))
        };
        let height_value = required("height")?;
        let height = self.number("height", "`height` of [table]", height_value)?;
        spans.table_height = Some(height_value.span());
        let size = self.positive_numbers::<2>("size", "`size` of [table]", required("size")?)?;
        let centre = match entry(table, "centre") {
            Some((_, v)) => self.numbers::<2>("centre", "`centre` of [table]", v)?,
            None => [0.0, 0.0],
        };
        let stiffness = match entry(table, "stiffness") {
            Some((_, v)) => self.positive("stiffness", "`stiffness` of [table]", v)?,
            None => DEFAULT_TABLE_STIFFNESS,
        };
        Ok(Table {
            height,
            centre,
            size,
            stiffness,
        })
    }

    /// The parts boxes and obstacles share: name, size, pose (which must stand upright).
    fn solid(
        &self,
        what: &str,
        number: usize,
        table: &DeTable<'_>,
        at: Range<usize>,
    ) -> Result<(String, [f64; 3], Pose, rules::Located), CellFileError> {
        let numbered = format!("{what} {number}");
        let (name_span, name) = match entry(table, "name") {
            Some((_, v)) => (
                v.span(),
                self.name("name", &format!("`name` of {numbered}"), v)?,
            ),
            None => return Err(self.missing("name", &numbered, at)),
        };
        let where_ = format!("{what} `{name}`");
        let label = |key: &str| format!("`{key}` of {where_}");
        let size = match entry(table, "size") {
            Some((_, v)) => self.positive_numbers::<3>("size", &label("size"), v)?,
            None => return Err(self.missing("size", &where_, at)),
        };
        let (xyz_span, xyz) = match entry(table, "xyz") {
            Some((_, v)) => (v.span(), self.numbers::<3>("xyz", &label("xyz"), v)?),
            None => return Err(self.missing("xyz", &where_, at)),
        };
        let (rpy_span, angles) = match entry(table, "rpy") {
            Some((_, v)) => (Some(v.span()), self.numbers::<3>("rpy", &label("rpy"), v)?),
            None => (None, [0.0; 3]),
        };
        let [x, y, z] = xyz;
        let [rx, ry, rz] = angles;
        let pose = rpy(x, y, z, rx, ry, rz);
        if Upright::of(size, &pose).is_none() {
            return Err(CellFileError::NotUpright {
                file: self.file.clone(),
                object: where_,
                rpy: format!(
                    "[{}, {}, {}]",
                    crate::numtext::Num(angles[0]),
                    crate::numtext::Num(angles[1]),
                    crate::numtext::Num(angles[2])
                ),
                src: self.src(),
                span: span(rpy_span.unwrap_or(xyz_span)),
                help: "boxes and obstacles stand on a face: rx and ry multiples of 90 deg (any rz)"
                    .to_owned(),
            });
        }
        let located = rules::Located {
            name: name_span,
            pose: xyz_span,
        };
        Ok((name, size, pose, located))
    }

    fn cell_box(
        &self,
        number: usize,
        table: &DeTable<'_>,
        at: Range<usize>,
    ) -> Result<(CellBox, rules::Located), CellFileError> {
        self.check_keys(table, BOX_KEYS, &format!("box {number}"), |_| None)?;
        let (name, size, pose, located) = self.solid("box", number, table, at)?;
        let where_ = format!("box `{name}`");
        let mass = match entry(table, "mass") {
            Some((_, v)) => self.positive("mass", &format!("`mass` of {where_}"), v)?,
            None => DEFAULT_BOX_MASS,
        };
        let colour = match entry(table, "colour") {
            Some((_, v)) => {
                let text = self.string("colour", &format!("`colour` of {where_}"), v)?;
                if colour_rgb(text).is_none() {
                    let names: Vec<&str> = COLOUR_NAMES.iter().map(|(n, _)| *n).collect();
                    let hint = match nearest_key(text, &names) {
                        Some(guess) => format!("did you mean \"{guess}\"? "),
                        None => String::new(),
                    };
                    return Err(CellFileError::UnknownColour {
                        file: self.file.clone(),
                        owner: where_,
                        found: text.to_owned(),
                        src: self.src(),
                        span: span(v.span()),
                        help: format!(
                            "{hint}a colour is \"#rrggbb\" or one of: {}",
                            names.join(", ")
                        ),
                    });
                }
                text.to_owned()
            }
            None => DEFAULT_COLOUR.to_owned(),
        };
        Ok((
            CellBox {
                name,
                size,
                pose,
                mass,
                colour,
            },
            located,
        ))
    }

    fn obstacle(
        &self,
        number: usize,
        table: &DeTable<'_>,
        at: Range<usize>,
    ) -> Result<(Obstacle, rules::Located), CellFileError> {
        let where_ = format!("obstacle {number}");
        let elsewhere = |key: &str| {
            matches!(key, "mass" | "colour")
                .then(|| format!("`{key}` is a key of boxes; obstacles are fixed and not drawn"))
        };
        self.check_keys(table, OBSTACLE_KEYS, &where_, elsewhere)?;
        let (name, size, pose, located) = self.solid("obstacle", number, table, at)?;
        Ok((Obstacle { name, size, pose }, located))
    }

    fn sensor(
        &self,
        number: usize,
        table: &DeTable<'_>,
        at: Range<usize>,
        spans: &mut Spans,
    ) -> Result<Sensor, CellFileError> {
        let numbered = format!("sensor {number}");
        self.check_keys(table, SENSOR_KEYS, &numbered, |_| None)?;
        let (name_span, name) = match entry(table, "name") {
            Some((_, v)) => (
                v.span(),
                self.name("name", &format!("`name` of {numbered}"), v)?,
            ),
            None => return Err(self.missing("name", &numbered, at)),
        };
        let where_ = format!("sensor `{name}`");
        let label = |key: &str| format!("`{key}` of {where_}");
        let Some((_, kind_value)) = entry(table, "kind") else {
            return Err(self.missing("kind", &where_, at));
        };
        let kind_text = self.string("kind", &label("kind"), kind_value)?;
        let kind_word = kind_text.to_ascii_lowercase().replace('-', "_");
        let known = match kind_word.as_str() {
            "force" => FORCE_KEYS,
            "part_present" => PART_PRESENT_KEYS,
            "proximity" => SENSOR_KEYS,
            _ => {
                let help = match nearest_key(&kind_word, SENSOR_KINDS) {
                    Some(guess) => format!(
                        "did you mean \"{guess}\"? a sensor kind is \"force\" (FORCE(), N), \"part_present\" (HELD()) or \"proximity\" (PROXIMITY(), mm)",
                    ),
                    None => "a sensor kind is \"force\" (FORCE(), N), \"part_present\" (HELD()) or \"proximity\" (PROXIMITY(), mm)".to_owned(),
                };
                return Err(CellFileError::UnknownSensorKind {
                    file: self.file.clone(),
                    sensor: name,
                    found: kind_text.to_owned(),
                    src: self.src(),
                    span: span(kind_value.span()),
                    help,
                });
            }
        };
        let kind_name = kind_word.replace('_', "-");
        let elsewhere = |key: &str| {
            Some(match key {
                "range" => "`range` belongs to proximity sensors".to_owned(),
                _ => format!(
                    "a {kind_name} sensor has no `{key}`: it switches its signal while a part is held"
                ),
            })
        };
        self.check_keys(table, known, &where_, elsewhere)?;

        let signal = match entry(table, "signal") {
            Some((_, v)) => Some((self.input_signal("signal", &label("signal"), v)?, v.span())),
            None => None,
        };
        let range = if kind_word == "proximity" {
            match entry(table, "range") {
                Some((_, v)) => Some(self.positive("range", &label("range"), v)?),
                None => return Err(self.missing("range", &where_, at)),
            }
        } else {
            None
        };
        let threshold = match entry(table, "threshold") {
            Some((_, v)) => {
                if signal.is_none() {
                    return Err(self.invalid(
                        "threshold",
                        &label("threshold"),
                        "the sensor has no `signal` to switch".to_owned(),
                        v.span(),
                    ));
                }
                let threshold = self.positive("threshold", &label("threshold"), v)?;
                if let Some(range) = range
                    && threshold > range
                {
                    return Err(self.invalid(
                        "threshold",
                        &label("threshold"),
                        format!(
                            "{threshold} mm is beyond the sensor's range of {range} mm",
                            threshold = crate::numtext::Num(threshold),
                            range = crate::numtext::Num(range)
                        ),
                        v.span(),
                    ));
                }
                threshold
            }
            None if signal.is_some() && kind_word != "part_present" => {
                return Err(self.missing("threshold", &where_, at));
            }
            None => 0.0,
        };
        let optional = |key: &str, non_negative: bool| -> Result<f64, CellFileError> {
            match entry(table, key) {
                Some((_, v)) if non_negative => self.non_negative(key, &label(key), v),
                Some((_, v)) => self.number(key, &label(key), v),
                None => Ok(0.0),
            }
        };
        let resolution = optional("resolution", true)?;
        let offset = optional("offset", false)?;
        let noise = optional("noise", true)?;
        let kind = match kind_word.as_str() {
            "force" => SensorKind::Force,
            "part_present" => SensorKind::PartPresent,
            _ => SensorKind::Proximity {
                range: range.unwrap_or_default(),
            },
        };
        spans.sensors.push(rules::SensorSpans {
            name: name_span,
            signal: signal.as_ref().map(|(_, at)| at.clone()),
        });
        Ok(Sensor {
            name,
            kind,
            signal: signal.map(|(number, _)| number),
            threshold,
            resolution,
            offset,
            noise,
        })
    }

    fn event(
        &self,
        number: usize,
        table: &DeTable<'_>,
        at: Range<usize>,
        spans: &mut Spans,
    ) -> Result<ScriptedInput, CellFileError> {
        let where_ = format!("event {number}");
        self.check_keys(table, EVENT_KEYS, &where_, |_| None)?;
        let label = |key: &str| format!("`{key}` of {where_}");
        let required = |key: &str| {
            entry(table, key)
                .map(|(_, v)| v)
                .ok_or_else(|| self.missing(key, &where_, at.clone()))
        };
        let signal_value = required("signal")?;
        let signal = self.input_signal("signal", &label("signal"), signal_value)?;
        let t = self.non_negative("t", &label("t"), required("t")?)?;
        let on = self.boolean("on", &label("on"), required("on")?)?;
        spans.events.push(rules::EventSpans {
            signal: signal_value.span(),
        });
        Ok(ScriptedInput { t, signal, on })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stem_names() {
        assert_eq!(stem_name("tests/programs/pick.cell.toml"), "pick");
        assert_eq!(stem_name("cells/tower.toml"), "tower");
        assert_eq!(stem_name("my cell"), "my cell");
    }

    #[test]
    fn every_key_has_a_meaning() {
        for keys in [TOP_KEYS, TABLE_KEYS, BOX_KEYS, SENSOR_KEYS, EVENT_KEYS] {
            for key in keys {
                assert_ne!(meaning(key), meaning("no such key"), "{key}");
            }
        }
    }
}
