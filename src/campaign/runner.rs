//! Runs a campaign's matrix: each member in `OUT/<member>/` with its
//! checkpoints in `OUT/<member>/checkpoints/`, as a child `ejecta` process,
//! `jobs` at a time. Started again after being killed, it skips members
//! that finished (they hold `summary.txt`), resumes those that left a
//! checkpoint and starts the rest. `OUT/campaign.csv` gets one row per
//! member with its status, cost and accuracy figures.

use super::{Campaign, Member};
use crate::error::Error;
use std::collections::VecDeque;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::time::Instant;

pub struct Options {
    /// The campaign's directory.
    pub out: PathBuf,
    /// Members run at once.
    pub jobs: usize,
    /// Threads per member (default: the cores shared among the jobs).
    pub threads: Option<usize>,
    /// The `ejecta` executable for the members.
    pub exe: PathBuf,
    /// Run the sweeps' `quick` subsets.
    pub quick: bool,
    /// Keep members finished by another revision or configuration, marked
    /// stale, instead of running them again.
    pub reuse_stale: bool,
}

/// What made a member's result: the code revision and the resolved
/// configuration (its CRC-32). A finished member whose identity differs
/// from the present one is stale.
#[derive(Clone, Debug, PartialEq)]
pub struct Identity {
    pub revision: String,
    pub config: String,
}

impl Identity {
    fn of(config: &crate::config::Config) -> Identity {
        Identity {
            revision: crate::run::checkpoints::GIT_REVISION.to_string(),
            config: format!("{:08x}", crc32fast::hash(config.to_ron().as_bytes())),
        }
    }

    /// The identity a finished member's summary records (older summaries
    /// record none).
    fn recorded(summary: &[(String, String)]) -> Identity {
        let get = |key: &str| {
            summary
                .iter()
                .find(|(k, _)| k == key)
                .map_or("unknown".to_string(), |(_, v)| v.clone())
        };
        Identity {
            revision: get("revision"),
            config: get("config"),
        }
    }

    /// Why a result with this identity is stale against `now`.
    fn stale_against(&self, now: &Identity) -> Option<String> {
        if self.config != now.config {
            Some(format!(
                "stale (configuration {} from revision {})",
                self.config, self.revision
            ))
        } else if self.revision != now.revision {
            Some(format!("stale (revision {})", self.revision))
        } else {
            None
        }
    }
}

/// How a member ended in this invocation.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// Finished before this invocation, by this revision and configuration.
    Skipped,
    /// Finished before this invocation by another revision or
    /// configuration, and kept (`reuse_stale`): why it is stale.
    Stale(String),
    Finished {
        resumed: bool,
    },
    /// The member's process failed: its exit code and last error line.
    Failed(String),
}

pub struct Outcome {
    pub members: Vec<(Member, Status)>,
}

impl Outcome {
    pub fn failed(&self) -> usize {
        self.members
            .iter()
            .filter(|(_, s)| matches!(s, Status::Failed(_)))
            .count()
    }

    pub fn stale(&self) -> usize {
        self.members
            .iter()
            .filter(|(_, s)| matches!(s, Status::Stale(_)))
            .count()
    }
}

/// The file whose presence marks a finished member: the `--stats` lines of
/// its (last) process, then its accuracy figures.
const SUMMARY: &str = "summary.txt";
/// The summary lines that say what made a member, not what it measured.
const NOT_FIGURES: [&str; 3] = ["revision", "config", "resumed"];
/// The summary line of a finished member whose figures could not be measured.
const MEASURE_ERROR: &str = "measure_error";

/// Every member's identity; an error naming each member whose workflow
/// does not validate.
fn identities(c: &Campaign, members: &[Member]) -> Result<Vec<Identity>, Error> {
    let mut errors = String::new();
    let mut found = Vec::with_capacity(members.len());
    for m in members {
        match crate::workflow::load_file(&c.workflow, &m.overrides) {
            Ok(w) => found.push(Identity::of(&w.config)),
            Err(crate::workflow::LoadError::Io { path, cause }) => {
                return Err(Error::io("read workflow", Path::new(&path), cause))
            }
            Err(e) => {
                let _ = writeln!(errors, "member {} ({}):\n{e}", m.name, m.overrides.join(" "));
            }
        }
    }
    if errors.is_empty() {
        Ok(found)
    } else {
        Err(Error::Diagnostics(errors))
    }
}

pub fn run(c: &Campaign, o: &Options) -> Result<Outcome, Error> {
    let members = c.members(o.quick);
    // Every member is checked before anything runs.
    let identities = identities(c, &members)?;
    std::fs::create_dir_all(&o.out).map_err(|e| Error::io("create directory", &o.out, e))?;
    let threads = o.threads.unwrap_or_else(|| {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        (cores / o.jobs.max(1)).max(1)
    });
    let total = members.len();
    let queue: Mutex<VecDeque<usize>> = Mutex::new((0..total).collect());
    let results: Mutex<Vec<Option<Status>>> = Mutex::new(vec![None; total]);
    let start = Instant::now();
    let progress = Mutex::new((0usize, 0usize, 0usize)); // finished now, failed, skipped
    let running = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..o.jobs.max(1) {
            scope.spawn(|| loop {
                let Some(k) = queue.lock().expect("queue").pop_front() else {
                    break;
                };
                let m = &members[k];
                running.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let status = run_member(c, m, &identities[k], &o.out.join(&m.name), o, threads);
                let now = running.fetch_sub(1, std::sync::atomic::Ordering::SeqCst) - 1;
                let mut p = progress.lock().expect("progress");
                match &status {
                    Status::Skipped => p.2 += 1,
                    Status::Stale(why) => {
                        p.2 += 1;
                        tracing::warn!("campaign {}: member {} kept, {why}", c.name, m.name);
                    }
                    Status::Finished { .. } => p.0 += 1,
                    Status::Failed(why) => {
                        p.1 += 1;
                        tracing::error!("campaign {}: member {} failed: {why}", c.name, m.name);
                    }
                }
                let (done, failed, skipped) = *p;
                let left = total.saturating_sub(done + failed + skipped + now);
                let eta = if done > 0 {
                    let per = start.elapsed().as_secs_f64() / done as f64;
                    format!(", about {:.0} s left", per * (left + now) as f64 / o.jobs.max(1) as f64)
                } else {
                    String::new()
                };
                tracing::info!(
                    "campaign {}: {} of {total} done ({skipped} earlier), {now} running, {failed} failed, {left} waiting{eta}",
                    c.name,
                    done + skipped
                );
                results.lock().expect("results")[k] = Some(status);
            });
        }
    });
    let statuses = results.into_inner().expect("results");
    let outcome = Outcome {
        members: members
            .into_iter()
            .zip(statuses)
            .map(|(m, s)| (m, s.expect("every member ran")))
            .collect(),
    };
    write_table(&o.out, &outcome)?;
    Ok(outcome)
}

fn has_checkpoint(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|d| {
        d.flatten().any(|e| {
            e.file_name().to_string_lossy().starts_with("checkpoint_")
                && e.file_name().to_string_lossy().ends_with(".h5")
        })
    })
}

/// A finished member kept as it is, or `None` when it must run (again):
/// a stale result is set aside unless `reuse_stale`.
fn finished(m: &Member, now: &Identity, dir: &Path, reuse_stale: bool) -> Option<Status> {
    let summary = summary(dir)?;
    let Some(why) = Identity::recorded(&summary).stale_against(now) else {
        return Some(Status::Skipped);
    };
    if reuse_stale {
        return Some(Status::Stale(why));
    }
    tracing::info!("member {}: the finished result is {why}; running it again", m.name);
    // Its checkpoints belong to the old result too: start from scratch.
    let _ = std::fs::remove_file(dir.join(SUMMARY));
    let _ = std::fs::remove_dir_all(dir.join("checkpoints"));
    None
}

fn run_member(c: &Campaign, m: &Member, now: &Identity, dir: &Path, o: &Options, threads: usize) -> Status {
    if let Some(status) = finished(m, now, dir, o.reuse_stale) {
        return status;
    }
    let exe = &o.exe;
    let checkpoints = dir.join("checkpoints");
    let resumed = has_checkpoint(&checkpoints);
    let mut cmd = Command::new(exe);
    cmd.arg("-q");
    if resumed {
        cmd.arg("resume").arg(&checkpoints);
    } else {
        cmd.arg("run").arg(&c.workflow);
        for s in &m.overrides {
            cmd.arg("--set").arg(s);
        }
        cmd.arg("--output")
            .arg(dir)
            .arg("--checkpoint-dir")
            .arg(&checkpoints)
            .arg("--force");
    }
    cmd.arg("--stats").arg("--threads").arg(threads.to_string());
    if let Err(e) = std::fs::create_dir_all(dir) {
        return Status::Failed(format!("cannot create {}: {e}", dir.display()));
    }
    let output = match cmd.output() {
        Ok(out) => out,
        Err(e) => return Status::Failed(format!("cannot start {}: {e}", exe.display())),
    };
    let _ = std::fs::write(dir.join("log.txt"), [&output.stdout[..], &output.stderr[..]].concat());
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let last = stderr
            .lines()
            .rev()
            .find(|l| l.starts_with("error:"))
            .unwrap_or("")
            .to_string();
        return Status::Failed(format!(
            "exit {}{}",
            output.status.code().map_or("by signal".to_string(), |c| c.to_string()),
            if last.is_empty() {
                String::new()
            } else {
                format!(": {last}")
            }
        ));
    }
    // The stats lines follow the one-line run summary on stdout.
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stats: String = stdout
        .lines()
        .filter(|l| l.split_whitespace().count() == 2)
        .map(|l| format!("{l}\n"))
        .collect();
    let mut text = format!(
        "resumed {}\nrevision {}\nconfig {}\n{stats}",
        u8::from(resumed),
        now.revision,
        now.config
    );
    let mut measured = Ok(());
    if let Some(measure) = c.measure {
        match measure.figures(dir) {
            Ok(figures) => {
                for f in figures {
                    let _ = writeln!(text, "{} {:e}", f.name, f.value);
                }
            }
            Err(e) => {
                let _ = writeln!(text, "{MEASURE_ERROR} {e}");
                measured = Err(e);
            }
        }
    }
    // Written last and atomically: its presence means the member finished.
    if let Err(e) = crate::io::write_text_atomically(&dir.join(SUMMARY), &text) {
        return Status::Failed(format!("cannot write {}: {e}", dir.join(SUMMARY).display()));
    }
    match measured {
        Ok(()) => Status::Finished { resumed },
        Err(e) => Status::Failed(format!("{} failed: {e}", c.measure.map_or("", |m| m.name()))),
    }
}

/// A member's summary: `KEY VALUE` lines, in order.
pub fn summary(dir: &Path) -> Option<Vec<(String, String)>> {
    let text = std::fs::read_to_string(dir.join(SUMMARY)).ok()?;
    Some(
        text.lines()
            .filter_map(|l| l.split_once(' '))
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
    )
}

/// The cost figures of `--stats` that head the table's columns; accuracy
/// figures follow.
const FIGURES: [&str; 12] = [
    "wall_seconds",
    "cpu_seconds",
    "particles",
    "steps",
    "particle_steps",
    "particle_steps_per_second",
    "peak_memory_bytes",
    "energy_error",
    "energy_clamps",
    "energy_injected_relative",
    "h_max_clamps",
    "min_time_step",
];

fn write_table(out: &Path, outcome: &Outcome) -> Result<(), Error> {
    let summaries: Vec<Vec<(String, String)>> = outcome
        .members
        .iter()
        .map(|(m, _)| summary(&out.join(&m.name)).unwrap_or_default())
        .collect();
    let mut columns: Vec<&str> = FIGURES.to_vec();
    for (k, _) in summaries.iter().flatten() {
        if !NOT_FIGURES.contains(&k.as_str()) && k != MEASURE_ERROR && !columns.contains(&k.as_str()) {
            columns.push(k);
        }
    }
    let mut csv = format!(
        "member,status,revision,config,resumed,overrides,{}\n",
        columns.join(",")
    );
    for ((m, s), summary) in outcome.members.iter().zip(&summaries) {
        let get = |key: &str| summary.iter().find(|(k, _)| k == key).map_or("", |(_, v)| v.as_str());
        let status = match s {
            Status::Failed(_) => "failed",
            _ if !get(MEASURE_ERROR).is_empty() => "failed",
            Status::Stale(why) => why,
            _ => "done",
        };
        let _ = write!(
            csv,
            "{},{status},{},{},{},\"{}\"",
            m.name,
            get("revision"),
            get("config"),
            get("resumed"),
            m.overrides.join("; ").replace('"', "'")
        );
        for f in &columns {
            let _ = write!(csv, ",{}", get(f));
        }
        csv.push('\n');
    }
    let path = out.join("campaign.csv");
    crate::io::write_text_atomically(&path, &csv).map_err(|e| Error::io("write", &path, e))
}
