//! Sedov–Taylor point explosion in a uniform, cold ideal gas (docs/references.md §8).
//!
//! The shock radius is `R(t) = ξ0 (E t²/ρ0)^{1/(ν+2)}` for planar (ν = 1, `E` the total
//! over both sides), cylindrical (ν = 2, `E` per unit length) and spherical (ν = 3)
//! symmetry. `ξ0` follows from the energy integral of the self-similar solution
//! (Sedov 1959; Kamm & Timmes 2007): with `λ = r/R`, `Ṙ = δR/t`, `δ = 2/(ν + 2)` and
//!
//! ```text
//!   u = Ṙ φ(λ),   ρ = ρ0 ψ(λ),   p = ρ0 Ṙ² π(λ),
//! ```
//!
//! the Euler equations reduce to the ODEs (with `w = φ − λ`, `a = (δ − 1)/δ = −ν/2`)
//!
//! ```text
//!   w ψ' + ψ φ' + (ν − 1) ψ φ/λ = 0                     (mass)
//!   a φ + w φ' + π'/ψ = 0                               (momentum)
//!   2a π + w π' − γ (π/ψ) w ψ' = 0                      (entropy, D(p ρ^−γ)/Dt = 0)
//! ```
//!
//! integrated inwards from the strong-shock Rankine–Hugoniot values at `λ = 1`,
//! `ψ = (γ+1)/(γ−1)`, `φ = π = 2/(γ+1)`. Energy conservation,
//! `E = σ_ν ∫ (½ρu² + p/(γ−1)) r^{ν−1} dr` with `σ_ν = 2, 2π, 4π`, gives
//! `E = α ρ0 R^{ν+2}/t²`, `α = σ_ν δ² ∫₀¹ (½ψφ² + π/(γ−1)) λ^{ν−1} dλ`, so
//! `ξ0 = α^{−1/(ν+2)}`.

/// `ξ0` for γ = 1.4 and 5/3, ν = 1, 2, 3, from [`sedov_xi0_numerical`] (converged to
/// better than 1e-7; docs/references.md §8 quotes them to five figures).
const XI0_TABLE: [(f64, [f64; 3]); 2] = [
    (1.4, [0.975_430_2, 1.004_021_6, 1.032_777_5]),
    (5.0 / 3.0, [1.183_704_0, 1.153_787_1, 1.151_666_4]),
];

/// Steps of the RK4 integration in `s = ln λ`, from `λ = 1` down to `λ = LAMBDA_MIN`.
const N_STEPS: usize = 8000;
const LAMBDA_MIN: f64 = 1e-6;

fn check_args(nu: usize, gamma: f64) {
    assert!((1..=3).contains(&nu), "ν must be 1, 2 or 3, got {nu}");
    assert!(gamma > 1.0 && gamma.is_finite(), "γ must exceed 1, got {gamma}");
}

/// `λ dy/dλ` for `y = (ψ, φ, π)`: the ODEs above solved for the derivatives.
fn rhs(lambda: f64, y: [f64; 3], nu: f64, gamma: f64) -> [f64; 3] {
    let [psi, phi, pi] = y;
    let a = -0.5 * nu;
    let w = phi - lambda;
    let l_phi = (-a * phi * w * psi * lambda + 2.0 * a * pi * lambda + gamma * (nu - 1.0) * pi * phi)
        / (psi * w * w - gamma * pi);
    let l_psi = psi * (-(nu - 1.0) * phi - l_phi) / w;
    let l_pi = pi * (-2.0 * a * lambda - gamma * (nu - 1.0) * phi - gamma * l_phi) / w;
    [l_psi, l_phi, l_pi]
}

/// The dimensionless self-similar Sedov–Taylor solution for one (ν, γ).
#[derive(Clone, Debug)]
pub struct SedovProfile {
    pub nu: usize,
    pub gamma: f64,
    /// `ξ0` from the energy integral of this profile.
    pub xi0: f64,
    /// `(ψ, φ, π)` at `s_k = k · ds`, `k = 0..=N_STEPS` (`ds < 0`).
    nodes: Vec<[f64; 3]>,
    ds: f64,
}

impl SedovProfile {
    /// Integrates the similarity ODEs (classical RK4 in `s = ln λ`) and the energy
    /// integral (Simpson's rule in `s`, plus the `λ < λ_min` core where `π` is constant).
    pub fn new(nu: usize, gamma: f64) -> Self {
        check_args(nu, gamma);
        let nuf = nu as f64;
        let ds = LAMBDA_MIN.ln() / N_STEPS as f64;
        let energy = |s: f64, y: [f64; 3]| (0.5 * y[0] * y[1] * y[1] + y[2] / (gamma - 1.0)) * (nuf * s).exp();
        let mut y = [(gamma + 1.0) / (gamma - 1.0), 2.0 / (gamma + 1.0), 2.0 / (gamma + 1.0)];
        let mut nodes = Vec::with_capacity(N_STEPS + 1);
        nodes.push(y);
        let mut simpson = energy(0.0, y);
        let step = |y: [f64; 3], k: [f64; 3], h: f64| [y[0] + h * k[0], y[1] + h * k[1], y[2] + h * k[2]];
        for n in 0..N_STEPS {
            let s = n as f64 * ds;
            let f = |s: f64, y: [f64; 3]| rhs(s.exp(), y, nuf, gamma);
            let k1 = f(s, y);
            let k2 = f(s + 0.5 * ds, step(y, k1, 0.5 * ds));
            let k3 = f(s + 0.5 * ds, step(y, k2, 0.5 * ds));
            let k4 = f(s + ds, step(y, k3, ds));
            for j in 0..3 {
                y[j] += ds / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
            nodes.push(y);
            let weight = if n + 1 == N_STEPS {
                1.0
            } else if n % 2 == 0 {
                4.0
            } else {
                2.0
            };
            simpson += weight * energy(s + ds, y);
        }
        // ∫₀¹ (…) λ^{ν−1} dλ = ∫ (…) λ^ν ds; ds < 0 runs from s = 0 down.
        let core = y[2] / (gamma - 1.0) * LAMBDA_MIN.powf(nuf) / nuf;
        let integral = -ds / 3.0 * simpson + core;
        let sigma = match nu {
            1 => 2.0,
            2 => 2.0 * std::f64::consts::PI,
            _ => 4.0 * std::f64::consts::PI,
        };
        let delta = 2.0 / (nuf + 2.0);
        let alpha = sigma * delta * delta * integral;
        Self {
            nu,
            gamma,
            xi0: alpha.powf(-1.0 / (nuf + 2.0)),
            nodes,
            ds,
        }
    }

    /// Dimensionless `(ψ, φ, π)` at `λ = r/R` (linear interpolation in `ln λ`); the
    /// cold ambient state `(1, 0, 0)` outside the shock.
    pub fn dimensionless(&self, lambda: f64) -> [f64; 3] {
        if lambda > 1.0 {
            return [1.0, 0.0, 0.0];
        }
        let last = self.nodes.len() - 1;
        if lambda <= LAMBDA_MIN {
            return self.nodes[last];
        }
        let pos = lambda.ln() / self.ds;
        let i = (pos.floor() as usize).min(last - 1);
        let f = pos - i as f64;
        let (a, b) = (self.nodes[i], self.nodes[i + 1]);
        [0, 1, 2].map(|j| a[j] + f * (b[j] - a[j]))
    }

    /// Shock radius `R(t)` for energy `e` and ambient density `rho0`.
    pub fn radius(&self, e: f64, rho0: f64, t: f64) -> f64 {
        self.xi0 * (e * t * t / rho0).powf(1.0 / (self.nu as f64 + 2.0))
    }

    /// Physical `(ρ, u, p)` at radius `r` and time `t > 0`.
    pub fn sample(&self, r: f64, e: f64, rho0: f64, t: f64) -> (f64, f64, f64) {
        let big_r = self.radius(e, rho0, t);
        let r_dot = 2.0 / (self.nu as f64 + 2.0) * big_r / t;
        let [psi, phi, pi] = self.dimensionless(r.abs() / big_r);
        (rho0 * psi, r_dot * phi, rho0 * r_dot * r_dot * pi)
    }
}

/// `ξ0(ν, γ)` by numerical integration of the self-similar solution.
pub fn sedov_xi0_numerical(nu: usize, gamma: f64) -> f64 {
    SedovProfile::new(nu, gamma).xi0
}

/// `ξ0(ν, γ)`: tabulated for γ = 1.4 and 5/3, integrated otherwise.
pub fn sedov_xi0(nu: usize, gamma: f64) -> f64 {
    check_args(nu, gamma);
    XI0_TABLE
        .iter()
        .find(|(g, _)| (g - gamma).abs() < 1e-12)
        .map(|(_, xi)| xi[nu - 1])
        .unwrap_or_else(|| sedov_xi0_numerical(nu, gamma))
}

/// Sedov–Taylor shock radius `R = ξ0 (E t²/ρ0)^{1/(ν+2)}`.
pub fn sedov_radius(e: f64, rho0: f64, t: f64, nu: usize, gamma: f64) -> f64 {
    sedov_xi0(nu, gamma) * (e * t * t / rho0).powf(1.0 / (nu as f64 + 2.0))
}

/// Shock position measured from particles, with [`shock_radius_binned`]'s default bin
/// size of `max(16, ⌊√N⌋)` particles.
pub fn shock_radius(r: &[f64], rho: &[f64], rho0: f64) -> f64 {
    let per_bin = ((r.len() as f64).sqrt() as usize).max(16);
    shock_radius_binned(r, rho, rho0, per_bin)
}

/// Shock position from particle radii `r` (about the blast centre) and densities.
///
/// Definition: particles are sorted by radius and grouped into bins of `per_bin`
/// particles (equal-count bins are thin where the shocked shell is dense). With `ρ_max`
/// the largest bin-mean density, the shock is where the binned profile, scanned from
/// the outside in, first reaches half the jump, `ρ0 + ½(ρ_max − ρ0)`; the crossing is
/// interpolated linearly between the mean radii of the two bins around it. The result
/// is the mid-point of a smeared front and is insensitive to noise in the ambient gas
/// below half the jump. NaN if there are fewer than two bins or no density rise.
pub fn shock_radius_binned(r: &[f64], rho: &[f64], rho0: f64, per_bin: usize) -> f64 {
    assert_eq!(r.len(), rho.len(), "r and rho differ in length");
    let per_bin = per_bin.max(1);
    let mut order: Vec<usize> = (0..r.len()).collect();
    order.sort_by(|&a, &b| r[a].total_cmp(&r[b]));
    let bins: Vec<(f64, f64)> = order
        .chunks(per_bin)
        .map(|c| {
            let n = c.len() as f64;
            (
                c.iter().map(|&i| r[i]).sum::<f64>() / n,
                c.iter().map(|&i| rho[i]).sum::<f64>() / n,
            )
        })
        .collect();
    if bins.len() < 2 {
        return f64::NAN;
    }
    let rho_max = bins.iter().map(|b| b.1).fold(f64::NEG_INFINITY, f64::max);
    if rho_max <= rho0 {
        return f64::NAN;
    }
    let threshold = rho0 + 0.5 * (rho_max - rho0);
    let k = bins
        .iter()
        .rposition(|b| b.1 >= threshold)
        .expect("the maximum bin reaches the threshold");
    if k + 1 == bins.len() {
        return bins[k].0;
    }
    let ((r_in, d_in), (r_out, d_out)) = (bins[k], bins[k + 1]);
    r_in + (d_in - threshold) / (d_in - d_out) * (r_out - r_in)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/references.md §8 ξ0 table, reproduced by the integration to 2e-3.
    #[test]
    fn xi0_integration_reproduces_reference_table() {
        let reference = [(1.4, [0.9754, 1.0040, 1.0328]), (5.0 / 3.0, [1.1837, 1.1538, 1.1517])];
        for (gamma, xi_ref) in reference {
            for nu in 1..=3 {
                let xi = sedov_xi0_numerical(nu, gamma);
                let rel = (xi - xi_ref[nu - 1]).abs() / xi_ref[nu - 1];
                assert!(rel < 2e-3, "ν = {nu}, γ = {gamma}: ξ0 = {xi}");
                // The stored table is this integration to 7 figures.
                assert!((sedov_xi0(nu, gamma) - xi).abs() < 1e-6);
            }
        }
        // The 3D γ = 5/3 value quoted to six figures, 1.15167.
        assert!((sedov_xi0_numerical(3, 5.0 / 3.0) - 1.15167).abs() < 5e-6);
    }

    #[test]
    fn xi0_other_gamma_is_integrated_and_monotone() {
        // Not tabulated: goes through the integration; ξ0 grows with γ (less energy
        // is needed per unit volume to drive the same shock).
        for nu in 1..=3 {
            let xs: Vec<f64> = [1.2, 1.4, 5.0 / 3.0, 2.0].iter().map(|&g| sedov_xi0(nu, g)).collect();
            assert!(xs.windows(2).all(|w| w[1] > w[0]), "ν = {nu}: {xs:?}");
        }
    }

    #[test]
    fn radius_of_the_swift_2d_blast() {
        // E = 1, ρ0 = 1, γ = 5/3, cylindrical: R = 1.1538 √t, R(0.1) = 0.365.
        let r = sedov_radius(1.0, 1.0, 0.1, 2, 5.0 / 3.0);
        assert!((r - 0.365).abs() < 5e-4, "R(0.1) = {r}");
        assert!((r - 1.1538 * 0.1_f64.sqrt()).abs() < 1e-4);
        // Scaling R ∝ (E t²/ρ0)^{1/(ν+2)}.
        let r3 = sedov_radius(8.0, 2.0, 0.5, 3, 1.4);
        assert!((r3 - 1.0328 * (8.0 * 0.25 / 2.0_f64).powf(0.2)).abs() < 1e-4);
    }

    #[test]
    fn profile_satisfies_jump_conditions_and_energy() {
        let gamma = 5.0 / 3.0;
        for nu in 1..=3 {
            let prof = SedovProfile::new(nu, gamma);
            let (e, rho0, t) = (2.0, 1.5, 0.3);
            let big_r = prof.radius(e, rho0, t);
            // Just behind the shock: strong-shock compression (γ+1)/(γ−1) = 4.
            let (rho, u, p) = prof.sample(big_r * (1.0 - 1e-9), e, rho0, t);
            let d = 2.0 / (nu as f64 + 2.0) * big_r / t;
            assert!((rho / rho0 - 4.0).abs() < 1e-6);
            assert!((u - 2.0 * d / (gamma + 1.0)).abs() < 1e-6);
            assert!((p - 2.0 * rho0 * d * d / (gamma + 1.0)).abs() < 1e-6);
            assert_eq!(prof.sample(1.01 * big_r, e, rho0, t), (rho0, 0.0, 0.0));
            // Total energy recovered from the physical profile (midpoint rule in r).
            let n = 20_000;
            let dr = big_r / n as f64;
            let sigma = [2.0, 2.0 * std::f64::consts::PI, 4.0 * std::f64::consts::PI][nu - 1];
            let mut total = 0.0;
            for k in 0..n {
                let r = (k as f64 + 0.5) * dr;
                let (rho, u, p) = prof.sample(r, e, rho0, t);
                total += sigma * r.powi(nu as i32 - 1) * (0.5 * rho * u * u + p / (gamma - 1.0)) * dr;
            }
            assert!((total - e).abs() / e < 1e-3, "ν = {nu}: E = {total}");
        }
    }

    #[test]
    fn shock_radius_of_exact_2d_profile_on_a_lattice() {
        let prof = SedovProfile::new(2, 5.0 / 3.0);
        let (e, rho0, t) = (1.0, 1.0, 0.1);
        let big_r = prof.radius(e, rho0, t);
        let n = 200;
        let (mut r, mut rho) = (Vec::new(), Vec::new());
        for i in 0..n {
            for j in 0..n {
                let x = (i as f64 + 0.5) / n as f64 - 0.5;
                let y = (j as f64 + 0.5) / n as f64 - 0.5;
                let rr = x.hypot(y);
                r.push(rr);
                rho.push(prof.sample(rr, e, rho0, t).0);
            }
        }
        let rs = shock_radius(&r, &rho, rho0);
        assert!((rs - big_r).abs() / big_r < 0.01, "measured {rs}, exact {big_r}");
    }

    #[test]
    fn shock_radius_of_a_smeared_noisy_front() {
        // ρ = 4 behind a tanh front of width 0.01 at R = 0.3 with a steep fall-off
        // inside, ambient ρ0 = 1, ±10 % pseudo-random noise everywhere.
        let front = 0.3;
        let mut seed = 12345_u64;
        let mut noise = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.2
        };
        let (mut r, mut rho) = (Vec::new(), Vec::new());
        for k in 0..20_000 {
            let rr = 0.5 * (k as f64 + 0.5) / 20_000.0;
            let step = 0.5 * (1.0 - ((rr - front) / 0.01).tanh());
            let inside = 1.0 + 3.0 * (rr / front).powi(6);
            let value = 1.0 + (inside - 1.0) * step;
            r.push(rr);
            rho.push(value * (1.0 + noise()));
        }
        let rs = shock_radius(&r, &rho, 1.0);
        assert!((rs - front).abs() < 0.005, "measured {rs}");
        // No compression at all: undefined.
        assert!(shock_radius(&r, &vec![1.0; r.len()], 1.0).is_nan());
    }
}
