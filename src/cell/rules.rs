//! The semantic rules of a cell file, checked once every table has been read:
//!
//! - names are unique among boxes, obstacles and sensors (ignoring case);
//! - no box reaches into the table top, another box or an obstacle (touching is fine);
//! - every box rests on something: its bottom face on the table top, an obstacle's top or
//!   another box's top, over a footprint they share (a box cannot float, so the world the run
//!   starts in is at rest and the physics never has to settle it);
//! - one input signal has one driver: a sensor, or scripted events (never two events switching
//!   it at the same time).
//!
//! Obstacles are fixed: they may overlap each other and the table (a fixture bolted through it)
//! and may hang in the air.

use std::collections::HashMap;
use std::ops::Range;

use super::Cell;
use super::error::CellFileError;
use super::layout::{CONTACT_TOLERANCE, Upright, round_mm};
use super::walk::{Ctx, span};

/// Where a box or obstacle is written: its `name` value and its `xyz` value.
#[derive(Debug, Clone, Default)]
pub(super) struct Located {
    pub name: Range<usize>,
    pub pose: Range<usize>,
}

/// Where a sensor's name and signal are written.
#[derive(Debug, Clone, Default)]
pub(super) struct SensorSpans {
    pub name: Range<usize>,
    pub signal: Option<Range<usize>>,
}

/// Where an event's signal is written.
#[derive(Debug, Clone, Default)]
pub(super) struct EventSpans {
    pub signal: Range<usize>,
}

/// The spans the rules point at, collected while the tables are read (same order as the cell's
/// lists).
#[derive(Debug, Clone, Default)]
pub(super) struct Spans {
    pub table_height: Option<Range<usize>>,
    pub boxes: Vec<Located>,
    pub obstacles: Vec<Located>,
    pub sensors: Vec<SensorSpans>,
    pub events: Vec<EventSpans>,
}

/// Checks the rules of the module documentation; the first broken one is the error.
pub(super) fn check(ctx: &Ctx<'_>, cell: &Cell, spans: &Spans) -> Result<(), CellFileError> {
    unique_names(ctx, cell, spans)?;
    signals(ctx, cell, spans)?;
    layout(ctx, cell, spans)
}

fn unique_names(ctx: &Ctx<'_>, cell: &Cell, spans: &Spans) -> Result<(), CellFileError> {
    let names = cell
        .boxes
        .iter()
        .zip(&spans.boxes)
        .map(|(b, at)| (&b.name, &at.name))
        .chain(
            cell.obstacles
                .iter()
                .zip(&spans.obstacles)
                .map(|(o, at)| (&o.name, &at.name)),
        )
        .chain(
            cell.sensors
                .iter()
                .zip(&spans.sensors)
                .map(|(s, at)| (&s.name, &at.name)),
        );
    let mut seen: HashMap<String, &Range<usize>> = HashMap::new();
    for (name, at) in names {
        if let Some(first) = seen.insert(name.to_lowercase(), at) {
            return Err(CellFileError::DuplicateName {
                file: ctx.file.clone(),
                name: name.clone(),
                src: ctx.src(),
                first: span(first.clone()),
                second: span(at.clone()),
            });
        }
    }
    Ok(())
}

fn signals(ctx: &Ctx<'_>, cell: &Cell, spans: &Spans) -> Result<(), CellFileError> {
    let conflict = |signal: i64,
                    reason: String,
                    first: &Range<usize>,
                    second: &Range<usize>,
                    help: &'static str| {
        CellFileError::SignalConflict {
            file: ctx.file.clone(),
            signal,
            reason,
            src: ctx.src(),
            first: span(first.clone()),
            second: span(second.clone()),
            help,
        }
    };
    // Signal → (sensor name, span of its `signal`).
    let mut driven: HashMap<i64, (&str, &Range<usize>)> = HashMap::new();
    for (sensor, at) in cell.sensors.iter().zip(&spans.sensors) {
        let (Some(signal), Some(at)) = (sensor.signal, at.signal.as_ref()) else {
            continue;
        };
        if let Some((other, first)) = driven.insert(signal, (&sensor.name, at)) {
            let reason = format!("sensors `{other}` and `{}` both switch it", sensor.name);
            let help = "give each sensor its own input signal";
            return Err(conflict(signal, reason, first, at, help));
        }
    }
    for (i, (event, at)) in cell.events.iter().zip(&spans.events).enumerate() {
        if let Some((sensor, first)) = driven.get(&event.signal) {
            let reason = format!("sensor `{sensor}` switches it, and so does a scripted event");
            let help = "a scripted event switches a signal no sensor drives: use another input";
            return Err(conflict(event.signal, reason, first, &at.signal, help));
        }
        let earlier = cell.events[..i]
            .iter()
            .zip(&spans.events)
            .find(|(e, _)| e.signal == event.signal && (e.t - event.t).abs() < 1e-9);
        if let Some((_, first)) = earlier {
            let reason = format!(
                "two scripted events switch it at t = {} s",
                crate::numtext::Num(event.t)
            );
            let help = "one event per signal and time: delete one, or move it to another time";
            return Err(conflict(
                event.signal,
                reason,
                &first.signal,
                &at.signal,
                help,
            ));
        }
    }
    Ok(())
}

/// A solid of the cell with what a message calls it and where it is written.
struct Solid<'a> {
    what: String,
    shape: Upright,
    at: &'a Range<usize>,
}

fn layout(ctx: &Ctx<'_>, cell: &Cell, spans: &Spans) -> Result<(), CellFileError> {
    // The loader has already refused solids that are not upright.
    let solid = |what: String, size, pose, at| {
        Upright::of(size, pose).map(|shape| Solid { what, shape, at })
    };
    let boxes: Vec<Solid> = cell
        .boxes
        .iter()
        .zip(&spans.boxes)
        .filter_map(|(b, at)| solid(format!("box `{}`", b.name), b.size, &b.pose, &at.pose))
        .collect();
    let obstacles: Vec<Solid> = cell
        .obstacles
        .iter()
        .zip(&spans.obstacles)
        .filter_map(|(o, at)| solid(format!("obstacle `{}`", o.name), o.size, &o.pose, &at.pose))
        .collect();
    let table = cell
        .table
        .as_ref()
        .map(|t| Upright::table(t.height, t.centre, t.size));

    for (i, cell_box) in boxes.iter().enumerate() {
        let half_height = (cell_box.shape.top - cell_box.shape.bottom) / 2.0;
        if let (Some(top), Some(height_at)) = (&table, &spans.table_height)
            && cell_box.shape.footprint_overlap(top) > CONTACT_TOLERANCE
            && cell_box.shape.bottom < top.top - CONTACT_TOLERANCE
        {
            return Err(CellFileError::InTable {
                file: ctx.file.clone(),
                name: cell.boxes[i].name.clone(),
                depth: round_mm(top.top - cell_box.shape.bottom),
                src: ctx.src(),
                span: span(cell_box.at.clone()),
                table: span(height_at.clone()),
                help: format!(
                    "a box on the table has its centre half its height above the top: z = {}",
                    crate::numtext::Num(round_mm(top.top + half_height))
                ),
            });
        }
        let others = obstacles.iter().chain(&boxes[..i]);
        for other in others {
            let depth = cell_box.shape.penetration(&other.shape);
            if depth > CONTACT_TOLERANCE {
                return Err(CellFileError::Overlap {
                    file: ctx.file.clone(),
                    first_name: other.what.as_str().into(),
                    second_name: cell_box.what.as_str().into(),
                    depth: round_mm(depth),
                    src: ctx.src(),
                    first: span(other.at.clone()),
                    second: span(cell_box.at.clone()),
                    help: "solids may touch but not share volume: move one of them (a box on another has its centre half the two heights above the lower one's)",
                });
            }
        }
    }

    for (i, cell_box) in boxes.iter().enumerate() {
        let bottom = cell_box.shape.bottom;
        // Every surface whose footprint is shared with the box: (what, z of its top).
        let mut surfaces: Vec<(String, f64)> = Vec::new();
        if let Some(top) = &table
            && cell_box.shape.footprint_overlap(top) > CONTACT_TOLERANCE
        {
            surfaces.push(("the table".to_owned(), top.top));
        }
        for (j, other) in obstacles.iter().chain(boxes.iter()).enumerate() {
            if j == obstacles.len() + i {
                continue;
            }
            if cell_box.shape.footprint_overlap(&other.shape) > CONTACT_TOLERANCE {
                surfaces.push((other.what.clone(), other.shape.top));
            }
        }
        if surfaces
            .iter()
            .any(|(_, top)| (top - bottom).abs() <= CONTACT_TOLERANCE)
        {
            continue;
        }
        let half_height = (cell_box.shape.top - bottom) / 2.0;
        let below = surfaces
            .iter()
            .filter(|(_, top)| *top <= bottom)
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let help = match below {
            Some((what, top)) => format!(
                "a box rests on something: to stand it on {what} (top at z = {}), put its centre at z = {}",
                crate::numtext::Num(round_mm(*top)),
                crate::numtext::Num(round_mm(top + half_height))),
            None if table.is_none() => "a box rests on something: the cell has no [table], so stand it on an obstacle or another box".to_owned(),
            None => "a box rests on something: nothing lies under it; move it over the table, an obstacle or another box".to_owned(),
        };
        return Err(CellFileError::Floating {
            file: ctx.file.clone(),
            name: cell.boxes[i].name.clone(),
            bottom: round_mm(bottom),
            src: ctx.src(),
            span: span(cell_box.at.clone()),
            help,
        });
    }
    Ok(())
}
