//! `rpl fmt PATH... [--check]`: rewrite modules in canonical form (spec section 6). A directory
//! stands for every `.rpl` and `.v2` file under it (hidden directories and `target/` skipped),
//! in path order.
//!
//! Without `--check` the file is rewritten in place atomically: the result goes to a temporary
//! file in the same directory, which then replaces the original by rename (a crash leaves either
//! the old or the new file, never half of one). With `--check` nothing is written: a file that
//! is not formatted is shown as a unified diff (no context lines) and the exit status is 1.
//! A file with syntax errors is never formatted: its diagnostics are printed, exit status 2.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::{Status, eprint_diagnostic};

/// Arguments of `rpl fmt`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Module files (`.rpl` or `.v2`), or directories: every module file under them
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// Do not write: exit 1 and show the differences if a file is not formatted
    #[arg(long)]
    pub check: bool,
}

/// Runs `rpl fmt`: every file, whatever happens to the others; the exit status is the worst
/// (2 for a file that cannot be read or has syntax errors, then 1 for one not formatted under
/// `--check`).
pub fn run(args: Args) -> Status {
    let mut files = Vec::new();
    for path in &args.paths {
        if path.is_dir() {
            let mut found = Vec::new();
            if let Err(err) = module_files(path, &mut found) {
                eprintln!("rpl fmt: cannot read {}: {err}", path.display());
                return Status::BadInput;
            }
            if found.is_empty() {
                eprintln!("rpl fmt: no .rpl or .v2 file under {}", path.display());
                return Status::BadInput;
            }
            found.sort();
            files.extend(found);
        } else {
            files.push(path.clone());
        }
    }
    let mut worst = Status::Success;
    for file in &files {
        worst = match (worst, format_file(file, args.check)) {
            (Status::BadInput, _) | (_, Status::BadInput) => Status::BadInput,
            (Status::Failed, _) | (_, Status::Failed) => Status::Failed,
            _ => Status::Success,
        };
    }
    worst
}

/// The `.rpl` and `.v2` files under `dir`, recursively, skipping hidden directories and
/// `target`.
fn module_files(dir: &Path, found: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for entry in fs::read_dir(dir)? {
        let path = entry?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if path.is_dir() {
            if !(name.starts_with('.') || name == "target") {
                module_files(&path, found)?;
            }
        } else if path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e == "rpl" || e == "v2")
        {
            found.push(path);
        }
    }
    Ok(())
}

/// Formats (or, with `check`, checks) one file.
fn format_file(path: &Path, check: bool) -> Status {
    let display = path.display().to_string();
    let source = match fs::read_to_string(path) {
        Ok(source) => source,
        Err(err) => {
            eprintln!("rpl fmt: cannot read {display}: {err}");
            return Status::BadInput;
        }
    };
    let formatted = match crate::format::format_module(&source) {
        Ok(formatted) => formatted,
        Err(errors) => {
            for error in &errors {
                eprint_diagnostic(&error.with_source(&display, &source));
            }
            eprintln!(
                "rpl fmt: {display} not formatted: {} syntax error{}",
                errors.len(),
                if errors.len() == 1 { "" } else { "s" }
            );
            return Status::BadInput;
        }
    };
    if formatted == source {
        return Status::Success;
    }
    if check {
        print!("{}", unified_diff(&display, &source, &formatted));
        return Status::Failed;
    }
    match write_atomically(path, &formatted) {
        Ok(()) => Status::Success,
        Err(err) => {
            eprintln!("rpl fmt: cannot write {display}: {err}");
            Status::BadInput
        }
    }
}

/// Writes `text` to a temporary file next to `path` (or the file a link points to), with its
/// permissions, then renames it over the file.
fn write_atomically(path: &Path, text: &str) -> std::io::Result<()> {
    // Through a symbolic link, rewrite the file it points to, not the link.
    let resolved = fs::canonicalize(path)?;
    let path = resolved.as_path();
    let directory = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let file_name = path
        .file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temporary = directory.join(format!(".{file_name}.rpl-fmt.{}", std::process::id()));
    let result = (|| {
        let mut file = fs::File::create(&temporary)?;
        file.write_all(text.as_bytes())?;
        file.sync_all()?;
        drop(file);
        fs::set_permissions(&temporary, fs::metadata(path)?.permissions())?;
        fs::rename(&temporary, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&temporary);
    }
    result
}

/// A unified diff without context lines: one `@@` hunk per run of changed lines.
pub fn unified_diff(name: &str, old: &str, new: &str) -> String {
    let old: Vec<&str> = old.lines().collect();
    let new: Vec<&str> = new.lines().collect();
    let pairs = common_lines(&old, &new);
    let mut out = format!("--- {name}\n+++ {name} (formatted)\n");
    let (mut i, mut j) = (0, 0);
    for (next_i, next_j) in pairs
        .into_iter()
        .chain(std::iter::once((old.len(), new.len())))
    {
        if next_i > i || next_j > j {
            // Unified diff numbers an empty side by the line before it.
            let old_start = if next_i > i { i + 1 } else { i };
            let new_start = if next_j > j { j + 1 } else { j };
            out.push_str(&format!(
                "@@ -{old_start},{} +{new_start},{} @@\n",
                next_i - i,
                next_j - j
            ));
            for line in &old[i..next_i] {
                out.push_str(&format!("-{line}\n"));
            }
            for line in &new[j..next_j] {
                out.push_str(&format!("+{line}\n"));
            }
        }
        i = next_i + 1;
        j = next_j + 1;
    }
    out
}

/// Index pairs of a longest common subsequence of lines, in order. Quadratic in time and
/// memory, so very long files fall back to matching equal lines at equal positions.
fn common_lines(old: &[&str], new: &[&str]) -> Vec<(usize, usize)> {
    const MAX_CELLS: usize = 16_000_000;
    if old.len().saturating_mul(new.len()) > MAX_CELLS {
        return (0..old.len().min(new.len()))
            .filter(|&k| old[k] == new[k])
            .map(|k| (k, k))
            .collect();
    }
    let width = new.len() + 1;
    // lengths[i * width + j]: LCS length of old[i..] and new[j..].
    let mut lengths = vec![0u32; (old.len() + 1) * width];
    for i in (0..old.len()).rev() {
        for j in (0..new.len()).rev() {
            lengths[i * width + j] = if old[i] == new[j] {
                lengths[(i + 1) * width + j + 1] + 1
            } else {
                lengths[(i + 1) * width + j].max(lengths[i * width + j + 1])
            };
        }
    }
    let (mut i, mut j) = (0, 0);
    let mut pairs = Vec::new();
    while i < old.len() && j < new.len() {
        if old[i] == new[j] {
            pairs.push((i, j));
            i += 1;
            j += 1;
        } else if lengths[(i + 1) * width + j] >= lengths[i * width + j + 1] {
            i += 1;
        } else {
            j += 1;
        }
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diff_shows_changed_runs_with_unified_line_numbers() {
        // old: a b c d, new: a B c d e. Hand-worked: line 2 replaced, a line added after 4.
        let diff = unified_diff("f", "a\nb\nc\nd\n", "a\nB\nc\nd\ne\n");
        assert_eq!(
            diff,
            "--- f\n+++ f (formatted)\n@@ -2,1 +2,1 @@\n-b\n+B\n@@ -4,0 +5,1 @@\n+e\n"
        );
    }

    #[test]
    fn identical_texts_have_no_hunks() {
        assert_eq!(
            unified_diff("f", "x\ny\n", "x\ny\n"),
            "--- f\n+++ f (formatted)\n"
        );
    }
}
