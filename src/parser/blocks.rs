//! The structure pass: parsed lines to nested blocks (IF/ELSE/END, WHILE, DO/UNTIL, FOR, CASE).
//!
//! Iterative, with an explicit stack, so block nesting never recurses; mismatches are reported
//! pointing at both ends (the closing line and the block it found open).

use super::error::{Code, SyntaxError};
use super::recovery::MAX_BLOCK_DEPTH;
use super::stmt::{LineKind, ParsedLine};
use crate::ast::*;

enum FrameKind {
    If {
        condition: Expr,
        /// Set when `ELSE` is reached: the THEN statements and the ELSE line.
        then_part: Option<(Vec<Stmt>, ClauseLine)>,
    },
    While {
        condition: Expr,
    },
    Do,
    For {
        variable: Target,
        from: Expr,
        to: Expr,
        step: Option<Expr>,
    },
    Case {
        selector: Expr,
        leading: Vec<Stmt>,
        arms: Vec<CaseArm>,
        /// The arm being filled: its values and line (`None` values = the ANY arm).
        current: Option<(Option<Vec<Expr>>, ClauseLine)>,
        any: Option<AnyArm>,
    },
    /// A block opened beyond [`MAX_BLOCK_DEPTH`]: reported; its statements go to the parent.
    /// `do_block` says whether it closes with UNTIL.
    TooDeep {
        do_block: bool,
    },
}

impl FrameKind {
    fn word(&self) -> &'static str {
        match self {
            FrameKind::If { .. } => "IF",
            FrameKind::While { .. } => "WHILE",
            FrameKind::Do => "DO",
            FrameKind::For { .. } => "FOR",
            FrameKind::Case { .. } => "CASE",
            FrameKind::TooDeep { .. } => "block",
        }
    }
}

struct Frame {
    kind: FrameKind,
    opener: ParsedLine,
    body: Vec<Stmt>,
}

/// Assembles the statements of one program.
pub(crate) struct BlockBuilder {
    stack: Vec<Frame>,
    root: Vec<Stmt>,
    /// The first executable statement, for "declaration after statement".
    first_executable: Option<Span>,
    /// Whether "nested too deeply" was reported (once per program is enough).
    reported_too_deep: bool,
}

impl BlockBuilder {
    pub fn new() -> Self {
        BlockBuilder {
            stack: Vec::new(),
            // Programs typically have tens of top-level statements; a statement is several
            // hundred bytes, so each doubling of the vector from empty would copy them all.
            root: Vec::with_capacity(32),
            first_executable: None,
            reported_too_deep: false,
        }
    }

    /// Adds one line.
    pub fn push(&mut self, line: ParsedLine, errors: &mut Vec<SyntaxError>) {
        self.check_declaration_order(&line, errors);
        if let LineKind::Simple(StmtKind::LoopJump { exit, count }) = &line.kind {
            let loops = self
                .stack
                .iter()
                .filter(|frame| {
                    matches!(
                        frame.kind,
                        FrameKind::While { .. } | FrameKind::Do | FrameKind::For { .. }
                    )
                })
                .count();
            if *count as usize > loops {
                let word = if *exit { "EXIT" } else { "NEXT" };
                errors.push(
                    SyntaxError::new(
                        Code::InvalidOperand,
                        format!("`{word} {count}` is inside {loops} loop(s)"),
                        line.span,
                        "not that many FOR, WHILE or DO loops around it",
                    )
                    .with_help(format!(
                        "{word} n counts the FOR, WHILE and DO blocks around the statement (IF and CASE do not count)",
                    )),
                );
            }
        }
        match line.kind {
            LineKind::Simple(_) => {
                let stmt = simple_stmt(line);
                self.add(stmt, errors);
            }
            LineKind::If(_)
            | LineKind::While(_)
            | LineKind::Do
            | LineKind::For { .. }
            | LineKind::Case(_) => self.open(line, errors),
            LineKind::Else => self.else_line(line, errors),
            LineKind::Value(_) | LineKind::Any => self.case_arm(line, errors),
            LineKind::End => self.end_line(line, errors),
            LineKind::Until(_) => self.until_line(line, errors),
        }
    }

    /// Closes every open block at the end of the program (`end` is the `.END` line or the end
    /// of the file) and returns the statements.
    pub fn finish(mut self, end: Span, end_word: &str, errors: &mut Vec<SyntaxError>) -> Vec<Stmt> {
        while let Some(frame) = self.stack.pop() {
            let word = frame.kind.word();
            let closer = if word == "DO" { "UNTIL" } else { "END" };
            if !matches!(frame.kind, FrameKind::TooDeep { .. }) {
                errors.push(
                    SyntaxError::new(
                        Code::UnclosedBlock,
                        format!("`{word}` without `{closer}`"),
                        frame.opener.head,
                        format!("this {word} is never closed"),
                    )
                    .with_secondary(end, format!("{end_word} reached here, {word} still open"))
                    .with_help(format!("add `{closer}` where the {word} block should end")),
                );
            }
            let clause = ClauseLine {
                label: None,
                span: end,
                comment: None,
            };
            let stmt = close(frame, clause, None, errors);
            self.add_closed(stmt);
        }
        self.root
    }

    fn check_declaration_order(&mut self, line: &ParsedLine, errors: &mut Vec<SyntaxError>) {
        match &line.kind {
            LineKind::Simple(StmtKind::Declare { .. }) => {
                if let Some(first) = self.first_executable {
                    errors.push(
                        SyntaxError::new(
                            Code::DeclarationAfterStatement,
                            "declaration after an executable statement",
                            line.head,
                            "declared here",
                        )
                        .with_secondary(first, "first executable statement")
                        .with_help("move AUTO, LOCAL and GLOBAL lines to the top of the program"),
                    );
                }
            }
            LineKind::Simple(StmtKind::Empty)
            | LineKind::Simple(StmtKind::Error { .. })
            | LineKind::Simple(StmtKind::Unsupported { .. }) => {}
            _ => {
                if self.first_executable.is_none() {
                    self.first_executable = Some(line.head);
                }
            }
        }
    }

    fn add(&mut self, stmt: Stmt, errors: &mut Vec<SyntaxError>) {
        match self.stack.last_mut() {
            Some(Frame {
                kind: FrameKind::Case {
                    leading, current, ..
                },
                opener,
                ..
            }) if current.is_none() => {
                if !matches!(stmt.kind, StmtKind::Empty) {
                    errors.push(
                        SyntaxError::new(
                            Code::StatementBeforeValue,
                            "statement before the first `VALUE` of a CASE",
                            stmt.span,
                            "not in any VALUE arm",
                        )
                        .with_secondary(opener.head, "in this CASE")
                        .with_help("start an arm with `VALUE v:` (or `ANY`) before its statements"),
                    );
                }
                leading.push(stmt);
            }
            Some(frame) => frame.body.push(stmt),
            None => self.root.push(stmt),
        }
    }

    /// Adds a closed block (or the statements of a too-deep one) to the enclosing body.
    fn add_closed(&mut self, stmt: ClosedBlock) {
        match stmt {
            ClosedBlock::Stmt(stmt) => self.add(*stmt, &mut Vec::new()),
            ClosedBlock::Flattened(stmts) => {
                for stmt in stmts {
                    self.add(stmt, &mut Vec::new());
                }
            }
        }
    }

    fn open(&mut self, line: ParsedLine, errors: &mut Vec<SyntaxError>) {
        // Frames beyond the limit are all TooDeep, so the real depth is the smaller of the
        // stack height and the limit.
        let real_depth = self.stack.len().min(MAX_BLOCK_DEPTH);
        let mut line = line;
        let kind = std::mem::replace(&mut line.kind, LineKind::Do);
        let frame_kind = if real_depth >= MAX_BLOCK_DEPTH {
            if !self.reported_too_deep {
                self.reported_too_deep = true;
                errors.push(
                    SyntaxError::new(
                        Code::NestingTooDeep,
                        "blocks nested too deeply",
                        line.head,
                        format!("more than {MAX_BLOCK_DEPTH} nested blocks"),
                    )
                    .with_help("move the inner blocks into a program of their own and CALL it"),
                );
            }
            FrameKind::TooDeep {
                do_block: matches!(kind, LineKind::Do),
            }
        } else {
            match kind {
                LineKind::If(condition) => FrameKind::If {
                    condition,
                    then_part: None,
                },
                LineKind::While(condition) => FrameKind::While { condition },
                LineKind::For {
                    variable,
                    from,
                    to,
                    step,
                } => FrameKind::For {
                    variable,
                    from,
                    to,
                    step,
                },
                LineKind::Case(selector) => FrameKind::Case {
                    selector,
                    leading: Vec::new(),
                    arms: Vec::new(),
                    current: None,
                    any: None,
                },
                _ => FrameKind::Do,
            }
        };
        self.stack.push(Frame {
            kind: frame_kind,
            opener: line,
            body: Vec::new(),
        });
    }

    fn else_line(&mut self, line: ParsedLine, errors: &mut Vec<SyntaxError>) {
        if let Some(Frame {
            kind: FrameKind::If { then_part, .. },
            body,
            opener,
        }) = self.stack.last_mut()
        {
            if let Some((_, first_else)) = then_part {
                errors.push(
                    SyntaxError::new(
                        Code::MisplacedElse,
                        "second `ELSE` in one IF",
                        line.head,
                        "second ELSE",
                    )
                    .with_secondary(first_else.span, "first ELSE")
                    .with_secondary(opener.head, "of this IF")
                    .with_help("an IF has at most one ELSE; nest another IF inside it"),
                );
                return;
            }
            *then_part = Some((std::mem::take(body), line.clause()));
            return;
        }
        let error = SyntaxError::new(
            Code::MisplacedElse,
            "`ELSE` outside an IF block",
            line.head,
            "no IF is open here",
        )
        .with_help("ELSE belongs between `IF c THEN` and its `END`");
        errors.push(self.with_open_block_label(error, |word| format!("inside this {word}")));
        self.add(error_stmt(&line), &mut Vec::new());
    }

    fn case_arm(&mut self, line: ParsedLine, errors: &mut Vec<SyntaxError>) {
        let is_any = matches!(line.kind, LineKind::Any);
        let word = if is_any { "ANY" } else { "VALUE" };
        if let Some(Frame {
            kind: FrameKind::Case {
                arms, current, any, ..
            },
            body,
            opener,
        }) = self.stack.last_mut()
        {
            // Close the arm being filled.
            if let Some((values, clause)) = current.take() {
                let arm_body = std::mem::take(body);
                match values {
                    Some(values) => arms.push(CaseArm {
                        values,
                        line: clause,
                        body: arm_body,
                    }),
                    None => {
                        *any = Some(AnyArm {
                            line: clause,
                            body: arm_body,
                        })
                    }
                }
            }
            if let Some(any_arm) = any {
                errors.push(
                    SyntaxError::new(
                        Code::MisplacedCaseArm,
                        format!("`{word}` after the `ANY` arm"),
                        line.head,
                        "after ANY",
                    )
                    .with_secondary(any_arm.line.span, "ANY arm here")
                    .with_secondary(opener.head, "of this CASE")
                    .with_help("ANY must be the last arm of a CASE"),
                );
            }
            let clause = line.clause();
            *current = Some(match line.kind {
                LineKind::Value(values) => (Some(values), clause),
                _ => (None, clause),
            });
            return;
        }
        let error = SyntaxError::new(
            Code::MisplacedCaseArm,
            format!("`{word}` outside a CASE block"),
            line.head,
            "no CASE is open here",
        )
        .with_help(format!("{word} arms go between `CASE e OF` and its `END`"));
        errors.push(self.with_open_block_label(error, |word| format!("inside this {word}")));
        self.add(error_stmt(&line), &mut Vec::new());
    }

    /// A "no such block open here" error, with a secondary label on the innermost block that is
    /// open (worded by `label` from its keyword), if any.
    fn with_open_block_label(
        &self,
        error: SyntaxError,
        label: impl FnOnce(&str) -> String,
    ) -> SyntaxError {
        match self.stack.last() {
            Some(frame) => error.with_secondary(frame.opener.head, label(frame.kind.word())),
            None => error,
        }
    }

    fn end_line(&mut self, line: ParsedLine, errors: &mut Vec<SyntaxError>) {
        let Some(frame) = self.stack.pop() else {
            errors.push(
                SyntaxError::new(
                    Code::UnmatchedEnd,
                    "`END` without an open block",
                    line.head,
                    "nothing to close",
                )
                .with_help("END closes IF, WHILE, FOR and CASE blocks; `.END` ends the program"),
            );
            self.add(error_stmt(&line), &mut Vec::new());
            return;
        };
        if matches!(frame.kind, FrameKind::Do) {
            errors.push(
                SyntaxError::new(
                    Code::MismatchedEnd,
                    "`END` closes a DO block, which ends with `UNTIL`",
                    line.head,
                    "expected `UNTIL condition`",
                )
                .with_secondary(frame.opener.head, "DO opened here")
                .with_help("write `UNTIL condition` to end a DO loop"),
            );
        }
        let stmt = close(frame, line.clause(), None, errors);
        self.add_closed(stmt);
    }

    fn until_line(&mut self, line: ParsedLine, errors: &mut Vec<SyntaxError>) {
        let Some(do_index) = self.stack.iter().rposition(|frame| {
            matches!(
                frame.kind,
                FrameKind::Do | FrameKind::TooDeep { do_block: true }
            )
        }) else {
            let error = SyntaxError::new(
                Code::UnmatchedUntil,
                "`UNTIL` without an open DO block",
                line.head,
                "no DO is open here",
            )
            .with_help("a DO loop is `DO` ... `UNTIL condition`; a guarded motion puts UNTIL on the motion's line");
            errors.push(self.with_open_block_label(error, |word| format!("this {word} is open")));
            self.add(error_stmt(&line), &mut Vec::new());
            return;
        };
        // Blocks opened inside the DO and not closed: report, close them here.
        while self.stack.len() > do_index + 1 {
            let Some(frame) = self.stack.pop() else { break };
            let word = frame.kind.word();
            if !matches!(frame.kind, FrameKind::TooDeep { .. }) {
                errors.push(
                    SyntaxError::new(
                        Code::UnclosedBlock,
                        format!("`{word}` without `END` inside a DO loop"),
                        frame.opener.head,
                        format!("this {word} is never closed"),
                    )
                    .with_secondary(line.head, "the DO loop ends here")
                    .with_help(format!("add `END` before the UNTIL to close the {word}")),
                );
            }
            let clause = ClauseLine {
                label: None,
                span: Span::at(line.span.start),
                comment: None,
            };
            let stmt = close(frame, clause, None, errors);
            self.add_closed(stmt);
        }
        let Some(frame) = self.stack.pop() else {
            return;
        };
        let clause = line.clause();
        let condition = match line.kind {
            LineKind::Until(condition) => condition,
            _ => Expr::new(ExprKind::Error, line.head),
        };
        let stmt = close(frame, clause, Some(condition), errors);
        self.add_closed(stmt);
    }
}

enum ClosedBlock {
    Stmt(Box<Stmt>),
    Flattened(Vec<Stmt>),
}

fn simple_stmt(line: ParsedLine) -> Stmt {
    let kind = match line.kind {
        LineKind::Simple(kind) => kind,
        _ => StmtKind::Error { body: Vec::new() },
    };
    Stmt {
        label: line.label,
        kind,
        span: line.span,
        comment: line.comment,
    }
}

fn error_stmt(line: &ParsedLine) -> Stmt {
    Stmt {
        label: line.label,
        kind: StmtKind::Error { body: Vec::new() },
        span: line.span,
        comment: line.comment.clone(),
    }
}

/// Builds the statement of a closed block. `until` is the condition of an `UNTIL` line.
fn close(
    frame: Frame,
    end: ClauseLine,
    until: Option<Expr>,
    _errors: &mut [SyntaxError],
) -> ClosedBlock {
    let Frame { kind, opener, body } = frame;
    let span = Span::new(opener.span.start, end.span.end.max(opener.span.end));
    let kind = match kind {
        FrameKind::TooDeep { .. } => return ClosedBlock::Flattened(body),
        FrameKind::If {
            condition,
            then_part,
        } => match then_part {
            Some((then_body, else_line)) => StmtKind::If {
                condition,
                then_body,
                else_body: Some((else_line, body)),
                end,
            },
            None => StmtKind::If {
                condition,
                then_body: body,
                else_body: None,
                end,
            },
        },
        FrameKind::While { condition } => StmtKind::While {
            condition,
            body,
            end,
        },
        FrameKind::Do => match until {
            Some(condition) => StmtKind::DoUntil {
                body,
                condition,
                until: end,
            },
            // A DO closed by END or by the end of the program (reported).
            None => StmtKind::Error { body },
        },
        FrameKind::For {
            variable,
            from,
            to,
            step,
        } => StmtKind::For {
            variable,
            from,
            to,
            step,
            body,
            end,
        },
        FrameKind::Case {
            selector,
            leading,
            mut arms,
            current,
            mut any,
        } => {
            if let Some((values, clause)) = current {
                match values {
                    Some(values) => arms.push(CaseArm {
                        values,
                        line: clause,
                        body,
                    }),
                    None => any = Some(AnyArm { line: clause, body }),
                }
            }
            StmtKind::Case {
                selector,
                leading,
                arms,
                any,
                end,
            }
        }
    };
    ClosedBlock::Stmt(Box::new(Stmt {
        label: opener.label,
        kind,
        span,
        comment: opener.comment,
    }))
}
