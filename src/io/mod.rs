//! Snapshot and checkpoint I/O. Snapshots are GADGET-layout HDF5 files (readable by h5py and yt's Gadget
//! frontend) with an XDMF sidecar for ParaView. The engine hands over plain
//! columns; this layer knows nothing of SPH. See `docs/snapshot-format.md`.

mod atomic;
pub mod checkpoint;
pub mod error;
mod h5;
pub mod snapshot;
pub mod xdmf;

#[cfg(test)]
mod tests;

pub(crate) use atomic::write_text_atomically;
pub use checkpoint::{
    read_checkpoint, read_checkpoint_share, write_checkpoint, write_shared_checkpoint, Checkpoint, CheckpointContent,
    Value,
};
pub use error::{IoError, IoErrorKind};
pub use snapshot::{
    read_snapshot, read_snapshot_config, write_shared_snapshot, write_snapshot, Column, Field, OwnedColumn, OwnedField,
    Provenance, Snapshot, SnapshotHeader,
};
pub use xdmf::xdmf_path;
