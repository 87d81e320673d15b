//! Moving every span of a tree, a diagnostic or an index entry by the length an edit added
//! or removed before it: what lets an edit inside one program re-parse that program alone
//! (`incremental.rs`) while the items after it keep their trees.

use crate::ast::*;
use crate::check::CheckDiagnostic;
use crate::parser::SyntaxError;

use super::index::{DataInfo, ProgramInfo};

/// Moves the offsets at or after `from` by `delta` bytes (offsets before the edit stay).
#[derive(Debug, Clone, Copy)]
pub struct Shift {
    /// The change of length.
    pub delta: isize,
    /// The first offset that moves: the end of the edited text, before the edit.
    pub from: usize,
}

impl Shift {
    fn offset(self, offset: &mut usize) {
        if *offset >= self.from {
            *offset = offset.saturating_add_signed(self.delta);
        }
    }

    /// One span.
    pub fn span(self, span: &mut Span) {
        self.offset(&mut span.start);
        self.offset(&mut span.end);
    }

    fn opt_span(self, span: &mut Option<Span>) {
        if let Some(span) = span {
            self.span(span);
        }
    }

    fn name(self, name: &mut Name) {
        self.span(&mut name.span);
    }

    fn comment(self, comment: &mut Option<Comment>) {
        if let Some(comment) = comment {
            self.span(&mut comment.span);
        }
    }

    fn label(self, label: &mut Option<StepLabel>) {
        if let Some(label) = label {
            self.span(&mut label.span);
        }
    }

    /// A module item and everything in it.
    pub fn item(self, item: &mut Item) {
        match item {
            Item::Program(program) => {
                self.name(&mut program.name);
                for param in &mut program.params {
                    self.name(&mut param.name);
                    self.span(&mut param.span);
                }
                self.comment(&mut program.comment);
                self.stmts(&mut program.body);
                self.opt_span(&mut program.end);
                self.span(&mut program.header_span);
                self.span(&mut program.span);
            }
            Item::Data(section) => {
                for entry in &mut section.entries {
                    self.name(&mut entry.name);
                    self.comment(&mut entry.comment);
                    self.span(&mut entry.span);
                }
                for comment in &mut section.comments {
                    self.span(&mut comment.span);
                }
                self.opt_span(&mut section.end);
                self.span(&mut section.header_span);
                self.span(&mut section.span);
            }
            Item::Comment(comment) => self.span(&mut comment.span),
            Item::Blank(span) => self.span(span),
        }
    }

    fn stmts(self, stmts: &mut [Stmt]) {
        for stmt in stmts {
            self.stmt(stmt);
        }
    }

    fn clause(self, line: &mut ClauseLine) {
        self.label(&mut line.label);
        self.span(&mut line.span);
        self.comment(&mut line.comment);
    }

    fn target(self, target: &mut Target) {
        match &mut target.kind {
            TargetKind::Variable(name) | TargetKind::WholeArray(name) => self.name(name),
            TargetKind::Element { array, indices } => {
                self.name(array);
                self.exprs(indices);
            }
            TargetKind::Error => {}
        }
        self.span(&mut target.span);
    }

    fn exprs(self, exprs: &mut [Expr]) {
        for expr in exprs {
            self.expr(expr);
        }
    }

    fn opts(self, exprs: &mut [Option<Expr>]) {
        for expr in exprs.iter_mut().flatten() {
            self.expr(expr);
        }
    }

    /// An I/O statement's operands.
    fn io(self, io: &mut IoStmt) {
        match io {
            IoStmt::Open {
                lun,
                mode,
                attributes,
            } => {
                self.expr(lun);
                self.opt(mode);
                self.opts(attributes);
            }
            IoStmt::OpenFile {
                lun,
                record_length,
                mode,
                spec,
                ..
            } => {
                self.expr(lun);
                self.opt(record_length);
                self.opt(mode);
                self.expr(spec);
            }
            IoStmt::Close { lun } | IoStmt::Empty { lun } => self.expr(lun),
            IoStmt::Seek { lun, record: other } | IoStmt::Delete { lun, object: other } => {
                self.expr(lun);
                self.expr(other);
            }
            IoStmt::Command {
                lun,
                code,
                out,
                reply,
            } => {
                self.expr(lun);
                self.expr(code);
                self.opt(out);
                if let Some(reply) = reply {
                    self.target(reply);
                }
            }
            IoStmt::Read {
                lun,
                record,
                mode,
                targets,
            } => {
                self.expr(lun);
                self.opt(record);
                self.opt(mode);
                for target in targets {
                    self.target(target);
                }
            }
            IoStmt::Write {
                lun,
                record,
                mode,
                items,
                ..
            } => {
                self.expr(lun);
                self.opt(record);
                self.opt(mode);
                self.opts(items);
            }
        }
    }

    /// A V+ system statement's operands.
    fn system(self, system: &mut SystemStmt) {
        use SystemStmt as S;
        match system {
            S::Timer { timer, value } => {
                self.expr(timer);
                self.expr(value);
            }
            S::Execute {
                task,
                program,
                args,
                cycles,
                step,
                ..
            } => {
                self.opt(task);
                if let Some(program) = program {
                    self.name(program);
                }
                self.opts(args);
                self.opt(cycles);
                self.opt(step);
            }
            S::Abort { task } | S::Kill { task } | S::Release { task } | S::Event { task, .. } => {
                self.opt(task)
            }
            S::WaitEvent { mask, timeout } => {
                self.opt(mask);
                self.opt(timeout);
            }
            S::Attach { lun, mode, device } => {
                self.opt(lun);
                self.opt(mode);
                self.opt(device);
            }
            S::Detach { lun } => self.opt(lun),
            S::Select { device, unit } => {
                self.name(device);
                self.expr(unit);
            }
            S::Enable { switches, .. } => self.exprs(switches),
            S::SetSwitch {
                switch: name,
                value,
            }
            | S::Parameter {
                parameter: name,
                value,
            } => {
                self.expr(name);
                self.expr(value);
            }
            S::Calibrate { mode, status } => {
                self.opt(mode);
                if let Some(status) = status {
                    self.target(status);
                }
            }
            S::Brake | S::EStop => {}
        }
    }

    fn opt(self, expr: &mut Option<Expr>) {
        if let Some(expr) = expr {
            self.expr(expr);
        }
    }

    fn expr(self, expr: &mut Expr) {
        match &mut expr.kind {
            ExprKind::Variable(name) | ExprKind::WholeArray(name) => self.name(name),
            ExprKind::Element { array, indices } => {
                self.name(array);
                self.exprs(indices);
            }
            ExprKind::Call { function, args, .. } => {
                self.name(function);
                self.exprs(args);
            }
            ExprKind::Shift { location, offsets } => {
                self.expr(location);
                self.opts(offsets);
            }
            ExprKind::Unary {
                op_span, operand, ..
            } => {
                self.span(op_span);
                self.expr(operand);
            }
            ExprKind::Binary {
                op_span, lhs, rhs, ..
            } => {
                self.span(op_span);
                self.expr(lhs);
                self.expr(rhs);
            }
            ExprKind::Paren(inner) => self.expr(inner),
            ExprKind::Number(_)
            | ExprKind::Radix { .. }
            | ExprKind::String(_)
            | ExprKind::Constant(_)
            | ExprKind::Format(_)
            | ExprKind::Error => {}
        }
        self.span(&mut expr.span);
    }

    fn motion(self, motion: &mut Motion) {
        match motion {
            Motion::Move { target } | Motion::Moves { target } => self.expr(target),
            Motion::MoveC { via, target } => {
                self.expr(via);
                self.expr(target);
            }
            Motion::Appro {
                target, distance, ..
            } => {
                self.expr(target);
                self.expr(distance);
            }
            Motion::Depart { distance, .. } => self.expr(distance),
            Motion::Draw { offsets, .. } => self.opts(offsets),
            Motion::Drive {
                joint,
                change,
                speed,
            } => {
                self.expr(joint);
                self.expr(change);
                self.expr(speed);
            }
            Motion::Ready => {}
        }
    }

    fn stmt(self, stmt: &mut Stmt) {
        self.label(&mut stmt.label);
        self.span(&mut stmt.span);
        self.comment(&mut stmt.comment);
        match &mut stmt.kind {
            StmtKind::Tolerance { tolerance, .. } => self.opt(tolerance),
            StmtKind::LoopJump { .. } => {}
            StmtKind::Calls { program, args } => {
                self.expr(program);
                self.opts(args);
            }
            StmtKind::System(system) => self.system(system),
            StmtKind::Io(io) => self.io(io),
            StmtKind::Empty
            | StmtKind::Break
            | StmtKind::Config(_)
            | StmtKind::MotionMode { .. }
            | StmtKind::Return
            | StmtKind::Pause
            | StmtKind::Halt
            | StmtKind::Stop => {}
            StmtKind::Unsupported { keyword, .. } => self.name(keyword),
            StmtKind::Assign { target, value, .. }
            | StmtKind::Point { target, value }
            | StmtKind::Decompose { target, value } => {
                self.target(target);
                self.expr(value);
            }
            StmtKind::Here { target } => self.target(target),
            StmtKind::Declare { names, .. } => {
                for declarator in names {
                    self.name(&mut declarator.name);
                    self.span(&mut declarator.span);
                    for dim in declarator.dims.iter_mut().flatten() {
                        self.opt(dim);
                    }
                }
            }
            StmtKind::Motion { motion, until } => {
                self.motion(motion);
                self.opt(until);
            }
            StmtKind::Delay { seconds } => self.expr(seconds),
            StmtKind::Speed {
                speed, rotation, ..
            } => {
                self.expr(speed);
                self.opt(rotation);
            }
            StmtKind::Accel {
                profile,
                accel,
                decel,
            } => {
                self.opt(profile);
                self.opt(accel);
                self.opt(decel);
            }
            StmtKind::Tool { location } => self.expr(location),
            StmtKind::Base { args } => self.opts(args),
            StmtKind::Gripper { width, .. } => self.opt(width),
            StmtKind::Grasp { min_width, label } => {
                self.expr(min_width);
                if let Some(label) = label {
                    self.span(&mut label.span);
                }
            }
            StmtKind::Signal { signals } => self.exprs(signals),
            StmtKind::Wait { condition } => self.opt(condition),
            StmtKind::React {
                signal,
                program,
                priority,
                ..
            } => {
                self.expr(signal);
                self.name(program);
                self.opt(priority);
            }
            StmtKind::Ignore { signal } => self.expr(signal),
            StmtKind::ReactE { program } => self.name(program),
            StmtKind::Lock { priority } => self.expr(priority),
            StmtKind::If {
                condition,
                then_body,
                else_body,
                end,
            } => {
                self.expr(condition);
                self.stmts(then_body);
                if let Some((line, body)) = else_body {
                    self.clause(line);
                    self.stmts(body);
                }
                self.clause(end);
            }
            StmtKind::IfGoto {
                condition, target, ..
            } => {
                self.expr(condition);
                self.span(&mut target.span);
            }
            StmtKind::While {
                condition,
                body,
                end,
            } => {
                self.expr(condition);
                self.stmts(body);
                self.clause(end);
            }
            StmtKind::DoUntil {
                body,
                condition,
                until,
            } => {
                self.stmts(body);
                self.expr(condition);
                self.clause(until);
            }
            StmtKind::For {
                variable,
                from,
                to,
                step,
                body,
                end,
            } => {
                self.target(variable);
                self.expr(from);
                self.expr(to);
                self.opt(step);
                self.stmts(body);
                self.clause(end);
            }
            StmtKind::Case {
                selector,
                leading,
                arms,
                any,
                end,
            } => {
                self.expr(selector);
                self.stmts(leading);
                for arm in arms {
                    self.exprs(&mut arm.values);
                    self.clause(&mut arm.line);
                    self.stmts(&mut arm.body);
                }
                if let Some(any) = any {
                    self.clause(&mut any.line);
                    self.stmts(&mut any.body);
                }
                self.clause(end);
            }
            StmtKind::Goto { target } => self.span(&mut target.span),
            StmtKind::Call { program, args, .. } => {
                self.name(program);
                self.opts(args);
            }
            StmtKind::Type { items } => self.opts(items),
            StmtKind::Prompt { text, targets } => {
                self.opt(text);
                for target in targets {
                    self.target(target);
                }
            }
            StmtKind::Fail { message } => self.opt(message),
            StmtKind::Error { body } => self.stmts(body),
        }
    }

    /// A syntax diagnostic.
    pub fn syntax(self, error: &mut SyntaxError) {
        self.span(&mut error.span);
        for (span, _) in &mut error.secondary {
            self.span(span);
        }
    }

    /// A static check diagnostic.
    pub fn check(self, check: &mut CheckDiagnostic) {
        match check {
            CheckDiagnostic::ArgumentCount {
                span, definition, ..
            } => {
                self.span(span);
                self.opt_span(definition);
            }
            CheckDiagnostic::DuplicateLabel { span, first, .. } => {
                self.span(span);
                self.span(first);
            }
            CheckDiagnostic::UndefinedProgram { span, .. }
            | CheckDiagnostic::MissingLabel { span, .. }
            | CheckDiagnostic::TypeMismatch { span, .. }
            | CheckDiagnostic::PrecisionPointAsTransformation { span, .. }
            | CheckDiagnostic::ReadBeforeAssignment { span, .. } => self.span(span),
        }
    }

    /// An indexed program.
    pub fn program_info(self, info: &mut ProgramInfo) {
        self.name(&mut info.name);
        for param in &mut info.params {
            self.name(&mut param.name);
            self.span(&mut param.span);
        }
        self.span(&mut info.header_span);
        self.span(&mut info.span);
        for label in &mut info.labels {
            self.span(&mut label.span);
        }
        for label in &mut info.label_refs {
            self.span(&mut label.span);
        }
        for occurrence in &mut info.occurrences {
            self.span(&mut occurrence.span);
            self.span(&mut occurrence.stmt);
        }
        for reference in &mut info.program_refs {
            self.span(&mut reference.span);
        }
    }

    /// An indexed data entry.
    pub fn data_info(self, info: &mut DataInfo) {
        self.name(&mut info.name);
        self.span(&mut info.span);
    }
}
