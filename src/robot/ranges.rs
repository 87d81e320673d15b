//! The documented range of every number of a robot file (README, "Robot and cell file ranges"),
//! and the cap on the joint count.
//!
//! The ranges hold every real arm with a wide margin: links to 100 m, joint ranges to ten turns,
//! joint speeds to 10,000 deg/s. Within them the kinematics cannot overflow: a chain of
//! [`MAX_JOINTS`] links of 100 m reaches 6.4 km at most, and every product the planner and the
//! servo form stays far from 1.8e308.

use crate::bounds::Range;

use super::JointKind;

/// The most joints a robot file may have. V+ drives a robot's joints from servo boards of 8 or
/// 9 channels, a few boards per controller: a few tens of axes. 32 covers a 6-axis arm on a
/// track with positioners; the numerical inverse kinematics of such a chain stays fast.
pub const MAX_JOINTS: usize = 32;

/// Lengths: `a`, `d`, `[base]` / `[tool]` `xyz`, prismatic joint limits, mm.
pub const LENGTH: Range = Range::new(-100_000.0, 100_000.0, "mm");
/// Angles: `alpha`, `theta`, `[base]` / `[tool]` `rpy`, deg.
pub const ANGLE: Range = Range::new(-360.0, 360.0, "deg");
/// A revolute joint's `limits`, deg (ten turns either way).
pub const REVOLUTE_LIMIT: Range = Range::new(-3600.0, 3600.0, "deg");
/// A revolute joint's `max_velocity`, deg/s.
pub const REVOLUTE_VELOCITY: Range = Range::new(0.001, 10_000.0, "deg/s");
/// A prismatic joint's `max_velocity`, mm/s.
pub const PRISMATIC_VELOCITY: Range = Range::new(0.001, 100_000.0, "mm/s");
/// A revolute joint's `max_acceleration`, deg/s².
pub const REVOLUTE_ACCELERATION: Range = Range::new(0.001, 1e6, "deg/s²");
/// A prismatic joint's `max_acceleration`, mm/s².
pub const PRISMATIC_ACCELERATION: Range = Range::new(0.001, 1e7, "mm/s²");
/// `max_tool_speed`, mm/s.
pub const TOOL_SPEED: Range = Range::new(0.001, 100_000.0, "mm/s");
/// A servo's `inertia` J, kg·m² (revolute) or kg (prismatic).
pub const INERTIA: Range = Range::new(1e-9, 1e6, "kg·m² or kg");
/// A servo's `damping` B, N·m·s/rad or N·s/m.
pub const DAMPING: Range = Range::new(0.0, 1e9, "N·m·s/rad or N·s/m");
/// A servo's `kp`, `ki`, `kd` (SI, per radian or per metre).
pub const GAIN: Range = Range::new(0.0, 1e12, "(SI units)");
/// A servo's `gravity` disturbance, N·m or N.
pub const GRAVITY: Range = Range::new(-1e9, 1e9, "N·m or N");
/// A servo's `encoder_counts` per revolution or per mm.
pub const ENCODER_COUNTS: Range = Range::new(1.0, 1e12, "counts");

/// The range a key's numbers are checked against as they are read: for keys whose range
/// depends on the joint type, the wider one (the revolute range is checked once the type is
/// known, [`for_joint`]). `None` for keys checked otherwise (`ready`: within the limits).
pub fn of_key(key: &str) -> Option<Range> {
    Some(match key {
        "a" | "d" | "xyz" => LENGTH,
        "alpha" | "theta" | "rpy" => ANGLE,
        "limits" => LENGTH,
        "max_velocity" => PRISMATIC_VELOCITY,
        "max_acceleration" => PRISMATIC_ACCELERATION,
        "max_tool_speed" => TOOL_SPEED,
        "inertia" => INERTIA,
        "damping" => DAMPING,
        "kp" | "ki" | "kd" => GAIN,
        "gravity" => GRAVITY,
        "encoder_counts" => ENCODER_COUNTS,
        _ => return None,
    })
}

/// The range of a joint key for a joint of `kind` (the narrower revolute ranges of `limits`,
/// `max_velocity` and `max_acceleration`).
pub fn for_joint(key: &str, kind: JointKind) -> Option<Range> {
    match (key, kind) {
        ("limits", JointKind::Revolute) => Some(REVOLUTE_LIMIT),
        ("max_velocity", JointKind::Revolute) => Some(REVOLUTE_VELOCITY),
        ("max_acceleration", JointKind::Revolute) => Some(REVOLUTE_ACCELERATION),
        _ => of_key(key),
    }
}

/// `range` widened a millionfold, the bounds within which the planner still cannot overflow
/// (`Robot::check_plannable`): a bound away from zero moves a millionfold towards it, any
/// other a millionfold away (lengths to ±10¹¹ mm, joint speeds from 10⁻⁹ deg/s).
pub fn widened(range: Range) -> Range {
    let widen = |bound: f64, toward_zero: bool| {
        if toward_zero {
            bound * 1e-6
        } else {
            bound * 1e6
        }
    };
    Range {
        min: widen(range.min, range.min > 0.0),
        max: widen(range.max, range.max < 0.0),
        unit: range.unit,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widened_ranges_move_each_bound_a_millionfold_outwards() {
        assert_eq!(
            (widened(LENGTH).min, widened(LENGTH).max),
            (-100_000.0 * 1e6, 100_000.0 * 1e6)
        );
        let speed = widened(REVOLUTE_VELOCITY);
        assert_eq!((speed.min, speed.max), (0.001 * 1e-6, 10_000.0 * 1e6));
        assert_eq!((widened(DAMPING).min, widened(DAMPING).max), (0.0, 1e15));
    }
}
