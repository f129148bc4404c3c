//! `run`, `output` and `checkpoint`: how long, and what is written when.

use super::reader::{self, BlockReader};
use crate::config::{Checkpoint, CheckpointCadence, Output, OutputCadence, Run, SNAPSHOT_FIELDS};
use crate::workflow::ast::{Block, Entry, ValueKind};
use crate::workflow::diagnostics::{did_you_mean, Diagnostic, Diagnostics};
use crate::workflow::units::Dim;

/// Default CFL number on the signal velocity.
pub const CFL: f64 = 0.3;
/// Without an output cadence, this many snapshots after the initial one.
pub const DEFAULT_SNAPSHOTS: f64 = 10.0;
/// Default wall-clock interval between checkpoints (s) and how many to keep.
pub const CHECKPOINT_EVERY: f64 = 1800.0;
pub const CHECKPOINT_KEEP: u32 = 3;

fn block_of<'e>(e: &'e Entry, example: &str, diags: &mut Diagnostics) -> Option<&'e Block> {
    reader::no_value(e, diags);
    reader::block(e, example, diags)
}

pub fn run(e: &Entry, diags: &mut Diagnostics) -> Option<Run> {
    let block = block_of(e, "run { end_time 0.2 }", diags)?;
    let mut r = BlockReader::new(block, "`run`", diags);
    let end_time = r.positive("end_time", "0.2", Dim::TIME, diags);
    let cfl = r.get("cfl").map_or(Some(CFL), |x| {
        reader::check(
            x,
            reader::quantity(x, Dim::NONE, diags),
            |c| c > 0.0 && c <= 1.0,
            "in (0, 1]",
            diags,
        )
    });
    let max_steps = r.get("max_steps").map(|x| reader::integer(x, 1, diags));
    let dt_min = r.get("dt_min").map(|x| reader::positive(x, Dim::TIME, diags));
    r.finish(diags);
    Some(Run {
        end_time: end_time?,
        cfl: cfl?,
        max_steps: max_steps.map_or(Some(None), |m| m.map(Some))?,
        dt_min: dt_min.map_or(Some(None), |m| m.map(Some))?,
    })
}

/// `every TIME` or `every_steps N`; `None` when neither is given.
fn cadence<'e>(r: &mut BlockReader<'e>, context: &str, diags: &mut Diagnostics) -> Option<Option<(&'e Entry, bool)>> {
    let every = r.get("every");
    let steps = r.get("every_steps");
    match (every, steps) {
        (Some(a), Some(b)) => {
            reader::conflict(a, b, context, diags);
            None
        }
        (Some(a), None) => Some(Some((a, false))),
        (None, Some(b)) => Some(Some((b, true))),
        (None, None) => Some(None),
    }
}

fn dir(r: &mut BlockReader, diags: &mut Diagnostics) -> Option<Option<String>> {
    match r.get("dir") {
        Some(d) => {
            let s = reader::string(d, diags)?;
            if s.trim().is_empty() {
                diags.push(Diagnostic::error(
                    d.value.as_ref().expect("read").span,
                    "`dir` must not be empty",
                ));
                return None;
            }
            Some(Some(s.to_string()))
        }
        None => Some(None),
    }
}

pub fn output(e: Option<&Entry>, end_time: Option<f64>, diags: &mut Diagnostics) -> Option<Output> {
    let default = |end: f64| OutputCadence::Time(end / DEFAULT_SNAPSHOTS);
    let Some(e) = e else {
        return Some(Output {
            cadence: default(end_time?),
            fields: Vec::new(),
            dir: None,
        });
    };
    let block = block_of(e, "output { every 0.05 }", diags)?;
    let mut r = BlockReader::new(block, "`output`", diags);
    let cadence = cadence(&mut r, "`output`", diags).and_then(|c| match c {
        Some((x, false)) => reader::positive(x, Dim::TIME, diags).map(OutputCadence::Time),
        Some((x, true)) => reader::integer(x, 1, diags).map(OutputCadence::Steps),
        None => end_time.map(default),
    });
    let fields = match r.get("fields") {
        Some(f) => fields(f, diags),
        None => Some(Vec::new()),
    };
    let dir = dir(&mut r, diags);
    r.finish(diags);
    Some(Output {
        cadence: cadence?,
        fields: fields?,
        dir: dir?,
    })
}

fn fields(e: &Entry, diags: &mut Diagnostics) -> Option<Vec<String>> {
    reader::no_block(e, diags);
    let v = e.value.as_ref()?;
    let ValueKind::List(items) = &v.kind else {
        diags.push(
            Diagnostic::error(v.span, format!("`fields` expects a list, found {}", v.describe()))
                .with_hint("e.g. `fields [Density, Pressure]`"),
        );
        return None;
    };
    let mut out: Vec<String> = Vec::new();
    let mut ok = true;
    for item in items {
        let name = match &item.kind {
            ValueKind::Word { word, arg: None } => word.as_str(),
            ValueKind::Str(s) => s.as_str(),
            _ => {
                diags.push(Diagnostic::error(
                    item.span,
                    format!("field names are words, found {}", item.describe()),
                ));
                ok = false;
                continue;
            }
        };
        if !SNAPSHOT_FIELDS.contains(&name) {
            let d = Diagnostic::error(item.span, format!("unknown snapshot field `{name}`"));
            diags.push(match did_you_mean(name, SNAPSHOT_FIELDS.iter().copied()) {
                Some(s) => d.with_hint(format!("did you mean `{s}`?")),
                None => d.with_hint(format!("fields: {}", SNAPSHOT_FIELDS.join(", "))),
            });
            ok = false;
        } else if out.iter().any(|f| f == name) {
            diags.push(Diagnostic::error(item.span, format!("field `{name}` is listed twice")));
            ok = false;
        } else {
            out.push(name.to_string());
        }
    }
    ok.then_some(out)
}

pub fn checkpoint(e: Option<&Entry>, diags: &mut Diagnostics) -> Option<Checkpoint> {
    let default = CheckpointCadence::WallClock(CHECKPOINT_EVERY);
    let Some(e) = e else {
        return Some(Checkpoint {
            cadence: default,
            keep: CHECKPOINT_KEEP,
            dir: None,
        });
    };
    let block = block_of(e, "checkpoint { every 30 min keep 3 }", diags)?;
    let mut r = BlockReader::new(block, "`checkpoint`", diags);
    let cadence = cadence(&mut r, "`checkpoint`", diags).and_then(|c| match c {
        Some((x, false)) => reader::positive(x, Dim::TIME, diags).map(CheckpointCadence::WallClock),
        Some((x, true)) => reader::integer(x, 1, diags).map(CheckpointCadence::Steps),
        None => Some(default),
    });
    let keep = r.get("keep").map_or(Some(CHECKPOINT_KEEP), |k| {
        reader::integer_in(k, 1, u32::MAX.into(), diags).map(|k| k as u32)
    });
    let dir = dir(&mut r, diags);
    r.finish(diags);
    Some(Checkpoint {
        cadence: cadence?,
        keep: keep?,
        dir: dir?,
    })
}
