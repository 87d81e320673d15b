//! The V+ functions that read the state the engine keeps beyond the arm: motion settings,
//! tasks, errors, system switches and parameters ([`FunctionKind::System`] in the function
//! table).
//!
//! [`FunctionKind::System`]: crate::interp::functions::FunctionKind::System

use crate::ast::Expr;
use crate::interp::engine::Engine;
use crate::interp::error::ValueError;
use crate::interp::functions::{FunctionInfo, check_arity};
use crate::interp::runtime_error::RuntimeError;
use crate::interp::value::Value;

/// The whole number argument `index` of `function`, or the V+ style error.
pub(crate) fn whole_argument(
    function: &str,
    args: &[Value],
    index: usize,
) -> Result<i64, ValueError> {
    let x = args[index].as_real(function, index)?;
    if x.fract() != 0.0 || x.abs() > 1e15 {
        return Err(ValueError::bad_argument(
            function,
            index,
            format!("{x} is not a whole number"),
            format!("{function} takes whole numbers"),
        ));
    }
    Ok(x as i64)
}

impl Engine {
    /// Evaluates a [`FunctionKind::System`] function on evaluated arguments; a value-layer
    /// error is placed on the argument it names.
    ///
    /// [`FunctionKind::System`]: crate::interp::functions::FunctionKind::System
    pub(crate) fn system_function(
        &mut self,
        function: &'static FunctionInfo,
        args: &[Value],
        expr: &Expr,
    ) -> Result<Value, RuntimeError> {
        self.system_value(function, args)
            .map_err(|err| super::eval::place(err, expr))
    }

    fn system_value(
        &mut self,
        function: &'static FunctionInfo,
        args: &[Value],
    ) -> Result<Value, ValueError> {
        check_arity(function, args.len())?;
        let name = function.name;
        match name {
            "ACCEL" => {
                let settings = self.controller.settings();
                let value = match whole_argument(name, args, 0)? {
                    0 => settings.profile as f64,
                    1 => settings.accel,
                    2 => settings.decel,
                    // RPL's ACCEL clamps at 100 percent of the robot's limits.
                    3 | 4 => 100.0,
                    other => {
                        return Err(ValueError::bad_argument(
                            name,
                            0,
                            format!("ACCEL({other}) is not a setting RPL has"),
                            "ACCEL(0) profile, (1) acceleration, (2) deceleration, (3) and (4) their maxima",
                        ));
                    }
                };
                Ok(Value::Real(value))
            }
            _ => Err(ValueError::UnknownFunction {
                name: name.to_string(),
            }),
        }
    }
}
