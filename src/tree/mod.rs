//! The 2^D-ary tree (binary, quad, oct) over particles sorted along the
//! Morton curve, and the neighbour search built on it. The tree knows
//! positions and search radii only, nothing of the physics.

pub mod morton;
pub mod space;

use rayon::prelude::*;
pub use space::Space;

/// Particles per leaf at most.
pub const LEAF_SIZE: usize = 8;
/// Particles per walk group at most: the neighbour search walks the tree
/// once per group and tests each particle against the group's candidate
/// leaves, which amortises the walk while small leaves keep the candidate
/// volume close to the search sphere.
pub const GROUP_SIZE: usize = 64;

#[derive(Clone, Debug)]
struct Node<const D: usize> {
    start: u32,
    end: u32,
    /// Children occupy `first_child .. first_child + n_children`; 0 children = leaf.
    first_child: u32,
    n_children: u32,
    lo: [f64; D],
    hi: [f64; D],
    /// Largest search radius of the particles below.
    rmax: f64,
}

/// Tree over a particle array already sorted by Morton key.
#[derive(Clone, Debug, Default)]
pub struct Tree<const D: usize> {
    nodes: Vec<Node<D>>,
    leaves: Vec<u32>,
    /// Nodes of at most GROUP_SIZE particles whose parent holds more, in
    /// particle order; they partition the particles.
    groups: Vec<u32>,
}

/// One walk group's rows: per-particle spans into its list, and the list.
type GroupLists = (Vec<(u32, u32)>, Vec<u32>);

/// Neighbour entries hold the particle index in their low bits and, in the
/// top three, the mirror image it is seen in (0: the particle itself; see
/// [`Space::images`]).
pub const IMAGE_SHIFT: u32 = 29;
/// Particles one process can hold, so that indices fit beside the image.
pub const MAX_PARTICLES: usize = 1 << IMAGE_SHIFT;

/// The particle index and mirror image of a neighbour entry.
#[inline(always)]
pub fn entry(e: u32) -> (usize, u32) {
    ((e & (MAX_PARTICLES as u32 - 1)) as usize, e >> IMAGE_SHIFT)
}

/// Neighbour lists, stored as the walk groups produced them (no copy into
/// one array, which would double the peak memory): the neighbours of
/// particle `i` are `lists[group][span[i].0..span[i].1]`, in increasing
/// index (Morton) order, without `i` itself, followed by any mirror images
/// in the same order.
#[derive(Clone, Debug, Default)]
pub struct Neighbours {
    /// First particle of each group, ascending.
    group_first: Vec<u32>,
    lists: Vec<Vec<u32>>,
    span: Vec<(u32, u32)>,
}

impl Neighbours {
    #[inline(always)]
    pub fn of(&self, i: usize) -> &[u32] {
        let g = self.group_first.partition_point(|&f| f as usize <= i) - 1;
        let (a, b) = self.span[i];
        &self.lists[g][a as usize..b as usize]
    }
}

/// The bounding box of a set of positions.
pub fn bounding_box<const D: usize>(pos: &[[f64; D]]) -> ([f64; D], [f64; D]) {
    let mut lo = [f64::INFINITY; D];
    let mut hi = [f64::NEG_INFINITY; D];
    for x in pos {
        for a in 0..D {
            lo[a] = lo[a].min(x[a]);
            hi[a] = hi[a].max(x[a]);
        }
    }
    (lo, hi)
}

/// Origin and inverse cell size of the Morton grid over the bounding box.
fn key_frame<const D: usize>(pos: &[[f64; D]]) -> ([f64; D], f64) {
    let (lo, hi) = bounding_box(pos);
    frame(lo, hi)
}

/// The key origin and inverse cell size for the box `lo..hi`.
fn frame<const D: usize>(lo: [f64; D], hi: [f64; D]) -> ([f64; D], f64) {
    let extent = (0..D).map(|a| hi[a] - lo[a]).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    let cells = (1u64 << morton::bits_per_axis(D)) as f64;
    (lo, cells / (extent * (1.0 + 1e-12)))
}

/// Morton keys of `pos` in the frame of the box `lo..hi` (the bounding box
/// of every process's particles), as `morton_order` computes them.
pub fn keys_in_box<const D: usize>(pos: &[[f64; D]], lo: [f64; D], hi: [f64; D]) -> Vec<u64> {
    let (origin, inv_cell) = frame(lo, hi);
    pos.par_iter().map(|x| morton::key(x, &origin, inv_cell)).collect()
}

/// The permutation that sorts positions along the Morton curve (ties broken
/// by id, so the order is unique), with the bounding box used for the keys.
pub fn morton_order<const D: usize>(pos: &[[f64; D]], ids: &[u64]) -> Vec<u32> {
    let (lo, inv_cell) = key_frame(pos);
    let mut keyed: Vec<(u64, u64, u32)> = pos
        .par_iter()
        .zip(ids.par_iter())
        .enumerate()
        .map(|(i, (x, &id))| (morton::key(x, &lo, inv_cell), id, i as u32))
        .collect();
    keyed.par_sort_unstable();
    keyed.into_iter().map(|(_, _, i)| i).collect()
}

impl<const D: usize> Tree<D> {
    /// Builds the topology from the keys of `pos` (already in Morton order).
    pub fn build(pos: &[[f64; D]]) -> Self {
        if pos.is_empty() {
            return Tree::default();
        }
        // Recompute keys over the current bounding box; ranges of equal key
        // prefix are contiguous because the array is sorted by them.
        let (lo, inv_cell) = key_frame(pos);
        let keys: Vec<u64> = pos.par_iter().map(|x| morton::key(x, &lo, inv_cell)).collect();
        Tree::from_keys(&keys)
    }

    /// Builds the topology from Morton keys, one per particle: by key
    /// prefix where they are sorted, by index ranges otherwise (positions
    /// that moved since the sort; the tree stays valid, bounds come from
    /// `refresh`).
    pub fn from_keys(keys: &[u64]) -> Self {
        let n = keys.len();
        let mut tree = Tree {
            nodes: Vec::with_capacity(2 * n / LEAF_SIZE + 8),
            leaves: Vec::new(),
            groups: Vec::new(),
        };
        if n == 0 {
            return tree;
        }
        let sorted = keys.windows(2).all(|w| w[0] <= w[1]);
        tree.nodes.push(Node::new(0, n as u32));
        if sorted {
            tree.split(0, 0, keys);
        } else {
            tree.split_by_count(0);
        }
        tree.index();
        tree
    }

    /// Leaves and walk groups from the node topology.
    fn index(&mut self) {
        self.leaves = (0..self.nodes.len() as u32)
            .filter(|&i| self.nodes[i as usize].n_children == 0)
            .collect();
        // Leaves in particle order, so that rows of neighbour lists line up.
        self.leaves.sort_unstable_by_key(|&l| self.nodes[l as usize].start);
        self.groups.clear();
        let mut stack = vec![0u32];
        while let Some(k) = stack.pop() {
            let node = &self.nodes[k as usize];
            if node.n_children == 0 || (node.end - node.start) as usize <= GROUP_SIZE {
                self.groups.push(k);
            } else {
                stack.extend(node.first_child..node.first_child + node.n_children);
            }
        }
        self.groups.sort_unstable_by_key(|&g| self.nodes[g as usize].start);
    }

    /// The topology as (start, end, first child, child count) per node. The
    /// tree's shape depends on the positions at the last sort, so a restart
    /// that continues bit for bit needs it; bounds come from `refresh`.
    pub fn topology(&self) -> Vec<u32> {
        self.nodes
            .iter()
            .flat_map(|n| [n.start, n.end, n.first_child, n.n_children])
            .collect()
    }

    /// The tree that `topology` described, over `n` particles; an error
    /// when the numbers do not describe a tree over them.
    pub fn from_topology(topology: &[u32], n: usize) -> Result<Self, String> {
        if n == 0 {
            return Ok(Tree::default());
        }
        if topology.is_empty() || !topology.len().is_multiple_of(4) {
            return Err(format!("{} values do not make whole nodes", topology.len()));
        }
        let count = topology.len() / 4;
        let mut tree = Tree {
            nodes: topology
                .chunks_exact(4)
                .map(|q| Node {
                    first_child: q[2],
                    n_children: q[3],
                    ..Node::new(q[0], q[1])
                })
                .collect(),
            leaves: Vec::new(),
            groups: Vec::new(),
        };
        if tree.nodes[0].start != 0 || tree.nodes[0].end as usize != n {
            return Err(format!("the root does not span the {n} particles"));
        }
        for (k, node) in tree.nodes.iter().enumerate() {
            if node.n_children == 0 {
                continue;
            }
            let (first, last) = (
                node.first_child as usize,
                node.first_child as usize + node.n_children as usize,
            );
            // Children come after their parent (no cycles) and tile its range.
            if first <= k || last > count {
                return Err(format!("node {k} has children outside the tree"));
            }
            let mut at = node.start;
            for c in &tree.nodes[first..last] {
                if c.start != at || c.end <= c.start {
                    return Err(format!("the children of node {k} do not tile its particles"));
                }
                at = c.end;
            }
            if at != node.end {
                return Err(format!("the children of node {k} do not tile its particles"));
            }
        }
        tree.index();
        Ok(tree)
    }

    fn split(&mut self, node: usize, level: u32, keys: &[u64]) {
        let (start, end) = (self.nodes[node].start as usize, self.nodes[node].end as usize);
        let bits = morton::bits_per_axis(D);
        if end - start <= LEAF_SIZE || level >= bits {
            return;
        }
        let shift = (bits - 1 - level) * D as u32;
        let mask = (1u64 << D) - 1;
        let digit = |k: u64| (k >> shift) & mask;
        let first = self.nodes.len() as u32;
        let mut s = start;
        while s < end {
            let d = digit(keys[s]);
            let e = s + keys[s..end].partition_point(|&k| digit(k) == d);
            self.nodes.push(Node::new(s as u32, e as u32));
            s = e;
        }
        let count = self.nodes.len() as u32 - first;
        if count == 1 {
            // A single child: descend without creating a level.
            self.nodes.pop();
            return self.split(node, level + 1, keys);
        }
        self.nodes[node].first_child = first;
        self.nodes[node].n_children = count;
        for c in first..first + count {
            self.split(c as usize, level + 1, keys);
        }
    }

    /// A tree that splits `n` particles by index ranges only, for a
    /// process that holds none of the positions.
    pub fn by_count(n: usize) -> Self {
        let mut tree = Tree::default();
        if n > 0 {
            tree.nodes.push(Node::new(0, n as u32));
            tree.split_by_count(0);
            tree.index();
        }
        tree
    }

    fn split_by_count(&mut self, node: usize) {
        let (start, end) = (self.nodes[node].start as usize, self.nodes[node].end as usize);
        if end - start <= LEAF_SIZE {
            return;
        }
        let parts = 1usize << D;
        let first = self.nodes.len() as u32;
        for p in 0..parts {
            let s = start + (end - start) * p / parts;
            let e = start + (end - start) * (p + 1) / parts;
            if e > s {
                self.nodes.push(Node::new(s as u32, e as u32));
            }
        }
        let count = self.nodes.len() as u32 - first;
        self.nodes[node].first_child = first;
        self.nodes[node].n_children = count;
        for c in first..first + count {
            self.split_by_count(c as usize);
        }
    }

    /// Recomputes node bounds and largest search radii from the particles,
    /// leaves in parallel, then internal nodes bottom-up.
    pub fn refresh(&mut self, pos: &[[f64; D]], radius: &[f64]) {
        let nodes = &self.nodes;
        let leaf_bounds: Vec<([f64; D], [f64; D], f64)> = self
            .leaves
            .par_iter()
            .map(|&l| {
                let n = &nodes[l as usize];
                let mut lo = [f64::INFINITY; D];
                let mut hi = [f64::NEG_INFINITY; D];
                let mut r = 0.0f64;
                for i in n.start as usize..n.end as usize {
                    for a in 0..D {
                        lo[a] = lo[a].min(pos[i][a]);
                        hi[a] = hi[a].max(pos[i][a]);
                    }
                    r = r.max(radius[i]);
                }
                (lo, hi, r)
            })
            .collect();
        for (&l, (lo, hi, r)) in self.leaves.iter().zip(leaf_bounds) {
            let n = &mut self.nodes[l as usize];
            n.lo = lo;
            n.hi = hi;
            n.rmax = r;
        }
        for k in (0..self.nodes.len()).rev() {
            let n = &self.nodes[k];
            if n.n_children == 0 {
                continue;
            }
            let mut lo = [f64::INFINITY; D];
            let mut hi = [f64::NEG_INFINITY; D];
            let mut r = 0.0f64;
            for c in n.first_child..n.first_child + n.n_children {
                let c = &self.nodes[c as usize];
                for a in 0..D {
                    lo[a] = lo[a].min(c.lo[a]);
                    hi[a] = hi[a].max(c.hi[a]);
                }
                r = r.max(c.rmax);
            }
            let n = &mut self.nodes[k];
            n.lo = lo;
            n.hi = hi;
            n.rmax = r;
        }
    }

    /// All pairs with r_ij < max(R_i, R_j) (`radius` = R, as given to the
    /// last `refresh`), one compressed row per particle: first the
    /// particles themselves, then the mirror images, image by image (see
    /// [`entry`]).
    pub fn neighbours(&self, space: &Space<D>, pos: &[[f64; D]], radius: &[f64]) -> Neighbours {
        self.neighbours_of(space, pos, radius, 0..pos.len())
    }

    /// `neighbours` for the particles in `active` only; the others get
    /// empty lists (they are a halo whose lists another process builds).
    pub fn neighbours_of(
        &self,
        space: &Space<D>,
        pos: &[[f64; D]],
        radius: &[f64],
        active: std::ops::Range<usize>,
    ) -> Neighbours {
        let fast = self.images_are_uniform(space);
        let images: Vec<u32> = std::iter::once(0).chain(space.images()).collect();
        let rows: Vec<GroupLists> = self
            .groups
            .par_iter()
            .map_init(Vec::new, |candidates: &mut Vec<Vec<(u32, [f64; D])>>, &l| {
                let leaf = &self.nodes[l as usize];
                let (start, end) = (leaf.start as usize, leaf.end as usize);
                if end <= active.start || start >= active.end {
                    return (vec![(0, 0); end - start], Vec::new());
                }
                // Images are found by reflecting the group instead of the
                // tree: |x_i − R(x_j)| = |R(x_i) − x_j|.
                candidates.resize_with(images.len(), Vec::new);
                for (found, &image) in candidates.iter_mut().zip(&images) {
                    let (lo, hi) = reflect_box(space, &leaf.lo, &leaf.hi, image);
                    found.clear();
                    self.candidate_leaves(space, &lo, &hi, leaf.rmax, found);
                }
                let mut spans = Vec::with_capacity((leaf.end - leaf.start) as usize);
                let mut list = Vec::new();
                for i in start..end {
                    let before = list.len();
                    if !active.contains(&i) {
                        spans.push((before as u32, before as u32));
                        continue;
                    }
                    let ri = radius[i];
                    for (found, &image) in candidates.iter().zip(&images) {
                        let xi = space.image(&pos[i], image);
                        for (c, shift) in found {
                            let c = &self.nodes[*c as usize];
                            let range = c.start as usize..c.end as usize;
                            if fast {
                                // Skip leaves out of reach of this particle.
                                let mut d2 = 0.0;
                                for a in 0..D {
                                    let x = xi[a] - shift[a];
                                    let g = (c.lo[a] - x).max(x - c.hi[a]).max(0.0);
                                    d2 += g * g;
                                }
                                let reach = ri.max(c.rmax);
                                if d2 >= reach * reach {
                                    continue;
                                }
                                push_within(&xi, ri, i, image, range, shift, pos, radius, &mut list);
                            } else {
                                for j in range {
                                    let d = space.separation(&xi, &pos[j]);
                                    let r = ri.max(radius[j]);
                                    let r2 = space::dot(&d, &d);
                                    if r2 < r * r && (j != i || (image != 0 && r2 > 0.0)) {
                                        list.push(j as u32 | image << IMAGE_SHIFT);
                                    }
                                }
                            }
                        }
                    }
                    spans.push((before as u32, list.len() as u32));
                }
                list.shrink_to_fit();
                (spans, list)
            })
            .collect();
        let mut out = Neighbours {
            group_first: self.groups.iter().map(|&g| self.nodes[g as usize].start).collect(),
            lists: Vec::with_capacity(rows.len()),
            span: Vec::with_capacity(pos.len()),
        };
        for (spans, list) in rows {
            out.span.extend_from_slice(&spans);
            out.lists.push(list);
        }
        out
    }

    /// The particles j within reach of the box `lo..hi` or any of its
    /// mirror images: dist(x_j, box) < max(R_j, `rmax`), by minimum image
    /// on periodic axes (`radius` = R, as given to the last `refresh`).
    /// They are what a process whose particles fill the box, with search
    /// radii up to `rmax`, needs of this tree's particles to build its
    /// neighbour lists. Ascending indices.
    pub fn within_reach(
        &self,
        space: &Space<D>,
        lo: &[f64; D],
        hi: &[f64; D],
        rmax: f64,
        pos: &[[f64; D]],
        radius: &[f64],
    ) -> Vec<u32> {
        let mut found = Vec::new();
        let mut out = Vec::new();
        for image in std::iter::once(0).chain(space.images()) {
            let (blo, bhi) = reflect_box(space, lo, hi, image);
            found.clear();
            self.candidate_leaves(space, &blo, &bhi, rmax, &mut found);
            for (leaf, _) in &found {
                let leaf = &self.nodes[*leaf as usize];
                for j in leaf.start as usize..leaf.end as usize {
                    let d2: f64 = (0..D)
                        .map(|a| space.gap(a, blo[a], bhi[a], pos[j][a], pos[j][a]).powi(2))
                        .sum();
                    let reach = rmax.max(radius[j]);
                    if d2 < reach * reach {
                        out.push(j as u32);
                    }
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Whether one periodic image per pair of leaves is exact: when leaves
    /// and search radii are small against the period, the minimum image of
    /// every pair within reach is the image that brings the two leaf boxes
    /// together, and the inner loop needs no per-pair wrapping.
    fn images_are_uniform(&self, space: &Space<D>) -> bool {
        let Some(root) = self.nodes.first() else { return true };
        (0..D).all(|a| {
            let l = space.period[a];
            if l <= 0.0 {
                return true;
            }
            let extent = self
                .leaves
                .iter()
                .map(|&k| self.nodes[k as usize].hi[a] - self.nodes[k as usize].lo[a])
                .fold(0.0, f64::max);
            root.rmax + 2.0 * extent < 0.5 * l
        })
    }

    /// Leaves that may hold neighbours of particles in the box `lo..hi`
    /// with search radii up to `rmax`, in key order, each with the periodic
    /// image shift that brings it closest.
    fn candidate_leaves(
        &self,
        space: &Space<D>,
        lo: &[f64; D],
        hi: &[f64; D],
        rmax: f64,
        out: &mut Vec<(u32, [f64; D])>,
    ) {
        let mut stack = vec![0u32];
        while let Some(k) = stack.pop() {
            let node = &self.nodes[k as usize];
            let mut d2 = 0.0;
            for a in 0..D {
                let g = space.gap(a, lo[a], hi[a], node.lo[a], node.hi[a]);
                d2 += g * g;
            }
            let r = rmax.max(node.rmax);
            if d2 >= r * r {
                continue;
            }
            if node.n_children == 0 {
                let mut shift = [0.0; D];
                for a in 0..D {
                    let l = space.period[a];
                    if l > 0.0 {
                        let gap = |s: f64| (node.lo[a] + s - hi[a]).max(lo[a] - node.hi[a] - s).max(0.0);
                        let best = [0.0, l, -l]
                            .into_iter()
                            .min_by(|x, y| gap(*x).total_cmp(&gap(*y)))
                            .expect("three images");
                        shift[a] = best;
                    }
                }
                out.push((k, shift));
            } else {
                // Push in reverse so that children pop in key order.
                for c in (node.first_child..node.first_child + node.n_children).rev() {
                    stack.push(c);
                }
            }
        }
    }
}

/// The box `lo..hi` reflected across the mirror planes in `image`.
fn reflect_box<const D: usize>(space: &Space<D>, lo: &[f64; D], hi: &[f64; D], image: u32) -> ([f64; D], [f64; D]) {
    let (a, b) = (space.image(lo, image), space.image(hi, image));
    (
        std::array::from_fn(|k| a[k].min(b[k])),
        std::array::from_fn(|k| a[k].max(b[k])),
    )
}

/// Appends the j in `range` with |x_i − (x_j + shift)| < max(R_i, R_j),
/// branch-free: each candidate is written, and kept only when it qualifies.
/// `xi` is particle i's position in `image`, where i's own image is a
/// neighbour unless it lies on the plane.
#[allow(clippy::too_many_arguments)]
#[inline]
fn push_within<const D: usize>(
    xi: &[f64; D],
    ri: f64,
    i: usize,
    image: u32,
    range: std::ops::Range<usize>,
    shift: &[f64; D],
    pos: &[[f64; D]],
    radius: &[f64],
    list: &mut Vec<u32>,
) {
    const CHUNK: usize = 64;
    let mut buf = [0u32; CHUNK];
    let (mut start, end) = (range.start, range.end);
    while start < end {
        let stop = end.min(start + CHUNK);
        let mut n = 0;
        for j in start..stop {
            let mut r2 = 0.0;
            for a in 0..D {
                let d = xi[a] - (pos[j][a] + shift[a]);
                r2 += d * d;
            }
            let r = ri.max(radius[j]);
            buf[n] = j as u32 | image << IMAGE_SHIFT;
            n += usize::from(r2 < r * r && (j != i || (image != 0 && r2 > 0.0)));
        }
        list.extend_from_slice(&buf[..n]);
        start = stop;
    }
}

impl<const D: usize> Node<D> {
    fn new(start: u32, end: u32) -> Self {
        Node {
            start,
            end,
            first_child: 0,
            n_children: 0,
            lo: [0.0; D],
            hi: [0.0; D],
            rmax: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute<const D: usize>(space: &Space<D>, pos: &[[f64; D]], r: &[f64]) -> Vec<Vec<u32>> {
        (0..pos.len())
            .map(|i| {
                std::iter::once(0)
                    .chain(space.images())
                    .flat_map(|image| {
                        (0..pos.len())
                            .filter(move |&j| {
                                let d = space.separation(&pos[i], &space.image(&pos[j], image));
                                let rr = r[i].max(r[j]);
                                let r2 = space::dot(&d, &d);
                                (j != i || image != 0) && r2 > 0.0 && r2 < rr * rr
                            })
                            .map(move |j| j as u32 | image << IMAGE_SHIFT)
                    })
                    .collect()
            })
            .collect()
    }

    fn check<const D: usize>(space: Space<D>, n: usize, seed: u64) {
        // Deterministic pseudo-random points and radii.
        let mut s = seed;
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let pos: Vec<[f64; D]> = (0..n).map(|_| std::array::from_fn(|_| rnd())).collect();
        let ids: Vec<u64> = (0..n as u64).collect();
        let order = morton_order(&pos, &ids);
        let pos: Vec<[f64; D]> = order.iter().map(|&i| pos[i as usize]).collect();
        let r: Vec<f64> = (0..n).map(|_| 0.05 + 0.1 * rnd()).collect();
        let mut tree = Tree::build(&pos);
        tree.refresh(&pos, &r);
        let nb = tree.neighbours(&space, &pos, &r);
        let expect = brute(&space, &pos, &r);
        for i in 0..n {
            assert_eq!(nb.of(i), expect[i].as_slice(), "particle {i}");
        }
    }

    #[test]
    fn a_stored_topology_gives_the_same_tree_and_bad_ones_are_refused() {
        let n = 400;
        let pos: Vec<[f64; 2]> = (0..n)
            .map(|i| [(i % 20) as f64 * 0.05, (i / 20) as f64 * 0.05])
            .collect();
        let ids: Vec<u64> = (0..n as u64).collect();
        let order = morton_order(&pos, &ids);
        let sorted: Vec<[f64; 2]> = order.iter().map(|&i| pos[i as usize]).collect();
        let built = Tree::build(&sorted);
        // Moved since the sort: a rebuild would differ, the stored one must not.
        let moved: Vec<[f64; 2]> = sorted.iter().map(|x| [x[0] + 0.3 * x[1] * x[1], x[1]]).collect();
        let mut restored = Tree::from_topology(&built.topology(), n).unwrap();
        assert_eq!(restored.topology(), built.topology());
        assert_eq!((&restored.leaves, &restored.groups), (&built.leaves, &built.groups));
        let r = vec![0.08; n];
        let mut original = built.clone();
        original.refresh(&moved, &r);
        restored.refresh(&moved, &r);
        let space = Space::<2>::open();
        let (a, b) = (
            original.neighbours(&space, &moved, &r),
            restored.neighbours(&space, &moved, &r),
        );
        for i in 0..n {
            assert_eq!(a.of(i), b.of(i));
        }
        let good = built.topology();
        let mut bad_root = good.clone();
        bad_root[1] -= 1;
        let mut cycle = good.clone();
        cycle[4 + 2] = 0;
        cycle[4 + 3] = 1;
        let mut gap = good.clone();
        gap[4] += 1;
        for (what, t, n) in [
            ("wrong count", &good[..good.len() - 1], n),
            ("root short", &bad_root[..], n),
            ("cycle", &cycle[..], n),
            ("children with a gap", &gap[..], n),
            ("other particle count", &good[..], n + 1),
        ] {
            assert!(Tree::<2>::from_topology(t, n).is_err(), "{what} accepted");
        }
    }

    #[test]
    fn neighbour_lists_match_brute_force_open_and_periodic() {
        check(Space::<1>::open(), 300, 1);
        check(Space::<2>::open(), 500, 2);
        check(Space::<3>::open(), 700, 3);
        check(
            Space::<2> {
                min: [0.0; 2],
                period: [1.0, 1.0],
                mirror: [None; 2],
            },
            500,
            4,
        );
        check(
            Space::<3> {
                min: [0.0; 3],
                period: [1.0, 0.0, 1.0],
                mirror: [None; 3],
            },
            700,
            5,
        );
    }

    #[test]
    fn neighbour_lists_see_mirror_images() {
        // The axis of an axisymmetric run, and two symmetry planes with a
        // periodic axis beside them.
        check(
            Space::<2> {
                min: [0.0; 2],
                period: [0.0; 2],
                mirror: [Some(0.0), None],
            },
            500,
            6,
        );
        check(
            Space::<3> {
                min: [0.0; 3],
                period: [0.0, 0.0, 1.0],
                mirror: [Some(0.0), Some(0.0), None],
            },
            700,
            7,
        );
        let (j, image) = entry(41 | 3 << IMAGE_SHIFT);
        assert_eq!((j, image), (41, 3));
    }

    #[test]
    fn every_particle_sits_in_exactly_one_leaf() {
        let pos: Vec<[f64; 2]> = (0..1000).map(|i| [(i % 37) as f64, (i / 37) as f64]).collect();
        let ids: Vec<u64> = (0..1000).collect();
        let order = morton_order(&pos, &ids);
        let pos: Vec<[f64; 2]> = order.iter().map(|&i| pos[i as usize]).collect();
        let tree = Tree::build(&pos);
        let mut covered = vec![0; pos.len()];
        for &l in &tree.leaves {
            let n = &tree.nodes[l as usize];
            assert!((n.end - n.start) as usize <= LEAF_SIZE);
            for i in n.start..n.end {
                covered[i as usize] += 1;
            }
        }
        assert!(covered.iter().all(|&c| c == 1));
    }
}
