//! Expression evaluation: values from the value layer, variables from the scopes, machine
//! functions from the controller. A value-layer error is placed on the operand or argument it
//! names, else on the whole expression.

use crate::ast::{BinaryOp as AstBinary, UnaryOp as AstUnary};
use crate::ast::{Constant, Expr, ExprKind};
use crate::geometry::Pose;
use crate::interp::engine::Engine;
use crate::interp::error::ValueError;
use crate::interp::functions::{
    EncodeItem, FormatSpec, FunctionKind, MachineState, SpeedSetting, call_machine_of, call_pure,
    lookup,
};
use crate::interp::ops::{self, BinaryOp, UnaryOp};
use crate::interp::runtime_error::RuntimeError;
use crate::interp::scope::{Binding, Var};
use crate::interp::value::Value;
use crate::sim::Controller;

/// The machine state functions read, over the controller.
struct StateView<'a> {
    controller: &'a Controller,
    triggered: bool,
    timers: &'a crate::interp::exec::system::Timers,
}

impl MachineState for StateView<'_> {
    fn here(&self) -> Result<Pose, ValueError> {
        Ok(self.controller.here())
    }

    fn signal(&self, number: i64) -> Result<bool, ValueError> {
        Ok(self.controller.signals().is_on(number))
    }

    fn timer(&self, number: i64) -> Result<f64, ValueError> {
        self.timers.read(number, self.controller)
    }

    fn speed(&self, setting: SpeedSetting) -> f64 {
        let settings = self.controller.settings();
        match setting {
            SpeedSetting::Monitor => settings.monitor_speed,
            SpeedSetting::Program => settings.next_speed().percent,
        }
    }

    fn hand_opening(&self) -> f64 {
        self.controller.gripper().opening()
    }

    fn held(&self) -> bool {
        self.controller.world().held_reading()
    }

    fn force(&self) -> f64 {
        self.controller.world().force_reading()
    }

    fn proximity(&self) -> f64 {
        self.controller.proximity()
    }

    fn triggered(&self) -> bool {
        self.triggered
    }

    fn is_defined(&self, _name: &str, _index: Option<&[f64]>) -> Result<bool, ValueError> {
        // DEFINED is resolved by the engine itself.
        Ok(false)
    }
}

fn binary_op(op: AstBinary) -> BinaryOp {
    match op {
        AstBinary::Or => BinaryOp::Or,
        AstBinary::Xor => BinaryOp::Xor,
        AstBinary::And => BinaryOp::And,
        AstBinary::Eq => BinaryOp::Eq,
        AstBinary::Ne => BinaryOp::Ne,
        AstBinary::Lt => BinaryOp::Lt,
        AstBinary::Gt => BinaryOp::Gt,
        AstBinary::Le => BinaryOp::Le,
        AstBinary::Ge => BinaryOp::Ge,
        AstBinary::Add => BinaryOp::Add,
        AstBinary::Sub => BinaryOp::Sub,
        AstBinary::BitOr => BinaryOp::BOr,
        AstBinary::BitXor => BinaryOp::BXor,
        AstBinary::Mul => BinaryOp::Mul,
        AstBinary::Div => BinaryOp::Div,
        AstBinary::Mod => BinaryOp::Mod,
        AstBinary::BitAnd => BinaryOp::BAnd,
        AstBinary::Pow => BinaryOp::Pow,
        AstBinary::Compose => BinaryOp::Compose,
    }
}

/// The span an error of the value layer belongs to: the operand or argument it names.
pub(crate) fn place(err: ValueError, expr: &Expr) -> RuntimeError {
    let span = match (&expr.kind, err.argument()) {
        (ExprKind::Binary { lhs, rhs, .. }, Some(i)) => {
            if i == 0 {
                lhs.span
            } else {
                rhs.span
            }
        }
        (ExprKind::Unary { operand, .. }, Some(_)) => operand.span,
        (ExprKind::Call { args, .. }, Some(i)) if i < args.len() => args[i].span,
        (ExprKind::Element { indices, .. }, Some(i)) if i < indices.len() => indices[i].span,
        _ => expr.span,
    };
    RuntimeError::new(err, span)
}

impl Engine {
    /// Evaluates an expression in the current frame.
    pub fn eval(&mut self, expr: &Expr) -> Result<Value, RuntimeError> {
        match &expr.kind {
            ExprKind::Number(x) | ExprKind::Radix { value: x, .. } => Ok(Value::Real(*x)),
            ExprKind::String(s) => Ok(Value::Str(s.clone())),
            ExprKind::Constant(c) => Ok(Value::Real(match c {
                Constant::True | Constant::On => -1.0,
                Constant::False | Constant::Off => 0.0,
                Constant::Pi => std::f64::consts::PI,
            })),
            ExprKind::Variable(name) => {
                let value = match self.lookup(&name.key) {
                    Some(binding) => binding.read(&name.text).map_err(|e| place(e, expr))?,
                    None => None,
                };
                value.ok_or_else(|| {
                    RuntimeError::new(
                        ValueError::UndefinedValue {
                            name: name.text.clone(),
                        },
                        expr.span,
                    )
                })
            }
            ExprKind::Element { array, indices } => {
                let index = self.eval_indices(indices)?;
                let undefined = || {
                    let list: Vec<String> = index
                        .iter()
                        .map(|i| crate::interp::value::format_real(*i))
                        .collect();
                    RuntimeError::new(
                        ValueError::UndefinedValue {
                            name: format!("{}[{}]", array.text, list.join(",")),
                        },
                        expr.span,
                    )
                };
                match self.lookup(&array.key) {
                    Some(Binding::Var(cell)) => match &*cell.borrow() {
                        Var::Array(a) => match a.is_defined(&index).map_err(|e| place(e, expr))? {
                            true => a.get(&index).cloned().map_err(|e| place(e, expr)),
                            false => Err(undefined()),
                        },
                        Var::Scalar(None) => Err(undefined()),
                        Var::Scalar(Some(_)) => Err(RuntimeError::new(
                            crate::interp::scope::not_array(&array.text),
                            array.span,
                        )),
                    },
                    Some(Binding::Element(..)) => Err(RuntimeError::new(
                        crate::interp::scope::not_array(&array.text),
                        array.span,
                    )),
                    None => Err(undefined()),
                }
            }
            ExprKind::WholeArray(name) => Err(RuntimeError::new(
                crate::interp::scope::not_scalar(&name.text),
                expr.span,
            )),
            ExprKind::Paren(inner) => self.eval(inner),
            ExprKind::Unary { op, operand, .. } => {
                let value = self.eval(operand)?;
                let op = match op {
                    AstUnary::Neg => UnaryOp::Neg,
                    AstUnary::Not => UnaryOp::Not,
                };
                ops::unary(op, &value).map_err(|e| place(e, expr))
            }
            ExprKind::Binary { op, lhs, rhs, .. } => {
                let left = self.eval(lhs)?;
                let right = self.eval(rhs)?;
                ops::binary(binary_op(*op), &left, &right).map_err(|e| place(e, expr))
            }
            ExprKind::Shift { location, offsets } => {
                let mut args = vec![self.eval(location)?];
                for offset in offsets {
                    args.push(match offset {
                        Some(e) => self.eval(e)?,
                        None => Value::Real(0.0),
                    });
                }
                call_pure("SHIFT", &args, &mut self.rng)
                    .map_err(|e| RuntimeError::new(e, expr.span))
            }
            ExprKind::Call { function, args, .. } => {
                // The table's look-up ignores case: no upper-case copy of the name.
                let Some(info) = lookup(&function.text) else {
                    let upper = function.text.to_ascii_uppercase();
                    if crate::parser::UNSUPPORTED_FUNCTIONS.contains(&upper.as_str()) {
                        // Loaded with a warning; the program depends on its value.
                        return Err(RuntimeError::new(
                            crate::interp::RuntimeErrorKind::Unsupported {
                                keyword: format!("the V+ function {upper}"),
                            },
                            function.span,
                        ));
                    }
                    return Err(RuntimeError::new(
                        ValueError::UnknownFunction {
                            name: function.text.clone(),
                        },
                        function.span,
                    ));
                };
                if info.kind == FunctionKind::Special {
                    return match info.name {
                        "LAST" => self.last_index(args),
                        "SWITCH" | "PARAMETER" => self.system_name_function(info.name, args, expr),
                        "$DECODE" => self.decode(args, expr),
                        _ => self.defined(args, expr),
                    };
                }
                if info.name == "$ENCODE" {
                    let items = self.encode_items(args)?;
                    return crate::interp::functions::encode(&items)
                        .and_then(|text| Value::Str(text).checked("$ENCODE"))
                        .map_err(|e| place(e, expr));
                }
                let mut values = Vec::with_capacity(args.len());
                for arg in args {
                    values.push(self.eval(arg)?);
                }
                if matches!(info.name, "IOSTAT" | "GETC") {
                    return self.io_function(info.name, &values, expr);
                }
                if info.kind == FunctionKind::System {
                    return self.system_function(info, &values, expr);
                }
                let result = if info.kind == FunctionKind::Pure {
                    call_pure(info.name, &values, &mut self.rng)
                } else {
                    let view = StateView {
                        controller: &self.controller,
                        triggered: self.triggered,
                        timers: &self.timers,
                    };
                    call_machine_of(info, &values, &view)
                };
                result.map_err(|e| place(e, expr))
            }
            ExprKind::Error => Err(RuntimeError::new(
                ValueError::UnknownFunction {
                    name: "(syntax error)".into(),
                },
                expr.span,
            )),
            // The parser accepts a format only as a TYPE item or a $ENCODE argument, which
            // are read by `encode_items`.
            ExprKind::Format(_) => Err(RuntimeError::new(
                ValueError::UnknownFunction {
                    name: "(a format specifier outside TYPE and $ENCODE)".into(),
                },
                expr.span,
            )),
        }
    }

    /// The items of TYPE or `$ENCODE`: format specifiers as they are, the rest evaluated.
    pub(crate) fn encode_items<'a>(
        &mut self,
        items: impl IntoIterator<Item = &'a Expr>,
    ) -> Result<Vec<EncodeItem>, RuntimeError> {
        let mut out = Vec::new();
        for item in items {
            out.push(match &item.kind {
                ExprKind::Format(format) => EncodeItem::Format(format_spec(*format)),
                _ => EncodeItem::Value(self.eval(item)?),
            });
        }
        Ok(out)
    }

    /// Evaluates array indices to reals.
    pub(crate) fn eval_indices(&mut self, indices: &[Expr]) -> Result<Vec<f64>, RuntimeError> {
        let mut out = Vec::with_capacity(indices.len());
        for (i, index) in indices.iter().enumerate() {
            let value = self.eval(index)?;
            out.push(
                value
                    .as_real("array index", i)
                    .map_err(|e| RuntimeError::new(e, index.span))?,
            );
        }
        Ok(out)
    }

    /// A real operand.
    pub(crate) fn eval_real(&mut self, expr: &Expr, what: &str) -> Result<f64, RuntimeError> {
        let value = self.eval(expr)?;
        value
            .as_real(what, 0)
            .map_err(|e| RuntimeError::new(e, expr.span))
    }

    /// `DEFINED(x)`: whether a variable, element or array has a value; never an error for a
    /// name that does not exist.
    fn defined(&mut self, args: &[Expr], expr: &Expr) -> Result<Value, RuntimeError> {
        let Some(arg) = args.first() else {
            return Ok(Value::from_bool(false));
        };
        let answer = match &arg.kind {
            ExprKind::Variable(name) => match self.lookup(&name.key) {
                Some(Binding::Var(cell)) => match &*cell.borrow() {
                    Var::Scalar(v) => v.is_some(),
                    Var::Array(a) => !a.is_empty(),
                },
                Some(binding) => binding.read(&name.text).ok().flatten().is_some(),
                None => false,
            },
            ExprKind::WholeArray(name) => match self.lookup(&name.key) {
                Some(Binding::Var(cell)) => {
                    matches!(&*cell.borrow(), Var::Array(a) if !a.is_empty())
                }
                _ => false,
            },
            ExprKind::Element { array, indices } => {
                let index = self.eval_indices(indices)?;
                match self.lookup(&array.key) {
                    Some(Binding::Var(cell)) => match &*cell.borrow() {
                        Var::Array(a) => a.is_defined(&index).map_err(|e| place(e, expr))?,
                        _ => false,
                    },
                    _ => false,
                }
            }
            _ => {
                return Err(RuntimeError::new(
                    ValueError::BadArgument {
                        operation: "DEFINED".into(),
                        argument: 0,
                        reason: "is not a variable".into(),
                        help: "DEFINED takes a variable name, an element a[i] or an array a[]"
                            .into(),
                    },
                    arg.span,
                ));
            }
        };
        Ok(Value::from_bool(answer))
    }
}

/// The value layer's form of a format specifier: widths default to "as wide as needed",
/// decimals to 0, counts to 1.
pub(crate) fn format_spec(format: crate::ast::Format) -> FormatSpec {
    use crate::ast::FormatKind as K;
    let width = format.width.unwrap_or(0) as usize;
    let decimals = format.decimals.unwrap_or(0) as usize;
    let count = format.width.unwrap_or(1) as usize;
    match format.kind {
        K::Default => FormatSpec::Default,
        K::Fixed => FormatSpec::Fixed { width, decimals },
        K::Exponent => FormatSpec::Exponent { width, decimals },
        K::General => FormatSpec::General { width, decimals },
        K::Integer => FormatSpec::Integer { width },
        K::Hex => FormatSpec::Hex { width },
        K::Octal => FormatSpec::Octal { width },
        K::Spaces => FormatSpec::Spaces(count),
        K::NewLines => FormatSpec::NewLines(count),
        K::NoNewLine => FormatSpec::NoNewLine,
        K::Bell => FormatSpec::Bell(count),
    }
}
