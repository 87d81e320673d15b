//! Test helpers: a compact S-expression rendering of the AST, so tests state the expected
//! tree as a short hand-written string.

#![allow(dead_code)]

use rpl::ast::*;

pub fn expr(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Number(value) | ExprKind::Radix { value, .. } => format!("{value}"),
        ExprKind::String(text) => format!("{text:?}"),
        ExprKind::Constant(constant) => format!("{constant:?}").to_uppercase(),
        ExprKind::Variable(name) => name.text.clone(),
        ExprKind::Element { array, indices } => {
            format!("(index {} {})", array.text, list(indices.iter().map(expr)))
        }
        ExprKind::WholeArray(name) => format!("{}[]", name.text),
        ExprKind::Call {
            function,
            builtin,
            args,
            parens,
        } => {
            let marker = if builtin.is_some() { "" } else { "?" };
            if !parens && args.is_empty() {
                format!("{marker}{}", function.text)
            } else if args.is_empty() {
                format!("({marker}{})", function.text)
            } else {
                format!(
                    "({marker}{} {})",
                    function.text,
                    list(args.iter().map(expr))
                )
            }
        }
        ExprKind::Shift { location, offsets } => {
            format!("(SHIFT {} BY {})", expr(location), optional_list(offsets))
        }
        ExprKind::Unary { op, operand, .. } => match op {
            UnaryOp::Neg => format!("(neg {})", expr(operand)),
            UnaryOp::Not => format!("(NOT {})", expr(operand)),
        },
        ExprKind::Binary { op, lhs, rhs, .. } => {
            format!("({} {} {})", op.symbol(), expr(lhs), expr(rhs))
        }
        ExprKind::Paren(inner) => format!("(paren {})", expr(inner)),
        ExprKind::Error => "<error>".to_string(),
        ExprKind::Format(format) => {
            let mut text = format!("/{}", format.kind.letter());
            if let Some(width) = format.width {
                text.push_str(&width.to_string());
            }
            if let Some(decimals) = format.decimals {
                text.push_str(&format!(".{decimals}"));
            }
            text
        }
    }
}

fn list(items: impl Iterator<Item = String>) -> String {
    items.collect::<Vec<_>>().join(" ")
}

fn optional(item: &Option<Expr>) -> String {
    item.as_ref().map_or("_".to_string(), expr)
}

fn optional_list(items: &[Option<Expr>]) -> String {
    list(items.iter().map(optional))
}

pub fn target(t: &Target) -> String {
    match &t.kind {
        TargetKind::Variable(name) => name.text.clone(),
        TargetKind::Element { array, indices } => {
            format!("(index {} {})", array.text, list(indices.iter().map(expr)))
        }
        TargetKind::WholeArray(name) => format!("{}[]", name.text),
        TargetKind::Error => "<error>".to_string(),
    }
}

pub fn body(stmts: &[Stmt]) -> String {
    list(stmts.iter().map(stmt))
}

pub fn stmt(s: &Stmt) -> String {
    let text = kind(&s.kind);
    match s.label {
        Some(label) => format!("{}:{text}", label.value),
        None => text,
    }
}

fn motion(m: &Motion) -> String {
    match m {
        Motion::Move { target } => format!("MOVE {}", expr(target)),
        Motion::Moves { target } => format!("MOVES {}", expr(target)),
        Motion::MoveC { via, target } => format!("MOVEC {} {}", expr(via), expr(target)),
        Motion::Appro {
            target,
            distance,
            straight,
        } => format!(
            "{} {} {}",
            if *straight { "APPROS" } else { "APPRO" },
            expr(target),
            expr(distance)
        ),
        Motion::Depart { distance, straight } => format!(
            "{} {}",
            if *straight { "DEPARTS" } else { "DEPART" },
            expr(distance)
        ),
        Motion::Draw { offsets, tool } => format!(
            "{} {}",
            if *tool { "TDRAW" } else { "DRAW" },
            optional_list(offsets)
        ),
        Motion::Drive {
            joint,
            change,
            speed,
        } => format!("DRIVE {} {} {}", expr(joint), expr(change), expr(speed)),
        Motion::Ready => "READY".to_string(),
    }
}

fn kind(k: &StmtKind) -> String {
    use StmtKind as S;
    match k {
        S::Empty => "(empty)".to_string(),
        S::Assign {
            target: t,
            value,
            set,
        } => format!(
            "({}= {} {})",
            if *set { "SET " } else { "" },
            target(t),
            expr(value)
        ),
        S::Point { target: t, value } => format!("(POINT {} {})", target(t), expr(value)),
        S::Here { target: t } => format!("(HERE {})", target(t)),
        S::Decompose { target: t, value } => {
            format!("(DECOMPOSE {} {})", target(t), expr(value))
        }
        S::Declare { class, ty, names } => {
            let names = list(names.iter().map(|d| match &d.dims {
                None => d.name.text.clone(),
                Some(dims) => format!("{}[{}]", d.name.text, optional_list(dims)),
            }));
            let class = format!("{class:?}").to_uppercase();
            match ty {
                Some(ty) => format!("({class} {} {names})", format!("{ty:?}").to_uppercase()),
                None => format!("({class} {names})"),
            }
        }
        S::Motion { motion: m, until } => match until {
            Some(condition) => format!("({} UNTIL {})", motion(m), expr(condition)),
            None => format!("({})", motion(m)),
        },
        S::Break => "(BREAK)".to_string(),
        S::Delay { seconds } => format!("(DELAY {})", expr(seconds)),
        S::Speed {
            speed,
            rotation,
            modifiers,
        } => {
            let mut text = format!("(SPEED {}", expr(speed));
            if let Some(rotation) = rotation {
                text.push_str(&format!(" {}", expr(rotation)));
            }
            for modifier in modifiers {
                text.push_str(&format!(" {modifier:?}").to_uppercase());
            }
            text + ")"
        }
        S::Accel {
            profile: None,
            accel,
            decel,
        } => format!("(ACCEL {} {})", optional(accel), optional(decel)),
        S::Accel {
            profile: Some(profile),
            accel,
            decel,
        } => format!(
            "(ACCEL ({}) {} {})",
            expr(profile),
            optional(accel),
            optional(decel)
        ),
        S::Config(config) => format!("({config:?})").to_uppercase(),
        S::Tool { location } => format!("(TOOL {})", expr(location)),
        S::Base { args } => format!("(BASE {})", optional_list(args)),
        S::Tolerance {
            fine,
            tolerance,
            always,
        } => format!(
            "({}{}{})",
            if *fine { "FINE" } else { "COARSE" },
            tolerance
                .as_ref()
                .map(|t| format!(" {}", expr(t)))
                .unwrap_or_default(),
            if *always { " ALWAYS" } else { "" }
        ),
        S::MotionMode { mode, always } => {
            format!("({}{})", mode.word(), if *always { " ALWAYS" } else { "" })
        }
        S::Gripper { op, width } => match width {
            Some(width) => format!("({} {})", format!("{op:?}").to_uppercase(), expr(width)),
            None => format!("({op:?})").to_uppercase(),
        },
        S::Grasp { min_width, label } => match label {
            Some(label) => format!("(GRASP {} ->{})", expr(min_width), label.value),
            None => format!("(GRASP {})", expr(min_width)),
        },
        S::Signal { signals } => format!("(SIGNAL {})", list(signals.iter().map(expr))),
        S::Wait {
            condition: Some(condition),
        } => format!("(WAIT {})", expr(condition)),
        S::Wait { condition: None } => "(WAIT)".to_string(),
        S::React {
            signal,
            program,
            priority,
            immediate,
        } => format!(
            "({} {} {}{})",
            if *immediate { "REACTI" } else { "REACT" },
            expr(signal),
            program.text,
            priority
                .as_ref()
                .map_or(String::new(), |p| format!(" {}", expr(p)))
        ),
        S::Ignore { signal } => format!("(IGNORE {})", expr(signal)),
        S::ReactE { program } => format!("(REACTE {})", program.text),
        S::Lock { priority } => format!("(LOCK {})", expr(priority)),
        S::If {
            condition,
            then_body,
            else_body,
            ..
        } => match else_body {
            Some((_, else_stmts)) => format!(
                "(IF {} THEN [{}] ELSE [{}])",
                expr(condition),
                body(then_body),
                body(else_stmts)
            ),
            None => format!("(IF {} THEN [{}])", expr(condition), body(then_body)),
        },
        S::IfGoto {
            condition, target, ..
        } => {
            format!("(IF {} GOTO {})", expr(condition), target.value)
        }
        S::While {
            condition, body: b, ..
        } => format!("(WHILE {} [{}])", expr(condition), body(b)),
        S::DoUntil {
            body: b, condition, ..
        } => format!("(DO [{}] UNTIL {})", body(b), expr(condition)),
        S::For {
            variable,
            from,
            to,
            step,
            body: b,
            ..
        } => format!(
            "(FOR {} {} {}{} [{}])",
            target(variable),
            expr(from),
            expr(to),
            step.as_ref()
                .map_or(String::new(), |s| format!(" STEP {}", expr(s))),
            body(b)
        ),
        S::Case {
            selector,
            arms,
            any,
            ..
        } => {
            let mut text = format!("(CASE {}", expr(selector));
            for arm in arms {
                text.push_str(&format!(
                    " (VALUE {} [{}])",
                    list(arm.values.iter().map(expr)),
                    body(&arm.body)
                ));
            }
            if let Some(any) = any {
                text.push_str(&format!(" (ANY [{}])", body(&any.body)));
            }
            text + ")"
        }
        S::Goto { target } => format!("(GOTO {})", target.value),
        S::Call {
            program,
            args,
            parens,
        } => {
            if *parens {
                format!("(CALL {}({}))", program.text, optional_list(args))
            } else {
                format!("(CALL {})", program.text)
            }
        }
        S::Return => "(RETURN)".to_string(),
        S::Type { items } => format!("(TYPE {})", optional_list(items)),
        S::Prompt { text, targets } => format!(
            "(PROMPT {} {})",
            optional(text),
            targets.iter().map(target).collect::<Vec<_>>().join(" ")
        ),
        S::Pause => "(PAUSE)".to_string(),
        S::Halt => "(HALT)".to_string(),
        S::Stop => "(STOP)".to_string(),
        S::Fail { message } => format!("(FAIL {})", optional(message)),
        S::Unsupported { keyword, text } => format!("(unsupported {} {text:?})", keyword.text),
        S::Calls { program, args } => format!("(CALLS {} {})", expr(program), optional_list(args)),
        S::LoopJump { exit, count } => format!("({} {count})", if *exit { "EXIT" } else { "NEXT" }),
        S::System(system) => format!("(system {system:?})"),
        S::Io(io) => format!("(io {io:?})"),
        S::Error { body: b } => format!("(error [{}])", body(b)),
    }
}

/// Parses `body` inside `.PROGRAM t() ... .END` and returns the rendered statements (blank
/// lines dropped) and the diagnostic codes.
pub fn program_body(body_text: &str) -> (String, Vec<&'static str>) {
    let source = format!(".PROGRAM t()\n{body_text}\n.END\n");
    let (module, diagnostics) = rpl::parser::parse_module(&source);
    let codes = diagnostics.iter().map(|d| d.code.as_str()).collect();
    let program = module.items.iter().find_map(|item| match item {
        Item::Program(program) => Some(program),
        _ => None,
    });
    let rendered = program.map_or(String::new(), |program| {
        list(
            program
                .body
                .iter()
                .filter(|s| !matches!(s.kind, StmtKind::Empty) || s.label.is_some())
                .map(stmt),
        )
    });
    (rendered, codes)
}
