//! `ejecta inspect FILE.h5`: what a snapshot or checkpoint holds, where it
//! came from, and whether its checksums hold.

use crate::error::Error;
use crate::io::checkpoint::is_checkpoint;
use crate::io::{self, OwnedField, Value};
use crate::run::checkpoints::lineage_from_ron;
use std::fmt::Write;
use std::path::Path;

/// The description; an error when the file cannot be read or fails a checksum.
pub fn inspect(path: &Path) -> Result<String, Error> {
    if is_checkpoint(path) {
        checkpoint(path)
    } else {
        snapshot(path)
    }
}

fn fields(text: &mut String, title: &str, fields: &[OwnedField]) {
    let _ = writeln!(text, "{title}:");
    for f in fields {
        let c = f.column.as_column();
        let unit = if f.unit.is_empty() {
            String::new()
        } else {
            format!(", {}", f.unit)
        };
        let _ = writeln!(
            text,
            "  {:<20} {} × {} {}{unit}",
            f.name,
            c.len() / c.width().max(1),
            c.width(),
            c.type_name()
        );
    }
}

fn checkpoint(path: &Path) -> Result<String, Error> {
    let ck = io::read_checkpoint(path)?;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{}: ejecta checkpoint, schema version {}",
        path.display(),
        ck.schema_version
    );
    let _ = writeln!(t, "checksums: all verified");
    let _ = writeln!(t, "header:");
    for (k, v) in &ck.header {
        let shown = match v {
            Value::F64(x) => format!("{x:e}"),
            Value::U64(x) => x.to_string(),
            Value::Str(s) => s.clone(),
        };
        let _ = writeln!(t, "  {k:<20} {shown}");
    }
    let _ = writeln!(
        t,
        "overrides: {}",
        if ck.overrides.is_empty() {
            "none".to_string()
        } else {
            ck.overrides.join(" ")
        }
    );
    let _ = writeln!(t, "lineage:");
    for (i, l) in lineage_from_ron(&ck.lineage)
        .map_err(|e| Error::invalid(format!("{}: {e}", path.display())))?
        .iter()
        .enumerate()
    {
        let from = l.resumed_from.as_deref().unwrap_or("the workflow's initial conditions");
        let _ = writeln!(
            t,
            "  {i}: run {} from {from} at step {}, t = {:e} s; {} threads; ejecta {} ({}){}",
            l.run_id,
            l.step,
            l.time,
            l.threads,
            l.code_version,
            l.git_revision,
            if l.changes.is_empty() {
                String::new()
            } else {
                format!("; --set {}", l.changes.join(" --set "))
            }
        );
    }
    fields(&mut t, "particle datasets", &ck.particles);
    fields(&mut t, "engine datasets", &ck.engine);
    Ok(t)
}

fn snapshot(path: &Path) -> Result<String, Error> {
    let s = io::read_snapshot(path)?;
    let h = &s.header;
    let mut t = String::new();
    let _ = writeln!(t, "{}: ejecta snapshot (GADGET HDF5 layout)", path.display());
    let _ = writeln!(t, "checksums: all verified");
    let _ = writeln!(t, "header:");
    let _ = writeln!(t, "  {:<20} {:e}", "Time", h.time);
    let _ = writeln!(t, "  {:<20} {}", "Step", h.step);
    let _ = writeln!(t, "  {:<20} {}", "Dimension", h.dimension);
    let _ = writeln!(t, "  {:<20} {}", "Scheme", h.scheme);
    let _ = writeln!(t, "  {:<20} {}", "NumPart", h.num_part);
    let _ = writeln!(t, "  {:<20} {:?}", "BoxSize", h.box_size);
    let _ = writeln!(t, "materials: {}", s.material_names.join(", "));
    let name = crate::config::Config::from_ron(&s.resolved_config)
        .map(|c| c.name)
        .unwrap_or_default();
    let _ = writeln!(
        t,
        "workflow: {name} ({} lines of source stored)",
        s.workflow_source.lines().count()
    );
    fields(&mut t, "particle datasets", &s.fields);
    Ok(t)
}
