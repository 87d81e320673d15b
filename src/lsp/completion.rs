//! Completion and signature help, from the tokens of the line before the cursor (the line
//! being typed rarely parses) and the workspace's index: statement keywords at the start of a
//! line, programs with their parameters after `CALL`/`REACT`/`REACTE`, the program's step
//! labels after `GOTO`, and in expressions the functions with their signatures, the variables
//! in scope and the location names.

use std::collections::BTreeMap;

use lsp_types::{
    CompletionItem, CompletionItemKind, Documentation, MarkupContent, MarkupKind,
    ParameterInformation, ParameterLabel, SignatureHelp, SignatureInformation, Uri,
};

use super::index::Role;
use super::navigation::{Modules, section_name, value_kind};
use super::workspace::Analysis;
use crate::ast::DataKind;
use crate::lexer::{self, Kw, Spanned, Token, Word};
use crate::monitor::help::STATEMENTS;
use crate::parser::Builtin;

/// What the cursor is completing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Context {
    /// The first word of a statement.
    Statement,
    /// A program name.
    Program,
    /// A step label.
    Label,
    /// An operand.
    Expression,
    /// Nothing (a comment, a string, a data section).
    Nothing,
}

/// The tokens of the line holding `offset`, up to `offset`, with absolute spans.
fn line_prefix(analysis: &Analysis, offset: usize) -> (usize, Vec<Spanned<'_>>) {
    let line = analysis.lines.line_of(offset);
    let start = analysis.lines.line_start(line);
    let prefix = analysis.text.get(start..offset).unwrap_or("");
    let tokens = lexer::lex(prefix)
        .into_iter()
        .map(|(token, span)| {
            (
                token,
                crate::ast::Span::new(span.start + start, span.end + start),
            )
        })
        .collect();
    (start, tokens)
}

fn context(analysis: &Analysis, offset: usize) -> Context {
    if analysis.index.program_at(offset).is_none() {
        return Context::Nothing;
    }
    let (_, mut tokens) = line_prefix(analysis, offset);
    if matches!(
        tokens.last(),
        Some((
            Token::Comment(_) | Token::UnterminatedStr(_) | Token::Directive(_),
            _
        ))
    ) {
        return Context::Nothing;
    }
    // The word being typed is not context.
    if let Some((Token::Word(_) | Token::StringName(_) | Token::PointName(_), span)) = tokens.last()
        && span.end == offset
    {
        tokens.pop();
    }
    // A step label at the start of the line does not count either.
    let first = match tokens.first() {
        Some((Token::Number(_), _)) => 1,
        _ => 0,
    };
    let tokens = &tokens[first..];
    match tokens {
        [] => Context::Statement,
        [.., (Token::Word(Word::Kw(Kw::Call | Kw::ReactE)), _)] => Context::Program,
        [
            (Token::Word(Word::Kw(Kw::React | Kw::ReactI)), _),
            ..,
            (Token::Comma, _),
        ] if tokens.iter().filter(|(t, _)| *t == Token::Comma).count() == 1 => Context::Program,
        [.., (Token::Word(Word::Kw(Kw::Goto)), _)] => Context::Label,
        [
            (Token::Word(Word::Kw(Kw::If)), _),
            ..,
            (Token::Word(Word::Kw(Kw::Then)), _),
        ] => Context::Label,
        [(Token::Word(Word::Kw(Kw::Grasp)), _), .., (Token::Comma, _)] => Context::Label,
        _ => Context::Expression,
    }
}

/// The completion items at `offset` of `uri`.
pub fn complete(modules: &Modules, uri: &Uri, offset: usize) -> Vec<CompletionItem> {
    let Some(analysis) = modules
        .iter()
        .find(|(u, _)| u == uri)
        .map(|(_, a)| a.as_ref())
    else {
        return Vec::new();
    };
    let mut items = Vec::new();
    match context(analysis, offset) {
        Context::Nothing => {}
        Context::Statement => {
            for (word, usage, summary) in STATEMENTS {
                items.push(item(word, CompletionItemKind::KEYWORD, usage, summary));
            }
            for kw in [Kw::Else, Kw::End, Kw::Value, Kw::Any, Kw::Until] {
                items.push(item(kw.as_str(), CompletionItemKind::KEYWORD, "", ""));
            }
            variables(modules, analysis, offset, &mut items);
        }
        Context::Program => programs(modules, &mut items),
        Context::Label => {
            if let Some(program) = analysis.index.program_at(offset) {
                for label in &program.labels {
                    let (line, text) = line_text(analysis, label.span.start);
                    items.push(item(
                        &label.value.to_string(),
                        CompletionItemKind::REFERENCE,
                        &format!("line {line}"),
                        text,
                    ));
                }
            }
        }
        Context::Expression => {
            for builtin in Builtin::ALL {
                let signature = signature_label(builtin.doc()).unwrap_or(builtin.name());
                items.push(item(
                    builtin.name(),
                    CompletionItemKind::FUNCTION,
                    signature,
                    builtin.doc(),
                ));
            }
            for kw in [Kw::True, Kw::False, Kw::On, Kw::Off] {
                items.push(item(kw.as_str(), CompletionItemKind::CONSTANT, "", ""));
            }
            for kw in [
                Kw::And,
                Kw::Or,
                Kw::Xor,
                Kw::Not,
                Kw::Mod,
                Kw::Band,
                Kw::Bor,
                Kw::Bxor,
                Kw::Then,
                Kw::To,
                Kw::Step,
                Kw::Do,
                Kw::Of,
                Kw::By,
                Kw::Until,
            ] {
                items.push(item(kw.as_str(), CompletionItemKind::KEYWORD, "", ""));
            }
            variables(modules, analysis, offset, &mut items);
        }
    }
    items
}

fn item(label: &str, kind: CompletionItemKind, detail: &str, doc: &str) -> CompletionItem {
    CompletionItem {
        label: label.to_string(),
        kind: Some(kind),
        detail: (!detail.is_empty()).then(|| detail.to_string()),
        documentation: (!doc.is_empty()).then(|| {
            Documentation::MarkupContent(MarkupContent {
                kind: MarkupKind::Markdown,
                value: doc.to_string(),
            })
        }),
        ..CompletionItem::default()
    }
}

fn line_text(analysis: &Analysis, offset: usize) -> (usize, &str) {
    let line = analysis.lines.line_of(offset);
    let start = analysis.lines.line_start(line);
    let end = analysis.lines.line_start(line + 1).min(analysis.text.len());
    (line + 1, analysis.text[start..end].trim())
}

fn programs(modules: &Modules, items: &mut Vec<CompletionItem>) {
    let mut seen = std::collections::HashSet::new();
    for (_, analysis) in modules {
        for program in &analysis.index.programs {
            if seen.insert(program.name.key.clone()) {
                items.push(item(
                    &program.name.text,
                    CompletionItemKind::FUNCTION,
                    &program.signature(),
                    program.comment.as_deref().unwrap_or(""),
                ));
            }
        }
    }
}

/// The program's own variables, then every global of the workspace (data entries, GLOBAL
/// declarations, names programs use without declaring them).
fn variables(
    modules: &Modules,
    analysis: &Analysis,
    offset: usize,
    items: &mut Vec<CompletionItem>,
) {
    let mut names: BTreeMap<String, (String, String)> = BTreeMap::new();
    if let Some(program) = analysis.index.program_at(offset) {
        for occurrence in &program.occurrences {
            if let Some(role) = program.locals.get(&occurrence.key) {
                let detail = match role {
                    Role::Param => "parameter".to_string(),
                    Role::Declare(class, _) => format!("{class:?} variable").to_uppercase(),
                    _ => "variable".to_string(),
                };
                names
                    .entry(occurrence.key.clone())
                    .or_insert_with(|| (occurrence.span.text(&analysis.text).to_string(), detail));
            }
        }
    }
    for (_, other) in modules {
        for entry in &other.index.data {
            let detail = format!(
                "{} in {}",
                value_kind(&entry.value),
                section_name(entry.kind)
            );
            names
                .entry(entry.name.key.clone())
                .or_insert_with(|| (entry.name.text.clone(), detail));
        }
        for program in &other.index.programs {
            for occurrence in &program.occurrences {
                if !program.is_local(&occurrence.key) {
                    let text = occurrence.span.text(&other.text).to_string();
                    names
                        .entry(occurrence.key.clone())
                        .or_insert_with(|| (text, "global variable".to_string()));
                }
            }
        }
    }
    for (_, (text, detail)) in names {
        let kind = if detail.contains(section_name(DataKind::Locations)) {
            CompletionItemKind::CONSTANT
        } else {
            CompletionItemKind::VARIABLE
        };
        items.push(item(&text, kind, &detail, ""));
    }
}

/// The usage in a built-in's doc line: `` `SIN(deg)` `` → `SIN(deg)`.
fn signature_label(doc: &str) -> Option<&str> {
    let rest = doc.strip_prefix('`')?;
    rest.split('`').next()
}

/// Splits `NAME(a, b, c)` into its parameters.
fn parameters(label: &str) -> Vec<String> {
    let Some(open) = label.find('(') else {
        return Vec::new();
    };
    let inner = label[open + 1..].trim_end_matches(')');
    if inner.trim().is_empty() {
        return Vec::new();
    }
    inner.split(", ").map(str::to_string).collect()
}

fn signature(label: String, params: Vec<String>, doc: &str, active: usize) -> SignatureHelp {
    let parameters: Vec<ParameterInformation> = params
        .into_iter()
        .map(|param| ParameterInformation {
            label: ParameterLabel::Simple(param),
            documentation: None,
        })
        .collect();
    let active = if parameters.is_empty() {
        0
    } else {
        active.min(parameters.len() - 1)
    };
    SignatureHelp {
        signatures: vec![SignatureInformation {
            label,
            documentation: (!doc.is_empty()).then(|| {
                Documentation::MarkupContent(MarkupContent {
                    kind: MarkupKind::Markdown,
                    value: doc.to_string(),
                })
            }),
            parameters: Some(parameters),
            active_parameter: Some(active as u32),
        }],
        active_signature: Some(0),
        active_parameter: Some(active as u32),
    }
}

/// Signature help at `offset`: the function or CALLed program whose parentheses the cursor is
/// in, else the statement the line starts with.
pub fn signature_help(modules: &Modules, uri: &Uri, offset: usize) -> Option<SignatureHelp> {
    let analysis = modules.iter().find(|(u, _)| u == uri)?.1.as_ref();
    analysis.index.program_at(offset)?;
    let (_, tokens) = line_prefix(analysis, offset);
    if matches!(
        tokens.last(),
        Some((Token::Comment(_) | Token::UnterminatedStr(_), _))
    ) {
        return None;
    }
    // The innermost open parenthesis, and the commas after it at its level.
    let mut depth = 0usize;
    let mut commas = 0usize;
    let mut by = false;
    for (index, (token, _)) in tokens.iter().enumerate().rev() {
        match token {
            Token::RParen | Token::RBracket => depth += 1,
            Token::LBracket if depth > 0 => depth -= 1,
            Token::LBracket => {
                commas = 0;
                by = false;
            }
            Token::LParen if depth > 0 => depth -= 1,
            Token::LParen => {
                let callee = index.checked_sub(1).map(|before| tokens[before].0);
                let called_by = index.checked_sub(2).map(|before| tokens[before].0);
                return call_signature(modules, callee?, called_by, commas + usize::from(by));
            }
            Token::Comma if depth == 0 => commas += 1,
            Token::Word(Word::Kw(Kw::By)) if depth == 0 => by = true,
            _ => {}
        }
    }
    // No open parenthesis: the statement's usage.
    let first = match tokens.first() {
        Some((Token::Number(_), _)) => tokens.get(1),
        other => other,
    };
    let Some((Token::Word(Word::Kw(kw)), span)) = first else {
        return None;
    };
    if span.end >= offset {
        return None;
    }
    let (_, usage, summary) = STATEMENTS.iter().find(|(word, ..)| *word == kw.as_str())?;
    let commas = tokens.iter().filter(|(t, _)| *t == Token::Comma).count();
    let operands = usage
        .split_once(' ')
        .map(|(_, rest)| rest.split(", ").map(str::to_string).collect())
        .unwrap_or_default();
    Some(signature(usage.to_string(), operands, summary, commas))
}

fn call_signature(
    modules: &Modules,
    callee: Token<'_>,
    called_by: Option<Token<'_>>,
    active: usize,
) -> Option<SignatureHelp> {
    let name = match callee {
        Token::Word(Word::Name(name)) | Token::StringName(name) | Token::PointName(name) => name,
        Token::Word(Word::Kw(kw)) => kw.as_str(),
        _ => return None,
    };
    if matches!(called_by, Some(Token::Word(Word::Kw(Kw::Call)))) {
        let key = name.to_ascii_lowercase();
        let program = modules
            .iter()
            .flat_map(|(_, analysis)| analysis.index.programs.iter())
            .find(|program| program.name.key == key)?;
        let params = program
            .params
            .iter()
            .map(|param| format!("{}{}", param.name.text, if param.array { "[]" } else { "" }))
            .collect();
        return Some(signature(
            format!("CALL {}", program.signature()),
            params,
            program.comment.as_deref().unwrap_or(""),
            active,
        ));
    }
    let builtin = Builtin::lookup(name)?;
    let label = signature_label(builtin.doc()).unwrap_or(builtin.name());
    Some(signature(
        label.to_string(),
        parameters(label),
        builtin.doc(),
        active,
    ))
}
