//! The driver: from a validated workflow to snapshots. It builds the
//! initial state, picks the monomorphised engine for the workflow's
//! dimension, kernel and scheme, and runs the time loop with its output
//! schedule, progress reporting and failure diagnostics.

pub mod checkpoints;
mod engine;
use engine::Engine;
mod driver;
mod lock;
pub mod output;
mod progress;
pub mod resume;
pub mod simulation;
pub mod stop;

use crate::config::{Boundary, CheckpointCadence, Config, OutputCadence, Scheme as SchemeConfig, SsphDensity};
use crate::eos::Eos;
use crate::ic;
use crate::io::error::Action;
use crate::io::IoError;
use crate::kernel::{Kernel, KernelVisitor};
use crate::sph::density::Smoothing;
use crate::sph::geometry::{Geometry, RingKernel};
use crate::sph::{Disph, Failure, Scheme, Ssph};
use crate::tree::Space;
use crate::workflow::Workflow;
use checkpoints::LineageEntry;
use simulation::{Settings, Timings};
use std::fmt;
use std::path::PathBuf;

#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Snapshot directory; default from the workflow (on resume, the one
    /// the checkpoint recorded).
    pub output: Option<PathBuf>,
    /// Checkpoint directory; default from the workflow.
    pub checkpoint_dir: Option<PathBuf>,
    pub threads: Option<usize>,
    /// Replace snapshots and checkpoints of a different run.
    pub force: bool,
    /// Wall-clock seconds this process may run: it checkpoints and stops
    /// early enough to finish writing before then.
    pub max_walltime: Option<f64>,
    /// Signals to stop on (installed by the command line).
    pub interrupt: Option<stop::Interrupt>,
    /// The ranks that run the simulation together (one process by default).
    pub comm: crate::parallel::comm::Comm,
}

/// Where a run writes, where it starts from, and its history.
struct Plan {
    output_dir: PathBuf,
    checkpoint_dir: PathBuf,
    lineage: Vec<LineageEntry>,
    resume: Option<resume::Resumed>,
}

/// What a finished run reports.
#[derive(Clone, Debug)]
pub struct RunSummary {
    /// The simulation's name.
    pub name: String,
    pub particles: usize,
    pub steps: u64,
    pub time: f64,
    pub snapshots: u64,
    pub wall_seconds: f64,
    /// Mean neighbours inside the kernel support.
    pub mean_neighbours: f64,
    /// Peak resident memory of the process, where the OS reports it.
    pub peak_memory_bytes: Option<u64>,
    /// Bytes per particle the particle fields of each module hold at the
    /// end of the run (the hydrodynamics first; the first rank's).
    pub module_bytes: Vec<(&'static str, f64)>,
    pub energy_error: f64,
    /// `clamps.energy.injected` relative to the energy the error is measured
    /// against.
    pub energy_injected_relative: f64,
    /// `clamps.energy.absorbed`, likewise; the error counts it as energy
    /// that left the scene.
    pub energy_absorbed_relative: f64,
    /// The shortest stable time step of this process's steps.
    pub min_time_step: f64,
    /// The first rank's timings; `words_sent` summed over ranks.
    pub timings: Timings,
    /// MPI ranks the run used (1 without MPI).
    pub ranks: usize,
    pub clamps: simulation::Clamps,
    pub output_dir: PathBuf,
    pub checkpoint_dir: PathBuf,
    /// Checkpoints this process wrote.
    pub checkpoints_written: u64,
    /// Why the run stopped before its end (it left a checkpoint to resume).
    pub stopped: Option<String>,
}

impl RunSummary {
    pub fn particle_steps_per_second(&self) -> f64 {
        self.particles as f64 * self.steps as f64 / self.wall_seconds.max(1e-12)
    }
}

#[derive(Debug)]
pub enum RunError {
    /// The run cannot start for a reason other than its input (threads
    /// that cannot be started). Mistakes in the input are `Invalid`.
    Setup(String),
    /// The output directory holds another run's snapshots.
    OutputInUse(String),
    /// A numerical failure, with the particle, quantity, step and time.
    Numerical(String),
    Io(IoError),
    /// A checkpoint could not be written: the run stops rather than go on
    /// without one.
    Checkpoint(IoError),
    /// No checkpoint to continue from, or a change that a resume refuses.
    Resume(String),
    /// A mistake in the input: the workflow (with the overrides given on
    /// resume) does not validate, or describes a scene that cannot be set
    /// up (a body with no particles, a snapshot cadence below the shortest
    /// step).
    Invalid(String),
}

impl RunError {
    /// Its kind and message as text, for another rank to report
    /// (`from_text`); an I/O error comes back as a set-up error that
    /// carries its message.
    fn to_text(&self) -> String {
        let (kind, m) = match self {
            RunError::OutputInUse(m) => ('O', m.clone()),
            RunError::Numerical(m) => ('N', m.clone()),
            RunError::Resume(m) => ('R', m.clone()),
            RunError::Invalid(m) => ('I', m.clone()),
            RunError::Setup(m) => ('S', m.clone()),
            RunError::Io(e) | RunError::Checkpoint(e) => ('S', e.to_string()),
        };
        format!("{kind}{m}")
    }

    fn from_text(text: &str) -> RunError {
        let mut chars = text.chars();
        let kind = chars.next();
        let m = chars.as_str().to_string();
        match kind {
            Some('O') => RunError::OutputInUse(m),
            Some('N') => RunError::Numerical(m),
            Some('R') => RunError::Resume(m),
            Some('I') => RunError::Invalid(m),
            _ => RunError::Setup(m),
        }
    }
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Setup(m) => write!(f, "cannot set up the run: {m}"),
            RunError::OutputInUse(m) => f.write_str(m),
            RunError::Numerical(m) => write!(f, "numerical failure: {m}"),
            RunError::Io(e) => write!(f, "{e}"),
            RunError::Checkpoint(e) => write!(f, "{e}\nthe run stops here; the checkpoints written before are intact"),
            RunError::Resume(m) => write!(f, "cannot resume: {m}"),
            RunError::Invalid(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for RunError {}

impl From<IoError> for RunError {
    fn from(e: IoError) -> Self {
        RunError::Io(e)
    }
}

/// Runs a workflow from its initial conditions to its end time.
pub fn run(workflow: &Workflow, options: &RunOptions) -> Result<RunSummary, RunError> {
    let c = &workflow.config;
    let output_dir = options.output.clone().unwrap_or_else(|| PathBuf::from(c.output_dir()));
    let plan = Plan {
        output_dir,
        checkpoint_dir: options
            .checkpoint_dir
            .clone()
            .unwrap_or_else(|| PathBuf::from(c.checkpoint_dir())),
        lineage: vec![LineageEntry {
            run_id: options.comm.broadcast_text(0, &checkpoints::new_run_id()),
            resumed_from: None,
            step: 0,
            time: 0.0,
            threads: threads(options),
            code_version: env!("CARGO_PKG_VERSION").to_string(),
            git_revision: checkpoints::GIT_REVISION.to_string(),
            changes: workflow.overrides.clone(),
        }],
        resume: None,
    };
    in_pool(workflow, options, &plan)
}

/// Continues a run from the newest good checkpoint in `target` (a
/// checkpoint directory or one checkpoint file), with `sets` applied where
/// they are safe to change.
pub fn resume(target: &std::path::Path, sets: &[String], options: &RunOptions) -> Result<RunSummary, RunError> {
    let prepared = resume::prepare(target, sets, options.checkpoint_dir.as_deref(), &options.comm);
    let (workflow, resumed) = collectively(&options.comm, prepared)?;
    let checkpoint_dir = options.checkpoint_dir.clone().unwrap_or_else(|| resumed.dir.clone());
    let output_dir = match &options.output {
        Some(o) => o.clone(),
        None => PathBuf::from(
            resumed
                .checkpoint
                .str("OutputDir")
                .map_err(|e| RunError::Resume(format!("{}: {e}", resumed.path.display())))?,
        ),
    };
    let mut lineage = resumed.lineage.clone();
    lineage.push(LineageEntry {
        run_id: options.comm.broadcast_text(0, &checkpoints::new_run_id()),
        resumed_from: Some(format!(
            "{} (run {})",
            resumed.path.display(),
            resumed.checkpoint.str("RunId").unwrap_or("?")
        )),
        step: resumed.checkpoint.u64("Step").unwrap_or(0),
        time: resumed.checkpoint.f64("Time").unwrap_or(0.0),
        threads: threads(options),
        code_version: env!("CARGO_PKG_VERSION").to_string(),
        git_revision: checkpoints::GIT_REVISION.to_string(),
        changes: sets.to_vec(),
    });
    for change in sets {
        tracing::info!("on resume: --set {change}");
    }
    let plan = Plan {
        output_dir,
        checkpoint_dir,
        lineage,
        resume: Some(resumed),
    };
    in_pool(&workflow, options, &plan)
}

fn threads(options: &RunOptions) -> usize {
    options.threads.unwrap_or_else(rayon::current_num_threads)
}

fn in_pool(workflow: &Workflow, options: &RunOptions, plan: &Plan) -> Result<RunSummary, RunError> {
    let threads = options.threads.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RunError::Setup(format!("cannot start {threads} threads: {e}")))?;
    pool.install(|| dispatch(workflow, options, plan))
}

fn dispatch(workflow: &Workflow, options: &RunOptions, plan: &Plan) -> Result<RunSummary, RunError> {
    let c = &workflow.config;
    let run = ByScheme {
        workflow,
        options,
        plan,
    };
    match c.dimensions {
        1 => c.kernel.kind.visit(InDimension::<1>(run)),
        2 => c.kernel.kind.visit(InDimension::<2>(run)),
        _ => c.kernel.kind.visit(InDimension::<3>(run)),
    }
}

/// What `by_scheme` runs.
#[derive(Clone, Copy)]
struct ByScheme<'a> {
    workflow: &'a Workflow,
    options: &'a RunOptions,
    plan: &'a Plan,
}

/// `by_scheme` in `D` dimensions, for the kernel a visit names.
struct InDimension<'a, const D: usize>(ByScheme<'a>);

macro_rules! in_dimension {
    ($($d:literal),+) => {$(
        impl KernelVisitor for InDimension<'_, $d> {
            type Output = Result<RunSummary, RunError>;
            fn visit<K: Kernel<1> + Kernel<2> + Kernel<3>>(self) -> Self::Output {
                let ByScheme { workflow, options, plan } = self.0;
                by_scheme::<$d, K>(workflow, options, plan)
            }
        }
    )+};
}
in_dimension!(1, 2, 3);

fn by_scheme<const D: usize, K: Kernel<D>>(
    workflow: &Workflow,
    options: &RunOptions,
    plan: &Plan,
) -> Result<RunSummary, RunError> {
    let c = &workflow.config;
    let eos: Vec<Eos> = c.materials.iter().map(|m| m.eos.clone()).collect();
    match &c.scheme {
        SchemeConfig::Ssph { density } => driver::drive::<D, K, Ssph>(
            workflow,
            options,
            Ssph {
                continuity: *density == SsphDensity::Continuity,
            },
            plan,
        ),
        SchemeConfig::Disph { alpha, p_min } => {
            driver::drive::<D, K, Disph>(workflow, options, Disph::new(*alpha, *p_min, &eos), plan)
        }
    }
}

fn space<const D: usize>(c: &Config) -> Space<D> {
    let mut space = Space::<D>::open();
    if let (Some(lo), Some(hi)) = (&c.domain.min, &c.domain.max) {
        for a in 0..D {
            space.min[a] = lo[a];
            if c.domain.boundary[a] == Boundary::Periodic {
                space.period[a] = hi[a] - lo[a];
            }
        }
    }
    for a in 0..D {
        space.mirror[a] = c.domain.mirror_plane(a);
    }
    space
}

/// Describes a failure at particle `index` (global) for the user; on
/// several ranks the rank that holds the particle describes it to all.
fn describe<const D: usize>(sim: &dyn Engine<D>, c: &Config, f: &Failure) -> String {
    let owner = sim.owner_of(f.index);
    let s = sim.state();
    let mut text = String::new();
    if sim.comm().rank() == owner && !s.is_empty() {
        let i = f.index.saturating_sub(sim.offset()).min(s.len() - 1);
        let body = &c.bodies[s.body[i] as usize];
        let material = &c.materials[s.material[i] as usize];
        text = format!(
            "{} {} ({:e}) at particle {} (body `{}`, material `{}`, position {:?}) at step {}, time {:e} s",
            f.quantity,
            f.reason,
            f.value,
            s.id[i],
            body.name,
            material.name,
            s.pos[i],
            sim.step(),
            sim.time()
        );
    }
    sim.comm().broadcast_text(owner, &text)
}

/// One outcome on every rank for a step that only some ranks take (the
/// first rank's locks and removals): an error anywhere is an error
/// everywhere.
fn collectively<T>(comm: &crate::parallel::comm::Comm, outcome: Result<T, RunError>) -> Result<T, RunError> {
    // The lowest failing rank's error, on the ranks that did not fail.
    match comm.first_error(outcome.as_ref().err().map(RunError::to_text)) {
        None => outcome,
        Some((_, text)) => match outcome {
            Err(e) => Err(e),
            Ok(_) => Err(RunError::from_text(&text)),
        },
    }
}

/// The engine's settings for the configuration.
fn settings<const D: usize>(c: &Config) -> Settings<D> {
    Settings {
        cfl: c.run.cfl,
        smoothing: Smoothing {
            eta: c.kernel.eta(D),
            h_min: c.kernel.h_min.unwrap_or(0.0),
            h_max: c.kernel.h_max.unwrap_or(f64::INFINITY),
        },
        force_term: crate::physics::force_term(c),
        solid: crate::physics::solid_term(c),
        geometry: match c.geometry {
            crate::config::Geometry::Cartesian => Geometry::Cartesian,
            crate::config::Geometry::Axisymmetric => Geometry::Axisymmetric(RingKernel::new(c.kernel.kind)),
        },
        modules: crate::physics::modules(c),
    }
}

fn describe_initial(c: &Config, f: &Failure) -> String {
    format!(
        "{}: {} (value {:e}) at particle index {} of workflow `{}`",
        f.quantity, f.reason, f.value, f.index, c.name
    )
}

/// The shortest step a run may take: a fraction of the scene's own time
/// scale, its end time. Below it a run would step forever at t ≈ 0.
fn time_floor(c: &Config) -> f64 {
    TIME_FLOOR_FRACTION * c.run.end_time
}

const TIME_FLOOR_FRACTION: f64 = 1e-12;

/// A snapshot cadence below the time floor would land every step on an
/// output time, and the run would write one snapshot per step forever.
fn check_cadence(c: &Config) -> Result<(), RunError> {
    match c.output.cadence {
        OutputCadence::Time(every) if every < time_floor(c) || every.is_nan() => Err(RunError::Invalid(format!(
            "error: output.every = {every:e} s is shorter than the shortest step a run takes \
             ({TIME_FLOOR_FRACTION:e} × run.end_time = {:e} s); write snapshots less often\n",
            time_floor(c)
        ))),
        _ => Ok(()),
    }
}

/// Total energy, summed exactly, so the value depends on neither the
/// thread count nor the rank count.
fn energy<const D: usize>(sim: &dyn Engine<D>) -> f64 {
    let s = sim.state();
    sim.exact_sum(&|i: usize| {
        let v2: f64 = s.vel[i].iter().map(|v| v * v).sum();
        s.mass[i] * (0.5 * v2 + s.u[i] + sim.potential(i))
    })
}

/// The energy against which the run's errors are measured: |E0|, or, for a
/// scene that starts with no energy (cold matter at rest), Σ m (v²/2 + |u|)
/// at the end.
fn energy_norm<const D: usize>(e0: f64, sim: &dyn Engine<D>) -> f64 {
    if e0 != 0.0 {
        return e0.abs();
    }
    let s = sim.state();
    sim.exact_sum(&|i| s.mass[i] * (0.5 * s.vel[i].iter().map(|v| v * v).sum::<f64>() + s.u[i].abs()))
}

/// `x / norm`, 0 where there is no energy to compare with.
fn relative(x: f64, norm: f64) -> f64 {
    if norm > 0.0 {
        x / norm
    } else {
        0.0
    }
}

/// User plus system CPU time of this process, all threads.
fn cpu_seconds() -> Option<f64> {
    // SAFETY: getrusage writes into the zeroed struct it is given.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) } != 0 {
        return None;
    }
    let secs = |t: libc::timeval| t.tv_sec as f64 + 1e-6 * t.tv_usec as f64;
    Some(secs(usage.ru_utime) + secs(usage.ru_stime))
}

/// Peak resident set size (VmHWM) from /proc, on Linux.
fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

impl RunSummary {
    /// `key value` lines for scripts (`ejecta run --stats`).
    pub fn stats(&self) -> String {
        let t = &self.timings;
        let per_step = |x: f64| x / self.steps.max(1) as f64;
        let rate = self.particle_steps_per_second();
        let mut lines = vec![
            format!("particles {}", self.particles),
            format!("steps {}", self.steps),
            format!("particle_steps {}", self.particles as u64 * self.steps),
            format!("wall_seconds {:.4}", self.wall_seconds),
            format!("particle_steps_per_second {rate:.1}"),
            format!("mean_neighbours {:.2}", self.mean_neighbours),
            format!(
                "effective_interactions_per_second {:.4e}",
                rate * self.mean_neighbours * 2.0
            ),
            format!("seconds_per_step_tree {:.6}", per_step(t.tree)),
            format!("seconds_per_step_neighbours {:.6}", per_step(t.neighbours)),
            format!("seconds_per_step_density {:.6}", per_step(t.density)),
            format!("seconds_per_step_force {:.6}", per_step(t.force)),
            format!("seconds_per_step_integration {:.6}", per_step(t.integration)),
            format!("seconds_per_step_io {:.6}", per_step(t.io)),
            format!("ranks {}", self.ranks),
            format!("seconds_per_step_exchange {:.6}", per_step(t.exchange)),
            format!("seconds_per_step_layout {:.6}", per_step(t.layout)),
            format!("seconds_per_step_decomposition {:.6}", per_step(t.decomposition)),
            format!("bytes_exchanged_per_step {:.0}", per_step(8.0 * t.words_sent as f64)),
            format!("checkpoints_written {}", self.checkpoints_written),
            format!(
                "seconds_per_checkpoint {:.6}",
                t.checkpoint / self.checkpoints_written.max(1) as f64
            ),
            format!("energy_error {:.4e}", self.energy_error),
            format!("energy_clamps {}", self.clamps.energy.raised),
            format!("energy_injected {:.6e}", self.clamps.energy.injected),
            format!("energy_injected_relative {:.4e}", self.energy_injected_relative),
            format!("energy_absorbed {:.6e}", self.clamps.energy.absorbed),
            format!("energy_absorbed_relative {:.4e}", self.energy_absorbed_relative),
            format!("h_max_clamps {}", self.clamps.h_max),
            format!("retried_steps {}", self.clamps.retried_steps),
            format!("min_time_step {:.4e}", self.min_time_step),
        ];
        for (module, bytes) in &self.module_bytes {
            lines.push(format!("bytes_per_particle_{module} {bytes:.1}"));
        }
        if let Some(cpu) = cpu_seconds() {
            lines.push(format!("cpu_seconds {cpu:.3}"));
        }
        if let Some(m) = self.peak_memory_bytes {
            lines.push(format!("peak_memory_bytes {m}"));
            lines.push(format!(
                "peak_memory_bytes_per_particle {:.1}",
                m as f64 / self.particles.max(1) as f64
            ));
        }
        lines.join("\n") + "\n"
    }
}

/// Refuses to overwrite snapshots that another configuration wrote: a rerun
/// of the same workflow rewrites identical files, anything else would
/// destroy results. Every snapshot in `dir` is checked; a resume also
/// accepts those of its own run before a change of its resumable settings.
fn check_output_dir(dir: &std::path::Path, config: &Config, resumed: bool) -> Result<(), RunError> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    let mut names: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| output::snapshot_index(p).is_some())
        .collect();
    names.sort();
    for path in names {
        let theirs = crate::io::read_snapshot_config(&path)
            .ok()
            .and_then(|text| Config::from_ron(&text).ok());
        let same = theirs.is_some_and(|s| {
            if resumed {
                resume::with_resumable(config, &s) == s
            } else {
                s == *config
            }
        });
        if !same {
            return Err(RunError::OutputInUse(format!(
                "{} holds snapshots of a different run ({} was written by another workflow, or \
                 with other settings); choose another directory with --output, or pass --force to replace them",
                dir.display(),
                path.display()
            )));
        }
    }
    Ok(())
}

/// `path` made absolute against the working directory (not resolved
/// through links), for the record in checkpoints.
fn absolute(path: &std::path::Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// A fresh run may share its checkpoint directory only with checkpoints of
/// the same configuration (which continue the same trajectory); others are
/// refused, or removed with `--force`.
fn clear_foreign_checkpoints(dir: &std::path::Path, config: &Config, force: bool) -> Result<(), RunError> {
    let existing = checkpoints::list(dir);
    let Some((_, newest)) = existing.first() else {
        return Ok(());
    };
    let same = crate::io::read_checkpoint(newest)
        .ok()
        .and_then(|c| Config::from_ron(&c.resolved_config).ok())
        .is_some_and(|c| c == *config);
    if same {
        return Ok(());
    }
    if !force {
        return Err(RunError::OutputInUse(format!(
            "{} holds checkpoints of a different run; continue it with `ejecta resume {}`, \
             choose another directory with --checkpoint-dir, or pass --force to replace them",
            dir.display(),
            dir.display()
        )));
    }
    for (_, p) in &existing {
        std::fs::remove_file(p).map_err(|e| {
            RunError::Io(IoError::new(
                crate::io::error::Action::WriteCheckpoint,
                p,
                crate::io::IoErrorKind::Os(e),
            ))
        })?;
    }
    tracing::warn!(
        "--force: removed {} checkpoints of another run from {}",
        existing.len(),
        dir.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests;
