//! The V+ statements whose keyword is a plain name in RPL (not reserved, so programs may keep
//! variables of those names): TIMER, CALLS, EXIT, NEXT, EXECUTE, ABORT, KILL, SET.EVENT,
//! CLEAR.EVENT, WAIT.EVENT, RELEASE, ATTACH, DETACH, SELECT, ENABLE, DISABLE, SWITCH,
//! PARAMETER, CALIBRATE, BRAKE, ESTOP (V+ Language Reference Guide, under each name). A line
//! starting with one of these words followed by `=` or `[` is an assignment instead.

use super::error::{Code, SyntaxError};
use super::line::run_line;
use super::stmt::{Builder, LineKind, error_expr};
use crate::ast::*;
use crate::lexer::{Token, Word};

/// The statement words of this module, in upper case.
pub const VPLUS_STATEMENTS: &[&str] = &[
    "TIMER",
    "CALLS",
    "EXIT",
    "NEXT",
    "EXECUTE",
    "ABORT",
    "KILL",
    "SET.EVENT",
    "CLEAR.EVENT",
    "WAIT.EVENT",
    "RELEASE",
    "ATTACH",
    "DETACH",
    "SELECT",
    "ENABLE",
    "DISABLE",
    "SWITCH",
    "PARAMETER",
    "CALIBRATE",
    "BRAKE",
    "ESTOP",
];

/// The tokens of one statement's operands.
pub(super) type Tokens<'t, 'src> = &'t [(Token<'src>, Span)];

/// The index of the `)` matching the `(` at `open` (the V+ and I/O statements' unit
/// operands, `(lun, mode)`).
pub(super) fn matching_paren(tokens: &[(Token<'_>, Span)], open: usize) -> Option<usize> {
    let mut depth = 0usize;
    for (index, (token, _)) in tokens.iter().enumerate().skip(open) {
        match token {
            Token::LParen => depth += 1,
            Token::RParen => {
                depth = depth.checked_sub(1)?;
                if depth == 0 {
                    return Some(index);
                }
            }
            _ => {}
        }
    }
    None
}

impl<'t, 'src: 't> Builder<'_, 't, 'src> {
    /// `word` (upper case, one of [`VPLUS_STATEMENTS`]) with its operands `rest`.
    pub(super) fn vplus_statement(&mut self, word: &str, rest: Tokens<'t, 'src>) -> LineKind {
        use SystemStmt as Sys;
        let kind = match word {
            "TIMER" => match self.equation(rest, "TIMER n = seconds") {
                Some((timer, value)) => StmtKind::System(Sys::Timer { timer, value }),
                None => error(),
            },
            "CALLS" => self.calls(rest),
            "EXIT" | "NEXT" => self.loop_jump(word, rest),
            "EXECUTE" => self.execute(rest),
            "ABORT" | "KILL" | "RELEASE" => {
                let task = self.at_most_one(word, rest, &format!("{word} [task]"));
                StmtKind::System(match word {
                    "ABORT" => Sys::Abort { task },
                    "KILL" => Sys::Kill { task },
                    _ => Sys::Release { task },
                })
            }
            "SET.EVENT" | "CLEAR.EVENT" => {
                // The flag operand is not used by V+; the processor must be this one.
                let mut args =
                    self.operand_list(word, rest, 0, 3, &format!("{word} task, flag, processor"));
                StmtKind::System(Sys::Event {
                    set: word == "SET.EVENT",
                    task: args.first_mut().and_then(Option::take),
                })
            }
            "WAIT.EVENT" => {
                let mut args = self.operand_list(word, rest, 0, 2, "WAIT.EVENT mask, timeout");
                let timeout = args.get_mut(1).and_then(Option::take);
                StmtKind::System(Sys::WaitEvent {
                    mask: args.first_mut().and_then(Option::take),
                    timeout,
                })
            }
            "ATTACH" => self.attach(rest),
            "DETACH" => {
                let lun = if matches!(rest, [(Token::LParen, _), (Token::RParen, _)]) {
                    None
                } else {
                    self.at_most_one(word, rest, "DETACH (logical_unit)")
                };
                StmtKind::System(Sys::Detach { lun })
            }
            "SELECT" => match self.equation(rest, "SELECT ROBOT = unit") {
                Some((device, unit)) => match device.kind {
                    ExprKind::Variable(device) => StmtKind::System(Sys::Select { device, unit }),
                    _ => {
                        self.errors.push(
                            SyntaxError::new(
                                Code::InvalidOperand,
                                "expected a device type",
                                device.span,
                                "not ROBOT, VISION or FORCE",
                            )
                            .with_help("write SELECT ROBOT = 1"),
                        );
                        error()
                    }
                },
                None => error(),
            },
            "ENABLE" | "DISABLE" => {
                let usage = format!("{word} switch, ..., switch");
                let switches = self
                    .operand_list(word, rest, 1, usize::MAX, &usage)
                    .into_iter()
                    .flatten()
                    .collect();
                StmtKind::System(Sys::Enable {
                    on: word == "ENABLE",
                    switches,
                })
            }
            "SWITCH" => match self.equation(rest, "SWITCH name = value") {
                Some((switch, value)) => StmtKind::System(Sys::SetSwitch { switch, value }),
                None => error(),
            },
            "PARAMETER" => match self.equation(rest, "PARAMETER name = value") {
                Some((parameter, value)) => StmtKind::System(Sys::Parameter { parameter, value }),
                None => error(),
            },
            "CALIBRATE" => {
                let mut args = self.operand_list(word, rest, 0, 2, "CALIBRATE mode, status");
                let status = args
                    .get_mut(1)
                    .and_then(Option::take)
                    .map(|status| self.target(status, false));
                StmtKind::System(Sys::Calibrate {
                    mode: args.first_mut().and_then(Option::take),
                    status,
                })
            }
            "BRAKE" | "ESTOP" => {
                self.operand_list(word, rest, 0, 0, word);
                StmtKind::System(if word == "BRAKE" {
                    Sys::Brake
                } else {
                    Sys::EStop
                })
            }
            _ => error(),
        };
        LineKind::Simple(kind)
    }

    /// A V+ or I/O statement's operands carry no modifier (`ALWAYS`, `MMPS`) and no `UNTIL`:
    /// each one found is an error with the statement's usage.
    pub(super) fn refuse_modifiers_and_until(
        &mut self,
        operands: &super::line::Operands,
        word: &str,
        usage: &str,
    ) {
        if let Some((_, span)) = operands.modifiers.first() {
            self.errors.push(
                SyntaxError::new(
                    Code::InvalidModifier,
                    format!("`{word}` takes no modifier"),
                    *span,
                    "not allowed here",
                )
                .with_help(format!("usage: {usage}")),
            );
        }
        if let Some((span, _)) = &operands.until {
            self.errors.push(
                SyntaxError::new(
                    Code::UntilNotAllowed,
                    format!("`UNTIL` cannot guard `{word}`"),
                    *span,
                    "only a motion statement can end in UNTIL",
                )
                .with_help(format!("usage: {usage}")),
            );
        }
    }

    /// The generic operand list of a V+ statement, with its count checked.
    fn operand_list(
        &mut self,
        word: &str,
        rest: Tokens<'t, 'src>,
        min: usize,
        max: usize,
        usage: &str,
    ) -> Vec<Option<Expr>> {
        if rest.is_empty() {
            if min > 0 {
                self.count_error(word, 0, min, max, usage);
            }
            return Vec::new();
        }
        let (output, errors) =
            run_line!(self.parsers, operands, rest, self.end_of_line, self.errors);
        self.report_rich(errors);
        let Some(operands) = output else {
            return Vec::new();
        };
        self.refuse_modifiers_and_until(&operands, word, usage);
        let count = operands.args.len();
        if count < min || count > max {
            self.count_error(word, count, min, max, usage);
        }
        let mut args = operands.args;
        for arg in args.iter_mut().flatten() {
            super::format_spec::misplace(arg, || format!("an operand of {word}"), self.errors);
        }
        args
    }

    fn count_error(&mut self, word: &str, count: usize, min: usize, max: usize, usage: &str) {
        let wanted = if min == max {
            format!("{min}")
        } else if max == usize::MAX {
            format!("at least {min}")
        } else {
            format!("{min} to {max}")
        };
        self.errors.push(
            SyntaxError::new(
                Code::OperandCount,
                format!("`{word}` takes {wanted} operand(s), found {count}"),
                self.end_of_line,
                "here",
            )
            .with_secondary(self.head, "this statement")
            .with_help(format!("usage: {usage}")),
        );
    }

    fn at_most_one(&mut self, word: &str, rest: Tokens<'t, 'src>, usage: &str) -> Option<Expr> {
        self.operand_list(word, rest, 0, 1, usage)
            .into_iter()
            .next()
            .flatten()
    }

    /// `left = right`.
    fn equation(&mut self, rest: Tokens<'t, 'src>, usage: &str) -> Option<(Expr, Expr)> {
        let (output, errors) = run_line!(self.parsers, assign, rest, self.end_of_line, self.errors);
        if output.is_none() && errors.is_empty() {
            self.errors.push(
                SyntaxError::new(
                    Code::ExpectedToken,
                    "expected `name = value`",
                    self.end_of_line,
                    "here",
                )
                .with_help(format!("usage: {usage}")),
            );
        }
        self.report_rich(errors);
        output
    }

    /// `CALLS string(args)`: a final parenthesised list (after something) is the argument
    /// list, the expression before it names the program.
    fn calls(&mut self, rest: Tokens<'t, 'src>) -> StmtKind {
        let open = match rest.last() {
            Some((Token::RParen, _)) => (0..rest.len())
                .rev()
                .find(|&open| {
                    rest[open].0 == Token::LParen
                        && matching_paren(rest, open) == Some(rest.len() - 1)
                })
                .filter(|&open| open > 0),
            _ => None,
        };
        let (name_tokens, args) = match open {
            Some(open) => {
                let inside = &rest[open + 1..rest.len() - 1];
                let args = if inside.is_empty() {
                    Vec::new()
                } else {
                    let (output, errors) = run_line!(
                        self.parsers,
                        operands,
                        inside,
                        Span::at(rest[rest.len() - 1].1.start),
                        self.errors
                    );
                    self.report_rich(errors);
                    output.map(|operands| operands.args).unwrap_or_default()
                };
                (&rest[..open], args)
            }
            None => (rest, Vec::new()),
        };
        if name_tokens.is_empty() {
            self.count_error("CALLS", 0, 1, 1, "CALLS string(arguments)");
            return error();
        }
        let end = Span::at(name_tokens[name_tokens.len() - 1].1.end);
        let (output, errors) = run_line!(self.parsers, expr, name_tokens, end, self.errors);
        self.report_rich(errors);
        match output {
            Some(program) => StmtKind::Calls { program, args },
            None => error(),
        }
    }

    /// `EXIT [n]` / `NEXT [n]`: n a whole number literal of 1 or more (V+: "expressions and
    /// variables are not acceptable").
    fn loop_jump(&mut self, word: &str, rest: Tokens<'t, 'src>) -> StmtKind {
        let exit = word == "EXIT";
        let count = match rest {
            [] => 1,
            [(Token::Number(text), span)] => match text.parse::<u32>() {
                Ok(n) if n >= 1 => n,
                _ => {
                    self.bad_count(word, *span);
                    return error();
                }
            },
            [(_, first), .., (_, last)] | [(_, first @ last)] => {
                self.bad_count(word, first.to(*last));
                return error();
            }
        };
        StmtKind::LoopJump { exit, count }
    }

    fn bad_count(&mut self, word: &str, span: Span) {
        self.errors.push(
            SyntaxError::new(
                Code::InvalidOperand,
                format!("`{word}` takes a whole number of loops"),
                span,
                "expected a number such as 1 or 2",
            )
            .with_help(format!(
                "{word} n counts the enclosing FOR, WHILE and DO loops; a variable or expression is not allowed",
            )),
        );
    }

    /// `EXECUTE [/C] [task] program(args) [, cycles [, step [, priority[i]]]]`.
    fn execute(&mut self, rest: Tokens<'t, 'src>) -> StmtKind {
        let mut rest = rest;
        let mut conditional = false;
        if let [(Token::Slash, _), (Token::Word(Word::Name(c)), _), ..] = rest
            && c.eq_ignore_ascii_case("C")
        {
            conditional = true;
            rest = &rest[2..];
        }
        // The program is the first name after an operand (the task number), or the first
        // token when it is a name followed by `(`, `,` or the end.
        let starts_program = |index: usize| -> bool {
            matches!(rest[index].0, Token::Word(Word::Name(_)))
                && matches!(
                    rest.get(index + 1).map(|(token, _)| *token),
                    None | Some(Token::LParen) | Some(Token::Comma)
                )
        };
        let program_at = if !rest.is_empty() && starts_program(0) {
            Some(0)
        } else {
            (1..rest.len()).find(|&index| starts_program(index) && rest[index - 1].0.ends_operand())
        };
        let (task_tokens, after_task) = match program_at {
            Some(at) => (&rest[..at], &rest[at..]),
            None => {
                // No program: `EXECUTE 2` (the task's last program) or `EXECUTE 2, 5`.
                let comma = rest.iter().position(|(token, _)| *token == Token::Comma);
                match comma {
                    Some(at) => (&rest[..at], &rest[at..]),
                    None => (rest, &rest[rest.len()..]),
                }
            }
        };
        let task = if task_tokens.is_empty() {
            None
        } else {
            let end = Span::at(task_tokens[task_tokens.len() - 1].1.end);
            let (output, errors) = run_line!(self.parsers, expr, task_tokens, end, self.errors);
            self.report_rich(errors);
            Some(output.unwrap_or_else(|| error_expr(task_tokens[0].1)))
        };
        // `program(args)` runs to the first comma after its parentheses.
        let call_end = match after_task.first() {
            Some((Token::Word(Word::Name(_)), _)) => match after_task.get(1) {
                Some((Token::LParen, _)) => {
                    matching_paren(after_task, 1).map_or(after_task.len(), |close| close + 1)
                }
                _ => 1,
            },
            _ => 0,
        };
        let (program, args) = if call_end > 0 {
            let call_tokens = &after_task[..call_end];
            let end = Span::at(call_tokens[call_end - 1].1.end);
            let (output, errors) = run_line!(self.parsers, call, call_tokens, end, self.errors);
            self.report_rich(errors);
            match output {
                Some((program, args)) => (Some(program), args.unwrap_or_default()),
                None => return error(),
            }
        } else {
            (None, Vec::new())
        };
        let tail = &after_task[call_end..];
        let mut cycles = None;
        let mut step = None;
        match tail.first() {
            None => {}
            Some((Token::Comma, _)) => {
                let mut options = self.operand_list(
                    "EXECUTE",
                    &tail[1..],
                    0,
                    3,
                    "EXECUTE /C task program(arguments), cycles, step, priority[i]",
                );
                if let Some(Some(priority)) = options.get(2) {
                    self.errors.push(
                        SyntaxError::new(
                            Code::IgnoredOperand,
                            "EXECUTE's task priorities are ignored",
                            priority.span,
                            "RPL schedules tasks by its own priorities",
                        )
                        .warning()
                        .with_help("the task runs with the default priority of its number (V+ Language User's Guide, Table 2-4)"),
                    );
                }
                cycles = options.first_mut().and_then(Option::take);
                step = options.get_mut(1).and_then(Option::take);
            }
            Some((token, span)) => {
                self.errors.push(
                    SyntaxError::new(
                        Code::TrailingTokens,
                        format!("unexpected {token} after the program"),
                        *span,
                        "expected `,` or the end of the line",
                    )
                    .with_help("usage: EXECUTE /C task program(arguments), cycles, step"),
                );
                return error();
            }
        }
        StmtKind::System(SystemStmt::Execute {
            conditional,
            task,
            program,
            args,
            cycles,
            step,
        })
    }

    /// `ATTACH [(lun [, mode])] [$device]`.
    fn attach(&mut self, rest: Tokens<'t, 'src>) -> StmtKind {
        let (inside, after) = match rest.first() {
            Some((Token::LParen, _)) => match matching_paren(rest, 0) {
                Some(close) => (&rest[1..close], &rest[close + 1..]),
                None => (&rest[..0], rest),
            },
            _ => (&rest[..0], rest),
        };
        let mut units = if inside.is_empty() {
            Vec::new()
        } else {
            self.operand_list("ATTACH", inside, 0, 2, "ATTACH (lun, mode) $device")
        };
        let device = if after.is_empty() {
            None
        } else {
            let end = Span::at(after[after.len() - 1].1.end);
            let (output, errors) = run_line!(self.parsers, expr, after, end, self.errors);
            self.report_rich(errors);
            output
        };
        StmtKind::System(SystemStmt::Attach {
            lun: units.first_mut().and_then(Option::take),
            mode: units.get_mut(1).and_then(Option::take),
            device,
        })
    }
}

fn error() -> StmtKind {
    StmtKind::Error { body: Vec::new() }
}
