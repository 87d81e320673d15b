//! The pendant's state machine: one [`Pendant`] owns the engine (and so the controller, the
//! cell and the clock) and the pendant's own state; [`Pendant::handle`] applies one
//! [`Event`]. Time passes only in [`Pendant::advance`]: the pendant's clock moves by the
//! seconds given (wall-clock time in the terminal, simulated in scripts), and the controller
//! steps one control period at a time while something moves. Nothing here knows of a terminal
//! or a thread.
//!
//! Files: `respond.rs` (the key actions), `record.rs` (RECORD and saving), `comp.rs` (COMP mode:
//! STEP, RUN, HOLD), `jog.rs` (planning a jog), `teach.rs` (the module being taught).

use std::path::{Path, PathBuf};

use crate::cell::Cell;
use crate::interp::{BufferHost, Engine, EngineOptions, Value};
use crate::parser::Parse;
use crate::robot::Robot;
use crate::sim::Controller;

use super::action::{Action, Axis, Event, Hand, Increment, JogBy, Mode};
use super::error::{PendantError, Refusal};
use super::teach::{Teaching, is_point, parse_module_text, program_name_for};

/// A continuous jog brakes when its key has not repeated for this long, s.
pub const JOG_TIMEOUT: f64 = 0.15;

/// Enable turns itself off after this long without a key, s (a terminal cannot see a key held,
/// so the enable key toggles and this stands in for letting go of it).
pub const ENABLE_TIMEOUT: f64 = 15.0;

/// The speed keys' notches, percent.
pub const SPEED_NOTCHES: [f64; 12] = [
    1.0, 5.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0,
];

/// The speed override a session starts with, percent.
pub const DEFAULT_SPEED: f64 = 30.0;

/// Settings of a session.
#[derive(Debug, Clone, Default)]
pub struct PendantOptions {
    /// The module file: reopened when it exists, saved after every RECORD. `None`: teaching
    /// in memory only.
    pub file: Option<PathBuf>,
    /// The engine (control period, seed).
    pub engine: EngineOptions,
}

/// One line of the pendant's message log.
#[derive(Debug, Clone, PartialEq)]
pub struct Notice {
    /// The pendant's clock when it was said, s.
    pub at: f64,
    /// What to show.
    pub text: String,
    /// When it is a refusal (or a jog that stopped short, or a program error): its record.
    pub refusal: Option<Refusal>,
}

/// A recorded point, for the display and the report.
#[derive(Debug, Clone, PartialEq)]
pub struct PointView {
    /// Its name as the program writes it (`#p1` for a precision point).
    pub name: String,
    /// Its value (a transformation or a precision point).
    pub value: Value,
}

/// Where COMP mode's program is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompState {
    /// No program running (not started, ended, failed or aborted).
    Idle,
    /// RUN: the engine steps on.
    Running,
    /// STEP: the next statement runs, then its motion finishes (`motion`).
    Stepping { motion: bool },
    /// HOLD (or after a STEP): the engine is not stepped; `motion`: a stepped motion is still
    /// to finish.
    Held { motion: bool },
}

/// A jog in progress.
#[derive(Debug, Clone)]
pub(crate) struct ActiveJog {
    pub axis: Axis,
    pub positive: bool,
    /// Kept alive by repeats (braked [`JOG_TIMEOUT`] after the last).
    pub continuous: bool,
    /// The pendant's clock at the last press or repeat.
    pub last_key: f64,
    /// Braking (released, timed out, another key, enable off, E-STOP).
    pub braking: bool,
    /// Why it ends short of what was asked, reported when it stops there.
    pub reason: Option<PendantError>,
}

/// The teach pendant. See the module documentation.
pub struct Pendant {
    pub(crate) engine: Engine,
    pub(crate) host: BufferHost,
    pub(crate) mode: Mode,
    pub(crate) speed: f64,
    pub(crate) increment: Increment,
    pub(crate) enabled: bool,
    pub(crate) enable_deadline: f64,
    pub(crate) estop: bool,
    pub(crate) power: bool,
    /// The commanded jaws (the last hand action; they start open).
    pub(crate) hand: Hand,
    /// The pendant's clock, s.
    pub(crate) now: f64,
    /// Time given to `advance` not yet simulated (less than a control period), s.
    pending: f64,
    pub(crate) jog: Option<ActiveJog>,
    pub(crate) comp: CompState,
    /// The line a STEP ran, while its motion finishes.
    pub(crate) stepped_line: u32,
    /// After an E-STOP during a program: the program is aborted once the arm is at rest.
    pub(crate) abort_when_stopped: bool,
    pub(crate) teaching: Teaching,
    /// The module's display name in diagnostics.
    pub(crate) source_name: String,
    notices: Vec<Notice>,
    /// The last refused jog key, why, and when (repeats of it are not reported again).
    last_jog_refusal: Option<((Axis, bool), Refusal, f64)>,
    /// The last jog the planner refused and the state of the arm it was refused from: a held
    /// key repeats every 40 ms, and planning a 170° rotation again at each repeat, to be
    /// refused again, made a scripted hold run slower than real time.
    pub(crate) refused_jog: Option<super::jog::RefusedJog>,
    /// How many of `notices` [`Pendant::take_notices`] has handed out.
    notices_taken: usize,
}

impl Pendant {
    /// A session driving `robot` in `cell`. With `source` (the text of `options.file`), the
    /// module is reopened from it: its programs (the taught one is the program named after the
    /// file, else the first) and its locations. `Err` with the parse when it has syntax errors.
    pub fn new(
        robot: Robot,
        cell: Cell,
        options: PendantOptions,
        source: Option<&str>,
    ) -> Result<Pendant, Box<Parse>> {
        let program = program_name_for(options.file.as_deref());
        let source_name = options
            .file
            .as_ref()
            .map_or_else(|| "(pendant)".to_string(), |f| f.display().to_string());
        let (teaching, engine) = match (source, &options.file) {
            (Some(source), Some(file)) => {
                let parse = crate::parser::parse(source);
                if parse.has_errors() {
                    return Err(Box::new(parse));
                }
                let teaching = Teaching::from_parse(file.clone(), source, &parse, &program);
                let engine =
                    Engine::new(&parse.module, source, &source_name, robot, options.engine);
                (teaching, engine)
            }
            _ => {
                let teaching = Teaching::new(options.file.clone(), &program);
                let text = teaching.module_text(&[]);
                let parse = parse_module_text(&text);
                let engine = Engine::new(&parse.module, &text, &source_name, robot, options.engine);
                (teaching, engine)
            }
        };
        let mut pendant = Pendant {
            engine,
            host: BufferHost::default(),
            mode: Mode::Joint,
            speed: DEFAULT_SPEED,
            increment: Increment::Continuous,
            enabled: false,
            enable_deadline: 0.0,
            estop: false,
            power: true,
            hand: Hand::Open,
            now: 0.0,
            pending: 0.0,
            jog: None,
            comp: CompState::Idle,
            stepped_line: 0,
            abort_when_stopped: false,
            teaching,
            source_name,
            notices: Vec::new(),
            last_jog_refusal: None,
            refused_jog: None,
            notices_taken: 0,
        };
        pendant.engine.controller_mut().set_cell(cell);
        pendant.engine.set_monitor_speed(DEFAULT_SPEED);
        pendant.sync_engine_programs();
        let reopened = source.is_some();
        let text = match &pendant.teaching.file {
            Some(file) if reopened => format!(
                "reopened {}: program {}, {} point{}",
                file.display(),
                pendant.teaching.program_key(),
                pendant.teaching.points.len(),
                if pendant.teaching.points.len() == 1 {
                    ""
                } else {
                    "s"
                }
            ),
            Some(file) => format!(
                "teaching program {} into {}",
                pendant.teaching.program_key(),
                file.display()
            ),
            None => format!(
                "teaching program {} in memory (no file: nothing is saved)",
                pendant.teaching.program_key()
            ),
        };
        pendant.say(text);
        Ok(pendant)
    }

    /// Applies one event.
    pub fn handle(&mut self, event: Event) {
        match event {
            Event::Key(action) => self.act(action),
            Event::Tick { seconds } => self.advance(seconds),
        }
    }

    /// Applies one key action; a refusal goes to the message log. A held jog key that keeps
    /// being refused for the same reason is reported once, not at every repeat.
    pub fn act(&mut self, action: Action) {
        let key = match &action {
            Action::Jog { axis, positive, by } => {
                let held = match by {
                    JogBy::Hold => true,
                    JogBy::Distance(_) => false,
                    JogBy::Increment => self.increment == Increment::Continuous,
                };
                held.then_some((*axis, *positive))
            }
            _ => None,
        };
        if let Err(err) = self.respond(action) {
            let refusal = Refusal::from(&err);
            let repeated = key.is_some()
                && self.last_jog_refusal.as_ref().is_some_and(|(k, r, at)| {
                    Some(*k) == key && *r == refusal && self.now - at <= 2.0 * JOG_TIMEOUT
                });
            if let Some(key) = key {
                self.last_jog_refusal = Some((key, refusal.clone(), self.now));
            }
            if !repeated {
                self.refuse_with(refusal);
            }
        } else if key.is_some() {
            self.last_jog_refusal = None;
        }
    }

    /// Lets `seconds` pass: the arm, the jaws and a running program move one control period at
    /// a time; timeouts (jog repeat, enable) are checked every period. While nothing moves,
    /// simulated time stands still (as in `rpl run`, time passes only while something waits).
    pub fn advance(&mut self, seconds: f64) {
        if !(seconds.is_finite() && seconds > 0.0) {
            return;
        }
        let dt = self.controller().dt();
        self.pending += seconds;
        while self.pending >= dt * (1.0 - 1e-9) {
            if self.is_idle() {
                let periods = (self.pending / dt + 1e-9).floor();
                self.now += periods * dt;
                self.pending = (self.pending - periods * dt).max(0.0);
                self.check_enable_timeout();
                break;
            }
            self.pending -= dt;
            self.now += dt;
            self.period();
        }
    }

    /// Whether nothing moves and nothing runs: no jog, the arm and the jaws at rest, no program
    /// stepping.
    pub fn is_idle(&self) -> bool {
        self.jog.is_none()
            && !self.abort_when_stopped
            && !matches!(self.comp, CompState::Running | CompState::Stepping { .. })
            && !self.controller().is_busy()
    }

    /// One control period.
    fn period(&mut self) {
        let now = self.now;
        if let Some(jog) = &mut self.jog
            && jog.continuous
            && !jog.braking
            && now - jog.last_key > JOG_TIMEOUT + 1e-9
        {
            jog.braking = true;
            self.engine.controller_mut().stop_motion();
        }
        self.check_enable_timeout();
        match self.comp {
            CompState::Running | CompState::Stepping { .. } => self.comp_period(),
            // A held program's motion stands still (until an E-STOP brakes it).
            CompState::Held { .. } if !self.abort_when_stopped => {}
            _ => {
                if self.controller().is_busy() {
                    self.engine.controller_mut().tick(0);
                    self.after_manual_period();
                }
            }
        }
        if self.jog.is_some() && !self.controller().is_moving() {
            let jog = self.jog.take().expect("checked");
            if !jog.braking
                && let Some(reason) = jog.reason
            {
                let refusal = Refusal::from(&reason);
                self.last_jog_refusal = Some(((jog.axis, jog.positive), refusal.clone(), self.now));
                self.refuse_with(refusal);
            }
        }
        if self.abort_when_stopped && !self.controller().is_moving() {
            self.abort_when_stopped = false;
            self.engine.abort();
            self.comp = CompState::Idle;
        }
    }

    /// After a period of manual motion: a collision (which a jog's contact stop should have
    /// prevented) brakes the arm and is reported.
    fn after_manual_period(&mut self) {
        if let Some(hit) = self.engine.controller_mut().take_collision() {
            self.engine.controller_mut().abort_motion("collision", 0);
            if let Some(jog) = &mut self.jog {
                jog.braking = true;
            }
            self.refuse(&PendantError::Collision {
                object: hit.object,
                depth: hit.depth,
            });
        }
    }

    pub(crate) fn check_enable_timeout(&mut self) {
        let program_runs = matches!(self.comp, CompState::Running | CompState::Stepping { .. });
        if program_runs {
            self.enable_deadline = self.now + ENABLE_TIMEOUT;
        }
        if self.enabled && self.now >= self.enable_deadline - 1e-9 {
            self.enabled = false;
            self.brake_jog();
            self.say(format!(
                "enable off: {ENABLE_TIMEOUT} s without a key (press the enable key again)"
            ));
        }
    }

    /// Brakes a jog in progress (its end is not reported).
    pub(crate) fn brake_jog(&mut self) {
        if let Some(jog) = &mut self.jog
            && !jog.braking
        {
            jog.braking = true;
            self.engine.controller_mut().stop_motion();
        }
    }

    /// A key was pressed: enable stays on for another [`ENABLE_TIMEOUT`].
    pub(crate) fn activity(&mut self) {
        self.enable_deadline = self.now + ENABLE_TIMEOUT;
    }

    /// Adds a message to the log.
    pub(crate) fn say(&mut self, text: impl Into<String>) {
        self.notices.push(Notice {
            at: self.now,
            text: text.into(),
            refusal: None,
        });
    }

    /// Adds a refusal to the log.
    pub(crate) fn refuse(&mut self, err: &PendantError) {
        self.refuse_with(Refusal::from(err));
    }

    /// Adds a refusal record (a pendant error or a program's runtime error) to the log.
    pub(crate) fn refuse_with(&mut self, refusal: Refusal) {
        self.notices.push(Notice {
            at: self.now,
            text: refusal.message.clone(),
            refusal: Some(refusal),
        });
    }

    /// Rebuilds the engine's programs from the taught module's text, so that the engine runs
    /// (and numbers lines as) what is saved. Only while no program is active.
    pub(crate) fn sync_engine_programs(&mut self) {
        let text = self.teaching.module_text(&self.engine.global_entries());
        let parse = parse_module_text(&text);
        self.engine
            .replace_programs(&parse.module, &text, &self.source_name, &parse.diagnostics);
    }

    // ----- what front-ends read -----

    /// The engine (the programs, the globals).
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The controller (the arm, the jaws, the cell's world, the clock).
    pub fn controller(&self) -> &Controller {
        self.engine.controller()
    }

    /// The controller, to attach trace and event sinks before the session starts.
    pub fn controller_mut(&mut self) -> &mut Controller {
        self.engine.controller_mut()
    }

    /// The mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The speed override, percent.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The jog increment.
    pub fn increment(&self) -> Increment {
        self.increment
    }

    /// Whether enable is on.
    pub fn enabled(&self) -> bool {
        self.enabled
    }

    /// Seconds until enable turns itself off (0 when off).
    pub fn enable_remaining(&self) -> f64 {
        if self.enabled {
            (self.enable_deadline - self.now).max(0.0)
        } else {
            0.0
        }
    }

    /// Whether E-STOP is on.
    pub fn estop(&self) -> bool {
        self.estop
    }

    /// Whether arm power is on (off from an E-STOP to its reset).
    pub fn power(&self) -> bool {
        self.power
    }

    /// The pendant's clock, s.
    pub fn now(&self) -> f64 {
        self.now
    }

    /// COMP mode's program state.
    pub fn comp_state(&self) -> CompState {
        self.comp
    }

    /// The module file, if teaching into one.
    pub fn file(&self) -> Option<&Path> {
        self.teaching.file.as_deref()
    }

    /// The taught program's name.
    pub fn program_name(&self) -> &str {
        self.teaching.program_key()
    }

    /// The taught program's lines with their line numbers in the module, and the line the
    /// program is at when one is running or held.
    pub fn program_lines(&self) -> (Vec<(u32, String)>, Option<u32>) {
        let first = self.teaching.taught_first_line();
        let lines = self
            .teaching
            .taught_text()
            .lines()
            .enumerate()
            .map(|(i, l)| (first + i as u32, l.to_string()))
            .collect();
        let current = if self.engine.is_active() {
            self.engine.current_line()
        } else {
            None
        };
        (lines, current)
    }

    /// The recorded points, in the order they were loaded or first recorded.
    pub fn points(&self) -> Vec<PointView> {
        self.teaching
            .points
            .iter()
            .filter_map(|name| {
                let value = self.engine.global(name)?;
                is_point(&value).then(|| PointView {
                    name: name.clone(),
                    value,
                })
            })
            .collect()
    }

    /// The message log from the start.
    pub fn notices(&self) -> &[Notice] {
        &self.notices
    }

    /// The notices added since the last call.
    pub fn take_notices(&mut self) -> Vec<Notice> {
        let new = self.notices[self.notices_taken..].to_vec();
        self.notices_taken = self.notices.len();
        new
    }

    /// The last message, for the message line.
    pub fn last_notice(&self) -> Option<&Notice> {
        self.notices.last()
    }

    /// Whether a jog is in progress.
    pub fn jogging(&self) -> bool {
        self.jog.is_some()
    }
}
