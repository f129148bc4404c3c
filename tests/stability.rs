//! Numerical stability at the extremes, in both schemes: each case either
//! completes with physically sensible results (conserved momentum and
//! energy, a bounded count of negative energies raised to 0, the known
//! answer where there is one) or stops early with a clear diagnostic
//! (exit 3), never a panic. The engine itself stops a run on a NaN or a
//! negative density or energy, so a completed run has none.
//!
//! Thresholds sit at most 3x above the values measured when they were set
//! (each test prints its values), or say why not.
//!
//! Each case prints one `stability-row` line per scheme: outcome, energy
//! error, energies raised to 0, density error (as the case defines it), the
//! shortest time step and wall time. `scripts/stability.sh` gathers them
//! into docs/results/stability.md.

mod common;

use common::{column, f64s, run_stats, snapshot, text};
use ejecta::analysis::measure::shock_plateau;
use ejecta::eos::{planar_hugoniot, Eos};
use std::collections::HashMap;

const SCHEMES: [&str; 2] = ["ssph", "disph"];

fn scheme(s: &str) -> String {
    format!("simulation.scheme={s}")
}

/// One row of the stability table. `density` is the case's density error
/// and what it measures.
fn row(case: &str, s: &str, outcome: &str, stats: &HashMap<String, f64>, density: Option<(f64, &str)>) {
    let get = |k: &str| stats.get(k).copied().unwrap_or(f64::NAN);
    let density = density.map_or("–".to_string(), |(e, what)| {
        format!("{e:.2e} ({})", what.replace('|', "\\|"))
    });
    println!(
        "stability-row | {case} | {s} | {outcome} | {:.1e} | {:.0} | {density} | {:.2e} | {:.2} |",
        get("energy_error"),
        get("energy_clamps"),
        get("min_time_step"),
        get("wall_seconds")
    );
}

/// The negative energies a run raised to 0 (`energy_clamps`) against the
/// count measured for the case: none where none were measured, else within
/// a factor 3 of it.
fn clamps_bounded(stats: &HashMap<String, f64>, what: &str, measured: f64) {
    let n = stats["energy_clamps"];
    if measured == 0.0 {
        assert_eq!(n, 0.0, "{what}: {n} energies raised to 0");
    } else {
        assert!(
            (measured / 3.0..=3.0 * measured).contains(&n),
            "{what}: {n} energies raised to 0, measured {measured}"
        );
    }
}

/// A run that must fail: its exit code and report.
fn run_failing(workflow: &str, sets: &[&str]) -> (Option<i32>, String) {
    let (_dir, _out, o) = common::launch(workflow, sets, &[]);
    let report = text(&o);
    assert!(!report.contains("panicked"), "{report}");
    (o.status.code(), report)
}

/// Shock tubes with pressure ratios of 1e3 and 1e6: positivity, finite
/// values, momentum conserved to round-off in the periodic tube, and the
/// density's L1 error against the exact Riemann solution.
#[test]
fn shock_tubes_with_pressure_ratios_of_a_thousand_and_a_million() {
    for p_right in [1e-3, 1e-6] {
        let exact = ejecta::analysis::PeriodicRiemann::new(
            ejecta::analysis::RiemannState::new(1.0, 0.0, 1.0),
            ejecta::analysis::RiemannState::new(0.125, 0.0, p_right),
            1.4,
            (-1.0, 1.0),
            0.0,
        )
        .expect("valid states");
        let pressure = format!("body.right.pressure={p_right}");
        for s in SCHEMES {
            let (_t, dir, stats) = run_stats("tests/data/workflows/sod_1e6.ej", &[&scheme(s), &pressure]);
            let snap = snapshot(&dir, 2);
            let rho = f64s(&snap, "Density");
            let (m, v) = (f64s(&snap, "Masses"), column(&snap, "Velocities", 0));
            let p: f64 = m.iter().zip(&v).map(|(m, v)| m * v).sum();
            let scale: f64 = m.iter().zip(&v).map(|(m, v)| m * v.abs()).sum();
            let x = column(&snap, "Coordinates", 0);
            let t = snap.header.time;
            let l1 = ejecta::analysis::l1_error(
                &x,
                rho,
                |x| exact.sample(x, t).expect("before the fans meet").rho,
                (-0.5, 0.5),
            );
            println!(
                "sod 1:{:.0e} {s}: momentum {p:e} of {scale:e}, L1(rho) {l1:.4}",
                1.0 / p_right
            );
            // Round-off, whose size depends on the summation order: measured
            // below 5e-16 of the scale.
            assert!(p.abs() < 1e-12 * scale, "{s}: momentum {p} of {scale}");
            // The strong-shock compression limit (γ+1)/(γ−1) = 6 of the right state.
            assert!(rho.iter().all(|r| *r < 1.05), "{s}: density above the left state");
            assert!(l1 < 0.012, "{s}: L1(rho) {l1}");
            clamps_bounded(&stats, s, 0.0);
            row(
                &format!("shock tube, pressure ratio {:.0e}", 1.0 / p_right),
                s,
                "completes",
                &stats,
                Some((l1, "L1 against the exact solution")),
            );
        }
    }
}

/// Mean |ρ/ρ0 − 1| over the particles of a snapshot, ρ0 per body.
fn density_drift(snap: &ejecta::io::Snapshot, rho0: impl Fn(u32) -> f64) -> f64 {
    let rho = f64s(snap, "Density");
    let body = snap.u32_field("BodyID").expect("BodyID");
    rho.iter()
        .zip(body)
        .map(|(r, &b)| (r / rho0(b) - 1.0).abs())
        .sum::<f64>()
        / rho.len() as f64
}

/// A dense square in light gas at the same pressure, at rest, density
/// ratios 10, 100 and 1000 with equal spacing (so equal mass ratios): the
/// pressure that drives each scheme (ȳ^(1/α) for DISPH, P for SSPH) stays
/// uniform to a bounded scatter for DISPH; SSPH's is reported.
#[test]
fn density_contrasts_up_to_a_thousand_in_pressure_equilibrium() {
    // DISPH's pressure scatter, twice the value measured for each ratio.
    for (ratio, bound) in [(10, 0.042), (100, 0.084), (1000, 0.15)] {
        let mut scatter = Vec::new();
        for s in SCHEMES {
            let density = format!("body.square.density={ratio}");
            let (_t, dir, stats) = run_stats(
                "workflows/verification/square_2d.ej",
                &[
                    &scheme(s),
                    &density,
                    "body.square.lattice.spacing=1/32",
                    "run.end_time=0.2",
                    "output.every=0.1",
                ],
            );
            let snap = snapshot(&dir, 2);
            let p = snap
                .f64_field("SmoothedPressure")
                .unwrap_or_else(|| snap.f64_field("Pressure").expect("Pressure"))
                .0;
            scatter.push(ejecta::analysis::pressure_scatter(p));
            clamps_bounded(&stats, s, 0.0);
            let drift = density_drift(&snap, |b| if b == 0 { f64::from(ratio) } else { 1.0 });
            row(
                &format!("density contrast 1:{ratio} at equal pressure"),
                s,
                &format!("completes; pressure scatter {:.3}", scatter[scatter.len() - 1]),
                &stats,
                Some((drift, "mean |ρ/ρ0 − 1|")),
            );
        }
        println!(
            "contrast 1:{ratio}: pressure scatter {:.3} (ssph), {:.3} (disph)",
            scatter[0], scatter[1]
        );
        assert!(scatter[1] < bound, "disph 1:{ratio}: scatter {}", scatter[1]);
        assert!(
            scatter[1] < 0.5 * scatter[0],
            "disph {} should beat ssph {}",
            scatter[1],
            scatter[0]
        );
    }
}

/// Total energy Σ m (u + v²/2) of a snapshot.
fn total_energy(snap: &ejecta::io::Snapshot) -> f64 {
    let (m, u, v) = (
        f64s(snap, "Masses"),
        f64s(snap, "InternalEnergy"),
        f64s(snap, "Velocities"),
    );
    (0..m.len())
        .map(|i| m[i] * (u[i] + 0.5 * (v[3 * i].powi(2) + v[3 * i + 1].powi(2) + v[3 * i + 2].powi(2))))
        .sum::<f64>()
}

/// A hot gas square expanding into vacuum: the free surface runs out at
/// the escape speed; total energy, positivity and the centre of mass hold.
#[test]
fn hot_gas_expands_into_vacuum() {
    for s in SCHEMES {
        let (_t, dir, stats) = run_stats("tests/data/workflows/expansion_gas_2d.ej", &[&scheme(s)]);
        let (first, last) = (snapshot(&dir, 0), snapshot(&dir, 2));
        let error = total_energy(&last) / total_energy(&first) - 1.0;
        let (x, m) = (column(&last, "Coordinates", 0), f64s(&last, "Masses"));
        let centre: f64 = x.iter().zip(m).map(|(x, m)| x * m).sum::<f64>() / m.iter().sum::<f64>();
        println!("expansion {s}: energy error {error:+.1e}, centre of mass {centre:+.1e}");
        assert!(error.abs() < 1.2e-3, "{s}: energy error {error}");
        // Round-off: measured below 2e-17.
        assert!(centre.abs() < 1e-12, "{s}: centre of mass moved to {centre}");
        clamps_bounded(&stats, s, 0.0);
        row("hot gas expanding into vacuum", s, "completes", &stats, None);
    }
}

/// The same expansion with `h_max` below the h the expanding gas needs:
/// the run completes, and the log and the summary say how many particle
/// evaluations were held at h_max.
#[test]
fn particles_reaching_h_max_are_reported() {
    for s in SCHEMES {
        let (_dir, out, o) = common::launch(
            "tests/data/workflows/expansion_gas_2d.ej",
            &[&scheme(s), "simulation.kernel.h_max=0.02"],
            &["--stats"],
        );
        let report = text(&o);
        assert_eq!(o.status.code(), Some(0), "{report}");
        let stats = common::stats(&o);
        let held = stats["h_max_clamps"];
        println!("h_max {s}: {held} particle evaluations held at h_max");
        // Initial h = 0.013; the square doubles its size by t = 0.3: about
        // 1.2e5 evaluations held.
        assert!(held > 6e4, "{s}: {held}");
        assert!(report.contains("reached h_max = 2e-2 m"), "{report}");
        let h = f64s(&snapshot(&out, 2), "SmoothingLength")
            .iter()
            .fold(0.0f64, |a, b| a.max(*b));
        assert!(h <= 0.02, "{s}: h {h} above h_max");
        clamps_bounded(&stats, s, 0.0);
        row(
            "hot gas expanding with h reaching h_max",
            s,
            &format!("completes; {held:.0} evaluations held at h_max, reported"),
            &stats,
            None,
        );
    }
}

/// Noh's implosion in 2D: post-shock density 16 for γ = 5/3.
#[test]
fn noh_2d_post_shock_density() {
    for s in SCHEMES {
        let (_t, dir, stats) = run_stats("tests/data/workflows/noh_2d.ej", &[&scheme(s)]);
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
        assert!((mean / 16.0 - 1.0).abs() < 0.2, "{s}: post-shock density {mean}");
        clamps_bounded(&stats, s, 0.0);
        row(
            "Noh implosion, 2D",
            s,
            "completes",
            &stats,
            Some(((mean / 16.0 - 1.0).abs(), "post-shock density against 16")),
        );
    }
}

/// Noh's implosion in 3D, on an octant behind three mirror planes:
/// post-shock density 64 for γ = 5/3, reached to within the resolution's
/// smearing (the shocked region is 7 lattice spacings across at t = 0.3).
#[test]
fn noh_3d_post_shock_density() {
    for s in SCHEMES {
        let (_t, dir, stats) = run_stats("tests/data/workflows/noh_3d.ej", &[&scheme(s)]);
        let snap = snapshot(&dir, 1);
        let pos = f64s(&snap, "Coordinates");
        assert!(pos.iter().all(|&c| c >= 0.0), "{s}: a particle crossed a mirror plane");
        let rho = f64s(&snap, "Density");
        let inner: Vec<f64> = (0..rho.len())
            .filter(|&i| {
                (0.04..0.08).contains(&(pos[3 * i].powi(2) + pos[3 * i + 1].powi(2) + pos[3 * i + 2].powi(2)).sqrt())
            })
            .map(|i| rho[i])
            .collect();
        let mean = inner.iter().sum::<f64>() / inner.len() as f64;
        println!(
            "noh_3d {s}: post-shock density {mean:.2} (exact 64) over {} particles",
            inner.len()
        );
        assert!((mean / 64.0 - 1.0).abs() < 0.4, "{s}: post-shock density {mean}");
        clamps_bounded(&stats, s, 0.0);
        assert!(
            stats["energy_error"].abs() < 5e-3,
            "{s}: energy error {}",
            stats["energy_error"]
        );
        row(
            "Noh implosion, 3D (octant)",
            s,
            "completes",
            &stats,
            Some(((mean / 64.0 - 1.0).abs(), "post-shock density against 64")),
        );
    }
}

/// Symmetric Al-on-Al impacts from 0.5 to 50 km/s in 1D: the plateau
/// pressure follows the Tillotson Hugoniot, into its expanded branch. The
/// free rear faces of flyer and target go into tension, where the run
/// raises negative energies to 0: their count is bounded per case.
#[test]
fn aluminium_hugoniot_from_half_to_fifty_km_per_s() {
    let al = Eos::Tillotson(common::aluminium());
    // Per speed, SSPH then DISPH: the measured plateau pressure and density
    // errors and energies raised to 0.
    let cases = [
        (500.0, "0.6 us", [(3.5e-3, 1.2e-4, 206193.0), (1e-4, 2.0e-5, 178915.0)]),
        (
            20e3,
            "0.15 us",
            [(3e-4, 1.35e-3, 566084.0), (1.4e-3, 2.06e-3, 348587.0)],
        ),
        (50e3, "0.06 us", [(1e-4, 6.2e-3, 619406.0), (3.1e-3, 7.72e-3, 500812.0)]),
    ];
    for (speed, end, measured) in cases {
        let h = planar_hugoniot(&al, 2700.0, 0.5 * speed).expect("the Hugoniot exists");
        for (s, (p_measured, rho_measured, clamps)) in SCHEMES.into_iter().zip(measured) {
            let velocity = format!("body.flyer.velocity=({} km/s)", speed / 1e3);
            let end_time = format!("run.end_time={end}");
            let (_t, dir, stats) = run_stats(
                "workflows/verification/hugoniot_al_1d.ej",
                &[&scheme(s), &velocity, &end_time, "output.every_steps=100000"],
            );
            let n = common::snapshots(&dir);
            let snap = snapshot(&dir, n as u32 - 1);
            let (front, plateau) = shock_plateau(&snap, 1, 0.5 * h.pressure).expect("a plateau");
            let mean = plateau.iter().sum::<f64>() / plateau.len().max(1) as f64;
            let err = mean / h.pressure - 1.0;
            // The plateau's density against the Hugoniot's, over the same particles.
            let (x, rho) = (column(&snap, "Coordinates", 0), f64s(&snap, "Density"));
            let body = snap.u32_field("BodyID").expect("BodyID");
            let shocked: Vec<f64> = (0..x.len())
                .filter(|&i| body[i] == 1 && x[i] > 0.25 * front && x[i] < 0.75 * front)
                .map(|i| rho[i])
                .collect();
            let rho_err = shocked.iter().sum::<f64>() / shocked.len().max(1) as f64 / h.density - 1.0;
            println!(
                "hugoniot {} km/s {s}: plateau {:.4} GPa vs {:.4} GPa ({:+.2}%) over {} particles, density {:+.2}%",
                speed / 1e3,
                mean / 1e9,
                h.pressure / 1e9,
                100.0 * err,
                plateau.len(),
                100.0 * rho_err
            );
            assert!(plateau.len() > 10, "{s} {speed}: no plateau");
            // 3x the measured errors, but no bound below 2e-3: a snapshot's
            // SSPH pressure belongs to the predicted state and differs from
            // the EOS of the written density by up to 1.5e-3, which is not
            // an error of the shock.
            let bound = |measured: f64| (3.0 * measured).max(2e-3);
            assert!(
                err.abs() < bound(p_measured),
                "{s} {speed}: plateau {mean} vs {}",
                h.pressure
            );
            assert!(
                rho_err.abs() < bound(rho_measured),
                "{s} {speed}: plateau density off by {rho_err}"
            );
            clamps_bounded(&stats, &format!("{s} {speed}"), clamps);
            row(
                &format!("Al on Al at {} km/s (1D)", speed / 1e3),
                s,
                &format!("completes; plateau pressure {:+.2} %", 100.0 * err),
                &stats,
                Some((rho_err.abs(), "plateau density against the Hugoniot")),
            );
        }
    }
}

/// An aluminium block released from 11 % cold compression into vacuum,
/// with its energy on the isentrope through the reference state. The
/// rarefactions from its faces meet at the centre in tension beyond the
/// Tillotson cut (0.8 ρ0), so the strengthless block breaks up: the run
/// must complete without NaN or negative density, conserve momentum, and
/// report the energies it raises to 0 where the discrete energy equation
/// dips below zero near u = 0, and the energy they add. SSPH's fragments
/// clump into rings (the tensile instability); DISPH's spread more evenly.
/// SSPH's summed density measured an error of 0.258 with 23 704 raised
/// energies before its initial state was calibrated and the default
/// tension became `zero`.
#[test]
fn aluminium_block_released_from_compression() {
    let al = common::aluminium();
    let u = ejecta::eos::isentrope_energy(&al, 2700.0, 0.0, 3000.0, 400).expect("the isentrope");
    let energy = format!("body.block.internal_energy={u} J/kg");
    // Measured energy errors and energies raised to 0, SSPH then DISPH.
    for (s, (error, clamps)) in SCHEMES.into_iter().zip([(4.91e-4, 0.0), (0.127, 28120.0)]) {
        let (_t, dir, stats) = run_stats("tests/data/workflows/released_al_2d.ej", &[&scheme(s), &energy]);
        let (first, last) = (snapshot(&dir, 0), snapshot(&dir, 4));
        let rms = |snap: &ejecta::io::Snapshot| {
            let (x, y) = (column(snap, "Coordinates", 0), column(snap, "Coordinates", 1));
            (x.iter().zip(&y).map(|(x, y)| x * x + y * y).sum::<f64>() / x.len() as f64).sqrt()
        };
        let growth = rms(&last) / rms(&first);
        let (m, v) = (f64s(&last, "Masses"), f64s(&last, "Velocities"));
        let px: f64 = (0..m.len()).map(|i| m[i] * v[3 * i]).sum();
        let scale: f64 = (0..m.len()).map(|i| m[i] * v[3 * i].abs()).sum();
        println!(
            "released Al {s}: u0 {u:.4e} J/kg, rms radius x{growth:.2}, energy error {:+.2e} with {} clamps injecting {:.2e}, momentum {px:e} of {scale:e}",
            stats["energy_error"], stats["energy_clamps"], stats["energy_injected_relative"]
        );
        assert!(growth > 1.1, "{s}: the block did not expand: x{growth}");
        assert!(px.abs() < 1e-10 * scale, "{s}: momentum {px} of {scale}");
        clamps_bounded(&stats, s, clamps);
        // The energy the clamps add is booked: it accounts for the error up
        // to the integration's own (measured 4.9e-4 and 1.0e-3).
        let unbooked = stats["energy_error"] - stats["energy_injected_relative"];
        assert!(unbooked.abs() < 2.5e-3, "{s}: {unbooked} of the energy is not booked");
        // A fraction of the small stored compression energy, all of it from
        // raised energies: within 1.5x of the measured error, either sign.
        assert!(
            stats["energy_error"].abs() < 1.5 * error,
            "{s}: energy error {}, measured {error}",
            stats["energy_error"]
        );
        row(
            "Al block released from 11 % compression",
            s,
            &format!(
                "completes; breaks up (rms radius ×{growth:.2}); {:.0} negative energies raised to 0, reported",
                stats["energy_clamps"]
            ),
            &stats,
            None,
        );
    }
}

/// Cold gas (P = 1e-12) in uniform bulk flow through a periodic box: with
/// no pressure and no relative motion nothing limits the step but the
/// outputs, and after four crossings every particle is where the flow
/// took it, exactly, with none lost or duplicated.
#[test]
fn cold_pressureless_bulk_flow_crosses_the_box() {
    for s in SCHEMES {
        let (_t, dir, stats) = run_stats("tests/data/workflows/cold_flow_2d.ej", &[&scheme(s)]);
        let (first, last) = (snapshot(&dir, 0), snapshot(&dir, 4));
        let t = last.header.time;
        let (x0, y0) = (column(&first, "Coordinates", 0), column(&first, "Coordinates", 1));
        let (id0, id) = (
            first.u64_field("ParticleIDs").expect("ids"),
            last.u64_field("ParticleIDs").expect("ids"),
        );
        assert_eq!(id0, id, "{s}: ids in order, none lost or duplicated");
        let (x, y) = (column(&last, "Coordinates", 0), column(&last, "Coordinates", 1));
        let wrap = |a: f64| a - a.floor();
        let off = (0..x.len())
            .map(|i| {
                let dx = (wrap(x0[i] + t) - x[i]).abs();
                let dy = (wrap(y0[i] + 0.5 * t) - y[i]).abs();
                dx.min(1.0 - dx).max(dy.min(1.0 - dy))
            })
            .fold(0.0f64, f64::max);
        // Against the start: the summed density of a lattice is not exactly ρ0.
        let (rho0, rho) = (f64s(&first, "Density"), f64s(&last, "Density"));
        let drift = rho
            .iter()
            .zip(rho0)
            .map(|(r, r0)| (r / r0 - 1.0).abs())
            .fold(0.0f64, f64::max);
        println!("cold flow {s}: t = {t}, largest displacement error {off:e}, density drift {drift:e}");
        // Exact to round-off: measured 0 and 2e-16.
        assert!(off < 1e-12, "{s}: a particle is {off} off its path");
        assert!(drift < 1e-12, "{s}: density drift {drift}");
        clamps_bounded(&stats, s, 0.0);
        row(
            "cold pressureless bulk flow, 4 box crossings",
            s,
            "completes; paths exact",
            &stats,
            Some((drift, "max |ρ/ρ(0) − 1|")),
        );
    }
}

/// The square test to 10 times its usual end time: the contact stays in
/// pressure balance for DISPH and the energy drift stays bounded.
#[test]
fn square_test_to_ten_times_its_end_time() {
    let mut scatter = Vec::new();
    // 3x the measured energy errors, 2.9e-5 (SSPH) and 2.0e-6 (DISPH).
    for (s, energy_bound) in SCHEMES.into_iter().zip([8.7e-5, 6e-6]) {
        let (_t, dir, stats) = run_stats(
            "workflows/verification/square_2d.ej",
            &[&scheme(s), "run.end_time=10", "output.every=5"],
        );
        let snap = snapshot(&dir, 2);
        assert!((snap.header.time - 10.0).abs() < 1e-12);
        let f = ejecta::analysis::measure::Measure::Square2d
            .figures(&dir)
            .expect("measured");
        let (p, shape) = (f[0].value, f[1].value);
        let drift = density_drift(&snap, |b| if b == 0 { 4.0 } else { 1.0 });
        println!(
            "square to t = 10 {s}: pressure scatter {p:.3}, shape error {shape:.3}, energy error {:.1e}",
            stats["energy_error"]
        );
        assert!(
            stats["energy_error"].abs() < energy_bound,
            "{s}: energy {}",
            stats["energy_error"]
        );
        clamps_bounded(&stats, s, 0.0);
        row(
            "square test to t = 10 (10×)",
            s,
            &format!("completes; pressure scatter {p:.3}, shape error {shape:.3}"),
            &stats,
            Some((drift, "mean |ρ/ρ0 − 1|")),
        );
        scatter.push(p);
    }
    assert!(scatter[1] < 0.5 * scatter[0] && scatter[1] < 0.08, "{scatter:?}");
}

/// The Gresho–Chan vortex to t = 10, 10 times its usual end time: the
/// energy drift stays bounded; the vortex decays by viscosity and noise,
/// measured by the L1 error of v_φ at t = 1 and t = 10.
#[test]
fn gresho_vortex_to_ten_times_its_end_time() {
    for s in SCHEMES {
        let (_t, dir, stats) = run_stats("tests/data/workflows/gresho_2d.ej", &[&scheme(s)]);
        let l1 = |k: u32| {
            let snap = snapshot(&dir, k);
            let (x, y) = (column(&snap, "Coordinates", 0), column(&snap, "Coordinates", 1));
            let (vx, vy) = (column(&snap, "Velocities", 0), column(&snap, "Velocities", 1));
            let n = x.len() as f64;
            (0..x.len())
                .map(|i| {
                    let r = x[i].hypot(y[i]).max(1e-12);
                    let v_phi = (-y[i] * vx[i] + x[i] * vy[i]) / r;
                    (v_phi - ejecta::analysis::gresho_v_phi(r)).abs()
                })
                .sum::<f64>()
                / n
        };
        let (early, late) = (l1(1), l1(10));
        println!(
            "gresho {s}: L1(v_phi) {early:.3} at t = 1, {late:.3} at t = 10; energy error {:.1e}",
            stats["energy_error"]
        );
        assert!(early < 0.1, "{s}: L1 at t = 1 {early}");
        assert!(late < 0.3, "{s}: L1 at t = 10 {late}");
        assert!(
            stats["energy_error"].abs() < 1e-3,
            "{s}: energy {}",
            stats["energy_error"]
        );
        clamps_bounded(&stats, s, 0.0);
        row(
            "Gresho vortex to t = 10 (10×)",
            s,
            &format!("completes; L1(v_φ) {early:.3} at t = 1, {late:.3} at t = 10"),
            &stats,
            None,
        );
    }
}

/// A uniform gas at rest with a particle exactly on the periodic boundary
/// stays exactly at rest: the wrap is consistent.
#[test]
fn a_particle_on_the_periodic_boundary_changes_nothing() {
    for s in SCHEMES {
        let (_t, dir, stats) = run_stats("tests/data/workflows/boundary_particle_1d.ej", &[&scheme(s)]);
        let (first, last) = (snapshot(&dir, 0), snapshot(&dir, 2));
        let x0 = column(&first, "Coordinates", 0);
        assert!(x0.contains(&-1.0), "{s}: a particle starts on the boundary");
        let v = column(&last, "Velocities", 0);
        let rho = f64s(&last, "Density");
        let vmax = v.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let drift = rho.iter().map(|r| (r - 1.0).abs()).fold(0.0f64, f64::max);
        println!("boundary particle {s}: max speed {vmax:e}, density drift {drift:e}");
        // At rest to round-off: measured below 4e-14.
        assert!(vmax < 1e-12, "{s}: speed {vmax}");
        // SSPH sums the density over the lattice (measured 6.5e-4 off ρ0);
        // DISPH evolves it, so its drift is round-off (measured 1.4e-14).
        let bound = if s == "ssph" { 1e-3 } else { 1e-12 };
        assert!(drift < bound, "{s}: density {drift}");
        clamps_bounded(&stats, s, 0.0);
        row(
            "a particle exactly on a periodic boundary",
            s,
            "completes; stays at rest",
            &stats,
            Some((drift, "max |ρ/ρ0 − 1|")),
        );
    }
}

fn failure_row(case: &str, s: &str, outcome: &str) {
    println!("stability-row | {case} | {s} | {outcome} | – | – | – | – | – |");
}

/// One particle has no neighbours, and two particles a spacing apart too
/// few: h would grow without bound, so validation refuses the scene
/// (exit 1) at the lattice spacing before anything runs.
#[test]
fn one_or_two_particles_are_refused_with_a_clear_error() {
    for (case, file) in [
        ("a single particle", "tests/data/workflows/one_particle.ej"),
        ("two particles", "tests/data/workflows/two_particles.ej"),
    ] {
        for s in SCHEMES {
            let (code, report) = run_failing(file, &[&scheme(s)]);
            // Refused before anything runs, at the lattice spacing.
            assert_eq!(code, Some(1), "{report}");
            assert!(report.contains(&format!("{file}:4:")), "{report}");
            assert!(
                report.contains("the scene holds") && report.contains("its smoothing lengths need"),
                "{report}"
            );
            failure_row(
                case,
                s,
                "refused by validation (exit 1) at the body's `spacing`: \"the scene holds N particles, fewer than its smoothing lengths need\"",
            );
        }
    }
}

/// Bodies fill space exclusively, so no two particles can start at the
/// same place: a body whose every site is taken by an earlier one is an
/// error, not a set of coincident particles.
#[test]
fn a_body_that_would_only_duplicate_another_is_refused() {
    let tmp = tempfile::tempdir().expect("temporary directory");
    let file = tmp.path().join("coincident.ej");
    std::fs::write(
        &file,
        "simulation \"coincident\" { dimensions 2 domain { min (0, 0) max (1, 1) boundary periodic } }\n\
         material gas { eos ideal_gas { gamma 5/3 } }\n\
         body a { material gas region box { min (0, 0) max (1, 1) } lattice cubic { spacing 0.05 } density 1 pressure 1 }\n\
         body b { material gas region box { min (0.4, 0.4) max (0.6, 0.6) } lattice cubic { spacing 0.05 } density 1 pressure 1 }\n\
         run { end_time 0.1 }\n",
    )
    .expect("write");
    let (code, report) = run_failing(file.to_str().expect("utf-8"), &[]);
    assert_eq!(code, Some(1), "{report}");
    assert!(report.contains("body `b` has no particles"), "{report}");
    failure_row(
        "coincident particles (a body over another)",
        "both",
        "refused at set-up: \"body `b` has no particles\"",
    );
}
