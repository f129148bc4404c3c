//! Physics modules: what a scene switches on besides its SPH scheme and
//! EOS. Each module implements [`Module`]; the engine calls every module
//! of the scene at fixed points of an evaluation and of a step, and knows
//! none of them by name. A scene that does not ask for a module does not
//! hold it and runs none of its loops.
//!
//! A module's hooks run once per pass over the particles, so one dynamic
//! call each costs nothing measurable. A pair term runs for every pair: it
//! implements [`ForceTerm`], a type the force pass (`sph::force`) is
//! monomorphised over with the dimension, kernel and scheme.

pub mod absorber;
pub mod energy_floor;
pub mod gravity;
pub mod peak_pressure;
pub mod strength;
pub mod viscosity;

use crate::config::Config;
use crate::parallel::comm::Comm;
use crate::sph::arrays::ColumnSpec;
use crate::sph::particles::{Derived, State};

/// A piece of physics the engine calls without knowing it. Every hook
/// defaults to doing nothing.
pub trait Module<const D: usize>: Send + Sync {
    /// The module as `ejecta check` and `--stats` name it.
    fn name(&self) -> &'static str;

    /// The per-particle fields of `State` and `Derived` it owns, by name:
    /// those the engine's pair loops read.
    fn fields(&self) -> &'static [&'static str] {
        &[]
    }

    /// The per-particle fields it declares, which the state holds only in
    /// a scene that has the module (`State::columns`): stored, reordered,
    /// exchanged between ranks and checkpointed with the declared fields.
    fn columns(&self) -> &'static [ColumnSpec] {
        &[]
    }

    /// The per-particle fields of an evaluation it declares in `Derived`
    /// only: computed from the state, never evolved or checkpointed. The
    /// density pass fills `sph::density::VELOCITY_GRADIENT` when declared.
    fn derived_columns(&self) -> &'static [ColumnSpec] {
        &[]
    }

    /// Once, when the initial state is set up and before the first step.
    fn begin(&self, _s: &mut State<D>, _d: &Derived<D>) {}

    /// After the density pass and the scheme's closure (pressure, sound
    /// speed), before the force pass.
    fn after_density(&self, _s: &State<D>, _d: &mut Derived<D>) {}

    /// After the force pass, on the new rates.
    fn after_forces(&self, _s: &mut State<D>, _d: &Derived<D>) {}

    /// After a step of `dt` whose state passed the engine's checks. What
    /// the module adds to or takes from the scene's energy it books in
    /// `book`, so that the energy error stays an error.
    fn after_step(&self, _s: &mut State<D>, _d: &Derived<D>, _step: &mut StepEnd) {}

    /// Specific potential energy (J/kg) of a particle at `x`.
    fn potential(&self, _x: &[f64; D]) -> f64 {
        0.0
    }
}

/// A module's term in the force pass, evaluated for every neighbour pair
/// (i, j) next to the scheme's pressure terms.
pub trait ForceTerm: Copy + Send + Sync {
    /// The per-particle fields the term reads, gathered once per pass.
    type Fields<'a>: Sync;

    /// Whether the term adds accelerations off the line of centres
    /// (`PairSums::acc`); the pass adds them only if so, so that a
    /// central term's accelerations keep their bits.
    const NON_CENTRAL: bool = false;

    /// Gathers the fields from the state of the pass. `rings` is true in
    /// axisymmetric runs. The outputs of the pass (`acc`, `du`,
    /// `v_signal`) are not readable here.
    fn fields<'a, const D: usize>(&self, s: &'a State<D>, d: &'a Derived<D>, rings: bool) -> Self::Fields<'a>;

    /// The pair's term: returns the factor f of its acceleration on i,
    /// −f (x_i − x_j), and adds its heating of i and its signal velocity
    /// (and, if `NON_CENTRAL`, the rest of its acceleration) to `sums`.
    fn pair<const D: usize>(&self, f: &Self::Fields<'_>, pair: &Pair<D>, sums: &mut PairSums<D>) -> f64;
}

/// One neighbour pair of the force pass.
pub struct Pair<const D: usize> {
    pub i: usize,
    pub j: usize,
    /// The mirror image j is seen in: the mask of the axes it is
    /// reflected along (`sph::arrays::Parity`), 0 for j itself.
    pub image: u32,
    /// r_ij = x_i − x_j and v_ij = v_i − v_j.
    pub dx: [f64; D],
    pub dv: [f64; D],
    /// v_ij · r_ij.
    pub vdotr: f64,
    /// |r_ij|.
    pub r: f64,
    /// ∇W/r at h_i and at h_j.
    pub gi: f64,
    pub gj: f64,
}

impl<const D: usize> Pair<D> {
    #[inline(always)]
    pub fn new(
        (i, j, image): (usize, usize, u32),
        dx: [f64; D],
        dv: [f64; D],
        vdotr: f64,
        r: f64,
        (gi, gj): (f64, f64),
    ) -> Self {
        Pair {
            i,
            j,
            image,
            dx,
            dv,
            vdotr,
            r,
            gi,
            gj,
        }
    }
}

/// What the pair terms of particle i add up to over its neighbours.
pub struct PairSums<const D: usize> {
    /// du_i/dt.
    pub du: f64,
    /// The largest signal velocity of i's pairs, from 2 c_i up.
    pub v_signal: f64,
    /// The accelerations off the line of centres (`ForceTerm::NON_CENTRAL`).
    pub acc: [f64; D],
}

impl<const D: usize> PairSums<D> {
    /// Nothing summed yet for a particle of sound speed `c`.
    pub fn new(c: f64) -> Self {
        PairSums {
            du: 0.0,
            v_signal: 2.0 * c,
            acc: [0.0; D],
        }
    }
}

/// What `Module::after_step` sees of the step besides the particles.
pub struct StepEnd<'a> {
    pub dt: f64,
    /// The ranks the run spans: sums and counts are over all of them.
    pub comm: &'a Comm,
    pub book: &'a mut Ledger,
}

/// What the modules add to or take from the scene's energy, booked after
/// each step and carried in checkpoints, so that the energy error stays an
/// error.
#[derive(Clone, Copy, Debug, Default)]
pub struct Ledger {
    /// Negative internal energies of condensed matter raised to 0.
    pub raised: u64,
    /// The lowest such energy (J/kg).
    pub lowest: f64,
    /// The energy those raises added, Σ m (0 − u) (J).
    pub injected: f64,
    /// The kinetic energy absorbing layers took out of the scene (J).
    pub absorbed: f64,
}

/// The modules of a scene, each once, in the order the engine calls them.
pub type Modules<const D: usize> = Vec<Box<dyn Module<D>>>;

/// The scene's term of the force pass: the artificial viscosity, which
/// every scene has. Its module (the limiter) is the same value.
pub type SceneForceTerm = viscosity::Viscosity;

/// The force pass's term for the configuration.
pub fn force_term(c: &Config) -> SceneForceTerm {
    viscosity::Viscosity::from(&c.viscosity)
}

/// The force pass's term of a scene with strength, in place of
/// [`force_term`]'s.
pub fn solid_term(c: &Config) -> Option<strength::Solid> {
    let any = c.materials.iter().any(|m| m.strength.is_some());
    any.then(|| strength::Solid {
        viscosity: force_term(c),
    })
}

/// The modules the configuration switches on. Strength comes first: the
/// sound speed it sets after the density pass is the one the viscosity's
/// limiter reads.
pub fn modules<const D: usize>(c: &Config) -> Modules<D> {
    let mut m: Modules<D> = Vec::new();
    if let Some(s) = strength::Strength::new(&c.materials, c.geometry == crate::config::Geometry::Axisymmetric) {
        m.push(Box::new(s));
    }
    m.push(Box::new(force_term(c)));
    m.push(Box::new(peak_pressure::PeakPressure));
    if let Some(g) = &c.gravity {
        m.push(Box::new(gravity::Uniform::new(g)));
    }
    if let Some(a) = &c.domain.absorbing {
        m.push(Box::new(absorber::Absorber::new(a)));
    }
    m.push(Box::new(energy_floor::EnergyFloor));
    m
}

/// The fields the modules declare, in the order the state holds them.
pub fn columns<const D: usize>(modules: &Modules<D>) -> Vec<ColumnSpec> {
    modules.iter().flat_map(|m| m.columns().iter().copied()).collect()
}

/// Gives `s` the fields of `modules` it does not hold yet, each particle
/// at the field's initial value, and `d` the predicted twins of the
/// evolved ones.
pub fn declare<const D: usize>(modules: &Modules<D>, s: &mut State<D>, d: &mut Derived<D>) {
    let n = s.len();
    let nd = d.pressure.len();
    for spec in columns(modules) {
        s.columns.declare(spec, n);
        if let Some(twin) = spec.predicted() {
            d.columns.declare(twin, nd);
        }
    }
    for spec in modules.iter().flat_map(|m| m.derived_columns()) {
        d.columns.declare(*spec, nd);
    }
}

/// Bytes per particle of the fields `m` owns.
pub fn field_bytes<const D: usize>(m: &dyn Module<D>) -> usize {
    let declared = m
        .columns()
        .iter()
        .chain(m.derived_columns())
        .map(ColumnSpec::held_bytes);
    m.fields()
        .iter()
        .filter_map(|f| field_size::<D>(f))
        .chain(declared)
        .sum()
}

fn field_size<const D: usize>(name: &str) -> Option<usize> {
    State::<D>::field_size(name).or_else(|| Derived::<D>::field_size(name))
}

/// The name `hydrodynamics` stands for in `plan` and `held`: the scheme,
/// the EOS and the engine, every particle field no module owns.
pub const HYDRODYNAMICS: &str = "hydrodynamics";

/// What `ejecta check` shows: the scene's modules, the hydrodynamics first,
/// with the bytes per particle of the fields each owns.
pub fn plan(c: &Config) -> Vec<(&'static str, usize)> {
    match c.dimensions {
        1 => plan_in::<1>(c),
        2 => plan_in::<2>(c),
        _ => plan_in::<3>(c),
    }
}

fn plan_in<const D: usize>(c: &Config) -> Vec<(&'static str, usize)> {
    let modules = modules::<D>(c);
    let owned: Vec<_> = modules.iter().map(|m| (m.name(), field_bytes(m.as_ref()))).collect();
    let derived = modules.iter().flat_map(|m| m.derived_columns());
    let declared: usize = columns(&modules)
        .iter()
        .chain(derived)
        .map(ColumnSpec::held_bytes)
        .sum();
    // The particle arrays and the fields the modules declare.
    let all = State::<D>::particle_bytes() + Derived::<D>::particle_bytes() + declared;
    let hydro = all - owned.iter().map(|(_, b)| b).sum::<usize>();
    std::iter::once((HYDRODYNAMICS, hydro)).chain(owned).collect()
}

/// What `--stats` shows: the bytes per particle each module's fields hold
/// at the end of a run of `n` particles, as allocated, hydrodynamics first.
pub fn held<const D: usize>(modules: &Modules<D>, s: &State<D>, d: &Derived<D>, n: usize) -> Vec<(&'static str, f64)> {
    let per = |b: usize| b as f64 / n.max(1) as f64;
    let owned: Vec<_> = modules
        .iter()
        .map(|m| {
            let fields = m.fields().iter().map(|&f| s.held_bytes(f).or_else(|| d.held_bytes(f)));
            // An evolved field is held twice: in the state and predicted.
            let declared = m
                .columns()
                .iter()
                .map(|c| s.held_bytes(c.name).map(|b| b + d.held_bytes(c.name).unwrap_or(0)));
            let derived = m.derived_columns().iter().map(|c| d.held_bytes(c.name));
            let all = fields.chain(declared).chain(derived);
            (m.name(), all.map(|b| b.unwrap_or(0)).sum::<usize>())
        })
        .collect();
    let hydro = s.total_held_bytes() + d.total_held_bytes() - owned.iter().map(|(_, b)| b).sum::<usize>();
    std::iter::once((HYDRODYNAMICS, per(hydro)))
        .chain(owned.into_iter().map(|(m, b)| (m, per(b))))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(name: &str, text: &str) -> Config {
        crate::workflow::load_bytes(name, text.as_bytes(), &[])
            .expect("the workflow resolves")
            .config
    }

    #[test]
    fn a_scene_holds_only_the_modules_it_asks_for() {
        let crater = config(
            "crater.ej",
            include_str!("../../workflows/impacts/glass_on_water_crater_rz.ej"),
        );
        let tube = config("tube.ej", include_str!("../../workflows/bench/shocktube_3d.ej"));
        let names = |c: &Config| plan(c).into_iter().map(|(n, _)| n).collect::<Vec<_>>();
        assert_eq!(
            names(&crater),
            [
                HYDRODYNAMICS,
                "viscosity",
                "peak_pressure",
                "uniform_gravity",
                "absorbing_layers",
                "energy_floor"
            ]
        );
        assert_eq!(
            names(&tube),
            [HYDRODYNAMICS, "viscosity", "peak_pressure", "energy_floor"]
        );
    }

    #[test]
    fn module_bytes_add_up_to_the_particle_arrays() {
        let tube = config("tube.ej", include_str!("../../workflows/bench/shocktube_3d.ej"));
        let plan = plan(&tube);
        let bytes: Vec<usize> = plan.iter().map(|(_, b)| *b).collect();
        // State 64 + 24 D, Derived 124 + 8 D bytes at D = 3; the viscosity
        // limiter and the peak pressure 8 bytes each.
        assert_eq!(bytes, [188 + 96 - 8, 8, 8, 0]);
        // Strength's deviatoric stress (held twice: evolved and predicted),
        // its rate and the plastic strain, 8 bytes each in 1D; strength
        // comes first.
        let solid = config(
            "elastic.ej",
            include_str!("../../workflows/verification/elastic_wave_al_1d.ej"),
        );
        let plan1 = super::plan(&solid);
        assert_eq!(plan1[1], ("strength", 32));
        assert_eq!(plan1[0].1, 188 + 32 - 8);
        // In 2D, 3 components of S (twice), their rates, the plastic strain
        // and the 2 × 2 velocity gradient; in 3D 5 components and 3 × 3.
        for (workflow, bytes) in [
            (
                include_str!("../../workflows/verification/elastic_wave_al_2d.ej"),
                8 * (6 + 3 + 1 + 4),
            ),
            (
                include_str!("../../workflows/verification/elastic_wave_al_3d.ej"),
                8 * (10 + 5 + 1 + 9),
            ),
        ] {
            assert_eq!(super::plan(&config("elastic.ej", workflow))[1], ("strength", bytes));
        }
        for m in modules::<3>(&tube) {
            for f in m.fields() {
                assert!(field_size::<3>(f).is_some(), "{}: no particle field `{f}`", m.name());
            }
            for c in m.columns() {
                assert!(
                    field_size::<3>(c.name).is_none(),
                    "{}: `{}` declared twice",
                    m.name(),
                    c.name
                );
            }
        }
    }
}
