//! Material strength: elastic–perfectly-plastic solids (Wilkins 1964) in
//! the SPH form of Libersky & Petschek (1991) and Gray, Monaghan & Swift
//! (2001). The stress is σ = −P I + S, with the deviatoric stress S evolved
//! by Hooke's law with the Jaumann rate,
//!   dS/dt = 2G (ε̇ − tr(ε̇) I/3) + Ω S − S Ω,
//! ε̇ and Ω the symmetric and antisymmetric parts of the velocity gradient
//! (`sph::density::VELOCITY_GRADIENT`), and returned radially to the von
//! Mises surface √(3 J₂) ≤ Y after each step and on the predicted state
//! before the force pass. In 1D (uniaxial strain) S = diag(S_xx, −S_xx/2,
//! −S_xx/2) and dS_xx/dt = (4/3) G ∂v_x/∂x; in 2D, plane strain (ε̇_zz = 0)
//! or, for rings, (r, z) with the hoop rate ε̇_θθ = v_r/r and the hoop
//! stress (Petschek & Libersky 1993; `Strength::hoop_stress`). Across a
//! mirror plane S's shear components change sign (`Parity::Tensor`).
//! Its pair term adds the deviatoric part of
//!   dv_i/dt = Σ_j m_j (σ_i/ρ_i² + σ_j/ρ_j²) · ∇_i W̄_ij,
//!   du_i/dt = −Σ_j m_j (σ_i/ρ_i²) : (v_ij ⊗ ∇_i W̄_ij)
//! to the scheme's pressure terms, with W̄ the mean of the kernels at h_i
//! and h_j, so the work of the stress on the flow is the heating exactly.
//! Elastic waves run at c_L² = c² + 4G/(3ρ), which the module sets as the
//! sound speed: the time step and the viscosity see it.

use super::viscosity::{Viscosity, ViscousFields};
use super::{ForceTerm, Module, Pair, PairSums, StepEnd};
use crate::config::{JohnsonCook, Material, Yield};
use crate::sph::arrays::{ColumnSpec, Parity};
use crate::sph::density::VELOCITY_GRADIENT;
use crate::sph::particles::{Derived, State};
use rayon::prelude::*;

/// The components of S a particle holds in D dimensions
/// (`tensor::unpack`): S_xx in 1D; S_xx, S_yy, S_xy in 2D; S_xx, S_yy,
/// S_xy, S_xz, S_yz in 3D. S_zz = −S_xx − S_yy keeps S traceless.
const fn components(dimensions: usize) -> usize {
    match dimensions {
        1 => 1,
        2 => 3,
        _ => 5,
    }
}

/// The (a, b) of each component: reflection across a mirror plane flips
/// the shear components that cross it (`Parity::Tensor`).
const fn parity(dimensions: usize) -> Parity {
    Parity::Tensor(match dimensions {
        1 => &[(0, 0)],
        2 => &[(0, 0), (1, 1), (0, 1)],
        _ => &[(0, 0), (1, 1), (0, 1), (0, 2), (1, 2)],
    })
}

/// S (Pa): evolved, and predicted by the integrator.
const fn stress(dimensions: usize) -> ColumnSpec {
    ColumnSpec {
        name: "deviatoric_stress",
        dataset: "DeviatoricStress",
        width: components(dimensions),
        initial: 0.0,
        unit: "Pa",
        snapshot: true,
        rate: Some(rate(dimensions).name),
        parity: parity(dimensions),
    }
}

/// dS/dt (Pa/s) from the last force evaluation.
const fn rate(dimensions: usize) -> ColumnSpec {
    ColumnSpec {
        name: "deviatoric_stress_rate",
        dataset: "DeviatoricStressRate",
        width: components(dimensions),
        initial: 0.0,
        unit: "Pa/s",
        snapshot: false,
        rate: None,
        parity: parity(dimensions),
    }
}

/// The equivalent plastic strain accumulated since the start.
const PLASTIC: ColumnSpec = ColumnSpec {
    name: "plastic_strain",
    dataset: "PlasticStrain",
    width: 1,
    initial: 0.0,
    unit: "",
    snapshot: true,
    rate: None,
    parity: Parity::Even,
};

/// ∂v_a/∂x_b of the evaluation, which 1D takes from ∇·v.
const fn gradient(dimensions: usize) -> ColumnSpec {
    ColumnSpec {
        name: VELOCITY_GRADIENT,
        dataset: "VelocityGradient",
        width: dimensions * dimensions,
        initial: 0.0,
        unit: "1/s",
        snapshot: false,
        rate: None,
        parity: Parity::Even,
    }
}

const STRESS: ColumnSpec = stress(1);
const RATE: ColumnSpec = rate(1);
const COLUMNS: [&[ColumnSpec]; 3] = [
    &[stress(1), rate(1), PLASTIC],
    &[stress(2), rate(2), PLASTIC],
    &[stress(3), rate(3), PLASTIC],
];
const DERIVED: [&[ColumnSpec]; 3] = [&[], &[gradient(2)], &[gradient(3)]];

/// The yield stress of one material.
#[derive(Clone, Debug, Default, PartialEq)]
enum Flow {
    /// A constant Y (von Mises); 0 for a fluid.
    #[default]
    Constant,
    JohnsonCook(JohnsonCook),
}

/// Shear modulus G, yield stress Y (the initial one for Johnson–Cook) and
/// flow stress of one material.
#[derive(Clone, Debug, Default, PartialEq)]
struct Elastic {
    shear_modulus: f64,
    yield_stress: f64,
    flow: Flow,
}

/// The strength of the scene's materials, indexed by `MaterialID`; a
/// fluid has G = 0 and holds no deviatoric stress.
#[derive(Clone, Debug)]
pub struct Strength {
    materials: Vec<Elastic>,
    /// (r, z): the hoop strain rate v_r/r and the hoop stress enter.
    axisymmetric: bool,
}

/// What the yield stress of a particle depends on besides its material.
struct Local<'a> {
    plastic: f64,
    u: f64,
    /// ∇·v in 1D, the velocity gradient in 2D and 3D.
    div: f64,
    gradient: &'a [f64],
    /// The out-of-plane strain rate: v_r/r in (r, z), else 0.
    hoop: f64,
}

impl Strength {
    /// The module for `materials`, if any of them has strength, in
    /// Cartesian or `axisymmetric` (r, z) geometry.
    pub fn new(materials: &[Material], axisymmetric: bool) -> Option<Self> {
        let elastic = |m: &Material| {
            m.strength.as_ref().map_or(Elastic::default(), |s| Elastic {
                shear_modulus: s.shear_modulus,
                yield_stress: s.yield_model.stress(),
                flow: match &s.yield_model {
                    Yield::VonMises { .. } => Flow::Constant,
                    Yield::JohnsonCook(jc) => Flow::JohnsonCook(jc.clone()),
                },
            })
        };
        materials.iter().any(|m| m.strength.is_some()).then(|| Strength {
            materials: materials.iter().map(elastic).collect(),
            axisymmetric,
        })
    }

    /// The material of `material`'s index.
    fn of(&self, material: u32) -> &Elastic {
        &self.materials[material as usize]
    }

    /// The hoop strain rate ε̇_θθ = v_r/r of a particle at `x` moving at
    /// `v` in (r, z), with the limit ∂v_r/∂r (`l[0]`) on the axis; 0 in
    /// Cartesian geometry.
    #[inline]
    fn hoop<const D: usize>(&self, x: &[f64; D], v: &[f64; D], l: &[f64]) -> f64 {
        match self.axisymmetric {
            true if x[0] > 0.0 => v[0] / x[0],
            true => l[0],
            false => 0.0,
        }
    }

    /// The yield stress of a particle of `material` in the state `at`.
    #[inline]
    fn yield_stress<const D: usize>(&self, material: u32, at: Local) -> f64 {
        let e = self.of(material);
        match &e.flow {
            Flow::Constant => e.yield_stress,
            Flow::JohnsonCook(jc) => {
                let rate = tensor::equivalent_rate::<D>(at.div, at.gradient, at.hoop);
                jc.flow_stress(at.plastic, rate, at.u)
            }
        }
    }

    /// The S of a particle returned to the yield surface √(3 J₂) = y; the
    /// amount √(3 J₂) − y it had beyond it.
    #[inline]
    fn returned<const D: usize>(y: f64, stress: &mut [f64]) -> f64 {
        if D == 1 {
            // |S_xx| ≤ 2Y/3, without the roots of the general case.
            let (bound, x) = (2.0 / 3.0 * y, &mut stress[0]);
            let excess = x.abs() - bound;
            if excess > 0.0 {
                *x = bound.copysign(*x);
                return 1.5 * excess;
            }
            return 0.0;
        }
        let equivalent = (3.0 * tensor::j2(&tensor::unpack::<D>(stress))).sqrt();
        if equivalent > y {
            let k = y / equivalent;
            stress.iter_mut().for_each(|x| *x *= k);
            return equivalent - y;
        }
        0.0
    }
}

/// The velocity gradient of the evaluation: none in 1D, which takes ∇·v.
fn gradient_of<const D: usize>(columns: &crate::sph::arrays::Columns) -> &[f64] {
    if D == 1 {
        &[]
    } else {
        columns.get(VELOCITY_GRADIENT)
    }
}

/// What the yield stress reads of every particle besides its plastic
/// strain: the state of the evaluation.
struct Flowing<'a, const D: usize> {
    pos: &'a [[f64; D]],
    vel: &'a [[f64; D]],
    u: &'a [f64],
    div: &'a [f64],
    gradient: &'a [f64],
}

impl<const D: usize> Flowing<'_, D> {
    /// Particle `i`'s part, at plastic strain `plastic`.
    #[inline]
    fn at(&self, strength: &Strength, i: usize, plastic: f64) -> Local<'_> {
        let gradient = self.gradient.get(i * D * D..(i + 1) * D * D).unwrap_or(&[]);
        Local {
            plastic,
            u: self.u[i],
            div: self.div[i],
            gradient,
            hoop: strength.hoop::<D>(&self.pos[i], &self.vel[i], gradient),
        }
    }
}

impl Strength {
    /// The hoop stress's force and work in (r, z), the terms the planar
    /// pair sums lack (Petschek & Libersky 1993):
    ///   dv_r/dt += (S_rr − S_θθ)/(ρ r),  dv_z/dt += S_rz/(ρ r),
    /// with S_θθ = −S_rr − S_zz, and the heating that balances their work,
    /// −((S_rr − S_θθ) v_r + S_rz v_z)/(ρ r). With the pair sums' heating
    /// (`Solid::pair`) that makes du/dt = (S:∇v + S_θθ v_r/r)/ρ, and the
    /// energy exact. A ring exactly on the axis has none.
    fn hoop_stress<const D: usize>(&self, s: &mut State<D>, d: &Derived<D>) {
        let (stress, pos, w) = (d.columns.get(STRESS.name), &s.pos, components(D));
        (&mut s.acc, &mut s.du)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (acc, du))| {
                let r = pos[i][0];
                if r <= 0.0 {
                    return;
                }
                let x = &stress[i * w..(i + 1) * w];
                let hoop = -(x[0] + x[1]);
                let k = 1.0 / (d.rho[i] * r);
                let v = &d.vel[i];
                acc[0] += (x[0] - hoop) * k;
                acc[D - 1] += x[2] * k;
                *du -= ((x[0] - hoop) * v[0] + x[2] * v[D - 1]) * k;
            });
    }
}

impl<const D: usize> Module<D> for Strength {
    fn name(&self) -> &'static str {
        "strength"
    }

    fn columns(&self) -> &'static [ColumnSpec] {
        COLUMNS[D - 1]
    }

    fn derived_columns(&self) -> &'static [ColumnSpec] {
        DERIVED[D - 1]
    }

    /// The predicted stress on the yield surface, and the longitudinal
    /// sound speed.
    fn after_density(&self, s: &State<D>, d: &mut Derived<D>) {
        let plastic = s.columns.get(PLASTIC.name);
        let (stress, gradient): (&mut [f64], &[f64]) = if D == 1 {
            (d.columns.get_mut(STRESS.name), &[])
        } else {
            let (stress, gradient) = d.columns.two_mut(STRESS.name, VELOCITY_GRADIENT);
            (stress, gradient)
        };
        let flowing = Flowing {
            pos: &s.pos,
            vel: &d.vel,
            u: &d.u,
            div: &d.div_v,
            gradient,
        };
        stress.par_chunks_mut(components(D)).enumerate().for_each(|(i, x)| {
            let at = flowing.at(self, i, plastic[i]);
            Self::returned::<D>(self.yield_stress::<D>(s.material[i], at), x);
        });
        (&mut d.sound_speed, &d.rho, &s.material)
            .into_par_iter()
            .for_each(|(c, rho, &m)| {
                let g = self.of(m).shear_modulus;
                *c = (*c * *c + 4.0 / 3.0 * g / rho).sqrt();
            });
    }

    /// Hooke's law with the Jaumann rate, at the predicted stress; in
    /// (r, z) the hoop stress's force and work.
    fn after_forces(&self, s: &mut State<D>, d: &Derived<D>) {
        let (material, pos) = (&s.material, &s.pos);
        let rates = s.columns.get_mut(RATE.name);
        if D == 1 {
            // dS_xx/dt = (4/3) G ∇·v.
            (rates, &d.div_v[..], &material[..])
                .into_par_iter()
                .for_each(|(r, div, &m)| *r = 4.0 / 3.0 * self.of(m).shear_modulus * div);
            return;
        }
        let (w, gradient, stress) = (
            components(D),
            d.columns.get(VELOCITY_GRADIENT),
            d.columns.get(STRESS.name),
        );
        rates.par_chunks_mut(w).enumerate().for_each(|(i, r)| {
            let l = &gradient[i * D * D..(i + 1) * D * D];
            let hoop = self.hoop::<D>(&pos[i], &d.vel[i], l);
            let g = self.of(material[i]).shear_modulus;
            tensor::jaumann::<D>(g, l, hoop, &stress[i * w..(i + 1) * w], r);
        });
        if self.axisymmetric {
            self.hoop_stress(s, d);
        }
    }

    /// The radial return, and the equivalent plastic strain
    /// (√(3 J₂) − Y)/(3G) it took; the yield stress is that of the state
    /// before the return.
    fn after_step(&self, s: &mut State<D>, d: &Derived<D>, _step: &mut StepEnd) {
        let flowing = Flowing {
            pos: &s.pos,
            vel: &d.vel,
            u: &s.u,
            div: &d.div_v,
            gradient: gradient_of::<D>(&d.columns),
        };
        let material = &s.material;
        let (stress, plastic) = s.columns.two_mut(STRESS.name, PLASTIC.name);
        (stress.par_chunks_mut(components(D)), plastic)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (x, p))| {
                let at = flowing.at(self, i, *p);
                let excess = Self::returned::<D>(self.yield_stress::<D>(material[i], at), x);
                if excess > 0.0 {
                    *p += excess / (3.0 * self.of(material[i]).shear_modulus);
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
    /// Whether the particles are rings.
    rings: bool,
    /// Positions and predicted velocities, D per particle.
    pos: &'a [f64],
    vel: &'a [f64],
    /// The predicted S, `components(D)` per particle.
    stress: &'a [f64],
}

impl ForceTerm for Solid {
    type Fields<'a> = SolidFields<'a>;
    const NON_CENTRAL: bool = true;

    fn fields<'a, const D: usize>(&self, s: &'a State<D>, d: &'a Derived<D>, rings: bool) -> SolidFields<'a> {
        SolidFields {
            viscous: ForceTerm::fields(&self.viscosity, s, d, rings),
            mass: &s.mass,
            rho: &d.rho,
            rings,
            pos: s.pos.as_flattened(),
            vel: d.vel.as_flattened(),
            stress: d.columns.get(STRESS.name),
        }
    }

    #[inline(always)]
    fn pair<const D: usize>(&self, f: &SolidFields, p: &Pair<D>, sums: &mut PairSums<D>) -> f64 {
        let viscous = self.viscosity.pair(&f.viscous, p, sums);
        let (i, j) = (p.i, p.j);
        let g = 0.5 * (p.gi + p.gj);
        if D == 1 {
            // Along the line of centres: the viscosity's factor and S_xx's.
            let si = f.stress[i] / (f.rho[i] * f.rho[i]);
            let sj = f.stress[j] / (f.rho[j] * f.rho[j]);
            sums.du -= si * f.mass[j] * p.vdotr * g;
            return viscous - f.mass[j] * (si + sj) * g;
        }
        let w = components(D);
        let si = tensor::unpack::<D>(&f.stress[i * w..(i + 1) * w]);
        let mut sj = tensor::unpack::<D>(&f.stress[j * w..(j + 1) * w]);
        if p.image != 0 {
            tensor::reflect(&mut sj, p.image);
        }
        let (mut ri, mut rj, mut mj, mut dv) = (
            1.0 / (f.rho[i] * f.rho[i]),
            1.0 / (f.rho[j] * f.rho[j]),
            f.mass[j],
            p.dv,
        );
        if f.rings {
            (ri, rj, mj) = Self::ring_weights::<D>(f, i, j, &mut dv);
        }
        let mg = mj * g;
        let mut work = 0.0;
        for a in 0..D {
            let (mut force, mut strain) = (0.0, 0.0);
            for b in 0..D {
                force += (si[a][b] * ri + sj[a][b] * rj) * p.dx[b];
                strain += si[a][b] * p.dx[b];
            }
            sums.acc[a] += mg * force;
            work += strain * dv[a];
        }
        sums.du -= mg * ri * work;
        viscous
    }
}

impl Solid {
    /// The weights of the pair sums of rings, for S_i, S_j and the
    /// neighbour: (1/ρ_i) times the planar divergence of S in the form
    ///   n_i Σ_j (S_i/n_i² + S_j/n_j²) · ∇W̄_ij,
    /// n = 2π r ρ/m the planar number density of the rings' masses and
    /// densities. `dv` becomes v_i − (r_j/r_i) v_j: with it the heating
    /// S_i : (dv ⊗ ∇W̄) balances the force's work exactly, pair by pair
    /// (Σ_i m_i v_i · a_i = −Σ_i m_i du_i), and the part of it that is
    /// S·v·∇r/r, which the hoop terms take back (`Strength::hoop_stress`).
    #[inline(always)]
    fn ring_weights<const D: usize>(f: &SolidFields, i: usize, j: usize, dv: &mut [f64; D]) -> (f64, f64, f64) {
        let (r_i, r_j) = (f.pos[i * D], f.pos[j * D]);
        let tau = std::f64::consts::TAU;
        let n_i = tau * r_i * f.rho[i] / f.mass[i];
        let n_j = tau * r_j * f.rho[j] / f.mass[j];
        let k = r_j / r_i;
        let vi = &f.vel[i * D..(i + 1) * D];
        for a in 0..D {
            dv[a] = vi[a] - k * (vi[a] - dv[a]);
        }
        (1.0 / (f.rho[i] * n_i), n_i / (f.rho[i] * n_j * n_j), 1.0)
    }
}

/// The deviator in its full 3 × 3 form, and its rate.
mod tensor {
    pub type Matrix = [[f64; 3]; 3];

    /// The full S of the components a particle holds in D dimensions.
    #[inline(always)]
    pub fn unpack<const D: usize>(p: &[f64]) -> Matrix {
        match D {
            1 => [[p[0], 0.0, 0.0], [0.0, -0.5 * p[0], 0.0], [0.0, 0.0, -0.5 * p[0]]],
            2 => [[p[0], p[2], 0.0], [p[2], p[1], 0.0], [0.0, 0.0, -(p[0] + p[1])]],
            _ => [[p[0], p[2], p[3]], [p[2], p[1], p[4]], [p[3], p[4], -(p[0] + p[1])]],
        }
    }

    /// The components a particle holds of the deviator `m`.
    #[inline(always)]
    pub fn pack<const D: usize>(m: &Matrix, p: &mut [f64]) {
        p[0] = m[0][0];
        if D >= 2 {
            p[1] = m[1][1];
            p[2] = m[0][1];
        }
        if D == 3 {
            p[3] = m[0][2];
            p[4] = m[1][2];
        }
    }

    /// The second invariant J₂ = S:S/2.
    #[inline(always)]
    pub fn j2(m: &Matrix) -> f64 {
        0.5 * m.iter().flatten().map(|x| x * x).sum::<f64>()
    }

    /// `m` reflected across the mirror axes of `mask`: the components
    /// with one index along a reflected axis change sign.
    #[inline(always)]
    pub fn reflect(m: &mut Matrix, mask: u32) {
        for (a, row) in m.iter_mut().enumerate() {
            for (b, x) in row.iter_mut().enumerate() {
                if ((mask >> a) ^ (mask >> b)) & 1 == 1 {
                    *x = -*x;
                }
            }
        }
    }

    /// The strain rate ε̇ and the spin Ω, the symmetric and antisymmetric
    /// parts of the velocity gradient `l` (∂v_a/∂x_b, row-major D × D),
    /// with ε̇_zz = `hoop` in 2D: v_r/r in (r, z), 0 in plane strain.
    #[inline(always)]
    fn strain_rate<const D: usize>(l: &[f64], hoop: f64) -> (Matrix, Matrix) {
        let (mut strain, mut spin) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
        for a in 0..D {
            for b in 0..D {
                strain[a][b] = 0.5 * (l[a * D + b] + l[b * D + a]);
                spin[a][b] = 0.5 * (l[a * D + b] - l[b * D + a]);
            }
        }
        if D == 2 {
            strain[2][2] = hoop;
        }
        (strain, spin)
    }

    /// The equivalent strain rate √((2/3) ė:ė), ė the deviatoric part of
    /// the strain rate: (2/3)|∇·v| in 1D (uniaxial strain), from the
    /// velocity gradient `l` and the hoop rate in 2D and 3D.
    #[inline]
    pub fn equivalent_rate<const D: usize>(div: f64, l: &[f64], hoop: f64) -> f64 {
        if D == 1 {
            return 2.0 / 3.0 * div.abs();
        }
        let (mut strain, _) = strain_rate::<D>(l, hoop);
        let third = (strain[0][0] + strain[1][1] + strain[2][2]) / 3.0;
        (0..3).for_each(|a| strain[a][a] -= third);
        (2.0 / 3.0 * strain.iter().flatten().map(|x| x * x).sum::<f64>()).sqrt()
    }

    /// dS/dt = 2G (ε̇ − tr(ε̇) I/3) + Ω S − S Ω into `out`, for the velocity
    /// gradient `l` (∂v_a/∂x_b, row-major D × D), the hoop rate and the
    /// stress `s`; in 2D the out-of-plane row of Ω is 0 and that of ε̇
    /// holds only ε̇_zz = `hoop`.
    pub fn jaumann<const D: usize>(shear_modulus: f64, l: &[f64], hoop: f64, s: &[f64], out: &mut [f64]) {
        let (strain, spin) = strain_rate::<D>(l, hoop);
        let third = (strain[0][0] + strain[1][1] + strain[2][2]) / 3.0;
        let s = unpack::<D>(s);
        let mut rate = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                let rotation: f64 = (0..3).map(|c| spin[a][c] * s[c][b] - s[a][c] * spin[c][b]).sum();
                let deviatoric = strain[a][b] - if a == b { third } else { 0.0 };
                rate[a][b] = 2.0 * shear_modulus * deviatoric + rotation;
            }
        }
        pack::<D>(&rate, out);
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        /// A stressed body spun rigidly: its stress turns with it and keeps
        /// its invariants (Jaumann), where without the rotation terms it
        /// would stay fixed in space.
        #[test]
        fn a_rigid_rotation_turns_the_stress_and_keeps_j2() {
            let omega = 1.0;
            // v = ω ẑ × x: ∂v_x/∂y = −ω, ∂v_y/∂x = ω.
            let l = [0.0, -omega, omega, 0.0];
            let mut s = [3.0, -1.0, 0.5];
            let j0 = j2(&unpack::<2>(&s));
            let steps = 20_000;
            let dt = std::f64::consts::FRAC_PI_2 / omega / steps as f64;
            let mut k = [0.0; 3];
            for _ in 0..steps {
                // Midpoint steps.
                jaumann::<2>(1e10, &l, 0.0, &s, &mut k);
                let half: Vec<f64> = s.iter().zip(&k).map(|(x, r)| x + 0.5 * dt * r).collect();
                jaumann::<2>(1e10, &l, 0.0, &half, &mut k);
                s.iter_mut().zip(&k).for_each(|(x, r)| *x += dt * r);
            }
            // A quarter turn swaps S_xx and S_yy and flips S_xy, to the
            // midpoint rule's 2.6e-8.
            let expected = [-1.0, 3.0, -0.5];
            for (x, e) in s.iter().zip(expected) {
                assert!((x - e).abs() < 5e-8, "{s:?} against {expected:?}");
            }
            let drift = j2(&unpack::<2>(&s)) / j0 - 1.0;
            // The midpoint rule keeps J₂ to 1.8e-12.
            assert!(drift.abs() < 5e-12, "J2 drifted by {drift:e}");
        }

        /// A ring expanding radially, v_r = a r: ε̇_rr = ε̇_θθ = a, ε̇_zz = 0,
        /// so dS/dt = 2G a (1/3, −2/3, 0) in (rr, zz, rz) and S_θθ's rate
        /// 2G a/3; and the equivalent rate √((2/3) ė:ė) = 2a/3.
        #[test]
        fn the_hoop_rate_enters_the_rate_of_rings() {
            let (a, g) = (2.0, 3.0);
            let l = [a, 0.0, 0.0, 0.0];
            let mut out = [0.0; 3];
            jaumann::<2>(g, &l, a, &[0.0; 3], &mut out);
            let expected = [2.0 * g * a / 3.0, -4.0 * g * a / 3.0, 0.0];
            for (x, e) in out.iter().zip(expected) {
                assert!((x - e).abs() < 1e-14, "{out:?} against {expected:?}");
            }
            let hoop = unpack::<2>(&out)[2][2];
            assert!((hoop - 2.0 * g * a / 3.0).abs() < 1e-14, "{hoop}");
            let rate = equivalent_rate::<2>(0.0, &l, a);
            assert!((rate - 2.0 * a / 3.0).abs() < 1e-14, "{rate}");
        }

        /// Reflecting the full tensor and reflecting the packed components
        /// by their parity agree, for every mirror mask.
        #[test]
        fn the_packed_parity_is_the_tensor_reflection() {
            let p = [1.0, 2.0, 3.0, 4.0, 5.0];
            for mask in 0..8 {
                let mut m = unpack::<3>(&p);
                reflect(&mut m, mask);
                let mut q = p;
                super::super::parity(3).reflect(mask, &mut q);
                let mut packed = [0.0; 5];
                pack::<3>(&m, &mut packed);
                assert_eq!(packed, q, "mask {mask}");
            }
            // Across x only, S_xy and S_xz flip.
            let mut q = p;
            super::super::parity(3).reflect(1, &mut q);
            assert_eq!(q, [1.0, 2.0, -3.0, -4.0, 5.0]);
        }

        /// Uniaxial strain rate ε̇ along x in 3D: the deviator of Hooke's law,
        /// (4/3, −2/3, −2/3) G ε̇, as the 1D form has it.
        #[test]
        fn uniaxial_strain_gives_the_one_dimensional_rate() {
            let mut l = [0.0; 9];
            l[0] = 2.0;
            let mut out = [0.0; 5];
            jaumann::<3>(3.0, &l, 0.0, &[0.0; 5], &mut out);
            let full = unpack::<3>(&out);
            assert!((full[0][0] - 8.0).abs() < 1e-14 && (full[1][1] + 4.0).abs() < 1e-14);
            assert!((full[2][2] + 4.0).abs() < 1e-14 && out[2..].iter().all(|&x| x == 0.0));
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::config::JohnsonCook;

    /// Al 6061-T6 (Johnson & Cook 1983 parameters as iSALE takes them).
    const AL6061: JohnsonCook = JohnsonCook {
        a: 324e6,
        b: 114e6,
        n: 0.42,
        c: 0.002,
        m: 1.34,
        reference_strain_rate: 1.0,
        room_temperature: 293.0,
        melt_temperature: 933.0,
        heat_capacity: 896.0,
    };

    #[test]
    fn the_johnson_cook_flow_stress_hardens_stiffens_and_softens() {
        // Cold, unstrained, slow: A.
        assert_eq!(AL6061.flow_stress(0.0, 0.5, 0.0), 324e6);
        // ε_p = 0.1, ε̇ = 1e4 /s, T* = 1/2 (u = 320 K × c_p), evaluated by
        // hand: (324 + 114 × 0.1^0.42) × (1 + 0.002 ln 1e4) × (1 − 0.5^1.34) MPa.
        let y = AL6061.flow_stress(0.1, 1e4, 320.0 * 896.0);
        assert!((y / 226.327_777_825e6 - 1.0).abs() < 1e-11, "{y}");
        // Molten: no strength.
        assert_eq!(AL6061.flow_stress(0.1, 1e4, 640.0 * 896.0), 0.0);
    }
}
