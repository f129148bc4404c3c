//! The simulation volume: per-axis periodic wrapping and minimum-image
//! separations, and mirror planes whose images the particles see. Open
//! axes are vacuum.

/// Per-axis extent; `period[a] > 0` marks a periodic axis, `mirror[a]` a
/// symmetry plane with the particles on its upper side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Space<const D: usize> {
    pub min: [f64; D],
    pub period: [f64; D],
    pub mirror: [Option<f64>; D],
}

impl<const D: usize> Space<D> {
    pub fn open() -> Self {
        Space {
            min: [0.0; D],
            period: [0.0; D],
            mirror: [None; D],
        }
    }

    /// Bit `a` set for each mirror axis `a`; an image is named by the
    /// subset of these axes it is reflected across.
    #[inline]
    pub fn mirror_axes(&self) -> u32 {
        (0..D).filter(|&a| self.mirror[a].is_some()).fold(0, |m, a| m | 1 << a)
    }

    /// The images other than the particle itself: every non-empty subset
    /// of the mirror axes, in increasing order.
    pub fn images(&self) -> impl Iterator<Item = u32> {
        let axes = self.mirror_axes();
        (1..=axes).filter(move |m| m & !axes == 0)
    }

    /// `x` reflected across the mirror planes of the axes in `image`.
    #[inline(always)]
    pub fn image(&self, x: &[f64; D], image: u32) -> [f64; D] {
        let mut y = *x;
        if image != 0 {
            for a in 0..D {
                if image & 1 << a != 0 {
                    if let Some(p) = self.mirror[a] {
                        y[a] = 2.0 * p - x[a];
                    }
                }
            }
        }
        y
    }

    /// A vector (velocity, separation) as seen in the image `image`.
    #[inline(always)]
    pub fn image_vector(v: &[f64; D], image: u32) -> [f64; D] {
        let mut w = *v;
        if image != 0 {
            for a in 0..D {
                if image & 1 << a != 0 {
                    w[a] = -v[a];
                }
            }
        }
        w
    }

    /// Reflects a particle that has crossed a mirror plane back to its
    /// upper side, with its velocity and acceleration; the mask of the
    /// axes it was reflected along (0 if none).
    #[inline]
    pub fn reflect(&self, x: &mut [f64; D], v: &mut [f64; D], acc: &mut [f64; D]) -> u32 {
        let mut mask = 0;
        for a in 0..D {
            if let Some(p) = self.mirror[a] {
                if x[a] < p {
                    x[a] = 2.0 * p - x[a];
                    v[a] = -v[a];
                    acc[a] = -acc[a];
                    mask |= 1 << a;
                }
            }
        }
        mask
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
            mirror: [None; 2],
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

    #[test]
    fn mirror_images_and_reflection() {
        let s = Space::<3> {
            min: [0.0; 3],
            period: [0.0; 3],
            mirror: [Some(1.0), None, Some(-2.0)],
        };
        assert_eq!(s.images().collect::<Vec<_>>(), vec![1, 4, 5]);
        assert_eq!(s.image(&[1.5, 3.0, -1.0], 5), [0.5, 3.0, -3.0]);
        assert_eq!(Space::<3>::image_vector(&[1.0, 2.0, 3.0], 4), [1.0, 2.0, -3.0]);
        let (mut x, mut v, mut a) = ([0.75, 0.0, -1.0], [-1.0, 1.0, 1.0], [2.0, 0.0, 0.0]);
        assert_eq!(s.reflect(&mut x, &mut v, &mut a), 1);
        assert_eq!((x, v, a), ([1.25, 0.0, -1.0], [1.0, 1.0, 1.0], [-2.0, 0.0, 0.0]));
        assert_eq!(Space::<2>::open().images().count(), 0);
    }
}
