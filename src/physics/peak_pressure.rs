//! Peak-pressure tracking: the largest pressure each particle has felt
//! since the run began, the quantity of the peak-pressure decay curves of
//! impact benchmarks (Pierazzo et al. 2008).

use super::Module;
use crate::sph::arrays::{ColumnSpec, Parity};
use crate::sph::particles::{Derived, State};
use rayon::prelude::*;

#[derive(Clone, Copy, Debug)]
pub struct PeakPressure;

const PEAK: ColumnSpec = ColumnSpec {
    name: "peak_pressure",
    dataset: "PeakPressure",
    width: 1,
    // Below any pressure: the first evaluation sets it.
    initial: f64::NEG_INFINITY,
    unit: "Pa",
    snapshot: true,
    rate: None,
    parity: Parity::Even,
};

impl<const D: usize> Module<D> for PeakPressure {
    fn name(&self) -> &'static str {
        "peak_pressure"
    }

    fn columns(&self) -> &'static [ColumnSpec] {
        &[PEAK]
    }

    /// Counted from the start of the run, not from the evaluations that
    /// set the initial state up.
    fn begin(&self, s: &mut State<D>, d: &Derived<D>) {
        s.columns.get_mut(PEAK.name).copy_from_slice(&d.pressure);
    }

    fn after_forces(&self, s: &mut State<D>, d: &Derived<D>) {
        (s.columns.get_mut(PEAK.name), &d.pressure[..])
            .into_par_iter()
            .for_each(|(peak, p)| *peak = peak.max(*p));
    }
}
