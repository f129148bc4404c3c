use super::*;
use std::f64::consts::PI;

/// `(kind, dim, f::<Kernel, dim>)` for every kernel in 1, 2 and 3 dimensions.
macro_rules! instances {
    ($f:ident) => {
        [
            (KernelKind::CubicSpline, 1, $f::<CubicSpline, 1>),
            (KernelKind::CubicSpline, 2, $f::<CubicSpline, 2>),
            (KernelKind::CubicSpline, 3, $f::<CubicSpline, 3>),
            (KernelKind::QuinticSpline, 1, $f::<QuinticSpline, 1>),
            (KernelKind::QuinticSpline, 2, $f::<QuinticSpline, 2>),
            (KernelKind::QuinticSpline, 3, $f::<QuinticSpline, 3>),
            (KernelKind::WendlandC2, 1, $f::<WendlandC2, 1>),
            (KernelKind::WendlandC2, 2, $f::<WendlandC2, 2>),
            (KernelKind::WendlandC2, 3, $f::<WendlandC2, 3>),
            (KernelKind::WendlandC4, 1, $f::<WendlandC4, 1>),
            (KernelKind::WendlandC4, 2, $f::<WendlandC4, 2>),
            (KernelKind::WendlandC4, 3, $f::<WendlandC4, 3>),
            (KernelKind::WendlandC6, 1, $f::<WendlandC6, 1>),
            (KernelKind::WendlandC6, 2, $f::<WendlandC6, 2>),
            (KernelKind::WendlandC6, 3, $f::<WendlandC6, 3>),
        ]
    };
}

/// One monomorphised function per kernel and dimension, labelled `(kind, dim)`.
type Instances<R> = [(KernelKind, usize, fn() -> R); 15];

/// Runs a generic check for every kernel and dimension.
macro_rules! check_all {
    ($f:ident) => {{
        let checks: Instances<()> = instances!($f);
        for (_, _, check) in checks {
            check();
        }
    }};
}

/// Break points of the piecewise shapes (the Wendlands have none).
const BREAKS: [f64; 3] = [1.0 / 3.0, 0.5, 2.0 / 3.0];

/// Sample points `x = r/H`, several inside each piece.
const XS: [f64; 14] = [
    0.05, 0.15, 0.25, 0.3, 0.4, 0.45, 0.55, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9, 0.97,
];

/// Composite Simpson rule on `[0, upper]`, split into sixths so that every
/// break point (⅓, ½, ⅔ of the support) is a node and each sub-interval
/// integrates a single polynomial piece.
fn integrate(f: impl Fn(f64) -> f64, upper: f64) -> f64 {
    const N: usize = 200; // even number of intervals per sixth
    let mut total = 0.0;
    for k in 0..6 {
        let a = upper * k as f64 / 6.0;
        let dx = upper / 6.0 / N as f64;
        let mut s = f(a) + f(a + N as f64 * dx);
        for i in 1..N {
            s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(a + i as f64 * dx);
        }
        total += s * dx / 3.0;
    }
    total
}

/// Surface of the unit sphere: 2, 2π, 4π.
fn surface(d: usize) -> f64 {
    match d {
        1 => 2.0,
        2 => 2.0 * PI,
        3 => 4.0 * PI,
        _ => unreachable!(),
    }
}

fn assert_rel(actual: f64, expected: f64, tol: f64, what: &str) {
    let err = (actual - expected).abs() / expected.abs().max(1e-300);
    assert!(
        err <= tol,
        "{what}: got {actual:e}, expected {expected:e} (rel. error {err:e} > {tol:e})"
    );
}

fn check_normalisation<K: Kernel<D>, const D: usize>() {
    let h = 0.7;
    let m0 = integrate(|r| surface(D) * r.powi(D as i32 - 1) * K::w(r, h), K::support(h));
    let what = format!("∫W d^Dr for {:?} in {D}D", K::KIND);
    assert!((m0 - 1.0).abs() < 1e-6, "{what}: {m0}");
}

#[test]
fn kernels_integrate_to_one() {
    check_all!(check_normalisation);
}

fn check_dw_dr<K: Kernel<D>, const D: usize>() {
    let h = 1.3;
    let big_h = K::support(h);
    let dr = 1e-5 * big_h;
    for x in XS {
        let r = x * big_h;
        let fd = (K::w(r + dr, h) - K::w(r - dr, h)) / (2.0 * dr);
        let what = format!("∂W/∂r of {:?} in {D}D at x = {x}", K::KIND);
        assert_rel(K::dw_dr(r, h), fd, 1e-6, &what);
    }
}

#[test]
fn dw_dr_matches_finite_difference() {
    check_all!(check_dw_dr);
}

fn check_dw_dh<K: Kernel<D>, const D: usize>() {
    let h = 0.9;
    let dh = 1e-5 * h;
    for x in XS {
        let r = x * K::support(h);
        let fd = (K::w(r, h + dh) - K::w(r, h - dh)) / (2.0 * dh);
        let what = format!("∂W/∂h of {:?} in {D}D at x = {x}", K::KIND);
        assert_rel(K::dw_dh(r, h), fd, 1e-6, &what);
    }
    // At the origin ∂W/∂h = −D W/h exactly.
    assert_rel(K::dw_dh(0.0, h), -(D as f64) * K::w(0.0, h) / h, 1e-14, "∂W/∂h(0)");
}

#[test]
fn dw_dh_matches_finite_difference() {
    check_all!(check_dw_dh);
}

fn check_w_dw_consistent<K: Kernel<D>, const D: usize>() {
    let h = 2.1;
    for x in XS {
        let r = x * K::support(h);
        let (w, dw) = K::w_dw(r, h);
        assert_rel(w, K::w(r, h), 1e-15, "w_dw().0");
        assert_rel(dw, K::dw_dr(r, h), 1e-15, "w_dw().1");
    }
}

#[test]
fn w_dw_agrees_with_w_and_dw_dr() {
    check_all!(check_w_dw_consistent);
}

/// `γ_K = H/h` with `h = 2σ`, `σ² = (1/D) ∫ r² W d^Dr` (Dehnen & Aly 2012),
/// by quadrature of the normalised kernel for unit `h`.
fn computed_gamma<K: Kernel<D>, const D: usize>() -> f64 {
    let h = 1.0;
    let big_h = K::support(h);
    let m0 = integrate(|r| surface(D) * r.powi(D as i32 - 1) * K::w(r, h), big_h);
    let m2 = integrate(|r| surface(D) * r.powi(D as i32 + 1) * K::w(r, h), big_h);
    let sigma = (m2 / m0 / D as f64).sqrt();
    big_h / (2.0 * sigma)
}

#[test]
fn gamma_from_second_moment_reproduces_table() {
    // H/h to 3 decimals, 1D / 2D / 3D. The 2D/3D Wendland and cubic values are
    // SWIFT's kernel_gamma (Dehnen & Aly 2012, Table 1); the 1D Wendland and
    // quintic values follow from the same definition.
    let table = [
        (KernelKind::CubicSpline, [1.732, 1.778, 1.826]),
        (KernelKind::QuinticSpline, [2.121, 2.158, 2.196]),
        (KernelKind::WendlandC2, [1.620, 1.897, 1.936]),
        (KernelKind::WendlandC4, [1.936, 2.171, 2.208]),
        (KernelKind::WendlandC6, [2.208, 2.415, 2.449]),
    ];
    let computed: Instances<f64> = instances!(computed_gamma);
    for (kind, dim, gamma) in computed {
        let g = gamma();
        let tabulated = table.iter().find(|(k, _)| *k == kind).unwrap().1[dim - 1];
        assert!(
            (g - tabulated).abs() < 5e-4,
            "{kind} {dim}D: computed γ = {g}, table {tabulated}"
        );
        assert!(
            (g - kind.gamma(dim)).abs() < 1e-4,
            "{kind} {dim}D: computed γ = {g}, GAMMA = {}",
            kind.gamma(dim)
        );
    }
}

fn check_runtime_lookup<K: Kernel<D>, const D: usize>() {
    assert_eq!(K::KIND.gamma(D), K::GAMMA);
    assert_eq!(K::KIND.norm(D), K::NORM);
}

fn kind_of<K: Kernel<D>, const D: usize>() -> KernelKind {
    K::KIND
}

#[test]
fn runtime_lookup_matches_trait_constants() {
    check_all!(check_runtime_lookup);
    let kinds: Instances<KernelKind> = instances!(kind_of);
    for (kind, dim, k) in kinds {
        assert_eq!(k(), kind, "KIND of the {kind} implementation in {dim}D");
    }
}

fn check_continuity_and_support<K: Kernel<D>, const D: usize>() {
    let name = format!("{:?} in {D}D", K::KIND);
    for b in BREAKS {
        let eps = 1e-10;
        let (wl, dl) = K::shape(b - eps);
        let (wr, dr) = K::shape(b + eps);
        let (wb, db) = K::shape(b);
        assert!((wl - wr).abs() < 1e-8, "{name}: w jumps at x = {b}");
        assert!((dl - dr).abs() < 1e-8, "{name}: dw/dx jumps at x = {b}");
        assert!((wl - wb).abs() < 1e-8 && (dl - db).abs() < 1e-8, "{name}: x = {b}");
    }
    // Smooth approach to zero at the edge of the support.
    let (w_edge, dw_edge) = K::shape(1.0 - 1e-9);
    assert!(w_edge.abs() < 1e-20 && dw_edge.abs() < 1e-12, "{name}: edge");
    assert_eq!(K::shape(1.0), (0.0, 0.0), "{name}: shape(1)");
    let h = 0.8;
    for r in [K::support(h), 1.000001 * K::support(h), 1.5 * K::support(h), 10.0] {
        assert_eq!(K::w(r, h), 0.0, "{name}: W({r})");
        assert_eq!(K::dw_dr(r, h), 0.0, "{name}: ∂W/∂r({r})");
        assert_eq!(K::dw_dh(r, h), 0.0, "{name}: ∂W/∂h({r})");
    }
}

#[test]
fn continuous_at_breaks_and_zero_beyond_support() {
    check_all!(check_continuity_and_support);
}

fn check_monotonic<K: Kernel<D>, const D: usize>() {
    let name = format!("{:?} in {D}D", K::KIND);
    let (w0, dw0) = K::shape(0.0);
    assert!(w0 > 0.0 && K::w(0.0, 1.0) > 0.0, "{name}: W(0) = {w0}");
    assert_eq!(dw0, 0.0, "{name}: dw/dx(0)");
    let n = 2000;
    let mut prev = w0;
    for i in 1..n {
        let x = i as f64 / n as f64;
        let (w, dw) = K::shape(x);
        assert!(w < prev, "{name}: not decreasing at x = {x}");
        assert!(w > 0.0 && dw < 0.0, "{name}: x = {x}: w = {w}, dw = {dw}");
        prev = w;
    }
}

#[test]
fn positive_at_origin_and_monotonically_decreasing() {
    check_all!(check_monotonic);
}

/// Classic M4 with support 2h': σ/h'^D [1 − 1.5q² + 0.75q³ (q<1); ¼(2−q)³ (q<2)].
fn classic_m4(r: f64, h_classic: f64, dim: usize) -> f64 {
    let sigma = [2.0 / 3.0, 10.0 / (7.0 * PI), 1.0 / PI][dim - 1];
    let q = r / h_classic;
    let f = if q < 1.0 {
        1.0 - 1.5 * q * q + 0.75 * q * q * q
    } else if q < 2.0 {
        0.25 * (2.0 - q).powi(3)
    } else {
        0.0
    };
    sigma / h_classic.powi(dim as i32) * f
}

fn check_classic_m4<K: Kernel<D>, const D: usize>() {
    let h = 1.1;
    let h_classic = 0.5 * K::support(h);
    for x in XS {
        let r = x * K::support(h);
        assert_rel(K::w(r, h), classic_m4(r, h_classic, D), 1e-12, "classic M4");
    }
}

#[test]
fn cubic_spline_matches_classic_m4_form() {
    check_classic_m4::<CubicSpline, 1>();
    check_classic_m4::<CubicSpline, 2>();
    check_classic_m4::<CubicSpline, 3>();
}

#[test]
fn neighbour_number_cubic_3d_and_inverse() {
    let n = KernelKind::CubicSpline.neighbours_for_eta(1.2348, 3);
    assert!((n / 48.0 - 1.0).abs() < 0.01, "N = {n}");
    let n2d = KernelKind::WendlandC2.neighbours_for_eta(1.5, 2);
    assert_rel(n2d, PI * (1.8973665961010275 * 1.5_f64).powi(2), 1e-14, "2D N");
    for kind in KernelKind::ALL {
        for dim in 1..=3 {
            for eta in [0.8, 1.2348, 1.7, 2.5] {
                let n = kind.neighbours_for_eta(eta, dim);
                let back = kind.eta_for_neighbours(n, dim);
                assert_rel(back, eta, 1e-12, &format!("{kind} {dim}D η round trip"));
            }
        }
    }
    let eta48 = KernelKind::CubicSpline.eta_for_neighbours(48.0, 3);
    assert!((eta48 - 1.2348).abs() < 1e-3, "η(48) = {eta48}");
}

#[test]
fn kind_names_round_trip() {
    let names = [
        "cubic_spline",
        "quintic_spline",
        "wendland_c2",
        "wendland_c4",
        "wendland_c6",
    ];
    for (kind, name) in KernelKind::ALL.into_iter().zip(names) {
        assert_eq!(kind.name(), name);
        assert_eq!(KernelKind::from_name(kind.name()), Some(kind));
        assert_eq!(kind.to_string(), name);
        // serde uses the same names
        assert_eq!(ron::to_string(&kind).unwrap(), name);
        assert_eq!(ron::from_str::<KernelKind>(name).unwrap(), kind);
    }
    assert_eq!(KernelKind::from_name("gaussian"), None);
    assert_eq!(KernelKind::from_name("CubicSpline"), None);
}
