//! What the kernel sums mean. In Cartesian geometry nothing changes. In
//! axisymmetric (r, z) geometry each particle is a ring of mass m_i, and
//! the scheme's sums are those of 3D SPH over whole rings: the 3D kernel
//! averaged over the azimuth of ring j,
//!   K(x_i, x_j; H) = (1/2π) ∮ W₃(|x_i − x_j(φ)|, H) dφ,
//! with |x_i − x_j(φ)|² = d² + 4 r_i r_j sin²(φ/2), d the separation in
//! the (r, z) plane (Omang, Børve & Trulsen 2006, J. Comput. Phys. 213,
//! 391). So K = H⁻³ F(d/H, r_i r_j/H²), tabulated once per kernel, and
//! ρ_i = Σ_j m_j K_ij is the density of the rings with no mirror images
//! and no correction near the axis: a ring that straddles the axis is
//! simply one whose azimuthal average covers it. The support is that of
//! the planar kernel, H = γ h, so the neighbour search is unchanged.
//!
//! The equations of motion follow from the Lagrangian with this density
//! (`sph::force`): K depends on r_i and r_j, not only on their difference,
//! so ∇_i K_ij ≠ −∇_j K_ij along r, and a ring's own term m_i K_ii depends
//! on its radius. Those two give the hoop stress; z-momentum stays exact
//! because K depends on z_i − z_j only. h follows the planar mass sum
//! η_i = Σ_j m_j W_ij over the particles and their images across the axis,
//! which keeps h of the order of the ring's cross-section (`sph::density`).

use crate::kernel::{Kernel, KernelKind, KernelVisitor};
use std::f64::consts::PI;

/// The geometry as the engine uses it.
#[derive(Clone, Debug)]
pub enum Geometry {
    Cartesian,
    Axisymmetric(RingKernel),
}

impl Geometry {
    /// The ring kernel of axisymmetric runs.
    pub fn rings(&self) -> Option<&RingKernel> {
        match self {
            Geometry::Cartesian => None,
            Geometry::Axisymmetric(k) => Some(k),
        }
    }
}

/// K and its derivatives for one pair at one support H.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RingSample {
    pub w: f64,
    /// ∂K/∂r_i, ∂K/∂r_j and ∂K/∂z_i (= −∂K/∂z_j).
    pub dri: f64,
    pub drj: f64,
    pub dzi: f64,
    /// ∂K/∂H.
    pub dsupport: f64,
}

/// F(δ, σ²) with δ = d/H and σ = √(r_i r_j)/H, with ∂F/∂δ and ∂F/∂(σ²),
/// on a grid in δ ∈ [0, 1] and ξ = σ/(1 + σ) ∈ [0, 1]. The stored values
/// are scaled to stay finite at ξ = 1 (σ → ∞, where F → W̄(δ)/(2πσ), W̄
/// being the 3D kernel integrated along a line): F and ∂F/∂δ by
/// 2π(1 + σ), ∂F/∂(σ²) by 2π(1 + σ)³, so that unscaling takes powers of
/// 1 − ξ = 1/(1 + σ) and one division per sample.
#[derive(Clone, Debug)]
pub struct RingKernel {
    /// Support in units of h, as for the planar kernel.
    gamma: f64,
    /// Interleaved (F, ∂F/∂δ, ∂F/∂q), δ fastest.
    table: Vec<[f64; 3]>,
}

const NODES_D: usize = 257;
const NODES_X: usize = 257;
/// Gauss–Legendre points per panel and panels over the azimuth.
const POINTS: usize = 8;
const PANELS: usize = 24;

impl RingKernel {
    /// The ring kernel built from the 3D form of `kind`, with the support
    /// of its 2D form (axisymmetric runs are two-dimensional).
    pub fn new(kind: KernelKind) -> Self {
        struct Of;
        impl KernelVisitor for Of {
            type Output = RingKernel;
            fn visit<K: Kernel<1> + Kernel<2> + Kernel<3>>(self) -> RingKernel {
                RingKernel::build(<K as Kernel<2>>::GAMMA, <K as Kernel<3>>::NORM, <K as Kernel<3>>::shape)
            }
        }
        kind.visit(Of)
    }

    fn build(gamma: f64, norm: f64, shape: fn(f64) -> (f64, f64)) -> Self {
        let (xs, ws) = gauss_legendre(POINTS);
        let mut table = Vec::with_capacity(NODES_D * NODES_X);
        for kx in 0..NODES_X {
            let xi = kx as f64 / (NODES_X - 1) as f64;
            for kd in 0..NODES_D {
                let delta = kd as f64 / (NODES_D - 1) as f64;
                let node = if kx == NODES_X - 1 {
                    line_limit(delta, norm, shape, &xs, &ws)
                } else {
                    let sigma = xi / (1.0 - xi);
                    let [f, fd, fq] = azimuthal_average(delta, sigma * sigma, norm, shape, &xs, &ws);
                    let s = 2.0 * PI * (1.0 + sigma);
                    [f * s, fd * s, fq * s * (1.0 + sigma).powi(2)]
                };
                table.push(node);
            }
        }
        RingKernel { gamma, table }
    }

    /// Support H in units of h.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// The scaled (F, ∂F/∂δ, ∂F/∂q) at δ ∈ [0, 1) and ξ ∈ [0, 1), by
    /// bilinear interpolation.
    #[inline(always)]
    fn lookup(&self, delta: f64, xi: f64) -> [f64; 3] {
        let td = delta * (NODES_D - 1) as f64;
        let tx = xi * (NODES_X - 1) as f64;
        let kd = (td as usize).min(NODES_D - 2);
        let kx = (tx as usize).min(NODES_X - 2);
        let (fd, fx) = (td - kd as f64, tx - kx as f64);
        let at = kx * NODES_D + kd;
        let (a, b) = (self.table[at], self.table[at + 1]);
        let (c, d) = (self.table[at + NODES_D], self.table[at + NODES_D + 1]);
        std::array::from_fn(|k| {
            let lo = a[k] + fd * (b[k] - a[k]);
            let hi = c[k] + fd * (d[k] - c[k]);
            lo + fx * (hi - lo)
        })
    }

    /// The limit of 2π r K far from the axis: W̄(d, H) = H⁻² W̄(d/H), the
    /// planar kernel the rings' sums become there.
    pub fn line(&self, d: f64, support: f64) -> f64 {
        let delta = d / support;
        if delta >= 1.0 {
            return 0.0;
        }
        self.lookup(delta, 1.0)[0] / (support * support)
    }

    /// K for one pair at support `support` (1/`inv_support`) with its
    /// derivatives; zero beyond the support.
    #[inline(always)]
    pub fn at(&self, p: &RingPair, support: f64, inv_support: f64) -> RingSample {
        if p.d >= support {
            return RingSample::default();
        }
        let inv = inv_support;
        let delta = p.d * inv;
        let sigma = p.root * inv;
        // t = 1/(1 + σ) = 1 − ξ unscales the table (see `RingKernel`).
        let t = 1.0 / (1.0 + sigma);
        let [g, g_delta, g_q] = self.lookup(delta, sigma * t);
        let c = t * (0.5 / PI);
        let (f, f_delta, f_q) = (g * c, g_delta * c, g_q * c * t * t);
        let inv3 = inv * inv * inv;
        let inv4 = inv3 * inv;
        RingSample {
            w: inv3 * f,
            dri: inv4 * (f_delta * p.er + f_q * p.rj * inv),
            drj: inv4 * (-f_delta * p.er + f_q * p.ri * inv),
            dzi: inv4 * f_delta * p.ez,
            dsupport: -inv4 * (3.0 * f + delta * f_delta + 2.0 * sigma * sigma * f_q),
        }
    }

    /// K for the pair at (r, z) separation (dr, dz) = x_i − x_j, radii
    /// `ri`, `rj` ≥ 0, and support `support`, with its derivatives.
    pub fn sample(&self, dr: f64, dz: f64, ri: f64, rj: f64, support: f64) -> RingSample {
        let pair = RingPair::new(dr, dz, (dr * dr + dz * dz).sqrt(), ri, rj);
        self.at(&pair, support, 1.0 / support)
    }
}

/// What the samples of one pair at either support share.
#[derive(Clone, Copy, Debug)]
pub struct RingPair {
    d: f64,
    /// The unit separation (zero at coincidence, where F is even in δ).
    er: f64,
    ez: f64,
    ri: f64,
    rj: f64,
    /// √(r_i r_j).
    root: f64,
}

impl RingPair {
    /// The pair at separation (dr, dz) = x_i − x_j of length `d`, radii
    /// `ri`, `rj` ≥ 0.
    #[inline(always)]
    pub fn new(dr: f64, dz: f64, d: f64, ri: f64, rj: f64) -> Self {
        let inv_d = if d > 0.0 { 1.0 / d } else { 0.0 };
        RingPair {
            d,
            er: dr * inv_d,
            ez: dz * inv_d,
            ri,
            rj,
            root: (ri * rj).sqrt(),
        }
    }
}

/// (F, ∂F/∂δ, ∂F/∂q) = (C/π) ∫₀^φmax (w, ∂w/∂δ, ∂w/∂q) dφ for the unit
/// shape w(√(δ² + 4q sin²(φ/2))), φmax where the argument reaches 1.
fn azimuthal_average(delta: f64, q: f64, norm: f64, shape: fn(f64) -> (f64, f64), xs: &[f64], ws: &[f64]) -> [f64; 3] {
    let room = 1.0 - delta * delta;
    if room <= 0.0 {
        return [0.0; 3];
    }
    let reach = (room / (4.0 * q)).sqrt();
    let phi_max = if reach >= 1.0 { PI } else { 2.0 * reach.asin() };
    let panel = phi_max / PANELS as f64;
    let mut out = [0.0; 3];
    for p in 0..PANELS {
        for (&x, &wt) in xs.iter().zip(ws) {
            let phi = panel * (p as f64 + 0.5 * (x + 1.0));
            let s2 = (0.5 * phi).sin().powi(2);
            let rho = (delta * delta + 4.0 * q * s2).sqrt();
            let (w, dw) = shape(rho);
            // dw/dρ / ρ stays finite as ρ → 0 (the shapes are flat there).
            let dw_rho = if rho > 1e-12 { dw / rho } else { 0.0 };
            let weight = 0.5 * panel * wt;
            out[0] += weight * w;
            out[1] += weight * dw_rho * delta;
            out[2] += weight * dw_rho * 2.0 * s2;
        }
    }
    out.map(|v| v * norm / PI)
}

/// The scaled table entries at σ → ∞: W̄(δ), W̄'(δ) and −W̄(δ)/2, with
/// W̄(δ) = 2C ∫₀^√(1−δ²) w(√(δ² + s²)) ds.
fn line_limit(delta: f64, norm: f64, shape: fn(f64) -> (f64, f64), xs: &[f64], ws: &[f64]) -> [f64; 3] {
    let room = 1.0 - delta * delta;
    if room <= 0.0 {
        return [0.0; 3];
    }
    let panel = room.sqrt() / PANELS as f64;
    let (mut line, mut slope) = (0.0, 0.0);
    for p in 0..PANELS {
        for (&x, &wt) in xs.iter().zip(ws) {
            let s = panel * (p as f64 + 0.5 * (x + 1.0));
            let rho = (delta * delta + s * s).sqrt();
            let (w, dw) = shape(rho);
            let dw_rho = if rho > 1e-12 { dw / rho } else { 0.0 };
            line += 0.5 * panel * wt * w;
            slope += 0.5 * panel * wt * dw_rho * delta;
        }
    }
    let line = 2.0 * norm * line;
    [line, 2.0 * norm * slope, -0.5 * line]
}

/// Nodes and weights of the n-point Gauss–Legendre rule on [−1, 1].
fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut xs, mut ws) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for k in 0..n {
        // Newton from the Chebyshev-like first guess.
        let mut x = (PI * (k as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for m in 2..=n {
                let p2 = ((2 * m - 1) as f64 * x * p1 - (m - 1) as f64 * p0) / m as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let step = p1 / dp;
            x -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        xs.push(x);
        ws.push(2.0 / ((1.0 - x * x) * dp * dp));
    }
    (xs, ws)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::WendlandC2;

    /// ∫∫ K(x_i; r_j, z_j) 2π r_j dr_j dz_j over the rings around x_i.
    fn volume_integral(k: &RingKernel, ri: f64, support: f64) -> f64 {
        let n = 400;
        let step = 2.0 * support / n as f64;
        let mut sum = 0.0;
        for a in 0..n {
            let rj = ri - support + (a as f64 + 0.5) * step;
            if rj <= 0.0 {
                continue;
            }
            for b in 0..n {
                let dz = -support + (b as f64 + 0.5) * step;
                sum += k.sample(ri - rj, dz, ri, rj, support).w * 2.0 * PI * rj;
            }
        }
        sum * step * step
    }

    #[test]
    fn ring_kernel_integrates_to_one_over_the_rings_at_every_radius() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            let k = RingKernel::new(kind);
            for ri in [0.0, 0.1, 0.5, 1.0, 3.0, 40.0] {
                let v = volume_integral(&k, ri, 1.0);
                assert!((v - 1.0).abs() < 1e-4, "{kind}: r_i {ri}: {v}");
            }
        }
    }

    #[test]
    fn far_from_the_axis_rings_sum_like_a_planar_kernel() {
        let k = RingKernel::new(KernelKind::WendlandC2);
        // ∫ W̄ dA = 1, and 2π r K tends to W̄ as h/r → 0.
        let n = 2000;
        let step = 1.0 / n as f64;
        let area: f64 = (0..n)
            .map(|a| (a as f64 + 0.5) * step)
            .map(|d| 2.0 * PI * d * k.line(d, 1.0))
            .sum::<f64>()
            * step;
        assert!((area - 1.0).abs() < 5e-5, "{area}");
        for d in [0.0, 0.3, 0.7] {
            let r = 500.0;
            let ring = 2.0 * PI * r * k.sample(d, 0.0, r + d, r, 1.0).w;
            assert!(
                (ring / k.line(d, 1.0) - 1.0).abs() < 2e-3,
                "d {d}: {ring} vs {}",
                k.line(d, 1.0)
            );
        }
    }

    #[test]
    fn ring_kernel_is_the_3d_kernel_on_the_axis_and_its_derivatives_match_it() {
        let k = RingKernel::new(KernelKind::WendlandC2);
        let h3 = |r: f64| <WendlandC2 as Kernel<3>>::w(r, 1.0 / <WendlandC2 as Kernel<3>>::GAMMA);
        // A ring of zero radius is a point: K is the 3D kernel of support H.
        for dz in [0.0, 0.2, 0.5, 0.9] {
            let w = k.sample(0.0, dz, 0.0, 0.0, 1.0).w;
            assert!((w - h3(dz)).abs() < 1e-5 * h3(0.0), "dz {dz}: {w} vs {}", h3(dz));
        }
        // Derivatives against central differences of the sampled kernel,
        // over a step of several table cells: within one cell the bilinear
        // interpolant's slope is first-order, but its values are accurate
        // to 1e-5, so its changes over a displacement match the tables'.
        let e = 1e-2;
        for (ri, rj, dz) in [(0.3, 0.5, 0.1), (2.0, 2.3, -0.4), (0.05, 0.6, 0.3), (30.0, 30.2, 0.5)] {
            let s = k.sample(ri - rj, dz, ri, rj, 1.0);
            let f = |ri: f64, rj: f64, dz: f64, hh: f64| k.sample(ri - rj, dz, ri, rj, hh).w;
            let fd = [
                (f(ri + e, rj, dz, 1.0) - f(ri - e, rj, dz, 1.0)) / (2.0 * e),
                (f(ri, rj + e, dz, 1.0) - f(ri, rj - e, dz, 1.0)) / (2.0 * e),
                (f(ri, rj, dz + e, 1.0) - f(ri, rj, dz - e, 1.0)) / (2.0 * e),
                (f(ri, rj, dz, 1.0 + e) - f(ri, rj, dz, 1.0 - e)) / (2.0 * e),
            ];
            let an = [s.dri, s.drj, s.dzi, s.dsupport];
            let scale = an.iter().chain(&fd).fold(0.0f64, |m, v| m.max(v.abs()));
            for (a, b) in an.iter().zip(&fd) {
                assert!((a - b).abs() < 1e-3 * scale, "({ri}, {rj}, {dz}): {an:?} vs {fd:?}");
            }
        }
    }
}
