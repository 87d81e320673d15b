//! Swept-volume geometry for the arm's links and the held part: a capsule (the points within
//! `radius` of a segment) against the cell's cuboids and the floor, and a cuboid against a
//! cuboid. The dry run of `rpl check` tests every link of the arm this way each control period;
//! the world (`world.rs`) keeps testing the gripper's contact points.
//!
//! Exact, and allocation-free:
//! - segment–cuboid distance: in the cuboid's frame the squared distance from a point of the
//!   segment p(t) = p₀ + t·d to the cuboid is a sum of per-axis terms, each 0 or a square of an
//!   affine function of t, with the regime of each axis changing only where p(t) crosses one of
//!   the cuboid's face planes. Between those (at most six) crossings the squared distance is a
//!   quadratic in t, minimised in closed form on each piece;
//! - a segment that enters the cuboid: how deep, the largest distance from a point of the
//!   segment to the cuboid's surface (a concave function of t, maximised by ternary search);
//! - cuboid–cuboid: the separating-axis test on the 15 axes (3 + 3 face normals, 9 edge
//!   cross products); the penetration is the smallest overlap over those axes.

use nalgebra::{Point3, Vector3};

use crate::cell::contact::Solid;

/// The points within `radius` of the segment from `a` to `b` (world frame, mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// One end of the axis.
    pub a: Point3<f64>,
    /// The other end.
    pub b: Point3<f64>,
    /// Radius, mm (≥ 0; 0 is the segment itself).
    pub radius: f64,
}

/// How a segment lies relative to a cuboid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentToSolid {
    /// Distance from the segment to the cuboid, mm (0 when they meet).
    pub distance: f64,
    /// The segment parameter t ∈ [0, 1] of a closest point (the deepest one when they meet).
    pub t: f64,
    /// When they meet: the largest distance from a point of the segment inside the cuboid to
    /// its surface, mm (0 when they only touch, or do not meet).
    pub inside: f64,
}

impl Capsule {
    /// A capsule from `a` to `b`.
    pub fn new(a: Point3<f64>, b: Point3<f64>, radius: f64) -> Self {
        Capsule { a, b, radius }
    }

    /// How far the capsule reaches into `solid`, mm, or `None` when it stays outside (or only
    /// touches it), with the segment parameter of the deepest point.
    pub fn penetration(&self, solid: &Solid) -> Option<(f64, f64)> {
        // The cheap far tests: the two bounding boxes (the table's slab is large, but a link
        // above it is apart in z), then the cuboid's bounding sphere.
        let (low, high) = solid.aabb();
        for k in 0..3 {
            if self.a[k].min(self.b[k]) - self.radius >= high[k]
                || self.a[k].max(self.b[k]) + self.radius <= low[k]
            {
                return None;
            }
        }
        let centre = Point3::from(solid.pose.translation.vector);
        let reach = solid.half.norm() + self.radius;
        if point_segment_distance_squared(&centre, &self.a, &self.b) > reach * reach {
            return None;
        }
        let s = segment_to_solid(solid, &self.a, &self.b);
        let depth = if s.distance > 0.0 {
            self.radius - s.distance
        } else {
            self.radius + s.inside
        };
        (depth > 0.0).then_some((depth, s.t))
    }

    /// How far the capsule reaches below the floor z = 0, mm, or `None` when it stays above.
    pub fn floor_penetration(&self) -> Option<f64> {
        let depth = self.radius - self.a.z.min(self.b.z);
        (depth > 0.0).then_some(depth)
    }

    /// The point of the axis at parameter `t`.
    pub fn at(&self, t: f64) -> Point3<f64> {
        self.a + (self.b - self.a) * t
    }
}

/// The squared distance from `p` to the segment `a`–`b`.
pub fn point_segment_distance_squared(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    let d = b - a;
    let length_squared = d.norm_squared();
    let t = if length_squared > 0.0 {
        ((p - a).dot(&d) / length_squared).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t - p).norm_squared()
}

/// The distance between the segment `a`–`b` and `solid` (see the module documentation).
pub fn segment_to_solid(solid: &Solid, a: &Point3<f64>, b: &Point3<f64>) -> SegmentToSolid {
    let p0 = solid.local(a).coords;
    let d = solid.local(b).coords - p0;
    let h = solid.half;
    // The parameters where p(t) crosses a face plane, with the ends: at most 8.
    let mut cuts = [0.0; 8];
    let mut n = 0;
    cuts[n] = 0.0;
    n += 1;
    for k in 0..3 {
        if d[k] != 0.0 {
            for plane in [-h[k], h[k]] {
                let t = (plane - p0[k]) / d[k];
                if t > 0.0 && t < 1.0 {
                    cuts[n] = t;
                    n += 1;
                }
            }
        }
    }
    cuts[n] = 1.0;
    n += 1;
    let cuts = &mut cuts[..n];
    cuts.sort_by(f64::total_cmp);
    let mut best = (f64::INFINITY, 0.0);
    let mut meets: Option<(f64, f64)> = None;
    for piece in cuts.windows(2) {
        let (t0, t1) = (piece[0], piece[1]);
        let mid = 0.5 * (t0 + t1);
        // f(t) = Σ (c_k + d_k·t)² over the axes outside the cuboid on this piece.
        let (mut qa, mut qb, mut qc) = (0.0, 0.0, 0.0);
        let mut outside = false;
        for k in 0..3 {
            let x = p0[k] + mid * d[k];
            let c = if x > h[k] {
                p0[k] - h[k]
            } else if x < -h[k] {
                p0[k] + h[k]
            } else {
                continue;
            };
            outside = true;
            qa += d[k] * d[k];
            qb += 2.0 * c * d[k];
            qc += c * c;
        }
        if !outside {
            meets = Some(match meets {
                Some((start, _)) => (start, t1),
                None => (t0, t1),
            });
            continue;
        }
        let t = if qa > 0.0 {
            (-qb / (2.0 * qa)).clamp(t0, t1)
        } else {
            t0
        };
        let f = (qa * t * t + qb * t + qc).max(0.0);
        if f < best.0 {
            best = (f, t);
        }
    }
    match meets {
        Some((t0, t1)) => {
            let inside_depth = |t: f64| -> f64 {
                (0..3)
                    .map(|k| h[k] - (p0[k] + t * d[k]).abs())
                    .fold(f64::INFINITY, f64::min)
            };
            // The depth is concave in t: ternary search.
            let (mut lo, mut hi) = (t0, t1);
            for _ in 0..60 {
                let m1 = lo + (hi - lo) / 3.0;
                let m2 = hi - (hi - lo) / 3.0;
                if inside_depth(m1) < inside_depth(m2) {
                    lo = m1;
                } else {
                    hi = m2;
                }
            }
            let t = 0.5 * (lo + hi);
            SegmentToSolid {
                distance: 0.0,
                t,
                inside: inside_depth(t).max(0.0),
            }
        }
        None => SegmentToSolid {
            distance: best.0.sqrt(),
            t: best.1,
            inside: 0.0,
        },
    }
}

/// How deep two cuboids overlap, mm (the smallest overlap over the separating axes), or `None`
/// when they are apart or only touch.
pub fn solids_overlap(a: &Solid, b: &Solid) -> Option<f64> {
    let ra = a.pose.rotation.to_rotation_matrix();
    let rb = b.pose.rotation.to_rotation_matrix();
    let axes_a: [Vector3<f64>; 3] = [0, 1, 2].map(|k| ra.matrix().column(k).into_owned());
    let axes_b: [Vector3<f64>; 3] = [0, 1, 2].map(|k| rb.matrix().column(k).into_owned());
    let between = b.pose.translation.vector - a.pose.translation.vector;
    let projected = |axes: &[Vector3<f64>; 3], half: &Vector3<f64>, l: &Vector3<f64>| -> f64 {
        (0..3).map(|k| half[k] * axes[k].dot(l).abs()).sum()
    };
    let mut smallest = f64::INFINITY;
    let mut test = |l: Vector3<f64>| -> bool {
        let norm = l.norm();
        if norm < 1e-9 {
            return true;
        }
        let l = l / norm;
        let overlap = projected(&axes_a, &a.half, &l) + projected(&axes_b, &b.half, &l)
            - between.dot(&l).abs();
        smallest = smallest.min(overlap);
        overlap > 0.0
    };
    for axis in axes_a.iter().chain(&axes_b) {
        if !test(*axis) {
            return None;
        }
    }
    for u in &axes_a {
        for v in &axes_b {
            if !test(u.cross(v)) {
                return None;
            }
        }
    }
    Some(smallest)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{pose_from, rot_z};

    /// A 100 × 60 × 40 mm cuboid centred at (500, 0, 100), turned `yaw` degrees.
    fn block(yaw: f64) -> Solid {
        Solid::new(
            "block",
            [100.0, 60.0, 40.0],
            pose_from(Vector3::new(500.0, 0.0, 100.0), rot_z(yaw)),
            10.0,
        )
    }

    fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
        Point3::new(x, y, z)
    }

    #[test]
    fn a_segment_above_a_face_is_at_its_height() {
        // Top face at z = 120: a horizontal segment at z = 150 across the whole block.
        let s = segment_to_solid(&block(0.0), &p(300.0, 0.0, 150.0), &p(700.0, 0.0, 150.0));
        assert!((s.distance - 30.0).abs() < 1e-12, "{s:?}");
        assert_eq!(s.inside, 0.0);
    }

    #[test]
    fn the_nearest_point_may_be_an_edge_and_the_segment_end() {
        // The segment ends at (650, 0, 170): 100 mm past the end face x = 550 and 50 mm
        // above the top z = 120; the nearest point of the block is the edge (550, ·, 120).
        let s = segment_to_solid(&block(0.0), &p(800.0, 0.0, 170.0), &p(650.0, 0.0, 170.0));
        let expected = (100.0f64 * 100.0 + 50.0 * 50.0).sqrt();
        assert!((s.distance - expected).abs() < 1e-9, "{s:?}");
        assert!((s.t - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_skew_segment_is_nearest_at_its_interior_point() {
        // Turned 90°, the block spans x 470..530, y -50..50. A segment in the plane z = 100
        // from (400, 200) to (600, 200) passes 150 mm beyond the face y = 50.
        let s = segment_to_solid(
            &block(90.0),
            &p(400.0, 200.0, 100.0),
            &p(600.0, 200.0, 100.0),
        );
        assert!((s.distance - 150.0).abs() < 1e-9, "{s:?}");
        assert!(s.t > 0.3 && s.t < 0.7);
        // A diagonal one: from (500, 200) to (700, 0), nearest the corner (530, 50), where
        // x + y is largest: its distance to the line x + y = 700 is |530 + 50 − 700|/√2 (the
        // foot (590, 110) lies on the segment).
        let s = segment_to_solid(&block(90.0), &p(500.0, 200.0, 100.0), &p(700.0, 0.0, 100.0));
        let expected = 120.0 / 2f64.sqrt();
        assert!((s.distance - expected).abs() < 1e-9, "{s:?}");
    }

    #[test]
    fn a_segment_through_the_block_is_inside_by_its_depth() {
        // Along the x axis through the centre: the deepest point is 20 mm from the top and
        // bottom faces (half height 20).
        let s = segment_to_solid(&block(0.0), &p(300.0, 0.0, 100.0), &p(700.0, 0.0, 100.0));
        assert_eq!(s.distance, 0.0);
        assert!((s.inside - 20.0).abs() < 1e-9, "{s:?}");
        // 5 mm below the top face: 5 deep.
        let s = segment_to_solid(&block(0.0), &p(300.0, 0.0, 115.0), &p(700.0, 0.0, 115.0));
        assert!((s.inside - 5.0).abs() < 1e-9, "{s:?}");
    }

    #[test]
    fn a_capsule_penetrates_by_its_radius_less_the_distance() {
        let capsule = Capsule::new(p(300.0, 0.0, 150.0), p(700.0, 0.0, 150.0), 40.0);
        let (depth, _) = capsule.penetration(&block(0.0)).unwrap();
        assert!((depth - 10.0).abs() < 1e-9);
        let thin = Capsule::new(p(300.0, 0.0, 150.0), p(700.0, 0.0, 150.0), 29.0);
        assert!(thin.penetration(&block(0.0)).is_none());
        let through = Capsule::new(p(300.0, 0.0, 115.0), p(700.0, 0.0, 115.0), 10.0);
        let (depth, _) = through.penetration(&block(0.0)).unwrap();
        assert!((depth - 15.0).abs() < 1e-9);
        // Far away: the bounding-sphere test.
        let far = Capsule::new(p(-300.0, 0.0, 150.0), p(-700.0, 0.0, 150.0), 40.0);
        assert!(far.penetration(&block(0.0)).is_none());
    }

    #[test]
    fn distances_agree_with_dense_sampling() {
        // Property: the closed form is the minimum over points of the segment (sampled densely)
        // of the point-to-cuboid distance, for segments in many directions.
        let solid = block(30.0);
        let point_distance = |q: &Point3<f64>| {
            let l = solid.local(q);
            (0..3)
                .map(|k| (l[k].abs() - solid.half[k]).max(0.0).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let mut rng = crate::rng::SplitMix64::new(7);
        for _ in 0..200 {
            let mut r = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 600.0 - 300.0;
            let a = p(500.0 + r(), r(), 100.0 + r());
            let b = p(500.0 + r(), r(), 100.0 + r());
            let exact = segment_to_solid(&solid, &a, &b).distance;
            let sampled = (0..=4000)
                .map(|i| point_distance(&(a + (b - a) * (i as f64 / 4000.0))))
                .fold(f64::INFINITY, f64::min);
            assert!(exact <= sampled + 1e-9, "{exact} > {sampled}");
            assert!(sampled - exact < 0.5, "{exact} vs {sampled}");
        }
    }

    #[test]
    fn the_floor_is_reached_by_the_lowest_end_less_the_radius() {
        let c = Capsule::new(p(0.0, 0.0, 30.0), p(100.0, 0.0, 10.0), 25.0);
        assert!((c.floor_penetration().unwrap() - 15.0).abs() < 1e-12);
        assert!(
            Capsule::new(p(0.0, 0.0, 30.0), p(0.0, 0.0, 60.0), 25.0)
                .floor_penetration()
                .is_none()
        );
    }

    #[test]
    fn cuboids_overlap_by_the_smallest_axis_overlap() {
        let a = block(0.0);
        // A 50 mm cube whose bottom is 10 mm below a's top (z 120): overlap 10 along z.
        let cube = |x: f64, z: f64, yaw: f64| {
            Solid::new(
                "cube",
                [50.0, 50.0, 50.0],
                pose_from(Vector3::new(x, 0.0, z), rot_z(yaw)),
                10.0,
            )
        };
        assert!((solids_overlap(&a, &cube(500.0, 135.0, 0.0)).unwrap() - 10.0).abs() < 1e-9);
        assert!(solids_overlap(&a, &cube(500.0, 146.0, 0.0)).is_none());
        // Beside the end face x = 550, turned 45°: its corner reaches x = 600 − 25√2 = 564.6,
        // 14.6 mm short of the face.
        assert!(solids_overlap(&a, &cube(600.0, 100.0, 45.0)).is_none());
        // At centre x = 580 the corner reaches 544.6: 5.4 mm into the end face.
        let depth = solids_overlap(&a, &cube(580.0, 100.0, 45.0)).unwrap();
        assert!(
            (depth - (550.0 - (580.0 - 25.0 * 2f64.sqrt()))).abs() < 1e-9,
            "{depth}"
        );
    }
}
