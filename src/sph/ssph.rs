//! Standard SPH: density by kernel summation of the masses, grad-h
//! momentum and energy equations (Springel & Hernquist 2002).

use super::particles::{Derived, State};
use super::Scheme;
use crate::eos::{Eos, EquationOfState};
use rayon::prelude::*;

#[derive(Clone, Debug, Default)]
pub struct Ssph;

impl Scheme for Ssph {
    const NAME: &'static str = "ssph";
    const EVOLVES_DENSITY: bool = false;

    fn weights<const D: usize>(&self, s: &State<D>, d: &mut Derived<D>, _eos: &[Eos]) {
        d.weight.copy_from_slice(&s.mass);
    }

    fn close<const D: usize>(&self, s: &State<D>, d: &mut Derived<D>, eos: &[Eos]) {
        let (sum, f, u) = (&d.weight_sum, &d.grad_h, &d.u);
        (&mut d.rho, &mut d.pressure, &mut d.sound_speed, &mut d.force_coef)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (rho, p, c, g))| {
                *rho = sum[i];
                let (pi, ci) = eos[s.material[i] as usize].pressure_and_sound_speed(*rho, u[i]);
                *p = pi;
                *c = ci;
                *g = f[i] * pi / (*rho * *rho);
            });
    }

    fn output_fields<const D: usize>(&self, _d: &Derived<D>) -> Vec<(&'static str, Vec<f64>)> {
        Vec::new()
    }
}
