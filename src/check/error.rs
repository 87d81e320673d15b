//! Static check diagnostics: one variant per check, each with a stable code, span labels and a
//! help line.

use miette::{Diagnostic, NamedSource};

use crate::ast::Span;

/// A problem found by the static checks (no execution needed). All are errors: the checks
/// report only what is certain.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Diagnostic)]
pub enum CheckDiagnostic {
    /// `CALL`, `REACT`, `REACTI` or `REACTE` of a program defined neither in the module nor in
    /// the programs known from elsewhere.
    #[error("program `{name}` is not defined")]
    #[diagnostic(code(rpl::check::undefined_program))]
    UndefinedProgram {
        /// The program name as written.
        name: String,
        /// Where it is named.
        #[label("no program of this name")]
        span: Span,
        /// The nearest defined name, or how to define it.
        #[help]
        help: String,
    },

    /// A `CALL` with more arguments than the program has parameters. (Fewer is allowed: V+
    /// leaves the missing parameters undefined.)
    #[error("`{program}` takes {expected} argument{}, {given} given", plural(*expected))]
    #[diagnostic(
        code(rpl::check::argument_count),
        help("remove the extra arguments, or add parameters to `.PROGRAM {program}(...)`")
    )]
    ArgumentCount {
        /// The program called.
        program: String,
        /// Its number of parameters.
        expected: usize,
        /// The number of arguments written.
        given: usize,
        /// The call.
        #[label("{given} arguments")]
        span: Span,
        /// The program's header, when it is in this module.
        #[label("defined here")]
        definition: Option<Span>,
    },

    /// `GOTO`, `IF ... THEN label` or `GRASP d, label` to a step label the program lacks.
    #[error("label {label} is not defined in program `{program}`")]
    #[diagnostic(code(rpl::check::missing_label))]
    MissingLabel {
        /// The label number.
        label: u32,
        /// The program.
        program: String,
        /// The label operand.
        #[label("no step has this label")]
        span: Span,
        /// The labels the program has.
        #[help]
        help: String,
    },

    /// Two steps of one program with the same label.
    #[error("label {label} is used twice in program `{program}`")]
    #[diagnostic(
        code(rpl::check::duplicate_label),
        help("give each step label one line; GOTO {label} cannot tell them apart")
    )]
    DuplicateLabel {
        /// The label number.
        label: u32,
        /// The program.
        program: String,
        /// The second use.
        #[label("used again here")]
        span: Span,
        /// The first use.
        #[label("first used here")]
        first: Span,
    },

    /// A value of one type where another is required: a string where a real is required, a
    /// real where a string or a location is required.
    #[error("{found} where {expected} is required")]
    #[diagnostic(code(rpl::check::type_mismatch))]
    TypeMismatch {
        /// What the context needs ("a real").
        expected: &'static str,
        /// What the expression is ("a string").
        found: &'static str,
        /// The expression.
        #[label("this is {found}")]
        span: Span,
        /// How to convert, or what the context is.
        #[help]
        help: String,
    },

    /// A precision point (`#p`: joint values) used where a transformation is required.
    #[error("a precision point where a transformation is required")]
    #[diagnostic(code(rpl::check::precision_point_as_transformation))]
    PrecisionPointAsTransformation {
        /// The expression.
        #[label("joint values, not a Cartesian pose")]
        span: Span,
        /// What needs the transformation.
        #[help]
        help: String,
    },

    /// A variable read where no path from the program start has assigned it.
    #[error("`{name}` is read before it is assigned")]
    #[diagnostic(code(rpl::check::read_before_assignment))]
    ReadBeforeAssignment {
        /// The variable as written.
        name: String,
        /// The read.
        #[label("not assigned on any path to here")]
        span: Span,
        /// How to fix it.
        #[help]
        help: String,
    },
}

fn plural(count: usize) -> &'static str {
    if count == 1 { "" } else { "s" }
}

impl CheckDiagnostic {
    /// The stable code, `rpl::check::<what>`.
    pub fn code(&self) -> &'static str {
        match self {
            CheckDiagnostic::UndefinedProgram { .. } => "rpl::check::undefined_program",
            CheckDiagnostic::ArgumentCount { .. } => "rpl::check::argument_count",
            CheckDiagnostic::MissingLabel { .. } => "rpl::check::missing_label",
            CheckDiagnostic::DuplicateLabel { .. } => "rpl::check::duplicate_label",
            CheckDiagnostic::TypeMismatch { .. } => "rpl::check::type_mismatch",
            CheckDiagnostic::PrecisionPointAsTransformation { .. } => {
                "rpl::check::precision_point_as_transformation"
            }
            CheckDiagnostic::ReadBeforeAssignment { .. } => "rpl::check::read_before_assignment",
        }
    }

    /// The primary span.
    pub fn span(&self) -> Span {
        match self {
            CheckDiagnostic::UndefinedProgram { span, .. }
            | CheckDiagnostic::ArgumentCount { span, .. }
            | CheckDiagnostic::MissingLabel { span, .. }
            | CheckDiagnostic::DuplicateLabel { span, .. }
            | CheckDiagnostic::TypeMismatch { span, .. }
            | CheckDiagnostic::PrecisionPointAsTransformation { span, .. }
            | CheckDiagnostic::ReadBeforeAssignment { span, .. } => *span,
        }
    }

    /// This diagnostic with the source it points into, ready for
    /// [`crate::diagnostic::render`].
    pub fn with_source(&self, name: &str, source: &str) -> miette::Report {
        miette::Report::new(self.clone())
            .with_source_code(NamedSource::new(name, source.to_string()))
    }
}
