//! The events JSON Lines file (spec section 6): one object per line, keys in a fixed order
//! (`t`, `kind`, `line`, then the kind's fields in the order of the spec), no spaces, `t` and
//! other reals with exactly 6 decimals (never `-0.000000`), whole numbers as integers, strings
//! escaped by serde_json. The same events always give the same bytes.

use std::io::{BufWriter, Write};

use crate::sim::{OutputError, fixed6};

/// What happened.
#[derive(Debug, Clone, PartialEq)]
pub enum EventKind {
    /// An output or soft signal changed, or an input changed by the cell's script.
    Signal {
        /// The signal number.
        signal: i64,
        /// Its new state.
        on: bool,
    },
    /// `TYPE` output.
    Type {
        /// The text, without the final line break.
        text: String,
    },
    /// The jaws came to rest, caught a part (they stop at its width, `held` true) or let go of
    /// one (`held` false, at the opening it was held at).
    Grip {
        /// Jaw opening, mm.
        opening: f64,
        /// Whether it holds a part.
        held: bool,
    },
    /// The gripper (or the part it holds) started touching an object: a box, an obstacle,
    /// `table` or `floor`.
    Contact {
        /// The object's name.
        object: String,
        /// That object's share of `FORCE()` in the period the contact started, N.
        force: f64,
    },
    /// A REACT or REACTI fired.
    Reaction {
        /// The signal that triggered it (negative: it went off).
        signal: i64,
        /// The program called.
        program: String,
    },
    /// The program stopped (HALT, STOP, end, PAUSE, ...).
    Stop {
        /// Why, in words.
        reason: String,
    },
    /// A continuous-path blend started: the motion at the event's `line` was entered from the
    /// motion at line `from`, their profiles overlapping for `overlap` seconds from now.
    Blend {
        /// The source line of the motion left.
        from: u32,
        /// How long the two motions overlap, s.
        overlap: f64,
    },
    /// A runtime error.
    Error {
        /// Its diagnostic code, e.g. `rpl::runtime::undefined_value`.
        code: String,
        /// Its message.
        message: String,
    },
}

impl EventKind {
    /// The `kind` key's value.
    pub fn name(&self) -> &'static str {
        match self {
            EventKind::Signal { .. } => "signal",
            EventKind::Type { .. } => "type",
            EventKind::Grip { .. } => "grip",
            EventKind::Contact { .. } => "contact",
            EventKind::Reaction { .. } => "reaction",
            EventKind::Stop { .. } => "stop",
            EventKind::Blend { .. } => "blend",
            EventKind::Error { .. } => "error",
        }
    }
}

/// One event.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Simulated time, s.
    pub t: f64,
    /// The source line it happened at; 0 when there is none.
    pub line: u32,
    /// What happened.
    pub kind: EventKind,
}

/// The JSON object of one event, without the line break.
pub fn format_event(event: &Event) -> Result<String, OutputError> {
    let mut out = String::with_capacity(64);
    out.push_str("{\"t\":");
    out.push_str(&real("t", event.t)?);
    out.push_str(",\"kind\":\"");
    out.push_str(event.kind.name());
    out.push_str("\",\"line\":");
    out.push_str(&event.line.to_string());
    let mut key = |name: &str, json: String| {
        out.push_str(",\"");
        out.push_str(name);
        out.push_str("\":");
        out.push_str(&json);
    };
    match &event.kind {
        EventKind::Signal { signal, on } => {
            key("signal", signal.to_string());
            key("on", on.to_string());
        }
        EventKind::Type { text } => key("text", string(text)),
        EventKind::Grip { opening, held } => {
            key("opening", real("opening", *opening)?);
            key("held", held.to_string());
        }
        EventKind::Contact { object, force } => {
            key("object", string(object));
            key("force", real("force", *force)?);
        }
        EventKind::Reaction { signal, program } => {
            key("signal", signal.to_string());
            key("program", string(program));
        }
        EventKind::Stop { reason } => key("reason", string(reason)),
        EventKind::Blend { from, overlap } => {
            key("from", from.to_string());
            key("overlap", real("overlap", *overlap)?);
        }
        EventKind::Error { code, message } => {
            key("code", string(code));
            key("message", string(message));
        }
    }
    out.push('}');
    Ok(out)
}

fn real(field: &str, x: f64) -> Result<String, OutputError> {
    if x.is_finite() {
        Ok(fixed6(x))
    } else {
        Err(OutputError::NotFinite {
            what: "events",
            field: field.to_string(),
            value: x,
        })
    }
}

fn string(s: &str) -> String {
    // Serializing a str cannot fail; the fallback keeps the line valid JSON all the same.
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".to_string())
}

/// Writes events to any writer, buffered, one JSON object per line.
pub struct EventWriter<W: Write> {
    out: BufWriter<W>,
}

impl<W: Write> EventWriter<W> {
    /// Starts an events file.
    pub fn new(out: W) -> Self {
        EventWriter {
            out: BufWriter::new(out),
        }
    }

    /// Appends one event.
    pub fn write(&mut self, event: &Event) -> Result<(), OutputError> {
        let line = format_event(event)?;
        self.out
            .write_all(line.as_bytes())
            .and_then(|_| self.out.write_all(b"\n"))
            .map_err(|source| OutputError::Io {
                what: "events",
                source,
            })
    }

    /// Flushes the buffer and returns the writer.
    pub fn finish(self) -> Result<W, OutputError> {
        self.out.into_inner().map_err(|e| OutputError::Io {
            what: "events",
            source: e.into_error(),
        })
    }
}
