//! The optional sidecar `NAME.test.toml` of a golden test: tolerances, the program to run, the
//! PROMPT answers, the control period and the robot.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use super::GoldenError;

/// Default tolerance of a numeric comparison (trace columns and event numbers), in the column's
/// unit (mm, degrees, seconds).
pub const DEFAULT_TOLERANCE: f64 = 1e-6;

/// The settings of one test, as written in `NAME.test.toml`. Every field is optional.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestConfig {
    /// Tolerance of every column without its own (default [`DEFAULT_TOLERANCE`]).
    pub tolerance: Option<f64>,
    /// Per-column tolerances, by trace header name (`j1`, `x`, `t`, `hand`, ...).
    #[serde(default)]
    pub tolerances: BTreeMap<String, f64>,
    /// Steps the run may take before it is stopped as runaway (`rpl::runtime::step_budget`);
    /// default `rpl test --max-steps`, else 50,000,000.
    pub max_steps: Option<u64>,
    /// The program of the module to run (default: the first in the file).
    pub program: Option<String>,
    /// Answers to the program's PROMPTs, in order.
    #[serde(default)]
    pub inputs: Vec<String>,
    /// Control period, seconds (default 0.004).
    pub dt: Option<f64>,
    /// A built-in robot's name or a robot file relative to the sidecar (a sibling
    /// `NAME.robot.toml` takes precedence).
    pub robot: Option<String>,
    /// A cell file relative to the sidecar (a sibling `NAME.cell.toml` takes precedence).
    pub cell: Option<String>,
}

impl TestConfig {
    /// Reads and checks a sidecar file.
    pub fn load(path: &Path) -> Result<TestConfig, GoldenError> {
        let text = crate::fsutil::read_text(path, "test sidecar", crate::fsutil::InputKind::Source)
            .map_err(|err| GoldenError::Read {
                path: path.display().to_string(),
                reason: match err {
                    crate::fsutil::FileError::Unreadable { reason, .. } => reason,
                    other => other.to_string(),
                },
            })?;
        let config: TestConfig = toml::from_str(&text).map_err(|err| GoldenError::Sidecar {
            path: path.display().to_string(),
            reason: err.message().to_string(),
        })?;
        config.validate(path)?;
        Ok(config)
    }

    fn validate(&self, path: &Path) -> Result<(), GoldenError> {
        let bad = |what: String| GoldenError::Sidecar {
            path: path.display().to_string(),
            reason: what,
        };
        let tolerances = self.tolerance.iter().map(|t| ("tolerance".to_string(), *t));
        let columns = self
            .tolerances
            .iter()
            .map(|(c, t)| (format!("tolerances.{c}"), *t));
        for (name, value) in tolerances.chain(columns) {
            if !(value.is_finite() && value >= 0.0) {
                return Err(bad(format!("{name} = {value} must be a number >= 0")));
            }
        }
        if self.max_steps == Some(0) {
            return Err(bad(
                "max_steps = 0: a run needs at least one step".to_string()
            ));
        }
        if let Some(dt) = self.dt
            && let Err(reason) = crate::trajectory::check_dt(dt)
        {
            return Err(bad(format!("dt: {reason}")));
        }
        Ok(())
    }

    /// The tolerance of a trace column.
    pub fn tolerance_of(&self, column: &str) -> f64 {
        self.tolerances
            .get(column)
            .copied()
            .or(self.tolerance)
            .unwrap_or(DEFAULT_TOLERANCE)
    }

    /// The tolerance of numbers in events (the general one).
    pub fn event_tolerance(&self) -> f64 {
        self.tolerance.unwrap_or(DEFAULT_TOLERANCE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_column_tolerance_overrides_the_general_one() {
        let config: TestConfig =
            toml::from_str("tolerance = 0.001\n[tolerances]\nj1 = 0.5\n").unwrap();
        assert_eq!(config.tolerance_of("j1"), 0.5);
        assert_eq!(config.tolerance_of("j2"), 0.001);
        assert_eq!(TestConfig::default().tolerance_of("x"), DEFAULT_TOLERANCE);
    }

    #[test]
    fn unknown_keys_and_negative_tolerances_are_refused() {
        assert!(toml::from_str::<TestConfig>("tolerence = 1").is_err());
        let config: TestConfig = toml::from_str("tolerance = -1").unwrap();
        assert!(config.validate(Path::new("x.test.toml")).is_err());
        let config: TestConfig = toml::from_str("dt = 0").unwrap();
        assert!(config.validate(Path::new("x.test.toml")).is_err());
    }
}
