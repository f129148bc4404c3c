//! Wendland (1995) functions with compact support H, as tabulated by
//! Dehnen & Aly (2012, Table 1). The 2D/3D forms `ψ_{3,k}` differ from the
//! 1D forms `ψ_{2,k}` (positive definiteness depends on dimension):
//!
//! | kernel | 2D / 3D                      | 1D                             |
//! |--------|------------------------------|--------------------------------|
//! | C2     | (1−x)⁴(1+4x)                 | (1−x)³(1+3x)                   |
//! | C4     | (1−x)⁶(1+6x+35x²/3)          | (1−x)⁵(1+5x+8x²)               |
//! | C6     | (1−x)⁸(1+8x+25x²+32x³)       | (1−x)⁷(1+7x+19x²+21x³)         |
//!
//! Support ratios `γ_K² = D ∫x^{D−1}w / (4 ∫x^{D+1}w)` (`h = 2σ`):
//! C2 `21/8, 18/5, 15/4`; C4 `15/4, 33/7, 39/8`; C6 `39/8, 35/6, 6` (1D/2D/3D).

use super::{impl_kernel, KernelKind, WendlandC2, WendlandC4, WendlandC6};
use std::f64::consts::PI;

/// `(1 − x)` for `x < 1`, or `None` outside the support.
#[inline(always)]
fn one_minus(x: f64) -> Option<f64> {
    debug_assert!(x >= 0.0, "kernel shape needs x >= 0, got {x}");
    (x < 1.0).then_some(1.0 - x)
}

/// C2, 2D/3D: `w = t⁴(1+4x)`, `dw/dx = −20x t³` with `t = 1−x`.
#[inline(always)]
fn c2(x: f64) -> (f64, f64) {
    let Some(t) = one_minus(x) else {
        return (0.0, 0.0);
    };
    let t3 = t * t * t;
    (t3 * t * (1.0 + 4.0 * x), -20.0 * x * t3)
}

/// C2, 1D: `w = t³(1+3x)`, `dw/dx = −12x t²`.
#[inline(always)]
fn c2_1d(x: f64) -> (f64, f64) {
    let Some(t) = one_minus(x) else {
        return (0.0, 0.0);
    };
    let t2 = t * t;
    (t2 * t * (1.0 + 3.0 * x), -12.0 * x * t2)
}

/// C4, 2D/3D: `w = t⁶(1+6x+35x²/3)`, `dw/dx = −(56/3) x t⁵(1+5x)`.
#[inline(always)]
fn c4(x: f64) -> (f64, f64) {
    let Some(t) = one_minus(x) else {
        return (0.0, 0.0);
    };
    let t2 = t * t;
    let t5 = t2 * t2 * t;
    (
        t5 * t * (1.0 + x * (6.0 + 35.0 / 3.0 * x)),
        -56.0 / 3.0 * x * t5 * (1.0 + 5.0 * x),
    )
}

/// C4, 1D: `w = t⁵(1+5x+8x²)`, `dw/dx = −14x t⁴(1+4x)`.
#[inline(always)]
fn c4_1d(x: f64) -> (f64, f64) {
    let Some(t) = one_minus(x) else {
        return (0.0, 0.0);
    };
    let t2 = t * t;
    let t4 = t2 * t2;
    (t4 * t * (1.0 + x * (5.0 + 8.0 * x)), -14.0 * x * t4 * (1.0 + 4.0 * x))
}

/// C6, 2D/3D: `w = t⁸(1+8x+25x²+32x³)`, `dw/dx = −22x t⁷(1+7x+16x²)`.
#[inline(always)]
fn c6(x: f64) -> (f64, f64) {
    let Some(t) = one_minus(x) else {
        return (0.0, 0.0);
    };
    let t2 = t * t;
    let t4 = t2 * t2;
    let t7 = t4 * t2 * t;
    (
        t7 * t * (1.0 + x * (8.0 + x * (25.0 + 32.0 * x))),
        -22.0 * x * t7 * (1.0 + x * (7.0 + 16.0 * x)),
    )
}

/// C6, 1D: `w = t⁷(1+7x+19x²+21x³)`, `dw/dx = −6x t⁶(3+18x+35x²)`.
#[inline(always)]
fn c6_1d(x: f64) -> (f64, f64) {
    let Some(t) = one_minus(x) else {
        return (0.0, 0.0);
    };
    let t2 = t * t;
    let t6 = t2 * t2 * t2;
    (
        t6 * t * (1.0 + x * (7.0 + x * (19.0 + 21.0 * x))),
        -6.0 * x * t6 * (3.0 + x * (18.0 + 35.0 * x)),
    )
}

const K2: KernelKind = KernelKind::WendlandC2;
impl_kernel!(
    WendlandC2,
    K2,
    1,
    gamma = 1.620185174601965,
    norm = 5.0 / 4.0,
    shape = c2_1d
);
impl_kernel!(
    WendlandC2,
    K2,
    2,
    gamma = 1.8973665961010275,
    norm = 7.0 / PI,
    shape = c2
);
impl_kernel!(
    WendlandC2,
    K2,
    3,
    gamma = 1.9364916731037085,
    norm = 21.0 / (2.0 * PI),
    shape = c2
);

const K4: KernelKind = KernelKind::WendlandC4;
impl_kernel!(
    WendlandC4,
    K4,
    1,
    gamma = 1.9364916731037085,
    norm = 3.0 / 2.0,
    shape = c4_1d
);
impl_kernel!(
    WendlandC4,
    K4,
    2,
    gamma = 2.1712405933672376,
    norm = 9.0 / PI,
    shape = c4
);
impl_kernel!(
    WendlandC4,
    K4,
    3,
    gamma = 2.207940216581962,
    norm = 495.0 / (32.0 * PI),
    shape = c4
);

const K6: KernelKind = KernelKind::WendlandC6;
impl_kernel!(
    WendlandC6,
    K6,
    1,
    gamma = 2.207940216581962,
    norm = 55.0 / 32.0,
    shape = c6_1d
);
impl_kernel!(
    WendlandC6,
    K6,
    2,
    gamma = 2.41522945769824,
    norm = 78.0 / (7.0 * PI),
    shape = c6
);
impl_kernel!(
    WendlandC6,
    K6,
    3,
    gamma = 2.449489742783178,
    norm = 1365.0 / (64.0 * PI),
    shape = c6
);
