//! Checkpoint files (`docs/checkpoint-restart.md`): the complete state of a
//! run as self-describing HDF5, checksummed so that a damaged file is
//! recognised before a run continues from it.
//!
//! Layout: root attributes `Format`, `SchemaVersion`, `Datasets` (every
//! dataset the file must hold) and `HeaderCRC32`; `/Header` (named scalars
//! the engine chooses: time, step, counters, ...); `/Provenance` (workflow
//! source, overrides, resolved configuration, lineage); `/Materials` as in
//! snapshots; `/Particles/<field>` (one row per particle, in the engine's
//! memory order) and `/Engine/<field>` (engine structures of any length),
//! each with a `CRC32` attribute. `HeaderCRC32` covers the header, the
//! provenance, the dataset list and every dataset's checksum, so any change
//! anywhere is detected. This layer knows nothing of SPH.

use std::path::Path;

use hdf5::types::{FloatSize, IntSize, TypeDescriptor};
use hdf5::Group;

use crate::config::Material;

use super::atomic::{agree, write_shared};
use super::error::{Action, IoError, IoErrorKind};
use super::h5::{
    attr_scalar, attr_str, attr_str_array, create_file, open_file, ordered_group, read_attr_str, read_attr_strings,
    verify, RowsSum, CHECKSUM_ATTR,
};
use super::snapshot::{invalid, read_fields, write_field, write_materials, Field, OwnedField};
use crate::parallel::comm::Comm;

pub const FORMAT: &str = "ejecta-checkpoint";
/// Raised whenever the layout or the meaning of a stored quantity changes.
pub const SCHEMA_VERSION: u32 = 1;

const PARTICLES: &str = "Particles";
const ENGINE: &str = "Engine";

/// A named header value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    F64(f64),
    U64(u64),
    Str(String),
}

/// Everything a checkpoint holds, as the writer hands it over.
pub struct CheckpointContent<'a> {
    pub header: &'a [(&'a str, Value)],
    pub workflow_source: &'a str,
    pub overrides: &'a [String],
    pub resolved_config: &'a str,
    /// The history of runs that led here (RON, see `run::lineage`).
    pub lineage: &'a str,
    pub materials: &'a [Material],
    /// One row per particle.
    pub particles: &'a [Field<'a>],
    /// Engine structures of any length (1D).
    pub engine: &'a [Field<'a>],
}

/// A checkpoint read back and verified: in one process, all of it; on
/// several ranks, each rank's share of the rows of every dataset.
#[derive(Clone, Debug)]
pub struct Checkpoint {
    pub schema_version: u32,
    /// Particles in the file, and the first of those held here.
    pub rows: u64,
    pub first_row: u64,
    /// Sorted by name.
    pub header: Vec<(String, Value)>,
    pub workflow_source: String,
    pub overrides: Vec<String>,
    pub resolved_config: String,
    pub lineage: String,
    pub particles: Vec<OwnedField>,
    pub engine: Vec<OwnedField>,
}

impl Checkpoint {
    fn value(&self, key: &str) -> Result<&Value, String> {
        self.header
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v)
            .ok_or_else(|| format!("the header has no {key}"))
    }

    /// Whether the header holds `key`.
    pub fn has(&self, key: &str) -> bool {
        self.header.iter().any(|(k, _)| k == key)
    }

    pub fn f64(&self, key: &str) -> Result<f64, String> {
        match self.value(key)? {
            Value::F64(x) => Ok(*x),
            other => Err(format!("header {key} is {other:?}, expected a float")),
        }
    }

    pub fn u64(&self, key: &str) -> Result<u64, String> {
        match self.value(key)? {
            Value::U64(x) => Ok(*x),
            other => Err(format!("header {key} is {other:?}, expected an integer")),
        }
    }

    pub fn str(&self, key: &str) -> Result<&str, String> {
        match self.value(key)? {
            Value::Str(x) => Ok(x),
            other => Err(format!("header {key} is {other:?}, expected a string")),
        }
    }

    pub fn particle_field(&self, name: &str) -> Result<&OwnedField, String> {
        self.particles
            .iter()
            .find(|f| f.name == name)
            .ok_or_else(|| format!("the checkpoint has no particle field {name}"))
    }

    pub fn engine_field(&self, name: &str) -> Result<&OwnedField, String> {
        self.engine
            .iter()
            .find(|f| f.name == name)
            .ok_or_else(|| format!("the checkpoint has no engine field {name}"))
    }
}

/// True for a file that calls itself a checkpoint (any version, any state
/// of its data); false for snapshots and other HDF5 files.
pub fn is_checkpoint(path: &Path) -> bool {
    open_file(path)
        .ok()
        .and_then(|f| read_attr_str(&f, "Format").ok())
        .is_some_and(|f| f == FORMAT)
}

/// Writes a checkpoint atomically: a temporary file in the same directory,
/// fsync'ed, renamed into place, the directory fsync'ed. On error nothing is
/// left at `path` and an earlier file there is intact.
pub fn write_checkpoint(path: &Path, content: &CheckpointContent) -> Result<(), IoError> {
    write_shared_checkpoint(path, content, &Comm::serial())
}

/// `write_checkpoint` by every rank of `comm` together into one file: each
/// passes its own rows of the particle fields, stored in rank order; the
/// engine fields are passed whole by the first rank and empty by the
/// others.
pub fn write_shared_checkpoint(path: &Path, content: &CheckpointContent, comm: &Comm) -> Result<(), IoError> {
    let fail = |kind| IoError::new(Action::WriteCheckpoint, path, kind);
    let rows = content
        .particles
        .first()
        .map_or(0, |f| f.column.len() / f.column.width());
    let checked = match content
        .particles
        .iter()
        .find(|f| f.column.len() != rows * f.column.width())
    {
        Some(f) => Err(IoErrorKind::Invalid(format!(
            "particle field {} has {} values, expected {} × {}",
            f.name,
            f.column.len(),
            rows,
            f.column.width()
        ))),
        None => Ok(()),
    };
    // Every rank learns of a failure on any, before the collective write
    // that a rank returning alone would leave the others waiting in.
    agree(comm, checked).map_err(fail)?;
    write_shared(path, comm, |tmp| write_hdf5(tmp, content, comm)).map_err(fail)
}

fn write_hdf5(tmp: &Path, c: &CheckpointContent, comm: &Comm) -> Result<(), IoErrorKind> {
    let file = create_file(tmp, comm)?;
    attr_str(&file, "Format", FORMAT)?;
    attr_scalar(&file, "SchemaVersion", SCHEMA_VERSION)?;
    let header = ordered_group(&file, "Header")?;
    for (key, value) in c.header {
        match value {
            Value::F64(x) => attr_scalar(&header, key, *x)?,
            Value::U64(x) => attr_scalar(&header, key, *x)?,
            Value::Str(x) => attr_str(&header, key, x)?,
        }
    }
    let prov = ordered_group(&file, "Provenance")?;
    attr_str(&prov, "WorkflowSource", c.workflow_source)?;
    let overrides: Vec<&str> = c.overrides.iter().map(String::as_str).collect();
    attr_str_array(&prov, "Overrides", &overrides)?;
    attr_str(&prov, "ResolvedConfig", c.resolved_config)?;
    attr_str(&prov, "Lineage", c.lineage)?;
    write_materials(&ordered_group(&file, "Materials")?, c.materials)?;
    let mut listed = Vec::new();
    let mut sums = Vec::new();
    for (group, fields) in [(PARTICLES, c.particles), (ENGINE, c.engine)] {
        let g = ordered_group(&file, group)?;
        for f in fields {
            let sum = write_field(&g, f, comm)?;
            listed.push(format!("{group}/{}", f.name));
            sums.push(sum);
        }
    }
    let names: Vec<&str> = listed.iter().map(String::as_str).collect();
    attr_str_array(&file, "Datasets", &names)?;
    let mut sorted: Vec<(String, Value)> = c.header.iter().map(|(k, v)| (k.to_string(), v.clone())).collect();
    sorted.sort_by(|a, b| a.0.cmp(&b.0));
    let digest = header_checksum(
        &sorted,
        [c.workflow_source, c.resolved_config, c.lineage],
        &overrides,
        &names,
        &sums,
    );
    attr_scalar(&file, "HeaderCRC32", digest)?;
    file.close()?;
    Ok(())
}

/// CRC-32 over a canonical byte form of the header (sorted by key), the
/// provenance strings, the dataset list and the dataset checksums.
fn header_checksum(
    header: &[(String, Value)],
    texts: [&str; 3],
    overrides: &[&str],
    names: &[&str],
    sums: &[u32],
) -> u32 {
    let mut h = crc32fast::Hasher::new();
    let mut text = |s: &str| {
        h.update(s.as_bytes());
        h.update(&[0]);
    };
    for (k, v) in header {
        text(k);
        match v {
            Value::F64(x) => text(&format!("f{:016x}", x.to_bits())),
            Value::U64(x) => text(&format!("u{x}")),
            Value::Str(x) => text(&format!("s{x}")),
        }
    }
    for t in texts.into_iter().chain(overrides.iter().copied()) {
        text(t);
    }
    for (name, sum) in names.iter().zip(sums) {
        text(&format!("{name}={sum:08x}"));
    }
    h.finalize()
}

/// Reads a checkpoint and verifies every checksum. A truncated file, a
/// missing dataset or a changed byte gives an error that says which.
pub fn read_checkpoint(path: &Path) -> Result<Checkpoint, IoError> {
    read_checkpoint_share(path, &Comm::serial())
}

/// `read_checkpoint` by every rank of `comm` together: each reads its
/// share of the rows (`Comm::share`) and the ranks verify the checksums of
/// the whole datasets from their pieces, so no rank reads or holds the
/// whole file. Every rank gets the same outcome.
pub fn read_checkpoint_share(path: &Path, comm: &Comm) -> Result<Checkpoint, IoError> {
    let at = |kind| IoError::new(Action::ReadCheckpoint, path, kind);
    let (checkpoint, sums) = agree(comm, read_hdf5(path, comm)).map_err(at)?;
    verify(sums.iter(), comm).map_err(at)?;
    Ok(checkpoint)
}

/// What one rank reads, with the checksums of its pieces; collectives are
/// left to the caller, so a rank that fails here cannot leave the others
/// waiting.
fn read_hdf5(path: &Path, share: &Comm) -> Result<(Checkpoint, Vec<RowsSum>), IoErrorKind> {
    let file = open_file(path).map_err(|e| match e {
        IoErrorKind::Hdf5(h) => IoErrorKind::Damaged(format!("not a readable HDF5 file (truncated?): {h}")),
        other => other,
    })?;
    let format = read_attr_str(&file, "Format").map_err(|_| invalid("the file is not an ejecta checkpoint".into()))?;
    if format != FORMAT {
        return Err(invalid(format!("the file is a {format:?}, not an ejecta checkpoint")));
    }
    let schema_version: u32 = file.attr("SchemaVersion")?.read_scalar()?;
    if schema_version != SCHEMA_VERSION {
        return Err(invalid(format!(
            "checkpoint schema version {schema_version}; this ejecta reads version {SCHEMA_VERSION}"
        )));
    }
    let listed = read_attr_strings(&file, "Datasets")?;
    let stored_digest: u32 = file.attr("HeaderCRC32")?.read_scalar()?;
    let header_group = file.group("Header")?;
    let mut header = Vec::new();
    for key in header_group.attr_names()? {
        let attr = header_group.attr(&key)?;
        let value = match attr.dtype()?.to_descriptor()? {
            TypeDescriptor::Float(FloatSize::U8) => Value::F64(attr.read_scalar()?),
            TypeDescriptor::Unsigned(IntSize::U8) => Value::U64(attr.read_scalar()?),
            _ => Value::Str(read_attr_str(&header_group, &key)?),
        };
        header.push((key, value));
    }
    header.sort_by(|a, b| a.0.cmp(&b.0));
    let prov = file.group("Provenance")?;
    let workflow_source = read_attr_str(&prov, "WorkflowSource")?;
    let overrides = read_attr_strings(&prov, "Overrides")?;
    let resolved_config = read_attr_str(&prov, "ResolvedConfig")?;
    let lineage = read_attr_str(&prov, "Lineage")?;

    let mut found: Vec<(String, OwnedField, RowsSum)> = Vec::new();
    for group in [PARTICLES, ENGINE] {
        let g: Group = file
            .group(group)
            .map_err(|_| IoErrorKind::Damaged(format!("group /{group} is missing (the file is incomplete)")))?;
        for (f, sum) in read_fields(&g, None, share)? {
            if sum.stored.is_none() {
                return Err(IoErrorKind::Damaged(format!(
                    "dataset /{group}/{} has no {CHECKSUM_ATTR} attribute",
                    f.name
                )));
            }
            found.push((format!("{group}/{}", f.name), f, sum));
        }
    }
    for name in &listed {
        if !found.iter().any(|(n, _, _)| n == name) {
            return Err(IoErrorKind::Damaged(format!(
                "dataset /{name} is missing (the file is incomplete)"
            )));
        }
    }
    if let Some((extra, _, _)) = found.iter().find(|(n, _, _)| !listed.contains(n)) {
        return Err(IoErrorKind::Damaged(format!(
            "dataset /{extra} is not in the file's dataset list"
        )));
    }
    // Checksums in the order the writer listed them.
    let names: Vec<&str> = listed.iter().map(String::as_str).collect();
    let sums: Vec<u32> = names
        .iter()
        .map(|n| {
            found
                .iter()
                .find(|(m, _, _)| m == n)
                .and_then(|(_, _, s)| s.stored)
                .unwrap_or(0)
        })
        .collect();
    let override_refs: Vec<&str> = overrides.iter().map(String::as_str).collect();
    let digest = header_checksum(
        &header,
        [&workflow_source, &resolved_config, &lineage],
        &override_refs,
        &names,
        &sums,
    );
    if digest != stored_digest {
        return Err(IoErrorKind::Damaged(format!(
            "the header fails its checksum (stored {stored_digest:08x}, computed {digest:08x})"
        )));
    }
    let rows = found
        .iter()
        .find(|(n, _, _)| n.starts_with(PARTICLES))
        .map_or(0, |(_, _, s)| s.rows);
    let mut particles = Vec::new();
    let mut engine = Vec::new();
    let mut row_sums = Vec::new();
    for (name, f, sum) in found {
        if name.starts_with(PARTICLES) {
            if sum.rows != rows {
                return Err(invalid(format!("dataset /{name} has a different number of rows")));
            }
            particles.push(f);
        } else {
            engine.push(f);
        }
        row_sums.push(sum);
    }
    let checkpoint = Checkpoint {
        schema_version,
        rows,
        first_row: share.share(rows as usize).start as u64,
        header,
        workflow_source,
        overrides,
        resolved_config,
        lineage,
        particles,
        engine,
    };
    Ok((checkpoint, row_sums))
}
