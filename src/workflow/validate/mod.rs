//! Validation: from the syntax tree to the resolved [`Config`]. Each
//! top-level block has its own module; all independent errors of one pass
//! are collected before giving up.

mod absorbing;
mod body;
mod deposit;
mod material;
pub mod reader;
mod schedule;
mod setup;
mod simulation;
mod strength;

use super::ast::{Document, Entry};
use super::diagnostics::{did_you_mean, Diagnostic, Diagnostics};
use super::source::Span;
use super::LoadOptions;
use crate::config::Config;
use reader::block_name;
use std::collections::HashMap;

/// Top-level blocks; `simulation`, `material`, `body` and `run` are required.
pub const TOP_LEVEL: &[&str] = &[
    "simulation",
    "material",
    "body",
    "deposit",
    "run",
    "output",
    "checkpoint",
];

/// Top-level entries grouped by kind.
#[derive(Default)]
struct Parts<'a> {
    simulation: Option<&'a Entry>,
    materials: Vec<(String, &'a Entry)>,
    bodies: Vec<(String, &'a Entry)>,
    deposits: Vec<(String, &'a Entry)>,
    run: Option<&'a Entry>,
    output: Option<&'a Entry>,
    checkpoint: Option<&'a Entry>,
}

fn single<'a>(slot: &mut Option<&'a Entry>, e: &'a Entry, diags: &mut Diagnostics) {
    match slot {
        Some(first) => diags.push(
            Diagnostic::error(e.key.span, format!("duplicate `{}` block", e.key.value))
                .with_note(first.key.span, "first given here")
                .with_hint("a workflow has one such block; merge the two"),
        ),
        None => *slot = Some(e),
    }
}

/// Names already taken, per kind of block: a hash, so that a file of many
/// blocks is checked in linear time.
type Taken<'a> = HashMap<(&'a str, String), &'a Entry>;

fn named<'a>(list: &mut Vec<(String, &'a Entry)>, taken: &mut Taken<'a>, e: &'a Entry, diags: &mut Diagnostics) {
    let Some(name) = block_name(e, diags) else {
        return;
    };
    if let Some(first) = taken.get(&(e.key.value.as_str(), name.clone())) {
        diags.push(
            Diagnostic::error(e.span(), format!("duplicate {} `{name}`", e.key.value))
                .with_note(first.key.span, "first defined here")
                .with_hint(format!("rename one of the two {}s", e.key.value)),
        );
        return;
    }
    taken.insert((e.key.value.as_str(), name.clone()), e);
    list.push((name, e));
}

fn group<'a>(doc: &'a Document, diags: &mut Diagnostics) -> Parts<'a> {
    let mut parts = Parts::default();
    let mut taken = Taken::default();
    for e in &doc.entries {
        match e.key.value.as_str() {
            "simulation" => single(&mut parts.simulation, e, diags),
            "material" => named(&mut parts.materials, &mut taken, e, diags),
            "body" => named(&mut parts.bodies, &mut taken, e, diags),
            "deposit" => named(&mut parts.deposits, &mut taken, e, diags),
            "run" => single(&mut parts.run, e, diags),
            "output" => single(&mut parts.output, e, diags),
            "checkpoint" => single(&mut parts.checkpoint, e, diags),
            other => {
                let d = Diagnostic::error(e.key.span, format!("unknown block `{other}`"));
                diags.push(match did_you_mean(other, TOP_LEVEL.iter().copied()) {
                    Some(s) => d.with_hint(format!("did you mean `{s}`?")),
                    None => d.with_hint(format!("top-level blocks are {}", TOP_LEVEL.join(", "))),
                });
            }
        }
    }
    parts
}

/// Resolves a parsed workflow. `whole` spans the whole main file, for errors
/// about what is missing from it.
pub fn resolve(doc: &Document, whole: Span, options: &LoadOptions, diags: &mut Diagnostics) -> Option<Config> {
    if doc.entries.is_empty() {
        diags.push(Diagnostic::error(whole, "the workflow is empty").with_hint(
            "a workflow needs `simulation`, `material`, `body` and `run` blocks; see workflows/quickstart.ej",
        ));
        return None;
    }
    let errors_before = diags.len();
    let parts = group(doc, diags);
    let missing = |what: &str, example: &str, diags: &mut Diagnostics| {
        diags.push(
            Diagnostic::error(
                Span::new(whole.source, 0, 0),
                format!("the workflow has no `{what}` block"),
            )
            .with_hint(format!("add `{example}`")),
        );
    };
    if parts.simulation.is_none() {
        missing("simulation", "simulation \"name\" { dimensions 3 }", diags);
    }
    if parts.materials.is_empty() {
        missing("material", "material NAME { eos preset \"aluminium\" }", diags);
    }
    if parts.bodies.is_empty() {
        missing("body", "body NAME { material NAME region ... lattice ... }", diags);
    }
    if parts.run.is_none() {
        missing("run", "run { end_time 1.0 }", diags);
    }

    let sim = parts.simulation.and_then(|e| simulation::resolve(e, diags));
    let materials = material::resolve_all(&parts.materials, diags);
    let run = parts.run.and_then(|e| schedule::run(e, diags));
    let end_time = run.as_ref().map(|r| r.end_time);
    let output = schedule::output(parts.output, end_time, diags);
    let checkpoint = schedule::checkpoint(parts.checkpoint, diags);
    // Bodies need the dimension and the materials to be checked.
    let sim = sim?;
    let bodies = body::resolve_all(&parts.bodies, &materials, &sim, diags);
    let deposits = deposit::resolve_all(&parts.deposits, sim.dimensions, diags);
    if diags.len() > errors_before {
        return None;
    }
    let config = Config {
        name: sim.name,
        dimensions: sim.dimensions,
        geometry: sim.geometry,
        scheme: sim.scheme,
        kernel: sim.kernel,
        viscosity: sim.viscosity,
        domain: sim.domain,
        gravity: sim.gravity,
        materials: materials.into_iter().map(|(_, m)| m).collect::<Option<_>>()?,
        bodies,
        deposits,
        run: run?,
        output: output?,
        checkpoint: checkpoint?,
    };
    setup::check(&config, &parts, options, diags);
    (diags.len() == errors_before).then_some(config)
}
