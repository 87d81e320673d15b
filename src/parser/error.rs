//! Syntax diagnostics.

use std::fmt;

use miette::{Diagnostic, LabeledSpan, NamedSource, Severity};

use crate::diagnostic::SourceText;

pub use super::codes::Code;
use crate::ast::Span;

/// How serious a diagnostic is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Level {
    /// The module cannot run.
    Error,
    /// The module loads; something will not behave as in V+.
    Warning,
}

/// One syntax diagnostic: a stable code, a message, the primary span with a label saying what
/// was expected and what was found, secondary labels (such as "block opened here") and an
/// optional help line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct SyntaxError {
    /// The stable code.
    pub code: Code,
    /// Error or warning.
    pub level: Level,
    /// The one-line message (no final period).
    pub message: String,
    /// Where the problem is.
    pub span: Span,
    /// The label on the primary span.
    pub label: String,
    /// Other places involved, with their labels.
    pub secondary: Vec<(Span, String)>,
    /// A hint on how to fix it.
    pub help: Option<String>,
}

impl SyntaxError {
    /// An error with a primary label.
    pub fn new(
        code: Code,
        message: impl Into<String>,
        span: Span,
        label: impl Into<String>,
    ) -> Self {
        SyntaxError {
            code,
            level: Level::Error,
            message: message.into(),
            span,
            label: label.into(),
            secondary: Vec::new(),
            help: None,
        }
    }

    /// Adds a help line.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// Adds a secondary label.
    pub fn with_secondary(mut self, span: Span, label: impl Into<String>) -> Self {
        self.secondary.push((span, label.into()));
        self
    }

    /// Makes this a warning.
    pub fn warning(mut self) -> Self {
        self.level = Level::Warning;
        self
    }

    /// True for errors (not warnings).
    pub fn is_error(&self) -> bool {
        self.level == Level::Error
    }

    /// This diagnostic together with its source text, ready to render with
    /// [`crate::diagnostic::render`].
    pub fn with_source(&self, name: &str, source: &str) -> WithSource {
        self.with_source_text(name, &SourceText::new(source))
    }

    /// This diagnostic with a source shared by many (no copy of the text): see
    /// [`crate::diagnostic::render_file_diagnostics`].
    pub fn with_source_text(&self, name: &str, source: &SourceText) -> WithSource {
        WithSource {
            error: self.clone(),
            code_source: NamedSource::new(name, source.clone()),
        }
    }
}

impl Diagnostic for SyntaxError {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(self.code.as_str()))
    }

    fn severity(&self) -> Option<Severity> {
        Some(match self.level {
            Level::Error => Severity::Error,
            Level::Warning => Severity::Warning,
        })
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|help| Box::new(help) as Box<dyn fmt::Display>)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let primary = LabeledSpan::new_primary_with_span(Some(self.label.clone()), self.span);
        let secondary = self
            .secondary
            .iter()
            .map(|(span, label)| LabeledSpan::new_with_span(Some(label.clone()), *span));
        Some(Box::new(std::iter::once(primary).chain(secondary)))
    }
}

/// A [`SyntaxError`] with the source it points into, for rendering.
#[derive(Debug, thiserror::Error)]
#[error("{}", error.message)]
pub struct WithSource {
    error: SyntaxError,
    code_source: NamedSource<SourceText>,
}

impl Diagnostic for WithSource {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.error.code()
    }

    fn severity(&self) -> Option<Severity> {
        self.error.severity()
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.error.help()
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        self.error.labels()
    }

    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.code_source)
    }
}
