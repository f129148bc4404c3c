//! ejecta: Smoothed Particle Hydrodynamics for meteorite and planetary impacts.

pub mod analysis;
pub mod cli;
pub mod config;
pub mod eos;
pub mod io;
pub mod kernel;
pub mod materials;
pub mod workflow;
