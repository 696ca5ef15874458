//! Diagnostics: errors as values, each pointing at a byte span of a named source.
//!
//! Rendering is delegated to `annotate-snippets`; the CLI uses the styled renderer and the
//! TUI the plain one.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// A byte range inside one source text.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Span {
    pub start: u32,
    pub end: u32,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Self {
        Span {
            start: start as u32,
            end: end as u32,
        }
    }
    pub fn to(self, other: Span) -> Span {
        Span {
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }
    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// One loaded text file (PDDL or manifest), shared by every node that points into it.
#[derive(Debug)]
pub struct Source {
    pub path: PathBuf,
    pub text: String,
    /// Byte offset of each line's start, computed on first use: positions and snippets of
    /// many diagnostics then cost a binary search each, not a scan of the file.
    line_starts: OnceLock<Vec<usize>>,
}

impl Source {
    pub fn new(path: impl Into<PathBuf>, text: impl Into<String>) -> Arc<Source> {
        Arc::new(Source {
            path: path.into(),
            text: text.into(),
            line_starts: OnceLock::new(),
        })
    }

    /// Read a UTF-8 text file. Bytes that are not UTF-8 are an error at their line and
    /// column, with the offending byte and its offset.
    pub fn read(path: &Path) -> Result<Arc<Source>, Diagnostic> {
        let bytes = std::fs::read(path)
            .map_err(|e| Diagnostic::plain(format!("cannot read `{}`: {e}", path.display())))?;
        match String::from_utf8(bytes) {
            Ok(text) => Ok(Source::new(path, text)),
            Err(e) => {
                let at = e.utf8_error().valid_up_to();
                let bytes = e.into_bytes();
                let bad = bytes.get(at).copied().unwrap_or(0);
                // Everything before `at` is valid, so offsets up to it are the file's own.
                let src = Source::new(path, String::from_utf8_lossy(&bytes).into_owned());
                Err(Diagnostic::at(
                    &src,
                    Span::new(at, at + 1),
                    format!("the file is not UTF-8 text: byte 0x{bad:02X} at offset {at}"),
                )
                .label("not UTF-8")
                .help("save the file as UTF-8"))
            }
        }
    }

    fn line_starts(&self) -> &[usize] {
        self.line_starts.get_or_init(|| {
            std::iter::once(0)
                .chain(self.text.match_indices('\n').map(|(i, _)| i + 1))
                .collect()
        })
    }

    /// 0-based index of the line holding a byte offset.
    fn line_index(&self, offset: usize) -> usize {
        self.line_starts()
            .partition_point(|&start| start <= offset)
            .saturating_sub(1)
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, offset: u32) -> (usize, usize) {
        let offset = floor_char_boundary(&self.text, (offset as usize).min(self.text.len()));
        let line = self.line_index(offset);
        let line_start = self.line_starts()[line];
        let col = self.text[line_start..offset].chars().count() + 1;
        (line + 1, col)
    }

    /// The whole lines a span touches: their text, the 1-based number of the first, and the
    /// span relative to that text. Snippets show only these, so rendering one diagnostic
    /// does not read the whole file.
    fn excerpt(&self, span: &Span) -> (&str, usize, std::ops::Range<usize>) {
        let range = clamp(span, &self.text);
        let first = self.line_index(range.start);
        let last = self.line_index(range.end);
        let starts = self.line_starts();
        let from = starts[first];
        let to = starts.get(last + 1).map_or(self.text.len(), |&s| s);
        (
            &self.text[from..to],
            first + 1,
            range.start - from..range.end - from,
        )
    }
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// A secondary location shown with a diagnostic.
#[derive(Clone, Debug)]
pub struct Note {
    pub source: Arc<Source>,
    pub span: Span,
    pub label: String,
}

/// An error with an optional location, a label at that location and an optional hint.
#[derive(Clone, Debug)]
pub struct Diagnostic {
    pub message: String,
    pub location: Option<(Arc<Source>, Span)>,
    pub label: String,
    pub help: Option<String>,
    pub notes: Vec<Note>,
    /// Set when this is a resource limit reached rather than bad input (exit 3, not 2).
    /// Boxed: it is rare, and keeps `Result<_, Diagnostic>` small.
    pub limit: Option<Box<crate::limits::LimitHit>>,
}

impl Diagnostic {
    /// A resource limit reached while reading or grounding: reported like an error, but the
    /// CLI exits 3 for it (SPEC §9).
    pub fn limit(hit: crate::limits::LimitHit) -> Self {
        Diagnostic {
            message: hit.to_string(),
            location: None,
            label: String::new(),
            help: None,
            notes: Vec::new(),
            limit: Some(Box::new(hit)),
        }
    }

    pub fn plain(message: impl Into<String>) -> Self {
        Diagnostic {
            message: message.into(),
            location: None,
            label: String::new(),
            help: None,
            notes: Vec::new(),
            limit: None,
        }
    }

    pub fn at(source: &Arc<Source>, span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            message: message.into(),
            location: Some((source.clone(), span)),
            label: String::new(),
            help: None,
            notes: Vec::new(),
            limit: None,
        }
    }

    pub fn label(mut self, label: impl Into<String>) -> Self {
        self.label = label.into();
        self
    }

    pub fn help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    pub fn note(mut self, source: &Arc<Source>, span: Span, label: impl Into<String>) -> Self {
        self.notes.push(Note {
            source: source.clone(),
            span,
            label: label.into(),
        });
        self
    }

    /// `path:line:col` of the primary location, if any.
    pub fn position(&self) -> Option<(PathBuf, usize, usize)> {
        self.location.as_ref().map(|(src, span)| {
            let (l, c) = src.line_col(span.start);
            (src.path.clone(), l, c)
        })
    }

    /// Render with colours (for a terminal) or plain (for logs and the TUI).
    pub fn render(&self, styled: bool) -> String {
        use annotate_snippets::{AnnotationKind, Group, Level, Renderer, Snippet};
        let renderer = if styled {
            Renderer::styled()
        } else {
            Renderer::plain()
        };
        if self.location.is_none() && self.notes.is_empty() {
            // Nothing to point at: the renderer would draw an empty gutter before the help.
            let mut out = renderer.render(&[Group::with_title(
                Level::ERROR.primary_title(self.message.as_str()),
            )]);
            if let Some(help) = &self.help {
                out.push('\n');
                out.push_str(
                    &renderer
                        .render(&[Group::with_title(Level::HELP.primary_title(help.as_str()))]),
                );
            }
            return out;
        }
        let paths: Vec<String> = std::iter::once(self.location.as_ref().map(|(s, _)| s))
            .flatten()
            .chain(self.notes.iter().map(|n| &n.source))
            .map(|s| s.path.display().to_string())
            .collect();
        let title = Level::ERROR.primary_title(self.message.as_str());
        let mut group = match &self.location {
            Some((src, span)) => {
                let (text, line, range) = src.excerpt(span);
                title.element(
                    Snippet::source(text)
                        .line_start(line)
                        .path(paths[0].as_str())
                        .annotation(
                            AnnotationKind::Primary
                                .span(range)
                                .label(self.label.as_str()),
                        ),
                )
            }
            None => Group::with_title(title),
        };
        for (i, note) in self.notes.iter().enumerate() {
            let (text, line, range) = note.source.excerpt(&note.span);
            group = group.element(
                Snippet::source(text)
                    .line_start(line)
                    .path(paths[i + usize::from(self.location.is_some())].as_str())
                    .annotation(
                        AnnotationKind::Context
                            .span(range)
                            .label(note.label.as_str()),
                    ),
            );
        }
        let mut groups = vec![group];
        if let Some(help) = &self.help {
            groups.push(Group::with_title(
                Level::HELP.secondary_title(help.as_str()),
            ));
        }
        renderer.render(&groups)
    }
}

fn clamp(span: &Span, text: &str) -> std::ops::Range<usize> {
    let start = floor_char_boundary(text, (span.start as usize).min(text.len()));
    let end = floor_char_boundary(text, (span.end as usize).min(text.len())).max(start);
    start..end
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.position() {
            Some((p, l, c)) => write!(f, "{}:{l}:{c}: {}", p.display(), self.message)?,
            None => write!(f, "{}", self.message)?,
        }
        if let Some(h) = &self.help {
            write!(f, " ({h})")?;
        }
        Ok(())
    }
}

/// Several diagnostics at once: a file with many errors reports them all.
#[derive(Clone, Debug, Default)]
pub struct Diagnostics(pub Vec<Diagnostic>);

/// The most diagnostics printed at once; the rest are counted ("… and 12 more errors"), so
/// a file with 100,000 errors reports in moments and stays readable.
pub const MAX_SHOWN: usize = 50;

impl Diagnostics {
    /// The first [`MAX_SHOWN`] rendered, then a count of the rest. A resource limit is
    /// always among those shown.
    pub fn render(&self, styled: bool) -> String {
        let mut parts: Vec<String> = self.shown().map(|d| d.render(styled)).collect();
        if let Some(more) = self.more_line() {
            parts.push(more);
        }
        parts.join("\n")
    }

    /// The diagnostics printed: the first [`MAX_SHOWN`], with a resource limit past them
    /// taking the last place, since it decides the exit code.
    fn shown(&self) -> impl Iterator<Item = &Diagnostic> {
        let limit_late = self
            .0
            .iter()
            .position(|d| d.limit.is_some())
            .filter(|&i| i >= MAX_SHOWN);
        let keep = if limit_late.is_some() {
            MAX_SHOWN - 1
        } else {
            MAX_SHOWN
        };
        self.0
            .iter()
            .take(keep)
            .chain(limit_late.map(|i| &self.0[i]))
    }

    fn more_line(&self) -> Option<String> {
        let more = self.0.len().saturating_sub(MAX_SHOWN);
        (more > 0).then(|| {
            format!(
                "… and {more} more error{}",
                if more == 1 { "" } else { "s" }
            )
        })
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    pub fn push(&mut self, d: Diagnostic) {
        self.0.push(d);
    }
    /// The first resource limit among these, if any: the CLI then exits 3.
    pub fn limit(&self) -> Option<&crate::limits::LimitHit> {
        self.0.iter().find_map(|d| d.limit.as_deref())
    }
}

impl From<Diagnostic> for Diagnostics {
    fn from(d: Diagnostic) -> Self {
        Diagnostics(vec![d])
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.shown().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        if let Some(more) = self.more_line() {
            write!(f, "\n{more}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostics {}
impl std::error::Error for Diagnostic {}

/// Closest candidate by edit distance, for "did you mean" hints.
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        let d = edit_distance(name, c);
        let limit = (name.len().max(c.len()) / 3).max(1);
        if d <= limit && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let sub = prev[j - 1] + usize::from(a[i - 1] != b[j - 1]);
            cur[j] = sub.min(prev[j] + 1).min(cur[j - 1] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}
