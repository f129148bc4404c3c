//! Parallel building blocks whose results do not depend on the number of
//! threads, and what an MPI launcher says about the job.

pub mod launcher;

use rayon::prelude::*;

/// Elements per chunk of a deterministic sum.
const CHUNK: usize = 4096;

/// Σ_{i<n} f(i), summed in fixed chunks whose partial sums are added in
/// order: the same bits for any thread count.
pub fn deterministic_sum(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    let chunks = n.div_ceil(CHUNK);
    let partial: Vec<f64> = (0..chunks)
        .into_par_iter()
        .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).map(&f).sum())
        .collect();
    partial.iter().sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_are_independent_of_the_thread_count() {
        let f = |i: usize| ((i as f64) * 0.37).sin() * 1e3 + 1.0 / (1.0 + i as f64);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| deterministic_sum(100_003, f));
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(|| deterministic_sum(100_003, f));
        let five = rayon::ThreadPoolBuilder::new()
            .num_threads(5)
            .build()
            .unwrap()
            .install(|| deterministic_sum(100_003, f));
        assert_eq!(one.to_bits(), two.to_bits());
        assert_eq!(one.to_bits(), five.to_bits());
        let exact: f64 = (0..100_003).map(f).sum();
        assert!((one - exact).abs() < 1e-9 * exact.abs());
    }
}
