//! Runs a campaign's matrix: each member in `OUT/<member>/` with its
//! checkpoints in `OUT/<member>/checkpoints/`, as a child `ejecta` process,
//! `jobs` at a time. Started again after being killed, it skips members
//! that finished (they hold `summary.txt`), resumes those that left a
//! checkpoint and starts the rest. `OUT/campaign.csv` gets one row per
//! member with its status, cost and accuracy figures.

use super::{Campaign, Member};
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
}

/// How a member ended in this invocation.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// Finished before this invocation.
    Skipped,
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
}

/// The file whose presence marks a finished member: the `--stats` lines of
/// its (last) process, then its accuracy figures.
const SUMMARY: &str = "summary.txt";
/// The summary line of a finished member whose figures could not be measured.
const MEASURE_ERROR: &str = "measure_error";

pub fn run(c: &Campaign, o: &Options) -> Result<Outcome, String> {
    let members = c.members(o.quick);
    // Every member is checked before anything runs.
    let mut errors = String::new();
    for m in &members {
        if let Err(e) = crate::workflow::load_file(&c.workflow, &m.overrides) {
            let _ = writeln!(errors, "member {} ({}):\n{e}", m.name, m.overrides.join(" "));
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    std::fs::create_dir_all(&o.out).map_err(|e| format!("cannot create {}: {e}", o.out.display()))?;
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
                let status = run_member(c, m, &o.out.join(&m.name), &o.exe, threads);
                let now = running.fetch_sub(1, std::sync::atomic::Ordering::SeqCst) - 1;
                let mut p = progress.lock().expect("progress");
                match &status {
                    Status::Skipped => p.2 += 1,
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

fn run_member(c: &Campaign, m: &Member, dir: &Path, exe: &Path, threads: usize) -> Status {
    if dir.join(SUMMARY).exists() {
        return Status::Skipped;
    }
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
    let mut text = format!("resumed {}\n{stats}", u8::from(resumed));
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
const FIGURES: [&str; 11] = [
    "wall_seconds",
    "cpu_seconds",
    "particles",
    "steps",
    "particle_steps",
    "particle_steps_per_second",
    "peak_memory_bytes",
    "energy_error",
    "energy_clamps",
    "h_max_clamps",
    "min_time_step",
];

fn write_table(out: &Path, outcome: &Outcome) -> Result<(), String> {
    let summaries: Vec<Vec<(String, String)>> = outcome
        .members
        .iter()
        .map(|(m, _)| summary(&out.join(&m.name)).unwrap_or_default())
        .collect();
    let mut columns: Vec<&str> = FIGURES.to_vec();
    for (k, _) in summaries.iter().flatten() {
        if k != "resumed" && k != MEASURE_ERROR && !columns.contains(&k.as_str()) {
            columns.push(k);
        }
    }
    let mut csv = format!("member,status,resumed,overrides,{}\n", columns.join(","));
    for ((m, s), summary) in outcome.members.iter().zip(&summaries) {
        let get = |key: &str| summary.iter().find(|(k, _)| k == key).map_or("", |(_, v)| v.as_str());
        let status = match s {
            Status::Failed(_) => "failed",
            _ if !get(MEASURE_ERROR).is_empty() => "failed",
            _ => "done",
        };
        let _ = write!(
            csv,
            "{},{status},{},\"{}\"",
            m.name,
            get("resumed"),
            m.overrides.join("; ").replace('"', "'")
        );
        for f in &columns {
            let _ = write!(csv, ",{}", get(f));
        }
        csv.push('\n');
    }
    let path = out.join("campaign.csv");
    crate::io::write_text_atomically(&path, &csv).map_err(|e| format!("cannot write {}: {e}", path.display()))
}
