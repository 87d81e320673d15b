//! Printing of the logical-unit I/O statements ([`crate::ast::IoStmt`]).

use super::expr::{expr, optional_list};
use super::stmt::target;
use crate::ast::*;

/// `WORD (unit operands)`, the trailing omitted operands dropped.
fn unit(word: &str, operands: &[Option<Expr>]) -> String {
    let used = operands
        .iter()
        .rposition(Option::is_some)
        .map_or(0, |i| i + 1);
    format!("{word} ({})", optional_list(&operands[..used]))
}

fn then(mut head: String, rest: String) -> String {
    if !rest.is_empty() {
        head.push(' ');
        head.push_str(&rest);
    }
    head
}

/// One I/O statement.
pub(super) fn io(stmt: &IoStmt) -> String {
    match stmt {
        IoStmt::Open {
            lun,
            mode,
            attributes,
        } => then(
            unit("FOPEN", &[Some(lun.clone()), mode.clone()]),
            optional_list(attributes),
        ),
        IoStmt::OpenFile {
            access,
            lun,
            record_length,
            mode,
            spec,
        } => then(
            unit(
                access.keyword(),
                &[Some(lun.clone()), record_length.clone(), mode.clone()],
            ),
            expr(spec),
        ),
        IoStmt::Close { lun } => unit("FCLOSE", &[Some(lun.clone())]),
        IoStmt::Empty { lun } => unit("FEMPTY", &[Some(lun.clone())]),
        IoStmt::Seek { lun, record } => unit("FSEEK", &[Some(lun.clone()), Some(record.clone())]),
        IoStmt::Command {
            lun,
            code,
            out,
            reply,
        } => {
            let head = unit("FCMND", &[Some(lun.clone()), Some(code.clone())]);
            match (out, reply) {
                (None, None) => head,
                (Some(out), None) => format!("{head} {}", expr(out)),
                (out, Some(reply)) => format!(
                    "{head} {}, {}",
                    out.as_ref().map(expr).unwrap_or_default(),
                    target(reply)
                )
                .replace(") , ", "), "),
            }
        }
        IoStmt::Delete { lun, object } => then(unit("FDELETE", &[Some(lun.clone())]), expr(object)),
        IoStmt::Read {
            lun,
            record,
            mode,
            targets,
        } => then(
            unit("READ", &[Some(lun.clone()), record.clone(), mode.clone()]),
            targets.iter().map(target).collect::<Vec<_>>().join(", "),
        ),
        IoStmt::Write {
            lun,
            record,
            mode,
            items,
            no_wait,
        } => {
            let mut list = optional_list(items);
            if *no_wait {
                if list.is_empty() {
                    list.push_str("/N");
                } else {
                    list.push_str(", /N");
                }
            }
            then(
                unit("WRITE", &[Some(lun.clone()), record.clone(), mode.clone()]),
                list,
            )
        }
    }
}
