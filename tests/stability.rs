//! Numerical stability at the extremes, in both schemes: each case either
//! completes with physically sensible results (no NaN, positive density
//! and energy, conserved momentum, the known answer where there is one) or
//! stops early with a clear diagnostic (exit 3), never a panic.

mod common;

use common::{column, ejecta, f64s, root, run, shock_plateau, snapshot, text};
use ejecta::eos::{planar_hugoniot, Eos, Tension};

const SCHEMES: [&str; 2] = ["ssph", "disph"];

fn scheme(s: &str) -> String {
    format!("simulation.scheme={s}")
}

/// Shock tube with a pressure ratio of 1e6: positivity, finite values and
/// momentum conserved to round-off in the periodic tube.
#[test]
fn shock_tube_with_a_pressure_ratio_of_a_million() {
    for s in SCHEMES {
        let (_t, dir) = run("tests/data/workflows/sod_1e6.ej", &[&scheme(s)], &[]);
        let snap = snapshot(&dir, 2);
        let rho = f64s(&snap, "Density");
        let u = f64s(&snap, "InternalEnergy");
        assert!(rho.iter().all(|r| r.is_finite() && *r > 0.0), "{s}: density");
        assert!(u.iter().all(|e| e.is_finite() && *e > 0.0), "{s}: energy");
        let (m, v) = (f64s(&snap, "Masses"), column(&snap, "Velocities", 0));
        let p: f64 = m.iter().zip(&v).map(|(m, v)| m * v).sum();
        let scale: f64 = m.iter().zip(&v).map(|(m, v)| m * v.abs()).sum();
        println!(
            "sod 1e6 {s}: momentum {p:e} of {scale:e}, max density {:.3}",
            rho.iter().fold(0.0f64, |a, b| a.max(*b))
        );
        assert!(p.abs() < 1e-12 * scale, "{s}: momentum {p} of {scale}");
        // The strong-shock compression limit (γ+1)/(γ−1) = 6 of the right state.
        assert!(rho.iter().all(|r| *r < 1.05), "{s}: density above the left state");
    }
}

/// A dense square in light gas at the same pressure, at rest, density
/// ratios 10, 100 and 1000 with equal spacing (so equal mass ratios): the
/// pressure that drives each scheme (ȳ^(1/α) for DISPH, P for SSPH) stays
/// uniform to a bounded scatter for DISPH; SSPH's is reported.
#[test]
fn density_contrasts_up_to_a_thousand_in_pressure_equilibrium() {
    for ratio in [10, 100, 1000] {
        let mut scatter = Vec::new();
        for s in SCHEMES {
            let density = format!("body.square.density={ratio}");
            let (_t, dir) = run(
                "workflows/verification/square_2d.ej",
                &[
                    &scheme(s),
                    &density,
                    "body.square.lattice.spacing=1/32",
                    "run.end_time=0.2",
                    "output.every=0.1",
                ],
                &[],
            );
            let snap = snapshot(&dir, 2);
            let p = snap
                .f64_field("SmoothedPressure")
                .unwrap_or_else(|| snap.f64_field("Pressure").expect("Pressure"))
                .0;
            assert!(p.iter().all(|x| x.is_finite() && *x > 0.0), "{s} 1:{ratio}: pressure");
            scatter.push(ejecta::analysis::pressure_scatter(p));
        }
        println!(
            "contrast 1:{ratio}: pressure scatter {:.3} (ssph), {:.3} (disph)",
            scatter[0], scatter[1]
        );
        // Measured: disph 0.021, 0.042, 0.075; ssph 0.14, 0.18, 0.21.
        assert!(scatter[1] < 0.12, "disph 1:{ratio}: scatter {}", scatter[1]);
        assert!(
            scatter[1] < 0.5 * scatter[0],
            "disph {} should beat ssph {}",
            scatter[1],
            scatter[0]
        );
    }
}

/// A hot gas square expanding into vacuum: the free surface runs out at
/// the escape speed; total energy, positivity and the centre of mass hold.
#[test]
fn hot_gas_expands_into_vacuum() {
    for s in SCHEMES {
        let (_t, dir) = run("tests/data/workflows/expansion_gas_2d.ej", &[&scheme(s)], &[]);
        let (first, last) = (snapshot(&dir, 0), snapshot(&dir, 2));
        let energy = |snap: &ejecta::io::Snapshot| {
            let (m, u, v) = (
                f64s(snap, "Masses"),
                f64s(snap, "InternalEnergy"),
                f64s(snap, "Velocities"),
            );
            (0..m.len())
                .map(|i| m[i] * (u[i] + 0.5 * (v[3 * i].powi(2) + v[3 * i + 1].powi(2))))
                .sum::<f64>()
        };
        let error = energy(&last) / energy(&first) - 1.0;
        let (x, m) = (column(&last, "Coordinates", 0), f64s(&last, "Masses"));
        let centre: f64 = x.iter().zip(m).map(|(x, m)| x * m).sum::<f64>() / m.iter().sum::<f64>();
        let rho = f64s(&last, "Density");
        let u = f64s(&last, "InternalEnergy");
        println!("expansion {s}: energy error {error:+.1e}, centre of mass {centre:+.1e}");
        // Measured: -4.0e-4 (ssph), -3.8e-4 (disph).
        assert!(error.abs() < 2e-3, "{s}: energy error {error}");
        assert!(centre.abs() < 1e-12, "{s}: centre of mass moved to {centre}");
        assert!(
            rho.iter().chain(u).all(|x| x.is_finite() && *x > 0.0),
            "{s}: positivity"
        );
    }
}

/// Noh's implosion in 2D: post-shock density 16 for γ = 5/3.
#[test]
fn noh_2d_post_shock_density() {
    for s in SCHEMES {
        let (_t, dir) = run("tests/data/workflows/noh_2d.ej", &[&scheme(s)], &[]);
        let snap = snapshot(&dir, 1);
        let (x, y) = (column(&snap, "Coordinates", 0), column(&snap, "Coordinates", 1));
        let rho = f64s(&snap, "Density");
        // Behind the shock (at t/3 = 0.1), outside the wall-heated centre.
        let inner: Vec<f64> = (0..rho.len())
            .filter(|&i| (0.03..0.08).contains(&x[i].hypot(y[i])))
            .map(|i| rho[i])
            .collect();
        let mean = inner.iter().sum::<f64>() / inner.len() as f64;
        println!(
            "noh_2d {s}: post-shock density {mean:.2} (exact 16) over {} particles",
            inner.len()
        );
        assert!(rho.iter().all(|r| r.is_finite() && *r > 0.0), "{s}: density");
        // Measured: 14.7 (ssph), 14.4 (disph) at this resolution.
        assert!((mean / 16.0 - 1.0).abs() < 0.2, "{s}: post-shock density {mean}");
    }
}

/// Symmetric Al-on-Al impacts from 0.5 to 50 km/s in 1D: the plateau
/// pressure follows the Tillotson Hugoniot, into its expanded branch.
#[test]
fn aluminium_hugoniot_from_half_to_fifty_km_per_s() {
    let al = Eos::Tillotson(
        ejecta::materials::preset("aluminium")
            .expect("in the library")
            .tillotson(Tension::Allow, 0.0),
    );
    for (speed, end) in [(500.0, "0.6 us"), (20e3, "0.15 us"), (50e3, "0.06 us")] {
        let h = planar_hugoniot(&al, 2700.0, 0.5 * speed).expect("the Hugoniot exists");
        for s in SCHEMES {
            let velocity = format!("body.flyer.velocity=({} km/s)", speed / 1e3);
            let end_time = format!("run.end_time={end}");
            let (_t, dir) = run(
                "workflows/verification/hugoniot_al_1d.ej",
                &[&scheme(s), &velocity, &end_time, "output.every_steps=100000"],
                &[],
            );
            let n = common::snapshots(&dir);
            let snap = snapshot(&dir, n as u32 - 1);
            let (_front, plateau) = shock_plateau(&snap, 0.5 * h.pressure);
            let mean = plateau.iter().sum::<f64>() / plateau.len().max(1) as f64;
            let err = mean / h.pressure - 1.0;
            println!(
                "hugoniot {} km/s {s}: plateau {:.4} GPa vs {:.4} GPa ({:+.2}%) over {} particles",
                speed / 1e3,
                mean / 1e9,
                h.pressure / 1e9,
                100.0 * err,
                plateau.len()
            );
            assert!(plateau.len() > 10, "{s} {speed}: no plateau");
            // Measured: within 0.35 % at every speed.
            assert!(err.abs() < 0.05, "{s} {speed}: plateau {mean} vs {}", h.pressure);
        }
    }
}

/// One particle has no neighbours: its h grows without bound, and the run
/// stops at once with exit 3 naming the quantity and the particle.
#[test]
fn a_lone_particle_stops_with_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let file = root().join("tests/data/workflows/one_particle.ej");
    let out = tmp.path().join("out");
    let o = ejecta(&[
        "run",
        file.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--checkpoint-dir",
        tmp.path().join("ck").to_str().unwrap(),
    ]);
    let report = text(&o);
    assert_eq!(o.status.code(), Some(3), "{report}");
    assert!(
        report.contains("smoothing length") && report.contains("particle"),
        "{report}"
    );
    assert!(!report.contains("panicked"), "{report}");
}
