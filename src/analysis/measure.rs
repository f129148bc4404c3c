//! Accuracy figures of a finished run of one of the shipped verification
//! problems, read from its snapshot directory: what a campaign records per
//! member and `ejecta study` trades against cost. Each measure knows its
//! problem's exact or reference answer (docs/references.md §1, §2, §7–§13); the scene's
//! parameters that a campaign may vary (impact and flyer speeds, end time)
//! are read from the resolved configuration in the snapshots.

use super::{impact, kh, riemann, sedov};
use crate::config::{Config, Profile};
use crate::eos::planar_hugoniot;
use crate::error::Error;
use crate::io::{read_snapshot, Snapshot};
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measure {
    /// `sod_1d.ej`: L1 errors of density, velocity, pressure over |x| < 0.5.
    Sod1d,
    /// `sedov_2d.ej`: shock radius against the similarity solution.
    Sedov2d,
    /// `square_2d.ej`: scatter of the driving pressure and the square's shape.
    Square2d,
    /// `kh_2d.ej`: growth rate of the seeded mode against linear theory.
    KelvinHelmholtz,
    /// `hugoniot_al_1d.ej`: shocked-plateau pressure against the Tillotson Hugoniot.
    HugoniotAl,
    /// Vertical impacts: P_cc and the decay exponent n.
    Impact,
}

/// One accuracy figure of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Figure {
    pub name: &'static str,
    pub value: f64,
}

/// How a study turns a measure's figures into the error it minimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorOf {
    /// The absolute value of the named figure.
    Absolute(&'static str),
    /// The figure's relative difference from the highest-resolution run.
    AgainstFinest(&'static str),
}

impl Measure {
    pub const NAMES: [&'static str; 6] = [
        "sod_1d",
        "sedov_2d",
        "square_2d",
        "kelvin_helmholtz",
        "hugoniot_al",
        "impact",
    ];
    const ALL: [Measure; 6] = [
        Measure::Sod1d,
        Measure::Sedov2d,
        Measure::Square2d,
        Measure::KelvinHelmholtz,
        Measure::HugoniotAl,
        Measure::Impact,
    ];

    pub fn parse(word: &str) -> Option<Measure> {
        Self::NAMES.iter().position(|n| *n == word).map(|k| Self::ALL[k])
    }

    pub fn name(self) -> &'static str {
        Self::NAMES[Self::ALL.iter().position(|m| *m == self).expect("listed")]
    }

    /// The error a study minimises, and what it is called in its report.
    pub fn error(self) -> (ErrorOf, &'static str) {
        match self {
            Measure::Sod1d => (ErrorOf::Absolute("l1_density"), "L1(ρ)"),
            Measure::Sedov2d => (ErrorOf::Absolute("shock_radius_error"), "|ΔR/R|"),
            Measure::Square2d => (ErrorOf::Absolute("pressure_scatter"), "pressure scatter"),
            Measure::KelvinHelmholtz => (ErrorOf::Absolute("growth_rate_error"), "|σ/σ_lin − 1|"),
            Measure::HugoniotAl => (ErrorOf::Absolute("plateau_error"), "|ΔP/P_H|"),
            Measure::Impact => (ErrorOf::AgainstFinest("p_cc_gpa"), "|ΔP_cc/P_cc,ref|"),
        }
    }

    /// The names of the figures `figures` gives, in order.
    pub fn figure_names(self) -> &'static [&'static str] {
        match self {
            Measure::Sod1d => &["l1_density", "l1_velocity", "l1_pressure"],
            Measure::Sedov2d => &["shock_radius", "shock_radius_error"],
            Measure::Square2d => &["pressure_scatter", "shape_error"],
            Measure::KelvinHelmholtz => &["growth_rate", "growth_rate_error", "amplitude_gain"],
            Measure::HugoniotAl => &["plateau_gpa", "plateau_error"],
            Measure::Impact => &["p_cc_gpa", "p_cc_band_gpa", "decay_n"],
        }
    }

    /// The figures of the run whose snapshots are in `dir`.
    pub fn figures(self, dir: &Path) -> Result<Vec<Figure>, String> {
        let paths = snapshot_paths(dir).map_err(|e| e.to_string())?;
        let read = |p: &PathBuf| read_snapshot(p).map_err(|e| e.to_string());
        let first = read(&paths[0])?;
        let last = read(&paths[paths.len() - 1])?;
        let config = Config::from_ron(&last.resolved_config).map_err(|e| format!("{}: {e}", dir.display()))?;
        let f = |name, value| Figure { name, value };
        Ok(match self {
            Measure::Sod1d => {
                let t = last.header.time;
                let exact = riemann::PeriodicRiemann::new(
                    riemann::RiemannState::new(1.0, 0.0, 1.0),
                    riemann::RiemannState::new(0.125, 0.0, 0.1),
                    1.4,
                    (-1.0, 1.0),
                    0.0,
                )?;
                let at = |x: f64| exact.sample(x, t);
                at(0.0)?;
                let x = column(&last, "Coordinates", 0)?;
                let v = column(&last, "Velocities", 0)?;
                let (rho, p) = (field(&last, "Density")?, field(&last, "Pressure")?);
                let window = (-0.5, 0.5);
                let l1 = |q: &[f64], pick: fn(&riemann::RiemannState) -> f64| {
                    super::l1_error(&x, q, |x| at(x).map_or(f64::NAN, |s| pick(&s)), window)
                };
                vec![
                    f("l1_density", l1(rho, |s| s.rho)),
                    f("l1_velocity", l1(&v, |s| s.u)),
                    f("l1_pressure", l1(p, |s| s.p)),
                ]
            }
            Measure::Sedov2d => {
                // E = 1 in a uniform gas of density 1, γ = 5/3, centred at (0.5, 0.5).
                let expected = sedov::sedov_radius(1.0, 1.0, last.header.time, 2, 5.0 / 3.0);
                let (x, y) = (column(&last, "Coordinates", 0)?, column(&last, "Coordinates", 1)?);
                let r: Vec<f64> = x.iter().zip(&y).map(|(x, y)| (x - 0.5).hypot(y - 0.5)).collect();
                let radius = sedov::shock_radius_binned(&r, field(&last, "Density")?, 1.0, 64);
                vec![
                    f("shock_radius", radius),
                    f("shock_radius_error", radius / expected - 1.0),
                ]
            }
            Measure::Square2d => {
                let (x, y) = (column(&last, "Coordinates", 0)?, column(&last, "Coordinates", 1)?);
                let inner: Vec<bool> = last
                    .u32_field("BodyID")
                    .ok_or("the snapshot has no BodyID")?
                    .iter()
                    .map(|&b| b == 0)
                    .collect();
                // The pressure that drives each scheme: P for SSPH, ȳ^(1/α) for DISPH.
                let p = field(&last, "SmoothedPressure").or_else(|_| field(&last, "Pressure"))?;
                vec![
                    f("pressure_scatter", super::pressure_scatter(p)),
                    f(
                        "shape_error",
                        super::square_shape_error(&x, &y, &inner, super::Rect::SQUARE_TEST, 200),
                    ),
                ]
            }
            Measure::KelvinHelmholtz => {
                // Exponential growth from the snapshot nearest half the end
                // time (after the initial transient) to the last one.
                let t_end = last.header.time;
                let mut mid = None;
                for p in &paths {
                    let s = read(p)?;
                    let better = mid.as_ref().is_none_or(|m: &Snapshot| {
                        (s.header.time - 0.5 * t_end).abs() < (m.header.time - 0.5 * t_end).abs()
                    });
                    if better {
                        mid = Some(s);
                    }
                }
                let mid = mid.expect("at least two snapshots");
                if !(mid.header.time > 0.0 && mid.header.time < t_end) {
                    return Err(format!("{}: no snapshot between t = 0 and the end", dir.display()));
                }
                let (a_mid, a_end) = (kh_amplitude(&mid)?, kh_amplitude(&last)?);
                let rate = (a_end / a_mid).ln() / (t_end - mid.header.time);
                let sigma = kh::kh_linear_growth_rate(1.0, 2.0, 1.0, 0.5);
                vec![
                    f("growth_rate", rate),
                    f("growth_rate_error", rate / sigma - 1.0),
                    f("amplitude_gain", a_end / kh_amplitude(&first)?),
                ]
            }
            Measure::HugoniotAl => {
                let flyer = config
                    .bodies
                    .iter()
                    .position(|b| b.name == "flyer")
                    .ok_or("the scene has no body `flyer`")?;
                let speed = match config.bodies[flyer].velocity.first() {
                    Some(Profile::Uniform(v)) => v.abs(),
                    _ => return Err("the flyer needs a uniform velocity".into()),
                };
                let target = config
                    .bodies
                    .iter()
                    .position(|b| b.name == "target")
                    .ok_or("the scene has no body `target`")?;
                let eos = &config.materials[config.bodies[target].material].eos;
                let rho0 = match config.bodies[target].density {
                    Profile::Uniform(r) => r,
                    Profile::Expr(_) => return Err("the target needs a uniform density".into()),
                };
                let h = planar_hugoniot(eos, rho0, 0.5 * speed).ok_or("the target's EOS has no Hugoniot state")?;
                let (_front, plateau) = shock_plateau(&last, target as u32, 0.5 * h.pressure)?;
                if plateau.is_empty() {
                    return Err("no shocked plateau in the last snapshot".into());
                }
                let mean = plateau.iter().sum::<f64>() / plateau.len() as f64;
                vec![
                    f("plateau_gpa", mean / 1e9),
                    f("plateau_error", mean / h.pressure - 1.0),
                ]
            }
            Measure::Impact => {
                let scene = impact::Scene::from_config(&config)?;
                let profile = impact::peak_profile(&scene, &first, &last, scene.spacing)?;
                let band = impact::peak_profile(&scene, &first, &last, (0.25 * scene.radius).max(scene.spacing))?;
                let depth = scene.contact_depth();
                let (lo, hi) = impact::DECAY_RANGE;
                let p_cc = profile
                    .contact_mean(depth)
                    .ok_or_else(|| format!("no tracer within d/a = 0–{depth}"))?;
                vec![
                    f("p_cc_gpa", p_cc / 1e9),
                    f("p_cc_band_gpa", band.contact_mean(depth).unwrap_or(f64::NAN) / 1e9),
                    f("decay_n", profile.decay_exponent(lo, hi).map_or(f64::NAN, |(n, _)| n)),
                ]
            }
        })
    }
}

/// The snapshots of a run directory, in order; at least two.
pub fn snapshot_paths(dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io("read directory", dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("snapshot_") && n.ends_with(".h5"))
        })
        .collect();
    found.sort();
    if found.len() < 2 {
        return Err(Error::invalid(format!(
            "{} holds fewer than two snapshots",
            dir.display()
        )));
    }
    Ok(found)
}

fn field<'a>(s: &'a Snapshot, name: &str) -> Result<&'a [f64], String> {
    s.f64_field(name)
        .map(|f| f.0)
        .ok_or_else(|| format!("the snapshot has no {name}"))
}

/// Component `axis` of an N×3 dataset.
fn column(s: &Snapshot, name: &str, axis: usize) -> Result<Vec<f64>, String> {
    Ok(field(s, name)?.chunks(3).map(|c| c[axis]).collect())
}

fn kh_amplitude(s: &Snapshot) -> Result<f64, String> {
    let (x, y) = (column(s, "Coordinates", 0)?, column(s, "Coordinates", 1)?);
    let vy = column(s, "Velocities", 1)?;
    let vol: Vec<f64> = field(s, "Masses")?
        .iter()
        .zip(field(s, "Density")?)
        .map(|(m, r)| m / r)
        .collect();
    Ok(kh::kh_mode_amplitude(&x, &y, &vy, &vol))
}

/// A 1D flyer-plate snapshot's shock: the front (the farthest particle of
/// body `target` above `threshold`, e.g. half the Hugoniot pressure) and
/// the plateau pressures of the target particles between a quarter and
/// three quarters of the way to it.
pub fn shock_plateau(snap: &Snapshot, target: u32, threshold: f64) -> Result<(f64, Vec<f64>), String> {
    let x = column(snap, "Coordinates", 0)?;
    let p = field(snap, "Pressure")?;
    let body = snap.u32_field("BodyID").ok_or("the snapshot has no BodyID")?;
    let front = (0..x.len())
        .filter(|&i| body[i] == target && p[i] > threshold)
        .map(|i| x[i])
        .fold(f64::MIN, f64::max);
    let plateau = (0..x.len())
        .filter(|&i| body[i] == target && x[i] > 0.25 * front && x[i] < 0.75 * front)
        .map(|i| p[i])
        .collect();
    Ok((front, plateau))
}
