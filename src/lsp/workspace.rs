//! The modules the server knows: the open documents (the editor's text) and the `.rpl`, `.v2`
//! and `.pg` files of the workspace folders (their text on disk), each analysed on demand and
//! kept until its text changes.
//!
//! The static checks of a module see the programs and globals of every other module
//! ([`crate::check::External`]), as `rpl check` does for the files given together: a CALL of a
//! program in another module of the workspace is not undefined.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use lsp_types::Uri;

use super::index::ModuleIndex;
use super::text::{LineIndex, path_to_uri, uri_to_path};
use crate::check::{CheckDiagnostic, External, check_module_with};
use crate::parser::{Parse, parse};

/// File extensions of modules.
pub const EXTENSIONS: &[&str] = &["rpl", "v2", "pg"];

/// Folders never scanned for modules.
const SKIPPED_DIRS: &[&str] = &["target", "node_modules", ".git"];

/// At most this many files are read from the workspace folders (an editor opened on a huge
/// tree stays responsive; open documents always count).
pub const MAX_SCANNED_FILES: usize = 5_000;

/// Files larger than this are not read from disk by the scan (open documents always are).
pub const MAX_SCANNED_BYTES: u64 = 8 << 20;

/// What is known of one module's text: parsed, indexed, and what it provides to the others.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The text analysed.
    pub text: String,
    /// Line starts.
    pub lines: LineIndex,
    /// The tree and the syntax diagnostics.
    pub parse: Parse,
    /// Programs, labels, variables, data entries.
    pub index: ModuleIndex,
    /// The programs and globals this module provides to the others.
    pub exports: External,
}

impl Analysis {
    /// Analyses a text.
    pub fn new(text: &str) -> Self {
        let parse = parse(text);
        let index = ModuleIndex::new(&parse.module);
        let exports = exports_of(&parse.module);
        Analysis {
            text: text.to_string(),
            lines: LineIndex::new(text),
            parse,
            index,
            exports,
        }
    }
}

/// What a module provides to the others (globals sorted, without repeats).
pub fn exports_of(module: &crate::ast::Module) -> External {
    let mut exports = External::default();
    exports.add_module(module);
    exports.globals.sort();
    exports.globals.dedup();
    exports
}

/// One module.
#[derive(Debug)]
pub struct Document {
    /// Its URI.
    pub uri: Uri,
    /// Its file, for `file:` URIs.
    pub path: Option<PathBuf>,
    /// The text: the editor's while open, else the file's.
    pub text: String,
    /// The editor's version while open.
    pub version: Option<i32>,
    /// Open in the editor.
    pub open: bool,
    analysis: Option<Arc<Analysis>>,
    /// The exports of the last analysis (kept across edits, to tell whether they changed).
    exports: Option<External>,
    /// The static checks, with the exports generation they were computed for.
    checks: Option<(u64, Arc<Vec<CheckDiagnostic>>)>,
}

impl Document {
    fn new(uri: Uri, text: String) -> Self {
        Document {
            path: uri_to_path(&uri),
            uri,
            text,
            version: None,
            open: false,
            analysis: None,
            exports: None,
            checks: None,
        }
    }

    /// The display name of the module in messages: its file name, else its URI.
    pub fn name(&self) -> String {
        self.path
            .as_ref()
            .and_then(|path| path.file_name())
            .map(|name| name.to_string_lossy().into_owned())
            .unwrap_or_else(|| self.uri.as_str().to_string())
    }
}

/// Every known module, by URI (sorted, so every answer lists modules in one order).
#[derive(Debug, Default)]
pub struct Workspace {
    docs: BTreeMap<String, Document>,
    /// The workspace folders.
    pub roots: Vec<PathBuf>,
    /// Bumped whenever some module's exports change: the static checks of every other module
    /// are then out of date.
    generation: u64,
}

/// Whether a path names a module file.
pub fn is_module_path(path: &Path) -> bool {
    path.extension()
        .and_then(|ext| ext.to_str())
        .is_some_and(|ext| {
            EXTENSIONS
                .iter()
                .any(|known| ext.eq_ignore_ascii_case(known))
        })
}

impl Workspace {
    /// Reads the module files under the roots (bounded in count, size and depth).
    pub fn scan(&mut self) {
        let mut found = Vec::new();
        for root in self.roots.clone() {
            collect_modules(&root, 0, &mut found);
        }
        for path in found {
            let Some(uri) = path_to_uri(&path) else {
                continue;
            };
            if self.docs.contains_key(uri.as_str()) {
                continue;
            }
            if let Some(text) = read_module(&path) {
                self.docs
                    .insert(uri.as_str().to_string(), Document::new(uri, text));
            }
        }
        self.generation += 1;
    }

    /// The document of a URI.
    pub fn get(&self, uri: &Uri) -> Option<&Document> {
        self.docs.get(uri.as_str())
    }

    /// Every document, in URI order.
    pub fn documents(&self) -> impl Iterator<Item = &Document> {
        self.docs.values()
    }

    /// The URIs of the open documents.
    pub fn open_uris(&self) -> Vec<Uri> {
        self.docs
            .values()
            .filter(|doc| doc.open)
            .map(|doc| doc.uri.clone())
            .collect()
    }

    /// The editor opened a document.
    pub fn open(&mut self, uri: Uri, text: String, version: i32) {
        let doc = self
            .docs
            .entry(uri.as_str().to_string())
            .or_insert_with(|| Document::new(uri, String::new()));
        doc.text = text;
        doc.version = Some(version);
        doc.open = true;
        doc.analysis = None;
        doc.checks = None;
    }

    /// Changes the text of an open document through `edit`.
    pub fn edit(&mut self, uri: &Uri, version: i32, edit: impl FnOnce(&mut String)) -> bool {
        let Some(doc) = self.docs.get_mut(uri.as_str()) else {
            return false;
        };
        edit(&mut doc.text);
        doc.version = Some(version);
        doc.analysis = None;
        doc.checks = None;
        true
    }

    /// Replaces `range` of an open document's text with `new_text`. An edit inside one
    /// program's body re-parses, re-indexes and re-checks that program alone
    /// (`incremental.rs`); any other edit leaves the module to be analysed whole.
    pub fn edit_range(
        &mut self,
        uri: &Uri,
        version: i32,
        range: lsp_types::Range,
        encoding: super::text::Encoding,
        new_text: &str,
    ) -> bool {
        let Some(doc) = self.docs.get(uri.as_str()) else {
            return false;
        };
        // The static checks can be carried over only when they are those of the current
        // analysis, against the other modules' current exports.
        let carry_checks = doc.analysis.is_some()
            && doc
                .checks
                .as_ref()
                .is_some_and(|(generation, _)| *generation == self.generation);
        let others = carry_checks.then(|| self.external_for(uri));
        let generation = self.generation;
        let Some(doc) = self.docs.get_mut(uri.as_str()) else {
            return false;
        };
        let lines = match &doc.analysis {
            Some(analysis) => analysis.lines.clone(),
            None => LineIndex::new(&doc.text),
        };
        let span = lines.span(&doc.text, range, encoding);
        let span = super::text::apply_edit(&mut doc.text, span, new_text);
        doc.version = Some(version);
        let checks = doc.checks.take();
        let Some(analysis) = doc.analysis.as_mut() else {
            return true;
        };
        let analysis = Arc::make_mut(analysis);
        let old_exports = analysis.exports.clone();
        let Some(reparsed) = super::incremental::reparse(analysis, span, &doc.text) else {
            doc.analysis = None;
            return true;
        };
        if analysis.exports != old_exports {
            self.generation += 1;
        } else if let (Some(others), Some((computed, old))) = (others, checks)
            && computed == generation
            && self.generation == generation
        {
            let fresh = if reparsed.program {
                Some(super::incremental::recheck(
                    &analysis.parse.module,
                    &analysis.exports,
                    &others,
                    &old,
                    reparsed,
                ))
            } else if reparsed.same_names {
                Some(super::incremental::moved_checks(&old, reparsed))
            } else {
                None
            };
            doc.checks = fresh.map(|fresh| (generation, Arc::new(fresh)));
        }
        doc.exports = Some(analysis.exports.clone());
        true
    }

    /// The editor closed a document: a file keeps its text on disk, anything else is dropped.
    pub fn close(&mut self, uri: &Uri) {
        let key = uri.as_str().to_string();
        let on_disk = self
            .docs
            .get(&key)
            .and_then(|doc| doc.path.as_deref())
            .filter(|path| is_module_path(path))
            .and_then(read_module);
        match on_disk {
            Some(text) => {
                if let Some(doc) = self.docs.get_mut(&key) {
                    doc.open = false;
                    doc.version = None;
                    if doc.text != text {
                        doc.text = text;
                        doc.analysis = None;
                        doc.checks = None;
                        self.generation += 1;
                    }
                }
            }
            None => {
                if self.docs.remove(&key).is_some() {
                    self.generation += 1;
                }
            }
        }
    }

    /// A file changed on disk (created, changed or deleted); open documents keep the editor's
    /// text.
    pub fn file_changed(&mut self, uri: &Uri) {
        let key = uri.as_str().to_string();
        if self.docs.get(&key).is_some_and(|doc| doc.open) {
            return;
        }
        let Some(path) = uri_to_path(uri).filter(|path| is_module_path(path)) else {
            return;
        };
        match read_module(&path) {
            Some(text) => {
                self.docs.insert(key, Document::new(uri.clone(), text));
            }
            None => {
                self.docs.remove(&key);
            }
        }
        self.generation += 1;
    }

    /// The analysis of a document, computed now when its text changed since the last one.
    pub fn analysis(&mut self, uri: &Uri) -> Option<Arc<Analysis>> {
        let doc = self.docs.get_mut(uri.as_str())?;
        if let Some(analysis) = &doc.analysis {
            return Some(analysis.clone());
        }
        let analysis = Arc::new(Analysis::new(&doc.text));
        if doc.exports.as_ref() != Some(&analysis.exports) {
            self.generation += 1;
        }
        doc.analysis = Some(analysis.clone());
        doc.exports = Some(analysis.exports.clone());
        Some(analysis)
    }

    /// The analyses of every document, computing those out of date.
    pub fn all_analyses(&mut self) -> Vec<(Uri, Arc<Analysis>)> {
        let uris: Vec<Uri> = self.docs.values().map(|doc| doc.uri.clone()).collect();
        uris.into_iter()
            .filter_map(|uri| self.analysis(&uri).map(|analysis| (uri, analysis)))
            .collect()
    }

    /// What every module but `uri` provides.
    pub fn external_for(&mut self, uri: &Uri) -> External {
        let mut external = External::default();
        for (other, analysis) in self.all_analyses() {
            if other != *uri {
                external
                    .programs
                    .extend(analysis.exports.programs.iter().cloned());
                external
                    .globals
                    .extend(analysis.exports.globals.iter().cloned());
            }
        }
        external
    }

    /// The static checks of a module without syntax errors (none for one with: its tree has
    /// error nodes), against every other module's exports.
    pub fn checks(&mut self, uri: &Uri) -> Arc<Vec<CheckDiagnostic>> {
        let Some(analysis) = self.analysis(uri) else {
            return Arc::default();
        };
        if analysis.parse.has_errors() {
            return Arc::default();
        }
        // Bring every analysis up to date first: that settles the generation.
        let external = self.external_for(uri);
        let generation = self.generation;
        if let Some(doc) = self.docs.get(uri.as_str())
            && let Some((computed, checks)) = &doc.checks
            && *computed == generation
        {
            return checks.clone();
        }
        let checks = Arc::new(check_module_with(&analysis.parse.module, &external));
        if let Some(doc) = self.docs.get_mut(uri.as_str()) {
            doc.checks = Some((generation, checks.clone()));
        }
        checks
    }

    /// The current exports generation.
    pub fn generation(&self) -> u64 {
        self.generation
    }
}

fn read_module(path: &Path) -> Option<String> {
    let metadata = std::fs::metadata(path).ok()?;
    if !metadata.is_file() || metadata.len() > MAX_SCANNED_BYTES {
        return None;
    }
    let bytes = std::fs::read(path).ok()?;
    Some(String::from_utf8_lossy(&bytes).into_owned())
}

fn collect_modules(dir: &Path, depth: usize, found: &mut Vec<PathBuf>) {
    if depth > 8 || found.len() >= MAX_SCANNED_FILES {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.filter_map(Result::ok).collect();
    entries.sort_by_key(|entry| entry.file_name());
    for entry in entries {
        if found.len() >= MAX_SCANNED_FILES {
            return;
        }
        let path = entry.path();
        let Ok(kind) = entry.file_type() else {
            continue;
        };
        if kind.is_dir() {
            let name = entry.file_name();
            let name = name.to_string_lossy();
            if !name.starts_with('.') && !SKIPPED_DIRS.contains(&name.as_ref()) {
                collect_modules(&path, depth + 1, found);
            }
        } else if kind.is_file() && is_module_path(&path) {
            found.push(path);
        }
    }
}
