//! Errors of loading a cell file: each one names the file and, where the fault is in the text,
//! points at the TOML span (both spans where two entries clash), with a help line saying how to
//! fix it.

use std::sync::Arc;

use miette::{Diagnostic, NamedSource, SourceSpan};
use thiserror::Error;

/// The source text of a cell file, named after the file, for the diagnostic's snippet. Shared
/// (`Arc`) so that the error stays small when callers embed it in their own errors.
pub type CellSource = Arc<NamedSource<String>>;

/// Why a cell file (or a cell name) could not be turned into a [`crate::cell::Cell`].
#[derive(Debug, Error, Diagnostic)]
pub enum CellFileError {
    /// The text is not valid TOML.
    #[error("{file}: not valid TOML: {message}")]
    #[diagnostic(
        code(rpl::cell::syntax),
        help("cell files are TOML; see the README's \"Cell files\" section for the layout")
    )]
    Syntax {
        file: Arc<str>,
        message: String,
        #[source_code]
        src: CellSource,
        #[label("here")]
        span: SourceSpan,
    },

    /// A required key is absent.
    #[error("{file}: missing field `{field}` in {table}")]
    #[diagnostic(code(rpl::cell::missing_field))]
    MissingField {
        file: Arc<str>,
        field: String,
        /// Where the key was expected, such as `[table]` or `box 2`.
        table: String,
        #[source_code]
        src: CellSource,
        #[label("`{field}` is missing here")]
        span: SourceSpan,
        #[help]
        help: String,
    },

    /// A value has the wrong TOML type (a string where a number was expected, ...).
    #[error("{file}: {field} must be {expected}, found {found}")]
    #[diagnostic(code(rpl::cell::wrong_type))]
    WrongType {
        file: Arc<str>,
        field: String,
        expected: &'static str,
        found: &'static str,
        #[source_code]
        src: CellSource,
        #[label("expected {expected}")]
        span: SourceSpan,
        #[help]
        help: String,
    },

    /// An array has the wrong number of elements (`xyz` not 3 numbers, ...).
    #[error("{file}: {field} must have {expected} elements, found {found}")]
    #[diagnostic(code(rpl::cell::wrong_length))]
    WrongLength {
        file: Arc<str>,
        field: String,
        expected: usize,
        found: usize,
        #[source_code]
        src: CellSource,
        #[label("{found} elements")]
        span: SourceSpan,
        #[help]
        help: String,
    },

    /// A key the format does not know here (usually a typo, or a key of another sensor kind).
    #[error("{file}: unknown key `{key}` in {table}")]
    #[diagnostic(code(rpl::cell::unknown_key))]
    UnknownKey {
        file: Arc<str>,
        key: String,
        table: String,
        #[source_code]
        src: CellSource,
        #[label("unknown key")]
        span: SourceSpan,
        #[help]
        help: String,
    },

    /// A number or string out of its domain: a negative size or mass, a negative event time, a
    /// threshold beyond a proximity sensor's range, an empty name, ...
    #[error("{file}: invalid {field}: {reason}")]
    #[diagnostic(code(rpl::cell::invalid_value))]
    InvalidValue {
        file: Arc<str>,
        field: String,
        reason: String,
        #[source_code]
        src: CellSource,
        #[label("{reason}")]
        span: SourceSpan,
        #[help]
        help: String,
    },

    /// A number outside its documented physical range (`cell::ranges`).
    #[error("{file}: {field} is out of range: {reason}")]
    #[diagnostic(code(rpl::cell::out_of_range))]
    OutOfRange {
        file: Arc<str>,
        field: String,
        /// The value (readable: `1e308`, not 309 digits) and the range it is outside of.
        reason: String,
        #[source_code]
        src: CellSource,
        #[label("out of range")]
        span: SourceSpan,
        #[help]
        help: String,
    },

    /// More entries of one kind than a cell file may have (`cell::ranges`).
    #[error("{file}: {count} [[{what}]] entries, more than the {max} a cell file may have")]
    #[diagnostic(
        code(rpl::cell::too_many),
        help("a cell holds at most 1000 boxes, 1000 obstacles, 1000 sensors and 10000 events")
    )]
    TooMany {
        file: Arc<str>,
        what: String,
        count: usize,
        max: usize,
        #[source_code]
        src: CellSource,
        #[label("entry {} and the ones after it are too many", max + 1)]
        span: SourceSpan,
    },

    /// An input signal number outside 1001..1999.
    #[error("{file}: {field} is {signal}, not an input signal")]
    #[diagnostic(
        code(rpl::cell::bad_signal),
        help(
            "the cell drives input signals, 1001 to 1999 (outputs 1..512 are the program's, internal 2001..2512 are not wired)"
        )
    )]
    BadSignal {
        file: Arc<str>,
        field: String,
        signal: i64,
        #[source_code]
        src: CellSource,
        #[label("not in 1001..1999")]
        span: SourceSpan,
    },

    /// A sensor `kind` other than `force`, `part_present` or `proximity`.
    #[error("{file}: sensor `{sensor}` has unknown kind `{found}`")]
    #[diagnostic(code(rpl::cell::unknown_sensor_kind))]
    UnknownSensorKind {
        file: Arc<str>,
        sensor: String,
        found: String,
        #[source_code]
        src: CellSource,
        #[label("not a sensor kind")]
        span: SourceSpan,
        #[help]
        help: String,
    },

    /// A `colour` that is neither a known colour name nor `#rrggbb`.
    #[error("{file}: unknown colour `{found}` for {owner}")]
    #[diagnostic(code(rpl::cell::unknown_colour))]
    UnknownColour {
        file: Arc<str>,
        owner: String,
        found: String,
        #[source_code]
        src: CellSource,
        #[label("not a colour")]
        span: SourceSpan,
        #[help]
        help: String,
    },

    /// Two boxes, obstacles or sensors with the same name (names are compared ignoring case).
    #[error("{file}: the name `{name}` is used twice")]
    #[diagnostic(
        code(rpl::cell::duplicate_name),
        help(
            "boxes, obstacles and sensors share one set of names (ignoring case), so that events and functions name one thing; rename one of them"
        )
    )]
    DuplicateName {
        file: Arc<str>,
        name: String,
        #[source_code]
        src: CellSource,
        #[label("first named here")]
        first: SourceSpan,
        #[label("named again here")]
        second: SourceSpan,
    },

    /// A box or obstacle whose rotation does not put one of its edges vertical.
    #[error("{file}: {object} does not stand upright: `rpy` {rpy} tilts every edge")]
    #[diagnostic(code(rpl::cell::not_upright))]
    NotUpright {
        file: Arc<str>,
        object: String,
        /// The angles as written, `[rx, ry, rz]`.
        rpy: String,
        #[source_code]
        src: CellSource,
        #[label("no edge vertical")]
        span: SourceSpan,
        #[help]
        help: String,
    },

    /// A box that reaches into the table top.
    #[error(
        "{file}: box `{name}` goes {depth} mm into the table",
        depth = crate::numtext::Num(*depth)
    )]
    #[diagnostic(code(rpl::cell::in_table))]
    InTable {
        file: Arc<str>,
        name: String,
        depth: f64,
        #[source_code]
        src: CellSource,
        #[label("the box's bottom is below the table top")]
        span: SourceSpan,
        #[label("the table top")]
        table: SourceSpan,
        #[help]
        help: String,
    },

    /// Two solids that share volume: a box with another box, or a box with an obstacle.
    #[error(
        "{file}: {first_name} and {second_name} overlap by {depth} mm",
        depth = crate::numtext::Num(*depth)
    )]
    #[diagnostic(code(rpl::cell::overlap))]
    Overlap {
        file: Arc<str>,
        /// What the message calls them: ``box `A` ``, ``obstacle `D` ``.
        first_name: Box<str>,
        second_name: Box<str>,
        depth: f64,
        #[source_code]
        src: CellSource,
        #[label("{first_name}")]
        first: SourceSpan,
        #[label("{second_name}")]
        second: SourceSpan,
        #[help]
        help: &'static str,
    },

    /// A box with nothing under its bottom face: not on the table, an obstacle or another box.
    #[error(
        "{file}: box `{name}` floats: nothing is under its bottom face at z = {bottom} mm",
        bottom = crate::numtext::Num(*bottom)
    )]
    #[diagnostic(code(rpl::cell::floating))]
    Floating {
        file: Arc<str>,
        name: String,
        bottom: f64,
        #[source_code]
        src: CellSource,
        #[label("nothing under this box")]
        span: SourceSpan,
        #[help]
        help: String,
    },

    /// Two things drive the same input signal: two sensors, a sensor and a scripted event, or
    /// two events switching it at the same time.
    #[error("{file}: input signal {signal} is driven twice: {reason}")]
    #[diagnostic(code(rpl::cell::signal_conflict))]
    SignalConflict {
        file: Arc<str>,
        signal: i64,
        reason: String,
        #[source_code]
        src: CellSource,
        #[label("first here")]
        first: SourceSpan,
        #[label("again here")]
        second: SourceSpan,
        #[help]
        help: &'static str,
    },

    /// The cell file could not be read.
    #[error("cannot read cell file `{path}`: {reason}")]
    #[diagnostic(code(rpl::cell::unreadable))]
    Unreadable {
        path: String,
        reason: String,
        #[help]
        help: String,
    },

    /// The cell file is a directory, or larger than RPL reads (`rpl::file::*`).
    #[error(transparent)]
    #[diagnostic(transparent)]
    File(crate::fsutil::FileError),

    /// Neither a built-in cell nor an existing file.
    #[error("unknown cell `{name}`")]
    #[diagnostic(code(rpl::cell::unknown_cell))]
    UnknownCell {
        name: String,
        #[help]
        help: String,
    },
}
