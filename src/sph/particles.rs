//! Particle storage as structure of arrays. The integrator's state (what a
//! checkpoint must hold) is separated from what each step derives from it;
//! each field is declared once (`sph::arrays`).

use super::arrays::particle_arrays;

particle_arrays! {
    /// Evolved state: everything carried from one step to the next, and
    /// what a checkpoint holds (each field's dataset named after `=>`).
    #[derive(Clone, Debug, Default, PartialEq)]
    checkpointed struct State {
        /// Stable for the whole run; snapshots are written in id order.
        id: u64 => "ParticleIDs",
        body: u32 => "BodyID",
        material: u32 => "MaterialID",
        mass: f64 => "Masses",
        pos: [f64; D] => "Coordinates",
        vel: [f64; D] => "Velocities",
        /// Specific internal energy.
        u: f64 => "InternalEnergy",
        /// Mass density: summed each step (SSPH) or evolved (DISPH).
        rho: f64 => "Density",
        h: f64 => "SmoothingLength",
        /// Time derivatives from the last force evaluation (used by the next kick).
        acc: [f64; D] => "Acceleration",
        du: f64 => "InternalEnergyRate",
        drho: f64 => "DensityRate",
        ;
        /// The fields the scene's physics modules declare, each its own dataset.
        modules columns
    }
}

particle_arrays! {
    /// Quantities derived from the state at each force evaluation.
    #[derive(Clone, Debug, Default)]
    struct Derived {
        /// Predicted velocity, energy and density at the end of the drift.
        vel: [f64; D],
        u: f64,
        rho: f64,
        pressure: f64,
        sound_speed: f64,
        /// Scheme weight: the mass (SSPH) or Y = p^α ΔV (DISPH).
        weight: f64,
        /// Kernel sum of the masses, ρ̄ (the areal density η in axisymmetric runs).
        rho_sum: f64,
        /// Ring-kernel sum of the masses, the summed mass density of
        /// axisymmetric runs (0 in Cartesian runs, see `sph::geometry`).
        rho_rings: f64,
        /// Kernel sum of the weights: ρ̄ (SSPH) or ȳ (DISPH).
        weight_sum: f64,
        /// Grad-h coefficient c (see `sph::density`).
        grad_h: f64,
        /// Scheme force coefficient P/w̄² (P/ρ² for SSPH, ȳ^(1/α−2) for DISPH).
        force_coef: f64,
        div_v: f64,
        curl_v: f64,
        /// Artificial-viscosity limiter (Balsara 1995), 1 when off.
        av_limiter: f64,
        /// Largest signal velocity over neighbours.
        v_signal: f64,
        /// Neighbour search radius used for the current lists.
        search_radius: f64,
        /// Neighbours inside the support H_i, the particle itself included.
        neighbour_count: u32,
        ;
        /// The modules' evolved fields, predicted like `u` and `rho`.
        modules columns
    }
}

impl<const D: usize> State<D> {
    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::arrays::{ColumnSpec, Parity};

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
        }
        // A module's field of two components, as strength's would be.
        let spec = ColumnSpec {
            name: "pair",
            dataset: "Pair",
            width: 2,
            initial: 0.0,
            unit: "Pa",
            snapshot: false,
            rate: None,
            parity: Parity::Even,
        };
        s.columns.declare(spec, n);
        for (k, v) in s.columns.get_mut("pair").iter_mut().enumerate() {
            *v = f(k, 12.0);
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
        // A word per scalar, three per vector, two for the module's field.
        assert_eq!(words.len(), 3 * (9 + 3 * 3 + 2));
        assert_eq!(words.len(), 3 * s.record_words());
        let mut back = s.empty_like();
        back.append_records(&words);
        let expect = State {
            id: vec![101, 103, 104],
            ..s.select(1..2)
        };
        assert_eq!(back.select(0..1), expect.select(0..1));
        assert_eq!(back.len(), 3);
        assert_eq!(back.pos[2][1].to_bits(), (-0.0f64).to_bits());
        assert_eq!(back.select(2..3), s.select(4..5));
        assert_eq!(back.columns.get("pair")[4..].to_vec(), [f(8, 12.0), f(9, 12.0)]);
        // The curve order moves a module's field with its particle.
        let mut r = s.clone();
        r.permute(&[4, 3, 2, 1, 0]);
        assert_eq!(r.columns.get("pair")[..2].to_vec(), [f(8, 12.0), f(9, 12.0)]);
        assert_eq!(r.select(0..1), s.select(4..5));
        let mut dw = Vec::new();
        d.push_record(2, &mut dw);
        let mut dback = Derived::<3>::default();
        dback.append_records(&dw);
        assert_eq!(dback.neighbour_count, [42]);
        assert_eq!(dback.pressure[0].to_bits(), d.pressure[2].to_bits());
        assert_eq!(dback.curl_v[0].to_bits(), d.curl_v[2].to_bits());
        assert_eq!(dw.len(), d.record_words());
    }
}
