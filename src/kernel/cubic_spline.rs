//! Cubic B-spline M4 with compact support H:
//! `w(x) = (1−x)³ − 4(½−x)³₊`, `C_D = 8/3, 80/(7π), 16/π`.
//!
//! This equals the classic `σ/h'^D [1 − 1.5q² + 0.75q³; ¼(2−q)³]` form with
//! `h' = H/2`, `q = r/h'`. `γ_K² = 3, 98/31, 10/3` (Dehnen & Aly 2012, Table 1).

use super::{impl_kernel, CubicSpline, KernelKind};
use std::f64::consts::PI;

/// `w(x)` and `dw/dx`; for `x < ½` the shape expands to `½ − 3x² + 3x³`.
#[inline(always)]
fn shape(x: f64) -> (f64, f64) {
    debug_assert!(x >= 0.0, "kernel shape needs x >= 0, got {x}");
    if x < 0.5 {
        (0.5 + x * x * (3.0 * x - 3.0), x * (9.0 * x - 6.0))
    } else if x < 1.0 {
        let t = 1.0 - x;
        let t2 = t * t;
        (t2 * t, -3.0 * t2)
    } else {
        (0.0, 0.0)
    }
}

const K: KernelKind = KernelKind::CubicSpline;
impl_kernel!(
    CubicSpline,
    K,
    1,
    gamma = 1.7320508075688772,
    norm = 8.0 / 3.0,
    shape = shape
);
impl_kernel!(
    CubicSpline,
    K,
    2,
    gamma = 1.778001778002667,
    norm = 80.0 / (7.0 * PI),
    shape = shape
);
impl_kernel!(
    CubicSpline,
    K,
    3,
    gamma = 1.8257418583505538,
    norm = 16.0 / PI,
    shape = shape
);
