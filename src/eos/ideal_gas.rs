//! Ideal gas: `p = (γ − 1) ρ u`, `c² = γ p / ρ = γ (γ − 1) u`.

use serde::{Deserialize, Serialize};

use super::{floored_sqrt, valid_input, EosError, EosKind, EquationOfState};

/// Ideal gas with constant adiabatic index `gamma`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IdealGas {
    pub gamma: f64,
}

const NAME: &str = "ideal gas";

impl EquationOfState for IdealGas {
    #[inline]
    fn pressure(&self, rho: f64, u: f64) -> f64 {
        (self.gamma - 1.0) * rho * u
    }

    #[inline]
    fn sound_speed(&self, rho: f64, u: f64) -> f64 {
        self.pressure_and_sound_speed(rho, u).1
    }

    #[inline]
    fn pressure_and_sound_speed(&self, rho: f64, u: f64) -> (f64, f64) {
        let p = self.pressure(rho, u);
        (p, floored_sqrt(self.gamma * p / rho, 0.0))
    }

    fn internal_energy(&self, rho: f64, p: f64) -> Result<f64, EosError> {
        if !valid_input(rho, p) {
            return Err(EosError::InvalidInput {
                eos: NAME,
                pressure: p,
                density: rho,
            });
        }
        let u = p / ((self.gamma - 1.0) * rho);
        EosError::energy_or_none(NAME, u, p, rho)
    }
}

impl EosKind for IdealGas {
    fn kind_name(&self) -> &'static str {
        "ideal_gas"
    }

    fn parameters(&self) -> Vec<(&'static str, f64)> {
        vec![("gamma", self.gamma)]
    }

    fn describe(&self) -> String {
        format!("ideal gas, gamma {}", self.gamma)
    }

    fn pressure_scale(&self) -> f64 {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eos::test_util::{c2_finite_difference, rel_diff};
    use approx::assert_relative_eq;

    #[test]
    fn ideal_gas_sound_speed_matches_thermodynamic_derivative() {
        let eos = IdealGas { gamma: 5.0 / 3.0 };
        for &(rho, u) in &[(1.0, 1.5), (0.125, 2.0), (1.2, 2.1e5), (3.0e3, 7.0e7)] {
            let (p, c) = eos.pressure_and_sound_speed(rho, u);
            assert!(rel_diff(c * c, c2_finite_difference(&eos, rho, u)) < 1e-6);
            // Closed form c = sqrt(γ p / ρ).
            assert_relative_eq!(c, (5.0 / 3.0 * p / rho).sqrt(), max_relative = 1e-14);
        }
        // Air at 1.2 kg/m³, 1 atm: c = sqrt(1.4 * 101325 / 1.2) = 343.82 m/s.
        let air = IdealGas { gamma: 1.4 };
        let u = air.internal_energy(1.2, 101_325.0).unwrap();
        assert_relative_eq!(u, 101_325.0 / (0.4 * 1.2), max_relative = 1e-15);
        assert_relative_eq!(air.sound_speed(1.2, u), 343.82, max_relative = 1e-4);
    }

    #[test]
    fn ideal_gas_internal_energy_round_trip() {
        let eos = IdealGas { gamma: 1.4 };
        for &(rho, p) in &[(1.0, 1.0), (0.125, 0.1), (1.2, 101_325.0), (50.0, 3.0e9)] {
            let u = eos.internal_energy(rho, p).unwrap();
            assert!(rel_diff(eos.pressure(rho, u), p) < 1e-9);
        }
        assert_eq!(eos.internal_energy(1.0, 0.0), Ok(0.0));
        assert!(matches!(
            eos.internal_energy(1.0, -1.0),
            Err(EosError::NoInternalEnergy { .. })
        ));
        assert!(matches!(
            eos.internal_energy(0.0, 1.0),
            Err(EosError::InvalidInput { .. })
        ));
    }

    #[test]
    fn ideal_gas_sound_speed_is_zero_not_nan_for_negative_energy() {
        let eos = IdealGas { gamma: 1.4 };
        let (p, c) = eos.pressure_and_sound_speed(1.0, -1.0);
        assert_relative_eq!(p, -0.4, max_relative = 1e-15);
        assert_eq!(c, 0.0);
    }
}
