//! PROMPT in the terminal monitor: the session hands the question, with the TYPE output of
//! the run not shown yet, to the front-end's terminal prompt (rustyline in `rpl repl`), and
//! does not echo the answer into its output (the terminal already shows it).

use std::cell::RefCell;
use std::rc::Rc;

use rpl::monitor::{Session, SessionOptions};
use rpl::robot::{DEFAULT_ROBOT, load_robot};

/// What the terminal prompt was asked: (output shown first, question), in order.
type Asked = Rc<RefCell<Vec<(String, String)>>>;

/// A session whose terminal prompt answers from `answers` and records what it was asked.
fn session(answers: &[&str]) -> (Session, Asked) {
    let mut session = Session::new(
        load_robot(DEFAULT_ROBOT).unwrap(),
        SessionOptions::default(),
    );
    let asked = Rc::new(RefCell::new(Vec::new()));
    let log = asked.clone();
    let mut answers: Vec<String> = answers.iter().rev().map(|a| a.to_string()).collect();
    session.set_terminal_prompt(Box::new(move |before, question| {
        log.borrow_mut()
            .push((before.to_string(), question.to_string()));
        answers.pop()
    }));
    (session, asked)
}

fn define(session: &mut Session, program: &str) {
    for line in program.lines() {
        let out = session.handle_line(line);
        assert_eq!(out.errors, 0, "{}", out.text);
    }
}

#[test]
fn prompt_in_an_executed_program_reads_from_the_terminal() {
    let (mut s, asked) = session(&["7"]);
    define(
        &mut s,
        ".PROGRAM ask()\n    TYPE \"hello\"\n    PROMPT \"Count? \", n\n    TYPE \"n = \", n * 2\n.END",
    );
    let mut out = s.handle_line("EXECUTE ask");
    out.append(s.run_until_stopped());
    assert_eq!(out.errors, 0, "{}", out.text);
    // "hello" was typed before the question, so it is shown with it, not after.
    assert_eq!(
        *asked.borrow(),
        [("hello\n".to_string(), "Count? ".to_string())]
    );
    assert!(out.text.contains("n = 14"), "{}", out.text);
    assert!(!out.text.contains("hello"), "shown once: {}", out.text);
    assert!(!out.text.contains("Count?"), "no echo: {}", out.text);
}

#[test]
fn prompt_typed_at_the_monitor_reads_a_string() {
    let (mut s, asked) = session(&["ready"]);
    let out = s.handle_line("PROMPT \"State? \", $state");
    assert_eq!(out.errors, 0, "{}", out.text);
    assert_eq!(asked.borrow().len(), 1);
    assert_eq!(asked.borrow()[0].1, "State? ");
    let out = s.handle_line("TYPE $state");
    assert_eq!(out.text, "ready\n");
}

#[test]
fn no_answer_stops_the_program_with_no_input() {
    let (mut s, _) = session(&[]);
    define(&mut s, ".PROGRAM ask()\n    PROMPT \"x? \", x\n.END");
    let mut out = s.handle_line("EXECUTE ask");
    out.append(s.run_until_stopped());
    assert_eq!(out.errors, 1);
    assert!(out.text.contains("rpl::runtime::no_input"), "{}", out.text);
}
