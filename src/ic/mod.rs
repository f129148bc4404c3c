//! Initial conditions: the particles of every body, laid on its lattice
//! inside its region and the domain. Bodies are filled in order; a later
//! body does not fill space an earlier one occupies. On several ranks each
//! builds only its share of the particles, in id order.

pub mod calibration;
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

/// The box `body` can fill: its region's bounding box clipped to the domain
/// and its mirror planes (infinite along an axis nothing bounds).
pub fn fill_bounds<const D: usize>(body: &Body, config: &Config) -> ([f64; D], [f64; D]) {
    let (_, lo, hi) = anchor_and_bounds::<D>(body, config);
    (lo, hi)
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

/// Builds the initial state, energy deposits included; errors name the
/// body and the cause.
pub fn generate<const D: usize>(config: &Config) -> Result<State<D>, String> {
    let (mut s, _) = generate_share(config, &Comm::serial())?;
    deposit_energy(&mut s, config, &Comm::serial())?;
    Ok(s)
}

/// Adds every energy deposit to the particles on every rank. A run does
/// it once the masses are final (`ic::calibration`), so each deposit
/// holds the energy it declares.
pub fn deposit_energy<const D: usize>(s: &mut State<D>, config: &Config, comm: &Comm) -> Result<(), String> {
    for dep in &config.deposits {
        deposit(s, dep, config, comm)?;
    }
    Ok(())
}

/// This rank's share (`Comm::share`) of the initial state in id order,
/// before the energy deposits (`deposit_energy`),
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
    let filled = fill(config, &keep, &mut s);
    if let Some((_, e)) = comm.first_error(filled.as_ref().err().cloned()) {
        return Err(e);
    }
    let n = s.len();
    s.acc = vec![[0.0; D]; n];
    s.du = vec![0.0; n];
    s.drho = vec![0.0; n];
    Ok((s, filled?))
}

/// Which initial field of a body is invalid at a site.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Field {
    Density,
    /// The pressure or internal energy.
    Thermal,
    Velocity,
}

/// An initial state that cannot be built, with the field and site at fault.
#[derive(Clone, Debug, PartialEq)]
pub struct SiteError {
    pub field: Field,
    pub message: String,
}

/// Density, internal energy and velocity of `body` at site `x`.
fn site_state<const D: usize>(
    body: &Body,
    eos: &crate::eos::Eos,
    x: &[f64; D],
) -> Result<(f64, f64, [f64; D]), SiteError> {
    let fail = |field, message| Err(SiteError { field, message });
    let bad = |what: &str, v: f64| format!("body `{}`: {what} is {v} at {x:?}", body.name);
    let rho = body.density.at(x);
    // The density first: the EOS cannot be asked about a negative one.
    if !(rho.is_finite() && rho > 0.0) {
        return fail(Field::Density, bad("the density", rho));
    }
    let u = match &body.thermal {
        Thermal::InternalEnergy(u) => Ok(u.at(x)),
        Thermal::Pressure(p) => eos.internal_energy(rho, p.at(x)).map_err(|e| e.to_string()),
    };
    let u = match u {
        Ok(u) if u.is_finite() && u >= 0.0 => u,
        Ok(u) => return fail(Field::Thermal, bad("the internal energy", u)),
        Err(e) => return fail(Field::Thermal, format!("body `{}` at {x:?}: {e}", body.name)),
    };
    let v: [f64; D] = std::array::from_fn(|a| body.velocity[a].at(x));
    if let Some(c) = v.iter().find(|c| !c.is_finite()) {
        return fail(Field::Velocity, bad("the velocity", *c));
    }
    Ok((rho, u, v))
}

/// What a dry run of the set-up found: the sites of each body, and whether
/// each deposit reaches one. Counts are exact only when `exact`; otherwise
/// a coarser lattice was walked, for the fields only.
#[derive(Clone, Debug, PartialEq)]
pub struct Survey {
    pub sites: Vec<usize>,
    pub deposit_reached: Vec<bool>,
    pub exact: bool,
}

/// Walks every body's sites (at most about `max_sites` in all, on coarser
/// lattices beyond that), evaluating the initial fields, without building
/// the state: `ejecta check` finds what set-up would refuse.
pub fn survey(config: &Config, max_sites: f64) -> Result<Survey, (usize, SiteError)> {
    match config.dimensions {
        1 => survey_d::<1>(config, max_sites),
        2 => survey_d::<2>(config, max_sites),
        _ => survey_d::<3>(config, max_sites),
    }
}

fn survey_d<const D: usize>(config: &Config, max_sites: f64) -> Result<Survey, (usize, SiteError)> {
    // The walk visits every lattice site of every body, hidden or not, so it
    // is bounded by the raw site counts, not by the particle estimates.
    let total: f64 = (config.bodies.iter())
        .map(|b| crate::config::estimate::particles(b, &config.domain, D))
        .sum();
    let exact = total <= max_sites;
    let mut coarse;
    let config = if exact {
        config
    } else {
        coarse = config.clone();
        let k = (total / max_sites).powf(1.0 / D as f64);
        for b in &mut coarse.bodies {
            b.lattice.spacing.iter_mut().for_each(|s| *s *= k);
        }
        &coarse
    };
    let period = periods::<D>(config);
    let mut sites = vec![0; config.bodies.len()];
    let mut reached = vec![false; config.deposits.len()];
    for (b, body) in config.bodies.iter().enumerate() {
        let eos = &config.materials[body.material].eos;
        let mut error = None;
        each_site::<D>(config, b, |x| {
            sites[b] += 1;
            if error.is_none() {
                error = site_state(body, eos, &x).err();
            }
            for (d, dep) in config.deposits.iter().enumerate() {
                reached[d] |= deposit_shape(distance(&x, &dep.center, &period) / dep.radius) > 0.0;
            }
        });
        if let Some(e) = error {
            return Err((b, e));
        }
    }
    Ok(Survey {
        sites,
        deposit_reached: reached,
        exact,
    })
}

/// Pushes the particles with ids in `keep` onto `s`, body by body, and
/// returns the number of particles in all.
fn fill<const D: usize>(config: &Config, keep: &std::ops::Range<usize>, s: &mut State<D>) -> Result<usize, String> {
    let mut next_id = 0;
    for (b, body) in config.bodies.iter().enumerate() {
        let eos = &config.materials[body.material].eos;
        let site = body.lattice.site_volume(D);
        let h = body.lattice.initial_h(&config.kernel, D);
        let before = next_id;
        let mut error = None;
        each_site::<D>(config, b, |x| {
            let id = next_id;
            next_id += 1;
            if error.is_some() || !keep.contains(&id) {
                return;
            }
            let (rho, u, v) = match site_state(body, eos, &x) {
                Ok(state) => state,
                Err(e) => return error = Some(e.message),
            };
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

/// The M4 shape of a deposit; its normalisation cancels in the weights.
fn deposit_shape(q: f64) -> f64 {
    if q >= 1.0 {
        0.0
    } else {
        (1.0 - q).powi(3) - 4.0 * (0.5 - q).max(0.0).powi(3)
    }
}

/// The length of each periodic axis, 0 on the others.
fn periods<const D: usize>(config: &Config) -> [f64; D] {
    std::array::from_fn(
        |a| match (&config.domain.min, &config.domain.max, config.domain.boundary[a]) {
            (Some(lo), Some(hi), crate::config::Boundary::Periodic) => hi[a] - lo[a],
            _ => 0.0,
        },
    )
}

/// Distance from `x` to `center`, by the minimum image on periodic axes.
fn distance<const D: usize>(x: &[f64; D], center: &[f64], period: &[f64; D]) -> f64 {
    (0..D)
        .map(|a| {
            let mut d = x[a] - center[a];
            if period[a] > 0.0 {
                d -= period[a] * (d / period[a]).round();
            }
            d * d
        })
        .sum::<f64>()
        .sqrt()
}

/// Adds `dep.energy` as internal energy, weighted by the cubic spline of
/// support `dep.radius` around the centre (minimum image on periodic axes).
/// The weights' total is summed exactly, over every rank's share.
fn deposit<const D: usize>(s: &mut State<D>, dep: &Deposit, config: &Config, comm: &Comm) -> Result<(), String> {
    let period = periods::<D>(config);
    let weights: Vec<f64> = s
        .pos
        .iter()
        .map(|x| deposit_shape(distance(x, &dep.center, &period) / dep.radius))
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

#[cfg(test)]
mod tests {
    #[test]
    fn the_survey_is_bounded_by_the_sites_of_hidden_bodies_too() {
        // A 10 mm pool, then a body 250 times finer wholly inside it: the
        // second holds no particle but has 1.56e6 lattice sites to walk.
        let text = r#"
simulation "hidden" { dimensions 2  scheme ssph }
material water { eos preset "water" }
body pool { material water  region box { min (0 mm, -10 mm) max (10 mm, 0 mm) }  lattice cubic { spacing 1 mm } }
body hidden { material water  region box { min (0 mm, -5 mm) max (5 mm, 0 mm) }  lattice cubic { spacing 0.004 mm } }
run { end_time 1 us }
"#;
        let w = crate::workflow::load_bytes("hidden.ej", text.as_bytes(), &[]).expect("valid");
        let (_, estimate) = crate::config::summary::particle_estimates(&w.config);
        assert!(estimate < 200.0, "{estimate} particles estimated");
        let survey = super::survey(&w.config, 10_000.0).expect("valid sites");
        assert!(!survey.exact, "walked all 1.56e6 sites against a bound of 10 000");
        assert_eq!(survey.sites[1], 0);
    }
}
