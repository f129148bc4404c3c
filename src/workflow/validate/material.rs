//! `material NAME { eos KIND { ... } strength { ... } }` and
//! `eos preset "NAME" { overrides }`.

use super::reader::{self, BlockReader};
use super::strength;
use crate::config::Material;
use crate::eos::{Eos, IdealGas, MieGruneisen, Murnaghan, StiffenedGas, Tension, Tillotson};
use crate::materials;
use crate::workflow::ast::{Block, Entry, ValueKind};
use crate::workflow::diagnostics::{did_you_mean, Diagnostic, Diagnostics};
use crate::workflow::units::Dim;

const EOS_KINDS: &[&str] = &[
    "ideal_gas",
    "tillotson",
    "stiffened_gas",
    "murnaghan",
    "mie_gruneisen",
    "preset",
];

/// Default η below which cold expanded Tillotson states carry no tension
/// (Melosh 1989).
pub const TILLOTSON_ETA_CUT: f64 = 0.8;
/// A strengthless Tillotson material holds no tension: P ≥ 0 everywhere and
/// P = 0 in cold states expanded below `TILLOTSON_ETA_CUT`.
pub const DEFAULT_TENSION: Tension = Tension::Zero {
    eta_cut: TILLOTSON_ETA_CUT,
};
/// Default Tillotson sound-speed floor, as a fraction of √(A/ρ0).
pub const TILLOTSON_CS_FLOOR: f64 = 0.01;

/// Every declared material, `None` where it failed (and was reported), so
/// that bodies using it add no "undefined material" error of their own.
pub fn resolve_all(list: &[(String, &Entry)], diags: &mut Diagnostics) -> Vec<(String, Option<Material>)> {
    list.iter()
        .map(|(name, e)| (name.clone(), resolve(name, e, diags)))
        .collect()
}

fn resolve(name: &str, e: &Entry, diags: &mut Diagnostics) -> Option<Material> {
    let block = reader::block(e, "material gas { eos ideal_gas { gamma 1.4 } }", diags)?;
    let mut r = BlockReader::new(block, format!("material `{name}`"), diags);
    let eos_e = r.require("eos", "ideal_gas { gamma 1.4 }", diags);
    let strength_e = r.get("strength");
    r.finish(diags);
    let strength = strength_e.map(|e| strength::resolve(e, name, diags));
    let material = with_eos(name, eos_e?, diags)?;
    Some(Material {
        strength: strength.map_or(Some(None), |s| s.map(Some))?,
        ..material
    })
}

/// The material `name` of the EOS entry `eos_e`, without strength.
fn with_eos(name: &str, eos_e: &Entry, diags: &mut Diagnostics) -> Option<Material> {
    let kind = match eos_e.value.as_ref().map(|v| &v.kind) {
        Some(ValueKind::Word { word, arg: Some(arg) }) if word == "preset" => {
            return preset(name, &arg.value, arg.span, eos_e.block.as_ref(), diags);
        }
        Some(ValueKind::Word { word, arg: None }) if word == "preset" => {
            diags.push(
                Diagnostic::error(
                    eos_e.value.as_ref().expect("matched").span,
                    "`preset` needs the name of a library material",
                )
                .with_hint(format!(
                    "e.g. `eos preset \"aluminium\"`; the library has {}",
                    materials::preset_names().join(", ")
                )),
            );
            return None;
        }
        _ => reader::word(eos_e, EOS_KINDS, diags)?,
    };
    let context = format!("`eos {kind}` of material `{name}`");
    let empty = Block {
        entries: Vec::new(),
        span: eos_e.span(),
    };
    let block = eos_e.block.as_ref().unwrap_or(&empty);
    let mut r = BlockReader::new(block, context.clone(), diags);
    let eos = match kind {
        "ideal_gas" => {
            let g = r.require("gamma", "1.4", diags);
            g.and_then(|g| {
                reader::check(
                    g,
                    reader::quantity(g, Dim::NONE, diags),
                    |x| x > 1.0,
                    "greater than 1",
                    diags,
                )
            })
            .map(|gamma| Eos::IdealGas(IdealGas { gamma }))
        }
        "stiffened_gas" => {
            let g = r.require("gamma", "4.4", diags);
            let p = r.require("p_inf", "6e8 Pa", diags);
            let gamma = g.and_then(|g| {
                reader::check(
                    g,
                    reader::quantity(g, Dim::NONE, diags),
                    |x| x > 1.0,
                    "greater than 1",
                    diags,
                )
            });
            let p_inf = p.and_then(|p| reader::non_negative(p, Dim::PRESSURE, diags));
            Some(Eos::StiffenedGas(StiffenedGas {
                gamma: gamma?,
                p_inf: p_inf?,
            }))
        }
        "murnaghan" => {
            let rho0 = r.positive("rho0", "1000 kg/m3", Dim::DENSITY, diags);
            let k0 = r.positive("K0", "2.2 GPa", Dim::PRESSURE, diags);
            let n = r.positive("n", "7", Dim::NONE, diags);
            Some(Eos::Murnaghan(Murnaghan {
                rho0: rho0?,
                k0: k0?,
                n: n?,
            }))
        }
        "mie_gruneisen" => mie_gruneisen(&mut r, diags).map(Eos::MieGruneisen),
        _ => tillotson(None, &mut r, diags).map(Eos::Tillotson),
    };
    r.finish(diags);
    Some(Material {
        name: name.to_string(),
        eos: eos?,
        source: None,
        strength: None,
    })
}

/// `eos mie_gruneisen { rho0 .. c0 .. s .. gamma0 .. }`.
fn mie_gruneisen(r: &mut BlockReader, diags: &mut Diagnostics) -> Option<MieGruneisen> {
    let rho0 = r.positive("rho0", "2703 kg/m3", Dim::DENSITY, diags);
    let c0 = r.positive("c0", "5240 m/s", Dim::VELOCITY, diags);
    let s = r.positive("s", "1.40", Dim::NONE, diags);
    let gamma0 = r.positive("gamma0", "1.97", Dim::NONE, diags);
    Some(MieGruneisen {
        rho0: rho0?,
        c0: c0?,
        s: s?,
        gamma0: gamma0?,
    })
}

fn preset(
    name: &str,
    preset: &str,
    span: crate::workflow::source::Span,
    overrides: Option<&Block>,
    diags: &mut Diagnostics,
) -> Option<Material> {
    let Some(p) = materials::preset(preset) else {
        let names = materials::preset_names();
        let d = Diagnostic::error(span, format!("unknown material preset \"{preset}\""));
        diags.push(match did_you_mean(preset, names.iter().copied()) {
            Some(s) => d.with_hint(format!("did you mean \"{s}\"? the library has {}", names.join(", "))),
            None => d.with_hint(format!("the library has {}", names.join(", "))),
        });
        return None;
    };
    let base = p.tillotson(DEFAULT_TENSION, TILLOTSON_CS_FLOOR * (p.big_a / p.rho0).sqrt());
    let empty = Block {
        entries: Vec::new(),
        span,
    };
    let mut r = BlockReader::new(
        overrides.unwrap_or(&empty),
        format!("preset \"{preset}\" of material `{name}`"),
        diags,
    );
    let eos = tillotson(Some(&base), &mut r, diags);
    r.finish(diags);
    Some(Material {
        name: name.to_string(),
        eos: Eos::Tillotson(eos?),
        source: Some(format!("library preset \"{}\": {}", p.name, p.source)),
        strength: None,
    })
}

/// The Tillotson keys; with `base` (a preset) every key is optional.
fn tillotson(base: Option<&Tillotson>, r: &mut BlockReader, diags: &mut Diagnostics) -> Option<Tillotson> {
    let mut ok = true;
    let mut param = |r: &mut BlockReader,
                     key: &'static str,
                     dim: Dim,
                     example: &str,
                     dflt: Option<f64>,
                     positive: bool,
                     diags: &mut Diagnostics|
     -> f64 {
        let e = match dflt {
            Some(_) => r.get(key),
            None => r.require(key, example, diags),
        };
        let x = match e {
            Some(e) if positive => reader::positive(e, dim, diags),
            Some(e) => reader::non_negative(e, dim, diags),
            None => dflt,
        };
        ok &= x.is_some();
        x.unwrap_or(f64::NAN)
    };
    let b = base;
    let rho0 = param(r, "rho0", Dim::DENSITY, "2700 kg/m3", b.map(|b| b.rho0), true, diags);
    let big_a = param(r, "A", Dim::PRESSURE, "75.2 GPa", b.map(|b| b.big_a), true, diags);
    let big_b = param(r, "B", Dim::PRESSURE, "65 GPa", b.map(|b| b.big_b), false, diags);
    let a = param(r, "a", Dim::NONE, "0.5", b.map(|b| b.a), false, diags);
    let bb = param(r, "b", Dim::NONE, "1.63", b.map(|b| b.b), false, diags);
    let alpha = param(r, "alpha", Dim::NONE, "5", b.map(|b| b.alpha), false, diags);
    let beta = param(r, "beta", Dim::NONE, "5", b.map(|b| b.beta), false, diags);
    let e0 = param(r, "E0", Dim::SPECIFIC_ENERGY, "5 MJ/kg", b.map(|b| b.e0), true, diags);
    let e_iv = param(
        r,
        "E_iv",
        Dim::SPECIFIC_ENERGY,
        "3 MJ/kg",
        b.map(|b| b.e_iv),
        false,
        diags,
    );
    let e_cv_entry = r.get("E_cv");
    let e_cv = match e_cv_entry {
        Some(e) => reader::positive(e, Dim::SPECIFIC_ENERGY, diags),
        None if b.is_some() => b.map(|b| b.e_cv),
        None => {
            diags.push(
                Diagnostic::error(r.span, format!("{} needs `E_cv`", r.context)).with_hint("add `E_cv 13.9 MJ/kg`"),
            );
            None
        }
    };
    let tension = match r.get("tension") {
        Some(t) => tension(t, diags),
        None => Some(b.map_or(DEFAULT_TENSION, |b| b.tension.clone())),
    };
    let cs_min = match r.get("cs_min") {
        Some(c) => reader::non_negative(c, Dim::VELOCITY, diags),
        None if ok => Some(TILLOTSON_CS_FLOOR * (big_a / rho0).sqrt()),
        None => None,
    };
    let e_cv = e_cv?;
    if ok && e_cv <= e_iv {
        let span = e_cv_entry.map_or(r.span, |e| e.key.span);
        diags.push(
            Diagnostic::error(
                span,
                format!("Tillotson `E_cv` ({e_cv} J/kg) must exceed `E_iv` ({e_iv} J/kg)"),
            )
            .with_hint("E_iv is where vaporisation begins, E_cv where it is complete"),
        );
        return None;
    }
    if !ok {
        return None;
    }
    Some(Tillotson {
        rho0,
        big_a,
        big_b,
        a,
        b: bb,
        alpha,
        beta,
        e0,
        e_iv,
        e_cv,
        tension: tension?,
        cs_min: cs_min?,
    })
}

fn tension(e: &Entry, diags: &mut Diagnostics) -> Option<Tension> {
    let kind = reader::word(e, &["none", "cut", "zero", "floor"], diags)?;
    let empty = Block {
        entries: Vec::new(),
        span: e.span(),
    };
    let mut r = BlockReader::new(e.block.as_ref().unwrap_or(&empty), format!("`tension {kind}`"), diags);
    let t = match kind {
        "none" => Some(Tension::Allow),
        "cut" | "zero" => r
            .get("eta")
            .map_or(Some(TILLOTSON_ETA_CUT), |x| {
                reader::check(
                    x,
                    reader::quantity(x, Dim::NONE, diags),
                    |v| v > 0.0 && v <= 1.0,
                    "in (0, 1]",
                    diags,
                )
            })
            .map(|eta_cut| match kind {
                "cut" => Tension::Cut { eta_cut },
                _ => Tension::Zero { eta_cut },
            }),
        _ => r
            .require("p_min", "-2.44 GPa", diags)
            .and_then(|x| reader::quantity(x, Dim::PRESSURE, diags))
            .map(|p_min| Tension::Floor { p_min }),
    };
    r.finish(diags);
    t
}
