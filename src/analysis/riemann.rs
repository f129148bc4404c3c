//! Exact solution of the Riemann problem for the ideal gas (Toro 2009, ch. 4).
//!
//! The star pressure `p*` is the root of the pressure function (Toro eq. 4.5)
//! `f(p) = f_L(p) + f_R(p) + (u_R − u_L)`, found by Newton iteration (Toro §4.3.2);
//! the full wave pattern is then sampled along rays `ξ = (x − x0)/t` (Toro §4.5).
//!
//! [`PeriodicRiemann`] superposes the two fans of a periodic two-state tube (an
//! interface inside the domain and its periodic image at the domain edge) for as long
//! as the fans do not interact.

/// Primitive state of a 1D ideal gas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RiemannState {
    pub rho: f64,
    pub u: f64,
    pub p: f64,
}

impl RiemannState {
    pub fn new(rho: f64, u: f64, p: f64) -> Self {
        Self { rho, u, p }
    }

    /// Adiabatic sound speed `c = √(γ p / ρ)`.
    pub fn sound_speed(&self, gamma: f64) -> f64 {
        (gamma * self.p / self.rho).sqrt()
    }

    /// Conserved variables `(ρ, ρu, E)` with `E = ½ρu² + p/(γ − 1)` (Toro eq. 3.3).
    pub fn conserved(&self, gamma: f64) -> [f64; 3] {
        let e = 0.5 * self.rho * self.u * self.u + self.p / (gamma - 1.0);
        [self.rho, self.rho * self.u, e]
    }

    /// Euler flux `(ρu, ρu² + p, u(E + p))` (Toro eq. 3.4).
    pub fn flux(&self, gamma: f64) -> [f64; 3] {
        let [_, m, e] = self.conserved(gamma);
        [m, m * self.u + self.p, self.u * (e + self.p)]
    }
}

/// One of the two non-linear waves (left or right family).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Wave {
    /// Shock moving at `speed`.
    Shock { speed: f64 },
    /// Rarefaction fan between the `head` (facing the undisturbed state) and the `tail`
    /// (facing the star region).
    Rarefaction { head: f64, tail: f64 },
}

impl Wave {
    /// Slowest signal speed of the wave.
    pub fn min_speed(&self) -> f64 {
        match *self {
            Wave::Shock { speed } => speed,
            Wave::Rarefaction { head, tail } => head.min(tail),
        }
    }

    /// Fastest signal speed of the wave.
    pub fn max_speed(&self) -> f64 {
        match *self {
            Wave::Shock { speed } => speed,
            Wave::Rarefaction { head, tail } => head.max(tail),
        }
    }
}

/// Complete exact solution of one Riemann problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RiemannSolution {
    pub left: RiemannState,
    pub right: RiemannState,
    pub gamma: f64,
    /// Pressure in the star region.
    pub p_star: f64,
    /// Velocity in the star region (the contact speed).
    pub u_star: f64,
    /// Density left of the contact.
    pub rho_star_left: f64,
    /// Density right of the contact.
    pub rho_star_right: f64,
    pub left_wave: Wave,
    pub right_wave: Wave,
}

/// Relative tolerance on `p*` for the Newton iteration (Toro eq. 4.44).
const P_TOL: f64 = 1e-14;
const MAX_ITER: usize = 200;

/// `f_K(p)` and `f_K'(p)` for the state `K` (Toro eqs. 4.6, 4.7 and 4.37).
fn pressure_function(p: f64, s: &RiemannState, gamma: f64) -> (f64, f64) {
    let c = s.sound_speed(gamma);
    if p > s.p {
        // Shock branch.
        let a = 2.0 / ((gamma + 1.0) * s.rho);
        let b = (gamma - 1.0) / (gamma + 1.0) * s.p;
        let q = (a / (p + b)).sqrt();
        ((p - s.p) * q, q * (1.0 - 0.5 * (p - s.p) / (b + p)))
    } else {
        // Rarefaction branch.
        let z = (gamma - 1.0) / (2.0 * gamma);
        let pr = p / s.p;
        (
            2.0 * c / (gamma - 1.0) * (pr.powf(z) - 1.0),
            pr.powf(-(gamma + 1.0) / (2.0 * gamma)) / (s.rho * c),
        )
    }
}

/// Starting value for the Newton iteration: the primitive-variable, two-rarefaction and
/// two-shock estimates of Toro §4.3.2 (eqs. 4.46–4.48), chosen adaptively as in §9.5.
fn initial_guess(l: &RiemannState, r: &RiemannState, gamma: f64) -> f64 {
    let (cl, cr) = (l.sound_speed(gamma), r.sound_speed(gamma));
    let (p_min, p_max) = (l.p.min(r.p), l.p.max(r.p));
    let p_pv = 0.5 * (l.p + r.p) - 0.125 * (r.u - l.u) * (l.rho + r.rho) * (cl + cr);
    let p_pv = p_pv.max(0.0);
    if p_max / p_min <= 2.0 && p_min <= p_pv && p_pv <= p_max {
        return p_pv.max(P_TOL * p_min);
    }
    if p_pv < p_min {
        let z = (gamma - 1.0) / (2.0 * gamma);
        let num = cl + cr - 0.5 * (gamma - 1.0) * (r.u - l.u);
        let den = cl / l.p.powf(z) + cr / r.p.powf(z);
        (num / den).powf(1.0 / z)
    } else {
        let g = |s: &RiemannState| {
            let a = 2.0 / ((gamma + 1.0) * s.rho);
            let b = (gamma - 1.0) / (gamma + 1.0) * s.p;
            (a / (p_pv + b)).sqrt()
        };
        let (gl, gr) = (g(l), g(r));
        let p_ts = (gl * l.p + gr * r.p - (r.u - l.u)) / (gl + gr);
        p_ts.max(P_TOL * p_min)
    }
}

fn check_state(s: &RiemannState, side: &str) -> Result<(), String> {
    if !(s.rho.is_finite() && s.rho > 0.0 && s.p.is_finite() && s.p > 0.0 && s.u.is_finite()) {
        return Err(format!(
            "{side} state must have finite positive density and pressure: {s:?}"
        ));
    }
    Ok(())
}

/// Solves the Riemann problem between `left` and `right` for an ideal gas of index
/// `gamma`. Fails on invalid input and when the data generate vacuum, i.e. when the
/// pressure positivity condition `Δu < 2(c_L + c_R)/(γ − 1)` (Toro eq. 4.40) is violated.
pub fn solve(left: RiemannState, right: RiemannState, gamma: f64) -> Result<RiemannSolution, String> {
    if !(gamma.is_finite() && gamma > 1.0) {
        return Err(format!("adiabatic index must exceed 1, got {gamma}"));
    }
    check_state(&left, "left")?;
    check_state(&right, "right")?;
    let (cl, cr) = (left.sound_speed(gamma), right.sound_speed(gamma));
    let du = right.u - left.u;
    let du_crit = 2.0 * (cl + cr) / (gamma - 1.0);
    if du >= du_crit {
        return Err(format!(
            "initial data generate vacuum: u_R − u_L = {du} ≥ 2(c_L + c_R)/(γ − 1) = {du_crit}"
        ));
    }

    // Newton–Raphson on f(p) (Toro eq. 4.43); f is monotone and concave, so a positive
    // iterate converges.
    let mut p = initial_guess(&left, &right, gamma);
    let mut converged = false;
    for _ in 0..MAX_ITER {
        let (fl, dfl) = pressure_function(p, &left, gamma);
        let (fr, dfr) = pressure_function(p, &right, gamma);
        let mut p_new = p - (fl + fr + du) / (dfl + dfr);
        if p_new <= 0.0 {
            p_new = 0.5 * p;
        }
        let change = 2.0 * (p_new - p).abs() / (p_new + p);
        p = p_new;
        if change < P_TOL {
            converged = true;
            break;
        }
    }
    if !converged || !p.is_finite() {
        return Err("Newton iteration for p* did not converge".into());
    }

    let (fl, _) = pressure_function(p, &left, gamma);
    let (fr, _) = pressure_function(p, &right, gamma);
    // Star velocity (Toro eq. 4.9).
    let u_star = 0.5 * (left.u + right.u) + 0.5 * (fr - fl);

    let gm = (gamma - 1.0) / (gamma + 1.0);
    let z = (gamma - 1.0) / (2.0 * gamma);
    let star = |s: &RiemannState, sign: f64| -> (f64, Wave) {
        let c = s.sound_speed(gamma);
        let pr = p / s.p;
        if p > s.p {
            // Shock: density from eq. 4.50/4.57, speed from eq. 4.52/4.59.
            let rho = s.rho * (pr + gm) / (gm * pr + 1.0);
            let speed = s.u + sign * c * ((gamma + 1.0) / (2.0 * gamma) * pr + z).sqrt();
            (rho, Wave::Shock { speed })
        } else {
            // Rarefaction: isentropic density (eq. 4.53/4.60), head and tail speeds
            // (eqs. 4.55/4.62) with c* = c (p*/p)^z (eq. 4.54/4.61).
            let rho = s.rho * pr.powf(1.0 / gamma);
            let c_star = c * pr.powf(z);
            (
                rho,
                Wave::Rarefaction {
                    head: s.u + sign * c,
                    tail: u_star + sign * c_star,
                },
            )
        }
    };
    let (rho_star_left, left_wave) = star(&left, -1.0);
    let (rho_star_right, right_wave) = star(&right, 1.0);

    Ok(RiemannSolution {
        left,
        right,
        gamma,
        p_star: p,
        u_star,
        rho_star_left,
        rho_star_right,
        left_wave,
        right_wave,
    })
}

impl RiemannSolution {
    /// Leftmost signal speed of the whole fan.
    pub fn min_speed(&self) -> f64 {
        self.left_wave.min_speed()
    }

    /// Rightmost signal speed of the whole fan.
    pub fn max_speed(&self) -> f64 {
        self.right_wave.max_speed()
    }

    /// State on the ray `xi = (x − x0)/t` (Toro §4.5, Fig. 4.14).
    pub fn sample(&self, xi: f64) -> RiemannState {
        let g = self.gamma;
        if xi <= self.u_star {
            // Left of the contact.
            let l = &self.left;
            match self.left_wave {
                Wave::Shock { speed } => {
                    if xi <= speed {
                        *l
                    } else {
                        RiemannState::new(self.rho_star_left, self.u_star, self.p_star)
                    }
                }
                Wave::Rarefaction { head, tail } => {
                    if xi <= head {
                        *l
                    } else if xi >= tail {
                        RiemannState::new(self.rho_star_left, self.u_star, self.p_star)
                    } else {
                        // Inside the left fan (Toro eq. 4.56).
                        let c = l.sound_speed(g);
                        let f = 2.0 / (g + 1.0) + (g - 1.0) / ((g + 1.0) * c) * (l.u - xi);
                        RiemannState::new(
                            l.rho * f.powf(2.0 / (g - 1.0)),
                            2.0 / (g + 1.0) * (c + 0.5 * (g - 1.0) * l.u + xi),
                            l.p * f.powf(2.0 * g / (g - 1.0)),
                        )
                    }
                }
            }
        } else {
            // Right of the contact.
            let r = &self.right;
            match self.right_wave {
                Wave::Shock { speed } => {
                    if xi >= speed {
                        *r
                    } else {
                        RiemannState::new(self.rho_star_right, self.u_star, self.p_star)
                    }
                }
                Wave::Rarefaction { head, tail } => {
                    if xi >= head {
                        *r
                    } else if xi <= tail {
                        RiemannState::new(self.rho_star_right, self.u_star, self.p_star)
                    } else {
                        // Inside the right fan (Toro eq. 4.63).
                        let c = r.sound_speed(g);
                        let f = 2.0 / (g + 1.0) - (g - 1.0) / ((g + 1.0) * c) * (r.u - xi);
                        RiemannState::new(
                            r.rho * f.powf(2.0 / (g - 1.0)),
                            2.0 / (g + 1.0) * (-c + 0.5 * (g - 1.0) * r.u + xi),
                            r.p * f.powf(2.0 * g / (g - 1.0)),
                        )
                    }
                }
            }
        }
    }

    /// State at position `x` and time `t` for an interface initially at `x0`; the initial
    /// data for `t <= 0`.
    pub fn sample_at(&self, x: f64, t: f64, x0: f64) -> RiemannState {
        if t <= 0.0 {
            return if x < x0 { self.left } else { self.right };
        }
        self.sample((x - x0) / t)
    }
}

/// Periodic two-state tube: `left` on `[a, x_i)` and `right` on `[x_i, b)`, periodic with
/// period `b − a`. Besides the primary interface at `x_i`, the periodic image puts a
/// second, mirrored interface (`right | left`) at `b ≡ a`. Until the two fans meet, the
/// exact solution is the primary fan near `x_i` and the image fan near the domain edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodicRiemann {
    pub domain: (f64, f64),
    pub interface: f64,
    /// Fan of `left | right` at `interface`.
    pub primary: RiemannSolution,
    /// Fan of `right | left` at the domain edge.
    pub image: RiemannSolution,
}

impl PeriodicRiemann {
    pub fn new(
        left: RiemannState,
        right: RiemannState,
        gamma: f64,
        domain: (f64, f64),
        interface: f64,
    ) -> Result<Self, String> {
        let (a, b) = domain;
        if !(a < interface && interface < b) {
            return Err(format!(
                "interface {interface} must lie strictly inside the domain ({a}, {b})"
            ));
        }
        Ok(Self {
            domain,
            interface,
            primary: solve(left, right, gamma)?,
            image: solve(right, left, gamma)?,
        })
    }

    /// First time the two fans touch (∞ if they never approach each other). Before it,
    /// [`Self::sample`] is exact everywhere.
    pub fn interaction_time(&self) -> f64 {
        let (a, b) = self.domain;
        let xi = self.interface;
        // Primary's right edge against the image's left edge, moving towards each other
        // across (x_i, b); and the image's right edge (from a) against primary's left edge.
        let gap_time = |gap: f64, closing: f64| {
            if closing > 0.0 {
                gap / closing
            } else {
                f64::INFINITY
            }
        };
        let t_right = gap_time(b - xi, self.primary.max_speed() - self.image.min_speed());
        let t_left = gap_time(xi - a, self.image.max_speed() - self.primary.min_speed());
        t_right.min(t_left)
    }

    /// Extent `[lo, hi]` covered at time `t` by the primary fan.
    pub fn primary_extent(&self, t: f64) -> (f64, f64) {
        (
            self.interface + self.primary.min_speed() * t,
            self.interface + self.primary.max_speed() * t,
        )
    }

    /// Extents at time `t` of the image fan's two parts: the left-going part ending in
    /// `(x_i, b]` and the right-going part starting in `[a, x_i)`, as `(lo, b)` and
    /// `(a, hi)` (empty parts are returned with `lo ≥ b` or `hi ≤ a`).
    pub fn image_extent(&self, t: f64) -> ((f64, f64), (f64, f64)) {
        let (a, b) = self.domain;
        (
            (b + self.image.min_speed().min(0.0) * t, b),
            (a, a + self.image.max_speed().max(0.0) * t),
        )
    }

    /// Exact state at `x` (wrapped into the domain) and time `t`; an error once the fans
    /// have interacted.
    pub fn sample(&self, x: f64, t: f64) -> Result<RiemannState, String> {
        let (a, b) = self.domain;
        let len = b - a;
        let x = a + (x - a).rem_euclid(len);
        if t <= 0.0 {
            return Ok(if x < self.interface {
                self.primary.left
            } else {
                self.primary.right
            });
        }
        let t_int = self.interaction_time();
        if t > t_int {
            return Err(format!(
                "the fans interact at t = {t_int}; no superposition exists at t = {t}"
            ));
        }
        let xi_p = (x - self.interface) / t;
        // Between the fans both solutions give the same undisturbed state.
        Ok(if x >= self.interface {
            if xi_p <= self.primary.max_speed() {
                self.primary.sample(xi_p)
            } else {
                self.image.sample((x - b) / t)
            }
        } else if xi_p >= self.primary.min_speed() {
            self.primary.sample(xi_p)
        } else {
            self.image.sample((x - a) / t)
        })
    }
}

/// Exact profile of the periodic Sod tube (`left` on `[a, x_i)`, `right` on `[x_i, b)`)
/// at `x` and `t`. See [`PeriodicRiemann`]; for repeated evaluation build that once.
pub fn sod_periodic_profile(
    x: f64,
    t: f64,
    left: RiemannState,
    right: RiemannState,
    gamma: f64,
    domain: (f64, f64),
    interface: f64,
) -> Result<RiemannState, String> {
    PeriodicRiemann::new(left, right, gamma, domain, interface)?.sample(x, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sod() -> (RiemannState, RiemannState) {
        (RiemannState::new(1.0, 0.0, 1.0), RiemannState::new(0.125, 0.0, 0.1))
    }

    fn rarefaction(w: Wave) -> (f64, f64) {
        match w {
            Wave::Rarefaction { head, tail } => (head, tail),
            Wave::Shock { .. } => panic!("expected a rarefaction, got {w:?}"),
        }
    }

    fn shock(w: Wave) -> f64 {
        match w {
            Wave::Shock { speed } => speed,
            Wave::Rarefaction { .. } => panic!("expected a shock, got {w:?}"),
        }
    }

    /// docs/references.md §7 star states: [p*, u*, ρ*L, ρ*R, shock, head, tail].
    fn check_sod(gamma: f64, expected: [f64; 7]) {
        let (l, r) = sod();
        let s = solve(l, r, gamma).unwrap();
        let (head, tail) = rarefaction(s.left_wave);
        let got = [
            s.p_star,
            s.u_star,
            s.rho_star_left,
            s.rho_star_right,
            shock(s.right_wave),
            head,
            tail,
        ];
        for (g, e) in got.iter().zip(expected) {
            assert!((g - e).abs() < 1e-4, "γ = {gamma}: got {got:?}, want {expected:?}");
        }
    }

    #[test]
    fn sod_star_states_gamma_7_5() {
        check_sod(1.4, [0.30313, 0.92745, 0.42632, 0.26557, 1.75216, -1.18322, -0.07027]);
    }

    #[test]
    fn sod_star_states_gamma_5_3() {
        check_sod(
            5.0 / 3.0,
            [0.29395, 0.84119, 0.47969, 0.22981, 1.84447, -1.29099, -0.16940],
        );
    }

    /// Toro Table 4.1 tests 1–5 (γ = 1.4) against the star pressures of Toro Table 4.2
    /// to 1e-4 relative. Test 2 is quoted to three significant figures only, so it is
    /// checked to half a unit in the last digit instead.
    #[test]
    fn toro_tests_star_pressure() {
        let st = RiemannState::new;
        let cases = [
            (st(1.0, 0.0, 1.0), st(0.125, 0.0, 0.1), 0.30313),
            (st(1.0, -2.0, 0.4), st(1.0, 2.0, 0.4), 0.00189),
            (st(1.0, 0.0, 1000.0), st(1.0, 0.0, 0.01), 460.894),
            (st(1.0, 0.0, 0.01), st(1.0, 0.0, 100.0), 46.0950),
            (st(5.99924, 19.5975, 460.894), st(5.99242, -6.19633, 46.0950), 1691.64),
        ];
        for (i, (l, r, p_ref)) in cases.into_iter().enumerate() {
            let s = solve(l, r, 1.4).unwrap();
            let ok = if i == 1 {
                (s.p_star - p_ref).abs() <= 5e-6
            } else {
                (s.p_star - p_ref).abs() / p_ref < 1e-4
            };
            assert!(ok, "Toro test {}: p* = {}, want {p_ref}", i + 1, s.p_star);
        }
        // Tests 3 and 4 also fix the star states that make up test 5's data.
        let t3 = solve(st(1.0, 0.0, 1000.0), st(1.0, 0.0, 0.01), 1.4).unwrap();
        assert!((t3.u_star - 19.5975).abs() < 5e-5);
        assert!((t3.rho_star_right - 5.99924).abs() < 5e-6);
        let t4 = solve(st(1.0, 0.0, 0.01), st(1.0, 0.0, 100.0), 1.4).unwrap();
        assert!((t4.u_star + 6.19633).abs() < 5e-6);
        assert!((t4.rho_star_left - 5.99242).abs() < 5e-6);
    }

    #[test]
    fn newton_solution_is_a_root() {
        let (l, r) = sod();
        for gamma in [1.1, 1.4, 5.0 / 3.0, 3.0] {
            let s = solve(l, r, gamma).unwrap();
            let f = pressure_function(s.p_star, &l, gamma).0 + pressure_function(s.p_star, &r, gamma).0 + (r.u - l.u);
            assert!(f.abs() < 1e-12, "γ = {gamma}: f(p*) = {f}");
        }
    }

    #[test]
    fn symmetric_problems_are_mirror_symmetric() {
        for (u, expect_shocks) in [(1.0, true), (-1.0, false)] {
            // u > 0: colliding streams (two shocks); u < 0: receding (two rarefactions).
            let l = RiemannState::new(1.0, u, 1.0);
            let r = RiemannState::new(1.0, -u, 1.0);
            let s = solve(l, r, 1.4).unwrap();
            assert!(s.u_star.abs() < 1e-14);
            assert!((s.rho_star_left - s.rho_star_right).abs() < 1e-13);
            assert!((s.min_speed() + s.max_speed()).abs() < 1e-13);
            assert_eq!(matches!(s.left_wave, Wave::Shock { .. }), expect_shocks);
            assert_eq!(matches!(s.right_wave, Wave::Shock { .. }), expect_shocks);
            assert_eq!(s.p_star > 1.0, expect_shocks);
            for k in 0..=100 {
                let xi = -3.0 + 0.06 * f64::from(k) + 1e-9;
                let (a, b) = (s.sample(xi), s.sample(-xi));
                assert!((a.rho - b.rho).abs() < 1e-12);
                assert!((a.p - b.p).abs() < 1e-12);
                assert!((a.u + b.u).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn identical_states_give_no_waves() {
        let s0 = RiemannState::new(2.0, 0.3, 1.5);
        let s = solve(s0, s0, 5.0 / 3.0).unwrap();
        assert!((s.p_star - 1.5).abs() < 1e-12);
        assert!((s.u_star - 0.3).abs() < 1e-12);
        for xi in [-2.0, -0.5, 0.0, 0.3, 0.31, 1.0, 2.0] {
            let q = s.sample(xi);
            assert!((q.rho - 2.0).abs() < 1e-10 && (q.u - 0.3).abs() < 1e-10);
        }
    }

    #[test]
    fn vacuum_generation_is_an_error() {
        let l = RiemannState::new(1.0, -10.0, 0.4);
        let r = RiemannState::new(1.0, 10.0, 0.4);
        assert!(solve(l, r, 1.4).unwrap_err().contains("vacuum"));
        assert!(solve(RiemannState::new(0.0, 0.0, 1.0), r, 1.4).is_err());
        assert!(solve(l, r, 1.0).is_err());
    }

    #[test]
    fn sampled_profile_is_continuous_across_rarefaction_edges() {
        let (l, r) = sod();
        let s = solve(l, r, 1.4).unwrap();
        let (head, tail) = rarefaction(s.left_wave);
        let eps = 1e-10;
        for edge in [head, tail] {
            let (a, b) = (s.sample(edge - eps), s.sample(edge + eps));
            assert!((a.rho - b.rho).abs() < 1e-8);
            assert!((a.u - b.u).abs() < 1e-8);
            assert!((a.p - b.p).abs() < 1e-8);
        }
        // Pressure and velocity are continuous across the contact, density jumps.
        let (a, b) = (s.sample(s.u_star - eps), s.sample(s.u_star + eps));
        assert!((a.p - b.p).abs() < 1e-12 && (a.u - b.u).abs() < 1e-12);
        assert!((a.rho - s.rho_star_left).abs() < 1e-12);
        assert!((b.rho - s.rho_star_right).abs() < 1e-12);
    }

    /// ∫ U(ξ) dξ over the segment [a, b] of a smooth part of the fan: composite
    /// 5-point Gauss–Legendre.
    fn integrate(s: &RiemannSolution, a: f64, b: f64) -> [f64; 3] {
        const X: [f64; 5] = [
            -0.906_179_845_938_664,
            -0.538_469_310_105_683,
            0.0,
            0.538_469_310_105_683,
            0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.236_926_885_056_189,
            0.478_628_670_499_366,
            0.568_888_888_888_889,
            0.478_628_670_499_366,
            0.236_926_885_056_189,
        ];
        let n = 64;
        let h = (b - a) / f64::from(n);
        let mut sum = [0.0; 3];
        for k in 0..n {
            let mid = a + (f64::from(k) + 0.5) * h;
            for (x, w) in X.iter().zip(W) {
                let q = s.sample(mid + 0.5 * h * x).conserved(s.gamma);
                for (acc, v) in sum.iter_mut().zip(q) {
                    *acc += 0.5 * h * w * v;
                }
            }
        }
        sum
    }

    /// Integral conservation: ∫U(x, t) dx over [−X, X] equals the initial total plus
    /// t (F(U_L) − F(U_R)), the fluxes through the boundaries, which the waves have not
    /// reached. The integral is split at every wave so each piece is smooth.
    #[test]
    fn sampled_solution_conserves_mass_momentum_energy() {
        let gamma = 1.4;
        let st = RiemannState::new;
        let cases = [
            sod(),
            (st(1.0, 0.75, 1.0), st(0.125, 0.0, 0.1)),
            (st(1.0, 0.0, 1000.0), st(1.0, 0.0, 0.01)),
            (st(5.99924, 19.5975, 460.894), st(5.99242, -6.19633, 46.0950)),
            (st(1.0, -2.0, 0.4), st(1.0, 2.0, 0.4)),
            (st(0.5, 0.3, 2.0), st(1.5, -0.2, 0.7)),
        ];
        for (l, r) in cases {
            let s = solve(l, r, gamma).unwrap();
            let t = 0.37;
            let half = 2.0 * t * s.min_speed().abs().max(s.max_speed().abs()) + 1.0;
            let (lo, hi) = (-half / t, half / t);
            let mut cuts = vec![lo, s.u_star, hi];
            for w in [s.left_wave, s.right_wave] {
                cuts.push(w.min_speed());
                cuts.push(w.max_speed());
            }
            cuts.sort_by(f64::total_cmp);
            let mut total = [0.0; 3];
            for pair in cuts.windows(2) {
                let piece = integrate(&s, pair[0], pair[1]);
                for (acc, v) in total.iter_mut().zip(piece) {
                    *acc += t * v; // dx = t dξ
                }
            }
            let (ul, ur) = (l.conserved(gamma), r.conserved(gamma));
            let (fl, fr) = (l.flux(gamma), r.flux(gamma));
            for k in 0..3 {
                let expected = half * (ul[k] + ur[k]) + t * (fl[k] - fr[k]);
                let scale = expected.abs().max(1.0);
                assert!(
                    (total[k] - expected).abs() / scale < 1e-6,
                    "{l:?} | {r:?}, component {k}: {} vs {expected}",
                    total[k]
                );
            }
        }
    }

    /// The quick-start scene: periodic [−1, 1], interface at 0, so a mirrored interface
    /// sits at ±1. At t = 0.2 the comparison window |x| < 0.5 sees only the fan from 0.
    #[test]
    fn periodic_sod_window_sees_only_the_central_fan() {
        let (l, r) = sod();
        for gamma in [1.4, 5.0 / 3.0] {
            let tube = PeriodicRiemann::new(l, r, gamma, (-1.0, 1.0), 0.0).unwrap();
            let t = 0.2;
            assert!(tube.interaction_time() > t);
            // The image fan is the mirror of the primary one.
            assert!((tube.image.min_speed() + tube.primary.max_speed()).abs() < 1e-12);
            let ((img_lo, _), (_, img_hi)) = tube.image_extent(t);
            // Its left-going shock reaches 1 − S t ≈ 0.65 (γ = 1.4) / 0.63 (γ = 5/3); its
            // right-going rarefaction head reaches −1 + |c_L| t ≈ −0.76 / −0.74.
            assert!(img_lo > 0.6 && img_hi < -0.7, "{img_lo} {img_hi}");
            let (p_lo, p_hi) = tube.primary_extent(t);
            assert!(p_hi < img_lo && img_hi < p_lo);
            for k in 0..=200 {
                let x = -0.5 + 0.005 * f64::from(k);
                let (q, e) = (tube.sample(x, t).unwrap(), tube.primary.sample_at(x, t, 0.0));
                assert!((q.rho - e.rho).abs() + (q.u - e.u).abs() + (q.p - e.p).abs() < 1e-12);
            }
            // Near the edge the mirrored problem applies: shocked gas at x = 0.9 ...
            let q = tube.sample(0.9, t).unwrap();
            let q_img = tube.image.sample((0.9 - 1.0) / t);
            assert_eq!(q, q_img);
            assert!(q.u < 0.0 && q.rho > r.rho);
            // ... and periodic wrapping.
            assert!((tube.sample(2.9, t).unwrap().rho - q.rho).abs() < 1e-12);
            let s = sod_periodic_profile(-0.95, t, l, r, gamma, (-1.0, 1.0), 0.0).unwrap();
            assert!(s.rho < l.rho && s.u < 0.0);
            // Long after the fans met, sampling refuses.
            assert!(tube.sample(0.0, 2.0).is_err());
        }
    }
}
