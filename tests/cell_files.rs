//! Cell files: the built-in cells hold the numbers their files and the notes state, a good file
//! loads with the documented defaults, and every kind of bad file gives its own located
//! diagnostic (insta snapshots of the rendered text).

use rpl::cell::{
    CellFileError, DEFAULT_BOX_MASS, DEFAULT_CELL, DEFAULT_COLOUR, DEFAULT_TABLE_STIFFNESS,
    SensorKind, Upright, builtin_cell, builtin_cell_names, load_cell, parse_cell,
};
use rpl::diagnostic::render_plain;

/// A small valid cell that the bad-file cases below each break in one way.
const GOOD: &str = r##"name = "pick"

[table]
height = 100
size = [600, 600]

[[boxes]]
name = "part"
size = [40, 30, 20]
xyz = [0, 0, 110]

[[boxes]]
name = "lid"
size = [40, 30, 10]
xyz = [0, 0, 125]
rpy = [0, 0, 90]
colour = "#336699"

[[obstacles]]
name = "post"
size = [50, 50, 300]
xyz = [200, 0, 150]

[[sensors]]
name = "wrist"
kind = "force"
signal = 1001
threshold = 2.5
resolution = 0.1

[[sensors]]
name = "eye"
kind = "proximity"
signal = 1005
threshold = 20
range = 100

[[events]]
signal = 1003
t = 1.0
on = true

[[events]]
signal = 1003
t = 2.5
on = false
"##;

fn error_of(text: &str) -> CellFileError {
    match parse_cell(text, "bad.cell.toml") {
        Ok(cell) => panic!("expected an error, loaded {cell:?}"),
        Err(err) => err,
    }
}

fn code_of(err: &CellFileError) -> String {
    miette::Diagnostic::code(err)
        .map(|c| c.to_string())
        .unwrap_or_default()
}

/// Renders the diagnostic of `text` and checks its stable code.
fn diagnostic(text: &str, code: &str) -> String {
    let err = error_of(text);
    assert_eq!(code_of(&err), code, "{}", render_plain(&err));
    render_plain(&err)
}

/// `GOOD` with `old` replaced by `new` (which must occur).
fn good_with(old: &str, new: &str) -> String {
    assert!(GOOD.contains(old), "{old:?} is not in GOOD");
    GOOD.replacen(old, new, 1)
}

#[test]
fn good_file_loads_with_defaults() {
    let cell = parse_cell(GOOD, "pick.cell.toml").unwrap();
    assert_eq!(cell.name, "pick");
    let table = cell.table.as_ref().unwrap();
    assert_eq!(table.height, 100.0);
    assert_eq!(table.size, [600.0, 600.0]);
    // Documented defaults: centre [0, 0], 10 N/mm, 0.1 kg, grey.
    assert_eq!(table.centre, [0.0, 0.0]);
    assert_eq!(table.stiffness, DEFAULT_TABLE_STIFFNESS);
    assert_eq!(DEFAULT_TABLE_STIFFNESS, 10.0);
    assert_eq!(cell.boxes.len(), 2);
    assert_eq!(cell.boxes[0].mass, DEFAULT_BOX_MASS);
    assert_eq!(DEFAULT_BOX_MASS, 0.1);
    assert_eq!(cell.boxes[0].colour, DEFAULT_COLOUR);
    assert_eq!(cell.boxes[1].colour, "#336699");
    // rz = 90 turns the lid's x axis onto the world y: R·(1, 0, 0) = (0, 1, 0).
    let x_axis = cell.boxes[1].pose.rotation * nalgebra::Vector3::x();
    assert!((x_axis - nalgebra::Vector3::y()).norm() < 1e-12);
    assert_eq!(cell.obstacles[0].name, "post");
    let wrist = &cell.sensors[0];
    assert_eq!(wrist.kind, SensorKind::Force);
    assert_eq!(
        (
            wrist.signal,
            wrist.threshold,
            wrist.resolution,
            wrist.offset,
            wrist.noise
        ),
        (Some(1001), 2.5, 0.1, 0.0, 0.0)
    );
    assert_eq!(cell.sensors[1].kind, SensorKind::Proximity { range: 100.0 });
    let events: Vec<(f64, i64, bool)> = cell.events.iter().map(|e| (e.t, e.signal, e.on)).collect();
    assert_eq!(events, vec![(1.0, 1003, true), (2.5, 1003, false)]);
}

#[test]
fn a_file_without_a_name_takes_its_stem() {
    let text = GOOD.replace("name = \"pick\"\n", "");
    let cell = parse_cell(&text, "tests/programs/wait.cell.toml").unwrap();
    assert_eq!(cell.name, "wait");
}

#[test]
fn tower_cell_matches_the_tower_program() {
    // The default is the empty cell; `tower` is the tower program's own cell file, built in.
    assert_eq!(DEFAULT_CELL, "empty");
    let cell = builtin_cell("tower").unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let (sibling, _) =
        rpl::cell::resolve_program_cell(Some(&root.join("programs/tower.rpl")), None).unwrap();
    assert_eq!(
        rpl::cell::Cell {
            origin: cell.origin.clone(),
            ..sibling
        },
        cell,
        "programs/tower.rpl's cell file is the built-in `tower`"
    );
    assert_eq!(cell.table.as_ref().unwrap().height, 200.0);
    let centre = |name: &str| {
        let b = cell.boxes.iter().find(|b| b.name == name).unwrap();
        assert_eq!(b.size, [50.0; 3], "{name} is a 50 mm cube");
        let t = b.pose.translation.vector;
        [t.x, t.y, t.z]
    };
    // programs/tower.rpl: p.a0, p.b0, p.c0 (the gripper closes at each block's centre).
    assert_eq!(centre("A"), [550.0, 150.0, 225.0]);
    assert_eq!(centre("B"), [550.0, 150.0, 275.0]);
    assert_eq!(centre("C"), [550.0, -150.0, 225.0]);
    // D: between A and C, on the table, 150 mm high; P_6 = (550, 0, 450) above it.
    let d = &cell.obstacles[0];
    let d_shape = Upright::of(d.size, &d.pose).unwrap();
    assert_eq!((d_shape.bottom, d_shape.top), (200.0, 350.0));
    let p6 = Upright::of(
        [1e-3; 3],
        &rpl::geometry::rpy(550.0, 0.0, 450.0, 0.0, 0.0, 0.0),
    )
    .unwrap();
    assert!(d_shape.footprint_overlap(&p6) > 0.0, "P_6 is above D");
    assert!(p6.bottom > d_shape.top);
    // D leaves the jaws room beside A and C: at least 75 mm of table on each side (A's and C's
    // near faces are at |y| = 125, D's at |y| = 50).
    let a = Upright::of([50.0; 3], &cell.boxes[0].pose).unwrap();
    assert!(a.penetration(&d_shape) <= -75.0 + 1e-9);
    // The task's locations, all over the table: x 550..650, y -150..150.
    let table = cell.table.as_ref().unwrap();
    for (x, y) in [
        (550.0, 150.0),
        (650.0, 150.0),
        (550.0, -150.0),
        (550.0, 0.0),
    ] {
        assert!((x - table.centre[0]).abs() < table.size[0] / 2.0);
        assert!((y - table.centre[1]).abs() < table.size[1] / 2.0);
    }
    let wired: Vec<(SensorKind, Option<i64>)> =
        cell.sensors.iter().map(|s| (s.kind, s.signal)).collect();
    assert_eq!(
        wired,
        vec![
            (SensorKind::Force, Some(1001)),
            (SensorKind::PartPresent, Some(1002))
        ]
    );
    assert!(cell.events.is_empty());
}

#[test]
fn empty_cell_is_the_empty_model() {
    assert_eq!(builtin_cell("empty").unwrap(), rpl::cell::Cell::empty());
    assert_eq!(builtin_cell_names(), ["tower", "empty"]);
}

#[test]
fn load_cell_takes_names_and_files() {
    assert_eq!(load_cell("Tower").unwrap().name, "tower");
    let dir = std::env::temp_dir().join(format!("rpl-cell-files-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("pick.cell.toml");
    std::fs::write(&path, GOOD).unwrap();
    assert_eq!(load_cell(path.to_str().unwrap()).unwrap().boxes.len(), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_box_of_every_builtin_rests_on_something() {
    // Independent of the loader's rule code: a box's bottom (centre z - half its height, all
    // built-in boxes being unturned) equals the table height or the top of a box or obstacle.
    for name in builtin_cell_names() {
        let cell = builtin_cell(name).unwrap();
        let tops: Vec<f64> = cell
            .boxes
            .iter()
            .map(|b| (b.pose.translation.vector.z, b.size[2]))
            .chain(
                cell.obstacles
                    .iter()
                    .map(|o| (o.pose.translation.vector.z, o.size[2])),
            )
            .map(|(z, h)| z + h / 2.0)
            .chain(cell.table.iter().map(|t| t.height))
            .collect();
        for b in &cell.boxes {
            let bottom = b.pose.translation.vector.z - b.size[2] / 2.0;
            assert!(tops.contains(&bottom), "{name}: box {} floats", b.name);
        }
    }
}

#[test]
fn turned_boxes_diagonal_neighbours_load() {
    // Two 50 mm cubes turned 45°, centres (0, 0) and (60, 60): their x and y shadows overlap
    // (each reaches 25·√2 = 35.355 mm, 2·35.355 > 60), but along their own axis (1, 1)/√2 the
    // centres are 60·√2 = 84.85 mm apart, more than 25 + 25: they do not touch.
    let text = r#"
[table]
height = 0
size = [400, 400]

[[boxes]]
name = "one"
size = [50, 50, 50]
xyz = [0, 0, 25]
rpy = [0, 0, 45]

[[boxes]]
name = "two"
size = [50, 50, 50]
xyz = [60, 60, 25]
rpy = [0, 0, 45]
"#;
    assert_eq!(parse_cell(text, "turned.cell.toml").unwrap().boxes.len(), 2);
    // Moved to (40, 40) they are 56.57 mm apart along (1, 1)/√2: 50 - 56.57 < 0, still apart;
    // at (30, 30), 42.43 mm: they overlap by 7.574 mm.
    let closer = text.replace("xyz = [60, 60, 25]", "xyz = [30, 30, 25]");
    let err = error_of(&closer);
    assert_eq!(code_of(&err), "rpl::cell::overlap");
    assert!(
        render_plain(&err).contains("overlap by 7.574 mm"),
        "{}",
        render_plain(&err)
    );
}

#[test]
fn toml_syntax_error() {
    let text = good_with("height = 100", "height = = 100");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::syntax"));
}

#[test]
fn unknown_top_level_key_suggests_nearest() {
    let text = good_with("[[obstacles]]", "[[obstacle]]");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::unknown_key"));
}

#[test]
fn unknown_box_key_suggests_colour() {
    let text = good_with("colour = \"#336699\"", "color = \"#336699\"");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::unknown_key"));
}

#[test]
fn obstacle_with_a_box_key() {
    let text = good_with("xyz = [200, 0, 150]", "xyz = [200, 0, 150]\nmass = 20");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::unknown_key"));
}

#[test]
fn box_without_a_name() {
    let text = good_with("name = \"lid\"\n", "");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::missing_field"));
}

#[test]
fn table_without_height() {
    let text = good_with("height = 100\n", "");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::missing_field"));
}

#[test]
fn box_size_is_a_string() {
    let text = good_with("size = [40, 30, 20]", "size = \"40x30x20\"");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::wrong_type"));
}

#[test]
fn box_xyz_not_three_numbers() {
    let text = good_with("xyz = [0, 0, 110]", "xyz = [0, 110]");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::wrong_length"));
}

#[test]
fn negative_box_size() {
    let text = good_with("size = [40, 30, 20]", "size = [40, -30, 20]");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::invalid_value"));
}

#[test]
fn zero_mass() {
    let text = good_with("colour = \"#336699\"", "colour = \"#336699\"\nmass = 0");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::invalid_value"));
}

#[test]
fn non_finite_table_height() {
    let text = good_with("height = 100", "height = inf");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::invalid_value"));
}

#[test]
fn empty_box_name() {
    let text = good_with("name = \"part\"", "name = \"\"");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::invalid_value"));
}

#[test]
fn unknown_colour_suggests_nearest() {
    let text = good_with("colour = \"#336699\"", "colour = \"bleu\"");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::unknown_colour"));
}

#[test]
fn tilted_box_is_not_upright() {
    let text = good_with("rpy = [0, 0, 90]", "rpy = [30, 0, 90]");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::not_upright"));
}

#[test]
fn duplicate_name_across_kinds_shows_both() {
    let text = good_with("name = \"eye\"", "name = \"Part\"");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::duplicate_name"));
}

#[test]
fn box_below_the_table_top() {
    // The part's bottom at 95 - 10 = 85, 15 mm below the top at 100; on the table its centre
    // is at 100 + 10 = 110.
    let text = good_with("xyz = [0, 0, 110]", "xyz = [0, 0, 95]");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::in_table"));
}

#[test]
fn box_overlaps_a_box() {
    // The lid's bottom at 120 - 5 = 115, 5 mm into the part (top at 120).
    let text = good_with("xyz = [0, 0, 125]", "xyz = [0, 0, 120]");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::overlap"));
}

#[test]
fn box_overlaps_an_obstacle() {
    // The part spans x -20..20 moved to 170: 150..190; the post spans 175..225: 15 mm.
    let text = good_with("xyz = [0, 0, 110]", "xyz = [170, 0, 110]")
        .replace("xyz = [0, 0, 125]", "xyz = [170, 0, 125]");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::overlap"));
}

#[test]
fn floating_box_gets_the_height_to_rest_at() {
    // The lid 10 mm above the part (top at 120): it rests with its centre at 120 + 5 = 125.
    let text = good_with("xyz = [0, 0, 125]", "xyz = [0, 0, 135]");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::floating"));
}

#[test]
fn floating_box_in_a_cell_without_a_table() {
    let text = good_with("[table]\nheight = 100\nsize = [600, 600]\n", "");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::floating"));
}

#[test]
fn sensor_signal_not_an_input() {
    let text = good_with("signal = 1001", "signal = 12");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::bad_signal"));
}

#[test]
fn event_signal_not_an_input() {
    let text = good_with("signal = 1003\nt = 2.5", "signal = 2001\nt = 2.5");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::bad_signal"));
}

#[test]
fn event_signal_is_a_float() {
    let text = good_with("signal = 1003\nt = 1.0", "signal = 1003.0\nt = 1.0");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::wrong_type"));
}

#[test]
fn event_time_negative() {
    let text = good_with("t = 1.0", "t = -1.0");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::invalid_value"));
}

#[test]
fn event_on_not_a_boolean() {
    let text = good_with("on = true", "on = 1");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::wrong_type"));
}

#[test]
fn event_without_on() {
    let text = good_with("on = false\n", "");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::missing_field"));
}

#[test]
fn unknown_sensor_kind_suggests_nearest() {
    let text = good_with("kind = \"proximity\"", "kind = \"proximty\"");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::unknown_sensor_kind"));
}

#[test]
fn proximity_sensor_without_range() {
    let text = good_with("range = 100\n", "");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::missing_field"));
}

#[test]
fn proximity_threshold_beyond_range() {
    let text = good_with("threshold = 20", "threshold = 150");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::invalid_value"));
}

#[test]
fn range_on_a_force_sensor() {
    let text = good_with("resolution = 0.1", "resolution = 0.1\nrange = 50");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::unknown_key"));
}

#[test]
fn threshold_on_a_part_present_sensor() {
    let text = good_with(
        "[[events]]",
        "[[sensors]]\nname = \"jaws\"\nkind = \"part_present\"\nsignal = 1002\nthreshold = 1\n\n[[events]]",
    );
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::unknown_key"));
}

#[test]
fn threshold_without_a_signal() {
    let text = good_with("signal = 1001\n", "");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::invalid_value"));
}

#[test]
fn signal_without_a_threshold() {
    let text = good_with("threshold = 2.5\n", "");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::missing_field"));
}

#[test]
fn negative_resolution() {
    let text = good_with("resolution = 0.1", "resolution = -0.1");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::invalid_value"));
}

#[test]
fn two_sensors_on_one_signal() {
    let text = good_with("signal = 1005", "signal = 1001");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::signal_conflict"));
}

#[test]
fn event_on_a_sensor_signal() {
    let text = good_with("signal = 1003\nt = 1.0", "signal = 1005\nt = 1.0");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::signal_conflict"));
}

#[test]
fn two_events_at_one_time() {
    let text = good_with("t = 2.5", "t = 1.0");
    insta::assert_snapshot!(diagnostic(&text, "rpl::cell::signal_conflict"));
}

#[test]
fn boxes_not_an_array_of_tables() {
    insta::assert_snapshot!(diagnostic("boxes = 3\n", "rpl::cell::wrong_type"));
}

#[test]
fn unknown_cell_name_lists_builtins() {
    let err = load_cell("towr").unwrap_err();
    assert_eq!(code_of(&err), "rpl::cell::unknown_cell");
    insta::assert_snapshot!(render_plain(&err));
}

#[test]
fn unreadable_cell_file() {
    let err = load_cell("no/such/dir/x.cell.toml").unwrap_err();
    assert_eq!(code_of(&err), "rpl::cell::unreadable");
    assert!(render_plain(&err).contains("no/such/dir/x.cell.toml"));
}

#[test]
fn the_readme_example_loads() {
    let readme = include_str!("../README.md");
    let section = &readme[readme.find("## Cell files").expect("a Cell files section")..];
    let start = section.find("```toml\n").expect("a TOML example") + "```toml\n".len();
    let end = start + section[start..].find("```").unwrap();
    let cell = parse_cell(&section[start..end], "README.md").unwrap();
    assert_eq!(
        (
            cell.boxes.len(),
            cell.obstacles.len(),
            cell.sensors.len(),
            cell.events.len()
        ),
        (1, 1, 1, 1)
    );
}

#[test]
fn an_empty_file_is_an_empty_cell_named_after_the_file() {
    let cell = parse_cell("", "cells/bare.toml").unwrap();
    assert_eq!(cell.name, "bare");
    assert!(cell.table.is_none() && cell.boxes.is_empty() && cell.sensors.is_empty());
    assert!(cell.obstacles.is_empty() && cell.events.is_empty());
}

#[test]
fn part_present_may_be_spelt_with_a_hyphen() {
    let text = "[[sensors]]\nname = \"jaws\"\nkind = \"Part-Present\"\nsignal = 1002\n";
    let cell = parse_cell(text, "jaws.cell.toml").unwrap();
    assert_eq!(cell.sensors[0].kind, SensorKind::PartPresent);
    assert_eq!(cell.sensors[0].signal, Some(1002));
}

#[test]
fn a_box_partly_over_the_table_edge_rests_and_one_beyond_it_floats() {
    // Table x -300..300; a 40 mm box centred at x = 310 overhangs by 30 mm but still has 10 mm of
    // its footprint on the table; at x = 330 it is wholly beyond the edge (x 310..350).
    let text = |x: f64| {
        format!(
            "[table]\nheight = 0\nsize = [600, 600]\n[[boxes]]\nname = \"b\"\nsize = [40, 40, 40]\nxyz = [{x}, 0, 20]\n"
        )
    };
    assert!(parse_cell(&text(310.0), "edge.cell.toml").is_ok());
    assert_eq!(code_of(&error_of(&text(330.0))), "rpl::cell::floating");
}

#[test]
fn tower_program_motions_clear_the_table_and_block_d() {
    // Every sample of programs/tower.rpl's golden trace (columns t, j1..j6, x, y, z, ...): over
    // the table the tool point stays above its top (the gripper closes at block centres, 25 mm
    // above it), never enters D, and over D's footprint widened by half a block (25 mm each
    // side, where a carried block would overhang it) it is high enough that a carried block's
    // bottom, 25 mm below the tool point, is above D's top.
    let cell = builtin_cell("tower").unwrap();
    let table = cell.table.as_ref().unwrap();
    let d = Upright::of(cell.obstacles[0].size, &cell.obstacles[0].pose).unwrap();
    let trace = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/programs/tower.golden.csv"
    ))
    .unwrap();
    let mut over_d = 0;
    for line in trace.lines().skip(1) {
        let row: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (t, x, y, z) = (row[0], row[7], row[8], row[9]);
        let on_table = (x - table.centre[0]).abs() <= table.size[0] / 2.0
            && (y - table.centre[1]).abs() <= table.size[1] / 2.0;
        if on_table {
            assert!(
                z >= table.height,
                "t = {t}: the tool at z = {z} is in the table"
            );
        }
        // D is axis-aligned: footprint x 500..600, y -50..50.
        let near_d = (x - d.centre.x).abs() <= d.half[0] + 25.0
            && (y - d.centre.y).abs() <= d.half[1] + 25.0;
        if near_d {
            over_d += 1;
            assert!(
                z - 25.0 > d.top,
                "t = {t}: a carried block at z = {z} hits D"
            );
        }
    }
    assert!(over_d > 100, "the program passes over D ({over_d} samples)");
}
