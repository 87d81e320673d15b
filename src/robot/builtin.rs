//! The built-in robots, each a robot file under `robots/` embedded in the binary, and
//! [`load_robot`], which resolves a `--robot` argument (a built-in name or a file path).

use std::path::Path;

use super::Robot;
use super::error::RobotFileError;
use super::file::parse_robot;

/// The robot used when none is given.
pub const DEFAULT_ROBOT: &str = "puma560";

/// Built-in robot names and their embedded files, in listing order.
const BUILTINS: &[(&str, &str)] = &[
    ("puma560", include_str!("../../robots/puma560.toml")),
    ("stanford", include_str!("../../robots/stanford.toml")),
    ("scara", include_str!("../../robots/scara.toml")),
    ("planar3", include_str!("../../robots/planar3.toml")),
    ("cylindrical", include_str!("../../robots/cylindrical.toml")),
    ("anthro5", include_str!("../../robots/anthro5.toml")),
    ("ur5", include_str!("../../robots/ur5.toml")),
    ("viper_s850", include_str!("../../robots/viper_s850.toml")),
    ("cobra_s600", include_str!("../../robots/cobra_s600.toml")),
];

const NAMES: &[&str] = &[
    "puma560",
    "stanford",
    "scara",
    "planar3",
    "cylindrical",
    "anthro5",
    "ur5",
    "viper_s850",
    "cobra_s600",
];

/// Names of the built-in robots, in listing order.
pub fn builtin_names() -> &'static [&'static str] {
    NAMES
}

/// The embedded robot file of a built-in robot (name case-insensitive).
pub fn builtin_source(name: &str) -> Option<&'static str> {
    BUILTINS
        .iter()
        .find(|(builtin, _)| builtin.eq_ignore_ascii_case(name))
        .map(|(_, text)| *text)
}

/// A built-in robot by name (case-insensitive).
pub fn builtin_robot(name: &str) -> Option<Robot> {
    let text = builtin_source(name)?;
    let file = format!("robots/{}.toml", name.to_ascii_lowercase());
    // The built-in files are checked by the test suite; a parse failure here is a build defect,
    // reported as "not a built-in" rather than a panic.
    parse_robot(text, &file).ok()
}

fn builtins_help() -> String {
    format!(
        "give a built-in robot ({}) or the path of a robot file (spec section 5)",
        NAMES.join(", ")
    )
}

/// Resolves a `--robot` argument: a built-in robot's name, else the path of a robot file.
pub fn load_robot(name_or_path: &str) -> Result<Robot, RobotFileError> {
    if let Some(text) = builtin_source(name_or_path) {
        let file = format!("robots/{}.toml", name_or_path.to_ascii_lowercase());
        return parse_robot(text, &file);
    }
    let path = Path::new(name_or_path);
    let looks_like_path = name_or_path.contains(['/', '\\', '.']);
    if !path.exists() && !looks_like_path {
        return Err(RobotFileError::UnknownRobot {
            name: name_or_path.to_owned(),
            help: builtins_help(),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|err| RobotFileError::Unreadable {
        path: name_or_path.to_owned(),
        reason: err.to_string(),
        help: builtins_help(),
    })?;
    parse_robot(&text, name_or_path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_match_embedded_files() {
        let embedded: Vec<&str> = BUILTINS.iter().map(|(name, _)| *name).collect();
        assert_eq!(embedded, NAMES);
    }

    #[test]
    fn every_builtin_parses() {
        for name in builtin_names() {
            let text = builtin_source(name).unwrap();
            if let Err(err) = parse_robot(text, name) {
                panic!("{}", crate::diagnostic::render_plain(&err));
            }
        }
    }

    #[test]
    fn names_are_case_insensitive() {
        assert_eq!(builtin_robot("PUMA560").unwrap().name, "puma560");
        assert!(builtin_robot("nonesuch").is_none());
    }
}
