//! Printing of the V+ statements that name the controller and its tasks
//! ([`crate::ast::SystemStmt`]), CALLS, EXIT and NEXT.

use super::expr::{expr, name, optional_list};
use super::stmt::{keyword_then, optional, target};
use crate::ast::*;

/// `CALLS program(args)`.
pub(super) fn calls(program: &Expr, args: &[Option<Expr>]) -> String {
    if args.is_empty() {
        format!("CALLS {}", expr(program))
    } else {
        format!("CALLS {}({})", expr(program), optional_list(args))
    }
}

/// `EXIT [n]`, `NEXT [n]`.
pub(super) fn loop_jump(exit: bool, count: u32) -> String {
    let word = if exit { "EXIT" } else { "NEXT" };
    if count == 1 {
        word.to_string()
    } else {
        format!("{word} {count}")
    }
}

/// One system statement.
pub(super) fn system(stmt: &SystemStmt) -> String {
    use SystemStmt as S;
    match stmt {
        S::Timer { timer, value } => format!("TIMER {} = {}", expr(timer), expr(value)),
        S::Execute {
            conditional,
            task,
            program,
            args,
            cycles,
            step,
        } => {
            let mut text = "EXECUTE".to_string();
            if *conditional {
                text.push_str(" /C");
            }
            if let Some(task) = task {
                text.push(' ');
                text.push_str(&expr(task));
            }
            if let Some(program) = program {
                text.push_str(&format!(" {}({})", name(program), optional_list(args)));
            }
            let options = [cycles.clone(), step.clone()];
            let used = options
                .iter()
                .rposition(Option::is_some)
                .map_or(0, |i| i + 1);
            if used > 0 {
                text.push_str(&format!(", {}", optional_list(&options[..used])));
            }
            text
        }
        S::Abort { task } => optional("ABORT", task),
        S::Kill { task } => optional("KILL", task),
        S::Release { task } => optional("RELEASE", task),
        S::Event { set, task } => optional(if *set { "SET.EVENT" } else { "CLEAR.EVENT" }, task),
        S::WaitEvent { mask, timeout } => {
            let items = [mask.clone(), timeout.clone()];
            let used = items.iter().rposition(Option::is_some).map_or(0, |i| i + 1);
            keyword_then("WAIT.EVENT", optional_list(&items[..used]))
        }
        S::Attach { lun, mode, device } => {
            let units = [lun.clone(), mode.clone()];
            let used = units.iter().rposition(Option::is_some).map_or(0, |i| i + 1);
            let mut text = format!("ATTACH ({})", optional_list(&units[..used]));
            if let Some(device) = device {
                text.push(' ');
                text.push_str(&expr(device));
            }
            text
        }
        // `DETACH (1)` reads its operand as the parenthesised expression `(1)`, which prints
        // its own parentheses.
        S::Detach { lun } => match lun {
            Some(lun) => format!("DETACH {}", expr(lun)),
            None => "DETACH ()".to_string(),
        },
        S::Select { device, unit } => {
            format!(
                "SELECT {} = {}",
                device.text.to_ascii_uppercase(),
                expr(unit)
            )
        }
        S::Enable { on, switches } => {
            let names: Vec<String> = switches.iter().map(switch_name).collect();
            format!(
                "{} {}",
                if *on { "ENABLE" } else { "DISABLE" },
                names.join(", ")
            )
        }
        S::SetSwitch { switch, value } => {
            format!("SWITCH {} = {}", switch_name(switch), expr(value))
        }
        S::Parameter { parameter, value } => {
            format!("PARAMETER {} = {}", switch_name(parameter), expr(value))
        }
        S::Calibrate { mode, status } => {
            let mut text = optional("CALIBRATE", mode);
            if let Some(status) = status {
                if mode.is_none() {
                    text.push_str(" ,");
                } else {
                    text.push(',');
                }
                text.push(' ');
                text.push_str(&target(status));
            }
            text
        }
        S::Brake => "BRAKE".to_string(),
        S::EStop => "ESTOP".to_string(),
    }
}

/// A switch or parameter name in upper case, as V+ prints system names.
fn switch_name(switch: &Expr) -> String {
    match &switch.kind {
        ExprKind::Variable(name) => name.text.to_ascii_uppercase(),
        ExprKind::Element { array, indices } => format!(
            "{}[{}]",
            array.text.to_ascii_uppercase(),
            indices.iter().map(expr).collect::<Vec<_>>().join(", ")
        ),
        _ => expr(switch),
    }
}
