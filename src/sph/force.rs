//! The force pass: pairwise-antisymmetric momentum and energy equations in
//! the shared form of the module docs, plus artificial viscosity. Each pair
//! is evaluated from both sides with the same symmetric expression, so the
//! forces cancel exactly and sums run in a fixed (Morton) order.

use super::particles::{Derived, State};
use super::viscosity::Viscosity;
use crate::kernel::{Factors, Kernel};
use crate::tree::space::dot;
use crate::tree::{entry, Neighbours, Space};
use rayon::prelude::*;

/// Writes `s.acc`, `s.du` and `d.v_signal` (and `s.drho` where density is
/// evolved) of the particles in `active`, reading their neighbours
/// wherever they are.
pub fn pass<const D: usize, K: Kernel<D>>(
    space: &Space<D>,
    nb: &Neighbours,
    s: &mut State<D>,
    d: &mut Derived<D>,
    av: Viscosity,
    evolve_density: bool,
    active: std::ops::Range<usize>,
) {
    let factors: Vec<Factors> = s.h.par_iter().map(|&h| K::factors(h)).collect();
    let inputs = Inputs {
        pos: &s.pos,
        factors: &factors,
        mass: &s.mass,
        weight: &d.weight,
        coef: &d.force_coef,
        grad_h: &d.grad_h,
        vel: &d.vel,
        rho: &d.rho,
        ring: &d.ring,
        sound_speed: &d.sound_speed,
        limiter: &d.av_limiter,
    };
    let (hoop, weight_sum) = (&d.hoop, &d.weight_sum);
    (&mut s.acc, &mut s.du, &mut d.v_signal)
        .into_par_iter()
        .enumerate()
        .for_each(|(i, (acc, du, vsig))| {
            if !active.contains(&i) {
                return;
            }
            (*acc, *du, *vsig) = pair_sums::<D, K>(space, i, nb.of(i), &inputs, av);
            if hoop[i] != 0.0 {
                // Axisymmetric hoop term (`sph::geometry`): P ΔV / m =
                // g w̄ w / m in either scheme.
                let p = &inputs;
                let f = p.coef[i] * weight_sum[i] * p.weight[i] / p.mass[i] * hoop[i];
                acc[0] += f;
                *du -= f * p.vel[i][0];
            }
        });
    if evolve_density {
        // Continuity: dρ/dt = −ρ ∇·v.
        (&mut s.drho[active.clone()], &d.rho[active.clone()], &d.div_v[active])
            .into_par_iter()
            .for_each(|(dr, rho, div)| *dr = -rho * div);
    }
}

/// What the force pass reads.
struct Inputs<'a, const D: usize> {
    pos: &'a [[f64; D]],
    factors: &'a [Factors],
    mass: &'a [f64],
    weight: &'a [f64],
    coef: &'a [f64],
    grad_h: &'a [f64],
    vel: &'a [[f64; D]],
    rho: &'a [f64],
    /// Ring factor: ρ · ring is the density the planar sums see.
    ring: &'a [f64],
    sound_speed: &'a [f64],
    limiter: &'a [f64],
}

#[inline]
fn pair_sums<const D: usize, K: Kernel<D>>(
    space: &Space<D>,
    i: usize,
    nbrs: &[u32],
    p: &Inputs<D>,
    av: Viscosity,
) -> ([f64; D], f64, f64) {
    let (pos, mass, w, g, vel, corr) = (p.pos, p.mass, p.weight, p.coef, p.vel, p.grad_h);
    let (rho, c, lim) = (p.rho, p.sound_speed, p.limiter);
    let fi = p.factors[i];
    let support_i = fi.support;
    let mut acc = [0.0; D];
    let mut du_pressure = 0.0;
    let mut du_visc = 0.0;
    let mut vsig_max = 2.0 * c[i];
    for &e in nbrs {
        let (j, image) = entry(e);
        let dx = space.separation(&pos[i], &space.image(&pos[j], image));
        let r2 = dot(&dx, &dx);
        let fj = &p.factors[j];
        let support_j = fj.support;
        if r2 == 0.0 || (r2 >= support_i * support_i && r2 >= support_j * support_j) {
            continue;
        }
        let r = r2.sqrt();
        let inv_r = 1.0 / r;
        let gi = K::dw_dr_with(r, &fi) * inv_r;
        let gj = K::dw_dr_with(r, fj) * inv_r;
        let vj = Space::<D>::image_vector(&vel[j], image);
        let mut dv = [0.0; D];
        for a in 0..D {
            dv[a] = vel[i][a] - vj[a];
        }
        let vdotr = dot(&dv, &dx);
        // Pressure (or DISPH volume) terms, with the grad-h corrections:
        // T_ij = w_i g_i (w_j − c_i m_j) ∇W(h_i) + w_j g_j (w_i − c_j m_i) ∇W(h_j).
        let ai = g[i] * (w[j] - corr[i] * mass[j]);
        let aj = g[j] * (w[i] - corr[j] * mass[i]);
        let pair = w[i] * ai * gi + w[j] * aj * gj;
        du_pressure += ai * gi * vdotr;
        // Viscosity for approaching pairs.
        let mut visc = 0.0;
        if vdotr < 0.0 {
            let wij = vdotr / r;
            let vsig = av.signal(c[i], c[j], wij);
            vsig_max = vsig_max.max(vsig);
            let rho_ij = 0.5 * (rho[i] * p.ring[i] + rho[j] * p.ring[j]);
            let pi = av.pi(vsig, wij, rho_ij, 0.5 * (lim[i] + lim[j]));
            visc = mass[j] * pi * 0.5 * (gi + gj);
            du_visc += 0.5 * visc * vdotr;
        } else {
            vsig_max = vsig_max.max(c[i] + c[j]);
        }
        let scale = pair / mass[i] + visc;
        for a in 0..D {
            acc[a] -= scale * dx[a];
        }
    }
    let du = w[i] / mass[i] * du_pressure + du_visc;
    (acc, du, vsig_max)
}
