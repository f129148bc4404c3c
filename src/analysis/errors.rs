//! Error metrics between particle data and reference solutions (docs/references.md §7:
//! `L1 = (1/N) Σ_i |q_i − q_exact(x_i)|` over particles, or over bins in 2D/3D).

/// Mean of `|q_i − exact(x_i)|` over the particles with `window.0 <= x_i <= window.1`.
/// NaN when no particle lies in the window.
pub fn l1_error(x: &[f64], q: &[f64], exact: impl Fn(f64) -> f64, window: (f64, f64)) -> f64 {
    assert_eq!(x.len(), q.len(), "x and q differ in length");
    let (mut sum, mut n) = (0.0, 0usize);
    for (&xi, &qi) in x.iter().zip(q) {
        if xi >= window.0 && xi <= window.1 {
            sum += (qi - exact(xi)).abs();
            n += 1;
        }
    }
    if n == 0 {
        f64::NAN
    } else {
        sum / n as f64
    }
}

/// Binned L1 error for 2D/3D runs compared along one axis (e.g. a Sod tube along x).
///
/// The particles with `coord` inside `window` are sorted into `n_bins` equal-width bins.
/// In each non-empty bin `b` the bin mean `⟨q⟩_b` is compared with the mean of the exact
/// solution over the same particles, `⟨exact(coord)⟩_b` (so that an uneven spread of
/// particles inside a bin does not bias the comparison). Returns the mean over
/// non-empty bins of `|⟨q⟩_b − ⟨exact⟩_b|`, or NaN when every bin is empty.
pub fn binned_l1(coord: &[f64], q: &[f64], exact: impl Fn(f64) -> f64, window: (f64, f64), n_bins: usize) -> f64 {
    assert_eq!(coord.len(), q.len(), "coord and q differ in length");
    assert!(
        n_bins > 0 && window.1 > window.0,
        "need n_bins > 0 and a non-empty window"
    );
    let width = (window.1 - window.0) / n_bins as f64;
    let mut sum_q = vec![0.0; n_bins];
    let mut sum_e = vec![0.0; n_bins];
    let mut count = vec![0usize; n_bins];
    for (&c, &qi) in coord.iter().zip(q) {
        if c < window.0 || c > window.1 {
            continue;
        }
        let b = (((c - window.0) / width) as usize).min(n_bins - 1);
        sum_q[b] += qi;
        sum_e[b] += exact(c);
        count[b] += 1;
    }
    let (mut total, mut filled) = (0.0, 0usize);
    for b in 0..n_bins {
        if count[b] > 0 {
            let n = count[b] as f64;
            total += (sum_q[b] / n - sum_e[b] / n).abs();
            filled += 1;
        }
    }
    if filled == 0 {
        f64::NAN
    } else {
        total / filled as f64
    }
}

/// Relative scatter `σ/μ`: population standard deviation over mean. NaN for an empty
/// slice; ±∞ or NaN when the mean is zero.
pub fn relative_scatter(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    var.sqrt() / mean
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn l1_of_a_constant_offset_inside_the_window() {
        let x: Vec<f64> = (0..101).map(|i| -1.0 + 0.02 * f64::from(i)).collect();
        // q = x² + 0.1 inside |x| < 0.5, garbage outside: only the window counts.
        let q: Vec<f64> = x
            .iter()
            .map(|&x| if x.abs() <= 0.5 { x * x + 0.1 } else { 1e6 })
            .collect();
        let e = l1_error(&x, &q, |x| x * x, (-0.5, 0.5));
        assert!((e - 0.1).abs() < 1e-12);
        assert!(l1_error(&x, &q, |x| x, (2.0, 3.0)).is_nan());
    }

    #[test]
    fn l1_of_alternating_errors() {
        // Errors ±1, ±3 on alternate particles: mean |error| = 2.
        let x: Vec<f64> = (0..40).map(f64::from).collect();
        let q: Vec<f64> = (0..40).map(|i| if i % 2 == 0 { 1.0 } else { -3.0 }).collect();
        assert!((l1_error(&x, &q, |_| 0.0, (0.0, 39.0)) - 2.0).abs() < 1e-15);
    }

    #[test]
    fn binned_l1_cancels_noise_that_averages_out() {
        // Four particles per bin at the same x with errors +e, −e, +e, −e: the
        // particle L1 is e, the binned L1 is 0; a constant offset d survives binning.
        let mut x = Vec::new();
        let mut q = Vec::new();
        let exact = |x: f64| 2.0 + x.sin();
        for b in 0..20 {
            let xc = 0.05 * (f64::from(b) + 0.5);
            for k in 0..4 {
                x.push(xc);
                q.push(exact(xc) + if k % 2 == 0 { 0.3 } else { -0.3 } + 0.01);
            }
        }
        assert!((l1_error(&x, &q, exact, (0.0, 1.0)) - 0.3).abs() < 0.011);
        assert!((binned_l1(&x, &q, exact, (0.0, 1.0), 20) - 0.01).abs() < 1e-12);
        // Half the bins empty: averaged over filled bins only.
        assert!((binned_l1(&x, &q, exact, (0.0, 1.0), 40) - 0.01).abs() < 1e-12);
        assert!(binned_l1(&x, &q, exact, (5.0, 6.0), 4).is_nan());
    }

    #[test]
    fn binned_l1_of_a_step_offset() {
        // 2D lattice along x; q exceeds exact by 1 for x < 0.5 and by 3 above: mean 2.
        let mut x = Vec::new();
        let mut q = Vec::new();
        for i in 0..100 {
            for _j in 0..10 {
                let xi = (f64::from(i) + 0.5) / 100.0;
                x.push(xi);
                q.push(xi * xi + if xi < 0.5 { 1.0 } else { 3.0 });
            }
        }
        let e = binned_l1(&x, &q, |x| x * x, (0.0, 1.0), 10);
        assert!((e - 2.0).abs() < 1e-12);
    }

    #[test]
    fn relative_scatter_known_values() {
        assert_eq!(relative_scatter(&[2.5; 10]), 0.0);
        // {1, 3}: mean 2, population std 1.
        assert!((relative_scatter(&[1.0, 3.0]) - 0.5).abs() < 1e-15);
        // {2, 4, 4, 4, 5, 5, 7, 9}: mean 5, std 2.
        let v = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        assert!((relative_scatter(&v) - 0.4).abs() < 1e-15);
        assert!(relative_scatter(&[]).is_nan());
    }
}
