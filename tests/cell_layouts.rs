//! Property tests of the cell loader's layout rules on random stacked layouts (fixed seed;
//! `RPL_PROPTEST_CASES` scales the count, default 64): a layout built by stacking boxes exactly
//! is accepted; lifting a stack's top box makes it float, with the height it rests at in the
//! help; lowering a box into the one below (or into the table) is an overlap of exactly that
//! depth. The expected values come from the generator's own stacking, not from the loader.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rpl::cell::{CellFileError, parse_cell};
use rpl::diagnostic::render_plain;

fn cases() -> usize {
    std::env::var("RPL_PROPTEST_CASES")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(64)
}

/// A generated box: its TOML fields and its extent.
#[derive(Debug, Clone)]
struct Placed {
    name: String,
    size: [f64; 3],
    xyz: [f64; 3],
    rpy: [f64; 3],
    /// Index of the box it stands on in the same stack, if any.
    below: Option<usize>,
    /// Whether another box stands on it.
    covered: bool,
}

/// Stacks of 1..4 boxes on a 200 mm grid over a table at `table` mm. Edges are 20..80 mm, so a
/// box reaches at most half the diagonal of an 80 mm square, 40·√2 = 56.6 mm, from its centre,
/// which is within 3·√2 mm of its stack's axis: stacks 200 mm apart never touch. A footprint's
/// shadow on any direction is at least its smaller half-edge (10 mm) each side of its centre,
/// and two centres of a stack are at most 6·√2 = 8.5 mm apart, so consecutive footprints share
/// more than 10 + 10 - 8.5 = 11.5 mm along every direction.
fn layout(rng: &mut ChaCha8Rng, table: f64) -> Vec<Placed> {
    let mut boxes: Vec<Placed> = Vec::new();
    for stack in 0..rng.random_range(1..=6) {
        let axis = [
            -500.0 + 200.0 * stack as f64,
            200.0 * rng.random_range(-2..=2) as f64,
        ];
        let mut top = table;
        let mut below = None;
        for level in 0..rng.random_range(1..=4) {
            let size = [
                rng.random_range(20.0..80.0),
                rng.random_range(20.0..80.0),
                rng.random_range(20.0..80.0),
            ];
            // rx = ±90 lays the box on its side: its y edge stands vertical.
            let rx: f64 = [0.0, 90.0, 180.0, -90.0][rng.random_range(0..4)];
            let height = if rx.abs() == 90.0 { size[1] } else { size[2] };
            let rz = rng.random_range(-180.0..180.0);
            let xyz = [
                axis[0] + rng.random_range(-3.0..3.0),
                axis[1] + rng.random_range(-3.0..3.0),
                top + height / 2.0,
            ];
            if let Some(i) = below {
                let placed: &mut Placed = &mut boxes[i];
                placed.covered = true;
            }
            boxes.push(Placed {
                name: format!("s{stack}l{level}"),
                size,
                xyz,
                rpy: [rx, 0.0, rz],
                below,
                covered: false,
            });
            below = Some(boxes.len() - 1);
            top += height;
        }
    }
    boxes
}

fn toml(table: f64, boxes: &[Placed]) -> String {
    let mut text = format!("[table]\nheight = {table:?}\nsize = [1400, 1400]\n");
    for b in boxes {
        text.push_str(&format!(
            "\n[[boxes]]\nname = \"{}\"\nsize = [{:?}, {:?}, {:?}]\nxyz = [{:?}, {:?}, {:?}]\nrpy = [{:?}, {:?}, {:?}]\n",
            b.name, b.size[0], b.size[1], b.size[2], b.xyz[0], b.xyz[1], b.xyz[2], b.rpy[0],
            b.rpy[1], b.rpy[2]
        ));
    }
    text
}

fn error_of(text: &str) -> CellFileError {
    match parse_cell(text, "random.cell.toml") {
        Ok(_) => panic!("expected an error for\n{text}"),
        Err(err) => err,
    }
}

fn code_of(err: &CellFileError) -> String {
    miette::Diagnostic::code(err)
        .map(|c| c.to_string())
        .unwrap_or_default()
}

fn mm(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

#[test]
fn stacked_layouts_load() {
    let mut rng = ChaCha8Rng::seed_from_u64(0xce11);
    for _ in 0..cases() {
        let table = rng.random_range(0.0..300.0);
        let boxes = layout(&mut rng, table);
        let text = toml(table, &boxes);
        match parse_cell(&text, "random.cell.toml") {
            Ok(cell) => assert_eq!(cell.boxes.len(), boxes.len()),
            Err(err) => panic!("{}\n{text}", render_plain(&err)),
        }
    }
}

#[test]
fn a_lifted_top_box_floats_and_the_help_gives_its_resting_height() {
    let mut rng = ChaCha8Rng::seed_from_u64(0xf10a7);
    for _ in 0..cases() {
        let table = rng.random_range(0.0..300.0);
        let mut boxes = layout(&mut rng, table);
        let tops: Vec<usize> = (0..boxes.len()).filter(|&i| !boxes[i].covered).collect();
        let i = tops[rng.random_range(0..tops.len())];
        let rest = boxes[i].xyz[2];
        boxes[i].xyz[2] += rng.random_range(0.01..50.0);
        let err = error_of(&toml(table, &boxes));
        let text = render_plain(&err);
        assert_eq!(code_of(&err), "rpl::cell::floating", "{text}");
        assert!(text.contains(&format!("`{}`", boxes[i].name)), "{text}");
        // The help is wrapped at 80 columns: compare without line breaks.
        let flat = text.split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(
            flat.contains(&format!("put its centre at z = {}", mm(rest))),
            "expected z = {} in {flat}",
            mm(rest)
        );
    }
}

#[test]
fn a_lowered_box_overlaps_by_the_depth_it_was_lowered() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x10e4);
    for _ in 0..cases() {
        let table = rng.random_range(0.0..300.0);
        let mut boxes = layout(&mut rng, table);
        let i = rng.random_range(0..boxes.len());
        // Less than 10 mm: less than any footprint overlap (over 11 mm) and any height (20 mm),
        // so the depth of the overlap is the vertical one.
        let depth = mm(rng.random_range(0.01..10.0));
        boxes[i].xyz[2] -= depth;
        let err = error_of(&toml(table, &boxes));
        let text = render_plain(&err);
        let flat = text.split_whitespace().collect::<Vec<_>>().join(" ");
        match boxes[i].below {
            None => {
                assert_eq!(code_of(&err), "rpl::cell::in_table", "{text}");
                assert!(
                    flat.contains(&format!("goes {depth} mm into the table")),
                    "{flat}"
                );
            }
            Some(j) => {
                assert_eq!(code_of(&err), "rpl::cell::overlap", "{text}");
                let pair = format!(
                    "box `{}` and box `{}` overlap by {depth} mm",
                    boxes[j].name, boxes[i].name
                );
                assert!(flat.contains(&pair), "expected {pair} in {flat}");
            }
        }
    }
}
