//! Gresho–Chan vortex (docs/references.md §12): a stationary, rotating solution with `ρ = 1`
//! in which the pressure gradient balances the centrifugal force,
//! `dP/dr = ρ v_φ²/r`.

/// Uniform density of the vortex.
pub const GRESHO_DENSITY: f64 = 1.0;

/// Azimuthal velocity: `5r` for `r < 0.2`, `2 − 5r` for `0.2 ≤ r < 0.4`, 0 beyond.
pub fn gresho_v_phi(r: f64) -> f64 {
    let r = r.abs();
    if r < 0.2 {
        5.0 * r
    } else if r < 0.4 {
        2.0 - 5.0 * r
    } else {
        0.0
    }
}

/// Pressure, the integral of `ρ v_φ²/r` with `P(0) = 5`:
/// `5 + 12.5r²` for `r < 0.2`, `9 + 12.5r² − 20r + 4 ln(r/0.2)` for `0.2 ≤ r < 0.4`,
/// and `3 + 4 ln 2` beyond.
pub fn gresho_pressure(r: f64) -> f64 {
    let r = r.abs();
    if r < 0.2 {
        5.0 + 12.5 * r * r
    } else if r < 0.4 {
        9.0 + 12.5 * r * r - 20.0 * r + 4.0 * (r / 0.2).ln()
    } else {
        3.0 + 4.0 * 2f64.ln()
    }
}

/// Cartesian velocity `(v_x, v_y)` at `(x, y)` for a vortex centred on `centre`
/// (counter-clockwise rotation).
pub fn gresho_velocity(x: f64, y: f64, centre: (f64, f64)) -> (f64, f64) {
    let (dx, dy) = (x - centre.0, y - centre.1);
    let r = dx.hypot(dy);
    if r == 0.0 {
        return (0.0, 0.0);
    }
    let v = gresho_v_phi(r);
    (-v * dy / r, v * dx / r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn continuous_at_the_ring_edges() {
        for r0 in [0.2, 0.4] {
            let (a, b) = (r0 - 1e-12, r0 + 1e-12);
            assert!((gresho_v_phi(a) - gresho_v_phi(b)).abs() < 1e-10, "v_φ at {r0}");
            assert!((gresho_pressure(a) - gresho_pressure(b)).abs() < 1e-10, "P at {r0}");
        }
        assert!((gresho_v_phi(0.2) - 1.0).abs() < 1e-15);
        assert!((gresho_pressure(0.2) - 5.5).abs() < 1e-12);
        assert!((gresho_pressure(1.0) - (3.0 + 4.0 * 2f64.ln())).abs() < 1e-15);
    }

    #[test]
    fn radial_force_balance() {
        // Central differences of P against ρ v_φ²/r away from the kinks.
        let h = 1e-5;
        for k in 1..60 {
            let r = 0.01 * k as f64 + 0.003;
            let dpdr = (gresho_pressure(r + h) - gresho_pressure(r - h)) / (2.0 * h);
            let rhs = GRESHO_DENSITY * gresho_v_phi(r).powi(2) / r;
            assert!((dpdr - rhs).abs() < 1e-6, "r = {r}: {dpdr} vs {rhs}");
        }
    }

    #[test]
    fn cartesian_velocity_is_azimuthal() {
        let c = (0.5, 0.5);
        let (vx, vy) = gresho_velocity(0.6, 0.5, c);
        assert!(vx.abs() < 1e-15 && (vy - 0.5).abs() < 1e-12);
        let (vx, vy) = gresho_velocity(0.5, 0.8, c);
        assert!((vx + 0.5).abs() < 1e-12 && vy.abs() < 1e-15);
        assert_eq!(gresho_velocity(0.5, 0.5, c), (0.0, 0.0));
    }
}
