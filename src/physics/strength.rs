//! Material strength: elastic–perfectly-plastic solids (Wilkins 1964) in
//! the SPH form of Libersky & Petschek (1991), in one dimension (uniaxial
//! strain). The stress is σ = −P + S with the deviatoric stress
//! S = diag(S_xx, −S_xx/2, −S_xx/2), evolved by Hooke's law,
//!   dS_xx/dt = 2G (ε̇_xx − ε̇_kk/3) = (4/3) G ∂v_x/∂x,
//! and returned radially to the von Mises surface √(3 J₂) = (3/2)|S_xx| ≤ Y
//! after each step and on the predicted state before the force pass. Its
//! pair term adds the deviatoric part of
//!   dv_i/dt = Σ_j m_j (σ_i/ρ_i² + σ_j/ρ_j²) ∇_i W̄_ij,
//!   du_i/dt = −(σ_i/ρ_i²) Σ_j m_j v_ij · ∇_i W̄_ij
//! to the scheme's pressure terms, with W̄ the mean of the kernels at h_i
//! and h_j, so the work of the stress on the flow is the heating exactly.
//! Elastic waves run at c_L² = c² + 4G/(3ρ), which the module sets as the
//! sound speed: the time step and the viscosity see it.

use super::viscosity::{Viscosity, ViscousFields};
use super::{ForceTerm, Module, Pair, PairSums, StepEnd};
use crate::config::Material;
use crate::sph::arrays::ColumnSpec;
use crate::sph::particles::{Derived, State};
use rayon::prelude::*;

/// S_xx (Pa): evolved, and predicted by the integrator.
const STRESS: ColumnSpec = ColumnSpec {
    name: "deviatoric_stress",
    dataset: "DeviatoricStress",
    width: 1,
    initial: 0.0,
    unit: "Pa",
    snapshot: true,
    rate: Some(RATE.name),
};

/// dS_xx/dt (Pa/s) from the last force evaluation.
const RATE: ColumnSpec = ColumnSpec {
    name: "deviatoric_stress_rate",
    dataset: "DeviatoricStressRate",
    width: 1,
    initial: 0.0,
    unit: "Pa/s",
    snapshot: false,
    rate: None,
};

/// The equivalent plastic strain accumulated since the start.
const PLASTIC: ColumnSpec = ColumnSpec {
    name: "plastic_strain",
    dataset: "PlasticStrain",
    width: 1,
    initial: 0.0,
    unit: "",
    snapshot: true,
    rate: None,
};

/// Shear modulus G and the bound 2Y/3 on |S_xx| of one material.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Elastic {
    shear_modulus: f64,
    bound: f64,
}

/// The strength of the scene's materials, indexed by `MaterialID`; a
/// fluid has G = 0 and holds no deviatoric stress.
#[derive(Clone, Debug)]
pub struct Strength {
    materials: Vec<Elastic>,
}

impl Strength {
    /// The module for `materials`, if any of them has strength.
    pub fn new(materials: &[Material]) -> Option<Self> {
        let elastic = |m: &Material| {
            m.strength.as_ref().map_or(Elastic::default(), |s| Elastic {
                shear_modulus: s.shear_modulus,
                bound: 2.0 / 3.0 * s.yield_model.stress(),
            })
        };
        materials.iter().any(|m| m.strength.is_some()).then(|| Strength {
            materials: materials.iter().map(elastic).collect(),
        })
    }

    /// The material of `material`'s index.
    fn of(&self, material: u32) -> Elastic {
        self.materials[material as usize]
    }

    /// `stress` returned to the yield surface of `material`; the excess
    /// |S| − 2Y/3 it had beyond it.
    #[inline]
    fn returned(&self, material: u32, stress: &mut f64) -> f64 {
        let bound = self.of(material).bound;
        let excess = stress.abs() - bound;
        if excess > 0.0 {
            *stress = bound.copysign(*stress);
            return excess;
        }
        0.0
    }
}

impl<const D: usize> Module<D> for Strength {
    fn name(&self) -> &'static str {
        "strength"
    }

    fn columns(&self) -> &'static [ColumnSpec] {
        &[STRESS, RATE, PLASTIC]
    }

    /// The predicted stress on the yield surface, and the longitudinal
    /// sound speed.
    fn after_density(&self, s: &State<D>, d: &mut Derived<D>) {
        let stress = d.columns.get_mut(STRESS.name);
        (stress, &s.material[..]).into_par_iter().for_each(|(x, &m)| {
            self.returned(m, x);
        });
        (&mut d.sound_speed, &d.rho, &s.material)
            .into_par_iter()
            .for_each(|(c, rho, &m)| {
                let g = self.of(m).shear_modulus;
                *c = (*c * *c + 4.0 / 3.0 * g / rho).sqrt();
            });
    }

    /// Hooke's law: dS_xx/dt = (4/3) G ∇·v.
    fn after_forces(&self, s: &mut State<D>, d: &Derived<D>) {
        let material = &s.material;
        (s.columns.get_mut(RATE.name), &d.div_v[..], &material[..])
            .into_par_iter()
            .for_each(|(r, div, &m)| *r = 4.0 / 3.0 * self.of(m).shear_modulus * div);
    }

    /// The radial return, and the plastic strain (|S| − 2Y/3)/(2G) it took.
    fn after_step(&self, s: &mut State<D>, _d: &Derived<D>, _step: &mut StepEnd) {
        let (stress, plastic) = s.columns.two_mut(STRESS.name, PLASTIC.name);
        (stress, plastic, &s.material[..])
            .into_par_iter()
            .for_each(|(x, p, &m)| {
                let excess = self.returned(m, x);
                if excess > 0.0 {
                    *p += excess / (2.0 * self.of(m).shear_modulus);
                }
            });
    }
}

/// The force pass's term of a scene with strength: the artificial
/// viscosity and the deviatoric stress.
#[derive(Clone, Copy, Debug)]
pub struct Solid {
    pub viscosity: Viscosity,
}

/// What the solid's term reads of each particle.
pub struct SolidFields<'a> {
    viscous: ViscousFields<'a>,
    mass: &'a [f64],
    rho: &'a [f64],
    /// The predicted S_xx.
    stress: &'a [f64],
}

impl ForceTerm for Solid {
    type Fields<'a> = SolidFields<'a>;

    fn fields<'a, const D: usize>(&self, s: &'a State<D>, d: &'a Derived<D>, rings: bool) -> SolidFields<'a> {
        SolidFields {
            viscous: ForceTerm::fields(&self.viscosity, s, d, rings),
            mass: &s.mass,
            rho: &d.rho,
            stress: d.columns.get(STRESS.name),
        }
    }

    #[inline(always)]
    fn pair(&self, f: &SolidFields, p: &Pair, sums: &mut PairSums) -> f64 {
        let viscous = self.viscosity.pair(&f.viscous, p, sums);
        let (i, j) = (p.i, p.j);
        let si = f.stress[i] / (f.rho[i] * f.rho[i]);
        let sj = f.stress[j] / (f.rho[j] * f.rho[j]);
        let g = 0.5 * (p.gi + p.gj);
        sums.du -= si * f.mass[j] * p.vdotr * g;
        viscous - f.mass[j] * (si + sj) * g
    }
}
