//! `ejecta study`: the measured trade between speed and accuracy. A study
//! is a directory of campaign files, one per verification problem, each
//! with a `measure` (shipped: `workflows/study/`). The study runs every
//! campaign (resuming, like `ejecta campaign`, whatever a killed study
//! left), turns each member's figures into one error against its cost,
//! and writes the report: a table per problem with the Pareto-optimal
//! settings marked, the convergence order with resolution, a
//! recommendation, and an error-against-cost plot (`report`).

pub mod pareto;
pub mod provenance;
pub mod report;

use crate::analysis::measure::{ErrorOf, Measure};
use crate::campaign::runner::{self, Status};
use crate::campaign::Campaign;
use crate::error::Error;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The axis whose numeric levels the convergence order is fitted against.
pub const RESOLUTION_AXIS: &str = "resolution";

pub struct Options {
    /// The directory of campaign files (`*.ejc`).
    pub plan: PathBuf,
    /// Where the campaigns run: `OUT/<campaign>/<member>/`.
    pub out: PathBuf,
    /// Where the report and its figures go.
    pub report: PathBuf,
    pub jobs: usize,
    pub threads: Option<usize>,
    pub quick: bool,
    pub exe: PathBuf,
    /// Keep runs of another revision or configuration, marked stale.
    pub reuse_stale: bool,
}

/// One member of a problem's campaign, as the report sees it.
#[derive(Clone, Debug)]
pub struct Row {
    pub member: String,
    /// The member's level on each axis.
    pub levels: Vec<String>,
    /// CPU seconds of the run, all its threads.
    pub cost: f64,
    pub wall: f64,
    pub particles: f64,
    pub steps: f64,
    pub energy_error: f64,
    /// The measure's figures, by name.
    pub figures: Vec<(String, f64)>,
    /// The error the study minimises (NaN for a failed run and the reference).
    pub error: f64,
    /// Why the run or its measure failed.
    pub failed: Option<String>,
    /// Why a kept result is stale (another revision or configuration).
    pub stale: Option<String>,
    /// The run the others' errors are taken against (`ErrorOf::AgainstFinest`).
    pub reference: bool,
}

/// One problem: its campaign and the rows of its members.
pub struct Problem {
    pub campaign: Campaign,
    pub measure: Measure,
    pub rows: Vec<Row>,
}

pub struct Study {
    pub problems: Vec<Problem>,
    pub quick: bool,
    pub wall_seconds: f64,
    pub cores: usize,
}

/// The campaign files of a plan directory, in name order.
fn plan(dir: &Path) -> Result<Vec<Campaign>, Error> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io("read the study plan", dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ejc"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(Error::invalid(format!(
            "the study plan {} holds no campaign files (*.ejc)",
            dir.display()
        )));
    }
    let mut campaigns = Vec::new();
    let mut errors = String::new();
    for f in &files {
        match Campaign::load(f) {
            Ok(c) if c.measure.is_none() => errors.push_str(&format!(
                "{}: a study campaign needs `measure PROBLEM` (one of {})\n",
                f.display(),
                Measure::NAMES.join(", ")
            )),
            Ok(c) => campaigns.push(c),
            Err(e @ (Error::Io { .. } | Error::Storage(_))) => return Err(e),
            Err(e) => errors.push_str(&with_newline(e.to_string())),
        }
    }
    if errors.is_empty() {
        Ok(campaigns)
    } else {
        Err(Error::Diagnostics(errors))
    }
}

/// Runs the study and writes its report; returns the report's path.
fn with_newline(mut text: String) -> String {
    if !text.ends_with('\n') {
        text.push('\n');
    }
    text
}

pub fn run(o: &Options) -> Result<(Study, PathBuf), Error> {
    let campaigns = plan(&o.plan)?;
    let start = Instant::now();
    let mut problems = Vec::new();
    for c in campaigns {
        let out = o.out.join(&c.name);
        tracing::info!("study: campaign {} ({} members)", c.name, c.members(o.quick).len());
        let outcome = runner::run(
            &c,
            &runner::Options {
                out: out.clone(),
                jobs: o.jobs,
                threads: o.threads,
                exe: o.exe.clone(),
                quick: o.quick,
                reuse_stale: o.reuse_stale,
            },
        )?;
        let measure = c.measure.expect("checked by plan");
        let rows = rows(&c, measure, &out, &outcome.members);
        problems.push(Problem {
            campaign: c,
            measure,
            rows,
        });
    }
    let study = Study {
        problems,
        quick: o.quick,
        wall_seconds: start.elapsed().as_secs_f64(),
        cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let path = report::write(&study, &o.report, &o.plan)?;
    Ok((study, path))
}

fn rows(c: &Campaign, measure: Measure, out: &Path, members: &[(crate::campaign::Member, Status)]) -> Vec<Row> {
    let mut rows: Vec<Row> = members
        .iter()
        .map(|(m, status)| {
            let summary = runner::summary(&out.join(&m.name)).unwrap_or_default();
            let number = |key: &str| {
                summary
                    .iter()
                    .find(|(k, _)| k == key)
                    .and_then(|(_, v)| v.parse::<f64>().ok())
                    .unwrap_or(f64::NAN)
            };
            let figures: Vec<(String, f64)> = measure
                .figure_names()
                .iter()
                .map(|&n| (n.to_string(), number(n)))
                .collect();
            let stale = match status {
                Status::Stale(why) => Some(why.clone()),
                _ => None,
            };
            let failed = match status {
                Status::Failed(why) => Some(why.clone()),
                _ => summary
                    .iter()
                    .find(|(k, _)| k == "measure_error")
                    .map(|(_, v)| v.clone()),
            };
            Row {
                member: m.name.clone(),
                levels: m.levels.clone(),
                cost: number("cpu_seconds"),
                wall: number("wall_seconds"),
                particles: number("particles"),
                steps: number("steps"),
                energy_error: number("energy_error"),
                figures,
                error: f64::NAN,
                failed,
                stale,
                reference: false,
            }
        })
        .collect();
    let figure = |r: &Row, name: &str| r.figures.iter().find(|(k, _)| k == name).map_or(f64::NAN, |(_, v)| *v);
    match measure.error().0 {
        ErrorOf::Absolute(name) => {
            for r in rows.iter_mut().filter(|r| r.failed.is_none()) {
                r.error = figure(r, name).abs();
            }
        }
        ErrorOf::AgainstFinest(name) => {
            let axis = c.axes.iter().position(|a| a.key == RESOLUTION_AXIS);
            let finest = axis.and_then(|a| {
                let mut best: Option<(f64, usize)> = None;
                for (k, r) in rows.iter().enumerate() {
                    let n = r.levels[a].parse::<f64>().unwrap_or(f64::NAN);
                    if r.failed.is_none() && n.is_finite() && best.is_none_or(|(b, _)| n > b) {
                        best = Some((n, k));
                    }
                }
                best.map(|(_, k)| k)
            });
            if let Some(k) = finest {
                let reference = figure(&rows[k], name);
                rows[k].reference = true;
                for r in rows.iter_mut().filter(|r| r.failed.is_none() && !r.reference) {
                    r.error = (figure(r, name) / reference - 1.0).abs();
                }
            }
        }
    }
    rows
}
