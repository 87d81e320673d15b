//! The headless pendant: one action per script line, applied to the same state machine with
//! simulated time.
//!
//! ```text
//! mode world          ; joint, world, tool, free, comp
//! enable on           ; or off
//! speed 30            ; override, 1-100 %
//! increment 1         ; continuous, or a step in mm / deg
//! jog +x 10           ; exactly 10 mm along +X (jog j2 -5: joint 2 by -5 deg)
//! jog -z              ; one step of the increment (continuous: one tap)
//! hold +z 0.5s        ; the key held 0.5 s (repeating), then let go
//! free j2 45          ; FREE mode: joint 2 to 45 deg
//! record pick         ; or `record` for p1, p2, ...
//! hand close          ; or open
//! estop / reset
//! step / run / hold   ; COMP mode
//! wait 2s             ; let time pass
//! ```
//!
//! After each line the script waits until nothing moves (a `run` until the program ends,
//! pauses or fails). A held key repeats every [`KEY_REPEAT`] s, as a terminal's autorepeat.
//! A line that does not read is a located error with a suggestion; the session continues.
//! `;` starts a comment, and so does `#` at the start of a line.

use std::sync::Arc;

use miette::{Diagnostic, NamedSource, SourceSpan};
use thiserror::Error;

use super::action::{Action, Axis, Hand, Increment, JogBy, Mode};
use super::machine::{CompState, Pendant};

/// A held key repeats this often in a script, s (25 Hz, a common terminal autorepeat rate).
pub const KEY_REPEAT: f64 = 0.04;

/// The longest a script line may keep the arm or a program going, s of simulated time.
pub const LINE_TIME_LIMIT: f64 = 3600.0;

/// The script's words, for suggestions.
const ACTIONS: &[&str] = &[
    "mode",
    "enable",
    "speed",
    "increment",
    "jog",
    "hold",
    "free",
    "record",
    "hand",
    "estop",
    "reset",
    "step",
    "run",
    "wait",
];

/// A script line that does not read.
#[derive(Debug, Clone, Error, Diagnostic)]
#[error("{message}")]
#[diagnostic(code(rpl::pendant::script))]
pub struct ScriptError {
    /// What is wrong.
    pub message: String,
    /// What was expected, and the nearest action when the word is a typo.
    #[help]
    pub help: Option<String>,
    /// The script.
    #[source_code]
    pub script: Arc<NamedSource<String>>,
    /// The bad word.
    #[label("{label}")]
    pub span: SourceSpan,
    /// The label under the bad word.
    pub label: String,
    /// The 1-based line.
    pub line: usize,
}

/// A refusal during a script, with the line that caused it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ScriptRefusal {
    /// The 1-based script line.
    pub line: usize,
    /// The line's text.
    pub action: String,
    /// The refusal's code.
    pub code: String,
    /// The refusal's message.
    pub message: String,
}

/// One script line, read.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// A key action.
    Act(Action),
    /// A key held for `seconds`.
    HoldKey {
        axis: Axis,
        positive: bool,
        seconds: f64,
    },
    /// Time passes.
    Wait { seconds: f64 },
}

/// What a script did.
#[derive(Debug, Clone, Default)]
pub struct ScriptOutcome {
    /// Every refusal, in order (lines that did not read included, code `rpl::pendant::script`).
    pub refusals: Vec<ScriptRefusal>,
    /// The lines that did not read.
    pub errors: Vec<ScriptError>,
}

/// Runs `script` (named `name` in diagnostics) on `pendant`. `report` sees each refusal as it
/// happens, `report_error` each line that does not read.
pub fn run_script(
    pendant: &mut Pendant,
    name: &str,
    script: &str,
    mut report: impl FnMut(&ScriptRefusal),
    mut report_error: impl FnMut(&ScriptError),
) -> ScriptOutcome {
    let source = Arc::new(NamedSource::new(name, crate::ast::excerpt_text(script)));
    let mut outcome = ScriptOutcome::default();
    pendant.take_notices();
    // Lines end at LF, CR LF or a CR alone, as in every file RPL reads.
    let starts = crate::ast::line_starts(script);
    for (index, &line_start) in starts.iter().enumerate() {
        if line_start == script.len() {
            break;
        }
        let end = starts.get(index + 1).copied().unwrap_or(script.len());
        let text = script[line_start..end].trim_end_matches(['\n', '\r']);
        let number = index + 1;
        let command = match parse_line(text) {
            Ok(Some(command)) => command,
            Ok(None) => continue,
            Err(bad) => {
                let err = ScriptError {
                    message: bad.message,
                    help: bad.help,
                    script: source.clone(),
                    span: (line_start + bad.start, bad.len.max(1)).into(),
                    label: bad.label,
                    line: number,
                };
                report_error(&err);
                let refusal = ScriptRefusal {
                    line: number,
                    action: text.trim().to_string(),
                    code: "rpl::pendant::script".into(),
                    message: err.message.clone(),
                };
                outcome.refusals.push(refusal);
                outcome.errors.push(err);
                continue;
            }
        };
        apply(pendant, &command);
        for notice in pendant.take_notices() {
            if let Some(refusal) = notice.refusal {
                let refusal = ScriptRefusal {
                    line: number,
                    action: text.trim().to_string(),
                    code: refusal.code,
                    message: refusal.message,
                };
                report(&refusal);
                outcome.refusals.push(refusal);
            }
        }
    }
    outcome
}

/// Applies one command and lets time pass until nothing moves.
pub fn apply(pendant: &mut Pendant, command: &Command) {
    let dt = pendant.controller().dt();
    match command {
        Command::Act(action) => {
            pendant.act(action.clone());
        }
        Command::HoldKey {
            axis,
            positive,
            seconds,
        } => {
            let press = Action::Jog {
                axis: *axis,
                positive: *positive,
                by: JogBy::Hold,
            };
            let mut held = 0.0;
            pendant.act(press.clone());
            while held + KEY_REPEAT <= *seconds + 1e-9 {
                pendant.advance(KEY_REPEAT);
                held += KEY_REPEAT;
                pendant.act(press.clone());
            }
            pendant.advance((*seconds - held).max(0.0));
        }
        Command::Wait { seconds } => {
            pendant.advance(*seconds);
            return;
        }
    }
    let mut waited = 0.0;
    while busy(pendant) && waited < LINE_TIME_LIMIT {
        pendant.advance(dt);
        waited += dt;
    }
}

fn busy(pendant: &Pendant) -> bool {
    matches!(
        pendant.comp_state(),
        CompState::Running | CompState::Stepping { .. }
    ) || !pendant.is_idle()
}

/// A line that does not read: where (byte offsets in the line) and why.
#[derive(Debug, Clone, PartialEq)]
pub struct BadLine {
    pub start: usize,
    pub len: usize,
    pub message: String,
    pub label: String,
    pub help: Option<String>,
}

/// One word of a line and where it starts.
#[derive(Debug, Clone, Copy)]
struct Word<'a> {
    text: &'a str,
    start: usize,
}

fn words(line: &str) -> Vec<Word<'_>> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in line.char_indices() {
        if c.is_whitespace() {
            if let Some(s) = start.take() {
                out.push(Word {
                    text: &line[s..i],
                    start: s,
                });
            }
        } else if start.is_none() {
            start = Some(i);
        }
    }
    if let Some(s) = start {
        out.push(Word {
            text: &line[s..],
            start: s,
        });
    }
    out
}

fn bad(word: Word<'_>, message: String, label: &str, help: Option<String>) -> BadLine {
    BadLine {
        start: word.start,
        len: word.text.len(),
        message,
        label: label.to_string(),
        help,
    }
}

/// Reads one script line: `Ok(None)` for a blank or comment line.
pub fn parse_line(line: &str) -> Result<Option<Command>, BadLine> {
    let content = match line.find(';') {
        Some(i) => &line[..i],
        None => line,
    };
    if content.trim_start().starts_with('#') {
        return Ok(None);
    }
    let all = words(content);
    let Some((&first, args)) = all.split_first() else {
        return Ok(None);
    };
    let verb = first.text.to_ascii_lowercase();
    let end = Word {
        text: " ",
        start: content.trim_end().len(),
    };
    let arg = |i: usize, what: &str| -> Result<Word<'_>, BadLine> {
        args.get(i).copied().ok_or_else(|| {
            bad(
                end,
                format!("`{verb}` needs {what}"),
                &format!("{what} expected here"),
                Some(usage(&verb).to_string()),
            )
        })
    };
    let no_more = |n: usize| -> Result<(), BadLine> {
        match args.get(n) {
            Some(&extra) => Err(bad(
                extra,
                format!("`{verb}` takes nothing more here"),
                "unexpected",
                Some(usage(&verb).to_string()),
            )),
            None => Ok(()),
        }
    };
    let command = match verb.as_str() {
        "mode" => {
            let word = arg(0, "a mode")?;
            no_more(1)?;
            let mode = Mode::ALL
                .into_iter()
                .find(|m| m.name().eq_ignore_ascii_case(word.text))
                .ok_or_else(|| {
                    let names: Vec<&str> = Mode::ALL.iter().map(|m| m.name()).collect();
                    bad(
                        word,
                        format!("unknown mode `{}`", word.text),
                        "not a mode",
                        Some(suggestion(
                            word.text,
                            &names,
                            "the modes are joint, world, tool, free, comp",
                        )),
                    )
                })?;
            Command::Act(Action::Mode { mode })
        }
        "enable" => {
            let word = arg(0, "on or off")?;
            no_more(1)?;
            let on = on_off(word)?;
            Command::Act(Action::Enable { on })
        }
        "speed" => {
            let word = arg(0, "a percentage")?;
            no_more(1)?;
            let percent = number(word, "a speed override in percent")?;
            if !(1.0..=100.0).contains(&percent) {
                return Err(bad(
                    word,
                    format!(
                        "speed {percent} is out of range",
                        percent = crate::numtext::Num(percent)
                    ),
                    "1 to 100",
                    Some("the speed override is a percentage from 1 to 100".into()),
                ));
            }
            Command::Act(Action::Speed { percent })
        }
        "increment" | "inc" => {
            let word = arg(0, "`continuous` or a step")?;
            no_more(1)?;
            let increment = if word.text.eq_ignore_ascii_case("continuous") {
                Increment::Continuous
            } else {
                let step = number(word, "a step in mm or degrees")?;
                if step <= 0.0 {
                    return Err(bad(
                        word,
                        "a step must be positive".into(),
                        "not positive",
                        Some(
                            "for example `increment 1` (mm or degrees), or `increment continuous`"
                                .into(),
                        ),
                    ));
                }
                Increment::Step(step)
            };
            Command::Act(Action::Increment { increment })
        }
        "jog" => {
            let word = arg(0, "an axis")?;
            let (axis, mut positive) = axis(word)?;
            let by = match args.get(1) {
                Some(&amount) => {
                    no_more(2)?;
                    let value = number(amount, "a distance in mm or degrees")?;
                    if value < 0.0 {
                        positive = !positive;
                    }
                    JogBy::Distance(value.abs())
                }
                None => JogBy::Increment,
            };
            Command::Act(Action::Jog { axis, positive, by })
        }
        "hold" if args.is_empty() => Command::Act(Action::Hold),
        "hold" => {
            let (axis, positive) = axis(args[0])?;
            let word = arg(1, "how long the key is held")?;
            no_more(2)?;
            let seconds = duration(word)?;
            Command::HoldKey {
                axis,
                positive,
                seconds,
            }
        }
        "free" => {
            let word = arg(0, "a joint")?;
            let (axis, positive) = axis(word)?;
            let Axis::Joint(joint) = axis else {
                return Err(bad(
                    word,
                    format!("`{}` is not a joint", word.text),
                    "a joint expected",
                    Some("FREE moves one joint: `free j2 45`".into()),
                ));
            };
            let value_word = arg(1, "the joint's value")?;
            no_more(2)?;
            let value = number(value_word, "a joint value in degrees or mm")?;
            let value = if positive { value } else { -value };
            Command::Act(Action::Free { joint, value })
        }
        "record" => {
            let name = args.first().map(|w| w.text.to_string());
            no_more(1)?;
            Command::Act(Action::Record { name })
        }
        "hand" => {
            let word = arg(0, "open or close")?;
            no_more(1)?;
            let hand = match word.text.to_ascii_lowercase().as_str() {
                "open" => Hand::Open,
                "close" => Hand::Close,
                _ => {
                    return Err(bad(
                        word,
                        format!("the hand cannot `{}`", word.text),
                        "open or close",
                        Some(suggestion(
                            word.text,
                            &["open", "close"],
                            "`hand open` or `hand close`",
                        )),
                    ));
                }
            };
            Command::Act(Action::Hand { hand })
        }
        "estop" | "reset" | "step" | "run" => {
            no_more(0)?;
            Command::Act(match verb.as_str() {
                "estop" => Action::EStop,
                "reset" => Action::Reset,
                "step" => Action::Step,
                _ => Action::Run,
            })
        }
        "wait" => {
            let word = arg(0, "a duration")?;
            no_more(1)?;
            Command::Wait {
                seconds: duration(word)?,
            }
        }
        _ => {
            return Err(bad(
                first,
                format!("unknown action `{}`", first.text),
                "not an action",
                Some(suggestion(
                    first.text,
                    ACTIONS,
                    "the actions are mode, enable, speed, increment, jog, hold, free, record, hand, estop, reset, step, run, wait",
                )),
            ));
        }
    };
    Ok(Some(command))
}

fn usage(verb: &str) -> &'static str {
    match verb {
        "mode" => "`mode joint|world|tool|free|comp`",
        "enable" => "`enable on` or `enable off`",
        "speed" => "`speed N`, N from 1 to 100 (percent)",
        "increment" | "inc" => "`increment continuous` or `increment STEP` (mm or degrees)",
        "jog" => {
            "`jog AXIS [DISTANCE]`: AXIS +x -y z +rx ... or j1 -j2 ...; DISTANCE in mm or degrees"
        }
        "hold" => "`hold AXIS DURATION` (a held key: `hold +z 0.5s`), or `hold` alone in COMP mode",
        "free" => "`free jN VALUE` (FREE mode: joint N to VALUE)",
        "record" => "`record` (p1, p2, ...) or `record NAME`",
        "hand" => "`hand open` or `hand close`",
        "wait" => "`wait DURATION` (`wait 2s`, `wait 500ms`)",
        _ => "estop, reset, step and run take nothing",
    }
}

fn suggestion(word: &str, known: &[&str], otherwise: &str) -> String {
    match crate::suggest::nearest_key(&word.to_ascii_lowercase(), known) {
        Some(near) => format!("did you mean `{near}`? ({otherwise})"),
        None => otherwise.to_string(),
    }
}

fn on_off(word: Word<'_>) -> Result<bool, BadLine> {
    match word.text.to_ascii_lowercase().as_str() {
        "on" | "true" | "1" => Ok(true),
        "off" | "false" | "0" => Ok(false),
        _ => Err(bad(
            word,
            format!("`{}` is not on or off", word.text),
            "on or off",
            Some(suggestion(
                word.text,
                &["on", "off"],
                "`enable on` or `enable off`",
            )),
        )),
    }
}

fn number(word: Word<'_>, what: &str) -> Result<f64, BadLine> {
    match word.text.parse::<f64>() {
        Ok(v) if v.is_finite() && v.abs() <= 1e6 => Ok(v),
        _ => Err(bad(
            word,
            format!("`{}` is not {what}", word.text),
            "a number expected",
            Some(format!(
                "write {what} as a number, at most 1e6 (for example 10 or -2.5)"
            )),
        )),
    }
}

fn duration(word: Word<'_>) -> Result<f64, BadLine> {
    let text = word.text.to_ascii_lowercase();
    let (number_text, scale) = if let Some(ms) = text.strip_suffix("ms") {
        (ms, 1e-3)
    } else if let Some(s) = text.strip_suffix('s') {
        (s, 1.0)
    } else {
        (text.as_str(), 1.0)
    };
    match number_text.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 && v * scale <= LINE_TIME_LIMIT => Ok(v * scale),
        _ => Err(bad(
            word,
            format!("`{}` is not a duration", word.text),
            "a duration expected",
            Some(format!(
                "write seconds (`0.5s`, `2`) or milliseconds (`500ms`), at most {LINE_TIME_LIMIT} s"
            )),
        )),
    }
}

/// `+x`, `-rz`, `x`, `j2`, `-j2`, `+J6`.
fn axis(word: Word<'_>) -> Result<(Axis, bool), BadLine> {
    let text = word.text.to_ascii_lowercase();
    let (positive, name) = match text.as_bytes().first() {
        Some(b'+') => (true, &text[1..]),
        Some(b'-') => (false, &text[1..]),
        _ => (true, text.as_str()),
    };
    let axis = match name {
        "x" => Some(Axis::X),
        "y" => Some(Axis::Y),
        "z" => Some(Axis::Z),
        "rx" => Some(Axis::Rx),
        "ry" => Some(Axis::Ry),
        "rz" => Some(Axis::Rz),
        _ => name
            .strip_prefix('j')
            .and_then(|n| n.parse::<usize>().ok())
            .filter(|&n| (1..=64).contains(&n))
            .map(|n| Axis::Joint(n - 1)),
    };
    axis.map(|a| (a, positive)).ok_or_else(|| {
        let known = ["x", "y", "z", "rx", "ry", "rz", "j1", "j2", "j3", "j4", "j5", "j6"];
        bad(
            word,
            format!("unknown axis `{}`", word.text),
            "not an axis",
            Some(suggestion(
                name,
                &known,
                "an axis is x, y, z, rx, ry, rz (WORLD, TOOL) or j1, j2, ... (JOINT, FREE), with an optional + or -",
            )),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_issue_s_lines_read() {
        let cases = [
            (
                "mode world",
                Command::Act(Action::Mode { mode: Mode::World }),
            ),
            ("enable on", Command::Act(Action::Enable { on: true })),
            (
                "jog +x 10",
                Command::Act(Action::Jog {
                    axis: Axis::X,
                    positive: true,
                    by: JogBy::Distance(10.0),
                }),
            ),
            (
                "jog j2 -5",
                Command::Act(Action::Jog {
                    axis: Axis::Joint(1),
                    positive: false,
                    by: JogBy::Distance(5.0),
                }),
            ),
            (
                "hold +z 0.5s",
                Command::HoldKey {
                    axis: Axis::Z,
                    positive: true,
                    seconds: 0.5,
                },
            ),
            ("speed 30", Command::Act(Action::Speed { percent: 30.0 })),
            (
                "record pick",
                Command::Act(Action::Record {
                    name: Some("pick".into()),
                }),
            ),
            (
                "hand close",
                Command::Act(Action::Hand { hand: Hand::Close }),
            ),
            ("estop", Command::Act(Action::EStop)),
            ("reset", Command::Act(Action::Reset)),
            ("step", Command::Act(Action::Step)),
            ("run", Command::Act(Action::Run)),
            ("hold", Command::Act(Action::Hold)),
            ("wait 500ms", Command::Wait { seconds: 0.5 }),
        ];
        for (line, want) in cases {
            assert_eq!(parse_line(line), Ok(Some(want)), "{line}");
        }
        assert_eq!(parse_line("  ; a comment"), Ok(None));
        assert_eq!(parse_line("# a comment"), Ok(None));
        assert_eq!(parse_line(""), Ok(None));
    }

    #[test]
    fn a_typo_points_at_the_word_and_suggests() {
        let err = parse_line("  recrod p1").unwrap_err();
        assert_eq!((err.start, err.len), (2, 6));
        assert_eq!(
            err.help
                .as_deref()
                .map(|h| h.starts_with("did you mean `record`?")),
            Some(true)
        );
        let err = parse_line("jog +q 10").unwrap_err();
        assert_eq!((err.start, err.len), (4, 2));
        let err = parse_line("speed 300").unwrap_err();
        assert_eq!((err.start, err.len), (6, 3));
        let err = parse_line("mode wrold").unwrap_err();
        assert!(err.help.unwrap().starts_with("did you mean `world`?"));
        let err = parse_line("enable").unwrap_err();
        assert_eq!(err.start, 6);
        assert_eq!(err.message, "`enable` needs on or off");
    }
}
