//! Campaigns: one workflow run over a matrix of `--set` overrides. A
//! campaign file is written in the workflow language:
//!
//! ```text
//! campaign "al_resolution" {
//!   workflow "../workflows/impacts/al_on_al_rz.ej"   # relative to this file
//!   measure impact                                    # accuracy figures per member
//!   set "run.end_time=0.9 s"                          # for every run; repeatable
//!   sweep "simulation.scheme" { values [ssph, disph]  quick [disph] }
//!   sweep "resolution" {                              # a named axis of levels
//!     level 5  { set "body.projectile.lattice.spacing=100 m"  set "body.target.lattice.spacing=100 m" }
//!     level 10 { set "body.projectile.lattice.spacing=50 m"   set "body.target.lattice.spacing=50 m" }
//!   }
//! }
//! ```
//!
//! Each `sweep` is one axis of the matrix. `values` sets the swept key to
//! each value, written as it would be after `--set KEY=`; `level NAME
//! { set ... }` entries instead give each point of the axis its own
//! overrides, for quantities that change several keys at once. `quick`
//! names the subset run by `--quick`. Every run of the matrix is checked
//! like a workflow with its overrides before anything runs. `runner` runs
//! the matrix, each run in its own directory with its own checkpoints.

pub mod runner;

use crate::analysis::measure::Measure;
use crate::error::Error;
use crate::workflow::ast::{Entry, ValueKind};
use crate::workflow::diagnostics::{Diagnostic, Diagnostics};
use crate::workflow::source::{Source, SourceMap, Span};
use crate::workflow::{lexer, parser};
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, PartialEq)]
pub struct Campaign {
    pub name: String,
    /// The base workflow, resolved against the campaign file's directory.
    pub workflow: PathBuf,
    /// The accuracy figures computed for each member, if any.
    pub measure: Option<Measure>,
    /// Overrides applied to every run.
    pub sets: Vec<String>,
    pub axes: Vec<Axis>,
}

/// One dimension of the matrix: a name (the swept key, or a label for a
/// sweep of levels) and its points.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub key: String,
    pub levels: Vec<Level>,
    /// Indices of the levels `--quick` runs (all when `None`).
    pub quick: Option<Vec<usize>>,
}

/// One point of an axis: its name as written and the overrides it applies.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    pub name: String,
    pub overrides: Vec<String>,
}

/// One run of the matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct Member {
    /// Directory name: its index and its levels, e.g. `03_disph_50m`.
    pub name: String,
    /// The level of each axis, by name.
    pub levels: Vec<String>,
    /// `KEY=VALUE` overrides: the campaign's `set`s, then each axis's.
    pub overrides: Vec<String>,
}

impl Campaign {
    /// Reads a campaign file; errors are `FILE:LINE:COL` diagnostics.
    pub fn load(path: &Path) -> Result<Campaign, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io("read campaign", path, e))?;
        let mut sources = SourceMap::default();
        let id = sources.add(Source::new(path.display().to_string(), text.clone()));
        let mut diags = Diagnostics::default();
        let tokens = lexer::lex(&text, id, &mut diags);
        let doc = parser::parse(&tokens, id, text.len(), &mut diags);
        let whole = Span::new(id, 0, text.len());
        let base = path.parent().unwrap_or(Path::new("."));
        let campaign = if diags.is_empty() {
            read(&doc.entries, &text, base, whole, &mut diags)
        } else {
            None
        };
        match campaign {
            Some(c) if diags.is_empty() => Ok(c),
            _ => Err(Error::Diagnostics(diags.render(&sources))),
        }
    }

    /// The matrix (with `quick`, its quick subset), the last axis varying
    /// fastest.
    pub fn members(&self, quick: bool) -> Vec<Member> {
        let axes: Vec<Vec<&Level>> = self
            .axes
            .iter()
            .map(|a| match (&a.quick, quick) {
                (Some(q), true) => q.iter().map(|&k| &a.levels[k]).collect(),
                _ => a.levels.iter().collect(),
            })
            .collect();
        let total: usize = axes.iter().map(Vec::len).product();
        let width = (total.max(1) - 1).to_string().len().max(2);
        (0..total)
            .map(|k| {
                let mut rest = k;
                let mut picks = vec![0; axes.len()];
                for (a, levels) in axes.iter().enumerate().rev() {
                    picks[a] = rest % levels.len();
                    rest /= levels.len();
                }
                let mut name = format!("{k:0width$}");
                let mut overrides = self.sets.clone();
                let mut names = Vec::with_capacity(axes.len());
                for (levels, &p) in axes.iter().zip(&picks) {
                    let level = levels[p];
                    name.push('_');
                    name.extend(
                        level
                            .name
                            .chars()
                            .filter(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_')),
                    );
                    overrides.extend(level.overrides.iter().cloned());
                    names.push(level.name.clone());
                }
                Member {
                    name,
                    levels: names,
                    overrides,
                }
            })
            .collect()
    }
}

fn read(entries: &[Entry], text: &str, base: &Path, whole: Span, diags: &mut Diagnostics) -> Option<Campaign> {
    let mut blocks = entries.iter().filter(|e| e.key.value == "campaign");
    let Some(entry) = blocks.next() else {
        diags.push(
            Diagnostic::error(whole, "a campaign file needs a `campaign \"NAME\" { ... }` block")
                .with_hint("see docs/campaigns.md"),
        );
        return None;
    };
    for other in entries.iter().filter(|e| !std::ptr::eq(*e, entry)) {
        diags.push(
            Diagnostic::error(
                other.key.span,
                format!("unexpected `{}` in a campaign file", other.key.value),
            )
            .with_note(entry.key.span, "the campaign is defined here"),
        );
    }
    let name = match entry.value.as_ref().map(|v| &v.kind) {
        Some(ValueKind::Str(s)) => s.clone(),
        _ => {
            diags.push(Diagnostic::error(
                entry.key.span,
                "the campaign needs a name: `campaign \"NAME\" { ... }`",
            ));
            String::new()
        }
    };
    let Some(block) = &entry.block else {
        diags.push(Diagnostic::error(
            entry.key.span,
            "the campaign needs a block `{ workflow ... sweep ... }`",
        ));
        return None;
    };
    let mut workflow = None;
    let mut measure = None;
    let mut sets = Vec::new();
    let mut axes: Vec<Axis> = Vec::new();
    for e in &block.entries {
        match e.key.value.as_str() {
            "workflow" => {
                if workflow.is_some() {
                    diags.push(Diagnostic::error(e.key.span, "the campaign names its workflow twice"));
                }
                workflow = string(e, diags).map(|w| base.join(w));
            }
            "measure" => match e.value.as_ref().map(|v| &v.kind) {
                Some(ValueKind::Word { word, arg: None }) if Measure::parse(word).is_some() => {
                    measure = Measure::parse(word);
                }
                _ => diags.push(
                    Diagnostic::error(e.key.span, "`measure` takes one of the known problems")
                        .with_hint(format!("allowed: {}", Measure::NAMES.join(", "))),
                ),
            },
            "set" => sets.extend(set(e, diags)),
            "sweep" => {
                let Some(key) = string(e, diags) else { continue };
                if let Some(first) = axes.iter().position(|a| a.key == key) {
                    diags.push(Diagnostic::error(
                        e.key.span,
                        format!("`{key}` is swept twice (axis {})", first + 1),
                    ));
                    continue;
                }
                if let Some(axis) = sweep(e, key, text, diags) {
                    axes.push(axis);
                }
            }
            other => {
                let known = ["workflow", "measure", "set", "sweep"];
                let hint = crate::workflow::diagnostics::did_you_mean(other, known)
                    .map_or(format!("allowed: {}", known.join(", ")), |s| {
                        format!("did you mean `{s}`?")
                    });
                diags.push(Diagnostic::error(e.key.span, format!("unknown campaign key `{other}`")).with_hint(hint));
            }
        }
    }
    let Some(workflow) = workflow else {
        diags.push(Diagnostic::error(
            entry.key.span,
            "the campaign needs `workflow \"FILE.ej\"`",
        ));
        return None;
    };
    if axes.is_empty() {
        diags.push(Diagnostic::error(
            entry.key.span,
            "the campaign has no `sweep`: nothing to vary",
        ));
    }
    Some(Campaign {
        name,
        workflow,
        measure,
        sets,
        axes,
    })
}

fn string(e: &Entry, diags: &mut Diagnostics) -> Option<String> {
    match e.value.as_ref().map(|v| &v.kind) {
        Some(ValueKind::Str(s)) => Some(s.clone()),
        _ => {
            diags.push(Diagnostic::error(
                e.key.span,
                format!("`{}` takes a string, e.g. `{} \"...\"`", e.key.value, e.key.value),
            ));
            None
        }
    }
}

/// A `set "KEY=VALUE"` entry.
fn set(e: &Entry, diags: &mut Diagnostics) -> Option<String> {
    let s = string(e, diags)?;
    if !s.contains('=') {
        diags.push(
            Diagnostic::error(
                e.value.as_ref().expect("a string").span,
                format!("`set` takes KEY=VALUE, found `{s}`"),
            )
            .with_hint("e.g. `set \"run.end_time=0.9 s\"`"),
        );
        return None;
    }
    Some(s)
}

/// The source text of a value: how a level is named.
fn written(text: &str, span: Span) -> String {
    let s = &text[span.start as usize..span.end as usize];
    s.trim_matches('"').to_string()
}

/// `sweep "KEY" { values [...] quick [...] }` or
/// `sweep "LABEL" { level NAME { set "..." ... } ... quick [...] }`.
fn sweep(e: &Entry, key: String, text: &str, diags: &mut Diagnostics) -> Option<Axis> {
    let example =
        format!("e.g. `sweep \"{key}\" {{ values [a, b] }}` or `sweep \"{key}\" {{ level a {{ set \"K=V\" }} }}`");
    let Some(block) = &e.block else {
        diags.push(Diagnostic::error(e.key.span, format!("`sweep \"{key}\"` needs a block")).with_hint(example));
        return None;
    };
    let mut levels: Vec<Level> = Vec::new();
    let mut quick = None;
    for item in &block.entries {
        match (item.key.value.as_str(), item.value.as_ref()) {
            ("values", Some(v)) => match &v.kind {
                ValueKind::List(items) if !items.is_empty() => levels.extend(items.iter().map(|i| {
                    let value = written(text, i.span);
                    Level {
                        overrides: vec![format!("{key}={value}")],
                        name: value,
                    }
                })),
                _ => diags.push(Diagnostic::error(
                    v.span,
                    "`values` takes a non-empty list, e.g. `[a, b]`",
                )),
            },
            ("level", Some(v)) => {
                let name = written(text, v.span);
                let overrides: Vec<String> = item
                    .block
                    .iter()
                    .flat_map(|b| &b.entries)
                    .filter_map(|s| {
                        if s.key.value == "set" {
                            set(s, diags)
                        } else {
                            diags.push(
                                Diagnostic::error(s.key.span, format!("unknown level key `{}`", s.key.value))
                                    .with_hint("a level holds `set \"KEY=VALUE\"` entries"),
                            );
                            None
                        }
                    })
                    .collect();
                if overrides.is_empty() {
                    diags.push(
                        Diagnostic::error(v.span, format!("level `{name}` sets nothing"))
                            .with_hint("e.g. `level fine { set \"body.gas.lattice.spacing=1/200\" }`"),
                    );
                }
                if levels.iter().any(|l| l.name == name) {
                    diags.push(Diagnostic::error(v.span, format!("level `{name}` is defined twice")));
                }
                levels.push(Level { name, overrides });
            }
            ("quick", Some(v)) => quick = Some(v),
            (other, _) => diags.push(
                Diagnostic::error(item.key.span, format!("unexpected `{other}` in a sweep"))
                    .with_hint("a sweep holds `values [...]` or `level NAME { ... }` entries, and `quick [...]`"),
            ),
        }
    }
    if levels.is_empty() {
        diags.push(Diagnostic::error(e.key.span, format!("`sweep \"{key}\"` has nothing to sweep")).with_hint(example));
        return None;
    }
    // `quick` picks a subset of the levels, by name.
    let quick = match quick.map(|v| (&v.kind, v.span)) {
        None => None,
        Some((ValueKind::List(items), _)) if !items.is_empty() => {
            let mut picks = Vec::new();
            for i in items {
                let name = written(text, i.span);
                match levels.iter().position(|l| l.name == name) {
                    Some(k) => picks.push(k),
                    None => diags.push(
                        Diagnostic::error(i.span, format!("`quick` names `{name}`, which the sweep does not hold"))
                            .with_hint(format!(
                                "the sweep holds {}",
                                levels.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", ")
                            )),
                    ),
                }
            }
            Some(picks)
        }
        Some((_, span)) => {
            diags.push(Diagnostic::error(span, "`quick` takes a non-empty list of levels"));
            None
        }
    };
    Some(Axis { key, levels, quick })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Loads `text` as the campaign file `name` in a fresh directory.
    fn load(name: &str, text: &str) -> (tempfile::TempDir, Result<Campaign, String>) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let c = Campaign::load(&path).map_err(|e| e.to_string());
        (dir, c)
    }

    #[test]
    fn a_campaign_expands_into_its_matrix() {
        let (dir, c) = load("c.ej", "campaign \"c\" {\n  workflow \"w.ej\"\n  set \"run.end_time=0.1\"\n  sweep \"simulation.scheme\" { values [ssph, disph] }\n  sweep \"body.gas.lattice.spacing\" { values [0.01, 5 mm, 2 mm] }\n}\n");
        let c = c.unwrap();
        assert_eq!(c.workflow, dir.path().join("w.ej"));
        let m = c.members(false);
        assert_eq!(m.len(), 6);
        assert_eq!(m[0].name, "00_ssph_0.01");
        assert_eq!(m[5].name, "05_disph_2mm");
        assert_eq!(
            m[4].overrides,
            [
                "run.end_time=0.1",
                "simulation.scheme=disph",
                "body.gas.lattice.spacing=5 mm"
            ]
        );
    }

    #[test]
    fn campaign_errors_have_locations() {
        let (_dir, e) = load(
            "bad.ej",
            "campaign \"c\" {\n  workflow \"w.ej\"\n  swep \"a\" { values [1] }\n}\n",
        );
        let e = e.unwrap_err();
        assert!(e.contains("bad.ej:3:3") && e.contains("did you mean `sweep`?"), "{e}");
    }

    #[test]
    fn levels_set_several_keys_and_quick_picks_a_subset() {
        let (_dir, c) = load("c.ejc", "campaign \"c\" {\n  workflow \"w.ej\"\n  measure sod_1d\n  sweep \"simulation.scheme\" { values [ssph, disph] quick [disph] }\n  sweep \"resolution\" {\n    level 200 { set \"body.a.lattice.spacing=1/200\" set \"body.b.lattice.spacing=1/25\" }\n    level 400 { set \"body.a.lattice.spacing=1/400\" set \"body.b.lattice.spacing=1/50\" }\n    quick [400]\n  }\n}\n");
        let c = c.unwrap();
        assert_eq!(c.measure, Some(Measure::Sod1d));
        let full = c.members(false);
        assert_eq!(full.len(), 4);
        assert_eq!(full[1].name, "01_ssph_400");
        assert_eq!(full[1].levels, ["ssph", "400"]);
        assert_eq!(
            full[1].overrides,
            [
                "simulation.scheme=ssph",
                "body.a.lattice.spacing=1/400",
                "body.b.lattice.spacing=1/50"
            ]
        );
        let quick = c.members(true);
        assert_eq!(quick.len(), 1);
        assert_eq!(quick[0].overrides, full[3].overrides);
    }

    #[test]
    fn bad_levels_and_quick_lists_are_located() {
        let (_dir, e) = load("bad.ejc", "campaign \"c\" {\n  workflow \"w.ej\"\n  measure sodd\n  sweep \"r\" {\n    level 1 { sett \"a=1\" }\n    quick [2]\n  }\n}\n");
        let e = e.unwrap_err();
        for want in [
            "bad.ejc:3:3: error: `measure` takes one of the known problems",
            "bad.ejc:5:15: error: unknown level key `sett`",
            "bad.ejc:5:11: error: level `1` sets nothing",
            "bad.ejc:6:12: error: `quick` names `2`, which the sweep does not hold",
        ] {
            assert!(e.contains(want), "missing {want:?} in\n{e}");
        }
    }
}
