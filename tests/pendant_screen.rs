//! Snapshots of the pendant's main screen (ratatui `TestBackend`, text only) in several states:
//! a fresh session in the tower cell, teaching in WORLD mode, COMP mode holding the program at a
//! highlighted line, an E-STOP with its refusal on the message line, the help overlay. The
//! states come from scripted sessions, so the screens are deterministic.

use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use rpl::cell::builtin_cell;
use rpl::pendant::screen::keys::{KEYS, KeyOutcome, handle_key};
use rpl::pendant::screen::{Ui, draw};
use rpl::pendant::script::{apply, parse_line};
use rpl::pendant::{Action, CompState, ENABLE_TIMEOUT, Mode, Pendant, PendantOptions};
use rpl::robot::builtin_robot;

const WIDTH: u16 = 120;
const HEIGHT: u16 = 40;

fn pendant() -> Pendant {
    Pendant::new(
        builtin_robot("puma560").unwrap(),
        builtin_cell("tower").unwrap(),
        PendantOptions::default(),
        None,
    )
    .unwrap()
}

fn run(p: &mut Pendant, script: &str) {
    for line in script.lines() {
        if let Some(command) = parse_line(line).unwrap() {
            apply(p, &command);
        }
    }
}

fn screen(p: &Pendant, ui: &mut Ui) -> String {
    let mut terminal = Terminal::new(TestBackend::new(WIDTH, HEIGHT)).unwrap();
    terminal.draw(|frame| draw(frame, p, ui)).unwrap();
    terminal.backend().to_string()
}

const TEACH: &str = "\
enable on
speed 100
mode free
free j2 45
free j3 -135
free j5 45
mode joint
record
mode world
jog +z 50
record
jog -x 100
record
";

#[test]
fn a_fresh_session() {
    let p = pendant();
    let mut ui = Ui::new(&p);
    insta::assert_snapshot!(screen(&p, &mut ui));
}

#[test]
fn teaching_in_world_mode() {
    let mut p = pendant();
    run(&mut p, TEACH);
    let mut ui = Ui::new(&p);
    let text = screen(&p, &mut ui);
    assert!(text.contains("MODE  WORLD"));
    assert!(text.contains("MOVES p3"));
    insta::assert_snapshot!(text);
}

#[test]
fn comp_mode_holds_the_program_at_the_highlighted_line() {
    let mut p = pendant();
    run(&mut p, TEACH);
    run(&mut p, "mode comp\nstep\nstep");
    assert_eq!(p.comp_state(), CompState::Held { motion: false });
    assert_eq!(p.program_lines().1, Some(4));
    let mut ui = Ui::new(&p);
    let text = screen(&p, &mut ui);
    assert!(text.contains("▶   4     MOVES p3"), "{text}");
    insta::assert_snapshot!(text);
}

#[test]
fn an_estop_and_its_refusal() {
    let mut p = pendant();
    run(&mut p, TEACH);
    run(&mut p, "estop\njog +x 10");
    let mut ui = Ui::new(&p);
    let text = screen(&p, &mut ui);
    assert!(text.contains("E-STOP is on"), "{text}");
    insta::assert_snapshot!(text);
}

#[test]
fn the_help_overlay_lists_every_key() {
    let mut p = pendant();
    let mut ui = Ui::new(&p);
    let key = KeyEvent::new(KeyCode::Char('?'), KeyModifiers::NONE);
    assert_eq!(handle_key(&mut ui, &mut p, key), KeyOutcome::Done);
    assert!(ui.help);
    let text = screen(&p, &mut ui);
    for (keys, what) in KEYS {
        assert!(text.contains(keys), "{keys}");
        assert!(text.contains(what), "{what}");
    }
    assert!(text.contains(&format!("after {ENABLE_TIMEOUT} s")));
    insta::assert_snapshot!(text);
}

#[test]
fn keys_drive_the_same_state_machine() {
    let mut p = pendant();
    let mut ui = Ui::new(&p);
    let press = |ui: &mut Ui, p: &mut Pendant, code: KeyCode| {
        handle_key(ui, p, KeyEvent::new(code, KeyModifiers::NONE))
    };
    press(&mut ui, &mut p, KeyCode::Char(' '));
    assert!(p.enabled());
    press(&mut ui, &mut p, KeyCode::Char('i'));
    press(&mut ui, &mut p, KeyCode::Char('i'));
    // Steps of 1: `t` is joint 5 +.
    assert_eq!(
        press(&mut ui, &mut p, KeyCode::Char('t')),
        KeyOutcome::JogHeld
    );
    p.advance(1.0);
    assert_eq!(p.controller().joints()[4], 1.0);
    press(&mut ui, &mut p, KeyCode::F(4));
    assert_eq!(p.mode(), Mode::Free);
    press(&mut ui, &mut p, KeyCode::Char('2'));
    for c in "45".chars() {
        press(&mut ui, &mut p, KeyCode::Char(c));
    }
    press(&mut ui, &mut p, KeyCode::Enter);
    p.advance(10.0);
    assert_eq!(p.controller().joints()[1], 45.0);
    press(&mut ui, &mut p, KeyCode::Enter);
    assert_eq!(p.points().len(), 1);
    assert_eq!(p.points()[0].name, "p1");
    press(&mut ui, &mut p, KeyCode::Esc);
    assert!(p.estop());
    press(&mut ui, &mut p, KeyCode::Char('R'));
    assert!(!p.estop());
    let quit = handle_key(
        &mut ui,
        &mut p,
        KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL),
    );
    assert_eq!(quit, KeyOutcome::Quit);
    p.act(Action::Hold);
}

/// The README's screenshot (`docs/pendant.svg`) is this buffer: the PUMA in the tower cell
/// after teaching three points, in COMP mode held at line 4. `RPL_BLESS_SCREENSHOT=1` rewrites
/// it.
#[test]
fn the_readme_screenshot_is_the_current_screen() {
    let mut p = pendant();
    run(&mut p, TEACH);
    run(&mut p, "mode comp\nstep\nstep");
    let mut ui = Ui::new(&p);
    let mut terminal = Terminal::new(TestBackend::new(WIDTH, HEIGHT)).unwrap();
    terminal.draw(|frame| draw(frame, &p, &mut ui)).unwrap();
    let svg = rpl::pendant::screen::svg::buffer_svg(terminal.backend().buffer());
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/pendant.svg");
    if std::env::var_os("RPL_BLESS_SCREENSHOT").is_some() {
        std::fs::write(&path, &svg).unwrap();
    }
    let saved = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        saved == svg,
        "docs/pendant.svg is out of date: run with RPL_BLESS_SCREENSHOT=1"
    );
}

#[test]
fn any_terminal_size_draws() {
    let mut p = pendant();
    run(&mut p, TEACH);
    let mut ui = Ui::new(&p);
    ui.help = true;
    for (w, h) in [(1, 1), (10, 5), (40, 12), (80, 24), (300, 90)] {
        let mut terminal = Terminal::new(TestBackend::new(w, h)).unwrap();
        terminal.draw(|frame| draw(frame, &p, &mut ui)).unwrap();
    }
}
