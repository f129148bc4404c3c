//! Snapshot files in the GADGET HDF5 layout (`docs/snapshot-format.md`):
//! `/Header`, `/PartType0/<field>`, plus `/Units`, `/Materials` and
//! `/Workflow` for provenance. SI units throughout.

use std::collections::HashSet;
use std::path::Path;

use hdf5::types::{FloatSize, IntSize, TypeDescriptor};
use hdf5::{Group, IndexType, IterationOrder};

use crate::config::Material;

use super::atomic::{agree, write_shared};
use super::error::{Action, IoError, IoErrorKind};
use super::h5::{
    attr_array, attr_scalar, attr_str, attr_str_array, create_file, open_file, optional_attr, ordered_group,
    read_attr_str, read_attr_strings, read_rows, verify, write_column, RowsSum,
};
use super::xdmf;
use crate::parallel::comm::Comm;

/// The group holding the particle datasets (GADGET's gas particle type).
pub const PARTICLE_GROUP: &str = "PartType0";

/// Fields that GADGET readers (yt, the XDMF geometry) expect as N×3 f64.
const VECTOR_FIELDS: [&str; 2] = ["Coordinates", "Velocities"];

/// One per-particle column, row-major N×width for `F64`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Column<'a> {
    F64 { data: &'a [f64], width: usize },
    U64(&'a [u64]),
    U32(&'a [u32]),
}

impl Column<'_> {
    /// Components per particle.
    pub fn width(&self) -> usize {
        match self {
            Column::F64 { width, .. } => *width,
            Column::U64(_) | Column::U32(_) => 1,
        }
    }

    /// Number of values (particles × width).
    pub fn len(&self) -> usize {
        match self {
            Column::F64 { data, .. } => data.len(),
            Column::U64(d) => d.len(),
            Column::U32(d) => d.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub(crate) fn type_name(&self) -> &'static str {
        match self {
            Column::F64 { .. } => "f64",
            Column::U64(_) => "u64",
            Column::U32(_) => "u32",
        }
    }
}

/// A named column; the name becomes the dataset `/PartType0/<name>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Field<'a> {
    pub name: &'a str,
    pub column: Column<'a>,
    /// Its SI unit, the dataset's `Units` attribute in a snapshot; empty
    /// for a count, an index or an id.
    pub unit: &'a str,
}

/// The attribute of a snapshot dataset that names its SI unit.
pub const UNITS_ATTR: &str = "Units";

impl<'a> Field<'a> {
    pub fn f64(name: &'a str, data: &'a [f64], width: usize) -> Self {
        Field {
            name,
            column: Column::F64 { data, width },
            unit: "",
        }
    }

    pub fn u64(name: &'a str, data: &'a [u64]) -> Self {
        Field {
            name,
            column: Column::U64(data),
            unit: "",
        }
    }

    /// The same column in `unit` (SI).
    pub fn in_unit(self, unit: &'a str) -> Self {
        Field { unit, ..self }
    }

    pub fn u32(name: &'a str, data: &'a [u32]) -> Self {
        Field {
            name,
            column: Column::U32(data),
            unit: "",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct SnapshotHeader {
    /// Simulated time (s).
    pub time: f64,
    pub step: u64,
    /// 1, 2 or 3; vectors are stored with 3 components regardless.
    pub dimension: usize,
    /// Domain extent per axis (m); 0 along open axes.
    pub box_size: [f64; 3],
    /// Scheme name (`Scheme::name()`).
    pub scheme: String,
    pub num_part: u64,
    /// Energy added to the run so far by floors and clamps (J), where known
    /// (attribute `EnergyInjected`; absent from files written before it was
    /// booked).
    pub energy_injected: Option<f64>,
    /// Energy absorbing layers have taken out of the run so far (J), in
    /// runs that have them (attribute `EnergyAbsorbed`).
    pub energy_absorbed: Option<f64>,
}

/// What produced the snapshot, stored alongside the data.
#[derive(Clone, Copy, Debug)]
pub struct Provenance<'a> {
    /// The workflow file's text.
    pub workflow_source: &'a str,
    /// The resolved configuration as RON.
    pub resolved_config: &'a str,
    /// In `MaterialID` order.
    pub materials: &'a [Material],
}

#[derive(Clone, Debug, PartialEq)]
pub enum OwnedColumn {
    F64 { data: Vec<f64>, width: usize },
    U64(Vec<u64>),
    U32(Vec<u32>),
}

impl OwnedColumn {
    pub fn as_column(&self) -> Column<'_> {
        match self {
            OwnedColumn::F64 { data, width } => Column::F64 { data, width: *width },
            OwnedColumn::U64(d) => Column::U64(d),
            OwnedColumn::U32(d) => Column::U32(d),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct OwnedField {
    pub name: String,
    pub column: OwnedColumn,
    /// The dataset's `Units` attribute; empty where it has none.
    pub unit: String,
}

impl OwnedField {
    pub fn as_field(&self) -> Field<'_> {
        Field {
            name: &self.name,
            column: self.column.as_column(),
            unit: &self.unit,
        }
    }
}

/// A snapshot read back from disk; fields in the order they were written.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    pub header: SnapshotHeader,
    pub fields: Vec<OwnedField>,
    pub workflow_source: String,
    pub resolved_config: String,
    /// Indexed by `MaterialID`.
    pub material_names: Vec<String>,
}

impl Snapshot {
    pub fn field(&self, name: &str) -> Option<&OwnedField> {
        self.fields.iter().find(|f| f.name == name)
    }

    /// Data and width of an f64 field.
    pub fn f64_field(&self, name: &str) -> Option<(&[f64], usize)> {
        match &self.field(name)?.column {
            OwnedColumn::F64 { data, width } => Some((data, *width)),
            _ => None,
        }
    }

    pub fn u64_field(&self, name: &str) -> Option<&[u64]> {
        match &self.field(name)?.column {
            OwnedColumn::U64(d) => Some(d),
            _ => None,
        }
    }

    pub fn u32_field(&self, name: &str) -> Option<&[u32]> {
        match &self.field(name)?.column {
            OwnedColumn::U32(d) => Some(d),
            _ => None,
        }
    }

    /// Borrowed views of all fields, e.g. to write the snapshot again.
    pub fn borrowed_fields(&self) -> Vec<Field<'_>> {
        self.fields.iter().map(OwnedField::as_field).collect()
    }
}

/// Writes the snapshot atomically (via `<path>.tmp`, fsync, rename, fsync of
/// the directory), creating the parent directory if needed, then its XDMF
/// sidecar (`xdmf_path(path)`) when there is a `Coordinates` field. On error
/// no partial file is left at `path` and an earlier file there is intact.
pub fn write_snapshot(
    path: &Path,
    header: &SnapshotHeader,
    fields: &[Field],
    prov: &Provenance,
) -> Result<(), IoError> {
    write_shared_snapshot(path, header, fields, prov, &Comm::serial())
}

/// `write_snapshot` by every rank of `comm` together into one file: each
/// passes its own rows of every field (`header.num_part` rows in all),
/// and they are stored in rank order.
pub fn write_shared_snapshot(
    path: &Path,
    header: &SnapshotHeader,
    fields: &[Field],
    prov: &Provenance,
    comm: &Comm,
) -> Result<(), IoError> {
    let fail = |kind| IoError::new(Action::WriteSnapshot, path, kind);
    // On one process every field has `num_part` rows; on several, the
    // ranks' rows of the first field must add up to it.
    let own = match fields.first() {
        Some(f) if comm.is_distributed() => f.column.len() / f.column.width().max(1),
        _ => header.num_part as usize,
    };
    let rows = comm.sum_u64(own as u64);
    let checked = if rows == header.num_part {
        validate(header, fields, own)
    } else {
        Err(format!("the ranks hold {rows} rows for {} particles", header.num_part))
    };
    agree(comm, checked.map_err(IoErrorKind::Invalid)).map_err(fail)?;
    write_shared(path, comm, |tmp| write_hdf5(tmp, header, fields, prov, comm)).map_err(fail)?;
    if comm.is_root() {
        xdmf::write_xdmf(path, header, fields)?;
    }
    Ok(())
}

/// The header and fields, each field with `n` rows on this process.
fn validate(header: &SnapshotHeader, fields: &[Field], n: usize) -> Result<(), String> {
    if !(1..=3).contains(&header.dimension) {
        return Err(format!("dimension must be 1, 2 or 3, not {}", header.dimension));
    }
    usize::try_from(header.num_part).map_err(|_| format!("{} particles do not fit in memory", header.num_part))?;
    let mut seen = HashSet::new();
    for f in fields {
        let name = f.name;
        if name.is_empty() || name == "." || name.contains('/') || name.contains('\0') {
            return Err(format!("invalid field name {name:?} (must be non-empty, without '/')"));
        }
        if !seen.insert(name) {
            return Err(format!("field {name} is given twice"));
        }
        let width = f.column.width();
        if width == 0 {
            return Err(format!("field {name} has 0 components per particle"));
        }
        let expected = n
            .checked_mul(width)
            .ok_or_else(|| format!("field {name} is too large"))?;
        if f.column.len() != expected {
            return Err(format!(
                "field {name} has {} values, expected {expected} ({n} particles × {width})",
                f.column.len()
            ));
        }
        if VECTOR_FIELDS.contains(&name) && !matches!(f.column, Column::F64 { width: 3, .. }) {
            return Err(format!(
                "field {name} must be f64 with 3 components per particle (unused axes 0), \
                 not {} with {width}",
                f.column.type_name()
            ));
        }
    }
    Ok(())
}

fn write_hdf5(
    tmp: &Path,
    header: &SnapshotHeader,
    fields: &[Field],
    prov: &Provenance,
    comm: &Comm,
) -> Result<(), IoErrorKind> {
    let file = create_file(tmp, comm)?;
    write_header(&ordered_group(&file, "Header")?, header)?;
    write_units(&ordered_group(&file, "Units")?)?;
    write_materials(&ordered_group(&file, "Materials")?, prov.materials)?;
    let workflow = ordered_group(&file, "Workflow")?;
    attr_str(&workflow, "Source", prov.workflow_source)?;
    attr_str(&workflow, "ResolvedConfig", prov.resolved_config)?;
    drop(workflow);
    write_particles(&ordered_group(&file, PARTICLE_GROUP)?, fields, comm)?;
    // Closing reports errors of the final flush (e.g. a full disk).
    file.close()?;
    Ok(())
}

fn write_header(h: &Group, header: &SnapshotHeader) -> hdf5::Result<()> {
    let mut num_part = [0u64; 6];
    num_part[0] = header.num_part;
    let box_size = header.box_size.iter().copied().fold(0.0, f64::max);

    attr_scalar(h, "Time", header.time)?;
    attr_scalar(h, "Step", header.step)?;
    attr_scalar(h, "Dimension", header.dimension as i32)?;
    attr_array(h, "NumPart_ThisFile", &num_part)?;
    attr_array(h, "NumPart_Total", &num_part)?;
    attr_array(h, "NumPart_Total_HighWord", &[0u32; 6])?;
    attr_array(h, "MassTable", &[0.0f64; 6])?;
    attr_scalar(h, "BoxSize", box_size)?;
    attr_array(h, "BoxSize3", &header.box_size)?;
    attr_scalar(h, "NumFilesPerSnapshot", 1i32)?;
    attr_scalar(h, "Redshift", 0.0f64)?;
    attr_scalar(h, "Omega0", 0.0f64)?;
    attr_scalar(h, "OmegaLambda", 0.0f64)?;
    attr_scalar(h, "HubbleParam", 1.0f64)?;
    for flag in [
        "Flag_Sfr",
        "Flag_Cooling",
        "Flag_Feedback",
        "Flag_StellarAge",
        "Flag_Metals",
    ] {
        attr_scalar(h, flag, 0i32)?;
    }
    attr_scalar(h, "Flag_DoublePrecision", 1i32)?;
    attr_str(h, "Scheme", &header.scheme)?;
    if let Some(e) = header.energy_injected {
        attr_scalar(h, "EnergyInjected", e)?;
    }
    if let Some(e) = header.energy_absorbed {
        attr_scalar(h, "EnergyAbsorbed", e)?;
    }
    attr_str(h, "Code", "ejecta")?;
    attr_str(h, "CodeVersion", env!("CARGO_PKG_VERSION"))
}

/// GADGET-style unit attributes: the code works in SI.
pub(crate) const UNITS: [(&str, f64); 7] = [
    ("UnitLength_in_cm", 100.0),
    ("UnitMass_in_g", 1000.0),
    ("UnitVelocity_in_cm_per_s", 100.0),
    ("UnitTime_in_s", 1.0),
    ("UnitCurrent_in_cgs", 1.0),
    ("UnitTemp_in_cgs", 1.0),
    ("UnitEnergy_in_cgs", 1.0e7),
];

fn write_units(u: &Group) -> hdf5::Result<()> {
    for (name, value) in UNITS {
        attr_scalar(u, name, value)?;
    }
    attr_str(u, "System", "SI")
}

/// `/Materials/<index>` per material (index = `MaterialID`), plus the
/// `Names` attribute on `/Materials`.
pub(crate) fn write_materials(group: &Group, materials: &[Material]) -> hdf5::Result<()> {
    let names: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
    attr_str_array(group, "Names", &names)?;
    attr_scalar(group, "Count", materials.len() as u32)?;
    for (index, m) in materials.iter().enumerate() {
        let g = ordered_group(group, &index.to_string())?;
        attr_str(&g, "Name", &m.name)?;
        attr_scalar(&g, "Index", index as u32)?;
        attr_str(&g, "EOS", m.eos.kind_name())?;
        for (name, value) in m.eos.parameters() {
            attr_scalar(&g, name, value)?;
        }
        for (name, value) in m.eos.labels() {
            attr_str(&g, name, value)?;
        }
        if let Some(source) = &m.source {
            attr_str(&g, "Source", source)?;
        }
        if let Some(strength) = &m.strength {
            attr_scalar(&g, "ShearModulus", strength.shear_modulus)?;
            attr_str(&g, "Yield", strength.yield_model.name())?;
            attr_scalar(&g, "YieldStress", strength.yield_model.stress())?;
            for (name, value, _unit) in strength.yield_model.parameters() {
                attr_scalar(&g, name, value)?;
            }
        }
    }
    Ok(())
}

fn write_particles(group: &Group, fields: &[Field], comm: &Comm) -> hdf5::Result<()> {
    for f in fields {
        write_field(group, f, comm)?;
        if !f.unit.is_empty() {
            let ds = group.dataset(f.name)?;
            attr_str(&ds, UNITS_ATTR, f.unit)?;
        }
    }
    Ok(())
}

/// One field as a `rows`-row dataset (N×width for wide f64 columns), with
/// its checksum, which it returns.
pub(crate) fn write_field(group: &Group, f: &Field, comm: &Comm) -> hdf5::Result<u32> {
    match f.column {
        Column::F64 { data, width: 1 } => write_column(group, f.name, None, data, comm),
        Column::F64 { data, width } => write_column(group, f.name, Some(width), data, comm),
        Column::U64(data) => write_column(group, f.name, None, data, comm),
        Column::U32(data) => write_column(group, f.name, None, data, comm),
    }
}

/// Reads a snapshot written by `write_snapshot`. HDF5 file locking is off
/// for reads and writes: files only appear complete (atomic rename), and
/// HDF5's descriptors are inherited by child processes, whose copies would
/// otherwise keep the lock and make a later open fail with EAGAIN.
pub fn read_snapshot(path: &Path) -> Result<Snapshot, IoError> {
    read_hdf5(path).map_err(|kind| IoError::new(Action::ReadSnapshot, path, kind))
}

/// The resolved configuration a snapshot records, without reading its
/// particle data.
pub fn read_snapshot_config(path: &Path) -> Result<String, IoError> {
    let read = || -> Result<String, IoErrorKind> {
        let file = open_file(path)?;
        let workflow = file.group("Workflow")?;
        Ok(read_attr_str(&workflow, "ResolvedConfig")?)
    };
    read().map_err(|kind| IoError::new(Action::ReadSnapshot, path, kind))
}

pub(crate) fn invalid(msg: String) -> IoErrorKind {
    IoErrorKind::Invalid(msg)
}

fn read_hdf5(path: &Path) -> Result<Snapshot, IoErrorKind> {
    let file = open_file(path)?;
    if read_attr_str(&file, "Format").is_ok_and(|f| f == super::checkpoint::FORMAT) {
        return Err(invalid(
            "a checkpoint, not a snapshot (`ejecta inspect` reads both)".into(),
        ));
    }
    let h = file
        .group("Header")
        .map_err(|_| invalid("not an ejecta snapshot (no Header group)".into()))?;
    let dimension = h.attr("Dimension")?.read_scalar::<i32>()?;
    let box_size: Vec<f64> = h.attr("BoxSize3")?.read_raw()?;
    let num_part: Vec<u64> = h.attr("NumPart_ThisFile")?.read_raw()?;
    let header = SnapshotHeader {
        time: h.attr("Time")?.read_scalar()?,
        step: h.attr("Step")?.read_scalar()?,
        dimension: usize::try_from(dimension).map_err(|_| invalid(format!("Header/Dimension is {dimension}")))?,
        box_size: box_size
            .try_into()
            .map_err(|v: Vec<f64>| invalid(format!("Header/BoxSize3 has {} values", v.len())))?,
        scheme: read_attr_str(&h, "Scheme")?,
        num_part: *num_part
            .first()
            .ok_or_else(|| invalid("Header/NumPart_ThisFile is empty".into()))?,
        energy_injected: optional_attr(&h, "EnergyInjected")?,
        energy_absorbed: optional_attr(&h, "EnergyAbsorbed")?,
    };
    let one = Comm::serial();
    let (fields, sums): (Vec<OwnedField>, Vec<RowsSum>) =
        read_fields(&file.group(PARTICLE_GROUP)?, Some(header.num_part), &one)?
            .into_iter()
            .unzip();
    verify(sums.iter(), &one)?;
    let workflow = file.group("Workflow")?;
    let materials = file.group("Materials")?;
    Ok(Snapshot {
        header,
        fields,
        workflow_source: read_attr_str(&workflow, "Source")?,
        resolved_config: read_attr_str(&workflow, "ResolvedConfig")?,
        material_names: read_attr_strings(&materials, "Names")?,
    })
}

/// The datasets of `group` in creation order, this rank's share of the
/// rows of each (`Comm::share`: all of them in one process), with what
/// verifying them takes (`h5::verify`); each must have `rows` rows when
/// given.
pub(crate) fn read_fields(
    group: &Group,
    rows: Option<u64>,
    share: &Comm,
) -> Result<Vec<(OwnedField, RowsSum)>, IoErrorKind> {
    let mut names = Vec::new();
    let by_creation = group.iter_visit(IndexType::CreationOrder, IterationOrder::Increasing, |name, _| {
        names.push(name.to_owned());
        Ok(())
    });
    if by_creation.is_err() {
        // Not written by us: no creation order index.
        names = group.member_names()?;
    }
    let group_name = group.name();
    let mut fields = Vec::with_capacity(names.len());
    for name in names {
        let ds = group.dataset(&name)?;
        let shape = ds.shape();
        let desc = ds.dtype()?.to_descriptor()?;
        if let Some(rows) = rows {
            if shape.first().map(|&r| r as u64) != Some(rows) {
                return Err(invalid(format!(
                    "dataset {group_name}/{name} has shape {shape:?}, expected {rows} rows"
                )));
            }
        }
        let (column, sum) = match (&desc, shape.len()) {
            (TypeDescriptor::Float(FloatSize::U8), 1 | 2) => {
                let (data, sum) = read_rows(&ds, share)?;
                let width = shape.get(1).copied().unwrap_or(1);
                (OwnedColumn::F64 { data, width }, sum)
            }
            (TypeDescriptor::Unsigned(IntSize::U8), 1) => {
                let (data, sum) = read_rows(&ds, share)?;
                (OwnedColumn::U64(data), sum)
            }
            (TypeDescriptor::Unsigned(IntSize::U4), 1) => {
                let (data, sum) = read_rows(&ds, share)?;
                (OwnedColumn::U32(data), sum)
            }
            _ => {
                return Err(invalid(format!(
                    "dataset {group_name}/{name} has unsupported type {desc} with shape {shape:?}"
                )))
            }
        };
        // Another writer's `Units` that is not one string is not ours: no unit.
        let unit = if ds.attr_names()?.iter().any(|a| a == UNITS_ATTR) {
            read_attr_str(&ds, UNITS_ATTR).unwrap_or_default()
        } else {
            String::new()
        };
        fields.push((OwnedField { name, column, unit }, sum));
    }
    Ok(fields)
}
