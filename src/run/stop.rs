//! Requests to stop early with a checkpoint: SIGTERM, SIGINT and SIGUSR1
//! (a second SIGINT aborts at once), a `STOP` file in the checkpoint
//! directory, and a wall-clock limit. SIGXFSZ is caught too, so that the
//! file size limit surfaces as a write error.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// Exit status after a second SIGINT (128 + SIGINT, as shells report it).
pub const ABORT_STATUS: i32 = 130;

/// The signal number received, 0 while none.
#[derive(Clone, Debug, Default)]
pub struct Interrupt(Arc<AtomicUsize>);

impl Interrupt {
    /// Installs the handlers for the process. They only set a flag that the
    /// time loop reads between steps.
    pub fn install() -> std::io::Result<Interrupt> {
        use signal_hook::consts::{SIGINT, SIGTERM, SIGUSR1};
        let received = Arc::new(AtomicUsize::new(0));
        let interrupted = Arc::new(AtomicBool::new(false));
        // Registered first, so it sees the flag as the previous SIGINT left it.
        signal_hook::flag::register_conditional_shutdown(SIGINT, ABORT_STATUS, Arc::clone(&interrupted))?;
        signal_hook::flag::register(SIGINT, interrupted)?;
        for sig in [SIGINT, SIGTERM, SIGUSR1] {
            signal_hook::flag::register_usize(sig, Arc::clone(&received), sig as usize)?;
        }
        // A file over the size limit (ulimit -f) then fails its write with
        // "File too large" rather than killing the process: the run reports
        // it like a full disk.
        signal_hook::flag::register(signal_hook::consts::SIGXFSZ, Arc::new(AtomicBool::new(false)))?;
        Ok(Interrupt(received))
    }

    fn received(&self) -> Option<&'static str> {
        match self.0.load(Ordering::Relaxed) as i32 {
            0 => None,
            signal_hook::consts::SIGTERM => Some("SIGTERM"),
            signal_hook::consts::SIGINT => Some("SIGINT"),
            signal_hook::consts::SIGUSR1 => Some("SIGUSR1"),
            _ => Some("a signal"),
        }
    }
}

/// Why a run stopped before its end.
#[derive(Clone, Debug, PartialEq)]
pub enum StopReason {
    Signal(&'static str),
    StopFile(PathBuf),
    WallTime(f64),
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::Signal(s) => write!(f, "received {s}"),
            StopReason::StopFile(p) => write!(f, "found {}", p.display()),
            StopReason::WallTime(limit) => write!(f, "the wall-clock limit of {limit} s is near"),
        }
    }
}

/// Watches for stop requests between steps.
pub struct Watch {
    interrupt: Option<Interrupt>,
    stop_file: PathBuf,
    max_walltime: Option<f64>,
    started: Instant,
    /// Longest step so far and the cost of the last checkpoint (s), which
    /// set the margin kept before the wall-clock limit.
    pub longest_step: f64,
    pub checkpoint_cost: Option<f64>,
}

impl Watch {
    pub fn new(
        interrupt: Option<Interrupt>,
        checkpoint_dir: &Path,
        max_walltime: Option<f64>,
        started: Instant,
    ) -> Self {
        Watch {
            interrupt,
            stop_file: checkpoint_dir.join("STOP"),
            max_walltime,
            started,
            longest_step: 0.0,
            checkpoint_cost: None,
        }
    }

    /// A pending stop request. `snapshot_cost` stands in for the checkpoint
    /// cost until one has been measured.
    pub fn check(&self, snapshot_cost: f64) -> Option<StopReason> {
        if let Some(s) = self.interrupt.as_ref().and_then(Interrupt::received) {
            return Some(StopReason::Signal(s));
        }
        if self.stop_file.exists() {
            return Some(StopReason::StopFile(self.stop_file.clone()));
        }
        let limit = self.max_walltime?;
        // Room for two more steps and two checkpoints (the write and its
        // verification read).
        let checkpoint = self.checkpoint_cost.unwrap_or(3.0 * snapshot_cost);
        let margin = 2.0 * self.longest_step + 2.0 * checkpoint;
        (self.started.elapsed().as_secs_f64() + margin >= limit).then_some(StopReason::WallTime(limit))
    }

    /// Removes the STOP file once it has been acted on, so that a resume
    /// does not stop at once.
    pub fn clear_stop_file(&self) {
        if let Err(e) = std::fs::remove_file(&self.stop_file) {
            tracing::warn!("cannot remove {}: {e}", self.stop_file.display());
        }
    }
}
