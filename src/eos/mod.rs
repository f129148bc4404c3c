//! Equations of state.
//!
//! Every EOS gives the pressure `p(ρ, u)` and adiabatic sound speed `c(ρ, u)` from the
//! density `ρ` (kg/m³) and specific internal energy `u` (J/kg), in SI units throughout.
//! The sound speed is the thermodynamic one,
//! `c² = (∂P/∂ρ)_u + (P/ρ²)(∂P/∂u)_ρ`, evaluated analytically.
//!
//! Densities must be positive and finite; the functions do not check this on the hot path.

mod hugoniot;
mod ideal_gas;
mod isentrope;
mod mie_gruneisen;
mod murnaghan;
mod stiffened_gas;
mod tillotson;

use std::fmt;

use serde::{Deserialize, Serialize};

pub use hugoniot::{planar_hugoniot, HugoniotState};
pub use ideal_gas::IdealGas;
pub use isentrope::isentrope_energy;
pub use mie_gruneisen::MieGruneisen;
pub use murnaghan::Murnaghan;
pub use stiffened_gas::StiffenedGas;
pub use tillotson::{Tension, Tillotson};

/// Common interface of all equations of state.
pub trait EquationOfState {
    /// Pressure (Pa) at density `rho` (kg/m³) and specific internal energy `u` (J/kg).
    fn pressure(&self, rho: f64, u: f64) -> f64;
    /// Adiabatic sound speed (m/s); never NaN and never negative.
    fn sound_speed(&self, rho: f64, u: f64) -> f64;
    /// Both at once (the hot path uses this; share the work).
    fn pressure_and_sound_speed(&self, rho: f64, u: f64) -> (f64, f64);
    /// Inverse for setting up bodies from a given pressure: the u >= 0 with p(rho, u) = p.
    fn internal_energy(&self, rho: f64, p: f64) -> Result<f64, EosError>;
}

/// What the rest of the code asks of an equation of state besides its
/// thermodynamics: its name, its parameters and scales.
pub trait EosKind {
    /// Machine-readable name, as the workflow language spells the kind.
    fn kind_name(&self) -> &'static str;
    /// Parameters as (attribute name, value), in the usual symbols (the
    /// snapshot's `Materials` group).
    fn parameters(&self) -> Vec<(&'static str, f64)>;
    /// Named choices as (attribute name, value), after the parameters.
    fn labels(&self) -> Vec<(&'static str, &'static str)> {
        Vec::new()
    }
    /// One line for `ejecta check`.
    fn describe(&self) -> String;
    /// c0² = (bulk modulus)/ρ0 of condensed matter: the scale against which
    /// a small negative internal energy of a cold state is round-off.
    fn cold_energy_scale(&self) -> Option<f64> {
        None
    }
    /// Reference (zero-pressure, cold) density ρ0 where the EOS defines one.
    fn reference_density(&self) -> Option<f64> {
        None
    }
    /// The material's stiffness as a pressure (bulk modulus, A, p_inf; 0 for
    /// an ideal gas): DISPH's default pressure floor is a small fraction of it.
    fn pressure_scale(&self) -> f64;
}

/// `Eos`, one variant per kind, and its dispatch to the kinds.
macro_rules! eos_kinds {
    ($($kind:ident),+ $(,)?) => {
        /// An equation of state chosen at run time.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        pub enum Eos {
            $($kind($kind),)+
        }

        $(impl From<$kind> for Eos {
            fn from(e: $kind) -> Self {
                Eos::$kind(e)
            }
        })+

        impl EquationOfState for Eos {
            #[inline]
            fn pressure(&self, rho: f64, u: f64) -> f64 {
                match self { $(Eos::$kind(e) => e.pressure(rho, u),)+ }
            }

            #[inline]
            fn sound_speed(&self, rho: f64, u: f64) -> f64 {
                match self { $(Eos::$kind(e) => e.sound_speed(rho, u),)+ }
            }

            #[inline]
            fn pressure_and_sound_speed(&self, rho: f64, u: f64) -> (f64, f64) {
                match self { $(Eos::$kind(e) => e.pressure_and_sound_speed(rho, u),)+ }
            }

            fn internal_energy(&self, rho: f64, p: f64) -> Result<f64, EosError> {
                match self { $(Eos::$kind(e) => e.internal_energy(rho, p),)+ }
            }
        }

        /// The kind's [`EosKind`] answers, without the trait in scope.
        impl Eos {
            /// Machine-readable name, as the workflow language spells the kind.
            pub fn kind_name(&self) -> &'static str {
                match self { $(Eos::$kind(e) => e.kind_name(),)+ }
            }

            /// Parameters as (attribute name, value), in the usual symbols.
            pub fn parameters(&self) -> Vec<(&'static str, f64)> {
                match self { $(Eos::$kind(e) => e.parameters(),)+ }
            }

            /// Named choices as (attribute name, value), after the parameters.
            pub fn labels(&self) -> Vec<(&'static str, &'static str)> {
                match self { $(Eos::$kind(e) => e.labels(),)+ }
            }

            /// One line for `ejecta check`.
            pub fn describe(&self) -> String {
                match self { $(Eos::$kind(e) => e.describe(),)+ }
            }

            /// c0² of condensed matter, `None` for gases.
            pub fn cold_energy_scale(&self) -> Option<f64> {
                match self { $(Eos::$kind(e) => e.cold_energy_scale(),)+ }
            }

            /// Reference (zero-pressure, cold) density ρ0 where the EOS defines one.
            pub fn reference_density(&self) -> Option<f64> {
                match self { $(Eos::$kind(e) => e.reference_density(),)+ }
            }

            /// The material's stiffness as a pressure, 0 for an ideal gas.
            pub fn pressure_scale(&self) -> f64 {
                match self { $(Eos::$kind(e) => e.pressure_scale(),)+ }
            }
        }
    };
}

eos_kinds!(IdealGas, Tillotson, StiffenedGas, Murnaghan, MieGruneisen);

/// `x` rounded to 12 significant digits, so that values converted from the
/// workflow's units print as written: 0.0002, not 0.00019999999999999998.
pub fn printable(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

/// Failure to invert an EOS for the internal energy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EosError {
    /// No `u >= 0` reproduces the requested pressure at this density.
    NoInternalEnergy {
        eos: &'static str,
        pressure: f64,
        density: f64,
    },
    /// The EOS is barotropic: the density alone fixes the pressure.
    Barotropic {
        eos: &'static str,
        pressure: f64,
        density: f64,
        barotropic_pressure: f64,
    },
    /// The root finder hit its iteration limit.
    NotConverged {
        eos: &'static str,
        pressure: f64,
        density: f64,
        iterations: u32,
    },
    /// Density not positive and finite, or pressure not finite.
    InvalidInput {
        eos: &'static str,
        pressure: f64,
        density: f64,
    },
}

impl EosError {
    /// `u` if it is an internal energy (finite, >= 0); otherwise the
    /// refusal of `eos` to give pressure `p` at density `rho`.
    pub(crate) fn energy_or_none(eos: &'static str, u: f64, p: f64, rho: f64) -> Result<f64, EosError> {
        if u >= 0.0 && u.is_finite() {
            Ok(u)
        } else {
            Err(EosError::NoInternalEnergy {
                eos,
                pressure: p,
                density: rho,
            })
        }
    }
}

impl fmt::Display for EosError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            EosError::NoInternalEnergy { eos, pressure, density } => write!(
                f,
                "no internal energy >= 0 gives pressure {pressure:e} Pa \
                 at density {density} kg/m3 for {eos}"
            ),
            EosError::Barotropic {
                eos,
                pressure,
                density,
                barotropic_pressure,
            } => write!(
                f,
                "{eos} is barotropic: at density {density} kg/m3 its pressure is \
                 {barotropic_pressure:e} Pa, so no internal energy gives pressure {pressure:e} Pa"
            ),
            EosError::NotConverged {
                eos,
                pressure,
                density,
                iterations,
            } => write!(
                f,
                "internal energy for pressure {pressure:e} Pa at density {density} kg/m3 \
                 did not converge in {iterations} iterations for {eos}"
            ),
            EosError::InvalidInput { eos, pressure, density } => write!(
                f,
                "invalid state for {eos}: density {density} kg/m3 (must be positive and finite), \
                 pressure {pressure:e} Pa (must be finite)"
            ),
        }
    }
}

impl std::error::Error for EosError {}

/// `sqrt(c2)` for `c2 > 0`, else 0 (also for NaN), then raised to `floor`.
#[inline]
pub(crate) fn floored_sqrt(c2: f64, floor: f64) -> f64 {
    let c = if c2 > 0.0 { c2.sqrt() } else { 0.0 };
    c.max(floor)
}

/// True when `rho` is a usable density and `p` a finite pressure.
#[inline]
pub(crate) fn valid_input(rho: f64, p: f64) -> bool {
    rho > 0.0 && rho.is_finite() && p.is_finite()
}

#[cfg(test)]
pub(crate) mod test_util {
    use super::{Tension, Tillotson};

    /// Aluminium, Melosh (1989) via miluphcuda `aluminum.till.cfg`, with
    /// tension kept and no sound-speed floor.
    pub fn aluminium() -> Tillotson {
        Tillotson {
            rho0: 2700.0,
            big_a: 75.2e9,
            big_b: 65.0e9,
            a: 0.5,
            b: 1.63,
            alpha: 5.0,
            beta: 5.0,
            e0: 5.0e6,
            e_iv: 3.0e6,
            e_cv: 13.9e6,
            tension: Tension::Allow,
            cs_min: 0.0,
        }
    }

    use super::EquationOfState;

    /// Thermodynamic c² = (∂P/∂ρ)_u + (P/ρ²)(∂P/∂u)_ρ by central differences.
    pub fn c2_finite_difference(eos: &impl EquationOfState, rho: f64, u: f64) -> f64 {
        let hr = 1e-5 * rho;
        let hu = 1e-5 * u.abs().max(1.0);
        let dp_drho = (eos.pressure(rho + hr, u) - eos.pressure(rho - hr, u)) / (2.0 * hr);
        let dp_du = (eos.pressure(rho, u + hu) - eos.pressure(rho, u - hu)) / (2.0 * hu);
        dp_drho + eos.pressure(rho, u) / (rho * rho) * dp_du
    }

    pub fn rel_diff(a: f64, b: f64) -> f64 {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_kinds() -> Vec<Eos> {
        vec![
            IdealGas { gamma: 1.4 }.into(),
            test_util::aluminium().into(),
            StiffenedGas {
                gamma: 4.4,
                p_inf: 6.0e8,
            }
            .into(),
            Murnaghan {
                rho0: 998.0,
                k0: 2.2e9,
                n: 7.0,
            }
            .into(),
            MieGruneisen::aluminium_6061().into(),
        ]
    }

    #[test]
    fn enum_dispatch_matches_inner_eos_and_names() {
        let rho = 1100.0;
        let u = 2.0e7;
        for eos in all_kinds() {
            let (p_inner, c_inner, name, rho0) = match &eos {
                Eos::IdealGas(e) => (e.pressure(rho, u), e.sound_speed(rho, u), "ideal_gas", None),
                Eos::Tillotson(e) => (e.pressure(rho, u), e.sound_speed(rho, u), "tillotson", Some(2700.0)),
                Eos::StiffenedGas(e) => (e.pressure(rho, u), e.sound_speed(rho, u), "stiffened_gas", None),
                Eos::Murnaghan(e) => (e.pressure(rho, u), e.sound_speed(rho, u), "murnaghan", Some(998.0)),
                Eos::MieGruneisen(e) => (e.pressure(rho, u), e.sound_speed(rho, u), "mie_gruneisen", Some(2703.0)),
            };
            let (p, c) = eos.pressure_and_sound_speed(rho, u);
            assert_eq!(p, p_inner);
            assert_eq!(c, c_inner);
            assert_eq!(eos.pressure(rho, u), p);
            assert_eq!(eos.sound_speed(rho, u), c);
            assert!(c > 0.0);
            assert_eq!(eos.kind_name(), name);
            assert_eq!(eos.reference_density(), rho0);
        }
        // Spot values: ideal gas p = 0.4 * 1100 * 2e7; Murnaghan p = (K0/7)((1100/998)^7 - 1).
        let kinds = all_kinds();
        approx::assert_relative_eq!(kinds[0].pressure(rho, u), 0.4 * 1100.0 * 2.0e7, max_relative = 1e-15);
        let p_m = 2.2e9 / 7.0 * ((1100.0_f64 / 998.0).powi(7) - 1.0);
        approx::assert_relative_eq!(kinds[3].pressure(rho, u), p_m, max_relative = 1e-14);
    }

    #[test]
    fn eos_ron_round_trip_preserves_parameters() {
        let mut kinds = all_kinds();
        kinds.push(
            Tillotson {
                tension: Tension::Cut { eta_cut: 0.9 },
                cs_min: 52.77,
                ..match &kinds[1] {
                    Eos::Tillotson(t) => t.clone(),
                    _ => unreachable!(),
                }
            }
            .into(),
        );
        for eos in kinds {
            let text = ron::to_string(&eos).unwrap();
            let back: Eos = ron::from_str(&text).unwrap();
            assert_eq!(back, eos, "{text}");
            assert_eq!(back.pressure(2500.0, 4.0e6), eos.pressure(2500.0, 4.0e6));
        }
    }

    #[test]
    fn error_messages_name_quantities_and_values() {
        let e = EosError::NoInternalEnergy {
            eos: "Tillotson",
            pressure: 1e9,
            density: 2700.0,
        };
        assert_eq!(
            e.to_string(),
            "no internal energy >= 0 gives pressure 1e9 Pa at density 2700 kg/m3 for Tillotson"
        );
        let b = EosError::Barotropic {
            eos: "Murnaghan",
            pressure: 1e6,
            density: 998.0,
            barotropic_pressure: 0.0,
        };
        let msg = b.to_string();
        assert!(msg.contains("barotropic") && msg.contains("1e6 Pa") && msg.contains("998 kg/m3"));
    }
}
