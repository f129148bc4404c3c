//! The run loop, as its phases: open (lock the directories, then start or
//! restore), step, the output cadence, the stop and checkpoint cadences,
//! and finish (the last snapshot and checkpoint, and the summary).

use super::checkpoints::{self, Schedule};
use super::engine::Engine;
use super::simulation::{Settings, Simulation, Timings};
use super::*;
use crate::parallel::comm::Comm;
use crate::sph::Failure;
use std::time::Instant;

/// Runs `workflow` with `scheme` to its end, or until a stop. Only the
/// engine is built for the kernel and scheme; the run loop is the
/// dimension's (`engine`).
pub(super) fn drive<const D: usize, K: Kernel<D>, S: Scheme>(
    workflow: &Workflow,
    options: &RunOptions,
    scheme: S,
    plan: &Plan,
) -> Result<RunSummary, RunError> {
    let build = |parts: Parts<D>| build::<D, K, S>(parts, scheme.clone());
    run::<D>(workflow, options, plan, &build)
}

/// What an engine is built from, besides its kernel and scheme.
struct Parts<'a, const D: usize> {
    config: &'a Config,
    comm: &'a Comm,
    resume: Option<&'a resume::Resumed>,
    space: Space<D>,
    eos: Vec<Eos>,
    settings: Settings<D>,
}

type Built<const D: usize> = Result<(Box<dyn Engine<D>>, Schedule), RunError>;

/// Starts or restores the engine of kernel `K` and scheme `S`.
fn build<const D: usize, K: Kernel<D>, S: Scheme>(p: Parts<D>, scheme: S) -> Built<D> {
    Ok(match p.resume {
        None => (
            Box::new(start::<D, K, S>(p.config, p.comm, p.space, scheme, p.eos, p.settings)?),
            Schedule::default(),
        ),
        Some(r) => {
            let (sim, schedule) = restore::<D, K, S>(r, p.config, p.space, scheme, p.eos, p.settings, p.comm)?;
            (Box::new(sim), schedule)
        }
    })
}

/// The run loop over an engine that `build` makes.
fn run<const D: usize>(
    workflow: &Workflow,
    options: &RunOptions,
    plan: &Plan,
    build: &dyn Fn(Parts<D>) -> Built<D>,
) -> Result<RunSummary, RunError> {
    let mut run = Run::<D>::open(workflow, options, plan, build)?;
    while !run.complete() {
        run.step()?;
        if run.complete() || run.stop_or_checkpoint()? {
            break;
        }
    }
    run.finish()
}

/// A run in progress: the engine, its schedule, and the run's own
/// bookkeeping of time, stops and files written.
struct Run<'a, const D: usize> {
    workflow: &'a Workflow,
    comm: &'a Comm,
    plan: &'a Plan,
    sim: Box<dyn Engine<D>>,
    schedule: Schedule,
    store: checkpoints::Store,
    /// Held for as long as the run goes on.
    _output_lock: Option<std::fs::File>,
    watch: stop::Watch,
    progress: progress::Progress,
    wall: Instant,
    last_checkpoint: Instant,
    /// Wall seconds of the last snapshot, to leave room for one at a stop.
    snapshot_cost: f64,
    checkpoints_written: u64,
    min_time_step: f64,
    stopped: Option<stop::StopReason>,
    /// Resumed from a checkpoint of a run that had already reached its end.
    already_complete: bool,
}

impl<'a, const D: usize> Run<'a, D> {
    /// Takes the directories, then starts (writing snapshot 0) or restores.
    fn open(
        workflow: &'a Workflow,
        options: &'a RunOptions,
        plan: &'a Plan,
        build: &dyn Fn(Parts<D>) -> Built<D>,
    ) -> Result<Self, RunError> {
        let c = &workflow.config;
        let wall = Instant::now();
        let comm = &options.comm;
        let (output_lock, store) = take_directories(workflow, options, plan)?;
        let (sim, schedule) = build(Parts {
            config: c,
            comm,
            resume: plan.resume.as_ref(),
            space: space::<D>(c),
            eos: c.materials.iter().map(|m| m.eos.clone()).collect(),
            settings: settings::<D>(c),
        })?;
        let watch = stop::Watch::new(
            options.interrupt.clone(),
            &plan.checkpoint_dir,
            options.max_walltime,
            wall,
        );
        let mut run = Run {
            workflow,
            comm,
            plan,
            sim,
            schedule,
            store,
            _output_lock: output_lock,
            watch,
            progress: progress::Progress::new(c.run.end_time),
            wall,
            last_checkpoint: Instant::now(),
            snapshot_cost: 0.0,
            checkpoints_written: 0,
            min_time_step: f64::INFINITY,
            stopped: None,
            already_complete: false,
        };
        if plan.resume.is_none() {
            run.write_snapshot(0)?;
            run.schedule = Schedule {
                next_output: 1,
                snapshots: 1,
                checkpoints: 0,
                dt_initial: run.sim.stable_dt().0,
                energy_initial: energy(&*run.sim),
                last_dt: 0.0,
            };
            // The wall-clock cadence counts from the first snapshot on.
            run.last_checkpoint = Instant::now();
        }
        run.already_complete = plan.resume.is_some() && run.complete();
        if run.already_complete && comm.is_root() {
            tracing::info!(
                "the run is already complete at step {}, t = {:e} s; nothing to do",
                run.sim.step(),
                run.sim.time()
            );
        }
        Ok(run)
    }

    fn config(&self) -> &'a Config {
        &self.workflow.config
    }

    /// At the end time, or at `run.max_steps`.
    fn complete(&self) -> bool {
        let run = &self.config().run;
        self.sim.time() >= run.end_time || run.max_steps.is_some_and(|m| self.sim.step() >= m)
    }

    /// One step of the engine, then the output cadence and the progress.
    fn step(&mut self) -> Result<(), RunError> {
        let step_start = Instant::now();
        let (dt, landing) = self.time_step()?;
        let c = self.config();
        self.sim
            .advance(dt)
            .map_err(|f| RunError::Numerical(describe(&*self.sim, c, &f)))?;
        if let Some(target) = landing {
            self.sim.set_time(target);
        }
        self.schedule.last_dt = dt;
        self.output_cadence()?;
        if self.comm.is_root() {
            self.progress.update(self.sim.step(), self.sim.time(), dt);
        }
        self.watch.longest_step = self.watch.longest_step.max(step_start.elapsed().as_secs_f64());
        Ok(())
    }

    /// The step to take, shortened to land exactly on the next output time
    /// or the end time (then also that time); a collapsed step is a failure.
    fn time_step(&mut self) -> Result<(f64, Option<f64>), RunError> {
        let c = self.config();
        let (dt, limiter) = self.sim.stable_dt();
        self.min_time_step = self.min_time_step.min(dt);
        let dt0 = self.schedule.dt_initial;
        // Relative to the first step, and absolute: a first step that is
        // itself ~0 (cfl 1e-300, gravity 1e200) would never collapse.
        let floor = c.run.dt_min.unwrap_or(0.0).max(time_floor(c));
        let collapse = dt < floor || dt < 1e-6 * dt0 || !dt.is_finite() && dt0.is_finite();
        if collapse {
            let f = Failure {
                index: limiter,
                quantity: "time step",
                value: dt,
                reason: "collapsed",
            };
            return Err(RunError::Numerical(describe(&*self.sim, c, &f)));
        }
        let mut target = c.run.end_time;
        if let OutputCadence::Time(every) = c.output.cadence {
            target = target.min(self.schedule.next_output as f64 * every);
        }
        if self.sim.time() + dt >= target {
            return Ok((target - self.sim.time(), Some(target)));
        }
        Ok((dt, None))
    }

    /// Writes the snapshot that falls due at this step.
    fn output_cadence(&mut self) -> Result<(), RunError> {
        let due = match self.config().output.cadence {
            OutputCadence::Time(every) => self.sim.time() >= self.schedule.next_output as f64 * every,
            OutputCadence::Steps(k) => self.sim.step().is_multiple_of(k),
        };
        if !due {
            return Ok(());
        }
        // An output due at the end is the final snapshot (`finish`); it is
        // counted here all the same, so that a resume with a later end
        // time takes the step a run to that end takes from here.
        if !self.complete() {
            let t = Instant::now();
            self.write_snapshot(self.schedule.snapshots)?;
            self.snapshot_cost = t.elapsed().as_secs_f64();
            self.schedule.snapshots += 1;
        }
        self.schedule.next_output += 1;
        Ok(())
    }

    /// Checkpoints where the cadence or a stop asks for it; true at a stop.
    fn stop_or_checkpoint(&mut self) -> Result<bool, RunError> {
        let comm = self.comm;
        let mut reason = self.watch.check(self.snapshot_cost);
        // A stop anywhere stops every rank; the clock is the first rank's.
        if comm.any(reason.is_some()) && reason.is_none() {
            reason = Some(stop::StopReason::Signal("a stop requested on another rank"));
        }
        let periodic = match self.config().checkpoint.cadence {
            CheckpointCadence::WallClock(every) => {
                comm.any(comm.is_root() && self.last_checkpoint.elapsed().as_secs_f64() >= every)
            }
            CheckpointCadence::Steps(k) => self.sim.step().is_multiple_of(k),
        };
        if reason.is_some() || periodic {
            self.write_checkpoint()?;
            self.last_checkpoint = Instant::now();
        }
        let Some(reason) = reason else { return Ok(false) };
        if matches!(reason, stop::StopReason::StopFile(_)) && comm.is_root() {
            self.watch.clear_stop_file();
        }
        tracing::warn!(
            "{reason}: stopped at step {}, t = {:e} s; `ejecta resume {}` continues",
            self.sim.step(),
            self.sim.time(),
            self.plan.checkpoint_dir.display()
        );
        self.stopped = Some(reason);
        Ok(true)
    }

    fn write_snapshot(&mut self, index: u64) -> Result<(), RunError> {
        let t = Instant::now();
        output::write(
            &*self.sim,
            self.workflow,
            &output::snapshot_path(&self.plan.output_dir, index),
        )?;
        self.sim.timings_mut().io += t.elapsed().as_secs_f64();
        Ok(())
    }

    fn write_checkpoint(&mut self) -> Result<(), RunError> {
        let t = Instant::now();
        self.schedule.checkpoints += 1;
        let path = self.store.write(&*self.sim, &self.schedule, self.workflow)?;
        let cost = t.elapsed().as_secs_f64();
        self.sim.timings_mut().checkpoint += cost;
        self.checkpoints_written += 1;
        self.watch.checkpoint_cost = Some(cost);
        tracing::info!("checkpoint {} ({cost:.2} s)", path.display());
        Ok(())
    }

    /// The last snapshot and checkpoint of a run that reached its end, and
    /// the summary.
    fn finish(mut self) -> Result<RunSummary, RunError> {
        if self.stopped.is_none() && !self.already_complete {
            self.write_snapshot(self.schedule.snapshots)?;
            self.schedule.snapshots += 1;
            self.write_checkpoint()?;
        }
        self.progress.finish();
        let summary = self.summary();
        report(&summary, self.config());
        Ok(summary)
    }

    fn summary(&self) -> RunSummary {
        let (sim, comm, c) = (&*self.sim, self.comm, self.config());
        let energy0 = self.schedule.energy_initial;
        let norm = energy_norm(energy0, sim);
        RunSummary {
            name: c.name.clone(),
            particles: sim.total(),
            steps: sim.step(),
            time: sim.time(),
            snapshots: self.schedule.snapshots,
            wall_seconds: comm.max_f64(self.wall.elapsed().as_secs_f64()),
            mean_neighbours: sim.mean_gather_neighbours(),
            // The largest rank's.
            peak_memory_bytes: peak_memory().map(|m| comm.max_u64(m)),
            module_bytes: crate::physics::held(&sim.settings().modules, sim.state(), sim.derived(), sim.state().len()),
            energy_error: relative(energy(sim) + sim.clamps().energy.absorbed - energy0, norm),
            energy_injected_relative: relative(sim.clamps().energy.injected, norm),
            energy_absorbed_relative: relative(sim.clamps().energy.absorbed, norm),
            min_time_step: self.min_time_step,
            timings: Timings {
                words_sent: comm.sum_u64(sim.timings().words_sent),
                ..*sim.timings()
            },
            ranks: comm.size(),
            clamps: *sim.clamps(),
            output_dir: self.plan.output_dir.clone(),
            checkpoint_dir: self.plan.checkpoint_dir.clone(),
            checkpoints_written: self.checkpoints_written,
            stopped: self.stopped.as_ref().map(|r| r.to_string()),
        }
    }
}

/// The warnings a run's clamps call for, and its closing line.
fn report(summary: &RunSummary, c: &Config) {
    if summary.clamps.h_max > 0 {
        tracing::warn!(
            "held {} particle evaluations at h_max = {:e} m",
            summary.clamps.h_max,
            c.kernel.h_max.unwrap_or(f64::INFINITY)
        );
    }
    if summary.clamps.retried_steps > 0 {
        tracing::warn!(
            "took {} steps again in sub-steps after they failed their checks",
            summary.clamps.retried_steps
        );
    }
    if summary.clamps.energy.raised > 0 {
        tracing::warn!(
            "raised {} negative internal energies of condensed matter to 0 (lowest {:e} J/kg), injecting {:e} J ({:.2e} of the energy)",
            summary.clamps.energy.raised,
            summary.clamps.energy.lowest,
            summary.clamps.energy.injected,
            summary.energy_injected_relative
        );
    }
    tracing::info!(
        "{}: {} steps to t = {:e} s, {} snapshots, {:.2} s wall, {:.3e} particle-steps/s, energy error {:.2e}",
        if summary.stopped.is_some() {
            "stopped"
        } else {
            "finished"
        },
        summary.steps,
        summary.time,
        summary.snapshots,
        summary.wall_seconds,
        summary.particle_steps_per_second(),
        summary.energy_error
    );
}

/// The initial state, built, calibrated where the scheme sums density
/// (`ic::calibration`) and evaluated.
pub(super) fn start<const D: usize, K: Kernel<D>, S: Scheme>(
    c: &Config,
    comm: &crate::parallel::comm::Comm,
    space: Space<D>,
    scheme: S,
    eos: Vec<Eos>,
    settings: Settings<D>,
) -> Result<Simulation<D, K, S>, RunError> {
    // Initial conditions fail on mistakes in the workflow (a body that
    // holds no particle), so that is what the user is told.
    let invalid = |m: String| {
        RunError::Invalid(format!(
            "error: workflow `{}`: the initial conditions cannot be built: {m}\n",
            c.name
        ))
    };
    let generated = ic::generate_share::<D>(c, comm).map_err(invalid);
    let (mut state, total) = collectively(comm, generated)?;
    tracing::info!(
        "{}: {} particles, {}D, {} with {}",
        c.name,
        total,
        D,
        S::NAME,
        c.kernel.kind.name()
    );
    let h_max = comm.max_f64(state.h.iter().copied().fold(0.0, f64::max));
    c.check_support_fits(h_max, K::GAMMA)
        .map_err(|e| RunError::Invalid(format!("error: workflow `{}`: {e}\n", c.name)))?;
    // Rings are calibrated in every scheme (`ic::calibration`).
    let rings = settings.geometry.rings();
    let calibrate = (!scheme.evolves_density() || rings.is_some()) && ic::calibration::applies(c);
    if calibrate {
        ic::calibration::scale_masses::<D, K>(c, &mut state, rings);
    }
    // Deposits go in once the masses are final, so they hold their energy.
    if !calibrate {
        ic::deposit_energy(&mut state, c, comm).map_err(invalid)?;
    }
    let initial = |f: Failure| RunError::Numerical(format!("in the initial state: {}", describe_initial(c, &f)));
    let mut sim = Simulation::<D, K, S>::new(state, space, scheme, eos, settings, comm.clone()).map_err(initial)?;
    if calibrate {
        let given = ic::calibration::given_state(c, &sim.state, &sim.eos);
        let (rounds, excess) = sim.equilibrate(&given).map_err(initial)?;
        if excess > simulation::EQUILIBRIUM_TOLERANCE {
            tracing::warn!(
                "summed density calibrated in {rounds} rounds, the most allowed; it still exceeds the given density by up to {excess:.2e}"
            );
        } else {
            tracing::info!("summed density calibrated to the given state in {rounds} rounds");
        }
        if !c.deposits.is_empty() {
            ic::deposit_energy(&mut sim.state, c, comm).map_err(invalid)?;
            sim.reevaluate().map_err(initial)?;
        }
    }
    // The calibration's rounds are not part of the run's history.
    sim.begin();
    Ok(sim)
}

/// Locks the snapshot directory, then the checkpoint directory, for this
/// run, so that of two runs started together into one directory one
/// refuses before either writes; checks that the snapshot directory holds
/// no other run's snapshots, clears (or refuses) another run's checkpoints
/// on a fresh run, and records the run the checkpoint directory belongs to.
fn take_directories(
    workflow: &Workflow,
    options: &RunOptions,
    plan: &Plan,
) -> Result<(Option<std::fs::File>, checkpoints::Store), RunError> {
    let c = &workflow.config;
    let comm = &options.comm;
    check_cadence(c)?;
    let run_id = plan.lineage.last().map_or("", |l| l.run_id.as_str());
    let holder = lock::holder(&c.name, run_id, &plan.checkpoint_dir, &plan.output_dir);
    let output_lock = if comm.is_root() {
        let what = "snapshot directory";
        lock::take(
            &plan.output_dir,
            ".snapshots.lock",
            what,
            &holder,
            Action::WriteSnapshot,
        )
        .and_then(|l| {
            if !options.force {
                check_output_dir(&plan.output_dir, c, plan.resume.is_some())?;
            }
            Ok(l)
        })
    } else {
        Ok(None)
    };
    let output_lock = collectively(comm, output_lock)?;
    let store = checkpoints::Store::open(
        &plan.checkpoint_dir,
        c.checkpoint.keep,
        plan.lineage.clone(),
        absolute(&plan.output_dir),
        &holder,
        comm,
    );
    let store = collectively(comm, store)?;
    let marked = if comm.is_root() {
        let cleared = match plan.resume {
            None => clear_foreign_checkpoints(&plan.checkpoint_dir, c, options.force),
            Some(_) => Ok(()),
        };
        cleared.and_then(|()| checkpoints::mark(&plan.checkpoint_dir, c))
    } else {
        Ok(())
    };
    collectively(comm, marked)?;
    Ok((output_lock, store))
}

/// The engine and counters stored in a checkpoint, for the resumed
/// workflow (whose output cadence may have changed).
fn restore<const D: usize, K: Kernel<D>, S: Scheme>(
    r: &resume::Resumed,
    c: &Config,
    space: Space<D>,
    scheme: S,
    eos: Vec<Eos>,
    settings: Settings<D>,
    comm: &crate::parallel::comm::Comm,
) -> Result<(Simulation<D, K, S>, Schedule), RunError> {
    let ck = &r.checkpoint;
    let damaged = |e: String| RunError::Resume(format!("{}: {e}", r.path.display()));
    let (state, engine, mut schedule, clamps) =
        checkpoints::restored_state::<D>(ck, &crate::physics::columns(&settings.modules)).map_err(damaged)?;
    let (time, step) = (ck.f64("Time").map_err(damaged)?, ck.u64("Step").map_err(damaged)?);
    let sim = Simulation::<D, K, S>::restore(
        state,
        space,
        scheme,
        eos,
        settings,
        engine,
        time,
        step,
        clamps,
        comm.clone(),
    )
    .map_err(damaged)?;
    // The engine must agree with the one that wrote the file on the next step.
    let stored_dt = ck.f64("NextDt").map_err(damaged)?;
    if sim.stable_dt().0.to_bits() != stored_dt.to_bits() {
        return Err(damaged(format!(
            "the next time step computed from the stored state ({:e} s) differs from the stored one ({stored_dt:e} s)",
            sim.stable_dt().0
        )));
    }
    if let (OutputCadence::Time(every), true) = (c.output.cadence, r.output_cadence_changed) {
        schedule.next_output = (time / every * (1.0 + 1e-12)).floor() as u64 + 1;
    }
    tracing::info!(
        "{}: {} particles, {}D, {} with {}, resumed from {} at step {}, t = {:e} s",
        c.name,
        sim.total,
        D,
        S::NAME,
        c.kernel.kind.name(),
        r.path.display(),
        step,
        time
    );
    Ok((sim, schedule))
}
