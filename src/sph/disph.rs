//! Density-independent SPH (Saitoh & Makino 2013; for a general EOS,
//! Hosono, Saitoh & Makino 2013). Each particle carries Y_i = p_i^α m_i/ρ_i;
//! the kernel sum ȳ_i = Σ_j Y_j W_ij(h_i) ≈ p_i^α sets the volume element
//! ΔV_i = Y_i/ȳ_i, so the forces stay smooth across contact discontinuities
//! where the density jumps and the pressure does not. The mass density is
//! evolved with the continuity equation and gives the EOS pressure.
//!
//! Y must stay positive: pressures below a per-material floor `p_min` are
//! raised to it. The floor acts as a small background pressure at free
//! surfaces, so its default is tiny (docs/references.md §6): 1e-8 of the EOS's
//! bulk modulus scale for condensed matter, none for an ideal gas.

use super::particles::{Derived, State};
use super::{Output, Scheme};
use crate::eos::{Eos, EquationOfState};
use rayon::prelude::*;

#[derive(Clone, Debug)]
pub struct Disph {
    pub alpha: f64,
    /// Pressure floor per material (Pa).
    pub floors: Vec<f64>,
}

/// Default pressure floor for a material: 1e-8 of its stiffness.
pub fn default_floor(eos: &Eos) -> f64 {
    const FRACTION: f64 = 1e-8;
    FRACTION * eos.pressure_scale()
}

impl Disph {
    pub fn new(alpha: f64, p_min: Option<f64>, eos: &[Eos]) -> Self {
        Disph {
            alpha,
            floors: eos.iter().map(|e| p_min.unwrap_or_else(|| default_floor(e))).collect(),
        }
    }
}

impl Scheme for Disph {
    const NAME: &'static str = "disph";
    fn evolves_density(&self) -> bool {
        true
    }

    fn weights<const D: usize>(&self, s: &State<D>, d: &mut Derived<D>, eos: &[Eos]) {
        let (rho, u) = (&d.rho, &d.u);
        let alpha = self.alpha;
        d.weight.par_iter_mut().enumerate().for_each(|(i, y)| {
            let m = s.material[i] as usize;
            let p = eos[m].pressure(rho[i], u[i]).max(self.floors[m]);
            let pa = if alpha == 1.0 { p } else { p.powf(alpha) };
            *y = pa * s.mass[i] / rho[i];
        });
    }

    fn close<const D: usize>(&self, s: &State<D>, d: &mut Derived<D>, eos: &[Eos]) {
        let (ybar, u, rho) = (&d.weight_sum, &d.u, &d.rho);
        let exponent = 1.0 / self.alpha - 2.0;
        (&mut d.pressure, &mut d.sound_speed, &mut d.force_coef)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (p, c, g))| {
                let (pi, ci) = eos[s.material[i] as usize].pressure_and_sound_speed(rho[i], u[i]);
                *p = pi;
                *c = ci;
                *g = if exponent == -1.0 {
                    1.0 / ybar[i]
                } else {
                    ybar[i].powf(exponent)
                };
            });
    }

    fn output_fields<const D: usize>(&self, d: &Derived<D>) -> Vec<Output> {
        let smoothed: Vec<f64> = d.weight_sum.iter().map(|y| y.powf(1.0 / self.alpha)).collect();
        vec![
            Output {
                name: "VolumeWeight",
                unit: "Pa^alpha m^3",
                extensive: true,
                values: d.weight.clone(),
            },
            Output {
                name: "SmoothedPressure",
                unit: "Pa",
                extensive: false,
                values: smoothed,
            },
        ]
    }
}
