//! V+ system switches the simulation has: `CP` (continuous-path motion, the controller's
//! switch). `ENABLE`/`DISABLE` set it; `SWITCH(CP)` reads it (TRUE, -1, when enabled). Other
//! V+ switches are not simulated: ENABLE/DISABLE leave them alone (the parser warns), and
//! `SWITCH(name)` of one is `rpl::runtime::unsupported`.

use crate::ast::{Expr, ExprKind, Name};
use crate::interp::engine::Engine;
use crate::interp::error::ValueError;
use crate::interp::runtime_error::{RuntimeError, RuntimeErrorKind};
use crate::interp::value::Value;

impl Engine {
    /// `ENABLE name` (`on`) / `DISABLE name`.
    pub(crate) fn set_switch(&mut self, name: &Name, on: bool) -> Result<(), RuntimeError> {
        if name.key == "cp" {
            self.controller.set_cp(on);
        }
        Ok(())
    }

    /// `SWITCH(name)`.
    pub(crate) fn switch_value(
        &mut self,
        args: &[Expr],
        expr: &Expr,
    ) -> Result<Value, RuntimeError> {
        let name = match args.first().map(|arg| &arg.kind) {
            Some(ExprKind::Variable(name)) => name,
            _ => {
                let span = args.first().map_or(expr.span, |arg| arg.span);
                return Err(RuntimeError::new(
                    ValueError::BadArgument {
                        operation: "SWITCH".into(),
                        argument: 0,
                        reason: "is not a switch name".into(),
                        help: "SWITCH takes the name of a system switch: SWITCH(CP)".into(),
                    },
                    span,
                ));
            }
        };
        match name.key.as_str() {
            "cp" => Ok(Value::from_bool(self.controller.cp_enabled())),
            _ => Err(RuntimeError::new(
                RuntimeErrorKind::Unsupported {
                    keyword: format!("SWITCH({})", name.text),
                },
                name.span,
            )),
        }
    }
}
