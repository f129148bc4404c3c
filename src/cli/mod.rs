//! The `ejecta` command line.

mod analyze;
mod duration;
mod inspect;
mod logging;

use crate::config::summary;
use crate::workflow::{self, LoadError};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit codes, documented in `--help` and the README.
pub mod exit {
    pub const SUCCESS: u8 = 0;
    pub const INVALID_INPUT: u8 = 1;
    pub const USAGE: u8 = 2;
    pub const RUN_FAILED: u8 = 3;
    pub const STOPPED: u8 = 4;
}

const EXIT_CODES: &str = "\
Exit codes:
  0  success
  1  invalid input (the workflow or an override is wrong; diagnostics say where)
  2  usage error (unknown command or option)
  3  the run failed (numerical failure or I/O error, a checkpoint that cannot be written included)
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
        /// Width of each panel in pixels.
        #[arg(long, default_value_t = 600)]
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
        /// Members run at once.
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// Threads per member (default: the cores shared among the jobs).
        #[arg(long)]
        threads: Option<usize>,
        /// The campaign's directory (default: runs/<campaign name>/).
        #[arg(long, short)]
        output: Option<PathBuf>,
        /// Run only the sweeps' `quick` levels.
        #[arg(long)]
        quick: bool,
    },
    /// Run the accuracy campaigns of a study plan (default:
    /// workflows/study/) and write the speed-against-accuracy report:
    /// speed-accuracy.md, error-against-cost plots and a CSV.
    Study {
        /// Run the campaigns' `quick` levels only (a few minutes on 2 cores).
        #[arg(long)]
        quick: bool,
        /// The directory of campaign files.
        #[arg(long, default_value = "workflows/study")]
        plan: PathBuf,
        /// Where the runs go (default: runs/study/ or runs/study-quick/).
        #[arg(long, short)]
        output: Option<PathBuf>,
        /// Where the report goes.
        #[arg(long, default_value = "docs/results")]
        report: PathBuf,
        /// Runs at once.
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// Threads per run (default: the cores shared among the jobs).
        #[arg(long)]
        threads: Option<usize>,
    },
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
    /// Replace snapshots and checkpoints that a different run left behind.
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

fn load(args: &WorkflowArgs) -> Result<workflow::Workflow, u8> {
    workflow::load_file(&args.file, &args.set).map_err(|e| {
        eprint!(
            "{}",
            match &e {
                LoadError::Invalid { report, .. } => report.clone(),
                io => format!("error: {io}\n"),
            }
        );
        exit::INVALID_INPUT
    })
}

fn dispatch(command: Command) -> u8 {
    match command {
        Command::Check { workflow, resolved } => match load(&workflow) {
            Ok(w) if resolved => {
                out(&format!("{}\n", w.config.to_ron()));
                exit::SUCCESS
            }
            Ok(w) => {
                out(&summary::summary(&w.config));
                exit::SUCCESS
            }
            Err(code) => code,
        },
        Command::Run { workflow, run } => {
            let w = match load(&workflow) {
                Ok(w) => w,
                Err(code) => return code,
            };
            execute(&run, |options| crate::run::run(&w, options))
        }
        Command::Resume { target, set, run } => execute(&run, |options| crate::run::resume(&target, &set, options)),
        Command::Inspect { file } => report(inspect::inspect(&file)),
        Command::Analyze { dir } => report(analyze::analyze(&dir)),
        Command::Render {
            snapshots,
            color,
            out: path,
            width,
        } => render(&snapshots, color, &path, width),
        Command::Campaign {
            file,
            jobs,
            threads,
            output,
            quick,
        } => campaign(&file, jobs, threads, output, quick),
        Command::Study {
            quick,
            plan,
            output,
            report,
            jobs,
            threads,
        } => study(quick, plan, output, report, jobs, threads),
    }
}

/// The checks shared by `campaign` and `study`; returns the executable
/// their members run.
fn matrix_setup(jobs: usize, threads: Option<usize>) -> Result<PathBuf, u8> {
    if jobs == 0 || threads == Some(0) {
        eprintln!("error: --jobs and --threads must be at least 1");
        return Err(exit::USAGE);
    }
    std::env::current_exe().map_err(|e| {
        eprintln!("error: cannot find the ejecta executable: {e}");
        exit::RUN_FAILED
    })
}

/// Prints a matrix's one-line result; exit 3 if any member failed.
fn matrix_done(line: &str, failed: usize) -> u8 {
    out(line);
    if failed > 0 {
        exit::RUN_FAILED
    } else {
        exit::SUCCESS
    }
}

fn study(
    quick: bool,
    plan: PathBuf,
    output: Option<PathBuf>,
    report: PathBuf,
    jobs: usize,
    threads: Option<usize>,
) -> u8 {
    let exe = match matrix_setup(jobs, threads) {
        Ok(e) => e,
        Err(code) => return code,
    };
    let options = crate::study::Options {
        out: output.unwrap_or_else(|| PathBuf::from("runs").join(if quick { "study-quick" } else { "study" })),
        plan,
        report,
        jobs,
        threads,
        quick,
        exe,
    };
    match crate::study::run(&options) {
        Ok((study, path)) => {
            let runs: usize = study.problems.iter().map(|p| p.rows.len()).sum();
            let failed: usize = study
                .problems
                .iter()
                .flat_map(|p| &p.rows)
                .filter(|r| r.failed.is_some())
                .count();
            let line = format!(
                "study: {} problems, {runs} runs, {failed} failed, {:.0} s; {}\n",
                study.problems.len(),
                study.wall_seconds,
                path.display()
            );
            matrix_done(&line, failed)
        }
        Err(report) => {
            eprint!("{report}");
            exit::INVALID_INPUT
        }
    }
}

fn campaign(file: &std::path::Path, jobs: usize, threads: Option<usize>, output: Option<PathBuf>, quick: bool) -> u8 {
    use crate::campaign::{runner, Campaign};
    let exe = match matrix_setup(jobs, threads) {
        Ok(e) => e,
        Err(code) => return code,
    };
    let c = match Campaign::load(file) {
        Ok(c) => c,
        Err(report) => {
            eprint!("{report}");
            return exit::INVALID_INPUT;
        }
    };
    let options = runner::Options {
        out: output.unwrap_or_else(|| PathBuf::from("runs").join(&c.name)),
        jobs,
        threads,
        exe,
        quick,
    };
    match runner::run(&c, &options) {
        Ok(outcome) => {
            let failed = outcome.failed();
            let line = format!(
                "campaign {}: {} members, {failed} failed; {}\n",
                c.name,
                outcome.members.len(),
                options.out.join("campaign.csv").display()
            );
            matrix_done(&line, failed)
        }
        Err(report) => {
            eprint!("{report}");
            exit::INVALID_INPUT
        }
    }
}

fn render(paths: &[PathBuf], color: crate::render::ColorBy, out_path: &std::path::Path, width: u32) -> u8 {
    let drawn = paths
        .iter()
        .map(|p| crate::io::read_snapshot(p).map_err(|e| e.to_string()))
        .collect::<Result<Vec<_>, _>>()
        .and_then(|s| crate::render::render(&s, color, width))
        .and_then(|c| c.save_png(out_path));
    report(drawn.map(|()| format!("wrote {}\n", out_path.display())))
}

/// The outcome of a file command (inspect, analyze, render): its text on
/// stdout, or the error on stderr with exit code 1.
fn report(outcome: Result<String, String>) -> u8 {
    match outcome {
        Ok(text) => {
            out(&text);
            exit::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            exit::INVALID_INPUT
        }
    }
}

/// Runs or resumes with the common options and maps the outcome to an exit code.
fn execute(
    args: &RunArgs,
    go: impl FnOnce(&crate::run::RunOptions) -> Result<crate::run::RunSummary, crate::run::RunError>,
) -> u8 {
    if args.threads == Some(0) {
        eprintln!("error: --threads must be at least 1");
        return exit::USAGE;
    }
    let job = match crate::parallel::launcher::join(|k| std::env::var(k).ok()) {
        Ok(job) => job,
        Err(e) => {
            eprintln!("error: {e}");
            return exit::USAGE;
        }
    };
    let comm = job.comm.clone();
    // Every rank has the same outcome; the first rank reports it.
    let root = comm.is_root();
    let interrupt = match crate::run::stop::Interrupt::install() {
        Ok(i) => i,
        Err(e) => {
            eprintln!("error: cannot install signal handlers: {e}");
            return exit::RUN_FAILED;
        }
    };
    let options = crate::run::RunOptions {
        output: args.output.clone(),
        checkpoint_dir: args.checkpoint_dir.clone(),
        threads: args.threads,
        force: args.force,
        max_walltime: args.max_walltime,
        interrupt: Some(interrupt),
        comm: comm.clone(),
    };
    let outcome = go(&options);
    let code = if root { report_run(args, outcome) } else { exit::SUCCESS };
    // The job's status is the first rank's, on every rank.
    comm.broadcast_text(0, &code.to_string())
        .parse()
        .unwrap_or(exit::RUN_FAILED)
}

/// Prints what a run or resume did and maps it to an exit code.
fn report_run(args: &RunArgs, outcome: Result<crate::run::RunSummary, crate::run::RunError>) -> u8 {
    use crate::run::RunError;
    match outcome {
        Ok(summary) => {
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
        Err(RunError::Invalid(report)) => {
            eprint!("{report}");
            exit::INVALID_INPUT
        }
        Err(e @ (RunError::OutputInUse(_) | RunError::Resume(_))) => {
            eprintln!("error: {e}");
            exit::INVALID_INPUT
        }
        Err(e) => {
            tracing::error!("{e}");
            eprintln!("error: {e}");
            exit::RUN_FAILED
        }
    }
}

/// Writes to stdout; a closed pipe (`ejecta check ... | head`) is not an error.
fn out(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}
