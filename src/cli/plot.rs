//! `rpl plot T.csv -o OUT.svg|png [--compare GOLDEN.csv] [--events E.jsonl] [--robot R]
//! [--cell C]`: joint and tool-path plots of a trace, with the cell `C` drawn in the tool-path
//! views when given (a trace does not record its cell, so none is drawn by default). The events of the run are read from `--events`, else from a
//! sibling `T.events.jsonl` or `T.jsonl` when one exists (so `NAME.golden.csv` finds
//! `NAME.golden.jsonl`). `-o -` writes SVG to standard output. Exit status 0 when the picture
//! is written, 2 for a bad input file, usage or an output that cannot be written (one of the
//! inputs among them: refused before anything is read).

use std::io::Write;
use std::path::{Path, PathBuf};

use super::{Status, eprint_diagnostic, files};
use crate::cell::load_cell;
use crate::fsutil::{InputFile, InputKind, OutputFile};
use crate::golden::Trace;
use crate::plot::{DEFAULT_SIZE, Format, Plot, PlotData, PlotError};
use crate::robot::{DEFAULT_ROBOT, load_robot};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The trace (CSV, from `rpl run --trace`)
    pub trace: PathBuf,
    /// The picture to write: OUT.svg or OUT.png; `-` for SVG on standard output
    #[arg(short, long)]
    pub output: PathBuf,
    /// A second trace to overlay (e.g. the golden one), drawn wide and faint
    #[arg(long, value_name = "GOLDEN.csv")]
    pub compare: Option<PathBuf>,
    /// The run's events (JSON Lines; default: T.events.jsonl or T.jsonl next to the trace)
    #[arg(long)]
    pub events: Option<PathBuf>,
    /// The robot whose limits are drawn: a built-in robot's name or a robot file
    #[arg(long, default_value = DEFAULT_ROBOT)]
    pub robot: String,
    /// The cell to draw in the tool-path views, at its initial poses: a built-in cell's name or
    /// a cell file (default: none; the trace does not say which cell it ran in)
    #[arg(long)]
    pub cell: Option<String>,
    /// Picture width, pixels
    #[arg(long, default_value_t = DEFAULT_SIZE.0)]
    pub width: u32,
    /// Picture height, pixels
    #[arg(long, default_value_t = DEFAULT_SIZE.1)]
    pub height: u32,
}

/// The events file next to a trace, if one exists.
fn sibling_events(trace: &Path) -> Option<PathBuf> {
    let stem = trace.file_stem()?.to_string_lossy().into_owned();
    [format!("{stem}.events.jsonl"), format!("{stem}.jsonl")]
        .into_iter()
        .map(|name| trace.with_file_name(name))
        .find(|p| p.is_file())
}

fn read(path: &Path, role: &'static str) -> Result<String, Status> {
    crate::fsutil::read_text(path, role, InputKind::Data).map_err(|err| files::report(&err))
}

fn load_data(trace: &Path, events: Option<&Path>) -> Result<PlotData, Status> {
    let name = trace.display().to_string();
    let parsed = Trace::parse(&read(trace, "trace")?, &name).map_err(|err| {
        eprint_diagnostic(&err);
        Status::BadInput
    })?;
    let events = match events {
        Some(path) => Some(read(path, "events file")?),
        None => None,
    };
    PlotData::new(&parsed, events.as_deref()).map_err(|err| {
        eprint_diagnostic(&err);
        Status::BadInput
    })
}

pub fn run(args: Args) -> Status {
    match plot(args) {
        Ok(()) => Status::Success,
        Err(status) => status,
    }
}

fn plot(args: Args) -> Result<(), Status> {
    let bad = |err: PlotError| {
        eprint_diagnostic(&err);
        Status::BadInput
    };
    let output = OutputFile::or_stdout("picture", &args.output);
    let format = if output.is_stdout() {
        Format::Svg
    } else {
        Format::of_path(&args.output).map_err(bad)?
    };
    if args.width < 200 || args.height < 150 || args.width > 20_000 || args.height > 20_000 {
        eprintln!(
            "rpl plot: a picture of {} x {} pixels: width 200..20000, height 150..20000",
            args.width, args.height
        );
        return Err(Status::BadInput);
    }
    let robot = load_robot(&args.robot).map_err(|err| {
        eprint_diagnostic(&err);
        Status::BadInput
    })?;
    let cell = match &args.cell {
        Some(spec) => Some(load_cell(spec).map_err(|err| {
            eprint_diagnostic(&err);
            Status::BadInput
        })?),
        None => None,
    };
    let events = args.events.clone().or_else(|| sibling_events(&args.trace));
    let compare_events = args.compare.as_deref().and_then(sibling_events);
    // The picture must not be any file the plot reads.
    let mut inputs = vec![InputFile::new("trace", &args.trace)];
    inputs.extend(events.iter().map(|p| InputFile::new("events file", p)));
    inputs.extend(
        args.compare
            .iter()
            .map(|p| InputFile::new("compared trace", p)),
    );
    inputs.extend(
        compare_events
            .iter()
            .map(|p| InputFile::new("events file", p)),
    );
    inputs.extend(files::robot_input(&args.robot));
    inputs.extend(args.cell.as_deref().and_then(files::cell_input));
    files::check(&inputs, std::slice::from_ref(&output))?;
    let data = load_data(&args.trace, events.as_deref())?;
    let mut plot = Plot::new(&args.trace.display().to_string(), data, &robot).map_err(bad)?;
    if let Some(cell) = cell {
        plot = plot.with_cell(cell);
    }
    if let Some(compare) = &args.compare {
        let other = load_data(compare, compare_events.as_deref())?;
        plot = plot
            .with_compare(&compare.display().to_string(), other)
            .map_err(bad)?;
    }
    let bytes = plot
        .render(format, (args.width, args.height))
        .map_err(|err| {
            eprint_diagnostic(&err);
            Status::Failed
        })?;
    crate::fsutil::write(&output, &bytes).map_err(|err| files::report(&err))?;
    if !output.is_stdout() {
        let _ = writeln!(std::io::stdout(), "wrote {}", args.output.display());
    }
    Ok(())
}
