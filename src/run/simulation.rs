//! The engine: particle state, tree, neighbour lists and the time step,
//! generic over dimension, kernel and scheme. It calls the scheme's passes
//! but holds no physics of its own. On several ranks each holds a
//! contiguous stretch of the global curve order (`distributed`).

mod distributed;

use crate::eos::{Eos, EquationOfState};
use crate::ic::calibration::Given;
use crate::integrate;
use crate::kernel::Kernel;
use crate::parallel::comm::Comm;
use crate::physics::strength::Solid;
use crate::physics::{Ledger, Modules, SceneForceTerm, StepEnd};
use crate::sph::density::{self, Smoothing};
use crate::sph::geometry::Geometry;
use crate::sph::particles::{Derived, State};
use crate::sph::{force, Failure, Scheme};
use crate::tree::{self, Neighbours, Space, Tree};
use rayon::prelude::*;
use std::marker::PhantomData;
use std::time::Instant;

/// Neighbour lists reach this factor beyond each particle's support, so
/// that h can grow during its iteration without a new search.
const SKIN: f64 = 1.06;
/// Re-sort along the Morton curve once particles may have moved this
/// fraction of the mean support since the last sort.
const RESORT_FRACTION: f64 = 0.02;

pub struct Settings<const D: usize> {
    pub cfl: f64,
    pub smoothing: Smoothing,
    /// The term the force pass adds to the scheme's (`physics::force_term`).
    pub force_term: SceneForceTerm,
    /// The term that replaces it in a scene with strength
    /// (`physics::solid_term`).
    pub solid: Option<Solid>,
    pub geometry: Geometry,
    /// The scene's physics modules (`physics::modules`), called in order.
    pub modules: Modules<D>,
}

/// The force pass with the scene's term.
fn force_pass<const D: usize, K: Kernel<D>>(
    settings: &Settings<D>,
    space: &Space<D>,
    nb: &Neighbours,
    s: &mut State<D>,
    d: &mut Derived<D>,
    evolve_density: bool,
    active: std::ops::Range<usize>,
) {
    let rings = settings.geometry.rings();
    match settings.solid {
        Some(solid) => force::pass::<D, K, _>(space, nb, s, d, solid, evolve_density, rings, active),
        None => force::pass::<D, K, _>(space, nb, s, d, settings.force_term, evolve_density, rings, active),
    }
}

/// Seconds spent per part of the step.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timings {
    pub tree: f64,
    pub neighbours: f64,
    pub density: f64,
    pub force: f64,
    pub integration: f64,
    /// Snapshot writing.
    pub io: f64,
    /// Checkpoint writing and verification.
    pub checkpoint: f64,
    /// Halo exchange between ranks (selection, packing, transfer).
    pub exchange: f64,
    /// Decomposition: the distributed sort, migration and rebalancing.
    pub decomposition: f64,
    /// Copying this rank's particles into and out of the layout it shares
    /// with its halo in the global order (the price of rank-independent
    /// neighbour lists); part of `exchange`.
    pub layout: f64,
    /// Words (8 bytes) this rank sent to other ranks.
    pub words_sent: u64,
}

/// The engine's own state between steps, beyond the particles: see
/// [`Simulation::restore`].
#[derive(Clone, Debug)]
pub struct EngineState {
    /// `Tree::topology` of the last sort.
    pub tree: Vec<u32>,
    pub moved_since_sort: f64,
    /// Signal velocity per particle from the last force evaluation.
    pub v_signal: Vec<f64>,
    /// ∇·v per particle from the last force evaluation, which the
    /// volume-change limit on the next step reads; empty from files written
    /// before it was kept (those resume with the limit unset).
    pub div_v: Vec<f64>,
    /// Where this rank's particles start in the stored order, and the
    /// number of particles in all.
    pub first: usize,
    pub total: usize,
}

pub struct Simulation<const D: usize, K: Kernel<D>, S: Scheme> {
    pub state: State<D>,
    pub derived: Derived<D>,
    pub space: Space<D>,
    pub scheme: S,
    pub eos: Vec<Eos>,
    pub settings: Settings<D>,
    pub time: f64,
    pub step: u64,
    pub timings: Timings,
    pub clamps: Clamps,
    tree: Tree<D>,
    moved_since_sort: f64,
    /// The state at the start of the current step.
    start: Start<D>,
    /// u_c per material for the energy time-step limit (`integrate`).
    energy_scale: Vec<f64>,
    /// The ranks this simulation runs on.
    pub comm: Comm,
    /// Global index (in the curve order) of this rank's first particle,
    /// and the number of particles on all ranks.
    pub offset: usize,
    pub total: usize,
    /// On several ranks: each particle's Morton key at the last sort, by
    /// which the global order is sorted; local trees are built from them.
    sort_keys: Vec<u64>,
    kernel: PhantomData<K>,
}

impl<const D: usize, K: Kernel<D>, S: Scheme> Simulation<D, K, S> {
    /// Sets up the engine and evaluates the forces of the initial state.
    /// On several ranks each rank passes its share of the initial state
    /// (`ic::generate_share`), which the first sort decomposes.
    pub fn new(
        mut state: State<D>,
        space: Space<D>,
        scheme: S,
        eos: Vec<Eos>,
        settings: Settings<D>,
        comm: Comm,
    ) -> Result<Self, Failure> {
        let energy_scale = energy_scales(&eos);
        let total = comm.sum_u64(state.len() as u64) as usize;
        let mut derived = Derived::default();
        crate::physics::declare(&settings.modules, &mut state, &mut derived);
        let mut sim = Simulation {
            state,
            derived,
            space,
            scheme,
            eos,
            settings,
            time: 0.0,
            step: 0,
            timings: Timings::default(),
            clamps: Clamps::default(),
            tree: Tree::default(),
            moved_since_sort: f64::INFINITY,
            start: Start::default(),
            energy_scale,
            comm,
            offset: 0,
            total,
            sort_keys: Vec::new(),
            kernel: PhantomData,
        };
        if sim.comm.is_distributed() {
            sim.sort_distributed();
        } else {
            sim.sort_if_needed();
        }
        sim.derived.resize(sim.state.len());
        sim.reevaluate()?;
        Ok(sim)
    }

    /// Brings a summed-density initial state to the given one (see
    /// `ic::calibration`): rounds of evaluation lower the mass of each
    /// condensed particle that sums above its given density, until none
    /// does by more than `EQUILIBRIUM_TOLERANCE` (the (r, z) axis column
    /// and contacts, which the lattice calibration cannot know). Then each
    /// condensed particle takes the internal energy that gives its given
    /// pressure at the density it sums to, so that under-dense free
    /// surfaces are not put in tension. Returns the rounds taken and the
    /// largest relative excess of a summed over a given density left after
    /// the last one (within `EQUILIBRIUM_TOLERANCE` unless the rounds ran out).
    pub fn equilibrate(&mut self, given: &Given) -> Result<(usize, f64), Failure> {
        let mut rounds = 0;
        let mut excess = 0.0;
        while rounds < EQUILIBRIUM_ROUNDS {
            rounds += 1;
            self.reevaluate()?;
            let (s, d) = (&mut self.state, &self.derived);
            // The summed density: the rings' in (r, z), where it is not the
            // scheme's density when that is evolved.
            let summed = if self.settings.geometry.rings().is_some() {
                &d.rho_rings
            } else {
                &d.rho
            };
            let largest = (&mut s.mass, summed, &given.rho, &given.calibrated)
                .into_par_iter()
                .map(|(m, rho, rho_given, calibrated)| {
                    if !*calibrated || rho <= rho_given {
                        return 0.0;
                    }
                    *m *= rho_given / rho;
                    rho / rho_given - 1.0
                })
                .reduce(|| 0.0, f64::max);
            excess = self.comm.max_f64(largest);
            if excess <= EQUILIBRIUM_TOLERANCE {
                break;
            }
        }
        let (s, d) = (&mut self.state, &self.derived);
        let eos = &self.eos;
        (&mut s.u, &d.rho, &s.material, (&given.pressure, &given.condensed))
            .into_par_iter()
            .for_each(|(u, rho, material, (p, condensed))| {
                // Over-dense within the tolerance, no u >= 0 gives P: keep u.
                if *condensed {
                    if let Ok(v) = eos[*material as usize].internal_energy(*rho, *p) {
                        *u = v;
                    }
                }
            });
        self.reevaluate()?;
        Ok((rounds, excess))
    }

    /// Starts the modules on the state the set-up left (`Module::begin`).
    pub fn begin(&mut self) {
        for m in &self.settings.modules {
            m.begin(&mut self.state, &self.derived);
        }
    }

    /// Specific potential energy of particle `i` in the external fields
    /// of the modules (uniform gravity).
    pub fn potential(&self, i: usize) -> f64 {
        let x = &self.state.pos[i];
        self.settings.modules.iter().fold(0.0, |p, m| p + m.potential(x))
    }

    /// Evaluates the forces of the current (unmoved) state afresh.
    pub fn reevaluate(&mut self) -> Result<(), Failure> {
        integrate::predict(&self.state, &mut self.derived, 0.0, true);
        self.evaluate()
    }

    /// Continues from a checkpoint: the particle state in its stored memory
    /// order, the tree topology of the last sort, the distance moved since
    /// that sort and the signal velocities that set the next time step.
    /// Nothing is re-evaluated, so the next step is the one the
    /// interrupted run would have taken, bit for bit.
    /// On several ranks each rank passes its share of the stored order
    /// (`engine.first` on); the neighbour lists do not depend on the tree's
    /// shape, so a checkpoint of any rank count continues on any other.
    #[allow(clippy::too_many_arguments)]
    pub fn restore(
        state: State<D>,
        space: Space<D>,
        scheme: S,
        eos: Vec<Eos>,
        settings: Settings<D>,
        engine: EngineState,
        time: f64,
        step: u64,
        clamps: Clamps,
        comm: Comm,
    ) -> Result<Self, String> {
        let n = state.len();
        if engine.v_signal.len() != n {
            return Err(format!("{} signal velocities for {n} particles", engine.v_signal.len()));
        }
        let tree = if comm.is_distributed() {
            Tree::default()
        } else {
            Tree::from_topology(&engine.tree, n).map_err(|e| format!("the stored tree: {e}"))?
        };
        let energy_scale = energy_scales(&eos);
        let mut derived = Derived::default();
        derived.resize(n);
        let mut state = state;
        crate::physics::declare(&settings.modules, &mut state, &mut derived);
        derived.v_signal = engine.v_signal;
        match engine.div_v.len() {
            0 => {}
            k if k == n => derived.div_v = engine.div_v,
            k => return Err(format!("{k} velocity divergences for {n} particles")),
        }
        let mut sim = Simulation {
            state,
            derived,
            space,
            scheme,
            eos,
            settings,
            time,
            step,
            timings: Timings::default(),
            clamps,
            tree,
            moved_since_sort: engine.moved_since_sort,
            start: Start::default(),
            energy_scale,
            comm,
            offset: engine.first,
            total: engine.total,
            sort_keys: Vec::new(),
            kernel: PhantomData,
        };
        if sim.comm.is_distributed() {
            sim.sort_keys = sim.stored_order_keys();
        }
        Ok(sim)
    }

    /// What the engine carries between steps besides the particle state.
    pub fn engine_state(&self) -> EngineState {
        EngineState {
            // Ranks keep no global tree; any tree over the stored order
            // gives the same neighbour lists.
            tree: if self.comm.is_distributed() {
                Tree::<D>::by_count(self.total).topology()
            } else {
                self.tree.topology()
            },
            moved_since_sort: self.moved_since_sort,
            v_signal: self.derived.v_signal.clone(),
            div_v: self.derived.div_v.clone(),
            first: self.offset,
            total: self.total,
        }
    }

    /// Mean number of neighbours inside each particle's own support H_i,
    /// itself included, at the last force evaluation.
    pub fn mean_gather_neighbours(&self) -> f64 {
        let count = &self.derived.neighbour_count;
        self.sum(|i| f64::from(count[i])) / self.total.max(1) as f64
    }

    /// Σ f(i) over every rank's particles, exactly, rounded once.
    pub fn sum(&self, f: impl Fn(usize) -> f64 + Sync) -> f64 {
        self.comm.exact_sum(crate::parallel::accumulate(self.state.len(), f))
    }

    fn sort_if_needed(&mut self) {
        let h = &self.state.h;
        let mean_support = self.sum(|i| K::support(h[i])) / self.total.max(1) as f64;
        if self.moved_since_sort < RESORT_FRACTION * mean_support {
            if self.comm.is_distributed() {
                self.rebalance_if_needed();
            }
            return;
        }
        if self.comm.is_distributed() && self.moved_since_sort.is_finite() {
            return self.sort_distributed();
        }
        let t = Instant::now();
        let order = tree::morton_order(&self.state.pos, &self.state.id);
        self.state.permute(&order);
        self.tree = Tree::build(&self.state.pos);
        self.moved_since_sort = 0.0;
        self.timings.tree += t.elapsed().as_secs_f64();
    }

    /// Density, thermodynamics and forces at the current positions and the
    /// predicted velocities, energies and densities in `derived`.
    fn evaluate(&mut self) -> Result<(), Failure> {
        if self.comm.is_distributed() {
            return self.evaluate_distributed();
        }
        self.prepare_evaluation();
        // The lists of this evaluation; the old ones are freed before a new
        // search so that only one set is alive at a time.
        let mut nb = Neighbours::default();
        for attempt in 0.. {
            let (s, d) = (&mut self.state, &mut self.derived);
            let t = Instant::now();
            self.tree.refresh(&s.pos, &d.search_radius);
            let t1 = Instant::now();
            self.timings.tree += (t1 - t).as_secs_f64();
            drop(std::mem::take(&mut nb));
            nb = self.tree.neighbours(&self.space, &s.pos, &d.search_radius);
            let t2 = Instant::now();
            self.timings.neighbours += (t2 - t1).as_secs_f64();
            let outcome = density::pass::<D, K>(
                &self.space,
                &nb,
                s,
                d,
                self.settings.smoothing,
                self.settings.geometry.rings(),
                0..s.len(),
            )?;
            self.timings.density += t2.elapsed().as_secs_f64();
            match outcome {
                Ok(()) => break,
                Err(density::Overflow(list)) => self.widen_or_fail(attempt, &list, list[0] as u64)?,
            }
        }
        let t = Instant::now();
        self.close_density();
        let (s, d) = (&mut self.state, &mut self.derived);
        let n = s.len();
        force_pass::<D, K>(
            &self.settings,
            &self.space,
            &nb,
            s,
            d,
            self.scheme.evolves_density(),
            0..n,
        );
        // Lists are rebuilt at every evaluation: free them now, so they are
        // not held through the kick, the drift and snapshot writing.
        drop(nb);
        self.finish_forces();
        self.timings.force += t.elapsed().as_secs_f64();
        check_finite(&self.state, &self.derived)
    }

    /// After a density pass in which the particles `overflow` (local
    /// indices, ascending) outgrew their neighbour search: widen it, or
    /// after `MAX_WIDENINGS` tries fail at `first`, the lowest such
    /// particle on any rank (global index). Called by every rank together.
    fn widen_or_fail(&mut self, attempt: u32, overflow: &[usize], first: u64) -> Result<(), Failure> {
        if attempt >= MAX_WIDENINGS {
            let mine = overflow
                .first()
                .filter(|&&i| (self.offset + i) as u64 == first)
                .map_or(f64::NEG_INFINITY, |&i| self.state.h[i]);
            return Err(Failure {
                index: first as usize,
                quantity: "h",
                value: self.comm.max_f64(mine),
                reason: H_RUNAWAY,
            });
        }
        tracing::debug!(
            "{} particles outgrew their neighbour search; widening it",
            overflow.len()
        );
        for &i in overflow {
            self.derived.search_radius[i] *= WIDENING;
        }
        Ok(())
    }

    /// Search radii and scheme weights of this rank's
    /// particles, before the density pass.
    fn prepare_evaluation(&mut self) {
        let (s, d) = (&mut self.state, &mut self.derived);
        for (r, &h) in d.search_radius.iter_mut().zip(&s.h) {
            *r = SKIN * K::support(h);
        }
        self.scheme.weights(s, d, &self.eos);
    }

    /// After the density pass: the h_max count, the scheme's closure
    /// (pressure, sound speed, force coefficient) and the modules.
    fn close_density(&mut self) {
        let (s, d) = (&mut self.state, &mut self.derived);
        let h_max = self.settings.smoothing.h_max;
        if h_max.is_finite() {
            let held = self.comm.sum_u64(s.h.iter().filter(|&&h| h >= h_max).count() as u64);
            if held > 0 && self.clamps.h_max == 0 {
                tracing::warn!(
                    "{held} particles reached h_max = {h_max:e} m at step {}, t = {:.4e} s: they have fewer neighbours than the kernel asks for",
                    self.step,
                    self.time
                );
            }
            self.clamps.h_max += held;
        }
        self.scheme.close(s, d, &self.eos);
        if !self.scheme.evolves_density() {
            s.rho.copy_from_slice(&d.rho);
        }
        for m in &self.settings.modules {
            m.after_density(s, d);
        }
    }

    /// After the force pass: the modules, on the new rates.
    fn finish_forces(&mut self) {
        for m in &self.settings.modules {
            m.after_forces(&mut self.state, &self.derived);
        }
    }

    /// The stable time step and the index of the particle that sets it.
    /// The index is global (curve order over every rank).
    pub fn stable_dt(&self) -> (f64, usize) {
        let (dt, i) = integrate::timestep(
            &self.state,
            &self.derived,
            self.settings.cfl,
            K::support,
            &self.energy_scale,
        );
        if !self.comm.is_distributed() {
            return (dt, i);
        }
        let dt_all = self.comm.min_f64(dt);
        let mine = if dt == dt_all && i != usize::MAX {
            (self.offset + i) as u64
        } else {
            u64::MAX
        };
        (dt_all, self.comm.min_u64(mine) as usize)
    }

    /// Advances the state by `dt`. A step whose result fails the checks
    /// (`check_state`, or a failure in the force evaluation) is taken again
    /// from its start in `RETRY_SUBSTEPS` sub-steps, then in the square of
    /// that: the time-step limits follow the rates of the step before, and
    /// a particle whose expansion sets in within one step (a lone particle
    /// of the spray hit by another) outruns them. Either way the step
    /// covers `dt` and counts once (in `retried_steps` too, however many
    /// tries it took), so output times and counters are kept. A step that
    /// fails every try reports itself: the step counter is the step's, the
    /// time is where its last try failed. A particle that has lost every
    /// neighbour (h runaway) is not cured by shorter steps: that failure
    /// is reported at once.
    pub fn advance(&mut self, dt: f64) -> Result<(), Failure> {
        self.sort_if_needed();
        self.start
            .save(&self.state, self.time, self.step, self.moved_since_sort, self.clamps);
        let mut outcome = self.kick_drift_kick(dt);
        let mut substeps = 1;
        let curable = |o: &Result<(), Failure>| o.as_ref().is_err_and(|f| f.reason != H_RUNAWAY);
        while curable(&outcome) && substeps < RETRY_SUBSTEPS * RETRY_SUBSTEPS {
            substeps *= RETRY_SUBSTEPS;
            self.restore_start();
            let sub = dt / substeps as f64;
            outcome = (0..substeps).try_for_each(|_| self.kick_drift_kick(sub));
        }
        if substeps > 1 {
            self.clamps.retried_steps += 1;
        }
        self.step = self.start.step + 1;
        if outcome.is_ok() {
            self.time = self.start.time + dt;
        }
        outcome
    }

    /// Puts back the state saved at the start of the step.
    fn restore_start(&mut self) {
        let b = &self.start;
        self.state.copy_from(&b.state);
        (self.time, self.step, self.moved_since_sort, self.clamps) = (b.time, b.step, b.moved, b.clamps);
    }

    /// One kick–drift–kick step of length `dt`.
    fn kick_drift_kick(&mut self, dt: f64) -> Result<(), Failure> {
        let t = Instant::now();
        let half = 0.5 * dt;
        let evolve = self.scheme.evolves_density();
        let vmax = self
            .comm
            .max_f64(
                self.state
                    .vel
                    .par_iter()
                    .map(|v| tree::space::dot(v, v))
                    .reduce(|| 0.0, f64::max),
            )
            .sqrt();
        integrate::kick(&mut self.state, half, evolve);
        integrate::drift(&mut self.state, dt, &self.space);
        integrate::predict(&self.state, &mut self.derived, half, evolve);
        self.moved_since_sort += vmax * dt;
        self.timings.integration += t.elapsed().as_secs_f64();
        self.evaluate()?;
        let t = Instant::now();
        integrate::kick(&mut self.state, half, evolve);
        self.time += dt;
        self.step += 1;
        let checked = self.agree(check_state(&self.state, &self.energy_scale));
        if checked.is_ok() {
            self.end_step(dt);
        }
        self.timings.integration += t.elapsed().as_secs_f64();
        checked
    }

    /// The modules' updates after a step of `dt` that passed its checks.
    fn end_step(&mut self, dt: f64) {
        let mut end = StepEnd {
            dt,
            comm: &self.comm,
            book: &mut self.clamps.energy,
        };
        for m in &self.settings.modules {
            m.after_step(&mut self.state, &self.derived, &mut end);
        }
    }

    /// One outcome for every rank: the failure at the lowest global index,
    /// if any rank failed (`Failure::index` is global; `owner_of` it is
    /// the rank that can describe it).
    fn agree(&self, outcome: Result<(), Failure>) -> Result<(), Failure> {
        let mut outcome = outcome.map_err(|f| Failure {
            index: f.index + self.offset,
            ..f
        });
        if !self.comm.is_distributed() {
            return outcome;
        }
        let mine = outcome.as_ref().err().map_or(u64::MAX, |f| f.index as u64);
        let first = self.comm.min_u64(mine);
        if first == u64::MAX {
            return Ok(());
        }
        if outcome.is_ok() || mine != first {
            outcome = Err(Failure {
                index: first as usize,
                quantity: "state",
                value: f64::NAN,
                reason: "failed on another rank",
            });
        }
        outcome
    }
}

/// u_c per material: 1 % of c0² for condensed matter, 0 for gases; the same
/// scale below which a negative energy is a failure (`check_state`).
fn energy_scales(eos: &[Eos]) -> Vec<f64> {
    eos.iter()
        .map(|e| e.cold_energy_scale().map_or(0.0, |c2| COLD_ENERGY_FRACTION * c2))
        .collect()
}

/// A failed step is taken again in this many sub-steps, then in its square.
const RETRY_SUBSTEPS: usize = 4;

/// The state at the start of a step, kept to take the step again.
#[derive(Default)]
struct Start<const D: usize> {
    state: State<D>,
    time: f64,
    step: u64,
    moved: f64,
    clamps: Clamps,
}

impl<const D: usize> Start<D> {
    fn save(&mut self, state: &State<D>, time: f64, step: u64, moved: f64, clamps: Clamps) {
        self.state.copy_from(state);
        (self.time, self.step, self.moved, self.clamps) = (time, step, moved, clamps);
    }
}

/// `Simulation::equilibrate` stops once no particle sums above its given
/// density by more than this fraction, or after this many rounds (a glass
/// sphere in water in (r, z) at 5 CPPR takes 56).
pub const EQUILIBRIUM_TOLERANCE: f64 = 1e-6;
const EQUILIBRIUM_ROUNDS: usize = 100;

/// A particle that outgrows its neighbour search has it widened by this
/// factor, at most `MAX_WIDENINGS` times in one evaluation.
const WIDENING: f64 = 1.5;
const MAX_WIDENINGS: u32 = 12;

pub(crate) const H_RUNAWAY: &str = "the smoothing length keeps growing (h runaway)";

/// Fraction of c0² by which a cold condensed energy may dip below 0.
const COLD_ENERGY_FRACTION: f64 = 1e-2;

fn first_bad<T: Sync>(v: &[T], bad: impl Fn(&T) -> bool + Sync + Send) -> Option<usize> {
    v.par_iter().position_first(bad)
}

/// NaN or infinity in anything the forces produced.
fn check_finite<const D: usize>(s: &State<D>, d: &Derived<D>) -> Result<(), Failure> {
    let fail = |index, quantity, value: f64| {
        Err(Failure {
            index,
            quantity,
            value,
            reason: "is not finite",
        })
    };
    if let Some(i) = first_bad(&s.acc, |a| a.iter().any(|x| !x.is_finite())) {
        return fail(
            i,
            "acceleration",
            s.acc[i].iter().copied().find(|x| !x.is_finite()).unwrap_or(f64::NAN),
        );
    }
    if let Some(i) = first_bad(&s.du, |x| !x.is_finite()) {
        return fail(i, "du/dt", s.du[i]);
    }
    if let Some(i) = first_bad(&d.pressure, |x| !x.is_finite()) {
        return fail(i, "pressure", d.pressure[i]);
    }
    if let Some(i) = first_bad(&d.weight_sum, |x| !(x.is_finite() && *x > 0.0)) {
        return Err(Failure {
            index: i,
            quantity: "kernel sum",
            value: d.weight_sum[i],
            reason: "is not positive",
        });
    }
    Ok(())
}

/// Positivity and finiteness of the evolved state after a step. Cold
/// condensed matter may dip below u = 0 under tension; such energies are
/// raised to 0 afterwards (`physics::energy_floor`), unless
/// they fall below −1 % of c0², which is a failure like any negative
/// energy in a gas.
fn check_state<const D: usize>(s: &State<D>, energy_scale: &[f64]) -> Result<(), Failure> {
    if let Some(i) = first_bad(&s.pos, |x| x.iter().any(|v| !v.is_finite())) {
        return Err(Failure {
            index: i,
            quantity: "position",
            value: f64::NAN,
            reason: "is not finite",
        });
    }
    if let Some(i) = first_bad(&s.rho, |x| !(x.is_finite() && *x > 0.0)) {
        return Err(Failure {
            index: i,
            quantity: "density",
            value: s.rho[i],
            reason: "is not positive",
        });
    }
    let material = &s.material;
    if let Some(i) = (0..s.len()).into_par_iter().position_first(|i| {
        let u = s.u[i];
        !(u.is_finite() && u >= -energy_scale[material[i] as usize])
    }) {
        return Err(Failure {
            index: i,
            quantity: "internal energy",
            value: s.u[i],
            reason: "is negative",
        });
    }
    Ok(())
}

/// Values raised to a floor, and steps taken again, for the run's report.
#[derive(Clone, Copy, Debug, Default)]
pub struct Clamps {
    /// The modules' energy ledger.
    pub energy: Ledger,
    /// Particle evaluations whose smoothing length was held at `h_max`
    /// (each has fewer neighbours than the kernel asks for).
    pub h_max: u64,
    /// Steps that failed their checks and were taken again in sub-steps.
    pub retried_steps: u64,
}
