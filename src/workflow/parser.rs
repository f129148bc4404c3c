//! Recursive-descent parser over the token stream: `Document := Entry*`,
//! `Entry := IDENT Value? Block?`, `Block := '{' Entry* '}'`.
//!
//! A word after a number is read as its unit only when it is a unit symbol
//! and is not itself followed by a value: so `every 10 min keep 3` reads
//! `10 min`, while `max (1.0) min (-1.0)` reads two keys.
//! After an error the parser skips the offending token (or bracketed group)
//! and goes on, so one pass reports every independent error.

use super::ast::{Block, Document, Entry, UnitExpr, Value, ValueKind};
use super::diagnostics::{Diagnostic, Diagnostics};
use super::lexer::{Tok, Token};
use super::source::{SourceId, Span, Spanned};
use super::units::{self, Unit};

/// Stop collecting after this many errors: later ones are usually echoes.
const MAX_ERRORS: usize = 50;

/// Deepest nesting of blocks, vectors and lists the parser accepts: far
/// beyond any real workflow, and far below what would exhaust the stack.
pub const MAX_DEPTH: usize = 256;

struct Parser<'t> {
    tokens: &'t [Token],
    pos: usize,
    end: Span,
    diags: &'t mut Diagnostics,
    /// Blocks and brackets open at `pos`.
    depth: usize,
    /// Set once a group past [`MAX_DEPTH`] was skipped: the groups around it
    /// are then left unclosed, and saying so for each is only noise.
    too_deep: bool,
}

impl<'t> Parser<'t> {
    fn new(tokens: &'t [Token], source: SourceId, len: usize, diags: &'t mut Diagnostics) -> Self {
        Parser {
            tokens,
            pos: 0,
            end: Span::new(source, len, len),
            diags,
            depth: 0,
            too_deep: false,
        }
    }
}

/// Parses a whole workflow. `len` is the text length, used to locate
/// "unexpected end of file" errors.
pub fn parse(tokens: &[Token], source: SourceId, len: usize, diags: &mut Diagnostics) -> Document {
    let mut p = Parser::new(tokens, source, len, diags);
    let mut entries = Vec::new();
    while p.pos < p.tokens.len() && p.diags.len() < MAX_ERRORS {
        if p.peek() == Some(&Tok::RBrace) {
            let span = p.tokens[p.pos].span;
            p.error(
                Diagnostic::error(span, "unmatched `}`")
                    .with_hint("this brace closes no block; remove it or add the `{` it belongs to"),
            );
            p.pos += 1;
            continue;
        }
        if let Some(e) = p.entry() {
            entries.push(e);
        }
    }
    Document { entries }
}

/// Parses one value on its own, as given to `--set key=VALUE`.
pub fn parse_value(tokens: &[Token], source: SourceId, len: usize, diags: &mut Diagnostics) -> Option<Value> {
    let mut p = Parser::new(tokens, source, len, diags);
    let v = p.value()?;
    if let Some(t) = p.tokens.get(p.pos) {
        let span = t.span.to(p.tokens.last().expect("non-empty").span);
        p.error(Diagnostic::error(span, "unexpected text after the value").with_hint(
            "an override sets one value, e.g. `run.end_time=0.1`; a block's settings take one \
                     override each, e.g. `simulation.scheme=ssph` then `simulation.scheme.density=continuity`",
        ));
    }
    Some(v)
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Tok> {
        self.tokens.get(self.pos).map(|t| &t.tok)
    }

    fn peek_at(&self, k: usize) -> Option<&Tok> {
        self.tokens.get(self.pos + k).map(|t| &t.tok)
    }

    fn span_here(&self) -> Span {
        self.tokens.get(self.pos).map_or(self.end, |t| t.span)
    }

    fn prev_span(&self) -> Span {
        self.tokens[self.pos - 1].span
    }

    fn error(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    fn found(&self) -> String {
        self.peek().map_or("the end of the file".into(), Tok::describe)
    }

    /// Skips one token, or a whole bracketed group starting at it. A loop
    /// with its own stack of closers, so any depth is skipped safely.
    fn skip_group(&mut self) {
        let mut closers = Vec::new();
        while let Some(t) = self.peek() {
            match t {
                Tok::LBrace => closers.push(Tok::RBrace),
                Tok::LParen => closers.push(Tok::RParen),
                Tok::LBracket => closers.push(Tok::RBracket),
                t if closers.last() == Some(t) => {
                    closers.pop();
                }
                _ => {}
            }
            self.pos += 1;
            if closers.is_empty() {
                return;
            }
        }
    }

    /// Runs `inner` on the group opening at `pos`, one level deeper; past
    /// [`MAX_DEPTH`] the group is reported and skipped instead.
    fn nested<T>(&mut self, inner: impl FnOnce(&mut Self) -> Option<T>) -> Option<T> {
        if self.depth >= MAX_DEPTH {
            let span = self.span_here();
            self.error(
                Diagnostic::error(span, format!("nesting deeper than {MAX_DEPTH}"))
                    .with_hint("blocks, vectors and lists may nest at most this deep"),
            );
            self.skip_group();
            self.too_deep = true;
            return None;
        }
        self.depth += 1;
        let out = inner(self);
        self.depth -= 1;
        out
    }

    fn entry(&mut self) -> Option<Entry> {
        let Some(Tok::Ident(key)) = self.peek().cloned() else {
            let span = self.span_here();
            let msg = format!("expected a key, found {}", self.found());
            let hint = match self.peek() {
                Some(Tok::Number(_)) => {
                    "a value must follow its key on the same entry, e.g. `density 2700`; is a unit misspelled?"
                }
                Some(Tok::LBrace) => "a block must follow a key, e.g. `viscosity { alpha 1.0 }`",
                _ => "entries have the form `key value` or `key { ... }`",
            };
            self.error(Diagnostic::error(span, msg).with_hint(hint));
            self.skip_group();
            return None;
        };
        let key = Spanned::new(key, self.span_here());
        self.pos += 1;
        let value = match self.peek() {
            None | Some(Tok::LBrace | Tok::RBrace) => None,
            Some(_) => Some(self.value()?),
        };
        let block = if self.peek() == Some(&Tok::LBrace) {
            Some(self.nested(Self::block)?)
        } else {
            None
        };
        if value.is_none() && block.is_none() {
            self.error(
                Diagnostic::error(key.span, format!("`{}` has no value", key.value))
                    .with_hint(format!("write `{} VALUE` or `{} {{ ... }}`", key.value, key.value)),
            );
        }
        Some(Entry { key, value, block })
    }

    fn block(&mut self) -> Option<Block> {
        let open = self.span_here();
        self.pos += 1;
        let mut entries = Vec::new();
        loop {
            match self.peek() {
                None => {
                    if !self.too_deep {
                        self.error(
                            Diagnostic::error(open, "unclosed `{`: the file ends before its `}`")
                                .with_hint("add the missing `}`"),
                        );
                    }
                    return Some(Block {
                        entries,
                        span: open.to(self.end),
                    });
                }
                Some(Tok::RBrace) => {
                    let span = open.to(self.span_here());
                    self.pos += 1;
                    return Some(Block { entries, span });
                }
                Some(_) => {
                    if self.diags.len() >= MAX_ERRORS {
                        self.pos = self.tokens.len();
                        continue;
                    }
                    if let Some(e) = self.entry() {
                        entries.push(e);
                    }
                }
            }
        }
    }

    fn value(&mut self) -> Option<Value> {
        let start = self.span_here();
        let tok = self.peek().cloned();
        match tok {
            Some(Tok::Number(_)) => {
                let value = self.number_expr()?;
                let unit = self.unit()?;
                let span = unit.as_ref().map_or(self.prev_span(), |u| u.span);
                Some(Value {
                    kind: ValueKind::Number { value, unit },
                    span: start.to(span),
                })
            }
            Some(Tok::LParen) => {
                let items = self.nested(|p| p.sequence(Tok::RParen))?;
                let close = self.prev_span();
                let unit = self.unit()?;
                let span = unit.as_ref().map_or(close, |u| u.span);
                Some(Value {
                    kind: ValueKind::Tuple { items, unit },
                    span: start.to(span),
                })
            }
            Some(Tok::LBracket) => {
                let items = self.nested(|p| p.sequence(Tok::RBracket))?;
                Some(Value {
                    kind: ValueKind::List(items),
                    span: start.to(self.prev_span()),
                })
            }
            Some(Tok::Str(s)) => {
                self.pos += 1;
                Some(Value {
                    kind: ValueKind::Str(s),
                    span: start,
                })
            }
            Some(Tok::Ident(word)) => {
                self.pos += 1;
                let arg = match self.peek().cloned() {
                    Some(Tok::Str(s)) => {
                        self.pos += 1;
                        Some(Spanned::new(s, self.prev_span()))
                    }
                    _ => None,
                };
                let span = arg.as_ref().map_or(start, |a| start.to(a.span));
                Some(Value {
                    kind: ValueKind::Word { word, arg },
                    span,
                })
            }
            _ => {
                let msg = format!("expected a value, found {}", self.found());
                self.error(Diagnostic::error(start, msg).with_hint(
                    "values are numbers with optional units, vectors `(x, y)`, lists `[a, b]`, strings or words",
                ));
                if self.peek().is_some() {
                    self.skip_group();
                }
                None
            }
        }
    }

    /// `NUMBER` or a fraction `NUMBER / NUMBER`.
    fn number_expr(&mut self) -> Option<f64> {
        let Some(Tok::Number(n)) = self.peek().cloned() else {
            unreachable!("called on a number")
        };
        self.pos += 1;
        if let (Some(Tok::Slash), Some(Tok::Number(d))) = (self.peek(), self.peek_at(1)) {
            let d = *d;
            self.pos += 2;
            if d == 0.0 {
                self.error(Diagnostic::error(self.prev_span(), "division by zero"));
                return None;
            }
            return Some(n / d);
        }
        Some(n)
    }

    /// `(a, b, ...)` or `[a, b, ...]`, the opening bracket at `pos`.
    fn sequence(&mut self, close: Tok) -> Option<Vec<Value>> {
        let open = self.span_here();
        self.pos += 1;
        let mut items = Vec::new();
        loop {
            if self.peek() == Some(&close) {
                self.pos += 1;
                return Some(items);
            }
            if self.peek().is_none() {
                if self.too_deep {
                    return None;
                }
                self.error(
                    Diagnostic::error(
                        open,
                        format!("unclosed `{}`", if close == Tok::RParen { '(' } else { '[' }),
                    )
                    .with_hint(format!("add the missing {}", close.describe())),
                );
                return None;
            }
            items.push(self.value()?);
            match self.peek() {
                Some(Tok::Comma) => self.pos += 1,
                Some(t) if *t == close => {}
                _ => {
                    let msg = format!("expected `,` or {}, found {}", close.describe(), self.found());
                    self.error(Diagnostic::error(self.span_here(), msg));
                    // Skip to the closing bracket so the rest of the file still parses.
                    while self.peek().is_some_and(|t| *t != close) {
                        self.skip_group();
                    }
                    self.pos += 1;
                    return None;
                }
            }
        }
    }

    /// Whether the identifier at `pos + k` reads as a unit atom here.
    fn unit_atom_at(&self, k: usize) -> Option<Unit> {
        let Some(Tok::Ident(w)) = self.peek_at(k) else {
            return None;
        };
        let u = units::atom(w)?;
        // A word followed by a value is the next key, not a unit.
        let mut after = k + 1;
        if self.peek_at(after) == Some(&Tok::Caret) {
            after += 2;
        }
        match self.peek_at(after) {
            Some(Tok::Number(_) | Tok::LParen | Tok::LBracket | Tok::Str(_) | Tok::LBrace) => None,
            _ => Some(u),
        }
    }

    /// An optional unit expression: `atom (('/' | '*') atom)*`, `atom := IDENT ('^' INT)?`.
    fn unit(&mut self) -> Option<Option<UnitExpr>> {
        let Some(mut unit) = self.unit_atom_at(0) else {
            return Some(None);
        };
        let start = self.span_here();
        self.pos += 1;
        unit = self.power(unit)?;
        loop {
            let op = self.peek().cloned();
            if !matches!(op, Some(Tok::Slash | Tok::Star)) {
                break;
            }
            let Some(next) = (match self.peek_at(1) {
                Some(Tok::Ident(w)) => units::atom(w),
                _ => None,
            }) else {
                let span = self.tokens.get(self.pos + 1).map_or(self.end, |t| t.span);
                let found = self.peek_at(1).map_or("the end of the file".into(), Tok::describe);
                self.error(
                    Diagnostic::error(span, format!("expected a unit after `/` or `*`, found {found}"))
                        .with_hint(format!("known units: {}", units::known_symbols())),
                );
                // Skip the operator and the word that is not a unit.
                self.pos += if matches!(self.peek_at(1), Some(Tok::Ident(_))) {
                    2
                } else {
                    1
                };
                return None;
            };
            self.pos += 2;
            let next = self.power(next)?;
            unit = if op == Some(Tok::Slash) {
                unit.per(next)
            } else {
                unit.times(next)
            };
        }
        let span = start.to(self.prev_span());
        Some(Some(UnitExpr {
            unit,
            text: self.text_of(start, span),
            span,
        }))
    }

    fn power(&mut self, u: Unit) -> Option<Unit> {
        if self.peek() != Some(&Tok::Caret) {
            return Some(u);
        }
        let span = self.span_here();
        match self.peek_at(1).cloned() {
            Some(Tok::Number(p)) if p.fract() == 0.0 && p.abs() <= 9.0 && p != 0.0 => {
                self.pos += 2;
                Some(u.powi(p as i8))
            }
            _ => {
                self.error(
                    Diagnostic::error(span, "expected a small non-zero integer power after `^`")
                        .with_hint("e.g. `m/s^2` or `kg m^-3`"),
                );
                self.pos += 1;
                None
            }
        }
    }

    /// The unit as written, rebuilt from its tokens.
    fn text_of(&self, start: Span, span: Span) -> String {
        let first = self.tokens.partition_point(|t| t.span.start < start.start);
        self.tokens[first..]
            .iter()
            .take_while(|t| t.span.end <= span.end)
            .map(|t| match &t.tok {
                Tok::Ident(s) => s.clone(),
                Tok::Number(n) => format!("{n}"),
                other => other.describe().trim_matches('`').to_string(),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::lexer::lex;
    use super::*;

    fn doc(text: &str) -> (Document, Diagnostics) {
        let mut d = Diagnostics::default();
        let toks = lex(text, SourceId(0), &mut d);
        let doc = parse(&toks, SourceId(0), text.len(), &mut d);
        (doc, d)
    }

    fn number(v: &Value) -> (f64, Option<Unit>) {
        match &v.kind {
            ValueKind::Number { value, unit } => (*value, unit.as_ref().map(|u| u.unit)),
            other => panic!("not a number: {other:?}"),
        }
    }

    #[test]
    fn units_end_where_the_next_key_begins() {
        let (d, e) = doc("checkpoint { every 10 min  keep 3 }\ndomain { max (1.0) min (-1.0) }");
        assert!(e.is_empty(), "{e:?}");
        let ck = &d.entries[0].block.as_ref().unwrap().entries;
        let (v, u) = number(ck[0].value.as_ref().unwrap());
        assert_eq!(v, 10.0);
        assert_eq!(u.unwrap().factor, 60.0);
        assert_eq!(ck[1].key.value, "keep");
        let dom = &d.entries[1].block.as_ref().unwrap().entries;
        assert_eq!(dom.len(), 2);
        assert_eq!(dom[1].key.value, "min");
        match &dom[0].value.as_ref().unwrap().kind {
            ValueKind::Tuple { unit, .. } => assert!(unit.is_none()),
            k => panic!("{k:?}"),
        }
    }

    #[test]
    fn compound_units_fractions_and_word_arguments() {
        let (d, e) = doc("a 2.7 g/cm3 b (0, -9.81) m/s^2 c 1/64 d preset \"aluminium\" e [x, y]");
        assert!(e.is_empty(), "{e:?}");
        let (v, u) = number(d.entries[0].value.as_ref().unwrap());
        assert!((v * u.unwrap().factor - 2700.0).abs() < 1e-9);
        assert_eq!(number(d.entries[2].value.as_ref().unwrap()).0, 1.0 / 64.0);
        match &d.entries[3].value.as_ref().unwrap().kind {
            ValueKind::Word { word, arg } => {
                assert_eq!(word, "preset");
                assert_eq!(arg.as_ref().unwrap().value, "aluminium");
            }
            k => panic!("{k:?}"),
        }
        assert!(matches!(&d.entries[4].value.as_ref().unwrap().kind, ValueKind::List(l) if l.len() == 2));
    }

    #[test]
    fn recovers_and_reports_independent_errors() {
        let (d, e) = doc("run { cfl 0.3 } 42 body b { density 1 ) } x { y }\noutput {");
        // `42`: not a key; `)`: not a key; `y` has no value; unclosed `{`.
        assert_eq!(e.len(), 4, "{e:?}");
        assert_eq!(d.entries[0].key.value, "run");
        assert!(d.entries.iter().any(|x| x.key.value == "body"));
    }
}
