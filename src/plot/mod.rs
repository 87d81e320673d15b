//! Plots of a trace (`rpl plot`, issue 8): joint positions, velocities and accelerations over
//! time with the robot's limits dashed, the tool path from the top (XY) and the side (XZ), the
//! run's events marked, and optionally a second trace (a golden one) overlaid to show a
//! regression, and optionally the cell's table, boxes and obstacles in the tool-path views. SVG
//! or PNG through plotters; text is drawn with DejaVu Sans embedded in the binary
//! (`assets/fonts/`), so a machine without fonts renders the same picture.

mod cell;
mod data;
mod draw;

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

pub use cell::{OBSTACLE_RGB, Outline, OutlineKind, TABLE_RGB, cell_outlines};
pub use data::{Marker, PlotData, first_derivative, second_derivative};

use crate::cell::Cell;
use crate::robot::Robot;

/// DejaVu Sans (Bitstream Vera licence, `assets/fonts/DejaVuSans.LICENSE`).
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Default picture size, pixels.
pub const DEFAULT_SIZE: (u32, u32) = (1600, 1100);

/// Errors of the plot layer.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum PlotError {
    /// The trace has no joint or no tool columns.
    #[error("the trace has no joint columns j1.. or no tool columns x, y, z (columns: {found})")]
    #[diagnostic(
        code(rpl::plot::columns),
        help("plot a trace written by `rpl run --trace T.csv`")
    )]
    Columns { found: String },
    /// The trace has no samples.
    #[error("the trace has no samples")]
    #[diagnostic(
        code(rpl::plot::empty),
        help("the program made no motion: nothing to plot")
    )]
    Empty,
    /// The output's extension names no format.
    #[error("cannot tell the picture format of {path}")]
    #[diagnostic(code(rpl::plot::format), help("name the output OUT.svg or OUT.png"))]
    Format { path: String },
    /// The robot has a different number of joints than the trace.
    #[error("robot {robot} has {robot_joints} joints, the trace {trace_joints}")]
    #[diagnostic(
        code(rpl::plot::robot),
        help("pass the robot the trace was made with: --robot R")
    )]
    Robot {
        robot: String,
        robot_joints: usize,
        trace_joints: usize,
    },
    /// The two traces of a comparison have different joints.
    #[error("the compared traces have different joints: {first} and {second}")]
    #[diagnostic(code(rpl::plot::compare), help("compare traces of the same robot"))]
    Compare { first: String, second: String },
    /// A line of the events file is not an event of `rpl run --events`.
    #[error("line {line} of the events file is not an event: {reason}")]
    #[diagnostic(
        code(rpl::plot::events),
        help(
            "give --events the JSON Lines file of `rpl run --events E.jsonl` (one object with `t` and `kind` per line), not the trace"
        )
    )]
    Events {
        /// 1-based line.
        line: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// Drawing or encoding failed.
    #[error("cannot draw the plot: {reason}")]
    #[diagnostic(code(rpl::plot::draw), help("check the picture size"))]
    Draw { reason: String },
}

/// Picture formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Svg,
    Png,
}

impl Format {
    /// The format named by a file's extension (`.svg`, `.png`, any case).
    pub fn of_path(path: &Path) -> Result<Format, PlotError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(PlotError::Format {
                path: path.display().to_string(),
            }),
        }
    }
}

/// A joint's limits as plotted: position range, velocity and acceleration bounds (deg or mm,
/// per second, per second squared; infinite where the robot has none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    pub position: [f64; 2],
    pub velocity: f64,
    pub acceleration: f64,
}

/// Everything one figure shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Plot {
    /// The figure's title.
    pub title: String,
    /// The trace plotted.
    pub data: PlotData,
    /// A second trace overlaid (e.g. the golden one).
    pub compare: Option<PlotData>,
    /// What the second trace is, for the title.
    pub compare_title: String,
    /// Per joint, its limits (may be empty: no limit lines).
    pub limits: Vec<JointLimits>,
    /// The cell drawn in the tool-path views, at its initial poses (`None`: no cell drawn).
    pub cell: Option<Cell>,
}

impl Plot {
    /// A plot of `data` with the limits of `robot`, which must have the trace's joints.
    pub fn new(title: &str, data: PlotData, robot: &Robot) -> Result<Plot, PlotError> {
        if robot.dof() != data.joint_names.len() {
            return Err(PlotError::Robot {
                robot: robot.name.clone(),
                robot_joints: robot.dof(),
                trace_joints: data.joint_names.len(),
            });
        }
        let limits = robot
            .joints
            .iter()
            .map(|j| JointLimits {
                position: j.limits,
                velocity: j.max_velocity,
                acceleration: j.max_acceleration,
            })
            .collect();
        Ok(Plot {
            title: title.to_string(),
            data,
            compare: None,
            compare_title: String::new(),
            limits,
            cell: None,
        })
    }

    /// Overlays a second trace.
    pub fn with_compare(mut self, title: &str, other: PlotData) -> Result<Plot, PlotError> {
        if other.joint_names != self.data.joint_names {
            return Err(PlotError::Compare {
                first: self.data.joint_names.join(","),
                second: other.joint_names.join(","),
            });
        }
        self.compare = Some(other);
        self.compare_title = title.to_string();
        Ok(self)
    }

    /// Draws `cell` (its table, boxes and obstacles where the cell file puts them) in the
    /// tool-path views.
    pub fn with_cell(mut self, cell: Cell) -> Plot {
        self.cell = Some(cell);
        self
    }

    /// The figure as an SVG document.
    pub fn to_svg(&self, size: (u32, u32)) -> Result<String, PlotError> {
        register_font();
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
            draw::draw(&root, self).map_err(|reason| PlotError::Draw { reason })?;
        }
        Ok(text)
    }

    /// The figure as a PNG file's bytes (8-bit RGB).
    pub fn to_png(&self, size: (u32, u32)) -> Result<Vec<u8>, PlotError> {
        register_font();
        let (width, height) = size;
        if width == 0 || height == 0 || width > 20_000 || height > 20_000 {
            return Err(PlotError::Draw {
                reason: format!("a picture of {width} x {height} pixels"),
            });
        }
        let mut pixels = vec![0u8; width as usize * height as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
            draw::draw(&root, self).map_err(|reason| PlotError::Draw { reason })?;
        }
        let mut bytes = Vec::new();
        let mut encoder = png::Encoder::new(&mut bytes, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let draw_error = |e: png::EncodingError| PlotError::Draw {
            reason: e.to_string(),
        };
        let mut writer = encoder.write_header().map_err(draw_error)?;
        writer.write_image_data(&pixels).map_err(draw_error)?;
        writer.finish().map_err(draw_error)?;
        Ok(bytes)
    }

    /// The figure's file bytes in `format` (the command line writes them through
    /// [`crate::fsutil`]).
    pub fn render(&self, format: Format, size: (u32, u32)) -> Result<Vec<u8>, PlotError> {
        match format {
            Format::Svg => Ok(self.to_svg(size)?.into_bytes()),
            Format::Png => self.to_png(size),
        }
    }
}

/// Registers the embedded font as plotters' "sans-serif", once per process.
fn register_font() {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        // The bytes are a valid TrueType file checked in with the source; a failure here would
        // only leave the text undrawn, so it is not an error of the user's plot.
        let _ = plotters::style::register_font(draw::FONT, FontStyle::Normal, FONT_BYTES);
    });
}
