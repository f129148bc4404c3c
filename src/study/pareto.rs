//! The two numbers a study draws from its runs: which settings are
//! Pareto-optimal in (cost, error), and the convergence order with
//! resolution.

/// `true` for each point that no other point beats: none is at most as
/// costly and at most as wrong, and strictly better in one of the two.
/// Points with a non-finite coordinate are never optimal and beat nothing.
pub fn pareto_optimal(points: &[(f64, f64)]) -> Vec<bool> {
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    points
        .iter()
        .map(|p| {
            finite(p)
                && !points
                    .iter()
                    .any(|q| finite(q) && q.0 <= p.0 && q.1 <= p.1 && (q.0 < p.0 || q.1 < p.1))
        })
        .collect()
}

/// The order p of error ∝ N^-p: minus the least-squares slope of ln error
/// against ln resolution, over the points with positive finite values.
/// `None` with fewer than two distinct resolutions.
pub fn convergence_order(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(n, e)| *n > 0.0 && *e > 0.0 && n.is_finite() && e.is_finite())
        .map(|(n, e)| (n.ln(), e.ln()))
        .collect();
    let k = logs.len() as f64;
    let (mx, my) = logs.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x / k, b + y / k));
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    if logs.len() < 2 || sxx <= 1e-12 {
        return None;
    }
    let sxy: f64 = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    Some(-sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_front_holds_exactly_the_undominated_points() {
        let points = [
            (1.0, 5.0),
            (2.0, 3.0),
            (2.0, 4.0),
            (3.0, 3.0),
            (4.0, 1.0),
            (5.0, f64::NAN),
            (0.5, 9.0),
        ];
        assert_eq!(pareto_optimal(&points), [true, true, false, false, true, false, true]);
        // Equal points do not dominate each other.
        assert_eq!(pareto_optimal(&[(1.0, 1.0), (1.0, 1.0)]), [true, true]);
    }

    #[test]
    fn the_order_of_a_power_law_is_its_exponent() {
        let second: Vec<(f64, f64)> = [100.0, 200.0, 400.0, 800.0]
            .iter()
            .map(|&n: &f64| (n, 3.0 / (n * n)))
            .collect();
        assert!((convergence_order(&second).unwrap() - 2.0).abs() < 1e-12);
        let half: Vec<(f64, f64)> = [5.0, 10.0, 20.0]
            .iter()
            .map(|&n: &f64| (n, 0.7 * n.powf(-0.5)))
            .collect();
        assert!((convergence_order(&half).unwrap() - 0.5).abs() < 1e-12);
        assert_eq!(convergence_order(&[(100.0, 0.1), (100.0, 0.2)]), None);
        assert_eq!(convergence_order(&[(100.0, 0.1), (200.0, 0.0)]), None);
    }
}
