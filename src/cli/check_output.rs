//! `rpl check`'s results and their human and JSON forms: every diagnostic of a file (syntax,
//! static checks, dry run) as one [`Finding`], rendered as it is found (in the worker thread),
//! and the file's program reports.

use std::fmt::Write as _;

use miette::{Diagnostic, LabeledSpan, NamedSource, SourceCode};
use serde_json::{Value, json};

use crate::ast::Span;
use crate::check::CheckDiagnostic;
use crate::dryrun::configs::{ConfigOutcome, NotTried};
use crate::dryrun::perturb::Robustness;
use crate::dryrun::{Ending, Problem, ProgramReport, Severity};
use crate::interp::CallSite;
use crate::parser::{Level, SyntaxError};

/// Most diagnostics rendered per file in human format (nobody reads thousands); the other
/// formats list all of them.
pub const MAX_RENDERED: usize = 100;

/// Line starts of a source, for turning byte offsets into line and column without rescanning
/// the source for every diagnostic.
pub struct LineIndex<'a> {
    source: &'a str,
    starts: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    /// Indexes `source`.
    pub fn new(source: &'a str) -> Self {
        // LF, CR LF or a CR alone ends a line, as the lexer and miette count them.
        let starts = crate::ast::line_starts(source);
        LineIndex { source, starts }
    }

    /// Line and column (1-based, column in characters) of a byte offset.
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.source.len());
        let line = self.starts.partition_point(|&start| start <= offset).max(1);
        let line_start = self.starts[line - 1];
        let column = self
            .source
            .get(line_start..offset)
            .map_or(1, |text| text.chars().count() + 1);
        (line, column)
    }
}

/// Whether to render a finding for the terminal, and in colour: `None` past the first
/// [`MAX_RENDERED`] of a file.
pub type Render = Option<bool>;

/// Which stage found a problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// The parser.
    Syntax,
    /// The static checks.
    Static,
    /// The dry run.
    DryRun,
    /// The perturbed dry runs.
    Perturb,
}

/// One diagnostic of a file, in every form the formats need.
#[derive(Debug, Clone)]
pub struct Finding {
    pub file: String,
    pub code: String,
    pub severity: Severity,
    pub message: String,
    pub label: Option<String>,
    pub help: Option<String>,
    pub span: Span,
    pub line: usize,
    pub column: usize,
    pub end_line: usize,
    pub end_column: usize,
    pub program: Option<String>,
    pub calls: Vec<CallSite>,
    /// Simulated time, s (dry-run findings).
    pub t: Option<f64>,
    pub origin: Origin,
    /// The diagnostic rendered for a terminal (human format).
    pub rendered: String,
}

impl Finding {
    fn located(index: &LineIndex<'_>, span: Span) -> (usize, usize, usize, usize) {
        let (line, column) = index.line_column(span.start);
        let (end_line, end_column) = index.line_column(span.end);
        (line, column, end_line, end_column)
    }

    /// A parser diagnostic.
    pub fn from_syntax(
        file: &str,
        source: &str,
        index: &LineIndex<'_>,
        error: &SyntaxError,
        render: Render,
    ) -> Self {
        let (line, column, end_line, end_column) = Self::located(index, error.span);
        Finding {
            file: file.into(),
            code: error.code.as_str().into(),
            severity: match error.level {
                Level::Error => Severity::Error,
                Level::Warning => Severity::Warning,
            },
            message: error.message.clone(),
            label: Some(error.label.clone()).filter(|l| !l.is_empty()),
            help: error.help.clone(),
            span: error.span,
            line,
            column,
            end_line,
            end_column,
            program: None,
            calls: Vec::new(),
            t: None,
            origin: Origin::Syntax,
            rendered: render.map_or_else(String::new, |color| {
                crate::diagnostic::render(
                    &error.with_source(file, source),
                    color,
                    crate::diagnostic::DEFAULT_WIDTH,
                )
            }),
        }
    }

    /// A static check's diagnostic.
    pub fn from_static(
        file: &str,
        source: &str,
        index: &LineIndex<'_>,
        check: &CheckDiagnostic,
        render: Render,
    ) -> Self {
        let span = check.span();
        let (line, column, end_line, end_column) = Self::located(index, span);
        let label = Diagnostic::labels(check)
            .and_then(|mut labels| labels.next())
            .and_then(|label| label.label().map(str::to_string));
        Finding {
            file: file.into(),
            code: check.code().into(),
            severity: Severity::Error,
            message: check.to_string(),
            label,
            help: Diagnostic::help(check).map(|h| h.to_string()),
            span,
            line,
            column,
            end_line,
            end_column,
            program: None,
            calls: Vec::new(),
            t: None,
            origin: Origin::Static,
            rendered: render.map_or_else(String::new, |color| {
                crate::diagnostic::render(
                    &*check.with_source(file, source),
                    color,
                    crate::diagnostic::DEFAULT_WIDTH,
                )
            }),
        }
    }

    /// A dry-run problem.
    pub fn from_problem(
        file: &str,
        source: &str,
        index: &LineIndex<'_>,
        problem: &Problem,
        origin: Origin,
        render: Render,
    ) -> Self {
        let (line, column, end_line, end_column) = Self::located(index, problem.span);
        let shown = ProblemDiagnostic {
            problem,
            source: NamedSource::new(
                file,
                if render.is_some() {
                    crate::ast::excerpt_text(source)
                } else {
                    String::new()
                },
            ),
        };
        Finding {
            file: file.into(),
            code: problem.code.clone(),
            severity: problem.severity,
            message: problem.message.clone(),
            label: None,
            help: shown.help_text(),
            span: problem.span,
            line,
            column,
            end_line,
            end_column,
            program: Some(problem.program.clone()).filter(|p| !p.is_empty()),
            calls: problem.calls.clone(),
            t: problem.t,
            origin,
            rendered: render.map_or_else(String::new, |color| {
                crate::diagnostic::render(&shown, color, crate::diagnostic::DEFAULT_WIDTH)
            }),
        }
    }

    /// A problem of the file as a whole (line 1).
    pub fn file_error(file: &str, code: &str, message: String, help: String) -> Self {
        Finding {
            file: file.into(),
            code: code.into(),
            severity: Severity::Error,
            rendered: format!("error[{code}]: {message}\n  help: {help}\n"),
            message,
            label: None,
            help: Some(help),
            span: Span::at(0),
            line: 1,
            column: 1,
            end_line: 1,
            end_column: 1,
            program: None,
            calls: Vec::new(),
            t: None,
            origin: Origin::DryRun,
        }
    }

    /// The JSON form.
    pub fn json(&self) -> Value {
        json!({
            "file": self.file,
            "code": self.code,
            "severity": self.severity.as_str(),
            "message": self.message,
            "label": self.label,
            "help": self.help,
            "line": self.line,
            "column": self.column,
            "end_line": self.end_line,
            "end_column": self.end_column,
            "span": { "start": self.span.start, "end": self.span.end },
            "program": self.program,
            "calls": self.calls.iter().map(|c| json!({"program": c.program, "line": c.line})).collect::<Vec<_>>(),
            "t": self.t,
            "stage": match self.origin {
                Origin::Syntax => "syntax",
                Origin::Static => "static",
                Origin::DryRun => "dry_run",
                Origin::Perturb => "perturb",
            },
        })
    }
}

/// A dry-run problem as a miette diagnostic, for rendering.
struct ProblemDiagnostic<'a> {
    problem: &'a Problem,
    source: NamedSource<String>,
}

impl ProblemDiagnostic<'_> {
    fn help_text(&self) -> Option<String> {
        let p = self.problem;
        let mut text = p.help.clone().unwrap_or_default();
        if !p.program.is_empty() {
            if !text.is_empty() {
                text.push('\n');
            }
            let _ = write!(text, "in {} at line {}", p.program, p.line);
            for call in p.calls.iter().rev() {
                let _ = write!(text, "\ncalled from {} at line {}", call.program, call.line);
            }
        }
        (!text.is_empty()).then_some(text)
    }
}

impl std::fmt::Debug for ProblemDiagnostic<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}", self.problem)
    }
}

impl std::fmt::Display for ProblemDiagnostic<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.problem.message)
    }
}

impl std::error::Error for ProblemDiagnostic<'_> {}

impl Diagnostic for ProblemDiagnostic<'_> {
    fn code<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        Some(Box::new(&self.problem.code))
    }

    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.problem.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }

    fn help<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        self.help_text()
            .map(|t| Box::new(t) as Box<dyn std::fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        Some(&self.source)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let label = match self.problem.t {
            Some(t) => format!("here, t = {t} s", t = crate::numtext::Fixed(t, 3)),
            None => "here".into(),
        };
        Some(Box::new(std::iter::once(
            LabeledSpan::new_primary_with_span(Some(label), self.problem.span),
        )))
    }
}

/// Everything the check of one file gave.
#[derive(Debug, Clone)]
pub struct FileResult {
    pub name: String,
    pub source: String,
    pub findings: Vec<Finding>,
    /// The dry-run reports (one: the program checked).
    pub programs: Vec<ProgramReport>,
    pub robustness: Option<Robustness>,
    pub configs: Option<Result<Vec<ConfigOutcome>, NotTried>>,
    /// The cell of the dry run.
    pub cell: String,
    /// The last stage run: `syntax`, `static checks` or `dry run`.
    pub stage: &'static str,
    /// Why there was no dry run, and the like.
    pub notes: Vec<String>,
    /// The file (or its cell) could not be read: the message.
    pub bad_input: Option<String>,
}

impl FileResult {
    pub fn new(name: &str) -> Self {
        FileResult {
            name: name.into(),
            source: String::new(),
            findings: Vec::new(),
            programs: Vec::new(),
            robustness: None,
            configs: None,
            cell: String::new(),
            stage: "syntax",
            notes: Vec::new(),
            bad_input: None,
        }
    }

    pub fn push(&mut self, finding: Finding) {
        self.findings.push(finding);
    }

    /// How the next finding is rendered: in `color`, while fewer than [`MAX_RENDERED`] are.
    pub fn render(&self, color: Option<bool>) -> Render {
        color.filter(|_| self.findings.len() < MAX_RENDERED)
    }

    pub fn errors(&self) -> usize {
        self.findings
            .iter()
            .filter(|f| f.severity == Severity::Error)
            .count()
    }

    pub fn warnings(&self) -> usize {
        self.findings.len() - self.errors()
    }
}

/// `--perturb`'s findings: an error at each motion that does not run clean in every sample.
pub fn robustness_findings(
    file: &str,
    source: &str,
    index: &LineIndex<'_>,
    robustness: &Robustness,
    render: Render,
) -> Vec<Finding> {
    let samples = robustness.samples.len();
    let p = &robustness.perturbation;
    let bounds = format!(
        "tool {} mm, {} deg; base {} mm, {} deg",
        crate::numtext::Num(p.tool.mm),
        crate::numtext::Num(p.tool.deg),
        crate::numtext::Num(p.base.mm),
        crate::numtext::Num(p.base.deg)
    );
    robustness
        .motions
        .iter()
        .filter(|m| m.clean_samples < samples)
        .map(|m| {
            let first = robustness
                .samples
                .iter()
                .filter_map(|s| s.first_error.as_ref())
                .find(|e| e.line == m.line)
                .or_else(|| {
                    robustness
                        .samples
                        .iter()
                        .find_map(|s| s.first_error.as_ref())
                });
            let problem = Problem {
                code: "rpl::dryrun::not_robust".into(),
                severity: Severity::Error,
                message: format!(
                    "this motion runs clean in {} of {samples} perturbed dry runs ({bounds})",
                    m.clean_samples
                ),
                help: Some(match first {
                    Some(e) => format!(
                        "a calibration error within the bounds breaks it: {} (line {})",
                        e.message, e.line
                    ),
                    None => "a calibration error within the bounds breaks it".into(),
                }),
                span: m.span,
                line: m.line,
                program: String::new(),
                calls: Vec::new(),
                t: None,
            };
            Finding::from_problem(file, source, index, &problem, Origin::Perturb, render)
        })
        .collect()
}

fn plural(count: usize, what: &str) -> String {
    if count == 1 {
        format!("1 {what}")
    } else {
        format!("{count} {what}s")
    }
}

/// One program's report as a line of text.
pub fn program_summary(report: &ProgramReport) -> String {
    let refused = if report.refused_motions > 0 {
        format!(" ({} refused)", report.refused_motions)
    } else {
        String::new()
    };
    let mut text = format!(
        "{}: cycle time {:.3} s, {}{refused}, tool path {:.1} mm",
        report.program,
        crate::numtext::Num(report.cycle_time),
        plural(report.motion_count as usize, "motion"),
        crate::numtext::Num(report.path_length)
    );
    if let Some(m) = report.joint_margin {
        let _ = write!(
            text,
            "; nearest a joint limit: joint {} by {:.1} (line {}, t = {:.3} s)",
            m.joint,
            crate::numtext::Num(m.margin),
            m.line,
            crate::numtext::Num(m.t)
        );
    }
    if let Some(m) = report.manipulability {
        let _ = write!(
            text,
            "; lowest manipulability {:.2e} (line {}, t = {:.3} s)",
            m.value,
            m.line,
            crate::numtext::Num(m.t)
        );
    }
    if !report.uncovered.is_empty() {
        let lines: Vec<String> = report
            .uncovered
            .iter()
            .map(|r| {
                if r.first == r.last {
                    r.first.to_string()
                } else {
                    format!("{}-{}", r.first, r.last)
                }
            })
            .collect();
        let _ = write!(text, "; never executed: lines {}", lines.join(", "));
    }
    match &report.ending {
        Ending::Finished => {}
        Ending::Failed { code } => {
            let _ = write!(text, "; ended by {code}");
        }
        Ending::Budget => text.push_str("; did not end"),
    }
    text
}

/// The human form: (the rendered diagnostics for stderr, the reports and summaries for stdout).
pub fn human(results: &[FileResult]) -> (String, String) {
    let mut diagnostics = String::new();
    let mut summary = String::new();
    let (mut errors, mut warnings) = (0, 0);
    for result in results {
        if let Some(message) = &result.bad_input {
            let _ = writeln!(diagnostics, "{message}");
            continue;
        }
        for finding in result.findings.iter().take(MAX_RENDERED) {
            diagnostics.push_str(&finding.rendered);
        }
        if result.findings.len() > MAX_RENDERED {
            let _ = writeln!(
                diagnostics,
                "... and {} more diagnostics in {} (all are listed with --format json)",
                result.findings.len() - MAX_RENDERED,
                result.name
            );
        }
        for note in &result.notes {
            let _ = writeln!(summary, "{}: {note}", result.name);
        }
        for report in &result.programs {
            let _ = writeln!(
                summary,
                "{}: dry run in cell {}: {}",
                result.name,
                result.cell,
                program_summary(report)
            );
        }
        if let Some(r) = &result.robustness {
            for m in &r.motions {
                let margin = m.worst_margin.map_or(String::new(), |w| {
                    format!(
                        ", worst joint margin joint {} {:.1}",
                        w.joint,
                        crate::numtext::Num(w.margin)
                    )
                });
                let manipulability = m
                    .worst_manipulability
                    .map_or(String::new(), |v| format!(", worst manipulability {v:.2e}"));
                let _ = writeln!(
                    summary,
                    "{}:{}: perturbed: clean in {} of {} runs{margin}{manipulability}",
                    result.name,
                    m.line,
                    m.clean_samples,
                    r.samples.len()
                );
            }
        }
        match &result.configs {
            Some(Ok(outcomes)) => {
                for o in outcomes {
                    let verdict = if o.is_clean() {
                        "clean".to_string()
                    } else {
                        let first = o.first_error.as_ref().map_or(String::new(), |e| {
                            format!(" (first: line {}: {})", e.line, e.message)
                        });
                        format!("{}{first}", plural(o.errors, "error"))
                    };
                    let _ = writeln!(
                        summary,
                        "{}: configuration {}: {verdict}",
                        result.name, o.config
                    );
                }
            }
            Some(Err(NotTried::ProgramSetsConfiguration)) => {
                let _ = writeln!(
                    summary,
                    "{}: --configs all: the program sets its own configurations",
                    result.name
                );
            }
            Some(Err(NotTried::RobotHasNone)) => {
                let _ = writeln!(
                    summary,
                    "{}: --configs all: this robot has no configuration sets",
                    result.name
                );
            }
            None => {}
        }
        let (e, w) = (result.errors(), result.warnings());
        errors += e;
        warnings += w;
        if e == 0 && w == 0 {
            let _ = writeln!(summary, "{}: ok", result.name);
        } else {
            let _ = writeln!(
                summary,
                "{}: {}, {}",
                result.name,
                plural(e, "error"),
                plural(w, "warning")
            );
        }
    }
    let unread = results.iter().filter(|r| r.bad_input.is_some()).count();
    let not_read = if unread > 0 {
        // A file that could not be read (or whose robot or cell did not load) was not
        // checked: "1 file checked: 0 errors" said it was clean.
        format!(
            " ({} not checked: could not be read or loaded)",
            plural(unread, "file")
        )
    } else {
        String::new()
    };
    let _ = writeln!(
        summary,
        "rpl check: {} checked: {}, {}{not_read}",
        plural(results.len() - unread, "file"),
        plural(errors, "error"),
        plural(warnings, "warning")
    );
    (diagnostics, summary)
}

fn margin_json(m: &crate::dryrun::JointMargin) -> Value {
    json!({"joint": m.joint, "margin": m.margin, "value": m.value, "line": m.line, "t": m.t})
}

/// One program's report in JSON.
pub fn program_json(report: &ProgramReport) -> Value {
    json!({
        "program": report.program,
        "ending": match &report.ending {
            Ending::Finished => json!("finished"),
            Ending::Failed { code } => json!({"failed": code}),
            Ending::Budget => json!("budget"),
        },
        "errors": report.errors(),
        "warnings": report.warnings(),
        "cycle_time": report.cycle_time,
        "motions": report.motion_count,
        "refused_motions": report.refused_motions,
        "tool_path": report.path_length,
        "steps": report.steps,
        "joint_margin": report.joint_margin.as_ref().map(margin_json),
        "manipulability": report.manipulability.map(|m| json!({"value": m.value, "line": m.line, "t": m.t})),
        "never_executed": report.uncovered.iter().map(|r| json!([r.first, r.last])).collect::<Vec<_>>(),
        "motion_list": report.motions.iter().map(|m| json!({
            "line": m.line,
            "kind": m.kind,
            "clean": m.clean,
            "joint_margin": m.margin.as_ref().map(margin_json),
            "manipulability": m.manipulability,
            "slowdown": m.slowdown,
        })).collect::<Vec<_>>(),
    })
}

/// The JSON document: every finding, and per file its programs' reports.
pub fn json_document(results: &[FileResult]) -> Value {
    let diagnostics: Vec<Value> = results
        .iter()
        .flat_map(|r| r.findings.iter().map(Finding::json))
        .collect();
    let errors: usize = results.iter().map(FileResult::errors).sum();
    let files: Vec<Value> = results
        .iter()
        .map(|r| {
            json!({
                "file": r.name,
                "readable": r.bad_input.is_none(),
                "stage": r.stage,
                "cell": Some(&r.cell).filter(|c| !c.is_empty()),
                "errors": r.errors(),
                "warnings": r.warnings(),
                "notes": r.notes,
                "programs": r.programs.iter().map(program_json).collect::<Vec<_>>(),
                "perturb": r.robustness.as_ref().map(robustness_json),
                "configs": r.configs.as_ref().map(|c| match c {
                    Ok(outcomes) => json!(outcomes.iter().map(|o| json!({
                        "config": o.config.to_string(),
                        "clean": o.is_clean(),
                        "errors": o.errors,
                        "warnings": o.warnings,
                    })).collect::<Vec<_>>()),
                    Err(NotTried::ProgramSetsConfiguration) => json!("the program sets its own configurations"),
                    Err(NotTried::RobotHasNone) => json!("the robot has no configuration sets"),
                }),
            })
        })
        .collect();
    json!({
        "diagnostics": diagnostics,
        "errors": errors,
        "warnings": diagnostics.len() - errors,
        "files": files,
    })
}

fn robustness_json(r: &Robustness) -> Value {
    let p = &r.perturbation;
    json!({
        "tool": {"mm": p.tool.mm, "deg": p.tool.deg},
        "base": {"mm": p.base.mm, "deg": p.base.deg},
        "samples": r.samples.iter().map(|s| json!({
            "tool_offset": crate::cli::output::pose_json(&s.tool),
            "base_offset": crate::cli::output::pose_json(&s.base),
            "errors": s.errors,
            "first_error": s.first_error.as_ref().map(|e| json!({"code": e.code, "line": e.line, "message": e.message})),
        })).collect::<Vec<_>>(),
        "motions": r.motions.iter().map(|m| json!({
            "line": m.line,
            "runs": m.runs,
            "clean_runs": m.clean,
            "clean_samples": m.clean_samples,
            "worst_joint_margin": m.worst_margin.as_ref().map(margin_json),
            "worst_manipulability": m.worst_manipulability,
        })).collect::<Vec<_>>(),
    })
}
