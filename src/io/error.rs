//! The error of every snapshot and checkpoint operation: what was attempted, on which path,
//! and why it failed.

use std::fmt;
use std::path::{Path, PathBuf};

/// What was being done when the error happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    WriteSnapshot,
    ReadSnapshot,
    WriteXdmf,
    WriteCheckpoint,
    ReadCheckpoint,
}

impl Action {
    fn describe(self) -> &'static str {
        match self {
            Action::WriteSnapshot => "write snapshot",
            Action::ReadSnapshot => "read snapshot",
            Action::WriteXdmf => "write XDMF file",
            Action::WriteCheckpoint => "write checkpoint",
            Action::ReadCheckpoint => "read checkpoint",
        }
    }
}

/// Why it failed.
#[derive(Debug)]
pub enum IoErrorKind {
    /// The operating system refused (permissions, disk full, ...).
    Os(std::io::Error),
    /// The HDF5 library reported an error.
    Hdf5(hdf5::Error),
    /// The data handed in, or found in the file, does not fit the layout.
    Invalid(String),
    /// The file's content fails its checksums or is incomplete.
    Damaged(String),
}

/// A failed snapshot or checkpoint operation. Its message names the path and the cause,
/// e.g. `cannot write snapshot runs/x/snapshot_0003.h5: No space left on device`.
#[derive(Debug)]
pub struct IoError {
    action: Action,
    path: PathBuf,
    kind: IoErrorKind,
}

impl IoError {
    pub(crate) fn new(action: Action, path: &Path, kind: IoErrorKind) -> Self {
        IoError {
            action,
            path: path.to_path_buf(),
            kind,
        }
    }

    pub fn action(&self) -> Action {
        self.action
    }

    /// The file the operation was about (the final path, never the temporary one).
    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn kind(&self) -> &IoErrorKind {
        &self.kind
    }
}

impl fmt::Display for IoErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IoErrorKind::Os(e) => f.write_str(&os_message(e)),
            IoErrorKind::Hdf5(e) => f.write_str(&hdf5_message(e)),
            IoErrorKind::Invalid(msg) | IoErrorKind::Damaged(msg) => f.write_str(msg),
        }
    }
}

impl fmt::Display for IoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "cannot {} {}: {}",
            self.action.describe(),
            self.path.display(),
            self.kind
        )
    }
}

impl std::error::Error for IoError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            IoErrorKind::Os(e) => Some(e),
            IoErrorKind::Hdf5(e) => Some(e),
            IoErrorKind::Invalid(_) | IoErrorKind::Damaged(_) => None,
        }
    }
}

impl From<std::io::Error> for IoErrorKind {
    fn from(e: std::io::Error) -> Self {
        IoErrorKind::Os(e)
    }
}

impl From<hdf5::Error> for IoErrorKind {
    fn from(e: hdf5::Error) -> Self {
        IoErrorKind::Hdf5(e)
    }
}

/// The OS message without Rust's " (os error N)" suffix.
fn os_message(e: &std::io::Error) -> String {
    let text = e.to_string();
    match text.rfind(" (os error ") {
        Some(i) if text.ends_with(')') => text[..i].to_string(),
        _ => text,
    }
}

/// HDF5 error stacks end in the C library's message (`error message = '...'`)
/// when the OS is at fault; prefer that, else the stack's description.
fn hdf5_message(e: &hdf5::Error) -> String {
    let text = e.to_string();
    const KEY: &str = "error message = '";
    if let Some(start) = text.find(KEY) {
        let rest = &text[start + KEY.len()..];
        if let Some(end) = rest.find('\'') {
            return format!("{} (HDF5: {text})", &rest[..end]);
        }
    }
    format!("HDF5: {text}")
}
