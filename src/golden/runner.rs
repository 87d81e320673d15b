//! Running golden tests: record a program's trace and events, compare or bless, summarize.

use std::fmt;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::GoldenError;
use super::compare::{Trace, compare_events, compare_traces};
use super::discover::{TestCase, discover, discover_new};
use super::sidecar::TestConfig;
use crate::cell::resolve_program_cell;
use crate::fsutil::{InputFile, InputKind, OutputFile, check_outputs, read_text, write_together};
use crate::interp::{BufferHost, EngineOptions, RunOutcome, load};
use crate::robot::{DEFAULT_ROBOT, load_robot};
use crate::sim::{EventFile, SharedBuffer, TraceFile};

/// Steps a test run may take before it is stopped as runaway, unless the sidecar's
/// `max_steps` or `rpl test --max-steps` says otherwise (as `rpl run`).
pub const STEP_BUDGET: u64 = 50_000_000;

/// What `rpl test` does.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// Write the golden files instead of comparing.
    pub bless: bool,
    /// Only the tests of these names (all when empty).
    pub only: Vec<String>,
    /// The step budget of a test whose sidecar gives none (default [`STEP_BUDGET`]).
    pub max_steps: Option<u64>,
    /// Tests run at once (`None`: one per core). The report's order does not depend on it.
    pub jobs: Option<usize>,
    /// Only this share of the tests, for spreading a suite over machines.
    pub partition: Option<Partition>,
}

/// `--partition K/N`: the K-th of N shares of the tests (1 ≤ K ≤ N). The tests, in their
/// report order, are dealt round-robin: the i-th (from 0) belongs to share i mod N + 1, so
/// the shares differ in size by at most one and together hold every test exactly once (the
/// "count" partitioning of cargo-nextest).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Partition {
    /// Which share, from 1.
    pub index: usize,
    /// How many shares.
    pub count: usize,
}

impl Partition {
    /// Whether the test at `position` (from 0, in report order) is in this share.
    pub fn holds(&self, position: usize) -> bool {
        position % self.count + 1 == self.index
    }
}

impl std::str::FromStr for Partition {
    type Err = String;

    /// `K/N` with 1 ≤ K ≤ N.
    fn from_str(text: &str) -> Result<Self, String> {
        let bad = || format!("`{text}` is not K/N with 1 <= K <= N (for example 2/4)");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Partition { index, count })
    }
}

impl fmt::Display for Partition {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// How one test ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Trace (and events) match the golden files.
    Passed { samples: usize, duration: f64 },
    /// A difference, or the program could not run: the report, lines indented by two spaces.
    Failed { report: String },
    /// Golden files written; `new` when the program had none before.
    Blessed { written: Vec<PathBuf>, new: bool },
    /// The golden files could not be written (refused before the run, or the write failed;
    /// neither file was changed): the report, lines indented by two spaces.
    NotWritten { report: String },
}

/// A test and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct TestResult {
    pub case: TestCase,
    pub outcome: Outcome,
}

/// All results of a `rpl test`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Summary {
    pub results: Vec<TestResult>,
    /// Whether golden files were written rather than compared.
    pub blessed: bool,
    /// Tests found, before `--partition` took its share.
    pub discovered: usize,
}

impl Summary {
    fn count(&self, which: fn(&Outcome) -> bool) -> usize {
        self.results.iter().filter(|r| which(&r.outcome)).count()
    }

    /// Tests that passed (or were blessed).
    pub fn passed(&self) -> usize {
        self.count(|o| matches!(o, Outcome::Passed { .. } | Outcome::Blessed { .. }))
    }

    /// Tests that failed (their golden files not written among them).
    pub fn failed(&self) -> usize {
        self.count(|o| matches!(o, Outcome::Failed { .. } | Outcome::NotWritten { .. }))
    }

    /// Tests whose golden files could not be written.
    pub fn not_written(&self) -> usize {
        self.count(|o| matches!(o, Outcome::NotWritten { .. }))
    }

    /// The final line: `N passed, M failed` (`N blessed` with `--bless`).
    pub fn totals(&self) -> String {
        let verb = if self.blessed { "blessed" } else { "passed" };
        format!("{} {verb}, {} failed", self.passed(), self.failed())
    }
}

impl fmt::Display for TestResult {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let program = self.case.program.display();
        match &self.outcome {
            Outcome::Passed { samples, duration } => {
                writeln!(f, "ok      {program} ({samples} samples, {duration:.3} s)")
            }
            Outcome::Failed { report } | Outcome::NotWritten { report } => {
                write!(f, "FAILED  {program}\n{report}")
            }
            Outcome::Blessed { written, new } => {
                let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
                let new = if *new { " (new test)" } else { "" };
                writeln!(f, "blessed {program}: wrote {}{new}", names.join(", "))
            }
        }
    }
}

/// What a program's run wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The trace CSV.
    pub trace: String,
    /// The events, JSON Lines.
    pub events: String,
    /// The TYPE output.
    pub output: Vec<String>,
}

/// Runs a test's program on its robot, in its cell, with its settings and records trace and
/// events; `Err` with the reason when it cannot load or stops with an error.
pub fn record(case: &TestCase, config: &TestConfig) -> Result<Recording, String> {
    let robot_spec = if case.robot_file.is_file() {
        case.robot_file.display().to_string()
    } else if let Some(robot) = &config.robot {
        relative_to_sidecar(case, robot)
    } else {
        DEFAULT_ROBOT.to_string()
    };
    let robot =
        load_robot(&robot_spec).map_err(|err| indent(&crate::diagnostic::render_plain(&err)))?;
    // The rule of `rpl run`: the sibling cell file, else the sidecar's (in the place of
    // `--cell`), else the default cell.
    let sidecar_cell = config
        .cell
        .as_ref()
        .map(|cell| relative_to_sidecar(case, cell));
    let (cell, _) = resolve_program_cell(Some(&case.program), sidecar_cell.as_deref())
        .map_err(|err| indent(&crate::diagnostic::render_plain(&err)))?;
    let joints = robot.dof();
    let name = case.program.display().to_string();
    let source = read_text(&case.program, "program", InputKind::Source)
        .map_err(|err| indent(&crate::diagnostic::render_plain(&err)))?;
    let mut options = EngineOptions::default();
    if let Some(dt) = config.dt {
        options.controller.plan.dt = dt;
    }
    let (mut engine, _) = load(&source, &name, robot, options).map_err(|parse| {
        let text = crate::diagnostic::SourceText::new(&source);
        let rendered =
            crate::diagnostic::render_file_diagnostics(&name, &text, &parse.diagnostics, false);
        indent(&format!("the program does not parse:\n{rendered}"))
    })?;
    engine.controller_mut().set_cell(cell);
    let trace = SharedBuffer::default();
    let events = SharedBuffer::default();
    let sink = TraceFile::new(trace.clone(), joints)
        .map_err(|err| indent(&crate::diagnostic::render_plain(&err)))?;
    engine.controller_mut().set_trace_sink(Box::new(sink));
    engine
        .controller_mut()
        .set_event_sink(Box::new(EventFile::new(events.clone())));
    engine
        .start(config.program.as_deref(), Vec::new())
        .map_err(|err| indent(&crate::diagnostic::render_plain(&err)))?;
    let mut host = BufferHost::with_inputs(config.inputs.iter().cloned());
    let outcome = loop {
        match engine.run_to_end(&mut host, config.max_steps.unwrap_or(STEP_BUDGET)) {
            // No monitor to PROCEED from: go on, as `rpl run` does.
            RunOutcome::Paused { .. } => engine.resume(),
            other => break other,
        }
    };
    let finished = engine.controller_mut().finish_output();
    if let RunOutcome::Error(err) = outcome {
        return Err(indent(&format!(
            "the program stopped with an error:\n{}",
            crate::diagnostic::render_plain(err.as_ref())
        )));
    }
    finished.map_err(|err| indent(&crate::diagnostic::render_plain(&err)))?;
    Ok(Recording {
        trace: String::from_utf8_lossy(&trace.bytes()).into_owned(),
        events: String::from_utf8_lossy(&events.bytes()).into_owned(),
        output: host.lines,
    })
}

/// A sidecar's `robot` or `cell`: a built-in name as it is, a file relative to the sidecar.
fn relative_to_sidecar(case: &TestCase, name_or_file: &str) -> String {
    let looks_like_file = name_or_file.ends_with(".toml") || name_or_file.contains('/');
    match case.sidecar.parent() {
        Some(dir) if looks_like_file && Path::new(name_or_file).is_relative() => {
            dir.join(name_or_file).display().to_string()
        }
        _ => name_or_file.to_string(),
    }
}

/// Every line indented by two spaces, ending with a line break.
fn indent(text: &str) -> String {
    let mut out = String::new();
    for line in text.trim_end().lines() {
        out.push_str("  ");
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// Runs (or, with `bless`, blesses) one test.
pub fn run_test(case: &TestCase, bless: bool) -> Outcome {
    run_test_with(
        case,
        &RunOptions {
            bless,
            ..RunOptions::default()
        },
    )
}

/// Runs (or blesses) one test with `options` (its `only` is not looked at).
pub fn run_test_with(case: &TestCase, options: &RunOptions) -> Outcome {
    let bless = options.bless;
    let mut config = if case.sidecar.is_file() {
        match TestConfig::load(&case.sidecar) {
            Ok(config) => config,
            Err(err) => {
                return Outcome::Failed {
                    report: indent(&err.to_string()),
                };
            }
        }
    } else {
        TestConfig::default()
    };
    // The sidecar's budget is the test's own; the flag's is the default of the others.
    config.max_steps = config.max_steps.or(options.max_steps);
    if !bless && !case.golden_trace.is_file() {
        return Outcome::Failed {
            report: format!(
                "  no golden trace {}: run `rpl test {} --bless` to write it\n",
                case.golden_trace.display(),
                case.program.display()
            ),
        };
    }
    let golden = [
        OutputFile::new("golden trace", &case.golden_trace),
        OutputFile::new("golden events", &case.golden_events),
    ];
    // Before the run: a golden file that cannot be written, or that is one of the test's own
    // files (through a link), stops the bless with both files as they were.
    if bless && let Err(err) = check_outputs(&input_files(case, &config), &golden) {
        return Outcome::NotWritten {
            report: indent(&crate::diagnostic::render_plain(&err)),
        };
    }
    let recording = match record(case, &config) {
        Ok(recording) => recording,
        Err(report) => return Outcome::Failed { report },
    };
    if bless {
        bless_files(case, &golden, &recording)
    } else {
        compare(case, &config, &recording)
    }
}

/// The files a test reads: its program, sidecar, robot and cell files.
fn input_files(case: &TestCase, config: &TestConfig) -> Vec<InputFile> {
    let mut inputs = vec![InputFile::new("program", &case.program)];
    let mut add = |role: &'static str, path: &Path| {
        if path.is_file() {
            inputs.push(InputFile::new(role, path));
        }
    };
    add("test sidecar", &case.sidecar);
    add("robot file", &case.robot_file);
    add("cell file", &case.cell_file);
    if let Some(robot) = &config.robot {
        add("robot file", Path::new(&relative_to_sidecar(case, robot)));
    }
    if let Some(cell) = &config.cell {
        add("cell file", Path::new(&relative_to_sidecar(case, cell)));
    }
    inputs
}

/// Writes the golden trace and, where the program has events or had a golden events file, the
/// golden events: both or neither.
fn bless_files(case: &TestCase, golden: &[OutputFile; 2], recording: &Recording) -> Outcome {
    let new = !case.golden_trace.is_file();
    let mut files = vec![(&golden[0], recording.trace.as_bytes())];
    if !recording.events.is_empty() || case.golden_events.is_file() {
        files.push((&golden[1], recording.events.as_bytes()));
    }
    match write_together(&files) {
        Ok(()) => Outcome::Blessed {
            written: files.iter().map(|(file, _)| file.path.clone()).collect(),
            new,
        },
        Err(err) => Outcome::NotWritten {
            report: indent(&crate::diagnostic::render_plain(&err)),
        },
    }
}

fn compare(case: &TestCase, config: &TestConfig, recording: &Recording) -> Outcome {
    let golden_name = case.golden_trace.display().to_string();
    let golden = read_text(&case.golden_trace, "golden trace", InputKind::Data)
        .map_err(|err| indent(&crate::diagnostic::render_plain(&err)))
        .and_then(|text| Trace::parse(&text, &golden_name).map_err(|err| indent(&err.to_string())));
    let golden = match golden {
        Ok(golden) => golden,
        Err(report) => return Outcome::Failed { report },
    };
    let actual = match Trace::parse(&recording.trace, "the run's trace") {
        Ok(actual) => actual,
        Err(err) => {
            return Outcome::Failed {
                report: indent(&err.to_string()),
            };
        }
    };
    let comparison = compare_traces(&golden, &actual, config);
    let mut report = comparison.report();
    if case.golden_events.is_file() {
        match read_text(&case.golden_events, "golden events", InputKind::Data) {
            Ok(expected) => {
                if let Some(why) =
                    compare_events(&expected, &recording.events, config.event_tolerance())
                {
                    report.push_str(&why);
                    report.push('\n');
                }
            }
            Err(err) => report.push_str(&indent(&crate::diagnostic::render_plain(&err))),
        }
    }
    if comparison.passed() && report.is_empty() {
        Outcome::Passed {
            samples: actual.rows.len(),
            duration: actual.duration(),
        }
    } else {
        Outcome::Failed { report }
    }
}

/// Finds the tests under `paths`, keeps those `options.only` names, and runs each.
pub fn run_tests(paths: &[PathBuf], options: &RunOptions) -> Result<Summary, GoldenError> {
    // With --bless, a directory's programs without golden files become tests.
    let mut cases = if options.bless {
        discover_new(paths)?
    } else {
        discover(paths)?
    };
    if !options.only.is_empty() {
        cases.retain(|c| options.only.contains(&c.name));
        let missing: Vec<&str> = options
            .only
            .iter()
            .filter(|name| !cases.iter().any(|c| &c.name == *name))
            .map(String::as_str)
            .collect();
        if !missing.is_empty() {
            return Err(GoldenError::NoSuchTest {
                names: missing.join(", "),
            });
        }
    }
    let discovered = cases.len();
    if let Some(partition) = options.partition {
        cases = cases
            .into_iter()
            .enumerate()
            .filter(|(position, _)| partition.holds(*position))
            .map(|(_, case)| case)
            .collect();
    }
    // One test per task, the longest first (a golden trace's size is its run's length): with
    // the long ones started early, no core is left alone with the tower while the others
    // idle. The report keeps the discovery order, whichever thread finishes first. Each
    // test's engine lives and dies on the thread that runs it.
    let mut longest_first: Vec<(u64, usize)> = cases
        .iter()
        .enumerate()
        .map(|(i, case)| {
            let size = std::fs::metadata(&case.golden_trace).map_or(0, |m| m.len());
            (size, i)
        })
        .collect();
    longest_first.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    let run_all = || -> Vec<TestResult> {
        let mut ran: Vec<(usize, TestResult)> = longest_first
            .par_iter()
            .with_max_len(1)
            .map(|&(_, i)| {
                let case = &cases[i];
                let result = TestResult {
                    outcome: run_test_with(case, options),
                    case: case.clone(),
                };
                (i, result)
            })
            .collect();
        ran.sort_by_key(|(i, _)| *i);
        ran.into_iter().map(|(_, result)| result).collect()
    };
    let pool = options.jobs.map(|jobs| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(jobs.max(1))
            .build()
    });
    let results = match pool {
        Some(Ok(pool)) => pool.install(run_all),
        // No pool of that size could be made: the shared one (one thread per core).
        Some(Err(_)) | None => run_all(),
    };
    Ok(Summary {
        results,
        blessed: options.bless,
        discovered,
    })
}

#[cfg(test)]
mod tests {
    use super::Partition;

    #[test]
    fn partitions_parse_and_deal_round_robin() {
        assert_eq!(
            "2/4".parse::<Partition>(),
            Ok(Partition { index: 2, count: 4 })
        );
        for bad in ["0/3", "4/3", "1/0", "a/b", "3", "1/2/3", "-1/2"] {
            assert!(bad.parse::<Partition>().is_err(), "{bad}");
        }
        // Every test in exactly one share, shares differing by at most one.
        for tests in 0..20 {
            for count in 1..=8 {
                let sizes: Vec<usize> = (1..=count)
                    .map(|index| {
                        let share = Partition { index, count };
                        (0..tests).filter(|&p| share.holds(p)).count()
                    })
                    .collect();
                assert_eq!(sizes.iter().sum::<usize>(), tests);
                assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1);
                for position in 0..tests {
                    let owners = (1..=count)
                        .filter(|&index| Partition { index, count }.holds(position))
                        .count();
                    assert_eq!(owners, 1);
                }
            }
        }
    }
}
