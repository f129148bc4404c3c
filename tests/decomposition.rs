//! The physics passes on a decomposed particle set: each part of a
//! space-filling-curve decomposition, holding its own particles and its
//! halo in global curve order, runs the density pass for its own
//! particles, receives its halo's density results (as a distributed run
//! receives them from their owners), runs the force pass, and gets the
//! serial run's bits for every one of its particles: h, density, the
//! grad-h and divergence terms, acceleration, energy rate and signal
//! speed. This is what makes a distributed run's snapshots independent of
//! the number of ranks.

use ejecta::eos::Eos;
use ejecta::kernel::{Kernel, WendlandC2};
use ejecta::parallel::decomposition::balance;
use ejecta::physics::viscosity::Viscosity;
use ejecta::sph::density::{self, Smoothing};
use ejecta::sph::particles::{Derived, State};
use ejecta::sph::{force, Disph, Scheme, Ssph};
use ejecta::tree::{bounding_box, morton_order, Space, Tree};
use std::path::Path;

type K = WendlandC2;
const SKIN: f64 = 1.06;

/// The derived arrays a pass needs, from the state alone.
fn derived<S: Scheme>(s: &State<2>, scheme: &S, eos: &[Eos]) -> Derived<2> {
    let mut d = Derived::default();
    d.resize(s.len());
    d.vel.copy_from_slice(&s.vel);
    d.u.copy_from_slice(&s.u);
    d.rho.copy_from_slice(&s.rho);
    scheme.weights(s, &mut d, eos);
    for (r, &h) in d.search_radius.iter_mut().zip(&s.h) {
        *r = SKIN * <K as Kernel<2>>::support(h);
    }
    d
}

/// What every evaluation shares.
struct Passes<'a, S> {
    space: Space<2>,
    scheme: &'a S,
    eos: &'a [Eos],
    set: Smoothing,
}

impl<S: Scheme> Passes<'_, S> {
    /// Density pass for `active`, then (after `receive` fills in the
    /// halo's density results) closure, viscosity limiter and force pass.
    fn evaluate(
        &self,
        s: &mut State<2>,
        d: &mut Derived<2>,
        active: std::ops::Range<usize>,
        receive: impl Fn(&mut State<2>, &mut Derived<2>),
    ) {
        let (space, scheme, eos) = (&self.space, self.scheme, self.eos);
        let mut tree = Tree::build(&s.pos);
        tree.refresh(&s.pos, &d.search_radius);
        let nb = tree.neighbours(space, &s.pos, &d.search_radius);
        density::pass::<2, K>(space, &nb, s, d, self.set, None, active.clone())
            .expect("no failure")
            .expect("the lists are long enough");
        receive(s, d);
        scheme.close(s, d, eos);
        if !scheme.evolves_density() {
            s.rho.copy_from_slice(&d.rho);
        }
        let av = Viscosity {
            alpha: 1.0,
            beta: 2.0,
            balsara: true,
        };
        for i in 0..s.len() {
            d.av_limiter[i] = av.limiter(d.div_v[i], d.curl_v[i], d.sound_speed[i], s.h[i]);
        }
        force::pass::<2, K, _>(space, &nb, s, d, av, scheme.evolves_density(), None, active);
    }
}

fn decomposed_passes_match_the_serial_bits<S: Scheme>(scheme: S, eos: Vec<Eos>, parts: usize) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // The square test: a dense square in light gas, periodic, at rest but
    // for a shear so that the velocity terms are not zero.
    let wf = ejecta::workflow::load_file(
        &root.join("workflows/verification/square_2d.ej"),
        &[
            "simulation.kernel=wendland_c2",
            "body.ambient.velocity=(\"0.1*sin(2*pi*y)\", 0)",
        ]
        .map(String::from),
    )
    .expect("valid");
    let c = &wf.config;
    let mut s = ejecta::ic::generate::<2>(c).expect("initial conditions");
    let order = morton_order(&s.pos, &s.id);
    s.permute(&order);
    let space = Space {
        min: [0.0; 2],
        period: [1.0; 2],
        mirror: [None; 2],
    };
    let set = Smoothing {
        eta: c.kernel.eta(2),
        h_min: 0.0,
        h_max: f64::INFINITY,
    };
    let passes = Passes {
        space,
        scheme: &scheme,
        eos: &eos,
        set,
    };
    // Converge h once, so that the compared pass needs no longer lists.
    let n = s.len();
    let mut d = derived(&s, &scheme, &eos);
    d.search_radius.iter_mut().for_each(|r| *r *= 1.5);
    passes.evaluate(&mut s, &mut d, 0..n, |_, _| {});
    let start = s.clone();

    // The serial pass.
    let mut serial = start.clone();
    let mut sd = derived(&serial, &scheme, &eos);
    passes.evaluate(&mut serial, &mut sd, 0..n, |_, _| {});

    let mut tree = Tree::build(&start.pos);
    let radius = derived(&start, &scheme, &eos).search_radius;
    tree.refresh(&start.pos, &radius);
    for range in balance(&vec![1; n], parts) {
        let (lo, hi) = bounding_box(&start.pos[range.clone()]);
        let rmax = radius[range.clone()].iter().copied().fold(0.0, f64::max);
        let mut global: Vec<u32> = tree
            .within_reach(&space, &lo, &hi, rmax, &start.pos, &radius)
            .into_iter()
            .chain(range.clone().map(|i| i as u32))
            .collect();
        global.sort_unstable();
        global.dedup();
        let own = global.partition_point(|&g| (g as usize) < range.start)
            ..global.partition_point(|&g| (g as usize) < range.end);
        let mut part = start.clone();
        part.permute(&global);
        let mut pd = derived(&part, &scheme, &eos);
        // The halo's density results arrive from their owners.
        let receive = |p: &mut State<2>, q: &mut Derived<2>| {
            for (k, &g) in global.iter().enumerate() {
                if !own.contains(&k) {
                    let g = g as usize;
                    p.h[k] = serial.h[g];
                    q.rho_sum[k] = sd.rho_sum[g];
                    q.weight_sum[k] = sd.weight_sum[g];
                    q.grad_h[k] = sd.grad_h[g];
                    q.div_v[k] = sd.div_v[g];
                    q.curl_v[k] = sd.curl_v[g];
                }
            }
        };
        passes.evaluate(&mut part, &mut pd, own.clone(), receive);
        for k in own.clone() {
            let g = global[k] as usize;
            let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
            assert!(same(part.h[k], serial.h[g]), "{} parts, particle {g}: h", parts);
            assert!(same(pd.rho[k], sd.rho[g]), "{} parts, particle {g}: density", parts);
            assert!(
                same(pd.grad_h[k], sd.grad_h[g]) && same(pd.div_v[k], sd.div_v[g]),
                "particle {g}: grad-h, div v"
            );
            assert!(
                (0..2).all(|a| same(part.acc[k][a], serial.acc[g][a])),
                "{} parts, particle {g}: acceleration {:?} vs {:?}",
                parts,
                part.acc[k],
                serial.acc[g]
            );
            assert!(same(part.du[k], serial.du[g]), "{} parts, particle {g}: du/dt", parts);
            assert!(same(pd.v_signal[k], sd.v_signal[g]), "particle {g}: signal speed");
        }
        let halo = global.len() - own.len();
        println!("{parts} parts, {:?}: {} own, {halo} halo", S::NAME, own.len());
    }
    // The compared quantities are not trivially zero: the contact's
    // pressure blip and the shear's viscosity drive the particles.
    let amax = serial.acc.iter().map(|a| a[0].hypot(a[1])).fold(0.0, f64::max);
    let dumax = serial.du.iter().map(|x| x.abs()).fold(0.0, f64::max);
    println!("{}: largest |a| {amax:.3e}, |du/dt| {dumax:.3e}", S::NAME);
    assert!(amax > 1e-2 && dumax > 1e-3, "{amax} {dumax}");
}

#[test]
fn each_part_with_its_halo_reproduces_the_serial_passes_bit_for_bit() {
    let eos = vec![Eos::IdealGas(ejecta::eos::IdealGas { gamma: 5.0 / 3.0 })];
    for parts in [1, 2, 3, 7] {
        decomposed_passes_match_the_serial_bits(Ssph::default(), eos.clone(), parts);
        decomposed_passes_match_the_serial_bits(Disph::new(1.0, None, &eos), eos.clone(), parts);
    }
}
