//! The I/O options of `rpl run` from the command line: `--realtime` paces a run without
//! network units to the wall clock (and only then), `--listen` binds servers on another
//! address and says so, `--allow-connect` opens the policy to a named host. Real sockets on
//! loopback addresses only; every wait is bounded.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const PATIENCE: Duration = Duration::from_secs(20);

fn program(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/vplus/io")
        .join(name)
}

fn rpl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .output()
        .expect("rpl runs")
}

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-cli-io-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn realtime_paces_a_run_without_network_units_and_reports_it() {
    let delay = program("delay.v2");
    let path = delay.to_str().unwrap();
    let start = Instant::now();
    let out = rpl(&["run", path, "--realtime"]);
    let wall = start.elapsed();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    // 0.3 s of DELAY is 75 periods of 4 ms, paced: the run cannot end sooner.
    assert!(stdout.contains("real time: 75 periods"), "{stdout}");
    assert!(wall >= Duration::from_millis(290), "{wall:?}");
    // Without the flag and without network units: no pacing, nothing reported.
    let out = rpl(&["run", path]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(
        stdout.starts_with("done\nfinished: 0.300 s simulated"),
        "{stdout}"
    );
    assert!(!stdout.contains("real time"), "{stdout}");
}

#[test]
fn listen_binds_the_address_given_and_prints_it() {
    // Any 127/8 address is this machine on Linux; 127.0.0.2 is not the default one.
    let address = "127.0.0.2";
    let dir = scratch("listen");
    let source = program("listen_once.v2");
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(["run", source.to_str().unwrap(), "--listen", address])
        .arg("--disk")
        .arg(dir.join("disk"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rpl starts");
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let start = Instant::now();
    let mut line = String::new();
    let port: u16 = loop {
        line.clear();
        if stderr.read_line(&mut line).unwrap() == 0 || start.elapsed() > PATIENCE {
            let _ = child.kill();
            panic!("no announcement of the server: {line:?}");
        }
        let marker = format!("listening on {address}:");
        if let Some(at) = line.find(&marker) {
            let digits: String = line[at + marker.len()..]
                .chars()
                .take_while(char::is_ascii_digit)
                .collect();
            break digits.parse().unwrap();
        }
    };
    // Nothing listens on the default address at that port.
    assert!(TcpStream::connect(("127.0.0.1", port)).is_err());
    let mut stream = TcpStream::connect((address, port)).expect("the server is on 127.0.0.2");
    stream.set_read_timeout(Some(PATIENCE)).unwrap();
    stream.write_all(b"ping").unwrap();
    let mut answer = String::new();
    BufReader::new(stream.try_clone().unwrap())
        .read_line(&mut answer)
        .unwrap();
    assert_eq!(answer, "ok ping\r\n");
    drop(stream);
    let mut stdout = String::new();
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut stdout)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(status.success(), "{stdout}");
    // READ in wait mode saw the client connect (100), then its data.
    assert!(stdout.starts_with("status 100\ngot ping\n"), "{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn allow_connect_opens_the_policy_to_the_host_named() {
    let source = program("connect_far.v2");
    let path = source.to_str().unwrap();
    // Refused before any packet: *Protection error*.
    let out = rpl(&["run", path]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.starts_with("status -530\n"), "{stdout}");
    // Allowed: the connection is attempted; 192.0.2.1 answers nothing, so the status is a
    // network failure of the attempt (at most the 5 s connect timeout), not the policy's.
    let start = Instant::now();
    let out = rpl(&["run", path, "--allow-connect", "192.0.2.1"]);
    assert!(start.elapsed() < PATIENCE);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let status: i32 = stdout
        .lines()
        .next()
        .and_then(|l| l.strip_prefix("status "))
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(status < 0 && status != -530, "{stdout}");
}
