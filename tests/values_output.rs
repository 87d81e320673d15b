//! The trace CSV and events JSON Lines formats (spec section 6), byte for byte, and atomic
//! file writes.

use std::fs;
use std::io::{self, Write};
use std::path::PathBuf;

use rpl::fsutil::{write_atomic, write_atomic_with};
use rpl::geometry::trans;
use rpl::sim::events::format_event;
use rpl::sim::trace::header;
use rpl::sim::{Event, EventKind, EventWriter, TraceSample, TraceWriter, fixed6};

#[test]
fn fixed6_rounds_and_never_prints_negative_zero() {
    assert_eq!(fixed6(0.0), "0.000000");
    assert_eq!(fixed6(-0.0), "0.000000");
    // -4e-7 rounds to -0.000000, which is written 0.000000; -6e-7 rounds to -0.000001.
    assert_eq!(fixed6(-4e-7), "0.000000");
    assert_eq!(fixed6(-6e-7), "-0.000001");
    // 12.3456789 -> 12.345679 (the 7th decimal, 8, rounds up).
    assert_eq!(fixed6(12.3456789), "12.345679");
    assert_eq!(fixed6(2.0000004999), "2.000000");
    assert_eq!(fixed6(2.0000005001), "2.000001");
    assert_eq!(fixed6(-90.0), "-90.000000");
    assert_eq!(fixed6(1e7 + 0.25), "10000000.250000");
}

#[test]
fn trace_header_names_every_column() {
    assert_eq!(
        header(6),
        "t,j1,j2,j3,j4,j5,j6,x,y,z,yaw,pitch,roll,hand,line"
    );
    assert_eq!(header(0), "t,x,y,z,yaw,pitch,roll,hand,line");
}

#[test]
fn trace_rows_exact_bytes() {
    let mut w = TraceWriter::new(Vec::new(), 2).unwrap();
    // Sample 1: TRANS(480,-4e-7,500,0,180,-90), the V+ module-file pose with a y that rounds
    // to -0. Joints 90 and -1e-7 (-> 0.000000). Hand 12.3456789 -> 12.345679.
    let tool = trans(480.0, -4e-7, 500.0, 0.0, 180.0, -90.0);
    w.write(&TraceSample {
        t: 0.004,
        joints: &[90.0, -1e-7],
        tool: &tool,
        hand: 12.3456789,
        line: 12,
        servo: None,
    })
    .unwrap();
    // Sample 2: roll -179.9999999 prints as -180.000000, written in its canonical form 180.
    let tool = trans(1.5, 2.25, -3.125, 0.0, 90.0, -179.9999999);
    w.write(&TraceSample {
        t: 0.008,
        joints: &[-45.5, 100.0],
        tool: &tool,
        hand: 0.0,
        line: 0,
        servo: None,
    })
    .unwrap();
    let bytes = w.finish().unwrap();
    let want = "t,j1,j2,x,y,z,yaw,pitch,roll,hand,line\n\
                0.004000,90.000000,0.000000,480.000000,0.000000,500.000000,0.000000,180.000000,-90.000000,12.345679,12\n\
                0.008000,-45.500000,100.000000,1.500000,2.250000,-3.125000,0.000000,90.000000,180.000000,0.000000,0\n";
    assert_eq!(String::from_utf8(bytes).unwrap(), want);
}

#[test]
fn trace_rejects_bad_samples() {
    let tool = trans(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let mut w = TraceWriter::new(Vec::new(), 3).unwrap();
    let sample = |joints: &'static [f64], t: f64| TraceSample {
        t,
        joints,
        tool: &tool,
        hand: 0.0,
        line: 1,
        servo: None,
    };
    let e = w.write(&sample(&[0.0, 0.0], 0.0)).unwrap_err();
    assert_eq!(e.to_string(), "trace sample has 2 joints, the trace has 3");
    let e = w.write(&sample(&[0.0, f64::NAN, 0.0], 0.0)).unwrap_err();
    assert_eq!(e.to_string(), "trace: j2 is not a finite number (NaN)");
    // Nothing of the rejected samples reached the output.
    let bytes = w.finish().unwrap();
    assert_eq!(
        String::from_utf8(bytes).unwrap(),
        format!("{}\n", header(3))
    );
}

fn event(t: f64, line: u32, kind: EventKind) -> Event {
    Event { t, line, kind }
}

#[test]
fn event_lines_exact_bytes() {
    let events = [
        event(
            0.004,
            3,
            EventKind::Signal {
                signal: 1,
                on: true,
            },
        ),
        event(
            0.5,
            4,
            EventKind::Type {
                text: "say \"hi\"\n\tok".into(),
            },
        ),
        event(
            1.0,
            5,
            EventKind::Grip {
                opening: -1e-7,
                held: false,
            },
        ),
        event(
            1.25,
            6,
            EventKind::Contact {
                object: "A".into(),
                force: 12.5,
            },
        ),
        event(
            2.0,
            7,
            EventKind::Reaction {
                signal: -1002,
                program: "stop.rtn".into(),
            },
        ),
        event(
            3.0000004,
            0,
            EventKind::Stop {
                reason: "end of program".into(),
            },
        ),
        event(
            4.0,
            9,
            EventKind::Error {
                code: "rpl::runtime::undefined_value".into(),
                message: "undefined value: a[1]".into(),
            },
        ),
    ];
    let mut w = EventWriter::new(Vec::new());
    for e in &events {
        w.write(e).unwrap();
    }
    let got = String::from_utf8(w.finish().unwrap()).unwrap();
    let want = concat!(
        r#"{"t":0.004000,"kind":"signal","line":3,"signal":1,"on":true}"#,
        "\n",
        r#"{"t":0.500000,"kind":"type","line":4,"text":"say \"hi\"\n\tok"}"#,
        "\n",
        r#"{"t":1.000000,"kind":"grip","line":5,"opening":0.000000,"held":false}"#,
        "\n",
        r#"{"t":1.250000,"kind":"contact","line":6,"object":"A","force":12.500000}"#,
        "\n",
        r#"{"t":2.000000,"kind":"reaction","line":7,"signal":-1002,"program":"stop.rtn"}"#,
        "\n",
        r#"{"t":3.000000,"kind":"stop","line":0,"reason":"end of program"}"#,
        "\n",
        r#"{"t":4.000000,"kind":"error","line":9,"code":"rpl::runtime::undefined_value","message":"undefined value: a[1]"}"#,
        "\n",
    );
    assert_eq!(got, want);
    // Every line is valid JSON, and its values read back as written.
    for (line, e) in got.lines().zip(&events) {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!(v["kind"], e.kind.name());
        assert_eq!(v["line"], e.line);
    }
}

#[test]
fn events_reject_non_finite_numbers() {
    let e = format_event(&event(
        f64::INFINITY,
        1,
        EventKind::Stop { reason: "x".into() },
    ));
    assert_eq!(
        e.unwrap_err().to_string(),
        "events: t is not a finite number (inf)"
    );
    let e = format_event(&event(
        0.0,
        1,
        EventKind::Contact {
            object: "A".into(),
            force: f64::NAN,
        },
    ));
    assert!(e.is_err());
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-values-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn entries(dir: &PathBuf) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn atomic_write_creates_and_replaces() {
    let dir = scratch("replace");
    let path = dir.join("trace.csv");
    write_atomic(&path, b"first\n").unwrap();
    assert_eq!(fs::read(&path).unwrap(), b"first\n");
    write_atomic(&path, b"second, longer\n").unwrap();
    assert_eq!(fs::read(&path).unwrap(), b"second, longer\n");
    // No temporary file is left behind.
    assert_eq!(entries(&dir), vec!["trace.csv".to_string()]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn failed_atomic_write_leaves_the_old_file() {
    let dir = scratch("fail");
    let path = dir.join("poses.lc");
    write_atomic(&path, b"old content\n").unwrap();
    // The writer fails after writing part of the new content.
    let e = write_atomic_with(&path, |out| {
        out.write_all(b"new content, half")?;
        Err(io::Error::other("disk full"))
    })
    .unwrap_err();
    assert_eq!(e.to_string(), "disk full");
    assert_eq!(fs::read(&path).unwrap(), b"old content\n");
    assert_eq!(entries(&dir), vec!["poses.lc".to_string()]);
    // A target that is a non-empty directory cannot be replaced: an error, the directory is
    // untouched and no temporary file remains.
    let sub = dir.join("sub");
    fs::create_dir(&sub).unwrap();
    fs::write(sub.join("keep"), b"x").unwrap();
    assert!(write_atomic(&sub, b"y").is_err());
    assert_eq!(fs::read(sub.join("keep")).unwrap(), b"x");
    assert_eq!(
        entries(&dir),
        vec!["poses.lc".to_string(), "sub".to_string()]
    );
    // A missing directory is an error too.
    assert!(write_atomic(&dir.join("missing").join("f"), b"z").is_err());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn trace_streams_into_an_atomic_file_with_the_same_bytes() {
    let dir = scratch("stream");
    let path = dir.join("run.csv");
    let tool = trans(100.0, 200.0, 300.0, 10.0, 20.0, 30.0);
    let rows = |w: &mut dyn Write| -> io::Result<()> {
        let mut trace = TraceWriter::new(w, 1).map_err(io::Error::other)?;
        for i in 0..250 {
            let t = i as f64 * 0.004;
            trace
                .write(&TraceSample {
                    t,
                    joints: &[t * 10.0],
                    tool: &tool,
                    hand: 5.0,
                    line: 2,
                    servo: None,
                })
                .map_err(io::Error::other)?;
        }
        trace.finish().map_err(io::Error::other)?;
        Ok(())
    };
    write_atomic_with(&path, rows).unwrap();
    let mut memory = Vec::new();
    rows(&mut memory).unwrap();
    let on_disk = fs::read(&path).unwrap();
    assert_eq!(on_disk, memory);
    assert_eq!(on_disk.iter().filter(|b| **b == b'\n').count(), 251);
    fs::remove_dir_all(&dir).unwrap();
}

#[cfg(unix)]
#[test]
fn atomic_replace_keeps_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("perms");
    let path = dir.join("prog.rpl");
    fs::write(&path, b"old").unwrap();
    fs::set_permissions(&path, fs::Permissions::from_mode(0o640)).unwrap();
    write_atomic(&path, b"new").unwrap();
    assert_eq!(fs::read(&path).unwrap(), b"new");
    assert_eq!(
        fs::metadata(&path).unwrap().permissions().mode() & 0o777,
        0o640
    );
    fs::remove_dir_all(&dir).unwrap();
}
