//! The terminal front-end of `rpl repl`: a rustyline editor on the main thread, the monitor
//! session on a worker thread (the engine is single-threaded: the session is created there
//! and never moves). While a program executes, the worker advances it between the lines it
//! receives, so WHERE, STATUS, SPEED, ABORT and PANIC work mid-run; simulated time follows
//! the wall clock (`--fast`: as fast as possible). Output of a running program is printed
//! through rustyline's external printer, above the line being edited.
//!
//! History: `$XDG_DATA_HOME/rpl/history` when XDG_DATA_HOME is set, else `~/.rpl_history`.
//! Tab completes commands, statement keywords, switches, program and variable names; a hint
//! shows a command's usage; keywords, strings and comments are highlighted. Ctrl-C aborts the
//! running program (the monitor stays), Ctrl-D quits.

use std::borrow::Cow;
use std::cell::{Cell, RefCell};
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rustyline::completion::{Completer, Pair};
use rustyline::error::ReadlineError;
use rustyline::highlight::{CmdKind, Highlighter};
use rustyline::hint::{Hint, Hinter};
use rustyline::history::DefaultHistory;
use rustyline::validate::Validator;
use rustyline::{Context, Editor, ExternalPrinter, Helper};

use super::Status;
use crate::lexer::Kw;
use crate::monitor::command::{COMMANDS, switch_names};
use crate::monitor::help::STATEMENTS;
use crate::monitor::{Output, Session, TerminalPrompt};

/// Simulated time one advance may run under `--fast`, in control periods.
const FAST_PERIODS: u64 = 250;

/// What the editor sends the worker.
enum Request {
    Line(String),
    Interrupt,
}

/// The worker's answer to a line.
struct Reply {
    text: String,
    prompt: String,
    quit: bool,
}

/// What the worker sends the editor.
enum ToEditor {
    /// The answer to the line sent last.
    Reply(Reply),
    /// A PROMPT of the line being handled (the editor waits for its reply): show `text`, read
    /// one line with `question` as the prompt and send it back.
    Ask { text: String, question: String },
}

/// Waits for the reply to the line just sent; a PROMPT on the way is answered from the
/// terminal, with the PROMPT text as rustyline's prompt. `None` when the worker has gone.
fn wait_reply(
    editor: &mut Editor<MonitorHelper, DefaultHistory>,
    to_worker: &mpsc::Sender<Request>,
    replies: &mpsc::Receiver<ToEditor>,
) -> Option<Reply> {
    loop {
        match replies.recv().ok()? {
            ToEditor::Reply(reply) => return Some(reply),
            ToEditor::Ask { text, question } => {
                print!("{text}");
                let request = match editor.readline(&question) {
                    Ok(line) => Request::Line(line),
                    Err(_) => Request::Interrupt,
                };
                to_worker.send(request).ok()?;
            }
        }
    }
}

/// The history file: see the module documentation.
pub fn history_path() -> Option<PathBuf> {
    if let Some(data) = std::env::var_os("XDG_DATA_HOME").filter(|d| !d.is_empty()) {
        return Some(PathBuf::from(data).join("rpl").join("history"));
    }
    std::env::var_os("HOME").map(|home| PathBuf::from(home).join(".rpl_history"))
}

/// Runs the terminal monitor. `make` builds the session on the worker thread and returns the
/// text of its start (loaded files).
pub fn run<F>(make: F, fast: bool) -> Status
where
    F: FnOnce() -> (Session, Output) + Send + 'static,
{
    let names = Arc::new(Mutex::new(Vec::<String>::new()));
    let mut editor: Editor<MonitorHelper, DefaultHistory> = match Editor::new() {
        Ok(editor) => editor,
        Err(err) => {
            eprintln!("rpl repl: cannot open the terminal: {err}");
            return Status::BadInput;
        }
    };
    editor.set_helper(Some(MonitorHelper {
        names: names.clone(),
    }));
    let history = history_path();
    if let Some(path) = &history {
        let _ = editor.load_history(path);
    }
    let printer = editor.create_external_printer().ok();
    let (to_worker, requests) = mpsc::channel::<Request>();
    let (to_editor, replies) = mpsc::channel::<ToEditor>();
    let worker_names = names.clone();
    let worker = std::thread::spawn(move || {
        worker(make, fast, requests, to_editor, printer, worker_names);
    });
    let mut prompt = match wait_reply(&mut editor, &to_worker, &replies) {
        Some(reply) => {
            print!("{}", reply.text);
            reply.prompt
        }
        None => return Status::Failed,
    };
    loop {
        match editor.readline(&prompt) {
            Ok(line) => {
                if !line.trim().is_empty() {
                    let _ = editor.add_history_entry(line.as_str());
                }
                if to_worker.send(Request::Line(line)).is_err() {
                    break;
                }
                let Some(reply) = wait_reply(&mut editor, &to_worker, &replies) else {
                    break;
                };
                print!("{}", reply.text);
                prompt = reply.prompt;
                if reply.quit {
                    break;
                }
            }
            Err(ReadlineError::Interrupted) => {
                if to_worker.send(Request::Interrupt).is_err() {
                    break;
                }
                let Some(reply) = wait_reply(&mut editor, &to_worker, &replies) else {
                    break;
                };
                print!("{}", reply.text);
                prompt = reply.prompt;
            }
            Err(ReadlineError::Eof) => break,
            Err(err) => {
                eprintln!("rpl repl: {err}");
                break;
            }
        }
    }
    drop(to_worker);
    let _ = worker.join();
    if let Some(path) = &history {
        if let Some(dir) = path.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        let _ = editor.save_history(path);
    }
    Status::Success
}

/// The worker thread: owns the session.
fn worker<F, P>(
    make: F,
    fast: bool,
    requests: mpsc::Receiver<Request>,
    replies: mpsc::Sender<ToEditor>,
    printer: Option<P>,
    names: Arc<Mutex<Vec<String>>>,
) where
    F: FnOnce() -> (Session, Output),
    P: ExternalPrinter + 'static,
{
    let (mut session, start) = make();
    // Shared with the PROMPT of a running program, which reads its answer from the editor.
    let requests = Rc::new(requests);
    let printer = Rc::new(RefCell::new(printer));
    let handling_line = Rc::new(Cell::new(false));
    session.set_terminal_prompt(terminal_prompt(
        requests.clone(),
        replies.clone(),
        printer.clone(),
        handling_line.clone(),
    ));
    let reply = |session: &Session, text: String| {
        ToEditor::Reply(Reply {
            text,
            prompt: session.prompt(),
            quit: session.quit_requested(),
        })
    };
    let publish = |session: &Session| {
        if let Ok(mut list) = names.lock() {
            *list = session.program_names();
            list.extend(session.variable_names());
        }
    };
    publish(&session);
    if replies.send(reply(&session, start.text)).is_err() {
        return;
    }
    let dt = session.dt();
    let mut clock = Instant::now();
    let mut owed = 0.0f64;
    loop {
        let request = if session.is_executing() && fast {
            match requests.try_recv() {
                Ok(request) => Some(request),
                Err(mpsc::TryRecvError::Empty) => None,
                Err(mpsc::TryRecvError::Disconnected) => return,
            }
        } else if session.is_executing() {
            match requests.recv_timeout(Duration::from_millis(10)) {
                Ok(request) => Some(request),
                Err(RecvTimeoutError::Timeout) => None,
                Err(RecvTimeoutError::Disconnected) => return,
            }
        } else {
            match requests.recv() {
                Ok(request) => Some(request),
                Err(_) => return,
            }
        };
        let was_executing = session.is_executing();
        match request {
            Some(Request::Line(line)) => {
                handling_line.set(true);
                let out = session.handle_line(&line);
                handling_line.set(false);
                publish(&session);
                if replies.send(reply(&session, out.text)).is_err() {
                    return;
                }
                if session.quit_requested() {
                    return;
                }
            }
            Some(Request::Interrupt) => {
                let text = if session.is_executing() {
                    session.handle_line("ABORT").text
                } else {
                    String::new()
                };
                if replies.send(reply(&session, text)).is_err() {
                    return;
                }
            }
            None => {}
        }
        if !session.is_executing() {
            continue;
        }
        if !was_executing {
            clock = Instant::now();
            owed = 1.0;
        }
        let periods = if fast {
            FAST_PERIODS
        } else {
            let now = Instant::now();
            owed += now.duration_since(clock).as_secs_f64() / dt;
            clock = now;
            let whole = owed.floor();
            owed -= whole;
            whole as u64
        };
        if periods == 0 {
            continue;
        }
        let out = session.advance(periods);
        if session.is_executing() && !fast {
            // A PROMPT waited for the user: that time is not owed to the simulation.
            clock = Instant::now();
        }
        if !out.text.is_empty() {
            let text = if session.is_executing() {
                out.text
            } else {
                // The run ended: say which prompt is current now.
                format!("{}{}", out.text, session.prompt().trim_end())
            };
            show(&printer, text);
            publish(&session);
        }
    }
}

/// Prints above the line being edited (or plainly without an external printer).
fn show<P: ExternalPrinter>(printer: &RefCell<Option<P>>, text: String) {
    match &mut *printer.borrow_mut() {
        Some(printer) => {
            let _ = printer.print(text);
        }
        None => print!("{text}"),
    }
}

/// The PROMPT of a program run from the terminal. While the worker handles a typed line (an
/// immediate statement, or a CALL), the editor waits for that line's reply: the question goes
/// to it and becomes rustyline's prompt. While a program runs between lines (EXECUTE), the
/// editor is already reading at the `*` prompt: the question is printed above that line and
/// the next line typed is the answer. Ctrl-C instead of an answer gives no input (the PROMPT
/// fails with `rpl::runtime::no_input`, which stops the program).
fn terminal_prompt<P: ExternalPrinter + 'static>(
    requests: Rc<mpsc::Receiver<Request>>,
    replies: mpsc::Sender<ToEditor>,
    printer: Rc<RefCell<Option<P>>>,
    handling_line: Rc<Cell<bool>>,
) -> TerminalPrompt {
    Box::new(move |before: &str, question: &str| {
        let in_line = handling_line.get();
        if in_line {
            replies
                .send(ToEditor::Ask {
                    text: before.to_string(),
                    question: question.to_string(),
                })
                .ok()?;
        } else {
            show(&printer, format!("{before}PROMPT: {question}"));
        }
        let answer = match requests.recv().ok()? {
            Request::Line(line) => Some(line),
            Request::Interrupt => None,
        };
        if !in_line {
            // The editor sent the answer as a line of its own and waits for its reply.
            replies
                .send(ToEditor::Reply(Reply {
                    text: String::new(),
                    prompt: "* ".to_string(),
                    quit: false,
                }))
                .ok()?;
        }
        answer
    })
}

/// Completion, hints and highlighting for the monitor.
struct MonitorHelper {
    /// Program and variable names, refreshed by the worker after each line.
    names: Arc<Mutex<Vec<String>>>,
}

impl Helper for MonitorHelper {}
impl Validator for MonitorHelper {}

/// Every word that can start a line: commands and statement keywords.
fn first_words() -> Vec<&'static str> {
    let mut words: Vec<&str> = COMMANDS.iter().map(|(_, w, ..)| *w).collect();
    words.extend(STATEMENTS.iter().map(|(w, ..)| *w));
    words.sort_unstable();
    words.dedup();
    words
}

impl Completer for MonitorHelper {
    type Candidate = Pair;

    fn complete(
        &self,
        line: &str,
        pos: usize,
        _ctx: &Context<'_>,
    ) -> rustyline::Result<(usize, Vec<Pair>)> {
        let before = &line[..pos];
        let start = before
            .char_indices()
            .rev()
            .find(|&(_, c)| !(c.is_ascii_alphanumeric() || "._$#".contains(c)))
            .map_or(0, |(i, c)| i + c.len_utf8());
        let word = &before[start..];
        let upper = word.to_ascii_uppercase();
        let first = before[..start].trim().is_empty();
        let mut candidates: Vec<String> = Vec::new();
        if first {
            candidates.extend(first_words().iter().map(|w| w.to_string()));
        } else {
            candidates.extend(switch_names().map(|w| w.to_string()));
            candidates.extend(
                Kw::ALL
                    .iter()
                    .map(|k| k.as_str().to_string())
                    .filter(|k| k.len() > 1),
            );
            if let Ok(names) = self.names.lock() {
                candidates.extend(names.iter().cloned());
            }
        }
        let mut pairs: Vec<Pair> = candidates
            .into_iter()
            .filter(|c| c.to_ascii_uppercase().starts_with(&upper))
            .map(|c| Pair {
                display: c.clone(),
                replacement: c,
            })
            .collect();
        pairs.sort_by(|a, b| a.display.cmp(&b.display));
        pairs.dedup_by(|a, b| a.display == b.display);
        Ok((start, pairs))
    }
}

/// A hint that is shown but never inserted.
struct UsageHint(String);

impl Hint for UsageHint {
    fn display(&self) -> &str {
        &self.0
    }
    fn completion(&self) -> Option<&str> {
        None
    }
}

impl Hinter for MonitorHelper {
    type Hint = UsageHint;

    fn hint(&self, line: &str, pos: usize, _ctx: &Context<'_>) -> Option<UsageHint> {
        if pos != line.len() || line.trim().is_empty() || line.contains(char::is_whitespace) {
            return None;
        }
        let upper = line.to_ascii_uppercase();
        let fits: Vec<_> = COMMANDS
            .iter()
            .filter(|(_, w, ..)| w.starts_with(&upper))
            .collect();
        let (_, word, usage, _) = match fits.as_slice() {
            [one] => one,
            _ => return None,
        };
        let rest = &word[upper.len()..];
        let args = usage.strip_prefix(word).unwrap_or("");
        Some(UsageHint(format!("{}{args}", rest.to_ascii_lowercase())))
    }
}

impl Highlighter for MonitorHelper {
    fn highlight<'l>(&self, line: &'l str, _pos: usize) -> Cow<'l, str> {
        Cow::Owned(highlight_line(line))
    }

    fn highlight_hint<'h>(&self, hint: &'h str) -> Cow<'h, str> {
        Cow::Owned(format!("\x1b[2m{hint}\x1b[0m"))
    }

    fn highlight_char(&self, _line: &str, _pos: usize, _kind: CmdKind) -> bool {
        true
    }
}

/// ANSI colours for keywords and commands (bold blue), strings (green), comments (dim). The
/// display width is unchanged.
pub fn highlight_line(line: &str) -> String {
    let mut out = String::with_capacity(line.len() + 16);
    let mut rest = line;
    while let Some(c) = rest.chars().next() {
        if c == ';' {
            out.push_str(&format!("\x1b[2m{rest}\x1b[0m"));
            break;
        }
        if c == '"' {
            let end = rest[1..].find('"').map_or(rest.len(), |i| i + 2);
            out.push_str(&format!("\x1b[32m{}\x1b[0m", &rest[..end]));
            rest = &rest[end..];
            continue;
        }
        if c.is_ascii_alphabetic() {
            let end = rest
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '_'))
                .unwrap_or(rest.len());
            let word = &rest[..end];
            let upper = word.to_ascii_uppercase();
            let keyword =
                Kw::from_word(word).is_some() || COMMANDS.iter().any(|(_, w, ..)| *w == upper);
            if keyword {
                out.push_str(&format!("\x1b[1;34m{word}\x1b[0m"));
            } else {
                out.push_str(word);
            }
            rest = &rest[end..];
            continue;
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Strips ANSI SGR sequences.
    fn plain(text: &str) -> String {
        let mut out = String::new();
        let mut chars = text.chars();
        while let Some(c) = chars.next() {
            if c == '\x1b' {
                for c in chars.by_ref() {
                    if c == 'm' {
                        break;
                    }
                }
            } else {
                out.push(c);
            }
        }
        out
    }

    #[test]
    fn highlighting_keeps_the_text_and_marks_keywords() {
        let line = r#"MOVE p1 ; go "there"#;
        assert_eq!(plain(&highlight_line(line)), line);
        assert!(highlight_line("move a").starts_with("\x1b[1;34mmove\x1b[0m"));
        let typed = r#"TYPE "a ""b"" c", x.y"#;
        assert_eq!(plain(&highlight_line(typed)), typed);
        assert_eq!(highlight_line("x.y = 1"), "x.y = 1");
    }

    #[test]
    fn history_goes_to_the_data_directory() {
        // Both cases, read from the environment of this process without changing it.
        let path = history_path();
        match std::env::var_os("XDG_DATA_HOME").filter(|d| !d.is_empty()) {
            Some(data) => assert_eq!(path, Some(PathBuf::from(data).join("rpl/history"))),
            None => assert_eq!(
                path,
                std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".rpl_history"))
            ),
        }
    }
}
