//! Real-time pacing (issue 21): period jitter p99 ≤ 1 ms at the 4 ms control period with the
//! arm moving and a client sending 100 commands a second.
//!
//! A V+ server program (below) moves the PUMA back and forth between two joint poses without
//! stopping and polls its TCP unit (no-wait READ, WAIT) while each motion runs, answering
//! every command it reads. A client thread connects over 127.0.0.1 and sends a command every
//! 10 ms (to deadlines on a monotonic clock), reading the answers on another thread. The
//! engine runs paced exactly as `rpl run` paces it while a TCP unit is open (`sim::Pacer` in
//! the period hook). Reported: the pacer's lateness of each period's release (wake-up time
//! minus deadline; its p99 is the jitter target), the overruns, the commands answered and
//! their round-trip times.
//!
//! `cargo bench --bench realtime` runs 30 s of it (`RPL_BENCH_SECONDS` to change); under
//! `cargo test` (no `--bench` argument) a 1 s smoke run checks that it works.

use std::io::{BufRead, BufReader, Write};
use std::net::TcpStream;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rpl::interp::{BufferHost, EngineOptions, RunOutcome, Value, load};
use rpl::io::{IoOptions, IoSystem};
use rpl::robot::load_robot;
use rpl::sim::Pacer;

const SERVER: &str = r#"
.PROGRAM bench.server()
    AUTO lun
    ATTACH (lun, 4) "TCP"
    FOPEN (lun, 16) "/LOCAL_PORT 0 /CLIENTS 1"
    SPEED 30 ALWAYS
    answered = 0
    WHILE TIMER(0) < bench.seconds DO
        MOVE #PPOINT(-30, 40, -130, 0, 45, 0)
        CALL bench.poll(lun)
        MOVE #PPOINT(30, 60, -110, 20, 60, 30)
        CALL bench.poll(lun)
    END
    FCLOSE (lun)
.END
.PROGRAM bench.poll(lun)
    ; Polls the unit while the motion started last runs (STATE(9): its time left).
    AUTO handle, status
    AUTO $in
    WHILE STATE(9) > 0.01 DO
        READ (lun, handle, 1) $in
        status = IOSTAT(lun)
        IF status == 1 THEN
            WRITE (lun, handle) $in, /S
            answered = answered+1
        END
        IF status == -526 THEN
            WAIT
        END
    END
.END
"#;

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

fn main() {
    let benchmark = std::env::args().any(|a| a == "--bench");
    let seconds: f64 = if benchmark {
        std::env::var("RPL_BENCH_SECONDS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(30.0)
    } else {
        1.0
    };
    let robot = load_robot("puma560").unwrap();
    let (mut engine, _) = load(SERVER, "bench.v2", robot, EngineOptions::default())
        .unwrap_or_else(|parse| panic!("{:?}", parse.diagnostics));
    engine.set_global("bench.seconds", Value::Real(seconds));
    let port = Arc::new(Mutex::new(None::<u16>));
    let seen = port.clone();
    engine.set_io(IoSystem::new(IoOptions {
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
    }));
    let pacer = Arc::new(Mutex::new(Pacer::new(engine.controller().dt())));
    let hook_pacer = pacer.clone();
    engine.set_period_hook(Some(Box::new(move |tick, network| {
        if network {
            hook_pacer.lock().unwrap().pace(tick);
        }
    })));

    // The client: a command every 10 ms, answers read on their own thread.
    let done = Arc::new(AtomicBool::new(false));
    let round_trips = Arc::new(Mutex::new(Vec::<f64>::new()));
    let client = {
        let done = done.clone();
        let round_trips = round_trips.clone();
        std::thread::spawn(move || {
            let start = Instant::now();
            let port = loop {
                if let Some(port) = *port.lock().unwrap() {
                    break port;
                }
                assert!(start.elapsed() < Duration::from_secs(10), "no server");
                std::thread::sleep(Duration::from_millis(1));
            };
            let mut stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
            stream.set_nodelay(true).unwrap();
            let reader = BufReader::new(stream.try_clone().unwrap());
            let sent_at = Arc::new(Mutex::new(Vec::<Instant>::new()));
            let reader_sent = sent_at.clone();
            let answers = std::thread::spawn(move || {
                for (index, line) in reader.lines().enumerate() {
                    let Ok(_) = line else { break };
                    let sent = reader_sent.lock().unwrap().get(index).copied();
                    if let Some(sent) = sent {
                        round_trips
                            .lock()
                            .unwrap()
                            .push(sent.elapsed().as_secs_f64() * 1000.0);
                    }
                }
            });
            let period = Duration::from_millis(10);
            let first = Instant::now();
            let mut n: u64 = 0;
            while !done.load(Ordering::Relaxed) {
                n += 1;
                let deadline = first + period * n as u32;
                if let Some(wait) = deadline.checked_duration_since(Instant::now()) {
                    std::thread::sleep(wait);
                }
                sent_at.lock().unwrap().push(Instant::now());
                if stream.write_all(format!("{n}\n").as_bytes()).is_err() {
                    break;
                }
            }
            drop(stream);
            let _ = answers.join();
            n
        })
    };

    let mut host = BufferHost::default();
    engine.start(None, Vec::new()).unwrap();
    let outcome = engine.run_to_end(&mut host, u64::MAX / 2);
    done.store(true, Ordering::Relaxed);
    let sent = client.join().unwrap();
    assert!(matches!(outcome, RunOutcome::Finished(_)), "{outcome:?}");
    let answered = engine.global("answered");
    let report = pacer.lock().unwrap().report();
    let mut trips = round_trips.lock().unwrap().clone();
    trips.sort_by(f64::total_cmp);
    println!("real-time pacing, 4 ms period, PUMA moving, client at 100 commands/s, {seconds} s:");
    println!("  periods paced        {}", report.periods);
    println!("  overruns             {}", report.overruns);
    println!("  lateness median      {:.3} ms", report.median_late_ms);
    println!(
        "  lateness p99         {:.3} ms (target <= 1 ms)",
        report.p99_late_ms
    );
    println!("  lateness max         {:.3} ms", report.max_late_ms);
    println!("  commands sent        {sent}, answered {answered:?}");
    println!(
        "  round trip           median {:.2} ms, p99 {:.2} ms",
        percentile(&trips, 0.5),
        percentile(&trips, 0.99)
    );
    let simulated = engine.controller().time();
    assert!(simulated >= seconds, "the server ran {simulated} s");
    assert!(report.periods > 0, "nothing was paced");
}
