//! Lattice sites: cubic (per-axis spacing) and hexagonal close packing
//! (triangular in 2D, ABAB layers in 3D), anchored half a spacing from a
//! reference point so that bodies sharing the point line up.

use crate::config::LatticeKind;

/// Calls `f` with every site of the lattice inside the box `[lo, hi]`.
pub fn sites<const D: usize>(
    kind: LatticeKind,
    spacing: &[f64],
    anchor: &[f64; D],
    lo: &[f64; D],
    hi: &[f64; D],
    mut f: impl FnMut([f64; D]),
) {
    // Basis: per-axis steps and, for HCP, row and layer offsets.
    let s = spacing;
    let (step, hcp) = match (kind, D) {
        (LatticeKind::Hcp, 2) => ([s[0], s[0] * 3f64.sqrt() / 2.0, 0.0], true),
        (LatticeKind::Hcp, 3) => ([s[0], s[0] * 3f64.sqrt() / 2.0, s[0] * (2.0f64 / 3.0).sqrt()], true),
        _ => ([s[0], *s.get(1).unwrap_or(&s[0]), *s.get(2).unwrap_or(&s[0])], false),
    };
    let mut first = [0i64; D];
    let mut last = [0i64; D];
    for a in 0..D {
        // One extra row each side covers the HCP offsets.
        first[a] = ((lo[a] - anchor[a]) / step[a]).floor() as i64 - 1;
        last[a] = ((hi[a] - anchor[a]) / step[a]).ceil() as i64 + 1;
    }
    let mut idx = first;
    loop {
        let mut x = [0.0; D];
        for a in 0..D {
            x[a] = anchor[a] + idx[a] as f64 * step[a];
        }
        if hcp {
            let row = idx[1].rem_euclid(2) as f64;
            let layer = if D == 3 { idx[2].rem_euclid(2) as f64 } else { 0.0 };
            x[0] += 0.5 * s[0] * row + 0.5 * s[0] * layer;
            x[1] += s[0] * 3f64.sqrt() / 6.0 * layer;
        }
        if (0..D).all(|a| x[a] >= lo[a] && x[a] <= hi[a]) {
            f(x);
        }
        // Odometer over the index box.
        let mut a = 0;
        loop {
            if a == D {
                return;
            }
            idx[a] += 1;
            if idx[a] <= last[a] {
                break;
            }
            idx[a] = first[a];
            a += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubic_sites_fill_a_box_at_half_spacing_offsets() {
        let mut pts = Vec::new();
        sites::<2>(
            LatticeKind::Cubic,
            &[0.25, 0.5],
            &[0.125, 0.25],
            &[0.0, 0.0],
            &[1.0, 1.0],
            |x| pts.push(x),
        );
        assert_eq!(pts.len(), 8);
        assert!(pts.contains(&[0.125, 0.25]) && pts.contains(&[0.875, 0.75]));
    }

    #[test]
    fn hcp_density_matches_its_site_volume() {
        for (d, factor) in [(2usize, 3f64.sqrt() / 2.0), (3, 1.0 / 2f64.sqrt())] {
            let mut n = 0usize;
            let s = 0.05;
            if d == 2 {
                sites::<2>(LatticeKind::Hcp, &[s], &[0.0; 2], &[0.0; 2], &[1.0; 2], |_| n += 1);
            } else {
                sites::<3>(LatticeKind::Hcp, &[s], &[0.0; 3], &[0.0; 3], &[1.0; 3], |_| n += 1);
            }
            let expected = 1.0 / (s.powi(d as i32) * factor);
            assert!((n as f64 / expected - 1.0).abs() < 0.12, "{d}D: {n} vs {expected}");
        }
    }
}
