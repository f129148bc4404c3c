//! The engine on several ranks. Each rank holds a contiguous stretch of
//! the global curve order. Before the density and force passes it gathers
//! its halo, the other ranks' particles within reach of its domain
//! (selected by tree, `Tree::within_reach`), and lays it out with its own
//! particles in the global order; its neighbour lists are then the serial
//! run's, and so is every per-particle sum, bit for bit. Re-sorting is a
//! sample sort along the curve; rebalancing moves the cuts between ranks
//! without changing the order, so neither changes any result.

use super::*;
use crate::parallel::comm::share_of;
use crate::tree::{bounding_box, keys_in_box};

/// Rebalance once the costliest rank's cost exceeds the mean by this.
const IMBALANCE_THRESHOLD: f64 = 0.1;
/// Samples of its sorted keys each rank gives for the sort's splitters.
const SAMPLES: usize = 64;

impl<const D: usize, K: Kernel<D>, S: Scheme> Simulation<D, K, S> {
    /// The curve keys of this rank's particles in the frame of all of them:
    /// those of the sort the stored order came from (after a restore, of
    /// the positions since, which may be unsorted).
    pub(super) fn stored_order_keys(&self) -> Vec<u64> {
        let (lo, hi) = self.global_box();
        keys_in_box(&self.state.pos, lo, hi)
    }

    /// The bounding box of every rank's particles, from one gather of
    /// every rank's box.
    fn global_box(&self) -> ([f64; D], [f64; D]) {
        let (lo, hi) = bounding_box(&self.state.pos);
        let boxes = self.comm.all_gather_f64(&[lo, hi].concat());
        let mut lo = [f64::INFINITY; D];
        let mut hi = [f64::NEG_INFINITY; D];
        for b in boxes.chunks_exact(2 * D) {
            for a in 0..D {
                lo[a] = lo[a].min(b[a]);
                hi[a] = hi[a].max(b[D + a]);
            }
        }
        (lo, hi)
    }

    /// The particles of this rank's block of ids (ids n·r/P up to
    /// n·(r+1)/P), from whichever ranks hold them, with their derived
    /// quantities, and the block's first id: what this rank writes of a
    /// snapshot, which is ordered by id.
    pub fn id_block(&self) -> (State<D>, Derived<D>, usize) {
        let (p, n) = (self.comm.size(), self.total);
        let starts: Vec<u64> = (0..=p).map(|q| share_of(n, q, p).start as u64).collect();
        let (sw, dw) = (self.state.record_words(), self.derived.record_words());
        let me = self.comm.rank();
        let mut out = vec![Vec::new(); p];
        let mut mine = Vec::new();
        for (i, &id) in self.state.id.iter().enumerate() {
            let q = starts.partition_point(|&s| s <= id) - 1;
            if q == me {
                mine.push(i);
            } else {
                self.state.push_record(i, &mut out[q]);
                self.derived.push_record(i, &mut out[q]);
            }
        }
        // The writer orders the block by id, so the order here is free.
        let (mut s, mut d) = (self.state.empty_like(), self.derived.empty_like());
        for &i in &mine {
            s.append_range(&self.state, i..i + 1);
            d.append_range(&self.derived, i..i + 1);
        }
        for words in self.comm.exchange(out).parts() {
            for r in words.chunks_exact(sw + dw) {
                s.append_records(&r[..sw]);
                d.append_records(&r[sw..]);
            }
        }
        (s, d, starts[me] as usize)
    }

    /// The rank that holds the particle at global index `index` (0 when
    /// none does).
    pub fn owner_of(&self, index: usize) -> usize {
        let mine = (self.offset..self.offset + self.state.len()).contains(&index);
        let owner = self.comm.min_u64(if mine { self.comm.rank() as u64 } else { u64::MAX });
        if owner == u64::MAX {
            0
        } else {
            owner as usize
        }
    }

    /// Per-particle cost for balancing: the interactions of the last
    /// evaluation, plus one for the particle's own work.
    fn costs(&self) -> Vec<u64> {
        let count = &self.derived.neighbour_count;
        (0..self.state.len())
            .map(|i| 1 + u64::from(count.get(i).copied().unwrap_or(0)))
            .collect()
    }

    /// Moves the cuts when the measured costs have drifted apart.
    pub(super) fn rebalance_if_needed(&mut self) {
        let cost = self.costs();
        let loads = self.comm.all_gather_u64(&[cost.iter().sum()]);
        let mean = loads.iter().sum::<u64>() as f64 / loads.len() as f64;
        let max = loads.iter().copied().max().unwrap_or(0) as f64;
        if max <= (1.0 + IMBALANCE_THRESHOLD) * mean {
            return;
        }
        let t = Instant::now();
        self.balance(&cost, &loads);
        self.timings.decomposition += t.elapsed().as_secs_f64();
    }

    /// Cuts the global order into ranges of equal cost (`loads` are every
    /// rank's totals) and moves the particles there.
    fn balance(&mut self, cost: &[u64], loads: &[u64]) {
        let total = loads.iter().map(|&l| u128::from(l)).sum::<u128>();
        let before: u128 = loads[..self.comm.rank()].iter().map(|&l| u128::from(l)).sum();
        let dest = crate::parallel::decomposition::destinations(cost, before, total, self.comm.size());
        let keys = std::mem::take(&mut self.sort_keys);
        self.sort_keys = self.send_to(&dest, &keys);
    }

    /// Sends particle i to rank `dest[i]` (with `extra[i]` when given);
    /// `dest` is non-decreasing, so what arrives, laid out by source rank,
    /// stays in the global order. The particles that stay are copied, not
    /// packed. Returns the extras that arrived.
    fn send_to(&mut self, dest: &[usize], extra: &[u64]) -> Vec<u64> {
        debug_assert!(dest.windows(2).all(|w| w[0] <= w[1]));
        let me = self.comm.rank();
        let sw = self.state.record_words();
        let words = sw + usize::from(!extra.is_empty());
        let stay = dest.partition_point(|&q| q < me)..dest.partition_point(|&q| q <= me);
        let mut out = vec![Vec::new(); self.comm.size()];
        for (i, &q) in dest.iter().enumerate() {
            if q != me {
                self.state.push_record(i, &mut out[q]);
                if let Some(&e) = extra.get(i) {
                    out[q].push(e);
                }
            }
        }
        self.count_sent(&out);
        let mut state = self.state.empty_like();
        let mut extras = Vec::new();
        for (q, words_from) in self.comm.exchange(out).parts().enumerate() {
            if q == me {
                state.append_range(&self.state, stay.clone());
                if !extra.is_empty() {
                    extras.extend_from_slice(&extra[stay.clone()]);
                }
                continue;
            }
            for r in words_from.chunks_exact(words) {
                state.append_records(&r[..sw]);
                extras.extend_from_slice(&r[sw..]);
            }
        }
        self.state = state;
        self.derived = self.derived.empty_like();
        self.derived.resize(self.state.len());
        self.offset = self.comm.offset(self.state.len() as u64) as usize;
        extras
    }

    fn count_sent(&mut self, out: &[Vec<u64>]) {
        let me = self.comm.rank();
        self.timings.words_sent += out
            .iter()
            .enumerate()
            .filter(|(q, _)| *q != me)
            .map(|(_, w)| w.len() as u64)
            .sum::<u64>();
    }

    /// The serial run's re-sort on every rank's particles together: keys
    /// in the frame of the global bounding box, ordered by (key, id), cut
    /// by sampled splitters, then balanced by cost.
    pub(super) fn sort_distributed(&mut self) {
        let t = Instant::now();
        let (lo, hi) = self.global_box();
        let cost = self.costs();
        let keyed = self.sorted_keys(lo, hi);
        let order: Vec<u32> = keyed.iter().map(|k| k.2).collect();
        self.state.permute(&order);
        let cost: Vec<u64> = order.iter().map(|&i| cost[i as usize]).collect();
        let n = keyed.len();
        let mut samples = Vec::with_capacity(2 * SAMPLES);
        for j in 0..SAMPLES {
            let (k, id) = if n > 0 {
                (keyed[j * n / SAMPLES].0, keyed[j * n / SAMPLES].1)
            } else {
                (u64::MAX, u64::MAX)
            };
            samples.extend([k, id]);
        }
        let mut pairs: Vec<(u64, u64)> = self
            .comm
            .all_gather_u64(&samples)
            .chunks_exact(2)
            .map(|c| (c[0], c[1]))
            .filter(|&c| c != (u64::MAX, u64::MAX))
            .collect();
        pairs.sort_unstable();
        if pairs.is_empty() {
            return;
        }
        let p = self.comm.size();
        let splitters: Vec<(u64, u64)> = (1..p).map(|q| pairs[q * pairs.len() / p]).collect();
        let dest: Vec<usize> = keyed
            .iter()
            .map(|k| splitters.partition_point(|s| *s <= (k.0, k.1)))
            .collect();
        let cost = self.send_to(&dest, &cost);
        // Runs from each source are sorted; merge them.
        let keyed = self.sorted_keys(lo, hi);
        let order: Vec<u32> = keyed.iter().map(|k| k.2).collect();
        self.state.permute(&order);
        let cost: Vec<u64> = order.iter().map(|&i| cost[i as usize]).collect();
        self.sort_keys = keyed.iter().map(|k| k.0).collect();
        let loads = self.comm.all_gather_u64(&[cost.iter().sum()]);
        self.balance(&cost, &loads);
        self.moved_since_sort = 0.0;
        self.timings.decomposition += t.elapsed().as_secs_f64();
    }

    /// (key, id, index) of this rank's particles in the box's frame, sorted.
    fn sorted_keys(&self, lo: [f64; D], hi: [f64; D]) -> Vec<(u64, u64, u32)> {
        let keys = keys_in_box(&self.state.pos, lo, hi);
        let mut keyed: Vec<(u64, u64, u32)> = keys
            .into_iter()
            .zip(&self.state.id)
            .enumerate()
            .map(|(i, (k, &id))| (k, id, i as u32))
            .collect();
        keyed.par_sort_unstable();
        keyed
    }

    /// For every other rank, this rank's particles within reach of that
    /// rank's domain (the bounding box of its particles, with its largest
    /// search radius), in this rank's order.
    fn select_halo(&self) -> Vec<Vec<u32>> {
        let (s, d) = (&self.state, &self.derived);
        let (lo, hi) = bounding_box(&s.pos);
        let rmax = d.search_radius.iter().copied().fold(0.0, f64::max);
        let mut mine = vec![s.len() as f64];
        mine.extend(lo);
        mine.extend(hi);
        mine.push(rmax);
        let width = mine.len();
        let domains = self.comm.all_gather_f64(&mine);
        let mut tree = Tree::from_keys(&self.sort_keys);
        tree.refresh(&s.pos, &d.search_radius);
        (0..self.comm.size())
            .map(|q| {
                let b = &domains[q * width..(q + 1) * width];
                if q == self.comm.rank() || b[0] == 0.0 || s.is_empty() {
                    return Vec::new();
                }
                let lo: [f64; D] = std::array::from_fn(|a| b[1 + a]);
                let hi: [f64; D] = std::array::from_fn(|a| b[1 + D + a]);
                tree.within_reach(&self.space, &lo, &hi, b[1 + 2 * D], &s.pos, &d.search_radius)
            })
            .collect()
    }

    /// This rank's particles with the halo's current records, in the
    /// global order, where its own particles start, and the sort keys.
    fn with_halo(&mut self, halo: &[Vec<u32>]) -> (State<D>, Derived<D>, usize, Vec<u64>) {
        let (sw, dw) = (self.state.record_words(), self.derived.record_words());
        let out: Vec<Vec<u64>> = halo
            .iter()
            .map(|list| {
                let mut w = Vec::with_capacity(list.len() * (sw + dw + 1));
                for &i in list {
                    self.state.push_record(i as usize, &mut w);
                    self.derived.push_record(i as usize, &mut w);
                    w.push(self.sort_keys[i as usize]);
                }
                w
            })
            .collect();
        self.count_sent(&out);
        let (mut s, mut d) = (self.state.empty_like(), self.derived.empty_like());
        let mut keys = Vec::new();
        let mut at = 0;
        for (q, words) in self.comm.exchange(out).parts().enumerate() {
            if q == self.comm.rank() {
                let t = Instant::now();
                at = s.len();
                s.append_range(&self.state, 0..self.state.len());
                d.append_range(&self.derived, 0..self.state.len());
                keys.extend_from_slice(&self.sort_keys);
                self.timings.layout += t.elapsed().as_secs_f64();
                continue;
            }
            for r in words.chunks_exact(sw + dw + 1) {
                s.append_records(&r[..sw]);
                d.append_records(&r[sw..sw + dw]);
                keys.push(r[sw + dw]);
            }
        }
        (s, d, at, keys)
    }

    /// This rank's particles back out of the layout shared with the halo.
    fn take_own(&mut self, s: &State<D>, d: &Derived<D>, at: usize) {
        let t = Instant::now();
        let own = at..at + self.state.len();
        self.state = s.select(own.clone());
        self.derived = d.select(own);
        let spent = t.elapsed().as_secs_f64();
        self.timings.layout += spent;
        self.timings.exchange += spent;
    }

    /// `evaluate` on several ranks: the same passes, each on this rank's
    /// particles with the halo's records of the moment.
    pub(super) fn evaluate_distributed(&mut self) -> Result<(), Failure> {
        self.prepare_evaluation();
        let n = self.state.len();
        let mut attempt = 0;
        let (halo, nb, at) = loop {
            let t = Instant::now();
            let halo = self.select_halo();
            let (mut s, mut d, at, keys) = self.with_halo(&halo);
            let t1 = Instant::now();
            self.timings.exchange += (t1 - t).as_secs_f64();
            // The serial run's tree is built from the keys of the last sort
            // too: local trees are as compact as its.
            let mut tree = Tree::from_keys(&keys);
            tree.refresh(&s.pos, &d.search_radius);
            let t2 = Instant::now();
            self.timings.tree += (t2 - t1).as_secs_f64();
            let nb = tree.neighbours_of(&self.space, &s.pos, &d.search_radius, at..at + n);
            let t3 = Instant::now();
            self.timings.neighbours += (t3 - t2).as_secs_f64();
            let outcome = density::pass::<D, K>(
                &self.space,
                &nb,
                &mut s,
                &mut d,
                self.settings.smoothing,
                self.settings.geometry.rings(),
                at..at + n,
            );
            self.timings.density += t3.elapsed().as_secs_f64();
            // The pass's h and sums are kept even when it must be redone,
            // as in one process: the retry starts from them.
            self.take_own(&s, &d, at);
            let overflow = match outcome {
                Err(f) => {
                    self.agree(Err(Failure {
                        index: f.index - at,
                        ..f
                    }))?;
                    Vec::new()
                }
                Ok(Ok(())) => Vec::new(),
                Ok(Err(density::Overflow(list))) => list.into_iter().map(|i| i - at).collect(),
            };
            self.agree(Ok(()))?;
            let first = self
                .comm
                .min_u64(overflow.first().map_or(u64::MAX, |&i| (self.offset + i) as u64));
            if first == u64::MAX {
                break (halo, nb, at);
            }
            self.widen_or_fail(attempt, &overflow, first)?;
            attempt += 1;
        };
        let t = Instant::now();
        self.close_density();
        self.timings.force += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let (mut s, mut d, at2, _) = self.with_halo(&halo);
        debug_assert_eq!(at, at2);
        let t1 = Instant::now();
        self.timings.exchange += (t1 - t).as_secs_f64();
        let evolve = self.scheme.evolves_density();
        force_pass::<D, K>(&self.settings, &self.space, &nb, &mut s, &mut d, evolve, at..at + n);
        drop(nb);
        self.take_own(&s, &d, at);
        self.finish_forces();
        self.timings.force += t1.elapsed().as_secs_f64();
        self.agree(check_finite(&self.state, &self.derived))
    }
}
