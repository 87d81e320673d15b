//! Drawing the panels with plotters, on any backend: joint positions, velocities and
//! accelerations over time (limits dashed), the tool path from the top (XY) and the side (XZ),
//! events marked; a second trace (the golden one) drawn wide and faint underneath; the cell's
//! table, obstacles (grey, dashed) and boxes (in their colours) under the tool path.

use plotters::coord::Shift;
use plotters::prelude::*;

use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::cell::{Outline, OutlineKind, cell_outlines};
use super::data::AXIS_LIMIT;
use super::data::{Marker, PlotData};
use super::{JointLimits, Plot};

/// Joint colours (the matplotlib "tab10" hues), by joint index.
const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// The font every text uses; registered from the embedded DejaVu Sans ([`super::register_font`]).
pub(super) const FONT: &str = "sans-serif";

fn colour(joint: usize) -> RGBColor {
    COLOURS[joint % COLOURS.len()]
}

fn event_colour(kind: &str) -> RGBColor {
    match kind {
        "grip" => RGBColor(0, 150, 136),
        "signal" => RGBColor(233, 30, 99),
        "contact" => RGBColor(255, 152, 0),
        _ => RED,
    }
}

type DrawResult = Result<(), String>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Draws the whole figure on `root`.
pub(super) fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, plot: &Plot) -> DrawResult {
    root.fill(&WHITE).map_err(err)?;
    let title = match &plot.compare {
        Some(_) => format!("{} (faint wide lines: {})", plot.title, plot.compare_title),
        None => plot.title.clone(),
    };
    let root = root.titled(&title, (FONT, 22).into_font()).map_err(err)?;
    let (width, _) = root.dim_in_pixel();
    let (left, right) = root.split_horizontally(width * 62 / 100);
    let rows = left.split_evenly((3, 1));
    let panels = [
        ("joint positions", "deg or mm", Quantity::Position),
        ("joint velocities", "deg/s or mm/s", Quantity::Velocity),
        (
            "joint accelerations",
            "deg/s² or mm/s²",
            Quantity::Acceleration,
        ),
    ];
    for (area, (caption, unit, quantity)) in rows.iter().zip(panels) {
        time_panel(area, caption, unit, quantity, plot)?;
    }
    let views = right.split_evenly((2, 1));
    path_panel(
        &views[0],
        "tool path, top view (XY)",
        [0, 1],
        ("x (mm)", "y (mm)"),
        plot,
    )?;
    path_panel(
        &views[1],
        "tool path, side view (XZ)",
        [0, 2],
        ("x (mm)", "z (mm)"),
        plot,
    )?;
    root.present().map_err(err)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    Position,
    Velocity,
    Acceleration,
}

impl Quantity {
    fn series(self, data: &PlotData) -> &[Vec<f64>] {
        match self {
            Quantity::Position => &data.position,
            Quantity::Velocity => &data.velocity,
            Quantity::Acceleration => &data.acceleration,
        }
    }

    /// The limit lines of one joint for this quantity (finite ones only).
    fn limits(self, limits: &JointLimits) -> Vec<f64> {
        let values = match self {
            Quantity::Position => vec![limits.position[0], limits.position[1]],
            Quantity::Velocity => vec![-limits.velocity, limits.velocity],
            Quantity::Acceleration => vec![-limits.acceleration, limits.acceleration],
        };
        values.into_iter().filter(|v| v.is_finite()).collect()
    }
}

/// A range around `values` with 5% padding, never empty, within ±[`AXIS_LIMIT`] (the data's
/// own bound, so that plotters' tick computation, which loops without end on a range whose
/// width overflows, always ends).
fn padded_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        let v = v.clamp(-AXIS_LIMIT, AXIS_LIMIT);
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return -1.0..1.0;
    }
    let pad = ((hi - lo) * 0.05).max(1e-3);
    (lo - pad)..(hi + pad)
}

fn time_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    unit: &str,
    quantity: Quantity,
    plot: &Plot,
) -> DrawResult {
    let data = &plot.data;
    let series = quantity.series(data);
    let compare = plot.compare.as_ref();
    let limit_values: Vec<f64> = plot
        .limits
        .iter()
        .flat_map(|l| quantity.limits(l))
        .collect();
    let values = series
        .iter()
        .flatten()
        .chain(
            compare
                .iter()
                .flat_map(|c| quantity.series(c).iter().flatten()),
        )
        .copied()
        .chain(limit_values.iter().copied());
    let y_range = padded_range(values);
    let end = compare.map_or(0.0, |c| *c.time.last().unwrap_or(&0.0));
    let t_end = data
        .time
        .last()
        .copied()
        .unwrap_or(0.0)
        .max(end)
        .clamp(1e-3, AXIS_LIMIT);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 16))
        .margin(6)
        .x_label_area_size(28)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..t_end, y_range.clone())
        .map_err(err)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .x_desc("t (s)")
        .y_desc(unit)
        .label_style((FONT, 12))
        .draw()
        .map_err(err)?;
    if let Some(compare) = compare {
        for (j, values) in quantity.series(compare).iter().enumerate() {
            let style = colour(j).mix(0.3).stroke_width(4);
            chart
                .draw_series(LineSeries::new(
                    compare.time.iter().copied().zip(values.iter().copied()),
                    style,
                ))
                .map_err(err)?;
        }
    }
    for (j, limits) in plot.limits.iter().enumerate().take(series.len()) {
        for value in quantity.limits(limits) {
            let style = ShapeStyle::from(colour(j).mix(0.8)).stroke_width(1);
            chart
                .draw_series(DashedLineSeries::new(
                    [(0.0, value), (t_end, value)],
                    8,
                    5,
                    style,
                ))
                .map_err(err)?;
        }
    }
    mark_events_in_time(
        &mut chart,
        &data.events,
        &y_range,
        quantity == Quantity::Position,
    )?;
    for (j, values) in series.iter().enumerate() {
        let c = colour(j);
        chart
            .draw_series(LineSeries::new(
                data.time.iter().copied().zip(values.iter().copied()),
                c.stroke_width(1),
            ))
            .map_err(err)?
            .label(data.joint_names[j].as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT, 11))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .draw()
        .map_err(err)
}

type TimeChart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A tool-path view: world mm against world mm.
type PathChart<'a, DB> = TimeChart<'a, DB>;

fn mark_events_in_time<DB: DrawingBackend>(
    chart: &mut TimeChart<'_, DB>,
    events: &[Marker],
    y_range: &std::ops::Range<f64>,
    labelled: bool,
) -> DrawResult {
    for (index, event) in events.iter().enumerate() {
        let c = event_colour(&event.kind);
        let line = [(event.time, y_range.start), (event.time, y_range.end)];
        chart
            .draw_series(std::iter::once(PathElement::new(line, c.mix(0.7))))
            .map_err(err)?;
        if labelled {
            // Stagger the labels over four heights so that close events stay readable.
            let fraction = 0.97 - 0.06 * (index % 4) as f64;
            let y = y_range.start + (y_range.end - y_range.start) * fraction;
            chart
                .draw_series(std::iter::once(Text::new(
                    event.label.clone(),
                    (event.time, y),
                    (FONT, 11).into_font().color(&c),
                )))
                .map_err(err)?;
        }
    }
    Ok(())
}

fn path_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    axes: [usize; 2],
    labels: (&str, &str),
    plot: &Plot,
) -> DrawResult {
    let project = |p: &[f64; 3]| (p[axes[0]], p[axes[1]]);
    let data = &plot.data;
    let others = plot.compare.iter().flat_map(|c| c.tool.iter());
    let outlines = plot
        .cell
        .as_ref()
        .map(|cell| cell_outlines(cell, axes))
        .unwrap_or_default();
    // The view spans the path and the whole cell, so that no object is cut off.
    let corners = outlines
        .iter()
        .flat_map(|o| o.points.iter().map(|p| (p[0], p[1])));
    let all: Vec<(f64, f64)> = data
        .tool
        .iter()
        .chain(others)
        .map(project)
        .chain(corners)
        .collect();
    let x_range = padded_range(all.iter().map(|p| p.0));
    let y_range = padded_range(all.iter().map(|p| p.1));
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 16))
        .margin(10)
        .x_label_area_size(28)
        .y_label_area_size(64)
        .build_cartesian_2d(x_range, y_range)
        .map_err(err)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .x_desc(labels.0)
        .y_desc(labels.1)
        .label_style((FONT, 12))
        .draw()
        .map_err(err)?;
    draw_outlines(&mut chart, &outlines)?;
    if let Some(compare) = &plot.compare {
        chart
            .draw_series(LineSeries::new(
                compare.tool.iter().map(project),
                BLACK.mix(0.2).stroke_width(5),
            ))
            .map_err(err)?;
    }
    chart
        .draw_series(LineSeries::new(
            data.tool.iter().map(project),
            BLUE.stroke_width(1),
        ))
        .map_err(err)?;
    if let Some(start) = data.tool.first() {
        chart
            .draw_series(std::iter::once(Circle::new(
                project(start),
                4,
                BLACK.filled(),
            )))
            .map_err(err)?;
    }
    for event in &data.events {
        let at = project(&data.tool_at(event.time));
        chart
            .draw_series(std::iter::once(Circle::new(
                at,
                5,
                event_colour(&event.kind).stroke_width(2),
            )))
            .map_err(err)?;
    }
    Ok(())
}

/// Draws the cell's outlines (table, then obstacles grey and dashed, then boxes in their
/// colours, faintly filled) and labels each obstacle and box with its name above its
/// outline's upper-left corner; objects whose corners coincide in the view (a stack seen from
/// the top) share one label, `A, B`.
fn draw_outlines<DB: DrawingBackend>(
    chart: &mut PathChart<'_, DB>,
    outlines: &[Outline],
) -> DrawResult {
    let mut labels: Vec<((f64, f64), String)> = Vec::new();
    for outline in outlines {
        let [r, g, b] = outline.rgb;
        let rgb = RGBColor(r, g, b);
        let points: Vec<(f64, f64)> = outline.points.iter().map(|p| (p[0], p[1])).collect();
        let mut closed = points.clone();
        closed.extend(points.first().copied());
        match outline.kind {
            OutlineKind::Table => {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        closed,
                        rgb.stroke_width(1),
                    )))
                    .map_err(err)?;
                continue;
            }
            OutlineKind::Obstacle => {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        points,
                        rgb.mix(0.12).filled(),
                    )))
                    .map_err(err)?;
                chart
                    .draw_series(DashedLineSeries::new(closed, 6, 4, rgb.stroke_width(2)))
                    .map_err(err)?;
            }
            OutlineKind::Box => {
                chart
                    .draw_series(std::iter::once(Polygon::new(points, rgb.mix(0.2).filled())))
                    .map_err(err)?;
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        closed,
                        rgb.stroke_width(2),
                    )))
                    .map_err(err)?;
            }
        }
        let left = outline
            .points
            .iter()
            .map(|p| p[0])
            .fold(f64::INFINITY, f64::min);
        let top = outline
            .points
            .iter()
            .map(|p| p[1])
            .fold(f64::NEG_INFINITY, f64::max);
        match labels
            .iter_mut()
            .find(|(at, _)| (at.0 - left).abs() < 1e-6 && (at.1 - top).abs() < 1e-6)
        {
            Some((_, text)) => {
                text.push_str(", ");
                text.push_str(&outline.name);
            }
            None => labels.push(((left, top), outline.name.clone())),
        }
    }
    let style = TextStyle::from((FONT, 11).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Bottom));
    for (at, text) in labels {
        chart
            .draw_series(std::iter::once(Text::new(text, at, style.clone())))
            .map_err(err)?;
    }
    Ok(())
}
