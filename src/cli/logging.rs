//! Log set-up: tracing to stderr, level from -v/-q, overridden by RUST_LOG.

use tracing_subscriber::EnvFilter;

/// Ranks after the first of an MPI job log errors only: the first rank
/// speaks for the job.
pub fn init(verbose: u8, quiet: u8) {
    let rank = crate::parallel::launcher::launched_rank(|k| std::env::var(k).ok());
    let quiet = if rank > 0 { quiet.max(2) } else { quiet };
    let level = match (verbose, quiet) {
        (0, 0) => "info",
        (1, _) => "debug",
        (v, _) if v >= 2 => "trace",
        (_, 1) => "warn",
        _ => "error",
    };
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new(format!("ejecta={level}")));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .try_init();
}
