//! Tokenizer and s-expression reader with a byte span on every node.
//!
//! PDDL is case-insensitive: names are lower-cased here, spans keep the original text.
//! Like Fast Downward's reader, a `?` inside a name starts a new token, so `(aircraft?a)`
//! reads as `(aircraft ?a)`.

use crate::diag::{Diagnostic, Source, Span};
use std::sync::Arc;

#[derive(Clone, Debug)]
pub enum Sexp {
    Atom(String, Span),
    List(Vec<Sexp>, Span),
}

impl Sexp {
    pub fn span(&self) -> Span {
        match self {
            Sexp::Atom(_, s) | Sexp::List(_, s) => *s,
        }
    }
    pub fn as_atom(&self) -> Option<&str> {
        match self {
            Sexp::Atom(a, _) => Some(a),
            Sexp::List(..) => None,
        }
    }
    pub fn as_list(&self) -> Option<&[Sexp]> {
        match self {
            Sexp::List(l, _) => Some(l),
            Sexp::Atom(..) => None,
        }
    }
    /// The first element's name, for lists like `(:action ...)` or `(and ...)`.
    pub fn head(&self) -> Option<&str> {
        self.as_list()
            .and_then(|l| l.first())
            .and_then(Sexp::as_atom)
    }
}

enum Tok {
    Open(usize),
    Close(usize),
    Name(String, Span),
}

fn tokenize(src: &Arc<Source>, errors: &mut Vec<Diagnostic>) -> Vec<Tok> {
    let text = src.text.as_str();
    let bytes = text.as_bytes();
    let mut toks = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        match b {
            b'(' => {
                toks.push(Tok::Open(i));
                i += 1;
            }
            b')' => {
                toks.push(Tok::Close(i));
                i += 1;
            }
            b';' => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            _ if b.is_ascii_whitespace() => i += 1,
            _ => {
                let start = i;
                i += 1;
                while i < bytes.len() {
                    let c = bytes[i];
                    if c.is_ascii_whitespace() || c == b'(' || c == b')' || c == b';' || c == b'?' {
                        break;
                    }
                    i += 1;
                }
                // Non-ASCII bytes belong to the name; move to a char boundary.
                while i < bytes.len() && !text.is_char_boundary(i) {
                    i += 1;
                }
                let raw = &text[start..i];
                if !raw
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_?:.=<>+*/".contains(c))
                {
                    errors.push(
                        Diagnostic::at(
                            src,
                            Span::new(start, i),
                            format!("unexpected characters in `{raw}`"),
                        )
                        .label("names use letters, digits, `-` and `_`"),
                    );
                    continue;
                }
                toks.push(Tok::Name(raw.to_ascii_lowercase(), Span::new(start, i)));
            }
        }
    }
    toks
}

/// The deepest nesting of parentheses read. Every later walk over a formula (parsing,
/// checking, normal forms, grounding, dropping the tree) recurses once per level, so this
/// bound is what keeps them within a thread's stack: at this depth an unoptimised build
/// needs about 1 MiB of stack, within the 2 MiB of a spawned thread such as the explorer's
/// reload thread. Real PDDL nests a few dozen levels.
pub const MAX_DEPTH: usize = 128;

/// Read every top-level expression of a file. Unbalanced parentheses are reported and the
/// reader recovers, so one stray `)` does not hide the rest of the file's errors. A list
/// nested deeper than [`MAX_DEPTH`] is reported at its `(` and skipped whole.
pub fn read(src: &Arc<Source>) -> (Vec<Sexp>, Vec<Diagnostic>) {
    let mut errors = Vec::new();
    let toks = tokenize(src, &mut errors);
    let mut stack: Vec<(usize, Vec<Sexp>)> = Vec::new();
    let mut top = Vec::new();
    // While skipping a too-deep list: how many of its lists are still open.
    let mut skipping = 0usize;
    for tok in toks {
        if skipping > 0 {
            match tok {
                Tok::Open(_) => skipping += 1,
                Tok::Close(_) => skipping -= 1,
                Tok::Name(..) => {}
            }
            continue;
        }
        match tok {
            Tok::Open(at) if stack.len() == MAX_DEPTH => {
                errors.push(
                    Diagnostic::at(src, Span::new(at, at + 1), "parentheses nested too deeply")
                        .label(format!("level {} opens here", MAX_DEPTH + 1))
                        .help(format!(
                            "gsd reads at most {MAX_DEPTH} levels of nesting; this list is skipped"
                        )),
                );
                skipping = 1;
            }
            Tok::Open(at) => stack.push((at, Vec::new())),
            Tok::Close(at) => match stack.pop() {
                Some((start, items)) => {
                    let node = Sexp::List(items, Span::new(start, at + 1));
                    match stack.last_mut() {
                        Some((_, parent)) => parent.push(node),
                        None => top.push(node),
                    }
                }
                None => errors.push(
                    Diagnostic::at(src, Span::new(at, at + 1), "unmatched `)`")
                        .label("no `(` opens this"),
                ),
            },
            Tok::Name(name, span) => match stack.last_mut() {
                Some((_, parent)) => parent.push(Sexp::Atom(name, span)),
                None => top.push(Sexp::Atom(name, span)),
            },
        }
    }
    if let Some((start, _)) = stack.first() {
        errors.push(
            Diagnostic::at(src, Span::new(*start, *start + 1), "unclosed `(`")
                .label("this parenthesis is never closed")
                .help(format!(
                    "{} `)` missing at the end of the file",
                    stack.len()
                )),
        );
        // Close what is open so the parser can still look at the contents.
        while let Some((start, items)) = stack.pop() {
            let node = Sexp::List(items, Span::new(start, src.text.len()));
            match stack.last_mut() {
                Some((_, parent)) => parent.push(node),
                None => top.push(node),
            }
        }
    }
    (top, errors)
}
