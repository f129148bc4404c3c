//! The checkpoint store of one run: naming, writing (verified before older
//! files are pruned), finding the newest good checkpoint, and converting
//! between the engine's state and the stored fields. See
//! `docs/checkpoint-restart.md`.

use super::engine::Engine;
use super::simulation::{Clamps, EngineState};
use super::RunError;
use crate::config::Config;
use crate::io::error::Action;
use crate::io::{self, Checkpoint, CheckpointContent, Field, IoError, IoErrorKind, Value};
use crate::parallel::comm::Comm;
use crate::physics::Ledger;
use crate::sph::arrays::{ColumnSpec, Element};
use crate::sph::particles::State;
use crate::workflow::Workflow;
use serde::{Deserialize, Serialize};
use std::fs;
use std::path::{Path, PathBuf};

/// `checkpoint_<step>.h5`, the step zero-padded so that names sort by step.
pub fn checkpoint_path(dir: &Path, step: u64) -> PathBuf {
    dir.join(format!("checkpoint_{step:08}.h5"))
}

/// The number of a file named `<prefix><digits>.h5`; `None` for anything
/// else (temporary files, files set aside).
pub fn numbered(path: &Path, prefix: &str) -> Option<u64> {
    let name = path.file_name()?.to_str()?;
    let digits = name.strip_prefix(prefix)?.strip_suffix(".h5")?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

fn step_of(path: &Path) -> Option<u64> {
    numbered(path, "checkpoint_")
}

/// The checkpoint files in `dir`, newest (highest step) first. Temporary
/// files of an interrupted write and files set aside are not listed.
pub fn list(dir: &Path) -> Vec<(u64, PathBuf)> {
    let Ok(entries) = fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut found: Vec<(u64, PathBuf)> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter_map(|p| step_of(&p).map(|s| (s, p)))
        .collect();
    found.sort_by_key(|f| std::cmp::Reverse(f.0));
    found
}

/// Counters of the driver that a continuation needs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Schedule {
    /// Index of the next time-cadence output (output k is due at k·every).
    pub next_output: u64,
    /// Snapshots written so far (the next one's number).
    pub snapshots: u64,
    /// Checkpoints written over the whole lineage.
    pub checkpoints: u64,
    /// The first stable time step (the collapse test compares against it).
    pub dt_initial: f64,
    /// Total energy at t = 0 (the energy error is relative to it).
    pub energy_initial: f64,
    /// The length of the last step taken (0 before the first).
    pub last_dt: f64,
}

/// One run in the history that led to a checkpoint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LineageEntry {
    pub run_id: String,
    /// `None` for a run from the workflow; else the checkpoint file it
    /// continued from and the run that wrote it.
    pub resumed_from: Option<String>,
    pub step: u64,
    pub time: f64,
    pub threads: usize,
    pub code_version: String,
    pub git_revision: String,
    /// Overrides given when this run started (`--set` on resume).
    pub changes: Vec<String>,
}

pub fn lineage_to_ron(lineage: &[LineageEntry]) -> Result<String, String> {
    ron::ser::to_string_pretty(lineage, ron::ser::PrettyConfig::default())
        .map_err(|e| format!("the lineage cannot be written: {e}"))
}

pub fn lineage_from_ron(text: &str) -> Result<Vec<LineageEntry>, String> {
    ron::from_str(text).map_err(|e| format!("the lineage cannot be read: {e}"))
}

/// A fresh id for a run: 16 hex digits from the system's random hasher
/// keys, the time and the process id.
pub fn new_run_id() -> String {
    use std::hash::{BuildHasher, Hasher};
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u128(
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos()),
    );
    h.write_u32(std::process::id());
    format!("{:016x}", h.finish())
}

pub const GIT_REVISION: &str = env!("EJECTA_GIT_REVISION");

/// Where a run keeps its checkpoints, and what it has written there.
pub struct Store {
    pub dir: PathBuf,
    pub keep: u32,
    /// The runs that led here, this one last.
    pub lineage: Vec<LineageEntry>,
    /// Absolute snapshot directory, recorded so that `resume` finds it.
    pub output_dir: PathBuf,
    /// Held for the whole run: one job per checkpoint directory (the
    /// first rank holds it for all).
    _lock: Option<fs::File>,
    comm: Comm,
}

impl Store {
    /// Takes the checkpoint directory for this process, creating it.
    pub fn open(
        dir: &Path,
        keep: u32,
        lineage: Vec<LineageEntry>,
        output_dir: PathBuf,
        holder: &str,
        comm: &Comm,
    ) -> Result<Store, RunError> {
        if !comm.is_root() {
            return Ok(Store {
                dir: dir.to_path_buf(),
                keep,
                lineage,
                output_dir,
                _lock: None,
                comm: comm.clone(),
            });
        }
        let lock = super::lock::take(dir, ".lock", "checkpoint directory", holder, Action::WriteCheckpoint)?;
        Ok(Store {
            dir: dir.to_path_buf(),
            keep,
            lineage,
            output_dir,
            _lock: lock,
            comm: comm.clone(),
        })
    }

    /// Writes a checkpoint of the current state, reads it back to verify
    /// every checksum, and only then removes checkpoints beyond `keep`. A
    /// failure is `RunError::Checkpoint`: the run must not go on without one.
    pub fn write<const D: usize>(
        &mut self,
        sim: &dyn Engine<D>,
        schedule: &Schedule,
        workflow: &Workflow,
    ) -> Result<PathBuf, RunError> {
        let path = checkpoint_path(&self.dir, sim.step());
        let engine = sim.engine_state();
        let s = sim.state();
        let (next_dt, _) = sim.stable_dt();
        let header = vec![
            ("Time", Value::F64(sim.time())),
            ("Step", Value::U64(sim.step())),
            ("Dt", Value::F64(schedule.last_dt)),
            ("NextDt", Value::F64(next_dt)),
            ("DtInitial", Value::F64(schedule.dt_initial)),
            ("EnergyInitial", Value::F64(schedule.energy_initial)),
            ("NextOutput", Value::U64(schedule.next_output)),
            ("SnapshotsWritten", Value::U64(schedule.snapshots)),
            ("CheckpointIndex", Value::U64(schedule.checkpoints)),
            ("MovedSinceSort", Value::F64(engine.moved_since_sort)),
            ("ClampedEnergies", Value::U64(sim.clamps().energy.raised)),
            ("LowestClampedEnergy", Value::F64(sim.clamps().energy.lowest)),
            ("InjectedEnergy", Value::F64(sim.clamps().energy.injected)),
            ("AbsorbedEnergy", Value::F64(sim.clamps().energy.absorbed)),
            ("ClampedSmoothingLengths", Value::U64(sim.clamps().h_max)),
            ("RetriedSteps", Value::U64(sim.clamps().retried_steps)),
            ("Dimension", Value::U64(D as u64)),
            ("Scheme", Value::Str(sim.scheme_name().to_string())),
            ("Kernel", Value::Str(workflow.config.kernel.kind.name().to_string())),
            ("NumPart", Value::U64(sim.total() as u64)),
            ("Simulation", Value::Str(workflow.config.name.clone())),
            (
                "RunId",
                Value::Str(self.lineage.last().map(|l| l.run_id.clone()).unwrap_or_default()),
            ),
            (
                "ResumedFrom",
                Value::Str(
                    self.lineage
                        .last()
                        .and_then(|l| l.resumed_from.clone())
                        .unwrap_or_default(),
                ),
            ),
            ("OutputDir", Value::Str(self.output_dir.display().to_string())),
            ("CodeVersion", Value::Str(env!("CARGO_PKG_VERSION").to_string())),
            ("GitRevision", Value::Str(GIT_REVISION.to_string())),
        ];
        let mut particles = s.checkpoint_fields();
        particles.push(Field::f64("SignalVelocity", &engine.v_signal, 1));
        particles.push(Field::f64("VelocityDivergence", &engine.div_v, 1));
        // Engine fields are whole on the first rank.
        let tree: &[u32] = if self.comm.is_root() { &engine.tree } else { &[] };
        let engine_fields = [Field::u32("TreeTopology", tree)];
        let resolved = workflow.config.to_ron();
        let fail = RunError::Checkpoint;
        let lineage = lineage_to_ron(&self.lineage)
            .map_err(|e| fail(IoError::new(Action::WriteCheckpoint, &path, IoErrorKind::Invalid(e))))?;
        let content = CheckpointContent {
            header: &header,
            workflow_source: &workflow.source,
            overrides: &workflow.overrides,
            resolved_config: &resolved,
            lineage: &lineage,
            materials: &workflow.config.materials,
            particles: &particles,
            engine: &engine_fields,
        };
        io::write_shared_checkpoint(&path, &content, &self.comm).map_err(fail)?;
        // Verified on disk before anything older goes (each rank reads
        // back its share).
        io::read_checkpoint_share(&path, &self.comm).map_err(fail)?;
        if self.comm.is_root() {
            self.prune(sim.step());
        }
        Ok(path)
    }

    /// Keeps the newest `keep` checkpoints up to `step`; the one just
    /// written always stays.
    fn prune(&self, step: u64) {
        let older: Vec<(u64, PathBuf)> = list(&self.dir).into_iter().filter(|(s, _)| *s <= step).collect();
        for (_, p) in older.iter().skip(self.keep.max(1) as usize) {
            if let Err(e) = fs::remove_file(p) {
                tracing::warn!("cannot remove old checkpoint {}: {e}", p.display());
            }
        }
    }
}

/// A checkpoint chosen to continue from.
pub struct Found {
    pub path: PathBuf,
    pub checkpoint: Checkpoint,
    /// Newer files that failed verification, with the reason.
    pub damaged: Vec<(PathBuf, String)>,
    /// Good checkpoints of another run in the directory, with its name:
    /// never continued, never set aside.
    pub foreign: Vec<(PathBuf, String)>,
}

/// The file in a checkpoint directory that names the run it belongs to:
/// the resolved configuration of the last run that took the directory.
const RUN_MARKER: &str = ".run";

/// Records that `dir` belongs to the run of `config` (first rank only).
pub fn mark(dir: &Path, config: &Config) -> Result<(), RunError> {
    let path = dir.join(RUN_MARKER);
    io::write_text_atomically(&path, &config.to_ron())
        .map_err(|e| RunError::Io(IoError::new(Action::WriteCheckpoint, &path, e)))
}

/// The configuration of the run `dir` belongs to, if it records one
/// (directories written before the marker existed do not).
fn owner(dir: &Path) -> Option<Config> {
    let text = fs::read_to_string(dir.join(RUN_MARKER)).ok()?;
    Config::from_ron(&text).ok()
}

/// A checkpoint of the run `owner` belongs to it whatever its resumable
/// settings (end time, cadences); anything else is another run's.
fn of_run(owner: &Config, c: &Checkpoint) -> bool {
    Config::from_ron(&c.resolved_config).is_ok_and(|own| super::resume::with_resumable(owner, &own) == own)
}

/// The newest checkpoint that verifies: `target` is a checkpoint directory
/// or one file. Damaged files are reported and skipped, and so are, in a
/// directory that records its run (`mark`), the checkpoints of any other.
/// On several ranks each rank holds its share of the checkpoint
/// (`read_checkpoint_share`).
pub fn newest_good(target: &Path, comm: &Comm) -> Result<Found, String> {
    let (candidates, run) = if target.is_dir() {
        let found = list(target);
        if found.is_empty() {
            return Err(format!("{} holds no checkpoint_<step>.h5 files", target.display()));
        }
        (found.into_iter().map(|(_, p)| p).collect(), owner(target))
    } else if target.exists() {
        (vec![target.to_path_buf()], None)
    } else {
        return Err(format!("{} does not exist", target.display()));
    };
    let mut damaged = Vec::new();
    let mut foreign = Vec::new();
    for path in candidates {
        match io::read_checkpoint_share(&path, comm) {
            Ok(checkpoint) if run.as_ref().is_some_and(|r| !of_run(r, &checkpoint)) => {
                let name = checkpoint.str("Simulation").unwrap_or("?").to_string();
                foreign.push((path, name));
            }
            Ok(checkpoint) => {
                return Ok(Found {
                    path,
                    checkpoint,
                    damaged,
                    foreign,
                })
            }
            Err(e) => damaged.push((path, e.to_string())),
        }
    }
    let mut report: Vec<String> = damaged.iter().map(|(_, e)| format!("  {e}")).collect();
    report.extend(
        foreign
            .iter()
            .map(|(p, name)| format!("  {}: a checkpoint of another run (simulation `{name}`)", p.display())),
    );
    Err(format!(
        "no good checkpoint of the run in {}:\n{}",
        target.display(),
        report.join("\n")
    ))
}

/// Renames a damaged checkpoint to `<name>.damaged` so that later runs skip
/// it without losing it.
pub fn set_aside(path: &Path, suffix: &str) -> Result<PathBuf, std::io::Error> {
    let mut name = path.as_os_str().to_owned();
    name.push(format!(".{suffix}"));
    let to = PathBuf::from(name);
    fs::rename(path, &to)?;
    Ok(to)
}

fn scalars(c: &Checkpoint, name: &str) -> Result<Vec<f64>, String> {
    Element::column(c.particle_field(name)?)
}

fn u32s(f: &io::OwnedField) -> Result<Vec<u32>, String> {
    Element::column(f)
}

/// The particle state, with the fields `columns` of the run's modules,
/// the engine state and the counters stored in `c`.
pub fn restored_state<const D: usize>(
    c: &Checkpoint,
    columns: &[ColumnSpec],
) -> Result<(State<D>, EngineState, Schedule, Clamps), String> {
    let dim = c.u64("Dimension")?;
    if dim != D as u64 {
        return Err(format!("the checkpoint is {dim}D, the workflow {D}D"));
    }
    let state = State::from_checkpoint(c, columns)?;
    let engine = EngineState {
        tree: u32s(c.engine_field("TreeTopology")?)?,
        moved_since_sort: c.f64("MovedSinceSort")?,
        v_signal: scalars(c, "SignalVelocity")?,
        div_v: if c.particle_field("VelocityDivergence").is_ok() {
            scalars(c, "VelocityDivergence")?
        } else {
            Vec::new()
        },
        first: c.first_row as usize,
        total: c.rows as usize,
    };
    let schedule = Schedule {
        next_output: c.u64("NextOutput")?,
        snapshots: c.u64("SnapshotsWritten")?,
        checkpoints: c.u64("CheckpointIndex")?,
        dt_initial: c.f64("DtInitial")?,
        energy_initial: c.f64("EnergyInitial")?,
        last_dt: c.f64("Dt")?,
    };
    let raised = c.u64("ClampedEnergies")?;
    let energy = Ledger {
        raised,
        // Files written before it was booked: unknown if any energy was raised.
        injected: if c.has("InjectedEnergy") {
            c.f64("InjectedEnergy")?
        } else if raised == 0 {
            0.0
        } else {
            f64::NAN
        },
        lowest: c.f64("LowestClampedEnergy")?,
        // Files written before it was booked come from runs without
        // absorbing layers, which absorb nothing.
        absorbed: if c.has("AbsorbedEnergy") {
            c.f64("AbsorbedEnergy")?
        } else {
            0.0
        },
    };
    let clamps = Clamps {
        energy,
        // A diagnostic counter; files written before it existed resume from 0.
        h_max: c.u64("ClampedSmoothingLengths").unwrap_or(0),
        retried_steps: c.u64("RetriedSteps").unwrap_or(0),
    };
    Ok((state, engine, schedule, clamps))
}
