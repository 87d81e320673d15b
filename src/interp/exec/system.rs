//! The V+ functions that read the state the engine keeps beyond the arm: motion settings,
//! tasks, errors, system switches and parameters ([`FunctionKind::System`] in the function
//! table).
//!
//! [`FunctionKind::System`]: crate::interp::functions::FunctionKind::System

use crate::ast::{Expr, Stmt, SystemStmt};
use crate::interp::engine::Engine;
use crate::interp::engine::Flow;
use crate::interp::error::ValueError;
use crate::interp::functions::{FunctionInfo, check_arity};
use crate::interp::host::Host;
use crate::interp::runtime_error::RuntimeError;
use crate::interp::runtime_error::RuntimeErrorKind;
use crate::interp::value::Value;
use crate::sim::Controller;

/// The system timers 1..15 (V+ Language Reference Guide, TIMER): each is the value it was set
/// to plus the time since; one never set reads as timer 0, the system clock, which is the
/// simulated time since the engine started. Shared by every task.
#[derive(Debug, Clone, Default)]
pub struct Timers {
    /// Per timer 1..15 (index 0 unused): the value minus the simulated time when it was set.
    offsets: [Option<f64>; 16],
}

impl Timers {
    /// `TIMER n = value`: timers 1..15 only.
    pub fn set(&mut self, number: i64, value: f64, now: f64) -> Result<(), ValueError> {
        if !(1..=15).contains(&number) {
            return Err(ValueError::bad_argument(
                "TIMER",
                0,
                format!("timer {number} cannot be set"),
                "TIMER n = value sets timers 1..15 (timer 0 is the system clock)",
            ));
        }
        self.offsets[number as usize] = Some(value - now);
        Ok(())
    }

    /// `TIMER(n)`, n in -3..15: 1..15 the timers, 0 the system clock in seconds, -3 the same
    /// (V+: as a double), -2 and -1 the clock in whole 1-ms and 16-ms ticks modulo 2^24.
    pub fn read(&self, number: i64, controller: &Controller) -> Result<f64, ValueError> {
        let now = controller.time();
        // Whole milliseconds of simulated time, exact for periods that are whole
        // milliseconds (the product of the tick count and the period can be a hair below).
        let milliseconds = (controller.ticks() as f64 * controller.dt() * 1000.0 + 1e-6).floor();
        Ok(match number {
            -3 | 0 => now,
            -2 => milliseconds % 16_777_216.0,
            -1 => (milliseconds / 16.0).floor() % 16_777_216.0,
            1..=15 => match self.offsets[number as usize] {
                Some(offset) => offset + now,
                None => now,
            },
            _ => {
                return Err(ValueError::bad_argument(
                    "TIMER",
                    0,
                    format!("{number} is not a timer"),
                    "TIMER(n) reads timers -3..15: 1..15 settable, 0 and -3 the clock in seconds, -1 and -2 in 16-ms and 1-ms ticks",
                ));
            }
        })
    }
}

/// The three-letter month names of `$TIME`.
const MONTHS: [&str; 12] = [
    "JAN", "FEB", "MAR", "APR", "MAY", "JUN", "JUL", "AUG", "SEP", "OCT", "NOV", "DEC",
];

/// The simulated calendar: the engine's clock starts at 01-JAN-00 00:00:00 (2000), so `$TIME`
/// is the same on every run.
const EPOCH_DAYS_FROM_1980: i64 = 7305;

/// The civil date of day `days` after 1980-01-01: (year, month 1..12, day 1..31).
fn civil_date(days: i64) -> (i64, i64, i64) {
    // Howard Hinnant's days-from-civil inverse, with days counted from 1970-01-01.
    let z = days + 3652 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    (year, month, day)
}

/// `dd-mmm-yy hh:mm:ss` (V+ `$TIME`); a month outside 1..12 prints as `???`.
fn date_time_text(year: i64, month: i64, day: i64, seconds_of_day: i64) -> String {
    let name = usize::try_from(month - 1)
        .ok()
        .and_then(|index| MONTHS.get(index))
        .copied()
        .unwrap_or("???");
    format!(
        "{:02}-{name}-{:02} {:02}:{:02}:{:02}",
        day,
        year.rem_euclid(100),
        seconds_of_day / 3600,
        seconds_of_day / 60 % 60,
        seconds_of_day % 60
    )
}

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
            format!("{x} is not a whole number", x = crate::numtext::Num(x)),
            format!("{function} takes whole numbers"),
        ));
    }
    Ok(x as i64)
}

impl Engine {
    /// Executes a system statement.
    pub(crate) fn system_statement(
        &mut self,
        system: &SystemStmt,
        stmt: &Stmt,
        line: u32,
        _host: &mut dyn Host,
    ) -> Result<Flow, RuntimeError> {
        if let Some(result) = self.task_statement(system, stmt.span, line) {
            return result;
        }
        if let Some(result) = self.controller_statement(system, stmt.span, line) {
            return result;
        }
        match system {
            SystemStmt::Timer { timer, value } => {
                let number = self.whole(timer, "TIMER")?;
                let seconds = self.eval_real(value, "TIMER")?;
                let now = self.controller.time();
                self.timers
                    .set(number, seconds, now)
                    .map_err(|e| RuntimeError::new(e, timer.span))?;
                Ok(Flow::Next)
            }
            _ => Err(RuntimeError::new(
                RuntimeErrorKind::Unsupported {
                    keyword: "this statement (not yet)".into(),
                },
                stmt.span,
            )),
        }
    }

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
        if let Some(result) = self.task_function(name, args) {
            return result;
        }
        match name {
            "STATE" => Ok(Value::Real(
                self.state_function(whole_argument(name, args, 0)?)?,
            )),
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
            "ERROR" => {
                let task = match args.first() {
                    Some(_) => whole_argument(name, args, 0)?,
                    None => -1,
                };
                let select = match args.get(1) {
                    Some(_) => whole_argument(name, args, 1)?,
                    None => 0,
                };
                let Some(error) = self.task_error(task) else {
                    return Err(ValueError::bad_argument(
                        name,
                        0,
                        format!("{task} is not a task"),
                        "ERROR(task): -1 this task, 0.. a task number",
                    ));
                };
                let value = match select {
                    0 => f64::from(error.code),
                    // The variable part of a message (joint numbers of -1000 codes): none.
                    1 | 2 | 4 => 0.0,
                    3 => f64::from(u8::from(error.robot)),
                    other => {
                        return Err(ValueError::bad_argument(
                            name,
                            1,
                            format!("{other} is not an ERROR selector"),
                            "ERROR(task, select): 0 the code, 1 its variable part, 2 MCS, 3 the robot, 4 RSC",
                        ));
                    }
                };
                Ok(Value::Real(value))
            }
            "$TIME" => {
                if args.is_empty() {
                    let seconds = self.controller.time().floor() as i64;
                    let (year, month, day) =
                        civil_date(EPOCH_DAYS_FROM_1980 + seconds.div_euclid(86_400));
                    return Ok(Value::Str(date_time_text(
                        year,
                        month,
                        day,
                        seconds.rem_euclid(86_400),
                    )));
                }
                // $TIME(date, time): date = (year-1980)*512 + month*32 + day, time =
                // hour*2048 + minute*32 + second/2 (the TIME function's packing).
                let date = match args.first() {
                    Some(_) => whole_argument(name, args, 0)?,
                    None => 0,
                };
                let time = match args.get(1) {
                    Some(_) => whole_argument(name, args, 1)?,
                    None => 0,
                };
                let (year, month, day) = (1980 + date / 512, date / 32 % 16, date % 32);
                let seconds = (time / 2048) * 3600 + (time / 32 % 64) * 60 + (time % 32) * 2;
                Ok(Value::Str(date_time_text(year, month, day, seconds)))
            }
            _ => Err(ValueError::UnknownFunction {
                name: name.to_string(),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_calendar_starts_on_the_first_of_january_2000() {
        assert_eq!(civil_date(EPOCH_DAYS_FROM_1980), (2000, 1, 1));
        assert_eq!(civil_date(0), (1980, 1, 1));
        // 2000 is a leap year: day 59 after New Year is the 29th of February.
        assert_eq!(civil_date(EPOCH_DAYS_FROM_1980 + 59), (2000, 2, 29));
        assert_eq!(civil_date(EPOCH_DAYS_FROM_1980 + 366), (2001, 1, 1));
        assert_eq!(
            date_time_text(2000, 1, 1, 3725),
            "01-JAN-00 01:02:05".to_string()
        );
        // RG TIME's example date: 23-JUN-83 16:10:25 (packed seconds are even: 24).
        assert_eq!(
            date_time_text(1983, 6, 23, 16 * 3600 + 10 * 60 + 24),
            "23-JUN-83 16:10:24"
        );
    }
}
