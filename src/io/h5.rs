//! Small HDF5 helpers shared by snapshots and checkpoints: file creation
//! without timestamps, ordered groups, checksummed datasets, numeric and
//! fixed-length string attributes.
//!
//! Strings are stored as fixed-length, NUL-padded byte strings of their exact
//! length (ASCII, or UTF-8 when needed): yt's Gadget frontend calls
//! `.decode()` on `Header/Code`, which only works on the `bytes` that h5py
//! returns for fixed-length strings. hdf5-metno only has compile-time sized
//! fixed strings, so these go through the C API.

use crate::parallel::comm::Comm;
use std::ffi::c_void;
use std::path::Path;

use hdf5::plist::file_access::FileCloseDegree;
use hdf5::plist::group_create::{AttrCreationOrder, LinkCreationOrder};
use hdf5::types::{TypeDescriptor, VarLenAscii, VarLenUnicode};
use hdf5::{Dataset, File, Group, H5Type, Location};
use hdf5_sys::h5a::{H5Aread, H5Awrite};

use super::error::IoErrorKind;

/// The attribute holding a dataset's CRC-32 (IEEE) over its values as
/// little-endian bytes.
pub(crate) const CHECKSUM_ATTR: &str = "CRC32";

/// A new file. The 1.8 format (HDF5 >= 1.8 reads it) allows attributes over
/// 64 KiB, which the workflow text may need; no object records a
/// modification time, so the same content always gives the same bytes;
/// strong close: nothing stays open.
/// On several ranks the file is one, opened by all of them together
/// (MPI-IO), each writing its own rows.
pub(crate) fn create_file(path: &Path, comm: &Comm) -> hdf5::Result<File> {
    #[cfg(not(feature = "mpio"))]
    let _ = comm;
    File::with_options()
        .with_fapl(|p| {
            #[cfg(feature = "mpio")]
            if let Some(world) = comm.raw() {
                use mpi::raw::AsRaw;
                p.mpio(world.as_raw(), None);
            }
            p.fclose_degree(FileCloseDegree::Strong)
                .libver_v18()
                .file_locking(false)
        })
        .with_fcpl(|p| p.obj_track_times(false))
        .create(path)
}

/// Opens a file for reading; a missing or unreadable file gets the plain
/// OS message rather than an HDF5 error stack. Only a regular file (or a
/// link to one) is opened: a FIFO would block the open forever, and a
/// directory or device is no data file. The first open does not block.
pub(crate) fn open_file(path: &Path) -> Result<File, IoErrorKind> {
    use std::os::unix::fs::OpenOptionsExt;
    let probe = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)?;
    let kind = probe.metadata()?.file_type();
    if !kind.is_file() {
        return Err(IoErrorKind::Invalid(format!(
            "not a regular file (a {})",
            file_kind(kind)
        )));
    }
    if !has_hdf5_signature(probe)? {
        return Err(IoErrorKind::Invalid("not an HDF5 file (no HDF5 signature)".into()));
    }
    Ok(File::with_options().with_fapl(|p| p.file_locking(false)).open(path)?)
}

/// Whether the file carries the HDF5 signature where the format allows it
/// (byte 0, 512, 1024, 2048, ...). A file too short to hold one counts as
/// HDF5, so that a truncated file reads as damaged rather than foreign.
fn has_hdf5_signature(mut file: std::fs::File) -> Result<bool, IoErrorKind> {
    use std::io::{Read, Seek, SeekFrom};
    const SIGNATURE: [u8; 8] = *b"\x89HDF\r\n\x1a\n";
    let len = file.metadata()?.len();
    if len < SIGNATURE.len() as u64 {
        return Ok(true);
    }
    let mut at = 0u64;
    while at + SIGNATURE.len() as u64 <= len {
        let mut head = [0u8; 8];
        file.seek(SeekFrom::Start(at))?;
        file.read_exact(&mut head)?;
        if head == SIGNATURE {
            return Ok(true);
        }
        at = if at == 0 { 512 } else { 2 * at };
    }
    Ok(false)
}

fn file_kind(kind: std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if kind.is_dir() {
        "directory"
    } else if kind.is_fifo() {
        "FIFO"
    } else if kind.is_socket() {
        "socket"
    } else if kind.is_block_device() || kind.is_char_device() {
        "device"
    } else {
        "special file"
    }
}

/// A group that keeps its links and attributes in creation order, so
/// datasets and materials read back (and list in h5py/h5dump) in write
/// order, and records no modification time.
pub(crate) fn ordered_group(parent: &Group, name: &str) -> hdf5::Result<Group> {
    parent
        .create_group_builder()
        .with_gcpl(|p| {
            p.link_creation_order(LinkCreationOrder::Indexed)
                .attr_creation_order(AttrCreationOrder::Indexed)
                .obj_track_times(false)
        })
        .create(name)
}

/// Dataset element types, checksummed over their little-endian bytes.
pub(crate) trait Element: H5Type + Copy {
    const SIZE: usize;
    fn put_le(self, out: &mut [u8]);
}

macro_rules! element {
    ($($t:ty),*) => {$(
        impl Element for $t {
            const SIZE: usize = std::mem::size_of::<$t>();
            fn put_le(self, out: &mut [u8]) {
                out.copy_from_slice(&self.to_le_bytes());
            }
        }
    )*};
}
element!(f64, u64, u32);

/// CRC-32 of the values' little-endian bytes (independent of the host).
pub(crate) fn checksum<T: Element>(data: &[T]) -> u32 {
    const BUF: usize = 8192;
    let mut hasher = crc32fast::Hasher::new();
    let mut buf = [0u8; BUF];
    for chunk in data.chunks(BUF / T::SIZE) {
        for (b, v) in buf.chunks_exact_mut(T::SIZE).zip(chunk) {
            v.put_le(b);
        }
        hasher.update(&buf[..chunk.len() * T::SIZE]);
    }
    hasher.finalize()
}

/// The CRC-32 of every rank's `data` one after the other, from each
/// rank's own CRC (CRC-32 combines over concatenation).
fn shared_checksum<T: Element>(data: &[T], comm: &Comm) -> u32 {
    let own = checksum(data);
    if !comm.is_distributed() {
        return own;
    }
    let parts = comm.all_gather_u64(&[u64::from(own), (data.len() * T::SIZE) as u64]);
    combined(parts.chunks_exact(2).map(|p| (p[0] as u32, p[1])))
}

/// The CRC-32 of consecutive pieces from their (CRC-32, byte count).
fn combined(pieces: impl Iterator<Item = (u32, u64)>) -> u32 {
    let mut whole = crc32fast::Hasher::new();
    for (crc, bytes) in pieces {
        whole.combine(&crc32fast::Hasher::new_with_initial_len(crc, bytes));
    }
    whole.finalize()
}

/// Writes one dataset, `width` values per row (`None`: a 1-D dataset),
/// with its checksum attribute, and returns the checksum. On several
/// ranks each passes its own rows; they go one after the other in rank
/// order.
pub(crate) fn write_column<T: Element>(
    group: &Group,
    name: &str,
    width: Option<usize>,
    data: &[T],
    comm: &Comm,
) -> hdf5::Result<u32> {
    let w = width.unwrap_or(1);
    let own = data.len() / w;
    let counts = comm.all_gather_u64(&[own as u64]);
    let first = counts[..comm.rank()].iter().sum::<u64>() as usize;
    let rows = counts.iter().sum::<u64>() as usize;
    let shape = match width {
        None => vec![rows],
        Some(w) => vec![rows, w],
    };
    let ds = group
        .new_dataset::<T>()
        .shape(shape)
        .obj_track_times(false)
        .create(name)?;
    if !comm.is_distributed() {
        if !data.is_empty() {
            ds.write_raw(data)?;
        }
    } else if own > 0 {
        let rows = first..first + own;
        match width {
            None => ds.write_slice(ndarray::ArrayView1::from(data), rows)?,
            Some(w) => {
                let view = ndarray::ArrayView2::from_shape((own, w), data).map_err(|e| e.to_string())?;
                ds.write_slice(view, (rows, ..))?
            }
        }
    }
    let sum = shared_checksum(data, comm);
    attr_scalar(&ds, CHECKSUM_ATTR, sum)?;
    Ok(sum)
}

/// What a rank read of one dataset, for verifying it against its stored
/// checksum: the dataset's path and rows, the CRC-32 and byte count of the
/// rows read, and the stored checksum (files from other writers may have
/// none).
pub(crate) struct RowsSum {
    pub dataset: String,
    pub rows: u64,
    crc: u32,
    bytes: u64,
    pub stored: Option<u32>,
}

/// This rank's share of the rows of a dataset (`Comm::share`; all of them
/// in one process), with what verifying them takes (`verify`).
pub(crate) fn read_rows<T: Element>(ds: &Dataset, share: &Comm) -> Result<(Vec<T>, RowsSum), IoErrorKind> {
    let shape = ds.shape();
    let n = shape.first().copied().unwrap_or(0);
    let rows = share.share(n);
    let data: Vec<T> = if rows.len() == n {
        ds.read_raw()?
    } else if rows.is_empty() {
        Vec::new()
    } else if shape.len() == 1 {
        ds.read_slice_1d::<T, _>(rows)?.into_raw_vec_and_offset().0
    } else {
        ds.read_slice_2d::<T, _>((rows, ..))?.into_raw_vec_and_offset().0
    };
    let stored = match ds.attr(CHECKSUM_ATTR) {
        Ok(a) => Some(a.read_scalar::<u32>()?),
        Err(_) => None,
    };
    let sum = RowsSum {
        dataset: ds.name(),
        rows: n as u64,
        crc: checksum(&data),
        bytes: (data.len() * T::SIZE) as u64,
        stored,
    };
    Ok((data, sum))
}

/// Checks every dataset against its stored checksum from the pieces the
/// ranks read (`read_rows` with the same `comm`), one gather for all of
/// them; every rank gets the same answer.
pub(crate) fn verify<'a>(sums: impl Iterator<Item = &'a RowsSum>, comm: &Comm) -> Result<(), IoErrorKind> {
    let sums: Vec<&RowsSum> = sums.collect();
    if sums.is_empty() {
        return Ok(());
    }
    let own: Vec<u64> = sums.iter().flat_map(|s| [u64::from(s.crc), s.bytes]).collect();
    let all = comm.all_gather_u64(&own);
    for (k, s) in sums.iter().enumerate() {
        let Some(stored) = s.stored else { continue };
        let pieces = all.chunks_exact(own.len()).map(|r| (r[2 * k] as u32, r[2 * k + 1]));
        let computed = combined(pieces);
        if computed != stored {
            return Err(IoErrorKind::Damaged(format!(
                "dataset {} fails its checksum (stored {stored:08x}, computed {computed:08x})",
                s.dataset
            )));
        }
    }
    Ok(())
}

pub(crate) fn attr_scalar<T: H5Type>(loc: &Location, name: &str, value: T) -> hdf5::Result<()> {
    loc.new_attr::<T>().create(name)?.write_scalar(&value)
}

pub(crate) fn attr_array<T: H5Type>(loc: &Location, name: &str, values: &[T]) -> hdf5::Result<()> {
    loc.new_attr::<T>()
        .shape([values.len()])
        .create(name)?
        .write_raw(values)
}

fn string_type(size: usize, ascii: bool) -> TypeDescriptor {
    // HDF5 has no zero-size strings; one NUL byte reads back as "".
    let size = size.max(1);
    if ascii {
        TypeDescriptor::FixedAscii(size)
    } else {
        TypeDescriptor::FixedUnicode(size)
    }
}

fn check_no_nul(name: &str, s: &str) -> hdf5::Result<()> {
    if s.contains('\0') {
        return Err(format!("string attribute {name} contains a NUL byte").into());
    }
    Ok(())
}

fn write_raw_bytes(attr: &hdf5::Attribute, bytes: &[u8]) -> hdf5::Result<()> {
    let dtype = attr.dtype()?;
    hdf5::sync::sync(|| {
        // SAFETY: `bytes` holds exactly (elements × type size) bytes of the
        // attribute's own fixed-length string type.
        let rc = unsafe { H5Awrite(attr.id(), dtype.id(), bytes.as_ptr().cast::<c_void>()) };
        hdf5::h5check(rc).map(|_| ())
    })
}

/// A scalar fixed-length string attribute.
pub(crate) fn attr_str(loc: &Location, name: &str, value: &str) -> hdf5::Result<()> {
    check_no_nul(name, value)?;
    let desc = string_type(value.len(), value.is_ascii());
    let attr = loc.new_attr_builder().empty_as(&desc).create(name)?;
    let mut bytes = value.as_bytes().to_vec();
    bytes.resize(desc.size(), 0);
    write_raw_bytes(&attr, &bytes)
}

/// A 1D array attribute of fixed-length strings, all padded to the longest.
pub(crate) fn attr_str_array(loc: &Location, name: &str, values: &[&str]) -> hdf5::Result<()> {
    for v in values {
        check_no_nul(name, v)?;
    }
    let longest = values.iter().map(|v| v.len()).max().unwrap_or(0);
    let desc = string_type(longest, values.iter().all(|v| v.is_ascii()));
    let attr = loc
        .new_attr_builder()
        .empty_as(&desc)
        .shape([values.len()])
        .create(name)?;
    if values.is_empty() {
        return Ok(());
    }
    let size = desc.size();
    let mut bytes = vec![0u8; size * values.len()];
    for (chunk, v) in bytes.chunks_exact_mut(size).zip(values) {
        chunk[..v.len()].copy_from_slice(v.as_bytes());
    }
    write_raw_bytes(&attr, &bytes)
}

/// Reads a string attribute (scalar or 1D; fixed-length or variable-length).
pub(crate) fn read_attr_strings(loc: &Location, name: &str) -> hdf5::Result<Vec<String>> {
    let attr = loc.attr(name)?;
    let dtype = attr.dtype()?;
    match dtype.to_descriptor()? {
        TypeDescriptor::FixedAscii(size) | TypeDescriptor::FixedUnicode(size) => {
            let count = attr.size();
            let mut bytes = vec![0u8; size * count];
            if count > 0 {
                hdf5::sync::sync(|| {
                    // SAFETY: the buffer holds `count` elements of the attribute's type.
                    let rc = unsafe { H5Aread(attr.id(), dtype.id(), bytes.as_mut_ptr().cast::<c_void>()) };
                    hdf5::h5check(rc).map(|_| ())
                })?;
            }
            bytes
                .chunks_exact(size)
                .map(|chunk| {
                    let end = chunk.iter().position(|&b| b == 0).unwrap_or(chunk.len());
                    String::from_utf8(chunk[..end].to_vec())
                        .map_err(|_| hdf5::Error::from(format!("attribute {name} is not valid UTF-8")))
                })
                .collect()
        }
        TypeDescriptor::VarLenAscii => Ok(attr
            .read_raw::<VarLenAscii>()?
            .iter()
            .map(|s| s.as_str().to_string())
            .collect()),
        TypeDescriptor::VarLenUnicode => Ok(attr
            .read_raw::<VarLenUnicode>()?
            .iter()
            .map(|s| s.as_str().to_string())
            .collect()),
        other => Err(format!("attribute {name} is not a string (found {other})").into()),
    }
}

/// Reads a scalar f64 attribute that files written before it existed lack.
pub(crate) fn optional_attr(loc: &Location, name: &str) -> hdf5::Result<Option<f64>> {
    if loc.attr_names()?.iter().any(|n| n == name) {
        Ok(Some(loc.attr(name)?.read_scalar()?))
    } else {
        Ok(None)
    }
}

/// Reads a scalar string attribute.
pub(crate) fn read_attr_str(loc: &Location, name: &str) -> hdf5::Result<String> {
    let mut values = read_attr_strings(loc, name)?;
    if values.len() != 1 {
        return Err(format!("attribute {name} holds {} strings, expected 1", values.len()).into());
    }
    Ok(values.remove(0))
}
