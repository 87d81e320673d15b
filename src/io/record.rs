//! The I/O record (`--record-io FILE`) and its replay (`--replay-io FILE`).
//!
//! A record is JSON Lines: a header `{"rpl_io":1,"dt":0.004}`, then one line per completed
//! I/O operation of the program, in order, with the simulated time it completed at:
//!
//! ```text
//! {"t":0.128000,"task":0,"unit":5,"op":"read","status":100,"handle":1}
//! {"t":0.132000,"task":0,"unit":5,"op":"read","status":1,"handle":1,"data":"1:move:300,0,400\r\n"}
//! {"t":0.140000,"task":0,"unit":5,"op":"write","status":1,"handle":1,"data":"1:done:...\r\n"}
//! {"t":0.144000,"task":0,"unit":5,"op":"read","status":-526,"repeat":57,"t_last":0.372000}
//! ```
//!
//! `data` holds the bytes the unit received (READ, GETC, an FCMND reply) or sent (WRITE),
//! one character per byte (bytes 128..255 as the characters U+0080..U+00FF). Consecutive
//! GETCs of one unit in one control period share a line; consecutive *No data received*
//! answers share a line with their count (`repeat`) and the time of the last (`t_last`).
//!
//! A replay gives the program the recorded outcomes instead of touching sockets or files, at
//! the recorded times: a READ that waited for its data completes in the period it completed
//! in when recorded. What the program asks for is checked against the record (operation,
//! unit, what it writes, what it opens); the first difference stops the run
//! (`rpl::io::replay_diverged`), so a changed program cannot pass a replayed session
//! silently. Since the program sees the same inputs at the same times, a deterministic
//! program gives byte for byte the trace it gave when recorded.

use std::collections::VecDeque;
use std::fmt::Write as _;

/// The operations a record holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Op {
    Attach,
    Detach,
    Open,
    OpenFile,
    Close,
    Empty,
    Seek,
    Command,
    Delete,
    Read,
    Write,
    Getc,
    IoStat,
}

impl Op {
    const ALL: [Op; 13] = [
        Op::Attach,
        Op::Detach,
        Op::Open,
        Op::OpenFile,
        Op::Close,
        Op::Empty,
        Op::Seek,
        Op::Command,
        Op::Delete,
        Op::Read,
        Op::Write,
        Op::Getc,
        Op::IoStat,
    ];

    /// The name in the record.
    pub fn name(self) -> &'static str {
        match self {
            Op::Attach => "attach",
            Op::Detach => "detach",
            Op::Open => "open",
            Op::OpenFile => "openfile",
            Op::Close => "close",
            Op::Empty => "empty",
            Op::Seek => "seek",
            Op::Command => "command",
            Op::Delete => "delete",
            Op::Read => "read",
            Op::Write => "write",
            Op::Getc => "getc",
            Op::IoStat => "iostat",
        }
    }

    fn from_name(name: &str) -> Option<Op> {
        Op::ALL.into_iter().find(|op| op.name() == name)
    }
}

/// One completed operation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    /// The control period it completed in.
    pub tick: u64,
    /// With `repeat` > 1: the period of the last of the repeats.
    pub tick_last: u64,
    /// How many identical outcomes in a row.
    pub repeat: u64,
    pub task: usize,
    pub unit: i64,
    pub op: Op,
    /// The V+ status (GETC: 1 with the bytes in `data`, or the negative code it returned).
    pub status: i32,
    /// A server's client handle.
    pub handle: Option<i64>,
    /// Bytes received or sent.
    pub data: Option<Vec<u8>>,
    /// What was asked for: the device (attach), the attribute string (open), the file
    /// specification (openfile, delete), the command's string (command).
    pub text: Option<String>,
    /// A number asked for: the access/mode (openfile: `"r"` etc. are in `text`), the FCMND
    /// code, the record number, the IOSTAT mode.
    pub code: Option<i64>,
    /// Attach: the unit was allocated by V+ (mode bit 3).
    pub allocated: bool,
    /// Open of a server: the local port it listened on (for STATUS; informational).
    pub port: Option<u16>,
    /// IOSTAT(lun, 2) after the operation: the size of the file opened or the record read.
    pub size: Option<i64>,
}

impl Entry {
    /// An entry with only the required fields.
    pub fn new(tick: u64, task: usize, unit: i64, op: Op, status: i32) -> Self {
        Entry {
            tick,
            tick_last: tick,
            repeat: 1,
            task,
            unit,
            op,
            status,
            handle: None,
            data: None,
            text: None,
            code: None,
            allocated: false,
            port: None,
            size: None,
        }
    }
}

/// Bytes as the record's string: one character per byte.
fn bytes_text(bytes: &[u8]) -> String {
    bytes.iter().map(|&b| char::from(b)).collect()
}

/// The record's string as bytes; `None` for a character above U+00FF.
fn text_bytes(text: &str) -> Option<Vec<u8>> {
    text.chars()
        .map(|c| u8::try_from(u32::from(c)).ok())
        .collect()
}

/// JSON text of a string.
fn json_string(text: &str) -> String {
    serde_json::to_string(text).expect("a string serialises")
}

/// Collects entries as the program runs; [`Recorder::bytes`] is the file.
#[derive(Debug, Clone)]
pub struct Recorder {
    dt: f64,
    entries: Vec<Entry>,
}

impl Recorder {
    pub fn new(dt: f64) -> Self {
        Recorder {
            dt,
            entries: Vec::new(),
        }
    }

    /// Adds a completed operation, sharing a line with the previous one where the module
    /// documentation says.
    pub fn push(&mut self, entry: Entry) {
        if let Some(last) = self.entries.last_mut()
            && last.task == entry.task
            && last.unit == entry.unit
            && last.op == entry.op
        {
            let getc_bytes = entry.op == Op::Getc
                && last.status == 1
                && entry.status == 1
                && last.tick == entry.tick;
            if getc_bytes && let (Some(bytes), Some(more)) = (&mut last.data, &entry.data) {
                bytes.extend_from_slice(more);
                return;
            }
            let no_data = matches!(entry.op, Op::Read | Op::Getc)
                && entry.status == super::codes::NO_DATA
                && last.status == entry.status
                && last.handle == entry.handle
                && last.code == entry.code;
            if no_data {
                last.repeat += 1;
                last.tick_last = entry.tick;
                return;
            }
        }
        self.entries.push(entry);
    }

    /// The record's text.
    pub fn bytes(&self) -> Vec<u8> {
        let mut out = format!("{{\"rpl_io\":1,\"dt\":{}}}\n", self.dt);
        for entry in &self.entries {
            let seconds = |tick: u64| crate::sim::fixed6(tick as f64 * self.dt);
            let _ = write!(
                out,
                "{{\"t\":{},\"task\":{},\"unit\":{},\"op\":\"{}\",\"status\":{}",
                seconds(entry.tick),
                entry.task,
                entry.unit,
                entry.op.name(),
                entry.status
            );
            if entry.allocated {
                out.push_str(",\"allocated\":true");
            }
            if let Some(text) = &entry.text {
                let _ = write!(out, ",\"text\":{}", json_string(text));
            }
            if let Some(code) = entry.code {
                let _ = write!(out, ",\"code\":{code}");
            }
            if let Some(port) = entry.port {
                let _ = write!(out, ",\"port\":{port}");
            }
            if let Some(size) = entry.size {
                let _ = write!(out, ",\"size\":{size}");
            }
            if let Some(handle) = entry.handle {
                let _ = write!(out, ",\"handle\":{handle}");
            }
            if let Some(data) = &entry.data {
                let _ = write!(out, ",\"data\":{}", json_string(&bytes_text(data)));
            }
            if entry.repeat > 1 {
                let _ = write!(
                    out,
                    ",\"repeat\":{},\"t_last\":{}",
                    entry.repeat,
                    seconds(entry.tick_last)
                );
            }
            out.push_str("}\n");
        }
        out.into_bytes()
    }
}

/// What the program asks of the record.
#[derive(Debug, Clone, Copy)]
pub struct Request<'a> {
    pub op: Op,
    pub task: usize,
    /// `None` for an ATTACH that lets V+ allocate the unit.
    pub unit: Option<i64>,
    pub text: Option<&'a str>,
    pub data: Option<&'a [u8]>,
    pub code: Option<i64>,
    /// A waiting operation completes at its recorded time, later than asked.
    pub wait: bool,
}

impl<'a> Request<'a> {
    pub fn new(op: Op, task: usize, unit: Option<i64>) -> Self {
        Request {
            op,
            task,
            unit,
            text: None,
            data: None,
            code: None,
            wait: false,
        }
    }
}

/// A record read back for a replay.
#[derive(Debug, Clone)]
pub struct Replayer {
    /// The record's period.
    pub dt: f64,
    entries: VecDeque<Entry>,
    /// Where the next GETC byte of the front entry is.
    cursor: usize,
    /// Entries replayed so far (for messages).
    pub done: usize,
}

/// What a replay found instead of the recorded operation.
pub type Divergence = String;

impl Replayer {
    /// Reads a record; an error is the line (1-based) and what is wrong with it.
    pub fn parse(text: &str) -> Result<Self, (usize, String)> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, line)| !line.trim().is_empty());
        let Some((_, header)) = lines.next() else {
            return Err((
                1,
                "the file is empty: expected the header {\"rpl_io\":1,...}".into(),
            ));
        };
        let header: serde_json::Value =
            serde_json::from_str(header).map_err(|err| (1, format!("not JSON: {err}")))?;
        if header.get("rpl_io").and_then(serde_json::Value::as_u64) != Some(1) {
            return Err((1, "expected the header {\"rpl_io\":1,\"dt\":...}".into()));
        }
        let dt = header
            .get("dt")
            .and_then(serde_json::Value::as_f64)
            .filter(|dt| dt.is_finite() && *dt > 0.0)
            .ok_or((1, "the header has no positive \"dt\"".to_string()))?;
        let mut entries = VecDeque::new();
        for (index, line) in lines {
            let number = index + 1;
            let entry = parse_entry(line, dt).map_err(|message| (number, message))?;
            entries.push_back(entry);
        }
        Ok(Replayer {
            dt,
            entries,
            cursor: 0,
            done: 0,
        })
    }

    /// Operations left.
    pub fn remaining(&self) -> usize {
        self.entries.len()
    }

    /// Takes the outcome of `request` at control period `now`: `Ok(None)` when a waiting
    /// operation completes later, `Err` when the record holds something else.
    pub fn take(&mut self, request: &Request<'_>, now: u64) -> Result<Option<Entry>, Divergence> {
        let Some(front) = self.entries.front_mut() else {
            return Err(format!(
                "the record ends after {} operation(s); the program asks for {} on unit {}",
                self.done,
                request.op.name(),
                request.unit.map_or("?".to_string(), |u| u.to_string())
            ));
        };
        let wanted = |entry: &Entry| {
            format!(
                "{} on unit {} (task {})",
                entry.op.name(),
                entry.unit,
                entry.task
            )
        };
        if front.op != request.op
            || front.task != request.task
            || request.unit.is_some_and(|u| u != front.unit)
        {
            return Err(format!(
                "the record has {} next; the program asks for {} on unit {} (task {})",
                wanted(front),
                request.op.name(),
                request.unit.map_or("?".to_string(), |u| u.to_string()),
                request.task
            ));
        }
        if let Some(text) = request.text
            && front.text.as_deref() != Some(text)
        {
            return Err(format!(
                "{}: the record has {}, the program gives {}",
                wanted(front),
                json_string(front.text.as_deref().unwrap_or("")),
                json_string(text)
            ));
        }
        if let Some(data) = request.data
            && front.data.as_deref() != Some(data)
        {
            return Err(format!(
                "{}: the record has {} sent, the program sends {}",
                wanted(front),
                json_string(&bytes_text(front.data.as_deref().unwrap_or(&[]))),
                json_string(&bytes_text(data))
            ));
        }
        if request.code.is_some() && front.code != request.code {
            // A number, or "none" where the record holds none.
            let number = |code: Option<i64>| code.map_or("none".to_string(), |c| c.to_string());
            return Err(format!(
                "{}: the record has {}, the program gives {}",
                wanted(front),
                number(front.code),
                number(request.code)
            ));
        }
        let repeating = front.repeat > 1;
        let (first, last) = (front.tick, front.tick_last);
        if now < first {
            if request.wait {
                return Ok(None);
            }
            return Err(format!(
                "{} completed at t = {} s in the record, the program asks at {} s",
                wanted(front),
                crate::sim::fixed6(first as f64 * self.dt),
                crate::sim::fixed6(now as f64 * self.dt)
            ));
        }
        if now > last {
            return Err(format!(
                "{} completed at t = {} s in the record, the program asks at {} s",
                wanted(front),
                crate::sim::fixed6(last as f64 * self.dt),
                crate::sim::fixed6(now as f64 * self.dt)
            ));
        }
        // GETC bytes one at a time, repeats one at a time.
        if front.op == Op::Getc && front.status == 1 {
            let data = front.data.clone().unwrap_or_default();
            let byte = data.get(self.cursor).copied();
            self.cursor += 1;
            let mut one = front.clone();
            one.data = byte.map(|b| vec![b]);
            if self.cursor >= data.len() {
                self.entries.pop_front();
                self.cursor = 0;
                self.done += 1;
            }
            return Ok(Some(one));
        }
        if repeating {
            front.repeat -= 1;
            // The repeats left happened from now on.
            front.tick = now;
            let mut one = front.clone();
            one.repeat = 1;
            return Ok(Some(one));
        }
        self.done += 1;
        Ok(self.entries.pop_front())
    }

    /// Whether a waiting GETC on `unit` completes at `now` (the record's next operation is
    /// not a GETC of that unit: it does, and the replay then reports the difference).
    pub fn getc_ready(&self, task: usize, unit: i64, now: u64) -> bool {
        match self.entries.front() {
            Some(entry) if entry.op == Op::Getc && entry.task == task && entry.unit == unit => {
                entry.tick <= now
            }
            _ => true,
        }
    }
}

fn parse_entry(line: &str, dt: f64) -> Result<Entry, String> {
    use serde_json::Value;
    let value: Value = serde_json::from_str(line).map_err(|err| format!("not JSON: {err}"))?;
    let object = value.as_object().ok_or("expected a JSON object")?;
    let tick_of = |key: &str| -> Result<Option<u64>, String> {
        match object.get(key) {
            None => Ok(None),
            Some(t) => {
                let seconds = t.as_f64().filter(|t| t.is_finite() && *t >= 0.0);
                let seconds = seconds.ok_or(format!("\"{key}\" is not a time in seconds"))?;
                Ok(Some((seconds / dt).round() as u64))
            }
        }
    };
    let integer = |key: &str| -> Result<Option<i64>, String> {
        match object.get(key) {
            None => Ok(None),
            Some(v) => v
                .as_i64()
                .map(Some)
                .ok_or(format!("\"{key}\" is not a whole number")),
        }
    };
    let text = |key: &str| -> Result<Option<String>, String> {
        match object.get(key) {
            None => Ok(None),
            Some(v) => v
                .as_str()
                .map(|s| Some(s.to_string()))
                .ok_or(format!("\"{key}\" is not a string")),
        }
    };
    let tick = tick_of("t")?.ok_or("no \"t\"")?;
    let op_name = text("op")?.ok_or("no \"op\"")?;
    let op = Op::from_name(&op_name).ok_or(format!("unknown operation \"{op_name}\""))?;
    let status = integer("status")?.ok_or("no \"status\"")?;
    let mut entry = Entry::new(
        tick,
        integer("task")?.unwrap_or(0).clamp(0, i64::from(u16::MAX)) as usize,
        integer("unit")?.ok_or("no \"unit\"")?,
        op,
        i32::try_from(status).map_err(|_| "\"status\" is out of range".to_string())?,
    );
    entry.handle = integer("handle")?;
    entry.code = integer("code")?;
    entry.text = text("text")?;
    entry.port = integer("port")?.and_then(|p| u16::try_from(p).ok());
    entry.size = integer("size")?;
    entry.allocated = object.get("allocated").and_then(Value::as_bool) == Some(true);
    if let Some(data) = text("data")? {
        entry.data = Some(text_bytes(&data).ok_or("\"data\" has a character above U+00FF")?);
    }
    if let Some(repeat) = integer("repeat")? {
        if repeat < 1 {
            return Err("\"repeat\" must be 1 or more".into());
        }
        entry.repeat = repeat as u64;
        entry.tick_last = tick_of("t_last")?.unwrap_or(tick);
        if entry.tick_last < tick {
            return Err("\"t_last\" is before \"t\"".into());
        }
    }
    Ok(entry)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_reads_back_as_written() {
        let mut recorder = Recorder::new(0.004);
        let mut attach = Entry::new(0, 0, 5, Op::Attach, 1);
        attach.text = Some("TCP".into());
        attach.allocated = true;
        recorder.push(attach);
        let mut read = Entry::new(3, 0, 5, Op::Read, 1);
        read.handle = Some(1);
        read.data = Some(b"1:move:\"x\"\r\n\xff\x00".to_vec());
        recorder.push(read.clone());
        for tick in 4..9 {
            recorder.push(Entry::new(
                tick,
                0,
                5,
                Op::Read,
                super::super::codes::NO_DATA,
            ));
        }
        for (tick, byte) in [(9, b'a'), (9, b'b'), (10, b'c')] {
            let mut getc = Entry::new(tick, 0, 5, Op::Getc, 1);
            getc.data = Some(vec![byte]);
            recorder.push(getc);
        }
        let text = String::from_utf8(recorder.bytes()).unwrap();
        assert_eq!(text.lines().count(), 6, "{text}");
        assert!(text.contains("\"repeat\":5,\"t_last\":0.032000"), "{text}");
        let mut replay = Replayer::parse(&text).unwrap();
        assert_eq!(replay.dt, 0.004);
        let mut request = Request::new(Op::Attach, 0, None);
        request.text = Some("TCP");
        assert_eq!(replay.take(&request, 0).unwrap().unwrap().unit, 5);
        let mut read_request = Request::new(Op::Read, 0, Some(5));
        read_request.wait = true;
        // Waiting: not yet at tick 2, completes at tick 3.
        assert_eq!(replay.take(&read_request, 2).unwrap(), None);
        assert_eq!(replay.take(&read_request, 3).unwrap().unwrap(), read);
        let no_wait = Request::new(Op::Read, 0, Some(5));
        for tick in 4..9 {
            let entry = replay.take(&no_wait, tick).unwrap().unwrap();
            assert_eq!(entry.status, -526);
        }
        let getc = Request::new(Op::Getc, 0, Some(5));
        assert!(replay.getc_ready(0, 5, 9));
        let bytes: Vec<u8> = [9, 9, 10]
            .into_iter()
            .map(|tick| replay.take(&getc, tick).unwrap().unwrap().data.unwrap()[0])
            .collect();
        assert_eq!(bytes, b"abc");
        assert!(replay.take(&getc, 11).unwrap_err().contains("record ends"));
    }

    #[test]
    fn a_replay_refuses_what_the_record_does_not_hold() {
        let mut recorder = Recorder::new(0.004);
        let mut write = Entry::new(2, 0, 5, Op::Write, 1);
        write.data = Some(b"1:done\r\n".to_vec());
        recorder.push(write);
        let text = String::from_utf8(recorder.bytes()).unwrap();
        let mut replay = Replayer::parse(&text).unwrap();
        let mut request = Request::new(Op::Write, 0, Some(5));
        request.data = Some(b"1:fail\r\n");
        let message = replay.take(&request, 2).unwrap_err();
        assert!(
            message.contains("1:done") && message.contains("1:fail"),
            "{message}"
        );
        let read = Request::new(Op::Read, 0, Some(5));
        assert!(
            replay
                .take(&read, 2)
                .unwrap_err()
                .contains("write on unit 5")
        );
        request.data = Some(b"1:done\r\n");
        assert!(replay.take(&request, 3).unwrap_err().contains("0.008000"));
        assert!(replay.take(&request, 2).unwrap().is_some());
    }

    #[test]
    fn bad_records_name_their_line() {
        assert_eq!(Replayer::parse("").unwrap_err().0, 1);
        assert_eq!(
            Replayer::parse("{\"rpl_io\":2,\"dt\":0.004}")
                .unwrap_err()
                .0,
            1
        );
        let text =
            "{\"rpl_io\":1,\"dt\":0.004}\n\n{\"t\":0,\"unit\":1,\"op\":\"fly\",\"status\":1}\n";
        let (line, message) = Replayer::parse(text).unwrap_err();
        assert_eq!(line, 3);
        assert!(message.contains("fly"));
        let text = "{\"rpl_io\":1,\"dt\":0.004}\n{\"t\":0,\"unit\":1,\"op\":\"read\",\"status\":1,\"data\":\"\u{100}\"}\n";
        assert!(Replayer::parse(text).unwrap_err().1.contains("U+00FF"));
    }
}
