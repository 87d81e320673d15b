//! `rpl run FILE... [--program P] [--robot R] [--cell C] [--trace T.csv] [--events E.jsonl]
//! [--dt S] [--servo ideal|pid] [--max-steps N] [I/O options]`: loads every module into one
//! program memory (as the V+ monitor's LOAD does), runs a program on the simulated arm in its
//! cell (`crate::cell::resolve_program_cell`: the first FILE's sibling NAME.cell.toml, else
//! `--cell`, else `empty`), prints its TYPE output and a one-line summary that names the cell.
//! A program with a syntax error is reported and kept as not executable; the others run. Exit
//! status 0 when the run ends normally, 1 on a runtime error, 2 for bad usage or a file
//! (module, robot, cell, `--replay-io` record) that does not load, a program to run that is
//! not executable, or a trace, events or `--record-io` file that cannot be written (refused
//! before the run: an input, another output, read-only, no such directory; or failed after it).

use std::cell::RefCell;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::rc::Rc;

use super::{Status, eprint_diagnostic, files};
use crate::cell::{program_cell_choice, resolve_program_cell};
use crate::fsutil::StreamingOutput;
use crate::fsutil::{InputFile, InputKind, OutputFile, read_text};
use crate::interp::{EngineOptions, Finish, Host, ModuleText, RunOutcome, load_modules};
use crate::robot::{DEFAULT_ROBOT, load_robot};
use crate::sim::{EventFile, Pacer, ServoMode, TraceFile, TraceSink};

/// Steps a run may take before it is stopped as runaway (`rpl::runtime::step_budget`), unless
/// `--max-steps` says otherwise.
pub const STEP_BUDGET: u64 = 50_000_000;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The module files (`.rpl`, or `.v2` in V+ module format), loaded in order into one
    /// memory; a last word that is not a file names the program to run (as `--program`)
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<String>,
    /// The program to run (default: the first program of the first file)
    #[arg(long)]
    pub program: Option<String>,
    /// A built-in robot's name (see `rpl robots`) or a robot file
    #[arg(long, default_value = DEFAULT_ROBOT)]
    pub robot: String,
    /// The cell around the arm when FILE has no sibling NAME.cell.toml (that file, when there is
    /// one, is the program's cell and wins): a built-in cell (`empty`, nothing around the arm,
    /// the default; `tower`, the notes' block-tower task with blocks A, B, C and D, force sensor
    /// on input 1001, part-present on 1002) or a cell file (TOML, see the README)
    #[arg(long)]
    pub cell: Option<String>,
    /// Write the joint trace (CSV, one row per control period); `-` for standard output (the
    /// program's TYPE output and the summary then go to standard error)
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Write the events (JSON Lines); `-` for standard output
    #[arg(long)]
    pub events: Option<PathBuf>,
    /// Control period, seconds: 0.0001 to 0.1 (0.1 to 100 ms)
    #[arg(long, default_value_t = 0.004, allow_negative_numbers = true)]
    pub dt: f64,
    /// How the joints follow the plan: `ideal` (exactly) or `pid` (the joint servos of the
    /// robot file; the trace gains the measured joints m1..mn and the errors e1..en)
    #[arg(long, value_enum, default_value_t = ServoArg::Ideal)]
    pub servo: ServoArg,
    /// Steps the run may take before it is stopped as runaway (`rpl::runtime::step_budget`):
    /// an endless loop, or a WAIT that never ends
    #[arg(long, value_name = "N", default_value_t = STEP_BUDGET, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_steps: u64,
    #[command(flatten)]
    pub io: super::io_args::IoArgs,
    /// Pace the control period to the wall clock (sleep to each period's deadline; overruns
    /// counted and reported). On by itself while a TCP unit is open; without network units a
    /// run goes as fast as it can
    #[arg(long)]
    pub realtime: bool,
    /// Write every byte each logical unit received and sent, with the simulated time (JSON
    /// Lines; see the README)
    #[arg(long, value_name = "FILE", conflicts_with = "replay_io")]
    pub record_io: Option<PathBuf>,
    /// Run against a record of --record-io instead of sockets and files: the program gets the
    /// recorded data at the recorded times, deterministically
    #[arg(long, value_name = "FILE")]
    pub replay_io: Option<PathBuf>,
}

/// `--servo`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ServoArg {
    /// The arm is exactly at the planned reference
    Ideal,
    /// Digital PID joint servos (notes ch. 10)
    Pid,
}

/// TYPE on stdout (on stderr when an output goes to stdout), PROMPT from stdin.
struct Terminal {
    to_stderr: bool,
    /// Standard input's lines as a file's are read ([`crate::fsutil::Lines`]: any line break,
    /// bad bytes as U+FFFD, at most 1 MiB a line, so `< /dev/zero` does not fill the memory).
    input: crate::fsutil::Lines<std::io::StdinLock<'static>>,
}

impl Host for Terminal {
    fn type_line(&mut self, text: &str) {
        say(self.to_stderr, format_args!("{text}\n"));
    }

    fn prompt(&mut self, text: &str) -> Option<String> {
        say(self.to_stderr, format_args!("{text}"));
        let _ = std::io::stdout().flush();
        let answer = match self.input.next() {
            Some(Ok(answer)) => Some(answer),
            // The end of the input: the PROMPT gets no answer.
            None => None,
            Some(Err(err)) => {
                say(self.to_stderr, format_args!("\n"));
                super::eprint_diagnostic(&err);
                return None;
            }
        };
        // Piped input is not echoed by a terminal: echo it, so the transcript reads as typed.
        if !std::io::stdin().is_terminal() {
            say(
                self.to_stderr,
                format_args!("{}\n", answer.as_deref().unwrap_or("")),
            );
        }
        answer
    }
}

pub fn run(args: Args) -> Status {
    if let Err(reason) = crate::trajectory::check_dt(args.dt) {
        eprintln!("rpl run: --dt: {reason}");
        return Status::BadInput;
    }
    let (files, program) = files_and_program(&args.files, args.program.clone());
    // The cell file the run will read (checked against the outputs like the other inputs).
    let cell_spec = program_cell_choice(Some(&files[0]), args.cell.as_deref()).spec();
    // Every output is checked against the inputs and each other before anything runs.
    let outputs: Vec<OutputFile> = [("trace", &args.trace), ("events", &args.events)]
        .into_iter()
        .filter_map(|(role, path)| path.as_ref().map(|path| OutputFile::or_stdout(role, path)))
        .collect();
    let mut inputs: Vec<InputFile> = files.iter().map(|f| InputFile::new("program", f)).collect();
    inputs.extend(files::robot_input(&args.robot));
    inputs.extend(files::cell_input(&cell_spec));
    inputs.extend(
        args.replay_io
            .as_ref()
            .map(|path| InputFile::new("I/O record", path)),
    );
    // The I/O record is written like the trace and the events, but never to standard output.
    let record_output = args
        .record_io
        .as_ref()
        .map(|path| OutputFile::new("I/O record", path));
    let every_output: Vec<OutputFile> = outputs.iter().chain(&record_output).cloned().collect();
    if let Err(status) = files::check(&inputs, &every_output) {
        return status;
    }
    let to_stderr = outputs.iter().any(OutputFile::is_stdout);
    let mut sources = Vec::new();
    for path in &files {
        match files::read_module(path) {
            Ok(source) => sources.push((path.display().to_string(), source)),
            Err(status) => return status,
        }
    }
    let robot = match load_robot(&args.robot) {
        Ok(robot) => robot,
        Err(err) => {
            eprint_diagnostic(&err);
            return Status::BadInput;
        }
    };
    let (cell, cell_choice) = match resolve_program_cell(Some(&files[0]), args.cell.as_deref()) {
        Ok(resolved) => resolved,
        Err(err) => {
            eprint_diagnostic(&err);
            return Status::BadInput;
        }
    };
    if let Some(note) = cell_choice.ignored_flag_note() {
        eprintln!("rpl run: {note}");
    }
    let joints = robot.dof();
    let mut options = EngineOptions::default();
    options.controller.plan.dt = args.dt;
    let texts: Vec<ModuleText<'_>> = sources
        .iter()
        .map(|(name, source)| ModuleText { source, name })
        .collect();
    let (mut engine, loaded) = load_modules(&texts, robot, options);
    let mut not_executable = Vec::new();
    for ((name, source), module) in sources.iter().zip(&loaded) {
        eprint_file_diagnostics(name, source, &module.parse.diagnostics);
        for duplicate in &module.duplicates {
            eprintln!(
                "rpl run: {name}: program {duplicate} is already loaded from an earlier definition; this one is not loaded"
            );
        }
        not_executable.extend(module.not_executable.iter().cloned());
    }
    engine.controller_mut().set_cell(cell);
    let mut io_options = args.io.options(files.first().map(PathBuf::as_path));
    io_options.record = args.record_io.is_some();
    // The program's disk files must not be the command's own: its FOPENW of `trace.csv` in
    // the sandbox would be replaced by the trace at the end, or replace a module.
    io_options.protected = inputs
        .iter()
        .map(|input| input.path.clone())
        .chain(
            every_output
                .iter()
                .filter(|output| !output.is_stdout())
                .map(|output| output.path.clone()),
        )
        .collect();
    if let Some(path) = &args.replay_io {
        let text = match read_text(path, "I/O record", InputKind::Data) {
            Ok(text) => text,
            Err(err) => return files::report(&err),
        };
        match super::io_args::parse_replay(path, &text, args.dt) {
            Ok(replay) => io_options.replay = Some(replay),
            Err(message) => {
                eprintln!("rpl run: --replay-io {message}");
                return Status::BadInput;
            }
        }
    }
    engine.set_io(crate::io::IoSystem::new(io_options));
    // Real-time pacing: with --realtime always, else while a TCP unit is open.
    let pacer = Rc::new(RefCell::new(Pacer::new(args.dt)));
    let realtime = args.realtime;
    let hook_pacer = pacer.clone();
    engine.set_period_hook(Some(Box::new(move |tick, network| {
        let mut pacer = hook_pacer.borrow_mut();
        if realtime || network {
            pacer.pace(tick);
        } else {
            pacer.suspend();
        }
    })));
    let servo = match args.servo {
        ServoArg::Ideal => ServoMode::Ideal,
        ServoArg::Pid => ServoMode::Pid,
    };
    if let Err(err) = engine.controller_mut().set_servo(servo) {
        eprint_diagnostic(&err);
        return Status::BadInput;
    }
    // The trace and the events are streamed into their files as the run goes (memory stays
    // one buffer however long the run): a regular file is replaced when the run is over.
    let mut streams: Vec<(&OutputFile, SharedStream)> = Vec::new();
    for output in &outputs {
        match crate::fsutil::stream(output) {
            Ok(stream) => streams.push((output, SharedStream::new(stream))),
            Err(err) => return files::report(&err),
        }
    }
    let stream_of = |role: &str| {
        streams
            .iter()
            .find(|(output, _)| output.role == role)
            .map(|(_, stream)| stream.clone())
    };
    if let Some(out) = stream_of("trace") {
        fn boxed(sink: impl TraceSink + 'static) -> Box<dyn TraceSink> {
            Box::new(sink)
        }
        let sink = if servo == ServoMode::Pid {
            TraceFile::with_servo_columns(out, joints).map(boxed)
        } else {
            TraceFile::new(out, joints).map(boxed)
        };
        match sink {
            Ok(sink) => engine.controller_mut().set_trace_sink(sink),
            Err(err) => {
                eprint_diagnostic(&err);
                return Status::BadInput;
            }
        }
    }
    if let Some(out) = stream_of("events") {
        engine
            .controller_mut()
            .set_event_sink(Box::new(EventFile::new(out)));
    }
    if let Err(err) = engine.start(program.as_deref(), Vec::new()) {
        eprint_diagnostic(&err);
        return Status::BadInput;
    }
    if !not_executable.is_empty() {
        eprintln!(
            "rpl run: not executable (syntax errors above): {}; the other programs run",
            not_executable.join(", ")
        );
    }
    let mut host = Terminal {
        to_stderr,
        input: crate::fsutil::Lines::new(
            std::io::stdin().lock(),
            "PROMPT answers",
            "standard input",
        ),
    };
    let outcome = loop {
        match engine.run_to_end(&mut host, args.max_steps) {
            RunOutcome::Paused { line } => {
                // `rpl run` has no monitor to PROCEED from: say so and go on.
                eprintln!(
                    "rpl run: PAUSE at line {line}: continuing (use `rpl repl` to stop there)"
                );
                engine.resume();
            }
            other => break other,
        }
    };
    let output = engine.controller_mut().finish_output();
    let mut status = Status::Success;
    if let Some(left) = engine.io().replay_remaining()
        && left > 0
        && matches!(outcome, RunOutcome::Finished(_))
    {
        eprintln!(
            "rpl run: the replay diverged: the record holds {left} more I/O operation(s) than the program did"
        );
        status = Status::Failed;
    }
    let ending = match &outcome {
        RunOutcome::Finished(Finish::End) => "finished",
        RunOutcome::Finished(Finish::Stop) => "stopped (STOP)",
        RunOutcome::Finished(Finish::Halt) => "halted (HALT)",
        RunOutcome::Finished(Finish::Aborted) => "aborted",
        RunOutcome::Paused { .. } => "paused",
        RunOutcome::Error(err) => {
            eprint_diagnostic(err.as_ref());
            status = Status::Failed;
            "failed"
        }
    };
    // An output that cannot be written is exit status 2 whatever the program did: the file
    // the user asked for is not there.
    let mut stream_failed = false;
    for (_, stream) in streams {
        if let Some(Err(err)) = stream.take().map(StreamingOutput::finish) {
            status = files::report(&err);
            stream_failed = true;
        }
    }
    // The sinks' own write error is the same failure as the file's, said once.
    if let Err(err) = output
        && !stream_failed
    {
        eprint_diagnostic(&err);
        status = Status::Failed;
    }
    if let Some(output) = &record_output
        && let Some(bytes) = engine.io_record()
        && let Err(err) = crate::fsutil::write(output, &bytes)
    {
        status = files::report(&err);
    }
    let controller = engine.controller();
    let paced = pacer.borrow().report();
    let pacing = if paced.periods > 0 {
        format!(
            "; real time: {} periods, {} overrun{}, late p99 {} ms, max {} ms",
            paced.periods,
            paced.overruns,
            if paced.overruns == 1 { "" } else { "s" },
            crate::numtext::Fixed(paced.p99_late_ms, 2),
            crate::numtext::Fixed(paced.max_late_ms, 2)
        )
    } else {
        String::new()
    };
    say(
        to_stderr,
        format_args!(
            "{ending}: {} s simulated, {} motion{}, tool path {} mm; cell {cell_choice}{pacing}\n",
            crate::numtext::Fixed(controller.time(), 3),
            controller.motions(),
            if controller.motions() == 1 { "" } else { "s" },
            crate::numtext::Fixed(controller.path_length(), 1)
        ),
    );
    status
}

/// Prints a file's syntax diagnostics on stderr, the first hundred in full.
fn eprint_file_diagnostics(name: &str, source: &str, diagnostics: &[crate::parser::SyntaxError]) {
    if diagnostics.is_empty() {
        return;
    }
    let source = crate::diagnostic::SourceText::new(source);
    let color = std::io::stderr().is_terminal();
    eprint!(
        "{}",
        crate::diagnostic::render_file_diagnostics(name, &source, diagnostics, color)
    );
}

/// The module files and the program to run: `--program`, else a last word that is not a file
/// (the form `rpl run FILE PROGRAM`).
fn files_and_program(words: &[String], program: Option<String>) -> (Vec<PathBuf>, Option<String>) {
    let mut files: Vec<PathBuf> = words.iter().map(PathBuf::from).collect();
    if program.is_none()
        && files.len() >= 2
        && let Some(last) = files.last()
        && !last.exists()
        && last.extension().is_none()
        && last.components().count() == 1
    {
        let name = words[words.len() - 1].clone();
        files.pop();
        return (files, Some(name));
    }
    (files, program)
}

/// Writes to stdout (stderr when an output goes to stdout), ignoring a closed stdout
/// (`rpl run prog | head`): the program still runs to its end and the exit status still
/// reports it, where `print!` would panic.
fn say(to_stderr: bool, text: std::fmt::Arguments) {
    if to_stderr {
        let _ = std::io::stderr().lock().write_fmt(text);
    } else {
        let _ = std::io::stdout().lock().write_fmt(text);
    }
}

/// A streamed output shared by the sink that writes it and the command that finishes it
/// when the run is over.
#[derive(Clone)]
struct SharedStream(std::rc::Rc<std::cell::RefCell<Option<StreamingOutput>>>);

impl SharedStream {
    fn new(stream: StreamingOutput) -> Self {
        SharedStream(std::rc::Rc::new(std::cell::RefCell::new(Some(stream))))
    }

    /// The stream, to finish it (the sink's later writes fail).
    fn take(&self) -> Option<StreamingOutput> {
        self.0.borrow_mut().take()
    }
}

impl std::io::Write for SharedStream {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self.0.borrow_mut().as_mut() {
            Some(stream) => stream.write(buf),
            None => Err(std::io::Error::other("the output is already finished")),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self.0.borrow_mut().as_mut() {
            Some(stream) => stream.flush(),
            None => Ok(()),
        }
    }
}
