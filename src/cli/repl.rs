//! `rpl repl [FILE...]`: the V+ monitor (see `crate::monitor`) on a terminal or on a script.
//!
//! - stdin not a terminal (scripted): each line is echoed after its prompt (`. EXECUTE x`), so
//!   the output reads as a transcript, then handled; a program started by EXECUTE, PROCEED or
//!   RETRY runs until it ends, pauses or fails before the next line is read, which makes
//!   transcripts reproducible. Diagnostics are plain text on stdout, in order with the rest.
//!   A PROMPT takes the next input line as its answer (shown after the question). Input lines
//!   are read as a file's ([`crate::fsutil::Lines`]: LF, CR LF or a CR alone, bad bytes as
//!   U+FFFD, each line at most 1 MiB). Exit status 1 when any command failed, 2 when the input
//!   could not be read (a line over the cap), else 0.
//! - stdin a terminal: the rustyline front-end in `crate::cli::repl_terminal`.

use std::cell::RefCell;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::rc::Rc;

use super::{Status, eprint_diagnostic, files};
use crate::cell::resolve_program_cell;
use crate::fsutil::{FileError, InputFile, Lines};
use crate::monitor::{Output, Session, SessionOptions};
use crate::robot::{DEFAULT_ROBOT, load_robot};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Module files to load at the start (`.rpl`, or `.v2` in V+ module format)
    pub files: Vec<PathBuf>,
    /// A built-in robot's name (see `rpl robots`) or a robot file
    #[arg(long, default_value = DEFAULT_ROBOT)]
    pub robot: String,
    /// The cell around the arm when the first FILE has no sibling NAME.cell.toml (that file,
    /// when there is one, wins): a built-in cell (`empty`, the default; `tower`, the notes'
    /// block-tower task) or a cell file (TOML, see the README)
    #[arg(long)]
    pub cell: Option<String>,
    /// Control period, seconds: 0.0001 to 0.1 (0.1 to 100 ms)
    #[arg(long, default_value_t = 0.004, allow_negative_numbers = true)]
    pub dt: f64,
    /// On a terminal, run programs as fast as possible instead of following the wall clock
    #[arg(long)]
    pub fast: bool,
    #[command(flatten)]
    pub io: super::io_args::IoArgs,
}

pub fn run(args: Args) -> Status {
    if let Err(reason) = crate::trajectory::check_dt(args.dt) {
        eprintln!("rpl repl: --dt: {reason}");
        return Status::BadInput;
    }
    let robot = match load_robot(&args.robot) {
        Ok(robot) => robot,
        Err(err) => {
            eprint_diagnostic(&err);
            return Status::BadInput;
        }
    };
    // One rule with `rpl run`: the first file is the program whose cell file counts.
    let first = args.files.first().map(PathBuf::as_path);
    let mut inputs: Vec<InputFile> = Vec::new();
    inputs.extend(files::robot_input(&args.robot));
    let cell = match resolve_program_cell(first, args.cell.as_deref()) {
        Ok((cell, choice)) => {
            if let Some(note) = choice.ignored_flag_note() {
                eprintln!("rpl repl: {note}");
            }
            inputs.extend(files::cell_input(&choice.spec()));
            cell
        }
        Err(err) => {
            eprint_diagnostic(&err);
            return Status::BadInput;
        }
    };
    let terminal = std::io::stdin().is_terminal() && std::io::stdout().is_terminal();
    let mut options = SessionOptions {
        color: terminal,
        ..SessionOptions::default()
    };
    options.engine.controller.plan.dt = args.dt;
    let files = args.files.clone();
    let io = args.io.system(first);
    // The terminal front-end follows the wall clock itself, except with --fast.
    let pace_network = !terminal || args.fast;
    let dt = args.dt;
    // The session is built where it is used: on the terminal front-end's worker thread.
    let make = move || {
        let mut session = Session::new(robot, options);
        session.engine.controller_mut().set_cell(cell);
        session.set_inputs(inputs);
        session.engine.set_io(io);
        if pace_network {
            session
                .engine
                .set_period_hook(Some(super::io_args::network_pacing(dt)));
        }
        let mut start = Output::default();
        for file in &files {
            session.load_file(file, &mut start);
        }
        (session, start)
    };
    if terminal {
        return super::repl_terminal::run(make, args.fast);
    }
    let (session, start) = make();
    print!("{}", start.text);
    if start.errors > 0 {
        return Status::BadInput;
    }
    scripted(session)
}

/// The scripted monitor: see the module documentation.
fn scripted(mut session: Session) -> Status {
    // The input lines are shared with PROMPT, which reads its answer from the next one.
    // Lines end at LF, CR LF or a CR alone; bad bytes become U+FFFD; a line over 1 MiB ends
    // the session (`rpl repl < /dev/zero`).
    let lines = Rc::new(RefCell::new(Lines::new(
        std::io::stdin().lock(),
        "monitor script",
        "standard input",
    )));
    let answers = lines.clone();
    let input_error: Rc<RefCell<Option<FileError>>> = Rc::default();
    let answer_error = input_error.clone();
    session.set_prompt_answers(Box::new(move |_| match answers.borrow_mut().next()? {
        Ok(answer) => Some(answer),
        Err(err) => {
            *answer_error.borrow_mut() = Some(err);
            None
        }
    }));
    let mut stdout = std::io::stdout().lock();
    let mut errors = 0;
    loop {
        if input_error.borrow().is_some() {
            break;
        }
        let next = lines.borrow_mut().next();
        let line = match next {
            None => break,
            Some(Ok(line)) => line,
            Some(Err(err)) => {
                *input_error.borrow_mut() = Some(err);
                break;
            }
        };
        let line = line.as_str();
        let _ = writeln!(stdout, "{}{line}", session.prompt());
        let mut out = session.handle_line(line);
        if session.is_executing() {
            out.append(session.run_until_stopped());
        }
        errors += out.errors;
        let _ = stdout.write_all(out.text.as_bytes());
        if session.quit_requested() {
            break;
        }
    }
    // Input that could not be read ends the session as a bad file (exit status 2).
    let input_error = input_error.borrow_mut().take();
    if let Some(err) = &input_error {
        let _ = stdout.write_all(crate::diagnostic::render_plain(err).as_bytes());
    }
    // A script that ends inside `.PROGRAM` lost that program: an error.
    let out = session.end_of_input();
    errors += out.errors;
    let _ = stdout.write_all(out.text.as_bytes());
    let _ = stdout.flush();
    if input_error.is_some() {
        return Status::BadInput;
    }
    if errors > 0 {
        Status::Failed
    } else {
        Status::Success
    }
}
