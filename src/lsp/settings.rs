//! Workspace settings: the robot, the cell and whether to dry-run, from the client's
//! `initializationOptions` and `workspace/didChangeConfiguration` (either the settings
//! themselves or wrapped in an `rpl` object, as VS Code sends its `rpl.*` section).

use std::path::Path;

use serde::Deserialize;

use crate::robot::{DEFAULT_ROBOT, Robot, load_robot};

/// The settings.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "camelCase", default)]
pub struct Settings {
    /// A built-in robot's name or a robot file (relative paths from the first workspace
    /// folder), as `--robot`.
    pub robot: String,
    /// A built-in cell's name or a cell file, as `--cell`; a program's sibling
    /// `NAME.cell.toml` comes first, as on the command line.
    pub cell: Option<String>,
    /// Dry-run the module's first program when it is opened or saved.
    pub dry_run: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            robot: DEFAULT_ROBOT.to_string(),
            cell: None,
            dry_run: false,
        }
    }
}

impl Settings {
    /// Settings from a JSON value: `{"robot": ...}` or `{"rpl": {"robot": ...}}`. Fields not
    /// given keep their defaults; a value that is not settings at all gives the defaults and
    /// the reason.
    pub fn from_json(value: &serde_json::Value) -> Result<Settings, String> {
        let inner = value.get("rpl").unwrap_or(value);
        if inner.is_null() {
            return Ok(Settings::default());
        }
        serde_json::from_value(inner.clone()).map_err(|err| format!("rpl settings: {err}"))
    }
}

/// A relative robot or cell path is taken from the workspace folder; names of built-ins and
/// absolute paths stay as they are.
pub fn resolve_path(value: &str, root: Option<&Path>) -> String {
    let path = Path::new(value);
    match root {
        Some(root) if path.is_relative() && value.contains(['/', '\\', '.']) => {
            root.join(path).display().to_string()
        }
        _ => value.to_string(),
    }
}

/// Loads the robot of the settings, with the loader's message when it fails.
pub fn load_settings_robot(settings: &Settings, root: Option<&Path>) -> Result<Robot, String> {
    let name = resolve_path(&settings.robot, root);
    load_robot(&name).map_err(|err| format!("robot `{}`: {err}", settings.robot))
}

/// The cell a program file runs in, by the command line's rule
/// ([`crate::cell::program_cell_choice`]: the file's sibling `NAME.cell.toml` when there is one,
/// else the setting, else the empty cell), as a name or path for `--cell`.
pub fn cell_for(file: Option<&Path>, settings: &Settings, root: Option<&Path>) -> String {
    let setting = settings
        .cell
        .as_deref()
        .map(|cell| resolve_path(cell, root));
    crate::cell::program_cell_choice(file, setting.as_deref()).spec()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn settings_come_plain_or_in_an_rpl_section_with_defaults() {
        let plain = Settings::from_json(&json!({"robot": "scara", "dryRun": true})).unwrap();
        assert_eq!(plain.robot, "scara");
        assert!(plain.dry_run);
        assert_eq!(plain.cell, None);
        let wrapped = Settings::from_json(&json!({"rpl": {"cell": "tower"}})).unwrap();
        assert_eq!(wrapped.robot, DEFAULT_ROBOT);
        assert_eq!(wrapped.cell.as_deref(), Some("tower"));
        assert_eq!(
            Settings::from_json(&serde_json::Value::Null).unwrap(),
            Settings::default()
        );
        assert!(Settings::from_json(&json!({"robot": 5})).is_err());
    }

    #[test]
    fn the_cell_is_the_sibling_then_the_setting_then_empty() {
        let dir = std::env::temp_dir().join(format!("rpl-lsp-cell-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let program = dir.join("pick.rpl");
        let settings = Settings {
            cell: Some("cells/mine.toml".into()),
            ..Settings::default()
        };
        assert_eq!(
            cell_for(Some(&program), &Settings::default(), None),
            "empty"
        );
        assert_eq!(
            cell_for(Some(&program), &settings, Some(&dir)),
            dir.join("cells/mine.toml").display().to_string()
        );
        std::fs::write(dir.join("pick.cell.toml"), "name = \"pick\"\n").unwrap();
        assert_eq!(
            cell_for(Some(&program), &settings, Some(&dir)),
            dir.join("pick.cell.toml").display().to_string()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
