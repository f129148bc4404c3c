//! `body NAME { material, region, lattice, density, pressure | internal_energy, velocity }`.

use super::reader::{self, BlockReader};
use super::simulation::Simulation;
use crate::config::{Body, Lattice, LatticeKind, Material, Profile, Region, Thermal};
use crate::eos::EquationOfState;
use crate::workflow::ast::{Entry, ValueKind};
use crate::workflow::diagnostics::{did_you_mean, Diagnostic, Diagnostics};
use crate::workflow::units::Dim;

pub fn resolve_all(
    list: &[(String, &Entry)],
    materials: &[(String, Option<Material>)],
    sim: &Simulation,
    diags: &mut Diagnostics,
) -> Vec<Body> {
    list.iter()
        .filter_map(|(name, e)| resolve(name, e, materials, sim, diags))
        .collect()
}

fn resolve(
    name: &str,
    e: &Entry,
    materials: &[(String, Option<Material>)],
    sim: &Simulation,
    diags: &mut Diagnostics,
) -> Option<Body> {
    let dim = sim.dimensions;
    let block = reader::block(
        e,
        "body NAME { material M region box { ... } lattice cubic { spacing 0.01 } }",
        diags,
    )?;
    let context = format!("body `{name}`");
    let mut r = BlockReader::new(block, context.clone(), diags);
    let material_e = r.require("material", "NAME", diags);
    let region_e = r.require("region", "box { min (...) max (...) }", diags);
    let lattice_e = r.require("lattice", "cubic { spacing 0.01 }", diags);
    let density_e = r.get("density");
    let pressure_e = r.get("pressure");
    let energy_e = r.get("internal_energy");
    let velocity_e = r.get("velocity");
    r.finish(diags);

    let material = material_e.and_then(|m| {
        reader::no_block(m, diags);
        let v = m.value.as_ref()?;
        let ValueKind::Word { word, arg: None } = &v.kind else {
            diags.push(Diagnostic::error(
                v.span,
                format!("`material` expects the name of a material, found {}", v.describe()),
            ));
            return None;
        };
        match materials.iter().position(|(n, _)| n == word) {
            // A material that failed has its own errors; the body adds none.
            Some(i) => materials[i].1.as_ref().map(|_| i),
            None => {
                let names: Vec<&str> = materials.iter().map(|(n, _)| n.as_str()).collect();
                let d = Diagnostic::error(v.span, format!("{context} uses undefined material `{word}`"));
                diags.push(match did_you_mean(word, names.iter().copied()) {
                    Some(s) => d.with_hint(format!("did you mean `{s}`?")),
                    None if names.is_empty() => d.with_hint("define it with `material NAME { eos ... }`"),
                    None => d.with_hint(format!("defined materials: {}", names.join(", "))),
                });
                None
            }
        }
    });
    let region = region_e.and_then(|r| region(r, dim, diags));
    let lattice = lattice_e.and_then(|l| lattice(l, dim, diags));
    let eos = material.and_then(|i| materials[i].1.as_ref()).map(|m| &m.eos);
    let density = match (density_e, eos.and_then(|e| e.reference_density())) {
        (Some(d), _) => positive_profile(d, Dim::DENSITY, diags),
        (None, Some(rho0)) => Some(Profile::Uniform(rho0)),
        (None, None) => {
            if let Some(eos) = eos {
                diags.push(
                    Diagnostic::error(
                        block.span,
                        format!(
                            "{context} needs `density`: its EOS ({}) has no reference density",
                            eos.kind_name()
                        ),
                    )
                    .with_hint("add e.g. `density 1.0`"),
                );
            }
            None
        }
    };
    let thermal = match (pressure_e, energy_e) {
        (Some(p), Some(u)) => {
            reader::conflict(p, u, &context, diags);
            None
        }
        (Some(p), None) => reader::profile(p, Dim::PRESSURE, diags).map(Thermal::Pressure),
        (None, Some(u)) => match reader::profile(u, Dim::SPECIFIC_ENERGY, diags) {
            Some(Profile::Uniform(x)) if x < 0.0 => {
                diags.push(Diagnostic::error(
                    u.value.as_ref().expect("read").span,
                    format!("`internal_energy` must be zero or positive, found {x}"),
                ));
                None
            }
            other => other.map(Thermal::InternalEnergy),
        },
        (None, None) => match eos {
            Some(eos) if eos.reference_density().is_some() => Some(Thermal::InternalEnergy(Profile::Uniform(0.0))),
            Some(eos) => {
                diags.push(
                    Diagnostic::error(
                        block.span,
                        format!(
                            "{context} needs `pressure` or `internal_energy` for its {} EOS",
                            eos.kind_name()
                        ),
                    )
                    .with_hint("add e.g. `pressure 1.0`"),
                );
                None
            }
            None => None,
        },
    };
    // The EOS must reach the requested pressure at the requested density.
    if let (Some(eos), Some(Profile::Uniform(rho)), Some(Thermal::Pressure(Profile::Uniform(p))), Some(pe)) =
        (eos, &density, &thermal, pressure_e)
    {
        if let Err(err) = eos.internal_energy(*rho, *p) {
            diags.push(Diagnostic::error(
                pe.value.as_ref().expect("read").span,
                format!("{context}: {err}"),
            ));
        }
    }
    let velocity = match velocity_e {
        Some(v) => reader::profile_vector(v, Dim::VELOCITY, dim, diags),
        None => Some(vec![Profile::Uniform(0.0); dim]),
    };
    let body = Body {
        name: name.to_string(),
        material: material?,
        region: region?,
        lattice: lattice?,
        density: density?,
        thermal: thermal?,
        velocity: velocity?,
    };
    let n = crate::config::estimate::particles(&body, &sim.domain, dim);
    if n.is_infinite() {
        diags.push(
            Diagnostic::error(
                region_e.expect("resolved").span(),
                format!("{context} fills an unbounded half-space"),
            )
            .with_hint("give the simulation domain `min` and `max`: the half-space is clipped to it"),
        );
        return None;
    }
    if n < 1.0 {
        diags.push(
            Diagnostic::error(
                lattice_e.expect("resolved").span(),
                format!("{context} holds no particles: its lattice spacing is too coarse for its region"),
            )
            .with_hint("reduce `spacing` or enlarge the region"),
        );
        return None;
    }
    Some(body)
}

fn region(e: &Entry, dim: usize, diags: &mut Diagnostics) -> Option<Region> {
    let kinds: &[&str] = if dim == 1 {
        &["box", "sphere", "halfspace"]
    } else {
        &["box", "sphere", "cylinder", "halfspace"]
    };
    let kind = reader::word(e, kinds, diags)?;
    let block = reader::block(e, "region box { min (...) max (...) }", diags)?;
    let mut r = BlockReader::new(block, format!("region `{kind}`"), diags);
    let out = match kind {
        "box" => {
            let lo = r
                .require("min", "(...)", diags)
                .and_then(|x| reader::vector(x, Dim::LENGTH, dim, diags));
            let hi_e = r.require("max", "(...)", diags);
            let hi = hi_e.and_then(|x| reader::vector(x, Dim::LENGTH, dim, diags));
            match (lo, hi) {
                (Some(lo), Some(hi)) if (0..dim).all(|a| lo[a] < hi[a]) => Some(Region::Box { min: lo, max: hi }),
                (Some(_), Some(_)) => {
                    diags.push(Diagnostic::error(
                        hi_e.expect("read").span(),
                        "box `max` must exceed `min` on every axis",
                    ));
                    None
                }
                _ => None,
            }
        }
        "sphere" => {
            let c = r
                .require("center", "(...)", diags)
                .and_then(|x| reader::vector(x, Dim::LENGTH, dim, diags));
            let rad = r.positive("radius", "500 m", Dim::LENGTH, diags);
            Some(Region::Sphere {
                center: c?,
                radius: rad?,
            })
        }
        "cylinder" => {
            let c = r
                .require("center", "(...)", diags)
                .and_then(|x| reader::vector(x, Dim::LENGTH, dim, diags));
            let axis_e = r.require("axis", "(0, 0, 1)", diags);
            let axis = axis_e
                .and_then(|x| reader::vector(x, Dim::NONE, dim, diags))
                .and_then(|a| unit_vector(a, axis_e.expect("read"), diags));
            let rad = r.positive("radius", "500 m", Dim::LENGTH, diags);
            let len = r.positive("length", "1 km", Dim::LENGTH, diags);
            Some(Region::Cylinder {
                center: c?,
                axis: axis?,
                radius: rad?,
                length: len?,
            })
        }
        _ => {
            let p = r
                .require("point", "(...)", diags)
                .and_then(|x| reader::vector(x, Dim::LENGTH, dim, diags));
            let n_e = r.require("normal", "(0, 1)", diags);
            let n = n_e
                .and_then(|x| reader::vector(x, Dim::NONE, dim, diags))
                .and_then(|a| unit_vector(a, n_e.expect("read"), diags));
            Some(Region::Halfspace { point: p?, normal: n? })
        }
    };
    r.finish(diags);
    out
}

fn unit_vector(v: Vec<f64>, e: &Entry, diags: &mut Diagnostics) -> Option<Vec<f64>> {
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm == 0.0 {
        diags.push(Diagnostic::error(
            e.value.as_ref().expect("read").span,
            format!("`{}` must be a non-zero direction", e.key.value),
        ));
        return None;
    }
    Some(v.iter().map(|x| x / norm).collect())
}

fn lattice(e: &Entry, dim: usize, diags: &mut Diagnostics) -> Option<Lattice> {
    let kind = match reader::word(e, &["cubic", "hcp"], diags)? {
        "cubic" => LatticeKind::Cubic,
        _ => LatticeKind::Hcp,
    };
    let block = reader::block(e, "lattice cubic { spacing 0.01 }", diags)?;
    let mut r = BlockReader::new(block, "`lattice`", diags);
    let s = r.require("spacing", "0.01", diags);
    r.finish(diags);
    let s = s?;
    let spacing = match s.value.as_ref().map(|v| &v.kind) {
        Some(ValueKind::Tuple { .. }) if kind == LatticeKind::Cubic => reader::vector(s, Dim::LENGTH, dim, diags)?,
        _ => vec![reader::quantity(s, Dim::LENGTH, diags)?; dim],
    };
    if spacing.iter().any(|&x| x <= 0.0) {
        diags.push(Diagnostic::error(
            s.value.as_ref().expect("read").span,
            "lattice `spacing` must be positive",
        ));
        return None;
    }
    Some(Lattice { kind, spacing })
}

fn positive_profile(e: &Entry, dim: Dim, diags: &mut Diagnostics) -> Option<Profile> {
    match reader::profile(e, dim, diags)? {
        Profile::Uniform(x) if x <= 0.0 => {
            diags.push(Diagnostic::error(
                e.value.as_ref().expect("read").span,
                format!("`{}` must be positive, found {x}", e.key.value),
            ));
            None
        }
        p => Some(p),
    }
}
