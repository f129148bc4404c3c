//! Particle storage as structure of arrays. The integrator's state (what a
//! checkpoint must hold) is separated from what each step derives from it.

/// Evolved state: everything carried from one step to the next.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct State<const D: usize> {
    /// Stable for the whole run; snapshots are written in id order.
    pub id: Vec<u64>,
    pub body: Vec<u32>,
    pub material: Vec<u32>,
    pub mass: Vec<f64>,
    pub pos: Vec<[f64; D]>,
    pub vel: Vec<[f64; D]>,
    /// Specific internal energy.
    pub u: Vec<f64>,
    /// Mass density: summed each step (SSPH) or evolved (DISPH).
    pub rho: Vec<f64>,
    pub h: Vec<f64>,
    /// Time derivatives from the last force evaluation (used by the next kick).
    pub acc: Vec<[f64; D]>,
    pub du: Vec<f64>,
    pub drho: Vec<f64>,
    /// Largest pressure each particle has felt.
    pub peak_pressure: Vec<f64>,
}

/// Quantities derived from the state at each force evaluation.
#[derive(Clone, Debug, Default)]
pub struct Derived<const D: usize> {
    /// Predicted velocity, energy and density at the end of the drift.
    pub vel: Vec<[f64; D]>,
    pub u: Vec<f64>,
    pub rho: Vec<f64>,
    pub pressure: Vec<f64>,
    pub sound_speed: Vec<f64>,
    /// Scheme weight: the mass (SSPH) or Y = p^α ΔV (DISPH).
    pub weight: Vec<f64>,
    /// Kernel sum of the masses, ρ̄ (the areal density η in axisymmetric runs).
    pub rho_sum: Vec<f64>,
    /// Ring-kernel sum of the masses, the summed mass density of
    /// axisymmetric runs (0 in Cartesian runs, see `sph::geometry`).
    pub rho_rings: Vec<f64>,
    /// Kernel sum of the weights: ρ̄ (SSPH) or ȳ (DISPH).
    pub weight_sum: Vec<f64>,
    /// Grad-h coefficient c (see `sph::density`).
    pub grad_h: Vec<f64>,
    /// Scheme force coefficient P/w̄² (P/ρ² for SSPH, ȳ^(1/α−2) for DISPH).
    pub force_coef: Vec<f64>,
    pub div_v: Vec<f64>,
    pub curl_v: Vec<f64>,
    /// Artificial-viscosity limiter (Balsara 1995), 1 when off.
    pub av_limiter: Vec<f64>,
    /// Largest signal velocity over neighbours.
    pub v_signal: Vec<f64>,
    /// Neighbour search radius used for the current lists.
    pub search_radius: Vec<f64>,
    /// Neighbours inside the support H_i, the particle itself included.
    pub neighbour_count: Vec<u32>,
}

impl<const D: usize> State<D> {
    /// Becomes a copy of `other`, reusing its own allocations.
    pub fn copy_from(&mut self, other: &State<D>) {
        self.id.clone_from(&other.id);
        self.body.clone_from(&other.body);
        self.material.clone_from(&other.material);
        self.mass.clone_from(&other.mass);
        self.pos.clone_from(&other.pos);
        self.vel.clone_from(&other.vel);
        self.u.clone_from(&other.u);
        self.rho.clone_from(&other.rho);
        self.h.clone_from(&other.h);
        self.acc.clone_from(&other.acc);
        self.du.clone_from(&other.du);
        self.drho.clone_from(&other.drho);
        self.peak_pressure.clone_from(&other.peak_pressure);
    }

    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Reorders every array: element `k` becomes the old element `order[k]`.
    pub fn permute(&mut self, order: &[u32]) {
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            let new: Vec<T> = order.iter().map(|&i| v[i as usize]).collect();
            *v = new;
        }
        apply(&mut self.id, order);
        apply(&mut self.body, order);
        apply(&mut self.material, order);
        apply(&mut self.mass, order);
        apply(&mut self.pos, order);
        apply(&mut self.vel, order);
        apply(&mut self.u, order);
        apply(&mut self.rho, order);
        apply(&mut self.h, order);
        apply(&mut self.acc, order);
        apply(&mut self.du, order);
        apply(&mut self.drho, order);
        apply(&mut self.peak_pressure, order);
    }
}

impl<const D: usize> Derived<D> {
    pub fn resize(&mut self, n: usize) {
        self.vel.resize(n, [0.0; D]);
        self.neighbour_count.resize(n, 0);
        for v in [
            &mut self.u,
            &mut self.rho,
            &mut self.pressure,
            &mut self.sound_speed,
            &mut self.weight,
            &mut self.rho_sum,
            &mut self.rho_rings,
            &mut self.weight_sum,
            &mut self.grad_h,
            &mut self.force_coef,
            &mut self.div_v,
            &mut self.curl_v,
            &mut self.av_limiter,
            &mut self.v_signal,
            &mut self.search_radius,
        ] {
            v.resize(n, 0.0);
        }
    }
}

/// A per-particle value that travels between processes as whole 64-bit
/// words, bit for bit.
trait Words: Copy {
    const WORDS: usize;
    fn put(self, out: &mut Vec<u64>);
    fn get(w: &[u64]) -> Self;
}

impl Words for f64 {
    const WORDS: usize = 1;
    fn put(self, out: &mut Vec<u64>) {
        out.push(self.to_bits());
    }
    fn get(w: &[u64]) -> Self {
        f64::from_bits(w[0])
    }
}

impl Words for u64 {
    const WORDS: usize = 1;
    fn put(self, out: &mut Vec<u64>) {
        out.push(self);
    }
    fn get(w: &[u64]) -> Self {
        w[0]
    }
}

impl Words for u32 {
    const WORDS: usize = 1;
    fn put(self, out: &mut Vec<u64>) {
        out.push(u64::from(self));
    }
    fn get(w: &[u64]) -> Self {
        w[0] as u32
    }
}

impl<const D: usize> Words for [f64; D] {
    const WORDS: usize = D;
    fn put(self, out: &mut Vec<u64>) {
        out.extend(self.iter().map(|x| x.to_bits()));
    }
    fn get(w: &[u64]) -> Self {
        std::array::from_fn(|a| f64::from_bits(w[a]))
    }
}

/// Whole-particle copies between arrays and word buffers, for the
/// structures whose every field is per particle: what migration and halo
/// exchange move.
macro_rules! particle_records {
    ($t:ident, $($f:ident),+) => {
        impl<const D: usize> $t<D> {
            /// Words per particle in `push_record`.
            pub fn record_words() -> usize {
                0 $(+ words_of(&Self::default().$f))+
            }

            /// Appends particle `i`'s fields to `out`.
            pub fn push_record(&self, i: usize, out: &mut Vec<u64>) {
                $(self.$f[i].put(out);)+
            }

            /// Appends the particles stored in `words` (whole records).
            pub fn append_records(&mut self, words: &[u64]) {
                let n = Self::record_words();
                for r in words.chunks_exact(n) {
                    let mut at = 0;
                    $(
                        let v = Words::get(&r[at..]);
                        at += words_of(&self.$f);
                        self.$f.push(v);
                    )+
                    debug_assert_eq!(at, n);
                }
            }

            /// Appends particles `range` of `other`.
            pub fn append_range(&mut self, other: &Self, range: std::ops::Range<usize>) {
                $(self.$f.extend_from_slice(&other.$f[range.clone()]);)+
            }

            /// Particles `range` as a structure of their own.
            pub fn select(&self, range: std::ops::Range<usize>) -> Self {
                let mut out = Self::default();
                out.append_range(self, range);
                out
            }
        }
    };
}

/// Words per element of a field.
fn words_of<T: Words>(_: &[T]) -> usize {
    T::WORDS
}

particle_records!(
    State,
    id,
    body,
    material,
    mass,
    pos,
    vel,
    u,
    rho,
    h,
    acc,
    du,
    drho,
    peak_pressure
);

particle_records!(
    Derived,
    vel,
    u,
    rho,
    pressure,
    sound_speed,
    weight,
    rho_sum,
    rho_rings,
    weight_sum,
    grad_h,
    force_coef,
    div_v,
    curl_v,
    av_limiter,
    v_signal,
    search_radius,
    neighbour_count
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_carry_every_field_bit_for_bit() {
        let n = 5;
        let f = |i: usize, k: f64| f64::from_bits((k + i as f64).to_bits() ^ 1);
        let mut s = State::<3> {
            id: (0..n as u64).map(|i| 100 + i).collect(),
            body: (0..n as u32).collect(),
            material: (0..n as u32).map(|i| i % 2).collect(),
            ..State::default()
        };
        for i in 0..n {
            s.mass.push(f(i, 1.0));
            s.pos.push([f(i, 2.0), -0.0, f64::MIN_POSITIVE]);
            s.vel.push([f(i, 3.0), f(i, 4.0), f(i, 5.0)]);
            s.u.push(f(i, 6.0));
            s.rho.push(f(i, 7.0));
            s.h.push(f(i, 8.0));
            s.acc.push([f(i, 9.0), 1e300, -1e-300]);
            s.du.push(f(i, 10.0));
            s.drho.push(f(i, 11.0));
            s.peak_pressure.push(f(i, 12.0));
        }
        let mut d = Derived::<3>::default();
        d.resize(n);
        for i in 0..n {
            d.pressure[i] = f(i, 13.0);
            d.neighbour_count[i] = 40 + i as u32;
            d.curl_v[i] = f(i, 14.0);
        }
        let mut words = Vec::new();
        for i in [1, 3, 4] {
            s.push_record(i, &mut words);
        }
        assert_eq!(words.len(), 3 * State::<3>::record_words());
        let mut back = State::default();
        back.append_records(&words);
        let expect = State {
            id: vec![101, 103, 104],
            ..s.select(1..2)
        };
        assert_eq!(back.select(0..1), expect.select(0..1));
        assert_eq!(back.len(), 3);
        assert_eq!(back.pos[2][1].to_bits(), (-0.0f64).to_bits());
        assert_eq!(back.select(2..3), s.select(4..5));
        let mut dw = Vec::new();
        d.push_record(2, &mut dw);
        let mut dback = Derived::<3>::default();
        dback.append_records(&dw);
        assert_eq!(dback.neighbour_count, [42]);
        assert_eq!(dback.pressure[0].to_bits(), d.pressure[2].to_bits());
        assert_eq!(dback.curl_v[0].to_bits(), d.curl_v[2].to_bits());
        assert_eq!(dw.len(), Derived::<3>::record_words());
    }
}
