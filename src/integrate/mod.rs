//! Kick–drift–kick leapfrog with a global time step:
//!   v_{n+½} = v_n + a_n Δt/2,  x_{n+1} = x_n + v_{n+½} Δt,
//!   forces at x_{n+1} with the predicted v_n + a_n Δt (and u, ρ alike),
//!   v_{n+1} = v_{n+½} + a_{n+1} Δt/2.
//! The time step is the CFL condition on the signal velocity,
//! Δt = C H_i / v_sig,i, an acceleration limit Δt = C √(H_i/|a_i|), and a
//! volume-change limit Δt = 1/(2|∇·v_i|): in violent expansion (a splash,
//! spall) the signal velocity falls while ∇·v does not, and without it the
//! evolved or predicted density of a particle can overshoot below zero.
//! Where the internal energy falls, Δt = 0.3 (u + u_c)/|du/dt| keeps one
//! step from taking it below zero; u_c is 1 % of c0² for condensed matter
//! (whose cold energies may dip slightly below 0) and 0 for gases. For an
//! ideal gas this is weaker than the volume-change limit; it binds only in
//! violent, cavitating expansion. Absorbing layers (`physics::absorber`)
//! damp the state after each step.

use crate::sph::particles::{Derived, State};
use crate::tree::space::dot;
use crate::tree::Space;
use rayon::prelude::*;

/// Half kick of velocity, energy, (where evolved) density and the
/// modules' evolved fields.
pub fn kick<const D: usize>(s: &mut State<D>, half_dt: f64, evolve_density: bool) {
    (&mut s.vel, &s.acc).into_par_iter().for_each(|(v, a)| {
        for k in 0..D {
            v[k] += a[k] * half_dt;
        }
    });
    (&mut s.u, &s.du).into_par_iter().for_each(|(u, du)| *u += du * half_dt);
    if evolve_density {
        (&mut s.rho, &s.drho)
            .into_par_iter()
            .for_each(|(rho, dr)| *rho += dr * half_dt);
    }
    s.columns.kick(half_dt);
}

/// Drift positions with the half-step velocities, wrapping periodic axes
/// and reflecting particles that crossed a mirror plane, with the fields
/// of theirs that reflection changes (`sph::arrays::Parity`).
pub fn drift<const D: usize>(s: &mut State<D>, dt: f64, space: &Space<D>) {
    let mirrors = space.mirror_axes() != 0;
    let reflected: Vec<(usize, u32)> = (&mut s.pos, &mut s.vel, &mut s.acc)
        .into_par_iter()
        .enumerate()
        .filter_map(|(i, (x, v, a))| {
            for k in 0..D {
                x[k] += v[k] * dt;
            }
            space.wrap(x);
            let mask = if mirrors { space.reflect(x, v, a) } else { 0 };
            (mask != 0).then_some((i, mask))
        })
        .collect();
    if s.columns.has_parity() {
        for (i, mask) in reflected {
            s.columns.reflect(i, mask);
        }
    }
}

/// The state at the end of the step as the force evaluation sees it:
/// half-step values advanced by a further half kick with the old rates.
pub fn predict<const D: usize>(s: &State<D>, d: &mut Derived<D>, half_dt: f64, evolve_density: bool) {
    (&mut d.vel, &s.vel, &s.acc).into_par_iter().for_each(|(p, v, a)| {
        for k in 0..D {
            p[k] = v[k] + a[k] * half_dt;
        }
    });
    (&mut d.u, &s.u, &s.du)
        .into_par_iter()
        .for_each(|(p, u, du)| *p = u + du * half_dt);
    if evolve_density {
        (&mut d.rho, &s.rho, &s.drho)
            .into_par_iter()
            .for_each(|(p, r, dr)| *p = r + dr * half_dt);
    }
    s.columns.predict_into(&mut d.columns, half_dt);
}

/// Largest relative volume change |∇·v| Δt allowed in one step.
const MAX_VOLUME_CHANGE: f64 = 0.5;
/// Largest fraction of (u + u_c) a step may remove.
const MAX_ENERGY_DROP: f64 = 0.3;

/// The largest stable step and the particle that sets it; `energy_scale`
/// is u_c per material.
pub fn timestep<const D: usize>(
    s: &State<D>,
    d: &Derived<D>,
    cfl: f64,
    support: impl Fn(f64) -> f64 + Sync,
    energy_scale: &[f64],
) -> (f64, usize) {
    (0..s.len())
        .into_par_iter()
        .map(|i| {
            let hs = support(s.h[i]);
            let mut dt = f64::INFINITY;
            if d.v_signal[i] > 0.0 {
                dt = cfl * hs / d.v_signal[i];
            }
            let a = dot(&s.acc[i], &s.acc[i]).sqrt();
            if a > 0.0 {
                dt = dt.min(cfl * (hs / a).sqrt());
            }
            let div = d.div_v[i].abs();
            if div > 0.0 {
                dt = dt.min(MAX_VOLUME_CHANGE / div);
            }
            if s.du[i] < 0.0 {
                let room = s.u[i].max(0.0) + energy_scale[s.material[i] as usize];
                dt = dt.min(MAX_ENERGY_DROP * room / -s.du[i]);
            }
            (dt, i)
        })
        // Ties resolve to the lowest index so the result is unique.
        .reduce(
            || (f64::INFINITY, usize::MAX),
            |a, b| if b.0 < a.0 || (b.0 == a.0 && b.1 < a.1) { b } else { a },
        )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One particle at rest: only the energy limit can bind, and it lets a
    /// step remove at most 30 % of u + u_c.
    #[test]
    fn a_falling_energy_limits_the_step() {
        let mut s = State::<1> {
            id: vec![0],
            body: vec![0],
            material: vec![0],
            mass: vec![1.0],
            pos: vec![[0.0]],
            vel: vec![[0.0]],
            u: vec![2.0],
            rho: vec![1.0],
            h: vec![1.0],
            acc: vec![[0.0]],
            du: vec![-10.0],
            drho: vec![0.0],
            ..State::default()
        };
        let mut d = Derived::<1>::default();
        d.resize(1);
        let (dt, i) = timestep(&s, &d, 0.3, |h| 2.0 * h, &[1.0]);
        assert_eq!(i, 0);
        assert!((dt - 0.3 * 3.0 / 10.0).abs() < 1e-15, "{dt}");
        // A gas (u_c = 0) at u = 0 cannot lose energy at all in a step...
        s.u[0] = 0.0;
        assert_eq!(timestep(&s, &d, 0.3, |h| 2.0 * h, &[0.0]).0, 0.0);
        // ...and a rising energy sets no limit.
        s.du[0] = 10.0;
        assert_eq!(timestep(&s, &d, 0.3, |h| 2.0 * h, &[0.0]).0, f64::INFINITY);
    }
}
