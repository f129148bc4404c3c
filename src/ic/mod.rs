//! Initial conditions: the particles of every body, laid on its lattice
//! inside its region and the domain. Bodies are filled in order; a later
//! body does not fill space an earlier one occupies. On several ranks each
//! builds only its share of the particles, in id order.

pub mod lattice;

use crate::config::{Body, Config, Deposit, Geometry, Region, Thermal};
use crate::eos::EquationOfState;
use crate::parallel::comm::Comm;
use crate::sph::particles::State;

/// Whether `x` lies in the region (`halfspace` unclipped).
pub fn contains<const D: usize>(region: &Region, x: &[f64; D]) -> bool {
    match region {
        Region::Box { min, max } => (0..D).all(|a| x[a] >= min[a] && x[a] < max[a]),
        Region::Sphere { center, radius } => (0..D).map(|a| (x[a] - center[a]).powi(2)).sum::<f64>() <= radius * radius,
        Region::Cylinder {
            center,
            axis,
            radius,
            length,
        } => {
            let t: f64 = (0..D).map(|a| (x[a] - center[a]) * axis[a]).sum();
            let r2: f64 = (0..D).map(|a| (x[a] - center[a] - t * axis[a]).powi(2)).sum();
            t.abs() <= 0.5 * length && r2 <= radius * radius
        }
        Region::Halfspace { point, normal } => (0..D).map(|a| (x[a] - point[a]) * normal[a]).sum::<f64>() <= 0.0,
    }
}

/// Reference point the lattice is anchored to, and the region's bounding box.
fn anchor_and_bounds<const D: usize>(body: &Body, config: &Config) -> ([f64; D], [f64; D], [f64; D]) {
    let s = &body.lattice.spacing;
    let (reference, mut lo, mut hi): (Vec<f64>, [f64; D], [f64; D]) = match &body.region {
        Region::Box { min, max } => (min.clone(), arr(min), arr(max)),
        Region::Sphere { center, radius } => (
            center.clone(),
            arr(center).map(|c| c - radius),
            arr(center).map(|c| c + radius),
        ),
        Region::Cylinder {
            center,
            axis,
            radius,
            length,
        } => {
            let reach: Vec<f64> = axis.iter().map(|a| 0.5 * length * a.abs() + radius).collect();
            (
                center.clone(),
                std::array::from_fn(|a| center[a] - reach[a]),
                std::array::from_fn(|a| center[a] + reach[a]),
            )
        }
        Region::Halfspace { point, .. } => (point.clone(), [f64::NEG_INFINITY; D], [f64::INFINITY; D]),
    };
    for a in 0..D {
        if let Some(dmin) = &config.domain.min {
            lo[a] = lo[a].max(dmin[a]);
        }
        if let Some(dmax) = &config.domain.max {
            hi[a] = hi[a].min(dmax[a]);
        }
        // Nothing below a mirror plane (the axis r = 0 included).
        if let Some(p) = config.domain.mirror_plane(a) {
            lo[a] = lo[a].max(p);
        }
    }
    let anchor = std::array::from_fn(|a| reference[a] + 0.5 * s[a]);
    (anchor, lo, hi)
}

fn arr<const D: usize>(v: &[f64]) -> [f64; D] {
    std::array::from_fn(|a| v[a])
}

/// Calls `f` with every site body `b` fills: on its lattice, inside its
/// region and the domain, outside earlier bodies, and not on the upper face
/// of a periodic axis (the lower face's image).
fn each_site<const D: usize>(config: &Config, b: usize, mut f: impl FnMut([f64; D])) {
    let body = &config.bodies[b];
    let periodic_max: Vec<bool> = config
        .domain
        .boundary
        .iter()
        .map(|b| *b == crate::config::Boundary::Periodic)
        .collect();
    let (anchor, lo, hi) = anchor_and_bounds::<D>(body, config);
    let earlier = &config.bodies[..b];
    lattice::sites::<D>(body.lattice.kind, &body.lattice.spacing, &anchor, &lo, &hi, |x| {
        if let Some(dmax) = &config.domain.max {
            if (0..D).any(|a| periodic_max[a] && x[a] >= dmax[a]) {
                return;
            }
        }
        if contains(&body.region, &x) && !earlier.iter().any(|e| contains(&e.region, &x)) {
            f(x);
        }
    });
}

/// Builds the initial state; errors name the body and the cause.
pub fn generate<const D: usize>(config: &Config) -> Result<State<D>, String> {
    generate_share(config, &Comm::serial()).map(|(s, _)| s)
}

/// This rank's share (`Comm::share`) of the initial state in id order,
/// and the number of particles in all. Every rank visits every site, but
/// evaluates and keeps only its share; the first error in id order is the
/// one a single process reports.
pub fn generate_share<const D: usize>(config: &Config, comm: &Comm) -> Result<(State<D>, usize), String> {
    let keep = if comm.is_distributed() {
        let mut n = 0;
        for b in 0..config.bodies.len() {
            each_site::<D>(config, b, |_| n += 1);
        }
        comm.share(n)
    } else {
        0..usize::MAX
    };
    let mut s = State::<D>::default();
    // Every rank must reach the deposits' sums.
    let filled = fill(config, &keep, &mut s);
    if let Some((_, e)) = comm.first_error(filled.as_ref().err().cloned()) {
        return Err(e);
    }
    for dep in &config.deposits {
        deposit(&mut s, dep, config, comm)?;
    }
    let n = s.len();
    s.acc = vec![[0.0; D]; n];
    s.du = vec![0.0; n];
    s.drho = vec![0.0; n];
    s.peak_pressure = vec![f64::NEG_INFINITY; n];
    Ok((s, filled?))
}

/// Pushes the particles with ids in `keep` onto `s`, body by body, and
/// returns the number of particles in all.
fn fill<const D: usize>(config: &Config, keep: &std::ops::Range<usize>, s: &mut State<D>) -> Result<usize, String> {
    let mut next_id = 0;
    for (b, body) in config.bodies.iter().enumerate() {
        let eos = &config.materials[body.material].eos;
        let site = body.lattice.spacing.iter().product::<f64>() * body.lattice.kind.site_volume_factor(D);
        let h = config.kernel.eta(D) * site.powf(1.0 / D as f64);
        let before = next_id;
        let mut error = None;
        each_site::<D>(config, b, |x| {
            let id = next_id;
            next_id += 1;
            if error.is_some() || !keep.contains(&id) {
                return;
            }
            let rho = body.density.at(&x);
            let u = match &body.thermal {
                Thermal::InternalEnergy(u) => Ok(u.at(&x)),
                Thermal::Pressure(p) => eos.internal_energy(rho, p.at(&x)).map_err(|e| e.to_string()),
            };
            let bad = |what: &str, v: f64| format!("body `{}`: {what} is {v} at {x:?}", body.name);
            let u = match u {
                Ok(u) if u.is_finite() && u >= 0.0 => u,
                Ok(u) => return error = Some(bad("the internal energy", u)),
                Err(e) => return error = Some(format!("body `{}` at {x:?}: {e}", body.name)),
            };
            if !(rho.is_finite() && rho > 0.0) {
                return error = Some(bad("the density", rho));
            }
            let v: [f64; D] = std::array::from_fn(|a| body.velocity[a].at(&x));
            if v.iter().any(|c| !c.is_finite()) {
                return error = Some(bad("the velocity", f64::NAN));
            }
            s.id.push(id as u64);
            s.body.push(b as u32);
            s.material.push(body.material as u32);
            // An axisymmetric particle is the ring swept by its site.
            let ring = match config.geometry {
                Geometry::Cartesian => 1.0,
                Geometry::Axisymmetric => 2.0 * std::f64::consts::PI * x[0],
            };
            s.mass.push(rho * site * ring);
            s.pos.push(x);
            s.vel.push(v);
            s.u.push(u);
            s.rho.push(rho);
            s.h.push(h);
        });
        if let Some(e) = error {
            return Err(e);
        }
        if s.len() > crate::tree::MAX_PARTICLES {
            return Err(format!(
                "the bodies up to `{}` hold more than {} particles, the most one process holds; use a coarser lattice",
                body.name,
                crate::tree::MAX_PARTICLES
            ));
        }
        if next_id == before {
            return Err(format!(
                "body `{}` has no particles: no lattice site of spacing {:?} falls inside its region",
                body.name, body.lattice.spacing
            ));
        }
    }
    Ok(next_id)
}

/// Adds `dep.energy` as internal energy, weighted by the cubic spline of
/// support `dep.radius` around the centre (minimum image on periodic axes).
/// The weights' total is summed exactly, over every rank's share.
fn deposit<const D: usize>(s: &mut State<D>, dep: &Deposit, config: &Config, comm: &Comm) -> Result<(), String> {
    // The M4 shape; its normalisation cancels in the weights.
    let shape = |q: f64| {
        if q >= 1.0 {
            0.0
        } else {
            (1.0 - q).powi(3) - 4.0 * (0.5 - q).max(0.0).powi(3)
        }
    };
    let period: Vec<f64> = (0..D)
        .map(
            |a| match (&config.domain.min, &config.domain.max, config.domain.boundary[a]) {
                (Some(lo), Some(hi), crate::config::Boundary::Periodic) => hi[a] - lo[a],
                _ => 0.0,
            },
        )
        .collect();
    let weights: Vec<f64> = s
        .pos
        .iter()
        .map(|x| {
            let r2: f64 = (0..D)
                .map(|a| {
                    let mut d = x[a] - dep.center[a];
                    if period[a] > 0.0 {
                        d -= period[a] * (d / period[a]).round();
                    }
                    d * d
                })
                .sum();
            shape(r2.sqrt() / dep.radius)
        })
        .collect();
    let total = comm.exact_sum(crate::parallel::accumulate(s.len(), |i| weights[i] * s.mass[i]));
    if total <= 0.0 {
        return Err(format!(
            "deposit `{}`: no particle lies within {} m of {:?}; increase its radius",
            dep.name, dep.radius, dep.center
        ));
    }
    for (u, w) in s.u.iter_mut().zip(&weights) {
        *u += dep.energy * w / total;
    }
    Ok(())
}
