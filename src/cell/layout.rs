//! The geometry of a cell's solids as the loader checks it: every box and obstacle stands
//! upright (one of its edges vertical, any turn about the vertical), so each is a vertical prism
//! over a rectangle: a z interval and a footprint. Overlaps are found with the separating-axis
//! test on the footprints (four candidate axes) plus the z intervals.

use nalgebra::{Vector2, Vector3};

use crate::geometry::Pose;

/// Lengths within this (mm) count as equal: a box resting on another touches it, it does not
/// overlap it; a box 1 µm above the table rests on it.
pub const CONTACT_TOLERANCE: f64 = 1e-3;

/// How close (in cosine) an edge must be to the vertical to count as vertical.
const VERTICAL_COSINE: f64 = 1.0 - 1e-9;

/// A cuboid standing upright: a rectangle in x-y swept over a z interval.
#[derive(Debug, Clone, PartialEq)]
pub struct Upright {
    /// z of the bottom face, mm.
    pub bottom: f64,
    /// z of the top face, mm.
    pub top: f64,
    /// Footprint centre in x-y, mm.
    pub centre: Vector2<f64>,
    /// The footprint's two edge directions (unit vectors in x-y, perpendicular).
    pub axes: [Vector2<f64>; 2],
    /// Half the footprint's edge lengths along `axes`, mm.
    pub half: [f64; 2],
}

impl Upright {
    /// A cuboid of edge lengths `size` (along its own x, y, z) centred at `pose`; `None` when
    /// no edge of it is vertical.
    pub fn of(size: [f64; 3], pose: &Pose) -> Option<Upright> {
        let rotation = pose.rotation.to_rotation_matrix();
        let columns: Vec<Vector3<f64>> = (0..3)
            .map(|k| rotation.matrix().column(k).into_owned())
            .collect();
        let vertical = (0..3).find(|&k| columns[k].z.abs() >= VERTICAL_COSINE)?;
        let across: Vec<usize> = (0..3).filter(|&k| k != vertical).collect();
        let centre = pose.translation.vector;
        let half_height = size[vertical] / 2.0;
        let flat = |k: usize| Vector2::new(columns[k].x, columns[k].y).normalize();
        Some(Upright {
            bottom: centre.z - half_height,
            top: centre.z + half_height,
            centre: Vector2::new(centre.x, centre.y),
            axes: [flat(across[0]), flat(across[1])],
            half: [size[across[0]] / 2.0, size[across[1]] / 2.0],
        })
    }

    /// The table top's footprint as an infinitely thin slab at `height` (its extent below does
    /// not matter to the checks, which compare the top).
    pub fn table(height: f64, centre: [f64; 2], size: [f64; 2]) -> Upright {
        Upright {
            bottom: height,
            top: height,
            centre: Vector2::new(centre[0], centre[1]),
            axes: [Vector2::x(), Vector2::y()],
            half: [size[0] / 2.0, size[1] / 2.0],
        }
    }

    /// Half the width of the footprint's shadow on the unit direction `axis`.
    fn radius_along(&self, axis: &Vector2<f64>) -> f64 {
        self.half[0] * self.axes[0].dot(axis).abs() + self.half[1] * self.axes[1].dot(axis).abs()
    }

    /// How far the two footprints overlap along their least-overlapping axis, mm (≤ 0: they
    /// are apart or only touch along an edge).
    pub fn footprint_overlap(&self, other: &Upright) -> f64 {
        let offset = other.centre - self.centre;
        self.axes
            .iter()
            .chain(other.axes.iter())
            .map(|axis| self.radius_along(axis) + other.radius_along(axis) - offset.dot(axis).abs())
            .fold(f64::INFINITY, f64::min)
    }

    /// How deep the two solids interpenetrate, mm: the smallest overlap along z and the
    /// footprint axes (≤ 0: apart or touching).
    pub fn penetration(&self, other: &Upright) -> f64 {
        let vertical = self.top.min(other.top) - self.bottom.max(other.bottom);
        vertical.min(self.footprint_overlap(other))
    }
}

/// Rounds a length for a message to 0.001 mm, without a `-0`.
pub fn round_mm(x: f64) -> f64 {
    let rounded = (x * 1000.0).round() / 1000.0;
    if rounded == 0.0 { 0.0 } else { rounded }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::rpy;

    #[test]
    fn an_unturned_cube_spans_its_size() {
        let cube = Upright::of([50.0, 60.0, 70.0], &rpy(10.0, 20.0, 35.0, 0.0, 0.0, 0.0)).unwrap();
        assert!((cube.bottom - 0.0).abs() < 1e-12);
        assert!((cube.top - 70.0).abs() < 1e-12);
        assert_eq!(cube.half, [25.0, 30.0]);
    }

    #[test]
    fn a_box_on_its_side_stands_on_its_y_edge() {
        // rx = 90: the box's y axis maps to the world z, so its y edge (60) is its height.
        let lying = Upright::of([50.0, 60.0, 70.0], &rpy(0.0, 0.0, 30.0, 90.0, 0.0, 0.0)).unwrap();
        assert!((lying.top - lying.bottom - 60.0).abs() < 1e-9);
        assert!(Upright::of([50.0, 60.0, 70.0], &rpy(0.0, 0.0, 0.0, 30.0, 0.0, 0.0)).is_none());
    }

    #[test]
    fn stacked_cubes_touch_without_overlap() {
        let a = Upright::of([50.0; 3], &rpy(550.0, 150.0, 225.0, 0.0, 0.0, 0.0)).unwrap();
        let b = Upright::of([50.0; 3], &rpy(550.0, 150.0, 275.0, 0.0, 0.0, 0.0)).unwrap();
        assert!(a.penetration(&b).abs() < 1e-9);
        assert!((a.footprint_overlap(&b) - 50.0).abs() < 1e-9);
    }

    #[test]
    fn a_turned_square_reaches_half_its_diagonal() {
        // A 50 mm square turned 45° reaches 25·√2 = 35.355 mm from its centre along x: beside an
        // unturned one 60 mm away (which reaches 25 mm) they overlap by 35.355 + 25 − 60.
        let turned = Upright::of([50.0; 3], &rpy(0.0, 0.0, 25.0, 0.0, 0.0, 45.0)).unwrap();
        let square = Upright::of([50.0; 3], &rpy(60.0, 0.0, 25.0, 0.0, 0.0, 0.0)).unwrap();
        let expected = 25.0 * 2f64.sqrt() + 25.0 - 60.0;
        assert!((turned.penetration(&square) - expected).abs() < 1e-9);
    }

    #[test]
    fn diagonal_neighbours_are_apart_on_a_turned_axis() {
        // Two squares turned 45°, centres 60 mm apart along x and 60 along y: along the x axis
        // their shadows overlap (2·35.355 > 60), but along the turned axis (1, 1)/√2 they are
        // 84.85 mm apart, more than 25 + 25, so they do not touch.
        let a = Upright::of([50.0; 3], &rpy(0.0, 0.0, 25.0, 0.0, 0.0, 45.0)).unwrap();
        let b = Upright::of([50.0; 3], &rpy(60.0, 60.0, 25.0, 0.0, 0.0, 45.0)).unwrap();
        let expected = 50.0 - 60.0 * 2f64.sqrt();
        assert!((a.footprint_overlap(&b) - expected).abs() < 1e-9);
    }
}
