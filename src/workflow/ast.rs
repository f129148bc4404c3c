//! The syntax tree of a workflow: nested entries `key value { ... }`, each
//! part carrying its span. It knows nothing of what the keys mean; the
//! validator gives them meaning.

use super::source::{Span, Spanned};
use super::units::Unit;

#[derive(Clone, Debug, PartialEq)]
pub struct Document {
    pub entries: Vec<Entry>,
}

/// `key`, an optional value and an optional block, e.g.
/// `kernel wendland_c4 { eta 1.6 }` or `density 2.7 g/cm3`.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    pub key: Spanned<String>,
    pub value: Option<Value>,
    pub block: Option<Block>,
}

impl Entry {
    /// The whole entry, key to closing brace.
    pub fn span(&self) -> Span {
        let mut s = self.key.span;
        if let Some(v) = &self.value {
            s = s.to(v.span);
        }
        if let Some(b) = &self.block {
            s = s.to(b.span);
        }
        s
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    pub entries: Vec<Entry>,
    /// From `{` to `}`.
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct UnitExpr {
    pub unit: Unit,
    pub text: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ValueKind {
    /// `5`, `1/64`, `5 km/s`.
    Number { value: f64, unit: Option<UnitExpr> },
    /// `(0, -9.81) m/s2`; items are usually numbers.
    Tuple { items: Vec<Value>, unit: Option<UnitExpr> },
    /// `[ssph, disph]`.
    List(Vec<Value>),
    /// `"sod_1d"`.
    Str(String),
    /// `disph`, `on`, or a word with a string argument: `preset "aluminium"`.
    Word { word: String, arg: Option<Spanned<String>> },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Value {
    pub kind: ValueKind,
    pub span: Span,
}

impl Value {
    /// How the value is named in "found ..." messages.
    pub fn describe(&self) -> String {
        match &self.kind {
            ValueKind::Number { unit: None, .. } => "a plain number".into(),
            ValueKind::Number { unit: Some(u), .. } => {
                format!("{} (`{}`)", u.unit.dim.describe_short(), u.text)
            }
            ValueKind::Tuple { .. } => "a vector".into(),
            ValueKind::List(_) => "a list".into(),
            ValueKind::Str(_) => "a string".into(),
            ValueKind::Word { word, .. } => format!("the word `{word}`"),
        }
    }
}
