//! Quintic B-spline M6 with compact support H:
//! `w(x) = (1−x)⁵ − 6(⅔−x)⁵₊ + 15(⅓−x)⁵₊`.
//!
//! Normalisations from `C_D = 1 / (S_D ∫₀¹ x^{D−1} w dx)` with surface
//! `S_D = 2, 2π, 4π`: `C_D = 243/40, 15309/(478π), 2187/(40π)`.
//! Second-moment support ratios (`h = 2σ`, Dehnen & Aly 2012):
//! `γ_K² = 9/2, 12906/2771, 135/28`.

use super::{impl_kernel, KernelKind, QuinticSpline};
use std::f64::consts::PI;

/// `w(x)` and `dw/dx`. The two inner pieces are the expanded polynomials
///   `x < ⅓`:     `22/81 − 20/9 x² + 10x⁴ − 10x⁵`,
///   `⅓ ≤ x < ⅔`: `17/81 + 25/27 x − 70/9 x² + 50/3 x³ − 15x⁴ + 5x⁵`.
#[inline(always)]
fn shape(x: f64) -> (f64, f64) {
    debug_assert!(x >= 0.0, "kernel shape needs x >= 0, got {x}");
    if x < 1.0 / 3.0 {
        let x2 = x * x;
        (
            22.0 / 81.0 + x2 * (-20.0 / 9.0 + x2 * (10.0 - 10.0 * x)),
            x * (-40.0 / 9.0 + x2 * (40.0 - 50.0 * x)),
        )
    } else if x < 2.0 / 3.0 {
        (
            17.0 / 81.0 + x * (25.0 / 27.0 + x * (-70.0 / 9.0 + x * (50.0 / 3.0 + x * (-15.0 + 5.0 * x)))),
            25.0 / 27.0 + x * (-140.0 / 9.0 + x * (50.0 + x * (-60.0 + 25.0 * x))),
        )
    } else if x < 1.0 {
        let t = 1.0 - x;
        let t2 = t * t;
        let t4 = t2 * t2;
        (t4 * t, -5.0 * t4)
    } else {
        (0.0, 0.0)
    }
}

const K: KernelKind = KernelKind::QuinticSpline;
impl_kernel!(
    QuinticSpline,
    K,
    1,
    gamma = 2.1213203435596424,
    norm = 243.0 / 40.0,
    shape = shape
);
impl_kernel!(
    QuinticSpline,
    K,
    2,
    gamma = 2.158129829143054,
    norm = 15309.0 / (478.0 * PI),
    shape = shape
);
impl_kernel!(
    QuinticSpline,
    K,
    3,
    gamma = 2.1957751641341994,
    norm = 2187.0 / (40.0 * PI),
    shape = shape
);
