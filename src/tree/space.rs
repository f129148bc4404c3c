//! The simulation volume: per-axis periodic wrapping and minimum-image
//! separations. Open axes are vacuum.

/// Per-axis extent; `period[a] > 0` marks a periodic axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Space<const D: usize> {
    pub min: [f64; D],
    pub period: [f64; D],
}

impl<const D: usize> Space<D> {
    pub fn open() -> Self {
        Space {
            min: [0.0; D],
            period: [0.0; D],
        }
    }

    /// Separation x_i − x_j, by minimum image along periodic axes.
    #[inline(always)]
    pub fn separation(&self, xi: &[f64; D], xj: &[f64; D]) -> [f64; D] {
        let mut d = [0.0; D];
        for a in 0..D {
            let mut dx = xi[a] - xj[a];
            let l = self.period[a];
            if l > 0.0 {
                if dx > 0.5 * l {
                    dx -= l;
                } else if dx < -0.5 * l {
                    dx += l;
                }
            }
            d[a] = dx;
        }
        d
    }

    /// Maps a position back into the periodic box.
    #[inline]
    pub fn wrap(&self, x: &mut [f64; D]) {
        for a in 0..D {
            let l = self.period[a];
            if l > 0.0 {
                let lo = self.min[a];
                if x[a] < lo || x[a] >= lo + l {
                    x[a] = lo + (x[a] - lo).rem_euclid(l);
                    // rem_euclid can round up to exactly l.
                    if x[a] >= lo + l {
                        x[a] = lo;
                    }
                }
            }
        }
    }

    /// Smallest distance between two axis-aligned boxes along one axis,
    /// by minimum image where the axis is periodic.
    #[inline]
    pub fn gap(&self, axis: usize, alo: f64, ahi: f64, blo: f64, bhi: f64) -> f64 {
        let direct = (blo - ahi).max(alo - bhi).max(0.0);
        let l = self.period[axis];
        if l > 0.0 {
            let up = (blo + l - ahi).max(alo - bhi - l).max(0.0);
            let down = (blo - l - ahi).max(alo - bhi + l).max(0.0);
            direct.min(up).min(down)
        } else {
            direct
        }
    }
}

#[inline(always)]
pub fn dot<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        s += a[k] * b[k];
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_image_and_wrapping() {
        let s = Space::<2> {
            min: [-1.0, 0.0],
            period: [2.0, 0.0],
        };
        let d = s.separation(&[0.95, 0.5], &[-0.95, 0.1]);
        assert!((d[0] + 0.1).abs() < 1e-12 && (d[1] - 0.4).abs() < 1e-12);
        let mut x = [1.25, 7.0];
        s.wrap(&mut x);
        assert!((x[0] + 0.75).abs() < 1e-12 && x[1] == 7.0);
        let mut y = [-3.5, 0.0];
        s.wrap(&mut y);
        assert!((y[0] - 0.5).abs() < 1e-12);
        assert!((s.gap(0, 0.8, 0.9, -0.95, -0.9) - 0.15).abs() < 1e-12);
        assert_eq!(s.gap(1, 0.0, 1.0, 2.0, 3.0), 1.0);
    }
}
