//! Every statement form of spec section 3 parses to the expected tree. Expected trees are
//! written by hand in the S-expression form of `common::stmt`.

mod common;

/// Asserts that `body` parses without diagnostics to `expected`.
fn check(body: &str, expected: &str) {
    let (rendered, codes) = common::program_body(body);
    assert!(
        codes.is_empty(),
        "unexpected diagnostics {codes:?} for {body:?}"
    );
    assert_eq!(rendered, expected, "source: {body:?}");
}

#[test]
fn assignments() {
    check("x = 1", "(= x 1)");
    check("$s = \"a\" + $t", "(= $s (+ \"a\" $t))");
    check(
        "SET loc = p1:TRANS(0,0,5)",
        "(SET = loc (: p1 (TRANS 0 0 5)))",
    );
    check("loc = HERE", "(= loc HERE)");
    check("a[1,2] = 3", "(= (index a 1 2) 3)");
    check("HERE pick.up", "(HERE pick.up)");
    check("HERE #cur.loc", "(HERE #cur.loc)");
    check("POINT a = b", "(POINT a b)");
    check("DECOMPOSE jts[] = #cur.loc", "(DECOMPOSE jts[] #cur.loc)");
    check(
        "DECOMPOSE jts[1] = #cur.loc",
        "(DECOMPOSE (index jts 1) #cur.loc)",
    );
    check(
        "SET #orig = #PPOINT(0,-90,180,0,90,0)",
        "(SET = #orig (#PPOINT 0 (neg 90) 180 0 90 0))",
    );
}

#[test]
fn declarations() {
    check("AUTO REAL x", "(AUTO REAL x)");
    check("AUTO $q[50]", "(AUTO $q[50])");
    check("LOCAL LOC a, b", "(LOCAL LOC a b)");
    check("GLOBAL DOUBLE d[3,4]", "(GLOBAL DOUBLE d[3 4])");
    check("AUTO jts[], n", "(AUTO jts[_] n)");
    // A type word alone is a name: `AUTO loc` declares a variable called loc.
    check("AUTO loc", "(AUTO loc)");
}

#[test]
fn motions_with_and_without_guards() {
    check("MOVE p", "(MOVE p)");
    check("MOVES p", "(MOVES p)");
    check(
        "MOVE HERE:TRANS(0,0,5,0,0,0)",
        "(MOVE (: HERE (TRANS 0 0 5 0 0 0)))",
    );
    check("MOVEC via, p2", "(MOVEC via p2)");
    check("APPRO part, 50", "(APPRO part 50)");
    check("APPROS box, 200", "(APPROS box 200)");
    check("DEPART 75", "(DEPART 75)");
    check("DEPARTS 150", "(DEPARTS 150)");
    check("DRAW 10, 0, -5", "(DRAW 10 0 (neg 5))");
    check("DRAW , , 10", "(DRAW _ _ 10)");
    check("TDRAW 0, 0, -60", "(TDRAW 0 0 (neg 60))");
    check("DRIVE 4, -62.5, 75", "(DRIVE 4 (neg 62.5) 75)");
    check("READY", "(READY)");
    check("MOVES p UNTIL SIG(1001)", "(MOVES p UNTIL (SIG 1001))");
    check(
        "APPRO p, 20 UNTIL FORCE() > 5",
        "(APPRO p 20 UNTIL (> (FORCE) 5))",
    );
    check(
        "DEPART 10 UNTIL NOT HELD()",
        "(DEPART 10 UNTIL (NOT (HELD)))",
    );
    check(
        "DRAW 0, 0, -30 UNTIL SIG(1002)",
        "(DRAW 0 0 (neg 30) UNTIL (SIG 1002))",
    );
    check(
        "DRIVE 1, 10, 50 UNTIL TIMER(1) > 2",
        "(DRIVE 1 10 50 UNTIL (> (TIMER 1) 2))",
    );
    check("READY UNTIL SIG(1001)", "(READY UNTIL (SIG 1001))");
    check(
        "MOVEC a, b UNTIL SIG(-1003)",
        "(MOVEC a b UNTIL (SIG (neg 1003)))",
    );
    check("BREAK", "(BREAK)");
    check("DELAY 1.5", "(DELAY 1.5)");
}

#[test]
fn motion_settings() {
    check("SPEED 50", "(SPEED 50)");
    check("SPEED 100 ALWAYS", "(SPEED 100 ALWAYS)");
    check(
        "SPEED 250.0, 100 MMPS ALWAYS",
        "(SPEED 250 100 MMPS ALWAYS)",
    );
    check("ACCEL 50, 30", "(ACCEL 50 30)");
    check("ACCEL , 30", "(ACCEL _ 30)");
    check("ACCEL 80", "(ACCEL 80 _)");
    check(
        "LEFTY\nRIGHTY\nABOVE\nBELOW\nFLIP\nNOFLIP",
        "(LEFTY) (RIGHTY) (ABOVE) (BELOW) (FLIP) (NOFLIP)",
    );
    check(
        "TOOL TRANS(62.5,-108.25,100,-60,90,0)",
        "(TOOL (TRANS 62.5 (neg 108.25) 100 (neg 60) 90 0))",
    );
    check("BASE 0,0,0,0", "(BASE 0 0 0 0)");
    check("BASE , , 300", "(BASE _ _ 300)");
    check("BASE frame1", "(BASE frame1)");
    check("COARSE", "(COARSE)");
    check("FINE ALWAYS", "(FINE ALWAYS)");
}

#[test]
fn gripper() {
    check("OPEN\nCLOSE 20", "(OPEN) (CLOSE 20)");
    check("OPENI 40\nCLOSEI", "(OPENI 40) (CLOSEI)");
    check("RELAX\nRELAXI", "(RELAX) (RELAXI)");
    check("GRASP 12.7, 120", "(GRASP 12.7 ->120)");
    check("GRASP 5", "(GRASP 5)");
}

#[test]
fn io_and_reactions() {
    check("SIGNAL -99, 100", "(SIGNAL (neg 99) 100)");
    check("SIGNAL (io_number)", "(SIGNAL (paren io_number))");
    check("WAIT SIG(1001)", "(WAIT (SIG 1001))");
    check(
        "REACT -1002, stop.rtn, 10",
        "(REACT (neg 1002) stop.rtn 10)",
    );
    check("REACTI 1003, jam.rtn", "(REACTI 1003 jam.rtn)");
    check("IGNORE 1003", "(IGNORE 1003)");
    check("REACTE err.trap", "(REACTE err.trap)");
    check("LOCK 20", "(LOCK 20)");
}

#[test]
fn control_statements() {
    check("GOTO 100", "(GOTO 100)");
    check("100 TYPE \"retry\"", "100:(TYPE \"retry\")");
    check("10", "10:(empty)");
    check(
        "CALL get.put(q.init, 3, $action)",
        "(CALL get.put(q.init 3 $action))",
    );
    check(
        "CALL ros.read.joints(lun, jts[])",
        "(CALL ros.read.joints(lun jts[]))",
    );
    check(
        "CALL a_routine(loc_1, , \"s\")",
        "(CALL a_routine(loc_1 _ \"s\"))",
    );
    check("CALL p", "(CALL p)");
    check("CALL p()", "(CALL p())");
    check("RETURN", "(RETURN)");
    check("TYPE SIG(99), SIG(100)", "(TYPE (SIG 99) (SIG 100))");
    check(
        "TYPE \"After \", $op, \":\", err",
        "(TYPE \"After \" $op \":\" err)",
    );
    check("TYPE", "(TYPE )");
    check("PROMPT \"Count? \", n", "(PROMPT \"Count? \" n)");
    check("PAUSE\nHALT\nSTOP", "(PAUSE) (HALT) (STOP)");
    check("FAIL \"gripper jammed\"", "(FAIL \"gripper jammed\")");
    check("IF SIG(-103) THEN 20", "(IF (SIG (neg 103)) GOTO 20)");
}

#[test]
fn blocks() {
    check(
        "IF (status < 0) THEN\n  TYPE \"bad\"\nELSE\n  MOVE a\nEND",
        "(IF (paren (< status 0)) THEN [(TYPE \"bad\")] ELSE [(MOVE a)])",
    );
    check("IF a THEN\nEND", "(IF a THEN [])");
    check(
        "WHILE run DO\n  MOVE a\n  MOVE b\nEND",
        "(WHILE run [(MOVE a) (MOVE b)])",
    );
    check(
        "DO\n  n = n + 1\nUNTIL (STATE.x BAND 7) OR (NOT done)",
        "(DO [(= n (+ n 1))] UNTIL (OR (paren (BAND STATE.x 7)) (paren (NOT done))))",
    );
    check(
        "FOR i = 1 TO 4 STEP 1\n  SIGNAL i\nEND",
        "(FOR i 1 4 STEP 1 [(SIGNAL i)])",
    );
    check(
        "FOR i = 10 TO 0 STEP -2\nEND",
        "(FOR i 10 0 STEP (neg 2) [])",
    );
    check("FOR a[1] = 0 TO n\nEND", "(FOR (index a 1) 0 n [])");
    check(
        "CASE status OF\n  VALUE 1:\n    TYPE \"one\"\n  VALUE 100, 101:\n    TYPE \"conn\"\n  ANY\n    TYPE \"other\"\nEND",
        "(CASE status (VALUE 1 [(TYPE \"one\")]) (VALUE 100 101 [(TYPE \"conn\")]) (ANY [(TYPE \"other\")]))",
    );
    check(
        "CASE n OF\n  VALUE -526:\nEND",
        "(CASE n (VALUE (neg 526) []))",
    );
    check(
        "WHILE a DO\n  IF b THEN\n    DO\n      x = 1\n    UNTIL c\n  END\nEND",
        "(WHILE a [(IF b THEN [(DO [(= x 1)] UNTIL c)])])",
    );
}

#[test]
fn labels_on_block_lines_are_kept() {
    let source = ".PROGRAM t()\n10 WHILE a DO\n20 END\n.END\n";
    let (module, diagnostics) = rpl::parser::parse_module(source);
    assert!(diagnostics.is_empty());
    let rpl::ast::Item::Program(program) = &module.items[0] else {
        panic!("expected a program")
    };
    assert_eq!(program.body[0].label.map(|l| l.value), Some(10));
    let rpl::ast::StmtKind::While { end, .. } = &program.body[0].kind else {
        panic!("expected WHILE")
    };
    assert_eq!(end.label.map(|l| l.value), Some(20));
}

#[test]
fn v_plus_statements_rpl_does_not_run_are_kept_with_a_warning() {
    let (rendered, codes) = common::program_body("FOPENR (5) \"f.txt\"\nMOVET p, 20\nMOVE a");
    assert_eq!(
        rendered,
        "(unsupported FOPENR \"(5) \\\"f.txt\\\"\") (unsupported MOVET \"p, 20\") (MOVE a)"
    );
    assert_eq!(codes, ["rpl::syntax::unsupported_statement"; 2]);
    // The V+ statements RPL runs parse without a warning.
    let (rendered, codes) = common::program_body("ATTACH ()\nDETACH\nMOVE a");
    assert!(codes.is_empty(), "{codes:?}");
    assert!(rendered.starts_with("(system Attach"), "{rendered}");
}

#[test]
fn keywords_are_case_insensitive_and_names_keep_their_spelling() {
    check(
        "move Pick.Up\nif X then\nend",
        "(MOVE Pick.Up) (IF X THEN [])",
    );
}
