//! `strength { shear_modulus G  yield von_mises { stress Y } }` inside a
//! material block.

use super::reader::{self, BlockReader};
use crate::config::{JohnsonCook, Strength, Yield};
use crate::workflow::ast::{Block, Entry};
use crate::workflow::diagnostics::{Diagnostic, Diagnostics};
use crate::workflow::units::Dim;

const YIELD_MODELS: &[&str] = &["von_mises", "johnson_cook"];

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

/// `yield von_mises { stress Y }` or `yield johnson_cook { ... }`.
fn yield_model(e: &Entry, material: &str, diags: &mut Diagnostics) -> Option<Yield> {
    let kind = reader::word(e, YIELD_MODELS, diags)?;
    let empty = Block {
        entries: Vec::new(),
        span: e.span(),
    };
    let block = e.block.as_ref().unwrap_or(&empty);
    let mut r = BlockReader::new(block, format!("`yield {kind}` of material `{material}`"), diags);
    let model = match kind {
        "johnson_cook" => johnson_cook(&mut r, diags).map(Yield::JohnsonCook),
        _ => r
            .positive("stress", "414 MPa", Dim::PRESSURE, diags)
            .map(|stress| Yield::VonMises { stress }),
    };
    r.finish(diags);
    model
}

/// The parameters of `yield johnson_cook { a 324 MPa  b 114 MPa  n 0.42
/// c 0.002  m 1.34  reference_strain_rate 1  room_temperature 293 K
/// melt_temperature 933 K  heat_capacity 896 J/kg/K }`.
fn johnson_cook(r: &mut BlockReader, diags: &mut Diagnostics) -> Option<JohnsonCook> {
    let mut at_least_zero = |key: &'static str, example: &str, dim: Dim, diags: &mut Diagnostics| {
        r.require(key, example, diags)
            .and_then(|x| reader::non_negative(x, dim, diags))
    };
    let b = at_least_zero("b", "114 MPa", Dim::PRESSURE, diags);
    let c = at_least_zero("c", "0.002", Dim::NONE, diags);
    let n = r.positive("n", "0.42", Dim::NONE, diags);
    let a = r.positive("a", "324 MPa", Dim::PRESSURE, diags);
    let m = r.positive("m", "1.34", Dim::NONE, diags);
    let rate = r.positive("reference_strain_rate", "1", Dim::new(0, 0, -1, 0), diags);
    let room = r.positive("room_temperature", "293 K", Dim::TEMPERATURE, diags);
    let melt_entry = r.require("melt_temperature", "933 K", diags);
    let melt = melt_entry.and_then(|x| reader::positive(x, Dim::TEMPERATURE, diags));
    let cp = r.positive("heat_capacity", "896 J/kg/K", Dim::new(2, 0, -2, -1), diags);
    if let (Some(room), Some(melt), Some(entry)) = (room, melt, melt_entry) {
        if melt <= room {
            diags.push(Diagnostic::error(
                entry.span(),
                format!("`melt_temperature` ({melt} K) must exceed `room_temperature` ({room} K)"),
            ));
            return None;
        }
    }
    Some(JohnsonCook {
        a: a?,
        b: b?,
        n: n?,
        c: c?,
        m: m?,
        reference_strain_rate: rate?,
        room_temperature: room?,
        melt_temperature: melt?,
        heat_capacity: cp?,
    })
}
