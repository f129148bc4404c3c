//! Stiffened gas (Tammann): `p = (γ − 1) ρ u − γ p∞`, `c² = γ (p + p∞) / ρ`.

use serde::{Deserialize, Serialize};

use super::{floored_sqrt, printable, valid_input, EosError, EosKind, EquationOfState};

/// Stiffened gas with adiabatic index `gamma` and stiffening pressure `p_inf` (Pa).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StiffenedGas {
    pub gamma: f64,
    pub p_inf: f64,
}

const NAME: &str = "stiffened gas";

impl EquationOfState for StiffenedGas {
    #[inline]
    fn pressure(&self, rho: f64, u: f64) -> f64 {
        (self.gamma - 1.0) * rho * u - self.gamma * self.p_inf
    }

    #[inline]
    fn sound_speed(&self, rho: f64, u: f64) -> f64 {
        self.pressure_and_sound_speed(rho, u).1
    }

    #[inline]
    fn pressure_and_sound_speed(&self, rho: f64, u: f64) -> (f64, f64) {
        let p = self.pressure(rho, u);
        (p, floored_sqrt(self.gamma * (p + self.p_inf) / rho, 0.0))
    }

    fn internal_energy(&self, rho: f64, p: f64) -> Result<f64, EosError> {
        if !valid_input(rho, p) {
            return Err(EosError::InvalidInput {
                eos: NAME,
                pressure: p,
                density: rho,
            });
        }
        let u = (p + self.gamma * self.p_inf) / ((self.gamma - 1.0) * rho);
        EosError::energy_or_none(NAME, u, p, rho)
    }
}

impl EosKind for StiffenedGas {
    fn kind_name(&self) -> &'static str {
        "stiffened_gas"
    }

    fn parameters(&self) -> Vec<(&'static str, f64)> {
        vec![("gamma", self.gamma), ("p_inf", self.p_inf)]
    }

    fn describe(&self) -> String {
        format!(
            "stiffened gas, gamma {}, p_inf {} Pa",
            self.gamma,
            printable(self.p_inf)
        )
    }

    fn pressure_scale(&self) -> f64 {
        self.p_inf
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eos::test_util::{c2_finite_difference, rel_diff};
    use approx::assert_relative_eq;

    /// Water (Saurel & Abgrall): γ = 4.4, p∞ = 6e8 Pa.
    fn water() -> StiffenedGas {
        StiffenedGas {
            gamma: 4.4,
            p_inf: 6.0e8,
        }
    }

    #[test]
    fn stiffened_gas_sound_speed_matches_thermodynamic_derivative() {
        let eos = water();
        for &(rho, u) in &[(1000.0, 7.1e5), (1000.0, 1.0e6), (1500.0, 3.0e6), (900.0, 8.0e5)] {
            let c = eos.sound_speed(rho, u);
            assert!(
                rel_diff(c * c, c2_finite_difference(&eos, rho, u)) < 1e-6,
                "rho {rho} u {u}"
            );
        }
    }

    #[test]
    fn stiffened_gas_water_at_one_atmosphere() {
        // u such that p = 1 atm at 1000 kg/m³; c = sqrt(4.4 (101325 + 6e8) / 1000) = 1624.94 m/s.
        let eos = water();
        let u = eos.internal_energy(1000.0, 101_325.0).unwrap();
        assert_relative_eq!(u, (101_325.0 + 4.4 * 6.0e8) / (3.4 * 1000.0), max_relative = 1e-15);
        assert_relative_eq!(eos.pressure(1000.0, u), 101_325.0, max_relative = 1e-9);
        assert_relative_eq!(eos.sound_speed(1000.0, u), 1624.94, max_relative = 1e-5);
    }

    #[test]
    fn stiffened_gas_internal_energy_round_trip() {
        let eos = water();
        for &(rho, p) in &[(1000.0, 1.0e5), (1000.0, -1.0e8), (1200.0, 2.0e9), (800.0, 0.0)] {
            let u = eos.internal_energy(rho, p).unwrap();
            let scale = p.abs().max(eos.p_inf);
            assert!((eos.pressure(rho, u) - p).abs() / scale < 1e-9, "rho {rho} p {p}");
        }
        // p < -γ p∞ needs u < 0.
        assert!(matches!(
            eos.internal_energy(1000.0, -3.0e9),
            Err(EosError::NoInternalEnergy { .. })
        ));
    }
}
