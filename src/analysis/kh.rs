//! Kelvin–Helmholtz diagnostics for the McNally, Lyra & Passy (2012, ApJS 201, 18) test
//! in the periodic unit box, with shear interfaces at y = 1/4 and y = 3/4 and a seeded
//! mode of wavelength 1/2 (docs/references.md §10).

use std::f64::consts::PI;

/// Amplitude of the `k = 4π` mode of `v_y` (McNally et al. 2012, eqs. 10–13):
///
/// ```text
///   s_i = v_y,i V_i sin(4π x_i) e_i,   c_i = v_y,i V_i cos(4π x_i) e_i,   d_i = V_i e_i,
///   e_i = exp(−4π |y_i − 1/4|)  for y_i < 1/2,   exp(−4π |y_i − 3/4|)  otherwise,
///   M = 2 √[(Σ s_i / Σ d_i)² + (Σ c_i / Σ d_i)²],
/// ```
///
/// where `V_i` is the volume (area) of particle or cell `i` (`m_i/ρ_i` for SPH).
/// For `v_y = A sin(4πx + φ)` sampled uniformly, `M = A`. Positions are taken modulo 1.
pub fn kh_mode_amplitude(x: &[f64], y: &[f64], vy: &[f64], volume: &[f64]) -> f64 {
    let n = x.len();
    assert!(
        y.len() == n && vy.len() == n && volume.len() == n,
        "x, y, vy and volume differ in length"
    );
    let (mut s, mut c, mut d) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let yi = y[i].rem_euclid(1.0);
        let y_interface = if yi < 0.5 { 0.25 } else { 0.75 };
        let e = (-4.0 * PI * (yi - y_interface).abs()).exp() * volume[i];
        let (sin, cos) = (4.0 * PI * x[i]).sin_cos();
        s += vy[i] * sin * e;
        c += vy[i] * cos * e;
        d += e;
    }
    2.0 * ((s / d).powi(2) + (c / d).powi(2)).sqrt()
}

/// Linear growth rate of the incompressible Kelvin–Helmholtz instability of a sharp
/// interface between densities `rho1`, `rho2` sliding at relative speed `dv`
/// (Chandrasekhar 1961, §101): `σ = k |Δv| √(ρ1 ρ2)/(ρ1 + ρ2)`, `k = 2π/λ`.
pub fn kh_linear_growth_rate(rho1: f64, rho2: f64, dv: f64, wavelength: f64) -> f64 {
    let k = 2.0 * PI / wavelength;
    k * dv.abs() * (rho1 * rho2).sqrt() / (rho1 + rho2)
}

/// Kelvin–Helmholtz time as docs/references.md §10 quotes it,
/// `τ_KH = (ρ1 + ρ2) λ / (√(ρ1 ρ2) |Δv|) = 2π/σ` (≈ 1.06 for the McNally setup).
pub fn kh_growth_time(rho1: f64, rho2: f64, dv: f64, wavelength: f64) -> f64 {
    2.0 * PI / kh_linear_growth_rate(rho1, rho2, dv, wavelength)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// n × n cell-centred lattice in the unit box with equal areas.
    fn lattice(n: usize, vy: impl Fn(f64, f64) -> f64) -> [Vec<f64>; 4] {
        let (mut xs, mut ys, mut vs, mut ws) = (vec![], vec![], vec![], vec![]);
        for i in 0..n {
            for j in 0..n {
                let x = (i as f64 + 0.5) / n as f64;
                let y = (j as f64 + 0.5) / n as f64;
                xs.push(x);
                ys.push(y);
                vs.push(vy(x, y));
                ws.push(1.0 / (n * n) as f64);
            }
        }
        [xs, ys, vs, ws]
    }

    #[test]
    fn amplitude_of_a_pure_mode_for_any_phase() {
        for (amp, phase) in [(0.01, 0.0), (0.01, 0.7), (0.3, 2.0), (0.05, -1.2)] {
            let [x, y, v, w] = lattice(64, |x, _| amp * (4.0 * PI * x + phase).sin());
            let m = kh_mode_amplitude(&x, &y, &v, &w);
            assert!((m - amp).abs() < 1e-12 * amp.max(1.0), "{m} vs {amp}");
        }
    }

    #[test]
    fn amplitude_of_a_localised_mode() {
        // v_y = A sin(4πx) e^{−4π|y − y_k|}: M = A Σ e² / Σ e, computed independently
        // with a fine midpoint rule in y.
        let amp = 0.02;
        let env = |y: f64| {
            let yk = if y < 0.5 { 0.25 } else { 0.75 };
            (-4.0 * PI * (y - yk).abs()).exp()
        };
        let [x, y, v, w] = lattice(128, |x, y| amp * (4.0 * PI * x).sin() * env(y));
        let m = kh_mode_amplitude(&x, &y, &v, &w);
        let (mut e1, mut e2) = (0.0, 0.0);
        for j in 0..128 {
            let e = env((j as f64 + 0.5) / 128.0);
            e1 += e;
            e2 += e * e;
        }
        assert!((m - amp * e2 / e1).abs() < 1e-12);
        // And the analytic continuum value, to the midpoint rule's O((4πh)²) accuracy.
        let a = 4.0 * PI;
        let exact = amp * ((1.0 - (-2.0 * a / 4.0).exp()) / (2.0 * a)) / ((1.0 - (-a / 4.0).exp()) / a);
        assert!((m - exact).abs() / exact < 3e-3, "{m} vs {exact}");
    }

    #[test]
    fn other_modes_and_rest_give_zero() {
        let [x, y, v, w] = lattice(64, |x, _| 0.1 * (8.0 * PI * x).sin() + 0.05);
        assert!(kh_mode_amplitude(&x, &y, &v, &w) < 1e-12);
        let [x, y, v, w] = lattice(16, |_, _| 0.0);
        assert_eq!(kh_mode_amplitude(&x, &y, &v, &w), 0.0);
    }

    #[test]
    fn random_particles_with_volume_weights() {
        // Particles scattered at random with their Voronoi-like areas unknown: equal
        // weights still recover the amplitude to Monte-Carlo accuracy (1/√N).
        let mut seed = 7_u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 40_000;
        let (mut x, mut y, mut v) = (vec![], vec![], vec![]);
        for _ in 0..n {
            let (xi, yi) = (next(), next());
            x.push(xi);
            y.push(yi);
            v.push(0.01 * (4.0 * PI * xi).cos());
        }
        let m = kh_mode_amplitude(&x, &y, &v, &vec![1.0 / n as f64; n]);
        assert!((m - 0.01).abs() < 5e-4, "{m}");
    }

    #[test]
    fn growth_rate_of_the_mcnally_setup() {
        // ρ1 = 1, ρ2 = 2, Δv = 1, λ = 1/2: σ = 4π √2/3, τ_KH ≈ 1.06 (docs/references.md §10).
        let sigma = kh_linear_growth_rate(1.0, 2.0, 1.0, 0.5);
        assert!((sigma - 4.0 * PI * 2.0_f64.sqrt() / 3.0).abs() < 1e-12);
        let tau = kh_growth_time(1.0, 2.0, -1.0, 0.5);
        assert!((tau - 1.5 / 2.0_f64.sqrt()).abs() < 1e-12);
        assert!((tau - 1.06).abs() < 5e-3);
        // Equal densities: σ = k|Δv|/2; symmetric in the two densities.
        assert!((kh_linear_growth_rate(3.0, 3.0, 2.0, 1.0) - 2.0 * PI).abs() < 1e-12);
        assert_eq!(
            kh_linear_growth_rate(1.0, 4.0, 0.5, 0.3),
            kh_linear_growth_rate(4.0, 1.0, 0.5, 0.3)
        );
    }
}
