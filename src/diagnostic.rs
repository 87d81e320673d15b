//! Rendering of miette diagnostics, shared by every front-end and by the snapshot tests.
//!
//! Every layer reports errors as its own `thiserror` + `miette::Diagnostic` types with a stable
//! code (`rpl::<layer>::<what>`); this module only turns them into text.

use std::fmt;
use std::sync::Arc;

use miette::{
    Diagnostic, GraphicalReportHandler, GraphicalTheme, LabeledSpan, MietteError,
    MietteSpanContents, SourceCode, SourceSpan, SpanContents,
};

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

/// The most diagnostics of one file rendered in full (`rpl check`, `rpl run`, `rpl test`,
/// the monitor's LOAD); a line says how many more there are. Nobody reads thousands, and
/// `rpl check --format json` lists them all.
pub const MAX_RENDERED: usize = 100;

/// A source text shared by many diagnostics, with its line starts, so that rendering one
/// diagnostic reads only the lines around its span (miette's own excerpt scans the text from
/// its start, which made rendering every error of a large file quadratic). The excerpts are
/// those miette makes from the whole text, line numbers included.
#[derive(Debug, Clone)]
pub struct SourceText {
    text: Arc<str>,
    line_starts: Arc<[usize]>,
}

impl SourceText {
    /// Indexes `text` (one pass); a CR alone is shown as a line break
    /// ([`crate::ast::excerpt_text`]).
    pub fn new(text: &str) -> Self {
        SourceText {
            line_starts: crate::ast::line_starts(text).into(),
            text: crate::ast::excerpt_text(text).into(),
        }
    }

    /// The text as excerpts show it.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The 0-based line holding byte `offset`.
    fn line_of(&self, offset: usize) -> usize {
        self.line_starts.partition_point(|&start| start <= offset) - 1
    }
}

impl SourceCode for SourceText {
    fn read_span<'a>(
        &'a self,
        span: &SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn SpanContents<'a> + 'a>, MietteError> {
        let end = span.offset() + span.len();
        if end > self.text.len() {
            return Err(MietteError::OutOfBounds);
        }
        // The window: from one line before the first context line to one line after the
        // last, so that miette's scan of it starts and stops where its scan of the whole text
        // would.
        let first = self
            .line_of(span.offset())
            .saturating_sub(context_lines_before + 1);
        let last = self.line_of(end.saturating_sub(1).max(span.offset())) + context_lines_after + 2;
        let start = self.line_starts[first];
        let stop = self
            .line_starts
            .get(last + 1)
            .copied()
            .unwrap_or(self.text.len());
        let window = &self.text.as_bytes()[start..stop];
        let inner = SourceSpan::new((span.offset() - start).into(), span.len());
        let contents = window.read_span(&inner, context_lines_before, context_lines_after)?;
        Ok(Box::new(MietteSpanContents::new(
            contents.data(),
            SourceSpan::new(
                (contents.span().offset() + start).into(),
                contents.span().len(),
            ),
            contents.line() + first,
            contents.column(),
            contents.line_count() + first,
        )))
    }
}

/// Renders the syntax diagnostics of one file: the first [`MAX_RENDERED`] in full against one
/// shared, line-indexed copy of the source (linear in the file's size and the number shown),
/// then a line saying how many more there are.
pub fn render_file_diagnostics(
    name: &str,
    source: &SourceText,
    diagnostics: &[crate::parser::SyntaxError],
    color: bool,
) -> String {
    let mut out = String::new();
    for diagnostic in diagnostics.iter().take(MAX_RENDERED) {
        out.push_str(&render(
            &diagnostic.with_source_text(name, source),
            color,
            DEFAULT_WIDTH,
        ));
    }
    if diagnostics.len() > MAX_RENDERED {
        let more = diagnostics.len() - MAX_RENDERED;
        let errors = diagnostics[MAX_RENDERED..]
            .iter()
            .filter(|d| d.is_error())
            .count();
        out.push_str(&format!(
            "... and {more} more diagnostic{} in {name} ({errors} error{}); `rpl check --format json {name}` lists them all\n",
            if more == 1 { "" } else { "s" },
            if errors == 1 { "" } else { "s" }));
    }
    out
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
    use rand::{Rng, SeedableRng};

    /// Every excerpt of the indexed source is miette's excerpt of the whole text (as shown,
    /// lone CRs as line breaks): same bytes, span, line, column and line count, over random
    /// texts with every kind of line break and multi-byte characters, random spans and
    /// context sizes.
    #[test]
    fn excerpts_are_those_of_the_whole_text() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(22);
        let pieces = [
            "a", "bc", " ", "\n", "\r\n", "\r", "é", "\r\r\n", "\n\n", "x = 1",
        ];
        for _ in 0..crate::test_support::cases(3000) {
            let mut text = String::new();
            for _ in 0..rng.random_range(0..40) {
                text.push_str(pieces[rng.random_range(0..pieces.len())]);
            }
            let boundaries: Vec<usize> = (0..=text.len())
                .filter(|&i| text.is_char_boundary(i))
                .collect();
            let a = boundaries[rng.random_range(0..boundaries.len())];
            let b = boundaries[rng.random_range(0..boundaries.len())];
            let span = SourceSpan::new(a.min(b).into(), a.max(b) - a.min(b));
            let (before, after) = (rng.random_range(0..4), rng.random_range(0..4));
            let indexed = SourceText::new(&text);
            let shown = crate::ast::excerpt_text(&text);
            let whole = shown.as_str().read_span(&span, before, after);
            let part = indexed.read_span(&span, before, after);
            match (whole, part) {
                (Ok(whole), Ok(part)) => {
                    let got = (
                        part.data(),
                        *part.span(),
                        part.line(),
                        part.column(),
                        part.line_count(),
                    );
                    let want = (
                        whole.data(),
                        *whole.span(),
                        whole.line(),
                        whole.column(),
                        whole.line_count(),
                    );
                    assert_eq!(got, want, "{text:?} {span:?} {before} {after}");
                }
                (Err(_), Err(_)) => {}
                (whole, part) => panic!(
                    "{text:?} {span:?}: whole {:?}, indexed {:?}",
                    whole.is_ok(),
                    part.is_ok()
                ),
            }
        }
    }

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
