//! Names: calls of undefined programs, argument counts, step labels. (A program defined twice
//! is a syntax error, `rpl::syntax::duplicate_program`: such a module does not load.)

use super::{CheckDiagnostic, Context, HashMap, walk_stmts};
use crate::ast::{ClauseLine, LabelRef, Name, Program, Span, StepLabel, Stmt, StmtKind};

pub(super) fn check(context: &Context<'_>, out: &mut Vec<CheckDiagnostic>) {
    for program in &context.programs {
        labels(program, out);
        calls(context, program, out);
    }
}

/// Every step label of a program in source order, clause lines (`ELSE`, `END`, ...) included.
pub(super) fn program_labels(program: &Program) -> Vec<StepLabel> {
    stmt_labels(&program.body)
}

/// Every step label of `stmts` and their blocks in source order, clause lines included.
pub(super) fn stmt_labels(stmts: &[Stmt]) -> Vec<StepLabel> {
    let mut labels = Vec::new();
    walk_stmts(stmts, &mut |stmt| {
        labels.extend(stmt.label);
        labels.extend(clause_lines(stmt).into_iter().filter_map(|line| line.label));
    });
    labels.sort_by_key(|label| label.span.start);
    labels
}

fn clause_lines(stmt: &Stmt) -> Vec<&ClauseLine> {
    match &stmt.kind {
        StmtKind::If { else_body, end, .. } => {
            let mut lines: Vec<&ClauseLine> = else_body.iter().map(|(line, _)| line).collect();
            lines.push(end);
            lines
        }
        StmtKind::While { end, .. } | StmtKind::For { end, .. } => vec![end],
        StmtKind::DoUntil { until, .. } => vec![until],
        StmtKind::Case { arms, any, end, .. } => {
            let mut lines: Vec<&ClauseLine> = arms.iter().map(|arm| &arm.line).collect();
            lines.extend(any.iter().map(|any| &any.line));
            lines.push(end);
            lines
        }
        _ => Vec::new(),
    }
}

/// The label operand of a jumping statement.
pub(super) fn label_target(stmt: &Stmt) -> Option<LabelRef> {
    match &stmt.kind {
        StmtKind::Goto { target } | StmtKind::IfGoto { target, .. } => Some(*target),
        StmtKind::Grasp { label, .. } => *label,
        _ => None,
    }
}

fn labels(program: &Program, out: &mut Vec<CheckDiagnostic>) {
    let labels = program_labels(program);
    let mut first: HashMap<u32, Span> = HashMap::default();
    for label in &labels {
        match first.get(&label.value) {
            Some(first) => out.push(CheckDiagnostic::DuplicateLabel {
                label: label.value,
                program: program.name.text.clone(),
                span: label.span,
                first: *first,
            }),
            None => {
                first.insert(label.value, label.span);
            }
        }
    }
    let mut defined: Vec<u32> = first.keys().copied().collect();
    defined.sort_unstable();
    walk_stmts(&program.body, &mut |stmt| {
        let Some(target) = label_target(stmt) else {
            return;
        };
        if first.contains_key(&target.value) {
            return;
        }
        let help = if defined.is_empty() {
            format!(
                "`{}` has no step labels: write {} at the start of the line to jump to",
                program.name.text, target.value
            )
        } else {
            let list: Vec<String> = defined.iter().map(u32::to_string).collect();
            format!(
                "the labels of `{}` are {}",
                program.name.text,
                list.join(", ")
            )
        };
        out.push(CheckDiagnostic::MissingLabel {
            label: target.value,
            program: program.name.text.clone(),
            span: target.span,
            help,
        });
    });
}

/// A CALL or EXECUTE of `callee` with `given` arguments at `span`: the program must exist
/// and take at least that many parameters.
fn arguments(
    context: &Context<'_>,
    callee: &Name,
    given: usize,
    span: Span,
    out: &mut Vec<CheckDiagnostic>,
) {
    let Some(found) = resolve(context, callee, out) else {
        return;
    };
    let expected = found.signature.params.len();
    if given > expected {
        out.push(CheckDiagnostic::ArgumentCount {
            program: callee.text.clone(),
            expected,
            given,
            span,
            definition: found.header,
        });
    }
}

fn calls(context: &Context<'_>, program: &Program, out: &mut Vec<CheckDiagnostic>) {
    walk_stmts(&program.body, &mut |stmt| match &stmt.kind {
        StmtKind::Call {
            program: callee,
            args,
            ..
        } => arguments(context, callee, args.len(), stmt.span, out),
        StmtKind::React {
            program: callee, ..
        }
        | StmtKind::ReactE { program: callee } => {
            resolve(context, callee, out);
        }
        StmtKind::System(crate::ast::SystemStmt::Execute {
            program: Some(callee),
            args,
            ..
        }) => arguments(context, callee, args.len(), stmt.span, out),
        // CALLS "name": a constant names a program the module must have.
        StmtKind::Calls { program, .. } => {
            if let crate::ast::ExprKind::String(text) = &program.kind {
                resolve(context, &Name::new(text.trim(), program.span), out);
            }
        }
        _ => {}
    });
}

/// The program a name calls, or an `undefined_program` diagnostic with the nearest name.
fn resolve<'c>(
    context: &'c Context<'_>,
    callee: &Name,
    out: &mut Vec<CheckDiagnostic>,
) -> Option<&'c super::Callee> {
    if let Some(found) = context.callees.get(&callee.key) {
        return Some(found);
    }
    let mut known: Vec<&str> = context.callees.keys().map(String::as_str).collect();
    known.sort_unstable();
    let help = match crate::parser::nearest(&callee.key, known.iter().copied()) {
        Some(nearest) => format!("did you mean `{nearest}`?"),
        None => format!(
            "define `.PROGRAM {}()` in this module, or load the module that defines it",
            callee.key
        ),
    };
    out.push(CheckDiagnostic::UndefinedProgram {
        name: callee.text.clone(),
        span: callee.span,
        help,
    });
    None
}
