//! Functions that read the state of the machine: the arm, the gripper, signals, timers and
//! variables. The interpreter implements [`MachineState`]; this module checks the arguments,
//! asks the state and turns the answer into a value.

use crate::geometry::Pose;
use crate::interp::error::ValueError;
use crate::interp::functions::{FunctionInfo, FunctionKind, check_arity, lookup};
use crate::interp::value::Value;

/// Which speed `SPEED(n)` reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpeedSetting {
    /// `SPEED(1)`: the monitor speed, percent.
    Monitor,
    /// `SPEED(2)`: the program speed, percent.
    Program,
}

/// What the machine functions read. Implemented by the interpreter (and by fakes in tests).
pub trait MachineState {
    /// The current tool transformation (`HERE`).
    fn here(&self) -> Result<Pose, ValueError>;
    /// Whether signal `number` (1..999 outputs, 1001..1999 inputs, 2001..2999 soft signals;
    /// always positive here) is on.
    fn signal(&self, number: i64) -> Result<bool, ValueError>;
    /// Seconds on timer `number`.
    fn timer(&self, number: i64) -> Result<f64, ValueError>;
    /// A speed setting, percent.
    fn speed(&self, setting: SpeedSetting) -> f64;
    /// Jaw opening, mm.
    fn hand_opening(&self) -> f64;
    /// True while the gripper holds a part.
    fn held(&self) -> bool;
    /// Force along the tool Z axis, N: positive when something pushes the tool back (it
    /// presses along its z onto a surface).
    fn force(&self) -> f64;
    /// Distance along the tool Z axis from the tool point to the nearest surface, mm, within
    /// the proximity sensor's range.
    fn proximity(&self) -> f64;
    /// Whether the `UNTIL` of the last guarded motion fired.
    fn triggered(&self) -> bool;
    /// Whether variable `name` has a value; `index` is given for an array element.
    fn is_defined(&self, name: &str, index: Option<&[f64]>) -> Result<bool, ValueError>;
}

/// The signal ranges of spec section 3.
pub fn is_valid_signal(number: i64) -> bool {
    matches!(number, 1..=999 | 1001..=1999 | 2001..=2999)
}

/// Calls the machine function `name` (any case) on evaluated arguments. A pure, special or
/// unknown name is an unknown function here.
///
/// `SIG(n1, n2, ...)` is TRUE when every listed signal is in the state asked for: on for a
/// positive number, off for a negative one (`SIG(-1003)` is TRUE while input 1003 is off).
pub fn call_machine(
    name: &str,
    args: &[Value],
    state: &dyn MachineState,
) -> Result<Value, ValueError> {
    let function = lookup(name)
        .filter(|f| f.kind == FunctionKind::Machine)
        .ok_or_else(|| ValueError::UnknownFunction {
            name: name.to_string(),
        })?;
    call_machine_of(function, args, state)
}

/// [`call_machine`] for a function already looked up (the interpreter has its table entry);
/// a function of another kind is unknown here.
pub fn call_machine_of(
    function: &'static FunctionInfo,
    args: &[Value],
    state: &dyn MachineState,
) -> Result<Value, ValueError> {
    if function.kind != FunctionKind::Machine {
        return Err(ValueError::UnknownFunction {
            name: function.name.to_string(),
        });
    }
    check_arity(function, args.len())?;
    let n = function.name;
    let whole = |i: usize| -> Result<i64, ValueError> {
        let x = args[i].as_real(n, i)?;
        if x.fract() != 0.0 || x.abs() > 1e15 {
            return Err(ValueError::bad_argument(
                n,
                i,
                format!("{x} is not a whole number", x = crate::numtext::Num(x)),
                format!("{n} takes whole numbers"),
            ));
        }
        Ok(x as i64)
    };
    let value = match n {
        "HERE" => Value::Trans(state.here()?),
        "SIG" => {
            let mut all = true;
            for i in 0..args.len() {
                let signed = whole(i)?;
                let number = signed.abs();
                if !is_valid_signal(number) {
                    return Err(ValueError::bad_argument(
                        n,
                        i,
                        format!("{signed} is not a signal"),
                        "signals are 1..999 (outputs), 1001..1999 (inputs), 2001..2999 (soft); a minus sign asks for off",
                    ));
                }
                let on = state.signal(number)?;
                // Every signal is read, so a state error is reported even when the answer is
                // already known.
                all &= on == (signed > 0);
            }
            Value::from_bool(all)
        }
        "TIMER" => Value::Real(state.timer(whole(0)?)?),
        "SPEED" => {
            let setting = match whole(0)? {
                1 => SpeedSetting::Monitor,
                2 => SpeedSetting::Program,
                other => {
                    return Err(ValueError::bad_argument(
                        n,
                        0,
                        format!("SPEED({other}) is not a speed setting"),
                        "SPEED(1) reads the monitor speed, SPEED(2) the program speed",
                    ));
                }
            };
            Value::Real(state.speed(setting))
        }
        "HAND" => Value::Real(state.hand_opening()),
        "HELD" => Value::from_bool(state.held()),
        "FORCE" => Value::Real(state.force()),
        "PROXIMITY" => Value::Real(state.proximity()),
        "TRIGGERED" => Value::from_bool(state.triggered()),
        _ => {
            return Err(ValueError::UnknownFunction {
                name: n.to_string(),
            });
        }
    };
    // The machine's answers are finite (a bounded robot and cell); refused if not.
    value.checked(n)
}

/// `DEFINED(x)`: TRUE when the variable (or array element) has a value. The interpreter
/// resolves the argument to a name (and index) without evaluating it.
pub fn defined(
    state: &dyn MachineState,
    name: &str,
    index: Option<&[f64]>,
) -> Result<Value, ValueError> {
    state.is_defined(name, index).map(Value::from_bool)
}
