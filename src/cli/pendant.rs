//! `rpl pendant [FILE] [--robot R] [--cell C] [--script KEYS|-] [--json] [--trace T]
//! [--events E]`: the teach pendant (`crate::pendant`). With `--script` it is headless: the
//! script's actions are applied with simulated time, refusals are printed as they happen and the
//! state at the end (text, or one JSON object with `--json`). Without it, the terminal UI
//! (`pendant_terminal.rs`). FILE is reopened when it exists and saved after every RECORD.
//!
//! Exit status: 0; 1 when an action was refused or a program failed; 2 for bad usage, a file
//! that does not load, a script line that does not read (the session still runs the rest), or
//! an output that cannot be written (FILE, `--trace`, `--events`: checked against each other
//! and the inputs before the session starts, as `rpl run` does).

use std::io::{IsTerminal, Read, Write};
use std::path::PathBuf;

use super::{Status, eprint_diagnostic, files};
use crate::cell::{program_cell_choice, resolve_program_cell};
use crate::fsutil::{InputFile, InputKind, OutputFile, SOURCE_LIMIT, read_text, text_of};
use crate::pendant::{Pendant, PendantOptions, report, script};
use crate::robot::{DEFAULT_ROBOT, load_robot};
use crate::sim::{EventFile, SharedBuffer, TraceFile};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The module to teach (V+ module format): reopened when it exists, saved after every
    /// RECORD. Without it, points are kept in memory only
    pub file: Option<PathBuf>,
    /// A built-in robot's name (see `rpl robots`) or a robot file
    #[arg(long, default_value = DEFAULT_ROBOT)]
    pub robot: String,
    /// The cell around the arm: a built-in cell (`tower`, `empty`) or a cell file. FILE's
    /// sibling NAME.cell.toml wins when there is one; without either, `empty`
    #[arg(long)]
    pub cell: Option<String>,
    /// Headless: read one action per line from this file (`-`: standard input)
    #[arg(long, value_name = "KEYS")]
    pub script: Option<String>,
    /// With --script: print the state at the end as one JSON object
    #[arg(long)]
    pub json: bool,
    /// Write the session's joint trace (CSV, as `rpl run --trace`)
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Write the session's events (JSON Lines, as `rpl run --events`)
    #[arg(long)]
    pub events: Option<PathBuf>,
    /// Control period, seconds: 0.0001 to 0.1 (0.1 to 100 ms)
    #[arg(long, default_value_t = 0.004, allow_negative_numbers = true)]
    pub dt: f64,
    #[command(flatten)]
    pub io: super::io_args::IoArgs,
}

/// Output buffers of a session, written atomically at its end.
pub(crate) struct Outputs {
    trace: Option<(PathBuf, SharedBuffer)>,
    events: Option<(PathBuf, SharedBuffer)>,
}

impl Outputs {
    /// Attaches the trace and event sinks the arguments ask for.
    pub(crate) fn attach(
        pendant: &mut Pendant,
        trace: Option<PathBuf>,
        events: Option<PathBuf>,
    ) -> Result<Outputs, Status> {
        let joints = pendant.controller().robot().dof();
        let mut outputs = Outputs {
            trace: None,
            events: None,
        };
        if let Some(path) = trace {
            let buffer = SharedBuffer::default();
            match TraceFile::new(buffer.clone(), joints) {
                Ok(sink) => pendant.controller_mut().set_trace_sink(Box::new(sink)),
                Err(err) => {
                    eprint_diagnostic(&err);
                    return Err(Status::BadInput);
                }
            }
            outputs.trace = Some((path, buffer));
        }
        if let Some(path) = events {
            let buffer = SharedBuffer::default();
            pendant
                .controller_mut()
                .set_event_sink(Box::new(EventFile::new(buffer.clone())));
            outputs.events = Some((path, buffer));
        }
        // The trace's first row: the arm where the session starts.
        pendant.controller_mut().write_sample(0);
        Ok(outputs)
    }

    /// Flushes the sinks and writes the files (through `fsutil`); false when something could
    /// not be written (exit status 2).
    pub(crate) fn finish(self, pendant: &mut Pendant) -> bool {
        let mut ok = true;
        if let Err(err) = pendant.controller_mut().finish_output() {
            eprint_diagnostic(&err);
            ok = false;
        }
        for (role, output) in [("trace", self.trace), ("events", self.events)] {
            if let Some((path, buffer)) = output
                && let Err(err) =
                    crate::fsutil::write(&OutputFile::new(role, path), &buffer.bytes())
            {
                files::report(&err);
                ok = false;
            }
        }
        ok
    }
}

pub fn run(args: Args) -> Status {
    if let Err(reason) = crate::trajectory::check_dt(args.dt) {
        eprintln!("rpl pendant: --dt: {reason}");
        return Status::BadInput;
    }
    if args.json && args.script.is_none() {
        eprintln!("rpl pendant: --json needs --script (the terminal UI prints nothing at its end)");
        return Status::BadInput;
    }
    // The module the pendant saves, its trace and events: none of them an input or another.
    let mut outputs: Vec<OutputFile> = Vec::new();
    outputs.extend(
        args.file
            .iter()
            .map(|f| OutputFile::new("taught module", f)),
    );
    outputs.extend(args.trace.iter().map(|f| OutputFile::new("trace", f)));
    outputs.extend(args.events.iter().map(|f| OutputFile::new("events", f)));
    let mut inputs: Vec<InputFile> = Vec::new();
    inputs.extend(files::robot_input(&args.robot));
    let cell_spec = program_cell_choice(args.file.as_deref(), args.cell.as_deref()).spec();
    inputs.extend(files::cell_input(&cell_spec));
    inputs.extend(
        args.script
            .iter()
            .filter(|script| script.as_str() != "-")
            .map(|script| InputFile::new("script", script)),
    );
    if let Err(status) = files::check(&inputs, &outputs) {
        return status;
    }
    let mut pendant = match open(&args) {
        Ok(pendant) => pendant,
        Err(status) => return status,
    };
    let outputs = match Outputs::attach(&mut pendant, args.trace.clone(), args.events.clone()) {
        Ok(outputs) => outputs,
        Err(status) => return status,
    };
    match &args.script {
        Some(script) => headless(pendant, script, args.json, outputs),
        None => {
            if !(std::io::stdin().is_terminal() && std::io::stdout().is_terminal()) {
                eprintln!(
                    "rpl pendant: the pendant's screen needs a terminal; give a script with --script FILE (or - for stdin)"
                );
                return Status::BadInput;
            }
            super::pendant_terminal::run(pendant, outputs)
        }
    }
}

/// Loads the robot, the cell and the module (when FILE exists).
fn open(args: &Args) -> Result<Pendant, Status> {
    let robot = load_robot(&args.robot).map_err(|err| {
        eprint_diagnostic(&err);
        Status::BadInput
    })?;
    let (cell, choice) =
        resolve_program_cell(args.file.as_deref(), args.cell.as_deref()).map_err(|err| {
            eprint_diagnostic(&err);
            Status::BadInput
        })?;
    if let Some(note) = choice.ignored_flag_note() {
        eprintln!("rpl pendant: {note}");
    }
    let source = match &args.file {
        Some(file) if file.exists() => Some(files::read_module(file)?),
        _ => None,
    };
    let mut options = PendantOptions {
        file: args.file.clone(),
        ..PendantOptions::default()
    };
    options.engine.controller.plan.dt = args.dt;
    let mut pendant = Pendant::new(robot, cell, options, source.as_deref()).map_err(|parse| {
        let name = args
            .file
            .as_ref()
            .map(|f| f.display().to_string())
            .unwrap_or_default();
        let text = crate::diagnostic::SourceText::new(&source.unwrap_or_default());
        let color = std::io::stderr().is_terminal();
        eprint!(
            "{}",
            crate::diagnostic::render_file_diagnostics(&name, &text, &parse.diagnostics, color)
        );
        Status::BadInput
    })?;
    // COMP mode runs the taught program, which may open TCP units and disk files.
    pendant.engine.set_io(args.io.system(args.file.as_deref()));
    Ok(pendant)
}

fn headless(mut pendant: Pendant, script: &str, json: bool, outputs: Outputs) -> Status {
    // The script's waits are simulated time; a TCP unit's client is not.
    let dt = pendant.engine.controller().dt();
    pendant
        .engine
        .set_period_hook(Some(super::io_args::network_pacing(dt)));
    let (name, text) = if script == "-" {
        // Standard input is read up to the cap of a file, as any input.
        let mut bytes = Vec::new();
        if let Err(err) = std::io::stdin()
            .take(SOURCE_LIMIT + 1)
            .read_to_end(&mut bytes)
        {
            eprintln!("rpl pendant: cannot read the script from stdin: {err}");
            return Status::BadInput;
        }
        if bytes.len() as u64 > SOURCE_LIMIT {
            eprintln!("rpl pendant: the script on stdin is larger than 16 MiB");
            return Status::BadInput;
        }
        ("stdin".to_string(), text_of(bytes))
    } else {
        match read_text(std::path::Path::new(script), "script", InputKind::Source) {
            Ok(text) => (script.to_string(), text),
            Err(err) => return files::report(&err),
        }
    };
    let mut stdout = std::io::stdout().lock();
    for notice in pendant.take_notices() {
        if !json {
            let _ = writeln!(stdout, "{}", notice.text);
        }
    }
    let outcome = script::run_script(
        &mut pendant,
        &name,
        &text,
        |refusal| {
            if !json {
                let _ = writeln!(
                    std::io::stdout(),
                    "line {}: {}: refused: {} [{}]",
                    refusal.line,
                    refusal.action,
                    refusal.message,
                    refusal.code
                );
            }
        },
        |err| eprint_diagnostic(err),
    );
    let written = outputs.finish(&mut pendant);
    if json {
        let _ = writeln!(
            stdout,
            "{}",
            report::state_json(&pendant, &outcome.refusals)
        );
    } else {
        let _ = write!(
            stdout,
            "{}",
            report::state_text(&pendant, outcome.refusals.len())
        );
    }
    let _ = stdout.flush();
    if !outcome.errors.is_empty() || !written {
        Status::BadInput
    } else if !outcome.refusals.is_empty() {
        Status::Failed
    } else {
        Status::Success
    }
}
