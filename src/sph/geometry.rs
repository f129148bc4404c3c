//! What the planar kernel sums mean. In Cartesian geometry nothing changes.
//! In axisymmetric (r, z) geometry each particle is a ring of mass m_i, and
//! the planar sums over the particles and their mirror images across the
//! axis give the areal density η_i = Σ_j m_j W_ij ≈ 2π r ρ. Within a support
//! of the axis the images make that sum the kernel average of 2π|r|ρ, so
//! the density is ρ_i = η_i / (2π r̃_i) with the kernel-smoothed radius
//!   r̃(r, h) = ∫ |r'| W̃(r − r', h) dr',
//! W̃ being the kernel's marginal along z; r̃ = r beyond the support. This
//! is the axis correction of García-Senz, Relaño, Cabezón & Bravo (2009,
//! MNRAS 392, 346), here in closed form for any kernel.
//!
//! Deriving the equations of motion from the Lagrangian with this density
//! gives the planar equations for the ring masses with η for the density
//! and Π = 2π r̃ P for the pressure (the scheme's weights and coefficients
//! absorb the ring factor 2π r̃), plus a hoop term along r:
//!   a_r += (P_i ΔV_i / m_i) r̃'_i / r̃_i,   du_i/dt −= (P_i ΔV_i / m_i) r̃'_i v_r,i / r̃_i,
//! with r̃' = ∂r̃/∂r, which vanishes on the axis, so the hoop terms stay
//! regular there. h follows η as in planar SPH (held above 0.8 of the
//! number-density h, `sph::density`); because r̃ also depends on
//! h, the grad-h coefficient carries ∂ln r̃/∂h (`sph::density`): each
//! particle's own planar term is scaled by κ_i = 1 + (h_i/2) ∂ln r̃_i/∂h_i
//! (3/2 on the axis, 1 beyond a support), and the divergence consistent
//! with ρ = η/(2π r̃) is
//!   ∇·v_i = κ_i ∇_(r,z)·v + r̃'_i v_r,i / r̃_i,
//! which gives 3a on the axis for the homologous flow v = a x.

use super::particles::{Derived, State};
use crate::kernel::Kernel;
use rayon::prelude::*;
use std::f64::consts::PI;

/// The geometry as the engine uses it.
#[derive(Clone, Debug)]
pub enum Geometry {
    Cartesian,
    Axisymmetric(SmoothedRadius),
}

impl Geometry {
    pub fn is_axisymmetric(&self) -> bool {
        matches!(self, Geometry::Axisymmetric(_))
    }

    /// Sets `d.ring` (2π r̃, or 1), `d.ring_dh` (∂ln r̃/∂h, or 0) and
    /// `d.hoop` (r̃'/r̃, or 0) at the current positions and smoothing lengths.
    pub fn rings<const D: usize>(&self, s: &State<D>, d: &mut Derived<D>) {
        match self {
            Geometry::Cartesian => {
                d.ring.fill(1.0);
                d.ring_dh.fill(0.0);
                d.hoop.fill(0.0);
            }
            Geometry::Axisymmetric(table) => {
                (&mut d.ring, &mut d.ring_dh, &mut d.hoop, (&s.pos, &s.h))
                    .into_par_iter()
                    .for_each(|(ring, ring_dh, hoop, (x, &h))| {
                        let (rt, slope) = table.at(x[0], h);
                        *ring = 2.0 * PI * rt;
                        // h ∂r̃/∂h = r̃ − r r̃'.
                        *ring_dh = (rt - x[0] * slope) / (h * rt);
                        *hoop = slope / rt;
                    });
            }
        }
    }
}

/// r̃(r, h) = h S(r/h) and its slope S'(r/h), tabulated once per kernel.
#[derive(Clone, Debug)]
pub struct SmoothedRadius {
    /// Support in units of h.
    gamma: f64,
    step: f64,
    s: Vec<f64>,
    slope: Vec<f64>,
}

const TABLE: usize = 1024;
const QUADRATURE: usize = 2048;

impl SmoothedRadius {
    /// For the 2D kernel `K` (axisymmetric runs are 2D: `D` is 2).
    pub fn new<const D: usize, K: Kernel<D>>() -> Self {
        debug_assert_eq!(D, 2, "axisymmetric geometry is two-dimensional");
        let gamma = K::support(1.0);
        // Marginal W̃(x) = ∫ W(√(x² + z²)) dz on midpoints of [−γ, γ].
        let dx = 2.0 * gamma / QUADRATURE as f64;
        let xs: Vec<f64> = (0..QUADRATURE).map(|k| -gamma + (k as f64 + 0.5) * dx).collect();
        let marginal: Vec<f64> = xs
            .iter()
            .map(|&x| {
                (0..QUADRATURE)
                    .map(|k| {
                        let z = -gamma + (k as f64 + 0.5) * dx;
                        K::w((x * x + z * z).sqrt(), 1.0)
                    })
                    .sum::<f64>()
                    * dx
            })
            .collect();
        // Normalise the quadrature so that ∫ W̃ = 1 exactly.
        let total: f64 = marginal.iter().sum::<f64>() * dx;
        let step = gamma / (TABLE - 1) as f64;
        let (mut s, mut slope) = (Vec::with_capacity(TABLE), Vec::with_capacity(TABLE));
        for k in 0..TABLE {
            let zeta = k as f64 * step;
            let (mut a, mut b) = (0.0, 0.0);
            for (&x, &w) in xs.iter().zip(&marginal) {
                a += (zeta - x).abs() * w;
                b += (zeta - x).signum() * w;
            }
            s.push(a * dx / total);
            slope.push(b * dx / total);
        }
        // Beyond the support r̃ = r: pin the last entry to it.
        s[TABLE - 1] = gamma;
        slope[TABLE - 1] = 1.0;
        SmoothedRadius { gamma, step, s, slope }
    }

    /// (r̃, ∂r̃/∂r) at radius `r` ≥ 0 for smoothing length `h`.
    #[inline]
    pub fn at(&self, r: f64, h: f64) -> (f64, f64) {
        let zeta = r / h;
        if zeta >= self.gamma {
            return (r, 1.0);
        }
        let t = zeta / self.step;
        let k = (t as usize).min(TABLE - 2);
        let f = t - k as f64;
        let s = self.s[k] + f * (self.s[k + 1] - self.s[k]);
        let slope = self.slope[k] + f * (self.slope[k + 1] - self.slope[k]);
        (h * s, slope)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{CubicSpline, WendlandC2};

    fn check<K: Kernel<2>>() {
        let t = SmoothedRadius::new::<2, K>();
        let h = 0.7;
        let gamma = K::support(1.0);
        // Continuous at the support, where r̃ = r and r̃' = 1.
        let (inside, slope) = t.at(gamma * h * (1.0 - 1e-9), h);
        assert!((inside / (gamma * h) - 1.0).abs() < 1e-6, "{inside}");
        assert!((slope - 1.0).abs() < 1e-4, "{slope}");
        assert_eq!(t.at(2.0 * gamma * h, h), (2.0 * gamma * h, 1.0));
        // On the axis: r̃ > 0 and flat; r̃ ≥ r everywhere; slope in [0, 1].
        let (axis, flat) = t.at(0.0, h);
        assert!(axis > 0.1 * h && flat.abs() < 1e-3, "{axis} {flat}");
        for k in 0..200 {
            let r = k as f64 * gamma * h / 200.0;
            let (rt, sl) = t.at(r, h);
            assert!(
                rt >= r - 1e-12 && (-1e-9..=1.0 + 1e-9).contains(&sl),
                "r {r}: {rt} {sl}"
            );
            // The slope is the derivative of the table.
            let e = 1e-4 * h;
            let fd = (t.at(r + e, h).0 - t.at((r - e).max(0.0), h).0) / (r + e - (r - e).max(0.0));
            assert!((fd - sl).abs() < 2e-3, "r {r}: fd {fd} vs {sl}");
        }
    }

    #[test]
    fn smoothed_radius_is_r_beyond_the_support_and_flat_on_the_axis() {
        check::<CubicSpline>();
        check::<WendlandC2>();
    }
}
