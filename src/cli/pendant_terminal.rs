//! The pendant on a terminal: ratatui with crossterm. The loop reads key events, hands them to
//! the screen's key handler (`pendant::screen::keys`, which turns them into pendant actions),
//! lets the pendant's clock follow the wall clock, and redraws: every 33 ms (30 frames per
//! second) while anything moves, every 250 ms otherwise.
//!
//! A terminal reports a held key only as repeated presses, after its autorepeat delay; where it
//! reports releases too (the kitty keyboard protocol, asked for when the terminal supports it),
//! a held jog key is kept alive every frame until its release.

use std::io::stdout;
use std::time::{Duration, Instant};

use ratatui::crossterm::event::{
    self, Event, KeyEventKind, KeyboardEnhancementFlags, PopKeyboardEnhancementFlags,
    PushKeyboardEnhancementFlags,
};
use ratatui::crossterm::execute;
use ratatui::crossterm::terminal::supports_keyboard_enhancement;

use super::Status;
use super::pendant::Outputs;
use crate::pendant::screen::keys::{KeyOutcome, handle_key, jog_action};
use crate::pendant::screen::{Ui, draw};
use crate::pendant::{Action, Pendant};

/// A frame while something moves.
const FRAME: Duration = Duration::from_millis(33);

/// A frame while nothing moves (the enable countdown still changes).
const IDLE_FRAME: Duration = Duration::from_millis(250);

/// The longest wall-clock gap simulated at once (a suspended terminal does not become minutes
/// of motion).
const MAX_STEP: f64 = 0.25;

pub(crate) fn run(mut pendant: Pendant, outputs: Outputs) -> Status {
    let mut terminal = ratatui::init();
    let releases = matches!(supports_keyboard_enhancement(), Ok(true))
        && execute!(
            stdout(),
            PushKeyboardEnhancementFlags(KeyboardEnhancementFlags::REPORT_EVENT_TYPES)
        )
        .is_ok();
    let mut ui = Ui::new(&pendant);
    let mut last = Instant::now();
    // With release events: the jog key held down, kept alive every frame.
    let mut held: Option<(char, Action)> = None;
    let result = loop {
        if let Err(err) = terminal.draw(|frame| draw(frame, &pendant, &mut ui)) {
            break Err(err);
        }
        let wait = if pendant.is_idle() { IDLE_FRAME } else { FRAME };
        let deadline = Instant::now() + wait;
        let mut quit = false;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match event::poll(left) {
                Ok(true) => {}
                Ok(false) => break,
                Err(err) => return finish(pendant, outputs, releases, Err(err)),
            }
            let Ok(event) = event::read() else { break };
            if let Event::Key(key) = event {
                if key.kind == KeyEventKind::Release {
                    held = None;
                }
                let outcome = handle_key(&mut ui, &mut pendant, key);
                match outcome {
                    KeyOutcome::Quit => quit = true,
                    KeyOutcome::JogHeld if releases && key.kind == KeyEventKind::Press => {
                        if let event::KeyCode::Char(c) = key.code {
                            held =
                                jog_action(pendant.mode(), c.to_ascii_lowercase()).map(|a| (c, a));
                        }
                    }
                    _ => {}
                }
            }
            if quit {
                break;
            }
        }
        if quit {
            break Ok(());
        }
        if let Some((_, action)) = &held {
            pendant.act(action.clone());
        }
        let now = Instant::now();
        pendant.advance(now.duration_since(last).as_secs_f64().min(MAX_STEP));
        last = now;
    };
    finish(pendant, outputs, releases, result)
}

fn finish(
    mut pendant: Pendant,
    outputs: Outputs,
    releases: bool,
    result: std::io::Result<()>,
) -> Status {
    if releases {
        let _ = execute!(stdout(), PopKeyboardEnhancementFlags);
    }
    ratatui::restore();
    let written = outputs.finish(&mut pendant);
    match result {
        Ok(()) if written => Status::Success,
        Ok(()) => Status::Failed,
        Err(err) => {
            eprintln!("rpl pendant: terminal error: {err}");
            Status::Failed
        }
    }
}
