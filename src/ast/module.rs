//! Modules: programs and data sections (V+ module format, spec section 1).

use super::{Comment, Name, Span, Stmt};

/// A parsed source file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Module {
    /// Programs and data sections in source order, with the comment/blank lines between them.
    pub items: Vec<Item>,
    /// The whole source.
    pub span: Span,
}

/// A top-level item of a module.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// `.PROGRAM name(params) ... .END`.
    Program(Program),
    /// A `.LOCATIONS`, `.REALS`, `.DOUBLES` or `.STRINGS` section.
    Data(DataSection),
    /// A comment line outside any section.
    Comment(Comment),
    /// A blank line outside any section (kept for the formatter).
    Blank(Span),
}

/// A program.
#[derive(Debug, Clone, PartialEq)]
pub struct Program {
    /// The program name.
    pub name: Name,
    /// The formal parameters in order (`$action`, `a[]`).
    pub params: Vec<Param>,
    /// The comment on the `.PROGRAM` line.
    pub comment: Option<Comment>,
    /// The statements.
    pub body: Vec<Stmt>,
    /// The `.END` line (`None` when missing: reported).
    pub end: Option<Span>,
    /// The `.PROGRAM` line (keyword to closing parenthesis).
    pub header_span: Span,
    /// From `.PROGRAM` to the end of `.END`.
    pub span: Span,
}

impl Program {
    /// Whether a diagnostic at `span` belongs to this program: it starts within the
    /// program's text (an empty program counts its first byte).
    pub fn encloses(&self, span: Span) -> bool {
        span.start >= self.span.start && span.start < self.span.end.max(self.span.start + 1)
    }
}

/// A formal parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// The parameter name.
    pub name: Name,
    /// `a[]`: the parameter is a whole array.
    pub array: bool,
    /// Where it is written.
    pub span: Span,
}

/// Kinds of data section.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DataKind {
    /// `.LOCATIONS`: transformations and precision points.
    Locations,
    /// `.REALS`.
    Reals,
    /// `.DOUBLES` (reals in RPL).
    Doubles,
    /// `.STRINGS`.
    Strings,
}

/// A data section `.LOCATIONS` / `.REALS` / `.DOUBLES` / `.STRINGS` ... `.END`.
#[derive(Debug, Clone, PartialEq)]
pub struct DataSection {
    /// Which section.
    pub kind: DataKind,
    /// The entries in order.
    pub entries: Vec<DataEntry>,
    /// Comment lines inside the section, in order (the formatter re-inserts them by span).
    pub comments: Vec<Comment>,
    /// The `.END` line (`None` when missing: reported).
    pub end: Option<Span>,
    /// The section header line.
    pub header_span: Span,
    /// From the header to the end of `.END`.
    pub span: Span,
}

/// One entry of a data section.
#[derive(Debug, Clone, PartialEq)]
pub struct DataEntry {
    /// The variable name (prefix included).
    pub name: Name,
    /// Array indices of an element entry (`c2f[0]  1.5`), empty for a scalar.
    pub indices: Vec<u32>,
    /// The value.
    pub value: DataValue,
    /// Comment on the entry's first line.
    pub comment: Option<Comment>,
    /// From the name to the last value (over continuation lines).
    pub span: Span,
}

/// The value of a data entry, raw as stored (building poses is the interpreter's job).
#[derive(Debug, Clone, PartialEq)]
pub enum DataValue {
    /// A transformation: the 12 numbers as stored, in V+ order: the rotation matrix column by
    /// column (x axis `n`, y axis `o`, z axis `a`, 3 numbers each), then `x y z` in mm.
    Transformation([f64; 12]),
    /// A precision point: joint values (deg or mm).
    PrecisionPoint(Vec<f64>),
    /// A real.
    Real(f64),
    /// A string (doubled quotes already undone).
    String(String),
    /// An entry whose value could not be read (reported).
    Error,
}
