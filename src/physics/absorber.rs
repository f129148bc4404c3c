//! Sponge layers that absorb outgoing waves: a damping zone whose strength
//! ramps up over the layer, as in SPH wave tanks and seismic grids (Cerjan,
//! Kosloff, Kosloff & Reshef 1985, Geophysics 50, 705). Inside a face, at
//! depth d into a layer of width W, a particle with sound speed c has the
//! rate σ = S (c/W) ξ², ξ = min(d/W, 1), and after each step of length Δt
//! its velocity decays as v ← v e^{−σΔt}. The decay is exact over the step,
//! so the layer sets no time-step limit, and the kinetic energy it takes
//! leaves the scene: the run books it as absorbed. Only the velocity is
//! damped, so the layer reflects part of a wave that is long against it
//! (`workflows/verification/absorbing_1d.ej` measures how much).

use super::{Module, StepEnd};
use crate::config::{Absorbing, Face};
use crate::sph::particles::{Derived, State};
use crate::tree::space::dot;
use rayon::prelude::*;

/// S: the least reflection of a pulse a sixth of the layer wide, among
/// S = 3 to 25 and ramps ξ, ξ² and ξ³ (docs/engine.md).
pub const STRENGTH: f64 = 6.0;

#[derive(Clone, Debug)]
pub struct Absorber<const D: usize> {
    faces: Vec<Face>,
    width: f64,
}

impl<const D: usize> Absorber<D> {
    pub fn new(a: &Absorbing) -> Self {
        Absorber {
            faces: a.faces.clone(),
            width: a.width,
        }
    }

    /// ξ² at `x`: 0 outside every layer, 1 at and beyond a face; the
    /// deepest layer counts where layers meet in a corner.
    pub fn profile(&self, x: &[f64; D]) -> f64 {
        let xi = self.faces.iter().fold(0.0f64, |xi, f| {
            let depth = if f.upper {
                x[f.axis] - (f.at - self.width)
            } else {
                f.at + self.width - x[f.axis]
            };
            xi.max((depth / self.width).clamp(0.0, 1.0))
        });
        xi * xi
    }

    /// The factor e^{−σΔt} by which the velocity of a particle at `x`
    /// with sound speed `c` decays over `dt`; `None` outside the layers.
    pub fn decay(&self, x: &[f64; D], c: f64, dt: f64) -> Option<f64> {
        let sigma = STRENGTH * c / self.width * self.profile(x);
        (sigma > 0.0).then(|| (-sigma * dt).exp())
    }
}

impl<const D: usize> Module<D> for Absorber<D> {
    fn name(&self) -> &'static str {
        "absorbing_layers"
    }

    /// Damps the velocities in the layers over the step just taken,
    /// booking the kinetic energy the layers take.
    fn after_step(&self, s: &mut State<D>, d: &Derived<D>, step: &mut StepEnd) {
        let (c, dt) = (&d.sound_speed, step.dt);
        let taken = crate::parallel::accumulate(s.len(), |i| {
            self.decay(&s.pos[i], c[i], dt).map_or(0.0, |keep| {
                0.5 * s.mass[i] * (1.0 - keep * keep) * dot(&s.vel[i], &s.vel[i])
            })
        });
        step.book.absorbed += step.comm.exact_sum(taken);
        (&mut s.vel, &s.pos, c).into_par_iter().for_each(|(v, x, &c)| {
            if let Some(keep) = self.decay(x, c, dt) {
                *v = v.map(|v| v * keep);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool() -> Absorber<2> {
        Absorber::new(&Absorbing {
            width: 2.0,
            faces: vec![
                Face {
                    axis: 0,
                    upper: true,
                    at: 10.0,
                },
                Face {
                    axis: 1,
                    upper: false,
                    at: -10.0,
                },
            ],
        })
    }

    /// Zero inside, a quadratic ramp across each layer, one at and beyond
    /// the faces, and the deeper layer in the corner.
    #[test]
    fn the_profile_ramps_quadratically_across_each_layer() {
        let a = pool();
        assert_eq!(a.profile(&[7.9, -7.9]), 0.0);
        assert_eq!(a.profile(&[9.0, 0.0]), 0.25);
        assert_eq!(a.profile(&[0.0, -9.5]), 0.5625);
        assert_eq!(a.profile(&[10.0, 0.0]), 1.0);
        assert_eq!(a.profile(&[12.0, 0.0]), 1.0);
        assert_eq!(a.profile(&[9.0, -9.5]), 0.5625);
    }

    /// The decay follows σ = S (c/W) ξ², and there is none outside.
    #[test]
    fn the_velocity_decays_at_the_layers_rate() {
        let a = pool();
        assert_eq!(a.decay(&[0.0, 0.0], 3.0, 0.1), None);
        let keep = a.decay(&[9.0, 0.0], 3.0, 0.1).expect("in the layer");
        assert_eq!(keep, (-STRENGTH * 3.0 / 2.0 * 0.25 * 0.1f64).exp());
    }
}
