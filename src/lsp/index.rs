//! What the editor features need to know about one module, read off its AST once per edit:
//! programs with their parameters, step labels and label uses, every variable occurrence with
//! its role, every reference to a program, and the data sections' entries.
//!
//! Scopes follow V+: a name is a program's own when it is a parameter or declared AUTO or LOCAL
//! in that program; any other name is global, shared by every program of the program memory
//! and by the data sections.

use std::collections::HashMap;

use crate::ast::*;

/// How a variable occurs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Its value is read.
    Read,
    /// It is assigned (`=`, `SET`, `HERE`, `POINT`, `DECOMPOSE`, FOR, PROMPT).
    Write,
    /// It is declared.
    Declare(DeclClass, Option<DeclType>),
    /// It is a formal parameter of the program.
    Param,
    /// It is passed bare to a CALL (by reference: the callee may assign it).
    ByReference,
}

/// One occurrence of a variable name.
#[derive(Debug, Clone, PartialEq)]
pub struct Occurrence {
    /// The lower-case key, prefix included.
    pub key: String,
    /// Where the name is written.
    pub span: Span,
    /// What the occurrence does.
    pub role: Role,
    /// The statement it is part of (for "assigned at" lines).
    pub stmt: Span,
}

/// How a program is named.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefKind {
    /// `CALL p(...)`.
    Call,
    /// `REACT sig, p`, `REACTI sig, p`.
    React,
    /// `REACTE p`.
    ReactE,
}

/// A use of a program's name.
#[derive(Debug, Clone, PartialEq)]
pub struct ProgramRef {
    /// The lower-case name.
    pub key: String,
    /// Where the name is written.
    pub span: Span,
    /// The statement.
    pub kind: RefKind,
    /// The number of arguments written (CALL only).
    pub args: usize,
}

/// One program of the module.
#[derive(Debug, Clone, PartialEq)]
pub struct ProgramInfo {
    /// The name as written and its key.
    pub name: Name,
    /// The parameters.
    pub params: Vec<Param>,
    /// The `.PROGRAM` line.
    pub header_span: Span,
    /// From `.PROGRAM` to its `.END` (or the last statement when `.END` is missing).
    pub span: Span,
    /// The comment on the `.PROGRAM` line.
    pub comment: Option<String>,
    /// Step labels defined, in source order.
    pub labels: Vec<StepLabel>,
    /// Step labels used as operands.
    pub label_refs: Vec<LabelRef>,
    /// Variable occurrences, in source order.
    pub occurrences: Vec<Occurrence>,
    /// The program's own names (parameters, AUTO, LOCAL) and how they are declared.
    pub locals: HashMap<String, Role>,
    /// Uses of programs in this program.
    pub program_refs: Vec<ProgramRef>,
}

impl ProgramInfo {
    /// Whether `key` is one of this program's own variables.
    pub fn is_local(&self, key: &str) -> bool {
        self.locals.contains_key(key)
    }

    /// The signature `name(p1, p2[])` as written.
    pub fn signature(&self) -> String {
        let params: Vec<String> = self
            .params
            .iter()
            .map(|param| {
                let brackets = if param.array { "[]" } else { "" };
                format!("{}{brackets}", param.name.text)
            })
            .collect();
        format!("{}({})", self.name.text, params.join(", "))
    }
}

/// One entry of a data section.
#[derive(Debug, Clone, PartialEq)]
pub struct DataInfo {
    /// The section kind.
    pub kind: DataKind,
    /// The entry's name.
    pub name: Name,
    /// The indices of an element entry.
    pub indices: Vec<u32>,
    /// The raw value.
    pub value: DataValue,
    /// The whole entry.
    pub span: Span,
}

/// Everything the features need from one module.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModuleIndex {
    /// Programs in source order.
    pub programs: Vec<ProgramInfo>,
    /// Data section entries in source order.
    pub data: Vec<DataInfo>,
    /// Data section headers (kind, header span, whole section span).
    pub sections: Vec<(DataKind, Span, Span)>,
}

impl ModuleIndex {
    /// Indexes a parsed module.
    pub fn new(module: &Module) -> Self {
        let mut index = ModuleIndex::default();
        for item in &module.items {
            match item {
                Item::Program(program) => index.programs.push(program_info(program)),
                Item::Data(section) => {
                    index
                        .sections
                        .push((section.kind, section.header_span, section.span));
                    index
                        .data
                        .extend(section.entries.iter().map(|entry| DataInfo {
                            kind: section.kind,
                            name: entry.name.clone(),
                            indices: entry.indices.clone(),
                            value: entry.value.clone(),
                            span: entry.span,
                        }));
                }
                Item::Comment(_) | Item::Blank(_) => {}
            }
        }
        index
    }

    /// The program whose text holds `offset` (its `.PROGRAM` line to its `.END`).
    pub fn program_at(&self, offset: usize) -> Option<&ProgramInfo> {
        self.programs
            .iter()
            .find(|program| program.span.start <= offset && offset <= program.span.end)
    }

    /// The program named `key`.
    pub fn program(&self, key: &str) -> Option<&ProgramInfo> {
        self.programs.iter().find(|program| program.name.key == key)
    }

    /// The data entries named `key`.
    pub fn data_entries<'a>(&'a self, key: &'a str) -> impl Iterator<Item = &'a DataInfo> + 'a {
        self.data.iter().filter(move |entry| entry.name.key == key)
    }
}

/// Indexes one program.
pub(super) fn program_info(program: &Program) -> ProgramInfo {
    let end = program
        .end
        .map(|end| end.end)
        .unwrap_or(program.span.end)
        .max(program.header_span.end);
    let mut info = ProgramInfo {
        name: program.name.clone(),
        params: program.params.clone(),
        header_span: program.header_span,
        span: Span::new(program.span.start, end.max(program.span.end)),
        comment: program.comment.as_ref().map(|comment| comment.text.clone()),
        labels: Vec::new(),
        label_refs: Vec::new(),
        occurrences: Vec::new(),
        locals: HashMap::new(),
        program_refs: Vec::new(),
    };
    for param in &program.params {
        info.locals.insert(param.name.key.clone(), Role::Param);
        info.occurrences.push(Occurrence {
            key: param.name.key.clone(),
            span: param.name.span,
            role: Role::Param,
            stmt: program.header_span,
        });
    }
    let mut walker = Walker {
        info: &mut info,
        stmt: program.header_span,
    };
    walker.stmts(&program.body);
    info.occurrences
        .sort_by_key(|occurrence| occurrence.span.start);
    info.labels.sort_by_key(|label| label.span.start);
    info
}

struct Walker<'a> {
    info: &'a mut ProgramInfo,
    /// The statement being walked.
    stmt: Span,
}

impl Walker<'_> {
    fn stmts(&mut self, stmts: &[Stmt]) {
        for stmt in stmts {
            self.stmt(stmt);
        }
    }

    fn occurrence(&mut self, name: &Name, role: Role) {
        self.info.occurrences.push(Occurrence {
            key: name.key.clone(),
            span: name.span,
            role,
            stmt: self.stmt,
        });
    }

    fn clause(&mut self, line: &ClauseLine) {
        self.info.labels.extend(line.label);
    }

    fn program_ref(&mut self, name: &Name, kind: RefKind, args: usize) {
        self.info.program_refs.push(ProgramRef {
            key: name.key.clone(),
            span: name.span,
            kind,
            args,
        });
    }

    fn target(&mut self, target: &Target, role: Role) {
        match &target.kind {
            TargetKind::Variable(name) | TargetKind::WholeArray(name) => {
                self.occurrence(name, role)
            }
            TargetKind::Element { array, indices } => {
                self.occurrence(array, role);
                for index in indices {
                    self.expr(index);
                }
            }
            TargetKind::Error => {}
        }
    }

    fn opt(&mut self, expr: &Option<Expr>) {
        if let Some(expr) = expr {
            self.expr(expr);
        }
    }

    /// A V+ system statement: its expressions are reads, except switch and parameter names
    /// (not variables), EXECUTE's program (a call) and CALIBRATE's status (a write).
    fn system(&mut self, system: &SystemStmt) {
        crate::ast::system_operands(system, &mut |operand| self.operand(operand));
    }

    /// An I/O statement: its expressions are reads, READ's variables, its handle operand
    /// and FCMND's reply writes.
    fn io(&mut self, io: &IoStmt) {
        crate::ast::io_operands(io, &mut |operand| self.operand(operand));
    }

    /// One operand of a V+ or I/O statement.
    fn operand(&mut self, operand: crate::ast::Operand<'_>) {
        use crate::ast::Operand;
        match operand {
            Operand::Read(expr) => self.expr(expr),
            Operand::Assigned(target) => self.target(target, Role::Write),
            // An operand the statement assigns when it is a variable (a TCP server READ's
            // handle, ATTACH's allocated unit), else reads.
            Operand::AssignedIfVariable(expr) => match &expr.kind {
                ExprKind::Variable(name) => self.occurrence(name, Role::Write),
                ExprKind::Element { array, indices } => {
                    self.occurrence(array, Role::Write);
                    self.exprs(indices);
                }
                _ => self.expr(expr),
            },
            Operand::SwitchName(name) => {
                if let ExprKind::Element { indices, .. } = &name.kind {
                    self.exprs(indices);
                }
            }
            Operand::Program(program, args) => self.program_ref(program, RefKind::Call, args),
        }
    }

    fn exprs<'e>(&mut self, exprs: impl IntoIterator<Item = &'e Expr>) {
        for expr in exprs {
            self.expr(expr);
        }
    }

    fn expr(&mut self, expr: &Expr) {
        match &expr.kind {
            ExprKind::Variable(name) | ExprKind::WholeArray(name) => {
                self.occurrence(name, Role::Read)
            }
            ExprKind::Element { array, indices } => {
                self.occurrence(array, Role::Read);
                self.exprs(indices);
            }
            ExprKind::Call { args, .. } => self.exprs(args),
            ExprKind::Shift { location, offsets } => {
                self.expr(location);
                for offset in offsets {
                    self.opt(offset);
                }
            }
            ExprKind::Unary { operand, .. } => self.expr(operand),
            ExprKind::Binary { lhs, rhs, .. } => {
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
    }

    fn motion(&mut self, motion: &Motion) {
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
            Motion::Draw { offsets, .. } => {
                for offset in offsets {
                    self.opt(offset);
                }
            }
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

    /// The arguments of a CALL or CALLS: a variable, a whole array or an element is passed
    /// by reference (the callee may assign it), anything else is read.
    fn call_arguments(&mut self, args: &[Option<Expr>]) {
        for arg in args.iter().flatten() {
            match &arg.kind {
                ExprKind::Variable(name) | ExprKind::WholeArray(name) => {
                    self.occurrence(name, Role::ByReference)
                }
                ExprKind::Element { array, indices } => {
                    self.occurrence(array, Role::ByReference);
                    self.exprs(indices);
                }
                _ => self.expr(arg),
            }
        }
    }

    fn stmt(&mut self, stmt: &Stmt) {
        let outer = self.stmt;
        self.stmt = stmt.span;
        self.info.labels.extend(stmt.label);
        match &stmt.kind {
            StmtKind::Tolerance { tolerance, .. } => self.opt(tolerance),
            StmtKind::Calls { program, args } => {
                self.expr(program);
                self.call_arguments(args);
            }
            StmtKind::System(system) => self.system(system),
            StmtKind::Io(io) => self.io(io),
            StmtKind::Empty
            | StmtKind::Break
            | StmtKind::LoopJump { .. }
            | StmtKind::Config(_)
            | StmtKind::MotionMode { .. }
            | StmtKind::Return
            | StmtKind::Pause
            | StmtKind::Halt
            | StmtKind::Stop
            | StmtKind::Unsupported { .. } => {}
            StmtKind::Assign { target, value, .. }
            | StmtKind::Point { target, value }
            | StmtKind::Decompose { target, value } => {
                self.expr(value);
                self.target(target, Role::Write);
            }
            StmtKind::Here { target } => self.target(target, Role::Write),
            StmtKind::Declare { class, ty, names } => {
                for declarator in names {
                    let role = Role::Declare(*class, *ty);
                    if *class != DeclClass::Global {
                        self.info
                            .locals
                            .entry(declarator.name.key.clone())
                            .or_insert(role);
                    }
                    self.occurrence(&declarator.name, role);
                    for dim in declarator.dims.iter().flatten() {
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
            StmtKind::Base { args } => {
                for arg in args {
                    self.opt(arg);
                }
            }
            StmtKind::Gripper { width, .. } => self.opt(width),
            StmtKind::Grasp { min_width, label } => {
                self.expr(min_width);
                self.info.label_refs.extend(*label);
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
                self.program_ref(program, RefKind::React, 0);
                self.opt(priority);
            }
            StmtKind::Ignore { signal } => self.expr(signal),
            StmtKind::ReactE { program } => self.program_ref(program, RefKind::ReactE, 0),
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
                self.info.label_refs.push(*target);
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
                self.clause(until);
                self.stmt = stmt.span;
                self.expr(condition);
            }
            StmtKind::For {
                variable,
                from,
                to,
                step,
                body,
                end,
            } => {
                self.target(variable, Role::Write);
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
                    self.clause(&arm.line);
                    self.exprs(&arm.values);
                    self.stmts(&arm.body);
                }
                if let Some(any) = any {
                    self.clause(&any.line);
                    self.stmts(&any.body);
                }
                self.clause(end);
            }
            StmtKind::Goto { target } => self.info.label_refs.push(*target),
            StmtKind::Call { program, args, .. } => {
                self.program_ref(program, RefKind::Call, args.len());
                self.call_arguments(args);
            }
            StmtKind::Type { items } => {
                for item in items {
                    self.opt(item);
                }
            }
            StmtKind::Prompt { text, targets } => {
                self.opt(text);
                for target in targets {
                    self.target(target, Role::Write);
                }
            }
            StmtKind::Fail { message } => self.opt(message),
            StmtKind::Error { body } => self.stmts(body),
        }
        self.stmt = outer;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parser::parse;

    #[test]
    fn occurrences_scopes_labels_and_calls() {
        let source = "\
.PROGRAM main(n)
    AUTO REAL i
    FOR i = 1 TO n
        CALL pick(count, i + 1)
    END
10  count = count + 1
    IF count < 3 THEN 10
    REACTE trap
.END
.LOCATIONS
 p1  0 -1 0  -1 0 0  0 0 -1  480 0 500
.END
";
        let parse = parse(source);
        assert!(parse.diagnostics.is_empty(), "{:?}", parse.diagnostics);
        let index = ModuleIndex::new(&parse.module);
        let main = index.program("main").unwrap();
        assert_eq!(main.signature(), "main(n)");
        assert!(main.is_local("n") && main.is_local("i") && !main.is_local("count"));
        assert_eq!(
            main.labels.iter().map(|l| l.value).collect::<Vec<_>>(),
            vec![10]
        );
        assert_eq!(main.label_refs.len(), 1);
        let roles: Vec<(&str, Role)> = main
            .occurrences
            .iter()
            .filter(|o| o.key == "count")
            .map(|o| (o.span.text(source), o.role))
            .collect();
        assert_eq!(
            roles,
            vec![
                ("count", Role::ByReference),
                ("count", Role::Write),
                ("count", Role::Read),
                ("count", Role::Read)
            ]
        );
        let refs: Vec<(&str, RefKind, usize)> = main
            .program_refs
            .iter()
            .map(|r| (r.key.as_str(), r.kind, r.args))
            .collect();
        assert_eq!(
            refs,
            vec![("pick", RefKind::Call, 2), ("trap", RefKind::ReactE, 0)]
        );
        assert_eq!(index.data.len(), 1);
        assert_eq!(index.data[0].name.text, "p1");
        assert!(index.program_at(source.find("REACTE").unwrap()).is_some());
        assert!(index.program_at(source.find("p1").unwrap()).is_none());
    }
}
