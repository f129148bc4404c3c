//! An exact accumulator of f64 terms: every finite double is an integer
//! multiple of 2^-1074, so a long fixed-point integer holds any sum of
//! them without rounding. Integer addition is associative, so the total
//! is the same whatever the order of the terms and however they are split
//! among threads or processes; it is rounded to a double once, at the end.
//! This is what makes a global sum independent of the thread count and,
//! for distributed runs, of the rank count.

/// Bits per limb; limbs are i64 so that many additions need no carry.
const LIMB_BITS: u32 = 32;
/// Bit 0 of limb 0 weighs 2^-1074 (the smallest subnormal); 2098 bits
/// reach past the largest double, and the spare limbs hold the carries of
/// up to 2^64 terms of the largest magnitude.
const LIMBS: usize = 2098 / LIMB_BITS as usize + 4;
/// Additions between carry propagations: each adds less than 2^32 to a
/// limb, so 2^30 of them keep every limb far from overflow.
const NORMALISE_EVERY: u32 = 1 << 30;

#[derive(Clone, Debug)]
pub struct ExactSum {
    limbs: [i64; LIMBS],
    pending: u32,
    /// Infinite and NaN terms, summed as doubles (the result is not finite).
    special: f64,
}

impl Default for ExactSum {
    fn default() -> Self {
        ExactSum {
            limbs: [0; LIMBS],
            pending: 0,
            special: 0.0,
        }
    }
}

impl ExactSum {
    pub fn add(&mut self, x: f64) {
        if !x.is_finite() {
            self.special += x;
            return;
        }
        if x == 0.0 {
            return;
        }
        let bits = x.to_bits();
        let biased = ((bits >> 52) & 0x7ff) as u32;
        let fraction = bits & ((1u64 << 52) - 1);
        // x = ±m · 2^(p − 1074) with p the position of m's lowest bit.
        let (m, p) = if biased == 0 {
            (fraction, 0)
        } else {
            (fraction | 1 << 52, biased - 1)
        };
        let sign = if x < 0.0 { -1 } else { 1 };
        let (k, o) = ((p / LIMB_BITS) as usize, p % LIMB_BITS);
        let wide = u128::from(m) << o;
        for (j, limb) in self.limbs[k..k + 3].iter_mut().enumerate() {
            let digit = ((wide >> (LIMB_BITS as usize * j)) & 0xffff_ffff) as i64;
            *limb += sign * digit;
        }
        self.pending += 1;
        if self.pending >= NORMALISE_EVERY {
            self.normalise();
        }
    }

    /// The accumulator as words (normalised limbs, then the special
    /// terms' bits), to send to another process.
    pub fn to_words(&self) -> Vec<u64> {
        let mut n = self.clone();
        n.normalise();
        n.limbs.iter().map(|&l| l as u64).chain([n.special.to_bits()]).collect()
    }

    /// The accumulator that `to_words` gave.
    pub fn from_words(words: &[u64]) -> Self {
        let mut s = ExactSum::default();
        for (l, &w) in s.limbs.iter_mut().zip(words) {
            *l = w as i64;
        }
        s.special = f64::from_bits(words[LIMBS]);
        s
    }

    /// Adds another accumulator's terms, exactly.
    pub fn merge(&mut self, other: &ExactSum) {
        self.normalise();
        let mut other = other.clone();
        other.normalise();
        for (a, b) in self.limbs.iter_mut().zip(&other.limbs) {
            *a += b;
        }
        self.special += other.special;
        self.normalise();
    }

    /// Carries so that every limb but the last lies in [0, 2^32).
    fn normalise(&mut self) {
        let mut carry = 0i64;
        for limb in self.limbs.iter_mut().take(LIMBS - 1) {
            let v = *limb + carry;
            carry = v >> LIMB_BITS;
            *limb = v & 0xffff_ffff;
        }
        self.limbs[LIMBS - 1] += carry;
        self.pending = 0;
    }

    /// The sum, rounded to the nearest double (once, except in the
    /// subnormal range, where it may be rounded twice; the result is the
    /// same for any order of the terms either way).
    pub fn value(&self) -> f64 {
        if self.special != 0.0 || self.special.is_nan() {
            return self.special;
        }
        let mut n = self.clone();
        n.normalise();
        let negative = n.limbs[LIMBS - 1] < 0;
        if negative {
            // Two's complement over the limbs: invert the digits, add one.
            let mut carry = 1i64;
            for limb in n.limbs.iter_mut() {
                let v = (!*limb & 0xffff_ffff) + carry;
                carry = v >> LIMB_BITS;
                *limb = v & 0xffff_ffff;
            }
        }
        let Some(top) = n.limbs.iter().rposition(|&l| l != 0) else {
            return 0.0;
        };
        // The top three limbs, with the rest as a sticky bit, round as the
        // whole number does.
        let lo = top.saturating_sub(2);
        let mut head: u128 = 0;
        for k in (lo..=top).rev() {
            head = head << LIMB_BITS | n.limbs[k] as u128;
        }
        if n.limbs[..lo].iter().any(|&l| l != 0) {
            head |= 1;
        }
        let scale = LIMB_BITS as i32 * lo as i32 - 1074;
        // 2^scale in two factors, so that neither over- nor underflows.
        let half = scale / 2;
        let magnitude = head as f64 * 2f64.powi(half) * 2f64.powi(scale - half);
        if negative {
            -magnitude
        } else {
            magnitude
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sum(terms: &[f64]) -> f64 {
        let mut s = ExactSum::default();
        terms.iter().for_each(|&x| s.add(x));
        s.value()
    }

    #[test]
    fn sums_are_exact_where_doubles_lose_everything() {
        assert_eq!(sum(&[1e308, 1.0, -1e308]), 1.0);
        assert_eq!(sum(&[1e-300, 1e300, -1e300]), 1e-300);
        // The three doubles sum to exactly 2^-55; in order, doubles give 2^-54.
        assert_eq!(sum(&[0.1, 0.2, -0.3]), 2f64.powi(-55));
        assert_eq!(0.1 + 0.2 - 0.3, 2f64.powi(-54));
        assert_eq!(
            sum(&[f64::MIN_POSITIVE / 4.0, f64::MIN_POSITIVE / 4.0]),
            f64::MIN_POSITIVE / 2.0
        );
        assert_eq!(sum(&[-2.5, -0.5]), -3.0);
        assert_eq!(sum(&[]), 0.0);
        assert!(sum(&[1.0, f64::NAN]).is_nan());
        assert_eq!(sum(&[1.0, f64::INFINITY]), f64::INFINITY);
        assert_eq!(sum(&[f64::MAX, f64::MAX, -f64::MAX]), f64::MAX);
    }

    #[test]
    fn the_total_is_the_same_for_any_order_and_split() {
        let mut s = 12345u64;
        let terms: Vec<f64> = (0..20_000)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let u = (s >> 11) as f64 / (1u64 << 53) as f64;
                (u - 0.3) * 10f64.powi((s % 40) as i32 - 20)
            })
            .collect();
        let forward = sum(&terms);
        let mut reversed = terms.clone();
        reversed.reverse();
        assert_eq!(forward.to_bits(), sum(&reversed).to_bits());
        for parts in [2, 3, 7] {
            let mut total = ExactSum::default();
            for chunk in terms.chunks(terms.len().div_ceil(parts)) {
                let mut part = ExactSum::default();
                chunk.iter().for_each(|&x| part.add(x));
                // As another process would send it.
                total.merge(&ExactSum::from_words(&part.to_words()));
            }
            assert_eq!(forward.to_bits(), total.value().to_bits(), "{parts} parts");
        }
        // Correctly rounded: the exact sum of integers-scaled terms.
        let ints: Vec<f64> = (0..1000).map(|i| ((i * 7919) % 1000) as f64 - 499.5).collect();
        let exact: i64 = ints.iter().map(|x| (2.0 * x) as i64).sum();
        assert_eq!(sum(&ints), exact as f64 / 2.0);
    }
}
