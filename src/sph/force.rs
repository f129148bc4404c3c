//! The force pass: pairwise-antisymmetric momentum and energy equations in
//! the shared form of the module docs, plus a module's pair term (the
//! artificial viscosity) through [`ForceTerm`]. Each pair is evaluated from
//! both sides with the same symmetric expression, so the forces cancel
//! exactly and sums run in a fixed (Morton) order.

use super::geometry::{RingKernel, RingPair};
use super::particles::{Derived, State};
use crate::kernel::{Factors, Kernel};
use crate::physics::{ForceTerm, Pair, PairSums};
use crate::tree::space::dot;
use crate::tree::{entry, Neighbours, Space};
use rayon::prelude::*;

/// Writes `s.acc`, `s.du` and `d.v_signal` (and `s.drho` where density is
/// evolved) of the particles in `active`, reading their neighbours
/// wherever they are. With `rings` (axisymmetric runs) the scheme's terms
/// come from the ring kernel and the grad-h and pair terms from the
/// planar kernel with images, the one h follows.
#[allow(clippy::too_many_arguments)]
pub fn pass<const D: usize, K: Kernel<D>, T: ForceTerm>(
    space: &Space<D>,
    nb: &Neighbours,
    s: &mut State<D>,
    d: &mut Derived<D>,
    term: T,
    evolve_density: bool,
    rings: Option<&RingKernel>,
    active: std::ops::Range<usize>,
) {
    // The outputs leave the state while the pass reads it; nothing is
    // allocated or copied.
    let mut acc = std::mem::take(&mut s.acc);
    let mut du = std::mem::take(&mut s.du);
    let mut v_signal = std::mem::take(&mut d.v_signal);
    let factors: Vec<Factors> = s.h.par_iter().map(|&h| K::factors(h)).collect();
    let inputs = Inputs {
        pos: &s.pos,
        factors: &factors,
        mass: &s.mass,
        weight: &d.weight,
        coef: &d.force_coef,
        grad_h: &d.grad_h,
        vel: &d.vel,
        sound_speed: &d.sound_speed,
    };
    let fields = term.fields(&*s, &*d, rings.is_some());
    (&mut acc, &mut du, &mut v_signal)
        .into_par_iter()
        .enumerate()
        .for_each(|(i, (acc, du, vsig))| {
            if !active.contains(&i) {
                return;
            }
            let t = (&term, &fields);
            (*acc, *du, *vsig) = match rings {
                None => pair_sums::<D, K, T>(space, i, nb.of(i), &inputs, t),
                Some(k) => ring_pair_sums::<D, K, T>(space, k, i, nb.of(i), &inputs, t),
            };
        });
    drop(fields);
    (s.acc, s.du, d.v_signal) = (acc, du, v_signal);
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
    sound_speed: &'a [f64],
}

/// The pair term and the fields it reads.
type Term<'a, 'f, T> = (&'a T, &'a <T as ForceTerm>::Fields<'f>);

#[inline]
fn pair_sums<const D: usize, K: Kernel<D>, T: ForceTerm>(
    space: &Space<D>,
    i: usize,
    nbrs: &[u32],
    p: &Inputs<D>,
    (term, fields): Term<T>,
) -> ([f64; D], f64, f64) {
    let (pos, mass, w, g, vel, corr) = (p.pos, p.mass, p.weight, p.coef, p.vel, p.grad_h);
    let c = p.sound_speed;
    let fi = p.factors[i];
    let support_i = fi.support;
    let mut acc = [0.0; D];
    let mut du_pressure = 0.0;
    let mut sums = PairSums::new(c[i]);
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
        let extra = term.pair(fields, &Pair::new((i, j, image), dx, dv, vdotr, r, (gi, gj)), &mut sums);
        let scale = pair / mass[i] + extra;
        for a in 0..D {
            acc[a] -= scale * dx[a];
        }
    }
    if T::NON_CENTRAL {
        for a in 0..D {
            acc[a] += sums.acc[a];
        }
    }
    let du = w[i] / mass[i] * du_pressure + sums.du;
    (acc, du, sums.v_signal)
}

/// `pair_sums` for rings (`sph::geometry`). From the Lagrangian with the
/// ring-kernel sums w̄_i and h set by the planar number density n_i, the
/// force on i is
///   m_i a_i = −Σ_j [w_i g_i w_j ∇_i K_ij(h_i) + w_j g_j w_i ∇_i K_ji(h_j)]
///             − w_i² g_i ∇_i K_ii(h_i)
///             + Σ_j [w_i g_i c_i ∇_i W_ij(h_i) + w_j g_j c_j ∇_i W_ij(h_j)],
/// the first sum over the rings, the last over rings and images, and
/// m_i du_i/dt = w_i g_i dw̄_i/dt, so energy is conserved exactly.
#[inline]
fn ring_pair_sums<const D: usize, K: Kernel<D>, T: ForceTerm>(
    space: &Space<D>,
    k: &RingKernel,
    i: usize,
    nbrs: &[u32],
    p: &Inputs<D>,
    (term, fields): Term<T>,
) -> ([f64; D], f64, f64) {
    let (pos, mass, w, g, vel, corr) = (p.pos, p.mass, p.weight, p.coef, p.vel, p.grad_h);
    let c = p.sound_speed;
    let fi = p.factors[i];
    let ri = pos[i][0];
    let own = w[i] * g[i];
    // The ring's own term: K_ii depends on r_i.
    let s0 = k.at(&RingPair::new(0.0, 0.0, 0.0, ri, ri), fi.support, fi.inv_support);
    let self_r = own * w[i] * (s0.dri + s0.drj);
    let mut force = [0.0; D];
    let mut acc_extra = [0.0; D];
    force[0] = -self_r;
    let mut dw_dt = w[i] * (s0.dri + s0.drj) * vel[i][0];
    let mut sums = PairSums::new(c[i]);
    for &e in nbrs {
        let (j, image) = entry(e);
        let dx = space.separation(&pos[i], &space.image(&pos[j], image));
        let r2 = dot(&dx, &dx);
        let fj = &p.factors[j];
        if r2 == 0.0 || (r2 >= fi.support * fi.support && r2 >= fj.support * fj.support) {
            continue;
        }
        let r = r2.sqrt();
        let gi = K::dw_dr_with(r, &fi) / r;
        let gj = K::dw_dr_with(r, fj) / r;
        let vj = Space::<D>::image_vector(&vel[j], image);
        let mut dv = [0.0; D];
        for a in 0..D {
            dv[a] = vel[i][a] - vj[a];
        }
        let vdotr = dot(&dv, &dx);
        // Grad-h terms, along the planar separation.
        let ch = own * corr[i] * gi + w[j] * g[j] * corr[j] * gj;
        dw_dt -= corr[i] * gi * vdotr;
        let extra = term.pair(fields, &Pair::new((i, j, image), dx, dv, vdotr, r, (gi, gj)), &mut sums);
        for a in 0..D {
            force[a] += ch * dx[a];
            acc_extra[a] -= extra * dx[a];
        }
        if image == 0 {
            let rj = pos[j][0];
            let pair = RingPair::new(dx[0], dx[1], r, ri, rj);
            let si = k.at(&pair, fi.support, fi.inv_support);
            let sj = k.at(&pair, fj.support, fj.inv_support);
            let (a, b) = (own * w[j], w[j] * g[j] * w[i]);
            force[0] -= a * si.dri + b * sj.dri;
            force[1] -= a * si.dzi + b * sj.dzi;
            dw_dt += w[j] * (si.dri * vel[i][0] + si.drj * vel[j][0] + si.dzi * dv[1]);
        }
    }
    if T::NON_CENTRAL {
        for a in 0..D {
            acc_extra[a] += sums.acc[a];
        }
    }
    let acc = std::array::from_fn(|a| force[a] / mass[i] + acc_extra[a]);
    (acc, own * dw_dt / mass[i] + sums.du, sums.v_signal)
}
