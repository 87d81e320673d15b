//! Printing of program bodies: one statement per line, blocks indented by 4 spaces.

use super::Printer;
use super::expr::{expr, list, name, optional_list};
use crate::ast::*;

/// Spaces per block level.
pub const INDENT: usize = 4;

impl Printer<'_> {
    /// Prints statements at block depth `depth` (1 = a program body).
    pub(super) fn stmts(&mut self, stmts: &[Stmt], depth: usize) {
        for stmt in stmts {
            self.stmt(stmt, depth);
        }
    }

    /// One source line at `depth`: the label in the indentation (`100 TYPE`), the text, the
    /// comment after one space. A line with neither text nor comment is printed empty.
    pub(super) fn line(
        &mut self,
        depth: usize,
        label: Option<u32>,
        text: &str,
        comment: Option<&Comment>,
    ) {
        let width = depth * INDENT;
        let mut line = match label {
            // The label sits in the indentation, padded so the statement keeps its column;
            // a label too long for the indentation is followed by one space.
            Some(label) => {
                let label = label.to_string();
                if label.len() < width {
                    format!("{label:<width$}")
                } else {
                    format!("{label} ")
                }
            }
            None => " ".repeat(width),
        };
        line.push_str(text);
        let comment = comment.map(|comment| comment.text.as_str());
        match comment {
            // A comment line keeps the indentation of its block; it is no trailing comment.
            Some(comment) if line.trim().is_empty() => {
                self.out.push_str(&line);
                self.out.push_str(comment);
                self.out.push('\n');
            }
            _ => self.code_line(&line, comment),
        }
    }

    fn clause(&mut self, depth: usize, clause: &ClauseLine, text: &str) {
        self.line(
            depth,
            clause.label.map(|label| label.value),
            text,
            clause.comment.as_ref(),
        );
    }

    fn stmt(&mut self, stmt: &Stmt, depth: usize) {
        let label = stmt.label.map(|label| label.value);
        let comment = stmt.comment.as_ref();
        match &stmt.kind {
            StmtKind::If {
                condition,
                then_body,
                else_body,
                end,
            } => {
                self.line(
                    depth,
                    label,
                    &format!("IF {} THEN", expr(condition)),
                    comment,
                );
                self.stmts(then_body, depth + 1);
                if let Some((else_line, else_body)) = else_body {
                    self.clause(depth, else_line, "ELSE");
                    self.stmts(else_body, depth + 1);
                }
                self.clause(depth, end, "END");
            }
            StmtKind::While {
                condition,
                body,
                end,
            } => {
                self.line(
                    depth,
                    label,
                    &format!("WHILE {} DO", expr(condition)),
                    comment,
                );
                self.stmts(body, depth + 1);
                self.clause(depth, end, "END");
            }
            StmtKind::DoUntil {
                body,
                condition,
                until,
            } => {
                self.line(depth, label, "DO", comment);
                self.stmts(body, depth + 1);
                self.clause(depth, until, &format!("UNTIL {}", expr(condition)));
            }
            StmtKind::For {
                variable,
                from,
                to,
                step,
                body,
                end,
            } => {
                let mut head = format!("FOR {} = {} TO {}", target(variable), expr(from), expr(to));
                if let Some(step) = step {
                    head.push_str(&format!(" STEP {}", expr(step)));
                }
                self.line(depth, label, &head, comment);
                self.stmts(body, depth + 1);
                self.clause(depth, end, "END");
            }
            StmtKind::Case {
                selector,
                leading,
                arms,
                any,
                end,
            } => {
                self.line(
                    depth,
                    label,
                    &format!("CASE {} OF", expr(selector)),
                    comment,
                );
                self.stmts(leading, depth + 1);
                for arm in arms {
                    self.clause(
                        depth + 1,
                        &arm.line,
                        &format!("VALUE {}:", list(&arm.values)),
                    );
                    self.stmts(&arm.body, depth + 2);
                }
                if let Some(any) = any {
                    self.clause(depth + 1, &any.line, "ANY");
                    self.stmts(&any.body, depth + 2);
                }
                self.clause(depth, end, "END");
            }
            StmtKind::Error { body } => {
                // Only in modules with syntax errors, which are never formatted.
                self.line(depth, label, "?", comment);
                self.stmts(body, depth + 1);
            }
            simple => {
                let text = simple_stmt(simple);
                self.line(depth, label, &text, comment);
            }
        }
    }
}

/// An assignment target.
pub fn target(target: &Target) -> String {
    match &target.kind {
        TargetKind::Variable(variable) => name(variable).to_string(),
        TargetKind::Element { array, indices } => format!("{}[{}]", name(array), list(indices)),
        TargetKind::WholeArray(array) => format!("{}[]", name(array)),
        TargetKind::Error => "?".to_string(),
    }
}

/// `keyword`, then its operands after a space when there are any.
pub(super) fn keyword_then(keyword: &str, operands: String) -> String {
    if operands.is_empty() {
        keyword.to_string()
    } else {
        format!("{keyword} {operands}")
    }
}

/// `keyword` with its optional operand.
pub(super) fn optional(keyword: &str, operand: &Option<Expr>) -> String {
    keyword_then(keyword, operand.as_ref().map(expr).unwrap_or_default())
}

/// The text of a one-line statement (no label, no comment).
fn simple_stmt(kind: &StmtKind) -> String {
    match kind {
        StmtKind::Empty => String::new(),
        StmtKind::Assign {
            target: t,
            value,
            set,
        } => {
            let assignment = format!("{} = {}", target(t), expr(value));
            if *set {
                format!("SET {assignment}")
            } else {
                assignment
            }
        }
        StmtKind::Point { target: t, value } => format!("POINT {} = {}", target(t), expr(value)),
        StmtKind::Here { target: t } => format!("HERE {}", target(t)),
        StmtKind::Decompose { target: t, value } => {
            format!("DECOMPOSE {} = {}", target(t), expr(value))
        }
        StmtKind::Declare { class, ty, names } => {
            let mut text = match class {
                DeclClass::Auto => "AUTO",
                DeclClass::Local => "LOCAL",
                DeclClass::Global => "GLOBAL",
            }
            .to_string();
            if let Some(ty) = ty {
                text.push_str(match ty {
                    DeclType::Real => " REAL",
                    DeclType::Loc => " LOC",
                    DeclType::Double => " DOUBLE",
                });
            }
            let declarators: Vec<String> = names.iter().map(declarator).collect();
            format!("{text} {}", declarators.join(", "))
        }
        StmtKind::Motion { motion, until } => {
            let mut text = motion_text(motion);
            if let Some(until) = until {
                text.push_str(&format!(" UNTIL {}", expr(until)));
            }
            text
        }
        StmtKind::Break => "BREAK".to_string(),
        StmtKind::Delay { seconds } => format!("DELAY {}", expr(seconds)),
        StmtKind::Speed {
            speed,
            rotation,
            modifiers,
        } => {
            let mut text = format!("SPEED {}", expr(speed));
            if let Some(rotation) = rotation {
                text.push_str(&format!(", {}", expr(rotation)));
            }
            for modifier in modifiers {
                text.push_str(match modifier {
                    Modifier::Always => " ALWAYS",
                    Modifier::Mmps => " MMPS",
                    Modifier::Ips => " IPS",
                    Modifier::Monitor => " MONITOR",
                });
            }
            text
        }
        StmtKind::Accel {
            profile,
            accel,
            decel,
        } => {
            let mut operands = accel.as_ref().map(expr).unwrap_or_default();
            if let Some(decel) = decel {
                operands = format!("{operands}, {}", expr(decel));
            }
            match profile {
                // The profile is an expression inside the parentheses: `(2)` is a Number node,
                // `((n))` a Paren node, so printing it inside `( )` reads back the same.
                Some(profile) => keyword_then(&format!("ACCEL ({})", expr(profile)), operands),
                None => keyword_then("ACCEL", operands),
            }
        }
        StmtKind::Config(config) => match config {
            Config::Lefty => "LEFTY",
            Config::Righty => "RIGHTY",
            Config::Above => "ABOVE",
            Config::Below => "BELOW",
            Config::Flip => "FLIP",
            Config::NoFlip => "NOFLIP",
        }
        .to_string(),
        StmtKind::Tool { location } => format!("TOOL {}", expr(location)),
        StmtKind::Base { args } => keyword_then("BASE", optional_list(args)),
        StmtKind::Tolerance {
            fine,
            tolerance,
            always,
        } => {
            let word = optional(if *fine { "FINE" } else { "COARSE" }, tolerance);
            if *always {
                format!("{word} ALWAYS")
            } else {
                word
            }
        }
        StmtKind::MotionMode { mode, always } => {
            if *always {
                format!("{} ALWAYS", mode.word())
            } else {
                mode.word().to_string()
            }
        }
        StmtKind::Gripper { op, width } => {
            let word = match op {
                GripperOp::Open => "OPEN",
                GripperOp::Close => "CLOSE",
                GripperOp::OpenI => "OPENI",
                GripperOp::CloseI => "CLOSEI",
                GripperOp::Relax => "RELAX",
                GripperOp::RelaxI => "RELAXI",
            };
            optional(word, width)
        }
        StmtKind::Grasp { min_width, label } => match label {
            Some(label) => format!("GRASP {}, {}", expr(min_width), label.value),
            None => format!("GRASP {}", expr(min_width)),
        },
        StmtKind::Signal { signals } => keyword_then("SIGNAL", list(signals)),
        StmtKind::Wait { condition } => optional("WAIT", condition),
        StmtKind::React {
            signal,
            program,
            priority,
            immediate,
        } => {
            let word = if *immediate { "REACTI" } else { "REACT" };
            let mut text = format!("{word} {}, {}", expr(signal), name(program));
            if let Some(priority) = priority {
                text.push_str(&format!(", {}", expr(priority)));
            }
            text
        }
        StmtKind::Ignore { signal } => format!("IGNORE {}", expr(signal)),
        StmtKind::ReactE { program } => format!("REACTE {}", name(program)),
        StmtKind::Lock { priority } => format!("LOCK {}", expr(priority)),
        StmtKind::IfGoto {
            condition,
            target,
            goto,
        } => {
            let word = if *goto { "GOTO" } else { "THEN" };
            format!("IF {} {word} {}", expr(condition), target.value)
        }
        StmtKind::Goto { target } => format!("GOTO {}", target.value),
        StmtKind::Call {
            program,
            args,
            parens,
        } => {
            if *parens || !args.is_empty() {
                format!("CALL {}({})", name(program), optional_list(args))
            } else {
                format!("CALL {}", name(program))
            }
        }
        StmtKind::Calls { program, args } => super::system::calls(program, args),
        StmtKind::LoopJump { exit, count } => super::system::loop_jump(*exit, *count),
        StmtKind::System(system) => super::system::system(system),
        StmtKind::Io(io) => super::io::io(io),
        StmtKind::Return => "RETURN".to_string(),
        StmtKind::Type { items } => keyword_then("TYPE", optional_list(items)),
        StmtKind::Prompt { text, targets } => {
            let variables: Vec<String> = targets.iter().map(target).collect();
            match text {
                Some(text) => format!("PROMPT {}, {}", expr(text), variables.join(", ")),
                None => format!("PROMPT , {}", variables.join(", ")),
            }
        }
        StmtKind::Pause => "PAUSE".to_string(),
        StmtKind::Halt => "HALT".to_string(),
        StmtKind::Stop => "STOP".to_string(),
        StmtKind::Fail { message } => optional("FAIL", message),
        StmtKind::Unsupported { keyword, text } => {
            // Not parsed, so kept as written; only the keyword is re-cased.
            keyword_then(&keyword.text.to_ascii_uppercase(), text.trim().to_string())
        }
        // Blocks are printed by `Printer::stmt`; errors only exist in unformattable modules.
        StmtKind::If { .. }
        | StmtKind::While { .. }
        | StmtKind::DoUntil { .. }
        | StmtKind::For { .. }
        | StmtKind::Case { .. }
        | StmtKind::Error { .. } => "?".to_string(),
    }
}

fn declarator(declarator: &Declarator) -> String {
    let mut text = name(&declarator.name).to_string();
    if let Some(dims) = &declarator.dims {
        let dims: Vec<String> = dims
            .iter()
            .map(|dim| dim.as_ref().map(expr).unwrap_or_default())
            .collect();
        text.push_str(&format!("[{}]", dims.join(", ")));
    }
    text
}

fn motion_text(motion: &Motion) -> String {
    match motion {
        Motion::Move { target } => format!("MOVE {}", expr(target)),
        Motion::Moves { target } => format!("MOVES {}", expr(target)),
        Motion::MoveC { via, target } => format!("MOVEC {}, {}", expr(via), expr(target)),
        Motion::Appro {
            target,
            distance,
            straight,
        } => {
            let word = if *straight { "APPROS" } else { "APPRO" };
            format!("{word} {}, {}", expr(target), expr(distance))
        }
        Motion::Depart { distance, straight } => {
            let word = if *straight { "DEPARTS" } else { "DEPART" };
            format!("{word} {}", expr(distance))
        }
        Motion::Draw { offsets, tool } => {
            let word = if *tool { "TDRAW" } else { "DRAW" };
            keyword_then(word, optional_list(offsets))
        }
        Motion::Drive {
            joint,
            change,
            speed,
        } => format!("DRIVE {}, {}, {}", expr(joint), expr(change), expr(speed)),
        Motion::Ready => "READY".to_string(),
    }
}
