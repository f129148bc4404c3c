//! The `ejecta` command line.

mod analyze;
mod duration;
mod inspect;
mod logging;

use crate::config::summary;
use crate::error::Error;
use crate::workflow;
use clap::{Args, Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

pub use crate::error::exit;

const EXIT_CODES: &str = "\
Exit codes (the same for every command):
  0  success
  1  invalid input: the workflow or an override is wrong (diagnostics say where), a file or
     directory that is not what the command needs (another format, damaged, truncated),
     nothing to resume, a change a resume refuses
  2  usage error (unknown command or option, an option's value out of range)
  3  failure: a file that cannot be read or written (the message names the path and the cause),
     a numerical failure (the particle, quantity, step and time), a checkpoint that cannot be
     written, members of a campaign or study that failed
  4  the run stopped early with a checkpoint (SIGTERM, SIGINT, SIGUSR1, a STOP file in the
     checkpoint directory, or --max-walltime); `ejecta resume` continues it
  130 a second SIGINT aborted the run at once

Logs go to stderr; set the level with -v/-q or RUST_LOG (e.g. RUST_LOG=ejecta=debug).";

#[derive(Parser, Debug)]
#[command(name = "ejecta", version, about = "Smoothed Particle Hydrodynamics for meteorite and planetary impacts", after_help = EXIT_CODES)]
pub struct Cli {
    /// More log output (-v debug, -vv trace).
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
    /// Less log output (-q warnings only, -qq errors only).
    #[arg(short, long, action = clap::ArgAction::Count, global = true, conflicts_with = "verbose")]
    quiet: u8,
    #[command(subcommand)]
    command: Command,
}

#[derive(Args, Debug)]
struct WorkflowArgs {
    /// The workflow file (`.ej`).
    file: PathBuf,
    /// Override a workflow key, e.g. `--set simulation.scheme=ssph` or
    /// `--set body.left.density=2.0`; checked like the file itself.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Parse and validate a workflow and print its plan.
    Check {
        #[command(flatten)]
        workflow: WorkflowArgs,
        /// Print the resolved configuration as RON instead of the summary.
        #[arg(long)]
        resolved: bool,
    },
    /// Run a workflow from its initial conditions.
    Run {
        #[command(flatten)]
        workflow: WorkflowArgs,
        #[command(flatten)]
        run: RunArgs,
    },
    /// Continue a run from its newest good checkpoint.
    Resume {
        /// A checkpoint directory, or one checkpoint file.
        target: PathBuf,
        /// Change a key that is safe to change on resume (run.end_time,
        /// run.max_steps, output and checkpoint cadence, checkpoint.keep).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        #[command(flatten)]
        run: RunArgs,
    },
    /// Print a snapshot's or checkpoint's header, provenance and lineage,
    /// and verify its checksums.
    Inspect {
        /// A snapshot or checkpoint file.
        file: PathBuf,
    },
    /// Draw snapshots side by side as one PNG, with a shared colour scale.
    Render {
        /// Snapshot files, one panel each, left to right.
        #[arg(required = true)]
        snapshots: Vec<PathBuf>,
        /// material, body, pressure, peak_pressure, density or speed.
        #[arg(long, default_value = "material", value_parser = crate::render::ColorBy::parse)]
        color: crate::render::ColorBy,
        /// The PNG to write.
        #[arg(long)]
        out: PathBuf,
        /// Width of each panel in pixels (100 to 8192).
        #[arg(long, default_value_t = 600, value_parser = clap::value_parser!(u32).range(100..=crate::render::MAX_PANEL_WIDTH as i64))]
        width: u32,
    },
    /// Impact diagnostics of a run (peak pressure P_cc and n, crater, ejecta,
    /// energy), written as CSV and a Markdown report into its directory.
    Analyze {
        /// A run's snapshot directory.
        dir: PathBuf,
    },
    /// Run a campaign: one workflow over a matrix of overrides, each member
    /// in its own directory; started again, it skips finished members and
    /// resumes interrupted ones from their checkpoints.
    Campaign {
        /// The campaign file (`campaign "NAME" { workflow ... sweep ... }`).
        file: PathBuf,
        /// The campaign's directory (default: runs/<campaign name>/).
        #[arg(long, short)]
        output: Option<PathBuf>,
        #[command(flatten)]
        matrix: Matrix,
    },
    /// Run the accuracy campaigns of a study plan (default:
    /// workflows/study/) and write the speed-against-accuracy report:
    /// speed-accuracy.md, error-against-cost plots and a CSV.
    Study {
        /// The directory of campaign files.
        #[arg(long, default_value = "workflows/study")]
        plan: PathBuf,
        /// Where the runs go (default: runs/study/ or runs/study-quick/).
        #[arg(long, short)]
        output: Option<PathBuf>,
        /// Where the report goes.
        #[arg(long, default_value = "docs/results")]
        report: PathBuf,
        #[command(flatten)]
        matrix: Matrix,
    },
}

/// The options shared by `campaign` and `study`.
#[derive(Args, Debug)]
struct Matrix {
    /// Runs (members) at once.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Threads per run (default: the cores shared among the jobs).
    #[arg(long)]
    threads: Option<usize>,
    /// Run only the sweeps' `quick` levels (the study's take about 30 s on
    /// 2 cores).
    #[arg(long)]
    quick: bool,
    /// Keep runs finished by another code revision or resolved
    /// configuration, marked stale in campaign.csv and the study's report,
    /// instead of running them again.
    #[arg(long)]
    reuse_stale: bool,
}

#[derive(Args, Debug)]
struct RunArgs {
    /// Directory for snapshots (default: runs/<simulation name>/; on resume,
    /// the run's own).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Directory for checkpoints (default: the workflow's checkpoint.dir,
    /// else checkpoints/<simulation name>/; on resume, the checkpoint's).
    #[arg(long)]
    checkpoint_dir: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Checkpoint and stop (exit 4) before this much wall-clock time has
    /// passed, e.g. `2h`, `90min`, `3600s`, `01:30:00`, `1-00:00:00`.
    #[arg(long, value_name = "DURATION", value_parser = duration::parse)]
    max_walltime: Option<f64>,
    /// Print cost figures (timings per step, rates, memory) as `key value` lines.
    #[arg(long)]
    stats: bool,
    /// Replace snapshots and checkpoints that a different run left behind,
    /// and run a scene whose memory estimate exceeds the machine's.
    #[arg(long)]
    force: bool,
}

pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { exit::USAGE } else { exit::SUCCESS });
        }
    };
    logging::init(cli.verbose, cli.quiet);
    ExitCode::from(dispatch(cli.command))
}

/// Prints an error for the user; rendered workflow diagnostics go out as
/// they are, everything else after `error: `.
fn print_error(e: &Error) {
    match e {
        Error::Diagnostics(report) => eprint!("{}", with_newline(report)),
        e => eprintln!("error: {}", e.to_string().trim_end()),
    }
}

fn with_newline(text: &str) -> String {
    if text.ends_with('\n') {
        text.to_string()
    } else {
        format!("{text}\n")
    }
}

/// The exit code of a command that prints its result on success.
fn finish(outcome: Result<String, Error>) -> u8 {
    match outcome {
        Ok(text) => {
            out(&text);
            exit::SUCCESS
        }
        Err(e) => {
            print_error(&e);
            e.exit_code()
        }
    }
}

fn load(args: &WorkflowArgs) -> Result<workflow::Workflow, Error> {
    Ok(workflow::load_file(&args.file, &args.set)?)
}

/// `load` for a run: the memory estimate is checked against this machine's
/// memory times the ranks launched (each may have a machine of its own),
/// unless `--force`.
fn load_for_run(args: &WorkflowArgs, force: bool) -> Result<workflow::Workflow, Error> {
    let (ranks, _) = crate::parallel::launcher::launched_ranks(|k| std::env::var(k).ok());
    let options = workflow::LoadOptions {
        allow_oversize: force,
        memory: crate::config::memory::machine().map(|m| m.saturating_mul(ranks.max(1))),
    };
    Ok(workflow::load_file_with(&args.file, &args.set, &options)?)
}

fn dispatch(command: Command) -> u8 {
    match command {
        Command::Check { workflow, resolved } => finish(load(&workflow).map(|w| {
            if resolved {
                format!("{}\n", w.config.to_ron())
            } else {
                summary::summary(&w.config)
            }
        })),
        Command::Run { workflow, run } => match load_for_run(&workflow, run.force) {
            Ok(w) => execute(&run, |options| crate::run::run(&w, options)),
            // Every rank of a job validates the same workflow: the first
            // one reports.
            Err(e) if crate::parallel::launcher::launched_rank(|k| std::env::var(k).ok()) > 0 => e.exit_code(),
            Err(e) => finish(Err(e)),
        },
        Command::Resume { target, set, run } => execute(&run, |options| crate::run::resume(&target, &set, options)),
        Command::Inspect { file } => finish(inspect::inspect(&file)),
        Command::Analyze { dir } => finish(analyze::analyze(&dir)),
        Command::Render {
            snapshots,
            color,
            out: path,
            width,
        } => finish(render(&snapshots, color, &path, width)),
        Command::Campaign { file, output, matrix } => finish(campaign(&file, matrix, output)),
        Command::Study {
            plan,
            output,
            report,
            matrix,
        } => finish(study(plan, matrix, output, report)),
    }
}

impl Matrix {
    /// Checks the options; returns the executable the members run.
    fn executable(&self) -> Result<PathBuf, Error> {
        if self.jobs == 0 || self.threads == Some(0) {
            return Err(Error::Usage("--jobs and --threads must be at least 1".into()));
        }
        std::env::current_exe().map_err(|e| Error::io("find the ejecta executable", Path::new("ejecta"), e))
    }
}

/// A matrix's one-line result; exit 3 if any member failed.
fn matrix_done(line: String, failed: usize) -> Result<String, Error> {
    if failed > 0 {
        out(&line);
        Err(Error::Failed(format!("{failed} members failed (see their log.txt)")))
    } else {
        Ok(line)
    }
}

fn study(plan: PathBuf, m: Matrix, output: Option<PathBuf>, report: PathBuf) -> Result<String, Error> {
    let options = crate::study::Options {
        exe: m.executable()?,
        out: output.unwrap_or_else(|| PathBuf::from("runs").join(if m.quick { "study-quick" } else { "study" })),
        plan,
        report,
        jobs: m.jobs,
        threads: m.threads,
        quick: m.quick,
        reuse_stale: m.reuse_stale,
    };
    let (study, path) = crate::study::run(&options)?;
    let rows = || study.problems.iter().flat_map(|p| &p.rows);
    let failed = rows().filter(|r| r.failed.is_some()).count();
    let line = format!(
        "study: {} problems, {} runs, {failed} failed, {:.0} s; {}\n",
        study.problems.len(),
        rows().count(),
        study.wall_seconds,
        path.display()
    );
    matrix_done(line, failed)
}

fn campaign(file: &Path, m: Matrix, output: Option<PathBuf>) -> Result<String, Error> {
    use crate::campaign::{runner, Campaign};
    let exe = m.executable()?;
    let c = Campaign::load(file)?;
    let options = runner::Options {
        out: output.unwrap_or_else(|| PathBuf::from("runs").join(&c.name)),
        jobs: m.jobs,
        threads: m.threads,
        exe,
        quick: m.quick,
        reuse_stale: m.reuse_stale,
    };
    let outcome = runner::run(&c, &options)?;
    let failed = outcome.failed();
    let line = format!(
        "campaign {}: {} members, {failed} failed{}; {}\n",
        c.name,
        outcome.members.len(),
        match outcome.stale() {
            0 => String::new(),
            n => format!(", {n} stale kept"),
        },
        options.out.join("campaign.csv").display()
    );
    matrix_done(line, failed)
}

fn render(paths: &[PathBuf], color: crate::render::ColorBy, out_path: &Path, width: u32) -> Result<String, Error> {
    let snapshots = paths
        .iter()
        .map(|p| crate::io::read_snapshot(p))
        .collect::<Result<Vec<_>, _>>()?;
    let canvas = crate::render::render(&snapshots, color, width)?;
    canvas.save_png(out_path)?;
    Ok(format!("wrote {}\n", out_path.display()))
}

/// Runs or resumes with the common options and maps the outcome to an exit code.
fn execute(
    args: &RunArgs,
    go: impl FnOnce(&crate::run::RunOptions) -> Result<crate::run::RunSummary, crate::run::RunError>,
) -> u8 {
    // The job (with MPI, its environment) lives until the exit code is
    // agreed: dropping it finalises MPI.
    let (_job, options) = match start_run(args) {
        Ok(started) => started,
        Err(e) => return finish(Err(e)),
    };
    let outcome = go(&options).map_err(Error::from);
    // Every rank has the same outcome; the first rank reports it.
    let code = if options.comm.is_root() {
        report_run(args, outcome)
    } else {
        exit::SUCCESS
    };
    // The job's status is the first rank's, on every rank.
    options
        .comm
        .broadcast_text(0, &code.to_string())
        .parse()
        .unwrap_or(exit::FAILED)
}

/// The MPI job joined, the signal handlers installed, and the options of
/// the run.
fn start_run(args: &RunArgs) -> Result<(crate::parallel::launcher::Job, crate::run::RunOptions), Error> {
    if args.threads == Some(0) {
        return Err(Error::Usage("--threads must be at least 1".into()));
    }
    let job = crate::parallel::launcher::join(|k| std::env::var(k).ok()).map_err(Error::Usage)?;
    let interrupt = crate::run::stop::Interrupt::install()
        .map_err(|e| Error::Failed(format!("cannot install signal handlers: {e}")))?;
    let options = crate::run::RunOptions {
        output: args.output.clone(),
        checkpoint_dir: args.checkpoint_dir.clone(),
        threads: args.threads,
        force: args.force,
        max_walltime: args.max_walltime,
        interrupt: Some(interrupt),
        comm: job.comm.clone(),
    };
    Ok((job, options))
}

/// Prints what a run or resume did and maps it to an exit code.
fn report_run(args: &RunArgs, outcome: Result<crate::run::RunSummary, Error>) -> u8 {
    let summary = match outcome {
        Ok(summary) => summary,
        Err(e) => {
            if e.exit_code() == exit::FAILED {
                tracing::error!("{e}");
            }
            print_error(&e);
            return e.exit_code();
        }
    };
    out(&format!(
        "{}: {} particles, {} steps to t = {:e} s, {} snapshots in {}/ ({:.2} s, {:.3e} particle-steps/s)\n",
        summary.name,
        summary.particles,
        summary.steps,
        summary.time,
        summary.snapshots,
        summary.output_dir.display(),
        summary.wall_seconds,
        summary.particle_steps_per_second()
    ));
    if args.stats {
        out(&summary.stats());
    }
    match &summary.stopped {
        Some(reason) => {
            eprintln!(
                "stopped early ({reason}); continue with `ejecta resume {}`",
                summary.checkpoint_dir.display()
            );
            exit::STOPPED
        }
        None => exit::SUCCESS,
    }
}

/// Writes to stdout; a closed pipe (`ejecta check ... | head`) is not an error.
fn out(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}
