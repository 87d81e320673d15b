//! The terminal pendant's keys: one table ([`KEYS`]) that both the key handler and the help
//! overlay read, so the help lists exactly what the keys do.
//!
//! Jog keys come in pairs on the left of the keyboard, one pair per joint or axis: `q`/`a`
//! (+/− joint 1, or X), `w`/`s` (joint 2, Y), `e`/`d` (3, Z), `r`/`f` (4, RX), `t`/`g` (5, RY),
//! `y`/`h` (6, RZ), `u`/`j` (7). In COMP mode `s`, `g` and `h` are STEP, RUN (go) and HOLD.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use super::super::action::{Action, Axis, Hand, JogBy, Mode};
use super::super::machine::Pendant;
use super::{Input, InputKind, Ui};

/// The jog keys: (+, −) per joint or axis index.
pub const JOG_KEYS: [(char, char); 7] = [
    ('q', 'a'),
    ('w', 's'),
    ('e', 'd'),
    ('r', 'f'),
    ('t', 'g'),
    ('y', 'h'),
    ('u', 'j'),
];

/// One line of the help overlay: the keys and what they do.
pub const KEYS: &[(&str, &str)] = &[
    ("Tab / Shift-Tab", "next / previous mode"),
    ("F1 F2 F3 F4 F5", "JOINT  WORLD  TOOL  FREE  COMP"),
    (
        "Space",
        "enable (deadman) on / off; off by itself after 15 s without a key",
    ),
    (
        "q/a w/s e/d r/f t/g y/h",
        "jog + / -: joints 1-6 (JOINT, FREE), X Y Z RX RY RZ (WORLD, TOOL)",
    ),
    ("u/j", "jog + / -: joint 7"),
    ("i", "jog increment: continuous, 0.1, 1, 10 (mm or deg)"),
    ("+ / -", "speed override up / down (1-100 %)"),
    (
        "1 ... 9",
        "FREE mode: type joint N's value, Enter to move there",
    ),
    ("Enter", "RECORD the pose as the next point (p1, p2, ...)"),
    ("n", "RECORD under a typed name"),
    ("o / c", "open / close the jaws"),
    ("s  g  h", "COMP mode: STEP  RUN (go)  HOLD"),
    ("Esc", "E-STOP (also cancels a typed entry)"),
    ("R", "reset after an E-STOP"),
    ("?", "this help (any key closes it)"),
    ("Ctrl-C / Ctrl-Q", "quit (the module is already saved)"),
];

/// What the terminal loop must do after a key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyOutcome {
    /// Nothing more.
    Done,
    /// A jog key went down: keep it alive until it is released (terminals that report it).
    JogHeld,
    /// Quit.
    Quit,
}

/// The jog action of key `c` in `mode`, if it is a jog key.
pub fn jog_action(mode: Mode, c: char) -> Option<Action> {
    let (index, positive) = JOG_KEYS
        .iter()
        .enumerate()
        .find_map(|(i, &(plus, minus))| {
            if c == plus {
                Some((i, true))
            } else if c == minus {
                Some((i, false))
            } else {
                None
            }
        })?;
    let axis = Axis::for_key(mode, index)?;
    Some(Action::Jog {
        axis,
        positive,
        by: JogBy::Increment,
    })
}

/// Handles one key event: maps it to pendant actions (applied at once) or to the screen's own
/// state (help, typed entries).
pub fn handle_key(ui: &mut Ui, pendant: &mut Pendant, key: KeyEvent) -> KeyOutcome {
    if key.kind == KeyEventKind::Release {
        if let KeyCode::Char(c) = key.code
            && jog_action(pendant.mode(), c).is_some()
        {
            pendant.act(Action::JogRelease);
        }
        return KeyOutcome::Done;
    }
    let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
    if ctrl && matches!(key.code, KeyCode::Char('c') | KeyCode::Char('q')) {
        return KeyOutcome::Quit;
    }
    if key.code == KeyCode::Esc {
        ui.input = None;
        ui.help = false;
        pendant.act(Action::EStop);
        return KeyOutcome::Done;
    }
    if ui.help {
        ui.help = false;
        return KeyOutcome::Done;
    }
    if let Some(input) = &mut ui.input {
        match key.code {
            KeyCode::Enter => {
                let Input { kind, text } = ui.input.take().expect("checked");
                match kind {
                    InputKind::Name => pendant.act(Action::Record {
                        name: Some(text.trim().to_string()),
                    }),
                    InputKind::JointValue(joint) => match text.trim().parse::<f64>() {
                        Ok(value) if value.is_finite() => {
                            pendant.act(Action::Free { joint, value });
                        }
                        _ => ui.note = Some(format!("`{text}` is not a number")),
                    },
                }
            }
            KeyCode::Backspace => {
                input.text.pop();
            }
            KeyCode::Char(c) if input.text.len() < 32 => {
                let accept = match input.kind {
                    InputKind::Name => c.is_ascii_alphanumeric() || c == '.' || c == '_',
                    InputKind::JointValue(_) => c.is_ascii_digit() || c == '.' || c == '-',
                };
                if accept {
                    input.text.push(c);
                }
            }
            _ => {}
        }
        return KeyOutcome::Done;
    }
    ui.note = None;
    let mode = pendant.mode();
    let action = match key.code {
        KeyCode::Tab => Action::CycleMode { forward: true },
        KeyCode::BackTab => Action::CycleMode { forward: false },
        KeyCode::F(n @ 1..=5) => Action::Mode {
            mode: Mode::ALL[usize::from(n) - 1],
        },
        KeyCode::Enter => Action::Record { name: None },
        KeyCode::Char(' ') => Action::ToggleEnable,
        KeyCode::Char('?') => {
            ui.help = true;
            return KeyOutcome::Done;
        }
        KeyCode::Char('n') => {
            ui.input = Some(Input {
                kind: InputKind::Name,
                text: String::new(),
            });
            return KeyOutcome::Done;
        }
        KeyCode::Char(c @ '1'..='9') if mode == Mode::Free => {
            let joint = usize::from(c as u8 - b'1');
            ui.input = Some(Input {
                kind: InputKind::JointValue(joint),
                text: String::new(),
            });
            return KeyOutcome::Done;
        }
        KeyCode::Char('i') => Action::CycleIncrement,
        KeyCode::Char('+') | KeyCode::Char('=') => Action::SpeedStep { up: true },
        KeyCode::Char('-') => Action::SpeedStep { up: false },
        KeyCode::Char('o') => Action::Hand { hand: Hand::Open },
        KeyCode::Char('c') => Action::Hand { hand: Hand::Close },
        KeyCode::Char('R') => Action::Reset,
        KeyCode::Char('s') if mode == Mode::Comp => Action::Step,
        KeyCode::Char('g') if mode == Mode::Comp => Action::Run,
        KeyCode::Char('h') if mode == Mode::Comp => Action::Hold,
        KeyCode::Char(c) => match jog_action(mode, c.to_ascii_lowercase()) {
            Some(action) => {
                pendant.act(action);
                return KeyOutcome::JogHeld;
            }
            None => return KeyOutcome::Done,
        },
        _ => return KeyOutcome::Done,
    };
    pendant.act(action);
    KeyOutcome::Done
}
