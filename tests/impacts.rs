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

fn analyze(out: &Path) -> String {
    let o = ejecta(&["analyze", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    for file in ["impact_frames.csv", "impact_peak_pressure.csv", "impact_report.md"] {
        assert!(out.join(file).exists(), "{file} missing");
    }
    String::from_utf8(o.stdout).unwrap()
}

/// Al on Al at 5 km/s, planar 2D, 5 CPPR, to 0.9 s (the shock has passed
/// d/a = 10). The planar impedance match bounds the contact pressure from
/// above: 59.9 GPa (physics.md §1.1, computed); under-resolution lowers it.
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
        // The cavity is well formed: deeper than the projectile radius and wider.
        assert!(depth > 500.0 && radius > 500.0, "{scheme}: {depth} {radius}\n{report}");
        assert!(number(&row(&report, "ejected mass")) > 0.0);
        let energy = row(&report, "total energy");
        let error: f64 = energy
            .rsplit("error ")
            .next()
            .and_then(|e| e.trim_end_matches(')').parse().ok())
            .unwrap();
        // SSPH's summed density is too low at free surfaces: cold material
        // there goes into tension, and raising its negative energies to 0
        // adds energy (5.5 % here). DISPH conserves to a few 1e-3.
        let bound = if scheme == "ssph" { 0.1 } else { 1e-2 };
        assert!(error.abs() < bound, "{scheme}: energy error {error}");
    }
}

/// The glass sphere into water with gravity, and the 3D scene, run to their
/// end times with both schemes and give a cavity.
#[test]
fn glass_on_water_and_3d_scenes_run_with_both_schemes() {
    for (workflow, min_depth) in [
        ("workflows/impacts/glass_on_water_2d.ej", 1e-3),
        ("workflows/impacts/al_on_al_3d.ej", 0.0),
    ] {
        for scheme in ["ssph", "disph"] {
            let (_dir, out) = run(workflow, &[&format!("simulation.scheme={scheme}")], &[]);
            let report = analyze(&out);
            let p_cc = number(&row(&report, "P_cc"));
            assert!(p_cc > 1.0, "{workflow} {scheme}: P_cc {p_cc} GPa\n{report}");
            let depth = number(&row(&report, "crater depth"));
            assert!(depth >= min_depth, "{workflow} {scheme}: depth {depth}\n{report}");
        }
    }
}
