//! Located diagnostics: `FILE:LINE:COL: error: message`, the offending line
//! with a caret under the span, notes pointing elsewhere and a hint.

use super::source::{SourceMap, Span};
use std::fmt::Write;

#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub message: String,
    pub span: Option<Span>,
    /// Secondary locations, e.g. "first defined here".
    pub notes: Vec<(Span, String)>,
    pub hint: Option<String>,
}

impl Diagnostic {
    pub fn error(span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            message: message.into(),
            span: Some(span),
            notes: Vec::new(),
            hint: None,
        }
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    pub fn with_note(mut self, span: Span, note: impl Into<String>) -> Self {
        self.notes.push((span, note.into()));
        self
    }
}

/// At most this many errors are kept and shown; the rest are only counted,
/// so that a garbled file gives a short report in linear time.
pub const MAX_SHOWN: usize = 50;

/// Errors collected over one pass.
#[derive(Clone, Debug, Default)]
pub struct Diagnostics {
    pub items: Vec<Diagnostic>,
    /// Errors found beyond the first [`MAX_SHOWN`].
    more: usize,
}

impl Diagnostics {
    pub fn push(&mut self, d: Diagnostic) {
        if self.items.len() < MAX_SHOWN {
            self.items.push(d);
        } else {
            self.more += 1;
        }
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Every error found, shown or not.
    pub fn len(&self) -> usize {
        self.items.len() + self.more
    }

    /// Sorted by location, so the report reads top to bottom.
    pub fn render(&self, sources: &SourceMap) -> String {
        let mut items: Vec<&Diagnostic> = self.items.iter().collect();
        items.sort_by_key(|d| d.span.map(|s| (s.source.0, s.start)));
        let mut out = String::new();
        for d in items {
            render_one(&mut out, d, sources);
        }
        if self.more > 0 {
            let _ = writeln!(out, "... and {} more error{}", self.more, plural(self.more));
        }
        let n = self.len();
        let _ = writeln!(out, "{n} error{} found", plural(n));
        out
    }
}

fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

fn render_one(out: &mut String, d: &Diagnostic, sources: &SourceMap) {
    match d.span {
        Some(span) => {
            let src = sources.get(span.source);
            let (line, col) = src.line_col(span.start as usize);
            let _ = writeln!(out, "{}:{line}:{col}: error: {}", src.name, d.message);
            snippet(out, sources, span);
        }
        None => {
            let _ = writeln!(out, "error: {}", d.message);
        }
    }
    for (span, note) in &d.notes {
        let src = sources.get(span.source);
        let (line, col) = src.line_col(span.start as usize);
        let _ = writeln!(out, "{}:{line}:{col}: note: {note}", src.name);
        snippet(out, sources, *span);
    }
    if let Some(h) = &d.hint {
        let _ = writeln!(out, "  = hint: {h}");
    }
}

/// Characters of a line shown before and after the error's column: a
/// megabyte-long line is shown as a window around the error.
const CONTEXT: usize = 60;

fn snippet(out: &mut String, sources: &SourceMap, span: Span) {
    let src = sources.get(span.source);
    let (line, col) = src.line_col(span.start as usize);
    let (end_line, end_col) = src.line_col(span.end as usize);
    let first = col.saturating_sub(CONTEXT + 1);
    let mut chars = src.line_text(line).chars().skip(first);
    // Printable form of the line: control characters would garble the terminal.
    let printable = |c: char| if c.is_control() && c != '\t' { '?' } else { c };
    let mut shown: String = chars.by_ref().take(2 * CONTEXT).map(printable).collect();
    let cut_after = chars.next().is_some();
    let lead = if first > 0 { "..." } else { "" };
    if cut_after {
        shown.push_str("...");
    }
    let shown_col = col - first;
    let width = if end_line == line {
        end_col.saturating_sub(col)
    } else {
        usize::MAX
    };
    let width = width.min(shown.chars().count().saturating_sub(shown_col - 1)).max(1);
    let gutter = line.to_string().len();
    let _ = writeln!(out, "{:gutter$} |", "");
    let _ = writeln!(out, "{line} | {lead}{shown}");
    let pad: String = lead
        .chars()
        .chain(shown.chars().take(shown_col - 1))
        .map(|c| if c == '\t' { '\t' } else { ' ' })
        .collect();
    let _ = writeln!(out, "{:gutter$} | {pad}{}", "", "^".repeat(width));
}

/// Closest candidate by edit distance, for "did you mean ...?" hints.
pub fn did_you_mean<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        let (w, lc) = (word.to_lowercase(), c.to_lowercase());
        // An abbreviation (`sim` for `simulation`) is as good as one typo.
        let d = if w.len() >= 3 && lc.starts_with(&w) {
            1
        } else {
            edit_distance(&w, &lc)
        };
        let limit = c.len().max(word.len()).div_ceil(3);
        if d <= limit && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::workflow::source::Source;

    #[test]
    fn suggestions_pick_the_nearest_key() {
        let keys = ["density", "pressure", "internal_energy", "velocity"];
        assert_eq!(did_you_mean("densty", keys), Some("density"));
        assert_eq!(did_you_mean("presure", keys), Some("pressure"));
        assert_eq!(did_you_mean("colour", keys), None);
        assert_eq!(did_you_mean("internal", keys), Some("internal_energy"));
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn rendering_shows_location_line_and_caret() {
        let mut map = SourceMap::default();
        let id = map.add(Source::new("w.ej", "run {\n  cfl -0.3\n}\n"));
        let mut ds = Diagnostics::default();
        ds.push(Diagnostic::error(Span::new(id, 12, 16), "bad cfl").with_hint("positive"));
        let text = ds.render(&map);
        assert!(text.starts_with("w.ej:2:7: error: bad cfl\n"), "{text}");
        assert!(text.contains("2 |   cfl -0.3\n"), "{text}");
        assert!(text.contains("  |       ^^^^\n"), "{text}");
        assert!(text.contains("= hint: positive"), "{text}");
        assert!(text.ends_with("1 error found\n"));
    }
}
