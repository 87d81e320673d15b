//! Hover: the HELP text of statements, functions and monitor words; a program's header; a step
//! label's line; a variable's scope, static type and assignments; a location's pose as
//! `TRANS(x, y, z, yaw, pitch, roll)` and, for the workspace's robot, whether it is reachable
//! and in which configurations.

use lsp_types::Uri;

use super::index::Role;
use super::navigation::{Modules, section_name, value_kind};
use super::symbols::{Hit, Symbol, hit_at, places};
use super::workspace::Analysis;
use crate::ast::{DataValue, Item, Sigil, Span};
use crate::geometry::to_trans;
use crate::interp::data::pose_from_stored;
use crate::kinematics::{IkSolution, forward, solve_all};
use crate::lexer::Kw;
use crate::monitor::command::COMMANDS;
use crate::monitor::help::STATEMENTS;
use crate::parser::{Builtin, UNSUPPORTED_FUNCTIONS, UNSUPPORTED_STATEMENTS};
use crate::robot::Robot;

/// At most this many assignment lines are listed.
const MAX_LISTED: usize = 8;

/// The hover text (Markdown) at `offset` of module `uri`, and the span it is about.
pub fn hover(
    modules: &Modules,
    uri: &Uri,
    offset: usize,
    robot: Option<&Robot>,
) -> Option<(String, Span)> {
    let analysis = modules.iter().find(|(u, _)| u == uri)?.1.as_ref();
    let hit = hit_at(uri, &analysis.text, analysis, offset)?;
    let span = hit.span();
    let text = match hit {
        Hit::Keyword(kw, _) => keyword(kw)?,
        Hit::Function(builtin, _) => function(builtin),
        Hit::Word(word, _) => word_help(&word)?,
        Hit::Symbol(symbol, _) => match &symbol {
            Symbol::Program(key) => program(modules, key)?,
            Symbol::Label { program, value, .. } => label(analysis, *program, *value),
            Symbol::Local { .. } | Symbol::Global(_) => {
                variable(modules, uri, analysis, offset, &symbol, robot)
            }
        },
    };
    Some((text, span))
}

fn code(text: &str) -> String {
    format!("```rpl\n{text}\n```\n")
}

/// A statement keyword's or monitor command's HELP entry; functions spelled as keywords
/// (`HERE`, `NULL`, `PI`).
fn keyword(kw: Kw) -> Option<String> {
    let mut text = String::new();
    if let Some((_, usage, summary)) = STATEMENTS.iter().find(|(word, ..)| *word == kw.as_str()) {
        text.push_str(&code(usage));
        text.push_str(summary);
        text.push_str(" (statement)\n");
    }
    if let Some(builtin) = Builtin::lookup(kw.as_str()) {
        if !text.is_empty() {
            text.push_str("\n---\n");
        }
        text.push_str(&function(builtin));
    }
    if let Some((_, word, usage, summary)) =
        COMMANDS.iter().find(|(_, word, ..)| *word == kw.as_str())
    {
        if !text.is_empty() {
            text.push_str("\n---\n");
        }
        text.push_str(&format!(
            "{}{summary} (monitor command `{word}`)\n",
            code(usage)
        ));
    }
    if text.is_empty() {
        text = operator_word(kw)?.to_string();
    }
    Some(text)
}

fn operator_word(kw: Kw) -> Option<&'static str> {
    Some(match kw {
        Kw::And => "`a AND b`: logical and (true = -1)",
        Kw::Or => "`a OR b`: logical or",
        Kw::Xor => "`a XOR b`: logical exclusive or",
        Kw::Not => "`NOT c`: logical negation",
        Kw::Bor => "`a BOR b`: bitwise or",
        Kw::Bxor => "`a BXOR b`: bitwise exclusive or",
        Kw::Band => "`a BAND b`: bitwise and",
        Kw::Mod => "`a MOD b`: remainder",
        Kw::True | Kw::On => "`TRUE`, `ON`: -1",
        Kw::False | Kw::Off => "`FALSE`, `OFF`: 0",
        Kw::Then => "`IF c THEN ... [ELSE ...] END`, or `IF c THEN label`",
        Kw::Else | Kw::End => "closes or divides an IF, WHILE, FOR or CASE block",
        Kw::To | Kw::Step => "`FOR i = a TO b [STEP s] ... END`",
        Kw::Of | Kw::Value | Kw::Any => "`CASE e OF VALUE v1, v2: ... ANY ... END`",
        Kw::By => "`SHIFT(t BY dx, dy, dz)`",
        Kw::Until => "`DO ... UNTIL c`, or a guarded motion `MOVE p UNTIL c`",
        _ => return None,
    })
}

fn function(builtin: Builtin) -> String {
    let (min, max) = builtin.arity();
    let count = match max {
        Some(max) if max == min => format!("{min} argument{}", if min == 1 { "" } else { "s" }),
        Some(max) => format!("{min} to {max} arguments"),
        None => format!("{min} or more arguments"),
    };
    format!("{} (function, {count})\n", builtin.doc())
}

fn word_help(word: &str) -> Option<String> {
    let upper = word.to_ascii_uppercase();
    if let Some((_, word, usage, summary)) = COMMANDS.iter().find(|(_, w, ..)| *w == upper) {
        return Some(format!(
            "{}{summary} (monitor command `{word}`)\n",
            code(usage)
        ));
    }
    if UNSUPPORTED_STATEMENTS.contains(&upper.as_str()) {
        return Some(format!(
            "`{upper}`: a V+ statement RPL recognises but does not execute; the module loads and \
             the statement is skipped\n"
        ));
    }
    if UNSUPPORTED_FUNCTIONS.contains(&upper.as_str()) {
        return Some(format!("`{upper}`: a V+ function RPL does not provide\n"));
    }
    None
}

fn program(modules: &Modules, key: &str) -> Option<String> {
    let mut text = String::new();
    for (uri, analysis) in modules {
        for info in analysis.index.programs.iter().filter(|p| p.name.key == key) {
            if !text.is_empty() {
                text.push_str("\n---\n");
            }
            let mut header = format!(".PROGRAM {}", info.signature());
            if let Some(comment) = &info.comment {
                header.push_str("   ");
                header.push_str(comment);
            }
            text.push_str(&code(&header));
            let line = analysis.lines.line_of(info.name.span.start) + 1;
            text.push_str(&format!("defined in `{}`, line {line}\n", file_name(uri)));
        }
    }
    if text.is_empty() { None } else { Some(text) }
}

fn file_name(uri: &Uri) -> String {
    let text = uri.as_str();
    text.rsplit('/').next().unwrap_or(text).to_string()
}

fn line_text(analysis: &Analysis, offset: usize) -> (usize, &str) {
    let line = analysis.lines.line_of(offset);
    let start = analysis.lines.line_start(line);
    let end = analysis.lines.line_start(line + 1).min(analysis.text.len());
    (line + 1, analysis.text[start..end].trim())
}

fn label(analysis: &Analysis, program: usize, value: u32) -> String {
    let info = &analysis.index.programs[program];
    let mut text = format!("step label `{value}` of program `{}`\n", info.name.text);
    for label in info.labels.iter().filter(|l| l.value == value) {
        let (line, source) = line_text(analysis, label.span.start);
        text.push_str(&format!("\nline {line}: `{source}`\n"));
    }
    if !info.labels.iter().any(|l| l.value == value) {
        text.push_str("\nno step of this program has this label\n");
    }
    text
}

fn variable(
    modules: &Modules,
    uri: &Uri,
    analysis: &Analysis,
    offset: usize,
    symbol: &Symbol,
    robot: Option<&Robot>,
) -> String {
    let (key, scope) = match symbol {
        Symbol::Local { program, key, .. } => {
            let info = &analysis.index.programs[*program];
            let scope = match info.locals.get(key) {
                Some(Role::Param) => format!("parameter of `{}`", info.name.text),
                Some(Role::Declare(class, _)) => {
                    format!("{} variable of `{}`", class_word(*class), info.name.text)
                }
                _ => format!("variable of `{}`", info.name.text),
            };
            (key.clone(), scope)
        }
        Symbol::Global(key) => (key.clone(), "global variable".to_string()),
        _ => return String::new(),
    };
    let name = crate::ast::Name::new(&key, Span::default());
    let all = places(symbol, modules);
    let written = all
        .iter()
        .find(|place| place.uri == *uri && place.span.start <= offset && offset <= place.span.end)
        .map(|place| place.span.text(&analysis.text).to_string())
        .unwrap_or(key.clone());
    let mut text = code(&written);
    let ty = type_of(modules, uri, analysis, offset, &name, symbol);
    text.push_str(&format!(
        "{scope}{}\n",
        ty.map(|ty| format!(", {ty}")).unwrap_or_default()
    ));
    // Data entries: their values, and a location's pose and reach.
    for (entry_uri, entry_analysis) in modules {
        for entry in entry_analysis.index.data_entries(&key) {
            let line = entry_analysis.lines.line_of(entry.span.start) + 1;
            text.push_str(&format!(
                "\n{} in `{}` of `{}`, line {line}\n",
                value_kind(&entry.value),
                section_name(entry.kind),
                file_name(entry_uri)
            ));
            text.push_str(&data_value(&entry.value, robot));
        }
    }
    let assignments: Vec<&super::symbols::Place> = all
        .iter()
        .filter(|place| matches!(place.role, Some(Role::Write | Role::ByReference)))
        .collect();
    if !assignments.is_empty() {
        text.push_str("\nassigned at:\n");
        for place in assignments.iter().take(MAX_LISTED) {
            let Some(place_analysis) = modules.iter().find(|(u, _)| *u == place.uri) else {
                continue;
            };
            let place_analysis = &place_analysis.1;
            let (line, source) = line_text(place_analysis, place.span.start);
            let via = if place.role == Some(Role::ByReference) {
                " (passed to a CALL by reference)"
            } else {
                ""
            };
            let file = if place.uri == *uri {
                String::new()
            } else {
                format!("`{}` ", file_name(&place.uri))
            };
            text.push_str(&format!("- {file}line {line}: `{source}`{via}\n"));
        }
        if assignments.len() > MAX_LISTED {
            text.push_str(&format!(
                "- ... and {} more\n",
                assignments.len() - MAX_LISTED
            ));
        }
    } else if !all
        .iter()
        .any(|place| place.definition && place.role.is_none())
    {
        text.push_str("\nnot assigned in the workspace's modules\n");
    }
    text
}

fn class_word(class: crate::ast::DeclClass) -> &'static str {
    match class {
        crate::ast::DeclClass::Auto => "AUTO",
        crate::ast::DeclClass::Local => "LOCAL",
        crate::ast::DeclClass::Global => "GLOBAL",
    }
}

/// The static type: from the prefix, else as the checks infer it in the program at `offset`,
/// else from a data section entry.
fn type_of(
    modules: &Modules,
    uri: &Uri,
    analysis: &Analysis,
    offset: usize,
    name: &crate::ast::Name,
    symbol: &Symbol,
) -> Option<&'static str> {
    match name.sigil {
        Sigil::String => return Some("a string"),
        Sigil::PrecisionPoint => return Some("a precision point"),
        Sigil::None => {}
    }
    let program = analysis
        .parse
        .module
        .items
        .iter()
        .filter_map(|item| match item {
            Item::Program(program) => Some(program),
            _ => None,
        })
        .find(|program| {
            program.span.start <= offset && offset <= program.span.end.max(program.header_span.end)
        });
    if let Some(program) = program
        && let Some((_, ty)) = crate::check::variable_types(&analysis.parse.module, program)
            .into_iter()
            .find(|(key, _)| *key == name.key)
    {
        return Some(ty);
    }
    if let Symbol::Global(key) = symbol {
        for (_, other) in modules {
            if let Some(entry) = other.index.data_entries(key).next() {
                return Some(match entry.value {
                    DataValue::Transformation(_) => "a transformation",
                    DataValue::PrecisionPoint(_) => "a precision point",
                    DataValue::Real(_) => "a real",
                    DataValue::String(_) => "a string",
                    DataValue::Error => continue,
                });
            }
        }
    }
    let _ = uri;
    None
}

/// A number for display: 3 decimals at most, trailing zeros dropped, never `-0`.
pub fn short(value: f64) -> String {
    let text = crate::cli::output::fixed(value, 3);
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    if text == "-0" { "0".to_string() } else { text }
}

fn list(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| short(*v))
        .collect::<Vec<_>>()
        .join(", ")
}

fn data_value(value: &DataValue, robot: Option<&Robot>) -> String {
    match value {
        DataValue::Transformation(numbers) => {
            let pose = pose_from_stored(numbers);
            let mut text = code(&format!("TRANS({})", list(&to_trans(&pose))));
            if let Some(robot) = robot {
                text.push_str(&reach(robot, solve_all(robot, &pose)));
            }
            text
        }
        DataValue::PrecisionPoint(joints) => {
            let mut text = code(&format!("#PPOINT({})", list(joints)));
            if let Some(robot) = robot {
                text.push_str(&precision_point(robot, joints));
            }
            text
        }
        DataValue::Real(value) => code(&crate::format::number(*value)),
        DataValue::String(value) => code(&format!("\"{}\"", value.replace('"', "\"\""))),
        DataValue::Error => String::new(),
    }
}

fn reach(robot: &Robot, answer: Result<Vec<IkSolution>, crate::kinematics::IkError>) -> String {
    match answer {
        Ok(solutions) => {
            let mut text = format!(
                "reachable by `{}` in {} configuration{} (no TOOL or BASE set):\n",
                robot.name,
                solutions.len(),
                if solutions.len() == 1 { "" } else { "s" }
            );
            for solution in &solutions {
                let config = solution
                    .config
                    .map(|config| config.labels().join(" "))
                    .unwrap_or_else(|| "solution".to_string());
                text.push_str(&format!("- {config}: joints {}\n", list(&solution.joints)));
            }
            text
        }
        Err(err) => format!("**not reachable** by `{}`: {err}\n", robot.name),
    }
}

fn precision_point(robot: &Robot, joints: &[f64]) -> String {
    if joints.len() != robot.dof() {
        return format!(
            "**not for** `{}`: {} joint values for its {} joints\n",
            robot.name,
            joints.len(),
            robot.dof()
        );
    }
    let outside: Vec<String> = robot
        .joints
        .iter()
        .zip(joints)
        .enumerate()
        .filter(|(_, (joint, value))| **value < joint.limits[0] || **value > joint.limits[1])
        .map(|(index, (joint, value))| {
            format!(
                "joint {} at {} is outside [{}, {}]",
                index + 1,
                short(*value),
                short(joint.limits[0]),
                short(joint.limits[1])
            )
        })
        .collect();
    if !outside.is_empty() {
        return format!(
            "**out of the limits** of `{}`: {}\n",
            robot.name,
            outside.join("; ")
        );
    }
    let pose = forward(robot, joints);
    let config = crate::kinematics::configuration(robot, joints)
        .map(|config| format!(", {}", config.labels().join(" ")))
        .unwrap_or_default();
    format!(
        "within the limits of `{}`{config}; the tool is at `TRANS({})`\n",
        robot.name,
        list(&to_trans(&pose))
    )
}
