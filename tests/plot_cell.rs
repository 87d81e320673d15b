//! `rpl plot --cell C`: the cell's table, boxes and obstacles are drawn in the tool-path views at
//! the pixels their corners map to, in the file's colours, labelled; no cell is drawn without
//! `--cell`; a bad cell exits 2 with its diagnostic.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use rpl::cell::load_cell;
use rpl::plot::{OBSTACLE_RGB, OutlineKind, TABLE_RGB, cell_outlines};

/// A small cell, with outlines by hand:
/// - table top z = 100, centre (400, 0), 400 x 300: x 200..600, y -150..150.
/// - box K, 80 x 40 x 60 at (450, 60, 130) turned 90° about z: its 80 mm edge lies along the
///   world y, so from the top it spans x 430..470, y 20..100; from the side (XZ) x 430..470,
///   z 100..160 (it rests on the table: 130 - 60/2 = 100).
/// - obstacle W, 40 x 100 x 200 at (300, -50, 200): x 280..320, y -100..0, z 100..300.
const SMALL_CELL: &str = r##"name = "small"

[table]
height = 100
centre = [400, 0]
size = [400, 300]

[[boxes]]
name = "K"
size = [80, 40, 60]
xyz = [450, 60, 130]
rpy = [0, 0, 90]
colour = "#1f77b4"

[[obstacles]]
name = "W"
size = [40, 100, 200]
xyz = [300, -50, 200]
"##;

const K_TOP: [[f64; 2]; 4] = [[430.0, 20.0], [470.0, 20.0], [470.0, 100.0], [430.0, 100.0]];
const K_SIDE: [[f64; 2]; 4] = [
    [430.0, 100.0],
    [470.0, 100.0],
    [470.0, 160.0],
    [430.0, 160.0],
];
const W_TOP: [[f64; 2]; 4] = [[280.0, -100.0], [320.0, -100.0], [320.0, 0.0], [280.0, 0.0]];
const W_SIDE: [[f64; 2]; 4] = [
    [280.0, 100.0],
    [320.0, 100.0],
    [320.0, 300.0],
    [280.0, 300.0],
];
const TABLE_TOP: [[f64; 2]; 4] = [
    [200.0, -150.0],
    [600.0, -150.0],
    [600.0, 150.0],
    [200.0, 150.0],
];
const TABLE_SIDE: [[f64; 2]; 2] = [[200.0, 100.0], [600.0, 100.0]];

fn programs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("programs")
}

fn rpl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(args)
        .output()
        .expect("the rpl binary runs")
}

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpl-plot-cell-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn hex(rgb: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2])
}

/// A linear map from data to pixels along one axis: pixel = offset + scale · value.
#[derive(Debug, Clone, Copy)]
struct AxisMap {
    offset: f64,
    scale: f64,
}

impl AxisMap {
    /// The map through the first and last of a view's tick labels, (value, pixel) pairs.
    fn through(mut ticks: Vec<(f64, f64)>) -> AxisMap {
        assert!(ticks.len() >= 2, "ticks {ticks:?}");
        ticks.sort_by(|a, b| a.0.total_cmp(&b.0));
        let ((v0, p0), (v1, p1)) = (ticks[0], ticks[ticks.len() - 1]);
        let scale = (p1 - p0) / (v1 - v0);
        AxisMap {
            offset: p0 - scale * v0,
            scale,
        }
    }

    fn pixel(&self, value: f64) -> f64 {
        self.offset + self.scale * value
    }
}

/// A tool-path view's data-to-pixel maps, read off its tick labels: the horizontal axis' labels
/// are centred under their ticks, the vertical axis' labels end at theirs, level with them.
#[derive(Debug, Clone, Copy)]
struct ViewMap {
    x: AxisMap,
    y: AxisMap,
}

impl ViewMap {
    fn pixel(&self, point: [f64; 2]) -> (f64, f64) {
        (self.x.pixel(point[0]), self.y.pixel(point[1]))
    }
}

/// The maps of the top view and of the side view of a figure `width` pixels wide.
fn view_maps(doc: &roxmltree::Document, width: f64) -> (ViewMap, ViewMap) {
    // Numeric labels in the right part of the figure (the tool-path views start at 62 %).
    let labels: Vec<(f64, f64, f64, &str)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| {
            let value: f64 = n.text()?.trim().parse().ok()?;
            let x: f64 = n.attribute("x")?.parse().ok()?;
            let y: f64 = n.attribute("y")?.parse().ok()?;
            (x > 0.62 * width).then_some((value, x, y, n.attribute("text-anchor")?))
        })
        .collect();
    let mut rows: Vec<f64> = labels
        .iter()
        .filter(|l| l.3 == "middle")
        .map(|l| l.2)
        .collect();
    rows.sort_by(f64::total_cmp);
    rows.dedup();
    assert_eq!(rows.len(), 2, "two rows of x tick labels: {rows:?}");
    let (top_row, side_row) = (rows[0], rows[1]);
    let x_ticks = |row: f64| {
        labels
            .iter()
            .filter(|l| l.3 == "middle" && l.2 == row)
            .map(|l| (l.0, l.1))
            .collect()
    };
    let y_ticks = |above: f64, below: f64| {
        labels
            .iter()
            .filter(|l| l.3 == "end" && l.2 > above && l.2 < below)
            .map(|l| (l.0, l.2))
            .collect()
    };
    let top = ViewMap {
        x: AxisMap::through(x_ticks(top_row)),
        y: AxisMap::through(y_ticks(0.0, top_row)),
    };
    let side = ViewMap {
        x: AxisMap::through(x_ticks(side_row)),
        y: AxisMap::through(y_ticks(top_row, side_row)),
    };
    (top, side)
}

/// The points of an SVG `points` attribute.
fn points(attribute: &str) -> Vec<(f64, f64)> {
    attribute
        .split_whitespace()
        .map(|pair| {
            let (x, y) = pair.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

/// The elements `tag` whose `attribute` is the colour `rgb`, as their points.
fn shapes(
    doc: &roxmltree::Document,
    tag: &str,
    attribute: &str,
    rgb: [u8; 3],
) -> Vec<Vec<(f64, f64)>> {
    doc.descendants()
        .filter(|n| n.has_tag_name(tag))
        .filter(|n| n.attribute(attribute).map(str::to_ascii_lowercase) == Some(hex(rgb)))
        .filter_map(|n| n.attribute("points").map(points))
        .collect()
}

/// Plotters rounds every coordinate to a whole pixel, the tick labels' too: one pixel each way.
const PIXEL_TOLERANCE: f64 = 1.5;

/// Whether one of `shapes` has exactly the pixels of `corners` under `map`, in order.
fn drawn_at(shapes: &[Vec<(f64, f64)>], corners: &[[f64; 2]], map: ViewMap) -> bool {
    let expected: Vec<(f64, f64)> = corners.iter().map(|&c| map.pixel(c)).collect();
    shapes.iter().any(|shape| {
        shape.len() == expected.len()
            && shape.iter().zip(&expected).all(|(a, e)| {
                (a.0 - e.0).abs() <= PIXEL_TOLERANCE && (a.1 - e.1).abs() <= PIXEL_TOLERANCE
            })
    })
}

fn closed(corners: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut ring = corners.to_vec();
    ring.push(corners[0]);
    ring
}

#[test]
fn a_small_cell_is_drawn_at_its_pixels_in_its_colours() {
    let dir = scratch("small");
    let cell = dir.join("small.toml");
    std::fs::write(&cell, SMALL_CELL).unwrap();
    let svg = dir.join("small.svg");
    // Three samples whose tool points lie over the cell, so that the views span about the
    // cell's 400 mm (about 2 px/mm at this size); the tool-path views use only x, y, z.
    let trace = dir.join("over.csv");
    std::fs::write(
        &trace,
        "t,j1,j2,j3,j4,j5,j6,x,y,z\n\
         0,0,0,0,0,0,0,250,-120,150\n\
         0.004,0,0,0,0,0,0,550,120,400\n\
         0.008,0,0,0,0,0,0,400,0,250\n",
    )
    .unwrap();
    let out = rpl(&[
        "plot",
        trace.to_str().unwrap(),
        "-o",
        svg.to_str().unwrap(),
        "--cell",
        cell.to_str().unwrap(),
        "--width",
        "2400",
        "--height",
        "1600",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let (top, side) = view_maps(&doc, 2400.0);
    // The vertical axes grow upwards (a larger y or z is a smaller pixel row), and every axis
    // resolves a millimetre: the pixel tolerance is under 1 mm.
    assert!(top.y.scale < 0.0 && side.y.scale < 0.0);
    for scale in [top.x.scale, top.y.scale, side.x.scale, side.y.scale] {
        assert!(scale.abs() > PIXEL_TOLERANCE, "{top:?} {side:?}");
    }

    let box_rgb = [0x1f, 0x77, 0xb4];
    let box_lines = shapes(&doc, "polyline", "stroke", box_rgb);
    assert!(drawn_at(&box_lines, &closed(&K_TOP), top), "{box_lines:?}");
    assert!(
        drawn_at(&box_lines, &closed(&K_SIDE), side),
        "{box_lines:?}"
    );
    let box_fills = shapes(&doc, "polygon", "fill", box_rgb);
    assert!(drawn_at(&box_fills, &K_TOP, top) && drawn_at(&box_fills, &K_SIDE, side));

    // The obstacle: filled faintly grey (its outline is dashed, so drawn in pieces).
    let obstacle_fills = shapes(&doc, "polygon", "fill", OBSTACLE_RGB);
    assert!(drawn_at(&obstacle_fills, &W_TOP, top), "{obstacle_fills:?}");
    assert!(
        drawn_at(&obstacle_fills, &W_SIDE, side),
        "{obstacle_fills:?}"
    );
    assert!(shapes(&doc, "polyline", "stroke", OBSTACLE_RGB).len() > 8);

    // The table: a rectangle from the top, a segment at its height from the side.
    let table_lines = shapes(&doc, "polyline", "stroke", TABLE_RGB);
    assert!(
        drawn_at(&table_lines, &closed(&TABLE_TOP), top),
        "{table_lines:?}"
    );
    assert!(
        drawn_at(&table_lines, &closed(&TABLE_SIDE), side),
        "{table_lines:?}"
    );

    // Each object is labelled with its name, once per view, just above its upper-left corner.
    let labels: Vec<(String, f64, f64)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| {
            Some((
                n.text()?.trim().to_string(),
                n.attribute("x")?.parse().ok()?,
                n.attribute("y")?.parse().ok()?,
            ))
        })
        .filter(|(t, _, _)| t == "K" || t == "W")
        .collect();
    assert_eq!(labels.len(), 4, "{labels:?}");
    for (name, corner, map) in [
        ("K", [430.0, 100.0], top),
        ("K", [430.0, 160.0], side),
        ("W", [280.0, 0.0], top),
        ("W", [280.0, 300.0], side),
    ] {
        let (px, py) = map.pixel(corner);
        assert!(
            labels.iter().any(|(t, x, y)| t == name
                && (x - px).abs() <= PIXEL_TOLERANCE
                && (y - py).abs() <= PIXEL_TOLERANCE),
            "{name} at {corner:?} = ({px}, {py}): {labels:?}"
        );
    }
}

#[test]
fn the_tower_cell_outlines_in_world_mm() {
    // programs/tower.cell.toml: A, B, C are 50 mm cubes at (550, 150, 225), (550, 150, 275),
    // (550, -150, 225); D is 100 x 100 x 150 at (550, 0, 275); the table top is at z = 200
    // over x 100..900, y -500..500.
    let cell = load_cell("tower").unwrap();
    let top = cell_outlines(&cell, [0, 1]);
    let side = cell_outlines(&cell, [0, 2]);
    let names: Vec<(&str, OutlineKind)> = top.iter().map(|o| (o.name.as_str(), o.kind)).collect();
    assert_eq!(
        names,
        [
            ("table", OutlineKind::Table),
            ("D", OutlineKind::Obstacle),
            ("A", OutlineKind::Box),
            ("B", OutlineKind::Box),
            ("C", OutlineKind::Box),
        ]
    );
    let find = |outlines: &[rpl::plot::Outline], name: &str| {
        outlines
            .iter()
            .find(|o| o.name == name)
            .unwrap()
            .points
            .clone()
    };
    let square = |x0: f64, y0: f64, x1: f64, y1: f64| vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
    assert_eq!(find(&top, "table"), square(100.0, -500.0, 900.0, 500.0));
    assert_eq!(find(&side, "table"), vec![[100.0, 200.0], [900.0, 200.0]]);
    assert_eq!(find(&top, "A"), square(525.0, 125.0, 575.0, 175.0));
    assert_eq!(find(&top, "B"), find(&top, "A"));
    assert_eq!(find(&side, "A"), square(525.0, 200.0, 575.0, 250.0));
    assert_eq!(find(&side, "B"), square(525.0, 250.0, 575.0, 300.0));
    assert_eq!(find(&top, "C"), square(525.0, -175.0, 575.0, -125.0));
    assert_eq!(find(&top, "D"), square(500.0, -50.0, 600.0, 50.0));
    assert_eq!(find(&side, "D"), square(500.0, 200.0, 600.0, 350.0));
    // Colours from the file: red, green, blue (CSS values); D grey.
    let rgb = |name: &str| top.iter().find(|o| o.name == name).unwrap().rgb;
    assert_eq!(
        [rgb("A"), rgb("B"), rgb("C"), rgb("D")],
        [[255, 0, 0], [0, 128, 0], [0, 0, 255], OBSTACLE_RGB]
    );
}

#[test]
fn no_cell_without_the_option_and_a_bad_cell_exits_2() {
    let dir = scratch("cli");
    let trace = programs_dir().join("tower.golden.csv");
    let trace = trace.to_str().unwrap();
    let svg = dir.join("tower.svg");
    let out = rpl(&["plot", trace, "-o", svg.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0));
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    // The tower's A is red; without --cell nothing is filled red and no table is drawn.
    assert!(shapes(&doc, "polygon", "fill", [255, 0, 0]).is_empty());
    assert!(shapes(&doc, "polyline", "stroke", TABLE_RGB).is_empty());

    let out = rpl(&[
        "plot",
        trace,
        "-o",
        svg.to_str().unwrap(),
        "--cell",
        "tower",
    ]);
    assert_eq!(out.status.code(), Some(0));
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    assert_eq!(shapes(&doc, "polygon", "fill", [255, 0, 0]).len(), 2);
    // A and B share a footprint from the top: one label for both.
    assert!(
        doc.descendants()
            .any(|n| n.has_tag_name("text") && n.text().map(str::trim) == Some("A, B"))
    );

    // A cell file with a box of an unknown colour: the loader's located diagnostic, exit 2.
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, SMALL_CELL.replace("#1f77b4", "reddish")).unwrap();
    let out = rpl(&[
        "plot",
        trace,
        "-o",
        svg.to_str().unwrap(),
        "--cell",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("rpl::cell::"), "{stderr}");
    assert!(stderr.contains("reddish"), "{stderr}");
    assert!(stderr.contains("bad.toml:"), "{stderr}");
    // An unknown cell name, likewise.
    let out = rpl(&[
        "plot",
        trace,
        "-o",
        svg.to_str().unwrap(),
        "--cell",
        "nonesuch",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("rpl::cell::unknown_cell"));
}
