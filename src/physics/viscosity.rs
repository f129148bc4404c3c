//! Artificial viscosity in the signal-velocity form of Monaghan (1997):
//! Π_ij = −(α/2) v_sig w_ij / ρ̄_ij for approaching pairs, with
//! w_ij = v_ij·r_ij/|r_ij| and v_sig = c_i + c_j − β w_ij, limited in shear
//! flows by the Balsara (1995) switch. Its pair term is the force pass's
//! [`ForceTerm`]; as a module it sets each particle's limiter after the
//! density pass.

use super::{ForceTerm, Module, Pair, PairSums};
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

/// What the viscosity reads of each particle.
pub struct ViscousFields<'a> {
    mass: &'a [f64],
    /// The density the planar sums see: η for rings.
    rho: &'a [f64],
    sound_speed: &'a [f64],
    limiter: &'a [f64],
}

impl ForceTerm for Viscosity {
    type Fields<'a> = ViscousFields<'a>;

    fn fields<'a, const D: usize>(&self, s: &'a State<D>, d: &'a Derived<D>, rings: bool) -> ViscousFields<'a> {
        ViscousFields {
            mass: &s.mass,
            rho: if rings { &d.rho_sum } else { &d.rho },
            sound_speed: &d.sound_speed,
            limiter: &d.av_limiter,
        }
    }

    /// m_j Π_ij ∇̄W/r for an approaching pair, 0 for a receding one; the
    /// heating of an approaching pair is half its work, Π_ij v_ij·∇̄W.
    #[inline(always)]
    fn pair<const D: usize>(&self, f: &ViscousFields, p: &Pair<D>, sums: &mut PairSums<D>) -> f64 {
        let (c, i, j) = (f.sound_speed, p.i, p.j);
        if p.vdotr < 0.0 {
            let wij = p.vdotr / p.r;
            let vsig = self.signal(c[i], c[j], wij);
            sums.v_signal = sums.v_signal.max(vsig);
            let rho_ij = 0.5 * (f.rho[i] + f.rho[j]);
            let pi = self.pi(vsig, wij, rho_ij, 0.5 * (f.limiter[i] + f.limiter[j]));
            let visc = f.mass[j] * pi * 0.5 * (p.gi + p.gj);
            sums.du += 0.5 * visc * p.vdotr;
            return visc;
        }
        sums.v_signal = sums.v_signal.max(c[i] + c[j]);
        0.0
    }
}
