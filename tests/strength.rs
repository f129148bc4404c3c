//! Material strength (docs/verification.md, "Material strength"): the
//! elastic–plastic aluminium 6061-T6 of workflows/verification/
//! elastic_wave_al_1d.ej, run by the binary with both schemes. An elastic
//! wave must run at the longitudinal sound speed c_L = √(c0² + 4G/(3ρ0)),
//! and a yielding target must carry an elastic precursor at the Hugoniot
//! elastic limit, with the deviatoric stress on the yield surface behind
//! it. Thresholds sit at about 3x the errors measured when they were set.

mod common;

use common::{column, f64s, run, snapshot};
use ejecta::eos::{EquationOfState, MieGruneisen};

const WORKFLOW: &str = "workflows/verification/elastic_wave_al_1d.ej";
const WORKFLOW_2D: &str = "workflows/verification/elastic_wave_al_2d.ej";
const WORKFLOW_3D: &str = "workflows/verification/elastic_wave_al_3d.ej";
const WORKFLOW_RZ: &str = "workflows/verification/elastic_wave_al_rz.ej";
const SCHEMES: [&str; 2] = ["ssph", "disph"];
const RHO0: f64 = 2703.0;
const G: f64 = 27.6e9;
const Y: f64 = 414e6;
// About 3x the measured errors (printed by the tests, in docs/verification.md).
const BOUND_PLATEAU: f64 = 3e-3;
const BOUND_SPEED: f64 = 3e-3;
const BOUND_HEL: f64 = 5e-4;
/// Measured −4.2e-6 (SSPH): the leapfrog's error, which falls with the
/// step (−2.6e-6 at cfl 0.15, −0.8e-6 at 0.075), against −4.6e-7 without
/// strength.
const BOUND_ENERGY: f64 = 1.3e-5;
// 2D plane strain at 20 um spacing: plateau within 0.033 %, front speed
// −0.157 %, precursor +0.270 %, energy −5.3e-6; 3D at 40 um: 0.112 %,
// −0.358 %, +0.657 % and −2.8e-6. The precursor's error follows the
// spacing (+0.014 % at 10 um in 1D): its front is smeared over h.
const BOUND_PLATEAU_2D: f64 = 1e-3;
const BOUND_SPEED_2D: f64 = 5e-3;
const BOUND_HEL_2D: f64 = 8e-3;
const BOUND_ENERGY_2D: f64 = 1.6e-5;
const BOUND_PLATEAU_3D: f64 = 3.5e-3;
const BOUND_SPEED_3D: f64 = 1.1e-2;
const BOUND_HEL_3D: f64 = 2e-2;
const BOUND_ENERGY_3D: f64 = 1e-5;
/// The Johnson–Cook precursor at the HEL of A: measured −0.054 % (SSPH).
const BOUND_HEL_JC: f64 = 1.6e-3;
/// S_yy/S_xx in uniaxial strain: −1/2 within 7.3e-12.
const BOUND_LATERAL: f64 = 3e-11;
/// (r, z) at 50 um, between 0.1 and 1 mm from the axis: plateau within
/// 0.237 %, front speed −0.111 %, S_rr/S_zz within 7.4e-3 of −1/2 (the
/// hoop rate v_r/r of rings that the axis's pressure moves); the energy of
/// the whole disc, whose rim the hoop stress acts on, within 5.5e-5 of the
/// impact's kinetic energy (DISPH; 1.5e-5 SSPH).
const BOUND_PLATEAU_RZ: f64 = 3.5e-3;
const BOUND_SPEED_RZ: f64 = 3.5e-3;
const BOUND_LATERAL_RZ: f64 = 1.5e-2;
const BOUND_ENERGY_RZ: f64 = 1.5e-4;
/// Rings within this distance of the axis: the first two feel the axis's
/// pressure artefact (docs/impacts.md).
const RZ_NEAR_AXIS: std::ops::Range<f64> = 0.1e-3..1e-3;

/// One particle of a profile along x.
#[derive(Clone, Copy)]
struct Row {
    x: f64,
    /// The longitudinal stress σ_x = P − S_xx, compression positive.
    sigma: f64,
    /// The von Mises stress √(3 J₂) over the yield stress.
    yielding: f64,
    /// S_yy/S_xx: −1/2 in uniaxial strain.
    lateral: f64,
    plastic: f64,
}

/// The particles of snapshot `index` along x. S has 1 (1D), 3 (2D: xx,
/// yy, xy) or 5 (3D: xx, yy, xy, xz, yz) components, S_zz = −S_xx − S_yy.
fn stress_profile(dir: &std::path::Path, index: u32) -> (f64, Vec<Row>) {
    profile(dir, index, false)
}

/// The profile of `stress_profile`; with `rings` ((r, z), `WORKFLOW_RZ`)
/// along z over the rings `RZ_NEAR_AXIS`, with S_zz as "xx" and S_rr as
/// "yy".
fn profile(dir: &std::path::Path, index: u32, rings: bool) -> (f64, Vec<Row>) {
    let snap = snapshot(dir, index);
    let radius = column(&snap, "Coordinates", 0);
    let x = if rings {
        column(&snap, "Coordinates", 1)
    } else {
        radius.clone()
    };
    let (p, s) = (f64s(&snap, "Pressure"), f64s(&snap, "DeviatoricStress"));
    let plastic = f64s(&snap, "PlasticStrain");
    let w = s.len() / x.len();
    let row = |i: usize| {
        let c = &s[i * w..(i + 1) * w];
        let (xx, yy, shear) = match w {
            1 => (c[0], -0.5 * c[0], 0.0),
            3 if rings => (c[1], c[0], c[2] * c[2]),
            3 => (c[0], c[1], c[2] * c[2]),
            _ => (c[0], c[1], c[2] * c[2] + c[3] * c[3] + c[4] * c[4]),
        };
        let zz = -xx - yy;
        let j2 = 0.5 * (xx * xx + yy * yy + zz * zz) + shear;
        Row {
            x: x[i],
            sigma: p[i] - xx,
            yielding: (3.0 * j2).sqrt() / Y,
            lateral: yy / xx,
            plastic: plastic[i],
        }
    };
    let near = |i: &usize| !rings || RZ_NEAR_AXIS.contains(&radius[*i]);
    let mut rows: Vec<Row> = (0..x.len()).filter(near).map(row).collect();
    rows.sort_by(|a, b| a.x.total_cmp(&b.x));
    (snap.header.time, rows)
}

/// Where σ_x falls through `level` at the leading front, interpolated
/// between the two particles around it.
fn front(rows: &[Row], level: f64) -> f64 {
    let k = rows.iter().rposition(|r| r.sigma > level).expect("a compressed region");
    let (a, b) = (rows[k], rows[k + 1]);
    a.x + (a.sigma - level) / (a.sigma - b.sigma) * (b.x - a.x)
}

/// Σ m (v²/2 + u) of a snapshot.
fn total_energy(dir: &std::path::Path, index: u32) -> f64 {
    let (kinetic, internal) = energies(dir, index);
    kinetic + internal
}

/// Σ m v²/2 and Σ m u of a snapshot.
fn energies(dir: &std::path::Path, index: u32) -> (f64, f64) {
    let snap = snapshot(dir, index);
    let (m, u) = (f64s(&snap, "Masses"), f64s(&snap, "InternalEnergy"));
    let v = f64s(&snap, "Velocities");
    let w = v.len() / m.len();
    let speed2 = |i: usize| v[i * w..(i + 1) * w].iter().map(|x| x * x).sum::<f64>();
    let kinetic = (0..m.len()).map(|i| 0.5 * m[i] * speed2(i)).sum();
    (kinetic, (0..m.len()).map(|i| m[i] * u[i]).sum())
}

fn mean(v: impl Iterator<Item = f64>) -> (f64, usize) {
    let (sum, n) = v.fold((0.0, 0), |(s, n), x| (s + x, n + 1));
    (sum / n as f64, n)
}

/// The elastic jump of particle velocity `up` into aluminium at rest: its
/// speed U and stress σ_x from the Rankine–Hugoniot conditions
/// ρ0 U = ρ (U − u_p), σ_x = ρ0 U u_p, u = u_p²/2, with
/// σ_x = P(ρ, u) + (4/3) G ln(ρ/ρ0) (Hooke's law in uniaxial strain).
/// A weak jump runs a little faster than c_L: the EOS stiffens.
fn elastic_jump(up: f64) -> (f64, f64) {
    let eos = MieGruneisen::aluminium_6061();
    let mut speed = eos.c0;
    for _ in 0..50 {
        let rho = RHO0 * speed / (speed - up);
        let sigma = eos.pressure(rho, 0.5 * up * up) + 4.0 / 3.0 * G * (rho / RHO0).ln();
        // σ/(ρ0 u_p) ≈ c_L²/U: the geometric mean converges.
        speed = (speed * sigma / (RHO0 * up)).sqrt();
    }
    (speed, RHO0 * speed * up)
}

/// The elastic wave of `workflow` with each scheme: its plateau and front
/// speed against the Rankine–Hugoniot jump; in 2D and 3D also the lateral
/// stress of uniaxial strain, S_yy = −S_xx/2, within `bound_lateral`.
fn elastic_wave(workflow: &str, schemes: &[&str], bound_plateau: f64, bound_speed: f64, bound_lateral: f64) {
    let c0 = MieGruneisen::aluminium_6061().c0;
    let c_l = (c0 * c0 + 4.0 / 3.0 * G / RHO0).sqrt();
    assert!((c_l - 6408.8).abs() < 0.1, "{c_l}");
    // The symmetric impact at 20 m/s sends a jump of 10 m/s.
    let (jump, sigma) = elastic_jump(10.0);
    println!(
        "elastic jump {jump:.1} m/s, {:.3} MPa; c_L {c_l:.1} m/s, c0 {c0} m/s",
        sigma / 1e6
    );
    let last = if workflow == WORKFLOW_RZ { 3 } else { 4 };
    for s in schemes {
        let (_t, dir) = run(workflow, &[&format!("simulation.scheme={s}")], &[]);
        let mut fronts = Vec::new();
        for k in [1, last] {
            let (t, rows) = profile(&dir, k, workflow == WORKFLOW_RZ);
            let plateau: Vec<Row> = rows.iter().filter(|r| (0.3e-3..1e-3).contains(&r.x)).copied().collect();
            let (mean_sigma, n) = mean(plateau.iter().map(|r| r.sigma));
            assert!(n > 60, "{n} particles in the plateau");
            let err = mean_sigma / sigma - 1.0;
            let lateral = plateau.iter().map(|r| (r.lateral + 0.5).abs()).fold(0.0, f64::max);
            println!(
                "elastic {workflow} {s} t = {t:.2e}: plateau {:.3} MPa ({:+.4} %), |S_yy/S_xx + 1/2| <= {lateral:.1e}",
                mean_sigma / 1e6,
                100.0 * err
            );
            assert!(err.abs() < bound_plateau, "{s}: plateau {mean_sigma} vs {sigma}");
            assert!(
                lateral < bound_lateral,
                "{s}: S_yy/S_xx departs from -1/2 by {lateral:e}"
            );
            assert!(rows.iter().all(|r| r.plastic == 0.0), "{s}: the elastic wave yielded");
            fronts.push((t, front(&rows, 0.5 * mean_sigma)));
        }
        let speed = (fronts[1].1 - fronts[0].1) / (fronts[1].0 - fronts[0].0);
        let err = speed / jump - 1.0;
        println!(
            "elastic {workflow} {s}: front speed {speed:.1} m/s ({:+.3} %; c_L {:+.3} %)",
            100.0 * err,
            100.0 * (speed / c_l - 1.0)
        );
        assert!(err.abs() < bound_speed, "{s}: front speed {speed} vs {jump}");
        if workflow == WORKFLOW_RZ {
            // The hoop stress's work on the rim is heat too.
            let (e0, e1) = (total_energy(&dir, 0), total_energy(&dir, last));
            let drift = (e1 - e0) / energies(&dir, 0).0;
            println!("elastic {workflow} {s}: total energy {e0:.6e} -> {e1:.6e} ({drift:+.2e} of the kinetic)");
            assert!(drift.abs() < BOUND_ENERGY_RZ, "{s}: energy {e0} -> {e1}");
        }
    }
}

#[test]
fn an_elastic_wave_runs_at_the_longitudinal_sound_speed() {
    elastic_wave(WORKFLOW, &SCHEMES, BOUND_PLATEAU, BOUND_SPEED, BOUND_LATERAL);
}

#[test]
fn an_elastic_wave_in_plane_strain_is_uniaxial_strain() {
    elastic_wave(WORKFLOW_2D, &SCHEMES, BOUND_PLATEAU_2D, BOUND_SPEED_2D, BOUND_LATERAL);
}

#[test]
fn an_elastic_wave_in_3d_is_uniaxial_strain() {
    elastic_wave(WORKFLOW_3D, &SCHEMES, BOUND_PLATEAU_3D, BOUND_SPEED_3D, BOUND_LATERAL);
}

#[test]
fn an_elastic_wave_along_the_axis_of_rings_is_uniaxial_strain() {
    elastic_wave(
        WORKFLOW_RZ,
        &SCHEMES,
        BOUND_PLATEAU_RZ,
        BOUND_SPEED_RZ,
        BOUND_LATERAL_RZ,
    );
}

/// The state at the Hugoniot elastic limit. Hooke's law integrated in
/// uniaxial strain gives S_xx = −(4/3) G ln(ρ/ρ0), which reaches the yield
/// surface |S_xx| = 2Y/3 at ρ_y = ρ0 exp(Y/(2G)); the EOS gives P there,
/// with the energy of the jump u = σ (1/ρ0 − 1/ρ_y)/2 (Rankine–Hugoniot).
/// In the linear limit σ_HEL = (K + 4G/3) Y/(2G).
fn hugoniot_elastic_limit() -> (f64, f64) {
    hugoniot_elastic_limit_at(Y)
}

/// The same for a material yielding at `y`.
fn hugoniot_elastic_limit_at(y: f64) -> (f64, f64) {
    let eos = MieGruneisen::aluminium_6061();
    let rho_y = RHO0 * (y / (2.0 * G)).exp();
    let mut sigma = 0.0;
    for _ in 0..20 {
        let u = 0.5 * sigma * (1.0 / RHO0 - 1.0 / rho_y);
        sigma = eos.pressure(rho_y, u) + 2.0 / 3.0 * y;
    }
    let k = RHO0 * eos.c0 * eos.c0;
    (sigma, (k + 4.0 / 3.0 * G) * y / (2.0 * G))
}

/// The impact of `workflow` at 200 m/s with each scheme: no stress beyond
/// the yield surface, the plastic region on it, and an elastic precursor
/// at the Hugoniot elastic limit; the total energy holds.
fn precursor(workflow: &str, schemes: &[&str], bound_hel: f64, bound_energy: f64) {
    let (hel, linear) = hugoniot_elastic_limit();
    assert!((linear / 832.6e6 - 1.0).abs() < 1e-4, "{linear}");
    println!("HEL {:.2} MPa (linear elasticity {:.2} MPa)", hel / 1e6, linear / 1e6);
    let velocity = match workflow {
        WORKFLOW => "(200 m/s)",
        WORKFLOW_2D => "(200 m/s, 0 m/s)",
        _ => "(200 m/s, 0 m/s, 0 m/s)",
    };
    for s in schemes {
        // At 1.5 us, before the release from the flyer's back face reaches
        // the target, the precursor is 0.5 mm long.
        let scheme = format!("simulation.scheme={s}");
        let flyer = format!("body.flyer.velocity={velocity}");
        let sets = [scheme.as_str(), flyer.as_str(), "run.end_time=1.5 us"];
        let (_t, dir) = run(workflow, &sets, &[]);
        let (t, rows) = stress_profile(&dir, 6);
        // No stress beyond the yield surface; behind the plastic wave it
        // stays on it, but for a slight elastic unloading (measured
        // within 2e-3).
        let beyond = rows.iter().map(|r| r.yielding - 1.0).fold(f64::MIN, f64::max);
        assert!(beyond < 1e-12, "{s}: |S| beyond the yield surface by {beyond:e}");
        let (on, n) = mean(
            rows.iter()
                .filter(|r| (0.5e-3..4e-3).contains(&r.x))
                .map(|r| r.yielding),
        );
        println!("HEL {workflow} {s}: sqrt(3 J2)/Y behind the plastic wave {on:.5} over {n} particles");
        assert!(n > 300 && (on - 1.0).abs() < 4e-3, "{s}: sqrt(3 J2)/Y = {on}");
        let yielded = rows.iter().filter(|r| r.plastic > 1e-3).count();
        assert!(yielded > 500, "{s}: {yielded} particles yielded");
        // The precursor: at yield (within 1e-3) but not plastic.
        let (precursor, n) = mean(
            rows.iter()
                .filter(|r| r.x > 0.0 && r.plastic == 0.0 && r.yielding > 1.0 - 1e-3)
                .map(|r| r.sigma),
        );
        let err = precursor / hel - 1.0;
        println!(
            "HEL {workflow} {s} t = {t:.2e}: precursor {:.2} MPa over {n} particles ({:+.3} %)",
            precursor / 1e6,
            100.0 * err
        );
        assert!(n >= 8, "{s}: {n} particles in the precursor");
        // The stress's work is heat: the total energy holds.
        let (e0, e1) = (total_energy(&dir, 0), total_energy(&dir, 6));
        println!(
            "HEL {workflow} {s}: total energy {e0:.6e} -> {e1:.6e} ({:+.2e})",
            e1 / e0 - 1.0
        );
        assert!((e1 / e0 - 1.0).abs() < bound_energy, "{s}: energy {e0} -> {e1}");
        assert!(err.abs() < bound_hel, "{s}: precursor {precursor} vs {hel}");
    }
}

#[test]
fn a_yielding_target_carries_an_elastic_precursor_at_the_hugoniot_elastic_limit() {
    precursor(WORKFLOW, &SCHEMES, BOUND_HEL, BOUND_ENERGY);
}

#[test]
fn a_yielding_target_in_plane_strain_carries_the_same_precursor() {
    precursor(WORKFLOW_2D, &SCHEMES, BOUND_HEL_2D, BOUND_ENERGY_2D);
}

#[test]
fn a_yielding_target_in_3d_carries_the_same_precursor() {
    precursor(WORKFLOW_3D, &["ssph"], BOUND_HEL_3D, BOUND_ENERGY_3D);
}

/// Johnson–Cook's flow stress of tests/data/workflows/johnson_cook_al_1d.ej
/// (rate term off) at plastic strain `plastic` and energy `u`.
fn johnson_cook(plastic: f64, u: f64) -> f64 {
    let homologous = (u / 896.0 / (933.0 - 293.0)).clamp(0.0, 1.0);
    (324e6 + 114e6 * plastic.powf(0.42)) * (1.0 - homologous.powf(1.34))
}

/// A target with the Johnson–Cook flow stress of 6061-T6 hit at 200 m/s:
/// the precursor is at the Hugoniot elastic limit of A, and behind the
/// plastic wave the stress lies on the surface hardened by the plastic
/// strain each particle took.
#[test]
fn a_johnson_cook_target_hardens_along_its_flow_stress() {
    let workflow = "tests/data/workflows/johnson_cook_al_1d.ej";
    let (hel, _) = hugoniot_elastic_limit_at(324e6);
    for s in SCHEMES {
        let scheme = format!("simulation.scheme={s}");
        let sets = [scheme.as_str(), "body.flyer.velocity=(200 m/s)", "run.end_time=1.5 us"];
        let (_t, dir) = run(workflow, &sets, &[]);
        let snap = snapshot(&dir, 6);
        let (u, plastic) = (f64s(&snap, "InternalEnergy"), f64s(&snap, "PlasticStrain"));
        let (_, rows) = stress_profile(&dir, 6);
        let x = column(&snap, "Coordinates", 0);
        // The profile's order: by x.
        let mut order: Vec<usize> = (0..x.len()).collect();
        order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
        let ratio: Vec<(f64, f64, f64)> = order
            .iter()
            .zip(&rows)
            .map(|(&i, r)| (r.x, r.yielding * Y / johnson_cook(plastic[i], u[i]), plastic[i]))
            .collect();
        let beyond = ratio.iter().map(|r| r.1 - 1.0).fold(f64::MIN, f64::max);
        assert!(beyond < 1e-12, "{s}: beyond the flow stress by {beyond:e}");
        let behind: Vec<_> = ratio.iter().filter(|r| (0.5e-3..4e-3).contains(&r.0)).collect();
        let (on, n) = mean(behind.iter().map(|r| r.1));
        let (strain, _) = mean(behind.iter().map(|r| r.2));
        println!("Johnson-Cook {s}: sqrt(3 J2)/Y(eps_p, u) behind the plastic wave {on:.5} over {n} particles, mean plastic strain {strain:.5}");
        assert!(n > 300 && (on - 1.0).abs() < 3e-3, "{s}: sqrt(3 J2)/Y = {on}");
        let (precursor, n) = mean(
            rows.iter()
                .filter(|r| r.x > 0.0 && r.plastic == 0.0 && r.yielding * Y > (1.0 - 1e-3) * 324e6)
                .map(|r| r.sigma),
        );
        let err = precursor / hel - 1.0;
        println!(
            "Johnson-Cook {s}: precursor {:.2} MPa over {n} particles, HEL of A {:.2} MPa ({:+.3} %)",
            precursor / 1e6,
            hel / 1e6,
            100.0 * err
        );
        assert!(
            n >= 3 && err.abs() < BOUND_HEL_JC,
            "{s}: precursor {precursor} vs {hel}"
        );
    }
}

/// Snapshots name each material's strength in `/Materials`.
#[test]
fn snapshots_record_the_strength_of_each_material() {
    let (_t, dir) = run(WORKFLOW, &["run.end_time=0.25 us"], &[]);
    let file = hdf5::File::open(dir.join("snapshot_0000.h5")).expect("snapshot opens");
    let g = file.group("Materials/0").expect("material 0");
    let scalar = |n: &str| g.attr(n).and_then(|a| a.read_scalar::<f64>()).expect(n);
    assert_eq!(scalar("ShearModulus"), G);
    assert_eq!(scalar("YieldStress"), Y);
    let model = g
        .attr("Yield")
        .and_then(|a| a.read_raw::<hdf5::types::FixedAscii<64>>());
    assert_eq!(model.expect("Yield")[0].as_str(), "von_mises");
}

/// `ejecta check` names the module, its bytes and the material's strength.
#[test]
fn check_shows_the_strength_of_a_scene() {
    let o = common::ejecta(&["check", WORKFLOW]);
    let text = common::text(&o);
    assert_eq!(o.status.code(), Some(0), "{text}");
    assert!(
        text.contains("physics     hydrodynamics, elastic-plastic strength"),
        "{text}"
    );
    assert!(text.contains("strength 32 B"), "{text}");
    assert!(
        text.contains("strength: G 2.76e10 Pa, von_mises yield stress 4.14e8 Pa"),
        "{text}"
    );
}

/// Particle states of a snapshot keyed by their position in snapshot 0
/// (in units of 1e-7 m): (x, S) per particle.
fn by_start(dir: &std::path::Path, index: u32) -> std::collections::HashMap<(i64, i64), ([f64; 2], Vec<f64>)> {
    let (first, last) = (snapshot(dir, 0), snapshot(dir, index));
    let id = |s: &ejecta::io::Snapshot| s.u64_field("ParticleIDs").expect("ids").to_vec();
    let (ids0, ids) = (id(&first), id(&last));
    let (x0, y0) = (column(&first, "Coordinates", 0), column(&first, "Coordinates", 1));
    let (x, y) = (column(&last, "Coordinates", 0), column(&last, "Coordinates", 1));
    let s = f64s(&last, "DeviatoricStress");
    let start: std::collections::HashMap<u64, (i64, i64)> = (0..ids0.len())
        .map(|i| (ids0[i], ((x0[i] * 1e7).round() as i64, (y0[i] * 1e7).round() as i64)))
        .collect();
    (0..ids.len())
        .map(|i| (start[&ids[i]], ([x[i], y[i]], s[3 * i..3 * i + 3].to_vec())))
        .collect()
}

/// A mirror plane is the scene's other half: a flyer's edge sheared into a
/// block modelled whole and as its half x > 0 with a mirror at x = 0,
/// whose images carry S_xy with the opposite sign. The half's particles
/// end where the whole's do, with the same stress: measured within
/// 2.8e-18 m and 1.4e-12 of the largest |S| (SSPH), after the block has
/// yielded (plastic strain up to 0.135).
#[test]
fn a_mirror_plane_is_the_other_half_of_a_yielding_block() {
    for s in SCHEMES {
        let scheme = format!("simulation.scheme={s}");
        let (_h, half) = run("tests/data/workflows/strength_mirror_half_2d.ej", &[&scheme], &[]);
        let (_f, full) = run("tests/data/workflows/strength_mirror_full_2d.ej", &[&scheme], &[]);
        let (half, full) = (by_start(&half, 1), by_start(&full, 1));
        let largest = full
            .values()
            .flat_map(|(_, s)| s.iter().map(|x| x.abs()))
            .fold(0.0, f64::max);
        let shear = full.values().map(|(_, s)| s[2].abs()).fold(0.0, f64::max);
        let (mut dx, mut ds) = (0.0f64, 0.0f64);
        for (key, (x, stress)) in &half {
            let (y, other) = &full[key];
            dx = dx.max((x[0] - y[0]).abs().max((x[1] - y[1]).abs()));
            let d = stress.iter().zip(other).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            ds = ds.max(d / largest);
        }
        println!("mirror {s}: {} particles, positions within {dx:.1e} m, S within {ds:.1e} of {largest:.3e} Pa (S_xy up to {shear:.3e} Pa)", half.len());
        assert!(
            half.len() == 500 && shear > 1e8,
            "{s}: {} particles, S_xy {shear}",
            half.len()
        );
        assert!(
            dx < 1e-15 && ds < 1e-10,
            "{s}: the half departs from the whole by {dx:e} m, {ds:e} of |S|"
        );
    }
}
