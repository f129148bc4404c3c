//! Micro-benchmarks of the engine's parts on the benchmark workflow's
//! initial state (workflows/bench/shocktube_3d.ej, 24 576 particles):
//! tree build, neighbour search, the density pass and the force pass; and
//! parsing plus validating the largest shipped workflow.
//! `cargo bench`; scripts/bench.sh measures whole runs.

use criterion::{criterion_group, criterion_main, Criterion};
use ejecta::eos::Eos;
use ejecta::kernel::{CubicSpline, Kernel};
use ejecta::sph::density::{self, Smoothing};
use ejecta::sph::geometry::Geometry;
use ejecta::sph::particles::{Derived, State};
use ejecta::sph::viscosity::Viscosity;
use ejecta::sph::{force, Scheme, Ssph};
use ejecta::tree::{morton_order, Space, Tree};
use std::path::Path;

fn setup() -> (State<3>, Derived<3>, Space<3>, Vec<Eos>, Smoothing) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let wf = ejecta::workflow::load_file(&root.join("workflows/bench/shocktube_3d.ej"), &[])
        .expect("the benchmark workflow is valid");
    let c = &wf.config;
    let mut s = ejecta::ic::generate::<3>(c).expect("initial conditions");
    let order = morton_order(&s.pos, &s.id);
    s.permute(&order);
    let space = Space {
        min: [0.0; 3],
        period: [1.0, 0.125, 0.125],
        mirror: [None; 3],
    };
    let eos: Vec<Eos> = c.materials.iter().map(|m| m.eos.clone()).collect();
    let mut d = Derived::default();
    d.resize(s.len());
    d.vel.copy_from_slice(&s.vel);
    d.u.copy_from_slice(&s.u);
    d.rho.copy_from_slice(&s.rho);
    Geometry::Cartesian.rings(&s, &mut d);
    let smoothing = Smoothing {
        eta: c.kernel.eta(3),
        h_min: 0.0,
        h_max: f64::INFINITY,
    };
    // Converge h once with generous lists, then size the lists as a run does.
    for factor in [1.5, 1.06] {
        for (r, &h) in d.search_radius.iter_mut().zip(&s.h) {
            *r = factor * <CubicSpline as Kernel<3>>::support(h);
        }
        let mut tree = Tree::build(&s.pos);
        tree.refresh(&s.pos, &d.search_radius);
        let nb = tree.neighbours(&space, &s.pos, &d.search_radius);
        Ssph::default().weights(&s, &mut d, &eos);
        density::pass::<3, CubicSpline>(&space, &nb, &mut s, &mut d, smoothing, false)
            .expect("no failure")
            .expect("no overflow");
    }
    (s, d, space, eos, smoothing)
}

fn workflow(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("workflows/verification/kh_2d.ej");
    let bytes = std::fs::read(&path).expect("the workflow exists");
    c.bench_function("parse and validate kh_2d.ej", |b| {
        b.iter(|| ejecta::workflow::load_bytes("kh_2d.ej", &bytes, &[]).expect("valid"))
    });
}

fn engine(c: &mut Criterion) {
    let (mut s, mut d, space, eos, smoothing) = setup();
    c.bench_function("tree build (24576 particles)", |b| b.iter(|| Tree::build(&s.pos)));
    let mut tree = Tree::build(&s.pos);
    tree.refresh(&s.pos, &d.search_radius);
    c.bench_function("neighbour search", |b| {
        b.iter(|| tree.neighbours(&space, &s.pos, &d.search_radius))
    });
    let nb = tree.neighbours(&space, &s.pos, &d.search_radius);
    let scheme = Ssph::default();
    scheme.weights(&s, &mut d, &eos);
    let h0 = s.h.clone();
    c.bench_function("density pass", |b| {
        b.iter(|| {
            s.h.copy_from_slice(&h0);
            density::pass::<3, CubicSpline>(&space, &nb, &mut s, &mut d, smoothing, false)
                .expect("no failure")
                .expect("no overflow")
        })
    });
    scheme.close(&s, &mut d, &eos);
    let av = Viscosity {
        alpha: 1.0,
        beta: 2.0,
        balsara: false,
    };
    d.av_limiter.fill(1.0);
    c.bench_function("force pass", |b| {
        b.iter(|| force::pass::<3, CubicSpline>(&space, &nb, &mut s, &mut d, av, false))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = workflow, engine
}
criterion_main!(benches);
