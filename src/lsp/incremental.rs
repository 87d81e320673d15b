//! Incremental analysis of an edit inside one program's body: that program alone is parsed
//! again, indexed again and checked again; every item after it keeps its tree, index entries
//! and diagnostics, moved by the edit's change of length. An edit inside a data section's
//! entries re-parses that section alone (its static checks are the old ones, moved, while the
//! entries keep their names). Anything else (an edit on a `.PROGRAM`, section or `.END` line
//! or between items, several edits at once, a module whose items are not all closed, a new
//! text that is not one whole item of the same kind) falls back to analysing the whole module.
//! `tests` check both ways give the same tree, diagnostics, index and checks.
//!
//! The program is parsed as its own text preceded by as many spaces as it has bytes before
//! it, so the parser's spans are those of the module without any translation (the spaces are
//! one skipped run for the lexer).

use crate::ast::{Item, Module, Span};
use crate::check::{CheckDiagnostic, External, check_module_with};
use crate::parser::parse;

use super::index::{ModuleIndex, program_info};
use super::shift::Shift;
use super::text::LineIndex;
use super::workspace::{Analysis, exports_of};

/// What an incremental re-parse did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reparsed {
    /// The index of the program's item in the module.
    pub item: usize,
    /// The program's text before the edit (its `.PROGRAM` line to the end of its `.END` line).
    pub old_chunk: Span,
    /// The change of length.
    pub delta: isize,
    /// Whether the item is a program (else a data section).
    pub program: bool,
    /// For a data section: its entries have the same names, in the same order, as before.
    pub same_names: bool,
}

/// The end of the line holding `offset`, after its line break (or the end of the text).
fn line_end(text: &str, offset: usize) -> usize {
    text[offset.min(text.len())..]
        .find('\n')
        .map_or(text.len(), |newline| offset + newline + 1)
}

/// Re-analyses `analysis` after `edit` (a span of its old text) became `new_text`'s change,
/// `new_text` being the whole new text; `None` when the edit is not inside the body of one
/// program or data section (the analysis is then unchanged, and the caller analyses the whole
/// module).
pub fn reparse(analysis: &mut Analysis, edit: Span, new_text: &str) -> Option<Reparsed> {
    let old_text = &analysis.text;
    let items = &analysis.parse.module.items;
    let all_closed = items.iter().all(|item| match item {
        Item::Program(program) => program.end.is_some(),
        Item::Data(section) => section.end.is_some(),
        Item::Comment(_) | Item::Blank(_) => true,
    });
    if !all_closed {
        return None;
    }
    // The program or data section whose body holds the edit: its span, header and `.END`.
    let (index, span, header, end) = items.iter().enumerate().find_map(|(index, item)| {
        let (span, header, end) = match item {
            Item::Program(program) => (program.span, program.header_span, program.end?),
            Item::Data(section) => (section.span, section.header_span, section.end?),
            Item::Comment(_) | Item::Blank(_) => return None,
        };
        (span.start <= edit.start && edit.end <= span.end).then_some((index, span, header, end))
    })?;
    let lines = &analysis.lines;
    let body_start = line_end(old_text, header.end);
    let end_line = lines.line_start(lines.line_of(end.start));
    if edit.start < body_start || edit.end >= end_line {
        return None;
    }
    let old_chunk = Span::new(
        lines.line_start(lines.line_of(span.start)),
        line_end(old_text, end.end),
    );
    let delta = new_text.len() as isize - old_text.len() as isize;
    let new_end = old_chunk.end.checked_add_signed(delta)?;
    let chunk_text = new_text.get(old_chunk.start..new_end)?;
    let mut padded = String::with_capacity(new_end);
    padded.extend(std::iter::repeat_n(' ', old_chunk.start));
    padded.push_str(chunk_text);
    let chunk = parse(&padded);
    // The new text must be one whole item of the same kind (and a program of the same name).
    let new_item = match (&items[index], chunk.module.items.as_slice()) {
        (Item::Program(old), [Item::Program(new)])
            if new.end.is_some() && new.name.key == old.name.key =>
        {
            Item::Program(new.clone())
        }
        (Item::Data(old), [Item::Data(new)]) if new.end.is_some() && new.kind == old.kind => {
            Item::Data(new.clone())
        }
        _ => return None,
    };
    let program = matches!(new_item, Item::Program(_));
    // A section whose entries keep their names in order gives the checks what it gave them.
    let same_names = match (&items[index], &new_item) {
        (Item::Data(old), Item::Data(new)) => old
            .entries
            .iter()
            .map(|entry| &entry.name.key)
            .eq(new.entries.iter().map(|entry| &entry.name.key)),
        _ => false,
    };
    let reparsed = Reparsed {
        item: index,
        old_chunk,
        delta,
        program,
        same_names,
    };
    let shift = Shift {
        delta,
        from: old_chunk.end,
    };
    // The tree: the program replaced, the items after it moved.
    let module = &mut analysis.parse.module;
    for item in &mut module.items[index + 1..] {
        shift.item(item);
    }
    module.items[index] = new_item;
    module.span = Span::new(0, new_text.len());
    // The syntax diagnostics: the item's replaced, those after it moved.
    let diagnostics = std::mem::take(&mut analysis.parse.diagnostics);
    let mut merged = Vec::with_capacity(diagnostics.len() + chunk.diagnostics.len());
    let mut after = Vec::new();
    for mut diagnostic in diagnostics {
        let start = diagnostic.span.start;
        shift.syntax(&mut diagnostic);
        if start < old_chunk.start {
            merged.push(diagnostic);
        } else if start >= old_chunk.end {
            after.push(diagnostic);
        }
    }
    merged.extend(chunk.diagnostics);
    merged.extend(after);
    // A program defined twice is a module-wide rule: found again over the new tree, in the
    // order a whole parse gives.
    merged.retain(|d| d.code != crate::parser::Code::DuplicateProgram);
    crate::parser::duplicate_programs(&module.items, &mut merged);
    merged.sort_by_key(|error| (error.span.start, error.span.end));
    analysis.parse.diagnostics = merged;
    // The index: the item's entries replaced, those after it moved (moving only touches
    // offsets from the end of the old text on, so entries before the item stay).
    let index_of = &mut analysis.index;
    let inside = |span: Span| old_chunk.start <= span.start && span.start < old_chunk.end;
    let at = index_of
        .sections
        .iter()
        .position(|(_, _, span)| inside(*span));
    for info in &mut index_of.programs {
        shift.program_info(info);
    }
    for (_, header, span) in &mut index_of.sections {
        shift.span(header);
        shift.span(span);
    }
    match &module.items[index] {
        Item::Program(new_program) => {
            for entry in &mut index_of.data {
                shift.data_info(entry);
            }
            let position = module.items[..index]
                .iter()
                .filter(|item| matches!(item, Item::Program(_)))
                .count();
            index_of.programs[position] = program_info(new_program);
        }
        Item::Data(section) => {
            let first = index_of
                .data
                .iter()
                .position(|entry| entry.span.start >= old_chunk.start)
                .unwrap_or(index_of.data.len());
            index_of.data.retain(|entry| !inside(entry.span));
            for entry in &mut index_of.data {
                shift.data_info(entry);
            }
            let fresh = ModuleIndex::new(&Module {
                items: vec![Item::Data(section.clone())],
                span: module.span,
            });
            index_of.data.splice(first..first, fresh.data);
            if let (Some(at), Some(fresh)) = (at, fresh.sections.first()) {
                index_of.sections[at] = *fresh;
            }
        }
        Item::Comment(_) | Item::Blank(_) => {}
    }
    analysis.exports = exports_of(&analysis.parse.module);
    analysis.text = new_text.to_string();
    analysis.lines = LineIndex::new(new_text);
    Some(reparsed)
}

/// The static checks of the module after an edit in a data section that kept its entries'
/// names (and the module's exports): the checks depend on the sections only through those
/// names and the section kinds, and never point into a section, so they are the old ones,
/// moved.
pub fn moved_checks(old: &[CheckDiagnostic], reparsed: Reparsed) -> Vec<CheckDiagnostic> {
    let shift = Shift {
        delta: reparsed.delta,
        from: reparsed.old_chunk.end,
    };
    old.iter()
        .cloned()
        .map(|mut diagnostic| {
            shift.check(&mut diagnostic);
            diagnostic
        })
        .collect()
}

/// The static checks of the module after an incremental re-parse, from the checks before it:
/// the re-parsed program is checked alone (with the module's data sections, and everything
/// the module and `others` export known), the others' diagnostics are kept and moved. Valid
/// only when the module's exports did not change with the edit.
pub fn recheck(
    module: &Module,
    exports: &External,
    others: &External,
    old: &[CheckDiagnostic],
    reparsed: Reparsed,
) -> Vec<CheckDiagnostic> {
    let Some(Item::Program(program)) = module.items.get(reparsed.item) else {
        return check_module_with(module, &combined(exports, others));
    };
    let mut items: Vec<Item> = module
        .items
        .iter()
        .filter(|item| matches!(item, Item::Data(_)))
        .cloned()
        .collect();
    items.push(Item::Program(program.clone()));
    let alone = Module {
        items,
        span: module.span,
    };
    let mut fresh = check_module_with(&alone, &combined(exports, others));
    // Alone, the program's callees in this module are "external": their headers are the
    // module's own (the first definition of a name wins, as when the module is checked whole).
    for diagnostic in &mut fresh {
        if let CheckDiagnostic::ArgumentCount {
            program: callee,
            definition: definition @ None,
            ..
        } = diagnostic
        {
            let key = callee.to_ascii_lowercase();
            *definition = module.items.iter().find_map(|item| match item {
                Item::Program(p) if p.name.key == key => Some(p.header_span),
                _ => None,
            });
        }
    }
    let old_chunk = reparsed.old_chunk;
    let shift = Shift {
        delta: reparsed.delta,
        from: old_chunk.end,
    };
    let mut checks: Vec<CheckDiagnostic> = Vec::with_capacity(old.len() + fresh.len());
    for diagnostic in old {
        let start = diagnostic.span().start;
        let mut diagnostic = diagnostic.clone();
        shift.check(&mut diagnostic);
        if start >= old_chunk.end || start < old_chunk.start {
            // Outside the program.
            checks.push(diagnostic);
        }
    }
    checks.extend(fresh);
    checks.sort_by_key(|diagnostic| {
        let span = diagnostic.span();
        (span.start, span.end, diagnostic.code())
    });
    checks
}

/// `a` and `b` together.
pub fn combined(a: &External, b: &External) -> External {
    let mut external = a.clone();
    external.programs.extend(b.programs.iter().cloned());
    external.globals.extend(b.globals.iter().cloned());
    external
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    const SNIPPETS: &[&str] = &[
        " ",
        "x",
        "1",
        "\n",
        "    MOVE a\n",
        "    END\n",
        "    IF x THEN\n",
        ".END\n",
        "(",
        ";c",
        "    CALL tower(1, 2)\n",
        "10  ",
        "    GOTO 10\n",
        "    AUTO REAL k\n",
        "$s",
        "\"",
        ".PROGRAM z()\n",
        "    k = k + 1\n",
    ];

    fn sample_modules() -> Vec<String> {
        let mut modules: Vec<String> = ["tower", "square", "io", "feeder", "arc", "approach"]
            .iter()
            .map(|name| {
                std::fs::read_to_string(format!(
                    "{}/programs/{name}.rpl",
                    env!("CARGO_MANIFEST_DIR")
                ))
                .unwrap()
            })
            .collect();
        // Several programs calling each other, and data sections between and after them.
        modules.push(
            ".PROGRAM a(n)\n    AUTO REAL i\n    FOR i = 1 TO n\n        CALL b(i)\n    END\n.END\n\
             .REALS\nlimit 3\n.END\n\
             .PROGRAM b(x)\n10  IF x > limit THEN 10\n    TYPE x, y\n    CALL a(1, 2)\n.END\n\
             .PROGRAM b()\n    GOTO 20\n.END\n\
             .LOCATIONS\np1  0 -1 0  -1 0 0  0 0 -1  480 0 500\n.END\n"
                .to_string(),
        );
        modules
    }

    /// Random edits of sample modules: wherever the incremental path applies, it gives the
    /// tree, diagnostics, index, exports and static checks of a whole new analysis.
    #[test]
    fn incremental_analysis_equals_analysing_the_whole_module() {
        let mut rng = ChaCha8Rng::seed_from_u64(19);
        let edits = crate::test_support::cases(150);
        let mut incremental_edits = 0;
        let mut rechecked = 0;
        let mut data_edits = 0;
        let mut moved = 0;
        let mut total = 0;
        for module in sample_modules() {
            let mut analysis = Analysis::new(&module);
            let mut checks = check_module_with(&analysis.parse.module, &External::default());
            for edit in 0..edits {
                if edit % 8 == 0 {
                    // Back to the sample now and then, so that broken structure does not pile up.
                    analysis = Analysis::new(&module);
                    checks = check_module_with(&analysis.parse.module, &External::default());
                }
                let text = analysis.text.clone();
                let mut start = rng.random_range(0..=text.len());
                let mut end = (start + rng.random_range(0..4usize)).min(text.len());
                let digits: Vec<usize> = text
                    .match_indices(char::is_numeric)
                    .map(|(i, _)| i)
                    .collect();
                let typing = rng.random_bool(0.3) && !digits.is_empty();
                if typing {
                    // Typing a digit into a number: the commonest edit, and one that keeps the
                    // module's exports.
                    start = digits[rng.random_range(0..digits.len())];
                    end = start;
                }
                let insert = if typing {
                    "7"
                } else if rng.random_bool(0.6) {
                    SNIPPETS[rng.random_range(0..SNIPPETS.len())]
                } else {
                    ""
                };
                if !text.is_char_boundary(start) || !text.is_char_boundary(end) {
                    continue;
                }
                let mut new_text = text.clone();
                new_text.replace_range(start..end, insert);
                total += 1;
                let whole = Analysis::new(&new_text);
                let whole_checks = if whole.parse.has_errors() {
                    Vec::new()
                } else {
                    check_module_with(&whole.parse.module, &External::default())
                };
                let mut quick = analysis.clone();
                if let Some(reparsed) = reparse(&mut quick, Span::new(start, end), &new_text) {
                    incremental_edits += 1;
                    data_edits += usize::from(!reparsed.program);
                    let context = format!("edit {start}..{end} -> {insert:?} of\n{text}");
                    assert_eq!(quick.parse, whole.parse, "{context}");
                    assert_eq!(quick.index, whole.index, "{context}");
                    assert_eq!(quick.exports, whole.exports, "{context}");
                    assert_eq!(quick.text, new_text);
                    if !reparsed.program
                        && reparsed.same_names
                        && quick.exports == analysis.exports
                        && !analysis.parse.has_errors()
                        && !whole.parse.has_errors()
                    {
                        moved += 1;
                        assert_eq!(moved_checks(&checks, reparsed), whole_checks, "{context}");
                    }
                    if reparsed.program
                        && quick.exports == analysis.exports
                        && !analysis.parse.has_errors()
                        && !whole.parse.has_errors()
                    {
                        rechecked += 1;
                        let fresh = recheck(
                            &quick.parse.module,
                            &quick.exports,
                            &External::default(),
                            &checks,
                            reparsed,
                        );
                        assert_eq!(fresh, whole_checks, "{context}");
                    }
                }
                analysis = whole;
                checks = whole_checks;
            }
        }
        // The incremental path is taken for a good share of the edits, checks included.
        assert!(
            incremental_edits * 4 > total,
            "{incremental_edits} of {total}"
        );
        // (The checks are carried over less often: most random edits break the syntax or
        // change what the module assigns; still about a hundred edits at the default count.)
        assert!(rechecked * 12 > total, "{rechecked} of {total}");
        // Data sections' entries are re-parsed alone too.
        assert!(data_edits * 50 > total, "{data_edits} of {total}");
        assert!(moved > 0, "no data edit kept its names");
    }
}
