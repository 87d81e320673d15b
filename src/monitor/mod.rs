//! The V+ monitor as a library: a [`Session`] owns one engine (the live simulated arm), the
//! programs entered or loaded, and the monitor's state; [`Session::handle_line`] takes one line
//! typed at the prompt and returns the text to show. Nothing here touches the terminal: the
//! scripted front-end and the rustyline front-end (`crate::cli::repl`) both drive a session.
//!
//! - A line whose first word is a monitor command (any unique prefix: `EX` = EXECUTE) runs
//!   the command; any other line is a statement executed at once (V+ `DO`).
//! - `.PROGRAM name(params)` starts entering a program; lines are collected up to `.END`, then
//!   the program is parsed and replaces any program of that name.
//! - EXECUTE starts a program; the front-end advances it with [`Session::advance`] (in steps
//!   of simulated time) or [`Session::run_until_stopped`], and commands typed meanwhile see
//!   the run mid-way (prompt `*`).
//!
//! Files: `command` (words and abbreviations), `exec` (EXECUTE, stepping, PROCEED, RETRY,
//! ABORT, PANIC), `locations` (HERE, WHERE, POINT, TEACH), `listing` (LISTx, STATUS),
//! `storage` (STORE, LOAD, DELETE), `help`, `engine_ext` (what the monitor adds to the
//! engine).

pub mod command;
mod engine_ext;
pub mod error;
mod exec;
pub mod help;
mod listing;
mod locations;
pub mod storage;

pub use engine_ext::GlobalEntry;
pub use error::MonitorError;

use std::fmt::Write as _;
use std::sync::Arc;

use miette::{Diagnostic, NamedSource};

use crate::ast::{Item, Module};
use crate::interp::{Engine, EngineOptions, Host};
use crate::monitor::command::{Command, Resolved, resolve};
use crate::robot::Robot;

/// Steps [`Session::run_until_stopped`] may take before it stops a runaway program.
pub const STEP_BUDGET: u64 = 50_000_000;

/// The name of the monitor's program memory in diagnostics.
pub const MEMORY_NAME: &str = "memory";

/// What a line produced: the text to print (diagnostics already rendered, in order) and how
/// many of its messages were errors.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Output {
    /// Text to print, each line ending in a line break.
    pub text: String,
    /// Errors among it.
    pub errors: usize,
}

impl Output {
    /// Appends a line of text.
    pub fn line(&mut self, text: impl AsRef<str>) {
        self.text.push_str(text.as_ref());
        self.text.push('\n');
    }

    /// Appends everything of `other`.
    pub fn append(&mut self, other: Output) {
        self.text.push_str(&other.text);
        self.errors += other.errors;
    }
}

/// A program in the monitor's memory: its canonical text (as LISTP shows and STORE writes).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct StoredProgram {
    pub name: String,
    pub key: String,
    pub text: String,
}

/// How the monitor sees the program it last started.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum RunState {
    /// No program started, or the last one ended.
    Idle,
    /// Executing (prompt `*`).
    Executing,
    /// Stopped before a statement (PAUSE, XSTEP, SSTEP, PANIC): PROCEED goes on.
    Paused,
    /// Stopped by an error: RETRY re-runs the statement, PROCEED goes on after it.
    Failed,
}

/// TEACH in progress: the next element of `name` to record.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Teach {
    pub name: String,
    pub next: usize,
}

/// Settings of a session.
#[derive(Debug, Clone, Default)]
pub struct SessionOptions {
    /// The engine's settings (control period, seed).
    pub engine: EngineOptions,
    /// Render diagnostics with colour.
    pub color: bool,
}

/// One monitor session. See the module documentation.
pub struct Session {
    pub(crate) engine: Engine,
    pub(crate) programs: Vec<StoredProgram>,
    /// All programs' texts, one after the other: the engine's source.
    pub(crate) memory: String,
    /// First line (1-based) of each program in `memory`, in `programs` order.
    pub(crate) starts: Vec<u32>,
    pub(crate) host: MonitorHost,
    entry: Option<Vec<String>>,
    pub(crate) teach: Option<Teach>,
    pub(crate) run: RunState,
    /// The program started last, and the cycles still to run after the current one
    /// (negative: without end).
    pub(crate) started: Option<(String, Vec<crate::interp::Value>)>,
    pub(crate) cycles_left: i64,
    /// The joints at the start of a run, restored at its end under DRY.RUN.
    pub(crate) dry_start: Option<Vec<f64>>,
    color: bool,
    quit: bool,
    /// The files the session runs with (robot, cell): STORE never writes over them.
    inputs: Vec<crate::fsutil::InputFile>,
}

impl Session {
    /// A session driving `robot`, with no programs, power on and the arm at its ready pose.
    pub fn new(robot: Robot, options: SessionOptions) -> Self {
        let engine = Engine::new(&Module::default(), "", MEMORY_NAME, robot, options.engine);
        Session {
            engine,
            programs: Vec::new(),
            memory: String::new(),
            starts: Vec::new(),
            host: MonitorHost::default(),
            entry: None,
            teach: None,
            run: RunState::Idle,
            started: None,
            cycles_left: 0,
            dry_start: None,
            color: options.color,
            quit: false,
            inputs: Vec::new(),
        }
    }

    /// Names the files the session runs with (its robot and cell files), which STORE refuses
    /// to write over (`rpl::file::same_file`), as `rpl run` refuses a trace onto them.
    pub fn set_inputs(&mut self, inputs: Vec<crate::fsutil::InputFile>) {
        self.inputs = inputs;
    }

    /// The files STORE may not write over.
    pub(crate) fn inputs(&self) -> &[crate::fsutil::InputFile] {
        &self.inputs
    }

    /// The engine (read only: the arm, the globals).
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The engine, to attach trace and event sinks or put the arm in a cell.
    pub fn engine_mut(&mut self) -> &mut Engine {
        &mut self.engine
    }

    /// The prompt V+ shows now: `.` idle, `*` while a program executes; while a program is
    /// being entered, the number of the next step and `?`; while teaching, the next point.
    pub fn prompt(&self) -> String {
        if let Some(lines) = &self.entry {
            return format!("{:>3}? ", lines.len());
        }
        if let Some(teach) = &self.teach {
            return format!("TEACH {}[{}]. ", teach.name, teach.next);
        }
        match self.run {
            RunState::Executing => "* ".into(),
            _ => ". ".into(),
        }
    }

    /// Whether a program is executing (the front-end should keep calling [`Session::advance`]).
    pub fn is_executing(&self) -> bool {
        self.run == RunState::Executing
    }

    /// Whether QUIT was typed.
    pub fn quit_requested(&self) -> bool {
        self.quit
    }

    /// The control period, seconds.
    pub fn dt(&self) -> f64 {
        self.engine.controller().dt()
    }

    /// The loaded programs' names, as written.
    pub fn program_names(&self) -> Vec<String> {
        self.programs.iter().map(|p| p.name.clone()).collect()
    }

    /// The names of the defined global variables.
    pub fn variable_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self
            .engine
            .global_entries()
            .into_iter()
            .map(|e| e.name)
            .collect();
        names.dedup();
        names
    }

    /// The end of the input (a script's last line read): a program still being entered
    /// after `.PROGRAM` is dropped with `rpl::monitor::unfinished_program`.
    pub fn end_of_input(&mut self) -> Output {
        let mut out = Output::default();
        if let Some(lines) = self.entry.take() {
            let header = lines.first().map(String::as_str).unwrap_or("");
            let name = header
                .trim()
                .get(8..)
                .unwrap_or("")
                .split(|c: char| c == '(' || c == ';' || c.is_whitespace())
                .find(|word| !word.is_empty())
                .unwrap_or("")
                .to_string();
            self.error(&mut out, &MonitorError::UnfinishedProgram { name });
        }
        out
    }

    /// Handles one line typed at the prompt.
    pub fn handle_line(&mut self, line: &str) -> Output {
        let mut out = Output::default();
        if let Some(lines) = &mut self.entry {
            let trimmed = line.trim();
            lines.push(line.to_string());
            if trimmed
                .get(..4)
                .is_some_and(|w| w.eq_ignore_ascii_case(".END"))
            {
                let lines = self.entry.take().unwrap_or_default();
                self.define_programs(&lines.join("\n"), "entry", &mut out);
            }
            return out;
        }
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with(';') {
            if trimmed.is_empty() && self.teach.is_some() {
                self.teach_record(&mut out);
            }
            return out;
        }
        if trimmed
            .get(..8)
            .is_some_and(|w| w.eq_ignore_ascii_case(".PROGRAM"))
        {
            if self.run == RunState::Executing {
                self.error(
                    &mut out,
                    &MonitorError::Busy {
                        command: ".PROGRAM",
                    },
                );
                return out;
            }
            self.entry = Some(vec![line.to_string()]);
            return out;
        }
        if let Some(teach) = &self.teach {
            let upper = trimmed.to_ascii_uppercase();
            if ["DONE", "D", "DO"].contains(&upper.as_str()) || upper == "DON" {
                let n = teach.next;
                out.line(format!("{n} point{} taught", if n == 1 { "" } else { "s" }));
                self.teach = None;
                return out;
            }
            if upper.len() >= 3 && "RECORD".starts_with(&upper) {
                self.teach_record(&mut out);
                return out;
            }
        }
        let (first, rest) = split_word(trimmed);
        // `x = 3`, `a[1] = 2`: an assignment even when the name is a command prefix.
        let assignment = rest.trim_start().starts_with(['=', '[']);
        let resolved = if assignment {
            Ok(Resolved::Statement)
        } else {
            resolve(first)
        };
        match resolved {
            Ok(Resolved::Command(command)) => self.command(command, rest.trim(), trimmed, &mut out),
            Ok(Resolved::Statement) => self.statement_now(trimmed, &mut out),
            Err(err) => self.error(&mut out, &err),
        }
        out
    }

    fn command(&mut self, command: Command, args: &str, line: &str, out: &mut Output) {
        match command {
            Command::Execute => self.execute(args, out),
            Command::Xstep => self.step_command(args, false, out),
            Command::Sstep => self.step_command(args, true, out),
            Command::Proceed => self.proceed(false, out),
            Command::Retry => self.proceed(true, out),
            Command::Abort => self.abort(out),
            Command::Panic => self.panic(out),
            Command::Here | Command::Point => self.statement_now(line, out),
            Command::Where => self.where_(out),
            Command::Teach => self.teach_start(args, out),
            Command::Listl => self.listl(args, out),
            Command::Listp => self.listp(args, out),
            Command::Listr => self.listr(args, out),
            Command::Lists => self.lists(args, out),
            Command::Store => self.store(args, out),
            Command::Load => self.load(args, out),
            Command::Delete => self.delete(args, out),
            Command::Speed => self.speed(args, out),
            Command::Status => self.status(out),
            Command::Enable => self.switch(args, true, out),
            Command::Disable => self.switch(args, false, out),
            Command::Help => self.help(args, out),
            Command::Quit => self.quit = true,
            Command::Do => {
                if args.is_empty() {
                    let err = bad(Command::Do, "a statement is needed");
                    self.error(out, &err);
                } else {
                    self.statement_now(args, out);
                }
            }
        }
    }

    /// Renders a diagnostic into `out` and counts it as an error.
    pub(crate) fn error(&self, out: &mut Output, diagnostic: &dyn Diagnostic) {
        out.text.push_str(&crate::diagnostic::render(
            diagnostic,
            self.color,
            crate::diagnostic::DEFAULT_WIDTH,
        ));
        out.errors += 1;
    }

    /// Renders a warning (not counted as an error).
    pub(crate) fn warning(&self, out: &mut Output, diagnostic: &dyn Diagnostic) {
        out.text.push_str(&crate::diagnostic::render(
            diagnostic,
            self.color,
            crate::diagnostic::DEFAULT_WIDTH,
        ));
    }

    /// Moves the TYPE output collected so far into `out`.
    pub(crate) fn drain_host(&mut self, out: &mut Output) {
        for line in self.host.lines.drain(..) {
            out.line(line);
        }
    }

    /// Parses module text and adds its programs (replacing same-named ones) and data
    /// sections. Nothing changes when it has syntax errors.
    pub(crate) fn define_programs(&mut self, source: &str, what: &str, out: &mut Output) -> bool {
        if self.run == RunState::Executing {
            self.error(out, &MonitorError::Busy { command: "LOAD" });
            return false;
        }
        let parse = crate::parser::parse(source);
        let errors = parse.diagnostics.iter().filter(|d| d.is_error()).count();
        // The first hundred in full, then a count, as `rpl check` does; every error counts.
        let text = crate::diagnostic::SourceText::new(source);
        out.text
            .push_str(&crate::diagnostic::render_file_diagnostics(
                what,
                &text,
                &parse.diagnostics,
                self.color,
            ));
        out.errors += errors;
        let error_spans: Vec<crate::ast::Span> = parse
            .diagnostics
            .iter()
            .filter(|d| d.is_error())
            .map(|d| d.span)
            .collect();
        let has_error =
            |program: &crate::ast::Program| error_spans.iter().any(|span| program.encloses(*span));
        let mut broken = Vec::new();
        // A new program definition drops a stopped run of the old one.
        let defines_programs = parse
            .module
            .items
            .iter()
            .any(|i| matches!(i, Item::Program(_)));
        if defines_programs && self.run != RunState::Idle {
            self.engine.abort();
            self.run = RunState::Idle;
        }
        for item in &parse.module.items {
            match item {
                Item::Program(program) => {
                    let single = Module {
                        items: vec![Item::Program(program.clone())],
                        span: program.span,
                    };
                    // A program with syntax errors is kept as written (the formatter refuses
                    // it), closed with `.END` if it had none, and is not executable.
                    let text = if has_error(program) {
                        // A CR alone becomes LF: the memory counts lines by LF.
                        let mut text =
                            crate::ast::excerpt_text(program.span.text(source).trim_end());
                        if program.end.is_none() {
                            text.push_str("\n.END");
                        }
                        text.push('\n');
                        broken.push(program.name.text.to_ascii_lowercase());
                        text
                    } else {
                        crate::format::print_module(&single, source)
                    };
                    let stored = StoredProgram {
                        name: program.name.text.to_ascii_lowercase(),
                        key: program.name.key.clone(),
                        text,
                    };
                    match self.programs.iter_mut().find(|p| p.key == stored.key) {
                        Some(old) => *old = stored,
                        None => self.programs.push(stored),
                    }
                    out.line(format!(
                        ".PROGRAM {} defined",
                        program.name.text.to_ascii_lowercase()
                    ));
                }
                Item::Data(section) => self.engine.load_data_section(section),
                _ => {}
            }
        }
        self.rebuild_memory();
        if errors > 0 {
            // The syntax errors were counted above; this summary is not another error.
            out.errors -= 1;
            self.error(
                out,
                &MonitorError::NotExecutable {
                    what: what.to_string(),
                    count: errors,
                    plural: if errors == 1 { "" } else { "s" },
                    programs: if broken.is_empty() {
                        String::new()
                    } else {
                        format!("; not executable: {}", broken.join(", "))
                    },
                },
            );
            return false;
        }
        true
    }

    /// Rebuilds the engine's programs from `programs`.
    pub(crate) fn rebuild_memory(&mut self) {
        self.memory.clear();
        self.starts.clear();
        let mut line = 1;
        for program in &self.programs {
            self.starts.push(line);
            self.memory.push_str(&program.text);
            line += program.text.matches('\n').count() as u32;
        }
        let parse = crate::parser::parse(&self.memory);
        self.engine
            .replace_programs(&parse.module, &self.memory, MEMORY_NAME, &parse.diagnostics);
    }

    /// The program and step number (0 = the `.PROGRAM` line) of a line of the memory, and
    /// the text of that line.
    pub(crate) fn place(&self, line: u32) -> Option<(String, u32, String)> {
        let index = self.starts.partition_point(|&s| s <= line).checked_sub(1)?;
        let text = self.memory.lines().nth(line.checked_sub(1)? as usize)?;
        Some((
            self.programs[index].name.clone(),
            line - self.starts[index],
            text.trim().to_string(),
        ))
    }

    /// `prog, step n: text` for a line of the memory.
    pub(crate) fn describe_line(&self, line: u32) -> String {
        match self.place(line) {
            Some((program, step, text)) => format!("{program}, step {step}: {text}"),
            None => format!("line {line}"),
        }
    }

    /// Runs a statement at once (V+ DO).
    pub(crate) fn statement_now(&mut self, line: &str, out: &mut Output) {
        let (stmt, diagnostics) = crate::parser::parse_statement_line(line);
        let mut failed = false;
        for diagnostic in &diagnostics {
            let with = diagnostic.with_source("command", line);
            if diagnostic.is_error() {
                failed = true;
                self.error(out, &with);
            } else {
                self.warning(out, &with);
            }
        }
        let Some(stmt) = stmt else { return };
        if failed {
            return;
        }
        if self.run == RunState::Executing
            && matches!(
                stmt.kind,
                crate::ast::StmtKind::Motion { .. } | crate::ast::StmtKind::Call { .. }
            )
        {
            self.error(
                out,
                &MonitorError::Busy {
                    command: "a motion or CALL",
                },
            );
            return;
        }
        if !self.power() && is_motion(&stmt) {
            self.error(out, &MonitorError::PowerOff);
            return;
        }
        let mut host = std::mem::take(&mut self.host);
        let result = self
            .engine
            .execute_statement_now(&stmt, &mut host as &mut dyn Host);
        self.host = host;
        self.drain_host(out);
        if let Err(err) = result {
            // An error of the statement itself is shown in the typed line; one inside a
            // program it called, in the program memory.
            let err = if err.program == "(immediate)" || err.program.is_empty() {
                err.located(
                    Arc::new(NamedSource::new("command", line.to_string())),
                    1,
                    "",
                    Vec::new(),
                )
            } else {
                err
            };
            self.error(out, &err);
        }
    }

    /// V+: "The speed cannot be set lower than 0.000001" (eV+ OS Reference Guide, SPEED).
    fn speed(&mut self, args: &str, out: &mut Output) {
        if args.is_empty() {
            let speed = self.engine.controller().settings().monitor_speed;
            out.line(format!(
                "Monitor speed {}",
                crate::interp::value::format_real(speed)
            ));
            return;
        }
        match self.eval_text(args) {
            Ok(crate::interp::Value::Real(x))
                if (crate::sim::MIN_MONITOR_SPEED..=100.0).contains(&x) =>
            {
                self.engine.controller_mut().settings_mut().monitor_speed = x;
            }
            Ok(other) => {
                // A number as it is (1e-7, not the 6-decimal `0` of TYPE).
                let shown = match other {
                    crate::interp::Value::Real(x) => crate::numtext::Num(x).to_string(),
                    other => other.to_string(),
                };
                let err = bad(
                    Command::Speed,
                    format!(
                        "the monitor speed is a percentage from 0.000001 to 100 (V+'s range), not {shown}"
                    ),
                );
                self.error(out, &err);
            }
            Err(diagnostic) => out.append(diagnostic),
        }
    }

    fn switch(&mut self, args: &str, on: bool, out: &mut Output) {
        let command = if on {
            Command::Enable
        } else {
            Command::Disable
        };
        let names: Vec<&str> = args
            .split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .collect();
        if names.is_empty() {
            self.error(out, &bad(command, "which switch? POWER, DRY.RUN, ..."));
            return;
        }
        for name in names {
            use crate::sim::system::{Lookup, resolve_switch};
            match resolve_switch(name) {
                Lookup::Found(info) if info.name == "POWER" => {
                    let line = self.engine.current_line().unwrap_or(0);
                    if !self.engine.controller_mut().set_power(on, line) {
                        let err = bad(command, "the emergency stop is pressed: power stays off");
                        self.error(out, &err);
                    }
                }
                Lookup::Found(info)
                    if info.name == "DRY.RUN" && self.run == RunState::Executing =>
                {
                    self.error(out, &MonitorError::Busy { command: "DRY.RUN" });
                    return;
                }
                Lookup::Found(info) => self
                    .engine
                    .controller_mut()
                    .system_mut()
                    .set_switch(info.name, None, on),
                Lookup::Unknown => {
                    let err = bad(
                        command,
                        format!("unknown switch `{name}` (POWER, DRY.RUN, CP, ...)"),
                    );
                    self.error(out, &err);
                }
                Lookup::Ambiguous(names) => {
                    let err = bad(command, format!("`{name}` could be {}", names.join(", ")));
                    self.error(out, &err);
                }
            }
        }
    }

    /// Robot power (the POWER switch).
    pub(crate) fn power(&self) -> bool {
        self.engine.controller().system().power()
    }

    /// The DRY.RUN switch.
    pub(crate) fn dry_run(&self) -> bool {
        self.engine.controller().system().switch("DRY.RUN", None)
    }

    fn help(&mut self, args: &str, out: &mut Output) {
        if args.is_empty() {
            out.text.push_str(&help::overview());
            return;
        }
        match help::topic(args) {
            Some(text) => out.text.push_str(&text),
            None => self.error(
                out,
                &MonitorError::NoHelp {
                    topic: args.to_string(),
                },
            ),
        }
    }

    /// Parses and evaluates an expression typed as a command operand; on failure, the
    /// rendered diagnostics.
    pub(crate) fn eval_text(&mut self, text: &str) -> Result<crate::interp::Value, Output> {
        let mut out = Output::default();
        let (expr, diagnostics) = crate::parser::parse_expression(text);
        let errors: Vec<_> = diagnostics.iter().filter(|d| d.is_error()).collect();
        for error in &errors {
            self.error(&mut out, &error.with_source("command", text));
        }
        let Some(expr) = expr.filter(|_| errors.is_empty()) else {
            return Err(out);
        };
        let mut host = std::mem::take(&mut self.host);
        let value = self.engine.evaluate_now(&expr, &mut host);
        self.host = host;
        value.map_err(|err| {
            let err = err.located(
                Arc::new(NamedSource::new("command", text.to_string())),
                1,
                "",
                Vec::new(),
            );
            self.error(&mut out, &err);
            out
        })
    }
}

/// The first word of a line and the rest.
pub(crate) fn split_word(line: &str) -> (&str, &str) {
    let end = line
        .find(|c: char| c.is_whitespace() || c == ',')
        .unwrap_or(line.len());
    (&line[..end], &line[end..])
}

/// A bad-argument error of `command`.
pub(crate) fn bad(command: Command, reason: impl Into<String>) -> MonitorError {
    MonitorError::BadArgument {
        command: command::word(command),
        reason: reason.into(),
        usage: command::usage(command),
    }
}

fn is_motion(stmt: &crate::ast::Stmt) -> bool {
    use crate::ast::StmtKind;
    matches!(stmt.kind, StmtKind::Motion { .. })
}

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut names = String::new();
        for p in &self.programs {
            let _ = write!(names, "{} ", p.name);
        }
        f.debug_struct("Session")
            .field("programs", &names.trim_end())
            .field("run", &self.run)
            .finish_non_exhaustive()
    }
}

/// Where PROMPT answers come from: see [`Session::set_prompt_answers`].
pub type PromptAnswers = Box<dyn FnMut(&str) -> Option<String>>;

/// A terminal's PROMPT: called with the TYPE output of the run not yet shown (each line ending
/// in a line break) and the question; shows both and reads the answer. See
/// [`Session::set_terminal_prompt`].
pub type TerminalPrompt = Box<dyn FnMut(&str, &str) -> Option<String>>;

/// How PROMPT reads its answer.
pub(crate) enum PromptSource {
    /// From a script: the question and the answer go into the transcript on one line.
    Script(PromptAnswers),
    /// From a terminal, which shows the question itself.
    Terminal(TerminalPrompt),
}

/// TYPE lines of the engine, collected for the output; PROMPT answers from the front-end.
#[derive(Default)]
pub(crate) struct MonitorHost {
    pub lines: Vec<String>,
    pub answers: Option<PromptSource>,
    /// Output of the current advance not handed to the front-end yet (moved in and out around
    /// each step), so that a terminal PROMPT shows it before the question.
    pub pending: String,
}

impl Host for MonitorHost {
    fn type_line(&mut self, text: &str) {
        self.lines.push(text.to_string());
    }

    fn prompt(&mut self, text: &str) -> Option<String> {
        match self.answers.as_mut() {
            None => None,
            Some(PromptSource::Script(answer)) => {
                let answer = answer(text);
                // The transcript shows the question and the answer on one line.
                let shown = answer.as_deref().unwrap_or("").trim_end();
                self.lines.push(format!("{text}{shown}"));
                answer
            }
            Some(PromptSource::Terminal(ask)) => {
                // What the program typed before the question must show before it.
                let mut before = std::mem::take(&mut self.pending);
                for line in self.lines.drain(..) {
                    before.push_str(&line);
                    before.push('\n');
                }
                ask(&before, text)
            }
        }
    }
}

impl Session {
    /// Sets where PROMPT reads its answers (the scripted front-end: the next input line).
    /// Without it a PROMPT has no input (`rpl::runtime::no_input`).
    pub fn set_prompt_answers(&mut self, answers: PromptAnswers) {
        self.host.answers = Some(PromptSource::Script(answers));
    }

    /// Sets a terminal PROMPT (the rustyline front-end): `ask(output, question)` shows the run's
    /// pending TYPE output and the question and returns the line typed (`None`: no input, the
    /// PROMPT fails with `rpl::runtime::no_input`). The answer is not echoed into the output.
    pub fn set_terminal_prompt(&mut self, ask: TerminalPrompt) {
        self.host.answers = Some(PromptSource::Terminal(ask));
    }
}
