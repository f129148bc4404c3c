//! The driver: from a validated workflow to snapshots. It builds the
//! initial state, picks the monomorphised engine for the workflow's
//! dimension, kernel and scheme, and runs the time loop with its output
//! schedule, progress reporting and failure diagnostics.

pub mod output;
mod progress;
pub mod simulation;

use crate::config::{Boundary, Config, OutputCadence, Scheme as SchemeConfig, SsphDensity};
use crate::eos::Eos;
use crate::ic;
use crate::io::IoError;
use crate::kernel::{CubicSpline, Kernel, KernelKind, QuinticSpline, WendlandC2, WendlandC4, WendlandC6};
use crate::sph::density::Smoothing;
use crate::sph::{Disph, Failure, Scheme, Ssph};
use crate::tree::Space;
use crate::workflow::Workflow;
use simulation::{Settings, Simulation, Timings};
use std::fmt;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Snapshot directory; default from the workflow.
    pub output: Option<PathBuf>,
    pub threads: Option<usize>,
    /// Replace snapshots of a different run in the output directory.
    pub force: bool,
}

/// What a finished run reports.
#[derive(Clone, Debug)]
pub struct RunSummary {
    pub particles: usize,
    pub steps: u64,
    pub time: f64,
    pub snapshots: u32,
    pub wall_seconds: f64,
    /// Mean neighbours inside the kernel support.
    pub mean_neighbours: f64,
    /// Peak resident memory of the process, where the OS reports it.
    pub peak_memory_bytes: Option<u64>,
    pub energy_error: f64,
    pub timings: Timings,
    pub clamps: simulation::Clamps,
    pub output_dir: PathBuf,
}

impl RunSummary {
    pub fn particle_steps_per_second(&self) -> f64 {
        self.particles as f64 * self.steps as f64 / self.wall_seconds.max(1e-12)
    }
}

#[derive(Debug)]
pub enum RunError {
    /// The initial conditions cannot be built.
    Setup(String),
    /// The output directory holds another run's snapshots.
    OutputInUse(String),
    /// A numerical failure, with the particle, quantity, step and time.
    Numerical(String),
    Io(IoError),
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Setup(m) => write!(f, "cannot set up the run: {m}"),
            RunError::OutputInUse(m) => f.write_str(m),
            RunError::Numerical(m) => write!(f, "numerical failure: {m}"),
            RunError::Io(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for RunError {}

impl From<IoError> for RunError {
    fn from(e: IoError) -> Self {
        RunError::Io(e)
    }
}

/// Runs a workflow to its end time.
pub fn run(workflow: &Workflow, options: &RunOptions) -> Result<RunSummary, RunError> {
    let threads = options.threads.unwrap_or(0);
    let dir = options
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(workflow.config.output_dir()));
    if !options.force {
        check_output_dir(&dir, &workflow.config)?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RunError::Setup(format!("cannot start {threads} threads: {e}")))?;
    pool.install(|| dispatch(workflow, options))
}

fn dispatch(workflow: &Workflow, options: &RunOptions) -> Result<RunSummary, RunError> {
    let c = &workflow.config;
    macro_rules! by_kernel {
        ($d:literal) => {
            match c.kernel.kind {
                KernelKind::CubicSpline => by_scheme::<$d, CubicSpline>(workflow, options),
                KernelKind::QuinticSpline => by_scheme::<$d, QuinticSpline>(workflow, options),
                KernelKind::WendlandC2 => by_scheme::<$d, WendlandC2>(workflow, options),
                KernelKind::WendlandC4 => by_scheme::<$d, WendlandC4>(workflow, options),
                KernelKind::WendlandC6 => by_scheme::<$d, WendlandC6>(workflow, options),
            }
        };
    }
    match c.dimensions {
        1 => by_kernel!(1),
        2 => by_kernel!(2),
        _ => by_kernel!(3),
    }
}

fn by_scheme<const D: usize, K: Kernel<D>>(workflow: &Workflow, options: &RunOptions) -> Result<RunSummary, RunError> {
    let c = &workflow.config;
    let eos: Vec<Eos> = c.materials.iter().map(|m| m.eos.clone()).collect();
    match &c.scheme {
        SchemeConfig::Ssph { density } => drive::<D, K, Ssph>(
            workflow,
            options,
            Ssph {
                continuity: *density == SsphDensity::Continuity,
            },
        ),
        SchemeConfig::Disph { alpha, p_min } => {
            drive::<D, K, Disph>(workflow, options, Disph::new(*alpha, *p_min, &eos))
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
    space
}

/// Describes a failure at particle `index` for the user.
fn describe<const D: usize, K: Kernel<D>, S: Scheme>(sim: &Simulation<D, K, S>, c: &Config, f: &Failure) -> String {
    let s = &sim.state;
    let i = f.index.min(s.len().saturating_sub(1));
    let body = &c.bodies[s.body[i] as usize];
    let material = &c.materials[s.material[i] as usize];
    format!(
        "{} {} ({}) at particle {} (body `{}`, material `{}`, position {:?}) at step {}, time {:e} s",
        f.quantity, f.reason, f.value, s.id[i], body.name, material.name, s.pos[i], sim.step, sim.time
    )
}

fn drive<const D: usize, K: Kernel<D>, S: Scheme>(
    workflow: &Workflow,
    options: &RunOptions,
    scheme: S,
) -> Result<RunSummary, RunError> {
    let c = &workflow.config;
    let wall = Instant::now();
    let state = ic::generate::<D>(c).map_err(RunError::Setup)?;
    let space = space::<D>(c);
    let eos: Vec<Eos> = c.materials.iter().map(|m| m.eos.clone()).collect();
    let settings = Settings {
        cfl: c.run.cfl,
        smoothing: Smoothing {
            eta: c.kernel.eta(D),
            h_min: c.kernel.h_min.unwrap_or(0.0),
            h_max: c.kernel.h_max.unwrap_or(f64::INFINITY),
        },
        viscosity: (&c.viscosity).into(),
        gravity: c.gravity.as_ref().map(|g| std::array::from_fn(|a| g[a])),
    };
    let n = state.len();
    tracing::info!(
        "{}: {} particles, {}D, {} with {}",
        c.name,
        n,
        D,
        S::NAME,
        c.kernel.kind.name()
    );
    check_support_fits(c, &state.h, K::GAMMA)?;
    let mut sim = Simulation::<D, K, S>::new(state, space, scheme, eos, settings)
        .map_err(|f| RunError::Numerical(format!("in the initial state: {}", describe_initial(c, &f))))?;
    let dir = options.output.clone().unwrap_or_else(|| PathBuf::from(c.output_dir()));
    let energy0 = energy(&sim);

    let mut snapshots = 0u32;
    let write = |sim: &mut Simulation<D, K, S>, index: u32| -> Result<(), RunError> {
        let t = Instant::now();
        output::write(sim, workflow, &output::snapshot_path(&dir, index))?;
        sim.timings.io += t.elapsed().as_secs_f64();
        Ok(())
    };
    write(&mut sim, snapshots)?;
    snapshots += 1;
    let end = c.run.end_time;
    let mut next_output = 1u64;
    let (dt0, _) = sim.stable_dt();
    let mut progress = progress::Progress::new(end);
    loop {
        if sim.time >= end || c.run.max_steps.is_some_and(|m| sim.step >= m) {
            break;
        }
        let (mut dt, limiter) = sim.stable_dt();
        let collapse = dt < c.run.dt_min.unwrap_or(0.0) || dt < 1e-6 * dt0 || !dt.is_finite() && dt0.is_finite();
        if collapse {
            let f = Failure {
                index: limiter,
                quantity: "time step",
                value: dt,
                reason: "collapsed",
            };
            return Err(RunError::Numerical(describe(&sim, c, &f)));
        }
        // Land exactly on output times and the end time.
        let mut target = end;
        if let OutputCadence::Time(every) = c.output.cadence {
            target = target.min(next_output as f64 * every);
        }
        let mut landing = false;
        if sim.time + dt >= target {
            dt = target - sim.time;
            landing = true;
        }
        sim.advance(dt)
            .map_err(|f| RunError::Numerical(describe(&sim, c, &f)))?;
        if landing {
            sim.time = target;
        }
        let due = match c.output.cadence {
            OutputCadence::Time(every) => sim.time >= next_output as f64 * every,
            OutputCadence::Steps(k) => sim.step % k == 0,
        };
        if due && sim.time < end {
            write(&mut sim, snapshots)?;
            snapshots += 1;
            next_output += 1;
        }
        progress.update(sim.step, sim.time, dt);
    }
    write(&mut sim, snapshots)?;
    snapshots += 1;
    progress.finish();
    let energy1 = energy(&sim);
    let summary = RunSummary {
        particles: n,
        steps: sim.step,
        time: sim.time,
        snapshots,
        wall_seconds: wall.elapsed().as_secs_f64(),
        mean_neighbours: sim.mean_gather_neighbours(),
        peak_memory_bytes: peak_memory(),
        energy_error: (energy1 - energy0) / energy0.abs().max(f64::MIN_POSITIVE),
        timings: sim.timings,
        clamps: sim.clamps,
        output_dir: dir,
    };
    if summary.clamps.energy > 0 {
        tracing::warn!(
            "raised {} negative internal energies of condensed matter to 0 (lowest {:e} J/kg)",
            summary.clamps.energy,
            summary.clamps.lowest_energy
        );
    }
    tracing::info!(
        "finished: {} steps to t = {:e} s, {} snapshots, {:.2} s wall, {:.3e} particle-steps/s, energy error {:.2e}",
        summary.steps,
        summary.time,
        summary.snapshots,
        summary.wall_seconds,
        summary.particle_steps_per_second(),
        summary.energy_error
    );
    Ok(summary)
}

fn describe_initial(c: &Config, f: &Failure) -> String {
    format!(
        "{} {} ({}) at particle index {} of workflow `{}`",
        f.quantity, f.reason, f.value, f.index, c.name
    )
}

/// Kernel supports must stay below half a periodic box (minimum image).
fn check_support_fits(c: &Config, h: &[f64], gamma: f64) -> Result<(), RunError> {
    let (Some(lo), Some(hi)) = (&c.domain.min, &c.domain.max) else {
        return Ok(());
    };
    let hmax = h.iter().copied().fold(0.0, f64::max) * gamma;
    for (a, b) in c.domain.boundary.iter().enumerate() {
        if *b == Boundary::Periodic && 2.0 * hmax >= hi[a] - lo[a] {
            return Err(RunError::Setup(format!("the kernel support ({hmax:e} m) exceeds half the periodic box along axis {a} ({:e} m); use more particles or a smaller eta", hi[a] - lo[a])));
        }
    }
    Ok(())
}

/// Total energy, summed in id-independent fixed chunks so the value does
/// not depend on the thread count.
fn energy<const D: usize, K: Kernel<D>, S: Scheme>(sim: &Simulation<D, K, S>) -> f64 {
    let s = &sim.state;
    let g = sim.settings.gravity;
    let per = |i: usize| {
        let v2: f64 = s.vel[i].iter().map(|v| v * v).sum();
        let pot = g.map_or(0.0, |g| -(0..D).map(|a| g[a] * s.pos[i][a]).sum::<f64>());
        s.mass[i] * (0.5 * v2 + s.u[i] + pot)
    };
    crate::parallel::deterministic_sum(s.len(), per)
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
            format!("energy_error {:.4e}", self.energy_error),
            format!("energy_clamps {}", self.clamps.energy),
        ];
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
/// destroy results.
fn check_output_dir(dir: &std::path::Path, config: &Config) -> Result<(), RunError> {
    let first = output::snapshot_path(dir, 0);
    if !first.exists() {
        return Ok(());
    }
    let same = crate::io::read_snapshot(&first)
        .ok()
        .and_then(|s| Config::from_ron(&s.resolved_config).ok())
        .is_some_and(|c| c == *config);
    if same {
        return Ok(());
    }
    Err(RunError::OutputInUse(format!(
        "{} holds snapshots of a different run (another workflow, or other settings); \
         choose another directory with --output, or pass --force to replace them",
        dir.display()
    )))
}
