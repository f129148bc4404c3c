//! ejecta: Smoothed Particle Hydrodynamics for meteorite and planetary impacts.
//!
//! Front end ([`workflow`]) → resolved configuration ([`config`]) → engine
//! ([`run`]): the engine ([`tree`], [`integrate`], [`io`], [`parallel`]) is
//! generic; the physics ([`sph`], [`eos`], [`kernel`], [`physics`]) plugs into it.
//! [`analysis`] and [`render`] work on the snapshots it writes; [`campaign`]
//! and [`study`] run matrices of workflows and weigh their cost and accuracy.

// Index loops over the D components of small fixed-size vectors read like
// the equations they implement.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod campaign;
pub mod cli;
pub mod config;
pub mod eos;
pub mod error;
pub mod ic;
pub mod integrate;
pub mod io;
pub mod kernel;
pub mod materials;
pub mod parallel;
pub mod physics;
pub mod render;
pub mod run;
pub mod sph;
pub mod study;
pub mod tree;
pub mod workflow;
