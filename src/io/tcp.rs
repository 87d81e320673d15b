//! TCP on real sockets (std::net, non-blocking; no async runtime): a V+ server unit (a
//! listener and up to `/CLIENTS` connections, one handle each) and a client unit (one
//! connection, made on a helper thread so that the control period goes on while it
//! connects). Sockets are serviced when the program does I/O on the unit and once per control
//! period while output is pending; what arrives in between waits in the host's buffers.
//!
//! Delivery follows the reference guide's READ: a READ returns what has arrived from one
//! client, up to what the variables hold (and at most `/BUFFER_SIZE` bytes are taken from the
//! socket at a time), with no record terminator: the program splits messages itself.

use std::collections::{BTreeMap, VecDeque};
use std::io::{ErrorKind, Read, Write};
use std::net::{IpAddr, SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::sync::mpsc;
use std::time::Duration;

use super::codes;

/// Most bytes queued for one connection that its peer has not taken yet (1 MiB): a WRITE
/// that would queue more fails with *I/O queue full*.
pub const MAX_PENDING_OUTPUT: usize = 1 << 20;

/// One connection, either side.
#[derive(Debug)]
pub struct Connection {
    stream: TcpStream,
    /// The peer's address.
    pub peer: SocketAddr,
    /// Received, not yet read by the program.
    input: VecDeque<u8>,
    /// Written by the program, not yet taken by the host.
    output: VecDeque<u8>,
    /// The peer closed its side (or the connection failed).
    pub closed: bool,
    /// Bytes received and sent, for STATUS.
    pub received: u64,
    pub sent: u64,
}

impl Connection {
    fn new(stream: TcpStream, peer: SocketAddr) -> std::io::Result<Self> {
        stream.set_nonblocking(true)?;
        // Command/answer protocols send small messages: no Nagle delay.
        let _ = stream.set_nodelay(true);
        Ok(Connection {
            stream,
            peer,
            input: VecDeque::new(),
            output: VecDeque::new(),
            closed: false,
            received: 0,
            sent: 0,
        })
    }

    /// Takes what has arrived (while fewer than `capacity` bytes wait unread) and sends what
    /// is queued, without blocking.
    fn pump(&mut self, capacity: usize) {
        let mut buffer = [0u8; 4096];
        while !self.closed && self.input.len() < capacity {
            let room = (capacity - self.input.len()).min(buffer.len());
            match self.stream.read(&mut buffer[..room]) {
                Ok(0) => self.closed = true,
                Ok(n) => {
                    self.input.extend(&buffer[..n]);
                    self.received += n as u64;
                }
                Err(err) if err.kind() == ErrorKind::WouldBlock => break,
                Err(err) if err.kind() == ErrorKind::Interrupted => {}
                Err(_) => self.closed = true,
            }
        }
        self.flush();
    }

    fn flush(&mut self) {
        while !self.output.is_empty() && !self.closed {
            let (front, _) = self.output.as_slices();
            match self.stream.write(front) {
                Ok(0) => self.closed = true,
                Ok(n) => {
                    self.output.drain(..n);
                    self.sent += n as u64;
                }
                Err(err) if err.kind() == ErrorKind::WouldBlock => break,
                Err(err) if err.kind() == ErrorKind::Interrupted => {}
                Err(_) => self.closed = true,
            }
        }
        if self.closed {
            self.output.clear();
        }
    }

    /// Up to `max` received bytes.
    fn take(&mut self, max: usize) -> Vec<u8> {
        let n = self.input.len().min(max);
        self.input.drain(..n).collect()
    }

    /// Queues `bytes`; `Err` a V+ code when the connection is gone or too much is queued.
    fn queue(&mut self, bytes: &[u8]) -> Result<(), i32> {
        if self.closed {
            return Err(codes::CONNECTION_TERMINATED);
        }
        if self.output.len() + bytes.len() > MAX_PENDING_OUTPUT {
            return Err(codes::IO_QUEUE_FULL);
        }
        self.output.extend(bytes);
        self.flush();
        if self.closed {
            return Err(codes::CONNECTION_TERMINATED);
        }
        Ok(())
    }

    fn has_input(&self) -> bool {
        !self.input.is_empty()
    }

    /// Output still queued.
    pub fn pending_output(&self) -> bool {
        !self.output.is_empty()
    }
}

/// What a server READ found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ServerEvent {
    /// A client connected: its handle.
    Opened(i64),
    /// Data from a client.
    Data(i64, Vec<u8>),
    /// A client disconnected (its data all read): its handle, now free.
    Closed(i64),
}

/// A server unit.
#[derive(Debug)]
pub struct Server {
    listener: TcpListener,
    /// The address it listens on.
    pub local: SocketAddr,
    /// Connected clients by handle.
    pub clients: BTreeMap<i64, Connection>,
    max_clients: usize,
    buffer_size: usize,
    /// Connections accepted, not yet reported by a READ.
    opened: VecDeque<i64>,
    /// The handle served last (READs go round the clients from the next one).
    cursor: i64,
    /// The client a WRITE without a handle answers: the last one a READ returned data of.
    pub last_client: Option<i64>,
    /// Clients turned away because `/CLIENTS` were connected.
    pub refused: u64,
}

impl Server {
    /// Listens on `address:port` (port 0: one the host assigns). Error: a V+ code.
    pub fn bind(
        address: IpAddr,
        port: u16,
        clients: usize,
        buffer_size: usize,
    ) -> Result<Self, i32> {
        let listener = TcpListener::bind((address, port)).map_err(|err| match err.kind() {
            ErrorKind::AddrInUse => codes::OUT_OF_NETWORK_RESOURCES,
            ErrorKind::PermissionDenied => codes::PROTECTION_ERROR,
            ErrorKind::AddrNotAvailable => codes::UNKNOWN_NODE,
            _ => codes::COMMUNICATION_ERROR,
        })?;
        listener
            .set_nonblocking(true)
            .map_err(|_| codes::COMMUNICATION_ERROR)?;
        let local = listener
            .local_addr()
            .map_err(|_| codes::COMMUNICATION_ERROR)?;
        Ok(Server {
            listener,
            local,
            clients: BTreeMap::new(),
            max_clients: clients,
            buffer_size,
            opened: VecDeque::new(),
            cursor: 0,
            last_client: None,
            refused: 0,
        })
    }

    /// Accepts waiting connections (a client beyond `/CLIENTS` is closed at once) and pumps
    /// every connection. Returns the peers accepted and refused, for notices.
    pub fn poll(&mut self) -> (Vec<(i64, SocketAddr)>, Vec<SocketAddr>) {
        let mut accepted = Vec::new();
        let mut refused = Vec::new();
        loop {
            match self.listener.accept() {
                Ok((stream, peer)) => {
                    if self.clients.len() >= self.max_clients {
                        drop(stream);
                        self.refused += 1;
                        refused.push(peer);
                        continue;
                    }
                    let Ok(connection) = Connection::new(stream, peer) else {
                        continue;
                    };
                    let handle = (1..).find(|h| !self.clients.contains_key(h)).unwrap_or(1);
                    self.clients.insert(handle, connection);
                    self.opened.push_back(handle);
                    accepted.push((handle, peer));
                }
                Err(err) if err.kind() == ErrorKind::WouldBlock => break,
                Err(err) if err.kind() == ErrorKind::Interrupted => {}
                // A connection that failed before it was accepted: nothing to serve.
                Err(_) => break,
            }
        }
        let capacity = self.buffer_size;
        for connection in self.clients.values_mut() {
            connection.pump(capacity);
        }
        (accepted, refused)
    }

    /// The handles in serving order: after the one served last, round the clients.
    fn serving_order(&self) -> Vec<i64> {
        let after = self.clients.range(self.cursor + 1..).map(|(h, _)| *h);
        let before = self.clients.range(..=self.cursor).map(|(h, _)| *h);
        after.chain(before).collect()
    }

    /// The next event for a READ that takes at most `max` bytes: a new connection first,
    /// then data from the clients in turn, then a disconnection; `None`: nothing happened.
    pub fn next_event(&mut self, max: usize) -> Option<ServerEvent> {
        if let Some(handle) = self.opened.pop_front() {
            return Some(ServerEvent::Opened(handle));
        }
        let order = self.serving_order();
        for handle in &order {
            let connection = self.clients.get_mut(handle).expect("a client in order");
            if connection.has_input() {
                self.cursor = *handle;
                self.last_client = Some(*handle);
                return Some(ServerEvent::Data(*handle, connection.take(max)));
            }
        }
        for handle in order {
            if self.clients[&handle].closed {
                self.clients.remove(&handle);
                self.cursor = handle;
                if self.last_client == Some(handle) {
                    self.last_client = None;
                }
                return Some(ServerEvent::Closed(handle));
            }
        }
        None
    }

    /// GETC: the next byte from the clients in turn.
    pub fn next_byte(&mut self) -> Option<u8> {
        for handle in self.serving_order() {
            let connection = self.clients.get_mut(&handle).expect("a client in order");
            if connection.has_input() {
                self.cursor = handle;
                self.last_client = Some(handle);
                return connection.take(1).first().copied();
            }
        }
        None
    }

    /// Whether a GETC would find a byte.
    pub fn has_byte(&self) -> bool {
        self.clients.values().any(Connection::has_input)
    }

    /// The client a WRITE goes to: `handle` when given (non-zero), else the client last read
    /// from, else the only one. Error: a V+ code.
    fn client_for(&mut self, handle: i64) -> Result<&mut Connection, i32> {
        let handle = if handle != 0 {
            handle
        } else if let Some(last) = self.last_client {
            last
        } else if self.clients.len() == 1 {
            *self.clients.keys().next().expect("one client")
        } else {
            return Err(codes::INVALID_CONNECTION);
        };
        self.clients
            .get_mut(&handle)
            .ok_or(codes::INVALID_CONNECTION)
    }

    /// WRITE to a client.
    pub fn write(&mut self, handle: i64, bytes: &[u8]) -> Result<(), i32> {
        self.client_for(handle)?.queue(bytes)
    }

    /// Whether output to any client is still queued.
    pub fn pending_output(&self) -> bool {
        self.clients.values().any(Connection::pending_output)
    }

    /// FCMND 600: closes a client's connection from the server's side. Closing one that is
    /// already gone succeeds (a program closes the handle of a 101 as often as not).
    pub fn close_client(&mut self, handle: i64) -> i32 {
        if handle <= 0 {
            return codes::INVALID_CONNECTION;
        }
        if let Some(connection) = self.clients.remove(&handle) {
            let _ = connection.stream.shutdown(std::net::Shutdown::Both);
            self.opened.retain(|h| *h != handle);
            if self.last_client == Some(handle) {
                self.last_client = None;
            }
        }
        codes::SUCCESS
    }

    /// Sends what is queued (once per control period while output is pending).
    pub fn service(&mut self) {
        for connection in self.clients.values_mut() {
            connection.flush();
        }
    }
}

/// Whether `host` may be connected to: loopback addresses always, else only what
/// `--allow-connect` names (a host name as written, an address, or `*` for any).
pub fn allowed(host: &str, addresses: &[SocketAddr], allow: &[String]) -> bool {
    if !addresses.is_empty() && addresses.iter().all(|a| a.ip().is_loopback()) {
        return true;
    }
    allow.iter().any(|entry| {
        entry == "*"
            || entry.eq_ignore_ascii_case(host)
            || entry
                .parse::<IpAddr>()
                .is_ok_and(|ip| addresses.iter().any(|a| a.ip() == ip))
    })
}

/// A client unit.
#[derive(Debug)]
pub enum Client {
    /// The helper thread is connecting; it sends the connection or a V+ code.
    Connecting(mpsc::Receiver<Result<(TcpStream, SocketAddr), i32>>),
    Connected(Connection),
}

impl Client {
    /// Starts connecting to `host:port` on a helper thread: name resolution, the
    /// `--allow-connect` policy, then a connection attempt of at most `timeout`.
    pub fn connect(host: String, port: u16, allow: Vec<String>, timeout: Duration) -> Self {
        let (send, receive) = mpsc::channel();
        std::thread::spawn(move || {
            let result = (|| {
                let addresses: Vec<SocketAddr> = (host.as_str(), port)
                    .to_socket_addrs()
                    .map_err(|_| codes::UNKNOWN_NODE)?
                    .collect();
                if addresses.is_empty() {
                    return Err(codes::UNKNOWN_NODE);
                }
                if !allowed(&host, &addresses, &allow) {
                    return Err(codes::PROTECTION_ERROR);
                }
                let mut last = codes::NO_MATCHING_CONNECTION;
                for address in &addresses {
                    match TcpStream::connect_timeout(address, timeout) {
                        Ok(stream) => return Ok((stream, *address)),
                        Err(err) if err.kind() == ErrorKind::TimedOut => {
                            last = codes::NETWORK_TIMEOUT
                        }
                        Err(err) if err.kind() == ErrorKind::ConnectionRefused => {
                            last = codes::NO_MATCHING_CONNECTION
                        }
                        Err(_) => last = codes::NO_MATCHING_CONNECTION,
                    }
                }
                Err(last)
            })();
            let _ = send.send(result);
        });
        Client::Connecting(receive)
    }

    /// Whether the connection is made: `Some(Ok(()))` connected, `Some(Err(code))` failed,
    /// `None` still connecting.
    pub fn poll_connect(&mut self) -> Option<Result<SocketAddr, i32>> {
        match self {
            Client::Connected(connection) => Some(Ok(connection.peer)),
            Client::Connecting(receive) => match receive.try_recv() {
                Ok(Ok((stream, peer))) => match Connection::new(stream, peer) {
                    Ok(connection) => {
                        *self = Client::Connected(connection);
                        Some(Ok(peer))
                    }
                    Err(_) => Some(Err(codes::COMMUNICATION_ERROR)),
                },
                Ok(Err(code)) => Some(Err(code)),
                Err(mpsc::TryRecvError::Empty) => None,
                Err(mpsc::TryRecvError::Disconnected) => Some(Err(codes::COMMUNICATION_ERROR)),
            },
        }
    }

    /// The connection, once made.
    pub fn connection(&mut self) -> Option<&mut Connection> {
        match self {
            Client::Connected(connection) => Some(connection),
            Client::Connecting(_) => None,
        }
    }

    /// READ: up to `max` bytes; `Err` a V+ code; `Ok(None)` nothing yet.
    pub fn read(&mut self, max: usize, capacity: usize) -> Result<Option<Vec<u8>>, i32> {
        let Some(connection) = self.connection() else {
            return Ok(None);
        };
        connection.pump(capacity);
        if connection.has_input() {
            return Ok(Some(connection.take(max)));
        }
        if connection.closed {
            return Err(codes::CONNECTION_TERMINATED);
        }
        Ok(None)
    }

    /// Whether a GETC would complete (a byte, or the end of the connection).
    pub fn byte_ready(&mut self, capacity: usize) -> bool {
        match self.connection() {
            Some(connection) => {
                connection.pump(capacity);
                connection.has_input() || connection.closed
            }
            None => false,
        }
    }

    pub fn write(&mut self, bytes: &[u8]) -> Result<(), i32> {
        match self.connection() {
            Some(connection) => connection.queue(bytes),
            None => Err(codes::DEVICE_NOT_READY),
        }
    }

    pub fn pending_output(&self) -> bool {
        matches!(self, Client::Connected(c) if c.pending_output())
    }

    pub fn service(&mut self) {
        if let Some(connection) = self.connection() {
            connection.flush();
        }
    }
}

/// A short pause for tests and the benchmark: how long a loopback peer may take to show up.
pub const LOOPBACK_PATIENCE: Duration = Duration::from_millis(2);

#[cfg(test)]
mod tests {
    use super::*;
    use std::net::Ipv4Addr;
    use std::time::Instant;

    fn localhost() -> IpAddr {
        IpAddr::V4(Ipv4Addr::LOCALHOST)
    }

    /// Polls until `done` or two seconds have passed.
    fn poll_until(server: &mut Server, mut done: impl FnMut(&mut Server) -> bool) {
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(2) {
            server.poll();
            if done(server) {
                return;
            }
            std::thread::sleep(LOOPBACK_PATIENCE);
        }
        panic!("nothing happened within 2 s");
    }

    #[test]
    fn a_server_reports_opened_data_and_closed_with_handles() {
        let mut server = Server::bind(localhost(), 0, 2, 1024).unwrap();
        let mut a = std::net::TcpStream::connect(server.local).unwrap();
        let mut event = None;
        poll_until(&mut server, |s| {
            event = s.next_event(128);
            event.is_some()
        });
        assert_eq!(event, Some(ServerEvent::Opened(1)));
        a.write_all(b"hello\r\n").unwrap();
        poll_until(&mut server, |s| {
            event = s.next_event(3);
            event.is_some()
        });
        // READ takes at most what the variables hold; the rest waits for the next READ.
        assert_eq!(event, Some(ServerEvent::Data(1, b"hel".to_vec())));
        assert_eq!(
            server.next_event(128),
            Some(ServerEvent::Data(1, b"lo\r\n".to_vec()))
        );
        server.write(0, b"ok\r\n").unwrap();
        let mut reply = [0u8; 4];
        a.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
        a.read_exact(&mut reply).unwrap();
        assert_eq!(&reply, b"ok\r\n");
        drop(a);
        poll_until(&mut server, |s| {
            event = s.next_event(128);
            event.is_some()
        });
        assert_eq!(event, Some(ServerEvent::Closed(1)));
        assert!(server.clients.is_empty());
        assert_eq!(server.write(1, b"x"), Err(codes::INVALID_CONNECTION));
    }

    #[test]
    fn clients_beyond_the_limit_are_closed_at_once() {
        let mut server = Server::bind(localhost(), 0, 1, 1024).unwrap();
        let _first = std::net::TcpStream::connect(server.local).unwrap();
        let mut second = std::net::TcpStream::connect(server.local).unwrap();
        poll_until(&mut server, |s| s.refused == 1);
        second
            .set_read_timeout(Some(Duration::from_secs(2)))
            .unwrap();
        let mut buffer = [0u8; 1];
        // The refused client sees its connection end (EOF or a reset).
        assert!(matches!(second.read(&mut buffer), Ok(0) | Err(_)));
        assert_eq!(server.clients.len(), 1);
    }

    #[test]
    fn a_port_in_use_is_out_of_network_resources() {
        let first = Server::bind(localhost(), 0, 1, 1024).unwrap();
        let second = Server::bind(localhost(), first.local.port(), 1, 1024);
        assert_eq!(second.err(), Some(codes::OUT_OF_NETWORK_RESOURCES));
    }

    #[test]
    fn the_policy_allows_loopback_and_what_is_named() {
        let loopback: Vec<SocketAddr> = vec!["127.0.0.1:80".parse().unwrap()];
        let remote: Vec<SocketAddr> = vec!["192.0.2.7:80".parse().unwrap()];
        assert!(allowed("localhost", &loopback, &[]));
        assert!(!allowed("cell-plc", &remote, &[]));
        assert!(allowed("cell-plc", &remote, &["CELL-PLC".to_string()]));
        assert!(allowed("x", &remote, &["192.0.2.7".to_string()]));
        assert!(allowed("x", &remote, &["*".to_string()]));
        assert!(!allowed("x", &remote, &["192.0.2.8".to_string()]));
    }

    #[test]
    fn a_client_connects_or_reports_the_refusal() {
        let listener = TcpListener::bind((localhost(), 0)).unwrap();
        let port = listener.local_addr().unwrap().port();
        let mut client =
            Client::connect("127.0.0.1".into(), port, Vec::new(), Duration::from_secs(2));
        let start = Instant::now();
        let outcome = loop {
            if let Some(outcome) = client.poll_connect() {
                break outcome;
            }
            assert!(start.elapsed() < Duration::from_secs(3));
            std::thread::sleep(LOOPBACK_PATIENCE);
        };
        assert!(outcome.is_ok());
        drop(listener);
        // Nothing listens on that port any more.
        let mut refused =
            Client::connect("127.0.0.1".into(), port, Vec::new(), Duration::from_secs(2));
        let start = Instant::now();
        let outcome = loop {
            if let Some(outcome) = refused.poll_connect() {
                break outcome;
            }
            assert!(start.elapsed() < Duration::from_secs(3));
            std::thread::sleep(LOOPBACK_PATIENCE);
        };
        assert_eq!(outcome, Err(codes::NO_MATCHING_CONNECTION));
        let mut denied =
            Client::connect("192.0.2.7".into(), 80, Vec::new(), Duration::from_secs(2));
        let start = Instant::now();
        let outcome = loop {
            if let Some(outcome) = denied.poll_connect() {
                break outcome;
            }
            assert!(start.elapsed() < Duration::from_secs(3));
            std::thread::sleep(LOOPBACK_PATIENCE);
        };
        assert_eq!(outcome, Err(codes::PROTECTION_ERROR));
    }
}
