//! How a V+ system statement or an I/O statement uses each of its operands, listed once for
//! every pass that needs it (the static checks' reads and writes, the language server's
//! occurrences): a statement kind added to the language gets its operands here, not in each
//! pass.

use super::{Expr, ExprKind, IoStmt, Name, SystemStmt, Target};

/// One operand and what the statement does with it, in source order.
#[derive(Debug, Clone, Copy)]
pub enum Operand<'a> {
    /// An expression the statement evaluates.
    Read(&'a Expr),
    /// A variable or element the statement assigns (its indices are read).
    Assigned(&'a Target),
    /// An expression operand the statement assigns when it is a variable or an element (a TCP
    /// server READ's handle, ATTACH's unit with mode bit 4), and reads otherwise.
    AssignedIfVariable(&'a Expr),
    /// A switch or parameter name: not a variable; only an element's indices are read.
    SwitchName(&'a Expr),
    /// The program EXECUTE starts, with its argument count.
    Program(&'a Name, usize),
}

/// Calls `f` with each of `exprs` as read.
fn reads<'a>(exprs: impl Iterator<Item = &'a Expr>, f: &mut impl FnMut(Operand<'a>)) {
    exprs.for_each(|e| f(Operand::Read(e)));
}

/// Calls `f` with every operand of `system`, in source order.
pub fn system_operands<'a>(system: &'a SystemStmt, f: &mut impl FnMut(Operand<'a>)) {
    use Operand::{Read, SwitchName};
    use SystemStmt as S;
    match system {
        S::Timer { timer, value } => reads([timer, value].into_iter(), f),
        S::Execute {
            task,
            program,
            args,
            cycles,
            step,
            ..
        } => {
            reads(task.iter(), f);
            if let Some(program) = program {
                f(Operand::Program(program, args.len()));
            }
            reads(args.iter().flatten(), f);
            reads(cycles.iter().chain(step), f);
        }
        S::Abort { task } | S::Kill { task } | S::Release { task } | S::Event { task, .. } => {
            reads(task.iter(), f)
        }
        S::WaitEvent { mask, timeout } => reads(mask.iter().chain(timeout), f),
        S::Attach { lun, mode, device } => {
            if let Some(lun) = lun {
                // With mode bit 3 (mode 4) the controller assigns the unit to the variable: a
                // variable with a mode that may have that bit is assigned, not read.
                let may_allocate = match mode.as_ref().map(|m| &m.kind) {
                    Some(ExprKind::Number(x)) => (*x as i64) & 4 != 0,
                    Some(_) => true,
                    None => false,
                };
                f(if may_allocate {
                    Operand::AssignedIfVariable(lun)
                } else {
                    Read(lun)
                });
            }
            reads(mode.iter().chain(device), f);
        }
        S::Detach { lun } => reads(lun.iter(), f),
        S::Select { unit, .. } => f(Read(unit)),
        S::Enable { switches, .. } => switches.iter().for_each(|s| f(SwitchName(s))),
        S::SetSwitch {
            switch: name,
            value,
        }
        | S::Parameter {
            parameter: name,
            value,
        } => {
            f(SwitchName(name));
            f(Read(value));
        }
        S::Calibrate { mode, status } => {
            reads(mode.iter(), f);
            if let Some(status) = status {
                f(Operand::Assigned(status));
            }
        }
        S::Brake | S::EStop => {}
    }
}

/// Calls `f` with every operand of `io`, in source order: READ assigns its variables (and a
/// TCP server's handle variable, the record operand), FCMND its reply.
pub fn io_operands<'a>(io: &'a IoStmt, f: &mut impl FnMut(Operand<'a>)) {
    use Operand::Read;
    match io {
        IoStmt::Open {
            lun,
            mode,
            attributes,
        } => {
            f(Read(lun));
            reads(mode.iter().chain(attributes.iter().flatten()), f);
        }
        IoStmt::OpenFile {
            lun,
            record_length,
            mode,
            spec,
            ..
        } => {
            f(Read(lun));
            reads(record_length.iter().chain(mode), f);
            f(Read(spec));
        }
        IoStmt::Close { lun } | IoStmt::Empty { lun } => f(Read(lun)),
        IoStmt::Seek { lun, record: other } | IoStmt::Delete { lun, object: other } => {
            f(Read(lun));
            f(Read(other));
        }
        IoStmt::Command {
            lun,
            code,
            out,
            reply,
        } => {
            reads([lun, code].into_iter().chain(out), f);
            if let Some(reply) = reply {
                f(Operand::Assigned(reply));
            }
        }
        IoStmt::Read {
            lun,
            record,
            mode,
            targets,
        } => {
            f(Read(lun));
            if let Some(record) = record {
                f(Operand::AssignedIfVariable(record));
            }
            reads(mode.iter(), f);
            targets.iter().for_each(|t| f(Operand::Assigned(t)));
        }
        IoStmt::Write {
            lun,
            record,
            mode,
            items,
            ..
        } => {
            f(Read(lun));
            reads(record.iter().chain(mode).chain(items.iter().flatten()), f);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ast::StmtKind;

    /// The operands of one statement, each as `read x`, `assigned x`, ... with its text.
    fn operands(line: &str) -> Vec<String> {
        let (stmt, errors) = crate::parser::parse_statement_line(line);
        assert!(errors.is_empty(), "{line}: {errors:?}");
        let stmt = stmt.expect("a statement");
        let text = |span: crate::ast::Span| line[span.start..span.end].to_string();
        let mut out = Vec::new();
        let mut record = |operand: Operand<'_>| {
            out.push(match operand {
                Operand::Read(e) => format!("read {}", text(e.span)),
                Operand::Assigned(t) => format!("assigned {}", text(t.span)),
                Operand::AssignedIfVariable(e) => format!("assigned-if-variable {}", text(e.span)),
                Operand::SwitchName(e) => format!("switch {}", text(e.span)),
                Operand::Program(name, args) => format!("program {} ({args})", name.text),
            })
        };
        match &stmt.kind {
            StmtKind::System(system) => system_operands(system, &mut record),
            StmtKind::Io(io) => io_operands(io, &mut record),
            other => panic!("{line}: not a V+ or I/O statement: {other:?}"),
        }
        out
    }

    #[test]
    fn each_operand_is_listed_once_with_its_use_in_source_order() {
        // Mode 4 (bit 3) asks the controller for a unit number: the variable is assigned.
        assert_eq!(
            operands("ATTACH (lun, 4) \"TCP\""),
            ["assigned-if-variable lun", "read 4", "read \"TCP\""]
        );
        assert_eq!(
            operands("ATTACH (lun, 0) \"TCP\""),
            ["read lun", "read 0", "read \"TCP\""]
        );
        assert_eq!(
            operands("READ (lun, h) $a, b[i]"),
            [
                "read lun",
                "assigned-if-variable h",
                "assigned $a",
                "assigned b[i]"
            ]
        );
        assert_eq!(
            operands("EXECUTE 2 worker(a, , c), 5"),
            ["read 2", "program worker (3)", "read a", "read c", "read 5"]
        );
        assert_eq!(
            operands("PARAMETER HAND.TIME = t"),
            ["switch HAND.TIME", "read t"]
        );
        assert_eq!(
            operands("FCMND (lun, 6) \"new old\", $reply"),
            ["read lun", "read 6", "read \"new old\"", "assigned $reply"]
        );
    }
}
