//! The operations of [`IoSystem`] other than the transfers (READ, GETC and WRITE are in
//! `transfer.rs`): each asks the live device (socket, file) or, in a replay, takes its
//! outcome from the record; then the unit's state follows the outcome the same way in both
//! cases, and the outcome is recorded.

use super::record::{Entry, Op, Request};
use super::*;
use crate::ast::FileAccess;

/// What a READ got.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadResult {
    /// 1 data, 100 a client connected, 101 a client disconnected, or a negative code.
    pub status: i32,
    /// The record or the bytes received.
    pub data: Vec<u8>,
    /// The client's handle (servers).
    pub handle: Option<i64>,
}

fn access_code(access: FileAccess) -> i64 {
    match access {
        FileAccess::Read => 0,
        FileAccess::Write => 1,
        FileAccess::Append => 2,
        FileAccess::Directory => 3,
    }
}

/// The device a name (or, without one, a unit number) stands for.
fn device_for(lun: Option<i64>, name: Option<&str>) -> Result<Device, IoError> {
    if let Some(name) = name {
        let upper = name.trim().to_ascii_uppercase();
        return match upper.as_str() {
            "TCP" => Ok(Device::Tcp),
            "DISK" | "SYSTEM" => Ok(Device::Disk { nfs: false }),
            "NFS" => Ok(Device::Disk { nfs: true }),
            "MONITOR" => Ok(Device::Terminal),
            _ => Err(IoError::NoDevice { device: upper }),
        };
    }
    match lun {
        Some(2..=4) => Ok(Device::Terminal),
        Some(5..=8 | 17..=19) => Ok(Device::Disk { nfs: false }),
        Some(1) => Err(IoError::NoDevice {
            device: "the manual control pendant (unit 1)".into(),
        }),
        Some(10..=15) => Err(IoError::NoDevice {
            device: format!("the serial line of unit {}", lun.unwrap_or(0)),
        }),
        Some(20..=24) => Err(IoError::NoDevice {
            device: format!("the graphics window of unit {}", lun.unwrap_or(0)),
        }),
        Some(other) => Err(IoError::NoDevice {
            device: format!("(none: unit {other} has no default device; name one)"),
        }),
        None => Err(IoError::NoDevice {
            device: "(none: ATTACH with mode 4 needs a device name)".into(),
        }),
    }
}

impl IoSystem {
    pub(super) fn take(
        &mut self,
        request: &Request<'_>,
        clock: Clock,
    ) -> Result<Option<Entry>, IoError> {
        let replay = self.replay.as_mut().expect("a replay");
        replay
            .take(request, clock.tick)
            .map_err(|message| IoError::ReplayDiverged { message })
    }

    /// Ends an operation: the unit's IOSTAT and the record.
    pub(super) fn finish(&mut self, clock: Clock, entry: Entry) -> i32 {
        let status = entry.status;
        self.set_status(entry.task, entry.unit, status);
        self.record(clock, entry);
        status
    }

    /// `ATTACH (lun, mode) $device` for a unit other than the robot: `allocate` (mode bit 3)
    /// picks the lowest free unit from 5 up. Returns the unit (-1 when none is free) and the
    /// status (1, or *Already attached*, *Device not ready*).
    pub fn attach(
        &mut self,
        clock: Clock,
        task: usize,
        requested: i64,
        allocate: bool,
        device: Option<&str>,
    ) -> Result<(i64, i32), IoError> {
        if !allocate {
            check_unit(requested)?;
        }
        let kind = device_for((!allocate).then_some(requested), device)?;
        let (lun, status) = if self.replay.is_some() {
            let mut request = Request::new(Op::Attach, task, (!allocate).then_some(requested));
            request.text = Some(kind.name());
            let entry = self.take(&request, clock)?.expect("ATTACH does not wait");
            (entry.unit, entry.status)
        } else if allocate {
            match (FIRST_ALLOCATED_UNIT..=LAST_UNIT).find(|l| !self.units.contains_key(&(task, *l)))
            {
                Some(lun) => (lun, codes::SUCCESS),
                None => (-1, codes::DEVICE_NOT_READY),
            }
        } else if self.units.contains_key(&(task, requested)) {
            (requested, codes::ALREADY_ATTACHED)
        } else {
            (requested, codes::SUCCESS)
        };
        if status == codes::SUCCESS && lun >= 0 {
            self.units.insert((task, lun), Unit::new(kind));
        }
        let mut entry = Entry::new(clock.tick, task, lun, Op::Attach, status);
        entry.text = Some(kind.name().to_string());
        entry.allocated = allocate;
        if lun >= 0 {
            self.finish(clock, entry);
        } else {
            self.record(clock, entry);
        }
        Ok((lun, status))
    }

    /// `DETACH (lun)`: closes what is open on the unit (a file written is saved; errors of
    /// that close are not reported, as in V+) and frees it. Not attached: no error.
    pub fn detach(&mut self, clock: Clock, task: usize, lun: i64) -> Result<i32, IoError> {
        check_unit(lun)?;
        if let Some(mut unit) = self.units.remove(&(task, lun)) {
            if self.replay.is_some() {
                self.take(&Request::new(Op::Detach, task, Some(lun)), clock)?;
            }
            self.close_live(task, lun, &mut unit);
            let entry = Entry::new(clock.tick, task, lun, Op::Detach, codes::SUCCESS);
            return Ok(self.finish(clock, entry));
        }
        Ok(codes::SUCCESS)
    }

    /// Detaches every unit of `task` (the normal end of its program, EXECUTE, KILL).
    pub fn detach_all(&mut self, clock: Clock, task: usize) -> Result<(), IoError> {
        let luns: Vec<i64> = self
            .units
            .keys()
            .filter(|(t, _)| *t == task)
            .map(|(_, lun)| *lun)
            .collect();
        for lun in luns {
            self.detach(clock, task, lun)?;
        }
        Ok(())
    }

    /// Closes the live objects of a unit; the status of a file's save.
    fn close_live(&self, task: usize, lun: i64, unit: &mut Unit) -> i32 {
        let status = match std::mem::replace(&mut unit.live, Live::None) {
            Live::File(mut file) => match file.commit() {
                Ok(()) => codes::SUCCESS,
                Err(code) => code,
            },
            Live::Server(server) => {
                let _ = task;
                self.notify(&format!(
                    "unit {lun}: TCP server on {} closed",
                    server.local
                ));
                codes::SUCCESS
            }
            _ => codes::SUCCESS,
        };
        unit.opened = Opened::Nothing;
        unit.clients.clear();
        unit.output_pending = false;
        unit.pending = None;
        status
    }

    /// `FOPEN (lun, mode) attributes` on a TCP unit: mode 16 a server, 0 a client (pending
    /// while it connects: [`IoSystem::resume`]).
    pub fn open(
        &mut self,
        clock: Clock,
        task: usize,
        lun: i64,
        mode: i64,
        text: &str,
    ) -> Result<IoPoll<i32>, IoError> {
        let listen = self.options.listen;
        let allow = self.options.allow_connect.clone();
        let timeout = self.options.connect_timeout;
        let replaying = self.replay.is_some();
        let unit = self.unit_mut(task, lun)?;
        if unit.device != Device::Tcp {
            return Err(IoError::WrongDevice {
                operation: "FOPEN",
                device: unit.device.name(),
                lun,
            });
        }
        if mode != 0 && mode != 16 {
            return Err(IoError::BadMode {
                operation: "FOPEN",
                mode,
                help: "FOPEN (lun, 16) opens a TCP server, FOPEN (lun, 0) a client connection",
            });
        }
        let mut entry = Entry::new(clock.tick, task, lun, Op::Open, codes::SUCCESS);
        entry.text = Some(text.to_string());
        entry.code = Some(mode);
        if unit.opened != Opened::Nothing {
            entry.status = codes::FILE_ALREADY_OPEN;
            if replaying {
                self.take(&open_request(&entry, false), clock)?;
            }
            return Ok(IoPoll::Ready(self.finish(clock, entry)));
        }
        let attributes = match attributes::parse(text) {
            Ok(attributes) => attributes,
            Err(code) => {
                entry.status = code;
                if replaying {
                    self.take(&open_request(&entry, false), clock)?;
                }
                return Ok(IoPoll::Ready(self.finish(clock, entry)));
            }
        };
        let host = attributes
            .address
            .clone()
            .unwrap_or_else(|| attributes.name.clone());
        if mode == 0 && (host.is_empty() || attributes.remote_port.is_none()) {
            entry.status = codes::ILLEGAL_VALUE;
            if replaying {
                self.take(&open_request(&entry, false), clock)?;
            }
            return Ok(IoPoll::Ready(self.finish(clock, entry)));
        }
        unit.buffer = attributes.buffer_size;
        if mode == 0 {
            unit.opened = Opened::Connecting { host: host.clone() };
            unit.pending = Some(Pending {
                op: Op::Open,
                data: Vec::new(),
                text: Some(text.to_string()),
                handle: None,
                code: Some(mode),
            });
            if !replaying {
                unit.live = Live::Client(Box::new(tcp::Client::connect(
                    host,
                    attributes.remote_port.unwrap_or(0),
                    allow,
                    timeout,
                )));
            }
            return self.resume(clock, task, lun);
        }
        // A server.
        if replaying {
            let entry_back = self
                .take(&open_request(&entry, false), clock)?
                .expect("a server opens at once");
            entry.status = entry_back.status;
            entry.port = entry_back.port;
            if entry.status == codes::SUCCESS {
                let unit = self.unit_mut(task, lun)?;
                unit.opened = Opened::Server {
                    port: entry.port.unwrap_or(0),
                    clients: attributes.clients,
                };
                self.notify(&format!(
                    "unit {lun}: TCP server on port {} replayed from the record (no socket)",
                    entry.port.unwrap_or(0)
                ));
            }
            return Ok(IoPoll::Ready(self.finish(clock, entry)));
        }
        let port = attributes.local_port.unwrap_or(0);
        match tcp::Server::bind(listen, port, attributes.clients, attributes.buffer_size) {
            Ok(server) => {
                let local = server.local;
                unit.opened = Opened::Server {
                    port: local.port(),
                    clients: attributes.clients,
                };
                unit.live = Live::Server(Box::new(server));
                entry.port = Some(local.port());
                self.notify(&format!(
                    "unit {lun}: TCP server listening on {local} (up to {} client{})",
                    attributes.clients,
                    if attributes.clients == 1 { "" } else { "s" }
                ));
            }
            Err(code) => {
                entry.status = code;
                self.notify(&format!(
                    "unit {lun}: cannot listen on {}: {} ({code})",
                    std::net::SocketAddr::new(listen, port),
                    crate::interp::functions::messages::message(code).unwrap_or("error")
                ));
            }
        }
        Ok(IoPoll::Ready(self.finish(clock, entry)))
    }

    /// Goes on with the operation a unit waits on (a client's connection, a WRITE the peer
    /// has not taken yet). Nothing pending: the unit's status.
    pub fn resume(&mut self, clock: Clock, task: usize, lun: i64) -> Result<IoPoll<i32>, IoError> {
        let replaying = self.replay.is_some();
        let unit = self.unit_mut(task, lun)?;
        let Some(pending) = unit.pending.clone() else {
            let status = self
                .status
                .get(&(task, lun))
                .copied()
                .unwrap_or(codes::SUCCESS);
            return Ok(IoPoll::Ready(status));
        };
        let mut entry = Entry::new(clock.tick, task, lun, pending.op, codes::SUCCESS);
        entry.text = pending.text.clone();
        entry.code = pending.code;
        entry.handle = pending.handle;
        if pending.op == Op::Write {
            entry.data = Some(pending.data.clone());
        }
        if replaying {
            let mut request = Request::new(pending.op, task, Some(lun));
            request.wait = true;
            request.text = pending.text.as_deref();
            request.code = pending.code;
            if pending.op == Op::Write {
                request.data = Some(&pending.data);
            }
            let Some(outcome) = self.take(&request, clock)? else {
                return Ok(IoPoll::Pending);
            };
            entry.status = outcome.status;
            let unit = self.unit_mut(task, lun)?;
            unit.pending = None;
            if pending.op == Op::Open {
                unit.opened = match (&unit.opened, outcome.status) {
                    (Opened::Connecting { host }, codes::SUCCESS) => {
                        Opened::Client { peer: host.clone() }
                    }
                    _ => Opened::Nothing,
                };
            }
            return Ok(IoPoll::Ready(self.finish(clock, entry)));
        }
        match pending.op {
            Op::Open => {
                let Live::Client(client) = &mut unit.live else {
                    unit.pending = None;
                    unit.opened = Opened::Nothing;
                    entry.status = codes::COMMUNICATION_ERROR;
                    return Ok(IoPoll::Ready(self.finish(clock, entry)));
                };
                match client.poll_connect() {
                    None => return Ok(IoPoll::Pending),
                    Some(Ok(peer)) => {
                        unit.opened = Opened::Client {
                            peer: peer.to_string(),
                        };
                        unit.pending = None;
                        self.notify(&format!("unit {lun}: connected to {peer}"));
                    }
                    Some(Err(code)) => {
                        unit.opened = Opened::Nothing;
                        unit.live = Live::None;
                        unit.pending = None;
                        entry.status = code;
                    }
                }
            }
            _ => {
                let (still, closed) = match &mut unit.live {
                    Live::Server(server) => {
                        server.service();
                        let closed = pending
                            .handle
                            .and_then(|h| server.clients.get(&h))
                            .is_some_and(|c| c.closed);
                        (server.pending_output(), closed)
                    }
                    Live::Client(client) => {
                        client.service();
                        let closed = client.connection().is_none_or(|c| c.closed);
                        (client.pending_output(), closed)
                    }
                    _ => (false, false),
                };
                if still && !closed {
                    return Ok(IoPoll::Pending);
                }
                unit.pending = None;
                unit.output_pending = false;
                if closed {
                    entry.status = codes::CONNECTION_TERMINATED;
                }
            }
        }
        Ok(IoPoll::Ready(self.finish(clock, entry)))
    }

    /// `FOPENR/W/A/D (lun, record_length, mode) spec` on a disk unit.
    #[allow(clippy::too_many_arguments)]
    pub fn open_file(
        &mut self,
        clock: Clock,
        task: usize,
        lun: i64,
        access: FileAccess,
        record_length: i64,
        mode: i64,
        spec: &str,
    ) -> Result<i32, IoError> {
        let replaying = self.replay.is_some();
        let sandbox = self.sandbox.clone();
        let unit = self.disk_unit_mut(task, lun, access.keyword())?;
        let mut entry = Entry::new(clock.tick, task, lun, Op::OpenFile, codes::SUCCESS);
        entry.text = Some(spec.to_string());
        entry.code = Some(access_code(access));
        let already_open = unit.opened != Opened::Nothing;
        if replaying {
            let mut request = Request::new(Op::OpenFile, task, Some(lun));
            request.text = Some(spec);
            request.code = entry.code;
            let outcome = self.take(&request, clock)?.expect("FOPEN_ does not wait");
            entry.status = outcome.status;
            entry.size = outcome.size;
        } else if already_open {
            entry.status = codes::FILE_ALREADY_OPEN;
        } else {
            match disk::open(&sandbox, access, spec, record_length, mode) {
                Ok(file) => {
                    entry.size = Some(file.content.len() as i64);
                    unit.live = Live::File(Box::new(file));
                }
                Err(code) => entry.status = code,
            }
        }
        let unit = self.unit_mut(task, lun)?;
        if entry.status == codes::SUCCESS {
            let name = match &unit.live {
                Live::File(file) => file.name.clone(),
                _ => spec.to_string(),
            };
            unit.opened = Opened::File { name, access };
            unit.size = entry.size.unwrap_or(0);
            unit.record_length = record_length;
        }
        Ok(self.finish(clock, entry))
    }

    /// `FCLOSE (lun)`.
    pub fn close(&mut self, clock: Clock, task: usize, lun: i64) -> Result<i32, IoError> {
        let replaying = self.replay.is_some();
        check_unit(lun)?;
        let mut unit = self
            .units
            .remove(&(task, lun))
            .ok_or(IoError::NotAttached { lun })?;
        let mut entry = Entry::new(clock.tick, task, lun, Op::Close, codes::SUCCESS);
        let result = (|| {
            if replaying {
                let outcome = self
                    .take(&Request::new(Op::Close, task, Some(lun)), clock)?
                    .expect("FCLOSE does not wait");
                entry.status = outcome.status;
                self.close_live(task, lun, &mut unit);
            } else if unit.opened == Opened::Nothing {
                entry.status = codes::FILE_NOT_OPENED;
            } else {
                entry.status = self.close_live(task, lun, &mut unit);
            }
            Ok(())
        })();
        self.units.insert((task, lun), unit);
        result?;
        Ok(self.finish(clock, entry))
    }

    /// `FEMPTY (lun)`: a file's data written out now; `FSEEK (lun, record)`.
    pub fn empty_or_seek(
        &mut self,
        clock: Clock,
        task: usize,
        lun: i64,
        seek: Option<i64>,
    ) -> Result<i32, IoError> {
        let replaying = self.replay.is_some();
        let op = if seek.is_some() { Op::Seek } else { Op::Empty };
        let unit = self.unit_mut(task, lun)?;
        let mut entry = Entry::new(clock.tick, task, lun, op, codes::SUCCESS);
        entry.code = seek;
        if replaying {
            let mut request = Request::new(op, task, Some(lun));
            request.code = seek;
            entry.status = self.take(&request, clock)?.expect("no wait").status;
        } else {
            entry.status = match (&mut unit.live, seek) {
                (Live::File(file), Some(record)) => {
                    file.seek(record).err().unwrap_or(codes::SUCCESS)
                }
                (Live::File(file), None) => match file.commit() {
                    Ok(()) => codes::SUCCESS,
                    Err(code) => code,
                },
                (Live::None, _) if unit.opened == Opened::Nothing => codes::FILE_NOT_OPENED,
                _ => codes::ILLEGAL_COMMAND,
            };
        }
        Ok(self.finish(clock, entry))
    }

    /// `FCMND (lun, code) $out, $in`: on a disk unit 6 rename, 14 and 15 make and remove a
    /// subdirectory; on a TCP server 600 closes the client whose handle `$INTB` packs in
    /// `out`; 601 (PING) answers for the hosts a client may connect to.
    pub fn command(
        &mut self,
        clock: Clock,
        task: usize,
        lun: i64,
        code: i64,
        out: &[u8],
    ) -> Result<(i32, Option<Vec<u8>>), IoError> {
        let replaying = self.replay.is_some();
        let sandbox = self.sandbox.clone();
        let allow = self.options.allow_connect.clone();
        let unit = self.unit_mut(task, lun)?;
        let mut entry = Entry::new(clock.tick, task, lun, Op::Command, codes::SUCCESS);
        let out_text = bytes_string(out);
        entry.text = Some(out_text.clone());
        entry.code = Some(code);
        if replaying {
            let mut request = Request::new(Op::Command, task, Some(lun));
            request.text = Some(&out_text);
            request.code = Some(code);
            let outcome = self.take(&request, clock)?.expect("FCMND does not wait");
            entry.status = outcome.status;
            entry.data = outcome.data;
            if code == 600
                && let Some(handle) = handle_of(out)
            {
                self.unit_mut(task, lun)?.clients.remove(&handle);
            }
        } else {
            entry.status = match (unit.device, code) {
                (Device::Tcp, 600) => match (&mut unit.live, handle_of(out)) {
                    (Live::Server(server), Some(handle)) => {
                        let status = server.close_client(handle);
                        unit.clients.remove(&handle);
                        status
                    }
                    (Live::Server(_), None) => codes::INVALID_CONNECTION,
                    _ => codes::FILE_NOT_OPENED,
                },
                (Device::Tcp, 601) => {
                    let host = out_text.trim();
                    let loopback = host.eq_ignore_ascii_case("localhost")
                        || host.parse::<IpAddr>().is_ok_and(|ip| ip.is_loopback());
                    let named = allow
                        .iter()
                        .any(|a| a == "*" || a.eq_ignore_ascii_case(host));
                    if loopback || named {
                        codes::SUCCESS
                    } else {
                        codes::NETWORK_TIMEOUT
                    }
                }
                (Device::Disk { .. }, _) if unit.opened != Opened::Nothing => {
                    codes::FILE_ALREADY_OPEN
                }
                (Device::Disk { .. }, _) => disk::command(&sandbox, code, &out_text),
                _ => codes::ILLEGAL_COMMAND,
            };
        }
        let reply = entry.data.clone();
        Ok((self.finish(clock, entry), reply))
    }

    /// `FDELETE (lun) spec` on a disk unit.
    pub fn delete(
        &mut self,
        clock: Clock,
        task: usize,
        lun: i64,
        spec: &str,
    ) -> Result<i32, IoError> {
        let replaying = self.replay.is_some();
        let sandbox = self.sandbox.clone();
        let unit = self.disk_unit_mut(task, lun, "FDELETE")?;
        let open = unit.opened != Opened::Nothing;
        let mut entry = Entry::new(clock.tick, task, lun, Op::Delete, codes::SUCCESS);
        entry.text = Some(spec.to_string());
        entry.status = if replaying {
            let mut request = Request::new(Op::Delete, task, Some(lun));
            request.text = Some(spec);
            self.take(&request, clock)?.expect("no wait").status
        } else if open {
            codes::FILE_ALREADY_OPEN
        } else {
            disk::delete(&sandbox, spec)
        };
        Ok(self.finish(clock, entry))
    }
}

/// The client handle FCMND 600 packs with `$INTB(handle)`: two bytes, most significant
/// first (a longer string: its first two bytes).
fn handle_of(out: &[u8]) -> Option<i64> {
    match out {
        [high, low, ..] => Some(i64::from(i16::from_be_bytes([*high, *low]))),
        _ => None,
    }
}

fn open_request<'a>(entry: &'a Entry, wait: bool) -> Request<'a> {
    let mut request = Request::new(Op::Open, entry.task, Some(entry.unit));
    request.text = entry.text.as_deref();
    request.code = entry.code;
    request.wait = wait;
    request
}
