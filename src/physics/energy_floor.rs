//! The energy floor of condensed matter: cold matter under tension may dip
//! slightly below u = 0 (the engine fails a step that takes it below
//! −1 % of c0²); such energies are raised to 0 after each step, and the
//! energy this adds, Σ m (0 − u), is booked as injected.

use super::{Module, StepEnd};
use crate::sph::particles::{Derived, State};
use rayon::prelude::*;

#[derive(Clone, Copy, Debug)]
pub struct EnergyFloor;

impl<const D: usize> Module<D> for EnergyFloor {
    fn name(&self) -> &'static str {
        "energy_floor"
    }

    fn after_step(&self, s: &mut State<D>, _d: &Derived<D>, step: &mut StepEnd) {
        let count = step.comm.sum_u64(s.u.par_iter().filter(|u| **u < 0.0).count() as u64);
        if count == 0 {
            return;
        }
        let lowest = s.u.par_iter().copied().reduce(|| 0.0, f64::min);
        let u = &s.u;
        let added = crate::parallel::accumulate(s.len(), |i| -s.mass[i] * u[i].min(0.0));
        let book = &mut *step.book;
        book.injected += step.comm.exact_sum(added);
        book.raised += count;
        book.lowest = book.lowest.min(step.comm.min_f64(lowest));
        s.u.par_iter_mut().filter(|u| **u < 0.0).for_each(|u| *u = 0.0);
    }
}
