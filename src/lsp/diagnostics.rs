//! The front end's diagnostics as LSP diagnostics: syntax errors and warnings (V+ statements
//! RPL recognises but does not run are warnings), the static checks, and the dry run's
//! problems. The stable code is the diagnostic's `code`, the help line ends its message, and
//! secondary labels ("block opened here", "first defined here") are related information.

use lsp_types::{
    Diagnostic, DiagnosticRelatedInformation, DiagnosticSeverity, Location, NumberOrString, Uri,
};

use super::dry_run::{DryRunProblem, DryRunSeverity};
use super::text::{Encoding, LineIndex};
use crate::check::CheckDiagnostic;
use crate::parser::{Level, SyntaxError};

/// The `source` of every diagnostic.
pub const SOURCE: &str = "rpl";

/// At most this many diagnostics are published for one module; one more says how many were
/// left out (a file of 50,000 broken lines would otherwise send megabytes on every edit).
pub const MAX_PUBLISHED: usize = 1_000;

/// Converts diagnostics of one module.
pub struct Converter<'a> {
    /// The module's URI (for related information).
    pub uri: &'a Uri,
    /// Its text.
    pub text: &'a str,
    /// Its line index.
    pub lines: &'a LineIndex,
    /// The position encoding.
    pub encoding: Encoding,
}

impl Converter<'_> {
    fn range(&self, span: crate::ast::Span) -> lsp_types::Range {
        self.lines.range(self.text, span, self.encoding)
    }

    fn related(
        &self,
        secondary: &[(crate::ast::Span, String)],
    ) -> Option<Vec<DiagnosticRelatedInformation>> {
        if secondary.is_empty() {
            return None;
        }
        Some(
            secondary
                .iter()
                .map(|(span, label)| DiagnosticRelatedInformation {
                    location: Location::new(self.uri.clone(), self.range(*span)),
                    message: label.clone(),
                })
                .collect(),
        )
    }

    /// A syntax diagnostic.
    pub fn syntax(&self, error: &SyntaxError) -> Diagnostic {
        Diagnostic {
            range: self.range(error.span),
            severity: Some(match error.level {
                Level::Error => DiagnosticSeverity::ERROR,
                Level::Warning => DiagnosticSeverity::WARNING,
            }),
            code: Some(NumberOrString::String(error.code.as_str().to_string())),
            source: Some(SOURCE.to_string()),
            message: message(&error.message, Some(&error.label), error.help.as_deref()),
            related_information: self.related(&error.secondary),
            ..Diagnostic::default()
        }
    }

    /// A static check diagnostic (all are errors).
    pub fn check(&self, check: &CheckDiagnostic) -> Diagnostic {
        let mut labels: Vec<(crate::ast::Span, String)> = miette::Diagnostic::labels(check)
            .map(|labels| {
                labels
                    .map(|label| {
                        let span =
                            crate::ast::Span::new(label.offset(), label.offset() + label.len());
                        (span, label.label().unwrap_or_default().to_string())
                    })
                    .collect()
            })
            .unwrap_or_default();
        let primary = check.span();
        let label = labels
            .iter()
            .position(|(span, _)| *span == primary)
            .map(|index| labels.remove(index).1);
        let help = miette::Diagnostic::help(check).map(|help| help.to_string());
        Diagnostic {
            range: self.range(primary),
            severity: Some(DiagnosticSeverity::ERROR),
            code: Some(NumberOrString::String(check.code().to_string())),
            source: Some(SOURCE.to_string()),
            message: message(&check.to_string(), label.as_deref(), help.as_deref()),
            related_information: self.related(&labels),
            ..Diagnostic::default()
        }
    }

    /// A problem of the dry run.
    pub fn dry_run(&self, problem: &DryRunProblem) -> Diagnostic {
        Diagnostic {
            range: self.range(problem.span),
            severity: Some(match problem.severity {
                DryRunSeverity::Error => DiagnosticSeverity::ERROR,
                DryRunSeverity::Warning => DiagnosticSeverity::WARNING,
            }),
            code: Some(NumberOrString::String(problem.code.clone())),
            source: Some("rpl dry run".to_string()),
            message: message(&problem.message, None, problem.help.as_deref()),
            ..Diagnostic::default()
        }
    }
}

/// `message` and, when they add something, the label and the help line.
fn message(message: &str, label: Option<&str>, help: Option<&str>) -> String {
    let mut text = message.to_string();
    if let Some(label) = label.filter(|label| !label.is_empty() && *label != message) {
        text.push_str(" (");
        text.push_str(label);
        text.push(')');
    }
    if let Some(help) = help.filter(|help| !help.is_empty()) {
        text.push_str("\nhelp: ");
        text.push_str(help);
    }
    text
}

/// Caps a module's diagnostics at [`MAX_PUBLISHED`], adding one that counts the rest.
pub fn cap(mut diagnostics: Vec<Diagnostic>) -> Vec<Diagnostic> {
    if diagnostics.len() <= MAX_PUBLISHED {
        return diagnostics;
    }
    let left_out = diagnostics.len() - MAX_PUBLISHED;
    diagnostics.truncate(MAX_PUBLISHED);
    let range = diagnostics[MAX_PUBLISHED - 1].range;
    diagnostics.push(Diagnostic {
        range,
        severity: Some(DiagnosticSeverity::INFORMATION),
        source: Some(SOURCE.to_string()),
        message: format!(
            "{left_out} more diagnostics in this module are not shown (`rpl check --format json` lists all)",
        ),
        ..Diagnostic::default()
    });
    diagnostics
}
