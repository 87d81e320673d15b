//! Runtime errors: what stopped a program, where (the span of the responsible node), and the
//! chain of CALLs that led there. Rendered with miette like every other diagnostic.

use std::fmt;
use std::sync::Arc;

use miette::{Diagnostic, LabeledSpan, NamedSource, SourceCode};
use thiserror::Error;

use crate::ast::Span;
use crate::interp::error::ValueError;
use crate::numtext::Fixed;
use crate::sim::MotionError;

/// The help of a run's `rpl::runtime::step_budget`: the flags that raise the budget.
pub const STEP_BUDGET_HELP: &str = "check loops and WAIT conditions that can never end; if the program is just long, raise the budget: `rpl run --max-steps N`, `rpl test --max-steps N` or `max_steps = N` in the test's sidecar";

/// The help of `rpl::runtime::step_budget` for a statement typed at the monitor's prompt.
pub const IMMEDIATE_BUDGET_HELP: &str = "a statement typed at the prompt may take 2,000,000 steps; put long work in a program and EXECUTE it (a program stopped by its budget goes on with PROCEED)";

/// What went wrong at run time. Codes are stable: `rpl::runtime::...` for the interpreter's
/// own errors and the value layer's, `rpl::motion::...` for the planner's.
#[derive(Debug, Clone, PartialEq, Error, Diagnostic)]
#[non_exhaustive]
pub enum RuntimeErrorKind {
    /// An operator, function or array access failed (type mismatch, division by zero,
    /// undefined value, ...).
    #[error(transparent)]
    #[diagnostic(transparent)]
    Value(#[from] ValueError),

    /// A motion could not be planned (unreachable, joint limit, singular, illegal
    /// configuration change, ...).
    #[error(transparent)]
    #[diagnostic(transparent)]
    Motion(#[from] MotionError),

    /// The joint servo (`--servo pid`) did not settle at a motion's target in time.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Servo(#[from] crate::sim::ServoError),

    /// An I/O statement that cannot be carried out as written (see `crate::io`).
    #[error(transparent)]
    #[diagnostic(transparent)]
    Io(#[from] crate::io::IoError),

    /// `FAIL "message"`.
    #[error("{message}")]
    #[diagnostic(
        code(rpl::runtime::fail),
        help("the program reported this failure itself; REACTE can trap it")
    )]
    Fail {
        /// The message given to FAIL.
        message: String,
    },

    /// CALL of a program that is not loaded.
    #[error("undefined program {name}")]
    #[diagnostic(
        code(rpl::runtime::undefined_program),
        help("check the spelling, or load the module that defines it")
    )]
    UndefinedProgram {
        /// The name as written.
        name: String,
    },

    /// GOTO, IF ... THEN or GRASP to a step label the program does not have.
    #[error("program {program} has no step label {label}")]
    #[diagnostic(
        code(rpl::runtime::undefined_label),
        help("a label is an integer at the start of a line of the same program")
    )]
    UndefinedLabel {
        /// The program.
        program: String,
        /// The label.
        label: u32,
    },

    /// More arguments than the program has parameters.
    #[error("{program} takes {expected} argument(s), {found} given")]
    #[diagnostic(
        code(rpl::runtime::argument_count),
        help(
            "missing arguments are allowed (they are undefined in the callee); extra ones are not"
        )
    )]
    ArgumentCount {
        /// The program called.
        program: String,
        /// Its parameter count.
        expected: usize,
        /// Arguments given.
        found: usize,
    },

    /// A whole array was passed where a single value is expected, or the other way round.
    #[error("{name} is {what}")]
    #[diagnostic(
        code(rpl::runtime::array_mismatch),
        help("pass a whole array as a[] to an array parameter, and single values elsewhere")
    )]
    ArrayMismatch {
        /// The variable.
        name: String,
        /// "an array, not a single value" or "not an array".
        what: &'static str,
    },

    /// The call stack grew beyond the limit (runaway recursion).
    #[error("CALL depth limit {limit} exceeded")]
    #[diagnostic(
        code(rpl::runtime::recursion_depth),
        help(
            "a recursive program needs a condition that ends the recursion; a REACTE handler that fails again is called again inside itself"
        )
    )]
    RecursionDepth {
        /// The limit.
        limit: usize,
    },

    /// The step budget of the run is used up (a loop that does not end, or WAIT on a
    /// condition that never comes true).
    #[error("step budget of {budget} steps used up")]
    #[diagnostic(code(rpl::runtime::step_budget))]
    StepBudget {
        /// The budget.
        budget: u64,
        /// How to raise it where the budget came from ([`STEP_BUDGET_HELP`] for a run).
        #[help]
        help: &'static str,
    },

    /// SIGNAL on an input, or on a number that is no signal.
    #[error("signal {number} {reason}")]
    #[diagnostic(
        code(rpl::runtime::bad_signal),
        help(
            "SIGNAL switches outputs 1..999 and soft signals 2001..2999; inputs 1001..1999 come from the cell"
        )
    )]
    BadSignal {
        /// The signal number as given.
        number: i64,
        /// Why it cannot be switched.
        reason: &'static str,
    },

    /// GRASP closed the jaws below the minimum: nothing was caught, and no label was given.
    #[error(
        "GRASP caught nothing: the jaws closed to {} mm, less than {} mm",
        Fixed(*opening, 1),
        Fixed(*minimum, 1),
    )]
    #[diagnostic(
        code(rpl::runtime::grasp_failed),
        help("give GRASP a step label to go to when nothing is caught")
    )]
    GraspFailed {
        /// Final opening, mm.
        opening: f64,
        /// The minimum given to GRASP, mm.
        minimum: f64,
    },

    /// The gripper, or the part it holds, went deeper into an object than the collision depth
    /// (`cell::world::COLLISION_DEPTH`, 3 mm).
    #[error("collision with {object}: {} mm deep (cell {cell})", Fixed(*depth, 1))]
    #[diagnostic(
        code(rpl::runtime::collision),
        help(
            "the motion drove the gripper or the part it holds into {object}; approach it more slowly with a guarded motion (... UNTIL FORCE() > f), or move the location"
        )
    )]
    Collision {
        /// The object hit (a box, an obstacle, `table`, `floor`).
        object: String,
        /// Where the cell came from (`Cell::origin`: its file, or `tower, built in`), so that
        /// an object the user never placed can be found.
        cell: String,
        /// The penetration when the collision was detected, mm.
        depth: f64,
    },

    /// PROMPT found no input.
    #[error("PROMPT: no input")]
    #[diagnostic(
        code(rpl::runtime::no_input),
        help("give PROMPT an answer on standard input")
    )]
    NoInput,

    /// A PROMPT answer that is not a number where real variables take the numbers.
    #[error("the answer `{text}` is not a number")]
    #[diagnostic(
        code(rpl::runtime::bad_input),
        help(
            "PROMPT with real variables reads numbers separated by spaces or commas; read a string variable to take any text"
        )
    )]
    BadInput {
        /// The field that is not a number.
        text: String,
    },

    /// A statement RPL does not execute.
    #[error("{keyword} is not supported by RPL")]
    #[diagnostic(
        code(rpl::runtime::unsupported),
        help("remove the statement, or run the program on a V+ controller")
    )]
    Unsupported {
        /// The keyword.
        keyword: String,
    },

    /// The program was aborted from outside (the REPL's ABORT, the pendant).
    #[error("program aborted")]
    #[diagnostic(code(rpl::runtime::aborted), help("the arm was braked to a stop"))]
    Aborted,

    /// A value that must be a whole number, a positive count or a known selection is not.
    #[error("{what}")]
    #[diagnostic(code(rpl::runtime::bad_operand), help("{help}"))]
    BadOperand {
        /// What is wrong.
        what: String,
        /// What would be right.
        help: String,
    },

    /// A program that did not load (a syntax error in it) was called or started.
    #[error("program {name} is not executable: it has {errors} syntax error(s)")]
    #[diagnostic(
        code(rpl::runtime::not_executable),
        help("fix the program's syntax errors (rpl check lists them) and load the module again")
    )]
    NotExecutable {
        /// The program.
        name: String,
        /// How many syntax errors it has.
        errors: usize,
    },

    /// A task number outside the controller's tasks, or a task in the wrong state.
    #[error("task {task} {reason}")]
    #[diagnostic(code(rpl::runtime::task), help("{help}"))]
    Task {
        /// The task number.
        task: i64,
        /// What is wrong with it.
        reason: String,
        /// What would be right.
        help: String,
    },

    /// A task moved the robot, or changed its settings, without having it attached.
    #[error("the robot is not attached to this task (task {task}){owner}")]
    #[diagnostic(
        code(rpl::runtime::robot_not_attached),
        help(
            "V+: *Robot not attached to this program*. Task 0 attaches the robot when it starts; another task must ATTACH () it, after the task holding it has DETACHed it"
        )
    )]
    NotAttached {
        /// The task that tried.
        task: usize,
        /// ", it is attached to task n" when another task holds it.
        owner: String,
    },

    /// A motion with the robot's power off.
    #[error("robot power is off")]
    #[diagnostic(
        code(rpl::runtime::power_off),
        help(
            "V+: *Robot power off*. ENABLE POWER (the monitor, or a program) turns it on; an E-stop turns it off"
        )
    )]
    PowerOff,

    /// A motion before the robot was calibrated.
    #[error("the robot is not calibrated")]
    #[diagnostic(
        code(rpl::runtime::not_calibrated),
        help("V+: *Robot not calibrated*. CALIBRATE (the monitor, or a program) calibrates it")
    )]
    NotCalibrated,

    /// An emergency stop (scripted in the cell file, or ESTOP).
    #[error("emergency stop at {time} s")]
    #[diagnostic(
        code(rpl::runtime::estop),
        help(
            "V+: *External E-STOP*. Robot power went off; ENABLE POWER after the cause is cleared"
        )
    )]
    EStop {
        /// Simulated time of the stop, s.
        time: String,
    },
}

/// One CALL on the way to an error: the caller and the line of its CALL.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CallSite {
    /// The calling program.
    pub program: String,
    /// The 1-based source line of the CALL.
    pub line: u32,
}

/// A runtime error with its place: the span of the responsible node in the source, the
/// program it happened in and the calls that led there (innermost last).
#[derive(Debug, Clone)]
pub struct RuntimeError {
    /// What went wrong (boxed: errors travel through every `Result` of the interpreter).
    pub kind: Box<RuntimeErrorKind>,
    /// The responsible node.
    pub span: Span,
    /// The 1-based source line of `span`.
    pub line: u32,
    /// The program running when it happened.
    pub program: String,
    /// The calls that led there, outermost first.
    pub calls: Vec<CallSite>,
    /// The task the program ran in (0 unless several tasks run).
    pub task: usize,
    source: Option<Arc<NamedSource<String>>>,
}

impl RuntimeError {
    /// An error at `span` with no place yet (the engine adds it).
    pub fn new(kind: impl Into<RuntimeErrorKind>, span: Span) -> Self {
        RuntimeError {
            kind: Box::new(kind.into()),
            span,
            line: 0,
            program: String::new(),
            calls: Vec::new(),
            task: 0,
            source: None,
        }
    }

    /// The file of the module the error happened in, once located.
    pub fn file_name(&self) -> Option<String> {
        self.source.as_ref().map(|s| s.name().to_string())
    }

    /// Attaches the source text (for rendering) and the place.
    pub fn located(
        mut self,
        source: Arc<NamedSource<String>>,
        line: u32,
        program: &str,
        calls: Vec<CallSite>,
    ) -> Self {
        self.source = Some(source);
        self.line = line;
        self.program = program.to_string();
        self.calls = calls;
        self
    }

    /// The stable code, e.g. `rpl::runtime::fail`.
    pub fn code_str(&self) -> String {
        self.kind.code().map(|c| c.to_string()).unwrap_or_default()
    }

    /// The one-line message.
    pub fn message(&self) -> String {
        self.kind.to_string()
    }
}

impl fmt::Display for RuntimeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.kind, f)
    }
}

impl std::error::Error for RuntimeError {}

impl Diagnostic for RuntimeError {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.kind.code()
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        let mut text = self.kind.help().map(|h| h.to_string()).unwrap_or_default();
        if !self.program.is_empty() {
            if !text.is_empty() {
                text.push('\n');
            }
            text.push_str(&format!("in {} at line {}", self.program, self.line));
            if self.task != 0 {
                text.push_str(&format!(" (task {})", self.task));
            }
            for call in self.calls.iter().rev() {
                text.push_str(&format!(
                    "\ncalled from {} at line {}",
                    call.program, call.line
                ));
            }
        }
        (!text.is_empty()).then(|| Box::new(text) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        self.source.as_deref().map(|s| s as &dyn SourceCode)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        self.source.as_ref()?;
        let label = LabeledSpan::new_primary_with_span(Some(self.kind.to_string()), self.span);
        Some(Box::new(std::iter::once(label)))
    }
}

impl RuntimeErrorKind {
    /// The V+ error code of this error (V+ Language Reference Guide, Appendix B), which
    /// `ERROR()` returns and `$ERROR()` turns into V+'s message. RPL's own errors without a
    /// V+ counterpart take the nearest V+ code, listed here.
    pub fn vplus_code(&self) -> i32 {
        use crate::interp::error::ValueError as V;
        use crate::trajectory::PlanError as P;
        match self {
            RuntimeErrorKind::Value(value) => match value {
                V::TypeMismatch { .. } => -402,
                V::DivisionByZero { .. } => -409,
                V::UndefinedValue { .. } => -401,
                V::BadArgument { .. } | V::Arity { .. } | V::MachineState { .. } => -407,
                V::UnknownFunction { .. } => -462,
                V::BadIndex { .. } | V::SubscriptCount { .. } => -404,
                #[allow(unreachable_patterns)]
                _ => -402,
            },
            RuntimeErrorKind::Motion(MotionError::IllegalConfigurationChange { .. }) => -612,
            RuntimeErrorKind::Motion(MotionError::Plan(plan)) => match plan {
                P::JointLimit { .. } | P::PathJointLimit { .. } => -1002,
                P::Unreachable { .. } => -610,
                P::Singular { .. } => -618,
                P::ConfigurationChange { .. } => -612,
                _ => -613,
            },
            #[allow(unreachable_patterns)]
            RuntimeErrorKind::Motion(_) => -613,
            RuntimeErrorKind::Servo(_) => -1003,
            RuntimeErrorKind::Io(io) => io.vplus_code(),
            RuntimeErrorKind::Fail { .. } => -423,
            RuntimeErrorKind::UndefinedProgram { .. } => -406,
            RuntimeErrorKind::UndefinedLabel { .. } => -412,
            RuntimeErrorKind::ArgumentCount { .. } | RuntimeErrorKind::ArrayMismatch { .. } => -408,
            RuntimeErrorKind::RecursionDepth { .. } => -413,
            RuntimeErrorKind::StepBudget { .. } | RuntimeErrorKind::Aborted => -400,
            RuntimeErrorKind::BadSignal { .. } => -405,
            RuntimeErrorKind::GraspFailed { .. } => -423,
            RuntimeErrorKind::Collision { .. } => -901,
            RuntimeErrorKind::NoInput => -504,
            RuntimeErrorKind::BadInput { .. } => -456,
            RuntimeErrorKind::Unsupported { .. } => -452,
            RuntimeErrorKind::BadOperand { .. } => -407,
            RuntimeErrorKind::NotExecutable { .. } => -307,
            RuntimeErrorKind::Task { .. } => -311,
            RuntimeErrorKind::NotAttached { .. } => -601,
            RuntimeErrorKind::PowerOff => -604,
            RuntimeErrorKind::NotCalibrated => -605,
            RuntimeErrorKind::EStop { .. } => -608,
        }
    }

    /// Whether the error concerns the robot (`ERROR(task, 3)` names it).
    pub fn is_robot_error(&self) -> bool {
        matches!(
            self,
            RuntimeErrorKind::Motion(_)
                | RuntimeErrorKind::Servo(_)
                | RuntimeErrorKind::Collision { .. }
                | RuntimeErrorKind::NotAttached { .. }
                | RuntimeErrorKind::PowerOff
                | RuntimeErrorKind::NotCalibrated
                | RuntimeErrorKind::EStop { .. }
        )
    }
}
