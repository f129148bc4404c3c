//! Metrics for the hydrostatic square test (docs/references.md §11): a dense square in
//! pressure equilibrium with its surroundings must keep its shape and a uniform
//! pressure.

use super::errors::relative_scatter;

/// Pressure non-uniformity `σ_p / ⟨p⟩` (population standard deviation over mean).
pub fn pressure_scatter(p: &[f64]) -> f64 {
    relative_scatter(p)
}

/// Axis-aligned rectangle `[x0, x1] × [y0, y1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

impl Rect {
    /// The inner region of the standard square test, `[1/4, 3/4]²`.
    pub const SQUARE_TEST: Rect = Rect {
        x0: 0.25,
        x1: 0.75,
        y0: 0.25,
        y1: 0.75,
    };

    fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }

    fn area(&self) -> f64 {
        (self.x1 - self.x0) * (self.y1 - self.y0)
    }
}

/// Departure of the inner material from its initial square, as the area of the
/// symmetric difference between the region it occupies and `square`, divided by the
/// area of `square` (0 for a perfect square; 2 for a region that has moved away
/// entirely).
///
/// The occupied region is the union of the Voronoi cells of the inner particles,
/// evaluated on an `n_samples × n_samples` lattice of cell centres covering `square`
/// enlarged by half its size on every side: a sample point belongs to the region when
/// its nearest particle is an inner one. Unlike a convex hull this sees concave
/// deformation and needs no smoothing length; its resolution floor is about the
/// perimeter times half the particle spacing (a few per cent for ~64 particles per
/// side). Distances are not periodic, so the enlarged square should lie inside the box.
pub fn square_shape_error(x: &[f64], y: &[f64], is_inner: &[bool], square: Rect, n_samples: usize) -> f64 {
    let n = x.len();
    assert!(
        y.len() == n && is_inner.len() == n,
        "x, y and is_inner differ in length"
    );
    assert!(n > 0 && n_samples > 0, "need particles and samples");
    let (w, h) = (square.x1 - square.x0, square.y1 - square.y0);
    assert!(w > 0.0 && h > 0.0, "empty square");
    let domain = Rect {
        x0: square.x0 - 0.5 * w,
        x1: square.x1 + 0.5 * w,
        y0: square.y0 - 0.5 * h,
        y1: square.y1 + 0.5 * h,
    };
    let grid = BucketGrid::new(x, y, domain);
    let (dx, dy) = (2.0 * w / n_samples as f64, 2.0 * h / n_samples as f64);
    let mut mismatched = 0usize;
    for i in 0..n_samples {
        let px = domain.x0 + (i as f64 + 0.5) * dx;
        for j in 0..n_samples {
            let py = domain.y0 + (j as f64 + 0.5) * dy;
            let nearest = grid.nearest(x, y, px, py);
            if is_inner[nearest] != square.contains(px, py) {
                mismatched += 1;
            }
        }
    }
    mismatched as f64 * dx * dy / square.area()
}

/// Uniform bucket grid for nearest-particle queries.
struct BucketGrid {
    origin: (f64, f64),
    size: f64,
    nx: usize,
    ny: usize,
    start: Vec<usize>,
    items: Vec<usize>,
}

impl BucketGrid {
    /// Covers the particles' bounding box and `domain`, with about two particles per
    /// bucket.
    fn new(x: &[f64], y: &[f64], domain: Rect) -> Self {
        let fold = |v: &[f64], lo: f64, hi: f64| v.iter().fold((lo, hi), |(a, b), &c| (a.min(c), b.max(c)));
        let (x0, x1) = fold(x, domain.x0, domain.x1);
        let (y0, y1) = fold(y, domain.y0, domain.y1);
        let size = ((x1 - x0) * (y1 - y0) / (0.5 * x.len() as f64)).sqrt();
        let nx = (((x1 - x0) / size).ceil() as usize).max(1);
        let ny = (((y1 - y0) / size).ceil() as usize).max(1);
        let mut grid = Self {
            origin: (x0, y0),
            size,
            nx,
            ny,
            start: vec![0; nx * ny + 1],
            items: vec![0; x.len()],
        };
        // Counting sort of particles into buckets.
        let cells: Vec<usize> = x.iter().zip(y).map(|(&a, &b)| grid.cell(a, b)).collect();
        for &c in &cells {
            grid.start[c + 1] += 1;
        }
        for c in 0..nx * ny {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        for (i, &c) in cells.iter().enumerate() {
            grid.items[fill[c]] = i;
            fill[c] += 1;
        }
        grid
    }

    fn index(&self, v: f64, origin: f64, n: usize) -> usize {
        (((v - origin) / self.size).floor().max(0.0) as usize).min(n - 1)
    }

    fn cell(&self, x: f64, y: f64) -> usize {
        self.index(x, self.origin.0, self.nx) + self.nx * self.index(y, self.origin.1, self.ny)
    }

    /// Index of the particle nearest to `(px, py)`, searching rings of buckets outwards
    /// until no closer particle can exist (ring k lies at least (k − 1)·size away).
    fn nearest(&self, x: &[f64], y: &[f64], px: f64, py: f64) -> usize {
        let ci = self.index(px, self.origin.0, self.nx) as isize;
        let cj = self.index(py, self.origin.1, self.ny) as isize;
        let (mut best, mut best_d2) = (usize::MAX, f64::INFINITY);
        let max_ring = self.nx.max(self.ny) as isize;
        for k in 0..=max_ring {
            for j in (cj - k)..=(cj + k) {
                if j < 0 || j >= self.ny as isize {
                    continue;
                }
                let on_edge = j == cj - k || j == cj + k;
                let step = if on_edge || k == 0 { 1 } else { 2 * k as usize };
                for i in ((ci - k)..=(ci + k)).step_by(step) {
                    if i < 0 || i >= self.nx as isize {
                        continue;
                    }
                    let c = i as usize + self.nx * j as usize;
                    for &p in &self.items[self.start[c]..self.start[c + 1]] {
                        let d2 = (x[p] - px).powi(2) + (y[p] - py).powi(2);
                        if d2 < best_d2 {
                            (best, best_d2) = (p, d2);
                        }
                    }
                }
            }
            let reach = k as f64 * self.size;
            if best != usize::MAX && best_d2 <= reach * reach {
                break;
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Particles on an n × n lattice over the unit box, flagged by `inner`.
    fn lattice(n: usize, inner: impl Fn(f64, f64) -> bool) -> (Vec<f64>, Vec<f64>, Vec<bool>) {
        let (mut x, mut y, mut f) = (vec![], vec![], vec![]);
        for i in 0..n {
            for j in 0..n {
                let (a, b) = ((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
                x.push(a);
                y.push(b);
                f.push(inner(a, b));
            }
        }
        (x, y, f)
    }

    #[test]
    fn pressure_scatter_of_uniform_and_perturbed_fields() {
        assert_eq!(pressure_scatter(&[2.5; 100]), 0.0);
        let p: Vec<f64> = (0..100).map(|i| if i % 2 == 0 { 2.4 } else { 2.6 }).collect();
        assert!((pressure_scatter(&p) - 0.04).abs() < 1e-12);
    }

    #[test]
    fn initial_two_lattice_setup_is_almost_exact() {
        // Equal-mass set-up: ρ = 4 inside on spacing 1/128, ρ = 1 outside on 1/64.
        let (mut x, mut y, mut inner) = (vec![], vec![], vec![]);
        for i in 0..64 {
            for j in 0..64 {
                x.push(0.25 + (i as f64 + 0.5) / 128.0);
                y.push(0.25 + (j as f64 + 0.5) / 128.0);
                inner.push(true);
            }
        }
        let sq = Rect::SQUARE_TEST;
        for i in 0..64 {
            for j in 0..64 {
                let (a, b) = ((i as f64 + 0.5) / 64.0, (j as f64 + 0.5) / 64.0);
                if !sq.contains(a, b) {
                    x.push(a);
                    y.push(b);
                    inner.push(false);
                }
            }
        }
        let e = square_shape_error(&x, &y, &inner, sq, 256);
        // Voronoi edges sit ~1/512 outside the square edge: 4 · 0.5 · 0.002 / 0.25.
        assert!(e < 0.03, "{e}");
    }

    #[test]
    fn shifted_square() {
        // Shift by δ = 0.05 along x: symmetric difference 2 δ s, error 2δ/s = 0.2.
        let (x, y, f) = lattice(200, |a, b| (0.3..0.8).contains(&a) && (0.25..0.75).contains(&b));
        let e = square_shape_error(&x, &y, &f, Rect::SQUARE_TEST, 256);
        assert!((e - 0.2).abs() < 0.01, "{e}");
    }

    #[test]
    fn square_rotated_by_45_degrees() {
        // Same area, rotated about the centre: the overlap is a regular octagon of
        // area 2 tan(π/8) s², so the error is 2 (1 − 2 tan(π/8)) ≈ 0.343.
        let (x, y, f) = lattice(200, |a, b| (a - 0.5).abs() + (b - 0.5).abs() < 0.5 / 2f64.sqrt());
        let e = square_shape_error(&x, &y, &f, Rect::SQUARE_TEST, 256);
        let expected = 2.0 * (1.0 - 2.0 * (PI / 8.0).tan());
        assert!((e - expected).abs() < 0.01, "{e} vs {expected}");
    }

    #[test]
    fn square_rounded_into_a_disk() {
        // Disk of the square's area: it pokes out of each side by a circular segment
        // (half-chord distance h = s/2) and the corners are cut off by as much.
        let s = 0.5;
        let r = s / PI.sqrt();
        let (x, y, f) = lattice(200, |a, b| (a - 0.5).hypot(b - 0.5) < r);
        let e = square_shape_error(&x, &y, &f, Rect::SQUARE_TEST, 256);
        let h = 0.5 * s;
        let segment = r * r * (h / r).acos() - h * (r * r - h * h).sqrt();
        let expected = 8.0 * segment / (s * s);
        assert!((e - expected).abs() < 0.01, "{e} vs {expected}");
        // A perfect square on the same lattice.
        let (x, y, f) = lattice(200, |a, b| Rect::SQUARE_TEST.contains(a, b));
        assert!(square_shape_error(&x, &y, &f, Rect::SQUARE_TEST, 256) < 0.01);
    }
}
