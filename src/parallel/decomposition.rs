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

/// The rank each particle goes to, for ranks that hold contiguous
/// stretches of the curve: a particle of cost c whose stretch of the global
/// cost starts at `before` goes to the rank whose equal share of `total`
/// holds the middle of its cost, `(before + c/2) · parts / total`. The sums
/// are integers, so every rank computes the same cuts from its own part of
/// the global order (`before` is the cost of the particles ahead of it).
/// The destinations never decrease along the curve.
pub fn destinations(cost: &[u64], before: u128, total: u128, parts: usize) -> Vec<usize> {
    let p = parts.max(1) as u128;
    let total = total.max(1);
    let mut at = before;
    cost.iter()
        .map(|&c| {
            let middle = at + u128::from(c) / 2;
            at += u128::from(c);
            (middle * p / total).min(p - 1) as usize
        })
        .collect()
}

/// [`destinations`] of one whole curve, as contiguous ranges, `parts` of
/// them (empty where a part gets no particle).
pub fn balance(cost: &[u64], parts: usize) -> Vec<Range<usize>> {
    let total = cost.iter().map(|&c| u128::from(c)).sum();
    let dest = destinations(cost, 0, total, parts);
    (0..parts.max(1))
        .map(|k| dest.partition_point(|&q| q < k)..dest.partition_point(|&q| q <= k))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tree::{bounding_box, entry, morton_order, Space, Tree};

    #[test]
    fn cuts_balance_the_cost_contiguously() {
        let uniform = vec![1; 100];
        let r = balance(&uniform, 4);
        assert_eq!(r, [0..25, 25..50, 50..75, 75..100]);
        // A costly stretch gets fewer particles.
        let cost: Vec<u64> = (0..100).map(|i| if i < 20 { 5 } else { 1 }).collect();
        let r = balance(&cost, 2);
        let left: u64 = cost[r[0].clone()].iter().sum();
        assert_eq!(left, 90, "{r:?}");
        // Weightless particles follow the heavy one: the parts stay
        // contiguous and cover the curve.
        let mut spiky = vec![0; 10];
        spiky[9] = 4;
        let r = balance(&spiky, 4);
        assert_eq!(r.first().unwrap().start, 0);
        assert_eq!(r.last().unwrap().end, 10);
        assert!(r.windows(2).all(|w| w[0].end == w[1].start));
    }

    /// A rank that knows only its stretch and the cost before it cuts
    /// where the whole curve is cut.
    #[test]
    fn a_stretch_is_cut_as_the_whole_curve_is() {
        let cost: Vec<u64> = (0..97).map(|i| 1 + (i * 7919 % 13) as u64).collect();
        let total: u128 = cost.iter().map(|&c| u128::from(c)).sum();
        let whole = destinations(&cost, 0, total, 5);
        let before: u128 = cost[..40].iter().map(|&c| u128::from(c)).sum();
        assert_eq!(destinations(&cost[40..], before, total, 5), whole[40..]);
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
        for range in balance(&vec![1; pos.len()], parts) {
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
