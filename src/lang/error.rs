//! Errors of the facts language: what was expected, where (file, line, column), as miette diagnostics.

use super::ast::Span;
use std::sync::Arc;

/// What kind of mistake a [`LangError`] reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum LangErrorKind {
    /// The text does not follow the grammar.
    Syntax,
    /// Well-formed text that does not make sense as knowledge (unknown piece, bad number, ...).
    Meaning,
}

/// What the reader expected at the error's position.
#[derive(Clone, Debug, PartialEq)]
pub enum Expected {
    Text(String),
}

impl std::fmt::Display for Expected {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Expected::Text(s) => f.write_str(s),
        }
    }
}

/// An error in a facts file, located by file, line and column.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}", self.headline())]
pub struct LangError {
    pub kind: LangErrorKind,
    /// The complete message without the location: "expected X, found Y" or a meaning error.
    pub message: String,
    pub span: Span,
    /// File name, 1-based line and column, once the source is known.
    pub location: Option<(String, usize, usize)>,
    source_text: Option<Arc<Window>>,
    /// `span` within the shown text.
    shown_span: Span,
}

impl LangError {
    pub fn syntax(span: Span, expected: Expected, found: String) -> LangError {
        LangError {
            kind: LangErrorKind::Syntax,
            message: format!("expected {expected}, found {found}"),
            span,
            location: None,
            source_text: None,
            shown_span: span,
        }
    }

    pub fn meaning(span: Span, message: impl Into<String>) -> LangError {
        LangError { kind: LangErrorKind::Meaning, message: message.into(), span, location: None, source_text: None, shown_span: span }
    }

    /// Attach the file name and its text, so the error can say line and column. The text
    /// shown under the message is the error's line, cut to [`SHOWN`] bytes around the error
    /// when longer (miette cannot draw columns past 65,536, and a megabyte line helps no one);
    /// the headline keeps the true line and column.
    pub fn in_file(mut self, file: &str, src: &str) -> LangError {
        let (line, col) = line_col(src, self.span.start);
        self.location = Some((file.to_string(), line, col));
        let at = floor_char(src, self.span.start.min(src.len()));
        let line_start = src[..at].rfind(['\n', '\r']).map_or(0, |i| i + 1);
        let line_end = src[at..].find(['\n', '\r']).map_or(src.len(), |i| at + i);
        let from = floor_char(src, at.saturating_sub(SHOWN / 2).max(line_start));
        let to = floor_char(src, (from + SHOWN).min(line_end));
        let end = self.span.end.clamp(at, to.max(at));
        // the shown text: as many empty lines as come before, then the window of the error's line
        let mut shown = "\n".repeat(line - 1);
        let offset = shown.len();
        if from > line_start {
            shown.push_str("...");
        }
        let lead = shown.len() - offset;
        shown.push_str(&src[from..to]);
        if to < line_end {
            shown.push_str("...");
        }
        self.shown_span = Span::new(offset + lead + (at - from), offset + lead + (end - from));
        self.source_text = Some(Arc::new(Window { text: miette::NamedSource::new(file, shown), at: self.shown_span.start, column: col - 1 }));
        self
    }

    fn headline(&self) -> String {
        match &self.location {
            Some((f, l, c)) => format!("{f}:{l}:{c}: {}", self.message),
            None => self.message.clone(),
        }
    }
}

impl miette::Diagnostic for LangError {
    fn code<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        Some(Box::new(match self.kind {
            LangErrorKind::Syntax => "robbie::syntax",
            LangErrorKind::Meaning => "robbie::facts",
        }))
    }
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        self.source_text.as_deref().map(|s| s as &dyn miette::SourceCode)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        self.source_text.as_ref()?;
        Some(Box::new(std::iter::once(miette::LabeledSpan::new_with_span(Some("here".into()), self.shown_span))))
    }
}

/// The text an error shows (a window of its line, named as the file). Read at the error's
/// position alone, as miette's `[file:line:col]` header reads it, it reports the column in the
/// file, not in the window.
#[derive(Debug)]
struct Window {
    text: miette::NamedSource<String>,
    /// The error's offset in the shown text.
    at: usize,
    /// Its 0-based column in the file.
    column: usize,
}

impl miette::SourceCode for Window {
    fn read_span<'a>(&'a self, span: &miette::SourceSpan, before: usize, after: usize) -> Result<Box<dyn miette::SpanContents<'a> + 'a>, miette::MietteError> {
        let c = self.text.read_span(span, before, after)?;
        if before > 0 || after > 0 || span.offset() != self.at {
            return Ok(c);
        }
        let name = c.name().unwrap_or_default().to_string();
        Ok(Box::new(miette::MietteSpanContents::new_named(name, c.data(), *c.span(), c.line(), self.column, c.line_count())))
    }
}

/// How much of a long line an error shows around its position (bytes).
pub const SHOWN: usize = 160;

fn floor_char(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// 1-based line and column (in characters) of byte offset `at`. A line ends at LF, CRLF or a
/// lone CR.
pub fn line_col(src: &str, at: usize) -> (usize, usize) {
    let at = at.min(src.len());
    let mut line = 1;
    let mut col = 1;
    let mut prev_cr = false;
    for (i, ch) in src.char_indices() {
        if i >= at {
            break;
        }
        match ch {
            '\n' if prev_cr => {}
            '\n' | '\r' => {
                line += 1;
                col = 1;
            }
            _ => col += 1,
        }
        prev_cr = ch == '\r';
    }
    (line, col)
}
