//! Artificial viscosity in the signal-velocity form of Monaghan (1997):
//! Π_ij = −(α/2) v_sig w_ij / ρ̄_ij for approaching pairs, with
//! w_ij = v_ij·r_ij/|r_ij| and v_sig = c_i + c_j − β w_ij, limited in shear
//! flows by the Balsara (1995) switch. The pair term is evaluated in the
//! force pass (`sph::force`); as a module it sets each particle's limiter
//! after the density pass.

use super::Module;
use crate::config;
use crate::sph::particles::{Derived, State};
use rayon::prelude::*;

#[derive(Clone, Copy, Debug)]
pub struct Viscosity {
    pub alpha: f64,
    pub beta: f64,
    pub balsara: bool,
}

impl From<&config::Viscosity> for Viscosity {
    fn from(v: &config::Viscosity) -> Self {
        Viscosity {
            alpha: v.alpha,
            beta: v.beta,
            balsara: v.balsara,
        }
    }
}

impl Viscosity {
    /// Balsara factor |∇·v| / (|∇·v| + |∇×v| + 1e-4 c/h); 1 when the switch is off.
    #[inline]
    pub fn limiter(&self, div: f64, curl: f64, c: f64, h: f64) -> f64 {
        if !self.balsara {
            return 1.0;
        }
        let d = div.abs();
        let denom = d + curl + 1e-4 * c / h;
        if denom > 0.0 {
            d / denom
        } else {
            1.0
        }
    }

    /// Signal velocity of a pair; `w` = v_ij·r̂_ij, counted only when approaching.
    #[inline(always)]
    pub fn signal(&self, ci: f64, cj: f64, w: f64) -> f64 {
        ci + cj - self.beta * w.min(0.0)
    }

    /// Π_ij for a pair with `w` < 0 (approaching).
    #[inline(always)]
    pub fn pi(&self, vsig: f64, w: f64, rho_mean: f64, limiter: f64) -> f64 {
        -0.5 * self.alpha * vsig * w / rho_mean * limiter
    }
}

impl<const D: usize> Module<D> for Viscosity {
    fn name(&self) -> &'static str {
        "viscosity"
    }

    fn fields(&self) -> &'static [&'static str] {
        &["av_limiter"]
    }

    fn after_density(&self, s: &State<D>, d: &mut Derived<D>) {
        (&mut d.av_limiter, &d.div_v, &d.curl_v, &d.sound_speed, &s.h)
            .into_par_iter()
            .for_each(|(l, div, curl, c, h)| *l = self.limiter(*div, *curl, *c, *h));
    }
}
