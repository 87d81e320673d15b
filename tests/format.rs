//! `rpl fmt`: golden output for every statement form, idempotence and meaning preservation
//! (`parse(fmt(x)) == parse(x)` up to spans) over every program in `programs/` and `tests/`.

mod support;

use rpl::format::format_module;
use rpl::parser::parse;
use support::{program_files, without_spans};

const MESSY: &str = include_str!("fixtures/format/messy.rpl");
const MESSY_FORMATTED: &str = include_str!("fixtures/format/messy.formatted.rpl");

#[test]
fn messy_module_formats_to_the_golden_canonical_text() {
    // The golden file was checked by eye: keywords upper case, names lower case, 4-space
    // blocks (CASE arms one level in, their bodies two), labels in the indentation, one space
    // after commas, `:` unspaced, numbers shortest (-3.50 -> -3.5), data in columns.
    let formatted = format_module(MESSY).expect("the fixture has no syntax errors");
    assert_eq!(formatted, MESSY_FORMATTED);
}

#[test]
fn canonical_text_is_a_fixed_point() {
    assert_eq!(format_module(MESSY_FORMATTED).unwrap(), MESSY_FORMATTED);
}

/// The text of every comment token of `source`, in order.
fn comments(source: &str) -> Vec<String> {
    rpl::lexer::lex(source)
        .into_iter()
        .filter_map(|(token, _)| match token {
            rpl::lexer::Token::Comment(text) => Some(text.trim_end().to_string()),
            _ => None,
        })
        .collect()
}

#[test]
fn every_comment_survives_formatting_in_order() {
    // Including those the tree does not hold: on `.END` lines and on continuation lines of
    // data entries.
    let before = comments(MESSY);
    assert_eq!(before.len(), 16, "the fixture has comments everywhere");
    assert_eq!(comments(&format_module(MESSY).unwrap()), before);
}

/// Formats `source` and checks the two properties: the result parses to the same module up to
/// spans, and formatting it again changes nothing.
fn assert_meaning_preserved_and_idempotent(name: &str, source: &str) {
    let before = parse(source);
    assert!(!before.has_errors(), "{name}: fixture has syntax errors");
    let once = format_module(source).unwrap_or_else(|errors| panic!("{name}: {errors:?}"));
    let after = parse(&once);
    assert!(
        !after.has_errors(),
        "{name}: formatted text has syntax errors: {:?}\n{once}",
        after.diagnostics
    );
    // Not assert_eq: the debug texts are long; the formatted text says more.
    assert!(
        without_spans(&after.module) == without_spans(&before.module),
        "{name}: formatting changed the meaning\n{once}"
    );
    let twice = format_module(&once).unwrap();
    assert_eq!(twice, once, "{name}: formatting is not idempotent");
}

#[test]
fn every_program_file_keeps_its_meaning_and_formats_idempotently() {
    let files = program_files(&["programs", "tests"]);
    let mut checked = 0;
    for path in &files {
        let source = std::fs::read_to_string(path).unwrap();
        // Fixtures of syntax errors (for the parser's tests) cannot be formatted by design.
        if parse(&source).has_errors() {
            assert!(format_module(&source).is_err());
            continue;
        }
        assert_meaning_preserved_and_idempotent(&path.display().to_string(), &source);
        assert_eq!(
            comments(&format_module(&source).unwrap()),
            comments(&source),
            "{}: comments lost or reordered",
            path.display()
        );
        checked += 1;
    }
    // At least the format fixtures and the V+ sample module.
    assert!(checked >= 3, "only {checked} files checked: {files:?}");
}

#[test]
fn statement_forms_one_by_one_keep_their_meaning() {
    // Small snippets for forms whose layout has choices: omitted operands, labels wider than
    // the indentation, nested blocks with labels on clause lines, by-value parentheses.
    let snippets = [
        ".PROGRAM a()\n  DRAW 10,,\n  TYPE\n  TYPE ,\"x\"\n.END\n",
        ".PROGRAM a()\n12345 GOTO 12345\n  10 IF x THEN\n  20 ELSE\n 30 END\n.END\n",
        ".PROGRAM a()\nx = ((1)) + -(-2) ^ -3\ny = NOT NOT x OR x XOR x AND x\n.END\n",
        ".PROGRAM a()\nz = 1 BAND 2 BOR 3 BXOR 4 / 5 * 6 - 7\nw = a:b:c\n.END\n",
        ".PROGRAM a()\nCALL b\nCALL b()\nCALL b(x,,)\n.END\n.PROGRAM b(p, q, r)\n.END\n",
        ".PROGRAM a()\nt = HERE\nu = HERE()\nv = 1e-7 + 123456789012345678901234567890\n.END\n",
        ".PROGRAM a()\n\n\n; two blank lines above\n.END\n\n\n",
        ".REALS\n big 1e300\n small -2.5e-9\n.END\n",
    ];
    for (index, snippet) in snippets.iter().enumerate() {
        assert_meaning_preserved_and_idempotent(&format!("snippet {index}"), snippet);
    }
}

#[test]
fn labels_sit_in_the_indentation() {
    let formatted = format_module(".PROGRAM a()\n100 type 1\n12345 goto 100\n.END\n").unwrap();
    // "100" (3 characters) fits the 4-column indentation; "12345" does not: one space after.
    assert_eq!(
        formatted,
        ".PROGRAM a()\n100 TYPE 1\n12345 GOTO 100\n.END\n"
    );
}

#[test]
fn a_module_with_syntax_errors_is_refused() {
    let errors = format_module(".PROGRAM a()\nMOVE (\n.END\n").unwrap_err();
    assert!(!errors.is_empty());
    assert!(errors.iter().all(|error| error.is_error()));
}

#[test]
fn the_span_erasing_comparison_still_sees_differences() {
    let module = |source: &str| without_spans(&parse(source).module);
    // Same tree at other offsets and in other case: equal.
    assert_eq!(
        module(".PROGRAM a()\nX = 1\n.END\n"),
        module(".PROGRAM A()\n   x   =   1\n.END\n")
    );
    // A different number, operator or comment: not equal.
    assert_ne!(
        module(".PROGRAM a()\nx = 1\n.END\n"),
        module(".PROGRAM a()\nx = 2\n.END\n")
    );
    assert_ne!(
        module(".PROGRAM a()\nx = a-b\n.END\n"),
        module(".PROGRAM a()\nx = a+b\n.END\n")
    );
    assert_ne!(
        module(".PROGRAM a()\nx = 1 ; c\n.END\n"),
        module(".PROGRAM a()\nx = 1\n.END\n")
    );
}

/// Random module text: random statements, nested blocks, expressions of every operator with
/// random case and spacing. A fixed seed keeps runs reproducible.
mod random {
    use rand::Rng;

    type Rng8 = rand_chacha::ChaCha8Rng;

    const NAMES: &[&str] = &["a", "Spot", "q.init", "n_2", "$s", "#p", "jts[]"];
    const OPS: &[&str] = &[
        "+", "-", "*", "/", "^", "MOD", "band", "BOR", "bxor", "==", "<>", "<", ">", "<=", ">=",
        "=<", "=>", "AND", "or", "Xor", ":",
    ];

    fn pick<'a>(rng: &mut Rng8, items: &[&'a str]) -> &'a str {
        items[rng.random_range(0..items.len())]
    }

    fn space(rng: &mut Rng8) -> &'static str {
        pick(rng, &["", " ", "  ", "\t"])
    }

    fn recase(rng: &mut Rng8, word: &str) -> String {
        match rng.random_range(0..3) {
            0 => word.to_ascii_lowercase(),
            1 => word.to_ascii_uppercase(),
            _ => word.to_string(),
        }
    }

    pub fn expr(rng: &mut Rng8, depth: u32) -> String {
        let leaf = depth == 0 || rng.random_range(0..3) == 0;
        if leaf {
            return match rng.random_range(0..6) {
                0 => pick(
                    rng,
                    &["12", "3.50", ".5", "1e-3", "2E+5", "0", "250.910995483"],
                )
                .to_string(),
                1 => {
                    let name = pick(rng, NAMES).trim_end_matches("[]");
                    recase(rng, name)
                }
                2 => {
                    let word = pick(rng, &["TRUE", "pi", "Off", "HERE", "null", "random"]);
                    recase(rng, word)
                }
                3 => format!("\"t{}\"", pick(rng, &["", "\"\"", ";x"])),
                4 => {
                    let word = pick(rng, &["hand()", "TRIGGERED()", "force()"]);
                    recase(rng, word)
                }
                _ => format!("a[{}]", expr(rng, 0)),
            };
        }
        let s = space(rng);
        match rng.random_range(0..7) {
            0 => format!("-{s}{}", expr(rng, depth - 1)),
            1 => format!("{} {}", recase(rng, "NOT"), expr(rng, depth - 1)),
            2 => format!("({s}{}{s})", expr(rng, depth - 1)),
            3 => {
                let f = {
                    let word = pick(rng, &["SIN", "max", "TRANS", "$mid", "sig"]);
                    recase(rng, word)
                };
                let args: Vec<String> = (0..rng.random_range(1..4))
                    .map(|_| expr(rng, depth - 1))
                    .collect();
                format!("{f}({})", args.join(&format!(",{s}")))
            }
            4 => format!(
                "SHIFT({} by {},{s},{})",
                expr(rng, depth - 1),
                expr(rng, depth - 1),
                expr(rng, depth - 1)
            ),
            _ => {
                let op = pick(rng, OPS);
                // Word operators need spaces; symbols may go without.
                let s = if op.chars().all(|c| c.is_ascii_alphabetic()) {
                    " "
                } else {
                    s
                };
                let lhs = expr(rng, depth - 1);
                let op = recase(rng, op);
                format!("{lhs}{s}{op}{s}{}", expr(rng, depth - 1))
            }
        }
    }

    fn simple(rng: &mut Rng8) -> String {
        let e = |rng: &mut Rng8| expr(rng, 3);
        match rng.random_range(0..10) {
            0 => format!("x = {}", e(rng)),
            1 => format!("move {}", e(rng)),
            2 => format!("TYPE {}, , {}", e(rng), e(rng)),
            3 => format!("signal {}, -{}", e(rng), e(rng)),
            4 => format!("call prog({}, , jts[])", e(rng)),
            5 => format!("DRAW {},,{}", e(rng), e(rng)),
            6 => format!("set loc = {}", e(rng)),
            7 => format!("appros loc, {} until {}", e(rng), e(rng)),
            8 => format!("delay {}", e(rng)),
            _ => "break".to_string(),
        }
    }

    pub fn body(rng: &mut Rng8, depth: u32, out: &mut String) {
        for _ in 0..rng.random_range(1..5) {
            let indent = " ".repeat(rng.random_range(0..6));
            let label = if rng.random_range(0..8) == 0 {
                format!("{} ", rng.random_range(1..2000))
            } else {
                String::new()
            };
            let comment = if rng.random_range(0..4) == 0 {
                " ; note"
            } else {
                ""
            };
            let block = depth > 0 && rng.random_range(0..3) == 0;
            if !block {
                out.push_str(&format!("{label}{indent}{}{comment}\n", simple(rng)));
                continue;
            }
            let c = expr(rng, 2);
            match rng.random_range(0..5) {
                0 => {
                    out.push_str(&format!("{label}{indent}if {c} then{comment}\n"));
                    body(rng, depth - 1, out);
                    if rng.random_range(0..2) == 0 {
                        out.push_str("else\n");
                        body(rng, depth - 1, out);
                    }
                    out.push_str("end\n");
                }
                1 => {
                    out.push_str(&format!("{label}{indent}WHILE {c} DO\n"));
                    body(rng, depth - 1, out);
                    out.push_str(&format!("{indent}END{comment}\n"));
                }
                2 => {
                    out.push_str(&format!("{label}do\n"));
                    body(rng, depth - 1, out);
                    out.push_str(&format!("until {c}\n"));
                }
                3 => {
                    out.push_str(&format!("{label}for i = {c} to {} step -1\n", expr(rng, 1)));
                    body(rng, depth - 1, out);
                    out.push_str("end\n");
                }
                _ => {
                    out.push_str(&format!("{label}case {c} of\n"));
                    out.push_str(&format!(" value {}, {}:\n", expr(rng, 1), expr(rng, 1)));
                    body(rng, depth - 1, out);
                    out.push_str(" any\n");
                    body(rng, depth - 1, out);
                    out.push_str("end\n");
                }
            }
            if rng.random_range(0..4) == 0 {
                out.push('\n');
            }
        }
    }
}

#[test]
fn random_modules_keep_their_meaning_and_format_idempotently() {
    use rand::SeedableRng;
    let cases: usize = std::env::var("RPL_PROPTEST_CASES")
        .ok()
        .and_then(|text| text.parse().ok())
        .unwrap_or(150);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5EED_F0A7);
    let mut checked = 0;
    for case in 0..cases {
        let mut source = String::from(".program Prog(p, jts[])\n");
        random::body(&mut rng, 2, &mut source);
        source.push_str(".end\n");
        // Random text can break rules the generator does not model (label clashes are fine,
        // but e.g. a string where the parser wants a name); those cases are skipped, and most
        // must parse.
        if parse(&source).has_errors() {
            continue;
        }
        assert_meaning_preserved_and_idempotent(&format!("case {case}:\n{source}"), &source);
        checked += 1;
    }
    eprintln!("{checked} of {cases} random modules parsed and were checked");
    assert!(
        checked * 4 >= cases * 3,
        "only {checked} of {cases} random modules parsed"
    );
}

/// Trailing comments of consecutive lines start in one column, one space after the longest
/// code among them; a line without one, a blank line or a comment line ends the run, and
/// directive lines keep their comment one space after them.
#[test]
fn trailing_comments_of_consecutive_lines_line_up() {
    let source = ".PROGRAM a() ; header\nx = 1 ; one\nlonger.name = 22 ; two\nMOVE p ; three\nBREAK\ny = 3 ; alone\n\nz = 4 ; after a blank\nwhile.x = 5 ; next\n; a comment line\nw = 6 ; new run\n.END ; end\n";
    let formatted = format_module(source).unwrap();
    assert_eq!(
        formatted,
        ".PROGRAM a() ; header\n    x = 1            ; one\n    longer.name = 22 ; two\n    MOVE p           ; three\n    BREAK\n    y = 3 ; alone\n\n    z = 4       ; after a blank\n    while.x = 5 ; next\n    ; a comment line\n    w = 6 ; new run\n.END ; end\n"
    );
    assert_eq!(format_module(&formatted).unwrap(), formatted);
    // Widths count characters, not bytes.
    let wide = format_module(".PROGRAM a()\n$s = \"ñandú\" ; n\nx = 12345678 ; m\n.END\n").unwrap();
    assert!(
        wide.contains("    $s = \"ñandú\" ; n\n    x = 12345678 ; m\n"),
        "{wide}"
    );
}

/// A transformation written over two lines becomes one line; every number column of the
/// section's transformations is right-aligned at the same column.
#[test]
fn a_location_entry_is_one_line_with_aligned_columns() {
    let source = ".LOCATIONS\np.a  -1 0 0  0 1 0\n   0 0 -1  550 150 225 ; a\nlong.name 1 0 0 0 1 0 0 0 1 -12.5 0 1000 ; b\n.END\n";
    let formatted = format_module(source).unwrap();
    let lines: Vec<&str> = formatted.lines().collect();
    assert_eq!(lines.len(), 4, "{formatted}");
    // The ends of the numbers: right-aligned columns are at the same offsets in both rows.
    let ends = |line: &str| -> Vec<usize> {
        let code = line.split(';').next().unwrap().trim_end();
        let bytes = code.as_bytes();
        (1..=bytes.len())
            .filter(|&i| bytes[i - 1] != b' ' && (i == bytes.len() || bytes[i] == b' '))
            .skip(1) // the name
            .collect()
    };
    assert_eq!(ends(lines[1]).len(), 12, "{formatted}");
    assert_eq!(ends(lines[1]), ends(lines[2]), "{formatted}");
    // The comments line up too, and the meaning is kept.
    assert_eq!(lines[1].find(';'), lines[2].find(';'));
    assert!(without_spans(&parse(&formatted).module) == without_spans(&parse(source).module));
}

/// Every file under programs/ is formatted (as `.ci/run` checks with `rpl fmt --check`).
#[test]
fn every_shipped_program_is_fmt_clean() {
    let files = program_files(&["programs"]);
    assert!(files.len() >= 6, "{files:?}");
    for path in files {
        let source = std::fs::read_to_string(&path).unwrap();
        let formatted = format_module(&source).unwrap();
        assert!(formatted == source, "{} is not formatted", path.display());
    }
}
