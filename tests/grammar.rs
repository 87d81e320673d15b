//! `grammar/rpl.ebnf` is kept in step with the parser: every keyword, built-in function,
//! directive and recognised V+ statement of the parser appears in it as a terminal, every
//! word terminal in it is known to the parser, and every nonterminal is defined and used.

use std::collections::{BTreeMap, BTreeSet};

use rpl::lexer::Kw;
use rpl::parser::{
    Builtin, IO_STATEMENTS, MODE_STATEMENTS, UNSUPPORTED_STATEMENTS, VPLUS_STATEMENTS,
};

struct Grammar {
    /// Rule name -> right-hand side.
    rules: BTreeMap<String, String>,
    terminals: BTreeSet<String>,
}

fn strip_comments(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(start) = rest.find("(*") {
        out.push_str(&rest[..start]);
        let end = rest[start..]
            .find("*)")
            .map_or(rest.len(), |end| start + end + 2);
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

fn load() -> Grammar {
    let path = format!("{}/grammar/rpl.ebnf", env!("CARGO_MANIFEST_DIR"));
    let text = strip_comments(&std::fs::read_to_string(path).expect("grammar file"));
    let mut rules = BTreeMap::new();
    let mut terminals = BTreeSet::new();
    // Split into rules at `;` outside quotes and `? ... ?`.
    let mut current = String::new();
    let mut in_quote = false;
    let mut in_special = false;
    for c in text.chars() {
        match c {
            '"' if !in_special => in_quote = !in_quote,
            '?' if !in_quote => in_special = !in_special,
            ';' if !in_quote && !in_special => {
                let (lhs, rhs) = current.split_once('=').expect("rule has `=`");
                let previous = rules.insert(lhs.trim().to_string(), rhs.trim().to_string());
                assert!(previous.is_none(), "rule {} defined twice", lhs.trim());
                current.clear();
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    assert!(
        current.trim().is_empty(),
        "text after the last rule: {current}"
    );
    for rhs in rules.values() {
        for (index, part) in rhs.split('"').enumerate() {
            if index % 2 == 1 {
                terminals.insert(part.to_string());
            }
        }
    }
    Grammar { rules, terminals }
}

/// Nonterminal names used on right-hand sides (outside quotes and specials).
fn used_names(rhs: &str) -> BTreeSet<String> {
    let mut names = BTreeSet::new();
    let mut plain = String::new();
    let mut in_quote = false;
    let mut in_special = false;
    for c in rhs.chars() {
        match c {
            '"' if !in_special => in_quote = !in_quote,
            '?' if !in_quote => in_special = !in_special,
            _ if in_quote || in_special => {}
            _ => plain.push(c),
        }
        if in_quote || in_special {
            plain.push(' ');
        }
    }
    for word in plain.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')) {
        if !word.is_empty() && !word.chars().all(|c| c.is_ascii_digit()) {
            names.insert(word.to_string());
        }
    }
    names
}

#[test]
fn every_nonterminal_is_defined_and_reachable() {
    let grammar = load();
    let mut used = BTreeSet::new();
    for (name, rhs) in &grammar.rules {
        for word in used_names(rhs) {
            assert!(
                grammar.rules.contains_key(&word),
                "`{word}` used in `{name}` is not defined"
            );
            used.insert(word);
        }
    }
    // Reachability from `module`.
    let mut reached = BTreeSet::from(["module".to_string()]);
    let mut frontier = vec!["module".to_string()];
    while let Some(name) = frontier.pop() {
        for word in used_names(&grammar.rules[&name]) {
            if reached.insert(word.clone()) {
                frontier.push(word);
            }
        }
    }
    for name in grammar.rules.keys() {
        assert!(
            reached.contains(name),
            "rule `{name}` is not reachable from `module`"
        );
    }
}

#[test]
fn every_keyword_and_built_in_of_the_parser_is_in_the_grammar() {
    let grammar = load();
    for kw in Kw::ALL {
        assert!(
            grammar.terminals.contains(kw.as_str()),
            "keyword {kw} missing from the grammar"
        );
    }
    for builtin in Builtin::ALL {
        assert!(
            grammar.terminals.contains(builtin.name()),
            "built-in {} missing from the grammar",
            builtin.name()
        );
    }
    for word in UNSUPPORTED_STATEMENTS
        .iter()
        .chain(VPLUS_STATEMENTS)
        .chain(IO_STATEMENTS)
        .chain(MODE_STATEMENTS)
    {
        assert!(
            grammar.terminals.contains(*word),
            "V+ statement {word} missing from the grammar"
        );
    }
    for directive in [
        ".PROGRAM",
        ".END",
        ".LOCATIONS",
        ".REALS",
        ".DOUBLES",
        ".STRINGS",
    ] {
        assert!(grammar.terminals.contains(directive), "{directive} missing");
    }
}

#[test]
fn every_word_in_the_grammar_is_known_to_the_parser() {
    let grammar = load();
    let soft_words = [
        "ALWAYS", "MMPS", "IPS", "MONITOR", "REAL", "LOC", "DOUBLE", "SHIFT",
    ];
    let directives = [
        ".PROGRAM",
        ".END",
        ".LOCATIONS",
        ".REALS",
        ".DOUBLES",
        ".STRINGS",
    ];
    for terminal in &grammar.terminals {
        let is_word = terminal.chars().any(|c| c.is_ascii_alphabetic());
        if !is_word {
            continue;
        }
        let known = Kw::from_word(terminal).is_some()
            || Builtin::lookup(terminal).is_some()
            || UNSUPPORTED_STATEMENTS.contains(&terminal.as_str())
            || MODE_STATEMENTS.contains(&terminal.as_str())
            || VPLUS_STATEMENTS.contains(&terminal.as_str())
            || IO_STATEMENTS.contains(&terminal.as_str())
            || soft_words.contains(&terminal.as_str())
            || directives.contains(&terminal.as_str());
        assert!(
            known,
            "grammar terminal {terminal:?} is unknown to the parser"
        );
    }
}

#[test]
fn statement_keywords_in_the_grammar_parse_as_statements() {
    // Each statement keyword the grammar lists under `statement` starts a line the parser
    // accepts without an "unknown statement" diagnostic.
    for kw in Kw::ALL.iter().filter(|kw| kw.starts_statement()) {
        let line = format!("{} x", kw.as_str());
        let (_, diagnostics) = rpl::parser::parse_statement_line(&line);
        assert!(
            diagnostics
                .iter()
                .all(|d| d.code.as_str() != "rpl::syntax::unknown_statement"),
            "{line}"
        );
    }
}
