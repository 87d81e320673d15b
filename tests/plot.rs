//! `rpl plot`: a plot of every example program's trace renders as SVG (parses back as XML, with
//! the panels' titles as text) and as PNG (decodes, the size asked for, text drawn with the
//! embedded font); the finite differences behind the velocity and acceleration panels; the CLI.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use rpl::golden::Trace;
use rpl::plot::{Plot, PlotData};
use rpl::robot::load_robot;

const EXAMPLES: [&str; 5] = ["approach", "arc", "io", "square", "tower"];

fn programs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("programs")
}

fn example(name: &str) -> (Trace, String) {
    let read = |suffix: &str| {
        std::fs::read_to_string(programs_dir().join(format!("{name}.{suffix}"))).unwrap()
    };
    let trace = Trace::parse(&read("golden.csv"), name).unwrap();
    (trace, read("golden.jsonl"))
}

fn rpl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .output()
        .expect("the rpl binary runs")
}

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-plot-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Decodes a PNG: (width, height, RGB pixels).
fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut pixels).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    pixels.truncate(info.buffer_size());
    (info.width, info.height, pixels)
}

#[test]
fn every_example_renders_as_svg_and_png() {
    let robot = load_robot("puma560").unwrap();
    for name in EXAMPLES {
        let (trace, events) = example(name);
        let data = PlotData::new(&trace, Some(&events)).unwrap();
        let plot = Plot::new(name, data, &robot).unwrap();

        let svg = plot.to_svg((1200, 800)).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{name}: {e}"));
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        assert_eq!(root.attribute("width"), Some("1200"));
        assert_eq!(root.attribute("height"), Some("800"));
        let texts: Vec<String> = doc
            .descendants()
            .filter(|n| n.has_tag_name("text"))
            .map(|n| n.text().unwrap_or_default().trim().to_string())
            .collect();
        for title in [
            "joint positions",
            "joint velocities",
            "joint accelerations",
            "tool path, top view (XY)",
            "tool path, side view (XZ)",
            "j1",
            "j6",
        ] {
            assert!(
                texts.iter().any(|t| t == title),
                "{name}: no text {title:?}"
            );
        }
        // One line per joint per time panel, at least.
        let lines = doc
            .descendants()
            .filter(|n| n.has_tag_name("polyline"))
            .count();
        assert!(lines >= 3 * 6 + 2, "{name}: {lines} polylines");

        let png = plot.to_png((900, 600)).unwrap();
        let (width, height, pixels) = decode_png(&png);
        assert_eq!((width, height), (900, 600));
        assert_eq!(pixels.len(), 900 * 600 * 3);
        // Not blank: more than a tenth of a percent of the pixels is drawn on.
        let drawn = pixels.chunks(3).filter(|p| p != &[255, 255, 255]).count();
        assert!(drawn > 900 * 600 / 1000, "{name}: {drawn} pixels drawn");
        // Text renders with the embedded font: the title band above the panels (the top 20
        // pixel rows, where no panel reaches) has dark pixels.
        let title_band = &pixels[..900 * 20 * 3];
        let dark = title_band
            .chunks(3)
            .filter(|p| p.iter().all(|&c| c < 100))
            .count();
        assert!(
            dark > 20,
            "{name}: the title is not drawn ({dark} dark pixels)"
        );
    }
}

#[test]
fn finite_differences_of_a_trace_follow_its_samples() {
    // square, around sample 500: velocity = (q[501] - q[499]) / 0.008 and acceleration =
    // (q[501] - 2 q[500] + q[499]) / 0.004², by hand from the file's numbers.
    let (trace, _) = example("square");
    let data = PlotData::new(&trace, None).unwrap();
    assert_eq!(data.joint_names, ["j1", "j2", "j3", "j4", "j5", "j6"]);
    assert_eq!(data.time.len(), trace.rows.len());
    for joint in 0..6 {
        let q = |i: usize| trace.rows[i][joint + 1];
        let v = (q(501) - q(499)) / 0.008;
        let a = (q(501) - 2.0 * q(500) + q(499)) / (0.004 * 0.004);
        assert!((data.velocity[joint][500] - v).abs() < 1e-6);
        assert!((data.acceleration[joint][500] - a).abs() < 1e-3);
    }
    // The tool path is the x, y, z columns.
    assert_eq!(
        data.tool[500],
        [trace.rows[500][7], trace.rows[500][8], trace.rows[500][9]]
    );
}

#[test]
fn events_are_read_for_markers() {
    let (trace, events) = example("io");
    let data = PlotData::new(&trace, Some(&events)).unwrap();
    // io.golden.jsonl: every signal event is marked, TYPE lines are not.
    let signals = events
        .lines()
        .filter(|l| l.contains(r#""kind":"signal""#))
        .count();
    assert!(signals >= 2);
    assert_eq!(
        data.events.iter().filter(|m| m.kind == "signal").count(),
        signals
    );
    assert!(data.events.iter().all(|m| m.kind != "type"));
    assert_eq!(data.events[0].label, "signal 1 on");
}

#[test]
fn an_events_file_that_is_not_events_is_refused_with_its_line() {
    // The trace given as the events file was read as "no events" and the plot drawn.
    let (trace, events) = example("io");
    let csv = std::fs::read_to_string(programs_dir().join("io.golden.csv")).unwrap();
    let err = PlotData::new(&trace, Some(&csv)).unwrap_err();
    assert_eq!(
        err.to_string(),
        "line 1 of the events file is not an event: it is not a JSON object"
    );
    // One broken line among good ones: its number.
    let mut lines: Vec<&str> = events.lines().collect();
    lines.insert(2, r#"{"kind":"signal"}"#);
    let err = PlotData::new(&trace, Some(&lines.join("\n"))).unwrap_err();
    assert_eq!(
        err.to_string(),
        "line 3 of the events file is not an event: it has no time `t`"
    );
    // Blank lines are no events.
    let spaced = events.replace('\n', "\n\n");
    assert!(PlotData::new(&trace, Some(&spaced)).is_ok());
}

#[test]
fn cli_writes_svg_and_png_with_a_comparison() {
    let dir = scratch("cli");
    let square = programs_dir().join("square.golden.csv");
    let square = square.to_str().unwrap();
    // A changed square (shorter sides) against the golden one.
    let changed_program = dir.join("square.rpl");
    let source = std::fs::read_to_string(programs_dir().join("square.rpl")).unwrap();
    std::fs::write(&changed_program, source.replace("side = 200", "side = 150")).unwrap();
    let trace = dir.join("changed.csv");
    let events = dir.join("changed.events.jsonl");
    let run = rpl(&[
        "run",
        changed_program.to_str().unwrap(),
        "--trace",
        trace.to_str().unwrap(),
        "--events",
        events.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(0));
    let png = dir.join("cmp.png");
    let out = rpl(&[
        "plot",
        trace.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--compare",
        square,
        "--width",
        "800",
        "--height",
        "500",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (width, height, _) = decode_png(&std::fs::read(&png).unwrap());
    assert_eq!((width, height), (800, 500));
    let svg = dir.join("cmp.svg");
    let out = rpl(&[
        "plot",
        trace.to_str().unwrap(),
        "-o",
        svg.to_str().unwrap(),
        "--compare",
        square,
    ]);
    assert_eq!(out.status.code(), Some(0));
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    assert_eq!(doc.root_element().attribute("width"), Some("1600"));
    // The title names the compared trace.
    assert!(text.contains("square.golden.csv"));

    // Bad usage and bad input: an unknown picture format, a missing trace, a robot with a
    // different number of joints, a file that is not a trace.
    assert_eq!(
        rpl(&["plot", square, "-o", dir.join("x.gif").to_str().unwrap()])
            .status
            .code(),
        Some(2)
    );
    let missing = dir.join("missing.csv");
    assert_eq!(
        rpl(&[
            "plot",
            missing.to_str().unwrap(),
            "-o",
            svg.to_str().unwrap()
        ])
        .status
        .code(),
        Some(2)
    );
    let scara = rpl(&[
        "plot",
        square,
        "-o",
        svg.to_str().unwrap(),
        "--robot",
        "scara",
    ]);
    assert_eq!(scara.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&scara.stderr).contains("4 joints, the trace 6"));
    let not_trace = dir.join("square.rpl");
    assert_eq!(
        rpl(&[
            "plot",
            not_trace.to_str().unwrap(),
            "-o",
            svg.to_str().unwrap()
        ])
        .status
        .code(),
        Some(2)
    );
}
