//! `absorbing { r_max 30 mm  z_min -30 mm  width 6 mm }` in `domain`:
//! sponge layers of one width inside the faces named, each face at the
//! coordinate given.

use super::reader::{self, BlockReader};
use crate::config::{Absorbing, Boundary, Face, Geometry};
use crate::workflow::ast::Entry;
use crate::workflow::diagnostics::{Diagnostic, Diagnostics};
use crate::workflow::units::Dim;

const EXAMPLE: &str = "absorbing { x_max 30 mm  width 6 mm }";

/// The faces a scene of `dim` axes can name: (key, axis, upper). The axis
/// r = 0 of an axisymmetric run is no face.
fn face_keys(dim: usize, geometry: Geometry) -> Vec<(&'static str, usize, bool)> {
    if geometry == Geometry::Axisymmetric {
        return vec![("r_max", 0, true), ("z_min", 1, false), ("z_max", 1, true)];
    }
    const CARTESIAN: [(&str, usize, bool); 6] = [
        ("x_min", 0, false),
        ("x_max", 0, true),
        ("y_min", 1, false),
        ("y_max", 1, true),
        ("z_min", 2, false),
        ("z_max", 2, true),
    ];
    CARTESIAN[..2 * dim].to_vec()
}

/// The domain's bounds and boundary kinds, which the faces must respect.
pub struct Bounds<'a> {
    pub min: Option<&'a [f64]>,
    pub max: Option<&'a [f64]>,
    pub boundary: &'a [Boundary],
}

pub fn resolve(
    e: &Entry,
    dim: usize,
    geometry: Geometry,
    bounds: &Bounds,
    diags: &mut Diagnostics,
) -> Option<Absorbing> {
    reader::no_value(e, diags);
    let block = reader::block(e, EXAMPLE, diags)?;
    let mut r = BlockReader::new(block, "`absorbing`", diags);
    let width_e = r.require("width", "6 mm", diags);
    let named: Vec<(&Entry, Face)> = face_keys(dim, geometry)
        .into_iter()
        .filter_map(|(key, axis, upper)| {
            let f = r.get(key)?;
            let at = reader::quantity(f, Dim::LENGTH, diags)?;
            Some((f, Face { axis, upper, at }))
        })
        .collect();
    r.finish(diags);
    let width = reader::positive(width_e?, Dim::LENGTH, diags)?;
    if named.is_empty() {
        let keys: Vec<&str> = face_keys(dim, geometry).iter().map(|k| k.0).collect();
        diags.push(
            Diagnostic::error(block.span, "`absorbing` names no face").with_hint(format!(
                "name each absorbing face with its coordinate, one of {}",
                keys.join(", ")
            )),
        );
        return None;
    }
    // Every misplaced face is reported, not only the first.
    let misplaced = named
        .iter()
        .filter(|(f, face)| !face_fits(f, face, width, bounds, diags))
        .count();
    (misplaced == 0 && layers_apart(&named, width, diags)).then(|| Absorbing {
        width,
        faces: named.into_iter().map(|(_, f)| f).collect(),
    })
}

/// A face on an open axis, inside the domain's bounds, whose layer stays on
/// the domain's side of the axis or mirror plane.
fn face_fits(e: &Entry, face: &Face, width: f64, bounds: &Bounds, diags: &mut Diagnostics) -> bool {
    let span = e.value.as_ref().map_or(e.key.span, |v| v.span);
    let key = &e.key.value;
    let kind = bounds.boundary[face.axis];
    let problem = if kind == Boundary::Periodic {
        Some(format!(
            "`{key}` is on a periodic axis, which has no face for waves to leave by"
        ))
    } else if kind == Boundary::Mirror && !face.upper {
        Some(format!(
            "`{key}` is the mirror plane of its axis; only its upper face can absorb"
        ))
    } else if bounds.min.is_some_and(|m| face.at <= m[face.axis]) || bounds.max.is_some_and(|m| face.at >= m[face.axis])
    {
        Some(format!(
            "`{key}` at {} m is not inside the domain's `min` and `max`",
            face.at
        ))
    } else if kind == Boundary::Mirror {
        let plane = bounds.min.map_or(0.0, |m| m[face.axis]);
        (face.at - width <= plane).then(|| {
            format!(
                "the layer of `{key}` at {} m, {width} m wide, reaches the mirror plane at {plane} m",
                face.at
            )
        })
    } else {
        None
    };
    if let Some(p) = &problem {
        diags.push(Diagnostic::error(span, p.clone()).with_hint(
            "an absorbing layer lies inside an open face of the domain: `width` inwards from the coordinate given",
        ));
    }
    problem.is_none()
}

/// The lower and upper layers of one axis must not overlap.
fn layers_apart(named: &[(&Entry, Face)], width: f64, diags: &mut Diagnostics) -> bool {
    for (lo_e, lo) in named.iter().filter(|(_, f)| !f.upper) {
        if let Some((hi_e, hi)) = named.iter().find(|(_, f)| f.upper && f.axis == lo.axis) {
            if hi.at - lo.at <= 2.0 * width {
                diags.push(
                    Diagnostic::error(
                        hi_e.value.as_ref().map_or(hi_e.key.span, |v| v.span),
                        format!(
                            "the layers of `{}` and `{}` overlap: the faces are {} m apart, less than twice the width {width} m",
                            lo_e.key.value,
                            hi_e.key.value,
                            hi.at - lo.at
                        ),
                    )
                    .with_note(lo_e.key.span, "the other face")
                    .with_hint("move the faces apart or narrow `width`"),
                );
                return false;
            }
        }
    }
    true
}
