//! Which cell a program runs in (spec section 5): its sibling `NAME.cell.toml` when there is
//! one, else the cell given with `--cell` (or a test sidecar's `cell`), else the built-in
//! `empty`. `rpl run`, `rpl repl`, `rpl test` and the front-ends that come later (the pendant,
//! the checker's dry run, the language server) all resolve a program's cell through
//! [`resolve_program_cell`] (or [`program_cell_choice`] when they only need to know which), so
//! the same program meets the same obstacles under every command.

use std::fmt;
use std::path::{Path, PathBuf};

use super::Cell;
use super::builtin::{DEFAULT_CELL, load_cell};
use super::error::CellFileError;

/// Where a program's cell comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CellChoice {
    /// The program's sibling cell file `NAME.cell.toml`. `ignored` is a `--cell` that was also
    /// given: the sibling is part of the program, so it wins (a front-end says so).
    Sibling {
        path: PathBuf,
        ignored: Option<String>,
    },
    /// `--cell` (or a test sidecar's `cell`): a built-in cell's name or a cell file.
    Given(String),
    /// Neither: the built-in [`DEFAULT_CELL`] (`empty`).
    Default,
}

impl CellChoice {
    /// What to hand to [`load_cell`]: a path or a built-in name.
    pub fn spec(&self) -> String {
        match self {
            CellChoice::Sibling { path, .. } => path.display().to_string(),
            CellChoice::Given(spec) => spec.clone(),
            CellChoice::Default => DEFAULT_CELL.to_string(),
        }
    }

    /// Loads the chosen cell.
    pub fn load(&self) -> Result<Cell, CellFileError> {
        load_cell(&self.spec())
    }

    /// A warning for the user when a `--cell` was given but the sibling file won.
    pub fn ignored_flag_note(&self) -> Option<String> {
        match self {
            CellChoice::Sibling {
                path,
                ignored: Some(flag),
            } => Some(format!(
                "--cell {flag} ignored: the program's own cell file {} is used (rename or move it to run in another cell)",
                path.display()
            )),
            _ => None,
        }
    }
}

/// Says where the cell came from: `programs/tower.cell.toml (the program's cell file)`,
/// `tower (--cell)`, `empty (the default)`.
impl fmt::Display for CellChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CellChoice::Sibling { path, .. } => {
                write!(f, "{} (the program's cell file)", path.display())
            }
            CellChoice::Given(spec) => write!(f, "{spec} (--cell)"),
            CellChoice::Default => write!(f, "{DEFAULT_CELL} (the default)"),
        }
    }
}

/// The sibling cell file of a program file: `dir/NAME.cell.toml` for `dir/NAME.rpl` (or
/// `NAME.v2`), whether or not it exists.
pub fn sibling_cell_file(program_path: &Path) -> PathBuf {
    let stem = program_path
        .file_stem()
        .map(|stem| stem.to_string_lossy().into_owned())
        .unwrap_or_default();
    program_path.with_file_name(format!("{stem}.cell.toml"))
}

/// Which cell a program runs in, without loading it: its sibling `NAME.cell.toml` when that is
/// a file, else `flag`, else the default (`empty`). `program_path` is `None` where no program
/// file is known (a monitor started without files).
pub fn program_cell_choice(program_path: Option<&Path>, flag: Option<&str>) -> CellChoice {
    if let Some(program) = program_path {
        let sibling = sibling_cell_file(program);
        if sibling.is_file() {
            // A flag naming the sibling file itself is not ignored.
            let same_file = |flag: &str| {
                let canonical = |path: &Path| path.canonicalize().ok();
                canonical(Path::new(flag)).is_some_and(|flag| Some(flag) == canonical(&sibling))
            };
            return CellChoice::Sibling {
                ignored: flag.filter(|flag| !same_file(flag)).map(str::to_owned),
                path: sibling,
            };
        }
    }
    match flag {
        Some(spec) => CellChoice::Given(spec.to_owned()),
        None => CellChoice::Default,
    }
}

/// The cell a program runs in and where it came from ([`program_cell_choice`], loaded).
pub fn resolve_program_cell(
    program_path: Option<&Path>,
    flag: Option<&str>,
) -> Result<(Cell, CellChoice), CellFileError> {
    let choice = program_cell_choice(program_path, flag);
    let cell = choice.load()?;
    Ok((cell, choice))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("rpl-cell-choice-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn the_sibling_file_is_named_after_the_program_stem() {
        assert_eq!(
            sibling_cell_file(Path::new("programs/tower.rpl")),
            Path::new("programs/tower.cell.toml")
        );
        assert_eq!(
            sibling_cell_file(Path::new("a/get.put.v2")),
            Path::new("a/get.put.cell.toml")
        );
    }

    #[test]
    fn sibling_then_flag_then_empty() {
        let dir = scratch("order");
        let with = dir.join("with.rpl");
        let without = dir.join("without.rpl");
        std::fs::write(&with, ".PROGRAM with()\n.END\n").unwrap();
        std::fs::write(&without, ".PROGRAM without()\n.END\n").unwrap();
        std::fs::write(dir.join("with.cell.toml"), "name = \"mine\"\n").unwrap();

        let (cell, choice) = resolve_program_cell(Some(&with), None).unwrap();
        assert_eq!(cell.name, "mine");
        assert_eq!(choice.ignored_flag_note(), None);
        assert!(
            choice
                .to_string()
                .ends_with("with.cell.toml (the program's cell file)")
        );

        // The sibling wins over --cell, and the ignored flag is reported.
        let (cell, choice) = resolve_program_cell(Some(&with), Some("tower")).unwrap();
        assert_eq!(cell.name, "mine");
        assert!(
            choice
                .ignored_flag_note()
                .unwrap()
                .contains("--cell tower ignored")
        );

        // ... but not when the flag names that same file.
        let same = dir.join(".").join("with.cell.toml");
        let choice = program_cell_choice(Some(&with), Some(same.to_str().unwrap()));
        assert_eq!(choice.ignored_flag_note(), None);

        let (cell, choice) = resolve_program_cell(Some(&without), Some("tower")).unwrap();
        assert_eq!(
            (cell.name.as_str(), choice.to_string()),
            ("tower", "tower (--cell)".into())
        );

        let (cell, choice) = resolve_program_cell(Some(&without), None).unwrap();
        assert_eq!(cell.name, "empty");
        assert!(cell.boxes.is_empty() && cell.obstacles.is_empty() && cell.table.is_none());
        assert_eq!(choice, CellChoice::Default);

        let (cell, _) = resolve_program_cell(None, None).unwrap();
        assert_eq!(cell.name, "empty");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_directory_named_like_a_cell_file_is_not_one() {
        let dir = scratch("dir");
        std::fs::create_dir_all(dir.join("p.cell.toml")).unwrap();
        let choice = program_cell_choice(Some(&dir.join("p.rpl")), None);
        assert_eq!(choice, CellChoice::Default);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_bad_sibling_is_an_error_not_a_fallback() {
        let dir = scratch("bad");
        std::fs::write(dir.join("p.cell.toml"), "[table]\nheight = \"high\"\n").unwrap();
        let err = resolve_program_cell(Some(&dir.join("p.rpl")), Some("empty")).unwrap_err();
        let code = miette::Diagnostic::code(&err).unwrap().to_string();
        assert_eq!(code, "rpl::cell::wrong_type", "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
