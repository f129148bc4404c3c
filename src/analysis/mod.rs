//! Reference solutions and error metrics for the verification tests (docs/references.md §7–§13).
//!
//! Plain functions on slices, independent of the engine:
//! - [`riemann`]: exact ideal-gas Riemann solver (Sod), also on a periodic tube;
//! - [`errors`]: L1 norms, binned L1, relative scatter;
//! - [`sedov`]: Sedov–Taylor self-similar solution, `ξ0`, measured shock radius;
//! - [`kh`]: Kelvin–Helmholtz mode amplitude and linear growth rate;
//! - [`hydrostatic`]: square-test pressure scatter and shape error;
//! - [`gresho`]: Gresho–Chan vortex;
//! - [`impact`]: peak shock pressure (P_cc, n), crater, ejecta and energy of impacts;
//! - [`measure`]: the accuracy figures of a finished run of a shipped problem.

pub mod errors;
pub mod gresho;
pub mod hydrostatic;
pub mod impact;
pub mod kh;
pub mod measure;
pub mod riemann;
pub mod sedov;

pub use errors::{binned_l1, l1_error, relative_scatter};
pub use gresho::{gresho_pressure, gresho_v_phi, gresho_velocity, GRESHO_DENSITY};
pub use hydrostatic::{pressure_scatter, square_shape_error, Rect};
pub use kh::{kh_growth_time, kh_linear_growth_rate, kh_mode_amplitude};
pub use riemann::{sod_periodic_profile, solve, PeriodicRiemann, RiemannSolution, RiemannState, Wave};
pub use sedov::{sedov_radius, sedov_xi0, sedov_xi0_numerical, shock_radius, shock_radius_binned, SedovProfile};
