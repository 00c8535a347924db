//! Progress of a sweep: an indicatif bar on a terminal; otherwise (CI, Slurm logs,
//! `--quiet`) one plain line every few seconds. Both show cases done/total, failures,
//! cases per second and the time left.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

pub struct Progress {
    bar: Option<ProgressBar>,
    total: u64,
    done: u64,
    failed: u64,
    started: Instant,
    last_line: Instant,
}

/// Seconds between plain progress lines.
const LINE_INTERVAL: Duration = Duration::from_secs(5);

impl Progress {
    pub fn new(total: u64, quiet: bool) -> Self {
        let terminal = std::io::stderr().is_terminal() && std::env::var_os("CI").is_none();
        let bar = (terminal && !quiet).then(|| {
            let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} cases, {msg} [{elapsed_precise}, ETA {eta}]",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            bar
        });
        let now = Instant::now();
        Progress {
            bar,
            total,
            done: 0,
            failed: 0,
            started: now,
            last_line: now,
        }
    }

    fn rate(&self) -> f64 {
        self.done as f64 / self.started.elapsed().as_secs_f64().max(1e-9)
    }

    /// One case finished.
    pub fn case(&mut self, failed: bool) {
        self.done += 1;
        self.failed += failed as u64;
        let message = format!("{} failed, {:.2} cases/s", self.failed, self.rate());
        match &self.bar {
            Some(bar) => {
                bar.set_message(message);
                bar.set_position(self.done);
            }
            None if self.last_line.elapsed() >= LINE_INTERVAL || self.done == self.total => {
                self.last_line = Instant::now();
                let left = (self.total - self.done) as f64 / self.rate().max(1e-9);
                eprintln!(
                    "kedsweep: {}/{} cases, {message}, about {left:.0} s left",
                    self.done, self.total
                );
            }
            None => {}
        }
    }

    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }

    pub fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }
}
