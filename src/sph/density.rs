//! The density pass: each particle's smoothing length is iterated to
//! consistency with its mass density, h = η (m_i / ρ̄_i)^(1/D), by a
//! safeguarded Newton iteration; then the scheme's kernel sum w̄_i, the
//! grad-h correction, ∇·v and |∇×v|.
//!
//! With h set by the mass density and sums taken over weights w (the mass
//! in SSPH, Y in DISPH), the grad-h terms of the equations of motion take
//! the form of Hopkins (2013, eq. 8): each pair carries
//! (w_j − c_i m_j) with c_i = (h_i / (D ρ̄_i)) (∂w̄_i/∂h_i) / Ω_i and
//! Ω_i = 1 + (h_i / (D ρ̄_i)) ∂ρ̄_i/∂h_i. For SSPH this reduces to the
//! familiar factor f_i = 1/Ω_i = 1 − c_i.

use super::geometry::{RingKernel, RingPair};
use super::particles::{Derived, State};
use super::Failure;
use crate::kernel::Kernel;
use crate::tree::space::dot;
use crate::tree::{entry, Neighbours, Space};
use rayon::prelude::*;

/// Settings of the smoothing-length iteration.
#[derive(Clone, Copy, Debug)]
pub struct Smoothing {
    pub eta: f64,
    pub h_min: f64,
    pub h_max: f64,
}

const MAX_ITER: usize = 60;
const TOLERANCE: f64 = 1e-6;

/// Result of the pass for the particles whose support outgrew their
/// neighbour-list radius: they need longer lists.
#[derive(Debug)]
pub struct Overflow(pub Vec<usize>);

/// Runs the pass for the particles in `active` (all of them in a run on
/// one process; a part's own particles when its halo surrounds them, see
/// `parallel::decomposition`). On return their `s.h`, `d.rho_sum`,
/// `d.weight_sum`, `d.grad_h`, `d.div_v` and `d.curl_v` hold the new
/// values (and `d.rho_rings` in axisymmetric runs), unless some particles
/// overflowed; the others are untouched.
///
/// In axisymmetric runs (`rings`) h follows the planar number density n
/// over the particles and their images (ρ̄ is n there, m_j is 1 in the
/// grad-h terms), while the scheme's sums w̄ are taken with the ring kernel
/// over the rings themselves (`sph::geometry`): c_i = (h_i/(2 n_i))
/// (∂w̄_i/∂h_i) / Ω_i, and the divergence is −(dρ_i/dt)/ρ_i of the
/// ring-summed mass density. `d.rho_sum` holds the planar mass sum η.
pub fn pass<const D: usize, K: Kernel<D>>(
    space: &Space<D>,
    nb: &Neighbours,
    s: &mut State<D>,
    d: &mut Derived<D>,
    set: Smoothing,
    rings: Option<&RingKernel>,
    active: std::ops::Range<usize>,
) -> Result<Result<(), Overflow>, Failure> {
    let (pos, mass) = (&s.pos, &s.mass);
    let (w, vel, radius) = (&d.weight, &d.vel, &d.search_radius);
    // SSPH's weights are the masses: the weighted sums are the mass sums.
    let masses = w == mass;
    let outputs = (
        &mut s.h,
        (&mut d.rho_sum, &mut d.rho_rings),
        &mut d.weight_sum,
        &mut d.grad_h,
        &mut d.div_v,
        &mut d.curl_v,
        &mut d.neighbour_count,
    );
    // Results go straight into the arrays; only problems are collected.
    let problems: Vec<(bool, Failure)> = outputs
        .into_par_iter()
        .enumerate()
        .map_init(
            Local::<D>::default,
            |local, (i, (h_out, (rho_out, rings_out), sum_out, c_out, div_out, curl_out, count_out))| {
                if !active.contains(&i) {
                    return None;
                }
                local.gather(space, pos, i, nb.of(i), radius[i]);
                // Rings follow the planar number density, with images: h is
                // then that of the lattice up to the axis, whatever the
                // rings' masses (`sph::geometry`).
                let solved = match rings {
                    None => solve_h::<D, K>(*h_out, mass[i], local, |j| mass[j], radius[i], set, i),
                    Some(_) => solve_h::<D, K>(*h_out, 1.0, local, |_| 1.0, radius[i], set, i),
                };
                let (h, rho, drho) = match solved {
                    Ok(v) => v,
                    Err(e) => return Some(e),
                };
                let ring = rings.map(|k| ring_sums(k, i, h, local, pos, (w, mass, vel), masses));
                let (sum, dsum) = match &ring {
                    Some(r) => (r.weight, r.weight_dh),
                    None if masses => (rho, drho),
                    None => weighted_sums::<D, K>(h, w[i], local, |j| w[j]),
                };
                let scale = h / (D as f64 * rho);
                let omega = 1.0 + scale * drho;
                let c = scale * dsum / omega;
                if !(omega.is_finite() && omega > 0.0 && c.is_finite()) {
                    let reason = "the smoothing-length correction is not positive";
                    return Some((
                        false,
                        Failure {
                            index: i,
                            quantity: "grad-h factor",
                            value: omega,
                            reason,
                        },
                    ));
                }
                let (div, curl) = match rings {
                    None => div_curl::<D, K>(i, h, local, vel, |j| mass[j]),
                    Some(_) => div_curl::<D, K>(i, h, local, vel, |_| 1.0),
                };
                let norm = 1.0 / (omega * rho);
                let (div, areal) = match &ring {
                    // dρ/dt = (rate at fixed h) − c_m dn/dt, dn/dt = −div;
                    // the viscosity takes the planar mass sum η.
                    Some(r) => {
                        *rings_out = r.mass;
                        let areal = weighted_sums::<D, K>(h, mass[i], local, |j| mass[j]).0;
                        (-(r.rate + scale * r.mass_dh / omega * div) / r.mass, areal)
                    }
                    None => (norm * div, rho),
                };
                let curl = norm * curl;
                (*h_out, *rho_out, *sum_out, *c_out, *div_out, *curl_out) = (h, areal, sum, c, div, curl);
                let support = K::support(h);
                *count_out = 1 + local.r.iter().filter(|&&r| r < support).count() as u32;
                None
            },
        )
        .flatten()
        .collect();
    if let Some((_, failure)) = problems.iter().find(|(overflow, _)| !overflow) {
        return Err(failure.clone());
    }
    if problems.is_empty() {
        if d.columns.has(VELOCITY_GRADIENT) {
            velocity_gradient::<D, K>(space, nb, s, d, rings.is_some(), active);
        }
        Ok(Ok(()))
    } else {
        Ok(Err(Overflow(problems.into_iter().map(|(_, f)| f.index).collect())))
    }
}

/// The field of `Derived` the pass fills with the velocity gradient
/// ∂v_a/∂x_b (row-major, D × D per particle) when a module declares it.
pub const VELOCITY_GRADIENT: &str = "velocity_gradient";

/// The velocity gradient of the particles in `active`, in the standard SPH
/// estimate (Libersky & Petschek 1991)
///   ∂v_a/∂x_b |_i = −(1/ρ̄_i) Σ_j m_j (v_i − v_j)_a ∂W_ij(h_i)/∂x_i,b,
/// exact for a linear field on a lattice, with ρ̄ the summed mass density.
/// Rings take the planar gradient with unit weights and the planar number
/// density n_i = Σ_j W_ij(h_i) (particles and images, self included) in
/// place of m_j and ρ̄_i: n is as uniform across the axis as the lattice,
/// where the rings' masses and η are not, so a field linear in (r, z)
/// stays exact next to the axis.
fn velocity_gradient<const D: usize, K: Kernel<D>>(
    space: &Space<D>,
    nb: &Neighbours,
    s: &State<D>,
    d: &mut Derived<D>,
    rings: bool,
    active: std::ops::Range<usize>,
) {
    let (pos, mass, h) = (&s.pos, &s.mass, &s.h);
    let (vel, rho) = (&d.vel, &d.rho_sum);
    let out = d.columns.get_mut(VELOCITY_GRADIENT);
    let weight = |j: usize| if rings { 1.0 } else { mass[j] };
    out.par_chunks_mut(D * D).enumerate().for_each(|(i, l)| {
        if !active.contains(&i) {
            return;
        }
        let f = K::factors(h[i]);
        let (mut sum, mut n) = ([[0.0; D]; D], K::w(0.0, h[i]));
        for &e in nb.of(i) {
            let (j, image) = entry(e);
            let dx = space.separation(&pos[i], &space.image(&pos[j], image));
            let r = dot(&dx, &dx).sqrt();
            if r >= f.support || r == 0.0 {
                continue;
            }
            let (w, dw) = K::w_dw_with(r, &f);
            n += w;
            let g = weight(j) * dw / r;
            let vj = Space::<D>::image_vector(&vel[j], image);
            for a in 0..D {
                let dv = g * (vel[i][a] - vj[a]);
                for b in 0..D {
                    sum[a][b] += dv * dx[b];
                }
            }
        }
        let norm = -1.0 / if rings { n } else { rho[i] };
        for a in 0..D {
            for b in 0..D {
                l[a * D + b] = norm * sum[a][b];
            }
        }
    });
}

/// One particle's neighbours within its search radius, with their
/// separations and distances, gathered once and reused by every sum.
#[derive(Default)]
struct Local<const D: usize> {
    j: Vec<u32>,
    /// The mirror image each neighbour is seen in (0: itself).
    image: Vec<u32>,
    r: Vec<f64>,
    dx: Vec<[f64; D]>,
}

impl<const D: usize> Local<D> {
    fn gather(&mut self, space: &Space<D>, pos: &[[f64; D]], i: usize, nbrs: &[u32], radius: f64) {
        self.j.clear();
        self.image.clear();
        self.r.clear();
        self.dx.clear();
        let r2max = radius * radius;
        for &e in nbrs {
            let (j, image) = entry(e);
            let dx = space.separation(&pos[i], &space.image(&pos[j], image));
            let r2 = dot(&dx, &dx);
            if r2 < r2max {
                self.j.push(j as u32);
                self.image.push(image);
                self.r.push(r2.sqrt());
                self.dx.push(dx);
            }
        }
    }
}

/// Σ_j w_j W and Σ_j w_j ∂W/∂h, self term included.
#[inline]
fn weighted_sums<const D: usize, K: Kernel<D>>(
    h: f64,
    mi: f64,
    local: &Local<D>,
    m: impl Fn(usize) -> f64,
) -> (f64, f64) {
    let f = K::factors(h);
    let mut sum = mi * K::w(0.0, h);
    let mut dsum = mi * K::dw_dh(0.0, h);
    let inv_h = 1.0 / h;
    for (&j, &r) in local.j.iter().zip(&local.r) {
        if r < f.support {
            let (wk, dwdr) = K::w_dw_with(r, &f);
            let mj = m(j as usize);
            sum += mj * wk;
            dsum -= mj * (D as f64 * wk + r * dwdr) * inv_h;
        }
    }
    (sum, dsum)
}

/// A ring's sums with the ring kernel at its h: the scheme's w̄ and the
/// mass density with their h-derivatives, and the mass density's rate of
/// change at fixed h.
struct RingSums {
    weight: f64,
    weight_dh: f64,
    mass: f64,
    mass_dh: f64,
    rate: f64,
}

/// Sums over the rings themselves (not their images), own ring included.
/// `fields` are the weights, masses and predicted velocities.
fn ring_sums<const D: usize>(
    k: &RingKernel,
    i: usize,
    h: f64,
    local: &Local<D>,
    pos: &[[f64; D]],
    fields: (&[f64], &[f64], &[[f64; D]]),
    masses: bool,
) -> RingSums {
    let (w, m, vel) = fields;
    let gamma = k.gamma();
    let support = gamma * h;
    let inv_support = 1.0 / support;
    let ri = pos[i][0];
    let own = k.at(&RingPair::new(0.0, 0.0, 0.0, ri, ri), support, inv_support);
    let mut out = RingSums {
        weight: 0.0,
        weight_dh: 0.0,
        mass: m[i] * own.w,
        mass_dh: m[i] * own.dsupport * gamma,
        rate: m[i] * (own.dri + own.drj) * vel[i][0],
    };
    if !masses {
        out.weight = w[i] * own.w;
        out.weight_dh = w[i] * own.dsupport * gamma;
    }
    for (((&j, &image), &r), dx) in local.j.iter().zip(&local.image).zip(&local.r).zip(&local.dx) {
        if image != 0 || r >= support {
            continue;
        }
        let j = j as usize;
        let s = k.at(&RingPair::new(dx[0], dx[1], r, ri, pos[j][0]), support, inv_support);
        out.mass += m[j] * s.w;
        out.mass_dh += m[j] * s.dsupport * gamma;
        out.rate += m[j] * (s.dri * vel[i][0] + s.drj * vel[j][0] + s.dzi * (vel[i][1] - vel[j][1]));
        if !masses {
            out.weight += w[j] * s.w;
            out.weight_dh += w[j] * s.dsupport * gamma;
        }
    }
    if masses {
        out.weight = out.mass;
        out.weight_dh = out.mass_dh;
    }
    out
}

/// Solves h^D ρ̄(h) = m_i η^D, keeping the support within `radius`; returns
/// h with ρ̄ and ∂ρ̄/∂h there. On convergence the last evaluated h is kept
/// (it is within the tolerance), so its sums need no extra pass.
#[allow(clippy::too_many_arguments)]
fn solve_h<const D: usize, K: Kernel<D>>(
    h0: f64,
    wi: f64,
    local: &Local<D>,
    w: impl Fn(usize) -> f64 + Copy,
    radius: f64,
    set: Smoothing,
    i: usize,
) -> Result<(f64, f64, f64), (bool, Failure)> {
    let dim = D as i32;
    let target = wi * set.eta.powi(dim);
    let h_cap = (radius / K::GAMMA).min(set.h_max);
    let residual = |h: f64| {
        let (sum, dsum) = weighted_sums::<D, K>(h, wi, local, w);
        let hd = h.powi(dim);
        (sum * hd - target, dsum * hd + D as f64 * sum * hd / h, sum, dsum)
    };
    let at = |h: f64| {
        let (sum, dsum) = weighted_sums::<D, K>(h, wi, local, w);
        (h, sum, dsum)
    };
    let (mut lo, mut hi) = (set.h_min, f64::INFINITY);
    let mut h = h0.clamp(set.h_min, h_cap);
    for _ in 0..MAX_ITER {
        let (f, df, sum, dsum) = residual(h);
        if f < 0.0 {
            lo = lo.max(h);
        } else {
            hi = hi.min(h);
        }
        let mut next = if df > 0.0 { h - f / df } else { h * 1.26 };
        // Keep Newton inside the bracket and within a factor per step.
        next = next.clamp(0.7 * h, 1.4 * h);
        if next <= lo || next >= hi {
            next = if hi.is_finite() {
                0.5 * (lo.max(set.h_min) + hi)
            } else {
                1.26 * h
            };
        }
        if next >= h_cap {
            if residual(h_cap).0 < 0.0 {
                // The solution lies beyond the cap: clamp at h_max, or ask
                // for a longer neighbour list.
                if h_cap >= set.h_max {
                    return Ok(at(set.h_max));
                }
                return Err((
                    true,
                    Failure {
                        index: i,
                        quantity: "h",
                        value: h,
                        reason: "support outgrew the neighbour search",
                    },
                ));
            }
            hi = hi.min(h_cap);
            next = 0.5 * (lo.max(set.h_min) + hi);
        }
        if next <= set.h_min {
            return Ok(at(set.h_min));
        }
        if (next - h).abs() <= TOLERANCE * h {
            return Ok((h, sum, dsum));
        }
        h = next;
    }
    Err((
        false,
        Failure {
            index: i,
            quantity: "h",
            value: h,
            reason: "the smoothing length did not converge",
        },
    ))
}

/// The raw sums of the velocity derivatives, −Σ_j m_j v_ij·∇W_ij(h_i) and
/// |Σ_j m_j v_ij × ∇W_ij(h_i)|, normalised by the caller, e.g.
/// ∇·v_i = −(1/(Ω_i ρ̄_i)) Σ_j m_j v_ij·∇W_ij. Mass-weighted in
/// both schemes: the continuity equation of DISPH then conserves mass
/// across shocks, which a pressure-weighted estimate does not where the
/// pressure jumps by orders of magnitude.
#[inline]
fn div_curl<const D: usize, K: Kernel<D>>(
    i: usize,
    h: f64,
    local: &Local<D>,
    vel: &[[f64; D]],
    mass: impl Fn(usize) -> f64,
) -> (f64, f64) {
    let f = K::factors(h);
    let mut div = 0.0;
    let mut curl = [0.0f64; 3];
    for (((&j, &image), &r), dx) in local.j.iter().zip(&local.image).zip(&local.r).zip(&local.dx) {
        if r >= f.support || r == 0.0 {
            continue;
        }
        let j = j as usize;
        let g = mass(j) * K::dw_dr_with(r, &f) / r;
        let vj = Space::<D>::image_vector(&vel[j], image);
        let mut dv = [0.0; D];
        for a in 0..D {
            dv[a] = vel[i][a] - vj[a];
        }
        div += g * dot(&dv, dx);
        // (v_ij × r_ij); D is a compile-time constant here.
        if D == 2 {
            curl[2] += g * (dv[0] * dx[1] - dv[1] * dx[0]);
        } else if D == 3 {
            curl[0] += g * (dv[1] * dx[2] - dv[2] * dx[1]);
            curl[1] += g * (dv[2] * dx[0] - dv[0] * dx[2]);
            curl[2] += g * (dv[0] * dx[1] - dv[1] * dx[0]);
        }
    }
    (-div, (curl[0] * curl[0] + curl[1] * curl[1] + curl[2] * curl[2]).sqrt())
}
