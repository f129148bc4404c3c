//! Standard SPH: grad-h momentum and energy equations (Springel &
//! Hernquist 2002), with the density from kernel summation of the masses
//! or, as in solid-body impact codes (e.g. Benz & Asphaug 1994), from the
//! continuity equation. Summation underestimates the density at free
//! surfaces, which puts cold condensed matter under spurious tension there;
//! the evolved density stays at ρ0 until the material is compressed.

use super::particles::{Derived, State};
use super::{Output, Scheme};
use crate::eos::{Eos, EquationOfState};
use rayon::prelude::*;

#[derive(Clone, Debug, Default)]
pub struct Ssph {
    /// Density from the continuity equation instead of summation.
    pub continuity: bool,
}

impl Scheme for Ssph {
    const NAME: &'static str = "ssph";
    fn evolves_density(&self) -> bool {
        self.continuity
    }

    fn weights<const D: usize>(&self, s: &State<D>, d: &mut Derived<D>, _eos: &[Eos]) {
        d.weight.copy_from_slice(&s.mass);
    }

    fn close<const D: usize>(&self, s: &State<D>, d: &mut Derived<D>, eos: &[Eos]) {
        let (sum, u) = (&d.weight_sum, &d.u);
        let summed = !self.continuity;
        (&mut d.rho, &mut d.pressure, &mut d.sound_speed, &mut d.force_coef)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (rho, p, c, g))| {
                if summed {
                    *rho = sum[i];
                }
                let (pi, ci) = eos[s.material[i] as usize].pressure_and_sound_speed(*rho, u[i]);
                *p = pi;
                *c = ci;
                *g = pi / (*rho * *rho);
            });
    }

    fn output_fields<const D: usize>(&self, _d: &Derived<D>) -> Vec<Output> {
        Vec::new()
    }
}
