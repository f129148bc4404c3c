//! Atomic file replacement: write a temporary file in the same directory,
//! fsync it, rename it over `path`, fsync the directory. A failure leaves
//! `path` as it was and removes the temporary file.

use crate::parallel::comm::Comm;
use std::ffi::OsString;
use std::fs;
use std::io::ErrorKind;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::error::IoErrorKind;

/// Temporary files made by this process so far.
static TEMPORARIES: AtomicU64 = AtomicU64::new(0);

/// `<path>.<pid>.<n>.tmp`, unique to this process and this write: two
/// processes writing the same file never share a temporary one. The name
/// ends in `.tmp`, so no listing of snapshots or checkpoints takes it.
pub(crate) fn tmp_path(path: &Path) -> PathBuf {
    let n = TEMPORARIES.fetch_add(1, Ordering::Relaxed);
    let mut name: OsString = path.as_os_str().to_owned();
    name.push(format!(".{}.{n}.tmp", std::process::id()));
    PathBuf::from(name)
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Runs `write` on the temporary path (an empty file already exists there),
/// then moves the result into place durably.
pub(crate) fn write_atomically<F>(path: &Path, write: F) -> Result<(), IoErrorKind>
where
    F: FnOnce(&Path) -> Result<(), IoErrorKind>,
{
    let dir = parent_dir(path);
    fs::create_dir_all(dir)?;
    let tmp = tmp_path(path);
    // Creating it here gives the plain OS error (permissions, read-only
    // file system) rather than an HDF5 error stack.
    fs::File::create(&tmp)?;
    let staged = write(&tmp).and_then(|()| {
        fs::File::open(&tmp)?.sync_all()?;
        fs::rename(&tmp, path)?;
        Ok(())
    });
    if let Err(e) = staged {
        let _ = fs::remove_file(&tmp);
        return Err(e);
    }
    sync_dir(dir)
}

fn sync_dir(dir: &Path) -> Result<(), IoErrorKind> {
    match fs::File::open(dir).and_then(|d| d.sync_all()) {
        Ok(()) => Ok(()),
        // Some file systems cannot fsync a directory; the rename stands.
        Err(e) if matches!(e.kind(), ErrorKind::InvalidInput | ErrorKind::Unsupported) => Ok(()),
        Err(e) => Err(e.into()),
    }
}

/// Writes a whole text file atomically.
pub(crate) fn write_text_atomically(path: &Path, text: &str) -> Result<(), IoErrorKind> {
    write_atomically(path, |tmp| Ok(fs::write(tmp, text)?))
}

/// `write_atomically` by every rank of `comm` into one shared file: the
/// first rank creates the temporary file, all write it, and the first
/// rank moves it into place once every rank has succeeded. An error on
/// any rank is every rank's error, with that rank's message.
pub(crate) fn write_shared<F>(path: &Path, comm: &Comm, write: F) -> Result<(), IoErrorKind>
where
    F: FnOnce(&Path) -> Result<(), IoErrorKind>,
{
    if !comm.is_distributed() {
        return write_atomically(path, write);
    }
    let dir = parent_dir(path);
    // One name for all ranks: the first rank's.
    let tmp = PathBuf::from(comm.broadcast_text(0, &tmp_path(path).display().to_string()));
    let root = comm.is_root();
    let created = if root {
        fs::create_dir_all(dir).and_then(|()| fs::File::create(&tmp).map(drop))
    } else {
        Ok(())
    };
    agree(comm, created.map_err(IoErrorKind::from))?;
    let written = agree(comm, write(&tmp));
    if written.is_err() {
        if root {
            let _ = fs::remove_file(&tmp);
        }
        return written;
    }
    let moved = if root {
        (|| -> Result<(), IoErrorKind> {
            fs::File::open(&tmp)?.sync_all()?;
            fs::rename(&tmp, path)?;
            sync_dir(dir)
        })()
    } else {
        Ok(())
    };
    agree(comm, moved)
}

/// Every rank's outcome made one: the error of the lowest failing rank,
/// in its words, on every rank; what succeeded otherwise.
pub(crate) fn agree<T>(comm: &Comm, outcome: Result<T, IoErrorKind>) -> Result<T, IoErrorKind> {
    match comm.first_error(outcome.as_ref().err().map(IoErrorKind::to_string)) {
        None => outcome,
        Some((first, text)) => match outcome {
            Err(e) if first == comm.rank() => Err(e),
            _ => Err(IoErrorKind::Invalid(format!("on rank {first}: {text}"))),
        },
    }
}
