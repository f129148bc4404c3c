//! Uniform gravity: a constant acceleration g on every particle, with the
//! specific potential −g·x in the energy account.

use super::Module;
use crate::sph::particles::{Derived, State};
use rayon::prelude::*;

#[derive(Clone, Debug)]
pub struct Uniform<const D: usize> {
    g: [f64; D],
}

impl<const D: usize> Uniform<D> {
    /// From the configuration's `gravity`, whose length validation made D.
    pub fn new(g: &[f64]) -> Self {
        Uniform {
            g: std::array::from_fn(|a| g[a]),
        }
    }
}

impl<const D: usize> Module<D> for Uniform<D> {
    fn name(&self) -> &'static str {
        "uniform_gravity"
    }

    fn after_forces(&self, s: &mut State<D>, _d: &Derived<D>) {
        let g = self.g;
        s.acc.par_iter_mut().for_each(|a| {
            for k in 0..D {
                a[k] += g[k];
            }
        });
    }

    fn potential(&self, x: &[f64; D]) -> f64 {
        -(0..D).map(|a| self.g[a] * x[a]).sum::<f64>()
    }
}
