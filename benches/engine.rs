//! Micro-benchmarks of the engine's parts on the benchmark workflow's
//! initial state (workflows/bench/shocktube_3d.ej, 24 576 particles):
//! tree build, neighbour search, the density pass and the force pass;
//! parsing plus validating the largest shipped workflow; and the domain
//! decomposition's halo selection, with the halo sizes it finds (printed
//! for docs/parallel.md's scaling model).
//! `cargo bench`; scripts/bench.sh measures whole runs.

use criterion::{criterion_group, criterion_main, Criterion};
use ejecta::eos::Eos;
use ejecta::kernel::{CubicSpline, Kernel};
use ejecta::parallel::decomposition;
use ejecta::physics::viscosity::Viscosity;
use ejecta::sph::density::{self, Smoothing};
use ejecta::sph::particles::{Derived, State};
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
    let n = s.len();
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
        density::pass::<3, CubicSpline>(&space, &nb, &mut s, &mut d, smoothing, None, 0..n)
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
    let n = s.len();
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
            density::pass::<3, CubicSpline>(&space, &nb, &mut s, &mut d, smoothing, None, 0..n)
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
        b.iter(|| force::pass::<3, CubicSpline, _>(&space, &nb, &mut s, &mut d, av, false, None, 0..n))
    });
}

/// Halo over own particles, mean and largest over the parts, for an SFC
/// decomposition of `pos` into `parts`.
fn halo_ratio(space: &Space<3>, tree: &Tree<3>, pos: &[[f64; 3]], radius: &[f64], parts: usize) -> (f64, f64) {
    let ranges = decomposition::balance(&vec![1; pos.len()], parts);
    let ratios: Vec<f64> = ranges
        .iter()
        .map(|r| {
            let (lo, hi) = ejecta::tree::bounding_box(&pos[r.clone()]);
            let rmax = radius[r.clone()].iter().copied().fold(0.0, f64::max);
            let halo = tree
                .within_reach(space, &lo, &hi, rmax, pos, radius)
                .iter()
                .filter(|&&j| !r.contains(&(j as usize)))
                .count();
            halo as f64 / r.len() as f64
        })
        .collect();
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    (mean, ratios.iter().copied().fold(0.0, f64::max))
}

fn decomposition(c: &mut Criterion) {
    let (s, d, space, _eos, _smoothing) = setup();
    let mut tree = Tree::build(&s.pos);
    tree.refresh(&s.pos, &d.search_radius);
    // A periodic unit cube of n³ particles with the same neighbour number,
    // for the surface-to-volume scaling of compact parts.
    let n = 40usize;
    let dx = 1.0 / n as f64;
    let cube: Vec<[f64; 3]> = (0..n * n * n)
        .map(|k| [(k % n) as f64, (k / n % n) as f64, (k / (n * n)) as f64].map(|c| (c + 0.5) * dx))
        .collect();
    let ids: Vec<u64> = (0..cube.len() as u64).collect();
    let cube: Vec<[f64; 3]> = morton_order(&cube, &ids).iter().map(|&i| cube[i as usize]).collect();
    // 113 neighbours of the cubic spline (γ = 2): H = 2 h = (3·113/4π)^(1/3) Δx.
    let radius = vec![1.06 * (3.0 * 113.0 / (4.0 * std::f64::consts::PI)).cbrt() * dx; cube.len()];
    let unit = Space {
        min: [0.0; 3],
        period: [1.0; 3],
        mirror: [None; 3],
    };
    let mut cube_tree = Tree::build(&cube);
    cube_tree.refresh(&cube, &radius);
    for parts in [2, 4, 8, 16, 32, 64] {
        let (mean, max) = halo_ratio(&space, &tree, &s.pos, &d.search_radius, parts);
        let (cmean, cmax) = halo_ratio(&unit, &cube_tree, &cube, &radius, parts);
        eprintln!(
            "halo/own, {parts} parts: shock tube {:.0} per part: mean {mean:.3}, max {max:.3}; \
             unit cube {:.0} per part: mean {cmean:.3}, max {cmax:.3}",
            s.pos.len() as f64 / parts as f64,
            cube.len() as f64 / parts as f64
        );
    }
    c.bench_function("halo selection, 8 parts (24576 particles)", |b| {
        b.iter(|| halo_ratio(&space, &tree, &s.pos, &d.search_radius, 8))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = workflow, engine, decomposition
}
criterion_main!(benches);
