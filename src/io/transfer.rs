//! The transfers of [`IoSystem`]: READ, GETC and WRITE, each asking the live device or, in a
//! replay, taking its outcome from the record (as the other operations in `ops.rs`).

use super::record::{Entry, Op, Request};
use super::*;

impl IoSystem {
    /// `READ`: the next record (disk), or what arrived (TCP, at most `max` bytes; a server
    /// also reports clients connecting and disconnecting). `record`: a random-access record
    /// number (disk). `wait`: mode bit 1 clear (disks always wait, and never need to).
    pub fn read(
        &mut self,
        clock: Clock,
        task: usize,
        lun: i64,
        record: i64,
        wait: bool,
        max: usize,
    ) -> Result<IoPoll<ReadResult>, IoError> {
        let replaying = self.replay.is_some();
        let unit = self.unit_mut(task, lun)?;
        let is_disk = matches!(unit.device, Device::Disk { .. });
        let wait = wait && !is_disk;
        let mut entry = Entry::new(clock.tick, task, lun, Op::Read, codes::SUCCESS);
        if is_disk && record != 0 {
            entry.code = Some(record);
        }
        let opened = !matches!(unit.opened, Opened::Nothing | Opened::Connecting { .. });
        if replaying {
            let mut request = Request::new(Op::Read, task, Some(lun));
            request.wait = wait;
            request.code = entry.code;
            let Some(outcome) = self.take(&request, clock)? else {
                return Ok(IoPoll::Pending);
            };
            entry.status = outcome.status;
            entry.handle = outcome.handle;
            entry.data = outcome.data;
            entry.size = outcome.size;
        } else if !opened {
            entry.status = codes::FILE_NOT_OPENED;
        } else {
            let mut notices = Vec::new();
            match &mut unit.live {
                Live::Server(server) => {
                    let (accepted, refused) = server.poll();
                    notices.extend(accepted.iter().map(|(handle, peer)| {
                        format!("unit {lun}: client {handle} connected from {peer}")
                    }));
                    notices.extend(refused.iter().map(|peer| {
                        format!(
                            "unit {lun}: client from {peer} refused: the server's /CLIENTS are all connected",
                        )
                    }));
                    match server.next_event(max) {
                        Some(tcp::ServerEvent::Opened(handle)) => {
                            entry.status = codes::CONNECTION_OPENED;
                            entry.handle = Some(handle);
                        }
                        Some(tcp::ServerEvent::Data(handle, data)) => {
                            entry.handle = Some(handle);
                            entry.data = Some(data);
                        }
                        Some(tcp::ServerEvent::Closed(handle)) => {
                            entry.status = codes::CONNECTION_CLOSED;
                            entry.handle = Some(handle);
                            notices.push(format!("unit {lun}: client {handle} disconnected"));
                        }
                        None if wait => {
                            for notice in notices {
                                self.notify(&notice);
                            }
                            return Ok(IoPoll::Pending);
                        }
                        None => entry.status = codes::NO_DATA,
                    }
                }
                Live::Client(client) => match client.read(max, unit.buffer) {
                    Ok(Some(data)) => entry.data = Some(data),
                    Ok(None) if wait => return Ok(IoPoll::Pending),
                    Ok(None) => entry.status = codes::NO_DATA,
                    Err(code) => entry.status = code,
                },
                Live::File(file) => match file.read_record(record) {
                    Ok(data) => {
                        entry.size = Some(file.last_record_size(&data) as i64);
                        entry.data = Some(data);
                    }
                    Err(code) => entry.status = code,
                },
                Live::None => entry.status = codes::FILE_NOT_OPENED,
            }
            for notice in notices {
                self.notify(&notice);
            }
        }
        let unit = self.unit_mut(task, lun)?;
        match (entry.status, entry.handle) {
            (codes::CONNECTION_OPENED, Some(handle)) => {
                unit.clients.insert(handle);
            }
            (codes::CONNECTION_CLOSED, Some(handle)) => {
                unit.clients.remove(&handle);
            }
            _ => {}
        }
        let data = entry.data.clone().unwrap_or_default();
        unit.received += data.len() as u64;
        if let Some(size) = entry.size {
            unit.size = size;
        } else if entry.status == codes::SUCCESS {
            unit.size = data.len() as i64;
        }
        let result = ReadResult {
            status: entry.status,
            data,
            handle: entry.handle,
        };
        self.finish(clock, entry);
        Ok(IoPoll::Ready(result))
    }

    /// `GETC(lun, mode)`: the next byte (0..255) or a negative code.
    pub fn getc(
        &mut self,
        clock: Clock,
        task: usize,
        lun: i64,
        wait: bool,
    ) -> Result<IoPoll<i32>, IoError> {
        let replaying = self.replay.is_some();
        let unit = self.unit_mut(task, lun)?;
        let is_disk = matches!(unit.device, Device::Disk { .. });
        let wait = wait && !is_disk;
        let mut entry = Entry::new(clock.tick, task, lun, Op::Getc, codes::SUCCESS);
        let opened = !matches!(unit.opened, Opened::Nothing | Opened::Connecting { .. });
        let value = if replaying {
            let mut request = Request::new(Op::Getc, task, Some(lun));
            request.wait = wait;
            let Some(outcome) = self.take(&request, clock)? else {
                return Ok(IoPoll::Pending);
            };
            match (outcome.status, outcome.data.as_deref()) {
                (codes::SUCCESS, Some([byte, ..])) => i32::from(*byte),
                (status, _) => status,
            }
        } else if !opened {
            codes::FILE_NOT_OPENED
        } else {
            match &mut unit.live {
                Live::Server(server) => {
                    server.poll();
                    match server.next_byte() {
                        Some(byte) => i32::from(byte),
                        None if wait => return Ok(IoPoll::Pending),
                        None => codes::NO_DATA,
                    }
                }
                Live::Client(client) => match client.read(1, unit.buffer) {
                    Ok(Some(data)) => i32::from(data[0]),
                    Ok(None) if wait => return Ok(IoPoll::Pending),
                    Ok(None) => codes::NO_DATA,
                    Err(code) => code,
                },
                Live::File(file) => file.getc(),
                Live::None => codes::FILE_NOT_OPENED,
            }
        };
        if value >= 0 {
            entry.data = Some(vec![value as u8]);
            self.unit_mut(task, lun)?.received += 1;
        } else {
            entry.status = value;
        }
        self.finish(clock, entry);
        Ok(IoPoll::Ready(value))
    }

    /// Whether a waiting GETC on the unit would complete now (the interpreter asks before it
    /// runs a statement that calls GETC, so that the statement waits as a whole).
    pub fn getc_ready(&mut self, clock: Clock, task: usize, lun: i64) -> bool {
        if let Some(replay) = &self.replay {
            return replay.getc_ready(task, lun, clock.tick);
        }
        let Some(unit) = self.units.get_mut(&(task, lun)) else {
            return true;
        };
        match &mut unit.live {
            Live::Server(server) => {
                server.poll();
                server.has_byte()
            }
            Live::Client(client) => client.byte_ready(unit.buffer),
            _ => true,
        }
    }

    /// `WRITE`: `record` (followed by CR-LF when `line_end`, except in a file of fixed-length
    /// records, which are padded instead) to a TCP client (`target`: a server's client
    /// handle, 0 the client last read from) or a disk file (`target`: a random-access record
    /// number). Pending until the peer has taken it, unless `no_wait` (`/N`).
    #[allow(clippy::too_many_arguments)]
    pub fn write(
        &mut self,
        clock: Clock,
        task: usize,
        lun: i64,
        target: i64,
        record: &[u8],
        line_end: bool,
        no_wait: bool,
    ) -> Result<IoPoll<i32>, IoError> {
        let replaying = self.replay.is_some();
        let unit = self.unit_mut(task, lun)?;
        let mut owned = record.to_vec();
        if line_end && unit.record_length == 0 {
            owned.extend_from_slice(b"\r\n");
        }
        let bytes = owned.as_slice();
        let is_tcp = unit.device == Device::Tcp;
        let mut entry = Entry::new(clock.tick, task, lun, Op::Write, codes::SUCCESS);
        entry.data = Some(bytes.to_vec());
        if target != 0 {
            entry.code = Some(target);
        }
        let opened = !matches!(unit.opened, Opened::Nothing | Opened::Connecting { .. });
        let wait = is_tcp && !no_wait;
        if replaying {
            let mut request = Request::new(Op::Write, task, Some(lun));
            request.data = Some(bytes);
            request.code = entry.code;
            request.wait = wait;
            let Some(outcome) = self.take(&request, clock)? else {
                let unit = self.unit_mut(task, lun)?;
                unit.pending = Some(Pending {
                    op: Op::Write,
                    data: bytes.to_vec(),
                    text: None,
                    handle: None,
                    code: entry.code,
                });
                return Ok(IoPoll::Pending);
            };
            entry.status = outcome.status;
            if entry.status == codes::SUCCESS {
                self.unit_mut(task, lun)?.sent += bytes.len() as u64;
            }
        } else if bytes.len() > codes::MAX_RECORD {
            entry.status = codes::RECORD_TOO_LONG;
        } else if !opened {
            entry.status = codes::FILE_NOT_OPENED;
        } else {
            let queued = match &mut unit.live {
                Live::Server(server) => server
                    .write(target, bytes)
                    .map(|()| server.pending_output()),
                Live::Client(client) => client.write(bytes).map(|()| client.pending_output()),
                Live::File(file) => file.write_record(target, bytes).map(|()| false),
                Live::None => Err(codes::FILE_NOT_OPENED),
            };
            match queued {
                Err(code) => entry.status = code,
                Ok(pending) => {
                    unit.sent += bytes.len() as u64;
                    if pending && wait {
                        unit.pending = Some(Pending {
                            op: Op::Write,
                            data: bytes.to_vec(),
                            text: None,
                            handle: (target != 0).then_some(target),
                            code: entry.code,
                        });
                        return Ok(IoPoll::Pending);
                    }
                    unit.output_pending |= pending;
                }
            }
        }
        Ok(IoPoll::Ready(self.finish(clock, entry)))
    }
}
