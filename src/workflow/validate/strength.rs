//! `strength { shear_modulus G  yield von_mises { stress Y } }` inside a
//! material block, and the check that the scene's geometry supports it.

use super::reader::{self, BlockReader};
use crate::config::{Geometry, Strength, Yield};
use crate::workflow::ast::{Block, Entry};
use crate::workflow::diagnostics::{Diagnostic, Diagnostics};
use crate::workflow::units::Dim;

const YIELD_MODELS: &[&str] = &["von_mises"];

/// The strength of material `material` from its `strength` entry.
pub fn resolve(e: &Entry, material: &str, diags: &mut Diagnostics) -> Option<Strength> {
    reader::no_value(e, diags);
    let example = "strength { shear_modulus 27.6 GPa  yield von_mises { stress 414 MPa } }";
    let block = reader::block(e, example, diags)?;
    let mut r = BlockReader::new(block, format!("`strength` of material `{material}`"), diags);
    let g = r.positive("shear_modulus", "27.6 GPa", Dim::PRESSURE, diags);
    let y = r.require("yield", "von_mises { stress 414 MPa }", diags);
    r.finish(diags);
    let yield_model = y.and_then(|y| yield_model(y, material, diags));
    Some(Strength {
        shear_modulus: g?,
        yield_model: yield_model?,
    })
}

/// `yield von_mises { stress Y }`.
fn yield_model(e: &Entry, material: &str, diags: &mut Diagnostics) -> Option<Yield> {
    let kind = reader::word(e, YIELD_MODELS, diags)?;
    let empty = Block {
        entries: Vec::new(),
        span: e.span(),
    };
    let block = e.block.as_ref().unwrap_or(&empty);
    let mut r = BlockReader::new(block, format!("`yield {kind}` of material `{material}`"), diags);
    let stress = r.positive("stress", "414 MPa", Dim::PRESSURE, diags);
    r.finish(diags);
    Some(Yield::VonMises { stress: stress? })
}

/// Reports each material given strength in an axisymmetric scene: the
/// hoop stress is not modelled.
pub fn check_geometry(materials: &[(String, &Entry)], geometry: Geometry, diags: &mut Diagnostics) {
    if geometry != Geometry::Axisymmetric {
        return;
    }
    for (name, e) in materials {
        let Some(block) = &e.block else { continue };
        for s in block.entries.iter().filter(|s| s.key.value == "strength") {
            diags.push(
                Diagnostic::error(
                    s.key.span,
                    format!("material `{name}` has strength, which ejecta models in Cartesian geometry only; the scene is axisymmetric"),
                )
                .with_hint("use `geometry cartesian` (1D, 2D plane strain or 3D), or remove `strength` for a fluid"),
            );
        }
    }
}
