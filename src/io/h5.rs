//! Small HDF5 helpers: numeric and fixed-length string attributes.
//!
//! Strings are stored as fixed-length, NUL-padded byte strings of their exact
//! length (ASCII, or UTF-8 when needed): yt's Gadget frontend calls
//! `.decode()` on `Header/Code`, which only works on the `bytes` that h5py
//! returns for fixed-length strings. hdf5-metno only has compile-time sized
//! fixed strings, so these go through the C API.

use std::ffi::c_void;

use hdf5::types::{TypeDescriptor, VarLenAscii, VarLenUnicode};
use hdf5::{H5Type, Location};
use hdf5_sys::h5a::{H5Aread, H5Awrite};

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

/// Reads a scalar string attribute.
pub(crate) fn read_attr_str(loc: &Location, name: &str) -> hdf5::Result<String> {
    let mut values = read_attr_strings(loc, name)?;
    if values.len() != 1 {
        return Err(format!("attribute {name} holds {} strings, expected 1", values.len()).into());
    }
    Ok(values.remove(0))
}
