//! TCP units through the interpreter on real sockets (127.0.0.1, ports the host assigns):
//! the V+ programs of `tests/vplus/io/` against peers played by this test with std::net.
//! The engine runs paced to the wall clock, as `rpl run` does while a TCP unit is open; every
//! wait is bounded (a peer's reads time out, the run stops after a minute of wall time).

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rpl::interp::{BufferHost, Engine, EngineOptions, RunOutcome, Value, load};
use rpl::io::{IoOptions, IoSystem, Opened};
use rpl::robot::load_robot;
use rpl::sim::Pacer;

const WALL_LIMIT: Duration = Duration::from_secs(60);
const PATIENCE: Duration = Duration::from_secs(10);

fn engine(name: &str) -> (Engine, String) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/vplus/io")
        .join(name);
    let source = std::fs::read_to_string(path).unwrap();
    let (mut engine, _) = load(
        &source,
        name,
        load_robot("puma560").unwrap(),
        EngineOptions::default(),
    )
    .unwrap_or_else(|parse| panic!("{name}: {:?}", parse.diagnostics));
    let mut pacer = Pacer::new(engine.controller().dt());
    let start = Instant::now();
    engine.set_period_hook(Some(Box::new(move |tick, _| {
        assert!(
            start.elapsed() < WALL_LIMIT,
            "the run took more than {WALL_LIMIT:?}"
        );
        pacer.pace(tick);
    })));
    (engine, source)
}

/// The server's port, from the announcement of its FOPEN.
fn port_notices() -> (IoOptions, Arc<Mutex<Option<u16>>>) {
    let port = Arc::new(Mutex::new(None));
    let seen = port.clone();
    let options = IoOptions {
        notify: Some(Arc::new(move |text: &str| {
            if let Some(at) = text.find("listening on 127.0.0.1:") {
                let digits: String = text[at + 23..]
                    .chars()
                    .take_while(char::is_ascii_digit)
                    .collect();
                *seen.lock().unwrap() = digits.parse().ok();
            }
        })),
        ..IoOptions::default()
    };
    (options, port)
}

fn expected_lines(source: &str) -> Vec<String> {
    source
        .lines()
        .filter_map(|line| {
            let at = line.find("; expect:")?;
            let text = &line[at + "; expect:".len()..];
            Some(text.strip_prefix(' ').unwrap_or(text).to_string())
        })
        .collect()
}

#[test]
fn a_client_unit_talks_to_a_server_and_sees_it_close() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let peer = std::thread::spawn(move || {
        let (mut stream, _) = listener.accept().unwrap();
        stream.set_read_timeout(Some(PATIENCE)).unwrap();
        let mut hello = [0u8; 7];
        stream.read_exact(&mut hello).unwrap();
        assert_eq!(&hello, b"hello\r\n");
        stream.write_all(b"1.5, 2 -3\r\n").unwrap();
        std::thread::sleep(Duration::from_millis(50));
        // GETC reads byte by byte, whenever they come.
        stream.write_all(b"xy").unwrap();
        std::thread::sleep(Duration::from_millis(50));
        stream.write_all(b"z\nbye").unwrap();
        drop(stream);
        drop(listener);
    });
    let (mut engine, source) = engine("tcp_client.v2");
    engine.set_global("peer.port", Value::Real(f64::from(port)));
    let mut host = BufferHost::default();
    engine.start(None, Vec::new()).unwrap();
    // The peer must have closed before the program's last reads: it sends "bye" last.
    let outcome = engine.run_to_end(&mut host, 50_000_000);
    peer.join().unwrap();
    assert!(
        matches!(outcome, RunOutcome::Finished(_)),
        "{outcome:?}\n{:#?}",
        host.lines
    );
    assert_eq!(host.lines, expected_lines(&source));
}

#[test]
fn a_server_unit_serves_two_clients_by_handle() {
    let (options, port) = port_notices();
    let (mut engine, _) = engine("tcp_server.v2");
    engine.set_io(IoSystem::new(options));
    let mut host = BufferHost::default();
    engine.start(None, Vec::new()).unwrap();
    let peers = std::thread::spawn(move || {
        let start = Instant::now();
        let port = loop {
            if let Some(port) = *port.lock().unwrap() {
                break port;
            }
            assert!(start.elapsed() < PATIENCE, "the server did not open");
            std::thread::sleep(Duration::from_millis(5));
        };
        let connect = || {
            let stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
            stream.set_read_timeout(Some(PATIENCE)).unwrap();
            stream
        };
        let mut a = connect();
        std::thread::sleep(Duration::from_millis(100));
        let mut b = connect();
        std::thread::sleep(Duration::from_millis(100));
        a.write_all(b"first").unwrap();
        let mut a_lines = BufReader::new(a.try_clone().unwrap());
        let mut line = String::new();
        a_lines.read_line(&mut line).unwrap();
        assert_eq!(line, "to 1\r\n");
        line.clear();
        a_lines.read_line(&mut line).unwrap();
        assert_eq!(line, "again\r\n");
        b.write_all(b"second").unwrap();
        let mut b_lines = BufReader::new(b.try_clone().unwrap());
        line.clear();
        b_lines.read_line(&mut line).unwrap();
        assert_eq!(line, "no wait\r\n");
        // The server closes a's connection: a reads its end.
        line.clear();
        assert_eq!(a_lines.read_line(&mut line).unwrap(), 0, "{line:?}");
        drop(b);
        drop(a);
    });
    // The program pauses after its no-wait WRITE: the unit, its clients and its bytes.
    let outcome = engine.run_to_end(&mut host, 50_000_000);
    assert!(matches!(outcome, RunOutcome::Paused { .. }), "{outcome:?}");
    let units = engine.io().summaries();
    assert_eq!(units.len(), 1, "{units:?}");
    assert!(
        matches!(units[0].opened, Opened::Server { clients: 2, .. }),
        "{units:?}"
    );
    assert_eq!(units[0].clients, vec![1, 2]);
    assert_eq!(units[0].received, "firstsecond".len() as u64);
    assert_eq!(units[0].sent, "to 1\r\nagain\r\nno wait\r\n".len() as u64);
    engine.resume();
    let outcome = engine.run_to_end(&mut host, 50_000_000);
    peers.join().unwrap();
    assert!(matches!(outcome, RunOutcome::Finished(_)), "{outcome:?}");
    assert_eq!(
        host.lines,
        [
            "open 1",
            "close 1",
            "*Invalid connection specified*",
            "closed 2",
            "2 opened, 2 messages"
        ]
    );
    // The normal end detached the unit.
    assert!(engine.io().summaries().is_empty());
}
