//! The SPH physics that plugs into the engine: a [`Scheme`] supplies the
//! weight each particle carries into the kernel sums and closes the
//! thermodynamics; the density and force passes are written once, generic
//! over dimension, kernel and scheme.
//!
//! Both schemes share one form (Hopkins 2013): with weights w (the mass in
//! SSPH, Y = p^α ΔV in DISPH), kernel sums w̄_i = Σ_j w_j W_ij(h_i),
//! coefficients g_i = P_i/w̄_i² and grad-h coefficients c_i,
//!   m_i dv_i/dt = −Σ_j [w_i g_i (w_j − c_i m_j) ∇_i W_ij(h_i)
//!                       + w_j g_j (w_i − c_j m_i) ∇_i W_ij(h_j)],
//!   m_i du_i/dt =  Σ_j w_i g_i (w_j − c_i m_j) v_ij·∇_i W_ij(h_i),
//! plus artificial viscosity. SSPH has g = P/ρ² (Springel & Hernquist
//! 2002); DISPH has g = ȳ^(1/α−2), P = ȳ^(1/α) (Saitoh & Makino 2013).

pub mod arrays;
pub mod density;
pub mod disph;
pub mod force;
pub mod geometry;
pub mod particles;
pub mod ssph;

use crate::eos::Eos;
use particles::{Derived, State};

pub use disph::Disph;
pub use ssph::Ssph;

/// A formulation of SPH: its weights and how it closes the thermodynamics.
pub trait Scheme: Clone + Send + Sync + 'static {
    const NAME: &'static str;
    /// Whether ρ is integrated with the continuity equation rather than summed.
    fn evolves_density(&self) -> bool;

    /// Sets `d.weight` at the predicted state, before the density pass.
    fn weights<const D: usize>(&self, s: &State<D>, d: &mut Derived<D>, eos: &[Eos]);

    /// After the kernel sums: the density (where summed), pressure, sound
    /// speed and force coefficient of every particle.
    fn close<const D: usize>(&self, s: &State<D>, d: &mut Derived<D>, eos: &[Eos]);

    /// Scheme-specific snapshot datasets: name, SI unit, a value per particle.
    fn output_fields<const D: usize>(&self, d: &Derived<D>) -> Vec<Output>;
}

/// A snapshot dataset a scheme computes.
pub struct Output {
    pub name: &'static str,
    /// Its SI unit in 3D and (r, z).
    pub unit: &'static str,
    /// Whether it is per unit length in planar 2D and per unit area in 1D,
    /// as the masses are.
    pub extensive: bool,
    pub values: Vec<f64>,
}

/// A quantity that went wrong at one particle.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    /// Index into the current (sorted) arrays.
    pub index: usize,
    pub quantity: &'static str,
    pub value: f64,
    pub reason: &'static str,
}
