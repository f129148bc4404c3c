//! The material library: Tillotson parameter sets from the literature, kept
//! in `library.ron` and compiled into the binary. Each entry records its source.

use crate::eos::{Tension, Tillotson};
use serde::Deserialize;
use std::sync::OnceLock;

/// One library entry: the ten Tillotson parameters (SI) and their source.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct Preset {
    pub name: String,
    pub source: String,
    pub rho0: f64,
    pub big_a: f64,
    pub big_b: f64,
    pub a: f64,
    pub b: f64,
    pub alpha: f64,
    pub beta: f64,
    pub e0: f64,
    pub e_iv: f64,
    pub e_cv: f64,
}

impl Preset {
    /// The Tillotson EOS of this preset with a tension treatment and
    /// sound-speed floor.
    pub fn tillotson(&self, tension: Tension, cs_min: f64) -> Tillotson {
        Tillotson {
            rho0: self.rho0,
            big_a: self.big_a,
            big_b: self.big_b,
            a: self.a,
            b: self.b,
            alpha: self.alpha,
            beta: self.beta,
            e0: self.e0,
            e_iv: self.e_iv,
            e_cv: self.e_cv,
            tension,
            cs_min,
        }
    }
}

const LIBRARY: &str = include_str!("library.ron");

/// All presets, parsed once.
pub fn presets() -> &'static [Preset] {
    static PRESETS: OnceLock<Vec<Preset>> = OnceLock::new();
    PRESETS.get_or_init(|| ron::from_str(LIBRARY).expect("the built-in material library is valid RON"))
}

pub fn preset(name: &str) -> Option<&'static Preset> {
    presets().iter().find(|p| p.name == name)
}

pub fn preset_names() -> Vec<&'static str> {
    presets().iter().map(|p| p.name.as_str()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn library_holds_every_documented_material() {
        let names = preset_names();
        for n in [
            "aluminium",
            "iron",
            "granite",
            "basalt",
            "water",
            "ice",
            "wet_tuff",
            "dry_tuff",
            "olivine",
        ] {
            assert!(names.contains(&n), "{n} missing");
        }
        assert!(presets().iter().all(|p| !p.source.is_empty()));
    }

    #[test]
    fn bulk_sound_speeds_match_the_reference_table() {
        // c0 = sqrt(A/rho0), docs/references.md §5.
        for (name, c0) in [
            ("aluminium", 5277.0),
            ("water", 1478.0),
            ("wet_tuff", 2253.0),
            ("granite", 2592.0),
        ] {
            let p = preset(name).unwrap();
            let c = (p.big_a / p.rho0).sqrt();
            assert!((c - c0).abs() < 1.0, "{name}: {c}");
        }
    }
}
