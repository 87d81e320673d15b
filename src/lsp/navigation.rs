//! Go to definition, find references, rename, and the document and workspace symbols.

use std::collections::HashMap;
use std::sync::Arc;

use lsp_types::{
    DocumentSymbol, Location, SymbolInformation, SymbolKind, TextEdit, Uri, WorkspaceEdit,
};

use super::symbols::{Hit, Place, Symbol, hit_at, places};
use super::text::Encoding;
use super::workspace::Analysis;
use crate::ast::{DataKind, DataValue, Sigil, Span};
use crate::lexer::{Token, Word, lex};

/// The analyses of every module, in URI order.
pub type Modules = [(Uri, Arc<Analysis>)];

fn analysis_of<'a>(modules: &'a Modules, uri: &Uri) -> Option<&'a Analysis> {
    modules
        .iter()
        .find(|(other, _)| other == uri)
        .map(|(_, analysis)| analysis.as_ref())
}

/// The LSP location of a span of a module.
pub fn location(modules: &Modules, uri: &Uri, span: Span, encoding: Encoding) -> Option<Location> {
    let analysis = analysis_of(modules, uri)?;
    Some(Location::new(
        uri.clone(),
        analysis.lines.range(&analysis.text, span, encoding),
    ))
}

fn symbol_at(modules: &Modules, uri: &Uri, offset: usize) -> Option<(Symbol, Span)> {
    let analysis = analysis_of(modules, uri)?;
    match hit_at(uri, &analysis.text, analysis, offset)? {
        Hit::Symbol(symbol, span) => Some((symbol, span)),
        _ => None,
    }
}

/// Where the symbol at `offset` is defined: a program's `.PROGRAM` line (in any module), a
/// step label, a parameter or declaration, a data entry; for a global variable with none of
/// those, the assignments.
pub fn definition(
    modules: &Modules,
    uri: &Uri,
    offset: usize,
    encoding: Encoding,
) -> Vec<Location> {
    let Some((symbol, _)) = symbol_at(modules, uri, offset) else {
        return Vec::new();
    };
    places(&symbol, modules)
        .into_iter()
        .filter(|place| place.definition)
        .filter_map(|place| location(modules, &place.uri, place.span, encoding))
        .collect()
}

/// Every occurrence of the symbol at `offset`, its definitions only when asked.
pub fn references(
    modules: &Modules,
    uri: &Uri,
    offset: usize,
    include_declaration: bool,
    encoding: Encoding,
) -> Vec<Location> {
    let Some((symbol, _)) = symbol_at(modules, uri, offset) else {
        return Vec::new();
    };
    places(&symbol, modules)
        .into_iter()
        .filter(|place| include_declaration || !place.definition)
        .filter_map(|place| location(modules, &place.uri, place.span, encoding))
        .collect()
}

/// The span of a renameable symbol at `offset`, with its current text.
pub fn prepare_rename(modules: &Modules, uri: &Uri, offset: usize) -> Option<(Span, String)> {
    let analysis = analysis_of(modules, uri)?;
    let (_, span) = symbol_at(modules, uri, offset)?;
    Some((span, span.text(&analysis.text).to_string()))
}

/// Renames the symbol at `offset` everywhere in the workspace. Refuses a new name of the wrong
/// form (a keyword, another prefix, a label outside 0..65535) or one already in use in the
/// symbol's scope, which would merge two symbols.
// `WorkspaceEdit` keys its changes by `Uri`, whose parsed form caches data inside: clippy's
// mutable-key lint, harmless here (the keys are never changed).
#[allow(clippy::mutable_key_type)]
pub fn rename(
    modules: &Modules,
    uri: &Uri,
    offset: usize,
    new_name: &str,
    encoding: Encoding,
) -> Result<WorkspaceEdit, String> {
    let (symbol, span) = symbol_at(modules, uri, offset)
        .ok_or("nothing to rename here: put the cursor on a program, variable or step label")?;
    let old = analysis_of(modules, uri)
        .map(|analysis| span.text(&analysis.text).to_string())
        .unwrap_or_default();
    let new_name = new_name.trim();
    validate(&symbol, &old, new_name)?;
    let new_key = new_name.to_ascii_lowercase();
    let clash = match &symbol {
        Symbol::Program(_) => Symbol::Program(new_key.clone()),
        Symbol::Label { uri, program, .. } => Symbol::Label {
            uri: uri.clone(),
            program: *program,
            value: new_name.parse().unwrap_or(u32::MAX),
        },
        Symbol::Local { uri, program, .. } => Symbol::Local {
            uri: uri.clone(),
            program: *program,
            key: new_key.clone(),
        },
        Symbol::Global(_) => Symbol::Global(new_key.clone()),
    };
    let unchanged = match (&symbol, &clash) {
        (Symbol::Label { value: a, .. }, Symbol::Label { value: b, .. }) => a == b,
        _ => old.eq_ignore_ascii_case(new_name),
    };
    if !unchanged && !places(&clash, modules).is_empty() {
        return Err(format!(
            "`{new_name}` is already used where `{old}` is visible: renaming would merge them"
        ));
    }
    let mut changes: HashMap<Uri, Vec<TextEdit>> = HashMap::new();
    for Place { uri, span, .. } in places(&symbol, modules) {
        if let Some(location) = location(modules, &uri, span, encoding) {
            changes
                .entry(uri)
                .or_default()
                .push(TextEdit::new(location.range, new_name.to_string()));
        }
    }
    Ok(WorkspaceEdit::new(changes))
}

fn validate(symbol: &Symbol, old: &str, new_name: &str) -> Result<(), String> {
    if let Symbol::Label { .. } = symbol {
        return match new_name.parse::<u32>() {
            Ok(value) if value <= 65535 && new_name.bytes().all(|b| b.is_ascii_digit()) => Ok(()),
            _ => Err(format!(
                "a step label is a whole number from 0 to 65535, not `{new_name}`"
            )),
        };
    }
    let tokens = lex(new_name);
    let sigil = |text: &str| crate::ast::Name::new(text, Span::default()).sigil;
    let ok = match tokens.as_slice() {
        [(Token::Word(Word::Name(_)), _)] => sigil(old) == Sigil::None,
        [(Token::StringName(_), _)] => sigil(old) == Sigil::String,
        [(Token::PointName(_), _)] => sigil(old) == Sigil::PrecisionPoint,
        _ => false,
    };
    if ok {
        return Ok(());
    }
    let what = match sigil(old) {
        Sigil::String => "a `$` name (`$part`)",
        Sigil::PrecisionPoint => "a `#` name (`#park`)",
        Sigil::None => "a name that is not a keyword (a letter, then letters, digits, `.`, `_`)",
    };
    Err(format!(
        "`{new_name}` cannot replace `{old}`: it must be {what}"
    ))
}

/// The outline of a module: programs (with their step labels) and data sections (with their
/// entries).
pub fn document_symbols(analysis: &Analysis, encoding: Encoding) -> Vec<DocumentSymbol> {
    let range = |span: Span| analysis.lines.range(&analysis.text, span, encoding);
    let mut out = Vec::new();
    for program in &analysis.index.programs {
        let children = program
            .labels
            .iter()
            .map(|label| {
                symbol(
                    label.value.to_string(),
                    None,
                    SymbolKind::KEY,
                    range(label.span),
                    range(label.span),
                    None,
                )
            })
            .collect();
        out.push(symbol(
            program.signature(),
            program.comment.clone(),
            SymbolKind::FUNCTION,
            range(program.span),
            range(program.name.span),
            Some(children),
        ));
    }
    for (kind, header, span) in &analysis.index.sections {
        let children = analysis
            .index
            .data
            .iter()
            .filter(|entry| entry.span.start >= span.start && entry.span.end <= span.end)
            .map(|entry| {
                symbol(
                    entry.name.text.clone(),
                    Some(value_kind(&entry.value).to_string()),
                    SymbolKind::VARIABLE,
                    range(entry.span),
                    range(entry.name.span),
                    None,
                )
            })
            .collect();
        out.push(symbol(
            section_name(*kind).to_string(),
            None,
            SymbolKind::NAMESPACE,
            range(*span),
            range(*header),
            Some(children),
        ));
    }
    out.sort_by_key(|symbol| (symbol.range.start.line, symbol.range.start.character));
    out
}

/// The directive of a data section.
pub fn section_name(kind: DataKind) -> &'static str {
    match kind {
        DataKind::Locations => ".LOCATIONS",
        DataKind::Reals => ".REALS",
        DataKind::Doubles => ".DOUBLES",
        DataKind::Strings => ".STRINGS",
    }
}

/// What a data entry holds, in words.
pub fn value_kind(value: &DataValue) -> &'static str {
    match value {
        DataValue::Transformation(_) => "transformation",
        DataValue::PrecisionPoint(_) => "precision point",
        DataValue::Real(_) => "real",
        DataValue::String(_) => "string",
        DataValue::Error => "unreadable value",
    }
}

#[allow(deprecated)] // `DocumentSymbol::deprecated` must be written, as `None`.
fn symbol(
    name: String,
    detail: Option<String>,
    kind: SymbolKind,
    range: lsp_types::Range,
    selection_range: lsp_types::Range,
    children: Option<Vec<DocumentSymbol>>,
) -> DocumentSymbol {
    DocumentSymbol {
        name,
        detail,
        kind,
        tags: None,
        deprecated: None,
        range,
        selection_range,
        children,
    }
}

/// At most this many workspace symbols are answered.
pub const MAX_WORKSPACE_SYMBOLS: usize = 500;

/// Programs and data entries of every module whose name contains the query's characters in
/// order (any case).
#[allow(deprecated)] // `SymbolInformation::deprecated` must be written, as `None`.
pub fn workspace_symbols(
    modules: &Modules,
    query: &str,
    encoding: Encoding,
) -> Vec<SymbolInformation> {
    let query = query.to_ascii_lowercase();
    let mut out = Vec::new();
    for (uri, analysis) in modules {
        let range = |span: Span| analysis.lines.range(&analysis.text, span, encoding);
        let mut add =
            |name: &str, key: &str, kind: SymbolKind, span: Span, container: Option<&str>| {
                if out.len() < MAX_WORKSPACE_SYMBOLS && subsequence(&query, key) {
                    out.push(SymbolInformation {
                        name: name.to_string(),
                        kind,
                        tags: None,
                        deprecated: None,
                        location: Location::new(uri.clone(), range(span)),
                        container_name: container.map(str::to_string),
                    });
                }
            };
        for program in &analysis.index.programs {
            add(
                &program.signature(),
                &program.name.key,
                SymbolKind::FUNCTION,
                program.name.span,
                None,
            );
        }
        for entry in &analysis.index.data {
            add(
                &entry.name.text,
                &entry.name.key,
                SymbolKind::VARIABLE,
                entry.name.span,
                Some(section_name(entry.kind)),
            );
        }
    }
    out
}

fn subsequence(query: &str, key: &str) -> bool {
    let mut rest = key.chars();
    query.chars().all(|wanted| rest.any(|ch| ch == wanted))
}
