//! The built-in cells, each a cell file embedded in the binary (`empty` from `cells/`, `tower`
//! from `programs/tower.cell.toml`, the tower program's own cell file), and
//! [`load_cell`], which resolves a `--cell` argument (a built-in name or a file path). Which
//! cell a program runs in is decided in `choice.rs`.

use std::path::Path;

use super::Cell;
use super::error::CellFileError;
use super::file::parse_cell;

/// The cell a program runs in when it has no sibling cell file and none is given: nothing
/// around the arm (spec section 5), so a new program meets only what its author placed.
pub const DEFAULT_CELL: &str = "empty";

/// Built-in cell names, their files in the repository and their embedded text, in listing
/// order. `tower` is the sibling cell file of `programs/tower.rpl`: one file, so the program's
/// cell and `--cell tower` cannot drift apart.
const BUILTINS: &[(&str, &str, &str)] = &[
    (
        "tower",
        "programs/tower.cell.toml",
        include_str!("../../programs/tower.cell.toml"),
    ),
    (
        "empty",
        "cells/empty.toml",
        include_str!("../../cells/empty.toml"),
    ),
];

const NAMES: &[&str] = &["tower", "empty"];

/// Names of the built-in cells, in listing order.
pub fn builtin_cell_names() -> &'static [&'static str] {
    NAMES
}

/// The embedded cell file of a built-in cell (name case-insensitive).
pub fn builtin_cell_source(name: &str) -> Option<&'static str> {
    BUILTINS
        .iter()
        .find(|(builtin, _, _)| builtin.eq_ignore_ascii_case(name))
        .map(|(_, _, text)| *text)
}

/// A built-in cell by name (case-insensitive).
pub fn builtin_cell(name: &str) -> Option<Cell> {
    // The built-in files are checked by the test suite; a parse failure here is a build defect,
    // reported as "not a built-in" rather than a panic.
    parse_builtin(name)?.ok()
}

/// A built-in cell parsed from its embedded file, its origin saying it is built in.
fn parse_builtin(name: &str) -> Option<Result<Cell, CellFileError>> {
    let text = builtin_cell_source(name)?;
    Some(parse_cell(text, &builtin_file_name(name)).map(|mut cell| {
        cell.origin = format!("{}, built in", name.to_ascii_lowercase());
        cell
    }))
}

/// The repository file of a built-in cell, the file name its diagnostics show.
fn builtin_file_name(name: &str) -> String {
    BUILTINS
        .iter()
        .find(|(builtin, _, _)| builtin.eq_ignore_ascii_case(name))
        .map_or_else(
            || format!("cells/{name}.toml"),
            |(_, file, _)| (*file).to_owned(),
        )
}

fn builtins_help() -> String {
    format!(
        "give a built-in cell ({}) or the path of a cell file (see the README's \"Cell files\")",
        NAMES.join(", ")
    )
}

/// Resolves a `--cell` argument: a built-in cell's name, else the path of a cell file.
pub fn load_cell(name_or_path: &str) -> Result<Cell, CellFileError> {
    if let Some(builtin) = parse_builtin(name_or_path) {
        return builtin;
    }
    let path = Path::new(name_or_path);
    let looks_like_path = name_or_path.contains(['/', '\\', '.']);
    if !path.exists() && !looks_like_path {
        return Err(CellFileError::UnknownCell {
            name: name_or_path.to_owned(),
            help: builtins_help(),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|err| CellFileError::Unreadable {
        path: name_or_path.to_owned(),
        reason: err.to_string(),
        help: builtins_help(),
    })?;
    parse_cell(&text, name_or_path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_match_embedded_files() {
        let embedded: Vec<&str> = BUILTINS.iter().map(|(name, _, _)| *name).collect();
        assert_eq!(embedded, NAMES);
    }

    #[test]
    fn every_builtin_parses_under_its_own_name() {
        for name in builtin_cell_names() {
            let text = builtin_cell_source(name).unwrap();
            match parse_cell(text, &builtin_file_name(name)) {
                Ok(cell) => assert_eq!(cell.name, *name),
                Err(err) => panic!("{}", crate::diagnostic::render_plain(&err)),
            }
        }
    }

    #[test]
    fn names_are_case_insensitive() {
        assert_eq!(builtin_cell("TOWER").unwrap().name, "tower");
        assert!(builtin_cell("nonesuch").is_none());
    }
}
