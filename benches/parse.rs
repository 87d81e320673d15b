//! Parser speed: throughput on typical program text (target >= 20 MB/s), a 10,000-line
//! module through the `--syntax-only` path (target < 100 ms), and the static checks of a
//! generated 40,000-line program with 8,000 variables (target <= 100 ms; the 10,000-line,
//! 2,000-variable one beside it shows the growth).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

/// A typical program: motions, settings, I/O, expressions, blocks, comments.
const PROGRAM: &str = r#".PROGRAM pick.place(src, dst, $mode)   ; pick a part and place it
    AUTO REAL tries, i
    AUTO $msg
    tries = 0
    SPEED 100 ALWAYS
    ACCEL 80, 60
10  APPRO src, 50
    MOVES src
    GRASP 5, 90
    DEPARTS 50
    IF $mode == "stack" THEN
        FOR i = 1 TO 3 STEP 1
            APPRO SHIFT(dst BY 0, 0, i * 25), 50
            MOVES dst:TRANS(0, 0, -i * 25, 0, 0, 0) UNTIL FORCE() > 5 OR SIG(1001)
            OPENI
            DEPARTS 50
        END
    ELSE
        MOVE dst
        OPENI
    END
    CASE tries OF
        VALUE 0:
            TYPE "first try"
        VALUE 1, 2:
            TYPE "retry ", tries
        ANY
            FAIL "too many retries"
    END
    SIGNAL -99, 100
    WAIT SIG(1001) AND NOT SIG(1002)
    RETURN
90  tries = tries + 1
    IF tries < 3 THEN 10
    FAIL "part not found"
.END
"#;

fn module_of_lines(lines: usize) -> String {
    let mut text = String::new();
    let mut copy = 0;
    while text.lines().count() < lines {
        text.push_str(&PROGRAM.replace("pick.place(", &format!("pick.place{copy}(")));
        copy += 1;
    }
    text
}

/// A generated program of the shape code generators write: one program of `lines` lines with
/// `variables` AUTO reals, each assigned once at the start, then assignments, IF/ELSE blocks,
/// WHILE loops and TYPE lines reading them, with a forward `IF ... THEN label` every 50 lines.
fn generated_program(lines: usize, variables: usize) -> String {
    let mut out = vec![".PROGRAM generated()".to_string()];
    for first in (0..variables).step_by(10) {
        let names: Vec<String> = (first..(first + 10).min(variables))
            .map(|i| format!("v{i}"))
            .collect();
        out.push(format!("    AUTO REAL {}", names.join(", ")));
    }
    for i in 0..variables {
        out.push(format!("    v{i} = {i}"));
    }
    let mut i = 0;
    let mut label = 100;
    while out.len() < lines - 1 {
        let v = i % variables;
        let a = (v * 7 + 3) % variables;
        let b = (v * 13 + 5) % variables;
        match i % 5 {
            0 => out.push(format!("    v{v} = v{a} + v{b} * 2")),
            1 => out.extend([
                format!("    IF v{a} > v{b} THEN"),
                format!("        v{v} = v{a} - 1"),
                "    ELSE".to_string(),
                format!("        v{v} = v{b} + 1"),
                "    END".to_string(),
            ]),
            2 => out.extend([
                format!("    WHILE v{v} < 10 DO"),
                format!("        v{v} = v{v} + v{a}"),
                "    END".to_string(),
            ]),
            3 if i % 50 == 3 => {
                out.push(format!("    IF v{a} > 100 THEN {label}"));
                out.push(format!("    TYPE v{v}"));
                out.push(format!("{label} v{v} = v{b}"));
                label += 1;
            }
            _ => out.push(format!("    TYPE v{v}, v{a}")),
        }
        i += 1;
    }
    out.push(".END".to_string());
    out.join("\n") + "\n"
}

fn static_check_benches(c: &mut Criterion) {
    let mut group = c.benchmark_group("static_checks");
    for (lines, variables) in [(10_000, 2_000), (40_000, 8_000)] {
        let source = generated_program(lines, variables);
        let parse = rpl::parser::parse(&source);
        assert!(parse.diagnostics.is_empty(), "the generated program parses");
        assert!(
            rpl::check::check_module(&parse.module).is_empty(),
            "every variable is assigned before it is read"
        );
        // A read before any assignment is still found at that scale: one more AUTO variable,
        // read at the end and assigned nowhere.
        let broken = source
            .replacen("    AUTO REAL ", "    AUTO REAL w\n    AUTO REAL ", 1)
            .replace(".END\n", "    TYPE w\n.END\n");
        let broken = rpl::parser::parse(&broken);
        let found = rpl::check::check_module(&broken.module);
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].code(), "rpl::check::read_before_assignment");
        // On a shared machine the wall time includes waiting for a core: the CPU time of this
        // thread per check is printed too (Linux only).
        let runs = 20;
        let cpu_before = thread_cpu_s();
        let started = std::time::Instant::now();
        for _ in 0..runs {
            black_box(rpl::check::check_module(black_box(&parse.module)));
        }
        let wall = started.elapsed().as_secs_f64() / f64::from(runs);
        if let (Some(before), Some(after)) = (cpu_before, thread_cpu_s()) {
            eprintln!(
                "static checks, {lines} lines, {variables} variables: {:.1} ms CPU, {:.1} ms wall per check (mean of {runs})",
                (after - before) / f64::from(runs) * 1e3,
                wall * 1e3
            );
        }
        group.bench_function(format!("{lines}_lines_{variables}_variables"), |b| {
            b.iter(|| rpl::check::check_module(black_box(&parse.module)))
        });
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    let module = module_of_lines(10_000);
    let (_, diagnostics) = rpl::parser::parse_module(&module);
    assert!(diagnostics.is_empty(), "benchmark text parses cleanly");

    // `RPL_PARSE_ITERATIONS=n`: parse the typical-text module n times and exit, for counting
    // instructions or CPU time (`perf stat`, `valgrind --tool=callgrind`) on a shared machine,
    // where criterion's wall-clock numbers vary with the load.
    if let Some(iterations) = std::env::var("RPL_PARSE_ITERATIONS")
        .ok()
        .and_then(|text| text.parse::<usize>().ok())
    {
        for _ in 0..iterations {
            black_box(rpl::parser::parse_module(black_box(&module)));
        }
        println!("parsed {iterations} x {} bytes", module.len());
        std::process::exit(0);
    }

    let mut group = c.benchmark_group("parse");
    group.throughput(Throughput::Bytes(module.len() as u64));
    group.bench_function("module_10000_lines", |b| {
        b.iter(|| rpl::parser::parse_module(black_box(&module)))
    });
    group.finish();

    let path = std::env::temp_dir().join(format!("rpl-bench-{}.rpl", std::process::id()));
    std::fs::write(&path, &module).expect("write benchmark module");
    c.bench_function("syntax_only_10000_lines_from_file", |b| {
        b.iter(|| {
            let source = std::fs::read_to_string(&path).expect("read");
            let parse = rpl::parser::parse(black_box(&source));
            assert!(!parse.has_errors());
        })
    });
    let _ = std::fs::remove_file(&path);

    // The sample programs of tests/programs (comments, V+ module format, data sections).
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/programs");
    let mut samples = String::new();
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .expect("programs")
        .filter_map(|entry| entry.ok().map(|entry| entry.path()))
        // Only the module files themselves: tests/programs also holds sub-directories of test
        // programs for other suites.
        .filter(|path| path.is_file())
        .collect();
    files.sort();
    for path in &files {
        samples.push_str(&std::fs::read_to_string(path).expect("sample"));
    }
    let samples = samples.repeat(100);
    let mut group = c.benchmark_group("parse_samples");
    group.throughput(Throughput::Bytes(samples.len() as u64));
    group.bench_function("tests_programs_x100", |b| {
        b.iter(|| rpl::parser::parse_module(black_box(&samples)))
    });
    group.finish();

    let mut group = c.benchmark_group("lex");
    group.throughput(Throughput::Bytes(module.len() as u64));
    group.bench_function("module_10000_lines", |b| {
        b.iter(|| rpl::lexer::lex(black_box(&module)))
    });
    group.finish();
}

/// CPU time of the calling thread so far, s (its schedstat, ns). Linux only; `None` elsewhere.
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 / 1e9)
}

criterion_group!(parse_benches, benches, static_check_benches);
criterion_main!(parse_benches);
