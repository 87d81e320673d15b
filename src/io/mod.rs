//! The controller's logical units and devices (V+ Language User's Guide, chapter 9; Reference
//! Guide: ATTACH, DETACH, FOPEN, FOPEN_, FCLOSE, FCMND, FDELETE, READ, WRITE, GETC, IOSTAT).
//!
//! [`IoSystem`] owns every unit a program attached, the sockets and the files behind them: TCP
//! servers and clients on real sockets ([`tcp`]), disk files in one sandbox directory
//! ([`disk`]), and the record and replay of everything that crosses them ([`record`]). The
//! interpreter calls it with plain values (unit numbers, bytes, attribute strings) and gets
//! V+ status codes back: an operation that did not work is a status for `IOSTAT`, as on a V+
//! controller; only a mistake in the statement itself (a unit that is no unit, one not
//! attached, the wrong device) is an [`IoError`] that stops the program.
//!
//! Units belong to a task (V+: "each program task has its own sets of disk ... logical
//! units"): the key is (task, unit). An operation that has to wait (a READ in wait mode, a
//! client connecting, a WRITE the peer has not taken yet) answers [`IoPoll::Pending`]; the
//! interpreter lets a control period pass and asks again (READ, GETC) or calls
//! [`IoSystem::resume`] (FOPEN's connect, WRITE).

pub mod attributes;
pub mod codes;
pub mod disk;
mod error;
mod ops;
pub mod record;
pub mod tcp;
mod transfer;

pub use error::IoError;
pub use ops::ReadResult;

use std::collections::BTreeMap;
use std::net::{IpAddr, Ipv4Addr};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use record::{Recorder, Replayer};

/// Where a front-end shows what the I/O system announces (a server listening, a client
/// connected): a line of text, at once.
pub type Notify = Arc<dyn Fn(&str) + Send + Sync>;

/// Settings of the I/O system (the command line's `--listen`, `--allow-connect`, `--disk`,
/// `--record-io`, `--replay-io`).
#[derive(Clone)]
pub struct IoOptions {
    /// The address TCP servers listen on (default 127.0.0.1).
    pub listen: IpAddr,
    /// Hosts a client unit may connect to besides loopback ones (names, addresses, `*`).
    pub allow_connect: Vec<String>,
    /// The disk sandbox.
    pub disk: PathBuf,
    /// The command's own files, which the program may read but not write, rename or delete
    /// (*Protection error*): `rpl run`'s modules, robot, cell, trace, events, record.
    pub protected: Vec<PathBuf>,
    /// How long a client's connection attempt may take (then *Network timeout*).
    pub connect_timeout: Duration,
    /// Record every operation (`--record-io`).
    pub record: bool,
    /// Replay a record instead of touching sockets and files (`--replay-io`).
    pub replay: Option<Replayer>,
    /// Announcements.
    pub notify: Option<Notify>,
}

impl Default for IoOptions {
    fn default() -> Self {
        IoOptions {
            listen: IpAddr::V4(Ipv4Addr::LOCALHOST),
            allow_connect: Vec::new(),
            disk: PathBuf::from("disk"),
            protected: Vec::new(),
            connect_timeout: Duration::from_secs(5),
            record: false,
            replay: None,
            notify: None,
        }
    }
}

impl std::fmt::Debug for IoOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IoOptions")
            .field("listen", &self.listen)
            .field("allow_connect", &self.allow_connect)
            .field("disk", &self.disk)
            .field("record", &self.record)
            .field("replay", &self.replay.is_some())
            .finish()
    }
}

/// The simulated time of an operation: the control period it happens in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clock {
    /// Control periods since the start.
    pub tick: u64,
    /// The period, seconds.
    pub dt: f64,
}

/// An operation's answer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum IoPoll<T> {
    Ready(T),
    /// Not complete: let a control period pass and ask again.
    Pending,
}

/// The device behind a unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Device {
    /// The TCP driver.
    Tcp,
    /// The disk (`DISK`, `SYSTEM`) or the network file system (`NFS`): both the sandbox.
    Disk { nfs: bool },
    /// The system terminal (units 2 to 4, `MONITOR`): TYPE's output, PROMPT's input.
    Terminal,
}

impl Device {
    /// The V+ device name.
    pub fn name(self) -> &'static str {
        match self {
            Device::Tcp => "TCP",
            Device::Disk { nfs: false } => "DISK",
            Device::Disk { nfs: true } => "NFS",
            Device::Terminal => "MONITOR",
        }
    }
}

/// What is open on a unit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Opened {
    Nothing,
    /// A client unit connecting.
    Connecting {
        host: String,
    },
    /// A server: its port and client limit.
    Server {
        port: u16,
        clients: usize,
    },
    /// A client unit, connected.
    Client {
        peer: String,
    },
    /// A disk file (or directory): its sandbox-relative name.
    File {
        name: String,
        access: crate::ast::FileAccess,
    },
}

/// The live objects behind a unit (none in a replay).
#[derive(Debug)]
enum Live {
    None,
    Server(Box<tcp::Server>),
    Client(Box<tcp::Client>),
    File(Box<disk::DiskFile>),
}

/// An operation a unit waits on, kept so that a replay can complete it from the record.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Pending {
    op: record::Op,
    data: Vec<u8>,
    text: Option<String>,
    handle: Option<i64>,
    code: Option<i64>,
}

/// One attached logical unit.
#[derive(Debug)]
struct Unit {
    device: Device,
    opened: Opened,
    /// IOSTAT(lun, 2): the size of the last file opened or record read.
    size: i64,
    /// The connected clients of a server (their handles).
    clients: std::collections::BTreeSet<i64>,
    /// A no-wait WRITE not yet taken by the peer (IOSTAT(lun, 3) is 0).
    output_pending: bool,
    pending: Option<Pending>,
    /// Bytes the program received and sent on the unit.
    received: u64,
    sent: u64,
    /// A TCP unit's `/BUFFER_SIZE`.
    buffer: usize,
    /// A disk file's fixed record length (0: variable-length records).
    record_length: i64,
    live: Live,
}

impl Unit {
    fn new(device: Device) -> Self {
        Unit {
            device,
            opened: Opened::Nothing,
            size: 0,
            clients: Default::default(),
            output_pending: false,
            pending: None,
            received: 0,
            sent: 0,
            buffer: attributes::DEFAULT_BUFFER_SIZE,
            record_length: 0,
            live: Live::None,
        }
    }
}

/// A unit as the monitor's STATUS shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitSummary {
    pub task: usize,
    pub unit: i64,
    pub device: Device,
    pub opened: Opened,
    /// Its IOSTAT.
    pub status: i32,
    /// Connected clients (servers).
    pub clients: Vec<i64>,
    pub received: u64,
    pub sent: u64,
}

impl UnitSummary {
    /// One line for the monitor's STATUS: `unit 5 (task 0): TCP server on port 5000, 2 of 10
    /// clients (1, 2), 11 bytes in, 22 out, IOSTAT 1`.
    pub fn describe(&self) -> String {
        let what = match &self.opened {
            Opened::Nothing => "attached, nothing open".to_string(),
            Opened::Connecting { host } => format!("connecting to {host}"),
            Opened::Server { port, clients } => {
                let handles: Vec<String> = self.clients.iter().map(i64::to_string).collect();
                let list = if handles.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", handles.join(", "))
                };
                format!(
                    "server on port {port}, {} of {clients} client{}{list}",
                    self.clients.len(),
                    if *clients == 1 { "" } else { "s" }
                )
            }
            Opened::Client { peer } => format!("client of {peer}"),
            Opened::File { name, access } => format!("{} {name}", access.keyword()),
        };
        format!(
            "unit {} (task {}): {} {what}, {} bytes in, {} out, IOSTAT {}",
            self.unit,
            self.task,
            self.device.name(),
            self.received,
            self.sent,
            self.status
        )
    }
}

/// The lowest unit V+ hands out with ATTACH mode bit 3 (0 is the robot, 1 the pendant, 2 to
/// 4 the terminal), and the highest unit number.
pub const FIRST_ALLOCATED_UNIT: i64 = 5;
pub const LAST_UNIT: i64 = 31;

/// See the module documentation.
#[derive(Debug)]
pub struct IoSystem {
    options: IoOptions,
    units: BTreeMap<(usize, i64), Unit>,
    /// IOSTAT of every unit used, attached or not any more.
    status: BTreeMap<(usize, i64), i32>,
    recorder: Option<Recorder>,
    replay: Option<Replayer>,
    sandbox: disk::Sandbox,
}

impl Default for IoSystem {
    fn default() -> Self {
        IoSystem::new(IoOptions::default())
    }
}

impl IoSystem {
    /// An I/O system with no unit attached.
    pub fn new(mut options: IoOptions) -> Self {
        let replay = options.replay.take();
        IoSystem {
            sandbox: disk::Sandbox::new(options.disk.clone())
                .with_protected(options.protected.clone()),
            recorder: None,
            units: BTreeMap::new(),
            status: BTreeMap::new(),
            replay,
            options,
        }
    }

    /// The settings.
    pub fn options(&self) -> &IoOptions {
        &self.options
    }

    /// Whether operations come from a record.
    pub fn is_replay(&self) -> bool {
        self.replay.is_some()
    }

    /// The record so far (`--record-io`), `None` when not recording.
    pub fn record_bytes(&self, dt: f64) -> Option<Vec<u8>> {
        if !self.options.record {
            return None;
        }
        Some(match &self.recorder {
            Some(recorder) => recorder.bytes(),
            None => Recorder::new(dt).bytes(),
        })
    }

    /// Operations of the replayed record not used (a run that ended early).
    pub fn replay_remaining(&self) -> Option<usize> {
        self.replay.as_ref().map(Replayer::remaining)
    }

    /// Whether any unit is attached.
    pub fn has_units(&self) -> bool {
        !self.units.is_empty()
    }

    /// Whether a TCP unit is attached: the control period then follows the wall clock. Not in
    /// a replay, which uses no socket.
    pub fn network_open(&self) -> bool {
        self.replay.is_none() && self.units.values().any(|u| u.device == Device::Tcp)
    }

    /// Whether output waits to be sent ([`IoSystem::service`] then has work).
    pub fn needs_service(&self) -> bool {
        self.units.values().any(|u| u.output_pending)
    }

    /// Sends queued output; once per control period while [`IoSystem::needs_service`].
    pub fn service(&mut self) {
        for unit in self.units.values_mut() {
            if !unit.output_pending {
                continue;
            }
            let pending = match &mut unit.live {
                Live::Server(server) => {
                    server.service();
                    server.pending_output()
                }
                Live::Client(client) => {
                    client.service();
                    client.pending_output()
                }
                _ => false,
            };
            // In a replay the record says when a waiting WRITE completed; a no-wait one is
            // complete for IOSTAT from the next period on.
            unit.output_pending = pending && self.replay.is_none();
        }
    }

    /// The device of an attached unit.
    pub fn device(&self, task: usize, lun: i64) -> Option<Device> {
        self.units.get(&(task, lun)).map(|u| u.device)
    }

    /// Whether the unit is a TCP server (its READ's record operand is a handle variable).
    pub fn is_server(&self, task: usize, lun: i64) -> bool {
        matches!(
            self.units.get(&(task, lun)).map(|u| &u.opened),
            Some(Opened::Server { .. })
        )
    }

    /// Every attached unit, by task and number.
    pub fn summaries(&self) -> Vec<UnitSummary> {
        self.units
            .iter()
            .map(|(&(task, unit), u)| UnitSummary {
                task,
                unit,
                device: u.device,
                opened: u.opened.clone(),
                status: self
                    .status
                    .get(&(task, unit))
                    .copied()
                    .unwrap_or(codes::SUCCESS),
                clients: u.clients.iter().copied().collect(),
                received: u.received,
                sent: u.sent,
            })
            .collect()
    }

    /// `IOSTAT(lun, mode)`: 0 the last operation's status, 1 a pre-read's (none: 1), 2 the
    /// size of the last file opened or record read, 3 an outstanding write's (0 while a
    /// no-wait WRITE is not taken yet, else 1). A unit never used reads *Not attached*.
    pub fn iostat(&self, task: usize, lun: i64, mode: i64) -> Result<i32, IoError> {
        check_unit(lun)?;
        if lun == 0 {
            return Ok(codes::SUCCESS);
        }
        let unit = self.units.get(&(task, lun));
        Ok(match mode {
            0 => self
                .status
                .get(&(task, lun))
                .copied()
                .unwrap_or(codes::NOT_ATTACHED),
            1 => codes::SUCCESS,
            2 => unit.map_or(0, |u| u.size.clamp(0, i64::from(i32::MAX)) as i32),
            3 => match unit {
                Some(u) if u.output_pending || u.pending.is_some() => codes::NOT_COMPLETE,
                _ => codes::SUCCESS,
            },
            _ => {
                return Err(IoError::BadMode {
                    operation: "IOSTAT",
                    mode,
                    help: "IOSTAT(lun, mode): 0 the last status, 1 pre-read, 2 size, 3 output",
                });
            }
        })
    }

    fn notify(&self, text: &str) {
        if let Some(notify) = &self.options.notify {
            notify(text);
        }
    }

    /// Sets a unit's IOSTAT from outside an operation (READ's string variables overflowed).
    pub fn note_status(&mut self, task: usize, lun: i64, status: i32) {
        self.set_status(task, lun, status);
    }

    fn set_status(&mut self, task: usize, lun: i64, status: i32) {
        self.status.insert((task, lun), status);
    }

    fn record(&mut self, clock: Clock, entry: record::Entry) {
        if self.options.record {
            self.recorder
                .get_or_insert_with(|| Recorder::new(clock.dt))
                .push(entry);
        }
    }

    fn unit_mut(&mut self, task: usize, lun: i64) -> Result<&mut Unit, IoError> {
        check_unit(lun)?;
        self.units
            .get_mut(&(task, lun))
            .ok_or(IoError::NotAttached { lun })
    }

    /// The unit, which `operation` (a disk-only statement) needs attached to the disk.
    fn disk_unit_mut(
        &mut self,
        task: usize,
        lun: i64,
        operation: &'static str,
    ) -> Result<&mut Unit, IoError> {
        let unit = self.unit_mut(task, lun)?;
        if !matches!(unit.device, Device::Disk { .. }) {
            return Err(IoError::WrongDevice {
                operation,
                device: unit.device.name(),
                lun,
            });
        }
        Ok(unit)
    }
}

/// A unit number RPL has: 0 to 31.
pub fn check_unit(lun: i64) -> Result<(), IoError> {
    if (0..=LAST_UNIT).contains(&lun) {
        Ok(())
    } else {
        Err(IoError::BadUnit { lun })
    }
}

/// A V+ string's bytes: characters 0..255 are one byte each (as `$CHR` makes them), any other
/// character its UTF-8 bytes.
pub fn string_bytes(text: &str) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(text.len());
    for c in text.chars() {
        match u8::try_from(u32::from(c)) {
            Ok(byte) => bytes.push(byte),
            Err(_) => {
                let mut buffer = [0u8; 4];
                bytes.extend_from_slice(c.encode_utf8(&mut buffer).as_bytes());
            }
        }
    }
    bytes
}

/// Received bytes as a V+ string: one character per byte.
pub fn bytes_string(bytes: &[u8]) -> String {
    bytes.iter().map(|&b| char::from(b)).collect()
}
