//! The dry run's loop: steps the engine in dry-run mode, turns what it records into problems,
//! and measures each control period.

use std::collections::{BTreeSet, VecDeque};

use crate::ast::{Module, Span};
use crate::cell::Cell;
use crate::cell::world::GripperGeometry;
use crate::dryrun::collide::{Collider, Context, Part};
use crate::dryrun::coverage::Statements;
use crate::dryrun::gripper::{GripFinding, GripWatch};
use crate::dryrun::metrics::{manipulability, smallest_margin};
use crate::dryrun::motions::{SLOWDOWN_REPORTED, explain_refusal, slowdown};
use crate::dryrun::{
    Ending, JointMargin, ManipulabilityMin, MotionRecord, Options, Problem, ProgramReport, Severity,
};
use crate::interp::{
    BufferHost, DryRunRecord, DryRunSettings, Engine, EngineOptions, Finish, Placement,
    RuntimeError, RuntimeErrorKind, StepOutcome,
};
use crate::robot::Robot;
use crate::trajectory::MotionKind;

/// A Cartesian motion whose manipulability drops below this (normalized, see
/// `kinematics::normalized_manipulability`) passes near a singularity: a warning. Two hundred
/// times the planner's singularity threshold (`kinematics::SINGULARITY_THRESHOLD`, 1e-5); for
/// scale, the PUMA 560's straight lines in the notes' tower program stay above 6e-3, and one
/// that stretches the arm to 1 mm short of its reach drops to 1.1e-3.
pub const NEAR_SINGULARITY: f64 = 2e-3;

/// How many of the last executed lines are kept to say where a program that does not end spins.
const RECENT_LINES: usize = 4096;

/// Runs the dry run of one program of `module` (parsed from `source`, named `file_name` in
/// diagnostics, with the syntax errors `options.syntax_errors`) on `robot` in `cell`. See the module documentation of
/// `crate::dryrun`.
pub fn run(
    module: &Module,
    source: &str,
    file_name: &str,
    robot: &Robot,
    cell: &Cell,
    options: &Options,
) -> ProgramReport {
    let mut engine_options = EngineOptions::default();
    engine_options.controller.plan.dt = options.dt;
    // Loaded as `rpl run` loads it: programs with syntax errors not executable.
    let mut engine = Engine::new(
        &Module::default(),
        source,
        file_name,
        robot.clone(),
        engine_options,
    );
    engine.add_module(module, source, file_name, &options.syntax_errors);
    for other in &options.other_modules {
        engine.add_module(
            &other.module,
            &other.source,
            &other.name,
            &other.diagnostics,
        );
    }
    // The programs of the module dry-run (lower case), when other modules share the memory.
    let primary: BTreeSet<String> = if options.other_modules.is_empty() {
        BTreeSet::new()
    } else {
        module
            .items
            .iter()
            .filter_map(|item| match item {
                crate::ast::Item::Program(p) => Some(p.name.key.clone()),
                _ => None,
            })
            .collect()
    };
    engine.controller_mut().set_cell(cell.clone());
    engine.set_dry_run(DryRunSettings {
        config: options.config,
    });
    let statements = Statements::of(module, source);
    let gripper = GripperGeometry {
        max_opening: engine_options.controller.gripper.max_opening,
        ..GripperGeometry::default()
    };
    let mut driver = Driver {
        report: ProgramReport {
            program: options
                .program
                .clone()
                .or_else(|| engine.program_names().first().cloned())
                .unwrap_or_default(),
            ending: Ending::Finished,
            problems: Vec::new(),
            cycle_time: 0.0,
            motion_count: 0,
            refused_motions: 0,
            path_length: 0.0,
            joint_margin: None,
            manipulability: None,
            uncovered: Vec::new(),
            motions: Vec::new(),
            steps: 0,
            other_lines: Default::default(),
        },
        collider: Collider::new(cell, &gripper),
        watch: GripWatch::default(),
        executed: BTreeSet::new(),
        recent: VecDeque::with_capacity(RECENT_LINES),
        current_motion: None,
        motion_min_manipulability: Vec::new(),
        options: options.clone(),
        statements,
        primary,
        seen: Default::default(),
    };
    if let Err(err) = engine.start(options.program.as_deref(), Vec::new()) {
        let problem = driver.runtime_problem(&err, 0.0);
        driver.report.problems.push(problem);
        driver.report.ending = Ending::Failed {
            code: err.code_str(),
        };
        return driver.report;
    }
    driver.run(&mut engine);
    driver.report
}

/// Distinct problems of one code at one span that are listed (a loop over many unreachable
/// targets at one MOVE); more are counted on the last one.
const DISTINCT_PER_SPAN: usize = 10;

/// A listed problem and how many times it came again.
#[derive(Debug)]
struct Repeats {
    /// Into `report.problems`.
    index: usize,
    /// Its message as first reported (a repeat has the same).
    message: String,
    /// The same problem again.
    again: u64,
    /// Other problems of its code at its span beyond [`DISTINCT_PER_SPAN`].
    others: u64,
}

struct Driver {
    report: ProgramReport,
    collider: Collider,
    watch: GripWatch,
    executed: BTreeSet<u32>,
    recent: VecDeque<u32>,
    /// The motion in progress: index into `report.motions`.
    current_motion: Option<usize>,
    /// Per motion: the smallest manipulability and when, s.
    motion_min_manipulability: Vec<Option<(f64, f64)>>,
    options: Options,
    statements: Statements,
    /// The dry-run module's programs (lower case) when other modules are loaded beside it;
    /// empty when it is alone.
    primary: BTreeSet<String>,
    /// Problems reported so far, by code and span.
    seen: std::collections::HashMap<(String, Span), Vec<Repeats>>,
}

impl Driver {
    /// Reports `problem`, or counts it when it was reported already (same code, span and
    /// message) or when its span has [`DISTINCT_PER_SPAN`] problems of its code already: a
    /// loop failing on each pass gave a problem per pass before (1.7 million in 72 s for one
    /// line).
    fn report_problem(&mut self, problem: Problem) {
        let at = self
            .seen
            .entry((problem.code.clone(), problem.span))
            .or_default();
        if let Some(same) = at.iter_mut().find(|r| r.message == problem.message) {
            same.again += 1;
        } else if at.len() >= DISTINCT_PER_SPAN {
            at.last_mut().expect("a full list").others += 1;
        } else {
            at.push(Repeats {
                index: self.report.problems.len(),
                message: problem.message.clone(),
                again: 0,
                others: 0,
            });
            self.report.problems.push(problem);
        }
    }

    /// Says on each repeated problem how many times it came again.
    fn note_repeats(&mut self) {
        let plural = |n: u64| if n == 1 { "" } else { "s" };
        for repeats in self.seen.values().flatten() {
            let message = &mut self.report.problems[repeats.index].message;
            if repeats.again > 0 {
                let again = repeats.again;
                message.push_str(&format!(" (and {again} more time{})", plural(again)));
            }
            if repeats.others > 0 {
                let others = repeats.others;
                message.push_str(&format!(" ({others} more like it at this line not listed)"));
            }
        }
    }

    fn run(&mut self, engine: &mut Engine) {
        let mut host = BufferHost::with_inputs(self.options.prompt_answers.clone());
        let mut grips = Vec::new();
        loop {
            if engine.steps() >= self.options.step_budget
                || engine.controller().time() > self.options.time_budget
            {
                self.no_end(engine);
                break;
            }
            {
                let c = engine.controller();
                self.watch.before(c.world(), c.gripper());
            }
            let ticks = engine.controller().ticks();
            // Whether the statement about to run is another module's (then the CALL in this
            // module that led there).
            let foreign_before = self.foreign_call_line(engine);
            let module_before = foreign_before.and_then(|_| engine.current_module_name());
            let outcome = engine.step(&mut host);
            let line = match &outcome {
                StepOutcome::Ran { line } | StepOutcome::Waiting { line } => Some(*line),
                StepOutcome::Paused { line } => Some(*line),
                StepOutcome::Error(err) => Some(err.line),
                StepOutcome::Finished(_) => None,
            };
            // Inside another module's program, the line in this module is the CALL that led
            // there (and the other module's lines are not this module's coverage).
            if let (Some(module), Some(raw)) = (module_before, line) {
                self.report
                    .other_lines
                    .entry(module)
                    .or_default()
                    .insert(raw);
            }
            let (line, foreign) = match (line, foreign_before) {
                (Some(_), Some(call)) => (Some(call), true),
                (line, _) => (line, false),
            };
            if let Some(line) = line {
                if !foreign {
                    self.executed.insert(line);
                }
                if self.recent.len() == RECENT_LINES {
                    self.recent.pop_front();
                }
                self.recent.push_back(line);
            }
            let ticked = engine.controller().ticks() != ticks;
            if ticked {
                self.period(engine, line.unwrap_or(0), foreign);
            }
            for record in engine.take_dry_run_records() {
                self.record(engine, record);
            }
            {
                let c = engine.controller();
                let at = if foreign {
                    line.unwrap_or(0)
                } else {
                    c.motion_line().or(line).unwrap_or(0)
                };
                self.watch.after(
                    c.world(),
                    c.gripper(),
                    at,
                    c.time(),
                    ticked && c.is_moving(),
                    self.collider.statics(),
                    &mut grips,
                );
            }
            if !engine.controller().is_moving() {
                self.current_motion = None;
            }
            match outcome {
                StepOutcome::Ran { .. } | StepOutcome::Waiting { .. } => {}
                StepOutcome::Paused { .. } => engine.resume(),
                StepOutcome::Finished(finish) => {
                    self.report.ending = match finish {
                        Finish::Aborted => Ending::Failed {
                            code: "rpl::runtime::aborted".into(),
                        },
                        _ => Ending::Finished,
                    };
                    break;
                }
                StepOutcome::Error(err) => {
                    let t = engine.controller().time();
                    let problem = self.runtime_problem(&err, t);
                    self.report_problem(problem);
                    if let Some(index) = self.current_motion {
                        self.report.motions[index].clean = false;
                    }
                    let fatal = matches!(
                        *err.kind,
                        RuntimeErrorKind::Fail { .. }
                            | RuntimeErrorKind::StepBudget { .. }
                            | RuntimeErrorKind::RecursionDepth { .. }
                            | RuntimeErrorKind::Aborted
                    );
                    if fatal || !engine.recover(false) {
                        self.report.ending = Ending::Failed {
                            code: err.code_str(),
                        };
                        break;
                    }
                }
            }
        }
        self.watch.finish(&mut grips);
        self.finish(engine, grips);
    }

    /// One control period has passed (the arm is where the controller put it).
    fn period(&mut self, engine: &Engine, line: u32, foreign: bool) {
        let c = engine.controller();
        let robot = c.effective_robot();
        let q = c.joints();
        let t = c.time();
        // The motion's line, also in its last period (after which the controller has let it go).
        let at = self
            .current_motion
            .map(|index| self.report.motions[index].line)
            .or_else(|| c.motion_line().filter(|_| !foreign))
            .unwrap_or(line);
        if let Some((joint, margin)) = smallest_margin(robot, q)
            && self.report.joint_margin.is_none_or(|m| margin < m.margin)
        {
            self.report.joint_margin = Some(JointMargin {
                joint: joint + 1,
                margin,
                value: q[joint],
                line: at,
                t,
            });
        }
        let moving = c.is_moving();
        if moving {
            let m = manipulability(robot, q);
            if self.report.manipulability.is_none_or(|best| m < best.value) {
                self.report.manipulability = Some(ManipulabilityMin {
                    value: m,
                    line: at,
                    t,
                });
            }
            if let Some(index) = self.current_motion {
                let record = &mut self.report.motions[index];
                record.manipulability = Some(record.manipulability.map_or(m, |v| v.min(m)));
                if let Some((joint, margin)) = smallest_margin(robot, q)
                    && record.margin.is_none_or(|best| margin < best.margin)
                {
                    record.margin = Some(JointMargin {
                        joint: joint + 1,
                        margin,
                        value: q[joint],
                        line: at,
                        t,
                    });
                }
                let slot = &mut self.motion_min_manipulability[index];
                if slot.is_none_or(|(best, _)| m < best) {
                    *slot = Some((m, t));
                }
            }
        }
        let (span, motion) = match self.current_motion {
            Some(index) => (self.report.motions[index].span, index),
            None => (self.statements.span_of(at), usize::MAX),
        };
        let context = Context {
            span,
            line: at,
            motion,
        };
        self.collider.step(robot, q, c.world(), t, &context);
    }

    /// A record of the engine's dry-run mode.
    fn record(&mut self, engine: &Engine, record: DryRunRecord) {
        let c = engine.controller();
        match record {
            DryRunRecord::MotionStarted {
                request,
                start,
                span,
                line,
                program,
                calls,
            } => {
                let (line, span, program, calls) = match self.relocate(&program, &calls) {
                    Some(place) => place,
                    None => (line, span, program, calls),
                };
                let index = self.report.motions.len();
                self.report.motions.push(MotionRecord {
                    line,
                    span,
                    kind: kind_name(&request.kind),
                    program,
                    calls,
                    clean: true,
                    margin: None,
                    manipulability: None,
                    slowdown: None,
                });
                self.motion_min_manipulability.push(None);
                self.current_motion = Some(index);
                let slow = slowdown(c.effective_robot(), &request, &start, &c.options().plan);
                self.report.motions[index].slowdown = slow.as_ref().map(|s| s.factor);
                if let Some(slow) = slow.filter(|s| s.factor >= SLOWDOWN_REPORTED) {
                    let help = match slow.limit {
                        "velocity" => {
                            "lower the SPEED of this motion, or move the path away from where the joint turns fast (near a singularity)"
                        }
                        _ => {
                            "lower the ACCEL of this motion: its ramps ask the joint for more than its acceleration limit, and the planner slows the whole motion to match"
                        }
                    };
                    let problem = self.motion_problem(
                        index,
                        "rpl::dryrun::slowed",
                        Severity::Warning,
                        format!(
                            "joint {} {} limit slows this motion {:.1} times: {:.3} s instead of {:.3} s at the programmed speed",
                            slow.joint,
                            slow.limit,
                            crate::numtext::Num(slow.factor),
                            crate::numtext::Num(slow.duration),
                            crate::numtext::Num(slow.programmed),
                        ),
                        help,
                        Some(c.time()),
                    );
                    self.report_problem(problem);
                }
            }
            DryRunRecord::MotionRefused {
                error,
                kind,
                start,
                config,
                placement,
            } => {
                self.report.refused_motions += 1;
                self.report.motions.push(MotionRecord {
                    line: error.line,
                    span: error.span,
                    kind: kind_name(&kind),
                    program: error.program.clone(),
                    calls: error.calls.clone(),
                    clean: false,
                    margin: None,
                    manipulability: None,
                    slowdown: None,
                });
                self.motion_min_manipulability.push(None);
                self.current_motion = None;
                let t = c.time();
                let mut problem = self.runtime_problem(&error, t);
                if let Some(explanation) =
                    explain_refusal(c.effective_robot(), &kind, &start, &config, &error.kind)
                {
                    problem.code = explanation.code.to_string();
                    problem.message = explanation.message;
                    problem.help = Some(explanation.help);
                }
                let after = match placement {
                    Placement::AtTarget => "the dry run goes on with the arm at the target",
                    Placement::Stayed => "the dry run goes on with the arm where it was",
                };
                problem.help = Some(match problem.help.take() {
                    Some(help) => format!("{help}\n{after}"),
                    None => after.to_string(),
                });
                self.report_problem(problem);
            }
            DryRunRecord::Advice(advice) => {
                let mut problem = self.runtime_problem(&advice.error, advice.t);
                problem.code = advice.code.into();
                problem.severity = Severity::Warning;
                self.report_problem(problem);
            }
            DryRunRecord::Collision { error, t } => {
                if let RuntimeErrorKind::Collision { object, .. } = &*error.kind
                    && self.collider.held_part_hits(object)
                {
                    // The held part's own test reports it, with the part's name.
                    return;
                }
                if let Some(index) = self.current_motion {
                    self.report.motions[index].clean = false;
                }
                let mut problem = self.runtime_problem(&error, t);
                problem.code = "rpl::dryrun::collision".into();
                if let RuntimeErrorKind::Collision {
                    object,
                    depth,
                    cell,
                } = &*error.kind
                {
                    // The cell is named so that an object the user never placed can be found.
                    problem.message = format!(
                        "the gripper hits {object} (cell {cell}) at t = {t:.3} s ({depth:.1} mm deep as it is detected; the dry run lets the motion go on)",
                        t = crate::numtext::Num(t),
                        depth = crate::numtext::Num(*depth)
                    );
                }
                self.report_problem(problem);
            }
        }
    }

    /// The budget ran out: where the program spins.
    fn no_end(&mut self, engine: &Engine) {
        let lines: BTreeSet<u32> = self.recent.iter().copied().collect();
        let c = engine.controller();
        let line = self
            .foreign_call_line(engine)
            .or_else(|| engine.current_line())
            .unwrap_or(0);
        let list: Vec<String> = lines.iter().map(u32::to_string).collect();
        let message = if lines.len() <= 1 {
            format!(
                "the program does not end: after {} steps ({:.1} s simulated) it still waits at line {line}",
                engine.steps(),
                crate::numtext::Num(c.time())
            )
        } else {
            format!(
                "the program does not end: after {} steps ({:.1} s simulated) it still loops over lines {}",
                engine.steps(),
                crate::numtext::Num(c.time()),
                list.join(", ")
            )
        };
        let span = self.statements.span_of(line);
        let problem = self.problem_at(
            engine,
            "rpl::dryrun::no_end",
            Severity::Error,
            message,
            "give the loop an exit the program reaches, or a WAIT a condition that comes true in this cell",
            span,
            line,
        );
        self.report_problem(problem);
        self.report.ending = Ending::Budget;
    }

    fn finish(&mut self, engine: &Engine, grips: Vec<GripFinding>) {
        let c = engine.controller();
        self.report.cycle_time = c.time();
        self.report.path_length = c.path_length();
        self.report.motion_count = self.report.motions.len() as u64 - self.report.refused_motions;
        self.report.steps = engine.steps();
        for finding in grips {
            let problem = match finding {
                GripFinding::CarriedNothing {
                    closed_line,
                    t,
                    released_line,
                } => self.simple(
                    "rpl::dryrun::grip_nothing",
                    Severity::Error,
                    format!(
                        "the jaws close on nothing here (t = {t:.3} s); the arm then carries nothing to line {released_line}, where they open again",
                        t = crate::numtext::Num(t,
                    )),
                    "nothing is between the jaws at this point: check the location of the part, or test HELD() before carrying it",
                    closed_line,
                    Some(t),
                ),
                GripFinding::ClosedOnNothing { closed_line, t } => self.simple(
                    "rpl::dryrun::grip_nothing",
                    Severity::Warning,
                    format!("the jaws close on nothing here (t = {t} s)", t = crate::numtext::Fixed(t, 3)),
                    "nothing is between the jaws at this point: check the location of the part",
                    closed_line,
                    Some(t),
                ),
                GripFinding::Dropped {
                    part,
                    height,
                    onto,
                    line,
                    t,
                } => self.simple(
                    "rpl::dryrun::part_dropped",
                    Severity::Error,
                    format!(
                        "{part} is let go {height:.1} mm above what is under it and falls onto {onto} (t = {t:.3} s)",
                        height = crate::numtext::Num(height),
                        t = crate::numtext::Num(t,
                    )),
                    "put the part down on its support before opening the jaws",
                    line,
                    Some(t),
                ),
            };
            self.report_problem(problem);
        }
        for episode in self.collider.episodes().to_vec() {
            let who = match episode.part {
                Part::Link(n) => format!("link {n} of the arm"),
                Part::Held => format!("the held part {}", episode.part_name),
            };
            if let Some(m) = self.report.motions.get_mut(episode.context.motion) {
                m.clean = false;
            }
            let (program, calls) = match self.report.motions.get(episode.context.motion) {
                Some(m) => (m.program.clone(), m.calls.clone()),
                None => (self.program_of(episode.context.line), Vec::new()),
            };
            let problem = Problem {
                code: match episode.part {
                    Part::Link(_) => "rpl::dryrun::link_collision".into(),
                    Part::Held => "rpl::dryrun::collision".into(),
                },
                severity: Severity::Error,
                message: format!(
                    "{who} hits {} (cell {}) at t = {:.3} s, {:.1} mm deep",
                    episode.object,
                    engine.controller().cell().origin,
                    crate::numtext::Num(episode.t),
                    crate::numtext::Num(episode.depth)),
                help: Some(
                    "move the location or add a via point so that the arm passes clear of it; link radii are the robot file's `radius`"
                        .into(),
                ),
                span: episode.context.span,
                line: episode.context.line,
                program,
                calls,
                t: Some(episode.t),
            };
            self.report_problem(problem);
        }
        // Cartesian motions passing near a singularity.
        for (index, motion) in self.report.motions.clone().iter().enumerate() {
            if !matches!(motion.kind, "line" | "arc") {
                continue;
            }
            if let Some((m, t)) = self.motion_min_manipulability[index]
                && m < NEAR_SINGULARITY
            {
                let problem = self.motion_problem(
                    index,
                    "rpl::dryrun::near_singular",
                    Severity::Warning,
                    format!(
                        "the path passes near a singularity at t = {t:.3} s (normalized manipulability {m:.2e}, below {NEAR_SINGULARITY:.0e})",
                        t = crate::numtext::Num(t,
                    )),
                    "joints turn fast near a singular pose: move the path away from it (stretched arm, aligned wrist axes)",
                    Some(t),
                );
                self.report_problem(problem);
            }
        }
        for (program, range, span) in self.statements.uncovered(&self.executed) {
            self.report.uncovered.push(range);
            self.report
                .problems
                .push(crate::dryrun::coverage::never_executed(
                    program, range, span,
                ));
        }
        self.note_repeats();
        // In the order they happened; coverage (no time) last, in line order.
        self.report.problems.sort_by(|a, b| {
            let ta = a.t.unwrap_or(f64::INFINITY);
            let tb = b.t.unwrap_or(f64::INFINITY);
            ta.total_cmp(&tb).then(a.line.cmp(&b.line))
        });
    }

    fn runtime_problem(&self, err: &RuntimeError, t: f64) -> Problem {
        let severity = match *err.kind {
            RuntimeErrorKind::NoInput => Severity::Warning,
            _ => Severity::Error,
        };
        let mut problem = Problem {
            code: err.code_str(),
            severity,
            message: err.message(),
            help: miette::Diagnostic::help(&*err.kind).map(|h| h.to_string()),
            span: err.span,
            line: err.line,
            program: err.program.clone(),
            calls: err.calls.clone(),
            t: Some(t),
        };
        if let Some((line, span, program, calls)) = self.relocate(&err.program, &err.calls) {
            problem.message = format!(
                "{} (in {} at {}:{})",
                problem.message,
                err.program,
                err.file_name().unwrap_or_default(),
                err.line
            );
            problem.line = line;
            problem.span = span;
            problem.program = program;
            problem.calls = calls;
        }
        problem
    }

    /// Whether `program` is one of the dry-run module's (always, when it is alone).
    fn is_primary(&self, program: &str) -> bool {
        self.primary.is_empty()
            || program.is_empty()
            || self.primary.contains(&program.to_ascii_lowercase())
    }

    /// While a program of another module runs: the line of the CALL in this module that led
    /// there (0 if none did, as for a task started on another module's program).
    fn foreign_call_line(&self, engine: &Engine) -> Option<u32> {
        if self.primary.is_empty() {
            return None;
        }
        let program = engine.current_program()?;
        if self.is_primary(&program) {
            return None;
        }
        let calls = engine.call_sites();
        Some(
            calls
                .iter()
                .rposition(|site| self.is_primary(&site.program))
                .map_or(0, |i| calls[i].line),
        )
    }

    /// The place in this module of something that happened in `program` of another module
    /// (reached through `calls`, outermost first): the CALL that led there, its span, its
    /// program and the calls before it. `None` for a program of this module.
    fn relocate(
        &self,
        program: &str,
        calls: &[crate::interp::CallSite],
    ) -> Option<(u32, Span, String, Vec<crate::interp::CallSite>)> {
        if self.is_primary(program) {
            return None;
        }
        Some(
            match calls
                .iter()
                .rposition(|site| self.is_primary(&site.program))
            {
                Some(i) => (
                    calls[i].line,
                    self.statements.span_of(calls[i].line),
                    calls[i].program.clone(),
                    calls[..i].to_vec(),
                ),
                None => (0, Span::at(0), program.to_string(), Vec::new()),
            },
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn problem_at(
        &self,
        engine: &Engine,
        code: &str,
        severity: Severity,
        message: String,
        help: &str,
        span: Span,
        line: u32,
    ) -> Problem {
        let stack = engine.call_stack();
        let program = stack.last().map(|(p, _)| p.clone()).unwrap_or_default();
        let calls = engine.call_sites();
        let (program, calls) = match self.relocate(&program, &calls) {
            Some((_, _, program, calls)) => (program, calls),
            None => (program, calls),
        };
        Problem {
            code: code.into(),
            severity,
            message,
            help: Some(help.into()),
            span,
            line,
            program,
            calls,
            t: Some(engine.controller().time()),
        }
    }

    fn motion_problem(
        &self,
        index: usize,
        code: &str,
        severity: Severity,
        message: String,
        help: &str,
        t: Option<f64>,
    ) -> Problem {
        let motion = &self.report.motions[index];
        Problem {
            code: code.into(),
            severity,
            message,
            help: Some(help.into()),
            span: motion.span,
            line: motion.line,
            program: motion.program.clone(),
            calls: motion.calls.clone(),
            t,
        }
    }

    fn simple(
        &self,
        code: &str,
        severity: Severity,
        message: String,
        help: &str,
        line: u32,
        t: Option<f64>,
    ) -> Problem {
        Problem {
            code: code.into(),
            severity,
            message,
            help: Some(help.into()),
            span: self.statements.span_of(line),
            line,
            program: self.program_of(line),
            calls: Vec::new(),
            t,
        }
    }

    /// The program whose statements include `line`.
    fn program_of(&self, line: u32) -> String {
        self.statements
            .programs
            .iter()
            .find(|(_, s)| s.iter().any(|s| s.line == line))
            .map_or_else(|| self.report.program.clone(), |(p, _)| p.clone())
    }
}

/// A motion kind's name in reports.
pub fn kind_name(kind: &MotionKind) -> &'static str {
    match kind {
        MotionKind::Joint { .. } | MotionKind::JointToPose { .. } => "joint",
        MotionKind::JointVia { .. } => "via",
        MotionKind::Line { .. } => "line",
        MotionKind::Arc { .. } => "arc",
    }
}
