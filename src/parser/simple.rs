//! Building the simple statements from the generic operand shape, with operand count and
//! form checks.

use super::error::{Code, SyntaxError};
use super::line::Operands;
use super::stmt::{Builder, error_expr};
use crate::ast::*;
use crate::lexer::Kw;

impl<'t, 'src: 't> Builder<'_, 't, 'src> {
    pub(super) fn simple(&mut self, keyword: Kw, operands: Operands) -> StmtKind {
        use StmtKind as S;
        let Operands {
            mut args,
            modifiers,
            until,
        } = operands;
        if keyword != Kw::Type {
            let place = || format!("an operand of {keyword}");
            for arg in args.iter_mut().flatten() {
                super::format_spec::misplace(arg, place, self.errors);
            }
        }
        let motion = matches!(
            keyword,
            Kw::Move
                | Kw::Moves
                | Kw::MoveC
                | Kw::Appro
                | Kw::Appros
                | Kw::Depart
                | Kw::Departs
                | Kw::Draw
                | Kw::TDraw
                | Kw::Drive
                | Kw::Ready
        );
        if let Some((until_span, _)) = &until
            && !motion
        {
            self.errors.push(
                SyntaxError::new(
                    Code::UntilNotAllowed,
                    format!("`UNTIL` cannot guard `{keyword}`"),
                    *until_span,
                    "only a motion statement can end in UNTIL",
                )
                .with_secondary(self.head, "not a motion")
                .with_help("guard a motion (`MOVES p UNTIL SIG(1001)`), or wait with `WAIT cond`"),
            );
        }
        let allowed: &[Modifier] = match keyword {
            Kw::Speed => &[
                Modifier::Always,
                Modifier::Mmps,
                Modifier::Ips,
                Modifier::Monitor,
            ],
            Kw::Coarse | Kw::Fine => &[Modifier::Always],
            _ => &[],
        };
        for (modifier, span) in &modifiers {
            if !allowed.contains(modifier) {
                self.errors.push(
                    SyntaxError::new(
                        Code::InvalidModifier,
                        format!("`{keyword}` takes no `{}`", modifier_word(*modifier)),
                        *span,
                        "not allowed here",
                    )
                    .with_help("`ALWAYS` goes with SPEED, COARSE and FINE; `MMPS` with SPEED"),
                );
            }
        }
        let mut ops = Ops {
            args,
            keyword,
            head: self.head,
            end_of_line: self.end_of_line,
            errors: &mut *self.errors,
        };
        let until = until.map(|(_, condition)| condition);
        let with_motion = |motion: Motion| S::Motion { motion, until };
        match keyword {
            Kw::Move => {
                ops.count(1, 1, "MOVE location");
                with_motion(Motion::Move {
                    target: ops.required(0),
                })
            }
            Kw::Moves => {
                ops.count(1, 1, "MOVES location");
                with_motion(Motion::Moves {
                    target: ops.required(0),
                })
            }
            Kw::MoveC => {
                ops.count(2, 2, "MOVEC via, location");
                with_motion(Motion::MoveC {
                    via: ops.required(0),
                    target: ops.required(1),
                })
            }
            Kw::Appro | Kw::Appros => {
                ops.count(2, 2, "APPRO location, distance");
                with_motion(Motion::Appro {
                    target: ops.required(0),
                    distance: ops.required(1),
                    straight: keyword == Kw::Appros,
                })
            }
            Kw::Depart | Kw::Departs => {
                ops.count(1, 1, "DEPART distance");
                with_motion(Motion::Depart {
                    distance: ops.required(0),
                    straight: keyword == Kw::Departs,
                })
            }
            Kw::Draw | Kw::TDraw => {
                ops.count(1, 3, "DRAW dx, dy, dz");
                with_motion(Motion::Draw {
                    offsets: ops.take_all(),
                    tool: keyword == Kw::TDraw,
                })
            }
            Kw::Drive => {
                ops.count(3, 3, "DRIVE joint, change, speed");
                with_motion(Motion::Drive {
                    joint: ops.required(0),
                    change: ops.required(1),
                    speed: ops.required(2),
                })
            }
            Kw::Ready => {
                ops.count(0, 0, "READY");
                with_motion(Motion::Ready)
            }
            Kw::Break => {
                ops.count(0, 0, "BREAK");
                S::Break
            }
            Kw::Delay => {
                ops.count(1, 1, "DELAY seconds");
                S::Delay {
                    seconds: ops.required(0),
                }
            }
            Kw::Speed => {
                ops.count(1, 2, "SPEED n [, r] [MMPS] [ALWAYS]");
                S::Speed {
                    speed: ops.required(0),
                    rotation: ops.optional(1),
                    modifiers: modifiers.iter().map(|(modifier, _)| *modifier).collect(),
                }
            }
            Kw::Accel => {
                // `ACCEL (profile)` alone has no operand left; `ACCEL` alone is an error.
                if self.accel_profile.is_none() {
                    ops.count(1, 2, "ACCEL [(profile)] accel [, decel]");
                } else {
                    ops.count(0, 2, "ACCEL [(profile)] accel [, decel]");
                }
                S::Accel {
                    profile: self.accel_profile.take(),
                    accel: ops.optional(0),
                    decel: ops.optional(1),
                }
            }
            Kw::Lefty | Kw::Righty | Kw::Above | Kw::Below | Kw::Flip | Kw::NoFlip => {
                ops.count(0, 0, keyword.as_str());
                S::Config(match keyword {
                    Kw::Lefty => Config::Lefty,
                    Kw::Righty => Config::Righty,
                    Kw::Above => Config::Above,
                    Kw::Below => Config::Below,
                    Kw::Flip => Config::Flip,
                    _ => Config::NoFlip,
                })
            }
            Kw::Tool => {
                ops.count(1, 1, "TOOL location");
                S::Tool {
                    location: ops.required(0),
                }
            }
            Kw::Base => {
                ops.count(1, 4, "BASE dx, dy, dz, rz  or  BASE location");
                S::Base {
                    args: ops.take_all(),
                }
            }
            Kw::Coarse | Kw::Fine => {
                ops.count(0, 1, "COARSE [tolerance] [ALWAYS]");
                S::Tolerance {
                    fine: keyword == Kw::Fine,
                    tolerance: ops.optional(0),
                    always: modifiers
                        .iter()
                        .any(|(modifier, _)| *modifier == Modifier::Always),
                }
            }
            Kw::Open | Kw::Close | Kw::OpenI | Kw::CloseI => {
                ops.count(0, 1, "OPEN [width]");
                let op = match keyword {
                    Kw::Open => GripperOp::Open,
                    Kw::Close => GripperOp::Close,
                    Kw::OpenI => GripperOp::OpenI,
                    _ => GripperOp::CloseI,
                };
                S::Gripper {
                    op,
                    width: ops.optional(0),
                }
            }
            Kw::Relax | Kw::RelaxI => {
                ops.count(0, 0, keyword.as_str());
                S::Gripper {
                    op: if keyword == Kw::Relax {
                        GripperOp::Relax
                    } else {
                        GripperOp::RelaxI
                    },
                    width: None,
                }
            }
            Kw::Grasp => {
                ops.count(1, 2, "GRASP min_width [, label]");
                S::Grasp {
                    min_width: ops.required(0),
                    label: ops.label(1),
                }
            }
            Kw::Signal => {
                ops.count(1, usize::MAX, "SIGNAL n, -m, ...");
                S::Signal {
                    signals: ops.take_all().into_iter().flatten().collect(),
                }
            }
            Kw::Wait => {
                ops.count(0, 1, "WAIT [condition]");
                S::Wait {
                    condition: ops.optional(0),
                }
            }
            Kw::React | Kw::ReactI => {
                ops.count(2, 3, "REACT signal, program [, priority]");
                S::React {
                    signal: ops.required(0),
                    program: ops.program(1),
                    priority: ops.optional(2),
                    immediate: keyword == Kw::ReactI,
                }
            }
            Kw::Ignore => {
                ops.count(1, 1, "IGNORE signal");
                S::Ignore {
                    signal: ops.required(0),
                }
            }
            Kw::ReactE => {
                ops.count(1, 1, "REACTE program");
                S::ReactE {
                    program: ops.program(0),
                }
            }
            Kw::Lock => {
                ops.count(1, 1, "LOCK priority");
                S::Lock {
                    priority: ops.required(0),
                }
            }
            Kw::Goto => {
                ops.count(1, 1, "GOTO label");
                match ops.label(0) {
                    Some(target) => S::Goto { target },
                    None => S::Error { body: Vec::new() },
                }
            }
            Kw::Return => {
                ops.count(0, 0, "RETURN");
                S::Return
            }
            Kw::Type => S::Type {
                items: ops.take_all(),
            },
            Kw::Prompt => {
                ops.count(2, usize::MAX, "PROMPT [\"text\"], variable, ...");
                let text = ops.optional(0);
                let count = ops.args.len();
                let variables: Vec<Expr> = (1..count).map(|index| ops.required(index)).collect();
                let targets: Vec<Target> = variables
                    .into_iter()
                    .map(|variable| self.target(variable, false))
                    .collect();
                if targets.len() > 1
                    && let Some(string) = targets.iter().find(|target| {
                        target.name().map(|n| n.sigil) == Some(crate::ast::Sigil::String)
                    })
                {
                    self.errors.push(
                        SyntaxError::new(
                            Code::InvalidOperand,
                            "a string variable must be PROMPT's only variable",
                            string.span,
                            "in a list of variables",
                        )
                        .with_help("PROMPT reads either one string variable (the whole line) or real variables (one number each)"),
                    );
                }
                S::Prompt { text, targets }
            }
            Kw::Here => {
                ops.count(1, 1, "HERE location");
                let target = ops.required(0);
                S::Here {
                    target: self.target(target, false),
                }
            }
            Kw::Pause => {
                ops.count(0, 0, "PAUSE");
                S::Pause
            }
            Kw::Halt => {
                ops.count(0, 0, "HALT");
                S::Halt
            }
            Kw::Stop => {
                ops.count(0, 0, "STOP");
                S::Stop
            }
            Kw::Fail => {
                ops.count(0, 1, "FAIL \"message\"");
                S::Fail {
                    message: ops.optional(0),
                }
            }
            // Block keywords and the other special forms are dispatched before this.
            _ => S::Error { body: Vec::new() },
        }
    }
}

fn modifier_word(modifier: Modifier) -> &'static str {
    match modifier {
        Modifier::Always => "ALWAYS",
        Modifier::Mmps => "MMPS",
        Modifier::Ips => "IPS",
        Modifier::Monitor => "MONITOR",
    }
}

/// Operand access with count and form checks.
struct Ops<'e> {
    args: Vec<Option<Expr>>,
    keyword: Kw,
    head: Span,
    end_of_line: Span,
    errors: &'e mut Vec<SyntaxError>,
}

impl Ops<'_> {
    fn count(&mut self, min: usize, max: usize, usage: &str) {
        let count = self.args.len();
        if count >= min && count <= max {
            return;
        }
        let (message, span, label) = if count < min {
            (
                format!(
                    "`{}` needs {} operand{}, found {count}",
                    self.keyword,
                    at_least(min, max),
                    plural(min)
                ),
                self.end_of_line,
                "more operands expected here".to_string(),
            )
        } else {
            let first_extra = self.args[max..]
                .iter()
                .flatten()
                .map(|expr| expr.span)
                .reduce(Span::to)
                .unwrap_or(self.end_of_line);
            (
                format!(
                    "`{}` takes {} operand{}, found {count}",
                    self.keyword,
                    at_most(min, max),
                    plural(max)
                ),
                first_extra,
                "extra operand".to_string(),
            )
        };
        self.errors.push(
            SyntaxError::new(Code::OperandCount, message, span, label)
                .with_secondary(self.head, "this statement")
                .with_help(format!("usage: {usage}")),
        );
    }

    fn optional(&mut self, index: usize) -> Option<Expr> {
        self.args.get_mut(index).and_then(Option::take)
    }

    fn required(&mut self, index: usize) -> Expr {
        match self.args.get_mut(index) {
            Some(slot) => match slot.take() {
                Some(expr) => expr,
                None => {
                    self.errors.push(
                        SyntaxError::new(
                            Code::ExpectedExpression,
                            format!("operand {} of `{}` is empty", index + 1, self.keyword),
                            self.head,
                            "this statement",
                        )
                        .with_help("only some operands (of ACCEL, BASE, DRAW, TYPE and CALL) may be left out"),
                    );
                    error_expr(self.head)
                }
            },
            // Already reported by `count`.
            None => error_expr(self.end_of_line),
        }
    }

    fn take_all(&mut self) -> Vec<Option<Expr>> {
        std::mem::take(&mut self.args)
    }

    fn label(&mut self, index: usize) -> Option<LabelRef> {
        let expr = self.optional(index)?;
        match expr.kind {
            ExprKind::Number(value) if value.fract() == 0.0 && (0.0..=65535.0).contains(&value) => {
                Some(LabelRef {
                    value: value as u32,
                    span: expr.span,
                })
            }
            _ => {
                self.errors.push(
                    SyntaxError::new(
                        Code::InvalidLabel,
                        "expected a step label",
                        expr.span,
                        "expected an integer from 0 to 65535",
                    )
                    .with_help("labels are the integers written at the start of a line"),
                );
                None
            }
        }
    }

    fn program(&mut self, index: usize) -> Name {
        let expr = self.required(index);
        match expr.kind {
            ExprKind::Variable(name) => name,
            ExprKind::Error => Name::new("", expr.span),
            _ => {
                self.errors.push(
                    SyntaxError::new(
                        Code::InvalidOperand,
                        "expected a program name",
                        expr.span,
                        "not a program name",
                    )
                    .with_help("write the name of the program to call, without arguments"),
                );
                Name::new("", expr.span)
            }
        }
    }
}

fn at_least(min: usize, max: usize) -> String {
    if min == max {
        min.to_string()
    } else {
        format!("at least {min}")
    }
}

fn at_most(min: usize, max: usize) -> String {
    if min == max {
        max.to_string()
    } else {
        format!("at most {max}")
    }
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}
