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
/// its (last) process.
const SUMMARY: &str = "summary.txt";

pub fn run(c: &Campaign, o: &Options) -> Result<Outcome, String> {
    let members = c.members();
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
    std::thread::scope(|scope| {
        for _ in 0..o.jobs.max(1) {
            scope.spawn(|| loop {
                let Some(k) = queue.lock().expect("queue").pop_front() else {
                    break;
                };
                let m = &members[k];
                let status = run_member(c, m, &o.out.join(&m.name), &o.exe, threads);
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
                let left = total - done - failed - skipped;
                let eta = if done > 0 {
                    let per = start.elapsed().as_secs_f64() / done as f64;
                    format!(", about {:.0} s left", per * left as f64 / o.jobs.max(1) as f64)
                } else {
                    String::new()
                };
                tracing::info!(
                    "campaign {}: {} of {total} done ({skipped} earlier), {failed} failed, {left} to go{eta}",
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
    let text = format!("resumed {}\n{stats}", u8::from(resumed));
    // Written last and atomically: its presence means the member finished.
    if let Err(e) = crate::io::write_text_atomically(&dir.join(SUMMARY), &text) {
        return Status::Failed(format!("cannot write {}: {e}", dir.join(SUMMARY).display()));
    }
    Status::Finished { resumed }
}

/// Figures of a member's summary, by key.
fn figure(dir: &Path, key: &str) -> String {
    std::fs::read_to_string(dir.join(SUMMARY))
        .ok()
        .and_then(|t| {
            t.lines().find_map(|l| {
                l.strip_prefix(key)
                    .and_then(|v| v.strip_prefix(' '))
                    .map(str::to_string)
            })
        })
        .unwrap_or_default()
}

const FIGURES: [&str; 8] = [
    "wall_seconds",
    "cpu_seconds",
    "particles",
    "steps",
    "particle_steps_per_second",
    "peak_memory_bytes",
    "energy_error",
    "energy_clamps",
];

fn write_table(out: &Path, outcome: &Outcome) -> Result<(), String> {
    let mut csv = format!("member,status,resumed,overrides,{}\n", FIGURES.join(","));
    for (m, s) in &outcome.members {
        let dir = out.join(&m.name);
        let status = match s {
            Status::Failed(_) => "failed",
            _ => "done",
        };
        let _ = write!(
            csv,
            "{},{status},{},\"{}\"",
            m.name,
            figure(&dir, "resumed"),
            m.overrides.join("; ").replace('"', "'")
        );
        for f in FIGURES {
            let _ = write!(csv, ",{}", figure(&dir, f));
        }
        csv.push('\n');
    }
    let path = out.join("campaign.csv");
    crate::io::write_text_atomically(&path, &csv).map_err(|e| format!("cannot write {}: {e}", path.display()))
}
