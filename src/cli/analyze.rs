//! `ejecta analyze RUN_DIR`: impact diagnostics over a run's snapshots,
//! written as CSV and a Markdown report into the run directory.

use crate::analysis::impact::{self, Frame, PeakProfile, Scene, DECAY_RANGE};
use crate::analysis::measure::snapshot_paths;
use crate::config::Config;
use crate::error::Error;
use crate::io::{self, read_snapshot};
use crate::render::plot::{plot, Axes, Series};
use std::fmt::Write;
use std::path::Path;

fn write(path: &Path, text: &str) -> Result<(), Error> {
    io::write_text_atomically(path, text).map_err(|e| Error::io("write", path, e))
}

/// The run's initial state: the diagnostics measure against it, so a
/// directory without it is refused rather than measured from a later one.
fn initial(dir: &Path, paths: &[std::path::PathBuf]) -> Result<io::Snapshot, Error> {
    let first = read_snapshot(&paths[0])?;
    if first.header.step != 0 {
        return Err(Error::invalid(format!(
            "{} holds no initial snapshot (snapshot_0000.h5, step 0): its first is {} at step {}, t = {:e} s; \
             crater, ejecta and peak pressures are measured against the initial state",
            dir.display(),
            paths[0].display(),
            first.header.step,
            first.header.time
        )));
    }
    Ok(first)
}

/// An analysis error about the file or directory `p`.
fn located(p: &Path) -> impl Fn(String) -> Error + '_ {
    move |e| Error::invalid(format!("{}: {e}", p.display()))
}

/// Writes the CSV files, figures and report into `dir`; returns the report.
pub fn analyze(dir: &Path) -> Result<String, Error> {
    let paths = snapshot_paths(dir)?;
    let first = initial(dir, &paths)?;
    let config = Config::from_ron(&first.resolved_config).map_err(|e| located(&paths[0])(e.to_string()))?;
    let scene = Scene::from_config(&config).map_err(located(&paths[0]))?;
    let mut frames: Vec<Frame> = Vec::with_capacity(paths.len());
    let mut last = None;
    for p in &paths {
        let s = read_snapshot(p)?;
        frames.push(impact::frame(&scene, &s).map_err(located(p))?);
        last = Some(s);
    }
    let last = last.unwrap_or_else(|| first.clone());
    let profile = impact::peak_profile(&scene, &first, &last, scene.spacing).map_err(located(dir))?;
    // SPH particles next to an axis of symmetry are over-compressed by the
    // shock (docs/impacts.md): the band within a/4 of it shows how much.
    let band =
        impact::peak_profile(&scene, &first, &last, (0.25 * scene.radius).max(scene.spacing)).map_err(located(dir))?;

    let mut csv = String::from(
        "time_s,kinetic_J,internal_J,total_J,ejected_mass_kg,crater_depth_m,crater_radius_m,\
         contact_gap_spacings,contact_particles,mixed_mass_fraction,injected_J,rim_height_m,\
         ejected_beyond_rim_kg,absorbed_J\n",
    );
    for f in &frames {
        let _ = writeln!(
            csv,
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:.4},{},{:.4},{:e},{:e},{:e},{:e}",
            f.time,
            f.kinetic,
            f.internal,
            f.kinetic + f.internal,
            f.ejected_mass,
            f.crater_depth,
            f.crater_radius,
            f.contact.gap,
            f.contact.interface,
            f.contact.mixed_mass_fraction,
            f.injected.unwrap_or(f64::NAN),
            f.rim_height,
            f.ejected_beyond_rim,
            f.absorbed.unwrap_or(0.0)
        );
    }
    write(&dir.join("impact_frames.csv"), &csv)?;
    let mut csv = String::from("depth_over_a,peak_pressure_Pa\n");
    for (d, p) in profile.depth_over_a.iter().zip(&profile.peak) {
        let _ = writeln!(csv, "{d:e},{p:e}");
    }
    write(&dir.join("impact_peak_pressure.csv"), &csv)?;
    figures(dir, &config.name, &frames, &profile)?;
    let text = markdown(&config, &scene, &frames, &profile, &band, last.header.time);
    write(&dir.join("impact_report.md"), &text)?;
    Ok(text)
}

/// `impact_peak_pressure.png` (log–log, with the fitted decay) and
/// `impact_crater.png` (depth, radius and rim height against time) and
/// `impact_ejecta.png` (ejected mass, and the part beyond the rim, against
/// time).
fn figures(dir: &Path, name: &str, frames: &[Frame], profile: &PeakProfile) -> Result<(), Error> {
    let peak: Vec<(f64, f64)> = profile
        .depth_over_a
        .iter()
        .zip(&profile.peak)
        .filter(|(d, p)| **d > 0.0 && **p > 0.0)
        .map(|(d, p)| (*d, p / 1e9))
        .collect();
    let (lo, hi) = DECAY_RANGE;
    let inside: Vec<&(f64, f64)> = peak.iter().filter(|(d, _)| (lo..=hi).contains(d)).collect();
    let fit: Vec<(f64, f64)> = match profile.decay_exponent(lo, hi) {
        Some((n, _)) if !inside.is_empty() => {
            // The fitted line through the tracers' geometric mean in the range.
            let k = inside.len() as f64;
            let (mx, my) = inside
                .iter()
                .fold((0.0, 0.0), |(a, b), (d, p)| (a + d.ln() / k, b + p.ln() / k));
            [lo, hi].iter().map(|&d| (d, (my - n * (d.ln() - mx)).exp())).collect()
        }
        _ => Vec::new(),
    };
    let title = format!("{name}: peak pressure below the impact point");
    let mut series = vec![Series {
        label: "axis tracers",
        points: &peak,
        color: [31, 119, 180],
        line: false,
    }];
    if !fit.is_empty() {
        series.push(Series {
            label: "fit P ∝ d^-n, d/a = 4–10",
            points: &fit,
            color: [214, 39, 40],
            line: true,
        });
    }
    let axes = Axes {
        title: &title,
        x_label: "depth below the surface d/a",
        y_label: "peak pressure (GPa)",
        log_x: true,
        log_y: true,
    };
    plot(&series, &axes, 720, 480)?.save_png(&dir.join("impact_peak_pressure.png"))?;
    let crater: [Curve; 3] = [
        ("depth", |f| f.crater_depth, [31, 119, 180]),
        ("radius", |f| f.crater_radius, [255, 127, 14]),
        ("rim height", |f| f.rim_height, [44, 160, 44]),
    ];
    let title = format!("{name}: crater");
    plot_against_time(frames, &crater, (&title, "m"), &dir.join("impact_crater.png"))?;
    let ejecta: [Curve; 2] = [
        ("ejected mass", |f| f.ejected_mass, [148, 103, 189]),
        (
            "of it beyond two crater radii, moving out",
            |f| f.ejected_beyond_rim,
            [214, 39, 40],
        ),
    ];
    let title = format!("{name}: target mass above the surface moving upward");
    plot_against_time(frames, &ejecta, (&title, "kg"), &dir.join("impact_ejecta.png"))
}

/// A curve of a frame quantity against time: label, quantity, colour.
type Curve = (&'static str, fn(&Frame) -> f64, [u8; 3]);

/// Plots `curves` against time on linear axes into `path`.
fn plot_against_time(
    frames: &[Frame],
    curves: &[Curve],
    (title, y_label): (&str, &str),
    path: &Path,
) -> Result<(), Error> {
    let points: Vec<Vec<(f64, f64)>> = curves
        .iter()
        .map(|(_, quantity, _)| frames.iter().map(|f| (f.time, quantity(f))).collect())
        .collect();
    let series: Vec<Series> = curves
        .iter()
        .zip(&points)
        .map(|((label, _, color), points)| Series {
            label,
            points,
            color: *color,
            line: true,
        })
        .collect();
    let axes = Axes {
        title,
        x_label: "time (s)",
        y_label,
        log_x: false,
        log_y: false,
    };
    plot(&series, &axes, 720, 480)?.save_png(path)
}

fn markdown(
    config: &Config,
    scene: &Scene,
    frames: &[Frame],
    profile: &PeakProfile,
    band: &PeakProfile,
    t_end: f64,
) -> String {
    let mut t = String::new();
    let first = frames[0];
    let last = frames[frames.len() - 1];
    let e0 = first.kinetic + first.internal;
    // What absorbing layers took has left the scene, not been lost.
    let e1 = last.kinetic + last.internal + last.absorbed.unwrap_or(0.0);
    let scheme = match &config.scheme {
        crate::config::Scheme::Ssph { .. } => "ssph",
        crate::config::Scheme::Disph { .. } => "disph",
    };
    let _ = writeln!(t, "# Impact diagnostics: {}\n", config.name);
    let _ = writeln!(
        t,
        "{}D, {scheme}, projectile radius a = {:e} m, {:.1} cells per projectile radius, to t = {:.4e} s.\n",
        scene.dimensions,
        scene.radius,
        scene.radius / scene.spacing,
        t_end
    );
    let _ = writeln!(t, "| quantity | value |\n|---|---|");
    let depth = scene.contact_depth();
    match profile.contact_mean(depth) {
        Some(p) => {
            let _ = writeln!(t, "| P_cc (mean peak pressure, d/a = 0–{depth}) | {:.2} GPa |", p / 1e9);
        }
        None => {
            let _ = writeln!(t, "| P_cc | no tracer within d/a = 0–{depth} |");
        }
    }
    if let Some(p) = band.contact_mean(depth) {
        let _ = writeln!(
            t,
            "| P_cc of the tracers within a/4 of the axis | {:.2} GPa ({} tracers) |",
            p / 1e9,
            band.depth_over_a.iter().filter(|d| (0.0..=depth).contains(*d)).count()
        );
    }
    let (lo, hi) = DECAY_RANGE;
    match profile.decay_exponent(lo, hi) {
        Some((n, k)) => {
            let _ = writeln!(t, "| n (P ∝ d^-n, d/a = {lo}–{hi}) | {n:.3} ({k} tracers) |");
        }
        None => {
            let _ = writeln!(
                t,
                "| n (P ∝ d^-n, d/a = {lo}–{hi}) | not yet: the shock has not passed d/a = {hi} (run longer) |"
            );
        }
    }
    let _ = writeln!(t, "| tracers on the axis | {} |", profile.peak.len());
    let _ = writeln!(t, "| crater depth at the end | {:.4e} m |", last.crater_depth);
    let _ = writeln!(t, "| crater radius at the end | {:.4e} m |", last.crater_radius);
    let _ = writeln!(t, "| rim height at the end | {:.4e} m |", last.rim_height);
    let _ = writeln!(t, "| ejected mass at the end | {:.4e} kg |", last.ejected_mass);
    let _ = writeln!(
        t,
        "| of it beyond two crater radii, moving out, at the end | {:.4e} kg |",
        last.ejected_beyond_rim
    );
    let _ = writeln!(
        t,
        "| projectile–target contact gap at the end | {:.3} spacings ({} interface particles) |",
        last.contact.gap, last.contact.interface
    );
    let _ = writeln!(
        t,
        "| projectile mass mixed into the target at the end | {:.2} % |",
        100.0 * last.contact.mixed_mass_fraction
    );
    let with_absorbed = if last.absorbed.is_some() {
        " (with what absorbing layers took)"
    } else {
        ""
    };
    let _ = writeln!(
        t,
        "| total energy{with_absorbed}, start → end | {e0:.6e} → {e1:.6e} J (error {:.2e}) |",
        (e1 - e0) / e0.abs().max(f64::MIN_POSITIVE)
    );
    if let Some(a) = last.absorbed {
        let _ = writeln!(
            t,
            "| energy absorbing layers took, to the end | {a:.4e} J ({:.2e} of the initial kinetic energy) |",
            a / first.kinetic
        );
    }
    let kinetic0 = frames.first().map_or(f64::NAN, |f| f.kinetic);
    let _ = match last.injected {
        Some(e) => writeln!(
            t,
            "| energy injected by floors, to the end | {e:.4e} J ({:.2e} of the initial kinetic energy) |",
            e / kinetic0
        ),
        None => writeln!(t, "| energy injected by floors, to the end | not recorded |"),
    };
    let _ = writeln!(
        t,
        "\n![peak pressure](impact_peak_pressure.png)\n\n![crater](impact_crater.png)\n\n![ejecta](impact_ejecta.png)\n\n\
         Per snapshot: `impact_frames.csv`; peak pressure of the axis tracers against d/a: \
         `impact_peak_pressure.csv`. Definitions: docs/impacts.md."
    );
    t
}
