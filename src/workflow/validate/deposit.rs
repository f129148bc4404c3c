//! `deposit NAME { center (..) energy E radius R }`: energy added at t = 0.

use super::reader::{self, BlockReader};
use crate::config::Deposit;
use crate::workflow::ast::Entry;
use crate::workflow::diagnostics::Diagnostics;
use crate::workflow::units::Dim;

pub fn resolve_all(list: &[(String, &Entry)], dim: usize, diags: &mut Diagnostics) -> Vec<Deposit> {
    list.iter()
        .filter_map(|(name, e)| resolve(name, e, dim, diags))
        .collect()
}

fn resolve(name: &str, e: &Entry, dim: usize, diags: &mut Diagnostics) -> Option<Deposit> {
    let block = reader::block(e, "deposit blast { center (0.5, 0.5) energy 1.0 radius 0.02 }", diags)?;
    let mut r = BlockReader::new(block, format!("deposit `{name}`"), diags);
    let center = r
        .require("center", "(...)", diags)
        .and_then(|x| reader::vector(x, Dim::LENGTH, dim, diags));
    // Energy per unit length in 2D and per unit area in 1D.
    let energy_dim = Dim::new(Dim::ENERGY.length - (3 - dim as i8), 1, -2, 0);
    let energy = r
        .require("energy", "1.0", diags)
        .and_then(|x| reader::positive(x, energy_dim, diags));
    let radius = r.positive("radius", "0.02", Dim::LENGTH, diags);
    r.finish(diags);
    Some(Deposit {
        name: name.to_string(),
        center: center?,
        energy: energy?,
        radius: radius?,
    })
}
