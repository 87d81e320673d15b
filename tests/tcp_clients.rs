//! The skill server (`tests/vplus/server/skill_server.v2`) driven by its Python client
//! (`tests/clients/skill_client.py`, standard library only) over real sockets on 127.0.0.1:
//! moves checked against `rpl fk`, a client that disconnects mid-command, one that sends 1 MB
//! of garbage, ten clients at once, a port already in use, and a recorded session replayed
//! to the same trace, the server run in the monitor. Each scenario is one client process with its own server and port
//! (the server binds port 0), bounded in wall time. Without python3 the tests say so and
//! pass; `.ci/run` requires python3.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Wall time one scenario may take, the server's start and end included.
const LIMIT: Duration = Duration::from_secs(240);

fn python() -> Option<&'static str> {
    let found = Command::new("python3")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if found {
        return Some("python3");
    }
    if std::env::var_os("RPL_REQUIRE_PYTHON").is_some() {
        panic!("python3 is required (RPL_REQUIRE_PYTHON is set) but was not found");
    }
    None
}

fn scenario(name: &str) {
    let Some(python) = python() else {
        eprintln!("skipping the {name} scenario: python3 not found");
        return;
    };
    let client = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/clients/skill_client.py");
    // Output to files, not pipes: a long transcript cannot block the client while this test
    // only polls for its end.
    let dir = std::env::temp_dir().join(format!("rpl-tcp-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    let out_path = dir.join("stdout");
    let err_path = dir.join("stderr");
    let mut child = Command::new(python)
        .arg(&client)
        .args(["--rpl", env!("CARGO_BIN_EXE_rpl"), name])
        .stdout(std::fs::File::create(&out_path).expect("stdout file"))
        .stderr(std::fs::File::create(&err_path).expect("stderr file"))
        .spawn()
        .expect("python3 starts");
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("the client's status") {
            break status;
        }
        if start.elapsed() > LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("the {name} scenario took longer than {LIMIT:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let stdout = std::fs::read_to_string(&out_path).unwrap_or_default();
    let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        status.success(),
        "the {name} scenario failed ({status}):\n{stdout}\n{stderr}"
    );
    assert!(
        stdout.contains(&format!("skill_client {name}: ok")),
        "{stdout}"
    );
}

#[test]
fn moves_are_answered_with_the_poses_of_rpl_fk() {
    scenario("moves");
}

#[test]
fn a_client_that_disconnects_mid_command_does_not_stop_the_server() {
    scenario("disconnect");
}

#[test]
fn a_megabyte_of_garbage_gets_errors_and_the_next_command_an_answer() {
    scenario("garbage");
}

#[test]
fn ten_clients_at_once_each_get_their_own_answers() {
    scenario("ten");
}

#[test]
fn a_port_in_use_is_a_v_plus_status_the_program_reports() {
    scenario("port-in-use");
}

#[test]
fn the_monitor_runs_the_server_as_a_task_paced_to_the_clock() {
    scenario("monitor");
}

#[test]
fn a_recorded_session_replays_to_the_same_trace_without_sockets() {
    scenario("replay");
}
