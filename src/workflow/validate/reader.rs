//! Typed access to the entries of one block. Every key a validator asks for
//! is remembered, so that whatever the block holds beyond them is reported as
//! unknown, with the nearest known key as a hint. Adding a key to the
//! language is one call here.

use crate::config::Profile;
use crate::workflow::ast::{Block, Entry, UnitExpr, Value, ValueKind};
use crate::workflow::diagnostics::{did_you_mean, Diagnostic, Diagnostics};
use crate::workflow::expr::Expr;
use crate::workflow::source::Span;
use crate::workflow::units::Dim;

pub struct BlockReader<'a> {
    entries: &'a [Entry],
    used: Vec<bool>,
    known: Vec<&'static str>,
    /// What the block is, for messages: "body `left`".
    pub context: String,
    pub span: Span,
}

impl<'a> BlockReader<'a> {
    /// Reads `block`, reporting keys given twice.
    pub fn new(block: &'a Block, context: impl Into<String>, diags: &mut Diagnostics) -> Self {
        let context = context.into();
        let mut seen = std::collections::HashMap::new();
        for e in &block.entries {
            let first: &Entry = seen.entry(e.key.value.as_str()).or_insert(e);
            if !std::ptr::eq(first, e) {
                diags.push(
                    Diagnostic::error(e.key.span, format!("duplicate key `{}` in {context}", e.key.value))
                        .with_note(first.key.span, "first set here")
                        .with_hint("give each key once"),
                );
            }
        }
        BlockReader {
            entries: &block.entries,
            used: vec![false; block.entries.len()],
            known: Vec::new(),
            context,
            span: block.span,
        }
    }

    /// The entry for `key`, if present.
    pub fn get(&mut self, key: &'static str) -> Option<&'a Entry> {
        self.known.push(key);
        let i = self.entries.iter().position(|e| e.key.value == key)?;
        self.used[i] = true;
        Some(&self.entries[i])
    }

    /// Like `get`, but reports the key as missing.
    pub fn require(&mut self, key: &'static str, what: &str, diags: &mut Diagnostics) -> Option<&'a Entry> {
        let e = self.get(key);
        if e.is_none() {
            diags.push(
                Diagnostic::error(self.span, format!("{} needs `{key}`", self.context))
                    .with_hint(format!("add `{key} {what}`")),
            );
        }
        e
    }

    /// The positive quantity of dimension `dim` under `key`, reported as
    /// missing (with `example` as the hint) or invalid otherwise.
    pub fn positive(&mut self, key: &'static str, example: &str, dim: Dim, diags: &mut Diagnostics) -> Option<f64> {
        self.require(key, example, diags).and_then(|x| positive(x, dim, diags))
    }

    /// Reports every entry no validator asked for.
    pub fn finish(self, diags: &mut Diagnostics) {
        for (e, used) in self.entries.iter().zip(&self.used) {
            if *used {
                continue;
            }
            let mut d = Diagnostic::error(e.key.span, format!("unknown key `{}` in {}", e.key.value, self.context));
            d = match did_you_mean(&e.key.value, self.known.iter().copied()) {
                Some(s) => d.with_hint(format!("did you mean `{s}`?")),
                None => d.with_hint(format!("known keys here: {}", self.known.join(", "))),
            };
            diags.push(d);
        }
    }
}

/// Reports that two keys exclude each other.
pub fn conflict(a: &Entry, b: &Entry, context: &str, diags: &mut Diagnostics) {
    diags.push(
        Diagnostic::error(
            b.key.span,
            format!(
                "`{}` and `{}` cannot both be given in {context}",
                a.key.value, b.key.value
            ),
        )
        .with_note(a.key.span, format!("`{}` is set here", a.key.value))
        .with_hint("keep one of them"),
    );
}

fn value<'e>(e: &'e Entry, what: &str, diags: &mut Diagnostics) -> Option<&'e Value> {
    if e.value.is_none() {
        diags.push(
            Diagnostic::error(e.key.span, format!("`{}` needs a value", e.key.value))
                .with_hint(format!("write `{} {what}`", e.key.value)),
        );
    }
    e.value.as_ref()
}

/// Reports a block given to a key that takes none.
pub fn no_block(e: &Entry, diags: &mut Diagnostics) {
    if let Some(b) = &e.block {
        diags.push(
            Diagnostic::error(b.span, format!("`{}` takes no block", e.key.value))
                .with_hint("remove the braces and what is inside them"),
        );
    }
}

fn number_with_dim(v: &Value, dim: Dim, key: &str, diags: &mut Diagnostics) -> Option<f64> {
    let ValueKind::Number { value, unit } = &v.kind else {
        diags.push(
            Diagnostic::error(
                v.span,
                format!("`{key}` expects {}, found {}", dim.describe(), v.describe()),
            )
            .with_hint(dim_hint(dim)),
        );
        return None;
    };
    let factor = unit_factor(unit.as_ref(), dim, key, diags)?;
    let x = value * factor;
    if !x.is_finite() {
        diags.push(Diagnostic::error(
            v.span,
            format!("`{key}` is not finite after unit conversion"),
        ));
        return None;
    }
    Some(x)
}

/// The SI factor of an optional unit, reporting a dimension mismatch.
fn unit_factor(unit: Option<&UnitExpr>, dim: Dim, key: &str, diags: &mut Diagnostics) -> Option<f64> {
    let Some(u) = unit else { return Some(1.0) };
    if u.unit.dim != dim {
        let msg = format!(
            "`{key}` expects {}, found {} (`{}`)",
            dim.describe_short(),
            u.unit.dim.describe_short(),
            u.text
        );
        diags.push(Diagnostic::error(u.span, msg).with_hint(dim_hint(dim)));
        return None;
    }
    Some(u.unit.factor)
}

fn dim_hint(dim: Dim) -> String {
    if dim == Dim::NONE {
        "write a plain number".into()
    } else {
        format!("expected {}; a bare number is read in SI units", dim.describe())
    }
}

/// A scalar quantity of dimension `dim`, converted to SI.
pub fn quantity(e: &Entry, dim: Dim, diags: &mut Diagnostics) -> Option<f64> {
    no_block(e, diags);
    let v = value(e, &dim_example(dim), diags)?;
    number_with_dim(v, dim, &e.key.value, diags)
}

fn dim_example(dim: Dim) -> String {
    let d = dim.describe();
    d.split('`').nth(1).unwrap_or("1.0").to_string()
}

/// Checks a condition on a number just read, e.g. positivity.
pub fn check(e: &Entry, x: Option<f64>, ok: fn(f64) -> bool, must: &str, diags: &mut Diagnostics) -> Option<f64> {
    let x = x?;
    if ok(x) {
        Some(x)
    } else {
        let span = e.value.as_ref().map_or(e.key.span, |v| v.span);
        diags.push(Diagnostic::error(
            span,
            format!("`{}` must be {must}, found {x}", e.key.value),
        ));
        None
    }
}

pub fn positive(e: &Entry, dim: Dim, diags: &mut Diagnostics) -> Option<f64> {
    check(e, quantity(e, dim, diags), |x| x > 0.0, "positive", diags)
}

pub fn non_negative(e: &Entry, dim: Dim, diags: &mut Diagnostics) -> Option<f64> {
    check(e, quantity(e, dim, diags), |x| x >= 0.0, "zero or positive", diags)
}

/// Largest whole number a count may be: every such integer is exact in f64.
pub const MAX_INTEGER: u64 = 1_000_000_000_000_000;

/// A whole number ≥ `min` (and at most [`MAX_INTEGER`]).
pub fn integer(e: &Entry, min: u64, diags: &mut Diagnostics) -> Option<u64> {
    integer_in(e, min, MAX_INTEGER, diags)
}

/// A whole number in `[min, max]`; the error names the allowed range.
pub fn integer_in(e: &Entry, min: u64, max: u64, diags: &mut Diagnostics) -> Option<u64> {
    let x = quantity(e, Dim::NONE, diags)?;
    if x.fract() != 0.0 || x < min as f64 || x > max as f64 {
        let span = e.value.as_ref().map_or(e.key.span, |v| v.span);
        diags.push(Diagnostic::error(
            span,
            format!(
                "`{}` must be a whole number from {min} to {max}, found {x}",
                e.key.value
            ),
        ));
        return None;
    }
    Some(x as u64)
}

/// A vector of `n` components of dimension `dim`: `(x, y) unit`, or a bare
/// scalar when `n` is 1.
pub fn vector(e: &Entry, dim: Dim, n: usize, diags: &mut Diagnostics) -> Option<Vec<f64>> {
    no_block(e, diags);
    let example = format!("({})", vec!["0.0"; n.max(1)].join(", "));
    let v = value(e, &example, diags)?;
    vector_value(v, &e.key.value, dim, n, diags)
}

pub fn vector_value(v: &Value, key: &str, dim: Dim, n: usize, diags: &mut Diagnostics) -> Option<Vec<f64>> {
    match &v.kind {
        ValueKind::Number { .. } if n == 1 => number_with_dim(v, dim, key, diags).map(|x| vec![x]),
        ValueKind::Tuple { items, unit } => {
            if items.len() != n {
                diags.push(
                    Diagnostic::error(
                        v.span,
                        format!(
                            "`{key}` needs {n} component{} (the scene's dimension), found {}",
                            if n == 1 { "" } else { "s" },
                            items.len()
                        ),
                    )
                    .with_hint(format!("write ({})", vec!["x", "y", "z"][..n.min(3)].join(", "))),
                );
                return None;
            }
            let factor = unit_factor(unit.as_ref(), dim, key, diags)?;
            let mut out = Vec::with_capacity(n);
            let mut ok = true;
            for item in items {
                match &item.kind {
                    ValueKind::Number { value, unit: None } => out.push(value * factor),
                    // A component may carry its own unit: `(0 cm, 5 mm)`.
                    ValueKind::Number { unit: Some(u), .. } if unit.is_some() => {
                        diags.push(
                            Diagnostic::error(
                                u.span,
                                "a vector's components carry units, or the vector does, not both",
                            )
                            .with_hint("e.g. `(0, -9.81) m/s2` or `(0 cm, 5 mm)`"),
                        );
                        ok = false;
                    }
                    ValueKind::Number { .. } => match number_with_dim(item, dim, key, diags) {
                        Some(x) => out.push(x),
                        None => ok = false,
                    },
                    _ => {
                        diags.push(Diagnostic::error(
                            item.span,
                            format!("vector components must be numbers, found {}", item.describe()),
                        ));
                        ok = false;
                    }
                }
            }
            ok.then_some(out)
        }
        _ => {
            diags.push(
                Diagnostic::error(v.span, format!("`{key}` expects a vector, found {}", v.describe())).with_hint(
                    format!(
                        "write ({}){}",
                        vec!["0.0"; n.max(1)].join(", "),
                        if dim == Dim::NONE {
                            String::new()
                        } else {
                            format!(" with a unit for {}", dim.describe_short())
                        }
                    ),
                ),
            );
            None
        }
    }
}

/// One of `allowed` words, with the value's span.
pub fn word<'e>(e: &'e Entry, allowed: &[&str], diags: &mut Diagnostics) -> Option<&'e str> {
    let v = value(e, allowed.first().copied().unwrap_or("WORD"), diags)?;
    word_value(v, &e.key.value, allowed, diags)
}

pub fn word_value<'v>(v: &'v Value, key: &str, allowed: &[&str], diags: &mut Diagnostics) -> Option<&'v str> {
    match &v.kind {
        ValueKind::Word { word, arg: None } if allowed.contains(&word.as_str()) => Some(word),
        ValueKind::Word { word, arg: None } => {
            let mut d = Diagnostic::error(v.span, format!("unknown `{key}` value `{word}`"));
            d = match did_you_mean(word, allowed.iter().copied()) {
                Some(s) => d.with_hint(format!("did you mean `{s}`? allowed: {}", allowed.join(", "))),
                None => d.with_hint(format!("allowed: {}", allowed.join(", "))),
            };
            diags.push(d);
            None
        }
        _ => {
            diags.push(Diagnostic::error(
                v.span,
                format!("`{key}` expects one of {}, found {}", allowed.join(", "), v.describe()),
            ));
            None
        }
    }
}

/// `on/off`, `true/false` or `yes/no`.
pub fn boolean(e: &Entry, diags: &mut Diagnostics) -> Option<bool> {
    no_block(e, diags);
    let w = word(e, &["on", "off", "true", "false", "yes", "no"], diags)?;
    Some(matches!(w, "on" | "true" | "yes"))
}

/// A quoted string.
pub fn string<'e>(e: &'e Entry, diags: &mut Diagnostics) -> Option<&'e str> {
    no_block(e, diags);
    let v = value(e, "\"...\"", diags)?;
    match &v.kind {
        ValueKind::Str(s) => Some(s),
        _ => {
            diags.push(
                Diagnostic::error(
                    v.span,
                    format!("`{}` expects a quoted string, found {}", e.key.value, v.describe()),
                )
                .with_hint(format!("write `{} \"...\"`", e.key.value)),
            );
            None
        }
    }
}

/// The name of a named block: `material gas { ... }` or `simulation "x" { ... }`.
pub fn block_name(e: &Entry, diags: &mut Diagnostics) -> Option<String> {
    match e.value.as_ref().map(|v| &v.kind) {
        Some(ValueKind::Word { word, arg: None }) => Some(word.clone()),
        Some(ValueKind::Str(s)) if !s.trim().is_empty() => Some(s.clone()),
        Some(_) | None => {
            let span = e.value.as_ref().map_or(e.key.span, |v| v.span);
            diags.push(
                Diagnostic::error(span, format!("`{}` needs a name", e.key.value))
                    .with_hint(format!("write `{} NAME {{ ... }}`", e.key.value)),
            );
            None
        }
    }
}

/// The block of an entry such as `viscosity { ... }`, reporting a missing one.
pub fn block<'e>(e: &'e Entry, example: &str, diags: &mut Diagnostics) -> Option<&'e Block> {
    if e.block.is_none() {
        diags.push(
            Diagnostic::error(e.span(), format!("`{}` needs a block", e.key.value))
                .with_hint(format!("e.g. `{example}`")),
        );
    }
    e.block.as_ref()
}

/// Reports a value given to a key that takes only a block.
pub fn no_value(e: &Entry, diags: &mut Diagnostics) {
    if let Some(v) = &e.value {
        diags.push(
            Diagnostic::error(v.span, format!("`{}` takes a block, not a value", e.key.value))
                .with_hint(format!("write `{} {{ ... }}`", e.key.value)),
        );
    }
}

/// An expression string, parsed; errors point into the string.
fn expression(v: &Value, s: &str, diags: &mut Diagnostics) -> Option<Expr> {
    match Expr::parse(s) {
        Ok(e) => Some(e),
        Err((offset, msg)) => {
            // +1 skips the opening quote.
            let start = (v.span.start as usize + 1 + offset).min(v.span.end as usize);
            diags.push(
                Diagnostic::error(Span::new(v.span.source, start, start + 1), msg)
                    .with_hint("expressions are in SI units and may use x, y, z, r, pi, + - * / ^ and sin cos exp tanh sqrt abs min max if"),
            );
            None
        }
    }
}

/// A uniform quantity, or an expression of position given as a string.
pub fn profile(e: &Entry, dim: Dim, diags: &mut Diagnostics) -> Option<Profile> {
    if let Some(
        v @ Value {
            kind: ValueKind::Str(s),
            ..
        },
    ) = &e.value
    {
        no_block(e, diags);
        return expression(v, s, diags).map(Profile::Expr);
    }
    quantity(e, dim, diags).map(Profile::Uniform)
}

/// A vector whose components are numbers or expression strings.
pub fn profile_vector(e: &Entry, dim: Dim, n: usize, diags: &mut Diagnostics) -> Option<Vec<Profile>> {
    let Some(
        v @ Value {
            kind: ValueKind::Tuple { items, unit: None },
            ..
        },
    ) = &e.value
    else {
        return vector(e, dim, n, diags).map(|v| v.into_iter().map(Profile::Uniform).collect());
    };
    if !items.iter().any(|i| matches!(i.kind, ValueKind::Str(_))) {
        return vector(e, dim, n, diags).map(|v| v.into_iter().map(Profile::Uniform).collect());
    }
    if items.len() != n {
        diags.push(Diagnostic::error(
            v.span,
            format!("`{}` needs {n} components, found {}", e.key.value, items.len()),
        ));
        return None;
    }
    let mut out = Vec::with_capacity(n);
    for item in items {
        match &item.kind {
            ValueKind::Str(s) => out.push(Profile::Expr(expression(item, s, diags)?)),
            ValueKind::Number { value, unit: None } => out.push(Profile::Uniform(*value)),
            _ => {
                diags.push(Diagnostic::error(
                    item.span,
                    format!(
                        "components of `{}` are numbers (SI) or expression strings, found {}",
                        e.key.value,
                        item.describe()
                    ),
                ));
                return None;
            }
        }
    }
    Some(out)
}
