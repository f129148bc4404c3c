//! Tillotson (1962) EOS for impact problems, in the Melosh (1989) form used by
//! Benz & Asphaug (1999): `exp(−β ν)` multiplies the linear `A μ` term and `exp(−α ν²)`
//! the whole bracket.
//!
//! With η = ρ/ρ0, μ = η − 1, ν = 1/η − 1, ω = u/(E0 η²) + 1:
//!
//! * compressed (ρ ≥ ρ0) or cold expanded (u ≤ E_iv):
//!   `P_c = (a + b/ω) ρ u + A μ + B μ²`
//! * hot expanded (u ≥ E_cv): `P_e = a ρ u + [b ρ u/ω + A μ e^(−βν)] e^(−αν²)`
//! * hybrid (E_iv < u < E_cv): `P = [(u − E_iv) P_e + (E_cv − u) P_c] / (E_cv − E_iv)`
//!
//! The sound speed is `c² = (∂P/∂ρ)_u + (P/ρ²)(∂P/∂u)_ρ` from the analytic partial
//! derivatives of whichever form is in use. In the hybrid region that is the derivative of
//! the blend itself, i.e. the weighted partials plus `(P/ρ²)(P_e − P_c)/(E_cv − E_iv)`
//! from the u-dependence of the weights.

use serde::{Deserialize, Serialize};

use super::{floored_sqrt, printable, valid_input, EosError, EosKind, EquationOfState};

/// Treatment of negative pressures, applied after the branch pressure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Tension {
    /// Keep negative pressures.
    Allow,
    /// Cold expanded states (ρ/ρ0 < `eta_cut`, u < E_cv) get P = 0
    /// (Melosh 1989: 0.8; miluphcuda: 0.9). Their sound speed is the floor `cs_min`.
    Cut { eta_cut: f64 },
    /// P = max(P, `p_min`) in every branch (e.g. iSALE's tensile limit, −2.44 GPa for Al;
    /// FDPS_SPH uses +10 MPa). The sound speed is that of the unclamped branch.
    Floor { p_min: f64 },
    /// No tension at all: P = max(P, 0) in every branch, and P = 0 in the cold
    /// expanded states of [`Tension::Cut`] (ρ/ρ0 < `eta_cut`, u < E_cv). A
    /// strengthless fluid cannot hold tension: a cut alone leaves negative
    /// `P_c` between η_cut and 1, which pulls free surfaces and drives u
    /// below 0; a floor alone leaves water's cold `P_c` positive below
    /// η = 1 − A/B = 0.835 (B > A), which pushes expanded water apart.
    Zero { eta_cut: f64 },
}

impl Tension {
    /// The lowest pressure this treatment lets through, if any.
    fn p_min(&self) -> Option<f64> {
        match *self {
            Tension::Floor { p_min } => Some(p_min),
            Tension::Zero { .. } => Some(0.0),
            _ => None,
        }
    }
}

/// Tillotson parameters, SI units; `alpha`, `beta` in the Melosh (1989) convention
/// (water and ice: α = 10, β = 5; other codes swap the two names).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tillotson {
    /// Reference density ρ0 (kg/m³).
    pub rho0: f64,
    /// A (Pa).
    pub big_a: f64,
    /// B (Pa).
    pub big_b: f64,
    pub a: f64,
    pub b: f64,
    /// Coefficient of ν² in `exp(−α ν²)`.
    pub alpha: f64,
    /// Coefficient of ν in `exp(−β ν)`.
    pub beta: f64,
    /// E0 (J/kg).
    pub e0: f64,
    /// Energy of incipient vaporisation E_iv (J/kg).
    pub e_iv: f64,
    /// Energy of complete vaporisation E_cv (J/kg).
    pub e_cv: f64,
    pub tension: Tension,
    /// Sound-speed floor in m/s (0 = none).
    pub cs_min: f64,
}

const NAME: &str = "Tillotson";

/// Pressure and its partial derivatives `(∂P/∂ρ)_u`, `(∂P/∂u)_ρ`.
#[derive(Clone, Copy, Debug)]
struct Derivs {
    p: f64,
    dp_drho: f64,
    dp_du: f64,
}

impl Derivs {
    #[inline]
    fn c2(&self, rho: f64) -> f64 {
        self.dp_drho + self.p / (rho * rho) * self.dp_du
    }
}

/// Which form of the Tillotson pressure applies.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Branch {
    Compressed,
    Expanded,
    /// Weight of `P_e` in the blend.
    Hybrid(f64),
}

impl Tillotson {
    #[inline]
    fn branch(&self, rho: f64, u: f64) -> Branch {
        if rho >= self.rho0 || u <= self.e_iv {
            Branch::Compressed
        } else if u >= self.e_cv {
            Branch::Expanded
        } else {
            Branch::Hybrid((u - self.e_iv) / (self.e_cv - self.e_iv))
        }
    }

    #[inline]
    fn is_cut(&self, rho: f64, u: f64) -> bool {
        match self.tension {
            Tension::Cut { eta_cut } | Tension::Zero { eta_cut } => rho < eta_cut * self.rho0 && u < self.e_cv,
            _ => false,
        }
    }

    /// `P_c` and its partials:
    /// ∂P_c/∂ρ = a u + b u (3ω − 2)/ω² + (A + 2Bμ)/ρ0,  ∂P_c/∂u = ρ (a + b/ω²)
    /// (using ∂ω/∂ρ = −2(ω − 1)/ρ and u ∂ω/∂u = ω − 1).
    #[inline]
    fn compressed(&self, rho: f64, u: f64, with_derivs: bool) -> Derivs {
        let eta = rho / self.rho0;
        let mu = eta - 1.0;
        let omega = u / (self.e0 * eta * eta) + 1.0;
        let p = (self.a + self.b / omega) * rho * u + self.big_a * mu + self.big_b * mu * mu;
        if !with_derivs {
            return Derivs {
                p,
                dp_drho: 0.0,
                dp_du: 0.0,
            };
        }
        let w2 = omega * omega;
        Derivs {
            p,
            dp_drho: self.a * u
                + self.b * u * (3.0 * omega - 2.0) / w2
                + (self.big_a + 2.0 * self.big_b * mu) / self.rho0,
            dp_du: rho * (self.a + self.b / w2),
        }
    }

    /// `P_e = a ρ u + X e^(−αν²)` with `X = bρu/ω + Aμ e^(−βν)`, and its partials
    /// (∂ν/∂ρ = −ρ0/ρ²):
    /// ∂P_e/∂ρ = a u + e^(−αν²) [∂X/∂ρ + 2ανX ρ0/ρ²],
    /// ∂X/∂ρ = b u (3ω − 2)/ω² + A e^(−βν) (1/ρ0 + βμ ρ0/ρ²),
    /// ∂P_e/∂u = ρ (a + e^(−αν²) b/ω²).
    #[inline]
    fn expanded(&self, rho: f64, u: f64, with_derivs: bool) -> Derivs {
        let eta = rho / self.rho0;
        let mu = eta - 1.0;
        let nu = self.rho0 / rho - 1.0;
        let omega = u / (self.e0 * eta * eta) + 1.0;
        let exp_beta = (-self.beta * nu).exp();
        let exp_alpha = (-self.alpha * nu * nu).exp();
        let x = self.b * rho * u / omega + self.big_a * mu * exp_beta;
        let p = self.a * rho * u + x * exp_alpha;
        if !with_derivs {
            return Derivs {
                p,
                dp_drho: 0.0,
                dp_du: 0.0,
            };
        }
        let w2 = omega * omega;
        let r0_r2 = self.rho0 / (rho * rho);
        let dx_drho =
            self.b * u * (3.0 * omega - 2.0) / w2 + self.big_a * exp_beta * (1.0 / self.rho0 + self.beta * mu * r0_r2);
        Derivs {
            p,
            dp_drho: self.a * u + exp_alpha * (dx_drho + 2.0 * self.alpha * nu * x * r0_r2),
            dp_du: rho * (self.a + exp_alpha * self.b / w2),
        }
    }

    /// Branch pressure (before the tension treatment) and, if asked, its partials.
    #[inline]
    fn branch_state(&self, rho: f64, u: f64, with_derivs: bool) -> Derivs {
        match self.branch(rho, u) {
            Branch::Compressed => self.compressed(rho, u, with_derivs),
            Branch::Expanded => self.expanded(rho, u, with_derivs),
            Branch::Hybrid(w) => {
                let c = self.compressed(rho, u, with_derivs);
                let e = self.expanded(rho, u, with_derivs);
                let p = w * e.p + (1.0 - w) * c.p;
                if !with_derivs {
                    return Derivs {
                        p,
                        dp_drho: 0.0,
                        dp_du: 0.0,
                    };
                }
                Derivs {
                    p,
                    dp_drho: w * e.dp_drho + (1.0 - w) * c.dp_drho,
                    // ∂w/∂u = 1/(E_cv − E_iv).
                    dp_du: w * e.dp_du + (1.0 - w) * c.dp_du + (e.p - c.p) / (self.e_cv - self.e_iv),
                }
            }
        }
    }

    /// Pressure after the tension treatment and its `(∂P/∂u)_ρ` (0 where clamped).
    fn pressure_and_dp_du(&self, rho: f64, u: f64) -> (f64, f64) {
        if self.is_cut(rho, u) {
            return (0.0, 0.0);
        }
        let s = self.branch_state(rho, u, true);
        match self.tension.p_min() {
            Some(p_min) if s.p < p_min => (p_min, 0.0),
            _ => (s.p, s.dp_du),
        }
    }

    /// Sum of the magnitudes of the terms of `P_c`: the size of its rounding error.
    fn pressure_scale(&self, rho: f64, u: f64) -> f64 {
        let mu = rho / self.rho0 - 1.0;
        rho * u.abs() * (self.a.abs() + self.b.abs()) + self.big_a.abs() * mu.abs() + self.big_b.abs() * mu * mu
    }
}

/// Iteration limits of [`Tillotson::internal_energy`].
const MAX_DOUBLINGS: u32 = 200;
const MAX_ITERATIONS: u32 = 200;

impl EquationOfState for Tillotson {
    #[inline]
    fn pressure(&self, rho: f64, u: f64) -> f64 {
        if self.is_cut(rho, u) {
            return 0.0;
        }
        let p = self.branch_state(rho, u, false).p;
        self.tension.p_min().map_or(p, |p_min| p.max(p_min))
    }

    #[inline]
    fn sound_speed(&self, rho: f64, u: f64) -> f64 {
        self.pressure_and_sound_speed(rho, u).1
    }

    #[inline]
    fn pressure_and_sound_speed(&self, rho: f64, u: f64) -> (f64, f64) {
        if self.is_cut(rho, u) {
            // P ≡ 0 in the cut region, so c² = 0 there and only the floor is left.
            return (0.0, floored_sqrt(0.0, self.cs_min));
        }
        let s = self.branch_state(rho, u, true);
        let c = floored_sqrt(s.c2(rho), self.cs_min);
        let p = self.tension.p_min().map_or(s.p, |p_min| s.p.max(p_min));
        (p, c)
    }

    /// Safeguarded Newton–bisection on `u`: the bracket `[0, u_hi]` grows by doubling until
    /// `P(ρ, u_hi) ≥ p`. `(∂P/∂u)_ρ = ρ(a + b/ω²) > 0` in the compressed branch (and likewise
    /// expanded), so the root is unique there; in the hybrid region the bracket still holds a
    /// root.
    /// Fails if `P(ρ, 0) > p`, or where the tension treatment leaves a gap (e.g. the jump
    /// from 0 to `P_e` at E_cv under [`Tension::Cut`]).
    fn internal_energy(&self, rho: f64, p: f64) -> Result<f64, EosError> {
        let no_solution = EosError::NoInternalEnergy {
            eos: NAME,
            pressure: p,
            density: rho,
        };
        if !valid_input(rho, p) {
            return Err(EosError::InvalidInput {
                eos: NAME,
                pressure: p,
                density: rho,
            });
        }
        let (p_lo, _) = self.pressure_and_dp_du(rho, 0.0);
        if p_lo == p {
            return Ok(0.0);
        }
        if p_lo > p || p_lo.is_nan() {
            return Err(no_solution);
        }

        // Bracket: P(lo) < p <= P(hi).
        let mut lo = 0.0;
        let mut hi = self.e0.abs().max(self.e_cv.abs()).max(1.0);
        let mut doublings = 0;
        loop {
            let (p_hi, _) = self.pressure_and_dp_du(rho, hi);
            if !p_hi.is_finite() {
                return Err(no_solution);
            }
            if p_hi >= p {
                break;
            }
            doublings += 1;
            if doublings > MAX_DOUBLINGS {
                return Err(no_solution);
            }
            lo = hi;
            hi *= 2.0;
        }

        let mut u = 0.5 * (lo + hi);
        for _ in 0..MAX_ITERATIONS {
            let (pu, dp_du) = self.pressure_and_dp_du(rho, u);
            let r = pu - p;
            if r == 0.0 {
                return Ok(u);
            }
            if r < 0.0 {
                lo = u;
            } else {
                hi = u;
            }
            let newton = u - r / dp_du;
            let next = if dp_du > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let converged = (next - u).abs() <= 4.0 * f64::EPSILON * u.abs() || hi - lo <= 4.0 * f64::EPSILON * hi;
            u = next;
            if converged {
                let r = self.pressure(rho, u) - p;
                let tol = 1e-10 * (p.abs() + self.pressure_scale(rho, u));
                return if r.abs() <= tol { Ok(u) } else { Err(no_solution) };
            }
        }
        Err(EosError::NotConverged {
            eos: NAME,
            pressure: p,
            density: rho,
            iterations: MAX_ITERATIONS,
        })
    }
}

impl EosKind for Tillotson {
    fn kind_name(&self) -> &'static str {
        "tillotson"
    }

    fn parameters(&self) -> Vec<(&'static str, f64)> {
        let mut p = vec![
            ("rho0", self.rho0),
            ("A", self.big_a),
            ("B", self.big_b),
            ("a", self.a),
            ("b", self.b),
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("E0", self.e0),
            ("E_iv", self.e_iv),
            ("E_cv", self.e_cv),
            ("cs_min", self.cs_min),
        ];
        match self.tension {
            Tension::Allow => {}
            Tension::Cut { eta_cut } | Tension::Zero { eta_cut } => p.push(("eta_cut", eta_cut)),
            Tension::Floor { p_min } => p.push(("p_min", p_min)),
        }
        p
    }

    fn labels(&self) -> Vec<(&'static str, &'static str)> {
        let tension = match self.tension {
            Tension::Allow => "allow",
            Tension::Cut { .. } => "cut",
            Tension::Zero { .. } => "zero",
            Tension::Floor { .. } => "floor",
        };
        vec![("Tension", tension)]
    }

    fn describe(&self) -> String {
        format!(
            "Tillotson, rho0 {} kg/m3, A {:.4} GPa, c0 {:.0} m/s",
            printable(self.rho0),
            self.big_a / 1e9,
            (self.big_a / self.rho0).sqrt()
        )
    }

    fn cold_energy_scale(&self) -> Option<f64> {
        Some(self.big_a / self.rho0)
    }

    fn reference_density(&self) -> Option<f64> {
        Some(self.rho0)
    }

    fn pressure_scale(&self) -> f64 {
        self.big_a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eos::test_util::{c2_finite_difference, rel_diff};
    use approx::assert_relative_eq;

    use crate::eos::test_util::aluminium;

    /// Water, Melosh (1989) via SWIFT `set_Til_water`; α = 10 on ν², β = 5 on ν.
    fn water() -> Tillotson {
        Tillotson {
            rho0: 998.0,
            big_a: 2.18e9,
            big_b: 13.25e9,
            a: 0.7,
            b: 0.15,
            alpha: 10.0,
            beta: 5.0,
            e0: 7.0e6,
            e_iv: 0.419e6,
            e_cv: 2.69e6,
            tension: Tension::Allow,
            cs_min: 0.0,
        }
    }

    #[test]
    fn tillotson_aluminium_reference_state_and_spot_pressures() {
        let al = aluminium();
        assert_eq!(al.pressure(2700.0, 0.0), 0.0);
        let c0 = al.sound_speed(2700.0, 0.0);
        assert_relative_eq!(c0, (75.2e9_f64 / 2700.0).sqrt(), max_relative = 1e-12);
        assert_relative_eq!(c0, 5277.485, max_relative = 1e-6);
        // Independent evaluations of the formulas (double precision).
        assert_relative_eq!(al.pressure(3000.0, 1.0e6), 14_866_286_309.258_2, max_relative = 1e-12);
        assert_relative_eq!(al.pressure(2000.0, 8.0e6), 4_230_172_253.385_513, max_relative = 1e-12);
    }

    #[test]
    fn tillotson_water_reference_state_and_alpha_beta_convention() {
        let w = water();
        assert_eq!(w.pressure(998.0, 0.0), 0.0);
        let c0 = w.sound_speed(998.0, 0.0);
        assert_relative_eq!(c0, (2.18e9_f64 / 998.0).sqrt(), max_relative = 1e-12);
        assert_relative_eq!(c0, 1478.0, max_relative = 1e-4);
        // Hot expanded at ν = 0.25: exp(−5·0.25)·exp(−10·0.0625). With α and β swapped
        // the value would be 2.975e9 Pa.
        assert_eq!(w.branch(0.8 * 998.0, 5.0e6), Branch::Expanded);
        assert_relative_eq!(
            w.pressure(0.8 * 998.0, 5.0e6),
            2_879_004_022.896_468_6,
            max_relative = 1e-12
        );
        let swapped = Tillotson {
            alpha: 5.0,
            beta: 10.0,
            ..water()
        };
        assert!(rel_diff(swapped.pressure(0.8 * 998.0, 5.0e6), 2.879e9) > 1e-2);
    }

    #[test]
    fn tillotson_sound_speed_matches_thermodynamic_derivative_in_every_branch() {
        let cases = [
            // (eos, rho, u, branch)
            (aluminium(), 3000.0, 1.0e6, "compressed"),
            (aluminium(), 2727.0, 0.0, "compressed"),
            (aluminium(), 4000.0, 3.0e7, "compressed"),
            (aluminium(), 2500.0, 1.0e6, "compressed"), // cold expanded
            (aluminium(), 2000.0, 5.0e5, "compressed"), // cold expanded
            (aluminium(), 2000.0, 2.0e7, "expanded"),
            (aluminium(), 1000.0, 5.0e7, "expanded"),
            (aluminium(), 2500.0, 1.5e7, "expanded"),
            (aluminium(), 2000.0, 8.0e6, "hybrid"),
            (aluminium(), 2500.0, 5.0e6, "hybrid"),
            (aluminium(), 1500.0, 1.2e7, "hybrid"),
            (water(), 1100.0, 1.0e5, "compressed"),
            (water(), 950.0, 2.0e5, "compressed"), // cold expanded
            (water(), 800.0, 5.0e6, "expanded"),
            (water(), 900.0, 1.5e6, "hybrid"),
        ];
        for (eos, rho, u, branch) in cases {
            let got = match eos.branch(rho, u) {
                Branch::Compressed => "compressed",
                Branch::Expanded => "expanded",
                Branch::Hybrid(_) => "hybrid",
            };
            assert_eq!(got, branch, "rho {rho} u {u}");
            let c2 = eos.branch_state(rho, u, true).c2(rho);
            assert!(c2 > 0.0, "rho {rho} u {u}: c2 {c2}");
            let fd = c2_finite_difference(&eos, rho, u);
            let rel = rel_diff(c2, fd);
            assert!(rel < 1e-6, "rho {rho} u {u}: c2 {c2} fd {fd} rel {rel}");
            let (p, c) = eos.pressure_and_sound_speed(rho, u);
            assert_eq!(p, eos.pressure(rho, u));
            assert_relative_eq!(c * c, c2, max_relative = 1e-14);
        }
    }

    /// Jump of `f` across `x0`, relative to `|f(x0)|`: the step across the boundary minus the
    /// mean of the one-sided steps next to it, which cancels the smooth slope (also when the
    /// slope itself is discontinuous) to O(h²).
    fn relative_jump(f: impl Fn(f64) -> f64, x0: f64, h: f64) -> f64 {
        let across = f(x0 + h) - f(x0 - h);
        let sides = 0.5 * ((f(x0 + 3.0 * h) - f(x0 + h)) + (f(x0 - h) - f(x0 - 3.0 * h)));
        (across - sides).abs() / f(x0 + h).abs().max(f(x0 - h).abs())
    }

    #[test]
    fn tillotson_pressure_is_continuous_at_branch_boundaries() {
        let d = 1e-9;
        for eos in [aluminium(), water()] {
            let rho0 = eos.rho0;
            // ρ = ρ0 from above and below: cold, hybrid (below) and hot (below).
            for &u_rel in &[1e-3, 0.2, 1.0, 1.5, 3.0, 4.6, 10.0, 50.0] {
                let u = u_rel * eos.e_iv;
                let jump = relative_jump(|r| eos.pressure(r, u), rho0, d * rho0);
                assert!(jump < 1e-9, "rho0, u {u}: jump {jump}");
            }
            // u = E_iv and u = E_cv in the expanded region.
            for &eta in &[0.3, 0.5, 0.8, 0.95, 0.999] {
                let rho = eta * rho0;
                for e in [eos.e_iv, eos.e_cv] {
                    let jump = relative_jump(|u| eos.pressure(rho, u), e, d * e);
                    assert!(jump < 1e-9, "eta {eta}, u {e}: jump {jump}");
                }
                assert_eq!(eos.branch(rho, eos.e_iv * (1.0 - d)), Branch::Compressed);
                assert!(matches!(eos.branch(rho, eos.e_iv * (1.0 + d)), Branch::Hybrid(_)));
                assert!(matches!(eos.branch(rho, eos.e_cv * (1.0 - d)), Branch::Hybrid(_)));
                assert_eq!(eos.branch(rho, eos.e_cv * (1.0 + d)), Branch::Expanded);
            }
        }
        // The estimator does see a real jump: the cut at η = 0.9 (P_c(0.9 ρ0, 0) = −6.87e9 Pa).
        let cut = Tillotson {
            tension: Tension::Cut { eta_cut: 0.9 },
            ..aluminium()
        };
        assert!(relative_jump(|r| cut.pressure(r, 0.0), 0.9 * 2700.0, 1e-6) > 0.99);
    }

    #[test]
    fn tillotson_cut_zeroes_cold_expanded_pressure_only() {
        let allow = aluminium();
        let c0 = (75.2e9_f64 / 2700.0).sqrt();
        let cut = Tillotson {
            tension: Tension::Cut { eta_cut: 0.9 },
            cs_min: 0.01 * c0,
            ..aluminium()
        };
        // Cut: η = 0.85 < 0.9 with u < E_cv (cold and hybrid).
        for &u in &[0.0, 1.0e6, 8.0e6, 13.8e6] {
            let rho = 0.85 * 2700.0;
            assert!(allow.pressure(rho, u).abs() > 1e8);
            assert_eq!(cut.pressure(rho, u), 0.0);
            assert_eq!(cut.pressure_and_sound_speed(rho, u), (0.0, 0.01 * c0));
        }
        // Not cut: hot, above η_cut (tension kept), compressed.
        for &(eta, u) in &[(0.85, 2.0e7), (0.5, 1.4e7), (0.95, 0.0), (0.95, 5.0e6), (1.2, 0.0)] {
            let rho = eta * 2700.0;
            let p = allow.pressure(rho, u);
            assert!(p.abs() > 1e8, "eta {eta} u {u}");
            assert_eq!(cut.pressure(rho, u), p);
            assert_eq!(
                cut.pressure_and_sound_speed(rho, u),
                allow.pressure_and_sound_speed(rho, u)
            );
        }
        // η = 0.95, u = 0: P = Aμ + Bμ² = −3.5975e9 Pa survives the cut.
        assert_relative_eq!(cut.pressure(0.95 * 2700.0, 0.0), -3.5975e9, max_relative = 1e-12);
        // Melosh's 0.8 leaves η = 0.85 in tension.
        let melosh = Tillotson {
            tension: Tension::Cut { eta_cut: 0.8 },
            ..aluminium()
        };
        let rho = 0.85 * 2700.0;
        assert!(melosh.pressure(rho, 0.0) < -5e9);
        assert_eq!(melosh.pressure(rho, 0.0), allow.pressure(rho, 0.0));
    }

    #[test]
    fn tillotson_floor_bounds_pressure_below() {
        let allow = aluminium();
        let p_min = -2.44e9; // iSALE PMININ for Al
        let floor = Tillotson {
            tension: Tension::Floor { p_min },
            ..aluminium()
        };
        let (mut clamped, mut free) = (0, 0);
        for i in 0..=24 {
            let rho = 2700.0 * (0.3 + 0.05 * i as f64);
            for j in 0..=30 {
                let u = 1.0e6 * j as f64;
                let p_allow = allow.pressure(rho, u);
                let (p, c) = floor.pressure_and_sound_speed(rho, u);
                assert!(p >= p_min);
                assert_eq!(p, p_allow.max(p_min));
                assert_eq!(floor.pressure(rho, u), p);
                assert_eq!(c, allow.sound_speed(rho, u));
                if p_allow < p_min {
                    clamped += 1;
                } else {
                    free += 1;
                }
            }
        }
        assert!(clamped > 10 && free > 10, "{clamped} {free}");
        // Positive floor (FDPS_SPH, 10 MPa) lifts the reference state.
        let hosono = Tillotson {
            tension: Tension::Floor { p_min: 1.0e7 },
            ..aluminium()
        };
        assert_eq!(hosono.pressure(2700.0, 0.0), 1.0e7);
        assert_eq!(hosono.pressure(3000.0, 0.0), allow.pressure(3000.0, 0.0));
    }

    #[test]
    fn tillotson_zero_keeps_every_pressure_non_negative() {
        let zero = Tillotson {
            tension: Tension::Zero { eta_cut: 0.8 },
            ..aluminium()
        };
        let cut = Tillotson {
            tension: Tension::Cut { eta_cut: 0.8 },
            ..aluminium()
        };
        let (mut lifted, mut kept) = (0, 0);
        for i in 0..=24 {
            let rho = 2700.0 * (0.3 + 0.05 * i as f64);
            for j in 0..=30 {
                let u = 1.0e6 * j as f64;
                let p = zero.pressure(rho, u);
                assert_eq!(p, cut.pressure(rho, u).max(0.0), "rho {rho} u {u}");
                assert_eq!(zero.pressure_and_sound_speed(rho, u).0, p);
                if cut.pressure(rho, u) < 0.0 {
                    lifted += 1;
                } else {
                    kept += 1;
                }
            }
        }
        assert!(lifted > 10 && kept > 10, "{lifted} {kept}");
        // η = 0.95, u = 0: the cut keeps −3.5975e9 Pa, zero lifts it to 0, and
        // the cold state at that pressure is u = 0.
        assert!(cut.pressure(0.95 * 2700.0, 0.0) < -3e9);
        assert_eq!(zero.pressure(0.95 * 2700.0, 0.0), 0.0);
        assert_eq!(zero.internal_energy(0.95 * 2700.0, 0.0), Ok(0.0));
        // Water: P_c(0.9 ρ0, 0) = Aμ + Bμ² < 0 survives the cut, not zero;
        // below η = 1 − A/B = 0.835 cold P_c turns positive (B > A), which
        // only the cut removes.
        let w = Tillotson {
            tension: Tension::Zero { eta_cut: 0.8 },
            ..water()
        };
        let w_cut = Tillotson {
            tension: Tension::Cut { eta_cut: 0.8 },
            ..water()
        };
        assert!(w_cut.pressure(0.9 * 998.0, 0.0) < -5e7);
        assert_eq!(w.pressure(0.9 * 998.0, 0.0), 0.0);
        assert!(water().pressure(0.6 * 998.0, 0.0) > 1e9);
        assert_eq!(w.pressure(0.6 * 998.0, 0.0), 0.0);
    }

    #[test]
    fn tillotson_sound_speed_floor_and_no_nan() {
        // η = 0.3, u = 0: (A + 2Bμ)/ρ0 < 0 and P < 0, so c² < 0.
        let al = aluminium();
        let rho = 0.3 * 2700.0;
        assert!(al.branch_state(rho, 0.0, true).c2(rho) < 0.0);
        let (p, c) = al.pressure_and_sound_speed(rho, 0.0);
        assert_relative_eq!(p, 75.2e9 * -0.7 + 65.0e9 * 0.49, max_relative = 1e-12);
        assert_eq!(c, 0.0);
        let floored = Tillotson {
            cs_min: 52.77,
            ..aluminium()
        };
        assert_eq!(floored.sound_speed(rho, 0.0), 52.77);
        // Above the floor the floor does nothing.
        assert_eq!(floored.sound_speed(2700.0, 0.0), al.sound_speed(2700.0, 0.0));
    }

    #[test]
    fn tillotson_internal_energy_round_trip() {
        let cases = [
            (aluminium(), 2700.0, 0.0),
            (aluminium(), 3000.0, 1.0e6),
            (aluminium(), 4000.0, 3.0e7),
            (aluminium(), 2500.0, 1.0e6),
            (aluminium(), 2000.0, 8.0e6),
            (aluminium(), 2000.0, 2.0e7),
            (aluminium(), 1000.0, 5.0e7),
            (aluminium(), 5000.0, 1.0e9),
            (water(), 1100.0, 1.0e5),
            (water(), 950.0, 2.0e5),
            (water(), 900.0, 1.5e6),
            (water(), 800.0, 5.0e6),
        ];
        for (eos, rho, u) in cases {
            let p = eos.pressure(rho, u);
            let u_inv = eos.internal_energy(rho, p).unwrap();
            let p_inv = eos.pressure(rho, u_inv);
            assert!(
                rel_diff(p_inv, p) < 1e-9 || p == p_inv,
                "rho {rho} u {u}: {p} vs {p_inv}"
            );
            assert!((u_inv - u).abs() <= 1e-6 * u.max(1.0), "rho {rho}: u {u} vs {u_inv}");
        }
        // Below the cold curve at 3000 kg/m³ (P(ρ, 0) = 9.16e9 Pa): no u >= 0.
        let err = aluminium().internal_energy(3000.0, 1.0e9).unwrap_err();
        assert_eq!(
            err.to_string(),
            "no internal energy >= 0 gives pressure 1e9 Pa at density 3000 kg/m3 for Tillotson"
        );
        // Cut: P = 0 for all u < E_cv at η = 0.85, then jumps to P_e(E_cv) ≈ 2.1e10 Pa.
        let cut = Tillotson {
            tension: Tension::Cut { eta_cut: 0.9 },
            ..aluminium()
        };
        assert_eq!(cut.internal_energy(0.85 * 2700.0, 0.0), Ok(0.0));
        assert!(cut.internal_energy(0.85 * 2700.0, 1.0e9).is_err());
        let p_hot = cut.pressure(0.85 * 2700.0, 2.0e7);
        let u_hot = cut.internal_energy(0.85 * 2700.0, p_hot).unwrap();
        assert_relative_eq!(u_hot, 2.0e7, max_relative = 1e-9);
    }
}
