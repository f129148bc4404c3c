//! The engine as the run loop, snapshots and checkpoints see it. They hold
//! it as `dyn Engine<D>`, so they are compiled once per dimension; only the
//! engine itself (`Simulation`, whose pair loops take the kernel and the
//! scheme as types) is compiled once per kernel and scheme. One dynamic
//! call per step or per file costs nothing measurable.

use super::simulation::{Clamps, EngineState, Settings, Simulation, Timings};
use crate::eos::Eos;
use crate::kernel::Kernel;
use crate::parallel::comm::Comm;
use crate::sph::particles::{Derived, State};
use crate::sph::{Failure, Output, Scheme};

pub trait Engine<const D: usize>: Sync {
    fn state(&self) -> &State<D>;
    fn derived(&self) -> &Derived<D>;
    fn time(&self) -> f64;
    /// Puts the clock on `t`: an output or end time a step landed on.
    fn set_time(&mut self, t: f64);
    fn step(&self) -> u64;
    fn clamps(&self) -> &Clamps;
    fn timings(&self) -> &Timings;
    fn timings_mut(&mut self) -> &mut Timings;
    fn comm(&self) -> &Comm;
    fn settings(&self) -> &Settings<D>;
    fn eos(&self) -> &[Eos];
    /// Particles on every rank.
    fn total(&self) -> usize;
    /// Global index of this rank's first particle.
    fn offset(&self) -> usize;
    fn scheme_name(&self) -> &'static str;
    /// The scheme's own snapshot datasets (`Scheme::output_fields`).
    fn scheme_fields(&self, d: &Derived<D>) -> Vec<Output>;
    fn advance(&mut self, dt: f64) -> Result<(), Failure>;
    fn stable_dt(&self) -> (f64, usize);
    fn engine_state(&self) -> EngineState;
    fn id_block(&self) -> (State<D>, Derived<D>, usize);
    fn owner_of(&self, index: usize) -> usize;
    fn mean_gather_neighbours(&self) -> f64;
    /// Σ f(i) over every rank's particles, exactly (`Simulation::sum`).
    fn exact_sum(&self, f: &(dyn Fn(usize) -> f64 + Sync)) -> f64;
    fn potential(&self, i: usize) -> f64;
}

impl<const D: usize, K: Kernel<D>, S: Scheme> Engine<D> for Simulation<D, K, S> {
    fn state(&self) -> &State<D> {
        &self.state
    }
    fn derived(&self) -> &Derived<D> {
        &self.derived
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn set_time(&mut self, t: f64) {
        self.time = t;
    }
    fn step(&self) -> u64 {
        self.step
    }
    fn clamps(&self) -> &Clamps {
        &self.clamps
    }
    fn timings(&self) -> &Timings {
        &self.timings
    }
    fn timings_mut(&mut self) -> &mut Timings {
        &mut self.timings
    }
    fn comm(&self) -> &Comm {
        &self.comm
    }
    fn settings(&self) -> &Settings<D> {
        &self.settings
    }
    fn eos(&self) -> &[Eos] {
        &self.eos
    }
    fn total(&self) -> usize {
        self.total
    }
    fn offset(&self) -> usize {
        self.offset
    }
    fn scheme_name(&self) -> &'static str {
        S::NAME
    }
    fn scheme_fields(&self, d: &Derived<D>) -> Vec<Output> {
        self.scheme.output_fields(d)
    }
    fn advance(&mut self, dt: f64) -> Result<(), Failure> {
        Simulation::advance(self, dt)
    }
    fn stable_dt(&self) -> (f64, usize) {
        Simulation::stable_dt(self)
    }
    fn engine_state(&self) -> EngineState {
        Simulation::engine_state(self)
    }
    fn id_block(&self) -> (State<D>, Derived<D>, usize) {
        Simulation::id_block(self)
    }
    fn owner_of(&self, index: usize) -> usize {
        Simulation::owner_of(self, index)
    }
    fn mean_gather_neighbours(&self) -> f64 {
        Simulation::mean_gather_neighbours(self)
    }
    fn exact_sum(&self, f: &(dyn Fn(usize) -> f64 + Sync)) -> f64 {
        self.sum(f)
    }
    fn potential(&self, i: usize) -> f64 {
        Simulation::potential(self, i)
    }
}
