//! The impact scenes of `workflows/impacts/` run from the command line, and
//! `ejecta analyze` measures them: peak shock pressure against the planar
//! impedance-match limit and the published benchmark envelope, crater,
//! ejecta and energy.

mod common;

use common::{ejecta, run, text};
use std::path::Path;

/// The value in the report row that starts with `key`.
fn row(report: &str, key: &str) -> String {
    report
        .lines()
        .find(|l| l.starts_with(&format!("| {key}")))
        .and_then(|l| l.split('|').nth(2))
        .map(|v| v.trim().to_string())
        .unwrap_or_else(|| panic!("no row {key} in:\n{report}"))
}

fn number(cell: &str) -> f64 {
    cell.split_whitespace()
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no number in `{cell}`"))
}

/// The relative energy conservation error of the report's energy row.
fn energy_error(report: &str) -> f64 {
    let energy = row(report, "total energy");
    energy
        .rsplit("error ")
        .next()
        .and_then(|e| e.trim_end_matches(')').parse().ok())
        .unwrap_or_else(|| panic!("no energy error in `{energy}`"))
}

fn analyze(out: &Path) -> String {
    let o = ejecta(&["analyze", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    for file in [
        "impact_frames.csv",
        "impact_peak_pressure.csv",
        "impact_report.md",
        "impact_peak_pressure.png",
        "impact_crater.png",
        "impact_ejecta.png",
    ] {
        assert!(out.join(file).exists(), "{file} missing");
    }
    String::from_utf8(o.stdout).unwrap()
}

/// Al on Al at 5 km/s, planar 2D, 5 CPPR, to 0.9 s (the shock has passed
/// d/a = 10). The planar impedance match bounds the contact pressure from
/// above: 59.9 GPa (docs/references.md §2, computed); under-resolution lowers it.
/// A planar (cylindrical) shock decays more slowly than the benchmark's
/// axisymmetric ones: n below their mean, 1.2.
#[test]
fn al_on_al_2d_peak_pressure_decays_below_the_impedance_match_limit() {
    for scheme in ["ssph", "disph"] {
        let (_dir, out) = run(
            "workflows/impacts/al_on_al_2d.ej",
            &[
                &format!("simulation.scheme={scheme}"),
                "run.end_time=0.9 s",
                "output.every=0.15 s",
            ],
            &[],
        );
        let report = analyze(&out);
        let p_cc = number(&row(&report, "P_cc")) * 1e9;
        assert!(
            (0.6 * 59.9e9..=59.9e9).contains(&p_cc),
            "{scheme}: P_cc {p_cc:e}\n{report}"
        );
        let n = number(&row(&report, "n (P"));
        assert!((0.6..1.2).contains(&n), "{scheme}: n = {n}\n{report}");
        let depth = number(&row(&report, "crater depth"));
        let radius = number(&row(&report, "crater radius"));
        let error = energy_error(&report);
        println!(
            "al_on_al_2d {scheme}: P_cc {:.2} GPa, n {n:.3}, crater depth {depth:.4e} m, radius {radius:.4e} m, energy error {error:.2e}",
            p_cc / 1e9
        );
        // The cavity is well formed: deeper than the projectile radius and wider.
        assert!(depth > 500.0 && radius > 500.0, "{scheme}: {depth} {radius}\n{report}");
        assert!(number(&row(&report, "ejected mass")) > 0.0);
        // 3x the measured 1.17e-3 (SSPH, summed density calibrated; 4.4e-2
        // before the calibration, bound 0.1) and 2.36e-3 (DISPH; 3.8e-3 and
        // 1.5e-3 with the Balsara switch on).
        let bound = if scheme == "ssph" { 3.5e-3 } else { 7e-3 };
        assert!(error.abs() < bound, "{scheme}: energy error {error}");
    }
}

/// Al on Al at 5 km/s in axisymmetric (r, z) geometry, 5 CPPR, to 0.9 s:
/// the geometry of the benchmark's 2D codes, so P_cc and n are compared
/// with their envelope (docs/references.md §1: 40.4 ± 6.2 GPa, n = 1.2 ± 0.1),
/// widened for the low resolution (under-resolution smears the shock and
/// steepens the decay). DISPH, and standard SPH with the continuity
/// density; SSPH with summed density is reported in docs/impacts.md.
#[test]
fn al_on_al_rz_contact_pressure_is_inside_the_benchmark_envelope() {
    // With the energy error allowed: 3x the measured 1.39e-3 (DISPH) and
    // 4.20e-4 (SSPH, continuity density), with the rings' kernel
    // (docs/engine.md); 1.22e-3 and 3.95e-4 with the smoothed radius.
    for (sets, energy_bound) in [
        (&["simulation.scheme=disph"][..], 4.2e-3),
        (
            &["simulation.scheme=ssph", "simulation.scheme.density=continuity"][..],
            1.3e-3,
        ),
    ] {
        let mut all: Vec<&str> = sets.to_vec();
        all.extend(["run.end_time=0.9 s", "output.every=0.15 s"]);
        let (_dir, out) = run("workflows/impacts/al_on_al_rz.ej", &all, &[]);
        let report = analyze(&out);
        let p_cc = number(&row(&report, "P_cc"));
        let n = number(&row(&report, "n (P"));
        let error = energy_error(&report);
        println!("al_on_al_rz {sets:?}: P_cc {p_cc} GPa, n {n}, energy error {error:.2e}");
        assert!(
            (40.4 - 2.0 * 6.2..=40.4 + 2.0 * 6.2).contains(&p_cc),
            "{sets:?}: P_cc {p_cc}\n{report}"
        );
        assert!((1.1..1.8).contains(&n), "{sets:?}: n = {n}\n{report}");
        assert!(error.abs() < energy_bound, "{sets:?}: energy error {error}");
    }
}

/// The glass sphere into water with gravity, and the vertical and oblique
/// 3D scenes, run with both schemes, open a cavity: P_cc, the crater depth
/// on the axis and the crater radius at the surface land within 25 % of the
/// values measured when the bounds were set (the runs are deterministic;
/// the band leaves room for changes to the schemes that move them). The 3D
/// scenes run to 0.33 s, three times their default end time: at 0.11 s the
/// projectile still fills the axis column and no cavity has opened yet.
#[test]
fn glass_on_water_and_3d_scenes_open_a_cavity_with_both_schemes() {
    // Glass on water at half the default resolution (2.5 CPPR): a quarter
    // of the particles.
    let coarse: &[&str] = &[
        "body.projectile.lattice.spacing=0.4 mm",
        "body.water.lattice.spacing=0.4 mm",
    ];
    let longer: &[&str] = &["run.end_time=0.33 s", "output.every=0.033 s"];
    // Measured P_cc (GPa), crater depth and radius (m), SSPH then DISPH,
    // re-measured when the scenes turned the Balsara switch off (the
    // oblique impact moved most: SSPH's P_cc 18.89 to 14.70 GPa, its
    // crater radius 410.3 to 351.9 m), and in (r, z) when the rings took
    // the azimuthally averaged kernel (glass on water: SSPH's crater depth
    // 10.54 to 9.78 mm, its radius 4.89 to 5.84 mm).
    type Measured = [[f64; 3]; 2];
    let scenes: [(&str, &[&str], Measured); 4] = [
        (
            "workflows/impacts/glass_on_water_2d.ej",
            coarse,
            [[16.57, 8.342e-3, 7.287e-3], [14.75, 9.333e-3, 7.278e-3]],
        ),
        (
            "workflows/impacts/glass_on_water_rz.ej",
            coarse,
            [[14.58, 9.778e-3, 5.844e-3], [12.95, 8.162e-3, 5.299e-3]],
        ),
        (
            "workflows/impacts/al_on_al_3d.ej",
            longer,
            [[38.52, 368.7, 911.5], [37.50, 374.3, 922.8]],
        ),
        (
            "workflows/impacts/al_on_al_3d_oblique.ej",
            longer,
            [[14.70, 349.6, 351.9], [16.55, 357.0, 350.6]],
        ),
    ];
    for (workflow, sets, measured) in scenes {
        for (scheme, expected) in ["ssph", "disph"].into_iter().zip(measured) {
            let mut all = vec![format!("simulation.scheme={scheme}")];
            all.extend(sets.iter().map(|s| s.to_string()));
            let refs: Vec<&str> = all.iter().map(String::as_str).collect();
            let (_dir, out) = run(workflow, &refs, &[]);
            let report = analyze(&out);
            let got = [
                number(&row(&report, "P_cc")),
                number(&row(&report, "crater depth")),
                number(&row(&report, "crater radius")),
            ];
            println!(
                "{workflow} {scheme}: P_cc {:.2} GPa, crater depth {:.4e} m, radius {:.4e} m",
                got[0], got[1], got[2]
            );
            for ((what, got), expected) in ["P_cc", "crater depth", "crater radius"].iter().zip(got).zip(expected) {
                assert!(
                    (got / expected - 1.0).abs() < 0.25,
                    "{workflow} {scheme}: {what} {got}, measured {expected}\n{report}"
                );
            }
            if workflow.contains("glass") && scheme == "disph" {
                rendered_materials_cover_their_areas(&out);
            }
        }
    }
}

/// `ejecta render` of the first and last snapshot coloured by material:
/// two panels of the asked width, and at t = 0 the projectile's share of
/// the coloured pixels is its share of the particles (same spacing, so the
/// same share of the area).
fn rendered_materials_cover_their_areas(out: &Path) {
    let png = out.join("materials.png");
    let first = out.join("snapshot_0000.h5");
    let last = out.join("snapshot_0010.h5");
    let args = [
        "render",
        first.to_str().unwrap(),
        last.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
        "--width",
        "400",
    ];
    let o = ejecta(&args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.width, 800);
    let rgb = |x: u32, y: u32| {
        let k = ((y * info.width + x) * 3) as usize;
        [buf[k], buf[k + 1], buf[k + 2]]
    };
    let count = |color: [u8; 3]| {
        (40..info.height - 70)
            .flat_map(|y| (0..info.width / 2).map(move |x| (x, y)))
            .filter(|&(x, y)| rgb(x, y) == color)
            .count() as f64
    };
    let (glass, water) = (
        count(ejecta::render::material_color(0)),
        count(ejecta::render::material_color(1)),
    );
    let s = common::snapshot(out, 0);
    let ids = s.u32_field("MaterialID").unwrap();
    let share = ids.iter().filter(|&&m| m == 0).count() as f64 / ids.len() as f64;
    let drawn = glass / (glass + water);
    assert!(
        (drawn / share - 1.0).abs() < 0.25,
        "projectile share: drawn {drawn}, particles {share}"
    );
}

/// The verdict on the seed's finding in docs/results/impacts-resolution.md
/// is computed by scripts/impact_resolution.py from the runs' frames: given
/// frames whose SSPH/DISPH ratios are set, it names the resolutions where
/// SSPH is ahead by more than 5 % and says from which one on the finding
/// holds, and it writes every frame and both figures.
#[test]
fn the_resolution_verdict_follows_the_ratios_of_the_frames() {
    let Some(python) = common::python("verdict check") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    // (test, CPPR) -> SSPH/DISPH ratio of ejected mass, of rim height and
    // of the mass ejected beyond the rim.
    let ratios = [
        ("al_rz", 5, 1.00, 0.8, 1.3),
        ("al_rz", 10, 1.10, 0.8, 1.3),
        ("al_rz", 20, 1.20, 0.8, 1.3),
        ("glass_rz", 5, 1.20, 1.3, 0.7),
        ("glass_rz", 10, 0.90, 1.3, 0.7),
        ("glass_rz", 20, 1.02, 1.3, 0.7),
    ];
    for (test, cppr, mass, rim, beyond) in ratios {
        for (scheme, f_mass, f_rim, f_beyond) in [("ssph", mass, rim, beyond), ("disph", 1.0, 1.0, 1.0)] {
            let run = dir.path().join(format!("{test}_{cppr}cppr_{scheme}"));
            std::fs::create_dir(&run).unwrap();
            let mut csv = String::from("time_s,ejected_mass_kg,rim_height_m,ejected_beyond_rim_kg\n");
            for k in 0..4 {
                let t = k as f64;
                csv += &format!(
                    "{t:e},{:e},{:e},{:e}\n",
                    f_mass * t,
                    f_rim * 2.0 * t,
                    f_beyond * 0.5 * t
                );
            }
            std::fs::write(run.join("impact_frames.csv"), csv).unwrap();
        }
    }
    std::fs::write(dir.path().join("glass_rz_20cppr_ssph/failed"), "numerical failure").unwrap();
    let (frames, figures) = (dir.path().join("frames.csv"), dir.path().join("figures"));
    let o = std::process::Command::new(&python)
        .arg(common::root().join("scripts/impact_resolution.py"))
        .args([dir.path(), &frames, &figures])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let line = |start: &str| {
        out.lines()
            .find(|l| l.starts_with(start))
            .unwrap_or_else(|| panic!("no line `{start}` in\n{out}"))
            .to_string()
    };
    assert!(line("- **Al on Al at 5 km/s**, ejected mass").ends_with("holds from 10 CPPR on."));
    assert!(line("- **Al on Al at 5 km/s**, rim height").ends_with("does not hold at 20 CPPR: SSPH's is the smaller."));
    assert!(line("- **glass on water at 4.64 km/s**, ejected mass")
        .ends_with("does not hold at 20 CPPR: the two agree within 5 %."));
    assert!(line("- **glass on water at 4.64 km/s**, rim height").ends_with("holds from 5 CPPR on."));
    let beyond = ", the same for the mass ejected beyond two crater radii, moving out,";
    assert!(line(&format!("- **Al on Al at 5 km/s**{beyond}")).ends_with("holds from 5 CPPR on."));
    assert!(line(&format!("- **glass on water at 4.64 km/s**{beyond}"))
        .ends_with("does not hold at 20 CPPR: SSPH's is the smaller."));
    assert!(line("  - 10 CPPR: SSPH/DISPH 1.100 at t = 3 s (SSPH more)").ends_with("in 3 of 3 frames."));
    assert!(line("  - 20 CPPR: SSPH/DISPH 1.020 at t = 3e+06 µs").contains("(a run stopped early)"));
    // Every frame of every run: 12 runs of 4 frames, and the header.
    assert_eq!(std::fs::read_to_string(&frames).unwrap().lines().count(), 12 * 4 + 1);
    for png in ["ejected_mass.png", "ejected_beyond_rim.png", "rim_height.png"] {
        assert!(figures.join(png).metadata().unwrap().len() > 10_000, "{png}");
    }
}
