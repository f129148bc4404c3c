//! Parallel building blocks whose results do not depend on the number of
//! threads (or, for the decomposition, of ranks), and what an MPI launcher
//! says about the job.

pub mod comm;
pub mod decomposition;
pub mod exact_sum;
pub mod launcher;

use rayon::prelude::*;

/// Σ_{i<n} f(i), exactly, rounded once ([`exact_sum`]): the same bits for
/// any thread count, any order, and any split of the terms among ranks.
pub fn deterministic_sum(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    accumulate(n, f).value()
}

/// The exact accumulator of Σ_{i<n} f(i), to merge with other processes'.
pub fn accumulate(n: usize, f: impl Fn(usize) -> f64 + Sync) -> exact_sum::ExactSum {
    (0..n)
        .into_par_iter()
        .fold(exact_sum::ExactSum::default, |mut s, i| {
            s.add(f(i));
            s
        })
        .reduce(exact_sum::ExactSum::default, |mut a, b| {
            a.merge(&b);
            a
        })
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
        let naive: f64 = (0..100_003).map(f).sum();
        assert!((one - naive).abs() < 1e-9 * naive.abs());
        // Any order gives the same bits.
        let reversed = deterministic_sum(100_003, |i| f(100_002 - i));
        assert_eq!(one.to_bits(), reversed.to_bits());
    }
}
