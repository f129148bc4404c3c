//! Morton (Z-order) keys: interleaved cell coordinates, so that sorting by
//! key puts particles that are close in space close in memory.

/// Bits per axis: 63 in 1D, 32 in 2D, 21 in 3D.
pub const fn bits_per_axis(d: usize) -> u32 {
    match d {
        1 => 63,
        2 => 32,
        _ => 21,
    }
}

/// Key of a point given the bounding box origin and the inverse cell size.
#[inline]
pub fn key<const D: usize>(x: &[f64; D], origin: &[f64; D], inv_cell: f64) -> u64 {
    let bits = bits_per_axis(D);
    let max = (1u64 << bits) - 1;
    let mut cells = [0u64; D];
    for a in 0..D {
        let c = ((x[a] - origin[a]) * inv_cell).floor();
        cells[a] = if c <= 0.0 { 0 } else { (c as u64).min(max) };
    }
    interleave(&cells, bits)
}

fn interleave<const D: usize>(cells: &[u64; D], bits: u32) -> u64 {
    let mut k = 0u64;
    for b in (0..bits).rev() {
        for c in cells {
            k = (k << 1) | ((c >> b) & 1);
        }
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_interleave_bits_and_order_z_curve() {
        assert_eq!(interleave(&[0b11u64, 0b00], 2), 0b1010);
        assert_eq!(interleave(&[0b01u64, 0b10], 2), 0b0110);
        let o = [0.0, 0.0];
        let inv = (1u64 << 32) as f64;
        let a = key(&[0.1, 0.1], &o, inv);
        let b = key(&[0.6, 0.1], &o, inv);
        let c = key(&[0.1, 0.6], &o, inv);
        let d = key(&[0.6, 0.6], &o, inv);
        // x is the more significant bit of each level: (0,0) < (0,1) < (1,0) < (1,1).
        assert!(a < c && c < b && b < d);
        // Out-of-box points clamp to the edge cells instead of wrapping.
        assert_eq!(key(&[-1.0], &[0.0], 10.0), 0);
    }
}
