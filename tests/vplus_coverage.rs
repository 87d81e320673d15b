//! How much of the V+ Language Reference Guide's keyword index RPL runs, accepts without an
//! effect, ignores with a warning, refuses, or does not know — decided for every keyword of
//! `tests/vplus/reference_keywords.tsv` by RPL's own tables and parser, never by a list kept
//! here: a program instruction is parsed in a probe program (the parser's unsupported and
//! ignored statement tables decide between a warning and a runtime error), a function is looked
//! up in the interpreter's function table, a switch or parameter in the controller's tables.
//!
//! The README's coverage table and `docs/vplus_coverage.md` are this test's output: it fails
//! when they differ from what the code does now. `RPL_BLESS=1 cargo test --test vplus_coverage`
//! rewrites both.

use std::collections::BTreeMap;
use std::path::PathBuf;

use rpl::ast::ExprKind;
use rpl::lexer::Kw;
use rpl::parser::{
    Code, IGNORED_STATEMENTS, MODIFIER_WORDS, UNSUPPORTED_FUNCTIONS, UNSUPPORTED_STATEMENTS,
};
use rpl::sim::system::{PARAMETERS, SWITCHES, SwitchUse};

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Support {
    /// Executed, its effect simulated.
    Runs,
    /// Accepted and kept (SWITCH(), PARAMETER() read it back), no effect in the simulation.
    Kept,
    /// Loads with a warning; running it does nothing.
    Ignored,
    /// Loads with a warning; running it is a runtime error at its span.
    Refused,
    /// A syntax error.
    Unknown,
}

const SUPPORTS: [(Support, &str); 5] = [
    (Support::Runs, "runs"),
    (Support::Kept, "kept, no effect"),
    (Support::Ignored, "ignored (warning)"),
    (Support::Refused, "refused (warning; runtime error)"),
    (Support::Unknown, "unknown (syntax error)"),
];

/// The guide's types, in the order the tables list them.
const TYPES: [(&str, &str); 10] = [
    ("PI", "program instructions"),
    ("RF", "real-valued functions"),
    ("SF", "string functions"),
    ("TF", "transformation functions"),
    ("PF", "precision-point functions"),
    ("O", "operators"),
    ("S", "system switches"),
    ("P", "system parameters"),
    ("CF", "conversion factors"),
    ("K", "keywords"),
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn instruction(keyword: &str) -> Support {
    // `IF GOTO`, `IF... THEN`: the instruction's first word.
    let word = keyword
        .split(' ')
        .next()
        .unwrap_or(keyword)
        .trim_end_matches('.');
    let upper = word.to_ascii_uppercase();
    if UNSUPPORTED_STATEMENTS.contains(&upper.as_str()) {
        return if IGNORED_STATEMENTS.contains(&upper.as_str()) {
            Support::Ignored
        } else {
            Support::Refused
        };
    }
    let probe = format!(".PROGRAM probe()\n    {word}\n.END\n");
    let parse = rpl::parser::parse(&probe);
    if parse
        .diagnostics
        .iter()
        .any(|d| d.code == Code::UnknownStatement)
    {
        Support::Unknown
    } else {
        Support::Runs
    }
}

fn function(keyword: &str) -> Support {
    if rpl::interp::functions::lookup(keyword).is_some() {
        return Support::Runs;
    }
    if UNSUPPORTED_FUNCTIONS
        .iter()
        .any(|f| f.eq_ignore_ascii_case(keyword))
    {
        return Support::Refused;
    }
    // TRUE, FALSE, ON, OFF, PI: constants of the expression grammar.
    match rpl::parser::parse_expression(keyword) {
        (Some(expr), errors) if errors.is_empty() && matches!(expr.kind, ExprKind::Constant(_)) => {
            Support::Runs
        }
        _ => Support::Unknown,
    }
}

fn operator(keyword: &str) -> Support {
    let binary = format!("1 {keyword} 2");
    let unary = format!("{keyword} 1");
    let parses = |text: &str| {
        let (expr, errors) = rpl::parser::parse_expression(text);
        expr.is_some() && errors.is_empty()
    };
    if parses(&binary) || parses(&unary) {
        Support::Runs
    } else {
        Support::Unknown
    }
}

fn switch(keyword: &str) -> Support {
    match SWITCHES.iter().find(|s| s.name == keyword) {
        Some(info) => match info.effect {
            SwitchUse::Modelled(_) => Support::Runs,
            SwitchUse::Flag(_) => Support::Kept,
        },
        None => Support::Unknown,
    }
}

fn parameter(keyword: &str) -> Support {
    match PARAMETERS.iter().find(|p| p.name == keyword) {
        Some(info) => match info.effect {
            SwitchUse::Modelled(_) => Support::Runs,
            SwitchUse::Flag(_) => Support::Kept,
        },
        None => Support::Unknown,
    }
}

fn classify(keyword: &str, kind: &str) -> Support {
    match kind {
        "PI" => instruction(keyword),
        "RF" | "SF" | "TF" | "PF" => function(keyword),
        "O" => operator(keyword),
        "S" => switch(keyword),
        "P" => parameter(keyword),
        "CF" | "K" => {
            if Kw::from_word(keyword).is_some() || MODIFIER_WORDS.contains(&keyword) {
                Support::Runs
            } else {
                Support::Unknown
            }
        }
        other => panic!("type {other} of {keyword} is not one of the guide's"),
    }
}

/// (type, keyword, support) for every line of the keyword index.
fn classified() -> Vec<(String, String, Support)> {
    let text = std::fs::read_to_string(root().join("tests/vplus/reference_keywords.tsv")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with("# ") && !l.trim().is_empty())
        .map(|line| {
            let (keyword, kind) = line.split_once('\t').expect("KEYWORD<TAB>TYPE");
            (
                kind.to_string(),
                keyword.to_string(),
                classify(keyword, kind),
            )
        })
        .collect()
}

fn summary_table(rows: &[(String, String, Support)]) -> String {
    let mut counts: BTreeMap<(&str, Support), usize> = BTreeMap::new();
    for (kind, _, support) in rows {
        *counts.entry((kind.as_str(), *support)).or_default() += 1;
    }
    let mut out = String::from("| V+ keywords |");
    for (_, title) in SUPPORTS {
        out += &format!(" {title} |");
    }
    out += " total |\n|---|";
    for _ in SUPPORTS {
        out += "---:|";
    }
    out += "---:|\n";
    let mut totals = [0usize; 5];
    for (kind, title) in TYPES {
        let mut line = format!("| {title} ({kind}) |");
        let mut total = 0;
        for (i, (support, _)) in SUPPORTS.iter().enumerate() {
            let n = counts.get(&(kind, *support)).copied().unwrap_or(0);
            totals[i] += n;
            total += n;
            line += &format!(" {n} |");
        }
        out += &format!("{line} {total} |\n");
    }
    out += "| **all** |";
    for n in totals {
        out += &format!(" **{n}** |");
    }
    out += &format!(" **{}** |\n", totals.iter().sum::<usize>());
    out
}

fn detail(rows: &[(String, String, Support)]) -> String {
    let mut out = String::from(
        "# V+ keyword coverage\n\n\
         Generated by `tests/vplus_coverage.rs` from RPL's own tables (`RPL_BLESS=1 cargo test \
         --test vplus_coverage` rewrites it; the test fails when it is stale). The keywords are \
         the V+ Language Reference Guide's keyword summary (Chapter 1, Tables 1-2 to 1-9), in \
         `tests/vplus/reference_keywords.tsv`.\n\n\
         - **runs**: executed, its effect simulated;\n\
         - **kept, no effect**: a switch or parameter that ENABLE/DISABLE/PARAMETER set and \
         SWITCH()/PARAMETER() read back, with nothing in the simulated cell for it to change;\n\
         - **ignored (warning)**: the loader warns, running it does nothing;\n\
         - **refused (warning; runtime error)**: the loader warns, running it is a runtime error \
         at its span (the program depends on what it would do);\n\
         - **unknown (syntax error)**: not recognised.\n\n",
    );
    out += &summary_table(rows);
    for (kind, title) in TYPES {
        out += &format!("\n## {} ({kind})\n\n", capitalise(title));
        for (support, name) in SUPPORTS {
            let words: Vec<String> = rows
                .iter()
                .filter(|(k, _, s)| k == kind && *s == support)
                .map(|(_, w, _)| format!("`{w}`"))
                .collect();
            if !words.is_empty() {
                out += &format!("- {name} ({}): {}\n", words.len(), words.join(", "));
            }
        }
    }
    out
}

fn capitalise(text: &str) -> String {
    let mut chars = text.chars();
    match chars.next() {
        Some(first) => first.to_uppercase().chain(chars).collect(),
        None => String::new(),
    }
}

const START: &str = "<!-- vplus-coverage:start (tests/vplus_coverage.rs) -->\n";
const END: &str = "<!-- vplus-coverage:end -->";

#[test]
fn the_readme_and_the_coverage_page_say_what_the_code_does() {
    let rows = classified();
    let bless = std::env::var("RPL_BLESS").is_ok_and(|v| v == "1");
    let page_path = root().join("docs/vplus_coverage.md");
    let page = detail(&rows);
    let readme_path = root().join("README.md");
    let readme = std::fs::read_to_string(&readme_path).unwrap();
    let start = readme
        .find(START)
        .expect("the README has the coverage markers")
        + START.len();
    let end = start + readme[start..].find(END).expect("the end marker");
    let table = summary_table(&rows);
    if bless {
        std::fs::write(&page_path, &page).unwrap();
        let updated = format!("{}{table}{}", &readme[..start], &readme[end..]);
        std::fs::write(&readme_path, updated).unwrap();
        return;
    }
    let on_disk = std::fs::read_to_string(&page_path).unwrap_or_default();
    assert!(
        on_disk == page,
        "docs/vplus_coverage.md is stale: RPL_BLESS=1 cargo test --test vplus_coverage\n{page}"
    );
    assert!(
        readme[start..end] == table,
        "the README's V+ coverage table is stale: RPL_BLESS=1 cargo test --test vplus_coverage\n{table}"
    );
}

#[test]
fn the_classification_follows_the_tables() {
    // One keyword per way of being handled, each checked against the table that decides it.
    assert_eq!(classify("MOVES", "PI"), Support::Runs);
    assert_eq!(classify("CALLS", "PI"), Support::Runs);
    assert_eq!(classify("IF GOTO", "PI"), Support::Runs);
    assert_eq!(classify("SINGLE", "PI"), Support::Ignored);
    assert_eq!(classify("FOPENR", "PI"), Support::Refused);
    assert_eq!(classify("GCLEAR", "PI"), Support::Unknown);
    assert_eq!(classify("$DECODE", "SF"), Support::Runs);
    assert_eq!(classify("TRUE", "RF"), Support::Runs);
    assert_eq!(classify("PENDANT", "RF"), Support::Refused);
    assert_eq!(classify("POWER", "S"), Support::Runs);
    assert_eq!(classify("HAND.TIME", "P"), Support::Runs);
    assert_eq!(classify("BAND", "O"), Support::Runs);
    assert_eq!(classify("ALWAYS", "K"), Support::Runs);
}
