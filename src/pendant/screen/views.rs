//! The arm in the cell, drawn on ratatui canvases: a side view (world X horizontal, Z up) and a
//! top view (X horizontal, Y up). The arm is the polyline through its link frames (the robot
//! base, each DH frame, the tool point), with the tool frame's axes (x red, y green, z blue);
//! the table, the boxes where they are now (wireframes in their file colours) and the obstacles
//! (grey) are drawn from the cell's world; the recorded points are `+` markers with their names.
//!
//! The views follow the cell's extent: their bounds hold every object of the cell and every
//! point the arm has been at in this session (they grow, never shrink, so the picture does
//! not jump), widened so that a millimetre is as long across as up (a terminal cell is about
//! twice as tall as wide).

use nalgebra::{Point3, Vector3};
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::symbols::Marker;
use ratatui::text::Span;
use ratatui::widgets::canvas::{Canvas, Context, Line};
use ratatui::widgets::{Block, Borders};

use crate::cell::colour_rgb;
use crate::geometry::Pose;
use crate::interp::Value;
use crate::kinematics::{forward, link_frames};

use super::super::machine::Pendant;

/// A view: which world axes go across and up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// X across, Z up.
    Side,
    /// X across, Y up.
    Top,
}

impl View {
    fn axes(self) -> (usize, usize) {
        match self {
            View::Side => (0, 2),
            View::Top => (0, 1),
        }
    }

    fn title(self) -> &'static str {
        match self {
            View::Side => " side (x → z ↑) ",
            View::Top => " top (x → y ↑) ",
        }
    }
}

/// World bounds shown, per world axis [min, max], mm: grown to hold what has been drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extent {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl Extent {
    /// Nothing yet.
    pub fn empty() -> Self {
        Extent {
            min: [f64::INFINITY; 3],
            max: [f64::NEG_INFINITY; 3],
        }
    }

    /// Grows to hold `p`.
    pub fn include(&mut self, p: &Vector3<f64>) {
        for k in 0..3 {
            if p[k].is_finite() {
                self.min[k] = self.min[k].min(p[k]);
                self.max[k] = self.max[k].max(p[k]);
            }
        }
    }

    /// The cell's objects (table top corners, box and obstacle corners) and the robot base.
    pub fn of_cell(pendant: &Pendant) -> Self {
        let mut extent = Extent::empty();
        let controller = pendant.controller();
        let cell = controller.cell();
        if let Some(table) = &cell.table {
            for (sx, sy) in [(-0.5, -0.5), (0.5, 0.5)] {
                extent.include(&Vector3::new(
                    table.centre[0] + sx * table.size[0],
                    table.centre[1] + sy * table.size[1],
                    table.height,
                ));
            }
            extent.include(&Vector3::new(table.centre[0], table.centre[1], 0.0));
        }
        for solid in controller.world().boxes() {
            for corner in corners(&solid.pose, &solid.half) {
                extent.include(&corner.coords);
            }
        }
        for o in &cell.obstacles {
            let half = Vector3::new(o.size[0], o.size[1], o.size[2]) / 2.0;
            for corner in corners(&o.pose, &half) {
                extent.include(&corner.coords);
            }
        }
        extent.include(&controller.robot().base.translation.vector);
        extent
    }

    /// Grows to hold the arm's link frames now.
    pub fn include_arm(&mut self, pendant: &Pendant) {
        let controller = pendant.controller();
        for frame in link_frames(controller.effective_robot(), controller.joints()) {
            self.include(&frame.translation.vector);
        }
    }

    /// The bounds of `view` for a canvas of `cols` × `rows` cells: 5 % margins, then the
    /// shorter range widened about its centre so that the scale is the same both ways.
    fn bounds(&self, view: View, cols: u16, rows: u16) -> ([f64; 2], [f64; 2]) {
        let (a, b) = view.axes();
        let range = |k: usize| -> [f64; 2] {
            if self.min[k] > self.max[k] {
                return [-500.0, 500.0];
            }
            let span = (self.max[k] - self.min[k]).max(100.0);
            let centre = 0.5 * (self.max[k] + self.min[k]);
            [centre - 0.55 * span, centre + 0.55 * span]
        };
        let (mut x, mut y) = (range(a), range(b));
        // Width of a cell : height of a cell ≈ 1 : 2.
        let cols = f64::from(cols.max(1));
        let rows = f64::from(rows.max(1)) * 2.0;
        let (per_col, per_row) = ((x[1] - x[0]) / cols, (y[1] - y[0]) / rows);
        if per_col > per_row {
            let half = 0.5 * per_col * rows;
            let c = 0.5 * (y[0] + y[1]);
            y = [c - half, c + half];
        } else {
            let half = 0.5 * per_row * cols;
            let c = 0.5 * (x[0] + x[1]);
            x = [c - half, c + half];
        }
        (x, y)
    }
}

/// The eight corners of a box of half-extents `half` at `pose`.
fn corners(pose: &Pose, half: &Vector3<f64>) -> [Point3<f64>; 8] {
    let mut out = [Point3::origin(); 8];
    for (i, corner) in out.iter_mut().enumerate() {
        let s = |bit: usize| if i & (1 << bit) == 0 { -1.0 } else { 1.0 };
        *corner = pose * Point3::new(s(0) * half.x, s(1) * half.y, s(2) * half.z);
    }
    out
}

/// The 12 edges of a box, as pairs of corner indices (corners differ in one bit).
const EDGES: [(usize, usize); 12] = [
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
];

fn rgb(colour: [u8; 3]) -> Color {
    Color::Rgb(colour[0], colour[1], colour[2])
}

/// Draws `view` of the pendant's arm and cell into `area`.
pub fn draw_view(frame: &mut Frame, area: Rect, pendant: &Pendant, extent: &Extent, view: View) {
    let inner = Block::default().borders(Borders::ALL).inner(area);
    let (x_bounds, y_bounds) = extent.bounds(view, inner.width, inner.height);
    let (a, b) = view.axes();
    let canvas = Canvas::default()
        .block(
            Block::default()
                .borders(Borders::ALL)
                .title(Span::raw(view.title())),
        )
        .marker(Marker::Braille)
        .x_bounds(x_bounds)
        .y_bounds(y_bounds)
        .paint(|ctx| paint(ctx, pendant, view, a, b));
    frame.render_widget(canvas, area);
}

fn paint(ctx: &mut Context, pendant: &Pendant, view: View, a: usize, b: usize) {
    let controller = pendant.controller();
    let cell = controller.cell();
    let line = |ctx: &mut Context, p: &Vector3<f64>, q: &Vector3<f64>, color: Color| {
        ctx.draw(&Line::new(p[a], p[b], q[a], q[b], color));
    };
    // The table: a line at its height from the side, its outline from the top.
    if let Some(table) = &cell.table {
        let (x0, x1) = (
            table.centre[0] - table.size[0] / 2.0,
            table.centre[0] + table.size[0] / 2.0,
        );
        let (y0, y1) = (
            table.centre[1] - table.size[1] / 2.0,
            table.centre[1] + table.size[1] / 2.0,
        );
        let z = table.height;
        let grey = Color::DarkGray;
        let c = [
            Vector3::new(x0, y0, z),
            Vector3::new(x1, y0, z),
            Vector3::new(x1, y1, z),
            Vector3::new(x0, y1, z),
        ];
        for i in 0..4 {
            line(ctx, &c[i], &c[(i + 1) % 4], grey);
        }
        if view == View::Side {
            line(
                ctx,
                &Vector3::new(x0, 0.0, z),
                &Vector3::new(x0, 0.0, 0.0),
                grey,
            );
            line(
                ctx,
                &Vector3::new(x1, 0.0, z),
                &Vector3::new(x1, 0.0, 0.0),
                grey,
            );
        }
    }
    for o in &cell.obstacles {
        let half = Vector3::new(o.size[0], o.size[1], o.size[2]) / 2.0;
        let c = corners(&o.pose, &half);
        for (i, j) in EDGES {
            line(ctx, &c[i].coords, &c[j].coords, Color::Gray);
        }
    }
    let world = controller.world();
    for (solid, spec) in world.boxes().iter().zip(&cell.boxes) {
        let colour = colour_rgb(&spec.colour).map_or(Color::Gray, rgb);
        let c = corners(&solid.pose, &solid.half);
        for (i, j) in EDGES {
            line(ctx, &c[i].coords, &c[j].coords, colour);
        }
    }
    // The recorded points.
    for point in pendant.points() {
        let pose = match &point.value {
            Value::Trans(pose) => *pose,
            Value::PPoint(joints) => forward(controller.effective_robot(), joints),
            _ => continue,
        };
        let p = pose.translation.vector;
        ctx.print(
            p[a],
            p[b],
            Span::styled(format!("+{}", point.name), Color::Yellow),
        );
    }
    // The arm: its link frames joined, then the tool's axes.
    let frames = link_frames(controller.effective_robot(), controller.joints());
    for pair in frames.windows(2) {
        let (p, q) = (pair[0].translation.vector, pair[1].translation.vector);
        line(ctx, &p, &q, Color::White);
    }
    let tool = controller.here();
    let origin = tool.translation.vector;
    for (k, colour) in [(0, Color::Red), (1, Color::Green), (2, Color::Blue)] {
        let mut unit = Vector3::zeros();
        unit[k] = 1.0;
        let tip = origin + tool.rotation * unit * 60.0;
        line(ctx, &origin, &tip, colour);
    }
    // The jaws: two short fingers across the tool y axis, 25 mm long along its z.
    let half = controller.gripper().opening() / 2.0;
    let y = tool.rotation * Vector3::y();
    let z = tool.rotation * Vector3::z();
    for side in [-1.0, 1.0] {
        let root = origin + y * (side * half) - z * 25.0;
        line(ctx, &root, &(root + z * 25.0), Color::Cyan);
    }
}
