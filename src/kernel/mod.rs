//! SPH smoothing kernels.
//!
//! Every kernel is written as
//!
//! ```text
//! W(r, h) = C_D / H^D · w(r / H),    H = γ_K h,
//! ```
//!
//! where `w(x)` is a dimensionless shape with compact support `0 ≤ x < 1`,
//! `C_D` its normalisation in `D` dimensions and `H` the compact support
//! radius. Following Dehnen & Aly (2012, MNRAS 425, 1068, §2) the
//! smoothing length is twice the kernel's standard deviation,
//!
//! ```text
//! h = 2σ,    σ² = (1/D) ∫ r² W(r) d^D r,
//! ```
//!
//! so that `γ_K = H/h = sqrt(D ∫ x^{D-1} w dx / (4 ∫ x^{D+1} w dx))`. This is
//! the convention behind SWIFT's `kernel_gamma` and makes `h` comparable
//! between kernels of different shape.
//!
//! Kernels are zero-sized types implementing [`Kernel<D>`] for `D = 1, 2, 3`,
//! so hot loops are monomorphised over both the kernel and the dimension.
//! [`KernelKind`] is the run-time (configuration) counterpart.

mod cubic_spline;
mod quintic_spline;
mod wendland;

use std::f64::consts::PI;

/// `x^D` for a compile-time `D` (folds to plain multiplications).
#[inline(always)]
fn pow_d<const D: usize>(x: f64) -> f64 {
    match D {
        1 => x,
        2 => x * x,
        3 => x * x * x,
        _ => x.powi(D as i32),
    }
}

/// A smoothing kernel in `D` dimensions.
///
/// Implementors provide the shape `w(x)`, `GAMMA = H/h` and `NORM = C_D`; the
/// dimensional kernel and its derivatives are provided generically.
/// All functions assume `r ≥ 0` and `h > 0`.
pub trait Kernel<const D: usize>: Copy + Send + Sync + Default + 'static {
    /// Run-time identifier of this kernel.
    const KIND: KernelKind;
    /// Ratio `H / h` of compact support radius to smoothing length in `D` dimensions.
    const GAMMA: f64;
    /// Normalisation `C_D` of the shape in `D` dimensions.
    const NORM: f64;

    /// Shape `w(x)` and `dw/dx` for `x = r/H ≥ 0`; both are zero for `x ≥ 1`.
    fn shape(x: f64) -> (f64, f64);

    /// Compact support radius `H = γ_K h`.
    #[inline(always)]
    fn support(h: f64) -> f64 {
        Self::GAMMA * h
    }

    // `x = r / H` is a true division rather than `r * (1/H)`, so that
    // `r ≥ H` always gives `x ≥ 1` and hence exactly zero.

    /// Kernel value `W(r, h)`.
    #[inline]
    fn w(r: f64, h: f64) -> f64 {
        let big_h = Self::support(h);
        Self::NORM * pow_d::<D>(1.0 / big_h) * Self::shape(r / big_h).0
    }

    /// Radial derivative `∂W/∂r`.
    #[inline]
    fn dw_dr(r: f64, h: f64) -> f64 {
        let big_h = Self::support(h);
        let inv_h = 1.0 / big_h;
        Self::NORM * pow_d::<D>(inv_h) * inv_h * Self::shape(r / big_h).1
    }

    /// `(W, ∂W/∂r)` evaluated together.
    #[inline]
    fn w_dw(r: f64, h: f64) -> (f64, f64) {
        let big_h = Self::support(h);
        let inv_h = 1.0 / big_h;
        let c = Self::NORM * pow_d::<D>(inv_h);
        let (w, dw) = Self::shape(r / big_h);
        (c * w, c * inv_h * dw)
    }

    /// Per-particle factors for the hot loops, computed once per h: pair
    /// loops then need no division or power.
    #[inline]
    fn factors(h: f64) -> Factors {
        let big_h = Self::support(h);
        let inv = 1.0 / big_h;
        let w_norm = Self::NORM * pow_d::<D>(inv);
        Factors {
            support: big_h,
            inv_support: inv,
            w_norm,
            dw_norm: w_norm * inv,
        }
    }

    /// `∂W/∂r` from precomputed factors; zero at and beyond the support.
    #[inline(always)]
    fn dw_dr_with(r: f64, f: &Factors) -> f64 {
        if r >= f.support {
            return 0.0;
        }
        f.dw_norm * Self::shape(r * f.inv_support).1
    }

    /// `(W, ∂W/∂r)` from precomputed factors; zero at and beyond the support.
    #[inline(always)]
    fn w_dw_with(r: f64, f: &Factors) -> (f64, f64) {
        if r >= f.support {
            return (0.0, 0.0);
        }
        let (w, dw) = Self::shape(r * f.inv_support);
        (f.w_norm * w, f.dw_norm * dw)
    }

    /// Derivative with respect to the smoothing length,
    /// `∂W/∂h = −(D W + r ∂W/∂r) / h` (from `W = h^{-D} f(r/h)`).
    #[inline]
    fn dw_dh(r: f64, h: f64) -> f64 {
        let (w, dw) = Self::w_dw(r, h);
        -(D as f64 * w + r * dw) / h
    }
}

/// Cubic B-spline M4 (Schoenberg 1946; Monaghan & Lattanzio 1985).
/// Kernel factors of one smoothing length: H, 1/H, C/H^D and C/H^(D+1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Factors {
    pub support: f64,
    pub inv_support: f64,
    pub w_norm: f64,
    pub dw_norm: f64,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct CubicSpline;

/// Quintic B-spline M6 (Schoenberg 1946; Morris 1996).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct QuinticSpline;

/// Wendland C2 function (Wendland 1995; Dehnen & Aly 2012).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct WendlandC2;

/// Wendland C4 function (Wendland 1995; Dehnen & Aly 2012).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct WendlandC4;

/// Wendland C6 function (Wendland 1995; Dehnen & Aly 2012).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct WendlandC6;

/// Implements `Kernel<D>` for a kernel type from a shape function.
macro_rules! impl_kernel {
    ($ty:ty, $kind:expr, $d:literal, gamma = $gamma:expr, norm = $norm:expr, shape = $shape:path) => {
        impl $crate::kernel::Kernel<$d> for $ty {
            const KIND: $crate::kernel::KernelKind = $kind;
            const GAMMA: f64 = $gamma;
            const NORM: f64 = $norm;
            #[inline(always)]
            fn shape(x: f64) -> (f64, f64) {
                $shape(x)
            }
        }
    };
}
use impl_kernel;

/// Code generic over the kernel, run with the kernel a run-time
/// [`KernelKind`] names (`KernelKind::visit`).
pub trait KernelVisitor {
    type Output;
    fn visit<K: Kernel<1> + Kernel<2> + Kernel<3>>(self) -> Self::Output;
}

/// `KernelKind`, its names, default η and dispatch, from one list: a line
/// per kernel, with its type, configuration name and default η = h/Δx.
macro_rules! kernel_kinds {
    ($($kind:ident $name:literal eta $eta:literal),+ $(,)?) => {
        /// Run-time selection of a kernel (e.g. from a configuration file).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum KernelKind {
            $($kind,)+
        }

        impl KernelKind {
            /// All kernels, in declaration order.
            pub const ALL: [KernelKind; [$($name),+].len()] = [$(KernelKind::$kind),+];

            /// Configuration name (identical to the serde name).
            pub fn name(self) -> &'static str {
                match self {
                    $(KernelKind::$kind => $name,)+
                }
            }

            /// Default η = h/Δx, giving neighbour numbers in the range the
            /// kernel is stable in (Dehnen & Aly 2012).
            pub fn default_eta(self) -> f64 {
                match self {
                    $(KernelKind::$kind => $eta,)+
                }
            }

            /// Runs `v` with this kernel's type.
            pub fn visit<V: KernelVisitor>(self, v: V) -> V::Output {
                match self {
                    $(KernelKind::$kind => v.visit::<$kind>(),)+
                }
            }
        }
    };
}

// Default η: about 48, 73, 100, 185 and 360 neighbours in 3D.
kernel_kinds! {
    CubicSpline "cubic_spline" eta 1.2348,
    QuinticSpline "quintic_spline" eta 1.2,
    WendlandC2 "wendland_c2" eta 1.5,
    WendlandC4 "wendland_c4" eta 1.6,
    WendlandC6 "wendland_c6" eta 1.8,
}

/// `(GAMMA, NORM)` of a kernel in `dim` dimensions.
struct Constants(usize);

impl KernelVisitor for Constants {
    type Output = (f64, f64);
    fn visit<K: Kernel<1> + Kernel<2> + Kernel<3>>(self) -> (f64, f64) {
        match self.0 {
            1 => (<K as Kernel<1>>::GAMMA, <K as Kernel<1>>::NORM),
            2 => (<K as Kernel<2>>::GAMMA, <K as Kernel<2>>::NORM),
            3 => (<K as Kernel<3>>::GAMMA, <K as Kernel<3>>::NORM),
            dim => panic!("kernel dimension must be 1, 2 or 3, got {dim}"),
        }
    }
}

/// Volume of the unit ball in `dim` dimensions: 2, π, 4π/3.
fn unit_ball_volume(dim: usize) -> f64 {
    match dim {
        1 => 2.0,
        2 => PI,
        3 => 4.0 * PI / 3.0,
        _ => panic!("kernel dimension must be 1, 2 or 3, got {dim}"),
    }
}

impl KernelKind {
    /// Inverse of [`KernelKind::name`].
    pub fn from_name(s: &str) -> Option<KernelKind> {
        Self::ALL.into_iter().find(|k| k.name() == s)
    }

    /// `H / h` in `dim` dimensions (the kernel's `GAMMA`).
    ///
    /// # Panics
    /// If `dim` is not 1, 2 or 3.
    pub fn gamma(self, dim: usize) -> f64 {
        self.visit(Constants(dim)).0
    }

    /// Normalisation `C_D` in `dim` dimensions (the kernel's `NORM`).
    ///
    /// # Panics
    /// If `dim` is not 1, 2 or 3.
    pub fn norm(self, dim: usize) -> f64 {
        self.visit(Constants(dim)).1
    }

    /// Expected number of neighbours inside the support for `h = η Δx` on a
    /// lattice of spacing `Δx`: `N = V_D (γ_K η)^D`, `V_D = 2, π, 4π/3`.
    ///
    /// # Panics
    /// If `dim` is not 1, 2 or 3.
    pub fn neighbours_for_eta(self, eta: f64, dim: usize) -> f64 {
        unit_ball_volume(dim) * (self.gamma(dim) * eta).powi(dim as i32)
    }

    /// Inverse of [`KernelKind::neighbours_for_eta`]: `η = (N / V_D)^{1/D} / γ_K`.
    ///
    /// # Panics
    /// If `dim` is not 1, 2 or 3.
    pub fn eta_for_neighbours(self, n: f64, dim: usize) -> f64 {
        (n / unit_ball_volume(dim)).powf(1.0 / dim as f64) / self.gamma(dim)
    }
}

impl std::fmt::Display for KernelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests;
