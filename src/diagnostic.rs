//! Rendering of miette diagnostics, shared by every front-end and by the snapshot tests.
//!
//! Every layer reports errors as its own `thiserror` + `miette::Diagnostic` types with a stable
//! code (`rpl::<layer>::<what>`); this module only turns them into text.

use std::fmt;

use miette::{Diagnostic, GraphicalReportHandler, GraphicalTheme, LabeledSpan, SourceCode};

/// Width of rendered diagnostics in tests and when the terminal width is unknown.
pub const DEFAULT_WIDTH: usize = 80;

/// Renders a diagnostic as the user sees it. Labels whose span cannot be read from the
/// diagnostic's source are left out (the message still says what happened), so a rendering
/// never shows miette's "Failed to read contents for label" line. `color` selects ANSI colours (a terminal) or plain
/// Unicode (pipes, files, snapshot tests).
pub fn render(diagnostic: &dyn Diagnostic, color: bool, width: usize) -> String {
    let theme = if color {
        GraphicalTheme::unicode()
    } else {
        GraphicalTheme::unicode_nocolor()
    };
    let handler = GraphicalReportHandler::new_themed(theme)
        .with_width(width)
        .with_links(false);
    let mut out = String::new();
    // Writing into a String cannot fail; a formatting error from a diagnostic's own Display
    // implementation is reported in place rather than lost.
    let readable = Readable::new(diagnostic, None);
    if let Err(err) = handler.render_report(&mut out, &readable) {
        out.push_str(&format!("(could not render diagnostic: {err})\n"));
    }
    out
}

/// Plain, fixed-width rendering used by snapshot tests and non-terminal output.
pub fn render_plain(diagnostic: &dyn Diagnostic) -> String {
    render(diagnostic, false, DEFAULT_WIDTH)
}

/// A diagnostic as it is rendered: the one given, with only the labels its source can show
/// (a related diagnostic without a source of its own is shown in its parent's).
struct Readable<'a> {
    inner: &'a dyn Diagnostic,
    labels: Option<Vec<LabeledSpan>>,
    related: Vec<Readable<'a>>,
}

impl<'a> Readable<'a> {
    fn new(inner: &'a dyn Diagnostic, parent_source: Option<&'a dyn SourceCode>) -> Self {
        let source = inner.source_code().or(parent_source);
        let labels = inner.labels().map(|labels| {
            labels
                .filter(|label| {
                    source.is_some_and(|source| source.read_span(label.inner(), 0, 0).is_ok())
                })
                .collect()
        });
        let related = inner
            .related()
            .map(|related| related.map(|r| Readable::new(r, source)).collect())
            .unwrap_or_default();
        Readable {
            inner,
            labels,
            related,
        }
    }
}

impl fmt::Debug for Readable<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.inner, f)
    }
}

impl fmt::Display for Readable<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self.inner, f)
    }
}

impl std::error::Error for Readable<'_> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.inner.source()
    }
}

impl Diagnostic for Readable<'_> {
    fn code<'b>(&'b self) -> Option<Box<dyn fmt::Display + 'b>> {
        self.inner.code()
    }

    fn severity(&self) -> Option<miette::Severity> {
        self.inner.severity()
    }

    fn help<'b>(&'b self) -> Option<Box<dyn fmt::Display + 'b>> {
        self.inner.help()
    }

    fn url<'b>(&'b self) -> Option<Box<dyn fmt::Display + 'b>> {
        self.inner.url()
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        self.inner.source_code()
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let labels = self.labels.as_ref()?;
        Some(Box::new(labels.iter().cloned()))
    }

    fn related<'b>(&'b self) -> Option<Box<dyn Iterator<Item = &'b dyn Diagnostic> + 'b>> {
        if self.related.is_empty() {
            return None;
        }
        Some(Box::new(self.related.iter().map(|r| r as &dyn Diagnostic)))
    }

    fn diagnostic_source(&self) -> Option<&dyn Diagnostic> {
        self.inner.diagnostic_source()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A diagnostic whose label lies past the end of its source.
    #[derive(Debug, thiserror::Error, miette::Diagnostic)]
    #[error("collision with D: 3.9 mm deep")]
    #[diagnostic(code(rpl::test::out_of_bounds), help("a help line"))]
    struct OutOfBounds {
        #[source_code]
        src: String,
        #[label("here")]
        span: miette::SourceSpan,
        #[label("and here")]
        inside: miette::SourceSpan,
    }

    #[test]
    fn a_label_outside_its_source_is_left_out() {
        let diagnostic = OutOfBounds {
            src: "HERE p1".into(),
            span: (0, 34).into(),
            inside: (0, 4).into(),
        };
        // miette itself renders the bad label as an error line.
        let mut raw = String::new();
        GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor())
            .render_report(&mut raw, &diagnostic)
            .unwrap();
        assert!(raw.contains("Failed to read contents for label"), "{raw}");
        let text = render_plain(&diagnostic);
        assert!(!text.contains("Failed to read"), "{text}");
        assert!(text.contains("collision with D: 3.9 mm deep"), "{text}");
        assert!(
            text.contains("and here"),
            "the readable label stays: {text}"
        );
        assert!(text.contains("help: a help line"), "{text}");
        assert!(text.contains("rpl::test::out_of_bounds"), "{text}");
    }
}
