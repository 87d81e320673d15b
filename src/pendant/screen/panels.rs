//! The pendant's text panels: the display (mode, speed, increment, enable, E-STOP, power, tool
//! pose, jaws, force, I/O), the joints with bars across their limits, the recorded points, the
//! program with its current line, and the message line.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Paragraph};

use crate::cli::output::fixed;
use crate::geometry::to_trans;
use crate::interp::Value;
use crate::robot::JointKind;
use crate::sim::{SignalKind, signal_kind};

use super::super::action::{Increment, Mode};
use super::super::machine::{CompState, Pendant};
use super::{Input, InputKind, Ui};

/// A joint within this fraction of its range from a limit is marked.
const NEAR_LIMIT: f64 = 0.05;

fn bold(text: impl Into<String>) -> Span<'static> {
    Span::styled(text.into(), Style::default().add_modifier(Modifier::BOLD))
}

fn label<'a>(text: impl Into<std::borrow::Cow<'a, str>>) -> Span<'a> {
    Span::styled(text, Style::default().fg(Color::Gray))
}

fn flag(
    on: bool,
    on_text: &'static str,
    off_text: &'static str,
    on_colour: Color,
) -> Span<'static> {
    if on {
        Span::styled(on_text, Style::default().fg(Color::Black).bg(on_colour))
    } else {
        Span::styled(off_text, Style::default().fg(Color::Gray))
    }
}

/// The pendant's display.
pub fn draw_status(frame: &mut Frame, area: Rect, pendant: &Pendant) {
    let controller = pendant.controller();
    let increment = match pendant.increment() {
        Increment::Continuous => "continuous".to_string(),
        Increment::Step(step) => format!("step {step}", step = crate::numtext::Num(step)),
    };
    let mode_colour = match pendant.mode() {
        Mode::Comp => Color::Magenta,
        _ => Color::Cyan,
    };
    let comp = match pendant.comp_state() {
        CompState::Idle => "",
        CompState::Running => " RUNNING",
        CompState::Stepping { .. } => " STEPPING",
        CompState::Held { .. } => " HELD",
    };
    let enable = if pendant.enabled() {
        format!(" ENABLE {:>2.0}s ", pendant.enable_remaining().ceil())
    } else {
        " enable off ".to_string()
    };
    let enable_span = if pendant.enabled() {
        Span::styled(enable, Style::default().fg(Color::Black).bg(Color::Green))
    } else {
        Span::styled(enable, Style::default().fg(Color::Gray))
    };
    let pose = to_trans(&controller.here());
    let f = |v: f64| fixed(v, 2);
    let held = match controller.world().held_name() {
        Some(name) => format!("holding {name}"),
        None => "holding nothing".to_string(),
    };
    let mut io = Vec::new();
    let cell = controller.cell();
    let mut inputs: Vec<i64> = cell.sensors.iter().filter_map(|s| s.signal).collect();
    inputs.extend(cell.events.iter().map(|e| e.signal));
    inputs.sort_unstable();
    inputs.dedup();
    for signal in inputs {
        let on = controller.signals().is_on(signal);
        io.push(Span::raw(" "));
        io.push(Span::styled(
            format!("{signal} {}", if on { "on" } else { "off" }),
            if on {
                Style::default().fg(Color::Yellow)
            } else {
                Style::default().fg(Color::Gray)
            },
        ));
    }
    let outputs: Vec<String> = controller
        .signals()
        .on()
        .filter(|&s| signal_kind(s) != Some(SignalKind::Input))
        .map(|s| s.to_string())
        .collect();
    let lines = vec![
        Line::from(vec![
            label("MODE "),
            Span::styled(
                format!(" {} ", pendant.mode().label()),
                Style::default()
                    .fg(Color::Black)
                    .bg(mode_colour)
                    .add_modifier(Modifier::BOLD),
            ),
            bold(comp),
            label("  SPEED "),
            bold(format!("{} %", crate::numtext::Num(pendant.speed()))),
            label("  JOG "),
            bold(increment),
        ]),
        Line::from(vec![
            enable_span,
            Span::raw(" "),
            flag(pendant.estop(), " E-STOP ", " e-stop off ", Color::Red),
            Span::raw(" "),
            flag(pendant.power(), " POWER on ", " power OFF ", Color::Green),
        ]),
        Line::from(vec![
            label("TOOL "),
            Span::raw(format!(
                "x {}  y {}  z {} mm",
                f(pose[0]),
                f(pose[1]),
                f(pose[2])
            )),
        ]),
        Line::from(vec![
            label("     "),
            Span::raw(format!(
                "yaw {}  pitch {}  roll {} deg",
                f(pose[3]),
                f(pose[4]),
                f(pose[5])
            )),
        ]),
        Line::from(vec![
            label("HAND "),
            Span::raw(format!(
                "{} mm, {held}",
                fixed(controller.gripper().opening(), 1)
            )),
            label("   FORCE "),
            Span::raw(format!(
                "{} N",
                fixed(controller.world().force_reading(), 2)
            )),
        ]),
        Line::from(
            [label("IN")]
                .into_iter()
                .chain(io)
                .chain([
                    label("   OUT "),
                    Span::raw(if outputs.is_empty() {
                        "none on".to_string()
                    } else {
                        outputs.join(" ")
                    }),
                ])
                .collect::<Vec<_>>(),
        ),
    ];
    let title = format!(" {} ", pendant.controller().robot().name);
    frame.render_widget(
        Paragraph::new(lines).block(Block::default().borders(Borders::ALL).title(title)),
        area,
    );
}

/// Every joint's value with a bar across its limits.
pub fn draw_joints(frame: &mut Frame, area: Rect, pendant: &Pendant) {
    let controller = pendant.controller();
    let robot = controller.robot();
    let inner_width = area.width.saturating_sub(2) as usize;
    let bar_width = inner_width.saturating_sub(20).clamp(5, 40);
    let lines: Vec<Line> = robot
        .joints
        .iter()
        .zip(controller.joints())
        .enumerate()
        .map(|(i, (joint, &q))| {
            let [lo, hi] = joint.limits;
            let span = (hi - lo).max(1e-9);
            let fraction = ((q - lo) / span).clamp(0.0, 1.0);
            let near = !(NEAR_LIMIT..=1.0 - NEAR_LIMIT).contains(&fraction);
            let at = ((fraction * (bar_width - 1) as f64).round() as usize).min(bar_width - 1);
            let mut bar: String = "─".repeat(bar_width);
            bar.replace_range(
                bar.char_indices().nth(at).map_or(0, |(b, _)| b)
                    ..bar.char_indices().nth(at + 1).map_or(bar.len(), |(b, _)| b),
                "●",
            );
            let unit = if joint.kind == JointKind::Revolute {
                "°"
            } else {
                "mm"
            };
            let colour = if near { Color::Red } else { Color::Cyan };
            Line::from(vec![
                label(if near { "!" } else { " " }),
                bold(format!("J{} ", i + 1)),
                Span::styled(bar, Style::default().fg(colour)),
                Span::styled(
                    format!(" {:>9}{unit}", fixed(q, 3)),
                    if near {
                        Style::default().fg(Color::Red)
                    } else {
                        Style::default()
                    },
                ),
            ])
        })
        .collect();
    frame.render_widget(
        Paragraph::new(lines).block(Block::default().borders(Borders::ALL).title(" joints ")),
        area,
    );
}

/// The recorded points.
pub fn draw_points(frame: &mut Frame, area: Rect, pendant: &Pendant) {
    let points = pendant.points();
    let rows = area.height.saturating_sub(2) as usize;
    let skip = points.len().saturating_sub(rows);
    let lines: Vec<Line> = points
        .iter()
        .skip(skip)
        .map(|p| {
            let numbers: Vec<String> = match &p.value {
                Value::Trans(pose) => to_trans(pose).iter().map(|&v| fixed(v, 1)).collect(),
                Value::PPoint(joints) => joints.iter().map(|&v| fixed(v, 1)).collect(),
                _ => Vec::new(),
            };
            Line::from(vec![
                Span::styled(format!("{:<8}", p.name), Style::default().fg(Color::Yellow)),
                Span::raw(numbers.join(" ")),
            ])
        })
        .collect();
    let title = format!(" points ({}) ", points.len());
    frame.render_widget(
        Paragraph::new(lines).block(Block::default().borders(Borders::ALL).title(title)),
        area,
    );
}

/// The taught program, the current line highlighted and kept in view.
pub fn draw_program(frame: &mut Frame, area: Rect, pendant: &Pendant) {
    let (lines, current) = pendant.program_lines();
    let rows = area.height.saturating_sub(2) as usize;
    let focus = current
        .and_then(|c| lines.iter().position(|(n, _)| *n == c))
        .unwrap_or(lines.len().saturating_sub(1));
    let skip = (focus + 1).saturating_sub(rows);
    let text: Vec<Line> = lines
        .iter()
        .skip(skip)
        .take(rows)
        .map(|(number, text)| {
            if Some(*number) == current {
                Line::from(vec![Span::styled(
                    format!("▶{number:>4} {text}"),
                    Style::default().fg(Color::Black).bg(Color::Yellow),
                )])
            } else {
                Line::from(vec![
                    Span::styled(
                        format!(" {number:>4} "),
                        Style::default().fg(Color::DarkGray),
                    ),
                    Span::raw(text.clone()),
                ])
            }
        })
        .collect();
    let file = match pendant.file() {
        Some(file) => file.display().to_string(),
        None => "not saved".to_string(),
    };
    let title = format!(" program {} · {file} ", pendant.program_name());
    frame.render_widget(
        Paragraph::new(text).block(Block::default().borders(Borders::ALL).title(title)),
        area,
    );
}

/// The message line (or the input being typed).
pub fn draw_message(frame: &mut Frame, area: Rect, pendant: &Pendant, ui: &Ui) {
    let line = match &ui.input {
        Some(Input { kind, text }) => {
            let prompt = match kind {
                InputKind::Name => "RECORD as: ".to_string(),
                InputKind::JointValue(j) => format!("J{} to: ", j + 1),
            };
            Line::from(vec![
                Span::styled(prompt, Style::default().fg(Color::Yellow)),
                Span::raw(format!("{text}█")),
                label("   Enter: go   Backspace: erase   Esc: E-STOP (cancels)"),
            ])
        }
        None => match pendant.last_notice() {
            Some(notice) => match &notice.refusal {
                Some(refusal) => Line::from(vec![
                    Span::styled(" ! ", Style::default().fg(Color::Black).bg(Color::Red)),
                    Span::styled(
                        format!(" {}", refusal.message),
                        Style::default().fg(Color::Red),
                    ),
                    label(format!("  [{}]", refusal.code)),
                ]),
                None => Line::from(vec![Span::raw(format!(" {}", notice.text))]),
            },
            None => Line::from(""),
        },
    };
    let help = Line::from(vec![label(" ? keys   Ctrl-C quit")]);
    let [left, right] = ratatui::layout::Layout::horizontal([
        ratatui::layout::Constraint::Fill(1),
        ratatui::layout::Constraint::Length(22),
    ])
    .areas(area);
    frame.render_widget(Paragraph::new(line), left);
    frame.render_widget(Paragraph::new(help), right);
}
