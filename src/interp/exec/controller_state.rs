//! The controller's state from programs: ENABLE, DISABLE and SWITCH (system switches),
//! PARAMETER, CALIBRATE, BRAKE, ESTOP, and the functions SWITCH(name), PARAMETER(name) and
//! STATE(select) (V+ Language Reference Guide, under each name; the switches and parameters are
//! `sim::system`'s tables).

use crate::ast::{Expr, ExprKind, SystemStmt};
use crate::interp::engine::{Engine, Flow};
use crate::interp::error::ValueError;
use crate::interp::runtime_error::{RuntimeError, RuntimeErrorKind};
use crate::interp::value::Value;
use crate::sim::system::{Lookup, ParameterInfo, SwitchInfo, resolve_parameter, resolve_switch};

/// A switch or parameter operand: its name as written and its index expression, if any.
fn name_and_index(expr: &Expr) -> Option<(&str, Option<&Expr>)> {
    match &expr.kind {
        ExprKind::Variable(name) => Some((&name.text, None)),
        ExprKind::Element { array, indices } if indices.len() == 1 => {
            Some((&array.text, indices.first()))
        }
        _ => None,
    }
}

impl Engine {
    /// The switch an operand names, and its index (1-based; `None` for all).
    fn switch_operand(&mut self, expr: &Expr) -> Result<(SwitchInfo, Option<usize>), RuntimeError> {
        let Some((name, index)) = name_and_index(expr) else {
            return Err(not_a_name(expr, "switch"));
        };
        let info = match resolve_switch(name) {
            Lookup::Found(info) => info,
            Lookup::Unknown => return Err(unknown(expr, "switch", name, &[])),
            Lookup::Ambiguous(names) => return Err(unknown(expr, "switch", name, &names)),
        };
        let index = match index {
            Some(index) => Some(self.whole(index, "switch index")?.max(0) as usize),
            None => None,
        };
        Ok((info, index))
    }

    fn parameter_operand(&self, expr: &Expr) -> Result<ParameterInfo, RuntimeError> {
        let Some((name, _)) = name_and_index(expr) else {
            return Err(not_a_name(expr, "parameter"));
        };
        match resolve_parameter(name) {
            Lookup::Found(info) => Ok(info),
            Lookup::Unknown => Err(unknown(expr, "parameter", name, &[])),
            Lookup::Ambiguous(names) => Err(unknown(expr, "parameter", name, &names)),
        }
    }

    /// Sets a switch; POWER turns robot power on or off (on is refused during an emergency
    /// stop).
    fn set_switch(
        &mut self,
        info: SwitchInfo,
        index: Option<usize>,
        on: bool,
        expr: &Expr,
        line: u32,
    ) -> Result<(), RuntimeError> {
        if info.name == "POWER" {
            if !self.controller.set_power(on, line) {
                return Err(RuntimeError::new(
                    RuntimeErrorKind::EStop {
                        time: crate::interp::value::format_real(self.controller.time()),
                    },
                    expr.span,
                ));
            }
            return Ok(());
        }
        self.controller
            .system_mut()
            .set_switch(info.name, index, on);
        Ok(())
    }

    /// The controller-state statements of [`SystemStmt`]; `None` for the others.
    pub(crate) fn controller_statement(
        &mut self,
        system: &SystemStmt,
        span: crate::ast::Span,
        line: u32,
    ) -> Option<Result<Flow, RuntimeError>> {
        let result = (|| match system {
            SystemStmt::Enable { on, switches } => {
                for expr in switches {
                    let (info, index) = self.switch_operand(expr)?;
                    self.set_switch(info, index, *on, expr, line)?;
                }
                Ok(Flow::Next)
            }
            SystemStmt::SetSwitch { switch, value } => {
                let (info, index) = self.switch_operand(switch)?;
                let on = self.condition(value)?;
                self.set_switch(info, index, on, switch, line)?;
                Ok(Flow::Next)
            }
            SystemStmt::Parameter { parameter, value } => {
                let info = self.parameter_operand(parameter)?;
                let x = self.eval_real(value, "PARAMETER")?;
                self.controller.system_mut().set_parameter(info.name, x);
                Ok(Flow::Next)
            }
            SystemStmt::Calibrate { mode, status } => {
                let mode = match mode {
                    Some(expr) => self.whole(expr, "CALIBRATE mode")?,
                    None => 0,
                };
                // DRY.RUN: no effect (RG). Otherwise the robot must have power.
                let code = if self.controller.system().switch("DRY.RUN", None) {
                    1
                } else if !self.controller.system().power() {
                    RuntimeErrorKind::PowerOff.vplus_code()
                } else {
                    if mode >= 0 {
                        self.controller.system_mut().set_calibrated(true);
                    }
                    1
                };
                match status {
                    Some(status) => self.assign(status, Value::Real(f64::from(code)))?,
                    None if code != 1 => {
                        return Err(RuntimeError::new(RuntimeErrorKind::PowerOff, span));
                    }
                    None => {}
                }
                Ok(Flow::Next)
            }
            SystemStmt::Brake => {
                // A motion queued to blend out of the one braked starts from where it stops.
                self.controller.brake(line);
                Ok(Flow::Next)
            }
            SystemStmt::EStop => {
                self.controller.emergency_stop(line);
                Ok(Flow::Next)
            }
            _ => Ok(Flow::Stay),
        })();
        match result {
            Ok(Flow::Stay) => None,
            other => Some(other),
        }
    }

    /// `SWITCH(name)` and `PARAMETER(name)`: their argument is a name, not a value.
    pub(crate) fn system_name_function(
        &mut self,
        function: &str,
        args: &[Expr],
        expr: &Expr,
    ) -> Result<Value, RuntimeError> {
        let Some(arg) = args.first() else {
            return Err(RuntimeError::new(
                ValueError::Arity {
                    function: function.to_string(),
                    expected: "1 argument".into(),
                    found: 0,
                },
                expr.span,
            ));
        };
        if function == "SWITCH" {
            let (info, index) = self.switch_operand(arg)?;
            let on = if info.name == "POWER" {
                self.controller.system().power()
            } else {
                self.controller.system().switch(info.name, index)
            };
            Ok(Value::from_bool(on))
        } else {
            let info = self.parameter_operand(arg)?;
            Ok(Value::Real(self.controller.system().parameter(info.name)))
        }
    }

    /// STATE(select) (RG STATE): 1 the robot's state, 2 the motion's, 3 the manual control
    /// mode (5: computer control), 4 front-panel bits (1 always, 4 while the emergency stop is
    /// pressed), 5 the panel keyswitches (0: none), 6 and 7 alter mode (0: off), 8 the robot
    /// the pendant selects (1), 9 the time left of the motion, 10 its percentage done.
    pub(crate) fn state_function(&self, select: i64) -> Result<f64, ValueError> {
        let system = self.controller.system();
        Ok(match select {
            1 => {
                if !system.power() {
                    2.0
                } else if !system.calibrated() {
                    8.0
                } else {
                    7.0
                }
            }
            2 => f64::from(self.controller.motion_state()),
            3 => 5.0,
            4 => {
                if system.estop {
                    5.0
                } else {
                    1.0
                }
            }
            5..=7 => 0.0,
            8 => 1.0,
            9 => self.controller.motion_progress().0,
            10 => self.controller.motion_progress().1,
            other => {
                return Err(ValueError::bad_argument(
                    "STATE",
                    0,
                    format!("STATE({other}) is not a state RPL reports"),
                    "STATE(1) robot, (2) motion, (3) manual mode, (4) front panel, (5) keyswitches, (6)/(7) alter, (8) pendant robot, (9) time left, (10) percent done",
                ));
            }
        })
    }

    /// Whether a motion may start: power on and the robot calibrated, unless DRY.RUN.
    pub(crate) fn check_robot_ready(&self, span: crate::ast::Span) -> Result<(), RuntimeError> {
        let system = self.controller.system();
        if system.switch("DRY.RUN", None) {
            return Ok(());
        }
        if system.estop {
            return Err(RuntimeError::new(
                RuntimeErrorKind::EStop {
                    time: crate::interp::value::format_real(self.controller.time()),
                },
                span,
            ));
        }
        if !system.power() {
            return Err(RuntimeError::new(RuntimeErrorKind::PowerOff, span));
        }
        if !system.calibrated() {
            return Err(RuntimeError::new(RuntimeErrorKind::NotCalibrated, span));
        }
        Ok(())
    }
}

fn not_a_name(expr: &Expr, what: &str) -> RuntimeError {
    RuntimeError::new(
        RuntimeErrorKind::BadOperand {
            what: format!("expected the name of a system {what}"),
            help: format!("write the {what}'s name, e.g. SWITCH(POWER) or PARAMETER(HAND.TIME)"),
        },
        expr.span,
    )
}

fn unknown(expr: &Expr, what: &str, name: &str, candidates: &[&str]) -> RuntimeError {
    let help = if candidates.is_empty() {
        let all: Vec<&str> = if what == "switch" {
            crate::sim::system::SWITCHES
                .iter()
                .map(|s| s.name)
                .collect()
        } else {
            crate::sim::system::PARAMETERS
                .iter()
                .map(|p| p.name)
                .collect()
        };
        format!("the V+ system {what}es are {}", all.join(", "))
            .replace("parameteres", "parameters")
    } else {
        format!("`{name}` could be {}", candidates.join(", "))
    };
    RuntimeError::new(
        RuntimeErrorKind::BadOperand {
            what: format!("`{name}` is not a system {what}"),
            help,
        },
        expr.span,
    )
}
