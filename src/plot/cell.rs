//! The cell as the tool-path views draw it: the outline of the table, each box and each
//! obstacle, projected onto a view's two world axes, at the poses the cell file gives (where
//! they stand when the run starts).
//!
//! An outline is the convex hull of the projected corners of the cuboid, which is exactly the
//! cuboid's silhouette seen along the third axis, whatever its orientation (a parallel
//! projection of a convex solid is the convex hull of the projected vertices).

use nalgebra::Point3;

use crate::cell::{Cell, DEFAULT_COLOUR, colour_rgb};
use crate::geometry::Pose;

/// What an outline is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutlineKind {
    /// The table top (in a side view, a segment at its height).
    Table,
    /// A box the gripper can pick, drawn in its colour.
    Box,
    /// A fixed obstacle, drawn grey and dashed.
    Obstacle,
}

/// One object's outline in a view, in world mm along the view's two axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    /// The object's name as the cell file writes it (`table` for the table).
    pub name: String,
    pub kind: OutlineKind,
    /// Colour, RGB (a box's file colour; grey for obstacles, dark grey for the table).
    pub rgb: [u8; 3],
    /// The silhouette's corners, counter-clockwise, without repeating the first (two points for
    /// a silhouette seen edge-on, such as the table top from the side).
    pub points: Vec<[f64; 2]>,
}

/// Colour of obstacle outlines.
pub const OBSTACLE_RGB: [u8; 3] = [128, 128, 128];
/// Colour of the table outline.
pub const TABLE_RGB: [u8; 3] = [64, 64, 64];

/// The outlines of `cell` projected onto world axes `axes` (0 = x, 1 = y, 2 = z): the table
/// first, then the obstacles, then the boxes (so boxes are drawn over obstacles).
pub fn cell_outlines(cell: &Cell, axes: [usize; 2]) -> Vec<Outline> {
    let mut outlines = Vec::new();
    if let Some(table) = &cell.table {
        // The top surface: a rectangle of no thickness at the table's height.
        let [cx, cy] = table.centre;
        let [hx, hy] = [table.size[0] / 2.0, table.size[1] / 2.0];
        let corners = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
            .map(|(dx, dy)| [cx + dx, cy + dy, table.height]);
        outlines.push(Outline {
            name: "table".into(),
            kind: OutlineKind::Table,
            rgb: TABLE_RGB,
            points: convex_hull(corners.iter().map(|c| [c[axes[0]], c[axes[1]]]).collect()),
        });
    }
    for obstacle in &cell.obstacles {
        outlines.push(Outline {
            name: obstacle.name.clone(),
            kind: OutlineKind::Obstacle,
            rgb: OBSTACLE_RGB,
            points: silhouette(obstacle.size, &obstacle.pose, axes),
        });
    }
    for cell_box in &cell.boxes {
        // The loader checked the colour; an unknown one (a hand-built Cell) falls back to the
        // files' default rather than failing the plot.
        let rgb = colour_rgb(&cell_box.colour)
            .or_else(|| colour_rgb(DEFAULT_COLOUR))
            .unwrap_or(OBSTACLE_RGB);
        outlines.push(Outline {
            name: cell_box.name.clone(),
            kind: OutlineKind::Box,
            rgb,
            points: silhouette(cell_box.size, &cell_box.pose, axes),
        });
    }
    outlines
}

/// The silhouette of a cuboid of edge lengths `size` centred at `pose`, seen along the axis
/// that is not in `axes`.
fn silhouette(size: [f64; 3], pose: &Pose, axes: [usize; 2]) -> Vec<[f64; 2]> {
    let half = size.map(|s| s / 2.0);
    let mut points = Vec::with_capacity(8);
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                let corner = pose * Point3::new(sx * half[0], sy * half[1], sz * half[2]);
                points.push([to_nanometre(corner[axes[0]]), to_nanometre(corner[axes[1]])]);
            }
        }
    }
    convex_hull(points)
}

/// `mm` rounded to a nanometre, so that the rounding of a rotation (cos 90° = 6e-17) neither
/// makes up corners nor reorders them.
fn to_nanometre(mm: f64) -> f64 {
    (mm * 1e6).round() / 1e6
}

/// Corners closer than this (mm) are one corner: projected edges seen end-on coincide up to
/// rounding.
const SAME_POINT: f64 = 1e-9;

/// The convex hull of `points`, counter-clockwise from the lowest-leftmost point, without
/// collinear points (Andrew's monotone chain).
fn convex_hull(mut points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    points.dedup_by(|a, b| (a[0] - b[0]).abs() < SAME_POINT && (a[1] - b[1]).abs() < SAME_POINT);
    if points.len() < 3 {
        return points;
    }
    // z of (a - o) × (b - o): positive when o → a → b turns counter-clockwise.
    let cross = |o: &[f64; 2], a: &[f64; 2], b: &[f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(points.len() + 1);
    for pass in [false, true] {
        let start = hull.len();
        let ordered: Box<dyn Iterator<Item = &[f64; 2]>> = if pass {
            Box::new(points.iter().rev())
        } else {
            Box::new(points.iter())
        };
        for p in ordered {
            while hull.len() >= start + 2
                && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= SAME_POINT
            {
                hull.pop();
            }
            hull.push(*p);
        }
        // The chain's last point is the next chain's first.
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::rpy;

    #[test]
    fn hull_of_a_square_with_inner_and_edge_points() {
        let hull = convex_hull(vec![
            [0.0, 0.0],
            [2.0, 2.0],
            [1.0, 1.0],
            [2.0, 0.0],
            [1.0, 0.0],
            [0.0, 2.0],
        ]);
        assert_eq!(hull, [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]);
    }

    #[test]
    fn collinear_points_give_their_ends() {
        let hull = convex_hull(vec![[3.0, 5.0], [1.0, 5.0], [2.0, 5.0], [1.0, 5.0]]);
        assert_eq!(hull, [[1.0, 5.0], [3.0, 5.0]]);
    }

    /// Corners are rounded to a nanometre: equal within half of one.
    fn assert_points(actual: &[[f64; 2]], expected: &[[f64; 2]]) {
        assert_eq!(actual.len(), expected.len(), "{actual:?}");
        for (a, e) in actual.iter().zip(expected) {
            assert!(
                (a[0] - e[0]).abs() <= 5e-7 && (a[1] - e[1]).abs() <= 5e-7,
                "{actual:?} != {expected:?}"
            );
        }
    }

    #[test]
    fn a_box_turned_about_z_shows_a_turned_rectangle_from_the_top() {
        // 40 x 20 x 10 at (100, 50, 5) turned 90° about z: its x edge lies along the world y,
        // so from the top it spans x 90..110, y 30..70; from the side (XZ) x 90..110, z 0..10.
        let pose = rpy(100.0, 50.0, 5.0, 0.0, 0.0, 90.0);
        let top = silhouette([40.0, 20.0, 10.0], &pose, [0, 1]);
        assert_points(
            &top,
            &[[90.0, 30.0], [110.0, 30.0], [110.0, 70.0], [90.0, 70.0]],
        );
        let side = silhouette([40.0, 20.0, 10.0], &pose, [0, 2]);
        assert_points(
            &side,
            &[[90.0, 0.0], [110.0, 0.0], [110.0, 10.0], [90.0, 10.0]],
        );
    }

    #[test]
    fn a_cube_turned_45_degrees_shows_a_diamond_and_a_wider_side() {
        // A 20 mm cube at the origin turned 45° about z: corners at 10·√2 along x and y from
        // the top; from the side its width is the diagonal, 20·√2.
        let d = 10.0 * 2f64.sqrt();
        let pose = rpy(0.0, 0.0, 0.0, 0.0, 0.0, 45.0);
        let top = silhouette([20.0; 3], &pose, [0, 1]);
        assert_points(&top, &[[-d, 0.0], [0.0, -d], [d, 0.0], [0.0, d]]);
        let side = silhouette([20.0; 3], &pose, [0, 2]);
        assert_points(&side, &[[-d, -10.0], [d, -10.0], [d, 10.0], [-d, 10.0]]);
    }
}
