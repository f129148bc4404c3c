//! `simulation "name" { dimensions, geometry, scheme, kernel, viscosity, domain, gravity }`.

use super::absorbing;
use super::reader::{self, block_name, BlockReader};
use crate::config::{Boundary, Domain, Geometry, KernelConfig, Scheme, Smoothing, SsphDensity, Viscosity};
use crate::kernel::KernelKind;
use crate::workflow::ast::{Entry, ValueKind};
use crate::workflow::diagnostics::{Diagnostic, Diagnostics};
use crate::workflow::units::Dim;

pub struct Simulation {
    pub name: String,
    pub dimensions: usize,
    pub geometry: Geometry,
    pub scheme: Scheme,
    pub kernel: KernelConfig,
    pub viscosity: Viscosity,
    pub domain: Domain,
    pub gravity: Option<Vec<f64>>,
}

/// Default DISPH exponent: Y = p ΔV, the pressure-energy form (Hopkins 2013).
pub const DISPH_ALPHA: f64 = 1.0;

/// Whether a simulation name is plain: it names the output and checkpoint
/// directories, so it must not climb out of them, hide them or hold a
/// separator or control character.
pub fn plain_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

pub fn resolve(e: &Entry, diags: &mut Diagnostics) -> Option<Simulation> {
    let name = block_name(e, diags).filter(|n| {
        let ok = plain_name(n);
        if !ok {
            let span = e.value.as_ref().map_or(e.key.span, |v| v.span);
            diags.push(
                Diagnostic::error(span, format!("simulation name {n:?} is not a plain name")).with_hint(
                    "the name becomes a directory: use letters, digits, `_`, `-` and `.`, not starting with `.`",
                ),
            );
        }
        ok
    });
    let block = reader::block(e, "simulation \"name\" { dimensions 2 }", diags)?;
    let mut r = BlockReader::new(block, "`simulation`", diags);
    let dimensions = r
        .require("dimensions", "1|2|3", diags)
        .and_then(|d| reader::integer(d, 1, diags).map(|n| (d, n)))
        .and_then(|(d, n)| {
            if (1..=3).contains(&n) {
                Some(n as usize)
            } else {
                diags.push(Diagnostic::error(
                    d.value.as_ref().expect("has a value").span,
                    format!("`dimensions` must be 1, 2 or 3, found {n}"),
                ));
                None
            }
        });
    let geometry_entry = r.get("geometry");
    let scheme = r.get("scheme").map_or(
        Some(Scheme::Ssph {
            density: SsphDensity::Summation,
        }),
        |s| scheme(s, diags),
    );
    let kernel = r.get("kernel").map_or(
        Some(KernelConfig {
            kind: KernelKind::CubicSpline,
            smoothing: Smoothing::Eta(KernelKind::CubicSpline.default_eta()),
            h_min: None,
            h_max: None,
        }),
        |k| kernel(k, diags),
    );
    let viscosity = r.get("viscosity").map_or(
        Some(Viscosity {
            alpha: 1.0,
            beta: 2.0,
            balsara: true,
        }),
        |v| viscosity(v, diags),
    );
    let domain_entry = r.get("domain");
    let gravity_entry = r.get("gravity");
    r.finish(diags);
    let dim = dimensions?;
    let geometry = match geometry_entry {
        Some(g) => geometry(g, dim, diags)?,
        None => Geometry::Cartesian,
    };
    let domain = match domain_entry {
        Some(d) => domain(d, dim, geometry, diags),
        None => Some(Domain {
            min: None,
            max: None,
            boundary: default_boundaries(dim, geometry),
            absorbing: None,
        }),
    };
    let gravity = match gravity_entry {
        Some(g) => Some(reader::vector(g, Dim::ACCELERATION, dim, diags)?),
        None => None,
    };
    if let (Geometry::Axisymmetric, Some(g), Some(e)) = (geometry, &gravity, gravity_entry) {
        if g[0] != 0.0 {
            diags.push(
                Diagnostic::error(
                    e.value.as_ref().expect("read").span,
                    format!(
                        "axisymmetric gravity must point along the axis z, found a radial component {} m/s²",
                        g[0]
                    ),
                )
                .with_hint("write it as (0, -9.81 m/s^2)"),
            );
            return None;
        }
    }
    Some(Simulation {
        name: name?,
        dimensions: dim,
        geometry,
        scheme: scheme?,
        kernel: kernel?,
        viscosity: viscosity?,
        domain: domain?,
        gravity,
    })
}

fn scheme(e: &Entry, diags: &mut Diagnostics) -> Option<Scheme> {
    let kind = reader::word(e, &["ssph", "disph"], diags)?;
    let Some(block) = &e.block else {
        return Some(match kind {
            "ssph" => Scheme::Ssph {
                density: SsphDensity::Summation,
            },
            _ => Scheme::Disph {
                alpha: DISPH_ALPHA,
                p_min: None,
            },
        });
    };
    let mut r = BlockReader::new(block, format!("scheme `{kind}`"), diags);
    let scheme = if kind == "disph" {
        let alpha = r.get("alpha").map_or(Some(DISPH_ALPHA), |a| {
            reader::check(
                a,
                reader::quantity(a, Dim::NONE, diags),
                |x| x > 0.0 && x <= 1.0,
                "in (0, 1]",
                diags,
            )
        });
        let p_min = match r.get("p_min") {
            Some(p) => Some(reader::non_negative(p, Dim::PRESSURE, diags)?),
            None => None,
        };
        alpha.map(|alpha| Scheme::Disph { alpha, p_min })
    } else {
        r.get("density")
            .map_or(Some("summation"), |d| {
                reader::word(d, &["summation", "continuity"], diags)
            })
            .map(|d| Scheme::Ssph {
                density: if d == "continuity" {
                    SsphDensity::Continuity
                } else {
                    SsphDensity::Summation
                },
            })
    };
    r.finish(diags);
    scheme
}

fn kernel(e: &Entry, diags: &mut Diagnostics) -> Option<KernelConfig> {
    let names: Vec<&str> = KernelKind::ALL.iter().map(|k| k.name()).collect();
    let kind = reader::word(e, &names, diags).and_then(KernelKind::from_name);
    let mut smoothing = kind.map(|k| Smoothing::Eta(k.default_eta()));
    let (mut h_min, mut h_max) = (None, None);
    if let Some(block) = &e.block {
        let mut r = BlockReader::new(block, "`kernel`", diags);
        let eta = r.get("eta");
        let neighbours = r.get("neighbours");
        match (eta, neighbours) {
            (Some(a), Some(b)) => {
                reader::conflict(a, b, "`kernel`", diags);
                smoothing = None;
            }
            (Some(eta), None) => smoothing = reader::positive(eta, Dim::NONE, diags).map(Smoothing::Eta),
            (None, Some(n)) => smoothing = reader::positive(n, Dim::NONE, diags).map(Smoothing::Neighbours),
            (None, None) => {}
        }
        let lo = r.get("h_min");
        let hi = r.get("h_max");
        h_min = lo.and_then(|x| reader::positive(x, Dim::LENGTH, diags));
        h_max = hi.and_then(|x| reader::positive(x, Dim::LENGTH, diags));
        if let (Some(a), Some(b), Some(lo), Some(hi)) = (h_min, h_max, lo, hi) {
            if a >= b {
                diags.push(
                    Diagnostic::error(hi.key.span, format!("`h_max` ({b}) must exceed `h_min` ({a})"))
                        .with_note(lo.key.span, "`h_min` is set here"),
                );
            }
        }
        r.finish(diags);
    }
    Some(KernelConfig {
        kind: kind?,
        smoothing: smoothing?,
        h_min,
        h_max,
    })
}

fn viscosity(e: &Entry, diags: &mut Diagnostics) -> Option<Viscosity> {
    reader::no_value(e, diags);
    let block = reader::block(e, "viscosity { alpha 1.0 beta 2.0 balsara on }", diags)?;
    let mut r = BlockReader::new(block, "`viscosity`", diags);
    let alpha = r
        .get("alpha")
        .map_or(Some(1.0), |a| reader::non_negative(a, Dim::NONE, diags));
    let beta = r
        .get("beta")
        .map_or(Some(2.0), |b| reader::non_negative(b, Dim::NONE, diags));
    let balsara = r.get("balsara").map_or(Some(true), |b| reader::boolean(b, diags));
    r.finish(diags);
    Some(Viscosity {
        alpha: alpha?,
        beta: beta?,
        balsara: balsara?,
    })
}

/// `geometry cartesian|axisymmetric`; axisymmetric needs 2 dimensions.
fn geometry(e: &Entry, dim: usize, diags: &mut Diagnostics) -> Option<Geometry> {
    reader::no_block(e, diags);
    let g = match reader::word(e, &Geometry::NAMES, diags)? {
        "axisymmetric" => Geometry::Axisymmetric,
        _ => Geometry::Cartesian,
    };
    if g == Geometry::Axisymmetric && dim != 2 {
        diags.push(
            Diagnostic::error(
                e.value.as_ref().expect("read").span,
                format!("`geometry axisymmetric` needs `dimensions 2` (r, z), found {dim}"),
            )
            .with_hint("use `dimensions 2` with x as the radius r and y as the axis z"),
        );
        return None;
    }
    Some(g)
}

/// Open on every axis, except that the axis r = 0 of an axisymmetric run
/// is a mirror.
fn default_boundaries(dim: usize, geometry: Geometry) -> Vec<Boundary> {
    let mut b = vec![Boundary::Open; dim];
    if geometry == Geometry::Axisymmetric {
        b[0] = Boundary::Mirror;
    }
    b
}

fn boundaries(e: &Entry, dim: usize, diags: &mut Diagnostics) -> Option<Vec<Boundary>> {
    let parse = |w: &str| match w {
        "periodic" => Boundary::Periodic,
        "mirror" => Boundary::Mirror,
        _ => Boundary::Open,
    };
    let v = e.value.as_ref();
    match v.map(|v| &v.kind) {
        Some(ValueKind::List(items) | ValueKind::Tuple { items, unit: None }) => {
            if items.len() != dim {
                diags.push(
                    Diagnostic::error(v.expect("matched").span, format!("`boundary` needs one kind per axis ({dim}), found {}", items.len()))
                        .with_hint("write one kind for all axes, e.g. `boundary periodic`, or one per axis, e.g. `boundary [periodic, open]`"),
                );
                return None;
            }
            let kinds: Option<Vec<Boundary>> = items
                .iter()
                .map(|i| reader::word_value(i, "boundary", &Boundary::NAMES, diags).map(parse))
                .collect();
            kinds
        }
        _ => reader::word(e, &Boundary::NAMES, diags).map(|w| vec![parse(w); dim]),
    }
}

fn domain(e: &Entry, dim: usize, geometry: Geometry, diags: &mut Diagnostics) -> Option<Domain> {
    reader::no_value(e, diags);
    let block = reader::block(e, "domain { min (0, 0) max (1, 1) boundary periodic }", diags)?;
    let mut r = BlockReader::new(block, "`domain`", diags);
    let min_e = r.get("min");
    let max_e = r.get("max");
    let boundary_e = r.get("boundary");
    let absorbing_e = r.get("absorbing");
    let boundary = boundary_e.map_or(Some(default_boundaries(dim, geometry)), |b| {
        reader::no_block(b, diags);
        boundaries(b, dim, diags)
    });
    r.finish(diags);
    let min = min_e.map(|m| reader::vector(m, Dim::LENGTH, dim, diags));
    let max = max_e.map(|m| reader::vector(m, Dim::LENGTH, dim, diags));
    if let (Some(Some(lo)), Some(Some(hi)), Some(hi_e)) = (&min, &max, max_e) {
        if let Some(axis) = (0..dim).find(|&a| lo[a] >= hi[a]) {
            diags.push(
                Diagnostic::error(
                    hi_e.value.as_ref().expect("read").span,
                    format!(
                        "domain `max` must exceed `min` on every axis; axis {axis} has min {} and max {}",
                        lo[axis], hi[axis]
                    ),
                )
                .with_note(min_e.expect("read").key.span, "`min` is set here"),
            );
            return None;
        }
    }
    let boundary = boundary?;
    if boundary.contains(&Boundary::Periodic) && (min_e.is_none() || max_e.is_none()) {
        diags.push(
            Diagnostic::error(block.span, "periodic boundaries need the domain's `min` and `max`")
                .with_hint("add `min (...)` and `max (...)` to `domain`"),
        );
        return None;
    }
    // A bound that was given but invalid has been reported: stop here.
    let (Some(min), Some(max)) = (
        min.map_or(Some(None), |m| m.map(Some)),
        max.map_or(Some(None), |m| m.map(Some)),
    ) else {
        return None;
    };
    let at = boundary_e.map_or(block.span, |b| b.value.as_ref().map_or(b.key.span, |v| v.span));
    if geometry == Geometry::Axisymmetric {
        if boundary[0] != Boundary::Mirror {
            diags.push(
                Diagnostic::error(at, format!("the radius axis of an axisymmetric run is bounded by the axis r = 0: its boundary must be `mirror`, found `{}`", boundary[0].name()))
                    .with_hint("write `boundary [mirror, open]`, or leave `boundary` out"),
            );
            return None;
        }
        if let (Some(lo), Some(m)) = (&min, min_e) {
            if lo[0] != 0.0 {
                diags.push(
                    Diagnostic::error(
                        m.value.as_ref().expect("read").span,
                        format!(
                            "an axisymmetric domain starts at the axis, r = 0; found min r = {} m",
                            lo[0]
                        ),
                    )
                    .with_hint("set the first component of `min` to 0"),
                );
                return None;
            }
        }
    } else if boundary.contains(&Boundary::Mirror) && min.is_none() {
        diags.push(
            Diagnostic::error(at, "a mirror boundary is the domain's lower face: it needs `min`")
                .with_hint("add `min (...)` to `domain`; the mirror plane is min along each mirror axis"),
        );
        return None;
    }
    let absorbing = match absorbing_e {
        Some(a) => {
            let bounds = absorbing::Bounds {
                min: min.as_deref(),
                max: max.as_deref(),
                boundary: &boundary,
            };
            Some(absorbing::resolve(a, dim, geometry, &bounds, diags)?)
        }
        None => None,
    };
    Some(Domain {
        min,
        max,
        boundary,
        absorbing,
    })
}
