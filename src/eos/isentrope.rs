//! Isentropes: the specific internal energy along ds = 0, from
//! du = (P/ρ²) dρ (first law with T ds = 0). Used to set up bodies in a
//! compressed or expanded state that is in thermodynamic balance with
//! their reference state, e.g. a block released from cold compression.

use super::EquationOfState;

/// The energy at density `rho` on the isentrope through (`rho0`, `u0`),
/// by fourth-order Runge–Kutta in ρ over `steps` steps. `None` if the
/// pressure is not finite on the way.
pub fn isentrope_energy(eos: &impl EquationOfState, rho0: f64, u0: f64, rho: f64, steps: usize) -> Option<f64> {
    let du = |r: f64, u: f64| eos.pressure(r, u) / (r * r);
    let h = (rho - rho0) / steps.max(1) as f64;
    let (mut r, mut u) = (rho0, u0);
    for _ in 0..steps.max(1) {
        let k1 = du(r, u);
        let k2 = du(r + 0.5 * h, u + 0.5 * h * k1);
        let k3 = du(r + 0.5 * h, u + 0.5 * h * k2);
        let k4 = du(r + h, u + h * k3);
        u += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        r += h;
        if !u.is_finite() {
            return None;
        }
    }
    Some(u)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eos::IdealGas;

    #[test]
    fn an_ideal_gas_isentrope_is_a_power_law() {
        // u ∝ ρ^(γ−1) along an ideal-gas isentrope.
        let gas = IdealGas { gamma: 5.0 / 3.0 };
        let u = isentrope_energy(&gas, 1.0, 2.0, 3.0, 200).unwrap();
        let exact = 2.0 * 3f64.powf(2.0 / 3.0);
        assert!((u / exact - 1.0).abs() < 1e-10, "{u} vs {exact}");
        // Back down the same isentrope.
        let back = isentrope_energy(&gas, 3.0, u, 1.0, 200).unwrap();
        assert!((back / 2.0 - 1.0).abs() < 1e-10, "{back}");
    }

    #[test]
    fn aluminium_compressed_on_its_isentrope_stores_the_work_of_compression() {
        let al = crate::materials::preset("aluminium")
            .unwrap()
            .tillotson(crate::eos::Tension::Allow, 0.0);
        let u = isentrope_energy(&al, 2700.0, 0.0, 3000.0, 400).unwrap();
        // Near ρ0 the cold curve is P ≈ A μ, so u ≈ (A/ρ0) μ²/2 to first order.
        let mu: f64 = 3000.0 / 2700.0 - 1.0;
        let linear = 75.2e9 / 2700.0 * mu * mu / 2.0;
        assert!(u > 0.0 && (u / linear - 1.0).abs() < 0.25, "{u} vs {linear}");
        let coarse = isentrope_energy(&al, 2700.0, 0.0, 3000.0, 50).unwrap();
        assert!((coarse / u - 1.0).abs() < 1e-8, "converged: {coarse} vs {u}");
    }
}
