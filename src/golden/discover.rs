//! Finding golden tests under paths. A test is a program `NAME.rpl` (or `NAME.v2`) with a sibling
//! golden trace `NAME.golden.csv` or sidecar `NAME.test.toml`; a program file named on the command
//! line is a test even without them (so `--bless` can create its golden files), and so is every
//! program of a directory when new tests are wanted ([`discover_new`], `rpl test DIR --bless`).

use std::path::{Path, PathBuf};

use super::GoldenError;

/// Extensions of program files.
const PROGRAM_EXTENSIONS: [&str; 2] = ["rpl", "v2"];

/// One golden test: a program and the paths of its companion files (which may not exist).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TestCase {
    /// The test's name: the program file's stem.
    pub name: String,
    /// The program file.
    pub program: PathBuf,
    /// `NAME.golden.csv`.
    pub golden_trace: PathBuf,
    /// `NAME.golden.jsonl`.
    pub golden_events: PathBuf,
    /// `NAME.test.toml`.
    pub sidecar: PathBuf,
    /// `NAME.robot.toml`.
    pub robot_file: PathBuf,
    /// `NAME.cell.toml`.
    pub cell_file: PathBuf,
}

impl TestCase {
    /// The test of a program file.
    pub fn for_program(program: &Path) -> TestCase {
        let name = program
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let sibling = |suffix: &str| program.with_file_name(format!("{name}.{suffix}"));
        TestCase {
            golden_trace: sibling("golden.csv"),
            golden_events: sibling("golden.jsonl"),
            sidecar: sibling("test.toml"),
            robot_file: sibling("robot.toml"),
            cell_file: sibling("cell.toml"),
            program: program.to_path_buf(),
            name,
        }
    }

    /// Whether the program has a golden trace or a sidecar next to it.
    pub fn is_declared(&self) -> bool {
        self.golden_trace.is_file() || self.sidecar.is_file()
    }
}

fn is_program(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| PROGRAM_EXTENSIONS.contains(&e))
}

/// The tests under `paths`, sorted by program path, without duplicates. A directory is searched
/// recursively (skipping hidden directories and `target`) for declared tests; a program file is
/// taken as it is. A path that does not exist, or a file that is not a program, is an error.
pub fn discover(paths: &[PathBuf]) -> Result<Vec<TestCase>, GoldenError> {
    discover_programs(paths, false)
}

/// As [`discover`], but a directory's programs without golden files or a sidecar are tests
/// too: the tests `rpl test DIR --bless` writes the first golden files of.
pub fn discover_new(paths: &[PathBuf]) -> Result<Vec<TestCase>, GoldenError> {
    discover_programs(paths, true)
}

fn discover_programs(paths: &[PathBuf], with_new: bool) -> Result<Vec<TestCase>, GoldenError> {
    let mut programs = Vec::new();
    for path in paths {
        if path.is_dir() {
            let mut found = Vec::new();
            walk(path, &mut found)?;
            programs.extend(
                found
                    .into_iter()
                    .filter(|p| with_new || TestCase::for_program(p).is_declared()),
            );
        } else if path.is_file() && is_program(path) {
            programs.push(path.clone());
        } else if path.is_file() {
            return Err(GoldenError::NotAProgram {
                path: path.display().to_string(),
            });
        } else {
            return Err(GoldenError::Read {
                path: path.display().to_string(),
                reason: "no such file or directory".to_string(),
            });
        }
    }
    // `rpl test` (the current directory) names tests `programs/x.rpl`, not `./programs/x.rpl`.
    let mut programs: Vec<PathBuf> = programs
        .into_iter()
        .map(|p| p.strip_prefix(".").map(Path::to_path_buf).unwrap_or(p))
        .collect();
    programs.sort();
    programs.dedup();
    Ok(programs.iter().map(|p| TestCase::for_program(p)).collect())
}

fn walk(dir: &Path, found: &mut Vec<PathBuf>) -> Result<(), GoldenError> {
    let entries = std::fs::read_dir(dir).map_err(|err| GoldenError::Read {
        path: dir.display().to_string(),
        reason: err.to_string(),
    })?;
    for entry in entries.flatten() {
        let path = entry.path();
        let hidden_or_build = path
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.starts_with('.') || n == "target");
        if path.is_dir() {
            if !hidden_or_build {
                walk(&path, found)?;
            }
        } else if is_program(&path) {
            found.push(path);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn companion_files_are_siblings_named_after_the_program() {
        let case = TestCase::for_program(Path::new("cell/pick.rpl"));
        assert_eq!(case.name, "pick");
        assert_eq!(case.golden_trace, Path::new("cell/pick.golden.csv"));
        assert_eq!(case.golden_events, Path::new("cell/pick.golden.jsonl"));
        assert_eq!(case.sidecar, Path::new("cell/pick.test.toml"));
        assert_eq!(case.robot_file, Path::new("cell/pick.robot.toml"));
        assert_eq!(case.cell_file, Path::new("cell/pick.cell.toml"));
    }
}
