//! Planar shock (Rankine–Hugoniot) states for verification.

use serde::{Deserialize, Serialize};

use super::EquationOfState;

/// Shocked state behind a steady planar shock.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HugoniotState {
    /// Pressure P (Pa).
    pub pressure: f64,
    /// Density ρ (kg/m³).
    pub density: f64,
    /// Shock speed U_s relative to the unshocked material (m/s).
    pub shock_speed: f64,
    /// Specific internal energy u (J/kg).
    pub internal_energy: f64,
}

/// Shocked state for particle velocity `u_p` (m/s) driven into material at rest with density
/// `rho0`, internal energy 0 and pressure `P0 = P_eos(rho0, 0)` (zero for Tillotson and
/// Murnaghan at their reference density). In a symmetric impact at speed U, `u_p = U/2`.
///
/// Jump conditions: mass `ρ0 U_s = ρ (U_s − u_p)`, momentum `P − P0 = ρ0 U_s u_p`,
/// energy `u = ½ (P + P0)(1/ρ0 − 1/ρ)`, i.e. `u = ½ u_p² + P0 (1/ρ0 − 1/ρ)`; closed by
/// `P = P_eos(ρ, u)`. With mass and energy eliminated this is one equation in ρ, solved by
/// bracketing and bisection on ρ > ρ0. Returns `None` for `u_p <= 0`, invalid input, or
/// when no root is found.
pub fn planar_hugoniot(eos: &impl EquationOfState, rho0: f64, u_p: f64) -> Option<HugoniotState> {
    if !(u_p > 0.0 && u_p.is_finite() && rho0 > 0.0 && rho0.is_finite()) {
        return None;
    }
    let p0 = eos.pressure(rho0, 0.0);
    if !p0.is_finite() {
        return None;
    }
    // Everything as a function of the compression x = ρ/ρ0 − 1 > 0, from mass conservation
    // U_s = u_p (1 + x)/x.
    let state = |x: f64| {
        let rho = rho0 * (1.0 + x);
        let shock_speed = u_p * (1.0 + x) / x;
        let u = 0.5 * u_p * u_p + p0 * x / (rho0 * (1.0 + x));
        let p_jump = p0 + rho0 * shock_speed * u_p;
        (rho, shock_speed, u, p_jump)
    };
    // Residual P_eos − P_jump: → −∞ as x → 0⁺ (P_jump diverges); rises with x.
    let residual = |x: f64| {
        let (rho, _, u, p_jump) = state(x);
        eos.pressure(rho, u) - p_jump
    };

    let (mut lo, mut hi) = (1.0, 1.0);
    let f1 = residual(1.0);
    if !f1.is_finite() {
        return None;
    }
    if f1 < 0.0 {
        // Expand upwards until the residual changes sign.
        let mut found = false;
        for _ in 0..200 {
            lo = hi;
            hi *= 2.0;
            let f = residual(hi);
            if !f.is_finite() {
                return None;
            }
            if f >= 0.0 {
                found = true;
                break;
            }
        }
        if !found {
            return None;
        }
    } else {
        // Weak shock: shrink towards x = 0 until the residual is negative.
        let mut found = false;
        for _ in 0..1000 {
            hi = lo;
            lo *= 0.5;
            let f = residual(lo);
            if !f.is_finite() || lo == 0.0 {
                return None;
            }
            if f < 0.0 {
                found = true;
                break;
            }
        }
        if !found {
            return None;
        }
    }

    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if residual(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let x = 0.5 * (lo + hi);
    let (density, shock_speed, internal_energy, pressure) = state(x);
    Some(HugoniotState {
        pressure,
        density,
        shock_speed,
        internal_energy,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eos::{IdealGas, Murnaghan};
    use approx::assert_relative_eq;

    use crate::eos::test_util::aluminium;

    /// Checks the three jump conditions and the EOS closure on a solved state.
    fn assert_jump_conditions(eos: &impl EquationOfState, rho0: f64, u_p: f64, s: &HugoniotState) {
        let p0 = eos.pressure(rho0, 0.0);
        assert_relative_eq!(
            rho0 * s.shock_speed,
            s.density * (s.shock_speed - u_p),
            max_relative = 1e-12
        );
        assert_relative_eq!(s.pressure - p0, rho0 * s.shock_speed * u_p, max_relative = 1e-12);
        assert_relative_eq!(
            s.internal_energy,
            0.5 * (s.pressure + p0) * (1.0 / rho0 - 1.0 / s.density),
            max_relative = 1e-12
        );
        assert_relative_eq!(
            eos.pressure(s.density, s.internal_energy),
            s.pressure,
            max_relative = 1e-9
        );
    }

    #[test]
    fn tillotson_aluminium_planar_hugoniot_5_km_s() {
        // Symmetric Al → Al at 5 km/s: u_p = 2.5 km/s; reference §1.1: 59.9 GPa, 3760 kg/m³,
        // 8.87 km/s.
        let al = aluminium();
        let s = planar_hugoniot(&al, 2700.0, 2500.0).unwrap();
        assert_relative_eq!(s.pressure, 59.9e9, max_relative = 5e-3);
        assert_relative_eq!(s.shock_speed, 8870.0, max_relative = 5e-3);
        assert_relative_eq!(s.density, 3760.0, max_relative = 1e-2);
        assert_relative_eq!(s.internal_energy, 0.5 * 2500.0 * 2500.0, max_relative = 1e-12);
        assert_jump_conditions(&al, 2700.0, 2500.0, &s);
    }

    #[test]
    fn tillotson_aluminium_planar_hugoniot_7_and_20_km_s() {
        // Reference §1.1: 96.5 GPa at u_p = 3.5 km/s; 494 GPa and 5960 kg/m³ at 10 km/s.
        let al = aluminium();
        let s7 = planar_hugoniot(&al, 2700.0, 3500.0).unwrap();
        assert_relative_eq!(s7.pressure, 96.5e9, max_relative = 5e-3);
        assert_jump_conditions(&al, 2700.0, 3500.0, &s7);
        let s20 = planar_hugoniot(&al, 2700.0, 10_000.0).unwrap();
        assert_relative_eq!(s20.pressure, 494.0e9, max_relative = 5e-3);
        assert_relative_eq!(s20.density, 5960.0, max_relative = 1e-2);
        assert_jump_conditions(&al, 2700.0, 10_000.0, &s20);
    }

    #[test]
    fn ideal_gas_planar_hugoniot_is_strong_shock_limit() {
        // Cold gas (P0 = 0): ρ/ρ0 = (γ+1)/(γ−1) and U_s = (γ+1) u_p / 2 exactly.
        for gamma in [1.4, 5.0 / 3.0] {
            let eos = IdealGas { gamma };
            let s = planar_hugoniot(&eos, 1.0, 3.0).unwrap();
            assert_relative_eq!(s.density, (gamma + 1.0) / (gamma - 1.0), max_relative = 1e-12);
            assert_relative_eq!(s.shock_speed, 0.5 * (gamma + 1.0) * 3.0, max_relative = 1e-12);
            assert_relative_eq!(s.pressure, 0.5 * (gamma + 1.0) * 9.0, max_relative = 1e-12);
            assert_jump_conditions(&eos, 1.0, 3.0, &s);
        }
    }

    #[test]
    fn murnaghan_weak_shock_tends_to_sound_speed() {
        // As u_p → 0 the shock speed tends to c0 = sqrt(K0/ρ0) = 1483.24 m/s, with the
        // first-order slope U_s ≈ c0 + s u_p, s = (1 + K0')/4 with K0' = n for Murnaghan.
        let eos = Murnaghan {
            rho0: 1000.0,
            k0: 2.2e9,
            n: 7.0,
        };
        let c0 = 2.2e6_f64.sqrt();
        let u_p = 0.1;
        let s = planar_hugoniot(&eos, 1000.0, u_p).unwrap();
        assert_relative_eq!(s.shock_speed, c0 + 2.0 * u_p, max_relative = 1e-6);
        assert_jump_conditions(&eos, 1000.0, u_p, &s);
        assert!(planar_hugoniot(&eos, 1000.0, 0.0).is_none());
    }
}
