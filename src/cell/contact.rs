//! Contact geometry of the cell: oriented cuboids (boxes, obstacles, the table as a slab down to
//! the floor) and the floor plane z = 0. A point inside a solid penetrates it by its distance to
//! the nearest face, pushed out along that face's outward normal; a ray along the tool z finds
//! the nearest surface for the proximity sensor.
//!
//! Everything here is allocation-free and works on a handful of solids per control period.

use nalgebra::{Point3, Vector3};

use crate::geometry::Pose;

/// A cuboid in the world: its centre pose, half edge lengths and contact stiffness.
#[derive(Debug, Clone, PartialEq)]
pub struct Solid {
    /// The object's name (box, obstacle, `table`).
    pub name: String,
    /// World pose of the centre.
    pub pose: Pose,
    /// `pose⁻¹`, kept with the pose (a point test transforms into the solid's frame).
    inverse: Pose,
    /// Half edge lengths along the solid's own axes, mm.
    pub half: Vector3<f64>,
    /// Contact stiffness, N/mm.
    pub stiffness: f64,
    /// World axis-aligned bounding box, for the cheap far test.
    aabb_min: Vector3<f64>,
    aabb_max: Vector3<f64>,
}

/// How deep a point is inside a solid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Penetration {
    /// Distance to the nearest face, mm (> 0 inside).
    pub depth: f64,
    /// That face's outward normal in the world: the direction the solid pushes the point.
    pub normal: Vector3<f64>,
}

impl Solid {
    /// A cuboid of edge lengths `size` centred at `pose`.
    pub fn new(name: &str, size: [f64; 3], pose: Pose, stiffness: f64) -> Self {
        let mut solid = Solid {
            name: name.to_string(),
            pose,
            inverse: pose.inverse(),
            half: Vector3::new(size[0], size[1], size[2]) * 0.5,
            stiffness,
            aabb_min: Vector3::zeros(),
            aabb_max: Vector3::zeros(),
        };
        solid.set_pose(pose);
        solid
    }

    /// Moves the solid (a held or released box).
    pub fn set_pose(&mut self, pose: Pose) {
        self.pose = pose;
        self.inverse = pose.inverse();
        // Extent of a rotated cuboid along world axis k: Σ_i |R_ki|·half_i.
        let r = pose.rotation.to_rotation_matrix();
        let m = r.matrix().abs();
        let extent = m * self.half;
        let c = pose.translation.vector;
        self.aabb_min = c - extent;
        self.aabb_max = c + extent;
    }

    /// The world axis-aligned bounding box: (min, max) corners.
    pub fn aabb(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.aabb_min, self.aabb_max)
    }

    /// z of the highest point of the solid.
    pub fn top(&self) -> f64 {
        self.aabb_max.z
    }

    /// Distance from `p` to the world bounding box (0 inside it).
    pub fn aabb_distance(&self, p: &Vector3<f64>) -> f64 {
        self.aabb_distance_squared(p).sqrt()
    }

    /// The square of [`Solid::aabb_distance`] (no square root: the per-period far test).
    pub fn aabb_distance_squared(&self, p: &Vector3<f64>) -> f64 {
        let mut sum = 0.0;
        for k in 0..3 {
            let gap = (self.aabb_min[k] - p[k]).max(p[k] - self.aabb_max[k]);
            if gap > 0.0 {
                sum += gap * gap;
            }
        }
        sum
    }

    /// The point `p` in the solid's own frame (centre at the origin).
    pub fn local(&self, p: &Point3<f64>) -> Point3<f64> {
        self.inverse * p
    }

    /// How deep `p` is inside, or `None` outside (or on the surface).
    pub fn penetration(&self, p: &Point3<f64>) -> Option<Penetration> {
        let local = self.local(p);
        let mut depth = f64::INFINITY;
        let mut axis = 0;
        for k in 0..3 {
            let d = self.half[k] - local[k].abs();
            if d <= 0.0 {
                return None;
            }
            if d < depth {
                depth = d;
                axis = k;
            }
        }
        let mut n = Vector3::zeros();
        n[axis] = if local[axis] >= 0.0 { 1.0 } else { -1.0 };
        Some(Penetration {
            depth,
            normal: self.pose.rotation * n,
        })
    }

    /// Whether the vertical line through world (x, y) crosses the solid's top face.
    pub fn covers(&self, x: f64, y: f64) -> bool {
        let local = self.local(&Point3::new(x, y, self.pose.translation.z));
        local.x.abs() <= self.half.x && local.y.abs() <= self.half.y
    }

    /// Distance along the ray `origin + t·dir` (`dir` a unit vector) to the solid's surface:
    /// 0 when the origin is inside, `None` when the ray misses (slab method).
    pub fn ray(&self, origin: &Point3<f64>, dir: &Vector3<f64>) -> Option<f64> {
        let o = self.local(origin);
        let d = self.inverse.rotation * dir;
        let mut enter = f64::NEG_INFINITY;
        let mut exit = f64::INFINITY;
        for k in 0..3 {
            if d[k].abs() < 1e-12 {
                if o[k].abs() > self.half[k] {
                    return None;
                }
                continue;
            }
            let t1 = (-self.half[k] - o[k]) / d[k];
            let t2 = (self.half[k] - o[k]) / d[k];
            enter = enter.max(t1.min(t2));
            exit = exit.min(t1.max(t2));
        }
        (exit >= enter.max(0.0)).then_some(enter.max(0.0))
    }
}

/// Penetration of `p` into the floor (the half-space z < 0).
pub fn floor_penetration(p: &Point3<f64>) -> Option<Penetration> {
    (p.z < 0.0).then(|| Penetration {
        depth: -p.z,
        normal: Vector3::z(),
    })
}

/// Distance along a ray to the floor, if it points down toward it.
pub fn floor_ray(origin: &Point3<f64>, dir: &Vector3<f64>) -> Option<f64> {
    if origin.z <= 0.0 {
        return Some(0.0);
    }
    (dir.z < -1e-12).then(|| -origin.z / dir.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::trans;

    fn cube_at(x: f64, y: f64, z: f64, yaw: f64) -> Solid {
        Solid::new("A", [50.0, 50.0, 50.0], trans(x, y, z, yaw, 0.0, 0.0), 10.0)
    }

    #[test]
    fn a_point_below_the_top_penetrates_by_its_depth_pushed_up() {
        // A 50 mm cube centred at z = 225: top at 250. A point at z = 248.5 over the centre is
        // 1.5 mm in, nearest to the top face (the sides are 25 mm away).
        let a = cube_at(550.0, 150.0, 225.0, 0.0);
        let p = a.penetration(&Point3::new(550.0, 150.0, 248.5)).unwrap();
        assert!((p.depth - 1.5).abs() < 1e-12);
        assert!((p.normal - Vector3::z()).norm() < 1e-12);
        assert!(a.penetration(&Point3::new(550.0, 150.0, 250.5)).is_none());
        // Beside the cube (y = 176 > 150 + 25): outside.
        assert!(a.penetration(&Point3::new(550.0, 176.0, 240.0)).is_none());
    }

    #[test]
    fn a_side_entry_is_pushed_out_sideways() {
        // 2 mm into the +x face at mid height: depth 2, normal +x.
        let a = cube_at(0.0, 0.0, 25.0, 0.0);
        let p = a.penetration(&Point3::new(23.0, 0.0, 25.0)).unwrap();
        assert!((p.depth - 2.0).abs() < 1e-12);
        assert!((p.normal - Vector3::x()).norm() < 1e-12);
    }

    #[test]
    fn a_yawed_box_has_a_wider_bounding_box_and_rotated_faces() {
        // Yawed 45°: the world extent along x is 2 · 25·(cos 45° + sin 45°) = 70.71 mm.
        let a = cube_at(0.0, 0.0, 25.0, 45.0);
        let half = 25.0 * std::f64::consts::SQRT_2;
        assert!((a.aabb_distance(&Vector3::new(half + 3.0, 0.0, 25.0)) - 3.0).abs() < 1e-9);
        // (30, 0) is outside the axis-aligned cube but inside the rotated one: its local x is
        // 30·cos 45° = 21.2 < 25.
        assert!(a.covers(30.0, 0.0));
        assert!(!cube_at(0.0, 0.0, 25.0, 0.0).covers(30.0, 0.0));
    }

    #[test]
    fn rays_hit_the_nearest_face_and_start_inside_at_zero() {
        let a = cube_at(0.0, 0.0, 25.0, 0.0);
        let down = -Vector3::z();
        // From z = 100 straight down: the top at z = 50, 50 mm away.
        assert!((a.ray(&Point3::new(0.0, 0.0, 100.0), &down).unwrap() - 50.0).abs() < 1e-12);
        // Beside it: a miss; from inside: 0; pointing away: a miss.
        assert!(a.ray(&Point3::new(40.0, 0.0, 100.0), &down).is_none());
        assert_eq!(a.ray(&Point3::new(0.0, 0.0, 10.0), &down), Some(0.0));
        assert!(
            a.ray(&Point3::new(0.0, 0.0, 100.0), &Vector3::z())
                .is_none()
        );
        // The floor from z = 30 along a ray 60° from the vertical: 30 / cos 60° = 60 mm.
        let slanted = Vector3::new(60f64.to_radians().sin(), 0.0, -60f64.to_radians().cos());
        assert!((floor_ray(&Point3::new(0.0, 0.0, 30.0), &slanted).unwrap() - 60.0).abs() < 1e-9);
    }
}
