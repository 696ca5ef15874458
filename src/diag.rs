//! Diagnostics: errors as values, each pointing at a byte span of a named source.
//!
//! Rendering is delegated to `annotate-snippets`; the CLI uses the styled renderer and the
//! TUI the plain one.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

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
}

impl Source {
    pub fn new(path: impl Into<PathBuf>, text: impl Into<String>) -> Arc<Source> {
        Arc::new(Source {
            path: path.into(),
            text: text.into(),
        })
    }

    pub fn read(path: &Path) -> Result<Arc<Source>, Diagnostic> {
        match std::fs::read_to_string(path) {
            Ok(text) => Ok(Source::new(path, text)),
            Err(e) => Err(Diagnostic::plain(format!(
                "cannot read `{}`: {e}",
                path.display()
            ))),
        }
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, offset: u32) -> (usize, usize) {
        let offset = (offset as usize).min(self.text.len());
        let before = &self.text[..floor_char_boundary(&self.text, offset)];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let col = before[line_start..].chars().count() + 1;
        (line, col)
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
            Some((src, span)) => title.element(
                Snippet::source(src.text.as_str())
                    .line_start(1)
                    .path(paths[0].as_str())
                    .annotation(
                        AnnotationKind::Primary
                            .span(clamp(span, &src.text))
                            .label(self.label.as_str()),
                    ),
            ),
            None => Group::with_title(title),
        };
        for (i, note) in self.notes.iter().enumerate() {
            let span = clamp(&note.span, &note.source.text);
            group = group.element(
                Snippet::source(note.source.text.as_str())
                    .line_start(1)
                    .path(paths[i + usize::from(self.location.is_some())].as_str())
                    .annotation(
                        AnnotationKind::Context
                            .span(span)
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

impl Diagnostics {
    pub fn render(&self, styled: bool) -> String {
        self.0
            .iter()
            .map(|d| d.render(styled))
            .collect::<Vec<_>>()
            .join("\n")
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
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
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
