//! The pendant's screen, drawn with ratatui into any backend (the terminal's, or a
//! `TestBackend` buffer in tests and for the README's screenshot): the arm in the cell from
//! the side and from the top, the pendant's display, the joints, the recorded points, the
//! program with its current line, the message line, and the help overlay (`?`). It reads the
//! state machine and the screen's own [`Ui`] state and draws; the keys are in [`keys`]. No
//! terminal I/O happens here.

pub mod keys;
mod panels;
pub mod svg;
pub mod views;

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Clear, Paragraph};

use super::machine::Pendant;
use views::{Extent, View};

/// A value being typed on the message line.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// What it is for.
    pub kind: InputKind,
    /// The text so far.
    pub text: String,
}

/// What a typed value is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputKind {
    /// RECORD under this name.
    Name,
    /// FREE mode: joint n's (from 0) target value.
    JointValue(usize),
}

/// The screen's own state (not the pendant's): the help overlay, a value being typed, the
/// views' extent.
#[derive(Debug, Clone)]
pub struct Ui {
    /// The help overlay is shown.
    pub help: bool,
    /// A value being typed.
    pub input: Option<Input>,
    /// A note from the screen itself (a typed value that is not a number).
    pub note: Option<String>,
    /// The views' world bounds.
    pub extent: Extent,
}

impl Ui {
    /// The screen's state for `pendant`: views bounded by its cell and its arm.
    pub fn new(pendant: &Pendant) -> Self {
        let mut extent = Extent::of_cell(pendant);
        extent.include_arm(pendant);
        Ui {
            help: false,
            input: None,
            note: None,
            extent,
        }
    }
}

/// Draws the whole screen.
pub fn draw(frame: &mut Frame, pendant: &Pendant, ui: &mut Ui) {
    ui.extent.include_arm(pendant);
    let area = frame.area();
    let title = title_line(pendant);
    let [
        title_area,
        views_area,
        status_area,
        lists_area,
        message_area,
    ] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Fill(1),
        Constraint::Length(pendant.controller().robot().dof().max(5) as u16 + 2),
        Constraint::Length(list_height(pendant, area.height)),
        Constraint::Length(1),
    ])
    .areas(area);
    frame.render_widget(Paragraph::new(title), title_area);
    let [side, top] = Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)])
        .areas(views_area);
    views::draw_view(frame, side, pendant, &ui.extent, View::Side);
    views::draw_view(frame, top, pendant, &ui.extent, View::Top);
    let [status, joints] =
        Layout::horizontal([Constraint::Percentage(55), Constraint::Percentage(45)])
            .areas(status_area);
    panels::draw_status(frame, status, pendant);
    panels::draw_joints(frame, joints, pendant);
    let [points, program] =
        Layout::horizontal([Constraint::Percentage(45), Constraint::Percentage(55)])
            .areas(lists_area);
    panels::draw_points(frame, points, pendant);
    panels::draw_program(frame, program, pendant);
    match &ui.note {
        Some(note) if ui.input.is_none() => frame.render_widget(
            Paragraph::new(Span::styled(
                format!(" {note}"),
                Style::default().fg(Color::Red),
            )),
            message_area,
        ),
        _ => panels::draw_message(frame, message_area, pendant, ui),
    }
    if ui.help {
        draw_help(frame, area);
    }
}

/// Rows for the points and the program: up to 10 lines each, less on a short terminal.
fn list_height(pendant: &Pendant, total: u16) -> u16 {
    let (lines, _) = pendant.program_lines();
    let wanted = (lines.len().max(pendant.points().len()) as u16 + 2).clamp(5, 12);
    wanted.min(total.saturating_sub(18).max(4))
}

fn title_line(pendant: &Pendant) -> Line<'static> {
    let controller = pendant.controller();
    let file = pendant
        .file()
        .map_or_else(|| "no file".to_string(), |f| f.display().to_string());
    Line::from(vec![
        Span::styled(
            " RPL teach pendant ",
            Style::default()
                .fg(Color::Black)
                .bg(Color::White)
                .add_modifier(Modifier::BOLD),
        ),
        Span::raw(format!(
            "  robot {}  cell {}  module {file}  t = {:.3} s",
            controller.robot().name,
            controller.cell().name,
            crate::numtext::Num(controller.time())
        )),
    ])
}

fn draw_help(frame: &mut Frame, area: Rect) {
    let key_width = keys::KEYS.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
    let what_width = keys::KEYS
        .iter()
        .map(|(_, w)| w.chars().count())
        .max()
        .unwrap_or(0);
    let width = ((key_width + what_width + 5) as u16).min(area.width);
    let height = (keys::KEYS.len() as u16 + 2).min(area.height);
    let popup = Rect {
        x: area.x + (area.width - width) / 2,
        y: area.y + (area.height - height) / 2,
        width,
        height,
    };
    let lines: Vec<Line> = keys::KEYS
        .iter()
        .map(|(k, what)| {
            Line::from(vec![
                Span::styled(
                    format!(" {k:<key_width$}  "),
                    Style::default()
                        .fg(Color::Yellow)
                        .add_modifier(Modifier::BOLD),
                ),
                Span::raw(*what),
            ])
        })
        .collect();
    frame.render_widget(Clear, popup);
    frame.render_widget(
        Paragraph::new(lines).block(Block::default().borders(Borders::ALL).title(" keys ")),
        popup,
    );
}
