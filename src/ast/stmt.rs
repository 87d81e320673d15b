//! Statements (spec section 3) and the blocks they form.

use super::{Comment, Expr, Name, Span, StepLabel};

/// One statement: one source line, or for a block (IF, WHILE, DO, FOR, CASE) the lines from the
/// opening line to its END/UNTIL.
#[derive(Debug, Clone, PartialEq)]
pub struct Stmt {
    /// The step label at the start of the (first) line, if any.
    pub label: Option<StepLabel>,
    /// What the statement does.
    pub kind: StmtKind,
    /// From the label (or the keyword) to the end of the statement; for a block, to the end of
    /// its closing line. Excludes the trailing comment.
    pub span: Span,
    /// The comment at the end of the (first) line, if any.
    pub comment: Option<Comment>,
}

/// A line that closes or divides a block (`ELSE`, `VALUE ...:`, `ANY`, `END`, `UNTIL c`): it can
/// carry its own label and comment.
#[derive(Debug, Clone, PartialEq)]
pub struct ClauseLine {
    /// The step label of the line.
    pub label: Option<StepLabel>,
    /// The keyword(s) and operands of the line.
    pub span: Span,
    /// The line's comment.
    pub comment: Option<Comment>,
}

/// The target of an assignment, `FOR`, `PROMPT`, `HERE`, `DECOMPOSE`.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// What is assigned.
    pub kind: TargetKind,
    /// Where the target is written.
    pub span: Span,
}

/// Forms of assignment target.
#[derive(Debug, Clone, PartialEq)]
pub enum TargetKind {
    /// A variable (`x`, `$s`, `loc`, `#p`).
    Variable(Name),
    /// An array element `a[i,j]`.
    Element {
        /// The array.
        array: Name,
        /// The indices, 1 to 3.
        indices: Vec<Expr>,
    },
    /// A whole array `a[]` (only `DECOMPOSE a[] = loc`).
    WholeArray(Name),
    /// A target that could not be parsed (reported).
    Error,
}

impl Target {
    /// The variable or array name assigned.
    pub fn name(&self) -> Option<&Name> {
        match &self.kind {
            TargetKind::Variable(name)
            | TargetKind::Element { array: name, .. }
            | TargetKind::WholeArray(name) => Some(name),
            TargetKind::Error => None,
        }
    }
}

/// Variable class of a declaration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DeclClass {
    /// `AUTO`: one per call.
    Auto,
    /// `LOCAL`: one per program, shared by its calls.
    Local,
    /// `GLOBAL`: one for the whole system.
    Global,
}

/// Optional type word of a declaration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DeclType {
    /// `REAL`
    Real,
    /// `LOC`
    Loc,
    /// `DOUBLE`
    Double,
}

/// One declared name, with its array sizes if any (`AUTO $q[50]`, `AUTO jts[]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Declarator {
    /// The declared name.
    pub name: Name,
    /// `None` for a scalar; `Some(dims)` for an array, each dimension possibly unsized (`a[]`).
    pub dims: Option<Vec<Option<Expr>>>,
    /// Where the declarator is written.
    pub span: Span,
}

/// A step label used as an operand (`GOTO 100`, `GRASP 12.7, 120`, `IF c THEN 100`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelRef {
    /// The label number.
    pub value: u32,
    /// Where it is written.
    pub span: Span,
}

/// Trailing modifier words of `SPEED`, `COARSE`, `FINE`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Modifier {
    /// `ALWAYS`: the setting stays until changed (else: next motion only).
    Always,
    /// `MMPS`: the speed is mm/s of the tool point.
    Mmps,
    /// `IPS`: the speed is inches/s of the tool point (V+).
    Ips,
    /// `MONITOR`: `SPEED n MONITOR` sets the monitor speed (V+).
    Monitor,
}

/// A motion statement (spec section 3, "Motion").
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// `MOVE loc`: joint-interpolated.
    Move { target: Expr },
    /// `MOVES loc`: straight line.
    Moves { target: Expr },
    /// `MOVEC via, loc`: circular arc through `via`.
    MoveC { via: Expr, target: Expr },
    /// `APPRO loc, d` (`straight` false) / `APPROS loc, d` (`straight` true).
    Appro {
        target: Expr,
        distance: Expr,
        straight: bool,
    },
    /// `DEPART d` / `DEPARTS d`.
    Depart { distance: Expr, straight: bool },
    /// `DRAW dx, dy, dz` (world axes, `tool` false) / `TDRAW` (tool axes); omitted offsets are 0.
    Draw {
        offsets: Vec<Option<Expr>>,
        tool: bool,
    },
    /// `DRIVE joint, change, speed`.
    Drive {
        joint: Expr,
        change: Expr,
        speed: Expr,
    },
    /// `READY`: the robot's ready pose.
    Ready,
}

/// Arm configuration requests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Config {
    /// `LEFTY`
    Lefty,
    /// `RIGHTY`
    Righty,
    /// `ABOVE`
    Above,
    /// `BELOW`
    Below,
    /// `FLIP`
    Flip,
    /// `NOFLIP`
    NoFlip,
}

/// Gripper statements without operands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GripperOp {
    /// `OPEN [w]`: open when the next motion starts.
    Open,
    /// `CLOSE [w]`: close when the next motion starts.
    Close,
    /// `OPENI [w]`: open now, after the current motion.
    OpenI,
    /// `CLOSEI [w]`: close now.
    CloseI,
    /// `RELAX`: both valves off at the next motion.
    Relax,
    /// `RELAXI`: both valves off now.
    RelaxI,
}

/// One `VALUE v1, v2: ...` arm of a `CASE`.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseArm {
    /// The values that select this arm.
    pub values: Vec<Expr>,
    /// The `VALUE ...:` line.
    pub line: ClauseLine,
    /// The statements of the arm.
    pub body: Vec<Stmt>,
}

/// The `ANY` arm of a `CASE`.
#[derive(Debug, Clone, PartialEq)]
pub struct AnyArm {
    /// The `ANY` line.
    pub line: ClauseLine,
    /// The statements of the arm.
    pub body: Vec<Stmt>,
}

/// The forms of statement.
#[derive(Debug, Clone, PartialEq)]
pub enum StmtKind {
    /// A line with no statement: blank, comment only, or label only.
    Empty,

    // ---- assignment and declarations ----
    /// `x = e`, `$s = e`, `loc = e`, `a[i] = e`; and `SET loc = e` (`set` true).
    Assign {
        target: Target,
        value: Expr,
        set: bool,
    },
    /// `POINT a = b`.
    Point { target: Target, value: Expr },
    /// `HERE loc` / `HERE #p`: store the current pose or joints.
    Here { target: Target },
    /// `DECOMPOSE arr[] = loc`.
    Decompose { target: Target, value: Expr },
    /// `AUTO|LOCAL|GLOBAL [REAL|LOC|DOUBLE] names`.
    Declare {
        class: DeclClass,
        ty: Option<DeclType>,
        names: Vec<Declarator>,
    },

    // ---- motion ----
    /// A motion statement with its optional guard `UNTIL cond`.
    Motion { motion: Motion, until: Option<Expr> },
    /// `BREAK`: wait for the motion to finish.
    Break,
    /// `DELAY s`.
    Delay { seconds: Expr },

    // ---- motion settings ----
    /// `SPEED n [, r] [MMPS|IPS|MONITOR] [ALWAYS]`.
    Speed {
        speed: Expr,
        rotation: Option<Expr>,
        modifiers: Vec<Modifier>,
    },
    /// `ACCEL [(profile)] a [, d]`; either may be omitted (`ACCEL , 50`) and keeps its value.
    Accel {
        /// `(profile)` (V+: 0 square-wave acceleration, 1..8 defined smooth profiles).
        profile: Option<Expr>,
        accel: Option<Expr>,
        decel: Option<Expr>,
    },
    /// `LEFTY`, `RIGHTY`, `ABOVE`, `BELOW`, `FLIP`, `NOFLIP`.
    Config(Config),
    /// `TOOL loc`.
    Tool { location: Expr },
    /// `BASE dx, dy, dz, rz` (any omitted) or `BASE loc` (one operand).
    Base { args: Vec<Option<Expr>> },
    /// `COARSE [tolerance] [ALWAYS]` (`fine` false) / `FINE [tolerance] [ALWAYS]`; the
    /// tolerance is a percentage of the robot's standard one (V+).
    Tolerance {
        fine: bool,
        tolerance: Option<Expr>,
        always: bool,
    },
    /// `CPON`, `CPOFF`, `NULL`, `NONULL` `[ALWAYS]` (V+): continuous path and servo nulling
    /// for the next motion, or with ALWAYS every one.
    MotionMode { mode: MotionMode, always: bool },

    // ---- gripper ----
    /// `OPEN [w]`, `CLOSE [w]`, `OPENI [w]`, `CLOSEI [w]`, `RELAX`, `RELAXI`.
    Gripper { op: GripperOp, width: Option<Expr> },
    /// `GRASP d [, label]`.
    Grasp {
        min_width: Expr,
        label: Option<LabelRef>,
    },

    // ---- I/O and reactions ----
    /// `SIGNAL n, -m, ...`.
    Signal { signals: Vec<Expr> },
    /// `WAIT cond`; a bare `WAIT` waits for the next system cycle (one control period).
    Wait { condition: Option<Expr> },
    /// `REACT sig, prog [, pri]` (`immediate` false) / `REACTI` (true).
    React {
        signal: Expr,
        program: Name,
        priority: Option<Expr>,
        immediate: bool,
    },
    /// `IGNORE sig`.
    Ignore { signal: Expr },
    /// `REACTE prog`: the error trap.
    ReactE { program: Name },
    /// `LOCK pri`.
    Lock { priority: Expr },

    // ---- control ----
    /// `IF c THEN ... [ELSE ...] END`.
    If {
        condition: Expr,
        then_body: Vec<Stmt>,
        /// The `ELSE` line and its statements.
        else_body: Option<(ClauseLine, Vec<Stmt>)>,
        end: ClauseLine,
    },
    /// `IF c THEN label` (VAL), or V+'s `IF c GOTO label` (`goto` true).
    IfGoto {
        condition: Expr,
        target: LabelRef,
        goto: bool,
    },
    /// `WHILE c DO ... END`.
    While {
        condition: Expr,
        body: Vec<Stmt>,
        end: ClauseLine,
    },
    /// `DO ... UNTIL c`.
    DoUntil {
        body: Vec<Stmt>,
        condition: Expr,
        until: ClauseLine,
    },
    /// `FOR i = a TO b [STEP s] ... END`.
    For {
        variable: Target,
        from: Expr,
        to: Expr,
        step: Option<Expr>,
        body: Vec<Stmt>,
        end: ClauseLine,
    },
    /// `CASE e OF VALUE v1, v2: ... ANY ... END`.
    Case {
        selector: Expr,
        /// Comment and blank lines between `CASE` and the first arm.
        leading: Vec<Stmt>,
        arms: Vec<CaseArm>,
        any: Option<AnyArm>,
        end: ClauseLine,
    },
    /// `GOTO label`.
    Goto { target: LabelRef },
    /// `CALL prog(args)`; an omitted argument (`a, , c`) is `None` (undefined in the callee).
    Call {
        program: Name,
        args: Vec<Option<Expr>>,
        /// Whether parentheses were written (`CALL p` versus `CALL p()`).
        parens: bool,
    },
    /// `CALLS $name(args)`: CALL of the program a string names (V+).
    Calls {
        /// The string expression naming the program.
        program: Expr,
        /// The arguments, as CALL's.
        args: Vec<Option<Expr>>,
    },
    /// `EXIT [n]` (`exit` true): leave the n-th enclosing FOR, WHILE or DO loop; `NEXT [n]`:
    /// go to its END (the loop test). `n` is a literal, 1 when omitted (V+).
    LoopJump { exit: bool, count: u32 },
    /// A statement about the controller and its tasks rather than the arm or the variables:
    /// timers, tasks and events, robot attachment, system switches and parameters.
    System(SystemStmt),
    /// A logical-unit I/O statement (FOPEN, READ, WRITE, ...).
    Io(super::IoStmt),
    /// `RETURN`.
    Return,
    /// `TYPE items`; an item may be empty (`TYPE`, `TYPE "a", , "b"`).
    Type { items: Vec<Option<Expr>> },
    /// `PROMPT ["text"], var, ...`: one string variable, or real variables that take the
    /// numbers of the answer in turn.
    Prompt {
        text: Option<Expr>,
        targets: Vec<Target>,
    },
    /// `PAUSE`.
    Pause,
    /// `HALT`.
    Halt,
    /// `STOP`.
    Stop,
    /// `FAIL "message"`.
    Fail { message: Option<Expr> },

    /// A V+ statement RPL recognises but does not execute (`ATTACH ()`, `DETACH`, `SELECT`,
    /// `ENABLE`, `EXECUTE` ...): kept with a warning so pasted V+ programs still load; the
    /// checker and interpreter decide whether to skip it.
    Unsupported {
        /// The statement keyword as written.
        keyword: Name,
        /// The rest of the line as written.
        text: String,
    },
    /// A line (or the opening line of a block) that could not be parsed; the error was
    /// reported. `body` keeps the statements of a broken block so they are not lost.
    Error { body: Vec<Stmt> },
}

/// What `CPON`, `CPOFF`, `NULL` and `NONULL` set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionMode {
    /// `CPON`: the motion may blend into the next (continuous path).
    CpOn,
    /// `CPOFF`: the motion ends at rest.
    CpOff,
    /// `NULL`: at rest, wait for the servos to settle (within FINE or COARSE).
    Null,
    /// `NONULL`: do not wait for them.
    NoNull,
}

impl MotionMode {
    /// The statement word.
    pub fn word(self) -> &'static str {
        match self {
            MotionMode::CpOn => "CPON",
            MotionMode::CpOff => "CPOFF",
            MotionMode::Null => "NULL",
            MotionMode::NoNull => "NONULL",
        }
    }
}

/// The V+ statements of [`StmtKind::System`] (V+ Language Reference Guide, under each name).
#[derive(Debug, Clone, PartialEq)]
pub enum SystemStmt {
    /// `TIMER n = value`.
    Timer { timer: Expr, value: Expr },
    /// `EXECUTE [/C] [task] program(args) [, cycles [, step]]`.
    Execute {
        /// `/C`: attach the robot only if it can be (task 0).
        conditional: bool,
        /// The task, task 0 when omitted.
        task: Option<Expr>,
        /// The program (V+ allows omitting it: the task's last program).
        program: Option<Name>,
        /// The arguments, passed by value.
        args: Vec<Option<Expr>>,
        /// How many cycles (1 when omitted, negative: for ever).
        cycles: Option<Expr>,
        /// The step to start at (the first cycle only).
        step: Option<Expr>,
    },
    /// `ABORT [task]`: stop the task's program after its current statement.
    Abort { task: Option<Expr> },
    /// `KILL [task]`: clear a stopped task's stack.
    Kill { task: Option<Expr> },
    /// `SET.EVENT [task]` (`set` true) / `CLEAR.EVENT [task]`: the task's event flag.
    Event { set: bool, task: Option<Expr> },
    /// `WAIT.EVENT [mask] [, timeout]`.
    WaitEvent {
        mask: Option<Expr>,
        timeout: Option<Expr>,
    },
    /// `RELEASE [task]`: let other tasks run now.
    Release { task: Option<Expr> },
    /// `ATTACH [(lun [, mode])] [$device]`: logical unit 0 (the default) is the robot.
    Attach {
        lun: Option<Expr>,
        mode: Option<Expr>,
        device: Option<Expr>,
    },
    /// `DETACH [(lun)]`.
    Detach { lun: Option<Expr> },
    /// `SELECT ROBOT = unit` (the device word as written).
    Select { device: Name, unit: Expr },
    /// `ENABLE switch, ...` (`on` true) / `DISABLE switch, ...`: each switch a name, or a
    /// name with an index.
    Enable { on: bool, switches: Vec<Expr> },
    /// `SWITCH name = value`.
    SetSwitch { switch: Expr, value: Expr },
    /// `PARAMETER name = value`.
    Parameter { parameter: Expr, value: Expr },
    /// `CALIBRATE [mode] [, status]`.
    Calibrate {
        mode: Option<Expr>,
        /// A real variable that receives 1 (success) or a V+ error code.
        status: Option<Target>,
    },
    /// `BRAKE`: stop the robot's motion now, from any task.
    Brake,
    /// `ESTOP`: the emergency stop.
    EStop,
}

impl Stmt {
    /// True for statements that begin a motion.
    pub fn is_motion(&self) -> bool {
        matches!(self.kind, StmtKind::Motion { .. })
    }
}
