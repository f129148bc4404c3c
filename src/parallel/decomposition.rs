//! Domain decomposition along the space-filling curve: the particles, in
//! Morton order, are cut into contiguous ranges of nearly equal measured
//! cost, one per rank; each rank's domain is the bounding box of its
//! particles, and its halo the other ranks' particles within reach of that
//! box (`Tree::within_reach`). Because a neighbour list holds its
//! particles in Morton order, a rank that builds its lists over its own
//! particles and its halo, kept in the global order, gets the serial
//! run's lists exactly, so its per-particle sums have the same bits for
//! any number of ranks.

use std::ops::Range;

/// Contiguous ranges of `cost.len()` particles in curve order, `parts` of
/// them, each as close to an equal share of the total cost as a cut
/// between particles allows; every range is non-empty when there are at
/// least `parts` particles. The prefix sums run in index order, so the
/// cuts are the same on every rank.
pub fn balance(cost: &[f64], parts: usize) -> Vec<Range<usize>> {
    let n = cost.len();
    let parts = parts.max(1);
    let total: f64 = cost.iter().sum();
    let mut cuts = Vec::with_capacity(parts + 1);
    cuts.push(0);
    let mut prefix = 0.0;
    let mut i = 0;
    for k in 1..parts {
        let target = total * k as f64 / parts as f64;
        // Leave at least one particle for each part still to come.
        let last = n.saturating_sub(parts - k);
        while i < last && (prefix + 0.5 * cost[i] < target || i < cuts[k - 1] + 1) {
            prefix += cost[i];
            i += 1;
        }
        cuts.push(i.max(cuts[k - 1]).min(n));
    }
    cuts.push(n);
    cuts.windows(2).map(|w| w[0]..w[1]).collect()
}

/// Largest part's cost over the mean part's, minus one.
pub fn imbalance(cost: &[f64], ranges: &[Range<usize>]) -> f64 {
    let loads: Vec<f64> = ranges.iter().map(|r| cost[r.clone()].iter().sum()).collect();
    let mean = loads.iter().sum::<f64>() / loads.len().max(1) as f64;
    loads.iter().copied().fold(0.0, f64::max) / mean.max(f64::MIN_POSITIVE) - 1.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tree::{bounding_box, entry, morton_order, Space, Tree};

    #[test]
    fn cuts_balance_the_cost_and_leave_no_part_empty() {
        let uniform = vec![1.0; 100];
        let r = balance(&uniform, 4);
        assert_eq!(r, [0..25, 25..50, 50..75, 75..100]);
        assert_eq!(imbalance(&uniform, &r), 0.0);
        // A costly stretch gets fewer particles.
        let cost: Vec<f64> = (0..100).map(|i| if i < 20 { 5.0 } else { 1.0 }).collect();
        let r = balance(&cost, 2);
        let left: f64 = cost[r[0].clone()].iter().sum();
        assert!((left / 90.0 - 1.0).abs() < 0.05, "{r:?}");
        assert!(imbalance(&cost, &r) < 0.05);
        // More parts than particles of weight: still non-empty and contiguous.
        let mut spiky = vec![0.0; 10];
        spiky[9] = 1.0;
        let r = balance(&spiky, 4);
        assert!(r.iter().all(|p| !p.is_empty()), "{r:?}");
        assert_eq!(r.last().unwrap().end, 10);
        assert!(r.windows(2).all(|w| w[0].end == w[1].start));
    }

    /// Deterministic jittered lattice in the unit box with varied radii.
    fn particles<const D: usize>(per_axis: usize, seed: u64) -> (Vec<[f64; D]>, Vec<f64>) {
        let mut s = seed;
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = per_axis.pow(D as u32);
        let dx = 1.0 / per_axis as f64;
        let pos: Vec<[f64; D]> = (0..n)
            .map(|k| {
                let mut rest = k;
                std::array::from_fn(|_| {
                    let c = rest % per_axis;
                    rest /= per_axis;
                    (c as f64 + 0.5 + 0.6 * (rnd() - 0.5)) * dx
                })
            })
            .collect();
        let r = (0..n).map(|_| (1.6 + 1.2 * rnd()) * dx).collect();
        (pos, r)
    }

    /// Each part, given its own particles and its halo in global order,
    /// builds exactly the global neighbour lists of its particles.
    fn parts_rebuild_the_serial_lists<const D: usize>(space: Space<D>, per_axis: usize, parts: usize) {
        let (pos, r) = particles::<D>(per_axis, 7 + parts as u64);
        let ids: Vec<u64> = (0..pos.len() as u64).collect();
        let order = morton_order(&pos, &ids);
        let pos: Vec<[f64; D]> = order.iter().map(|&i| pos[i as usize]).collect();
        let r: Vec<f64> = order.iter().map(|&i| r[i as usize]).collect();
        let mut tree = Tree::build(&pos);
        tree.refresh(&pos, &r);
        let serial = tree.neighbours(&space, &pos, &r);
        for range in balance(&vec![1.0; pos.len()], parts) {
            let (lo, hi) = bounding_box(&pos[range.clone()]);
            let rmax = r[range.clone()].iter().copied().fold(0.0, f64::max);
            let halo: Vec<u32> = tree
                .within_reach(&space, &lo, &hi, rmax, &pos, &r)
                .into_iter()
                .filter(|&j| !range.contains(&(j as usize)))
                .collect();
            // Own particles and halo, in global (curve) order.
            let mut global: Vec<u32> = range.clone().map(|i| i as u32).chain(halo).collect();
            global.sort_unstable();
            let sub_pos: Vec<[f64; D]> = global.iter().map(|&g| pos[g as usize]).collect();
            let sub_r: Vec<f64> = global.iter().map(|&g| r[g as usize]).collect();
            let mut sub = Tree::build(&sub_pos);
            sub.refresh(&sub_pos, &sub_r);
            let lists = sub.neighbours(&space, &sub_pos, &sub_r);
            for (k, &g) in global.iter().enumerate() {
                if !range.contains(&(g as usize)) {
                    continue;
                }
                let mapped: Vec<u32> = lists
                    .of(k)
                    .iter()
                    .map(|&e| {
                        let (j, image) = entry(e);
                        global[j] | image << crate::tree::IMAGE_SHIFT
                    })
                    .collect();
                assert_eq!(mapped, serial.of(g as usize), "part {range:?}, particle {g}");
            }
        }
    }

    #[test]
    fn a_part_and_its_halo_give_the_serial_neighbour_lists() {
        fn periodic<const D: usize>() -> Space<D> {
            Space {
                period: [1.0; D],
                ..Space::open()
            }
        }
        for parts in [1, 2, 3, 5] {
            parts_rebuild_the_serial_lists::<2>(periodic(), 24, parts);
            parts_rebuild_the_serial_lists::<3>(periodic(), 12, parts);
            let mut mirrored = Space::<3>::open();
            mirrored.mirror = [Some(0.0), Some(0.0), None];
            parts_rebuild_the_serial_lists::<3>(mirrored, 12, parts);
            parts_rebuild_the_serial_lists::<2>(Space::open(), 24, parts);
        }
    }
}
