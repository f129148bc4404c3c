//! Progress: a bar on a terminal, periodic log lines otherwise.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

const LOG_EVERY: Duration = Duration::from_secs(10);

pub struct Progress {
    end: f64,
    bar: Option<ProgressBar>,
    start: Instant,
    last_log: Instant,
}

impl Progress {
    pub fn new(end: f64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(1000);
            bar.set_style(
                ProgressStyle::with_template("{bar:40} {percent:>3}% {msg} [{elapsed_precise} < {eta_precise}]")
                    .expect("valid template"),
            );
            bar
        });
        Progress {
            end,
            bar,
            start: Instant::now(),
            last_log: Instant::now(),
        }
    }

    pub fn update(&mut self, step: u64, time: f64, dt: f64) {
        let fraction = (time / self.end).clamp(0.0, 1.0);
        if let Some(bar) = &self.bar {
            bar.set_position((fraction * 1000.0) as u64);
            bar.set_message(format!("step {step} t={time:.4e} dt={dt:.3e}"));
        } else if self.last_log.elapsed() >= LOG_EVERY {
            self.last_log = Instant::now();
            let elapsed = self.start.elapsed().as_secs_f64();
            let eta = if fraction > 0.0 {
                elapsed * (1.0 - fraction) / fraction
            } else {
                f64::NAN
            };
            tracing::info!(
                "step {step}, t = {time:.4e} s ({:.1}%), dt = {dt:.3e} s, eta {eta:.0} s",
                100.0 * fraction
            );
        }
    }

    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
