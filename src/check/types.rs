//! Static types: what an expression certainly is, from prefixes (`$` string, `#` precision
//! point), literals, built-in result types, declarations (`AUTO REAL`, `AUTO LOC`, `GLOBAL`),
//! data sections and unambiguous use (`SET loc = ...`, `HERE loc`, `FOR i = ...`). A plain name
//! with no such evidence, or with conflicting evidence, has no static type and is never
//! reported: only certain mismatches are.

use super::{CheckDiagnostic, Context, HashMap, ParamSignature, walk_stmts};
use crate::ast::*;
use crate::parser::Builtin;

/// A static type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Ty {
    Real,
    Str,
    Trans,
    PPoint,
}

impl Ty {
    fn article(self) -> &'static str {
        match self {
            Ty::Real => "a real",
            Ty::Str => "a string",
            Ty::Trans => "a transformation",
            Ty::PPoint => "a precision point",
        }
    }
}

/// What a context requires.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Want {
    Real,
    Str,
    Trans,
    /// A transformation or a precision point (a motion target).
    Location,
    /// What a plain variable can hold: a real or a location.
    NotString,
}

/// Static types of plain names in one program: `None` after conflicting evidence.
type Env = HashMap<String, Option<Ty>>;

fn note(env: &mut Env, name: &Name, ty: Ty) {
    if name.sigil != Sigil::None {
        return;
    }
    // Looked up before inserting, so that a name already noted costs no key copy.
    match env.get_mut(&name.key) {
        Some(known) => {
            if *known != Some(ty) {
                *known = None;
            }
        }
        None => {
            env.insert(name.key.clone(), Some(ty));
        }
    }
}

pub(super) fn check(context: &Context<'_>, out: &mut Vec<CheckDiagnostic>) {
    let globals = data_types(context.module);
    for program in &context.programs {
        let env = program_env(program, &globals);
        let mut checker = Checker { env: &env, out };
        walk_stmts(&program.body, &mut |stmt| checker.stmt(context, stmt));
    }
}

/// The types of the data sections' plain names.
fn data_types(module: &Module) -> Env {
    let mut globals = Env::default();
    for item in &module.items {
        if let Item::Data(section) = item {
            let ty = match section.kind {
                DataKind::Locations => Ty::Trans,
                DataKind::Reals | DataKind::Doubles => Ty::Real,
                DataKind::Strings => continue,
            };
            for entry in &section.entries {
                note(&mut globals, &entry.name, ty);
            }
        }
    }
    globals
}

/// The certain static type of every plain name `program` uses ("a real", "a transformation"),
/// as the checks see it; names without one are left out.
pub(super) fn variable_types(module: &Module, program: &Program) -> Vec<(String, &'static str)> {
    let env = program_env(program, &data_types(module));
    let mut types: Vec<(String, &'static str)> = env
        .into_iter()
        .filter_map(|(name, ty)| ty.map(|ty| (name, ty.article())))
        .collect();
    types.sort();
    types
}

/// The types of plain names in `program`: globals, then declarations and unambiguous use, then
/// assignments of expressions whose type that already settles.
fn program_env(program: &Program, globals: &Env) -> Env {
    let mut env = globals.clone();
    walk_stmts(&program.body, &mut |stmt| match &stmt.kind {
        StmtKind::Declare {
            ty: Some(ty),
            names,
            ..
        } => {
            let ty = match ty {
                DeclType::Real | DeclType::Double => Ty::Real,
                DeclType::Loc => Ty::Trans,
            };
            for declarator in names {
                note(&mut env, &declarator.name, ty);
            }
        }
        StmtKind::Assign {
            target, set: true, ..
        }
        | StmtKind::Point { target, .. }
        | StmtKind::Here { target } => {
            if let Some(name) = target.name() {
                note(&mut env, name, Ty::Trans);
            }
        }
        StmtKind::For { variable, .. } => {
            if let Some(name) = variable.name() {
                note(&mut env, name, Ty::Real);
            }
        }
        StmtKind::Decompose { target, .. } => {
            if let Some(name) = target.name() {
                note(&mut env, name, Ty::Real);
            }
        }
        _ => {}
    });
    let settled = env.clone();
    walk_stmts(&program.body, &mut |stmt| {
        if let StmtKind::Assign {
            target,
            value,
            set: false,
        } = &stmt.kind
            && let Some(name) = target.name()
            && let Some(ty @ (Ty::Real | Ty::Trans)) = type_of(value, &settled)
        {
            note(&mut env, name, ty);
        }
    });
    env
}

fn name_type(name: &Name, env: &Env) -> Option<Ty> {
    match name.sigil {
        Sigil::String => Some(Ty::Str),
        Sigil::PrecisionPoint => Some(Ty::PPoint),
        Sigil::None => env.get(&name.key).copied().flatten(),
    }
}

/// The static type of an expression, when certain.
pub(super) fn type_of(expr: &Expr, env: &Env) -> Option<Ty> {
    match &expr.kind {
        ExprKind::Number(_) | ExprKind::Radix { .. } | ExprKind::Constant(_) => Some(Ty::Real),
        ExprKind::String(_) => Some(Ty::Str),
        ExprKind::Variable(name) | ExprKind::Element { array: name, .. } => name_type(name, env),
        ExprKind::WholeArray(_) | ExprKind::Error | ExprKind::Format(_) => None,
        ExprKind::Call { builtin, .. } => builtin.and_then(result_type),
        ExprKind::Shift { .. } => Some(Ty::Trans),
        ExprKind::Unary { .. } => Some(Ty::Real),
        ExprKind::Binary { op, lhs, rhs, .. } => match op {
            BinaryOp::Compose => Some(Ty::Trans),
            BinaryOp::Add => match (type_of(lhs, env), type_of(rhs, env)) {
                (Some(Ty::Str), Some(Ty::Str)) => Some(Ty::Str),
                (Some(Ty::Real), Some(Ty::Real)) => Some(Ty::Real),
                _ => None,
            },
            _ => Some(Ty::Real),
        },
        ExprKind::Paren(inner) => type_of(inner, env),
    }
}

fn result_type(builtin: Builtin) -> Option<Ty> {
    use Builtin::*;
    Some(match builtin {
        Here | Trans | Rpy | Rx | Ry | Rz | Null | Shift | Inverse | Frame => Ty::Trans,
        PPoint => Ty::PPoint,
        Encode | Chr | Mid | IntBStr | LngBStr | FltBStr | DblBStr | ErrorText | Time | Decode => {
            Ty::Str
        }
        _ => Ty::Real,
    })
}

/// What each argument of a built-in must be (`None`: anything).
fn argument_want(builtin: Builtin, index: usize) -> Option<Want> {
    use Builtin::*;
    match builtin {
        // A precision point has a Cartesian value through the forward kinematics, so the
        // component and distance functions take one; INVERSE and FRAME build frames and
        // need transformations.
        Inverse | Frame => Some(Want::Trans),
        Dx | Dy | Dz | Distance => Some(Want::Location),
        Len | Val => Some(Want::Str),
        Mid | IntB | LngB | FltB | DblB => Some(if index == 0 { Want::Str } else { Want::Real }),
        Decode => Some(if index < 2 { Want::Str } else { Want::Real }),
        Status => Some(Want::Str),
        Defined | Encode | Last | Switch | Parameter => None,
        _ => Some(Want::Real),
    }
}

struct Checker<'a> {
    env: &'a Env,
    out: &'a mut Vec<CheckDiagnostic>,
}

impl Checker<'_> {
    /// Checks that `expr` can be what `want` says, then checks inside it.
    fn require(&mut self, expr: &Expr, want: Want, what: &str) {
        self.inner(expr);
        let Some(found) = type_of(expr, self.env) else {
            return;
        };
        let expected = match (want, found) {
            (Want::Real, Ty::Real)
            | (Want::Str, Ty::Str)
            | (Want::Trans, Ty::Trans)
            | (Want::Location, Ty::Trans | Ty::PPoint)
            | (Want::NotString, Ty::Real | Ty::Trans | Ty::PPoint) => return,
            (Want::Trans, Ty::PPoint) => {
                self.out
                    .push(CheckDiagnostic::PrecisionPointAsTransformation {
                        span: expr.span,
                        help: format!(
                            "{what} needs a Cartesian pose: use a transformation (a name without \
                             `#`), e.g. one stored with HERE after moving to the point"
                        ),
                    });
                return;
            }
            (Want::Real, _) => "a real",
            (Want::Str, _) => "a string",
            (Want::Trans, _) => "a transformation",
            (Want::Location, _) => "a location",
            (Want::NotString, _) => "a real or a location",
        };
        let hint = match (want, found) {
            (Want::Real, Ty::Str) => "; VAL($s) reads a number from a string",
            (Want::Str, Ty::Real) => "; $ENCODE(x) writes a number as a string",
            _ => "",
        };
        self.out.push(CheckDiagnostic::TypeMismatch {
            expected,
            found: found.article(),
            span: expr.span,
            help: format!("{what} must be {expected}{hint}"),
        });
    }

    /// Checks the operands inside an expression.
    fn inner(&mut self, expr: &Expr) {
        match &expr.kind {
            ExprKind::Element { indices, .. } => {
                for index in indices {
                    self.require(index, Want::Real, "an array index");
                }
            }
            ExprKind::Call {
                builtin: Some(builtin),
                args,
                ..
            } => {
                for (index, arg) in args.iter().enumerate() {
                    match argument_want(*builtin, index) {
                        Some(want) => {
                            let what = format!("argument {} of {}", index + 1, builtin.name());
                            self.require(arg, want, &what);
                        }
                        None => self.inner(arg),
                    }
                }
            }
            ExprKind::Call { args, .. } => args.iter().for_each(|arg| self.inner(arg)),
            ExprKind::Shift { location, offsets } => {
                self.require(location, Want::Trans, "the location of SHIFT");
                for offset in offsets.iter().flatten() {
                    self.require(offset, Want::Real, "a SHIFT offset");
                }
            }
            ExprKind::Unary { op, operand, .. } => {
                let what = match op {
                    UnaryOp::Neg => "the operand of `-`",
                    UnaryOp::Not => "the operand of NOT",
                };
                self.require(operand, Want::Real, what);
            }
            ExprKind::Binary { op, lhs, rhs, .. } => self.binary(*op, lhs, rhs),
            ExprKind::Paren(inner) => self.inner(inner),
            _ => {}
        }
    }

    fn binary(&mut self, op: BinaryOp, lhs: &Expr, rhs: &Expr) {
        let what = format!("an operand of `{}`", op.symbol());
        match op {
            BinaryOp::Compose => {
                self.require(lhs, Want::Trans, "an operand of `:`");
                self.require(rhs, Want::Trans, "an operand of `:`");
            }
            // `+` adds reals or joins strings; comparisons compare two of a kind.
            BinaryOp::Add
            | BinaryOp::Eq
            | BinaryOp::Ne
            | BinaryOp::Lt
            | BinaryOp::Gt
            | BinaryOp::Le
            | BinaryOp::Ge => {
                self.inner(lhs);
                let left = type_of(lhs, self.env);
                match left {
                    Some(Ty::Str) => self.require(rhs, Want::Str, &what),
                    Some(Ty::Real) => self.require(rhs, Want::Real, &what),
                    _ => self.inner(rhs),
                }
            }
            _ => {
                self.require(lhs, Want::Real, &what);
                self.require(rhs, Want::Real, &what);
            }
        }
    }

    fn target(&mut self, target: &Target) {
        if let TargetKind::Element { indices, .. } = &target.kind {
            for index in indices {
                self.require(index, Want::Real, "an array index");
            }
        }
    }

    fn stmt(&mut self, context: &Context<'_>, stmt: &Stmt) {
        match &stmt.kind {
            StmtKind::Assign { target, value, set } => {
                self.target(target);
                let Some(name) = target.name() else {
                    return self.inner(value);
                };
                let want = match (name.sigil, set) {
                    (_, true) => Want::Location,
                    (Sigil::String, _) => Want::Str,
                    (Sigil::PrecisionPoint, _) => Want::Location,
                    (Sigil::None, _) => match name_type(name, self.env) {
                        Some(Ty::Real) => Want::Real,
                        // `loc = #p` may convert the joints through the kinematics: not
                        // certainly wrong.
                        Some(Ty::Trans) => Want::Location,
                        _ => Want::NotString,
                    },
                };
                self.require(
                    value,
                    want,
                    &format!("the value assigned to `{}`", name.text),
                );
            }
            StmtKind::Point { target, value } | StmtKind::Decompose { target, value } => {
                self.target(target);
                self.require(value, Want::Location, "the location");
            }
            StmtKind::Here { target } => self.target(target),
            StmtKind::Declare { names, .. } => {
                for dim in names
                    .iter()
                    .filter_map(|d| d.dims.as_ref())
                    .flatten()
                    .flatten()
                {
                    self.require(dim, Want::Real, "an array size");
                }
            }
            StmtKind::Motion { motion, until } => {
                self.motion(motion);
                if let Some(until) = until {
                    self.require(until, Want::Real, "the UNTIL condition");
                }
            }
            StmtKind::Delay { seconds } => self.require(seconds, Want::Real, "the DELAY time"),
            StmtKind::Speed {
                speed, rotation, ..
            } => {
                self.require(speed, Want::Real, "the speed");
                if let Some(rotation) = rotation {
                    self.require(rotation, Want::Real, "the rotation speed");
                }
            }
            StmtKind::Accel {
                profile,
                accel,
                decel,
            } => {
                if let Some(profile) = profile {
                    self.require(profile, Want::Real, "the ACCEL profile");
                }
                for value in accel.iter().chain(decel) {
                    self.require(value, Want::Real, "an ACCEL percentage");
                }
            }
            StmtKind::Tool { location } => self.require(location, Want::Trans, "TOOL"),
            StmtKind::Base { args } => match args.as_slice() {
                // One operand: a location (`BASE loc`) or the x offset (`BASE 100`).
                [Some(only)] => {
                    if type_of(only, self.env) == Some(Ty::PPoint) {
                        self.require(only, Want::Trans, "BASE");
                    } else {
                        self.inner(only);
                    }
                }
                _ => {
                    for arg in args.iter().flatten() {
                        self.require(arg, Want::Real, "a BASE offset");
                    }
                }
            },
            StmtKind::Gripper {
                width: Some(width), ..
            } => self.require(width, Want::Real, "the jaw opening"),
            StmtKind::Grasp { min_width, .. } => {
                self.require(min_width, Want::Real, "the GRASP width");
            }
            StmtKind::Signal { signals } => {
                for signal in signals {
                    self.require(signal, Want::Real, "a signal number");
                }
            }
            StmtKind::Wait {
                condition: Some(condition),
            } => self.require(condition, Want::Real, "the condition"),
            StmtKind::Tolerance {
                tolerance: Some(tolerance),
                ..
            } => self.require(tolerance, Want::Real, "the tolerance"),
            StmtKind::React {
                signal, priority, ..
            } => {
                self.require(signal, Want::Real, "the signal number");
                if let Some(priority) = priority {
                    self.require(priority, Want::Real, "the priority");
                }
            }
            StmtKind::Ignore { signal } => self.require(signal, Want::Real, "the signal number"),
            StmtKind::Lock { priority } => self.require(priority, Want::Real, "the priority"),
            StmtKind::If { condition, .. }
            | StmtKind::IfGoto { condition, .. }
            | StmtKind::While { condition, .. }
            | StmtKind::DoUntil { condition, .. } => {
                self.require(condition, Want::Real, "the condition");
            }
            StmtKind::For {
                variable,
                from,
                to,
                step,
                ..
            } => {
                self.target(variable);
                self.require(from, Want::Real, "the FOR start");
                self.require(to, Want::Real, "the FOR end");
                if let Some(step) = step {
                    self.require(step, Want::Real, "the FOR step");
                }
            }
            StmtKind::Case { selector, arms, .. } => {
                self.require(selector, Want::Real, "the CASE selector");
                for value in arms.iter().flat_map(|arm| &arm.values) {
                    self.require(value, Want::Real, "a CASE value");
                }
            }
            StmtKind::Call { program, args, .. } => {
                let params = context
                    .callees
                    .get(&program.key)
                    .map(|callee| callee.signature.params.as_slice())
                    .unwrap_or(&[]);
                for (index, arg) in args.iter().enumerate() {
                    let Some(arg) = arg else { continue };
                    match params.get(index) {
                        Some(param) => self.argument(arg, param, index, &program.text),
                        None => self.inner(arg),
                    }
                }
            }
            StmtKind::Type { items } => items.iter().flatten().for_each(|item| self.inner(item)),
            StmtKind::Calls { program, args } => {
                self.require(program, Want::Str, "the CALLS program name");
                args.iter().flatten().for_each(|arg| self.inner(arg));
            }
            StmtKind::System(crate::ast::SystemStmt::Timer { timer, value }) => {
                self.require(timer, Want::Real, "the timer number");
                self.require(value, Want::Real, "the timer value");
            }
            StmtKind::Prompt { text, targets } => {
                if let Some(text) = text {
                    self.require(text, Want::Str, "the PROMPT text");
                }
                for target in targets {
                    self.target(target);
                }
            }
            StmtKind::Fail {
                message: Some(message),
            } => self.require(message, Want::Str, "the FAIL message"),
            _ => {}
        }
    }

    fn argument(&mut self, arg: &Expr, param: &ParamSignature, index: usize, program: &str) {
        let what = format!("argument {} of `{program}`", index + 1);
        if param.array {
            return self.inner(arg);
        }
        let want = match param.sigil {
            Sigil::String => Want::Str,
            Sigil::PrecisionPoint => Want::Location,
            Sigil::None => Want::NotString,
        };
        self.require(arg, want, &what);
    }

    fn motion(&mut self, motion: &Motion) {
        match motion {
            Motion::Move { target } | Motion::Moves { target } => {
                self.require(target, Want::Location, "the motion target");
            }
            Motion::MoveC { via, target } => {
                self.require(via, Want::Location, "the MOVEC via point");
                self.require(target, Want::Location, "the motion target");
            }
            Motion::Appro {
                target, distance, ..
            } => {
                self.require(target, Want::Location, "the motion target");
                self.require(distance, Want::Real, "the approach distance");
            }
            Motion::Depart { distance, .. } => {
                self.require(distance, Want::Real, "the depart distance");
            }
            Motion::Draw { offsets, .. } => {
                for offset in offsets.iter().flatten() {
                    self.require(offset, Want::Real, "a DRAW offset");
                }
            }
            Motion::Drive {
                joint,
                change,
                speed,
            } => {
                self.require(joint, Want::Real, "the DRIVE joint");
                self.require(change, Want::Real, "the DRIVE change");
                self.require(speed, Want::Real, "the DRIVE speed");
            }
            Motion::Ready => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ty(source: &str, env: &Env) -> Option<Ty> {
        let (expr, errors) = crate::parser::parse_expression(source);
        assert!(errors.is_empty(), "{errors:?}");
        type_of(&expr.unwrap(), env)
    }

    #[test]
    fn types_come_from_literals_prefixes_builtins_and_declarations() {
        let mut env = Env::default();
        let name = |text: &str| Name::new(text, Span::default());
        note(&mut env, &name("spot"), Ty::Trans);
        note(&mut env, &name("both"), Ty::Real);
        note(&mut env, &name("both"), Ty::Trans);
        assert_eq!(ty("1 + 2", &env), Some(Ty::Real));
        assert_eq!(ty("\"a\" + $b", &env), Some(Ty::Str));
        assert_eq!(ty("#p", &env), Some(Ty::PPoint));
        assert_eq!(ty("spot", &env), Some(Ty::Trans));
        assert_eq!(ty("HERE:spot", &env), Some(Ty::Trans));
        assert_eq!(ty("$MID($s, 1, 2)", &env), Some(Ty::Str));
        assert_eq!(ty("#PPOINT(1, 2)", &env), Some(Ty::PPoint));
        assert_eq!(ty("LEN($s) > 2", &env), Some(Ty::Real));
        // No evidence, or conflicting evidence: unknown.
        assert_eq!(ty("other", &env), None);
        assert_eq!(ty("both", &env), None);
        assert_eq!(ty("spot + 1", &env), None);
    }
}
