//! `rpl check`'s dry run: a program executed by the real engine, controller and planner in its
//! cell, with every problem recorded at the source line responsible instead of the run stopping
//! at the first (the notes' step 5, section 3.6.5: test the program in a simulator of the robot
//! and its workspace before it goes to the real robot).
//!
//! [`run`] is the entry point (the command line's `rpl check` and the language server call it):
//! a parsed module, the robot, the cell and [`Options`] in, a [`ProgramReport`] out. It puts the
//! engine in dry-run mode (`interp::dry_run`): a motion the planner refuses is recorded and the
//! arm put at its target where that target is reachable, a collision of the gripper is recorded
//! and the motion goes on; every other runtime error is recorded and the program goes on after
//! the failing statement (as the monitor's PROCEED), except FAIL, which ends it. Each control
//! period the dry run itself tests the arm's links (`links.rs`, capsules along the link frames)
//! and the held part against the cell (`collide.rs`), and measures the joint-limit margins and
//! the manipulability (`metrics.rs`); `gripper.rs` follows the jaws and the parts; `motions.rs`
//! explains refused motions (by how much a target is out of reach, which configurations reach
//! it) and finds motions slowed by joint limits; `coverage.rs` lists the lines never executed.
//!
//! [`perturb`] repeats the dry run with the tool and base frames perturbed; [`configs`] with
//! each configuration set.
//!
//! **Architecture Invariant:** the dry run simulates nothing itself: every motion, wait, grip
//! and sensor reading is the engine's and the controller's, and a dry run of a program that
//! runs clean gives the same motions, times and tool path as `rpl run`.

pub mod collide;
pub mod configs;
pub mod coverage;
mod driver;
pub mod gripper;
pub mod links;
pub mod metrics;
pub mod motions;
pub mod perturb;

use crate::ast::Span;
use crate::interp::CallSite;
use crate::kinematics::ConfigRequest;

pub use driver::run;

/// How bad a problem is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    /// The program would not do its job on the real robot (or would damage something).
    Error,
    /// Worth a look: the program works, but not as written (slowed motions, lines never run).
    Warning,
}

impl Severity {
    /// `error` or `warning`.
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// One problem found, at the source node responsible.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Stable code: `rpl::dryrun::*` for what the dry run finds, `rpl::runtime::*` for a
    /// runtime error on the path taken.
    pub code: String,
    /// Error or warning.
    pub severity: Severity,
    /// One line: what happened, with the numbers.
    pub message: String,
    /// What to do about it.
    pub help: Option<String>,
    /// The responsible node (byte offsets in the module's source).
    pub span: Span,
    /// Its 1-based line.
    pub line: u32,
    /// The program it happened in.
    pub program: String,
    /// The calls that led there, outermost first.
    pub calls: Vec<CallSite>,
    /// Simulated time, s, when it happened (`None` for what has no time, such as coverage).
    pub t: Option<f64>,
}

/// How the dry run of a program ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Ending {
    /// The program ended (the end of the program, RETURN, STOP, HALT).
    Finished,
    /// FAIL, or an error the dry run cannot go on from (recursion depth, no program).
    Failed {
        /// The error's code.
        code: String,
    },
    /// The step or simulated-time budget ran out.
    Budget,
}

/// The smallest distance of a joint to one of its limits along the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointMargin {
    /// The joint, from 1.
    pub joint: usize,
    /// Distance to the nearer limit, deg or mm (negative: outside).
    pub margin: f64,
    /// The joint's value there.
    pub value: f64,
    /// The motion statement's line (or the waiting statement's).
    pub line: u32,
    /// Simulated time, s.
    pub t: f64,
}

/// The smallest manipulability along the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManipulabilityMin {
    /// The normalized manipulability (`kinematics::normalized_manipulability`, dimensionless).
    pub value: f64,
    /// The motion statement's line.
    pub line: u32,
    /// Simulated time, s.
    pub t: f64,
}

/// One motion of the dry run (a statement executed once; a loop gives several).
#[derive(Debug, Clone, PartialEq)]
pub struct MotionRecord {
    /// The motion statement's line.
    pub line: u32,
    /// Its span.
    pub span: Span,
    /// `joint`, `line`, `arc`, ...
    pub kind: &'static str,
    /// The program it is in.
    pub program: String,
    /// The calls that led there, outermost first.
    pub calls: Vec<CallSite>,
    /// Whether it ran without a problem of its own (refused, collision, joint limit, ...).
    pub clean: bool,
    /// Its smallest joint-limit margin.
    pub margin: Option<JointMargin>,
    /// Its smallest manipulability.
    pub manipulability: Option<f64>,
    /// For a straight line or arc: how many times longer than at its programmed speed the
    /// joints' limits made it (1 when they did not slow it).
    pub slowdown: Option<f64>,
}

/// A range of source lines, inclusive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LineRange {
    /// The first line.
    pub first: u32,
    /// The last line.
    pub last: u32,
}

/// What the dry run of one program found.
#[derive(Debug, Clone, PartialEq)]
pub struct ProgramReport {
    /// The program run.
    pub program: String,
    /// How it ended.
    pub ending: Ending,
    /// Every problem, in the order found.
    pub problems: Vec<Problem>,
    /// Simulated time from the start to the end, s.
    pub cycle_time: f64,
    /// Motions that ran, as `rpl run` counts them (refused ones are in `refused_motions`).
    pub motion_count: u64,
    /// Motions the planner refused (the dry run put the arm at their target, or left it).
    pub refused_motions: u64,
    /// Length of the tool point's path, mm.
    pub path_length: f64,
    /// The smallest joint-limit margin along the path.
    pub joint_margin: Option<JointMargin>,
    /// The smallest manipulability along the path.
    pub manipulability: Option<ManipulabilityMin>,
    /// Source lines of statements never executed.
    pub uncovered: Vec<LineRange>,
    /// Each motion executed, in order.
    pub motions: Vec<MotionRecord>,
    /// Steps the engine took.
    pub steps: u64,
    /// Lines of the other modules' programs the dry run executed, by module name (the other
    /// files of `rpl check a.v2 b.v2` count them in their own coverage).
    pub other_lines: std::collections::BTreeMap<String, std::collections::BTreeSet<u32>>,
}

impl ProgramReport {
    /// Problems that are errors.
    pub fn errors(&self) -> usize {
        self.problems
            .iter()
            .filter(|p| p.severity == Severity::Error)
            .count()
    }

    /// Problems that are warnings.
    pub fn warnings(&self) -> usize {
        self.problems.len() - self.errors()
    }
}

/// Settings of a dry run.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The program to run (default: the first in the module).
    pub program: Option<String>,
    /// Steps the engine may take (statements and control periods) before the program is
    /// reported as not ending (default [`DEFAULT_STEP_BUDGET`]).
    pub step_budget: u64,
    /// Simulated time the program may take, s (default [`DEFAULT_TIME_BUDGET`]).
    pub time_budget: f64,
    /// The control period, s (default 0.004).
    pub dt: f64,
    /// The configuration to use for joint moves to poses where the program sets none.
    pub config: Option<ConfigRequest>,
    /// Answers for PROMPT, in order (then PROMPT finds no input: a warning).
    pub prompt_answers: Vec<String>,
    /// The other modules of the program memory (`rpl check a.v2 b.v2`), loaded after the one
    /// dry-run, as the monitor's LOAD loads them: their programs and data are shared. What
    /// happens inside their programs is reported at the CALL in the dry-run module that led
    /// there.
    pub other_modules: Vec<std::sync::Arc<OtherModule>>,
    /// The dry-run module's own syntax diagnostics. The module is loaded as `rpl run` loads it
    /// (V+'s LOAD): a program with an error in it is not executable (calling it is
    /// `rpl::runtime::not_executable`), a second definition of a program is not loaded.
    pub syntax_errors: Vec<crate::parser::SyntaxError>,
}

/// A module loaded beside the one dry-run.
#[derive(Debug, Clone, PartialEq)]
pub struct OtherModule {
    /// Its tree.
    pub module: crate::ast::Module,
    /// Its text.
    pub source: String,
    /// The name diagnostics use (its file).
    pub name: String,
    /// Its syntax diagnostics (a program with an error in it is loaded as not executable).
    pub diagnostics: Vec<crate::parser::SyntaxError>,
}

/// Default step budget: 5 million steps (about 5 hours of simulated waiting at 4 ms).
pub const DEFAULT_STEP_BUDGET: u64 = 5_000_000;

/// Default simulated-time budget: one hour.
pub const DEFAULT_TIME_BUDGET: f64 = 3600.0;

impl Default for Options {
    fn default() -> Self {
        Options {
            program: None,
            step_budget: DEFAULT_STEP_BUDGET,
            time_budget: DEFAULT_TIME_BUDGET,
            dt: 0.004,
            config: None,
            prompt_answers: Vec::new(),
            other_modules: Vec::new(),
            syntax_errors: Vec::new(),
        }
    }
}
