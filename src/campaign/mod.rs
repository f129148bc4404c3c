//! Campaigns: one workflow run over a matrix of `--set` overrides. A
//! campaign file is written in the workflow language:
//!
//! ```text
//! campaign "al_resolution" {
//!   workflow "../workflows/impacts/al_on_al_rz.ej"   # relative to this file
//!   set "run.end_time=0.9 s"                          # for every run; repeatable
//!   sweep "simulation.scheme" { values [ssph, disph] }
//!   sweep "body.target.lattice.spacing" { values [100 m, 50 m] }
//! }
//! ```
//!
//! Each `sweep` is one axis of the matrix; its values are written as they
//! would be after `--set KEY=`. Every run of the matrix is checked like a
//! workflow with those overrides before anything runs. `runner` runs the
//! matrix, each run in its own directory with its own checkpoints.

pub mod runner;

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
    /// Overrides applied to every run.
    pub sets: Vec<String>,
    pub axes: Vec<Axis>,
}

/// One dimension of the matrix: a workflow key and the values it takes.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub key: String,
    pub values: Vec<String>,
}

/// One run of the matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct Member {
    /// Directory name: its index and its values, e.g. `03_disph_50m`.
    pub name: String,
    /// `KEY=VALUE` overrides: the campaign's `set`s, then one per axis.
    pub overrides: Vec<String>,
}

impl Campaign {
    /// Reads a campaign file; errors are `FILE:LINE:COL` diagnostics.
    pub fn load(path: &Path) -> Result<Campaign, String> {
        let text =
            std::fs::read_to_string(path).map_err(|e| format!("cannot read campaign {}: {e}", path.display()))?;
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
            _ => Err(diags.render(&sources)),
        }
    }

    /// The matrix, the last axis varying fastest.
    pub fn members(&self) -> Vec<Member> {
        let total: usize = self.axes.iter().map(|a| a.values.len()).product();
        let width = (total.max(1) - 1).to_string().len().max(2);
        (0..total)
            .map(|k| {
                let mut rest = k;
                let mut picks = vec![0; self.axes.len()];
                for (a, axis) in self.axes.iter().enumerate().rev() {
                    picks[a] = rest % axis.values.len();
                    rest /= axis.values.len();
                }
                let mut name = format!("{k:0width$}");
                let mut overrides = self.sets.clone();
                for (axis, &p) in self.axes.iter().zip(&picks) {
                    let value = &axis.values[p];
                    name.push('_');
                    name.extend(
                        value
                            .chars()
                            .filter(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_')),
                    );
                    overrides.push(format!("{}={value}", axis.key));
                }
                Member { name, overrides }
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
    let mut sets = Vec::new();
    let mut axes: Vec<Axis> = Vec::new();
    for e in &block.entries {
        let string = |diags: &mut Diagnostics| match e.value.as_ref().map(|v| &v.kind) {
            Some(ValueKind::Str(s)) => Some(s.clone()),
            _ => {
                diags.push(Diagnostic::error(
                    e.key.span,
                    format!("`{}` takes a string, e.g. `{} \"...\"`", e.key.value, e.key.value),
                ));
                None
            }
        };
        match e.key.value.as_str() {
            "workflow" => {
                if workflow.is_some() {
                    diags.push(Diagnostic::error(e.key.span, "the campaign names its workflow twice"));
                }
                workflow = string(diags).map(|w| base.join(w));
            }
            "set" => {
                if let Some(s) = string(diags) {
                    if !s.contains('=') {
                        diags.push(
                            Diagnostic::error(
                                e.value.as_ref().expect("a string").span,
                                format!("`set` takes KEY=VALUE, found `{s}`"),
                            )
                            .with_hint("e.g. `set \"run.end_time=0.9 s\"`"),
                        );
                    }
                    sets.push(s);
                }
            }
            "sweep" => {
                let Some(key) = string(diags) else { continue };
                if let Some(first) = axes.iter().position(|a| a.key == key) {
                    diags.push(Diagnostic::error(
                        e.key.span,
                        format!("`{key}` is swept twice (axis {})", first + 1),
                    ));
                    continue;
                }
                let values = e
                    .block
                    .as_ref()
                    .and_then(|b| b.entries.iter().find(|v| v.key.value == "values"))
                    .and_then(|v| v.value.as_ref());
                match values.map(|v| &v.kind) {
                    Some(ValueKind::List(items)) if !items.is_empty() => axes.push(Axis {
                        key,
                        values: items
                            .iter()
                            .map(|i| text[i.span.start as usize..i.span.end as usize].to_string())
                            .collect(),
                    }),
                    _ => diags.push(
                        Diagnostic::error(
                            e.key.span,
                            format!("`sweep \"{key}\"` needs a non-empty list of values"),
                        )
                        .with_hint(format!("e.g. `sweep \"{key}\" {{ values [a, b] }}`")),
                    ),
                }
            }
            other => {
                let hint = crate::workflow::diagnostics::did_you_mean(other, ["workflow", "set", "sweep"])
                    .map_or("allowed: workflow, set, sweep".to_string(), |s| {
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
        sets,
        axes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_campaign_expands_into_its_matrix() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.ej");
        std::fs::write(
            &path,
            "campaign \"c\" {\n  workflow \"w.ej\"\n  set \"run.end_time=0.1\"\n  sweep \"simulation.scheme\" { values [ssph, disph] }\n  sweep \"body.gas.lattice.spacing\" { values [0.01, 5 mm, 2 mm] }\n}\n",
        )
        .unwrap();
        let c = Campaign::load(&path).unwrap();
        assert_eq!(c.workflow, dir.path().join("w.ej"));
        let m = c.members();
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
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.ej");
        std::fs::write(
            &path,
            "campaign \"c\" {\n  workflow \"w.ej\"\n  swep \"a\" { values [1] }\n}\n",
        )
        .unwrap();
        let e = Campaign::load(&path).unwrap_err();
        assert!(e.contains("bad.ej:3:3") && e.contains("did you mean `sweep`?"), "{e}");
    }
}
