//! The I/O statements and functions (ATTACH and DETACH of a logical unit, FOPEN, FOPEN_,
//! FCLOSE, FEMPTY, FSEEK, FCMND, FDELETE, READ, WRITE, GETC, IOSTAT): operands evaluated here,
//! the work done by [`crate::io::IoSystem`], which owns every socket and file. Outcomes are
//! V+ status codes for IOSTAT; a statement that cannot work as written (no such unit, not
//! attached, the wrong device) stops the program with an `rpl::io::*` error.

use crate::ast::{Expr, ExprKind, IoStmt, Sigil, StmtKind, Target, TargetKind};
use crate::interp::compile::{Instr, Op};
use crate::interp::engine::{Engine, Flow, Wait};
use crate::interp::functions::{EncodeItem, FormatSpec, format_number};
use crate::interp::host::Host;
use crate::interp::runtime_error::{RuntimeError, RuntimeErrorKind};
use crate::interp::value::Value;
use crate::io::{Clock, Device, IoError, IoPoll, bytes_string, codes, string_bytes};

fn io_error(err: IoError, span: crate::ast::Span) -> RuntimeError {
    RuntimeError::new(RuntimeErrorKind::Io(err), span)
}

fn bad_operand(what: impl Into<String>, help: impl Into<String>) -> RuntimeErrorKind {
    RuntimeErrorKind::BadOperand {
        what: what.into(),
        help: help.into(),
    }
}

/// The target an expression names, if it is a variable or an element.
fn as_target(expr: &Expr) -> Option<Target> {
    let kind = match &expr.kind {
        ExprKind::Variable(name) => TargetKind::Variable(name.clone()),
        ExprKind::Element { array, indices } => TargetKind::Element {
            array: array.clone(),
            indices: indices.clone(),
        },
        _ => return None,
    };
    Some(Target {
        kind,
        span: expr.span,
    })
}

/// Calls `visit` on every GETC call in `expr`.
fn getc_calls<'a>(expr: &'a Expr, visit: &mut dyn FnMut(&'a Expr)) {
    match &expr.kind {
        ExprKind::Call { function, args, .. } => {
            if function.text.eq_ignore_ascii_case("GETC") {
                visit(expr);
            }
            args.iter().for_each(|arg| getc_calls(arg, visit));
        }
        ExprKind::Element { indices, .. } => indices.iter().for_each(|i| getc_calls(i, visit)),
        ExprKind::Shift { location, offsets } => {
            getc_calls(location, visit);
            offsets.iter().flatten().for_each(|o| getc_calls(o, visit));
        }
        ExprKind::Unary { operand, .. } => getc_calls(operand, visit),
        ExprKind::Binary { lhs, rhs, .. } => {
            getc_calls(lhs, visit);
            getc_calls(rhs, visit);
        }
        ExprKind::Paren(inner) => getc_calls(inner, visit),
        _ => {}
    }
}

/// The expressions of an instruction in which a waiting GETC suspends the whole statement:
/// assignments, conditions (IF, WHILE, DO ... UNTIL, CASE, WAIT, IF ... GOTO), TYPE and
/// WRITE items, CALL arguments, FOR bounds.
fn instruction_expressions(instr: &Instr) -> Vec<&Expr> {
    match &instr.op {
        Op::Stmt(stmt) => match &stmt.kind {
            StmtKind::Assign { value, .. }
            | StmtKind::Point { value, .. }
            | StmtKind::Decompose { value, .. } => vec![value],
            StmtKind::Type { items } => items.iter().flatten().collect(),
            StmtKind::Wait { condition } => condition.iter().collect(),
            StmtKind::IfGoto { condition, .. } => vec![condition],
            StmtKind::Call { args, .. } | StmtKind::Calls { args, .. } => {
                args.iter().flatten().collect()
            }
            StmtKind::Io(IoStmt::Write { items, .. }) => items.iter().flatten().collect(),
            _ => Vec::new(),
        },
        Op::JumpUnless { condition, .. } | Op::JumpIfLabel { condition, .. } => vec![condition],
        Op::Case { selector, .. } => vec![selector],
        Op::ForStart { from, to, step, .. } => {
            let mut exprs = vec![from, to];
            exprs.extend(step);
            exprs
        }
        _ => Vec::new(),
    }
}

impl Engine {
    /// The simulated time I/O operations happen at.
    pub(crate) fn io_clock(&self) -> Clock {
        Clock {
            tick: self.controller.ticks(),
            dt: self.controller.dt(),
        }
    }

    /// A logical unit operand.
    fn unit_operand(&mut self, expr: &Expr) -> Result<i64, RuntimeError> {
        let lun = self.whole(expr, "logical unit")?;
        crate::io::check_unit(lun).map_err(|e| io_error(e, expr.span))?;
        Ok(lun)
    }

    fn optional_whole(&mut self, expr: Option<&Expr>, what: &str) -> Result<i64, RuntimeError> {
        match expr {
            Some(expr) => self.whole(expr, what),
            None => Ok(0),
        }
    }

    fn string_operand(&mut self, expr: &Expr, what: &str) -> Result<String, RuntimeError> {
        let value = self.eval(expr)?;
        Ok(value
            .as_str(what, 0)
            .map_err(|e| RuntimeError::new(e, expr.span))?
            .to_string())
    }

    /// `ATTACH (lun, mode) $device` of a logical unit other than the robot's (0), or with
    /// mode bit 3 (the controller picks the unit and assigns it to the `lun` variable): the
    /// I/O system's. `None` for the robot.
    pub(crate) fn attach_unit(
        &mut self,
        lun: Option<&Expr>,
        mode: Option<&Expr>,
        device: Option<&Expr>,
    ) -> Result<Option<Flow>, RuntimeError> {
        let mode_value = self.optional_whole(mode, "ATTACH mode")?;
        let allocate = mode_value & 4 != 0;
        let requested = match (lun, allocate) {
            (Some(lun), false) => self.whole(lun, "logical unit")?,
            _ => 0,
        };
        if !allocate && requested == 0 {
            return Ok(None);
        }
        let span = lun.or(device).map_or(self.here_span(), |e| e.span);
        let target = if allocate {
            let Some(target) = lun.and_then(as_target) else {
                return Err(RuntimeError::new(
                    bad_operand(
                        "ATTACH with mode bit 3 (mode 4) needs a real variable for the unit",
                        "write ATTACH (lun, 4) \"TCP\": the controller assigns the unit to lun",
                    ),
                    span,
                ));
            };
            Some(target)
        } else {
            None
        };
        let device_name = match device {
            Some(device) => Some(self.string_operand(device, "ATTACH")?),
            None => None,
        };
        let clock = self.io_clock();
        let task = self.current_task;
        let (assigned, status) = self
            .io
            .attach(clock, task, requested, allocate, device_name.as_deref())
            .map_err(|e| io_error(e, device.map_or(span, |d| d.span)))?;
        if status == codes::SUCCESS
            && let Some(kind) = self.io.device(task, assigned)
        {
            self.tasks[task]
                .info
                .attached
                .insert(assigned, kind.name().to_string());
        }
        if let Some(target) = target {
            self.assign(&target, Value::Real(assigned as f64))?;
        }
        Ok(Some(Flow::Next))
    }

    /// `DETACH (lun)` of a logical unit other than the robot's.
    pub(crate) fn detach_unit(
        &mut self,
        lun: i64,
        span: crate::ast::Span,
    ) -> Result<Flow, RuntimeError> {
        crate::io::check_unit(lun).map_err(|e| io_error(e, span))?;
        let clock = self.io_clock();
        let task = self.current_task;
        self.io
            .detach(clock, task, lun)
            .map_err(|e| io_error(e, span))?;
        self.tasks[task].info.attached.remove(&lun);
        Ok(Flow::Next)
    }

    /// Detaches every logical unit of `task` but the robot (V+: EXECUTE, KILL, the normal
    /// end of the program). A replay that diverges here is reported by the front-end's check
    /// of the operations left unused.
    pub(crate) fn detach_units_of(&mut self, task: usize) {
        self.tasks[task].info.attached.clear();
        if self.io.has_units() {
            let clock = self.io_clock();
            let _ = self.io.detach_all(clock, task);
        }
    }

    /// [`Engine::detach_units_of`] the current task.
    pub(crate) fn detach_task_units(&mut self) {
        self.detach_units_of(self.current_task);
    }

    /// After each controller tick: queued output sent, the front-end's period hook called
    /// (real-time pacing).
    pub(crate) fn after_controller_tick(&mut self) {
        if self.io.needs_service() {
            self.io.service();
        }
        if let Some(hook) = &mut self.period_hook {
            hook(self.controller.ticks(), self.io.network_open());
        }
    }

    /// One I/O statement.
    pub(crate) fn io_statement(
        &mut self,
        io: &IoStmt,
        line: u32,
        host: &mut dyn Host,
    ) -> Result<Flow, RuntimeError> {
        let task = self.current_task;
        match io {
            IoStmt::Open {
                lun,
                mode,
                attributes,
            } => {
                let number = self.unit_operand(lun)?;
                let mode = self.optional_whole(mode.as_ref(), "FOPEN mode")?;
                let items: Vec<&Expr> = attributes.iter().flatten().collect();
                let (text, _) = self.record_text(&items, false)?;
                let clock = self.io_clock();
                match self
                    .io
                    .open(clock, task, number, mode, &text)
                    .map_err(|e| io_error(e, lun.span))?
                {
                    IoPoll::Ready(_) => Ok(Flow::Next),
                    IoPoll::Pending => Ok(Flow::Wait(Wait::Io { lun: number })),
                }
            }
            IoStmt::OpenFile {
                access,
                lun,
                record_length,
                mode,
                spec,
            } => {
                let number = self.unit_operand(lun)?;
                let length = self.optional_whole(record_length.as_ref(), "record length")?;
                let mode = self.optional_whole(mode.as_ref(), "FOPEN_ mode")?;
                let spec_text = self.string_operand(spec, access.keyword())?;
                let clock = self.io_clock();
                self.io
                    .open_file(clock, task, number, *access, length, mode, &spec_text)
                    .map_err(|e| io_error(e, lun.span))?;
                Ok(Flow::Next)
            }
            IoStmt::Close { lun } => {
                let number = self.unit_operand(lun)?;
                let clock = self.io_clock();
                self.io
                    .close(clock, task, number)
                    .map_err(|e| io_error(e, lun.span))?;
                Ok(Flow::Next)
            }
            IoStmt::Empty { lun } | IoStmt::Seek { lun, .. } => {
                let number = self.unit_operand(lun)?;
                let record = match io {
                    IoStmt::Seek { record, .. } => Some(self.whole(record, "FSEEK record")?),
                    _ => None,
                };
                let clock = self.io_clock();
                self.io
                    .empty_or_seek(clock, task, number, record)
                    .map_err(|e| io_error(e, lun.span))?;
                Ok(Flow::Next)
            }
            IoStmt::Command {
                lun,
                code,
                out,
                reply,
            } => {
                let number = self.unit_operand(lun)?;
                let code = self.whole(code, "FCMND command code")?;
                let out_bytes = match out {
                    Some(out) => string_bytes(&self.string_operand(out, "FCMND")?),
                    None => Vec::new(),
                };
                let clock = self.io_clock();
                let (_, answer) = self
                    .io
                    .command(clock, task, number, code, &out_bytes)
                    .map_err(|e| io_error(e, lun.span))?;
                if let (Some(reply), Some(answer)) = (reply, answer) {
                    self.assign(reply, Value::Str(bytes_string(&answer)))?;
                }
                Ok(Flow::Next)
            }
            IoStmt::Delete { lun, object } => {
                let number = self.unit_operand(lun)?;
                let spec = self.string_operand(object, "FDELETE")?;
                let clock = self.io_clock();
                self.io
                    .delete(clock, task, number, &spec)
                    .map_err(|e| io_error(e, lun.span))?;
                Ok(Flow::Next)
            }
            IoStmt::Read {
                lun,
                record,
                mode,
                targets,
            } => self.read_statement(lun, record.as_ref(), mode.as_ref(), targets, line, host),
            IoStmt::Write {
                lun,
                record,
                items,
                no_wait,
                ..
            } => self.write_statement(lun, record.as_ref(), items, *no_wait, host),
        }
    }

    /// The text of a WRITE record, FOPEN's attribute list or TYPE's output: numbers in the
    /// default form until a format specifier (transformations and precision points in their
    /// usual display), `/Xn` spaces, `/Cn` line ends (CR-LF on a device when `crlf`), and
    /// whether it ends in a line end (not after `/S` or `/N`).
    pub(super) fn record_text(
        &mut self,
        items: &[&Expr],
        crlf: bool,
    ) -> Result<(String, bool), RuntimeError> {
        let mut text = String::new();
        let mut newline = true;
        let mut format = FormatSpec::Default;
        let pieces = self.encode_items(items.iter().copied())?;
        for piece in pieces {
            match piece {
                EncodeItem::Format(FormatSpec::Spaces(n)) => text.push_str(&" ".repeat(n)),
                EncodeItem::Format(FormatSpec::NewLines(n)) => {
                    text.push_str(&if crlf { "\r\n" } else { "\n" }.repeat(n))
                }
                EncodeItem::Format(FormatSpec::NoNewLine) => newline = false,
                EncodeItem::Format(FormatSpec::Bell(_)) => {}
                EncodeItem::Format(spec) => format = spec,
                EncodeItem::Value(Value::Real(x)) => text.push_str(&format_number(x, format)),
                EncodeItem::Value(value) => text.push_str(&value.to_string()),
            }
        }
        Ok((text, newline))
    }

    fn write_statement(
        &mut self,
        lun: &Expr,
        record: Option<&Expr>,
        items: &[Option<Expr>],
        no_wait: bool,
        host: &mut dyn Host,
    ) -> Result<Flow, RuntimeError> {
        let number = self.unit_operand(lun)?;
        let task = self.current_task;
        let target = self.optional_whole(record, "WRITE record")?;
        let items: Vec<&Expr> = items.iter().flatten().collect();
        let terminal = (2..=4).contains(&number)
            && matches!(self.io.device(task, number), None | Some(Device::Terminal));
        let (text, newline) = self.record_text(&items, !terminal)?;
        if terminal {
            // The system terminal takes output without being attached (V+: unit 4).
            let line = self.current_line().unwrap_or(0);
            self.controller
                .record(line, crate::sim::EventKind::Type { text: text.clone() });
            for piece in text.split('\n') {
                host.type_line(piece);
            }
            return Ok(Flow::Next);
        }
        let bytes = string_bytes(&text);
        let clock = self.io_clock();
        match self
            .io
            .write(clock, task, number, target, &bytes, newline, no_wait)
            .map_err(|e| io_error(e, lun.span))?
        {
            IoPoll::Ready(_) => Ok(Flow::Next),
            IoPoll::Pending => Ok(Flow::Wait(Wait::Io { lun: number })),
        }
    }

    fn read_statement(
        &mut self,
        lun: &Expr,
        record: Option<&Expr>,
        mode: Option<&Expr>,
        targets: &[Target],
        line: u32,
        host: &mut dyn Host,
    ) -> Result<Flow, RuntimeError> {
        let number = self.unit_operand(lun)?;
        let task = self.current_task;
        let mode = self.optional_whole(mode, "READ mode")?;
        let wait = mode & 1 == 0;
        let strings = targets
            .iter()
            .filter(|t| t.name().is_some_and(|n| n.sigil == Sigil::String))
            .count();
        if strings != 0 && strings != targets.len() {
            return Err(RuntimeError::new(
                bad_operand(
                    "READ takes either string variables or real variables, not both",
                    "read into $strings and convert with VAL, or read the numbers into reals",
                ),
                targets[0].span.to(targets[targets.len() - 1].span),
            ));
        }
        let device = self.io.device(task, number);
        if device == Some(Device::Terminal) {
            let answer = host
                .prompt("")
                .ok_or_else(|| RuntimeError::new(RuntimeErrorKind::NoInput, lun.span))?;
            let answer = answer.trim_end_matches(['\r', '\n']);
            self.fill_read_targets(targets, &string_bytes(answer), strings > 0)?;
            return Ok(Flow::Next);
        }
        let tcp = device == Some(Device::Tcp);
        // On a TCP unit the record operand is the variable that receives the client's
        // handle; on a disk it is the random-access record number.
        let record_number = if tcp {
            0
        } else {
            self.optional_whole(record, "READ record")?
        };
        let max = if strings > 0 {
            (codes::STRING_CHUNK * strings).min(codes::MAX_RECORD)
        } else {
            codes::MAX_RECORD
        };
        let clock = self.io_clock();
        let result = match self
            .io
            .read(clock, task, number, record_number, wait, max)
            .map_err(|e| io_error(e, lun.span))?
        {
            IoPoll::Ready(result) => result,
            IoPoll::Pending => {
                self.tick(line);
                return Ok(Flow::Stay);
            }
        };
        if tcp && let (Some(record), Some(handle)) = (record, result.handle) {
            let Some(target) = as_target(record) else {
                return Err(RuntimeError::new(
                    bad_operand(
                        "the handle operand of a TCP server's READ must be a real variable",
                        "write READ (lun, handle) $s: handle receives the client's number",
                    ),
                    record.span,
                ));
            };
            self.assign(&target, Value::Real(handle as f64))?;
        }
        if result.status == codes::SUCCESS {
            let overflow = self.fill_read_targets(targets, &result.data, strings > 0)?;
            if overflow {
                self.io.note_status(task, number, codes::STRING_OVERFLOW);
            }
        }
        Ok(Flow::Next)
    }

    /// Stores a record in READ's variables: strings 128 bytes each (the rest empty), or the
    /// numbers of the record (separated by spaces or commas; missing ones 0, extra ones
    /// ignored, anything else an error). Returns whether the record did not fit the strings.
    fn fill_read_targets(
        &mut self,
        targets: &[Target],
        data: &[u8],
        strings: bool,
    ) -> Result<bool, RuntimeError> {
        if strings {
            let mut chunks = data.chunks(codes::STRING_CHUNK);
            for target in targets {
                let text = chunks.next().map(bytes_string).unwrap_or_default();
                self.assign(target, Value::Str(text))?;
            }
            return Ok(chunks.next().is_some());
        }
        let text = bytes_string(data);
        let mut fields = text
            .split([' ', '\t', ','])
            .filter(|field| !field.is_empty());
        for target in targets {
            let value = match fields.next() {
                Some(field) => {
                    crate::interp::functions::string::parse_number(field).ok_or_else(|| {
                        io_error(
                            IoError::NotANumber {
                                text: field.to_string(),
                            },
                            target.span,
                        )
                    })?
                }
                None => 0.0,
            };
            self.assign(target, Value::Real(value))?;
        }
        Ok(false)
    }

    /// `IOSTAT(lun, mode)` and `GETC(lun, mode)`.
    pub(crate) fn io_function(
        &mut self,
        name: &str,
        args: &[Value],
        expr: &Expr,
    ) -> Result<Value, RuntimeError> {
        use crate::interp::exec::system::whole_argument;
        let place = |err| super::eval::place(err, expr);
        crate::interp::functions::check_arity(
            crate::interp::functions::lookup(name).expect("an I/O function"),
            args.len(),
        )
        .map_err(place)?;
        let lun = whole_argument(name, args, 0).map_err(place)?;
        let mode = match args.get(1) {
            Some(_) => whole_argument(name, args, 1).map_err(place)?,
            None => 0,
        };
        let span = match &expr.kind {
            ExprKind::Call { args, .. } if !args.is_empty() => args[0].span,
            _ => expr.span,
        };
        crate::io::check_unit(lun).map_err(|e| io_error(e, span))?;
        let task = self.current_task;
        let value = if name == "IOSTAT" && lun == 0 {
            // The robot's ATTACH (the task scheduler's).
            self.tasks[task]
                .info
                .io_status
                .get(&0)
                .copied()
                .unwrap_or(codes::SUCCESS)
        } else if name == "IOSTAT" {
            self.io
                .iostat(task, lun, mode)
                .map_err(|e| io_error(e, span))?
        } else {
            if !self
                .io
                .device(task, lun)
                .is_some_and(|d| d != Device::Terminal)
            {
                if self.io.device(task, lun).is_none() {
                    return Err(io_error(IoError::NotAttached { lun }, span));
                }
                return Ok(Value::Real(f64::from(codes::ILLEGAL_COMMAND)));
            }
            let clock = self.io_clock();
            match self
                .io
                .getc(clock, task, lun, mode & 1 == 0)
                .map_err(|e| io_error(e, span))?
            {
                IoPoll::Ready(value) => value,
                // Only where the statement was not checked before it ran (see
                // `instruction_expressions`): the GETC does not wait.
                IoPoll::Pending => codes::NO_DATA,
            }
        };
        Ok(Value::Real(f64::from(value)))
    }

    /// Whether every waiting GETC of `instr` would find its byte now; if not, the statement
    /// waits a control period before it runs (so that nothing it does happens twice).
    pub(crate) fn getc_ready(&mut self, instr: &Instr) -> bool {
        let mut calls = Vec::new();
        for expr in instruction_expressions(instr) {
            getc_calls(expr, &mut |call| calls.push(call));
        }
        let task = self.current_task;
        for call in calls {
            let ExprKind::Call { args, .. } = &call.kind else {
                continue;
            };
            let lun = match args.first().map(|a| self.eval(a)) {
                Some(Ok(Value::Real(x))) => x as i64,
                _ => continue,
            };
            let mode = match args.get(1).map(|a| self.eval(a)) {
                Some(Ok(Value::Real(x))) => x as i64,
                None => 0,
                _ => continue,
            };
            if mode & 1 != 0 {
                continue;
            }
            let clock = self.io_clock();
            if !self.io.getc_ready(clock, task, lun) {
                return false;
            }
        }
        true
    }

    /// A unit's pending operation (FOPEN's connect, a WRITE) one control period later.
    pub(crate) fn continue_io(&mut self, lun: i64, line: u32) -> Result<Flow, RuntimeError> {
        self.tick(line);
        let clock = self.io_clock();
        let span = self.here_span();
        match self
            .io
            .resume(clock, self.current_task, lun)
            .map_err(|e| io_error(e, span))?
        {
            IoPoll::Ready(_) => Ok(Flow::Next),
            IoPoll::Pending => Ok(Flow::Wait(Wait::Io { lun })),
        }
    }
}
