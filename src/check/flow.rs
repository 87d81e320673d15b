//! Read before assignment: a forward "may be assigned" data-flow over the statement tree.
//!
//! Precision (what is and is not reported):
//! - `AUTO` variables (one per call, so nothing outside the program can assign them) are
//!   tracked along paths: a read is reported when no path from the program start to it assigns
//!   the variable. Conditions are not evaluated: both branches of an `IF`, zero or more loop
//!   iterations and every `CASE` arm count as possible, so a variable assigned on at least one
//!   path is never reported (no false alarms, some misses). At a loop head everything the
//!   body may assign counts as possibly assigned (an earlier iteration may have run it): one
//!   walk per loop instead of a fixpoint, so the cost stays linear however deep loops nest.
//! - `GOTO`, `IF ... THEN label` and `GRASP d, label` are followed: the state at a label is the
//!   union of the fall-through state and of every jump to it (iterated to a fixpoint), and code
//!   after an unconditional jump, `RETURN`, `HALT`, `STOP` or `FAIL` is reachable only by label.
//! - Parameters count as assigned. Global variables (undeclared names, V+'s default) and
//!   `LOCAL` ones (kept between calls) may be set by other programs, earlier calls or the
//!   monitor, so their reads are reported only when nothing can assign them at all: no
//!   statement of the module (of the program, for `LOCAL`), no data section and no
//!   [`super::External`] global.
//! - A variable passed by reference to `CALL` counts as assigned (the callee may set it); the
//!   argument of `DEFINED(x)` is not a read; an unsupported V+ statement may assign any name its
//!   text mentions. Array elements are tracked per array.
//! - Each variable is reported once per program, at its first offending read.
//!
//! Cost: the state is a bit set over the program's tracked (`AUTO`) variables, so a statement
//! costs its own size, and a branch, a join or a jump copies or merges the set a machine word
//! (64 variables) at a time; nothing is hashed per statement per variable. A loop head adds
//! what its body assigns (one walk of the body per enclosing loop: at most 64 levels).

use std::borrow::Cow;

use super::names::{label_target, stmt_labels};
use super::{CheckDiagnostic, Context, HashMap, HashSet, walk_stmts};
use crate::ast::*;
use crate::parser::Builtin;

/// A set of tracked variables, by index, a bit each.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Bits(Vec<u64>);

impl Bits {
    fn empty(size: usize) -> Self {
        Bits(vec![0; size.div_ceil(64)])
    }

    fn insert(&mut self, index: usize) {
        self.0[index / 64] |= 1 << (index % 64);
    }

    fn contains(&self, index: usize) -> bool {
        self.0[index / 64] & (1 << (index % 64)) != 0
    }

    /// Adds `other`'s members; whether any was new.
    fn union_with(&mut self, other: &Bits) -> bool {
        let mut grew = false;
        for (word, more) in self.0.iter_mut().zip(&other.0) {
            let joined = *word | more;
            grew |= joined != *word;
            *word = joined;
        }
        grew
    }
}

/// The tracked variables that may be assigned at a point; `None` where the point is
/// unreachable.
type State = Option<Bits>;

fn join(a: State, b: &State) -> State {
    match (a, b) {
        (None, b) => b.clone(),
        (a, None) => a,
        (Some(mut a), Some(b)) => {
            a.union_with(b);
            Some(a)
        }
    }
}

pub(super) fn check(context: &Context<'_>, out: &mut Vec<CheckDiagnostic>) {
    // Names are borrowed from the tree (only the few a V+ statement's text mentions, and the
    // external globals, are owned): the sets cost no copy per statement.
    let externals: Vec<String> = context
        .external
        .globals
        .iter()
        .map(|name| name.to_ascii_lowercase())
        .collect();
    let writes: Vec<HashSet<Cow<'_, str>>> = context
        .programs
        .iter()
        .map(|p| writes_in(&p.body))
        .collect();
    let mut assigned_anywhere: HashSet<&str> = externals.iter().map(String::as_str).collect();
    for item in &context.module.items {
        if let Item::Data(section) = item {
            assigned_anywhere.extend(section.entries.iter().map(|e| e.name.key.as_str()));
        }
    }
    for (program, writes) in context.programs.iter().zip(&writes) {
        assigned_anywhere.extend(writes.iter().map(|name| name.as_ref()));
        walk_stmts(&program.body, &mut |stmt| {
            if let StmtKind::Declare {
                class: DeclClass::Global,
                names,
                ..
            } = &stmt.kind
            {
                assigned_anywhere.extend(names.iter().map(|d| d.name.key.as_str()));
            }
        });
    }
    for (program, writes) in context.programs.iter().zip(&writes) {
        check_program(program, writes, &assigned_anywhere, out);
    }
}

/// Every name some statement of `program` may assign.
pub(super) fn program_writes(program: &Program) -> HashSet<String> {
    writes_in(&program.body)
        .into_iter()
        .map(Cow::into_owned)
        .collect()
}

/// Every name some statement of `stmts` (blocks included) may assign.
fn writes_in(stmts: &[Stmt]) -> HashSet<Cow<'_, str>> {
    let mut writes = HashSet::default();
    walk_stmts(stmts, &mut |stmt| {
        writes.extend(effects(&stmt.kind).writes);
        if let StmtKind::For { variable, .. } = &stmt.kind {
            writes.extend(variable.name().map(|name| Cow::from(name.key.as_str())));
        }
    });
    writes
}

fn check_program(
    program: &Program,
    own_writes: &HashSet<Cow<'_, str>>,
    assigned_anywhere: &HashSet<&str>,
    out: &mut Vec<CheckDiagnostic>,
) {
    let params: HashSet<String> = program.params.iter().map(|p| p.name.key.clone()).collect();
    let mut auto = HashSet::default();
    let mut local = HashSet::default();
    walk_stmts(&program.body, &mut |stmt| {
        if let StmtKind::Declare { class, names, .. } = &stmt.kind {
            let set = match class {
                DeclClass::Auto => &mut auto,
                DeclClass::Local => &mut local,
                DeclClass::Global => return,
            };
            set.extend(names.iter().map(|d| d.name.key.clone()));
        }
    });
    // Names no statement anywhere can assign: every read of them is reported.
    let unassignable = |key: &str| {
        if params.contains(key) || auto.contains(key) {
            false
        } else if local.contains(key) {
            !own_writes.contains(key)
        } else {
            !assigned_anywhere.contains(key)
        }
    };
    let mut tracked: Vec<&String> = auto.difference(&params).collect();
    tracked.sort();
    let tracked: HashMap<&str, usize> = tracked
        .into_iter()
        .enumerate()
        .map(|(index, key)| (key.as_str(), index))
        .collect();
    let start = Some(Bits::empty(tracked.len()));
    let mut flow = Flow {
        tracked: &tracked,
        unassignable: &unassignable,
        classes: HashMap::default(),
        label_in: HashMap::default(),
        changed: false,
        reported: HashSet::default(),
        out: Vec::new(),
        reads: Vec::new(),
    };
    // Grow the label states to a fixpoint (each pass only adds names). A pass that changes no
    // label state read every label in its final state, so its reports are the answer: code
    // without jumps takes one pass, code with forward jumps only two.
    loop {
        flow.changed = false;
        flow.reported.clear();
        flow.out.clear();
        flow.block(&program.body, start.clone());
        if !flow.changed {
            break;
        }
    }
    out.append(&mut flow.out);
}

struct Flow<'a> {
    /// The tracked variables and their bit in a [`State`].
    tracked: &'a HashMap<&'a str, usize>,
    unassignable: &'a dyn Fn(&str) -> bool,
    /// What each name read so far is, so a read costs one lookup.
    classes: HashMap<&'a str, Class>,
    label_in: HashMap<u32, Bits>,
    changed: bool,
    reported: HashSet<String>,
    out: Vec<CheckDiagnostic>,
    /// The names one expression reads (kept between reads, so they cost no allocation).
    reads: Vec<&'a Name>,
}

/// What a read of a name needs to be checked against.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Class {
    /// An AUTO variable: its bit in the state.
    Tracked(usize),
    /// Nothing can assign it: every read is reported.
    Unassignable,
    /// Something may assign it: never reported.
    Free,
}

impl<'a> Flow<'a> {
    fn block(&mut self, stmts: &'a [Stmt], mut state: State) -> State {
        for stmt in stmts {
            state = self.stmt(stmt, state);
        }
        state
    }

    fn jump(&mut self, label: u32, state: &State) {
        let Some(state) = state else { return };
        match self.label_in.get_mut(&label) {
            Some(entry) => self.changed |= entry.union_with(state),
            None => {
                self.label_in.insert(label, state.clone());
                self.changed = true;
            }
        }
    }

    /// Adds the tracked ones of `names` to `state`.
    fn assign<'n>(&self, state: &mut State, names: impl IntoIterator<Item = &'n str>) {
        if let Some(bits) = state {
            for name in names {
                if let Some(&index) = self.tracked.get(name) {
                    bits.insert(index);
                }
            }
        }
    }

    fn arrive(&mut self, label: Option<StepLabel>, state: State) -> State {
        match label.and_then(|label| self.label_in.get(&label.value)) {
            Some(jumped) => join(state, &Some(jumped.clone())),
            None => state,
        }
    }

    fn class(&mut self, key: &'a str) -> Class {
        if let Some(&class) = self.classes.get(key) {
            return class;
        }
        let class = match self.tracked.get(key) {
            Some(&index) => Class::Tracked(index),
            None if (self.unassignable)(key) => Class::Unassignable,
            None => Class::Free,
        };
        self.classes.insert(key, class);
        class
    }

    fn read(&mut self, expr: &'a Expr, state: &State) {
        let Some(assigned) = state else { return };
        let mut reads = std::mem::take(&mut self.reads);
        reads.clear();
        collect_reads(expr, &mut reads);
        for &name in &reads {
            let (unassigned, report) = match self.class(&name.key) {
                Class::Tracked(index) => (!assigned.contains(index), !assigned.contains(index)),
                Class::Unassignable => (false, true),
                Class::Free => (false, false),
            };
            if report && self.reported.insert(name.key.clone()) {
                let help = if unassigned {
                    format!(
                        "assign `{0}` on every path before this line, or test it first with \
                         DEFINED({0})",
                        name.key
                    )
                } else {
                    format!(
                        "nothing in this module assigns `{}`: assign it, define it in a data \
                         section, or load the module that does",
                        name.key
                    )
                };
                self.out.push(CheckDiagnostic::ReadBeforeAssignment {
                    name: name.text.clone(),
                    span: name.span,
                    help,
                });
            }
        }
        self.reads = reads;
    }

    /// The state at the head of a loop entered with `entry`: what may be assigned on entry,
    /// plus everything the body may assign (an earlier iteration may have run it), plus what
    /// jumps to labels inside the body bring. An over-approximation of the fixpoint, computed
    /// in one walk, so nested loops cost no more than straight code.
    fn loop_head(&self, entry: State, body: &[Stmt]) -> State {
        let mut head = entry;
        head.as_ref()?;
        walk_stmts(body, &mut |stmt| {
            let effects = effects(&stmt.kind);
            self.assign(&mut head, effects.writes.iter().map(|name| name.as_ref()));
            if let StmtKind::For { variable, .. } = &stmt.kind {
                self.assign(&mut head, variable.name().map(|name| name.key.as_str()));
            }
        });
        let mut head = head?;
        for label in stmt_labels(body) {
            if let Some(jumped) = self.label_in.get(&label.value) {
                head.union_with(jumped);
            }
        }
        Some(head)
    }

    fn stmt(&mut self, stmt: &'a Stmt, state: State) -> State {
        let state = self.arrive(stmt.label, state);
        match &stmt.kind {
            StmtKind::If {
                condition,
                then_body,
                else_body,
                end,
            } => {
                self.read(condition, &state);
                let after_then = self.block(then_body, state.clone());
                let after_else = match else_body {
                    Some((line, body)) => {
                        let at_else = self.arrive(line.label, None);
                        let start = join(state, &at_else);
                        self.block(body, start)
                    }
                    None => state,
                };
                self.arrive(end.label, join(after_then, &after_else))
            }
            StmtKind::While {
                condition,
                body,
                end,
            } => {
                // The condition is first evaluated on entry, before any iteration: a name
                // not assigned there fails every run that reaches the loop.
                self.read(condition, &state);
                let head = self.loop_head(state, body);
                let end_state = self.block(body, head.clone());
                let end_state = self.arrive(end.label, end_state);
                join(head, &end_state)
            }
            StmtKind::DoUntil {
                body,
                condition,
                until,
            } => {
                let head = self.loop_head(state, body);
                let end_state = self.block(body, head);
                let end_state = self.arrive(until.label, end_state);
                self.read(condition, &end_state);
                end_state
            }
            StmtKind::For {
                variable,
                from,
                to,
                step,
                body,
                end,
            } => {
                self.target_indices(variable, &state);
                self.read(from, &state);
                self.read(to, &state);
                if let Some(step) = step {
                    self.read(step, &state);
                }
                let mut state = state;
                self.assign(&mut state, variable.name().map(|name| name.key.as_str()));
                let head = self.loop_head(state, body);
                let end_state = self.block(body, head.clone());
                let end_state = self.arrive(end.label, end_state);
                join(head, &end_state)
            }
            StmtKind::Case {
                selector,
                leading,
                arms,
                any,
                end,
            } => {
                self.read(selector, &state);
                let start = self.block(leading, state.clone());
                let mut after: State = if any.is_some() { None } else { start.clone() };
                for arm in arms {
                    let arm_start = self.arrive(arm.line.label, start.clone());
                    for value in &arm.values {
                        self.read(value, &arm_start);
                    }
                    let arm_end = self.block(&arm.body, arm_start);
                    after = join(after, &arm_end);
                }
                if let Some(any) = any {
                    let any_start = self.arrive(any.line.label, start);
                    let any_end = self.block(&any.body, any_start);
                    after = join(after, &any_end);
                }
                self.arrive(end.label, after)
            }
            StmtKind::Error { .. } => state,
            kind => {
                let effects = effects(kind);
                for expr in &effects.reads {
                    self.read(expr, &state);
                }
                if let Some(label) = label_target(stmt) {
                    self.jump(label.value, &state);
                }
                let ends = matches!(
                    kind,
                    StmtKind::Goto { .. }
                        | StmtKind::Return
                        | StmtKind::Halt
                        | StmtKind::Stop
                        | StmtKind::Fail { .. }
                );
                if ends {
                    return None;
                }
                let mut state = state;
                self.assign(&mut state, effects.writes.iter().map(|name| name.as_ref()));
                state
            }
        }
    }

    fn target_indices(&mut self, target: &'a Target, state: &State) {
        if let TargetKind::Element { indices, .. } = &target.kind {
            for index in indices {
                self.read(index, state);
            }
        }
    }
}

/// The variable reads inside an expression: every variable and element, except the argument
/// of `DEFINED` and `LAST`, which test a name (whose element indices are still read).
fn collect_reads<'a>(expr: &'a Expr, reads: &mut Vec<&'a Name>) {
    match &expr.kind {
        ExprKind::Variable(name) | ExprKind::WholeArray(name) => reads.push(name),
        ExprKind::Element { array, indices } => {
            reads.push(array);
            indices.iter().for_each(|index| collect_reads(index, reads));
        }
        ExprKind::Call {
            builtin: Some(Builtin::Defined | Builtin::Last | Builtin::Switch | Builtin::Parameter),
            args,
            ..
        } => {
            for arg in args {
                if let ExprKind::Element { indices, .. } = &arg.kind {
                    indices.iter().for_each(|index| collect_reads(index, reads));
                } else if !arg.is_reference() {
                    collect_reads(arg, reads);
                }
            }
        }
        // One level at a time, so that a DEFINED inside is handled by the arm above.
        _ => direct_children(expr)
            .into_iter()
            .for_each(|child| collect_reads(child, reads)),
    }
}

fn direct_children(expr: &Expr) -> Vec<&Expr> {
    match &expr.kind {
        ExprKind::Call { args, .. } => args.iter().collect(),
        ExprKind::Shift { location, offsets } => std::iter::once(location.as_ref())
            .chain(offsets.iter().flatten())
            .collect(),
        ExprKind::Unary { operand, .. } => vec![operand],
        ExprKind::Binary { lhs, rhs, .. } => vec![lhs, rhs],
        ExprKind::Paren(inner) => vec![inner],
        _ => Vec::new(),
    }
}

fn indices(target: &Target) -> Vec<&Expr> {
    match &target.kind {
        TargetKind::Element { indices, .. } => indices.iter().collect(),
        _ => Vec::new(),
    }
}

/// What a one-line statement reads (expressions evaluated, in order) and assigns.
struct Effects<'a> {
    reads: Vec<&'a Expr>,
    writes: Vec<Cow<'a, str>>,
}

fn effects(kind: &StmtKind) -> Effects<'_> {
    let mut reads: Vec<&Expr> = Vec::new();
    let mut writes: Vec<Cow<'_, str>> = Vec::new();
    match kind {
        StmtKind::Assign {
            target: t, value, ..
        }
        | StmtKind::Point { target: t, value }
        | StmtKind::Decompose { target: t, value } => {
            reads.extend(indices(t));
            reads.push(value);
            writes.extend(t.name().map(|name| Cow::from(name.key.as_str())));
        }
        StmtKind::Here { target: t } => {
            reads.extend(indices(t));
            writes.extend(t.name().map(|name| Cow::from(name.key.as_str())));
        }
        StmtKind::Prompt { text, targets } => {
            reads.extend(text);
            for t in targets {
                reads.extend(indices(t));
                writes.extend(t.name().map(|name| Cow::from(name.key.as_str())));
            }
        }
        StmtKind::Declare { names, .. } => {
            reads.extend(
                names
                    .iter()
                    .filter_map(|d| d.dims.as_ref())
                    .flatten()
                    .flatten(),
            );
        }
        StmtKind::Motion { motion, until } => {
            match motion {
                Motion::Move { target } | Motion::Moves { target } => reads.push(target),
                Motion::MoveC { via, target } => reads.extend([via, target]),
                Motion::Appro {
                    target, distance, ..
                } => reads.extend([target, distance]),
                Motion::Depart { distance, .. } => reads.push(distance),
                Motion::Draw { offsets, .. } => reads.extend(offsets.iter().flatten()),
                Motion::Drive {
                    joint,
                    change,
                    speed,
                } => reads.extend([joint, change, speed]),
                Motion::Ready => {}
            }
            reads.extend(until);
        }
        StmtKind::Delay { seconds } => reads.push(seconds),
        StmtKind::Speed {
            speed, rotation, ..
        } => {
            reads.push(speed);
            reads.extend(rotation);
        }
        StmtKind::Accel {
            profile,
            accel,
            decel,
        } => reads.extend(profile.iter().chain(accel).chain(decel)),
        StmtKind::Tool { location } => reads.push(location),
        StmtKind::Base { args } => reads.extend(args.iter().flatten()),
        StmtKind::Gripper { width, .. } => reads.extend(width),
        StmtKind::Grasp { min_width, .. } => reads.push(min_width),
        StmtKind::Signal { signals } => reads.extend(signals),
        StmtKind::Wait { condition } => reads.extend(condition),
        StmtKind::IfGoto { condition, .. } => reads.push(condition),
        StmtKind::React {
            signal, priority, ..
        } => {
            reads.push(signal);
            reads.extend(priority);
        }
        StmtKind::Ignore { signal } => reads.push(signal),
        StmtKind::Tolerance {
            tolerance: Some(tolerance),
            ..
        } => reads.push(tolerance),
        StmtKind::Lock { priority } => reads.push(priority),
        StmtKind::Call { args, .. } => {
            for arg in args.iter().flatten() {
                match &arg.kind {
                    // Passed by reference: the callee may assign it.
                    ExprKind::Variable(name) | ExprKind::WholeArray(name) => {
                        writes.push(Cow::from(name.key.as_str()));
                    }
                    ExprKind::Element { array, indices } => {
                        reads.extend(indices);
                        writes.push(Cow::from(array.key.as_str()));
                    }
                    _ => reads.push(arg),
                }
            }
        }
        StmtKind::Calls { program, args } => {
            reads.push(program);
            for arg in args.iter().flatten() {
                match &arg.kind {
                    ExprKind::Variable(name) | ExprKind::WholeArray(name) => {
                        writes.push(Cow::from(name.key.as_str()));
                    }
                    ExprKind::Element { array, indices } => {
                        reads.extend(indices);
                        writes.push(Cow::from(array.key.as_str()));
                    }
                    _ => reads.push(arg),
                }
            }
        }
        StmtKind::System(system) => system_effects(system, &mut reads, &mut writes),
        StmtKind::Io(io) => io_effects(io, &mut reads, &mut writes),
        StmtKind::Type { items } => reads.extend(items.iter().flatten()),
        StmtKind::Fail { message } => reads.extend(message),
        StmtKind::Unsupported { text, .. } => {
            // Not executed by RPL, but in V+ it may assign (`READ (lun) x`): any name it
            // mentions counts as assigned.
            writes.extend(
                text.split(|c: char| !(c.is_ascii_alphanumeric() || "._$#".contains(c)))
                    .filter(|word| !word.is_empty())
                    .map(|word| Cow::from(word.to_ascii_lowercase())),
            );
        }
        _ => {}
    }
    Effects { reads, writes }
}

/// What a system statement reads and assigns. Switch and parameter names are names, not
/// reads (their indices are read).
fn system_effects<'a>(
    system: &'a crate::ast::SystemStmt,
    reads: &mut Vec<&'a Expr>,
    writes: &mut Vec<Cow<'a, str>>,
) {
    crate::ast::system_operands(system, &mut |operand| {
        operand_effects(operand, reads, writes)
    });
}

/// What an I/O statement reads and assigns: READ assigns its variables (and a TCP server's
/// handle variable, the record operand), FCMND its reply.
fn io_effects<'a>(io: &'a IoStmt, reads: &mut Vec<&'a Expr>, writes: &mut Vec<Cow<'a, str>>) {
    crate::ast::io_operands(io, &mut |operand| operand_effects(operand, reads, writes));
}

/// What one operand of a V+ or I/O statement reads and assigns.
fn operand_effects<'a>(
    operand: crate::ast::Operand<'a>,
    reads: &mut Vec<&'a Expr>,
    writes: &mut Vec<Cow<'a, str>>,
) {
    use crate::ast::Operand;
    match operand {
        Operand::Read(expr) => reads.push(expr),
        Operand::Assigned(target) => {
            reads.extend(indices(target));
            writes.extend(target.name().map(|name| Cow::from(name.key.as_str())));
        }
        Operand::AssignedIfVariable(expr) => match &expr.kind {
            ExprKind::Variable(name) => writes.push(Cow::from(name.key.as_str())),
            ExprKind::Element { array, indices } => {
                reads.extend(indices);
                writes.push(Cow::from(array.key.as_str()));
            }
            _ => reads.push(expr),
        },
        Operand::SwitchName(name) => {
            if let ExprKind::Element { indices, .. } = &name.kind {
                reads.extend(indices);
            }
        }
        // A program is not a variable.
        Operand::Program(..) => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A state of 130 tracked variables (three words) holding `members`.
    fn set(members: &[usize]) -> State {
        let mut bits = Bits::empty(130);
        for &index in members {
            bits.insert(index);
        }
        Some(bits)
    }

    #[test]
    fn join_is_union_and_unreachable_is_its_identity() {
        assert_eq!(join(None, &set(&[1])), set(&[1]));
        assert_eq!(join(set(&[1]), &None), set(&[1]));
        assert_eq!(join(set(&[1, 64]), &set(&[129])), set(&[1, 64, 129]));
        assert_eq!(join(None, &None), None);
        let mut bits = set(&[0, 127]).unwrap();
        assert!(!bits.union_with(&set(&[127]).unwrap()), "nothing new");
        assert!(bits.union_with(&set(&[128]).unwrap()));
        assert!(bits.contains(128) && bits.contains(0) && !bits.contains(63));
    }

    #[test]
    fn defined_hides_its_argument_but_not_the_indices() {
        let (expr, errors) =
            crate::parser::parse_expression("DEFINED(a) + DEFINED(b[i]) + c + d[j]");
        assert!(errors.is_empty(), "{errors:?}");
        let mut reads = Vec::new();
        collect_reads(expr.as_ref().unwrap(), &mut reads);
        let keys: Vec<&str> = reads.iter().map(|name| name.key.as_str()).collect();
        assert_eq!(keys, ["i", "c", "d", "j"]);
    }
}
