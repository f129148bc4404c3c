//! XDMF sidecar: a small XML file next to each snapshot that describes its
//! datasets as a Polyvertex point cloud, so ParaView (and VisIt) open it
//! directly. Data stays in the HDF5 file, referenced by its file name.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::atomic::write_text_atomically;
use super::error::{Action, IoError};
use super::snapshot::{Column, Field, SnapshotHeader, PARTICLE_GROUP};

/// `snapshot_0003.h5` → `snapshot_0003.xmf` (`.h5`/`.hdf5` replaced, any
/// other name gets `.xmf` appended).
pub fn xdmf_path(snapshot: &Path) -> PathBuf {
    match snapshot.extension().and_then(|e| e.to_str()) {
        Some("h5" | "hdf5") => snapshot.with_extension("xmf"),
        _ => {
            let mut name = snapshot.as_os_str().to_owned();
            name.push(".xmf");
            PathBuf::from(name)
        }
    }
}

fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

fn number_type(column: &Column) -> (&'static str, u32) {
    match column {
        Column::F64 { .. } => ("Float", 8),
        // XDMF 2 readers (VTK's) read "UInt" as 32 bits; IDs stay below 2^63.
        Column::U64(_) => ("Int", 8),
        Column::U32(_) => ("UInt", 4),
    }
}

fn attribute_type(width: usize) -> &'static str {
    match width {
        1 => "Scalar",
        3 => "Vector",
        6 => "Tensor6",
        9 => "Tensor",
        _ => "Matrix",
    }
}

fn data_item(out: &mut String, indent: &str, h5_name: &str, n: u64, field: &Field) {
    let (number, precision) = number_type(&field.column);
    let width = field.column.width();
    let dims = if width == 1 {
        n.to_string()
    } else {
        format!("{n} {width}")
    };
    let _ = writeln!(
        out,
        "{indent}<DataItem Dimensions=\"{dims}\" NumberType=\"{number}\" \
         Precision=\"{precision}\" Format=\"HDF\">{}:/{PARTICLE_GROUP}/{}</DataItem>",
        escape(h5_name),
        escape(field.name)
    );
}

/// The XDMF document for a snapshot stored as `h5_name` (a path relative to
/// the .xmf file). `None` without a `Coordinates` field (no geometry).
pub fn xdmf_document(h5_name: &str, header: &SnapshotHeader, fields: &[Field]) -> Option<String> {
    let coords = fields.iter().find(|f| f.name == "Coordinates")?;
    let n = header.num_part;
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n");
    out.push_str("<Xdmf Version=\"3.0\">\n  <Domain>\n");
    let _ = writeln!(
        out,
        "    <Grid Name=\"{PARTICLE_GROUP}\" GridType=\"Uniform\">\n      <Time Value=\"{:e}\"/>",
        header.time
    );
    let _ = writeln!(
        out,
        "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\" NodesPerElement=\"1\"/>"
    );
    out.push_str("      <Geometry GeometryType=\"XYZ\">\n");
    data_item(&mut out, "        ", h5_name, n, coords);
    out.push_str("      </Geometry>\n");
    for f in fields.iter().filter(|f| f.name != "Coordinates") {
        let _ = writeln!(
            out,
            "      <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">",
            escape(f.name),
            attribute_type(f.column.width())
        );
        data_item(&mut out, "        ", h5_name, n, f);
        out.push_str("      </Attribute>\n");
    }
    let _ = writeln!(
        out,
        "      <Information Name=\"Step\" Value=\"{}\"/>\n      <Information Name=\"Dimension\" Value=\"{}\"/>",
        header.step, header.dimension
    );
    out.push_str("    </Grid>\n  </Domain>\n</Xdmf>\n");
    Some(out)
}

/// Writes `xdmf_path(snapshot)` atomically, when there is geometry to show.
pub(crate) fn write_xdmf(snapshot: &Path, header: &SnapshotHeader, fields: &[Field]) -> Result<(), IoError> {
    let h5_name = snapshot
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let Some(doc) = xdmf_document(&h5_name, header, fields) else {
        return Ok(());
    };
    let path = xdmf_path(snapshot);
    write_text_atomically(&path, &doc).map_err(|kind| IoError::new(Action::WriteXdmf, &path, kind))
}
