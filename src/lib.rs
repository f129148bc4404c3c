//! ejecta: Smoothed Particle Hydrodynamics for meteorite and planetary impacts.

pub mod eos;
pub mod kernel;
