//! The one error type of the command line. Each variant carries its exit
//! code, so every command maps the same kind of failure to the same code:
//! the contract is in `--help`, the README and `tests/cli.rs`.
//!
//! The subsystems keep the errors that describe their own failures
//! ([`LoadError`], [`RunError`], [`IoError`]); they convert into this type
//! at the command's boundary, which is where the exit code is decided.

use crate::io::error::Action;
use crate::io::{IoError, IoErrorKind};
use crate::run::RunError;
use crate::workflow::LoadError;
use std::path::{Path, PathBuf};

/// Exit codes, documented in `--help` and the README.
pub mod exit {
    pub const SUCCESS: u8 = 0;
    pub const INVALID_INPUT: u8 = 1;
    pub const USAGE: u8 = 2;
    pub const FAILED: u8 = 3;
    pub const STOPPED: u8 = 4;
}

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Diagnostics of a workflow or campaign file, rendered with their
    /// `FILE:LINE:COL` locations and source lines.
    #[error("{0}")]
    Diagnostics(String),
    /// The input is wrong: workflow diagnostics (already rendered, with
    /// their locations), a bad value, a file that is not what the command
    /// needs, nothing to resume, a change a resume refuses.
    #[error("{0}")]
    Invalid(String),
    /// The command line itself is wrong (an option's value out of range).
    #[error("{0}")]
    Usage(String),
    /// A file or directory could not be read or written: its path and the
    /// operating system's (or HDF5's) cause.
    #[error("cannot {action} {}: {cause}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        cause: String,
    },
    /// A snapshot or checkpoint operation failed (it names its path).
    #[error(transparent)]
    Storage(#[from] IoError),
    /// The work itself failed: a numerical failure (with the particle,
    /// quantity, step and time), members of a campaign that failed.
    #[error("{0}")]
    Failed(String),
}

impl Error {
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Diagnostics(_) | Error::Invalid(_) => exit::INVALID_INPUT,
            Error::Usage(_) => exit::USAGE,
            // A file that reads but is not a sound snapshot or checkpoint
            // (another format, damaged, truncated) is the wrong input; the
            // operating system refusing a read or any write is a failure.
            Error::Storage(e) if is_read(e.action()) && !matches!(e.kind(), IoErrorKind::Os(_)) => exit::INVALID_INPUT,
            Error::Io { .. } | Error::Storage(_) | Error::Failed(_) => exit::FAILED,
        }
    }

    pub fn invalid(message: impl Into<String>) -> Error {
        Error::Invalid(message.into())
    }

    /// An operating-system failure on `path`; `action` is a verb phrase
    /// ("read", "write", "create directory").
    pub fn io(action: &'static str, path: &Path, cause: impl std::fmt::Display) -> Error {
        Error::Io {
            action,
            path: path.to_path_buf(),
            cause: os_message(&cause.to_string()),
        }
    }
}

fn is_read(action: Action) -> bool {
    matches!(action, Action::ReadSnapshot | Action::ReadCheckpoint)
}

/// Rust's " (os error N)" suffix says nothing a user needs.
fn os_message(text: &str) -> String {
    match text.rfind(" (os error ") {
        Some(i) if text.ends_with(')') => text[..i].to_string(),
        _ => text.to_string(),
    }
}

impl From<LoadError> for Error {
    fn from(e: LoadError) -> Self {
        match e {
            LoadError::Io { path, cause } => Error::io("read workflow", Path::new(&path), cause),
            LoadError::Invalid { report, .. } => Error::Diagnostics(report),
        }
    }
}

impl From<RunError> for Error {
    fn from(e: RunError) -> Self {
        match e {
            RunError::Invalid(report) => Error::Diagnostics(report),
            e @ (RunError::OutputInUse(_) | RunError::Resume(_)) => Error::Invalid(e.to_string()),
            RunError::Io(e) => Error::Storage(e),
            e @ (RunError::Setup(_) | RunError::Numerical(_) | RunError::Checkpoint(_)) => Error::Failed(e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_has_its_documented_code() {
        assert_eq!(Error::invalid("x").exit_code(), 1);
        assert_eq!(Error::Usage("x".into()).exit_code(), 2);
        assert_eq!(Error::io("read", Path::new("a"), "gone").exit_code(), 3);
        assert_eq!(Error::Failed("x".into()).exit_code(), 3);
        assert_eq!(Error::from(RunError::Resume("x".into())).exit_code(), 1);
        assert_eq!(Error::from(RunError::Numerical("x".into())).exit_code(), 3);
    }

    #[test]
    fn io_errors_name_the_path_and_the_cause() {
        let cause = std::io::Error::from_raw_os_error(libc::ENOSPC);
        let e = Error::io("write", Path::new("runs/x/a.csv"), cause);
        assert_eq!(e.to_string(), "cannot write runs/x/a.csv: No space left on device");
    }
}
