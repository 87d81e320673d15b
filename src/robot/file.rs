//! Robot files (spec section 5): TOML text → [`Robot`], with every error located at its TOML
//! span.
//!
//! The document is parsed into toml's span-preserving tree (`DeTable`) and walked by hand rather
//! than through serde, so that every check — unknown keys, types, array lengths, semantic rules
//! such as min ≤ max — can point at the exact key or value it is about.

use std::ops::Range;

use std::sync::Arc;

use miette::{NamedSource, SourceSpan};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use super::error::{RobotFileError, RobotSource};
use super::ranges::{self, MAX_JOINTS};
use super::{DhConvention, Joint, JointKind, Robot, ServoParams};
use crate::bounds::Range as Bound;
use crate::geometry::{Pose, rpy};
use crate::suggest::nearest_key;

/// Maximum joint velocity of a revolute joint whose file omits `max_velocity`, deg/s.
pub const DEFAULT_REVOLUTE_MAX_VELOCITY: f64 = 180.0;
/// Maximum joint acceleration of a revolute joint whose file omits `max_acceleration`, deg/s².
pub const DEFAULT_REVOLUTE_MAX_ACCELERATION: f64 = 720.0;
/// Maximum joint velocity of a prismatic joint whose file omits `max_velocity`, mm/s.
pub const DEFAULT_PRISMATIC_MAX_VELOCITY: f64 = 500.0;
/// Maximum joint acceleration of a prismatic joint whose file omits `max_acceleration`, mm/s².
pub const DEFAULT_PRISMATIC_MAX_ACCELERATION: f64 = 2000.0;
/// Nominal tool speed (what `SPEED 100` means for straight-line motions) when the file omits
/// `max_tool_speed`, mm/s.
pub const DEFAULT_MAX_TOOL_SPEED: f64 = 500.0;

const TOP_KEYS: &[&str] = &[
    "name",
    "description",
    "dh",
    "base",
    "tool",
    "joints",
    "ready",
    "max_tool_speed",
];
const FRAME_KEYS: &[&str] = &["xyz", "rpy"];
const JOINT_KEYS: &[&str] = &[
    "type",
    "a",
    "alpha",
    "d",
    "theta",
    "limits",
    "max_velocity",
    "max_acceleration",
    "servo",
    "radius",
];
const SERVO_KEYS: &[&str] = &[
    "inertia",
    "damping",
    "kp",
    "ki",
    "kd",
    "gravity",
    "encoder_counts",
];

/// What a key means, as a help line.
fn meaning(key: &str) -> &'static str {
    match key {
        "name" => "`name` is the robot's name, a string",
        "description" => "`description` is a one-line description, a string",
        "dh" => "`dh` is the DH convention: \"standard\" or \"modified\"",
        "base" => "`base` is the robot base in the world: a table with `xyz` (mm) and `rpy` (deg)",
        "tool" => {
            "`tool` is the tool point relative to the last link frame: `xyz` (mm) and `rpy` (deg)"
        }
        "joints" => "`joints` is one [[joints]] table per joint, from the base outwards",
        "ready" => "`ready` is the READY pose: one joint value per joint (deg or mm)",
        "max_tool_speed" => {
            "`max_tool_speed` is the nominal tool speed of straight-line motions (SPEED 100), mm/s"
        }
        "xyz" => "`xyz` is a position [x, y, z] in mm",
        "rpy" => "`rpy` is an orientation [rx, ry, rz] in deg, R = Rz(rz)·Ry(ry)·Rx(rx)",
        "type" => "`type` is the joint type: \"revolute\" or \"prismatic\"",
        "a" => "`a` is the link length in mm: a_i (standard DH) or a_{i-1} (modified DH)",
        "alpha" => {
            "`alpha` is the link twist in deg: alpha_i (standard DH) or alpha_{i-1} (modified DH)"
        }
        "d" => "`d` is the link offset in mm; for a prismatic joint, added to the joint value",
        "theta" => {
            "`theta` is the joint angle in deg; for a revolute joint, added to the joint value"
        }
        "limits" => "`limits` is the joint range [min, max], deg (revolute) or mm (prismatic)",
        "max_velocity" => {
            "`max_velocity` is the maximum joint speed, deg/s (revolute) or mm/s (prismatic)"
        }
        "max_acceleration" => {
            "`max_acceleration` is the maximum joint acceleration, deg/s² or mm/s²"
        }
        "servo" => {
            "`servo` is the joint's servo: a table with `inertia`, `damping`, `kp`, `ki`, `kd`, `gravity`, `encoder_counts` (all optional)"
        }
        "inertia" => {
            "`inertia` is the effective inertia J at the joint, kg·m² (revolute) or kg (prismatic), above 0"
        }
        "damping" => {
            "`damping` is the effective viscous damping B at the joint, N·m·s/rad or N·s/m, 0 or more"
        }
        "kp" | "ki" | "kd" => {
            "`kp`, `ki`, `kd` are the PID gains (N·m/rad, N·m/(rad·s), N·m·s/rad; per metre for a prismatic joint): give all three, or none for the pole-placement defaults"
        }
        "gravity" => {
            "`gravity` is a constant disturbance torque on the joint, N·m (revolute) or N (prismatic)"
        }
        "encoder_counts" => {
            "`encoder_counts` is the encoder resolution: counts per joint revolution (revolute) or per mm (prismatic), a positive integer"
        }
        _ => "not a robot-file key",
    }
}

/// Parses a robot file. `file_name` names the file in diagnostics.
pub fn parse_robot(text: &str, file_name: &str) -> Result<Robot, RobotFileError> {
    let ctx = Ctx {
        text,
        file: Arc::from(file_name),
    };
    let root = DeTable::parse(text).map_err(|err| RobotFileError::Syntax {
        file: ctx.file.clone(),
        message: err.message().trim().to_owned(),
        src: ctx.src(),
        span: span(err.span().unwrap_or(0..0)),
    })?;
    ctx.robot(root.get_ref(), root.span())
}

struct Ctx<'a> {
    text: &'a str,
    file: Arc<str>,
}

type Value<'i> = Spanned<DeValue<'i>>;

fn span(range: Range<usize>) -> SourceSpan {
    (range.start, range.end - range.start).into()
}

/// `table`'s entry for `key`, with the key's own span.
fn entry<'t, 'i>(table: &'t DeTable<'i>, key: &str) -> Option<(Range<usize>, &'t Value<'i>)> {
    table
        .iter()
        .find(|(k, _)| k.get_ref().as_ref() == key)
        .map(|(k, v)| (k.span(), v))
}

impl Ctx<'_> {
    fn src(&self) -> RobotSource {
        Arc::new(NamedSource::new(&*self.file, self.text.to_owned()).with_language("toml"))
    }

    fn check_keys(
        &self,
        table: &DeTable<'_>,
        known: &[&str],
        where_: &str,
    ) -> Result<(), RobotFileError> {
        for (key, _) in table.iter() {
            let name = key.get_ref().as_ref();
            if known.contains(&name) {
                continue;
            }
            let list = known.join(", ");
            let help = match nearest_key(name, known) {
                Some(guess) => format!("did you mean `{guess}`? known keys here: {list}"),
                None => format!("known keys here: {list}"),
            };
            return Err(RobotFileError::UnknownKey {
                file: self.file.clone(),
                key: name.to_owned(),
                table: where_.to_owned(),
                src: self.src(),
                span: span(key.span()),
                help,
            });
        }
        Ok(())
    }

    fn missing(&self, field: &str, where_: &str, at: Range<usize>) -> RobotFileError {
        RobotFileError::MissingField {
            file: self.file.clone(),
            field: field.to_owned(),
            table: where_.to_owned(),
            src: self.src(),
            span: span(at),
            help: meaning(field),
        }
    }

    fn wrong_type(
        &self,
        key: &str,
        label: &str,
        expected: &'static str,
        value: &Value<'_>,
    ) -> RobotFileError {
        RobotFileError::WrongType {
            file: self.file.clone(),
            field: label.to_owned(),
            expected,
            found: a_type(value.get_ref()),
            src: self.src(),
            span: span(value.span()),
            help: meaning(key),
        }
    }

    fn invalid(&self, key: &str, label: &str, reason: String, at: Range<usize>) -> RobotFileError {
        RobotFileError::InvalidValue {
            file: self.file.clone(),
            field: label.to_owned(),
            reason,
            src: self.src(),
            span: span(at),
            help: meaning(key),
        }
    }

    fn string<'v>(
        &self,
        key: &str,
        label: &str,
        value: &'v Value<'_>,
    ) -> Result<&'v str, RobotFileError> {
        value
            .get_ref()
            .as_str()
            .ok_or_else(|| self.wrong_type(key, label, "a string", value))
    }

    fn number(&self, key: &str, label: &str, value: &Value<'_>) -> Result<f64, RobotFileError> {
        let parsed = match value.get_ref() {
            DeValue::Integer(i) => i64::from_str_radix(&i.as_str().replace('_', ""), i.radix())
                .map(|n| n as f64)
                .ok(),
            DeValue::Float(f) => f.as_str().replace('_', "").parse::<f64>().ok(),
            _ => return Err(self.wrong_type(key, label, "a number", value)),
        };
        match parsed {
            Some(n) if n.is_finite() => {
                self.within(key, label, n, ranges::of_key(key), value.span())?;
                Ok(n)
            }
            _ => Err(self.invalid(key, label, "not a finite number".to_owned(), value.span())),
        }
    }

    /// `n`, read from `key` at `at`, within `range` (no range: any finite number).
    fn within(
        &self,
        key: &str,
        label: &str,
        n: f64,
        range: Option<Bound>,
        at: Range<usize>,
    ) -> Result<(), RobotFileError> {
        match range {
            // A number of the wrong sign for a positive quantity is left to the caller's
            // clearer "must be positive" (`positive`, `non_negative`, `count`).
            Some(range) if !range.contains(n) && (n > 0.0 || range.min < 0.0) => {
                Err(RobotFileError::OutOfRange {
                    file: self.file.clone(),
                    field: label.to_owned(),
                    reason: range.refusal(n),
                    src: self.src(),
                    span: span(at),
                    help: meaning(key),
                })
            }
            _ => Ok(()),
        }
    }

    /// An array of exactly `len` numbers (`len = None`: any length).
    fn numbers(
        &self,
        key: &str,
        label: &str,
        value: &Value<'_>,
        len: Option<usize>,
    ) -> Result<Vec<f64>, RobotFileError> {
        let Some(array) = value.get_ref().as_array() else {
            let expected = match len {
                Some(2) => "an array of 2 numbers",
                Some(3) => "an array of 3 numbers",
                _ => "an array of numbers",
            };
            return Err(self.wrong_type(key, label, expected, value));
        };
        if let Some(n) = len
            && array.len() != n
        {
            return Err(RobotFileError::WrongLength {
                file: self.file.clone(),
                field: label.to_owned(),
                expected: n,
                found: array.len(),
                src: self.src(),
                span: span(value.span()),
                help: meaning(key),
            });
        }
        array
            .iter()
            .map(|element| self.number(key, label, element))
            .collect()
    }

    fn positive(&self, key: &str, label: &str, value: &Value<'_>) -> Result<f64, RobotFileError> {
        let n = self.number(key, label, value)?;
        if n > 0.0 {
            Ok(n)
        } else {
            Err(self.invalid(
                key,
                label,
                format!("must be positive, found {n}", n = crate::numtext::Num(n)),
                value.span(),
            ))
        }
    }

    fn robot(&self, root: &DeTable<'_>, root_span: Range<usize>) -> Result<Robot, RobotFileError> {
        self.check_keys(root, TOP_KEYS, "the top level")?;
        // Missing top-level keys point at the start of the document.
        let top = root_span.start..root_span.start;

        let name = match entry(root, "name") {
            Some((_, v)) => self.string("name", "`name`", v)?.to_owned(),
            None => return Err(self.missing("name", "the top level", top)),
        };
        let description = match entry(root, "description") {
            Some((_, v)) => self.string("description", "`description`", v)?.to_owned(),
            None => String::new(),
        };
        let dh = match entry(root, "dh") {
            Some((_, v)) => {
                let text = self.string("dh", "`dh`", v)?;
                match text.to_ascii_lowercase().as_str() {
                    "standard" => DhConvention::Standard,
                    "modified" => DhConvention::Modified,
                    _ => {
                        return Err(RobotFileError::UnknownDh {
                            file: self.file.clone(),
                            found: text.to_owned(),
                            src: self.src(),
                            span: span(v.span()),
                        });
                    }
                }
            }
            None => return Err(self.missing("dh", "the top level", top)),
        };
        let base = self.frame(root, "base")?;
        let tool = self.frame(root, "tool")?;
        let joints = self.joints(root, &root_span)?;

        let ready = match entry(root, "ready") {
            Some((_, v)) => {
                let values = self.numbers("ready", "`ready`", v, Some(joints.len()))?;
                for (i, (value, joint)) in values.iter().zip(&joints).enumerate() {
                    if !joint.within_limits(*value) {
                        return Err(self.invalid(
                            "ready",
                            "`ready`",
                            format!(
                                "joint {} value {value} is outside its limits [{}, {}]",
                                i + 1,
                                crate::numtext::Num(joint.limits[0]),
                                crate::numtext::Num(joint.limits[1]),
                                value = crate::numtext::Num(*value)
                            ),
                            v.span(),
                        ));
                    }
                }
                values
            }
            None => default_ready(&joints),
        };
        let max_tool_speed = match entry(root, "max_tool_speed") {
            Some((_, v)) => self.positive("max_tool_speed", "`max_tool_speed`", v)?,
            None => DEFAULT_MAX_TOOL_SPEED,
        };

        Ok(Robot {
            name,
            dh,
            base,
            tool,
            joints,
            description,
            ready,
            max_tool_speed,
        })
    }

    /// `[base]` or `[tool]`: `xyz` (mm) and `rpy` (deg), each optional, default zeros.
    fn frame(&self, root: &DeTable<'_>, key: &str) -> Result<Pose, RobotFileError> {
        let Some((_, value)) = entry(root, key) else {
            return Ok(Pose::identity());
        };
        let Some(table) = value.get_ref().as_table() else {
            return Err(self.wrong_type(key, &format!("`{key}`"), "a table", value));
        };
        let where_ = format!("[{key}]");
        self.check_keys(table, FRAME_KEYS, &where_)?;
        let mut parts = [[0.0; 3]; 2];
        for (slot, part) in parts.iter_mut().zip(FRAME_KEYS) {
            if let Some((_, v)) = entry(table, part) {
                let label = format!("`{part}` of [{key}]");
                let values = self.numbers(part, &label, v, Some(3))?;
                slot.copy_from_slice(&values);
            }
        }
        let [[x, y, z], [rx, ry, rz]] = parts;
        Ok(rpy(x, y, z, rx, ry, rz))
    }

    fn joints(
        &self,
        root: &DeTable<'_>,
        root_span: &Range<usize>,
    ) -> Result<Vec<Joint>, RobotFileError> {
        let no_joints = |at: Range<usize>| RobotFileError::NoJoints {
            file: self.file.clone(),
            src: self.src(),
            span: span(at),
        };
        let Some((_, value)) = entry(root, "joints") else {
            return Err(no_joints(root_span.start..root_span.start));
        };
        let Some(array) = value.get_ref().as_array() else {
            return Err(self.wrong_type(
                "joints",
                "`joints`",
                "an array of tables ([[joints]])",
                value,
            ));
        };
        if array.is_empty() {
            return Err(no_joints(value.span()));
        }
        if let Some(first_extra) = array.get(MAX_JOINTS) {
            return Err(RobotFileError::TooManyJoints {
                file: self.file.clone(),
                count: array.len(),
                max: MAX_JOINTS,
                src: self.src(),
                span: span(first_extra.span()),
            });
        }
        array
            .iter()
            .enumerate()
            .map(|(i, element)| self.joint(i + 1, element))
            .collect()
    }

    fn joint(&self, number: usize, value: &Value<'_>) -> Result<Joint, RobotFileError> {
        let where_ = format!("joint {number}");
        let Some(table) = value.get_ref().as_table() else {
            return Err(self.wrong_type(
                "joints",
                &format!("`joints` entry {number}"),
                "a table",
                value,
            ));
        };
        self.check_keys(table, JOINT_KEYS, &where_)?;
        let at = value.span();
        let label = |key: &str| format!("`{key}` of joint {number}");
        let required = |key: &str| {
            entry(table, key)
                .map(|(_, v)| v)
                .ok_or_else(|| self.missing(key, &where_, at.clone()))
        };

        let type_value = required("type")?;
        let type_text = self.string("type", &label("type"), type_value)?;
        let kind = match type_text.to_ascii_lowercase().as_str() {
            "revolute" => JointKind::Revolute,
            "prismatic" => JointKind::Prismatic,
            _ => {
                return Err(RobotFileError::UnknownJointType {
                    file: self.file.clone(),
                    joint: number,
                    found: type_text.to_owned(),
                    src: self.src(),
                    span: span(type_value.span()),
                });
            }
        };
        let a = self.number("a", &label("a"), required("a")?)?;
        let alpha = self.number("alpha", &label("alpha"), required("alpha")?)?;
        let d = self.number("d", &label("d"), required("d")?)?;
        let theta = self.number("theta", &label("theta"), required("theta")?)?;
        let limits_value = required("limits")?;
        let limits = self.numbers("limits", &label("limits"), limits_value, Some(2))?;
        if limits[0] > limits[1] {
            return Err(RobotFileError::LimitsReversed {
                file: self.file.clone(),
                joint: number,
                min: limits[0],
                max: limits[1],
                src: self.src(),
                span: span(limits_value.span()),
            });
        }
        let (default_velocity, default_acceleration) = match kind {
            JointKind::Revolute => (
                DEFAULT_REVOLUTE_MAX_VELOCITY,
                DEFAULT_REVOLUTE_MAX_ACCELERATION,
            ),
            JointKind::Prismatic => (
                DEFAULT_PRISMATIC_MAX_VELOCITY,
                DEFAULT_PRISMATIC_MAX_ACCELERATION,
            ),
        };
        // The revolute ranges are narrower than the ones checked as the numbers were read.
        let in_kind = |key: &str, n: f64, at: Range<usize>| {
            self.within(key, &label(key), n, ranges::for_joint(key, kind), at)
        };
        if let Some(elements) = limits_value.get_ref().as_array() {
            for (n, element) in limits.iter().zip(elements.iter()) {
                in_kind("limits", *n, element.span())?;
            }
        }
        let max_velocity = match entry(table, "max_velocity") {
            Some((_, v)) => {
                let n = self.positive("max_velocity", &label("max_velocity"), v)?;
                in_kind("max_velocity", n, v.span())?;
                n
            }
            None => default_velocity,
        };
        let max_acceleration = match entry(table, "max_acceleration") {
            Some((_, v)) => {
                let n = self.positive("max_acceleration", &label("max_acceleration"), v)?;
                in_kind("max_acceleration", n, v.span())?;
                n
            }
            None => default_acceleration,
        };
        let servo = match entry(table, "servo") {
            Some((_, v)) => Some(self.servo(number, kind, v)?),
            None => None,
        };
        let radius = match entry(table, "radius") {
            Some((_, v)) => self.non_negative("radius", &label("radius"), v)?,
            None => 0.0,
        };
        Ok(Joint {
            kind,
            a,
            alpha,
            d,
            theta,
            limits: [limits[0], limits[1]],
            max_velocity,
            max_acceleration,
            servo,
            radius,
        })
    }

    /// `[joints.servo]`: every key optional. Inertia and damping default to the nominal model;
    /// the gains are given all three together or not at all (then by pole placement from J
    /// and B); the loop they give must be stable.
    fn servo(
        &self,
        number: usize,
        kind: JointKind,
        value: &Value<'_>,
    ) -> Result<ServoParams, RobotFileError> {
        let Some(table) = value.get_ref().as_table() else {
            return Err(self.wrong_type(
                "servo",
                &format!("`servo` of joint {number}"),
                "a table",
                value,
            ));
        };
        self.check_keys(table, SERVO_KEYS, &format!("the servo of joint {number}"))?;
        let label = |key: &str| format!("`{key}` of the servo of joint {number}");
        let nominal = ServoParams::nominal(kind);
        let inertia = match entry(table, "inertia") {
            Some((_, v)) => self.positive("inertia", &label("inertia"), v)?,
            None => nominal.inertia,
        };
        let damping = match entry(table, "damping") {
            Some((_, v)) => self.non_negative("damping", &label("damping"), v)?,
            None => nominal.damping,
        };
        let mut params = ServoParams::pole_placement(inertia, damping);
        let gains: Vec<_> = ["kp", "ki", "kd"]
            .iter()
            .map(|key| entry(table, key))
            .collect();
        let given = gains.iter().filter(|g| g.is_some()).count();
        if given > 0 && given < 3 {
            // Point at the first gain given: the others are missing beside it.
            if let Some((key, (key_span, _))) = ["kp", "ki", "kd"]
                .iter()
                .zip(&gains)
                .find_map(|(key, g)| g.as_ref().map(|g| (*key, g)))
            {
                return Err(self.invalid(
                    key,
                    &label(key),
                    "give kp, ki and kd together, or none of them for the pole-placement defaults"
                        .to_owned(),
                    key_span.clone(),
                ));
            }
        }
        if let [Some((_, kp)), Some((_, ki)), Some((_, kd))] = gains.as_slice() {
            params.kp = self.positive("kp", &label("kp"), kp)?;
            params.ki = self.non_negative("ki", &label("ki"), ki)?;
            params.kd = self.non_negative("kd", &label("kd"), kd)?;
            if !params.is_stable() {
                return Err(self.invalid(
                    "kp",
                    &format!("gains of the servo of joint {number}"),
                    format!(
                        "the loop is unstable: (B + kd)·kp = {} must exceed J·ki = {} (Routh–Hurwitz)",
                        crate::numtext::Num((damping + params.kd) * params.kp),
                        crate::numtext::Num(inertia * params.ki)),
                    value.span(),
                ));
            }
        }
        if let Some((_, v)) = entry(table, "gravity") {
            params.gravity = self.number("gravity", &label("gravity"), v)?;
        }
        if let Some((_, v)) = entry(table, "encoder_counts") {
            params.encoder_counts =
                Some(self.count("encoder_counts", &label("encoder_counts"), v)?);
        }
        Ok(params)
    }

    fn non_negative(
        &self,
        key: &str,
        label: &str,
        value: &Value<'_>,
    ) -> Result<f64, RobotFileError> {
        let n = self.number(key, label, value)?;
        if n >= 0.0 {
            Ok(n)
        } else {
            Err(self.invalid(
                key,
                label,
                format!("must be 0 or more, found {n}", n = crate::numtext::Num(n)),
                value.span(),
            ))
        }
    }

    /// A positive whole number.
    fn count(&self, key: &str, label: &str, value: &Value<'_>) -> Result<u64, RobotFileError> {
        let DeValue::Integer(_) = value.get_ref() else {
            return Err(self.wrong_type(key, label, "an integer", value));
        };
        let n = self.number(key, label, value)?;
        if n >= 1.0 {
            Ok(n as u64)
        } else {
            Err(self.invalid(
                key,
                label,
                format!(
                    "must be a positive integer, found {n}",
                    n = crate::numtext::Num(n)
                ),
                value.span(),
            ))
        }
    }
}

/// A TOML type with its article, for messages.
fn a_type(value: &DeValue<'_>) -> &'static str {
    match value {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a datetime",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

/// The READY pose of a robot file without `ready`: each joint's zero clamped into its limits,
/// so a joint whose zero is legal stays at the zero of its DH row (the pose the table is drawn
/// in) and one whose range excludes zero (a prismatic boom in [304.8, 1270] mm, a Panda's
/// elbow in [-176, -4] deg) waits at the end of its range nearest zero.
pub fn default_ready(joints: &[Joint]) -> Vec<f64> {
    joints
        .iter()
        .map(|joint| 0.0_f64.clamp(joint.limits[0], joint.limits[1]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_key_suggestion() {
        assert_eq!(nearest_key("alfa", JOINT_KEYS), Some("alpha"));
        assert_eq!(nearest_key("max_speed", JOINT_KEYS), None);
        assert_eq!(nearest_key("Limits", JOINT_KEYS), Some("limits"));
    }
}
